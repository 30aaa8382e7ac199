//! The cross-method comparison (docs/decisions.md#selection-for-the-cross-comparison; the paper's
//! §4.2 and Figure 5): per run, the best protagonist (highest mean gain over that run's
//! adversaries) and the most formidable adversary (lowest mean gain over that run's trained
//! protagonists); then those protagonists, the procedurally trained P0 (and SA-PPO's, one per
//! κ: [`p0_rows`]), the PyWake expert and the sensor-blind plan against those adversaries plus
//! clean and procedural (the zoo), and against every scripted attack and the white-box attacks
//! on its network. Each protagonist's worst case in the zoo is its row minimum; its worst case
//! found is the lowest of that, its worst scripted and white-box attacks and its own best
//! response. A run with a guard choice ([`crate::guard`]) adds a last row, `<run> guarded`,
//! playing what the guard deployed.

use crate::exploit::{load_best_responses, BestResponses, ExploitResult, Target};
use crate::frozen::load;
use crate::gauntlet::{
    blind_plan, cases_key, evaluate, fixed_opponents, inflow_plans, procedural_draws, run_gauntlet,
    scripted_attacks, tracking_oracle, weight_hashes, white_box_attacks, white_box_worst_case,
    Agent, Gauntlet, InflowPlans, Opponent, OracleGains, BLIND, INFLOW_PLAN, PROCEDURAL,
    TRACKING_ORACLE,
};
use crate::guard::GuardChoice;
use crate::run_dir::{
    inputs_hash, model_stem, read_stored, run_config, run_farm, write_atomic, Method, ModelId,
};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// What one run contributes.
#[derive(Debug, Clone)]
pub struct Selection {
    /// Run name (its directory's name).
    pub run: String,
    /// Run directory.
    pub dir: PathBuf,
    /// Index n of the best protagonist P_n.
    pub best_protagonist: usize,
    /// Its mean gain over the run's adversaries.
    pub best_mean: f64,
    /// Index n of the most formidable adversary A_n.
    pub formidable_adversary: usize,
    /// The mean gain of the run's protagonists against it.
    pub formidable_mean: f64,
}

/// Pick the best protagonist and the most formidable adversary of a run from its gauntlet.
pub fn select(run: &str, dir: &Path, g: &Gauntlet) -> Result<Selection> {
    // Trained models are named P<n> / A<n>; the experts and the fixed environments are not.
    let prot: Vec<usize> = (0..g.rows.len())
        .filter(|&r| ModelId::is_protagonist(&g.rows[r]))
        .collect();
    let adv: Vec<usize> = (0..g.cols.len())
        .filter(|&c| ModelId::is_adversary(&g.cols[c]))
        .collect();
    anyhow::ensure!(
        !prot.is_empty() && !adv.is_empty(),
        "{}: its gauntlet has no trained protagonist or adversary",
        dir.display()
    );
    let mean_over =
        |r: usize, cs: &[usize]| cs.iter().map(|&c| g.mean(r, c)).sum::<f64>() / cs.len() as f64;
    let col_mean = |c: usize| prot.iter().map(|&r| g.mean(r, c)).sum::<f64>() / prot.len() as f64;
    let index = |name: &str| -> Result<usize> {
        ModelId::parse(name)
            .map(ModelId::generation)
            .with_context(|| format!("unexpected model name {name}"))
    };
    let (br, bm) =
        prot.iter()
            .map(|&r| (r, mean_over(r, &adv)))
            .fold(
                (prot[0], f64::NEG_INFINITY),
                |a, b| if b.1 > a.1 { b } else { a },
            );
    let (fc, fm) = adv
        .iter()
        .map(|&c| (c, col_mean(c)))
        .fold(
            (adv[0], f64::INFINITY),
            |a, b| if b.1 < a.1 { b } else { a },
        );
    Ok(Selection {
        run: run.to_string(),
        dir: dir.to_path_buf(),
        best_protagonist: index(&g.rows[br])?,
        best_mean: bm,
        formidable_adversary: index(&g.cols[fc])?,
        formidable_mean: fm,
    })
}

/// The comparison of several runs: the selections and the cross matrix.
pub struct Comparison {
    /// One per run, in the order given.
    pub selections: Vec<Selection>,
    /// Rows: each run's best protagonist, the P0 rows ([`p0_rows`]), PyWake, the sensor-blind
    /// plan. Columns: clean, procedural, each run's most formidable adversary.
    pub matrix: Gauntlet,
    /// The same rows against every scripted attack ([`env::attacks`]).
    pub attacks: Gauntlet,
    /// The same rows against the white-box attacks on their own networks
    /// ([`env::white_box`]; NaN for a row without one).
    pub white_box: Gauntlet,
    /// Per row of `matrix`, the best-response adversaries trained against that protagonist
    /// (`windarena exploit`, or `paper`) that are stored, one per replicate.
    pub best_responses: Vec<BestResponses>,
    /// The sensor-blind plan of the row of that name.
    pub blind_plan: Option<Vec<f64>>,
    /// The truth's best fixed plan at each standard inflow, a reference for the clean ceiling
    /// that is not a row (it knows the inflow).
    pub inflow_plans: Option<InflowPlans>,
    /// In a turning wind, the tracking oracle's clean gains ([`crate::gauntlet::tracking_oracle`]),
    /// a reference for the clean ceiling that is not a row (it reads the true wind).
    pub tracking_oracle: Option<OracleGains>,
    /// Per row of `matrix`, its gain against the procedural model for each of
    /// [`PROCEDURAL_DRAWS`] noise draws (draw 0 is the matrix's procedural cell).
    pub procedural: Vec<Vec<f64>>,
    /// The P0 rows, after the runs' selected protagonists: (row, index of the run in
    /// `selections` whose P0 it plays), as [`p0_rows`] chooses them.
    pub p0s: Vec<(usize, usize)>,
    /// The guarded rows, after the sensor-blind plan: (row, index of its run in `selections`,
    /// the run's guard choice), one per run with a `guard.json` ([`crate::guard`]).
    pub guards: Vec<(usize, usize, GuardChoice)>,
}

/// Noise draws of the procedural model per protagonist in the worst case found. The
/// procedural column of a gauntlet (the paper's) is one draw per inflow; its biases, up to the
/// full bounds from step 0, make that one draw a lottery for a controller that commits to
/// its first readings (docs/results.md#the-robust-observation-over-five-seeds), so the worst case
/// found takes the procedural model at its expected gain.
pub const PROCEDURAL_DRAWS: u64 = 20;

/// The row minimum of the means of `g`.
fn row_min(g: &Gauntlet, r: usize) -> f64 {
    (0..g.cols.len())
        .map(|c| g.mean(r, c))
        .fold(f64::INFINITY, f64::min)
}

impl Comparison {
    /// Worst case among the scripted attacks of row `r`.
    pub fn scripted_worst_case(&self, r: usize) -> f64 {
        row_min(&self.attacks, r)
    }

    /// Row `r`'s expected gain against the procedural model: the mean over its
    /// [`PROCEDURAL_DRAWS`] draws, taken about the first draw so that equal draws (a controller
    /// that reads no sensor) give exactly that draw.
    pub fn procedural_expected(&self, r: usize) -> f64 {
        crate::gauntlet::mean_about_first(&self.procedural[r])
    }

    /// Worst case among the white-box attacks of row `r` (NaN for a controller without a
    /// network: not applicable).
    pub fn white_box_worst_case(&self, r: usize) -> f64 {
        white_box_worst_case(&self.white_box, r)
    }

    /// Worst case found (WCF) of row `r`: the minimum over clean, the procedural model (its
    /// expected gain), the zoo's adversaries, the scripted attacks, the white-box attacks
    /// (where they apply) and its own best response (where one is stored).
    pub fn worst_case_found(&self, r: usize) -> f64 {
        self.worst_case_found_without_white_box(r)
            .min(self.white_box_worst_case(r))
    }

    /// [`Comparison::worst_case_found`] without the white-box attacks: what they add is the
    /// difference.
    pub fn worst_case_found_without_white_box(&self, r: usize) -> f64 {
        let zoo = (0..self.matrix.cols.len())
            .filter(|&c| self.matrix.cols[c] != PROCEDURAL)
            .map(|c| (self.matrix.mean(r, c), ""));
        lowest(
            zoo.chain([
                (self.procedural_expected(r), ""),
                (self.scripted_worst_case(r), ""),
            ])
            .chain(self.best_response(r).map(|b| (b.mean_gain, ""))),
        )
        .0
    }

    /// The game's floor: the sensor-blind plan's gain, which no sensor error changes.
    pub fn floor(&self) -> f64 {
        let r = self.blind_row();
        self.matrix.mean(r, 0)
    }

    /// The clean ceiling: the best clean gain found, of any controller in the comparison, of
    /// the DWM's plan per inflow or (in a turning wind) of the tracking oracle, and whose.
    pub fn ceiling(&self) -> (f64, &str) {
        ceiling_of(
            (0..self.matrix.rows.len())
                .map(|r| (self.matrix.mean(r, 0), self.matrix.rows[r].as_str())),
            self.inflow_plans.as_ref().map(|p| p.mean_gain),
            self.tracking_oracle.as_ref().map(|p| p.mean_gain),
        )
    }

    /// The row of the sensor-blind plan.
    pub fn blind_row(&self) -> usize {
        self.matrix
            .rows
            .iter()
            .position(|r| r == BLIND)
            .expect("the comparison has the sensor-blind row")
    }

    /// Worst case in the zoo: the row minimum over all environments of row `r`.
    pub fn worst_case(&self, r: usize) -> f64 {
        (0..self.matrix.cols.len())
            .map(|c| self.matrix.mean(r, c))
            .fold(f64::INFINITY, f64::min)
    }

    /// The protagonists a best response is trained against: (row, run directory, target) for
    /// each run's best protagonist and for P0, then the PyWake expert and the sensor-blind plan
    /// (both stored with the first run, whose farm every run of the comparison shares).
    pub fn exploit_targets(&self) -> Vec<(usize, PathBuf, Target)> {
        let mut t: Vec<_> = self
            .selections
            .iter()
            .enumerate()
            .map(|(r, s)| (r, s.dir.clone(), Target::Net(s.best_protagonist)))
            .collect();
        let first = self.selections[0].dir.clone();
        for &(r, s) in &self.p0s {
            t.push((r, self.selections[s].dir.clone(), Target::Net(0)));
        }
        if let Some(r) = self.matrix.rows.iter().position(|r| r == "PyWake") {
            t.push((r, first.clone(), Target::PyWake));
        }
        if let Some(plan) = &self.blind_plan {
            t.push((self.blind_row(), first.clone(), Target::Blind(plan.clone())));
        }
        for (r, s, g) in &self.guards {
            let dir = match g.target() {
                Target::Net(_) => self.selections[*s].dir.clone(),
                _ => first.clone(),
            };
            t.push((*r, dir, g.target()));
        }
        t
    }

    /// Row `r`'s best response: the strongest of its replicates (`None` without one).
    pub fn best_response(&self, r: usize) -> Option<&ExploitResult> {
        self.best_responses[r].strongest()
    }

    /// The best-response gain of row `r` (NaN without one).
    pub fn best_response_gain(&self, r: usize) -> f64 {
        self.best_response(r).map_or(f64::NAN, |b| b.mean_gain)
    }
}

/// Compare the runs in `dirs` (each a `windarena train` directory; its gauntlet is computed,
/// or reused while its inputs match, and written to its `gauntlet.csv`). With `store` (the
/// comparison's output directory) the evaluated tables are kept in its [`EVALUATION_FILE`]
/// and reused while their inputs match.
pub fn compare(dirs: &[PathBuf], store: Option<&Path>) -> Result<Comparison> {
    anyhow::ensure!(!dirs.is_empty(), "give at least one run directory");
    // A stale guard choice is refused before any gauntlet is played.
    let guards = dirs
        .iter()
        .map(|d| crate::guard::read(d))
        .collect::<Result<Vec<_>>>()?;
    let mut runs = vec![];
    for dir in dirs {
        let g = run_gauntlet(dir)?;
        std::fs::write(dir.join("gauntlet.csv"), g.to_csv())?;
        runs.push((dir.clone(), g));
    }
    compare_with_guards(&runs, guards, store)
}

/// [`compare`] for runs whose gauntlets are already computed.
pub fn compare_gauntlets(runs: &[(PathBuf, Gauntlet)], store: Option<&Path>) -> Result<Comparison> {
    let guards = runs
        .iter()
        .map(|(d, _)| crate::guard::read(d))
        .collect::<Result<Vec<_>>>()?;
    compare_with_guards(runs, guards, store)
}

/// The comparison's evaluated tables in its output directory, reused while their inputs match
/// (a resumed `paper` reports its finished replicates again without playing their episodes).
pub const EVALUATION_FILE: &str = "evaluation.json";
/// The comparison's evaluation version, part of its record's inputs hash: raise it when the
/// rows, the opponents, the scripted or white-box attacks or the procedural draws change what
/// they compute.
const EVALUATION_VERSION: u32 = 1;

/// What [`EVALUATION_FILE`] holds: the hash of its inputs and the tables the episodes gave.
#[derive(serde::Serialize, serde::Deserialize)]
struct EvaluationRecord {
    inputs: String,
    matrix: Gauntlet,
    attacks: Gauntlet,
    white_box: Gauntlet,
    procedural: Vec<Vec<f64>>,
}

/// The name of a run's rows in a comparison, its tables and figures: its directory's name
/// (the method, `+sa-ppo` or `+gru` for its variants, as `RunConfig::run_name` names it).
pub fn row_name(dir: &Path) -> String {
    dir.file_name().map_or_else(
        || dir.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// The comparison of `runs` with each run's guard choice (`guards[i]` of `runs[i]`).
fn compare_with_guards(
    runs: &[(PathBuf, Gauntlet)],
    guards: Vec<Option<GuardChoice>>,
    store: Option<&Path>,
) -> Result<Comparison> {
    anyhow::ensure!(!runs.is_empty(), "give at least one run directory");
    let mut selections = vec![];
    for (dir, g) in runs {
        let run = row_name(dir);
        // Rows are named by their run's directory: two of one name could not be told apart.
        if let Some(twin) = selections.iter().find(|s: &&Selection| s.run == run) {
            anyhow::bail!(
                "{} and {} are both named {run}: a comparison's rows are named by their run's directory, so give runs distinct names",
                twin.dir.display(),
                dir.display()
            );
        }
        selections.push(select(&run, dir, g)?);
    }
    let farm = run_farm(&runs[0].0)?;
    for (dir, _) in &runs[1..] {
        anyhow::ensure!(
            run_farm(dir)? == farm,
            "{} and {} were trained in different games (layout, turbine, error bounds, threat model or observation); compare runs of one",
            runs[0].0.display(),
            dir.display()
        );
    }
    let mut agents = vec![];
    // For the stored evaluation's inputs hash: (row or column, model stem) of every network
    // played, and (row, choice) of every guarded row.
    let mut nets: Vec<(String, PathBuf)> = vec![];
    let mut choices: Vec<(String, String)> = vec![];
    for s in &selections {
        let stem = model_stem(&s.dir, ModelId::P(s.best_protagonist));
        let label = format!("{} P{}", s.run, s.best_protagonist);
        agents.push((label.clone(), Agent::Net(Box::new(load(&stem)?))));
        nets.push((label, stem));
    }
    let p0s = p0_rows(&selections)?;
    for (label, s) in &p0s {
        let stem = model_stem(&selections[*s].dir, ModelId::P(0));
        agents.push((label.clone(), Agent::Net(Box::new(load(&stem)?))));
        nets.push((label.clone(), stem));
    }
    let p0s = p0s
        .into_iter()
        .enumerate()
        .map(|(i, (_, s))| (selections.len() + i, s))
        .collect();
    agents.push(("PyWake".to_string(), Agent::PyWake));
    let plan = blind_plan(&selections[0].dir, &farm)?;
    let inflow_plans = Some(inflow_plans(&selections[0].dir, &farm)?);
    let tracking_oracle = if farm.turning() {
        Some(tracking_oracle(&selections[0].dir, &farm)?)
    } else {
        None
    };
    agents.push((BLIND.to_string(), Agent::Blind(plan.targets.clone())));
    let mut guarded = vec![];
    for (i, (s, g)) in selections.iter().zip(guards).enumerate() {
        if let Some(g) = g {
            let label = format!("{} guarded", s.run);
            if let Target::Net(n) = g.target() {
                nets.push((label.clone(), model_stem(&s.dir, ModelId::P(n))));
            }
            choices.push((label.clone(), format!("{g:?}")));
            agents.push((label, g.agent(&s.dir)?));
            guarded.push((agents.len() - 1, i, g));
        }
    }
    let mut opponents = fixed_opponents();
    for s in &selections {
        let stem = model_stem(&s.dir, ModelId::A(s.formidable_adversary));
        let label = format!("{} A{}", s.run, s.formidable_adversary);
        opponents.push((label.clone(), Opponent::Adversary(Box::new(load(&stem)?))));
        nets.push((label, stem));
    }
    let mut identities = weight_hashes(&nets)?;
    identities.extend(choices);
    let inputs = inputs_hash(
        &format!("compare v{EVALUATION_VERSION}"),
        &farm,
        &plan.targets,
        &identities,
        &format!("{}|{PROCEDURAL_DRAWS}", cases_key(&farm)),
    );
    let path = store.map(|d| d.join(EVALUATION_FILE));
    let stored = path
        .as_deref()
        .and_then(read_stored::<EvaluationRecord>)
        .filter(|r| r.inputs == inputs);
    let record = match (stored, &path) {
        (Some(r), Some(p)) => {
            crate::progress::log(format!(
                "evaluation of the comparison: reused ({})",
                p.display()
            ));
            r
        }
        _ => {
            let record = EvaluationRecord {
                matrix: evaluate(&farm, &agents, &opponents)?,
                attacks: evaluate(&farm, &agents, &scripted_attacks(&farm)?)?,
                white_box: evaluate(&farm, &agents, &white_box_attacks())?,
                procedural: procedural_draws(&farm, &agents, PROCEDURAL_DRAWS)?,
                inputs,
            };
            if let Some(p) = &path {
                write_atomic(p, serde_json::to_string(&record)?)?;
            }
            record
        }
    };
    let EvaluationRecord {
        matrix,
        attacks,
        white_box,
        procedural,
        ..
    } = record;
    let mut c = Comparison {
        procedural,
        best_responses: vec![BestResponses(vec![]); matrix.rows.len()],
        matrix,
        attacks,
        white_box,
        selections,
        blind_plan: Some(plan.targets),
        inflow_plans,
        tracking_oracle,
        p0s,
        guards: guarded,
    };
    for (r, dir, target) in c.exploit_targets() {
        c.best_responses[r] = load_best_responses(&dir, &target);
    }
    Ok(c)
}

/// The name of the P0 row trained with the procedural noise alone and no regulariser.
pub const PROCEDURAL_P0: &str = "procedural P0";

/// The P0 rows of a comparison of `selections`, as (label, index of the run whose P0 it is).
/// P0 of every method but Self-Play is trained against the procedural noise alone, so runs of
/// one SA-PPO κ and one actor (feed-forward or recurrent) share it: one row per (κ, recurrent)
/// among those runs, from the first run with it, in the order they come. κ = 0 feed-forward is
/// [`PROCEDURAL_P0`]; a κ > 0 is SA-PPO the baseline, `SA-PPO P0` (`SA-PPO κ=K P0` when the
/// runs hold several); a recurrent P0 is `GRU P0` (`GRU SA-PPO P0` with a κ, were both ever
/// allowed together). A comparison of Self-Play runs alone (whose P0 learns against A0) shows
/// the first run's P0 under its run's name.
pub fn p0_rows(selections: &[Selection]) -> Result<Vec<(String, usize)>> {
    let mut keys: Vec<((f32, bool), usize)> = vec![];
    for (i, s) in selections.iter().enumerate() {
        let c = run_config(&s.dir)?;
        let key = (c.sa_ppo_kappa, c.recurrent.is_some());
        if c.method != Method::SelfPlay && !keys.iter().any(|k| k.0 == key) {
            keys.push((key, i));
        }
    }
    if keys.is_empty() {
        return Ok(vec![(format!("{} P0", selections[0].run), 0)]);
    }
    let mut kappas: Vec<f32> = keys.iter().map(|k| k.0 .0).filter(|&k| k > 0.0).collect();
    kappas.sort_by(f32::total_cmp);
    kappas.dedup();
    let several = kappas.len() > 1;
    Ok(keys
        .into_iter()
        .map(|((kappa, recurrent), i)| {
            let sa_ppo = if kappa == 0.0 {
                None
            } else if several {
                Some(format!("SA-PPO κ={kappa}"))
            } else {
                Some("SA-PPO".to_string())
            };
            let label = match (recurrent, sa_ppo) {
                (false, None) => PROCEDURAL_P0.to_string(),
                (false, Some(s)) => format!("{s} P0"),
                (true, None) => "GRU P0".to_string(),
                (true, Some(s)) => format!("GRU {s} P0"),
            };
            (label, i)
        })
        .collect())
}

/// The lowest of named gains, and whose (the first of equals): a worst case found is the
/// lowest over clean, the procedural expectation, the zoo, the scripted attacks and the best
/// responses ([`Comparison::worst_case_found`], the audit's card).
pub fn lowest<T: Default>(gains: impl IntoIterator<Item = (f64, T)>) -> (f64, T) {
    gains.into_iter().fold(
        (f64::INFINITY, T::default()),
        |a, b| if b.0 < a.0 { b } else { a },
    )
}

/// The clean ceiling: the highest of the controllers' clean gains, the DWM's plan per inflow
/// and, in a turning wind, the tracking oracle, and whose (the first of equals)
/// ([`Comparison::ceiling`], the audit's card).
pub fn ceiling_of<'a>(
    clean: impl IntoIterator<Item = (f64, &'a str)>,
    inflow_plan: Option<f64>,
    tracking_oracle: Option<f64>,
) -> (f64, &'a str) {
    clean
        .into_iter()
        .chain(inflow_plan.map(|g| (g, INFLOW_PLAN)))
        .chain(tracking_oracle.map(|g| (g, TRACKING_ORACLE)))
        .fold(
            (f64::NEG_INFINITY, ""),
            |a, b| if b.0 > a.0 { b } else { a },
        )
}

/// The paper's Figure 6: the procedurally trained P0 and the most robust protagonist (highest
/// worst case found among the methods' best), each under the most formidable adversary of the
/// comparison (lowest mean over the protagonists), at the standard inflow (6.5 m/s, 270°), or
/// in a turning wind on the ramp that carries the first inflow across the axis.
/// Writes `behaviour_procedural.png` and `behaviour_robust.png` into `out`.
pub fn draw_behaviour(c: &Comparison, out: &Path) -> Result<()> {
    use env::{run_policy, AgainstAdversary, EnvConfig, InflowConfig, STANDARD_INFLOWS};
    let g = &c.matrix;
    let farm = run_farm(&c.selections[0].dir)?;
    let k = c.selections.len();
    // The first P0 row: the procedural one when the comparison has it.
    let (p0_row, p0_run) = c.p0s[0];
    let robust = (0..k)
        .max_by(|&a, &b| c.worst_case_found(a).total_cmp(&c.worst_case_found(b)))
        .expect("at least one run");
    let adv_col = (2..g.cols.len())
        .min_by(|&a, &b| {
            let m = |col: usize| {
                (0..k)
                    .chain(c.p0s.iter().map(|p| p.0))
                    .map(|r| g.mean(r, col))
                    .sum::<f64>()
            };
            m(a).total_cmp(&m(b))
        })
        .expect("at least one adversary");
    let sel_adv = &c.selections[adv_col - 2];
    let adversary = load(&model_stem(
        &sel_adv.dir,
        ModelId::A(sel_adv.formidable_adversary),
    ))?;
    let (ws, wd) = STANDARD_INFLOWS[2];
    let players = [
        (
            "procedural",
            p0_row,
            model_stem(&c.selections[p0_run].dir, ModelId::P(0)),
        ),
        (
            "robust",
            robust,
            model_stem(
                &c.selections[robust].dir,
                ModelId::P(c.selections[robust].best_protagonist),
            ),
        ),
    ];
    // In a turning wind, the ramp that carries the first inflow across the axis.
    let turning = farm.turning().then(|| {
        crate::gauntlet::evaluation_cases(&farm)
            .iter()
            .position(|c| c.inflow == 0 && c.name.starts_with("cross@"))
            .expect("the turning set has a crossing ramp at every inflow")
    });
    let (ws, wd, case) = match turning {
        Some(k) => {
            let c = &crate::gauntlet::evaluation_cases(&farm)[k];
            (c.ws, c.wd, format!(" ({})", c.name))
        }
        None => (ws, wd, String::new()),
    };
    for (tag, row, stem) in players {
        let cfg = match turning {
            Some(k) => crate::gauntlet::standard_episode_config(&farm, k, 0)?,
            None => EnvConfig {
                inflow: InflowConfig::fixed(ws, wd),
                seed: 2,
                ..farm.env.clone()
            },
        };
        let seed = cfg.seed;
        let errors = cfg.errors.clone();
        let mut env = AgainstAdversary::new(
            farm.turbine.clone(),
            farm.layout.clone(),
            cfg,
            adversary.clone(),
        )?;
        let trace = run_policy(&mut env, Some(seed), &mut load(&stem)?)?;
        let title = format!(
            "{} under {}: ws {ws} m/s, wd {wd}°{case}, power gain {:+.1} %",
            g.rows[row],
            g.cols[adv_col],
            100.0 * trace.power_gain()
        );
        figures::timeseries::draw_episode(
            &trace,
            Some(&errors),
            &title,
            &out.join(format!("behaviour_{tag}.png")),
        )?;
    }
    Ok(())
}
