//! The guard (docs/decisions.md#the-guard): a deployment rule that keeps a run's controller at
//! or above the game's floor. It scores each trained protagonist P0 … of a run and the
//! sensor-blind plan by its worst case on inflows drawn from the training distribution (never
//! the five evaluation inflows), against the attacks that are cheap to play: clean, the
//! procedural noise at its expected gain, the run's adversaries, every scripted attack and the
//! white-box attacks on a network's own gradients ([`env::white_box`]). It
//! deploys the one whose worst case is highest, the plan on a tie (it reads nothing). So a
//! controller that reads its sensors is deployed only where reading them was found to be worth
//! more than ignoring them. Best responses are too dear for the choice; they stay an evaluation
//! of the chosen controller.
//!
//! `DIR/guard.json` records the choice with every candidate's scores; the comparison adds a row
//! `<run> guarded` that plays the chosen controller. The record carries a hash of everything
//! the choice depends on (the run's farm and game, every candidate's and adversary's weights,
//! the plan, the guard's inflows and draws, the scripted attacks), and [`choose`] reuses it
//! while that hash still matches, as best responses are reused: a `paper` run that resumes or
//! assembles more seeds does not score finished runs again.

use crate::exploit::Target;
use crate::frozen::load;
use crate::gauntlet::{
    blind_plan, episode_gain_at, mean_about_first, run_models, scripted_attacks, weight_hashes,
    white_box_attacks, Agent, Opponent, BLIND, CLEAN, PROCEDURAL,
};
use crate::run_dir::{
    file_hash, model_stem, read_stored, run_farm, write_atomic, ModelId, RunFarm,
};
use anyhow::{Context, Result};
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The guard's file in a run directory.
pub const GUARD_FILE: &str = "guard.json";
/// Inflows drawn from the training distribution to score the candidates on (a Latin
/// hypercube, see `guard_inflows`).
pub const GUARD_INFLOWS: usize = 24;
/// Procedural noise draws per inflow.
pub const GUARD_PROCEDURAL_DRAWS: u64 = 4;
/// Seed of the inflow draws: fixed, and not the sensor-blind plan's search seed, so that the
/// plan is scored on inflows it was not chosen on, as the networks are.
const GUARD_SEED: u64 = 0x6A4D_5EED_0017;
/// The scoring's version, part of a record's inputs hash: raise it when [`score`] changes what
/// it computes, so that records scored the old way are scored again rather than reused.
const SCORING_VERSION: u32 = 2;

/// One candidate's scores: mean gains G over the guard's inflows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Score {
    /// `P0`, `P1`, … or `sensor-blind`.
    pub name: String,
    /// FNV-1a hash of a network's weights (`None` for the plan).
    pub hash: Option<String>,
    /// Clean sensors.
    pub clean: f64,
    /// The procedural noise, the mean over its draws.
    pub procedural: f64,
    /// The lowest over the run's adversaries (`None` for a run without one).
    pub adversaries: Option<f64>,
    /// The lowest over the scripted attacks.
    pub scripted: f64,
    /// The lowest over the white-box attacks (`None` for a controller without a network, and
    /// in records scored before they joined, scoring version 1).
    #[serde(default)]
    pub white_box: Option<f64>,
    /// The lowest of the above: what the choice maximises.
    pub worst_case: f64,
    /// What set the worst case: `clean`, `procedural`, `A<n>`, a scripted attack's name or a
    /// white-box attack's (`mad`, `critic`).
    pub binding: String,
}

/// What the guard chose for a run, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GuardChoice {
    /// The deployed controller: `P<n>` or `sensor-blind`.
    pub chosen: String,
    /// Every candidate, the plan first.
    pub scores: Vec<Score>,
    /// The scoring inflows (ws m/s, wd deg), drawn from the run's training distribution.
    pub inflows: Vec<(f64, f64)>,
    /// Procedural draws per inflow.
    pub procedural_draws: u64,
    /// The sensor-blind plan the candidates were scored against (deg per turbine).
    pub plan: Vec<f64>,
    /// Hash of the choice's inputs ([`choose`] reuses the record while it matches; empty in
    /// records written before it, which are then scored again).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub inputs: String,
}

impl GuardChoice {
    /// The chosen controller's score.
    pub fn chosen_score(&self) -> &Score {
        self.scores
            .iter()
            .find(|s| s.name == self.chosen)
            .expect("the chosen controller is a candidate")
    }

    /// The chosen controller as a best-response target.
    pub fn target(&self) -> Target {
        match ModelId::parse(&self.chosen) {
            Some(ModelId::P(n)) => Target::Net(n),
            _ => Target::Blind(self.plan.clone()),
        }
    }

    /// The chosen controller, ready to play.
    pub fn agent(&self, dir: &Path) -> Result<Agent> {
        Ok(match self.target() {
            Target::Net(n) => Agent::Net(Box::new(load(&model_stem(dir, ModelId::P(n)))?)),
            _ => Agent::Blind(self.plan.clone()),
        })
    }
}

/// The guard's inflows for a run's training distribution: a Latin hypercube over its uniform
/// ws and wd ranges (one inflow in each of [`GUARD_INFLOWS`] equal wd strata and one in each ws
/// stratum, paired by a seeded shuffle), so that the two sides of the wind axis are scored in
/// proportion rather than by the luck of a small sample.
pub fn guard_inflows(farm: &RunFarm) -> Vec<(f64, f64)> {
    use rand::seq::SliceRandom;
    let mut rng = env::EnvRng::seed_from_u64(GUARD_SEED);
    let n = GUARD_INFLOWS;
    let [ws_lo, ws_hi] = farm.env.inflow.ws;
    let [wd_lo, wd_hi] = farm.env.inflow.wd;
    let mut ws_strata: Vec<usize> = (0..n).collect();
    ws_strata.shuffle(&mut rng);
    (0..n)
        .map(|i| {
            let u_wd = (i as f64 + rng.gen::<f64>()) / n as f64;
            let u_ws = (ws_strata[i] as f64 + rng.gen::<f64>()) / n as f64;
            (
                ws_lo + (ws_hi - ws_lo) * u_ws,
                wd_lo + (wd_hi - wd_lo) * u_wd,
            )
        })
        .collect()
}

/// Score `candidates` (name, weights hash, agent) on `farm`'s guard inflows ([`guard_inflows`])
/// against clean, the procedural noise, `adversaries`, the scripted attacks and (for a
/// network) the white-box attacks, every episode in parallel (the result does not depend on
/// the thread count).
pub fn score(
    farm: &RunFarm,
    candidates: &[(String, Option<String>, Agent)],
    adversaries: &[(String, Opponent)],
) -> Result<Vec<Score>> {
    let inflows = guard_inflows(farm);
    let n_in = inflows.len();
    let draws = GUARD_PROCEDURAL_DRAWS;
    // Opponent columns: clean, the procedural draws, the adversaries, the scripted attacks,
    // the white-box attacks (NaN for a controller without a network: not played).
    let mut opponents: Vec<(String, Opponent, u64)> = vec![(CLEAN.into(), Opponent::Clean, 0)];
    for j in 0..draws {
        opponents.push((PROCEDURAL.into(), Opponent::Procedural, j));
    }
    for (name, o) in adversaries {
        opponents.push((name.clone(), o.clone(), 0));
    }
    for (name, o) in scripted_attacks(farm)? {
        opponents.push((name, o, 0));
    }
    let first_white_box = opponents.len();
    for (name, o) in white_box_attacks() {
        opponents.push((name, o, 0));
    }
    let tasks: Vec<(usize, usize, usize)> = (0..candidates.len())
        .flat_map(|r| (0..opponents.len()).flat_map(move |c| (0..n_in).map(move |i| (r, c, i))))
        .collect();
    let gains: Vec<f64> = tasks
        .par_iter()
        .map(|&(r, c, i)| {
            let (_, o, j) = &opponents[c];
            episode_gain_at(
                farm,
                &candidates[r].2,
                o,
                inflows[i],
                i as u64,
                i as u64 + n_in as u64 * j,
            )
        })
        .collect::<Result<_>>()?;
    let mean = |r: usize, c: usize| {
        let start = (r * opponents.len() + c) * n_in;
        gains[start..start + n_in].iter().sum::<f64>() / n_in as f64
    };
    let mut scores = vec![];
    for (r, (name, hash, _)) in candidates.iter().enumerate() {
        let d: Vec<f64> = (1..=draws as usize).map(|c| mean(r, c)).collect();
        let procedural = mean_about_first(&d);
        let column_min = |cs: std::ops::Range<usize>| {
            cs.map(|c| (mean(r, c), opponents[c].0.clone()))
                .filter(|m| !m.0.is_nan())
                .fold((f64::INFINITY, String::new()), |a, b| {
                    if b.0 < a.0 {
                        b
                    } else {
                        a
                    }
                })
        };
        let first_adv = 1 + draws as usize;
        let first_scripted = first_adv + adversaries.len();
        let adv = column_min(first_adv..first_scripted);
        let scripted = column_min(first_scripted..first_white_box);
        let white_box = column_min(first_white_box..opponents.len());
        let white_box = white_box.0.is_finite().then_some(white_box);
        let mut parts = vec![
            (mean(r, 0), CLEAN.to_string()),
            (procedural, PROCEDURAL.to_string()),
        ];
        if !adversaries.is_empty() {
            parts.push(adv.clone());
        }
        parts.push(scripted.clone());
        parts.extend(white_box.clone());
        let (worst_case, binding) =
            parts
                .into_iter()
                .fold((f64::INFINITY, String::new()), |a, b| {
                    if b.0 < a.0 {
                        b
                    } else {
                        a
                    }
                });
        scores.push(Score {
            name: name.clone(),
            hash: hash.clone(),
            clean: mean(r, 0),
            procedural,
            adversaries: (!adversaries.is_empty()).then_some(adv.0),
            scripted: scripted.0,
            white_box: white_box.map(|w| w.0),
            worst_case,
            binding,
        });
    }
    Ok(scores)
}

/// The candidate with the highest worst case; the first of equals (the plan comes first).
pub fn pick(scores: &[Score]) -> &Score {
    scores.iter().fold(
        &scores[0],
        |a, b| if b.worst_case > a.worst_case { b } else { a },
    )
}

/// Score the run in `dir` (its protagonists and the sensor-blind plan) and write
/// `DIR/guard.json`.
pub fn choose(dir: &Path) -> Result<GuardChoice> {
    let farm = run_farm(dir)?;
    let plan = blind_plan(dir, &farm)?;
    let (protagonists, adversaries) = run_models(dir)?;
    let hashes = weight_hashes(protagonists.iter().chain(&adversaries))?;
    let inputs = choice_inputs(&farm, &plan.targets, &hashes)?;
    if let Some(stored) =
        read_stored::<GuardChoice>(&dir.join(GUARD_FILE)).filter(|c| c.inputs == inputs)
    {
        crate::progress::log(format!(
            "guard of {}: reused (deploys {})",
            dir.display(),
            stored.chosen
        ));
        return Ok(stored);
    }
    let mut candidates = vec![(BLIND.to_string(), None, Agent::Blind(plan.targets.clone()))];
    for ((name, stem), (_, hash)) in protagonists.iter().zip(&hashes) {
        candidates.push((
            name.clone(),
            Some(hash.clone()),
            Agent::Net(Box::new(load(stem)?)),
        ));
    }
    let mut opponents = vec![];
    for (name, stem) in &adversaries {
        opponents.push((name.clone(), Opponent::Adversary(Box::new(load(stem)?))));
    }
    crate::progress::log(format!(
        "guard of {}: {} candidates on {GUARD_INFLOWS} training inflows",
        dir.display(),
        candidates.len()
    ));
    let scores = score(&farm, &candidates, &opponents)?;
    let choice = GuardChoice {
        chosen: pick(&scores).name.clone(),
        scores,
        inflows: guard_inflows(&farm),
        procedural_draws: GUARD_PROCEDURAL_DRAWS,
        plan: plan.targets,
        inputs,
    };
    write_atomic(
        &dir.join(GUARD_FILE),
        serde_json::to_string_pretty(&choice)?,
    )?;
    Ok(choice)
}

/// Hash of what a guard choice depends on (`run_dir::inputs_hash`): the scoring's version,
/// the run's farm and game, the plan, every model's (name, weights hash), the guard's inflows
/// and procedural draws, and the scripted and white-box attacks' names.
fn choice_inputs(farm: &RunFarm, plan: &[f64], models: &[(String, String)]) -> Result<String> {
    let attacks: Vec<String> = scripted_attacks(farm)?
        .into_iter()
        .chain(white_box_attacks())
        .map(|(n, _)| n)
        .collect();
    let extra = format!(
        "{:?}|{GUARD_PROCEDURAL_DRAWS}|{attacks:?}",
        guard_inflows(farm)
    );
    Ok(crate::run_dir::inputs_hash(
        &format!("v{SCORING_VERSION}"),
        farm,
        plan,
        models,
        &extra,
    ))
}

/// The guard's choice stored in `dir` (`None` when the run has none). An error naming the file
/// when it no longer matches the run: a network's weights or the plan changed since.
pub fn read(dir: &Path) -> Result<Option<GuardChoice>> {
    let path = dir.join(GUARD_FILE);
    if !path.is_file() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let choice: GuardChoice = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a guard choice", path.display()))?;
    let stale = |why: String| {
        anyhow::anyhow!(
            "{} is stale ({why}): run `windarena guard {}` again",
            path.display(),
            dir.display()
        )
    };
    let (protagonists, _) = run_models(dir)?;
    for s in &choice.scores {
        if let Some(h) = &s.hash {
            let stem = match ModelId::parse(&s.name) {
                Some(id @ ModelId::P(_)) => model_stem(dir, id),
                _ => return Err(stale(format!("unknown candidate {}", s.name))),
            };
            let now = file_hash(&stem.with_extension("safetensors"))
                .map_err(|_| stale(format!("{} is gone", s.name)))?;
            if &now != h {
                return Err(stale(format!("{}'s weights changed", s.name)));
            }
        }
    }
    if choice.scores.len() != protagonists.len() + 1 {
        return Err(stale(format!(
            "it scored {} protagonists, the run has {}",
            choice.scores.len() - 1,
            protagonists.len()
        )));
    }
    let plan = blind_plan(dir, &run_farm(dir)?)?;
    if plan.targets != choice.plan {
        return Err(stale("the sensor-blind plan changed".into()));
    }
    Ok(Some(choice))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(name: &str, worst_case: f64) -> Score {
        Score {
            name: name.into(),
            hash: None,
            clean: worst_case,
            procedural: worst_case,
            adversaries: None,
            scripted: worst_case,
            white_box: None,
            worst_case,
            binding: "clean".into(),
        }
    }

    #[test]
    fn the_inputs_hash_moves_with_every_input_of_the_choice() {
        let farm = RunFarm::default();
        let models = |a1: &str| {
            vec![
                ("P0".to_string(), "00000000000000a0".to_string()),
                ("A0".to_string(), a1.to_string()),
            ]
        };
        let base = choice_inputs(&farm, &[22.0, 0.0], &models("00000000000000b0")).unwrap();
        assert_eq!(
            base,
            choice_inputs(&farm, &[22.0, 0.0], &models("00000000000000b0")).unwrap()
        );
        let mut persistent = farm.clone();
        persistent.env.errors.start = env::ErrorStart::Adversary;
        for other in [
            choice_inputs(&farm, &[22.0, 0.0], &models("00000000000000b1")).unwrap(),
            choice_inputs(&farm, &[-22.0, 0.0], &models("00000000000000b0")).unwrap(),
            choice_inputs(&persistent, &[22.0, 0.0], &models("00000000000000b0")).unwrap(),
        ] {
            assert_ne!(other, base);
        }
    }

    #[test]
    fn the_highest_worst_case_wins_and_a_tie_goes_to_the_plan() {
        let scores = [s(BLIND, 0.30), s("P0", 0.25), s("P1", 0.35), s("P2", 0.35)];
        assert_eq!(pick(&scores).name, "P1");
        let tie = [s(BLIND, 0.30), s("P0", 0.30)];
        assert_eq!(pick(&tie).name, BLIND);
    }

    #[test]
    fn the_plan_scores_the_same_against_everything_and_greedy_scores_zero() {
        let farm = RunFarm::default();
        let candidates = [
            (BLIND.to_string(), None, Agent::Blind(vec![22.0, 0.0])),
            ("Greedy".to_string(), None, Agent::Greedy),
        ];
        let scores = score(&farm, &candidates, &[]).unwrap();
        let inflows = guard_inflows(&farm);
        assert_eq!(inflows.len(), GUARD_INFLOWS);
        let [lo, hi] = farm.env.inflow.wd;
        assert!(inflows.iter().all(|&(_, wd)| (lo..=hi).contains(&wd)));
        let p = &scores[0];
        assert!(p.clean > 0.1, "the plan gains on the training inflows");
        for x in [p.procedural, p.scripted, p.worst_case] {
            assert_eq!(x.to_bits(), p.clean.to_bits());
        }
        assert_eq!(scores[1].worst_case, 0.0);
    }
}
