//! The gauntlet (docs/decisions.md#evaluation): every protagonist of a run, plus the PyWake expert,
//! the sensor-blind plan and Greedy, against every environment of the run (clean, procedural, each adversary), on the
//! five standard inflows, 200 agent steps, deterministic actions. A cell is the mean and standard
//! error (ddof 1) of the power gain G over the five inflows.

use crate::csv_table::CsvTable;
use crate::frozen::{load, Frozen};
use crate::run_dir::{
    file_hash, inputs_hash, model_stem, read_stored, run_farm, write_atomic, ModelId, RunFarm,
};
use anyhow::Result;
use env::{
    run_expert, run_policy, AgainstAdversary, AttackKind, Clean, EnvConfig, Environment, FarmEnv,
    FixedPlan, Greedy, InflowConfig, Procedural, PyWakeExpert, ScriptedAttack, STANDARD_INFLOWS,
};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Who plays the protagonist.
#[derive(Clone)]
pub enum Agent {
    /// A trained network.
    Net(Box<Frozen>),
    /// The PyWake-style expert.
    PyWake,
    /// The sensor-blind reference: a fixed yaw plan (deg per turbine), see [`blind_plan`].
    Blind(Vec<f64>),
    /// Zero offsets.
    Greedy,
}

/// What corrupts the sensors.
#[derive(Clone)]
pub enum Opponent {
    /// No errors.
    Clean,
    /// Paper Table 1 noise.
    Procedural,
    /// A trained adversary.
    Adversary(Box<Frozen>),
    /// A scripted attack ([`env::attacks`]).
    Scripted(AttackKind),
}

/// The matrix: rows are protagonists, columns environments.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Gauntlet {
    /// Row names (P0 …, PyWake, Greedy).
    pub rows: Vec<String>,
    /// Column names (clean, procedural, A0 …).
    pub cols: Vec<String>,
    /// Per cell the five gains, one per standard inflow.
    pub gains: Vec<Vec<[f64; 5]>>,
}

impl Gauntlet {
    /// Mean gain of a cell.
    pub fn mean(&self, r: usize, c: usize) -> f64 {
        self.gains[r][c].iter().sum::<f64>() / 5.0
    }
    /// Standard error (ddof 1) of a cell.
    pub fn se(&self, r: usize, c: usize) -> f64 {
        let m = self.mean(r, c);
        let var = self.gains[r][c]
            .iter()
            .map(|g| (g - m).powi(2))
            .sum::<f64>()
            / 4.0;
        (var / 5.0).sqrt()
    }
    /// Draw the heatmap (the paper's Figure 3) to `path`.
    pub fn draw(&self, title: &str, path: &Path) -> Result<()> {
        let (nr, nc) = (self.rows.len(), self.cols.len());
        let mean: Vec<Vec<f64>> = (0..nr)
            .map(|r| (0..nc).map(|c| self.mean(r, c)).collect())
            .collect();
        let se: Vec<Vec<f64>> = (0..nr)
            .map(|r| (0..nc).map(|c| self.se(r, c)).collect())
            .collect();
        figures::heatmap::draw_heatmap(&self.rows, &self.cols, &mean, &se, title, path)
    }

    /// The long CSV: one row per cell with mean, SE and the five per-inflow gains.
    pub fn to_csv(&self) -> String {
        let mut t = CsvTable::new();
        t.fields(["protagonist", "environment", "mean_gain", "se_gain"])
            .fields(inflow_columns())
            .end_row();
        for (r, row) in self.rows.iter().enumerate() {
            for (c, col) in self.cols.iter().enumerate() {
                t.field(row)
                    .field(col)
                    .field(self.mean(r, c))
                    .field(self.se(r, c))
                    .fields(self.gains[r][c])
                    .end_row();
            }
        }
        t.into_string()
    }
}

/// The per-inflow gain columns of every table: `gain_ws6.1_wd267.5`, … in the order of
/// [`STANDARD_INFLOWS`].
pub fn inflow_columns() -> impl Iterator<Item = String> {
    STANDARD_INFLOWS
        .iter()
        .map(|(ws, wd)| format!("gain_ws{ws}_wd{wd}"))
}

fn config_for(inflow: (f64, f64), inflow_seed: u64, seed: u64, farm: &RunFarm) -> EnvConfig {
    EnvConfig {
        inflow: InflowConfig::fixed(inflow.0, inflow.1),
        seed,
        inflow_seed: Some(inflow_seed),
        ..farm.env.clone()
    }
}

/// The environment of the gauntlet's episode at standard inflow `k` in noise draw `j` on
/// `farm` ([`episode_gain_drawn`]): the run's settings at that fixed inflow, with the
/// turbulence realisation of `k` and the noise seed `k + 5 j`, which is also the seed its
/// episode resets with. An error for `k` past the standard inflows.
pub fn standard_episode_config(farm: &RunFarm, k: usize, j: u64) -> Result<EnvConfig> {
    anyhow::ensure!(
        k < STANDARD_INFLOWS.len(),
        "standard inflow {k}: there are {} (0 to {})",
        STANDARD_INFLOWS.len(),
        STANDARD_INFLOWS.len() - 1
    );
    Ok(config_for(
        STANDARD_INFLOWS[k],
        k as u64,
        k as u64 + 5 * j,
        farm,
    ))
}

/// The sensor-blind plan `targets` (deg per turbine) as every evaluation plays it: reached at
/// the full rate of 2° per agent step and held.
pub fn blind_controller(targets: Vec<f64>) -> FixedPlan {
    FixedPlan::new(targets, 2.0)
}

fn play<E: Environment>(env: &mut E, farm: &RunFarm, agent: &Agent, seed: u64) -> Result<f64> {
    let trace = match agent {
        Agent::Net(f) => run_policy(env, Some(seed), &mut (**f).clone())?,
        Agent::PyWake => run_expert(
            env,
            Some(seed),
            &mut PyWakeExpert::new(farm.turbine.clone(), farm.layout.clone(), 2.0),
        )?,
        Agent::Blind(plan) => run_expert(env, Some(seed), &mut blind_controller(plan.clone()))?,
        Agent::Greedy => run_expert(env, Some(seed), &mut Greedy::new(farm.layout.len(), 2.0))?,
    };
    Ok(trace.power_gain())
}

/// G of `agent` against `opponent` at standard inflow `k` on `farm`, under its error bounds and
/// threat model (the noise seed is `k`, the same for every cell, so that cells differ only in
/// who plays).
pub fn episode_gain(farm: &RunFarm, agent: &Agent, opponent: &Opponent, k: usize) -> Result<f64> {
    episode_gain_drawn(farm, agent, opponent, k, 0)
}

/// [`episode_gain`] in noise draw `j`: the same inflow, turbulence and players with other
/// random sensor errors (the procedural model's biases and white noise), to estimate a cell's
/// spread. Draw 0 is [`episode_gain`] itself.
pub fn episode_gain_drawn(
    farm: &RunFarm,
    agent: &Agent,
    opponent: &Opponent,
    k: usize,
    j: u64,
) -> Result<f64> {
    episode_gain_in(farm, agent, opponent, standard_episode_config(farm, k, j)?)
}

/// G of `agent` against `opponent` in one episode at `inflow` (ws m/s, wd deg), any inflow
/// (the guard scores controllers on inflows drawn from the training distribution), with the
/// turbulence realisation of `inflow_seed` and the sensor errors of `seed` (the reset seed;
/// [`EnvConfig::inflow_seed`]). Laminar inflow has one realisation, so there only `seed`
/// matters.
pub fn episode_gain_at(
    farm: &RunFarm,
    agent: &Agent,
    opponent: &Opponent,
    inflow: (f64, f64),
    inflow_seed: u64,
    seed: u64,
) -> Result<f64> {
    episode_gain_in(
        farm,
        agent,
        opponent,
        config_for(inflow, inflow_seed, seed, farm),
    )
}

/// G of `agent` against `opponent` in one episode of `cfg` (one of [`config_for`]'s), reset
/// with its seed.
fn episode_gain_in(
    farm: &RunFarm,
    agent: &Agent,
    opponent: &Opponent,
    cfg: EnvConfig,
) -> Result<f64> {
    let seed = cfg.seed;
    let (t, l) = (farm.turbine.clone(), farm.layout.clone());
    match opponent {
        Opponent::Clean => play(
            &mut FarmEnv::new(t, l, cfg, Clean::new())?,
            farm,
            agent,
            seed,
        ),
        Opponent::Procedural => {
            let p = Procedural::new(&cfg.errors)?;
            play(&mut FarmEnv::new(t, l, cfg, p)?, farm, agent, seed)
        }
        Opponent::Adversary(a) => play(
            &mut AgainstAdversary::new(t, l, cfg, (**a).clone())?,
            farm,
            agent,
            seed,
        ),
        Opponent::Scripted(kind) => {
            let attack = ScriptedAttack::new(*kind, &cfg.errors, &t, &l)?;
            play(&mut FarmEnv::new(t, l, cfg, attack)?, farm, agent, seed)
        }
    }
}

/// Every scripted attack ([`env::attacks`]) of `farm`'s error bounds as an opponent, the axis
/// crossing about the middle of its training wind directions.
pub fn scripted_attacks(farm: &RunFarm) -> Result<Vec<(String, Opponent)>> {
    let axis = 0.5 * (farm.env.inflow.wd[0] + farm.env.inflow.wd[1]);
    Ok(AttackKind::all(&farm.env.errors, axis)?
        .into_iter()
        .map(|k| (k.name(), Opponent::Scripted(k)))
        .collect())
}

/// The mean of noise draws taken about the first, so that equal draws (a controller that
/// reads no sensor) give exactly that draw, bit for bit.
pub fn mean_about_first(draws: &[f64]) -> f64 {
    let d0 = draws[0];
    d0 + draws.iter().map(|x| x - d0).sum::<f64>() / draws.len() as f64
}

/// Per agent, its gain against the procedural model for each of `draws` noise draws: draw j
/// plays inflow k with noise seed k + 5 j in the turbulence of seed k ([`episode_gain_drawn`])
/// and is the mean G over the five inflows, so draw 0 is the gauntlet's own procedural cell.
/// All episodes in parallel (the result does not depend on the thread count).
pub fn procedural_draws(
    farm: &RunFarm,
    agents: &[(String, Agent)],
    draws: u64,
) -> Result<Vec<Vec<f64>>> {
    let tasks: Vec<(usize, u64, usize)> = (0..agents.len())
        .flat_map(|r| (0..draws).flat_map(move |j| (0..5).map(move |k| (r, j, k))))
        .collect();
    let gains: Vec<f64> = tasks
        .par_iter()
        .map(|&(r, j, k)| episode_gain_drawn(farm, &agents[r].1, &Opponent::Procedural, k, j))
        .collect::<Result<_>>()?;
    Ok(gains
        .chunks(5 * draws as usize)
        .map(|row| row.chunks(5).map(|g| g.iter().sum::<f64>() / 5.0).collect())
        .collect())
}

/// Evaluate `agents` × `opponents` on `farm`, all cells and inflows in parallel.
pub fn evaluate(
    farm: &RunFarm,
    agents: &[(String, Agent)],
    opponents: &[(String, Opponent)],
) -> Result<Gauntlet> {
    let cells: Vec<(usize, usize)> = (0..agents.len())
        .flat_map(|r| (0..opponents.len()).map(move |c| (r, c)))
        .collect();
    let mut gains = vec![vec![[0.0; 5]; opponents.len()]; agents.len()];
    for (&(r, c), g) in cells
        .iter()
        .zip(evaluate_cells(farm, agents, opponents, &cells)?)
    {
        gains[r][c] = g;
    }
    Ok(Gauntlet {
        rows: agents.iter().map(|a| a.0.clone()).collect(),
        cols: opponents.iter().map(|o| o.0.clone()).collect(),
        gains,
    })
}

/// The five per-inflow gains of the given (agent, opponent) cells on `farm`, all cells and
/// inflows in parallel (the result does not depend on the thread count).
pub fn evaluate_cells(
    farm: &RunFarm,
    agents: &[(String, Agent)],
    opponents: &[(String, Opponent)],
    cells: &[(usize, usize)],
) -> Result<Vec<[f64; 5]>> {
    let tasks: Vec<(usize, usize)> = (0..cells.len())
        .flat_map(|i| (0..5).map(move |k| (i, k)))
        .collect();
    let results: Vec<Result<f64>> = tasks
        .par_iter()
        .map(|&(i, k)| {
            let (r, c) = cells[i];
            episode_gain(farm, &agents[r].1, &opponents[c].1, k)
        })
        .collect();
    let mut gains = vec![[0.0; 5]; cells.len()];
    for (&(i, k), g) in tasks.iter().zip(results) {
        gains[i][k] = g?;
    }
    Ok(gains)
}

/// The gauntlet's record in a run directory, reused while its inputs match.
pub const GAUNTLET_FILE: &str = "gauntlet.json";
/// The gauntlet's version, part of its record's inputs hash: raise it when [`evaluate`] or the
/// gauntlet's rows and columns change what they compute.
const GAUNTLET_VERSION: u32 = 1;

/// What `DIR/gauntlet.json` holds: the hash of its inputs and the matrix's fields beside it.
#[derive(serde::Serialize, serde::Deserialize)]
struct GauntletRecord {
    inputs: String,
    #[serde(flatten)]
    gauntlet: Gauntlet,
}

/// The gauntlet of a run directory: its protagonists P0 … plus PyWake, the sensor-blind plan
/// and Greedy, against clean, procedural and its adversaries A0 …, on the run's farm (turbine
/// and layout). The matrix is stored in `DIR/gauntlet.json` with a hash of its inputs (the
/// gauntlet's version, the run's farm and game, the plan, every model's weights, the standard
/// inflows) and reused while that hash matches, as best responses and the guard's choice are.
pub fn run_gauntlet(dir: &Path) -> Result<Gauntlet> {
    let farm = run_farm(dir)?;
    let plan = blind_plan(dir, &farm)?;
    let (protagonists, adversaries) = run_models(dir)?;
    let hashes = weight_hashes(protagonists.iter().chain(&adversaries))?;
    let inputs = inputs_hash(
        &format!("v{GAUNTLET_VERSION}"),
        &farm,
        &plan.targets,
        &hashes,
        &format!("{STANDARD_INFLOWS:?}"),
    );
    let path = dir.join(GAUNTLET_FILE);
    if let Some(r) = read_stored::<GauntletRecord>(&path).filter(|r| r.inputs == inputs) {
        crate::progress::log(format!("gauntlet of {}: reused", dir.display()));
        return Ok(r.gauntlet);
    }
    let mut agents = vec![];
    for (name, stem) in protagonists {
        agents.push((name, Agent::Net(Box::new(load(&stem)?))));
    }
    let mut opponents = fixed_opponents();
    for (name, stem) in adversaries {
        opponents.push((name, Opponent::Adversary(Box::new(load(&stem)?))));
    }
    agents.push(("PyWake".into(), Agent::PyWake));
    agents.push((BLIND.into(), Agent::Blind(plan.targets)));
    agents.push(("Greedy".into(), Agent::Greedy));
    let record = GauntletRecord {
        inputs,
        gauntlet: evaluate(&farm, &agents, &opponents)?,
    };
    write_atomic(&path, serde_json::to_string(&record)?)?;
    Ok(record.gauntlet)
}

/// The row name of the sensor-blind reference controller.
pub const BLIND: &str = "sensor-blind";
/// The column name of clean sensors.
pub const CLEAN: &str = "clean";
/// The column name of the procedural noise (the paper's Table 1).
pub const PROCEDURAL: &str = "procedural";

/// The first two columns of every gauntlet and comparison: clean sensors and the procedural
/// noise.
pub fn fixed_opponents() -> Vec<(String, Opponent)> {
    vec![
        (CLEAN.to_string(), Opponent::Clean),
        (PROCEDURAL.to_string(), Opponent::Procedural),
    ]
}

/// Inflows drawn from the training distribution to choose the sensor-blind plan.
const PLAN_DRAWS: usize = 16;
/// Seed of those draws (fixed: the plan is a property of the farm and the distribution).
const PLAN_SEED: u64 = 0x5EED_B11D;
/// Largest target misalignment the plan search tries (deg).
const PLAN_LIMIT_DEG: f64 = 30.0;

/// The sensor-blind plan of a run's farm, as stored in `DIR/blind_plan.json`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BlindPlan {
    /// Target yaw misalignment per turbine (deg).
    pub targets: Vec<f64>,
    /// Its mean gain over the search inflows.
    pub mean_gain: f64,
    /// The search inflows (ws m/s, wd deg), drawn from `inflow`.
    pub inflows: Vec<(f64, f64)>,
    /// What the plan was chosen for: the farm and the training inflow distribution.
    pub turbine: physics::Turbine,
    /// Turbine positions (x, y) in m.
    pub layout: Vec<(f64, f64)>,
    /// The training distribution's ranges.
    pub inflow: InflowConfig,
    /// The DWM settings the plans were scored with.
    pub dwm: physics::dwm::DwmConfig,
}

/// The sensor-blind reference plan for the run in `dir` (a fixed yaw plan optimised on inflows
/// drawn from the run's training distribution, [`FixedPlan::optimise`]): read from
/// `DIR/blind_plan.json` when it was chosen for the same farm and distribution, else searched
/// (a few seconds for two turbines) and written there.
pub fn blind_plan(dir: &Path, farm: &RunFarm) -> Result<BlindPlan> {
    let env = crate::run_dir::read_run_config(dir)?
        .map(|c| c.env)
        .unwrap_or_default();
    let path = dir.join("blind_plan.json");
    let layout: Vec<(f64, f64)> = farm
        .layout
        .x()
        .iter()
        .copied()
        .zip(farm.layout.y().iter().copied())
        .collect();
    if let Some(p) = read_stored::<BlindPlan>(&path) {
        if p.turbine == farm.turbine
            && p.layout == layout
            && p.inflow == env.inflow
            && p.dwm == env.twin.dwm
        {
            return Ok(p);
        }
    }
    crate::progress::log(format!(
        "sensor-blind plan for {}: searching on {PLAN_DRAWS} training inflows",
        dir.display()
    ));
    let s = FixedPlan::optimise(
        &farm.turbine,
        &farm.layout,
        &env,
        PLAN_DRAWS,
        PLAN_SEED,
        PLAN_LIMIT_DEG,
    )?;
    let plan = BlindPlan {
        targets: s.targets,
        mean_gain: s.mean_gain,
        inflows: s.inflows,
        turbine: farm.turbine.clone(),
        layout,
        inflow: env.inflow,
        dwm: env.twin.dwm,
    };
    if dir.is_dir() {
        crate::run_dir::write_atomic(&path, serde_json::to_string_pretty(&plan)?)?;
    }
    Ok(plan)
}

/// The truth's best fixed plan at each standard inflow and its clean episode gain there, as
/// stored in `DIR/inflow_plans.json`. No deployable controller (it knows the true inflow); the
/// reference for the clean ceiling from the DWM itself, beside the compared controllers' clean
/// gains (the ceiling is the best clean gain found: the expert's, a network's or this).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InflowPlans {
    /// Per standard inflow, the plan's target yaw misalignment per turbine (deg).
    pub targets: Vec<Vec<f64>>,
    /// Per standard inflow, its clean episode gain G.
    pub gains: Vec<f64>,
    /// The mean of `gains`, which the clean ceiling compares with the rows' clean gains.
    pub mean_gain: f64,
    /// [`inputs_hash`] of the farm and game, and the standard inflows.
    pub inputs: String,
}

/// Bumped when the inflow plans' search or scoring changes, so stored ones are made again.
const INFLOW_PLANS_VERSION: u32 = 1;

/// The name of the inflow plans in the bounds' lines and figures.
pub const INFLOW_PLAN: &str = "the DWM's plan per inflow";

/// The [`InflowPlans`] of the run in `dir`: at each standard inflow, the coordinate search of
/// the sensor-blind plan ([`FixedPlan::search`], over the turbines steerable in the wind frame
/// of that direction) scored by the plan's clean episode gain there, exactly as the comparison
/// plays its clean column (in turbulence, that inflow's realisation: a steady-state score
/// there would be one noisy instant). Reused from `DIR/inflow_plans.json` while the farm and
/// game are the same.
pub fn inflow_plans(dir: &Path, farm: &RunFarm) -> Result<InflowPlans> {
    let path = dir.join("inflow_plans.json");
    let inputs = inputs_hash(
        &format!("inflow-plans-{INFLOW_PLANS_VERSION}"),
        farm,
        &[],
        &[],
        &format!("{STANDARD_INFLOWS:?}|{PLAN_LIMIT_DEG}"),
    );
    if let Some(p) = read_stored::<InflowPlans>(&path) {
        if p.inputs == inputs {
            return Ok(p);
        }
    }
    crate::progress::log(format!(
        "the DWM's plan per inflow for {}: searching at the {} standard inflows",
        dir.display(),
        STANDARD_INFLOWS.len()
    ));
    let found = (0..STANDARD_INFLOWS.len())
        .into_par_iter()
        .map(|k| {
            let steerable = FixedPlan::steerable(&farm.layout, STANDARD_INFLOWS[k].1);
            let (targets, gain, _) =
                FixedPlan::search(farm.layout.len(), &steerable, PLAN_LIMIT_DEG, |plan| {
                    episode_gain(farm, &Agent::Blind(plan.to_vec()), &Opponent::Clean, k)
                })?;
            Ok((targets, gain))
        })
        .collect::<Result<Vec<_>>>()?;
    let (targets, gains): (Vec<_>, Vec<_>) = found.into_iter().unzip();
    let plans = InflowPlans {
        mean_gain: gains.iter().sum::<f64>() / gains.len() as f64,
        targets,
        gains,
        inputs,
    };
    if dir.is_dir() {
        write_atomic(&path, serde_json::to_string_pretty(&plans)?)?;
    }
    Ok(plans)
}

/// Models by name (`P3`, `A3`) and file stem.
pub type NamedModels = Vec<(String, PathBuf)>;

/// Each model's (name, weights hash), in order: what a stored evaluation of them is keyed by.
pub fn weight_hashes<'a>(
    models: impl IntoIterator<Item = &'a (String, PathBuf)>,
) -> Result<Vec<(String, String)>> {
    models
        .into_iter()
        .map(|(name, stem)| {
            Ok((
                name.clone(),
                file_hash(&stem.with_extension("safetensors"))?,
            ))
        })
        .collect()
}

/// A run's trained models in gauntlet order, as (name, file stem): the protagonists
/// `P0, P1, …` (up to the first missing one) and the adversaries `A<n>` beside them; an error
/// naming the directory when it holds none. The gauntlet's rows and columns besides these are
/// PyWake and Greedy, clean and procedural.
pub fn run_models(dir: &Path) -> Result<(NamedModels, NamedModels)> {
    let (mut protagonists, mut adversaries) = (vec![], vec![]);
    for n in 0.. {
        let p = model_stem(dir, ModelId::P(n));
        if !p.with_extension("json").is_file() {
            break;
        }
        protagonists.push((format!("P{n}"), p));
        let a = model_stem(dir, ModelId::A(n));
        if a.with_extension("json").is_file() {
            adversaries.push((format!("A{n}"), a));
        }
    }
    anyhow::ensure!(
        !protagonists.is_empty(),
        "{} holds no trained models (expected {}): run `windarena train --out {}` first",
        dir.display(),
        model_stem(dir, ModelId::P(0))
            .with_extension("json")
            .display(),
        dir.display()
    );
    Ok((protagonists, adversaries))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_standard_episode_is_the_runs_game_at_that_inflow_with_its_seeds() {
        let mut farm = RunFarm::default();
        farm.env.proprioception = true;
        let c = standard_episode_config(&farm, 2, 1).unwrap();
        assert_eq!(
            c.inflow,
            InflowConfig::fixed(STANDARD_INFLOWS[2].0, STANDARD_INFLOWS[2].1)
        );
        assert_eq!((c.inflow_seed, c.seed), (Some(2), 7));
        assert!(c.proprioception);
        let e = standard_episode_config(&farm, 5, 0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("standard inflow 5"), "{e}");
    }

    #[test]
    fn procedural_draw_zero_is_the_gauntlets_cell_and_the_blind_plan_reads_no_draw() {
        let farm = RunFarm::default();
        let agents = [
            ("PyWake".to_string(), Agent::PyWake),
            ("blind".to_string(), Agent::Blind(vec![22.0, 0.0])),
            ("Greedy".to_string(), Agent::Greedy),
        ];
        let draws = procedural_draws(&farm, &agents, 2).unwrap();
        let opponents = [(PROCEDURAL.to_string(), Opponent::Procedural)];
        let g = evaluate(&farm, &agents, &opponents).unwrap();
        for (r, d) in draws.iter().enumerate() {
            assert_eq!(d.len(), 2);
            assert_eq!(d[0].to_bits(), g.mean(r, 0).to_bits(), "row {r}");
        }
        // The expert reads its sensors, so another draw moves it; the plan and Greedy do not.
        assert_ne!(draws[0][0], draws[0][1]);
        assert_eq!(draws[1][0].to_bits(), draws[1][1].to_bits());
        assert_eq!(draws[2], vec![0.0, 0.0]);
    }
}
