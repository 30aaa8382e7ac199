//! The gauntlet (docs/decisions.md#evaluation): every protagonist of a run, plus the PyWake expert,
//! the sensor-blind plan and Greedy, against every environment of the run (clean, procedural, each adversary), on the
//! five standard inflows (or, for a run trained in a turning wind, the 25 cases of the held-out
//! turning set: [`evaluation_cases`]), 200 agent steps, deterministic actions. A cell is the mean
//! and standard error (ddof 1) of the power gain G over the cases.

use crate::csv_table::CsvTable;
use crate::frozen::{load, Frozen};
use crate::run_dir::{
    file_hash, inputs_hash, model_stem, read_stored, run_farm, write_atomic, ModelId, RunFarm,
};
use anyhow::Result;
use env::{
    constant_evaluation_set, run_expert, run_policy, turning_evaluation_set, AgainstAdversary,
    AttackKind, Clean, EnvConfig, Environment, FarmEnv, FixedPlan, Greedy, InflowConfig,
    Procedural, PyWakeExpert, ScriptedAttack, TrackingOracle, TurningCase, WdSchedule,
    WhiteBoxAttack, WhiteBoxKind, STANDARD_INFLOWS,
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
    /// The tracking oracle (reads the true wind direction; a bound, see [`tracking_oracle`]).
    Oracle(Box<TrackingOracle>),
    /// A controller from outside windarena (a Python callable, `windarena.audit`).
    External(External),
}

/// An [`External`]'s first failure so far.
pub type ExternalErrors = dyn Fn() -> Option<String> + Send + Sync;

/// A deterministic controller from outside windarena, observations → actions, callable from
/// any thread (the Python bindings' callables). It acts for many observations in one call
/// ([`gym::BatchActor`]): a best response trains against it with one call per vector step for
/// all the copies whose protagonist acts (`env::FrozenProtagonist::Batched`); an evaluation
/// episode calls it for its one observation per step. `errors` reports the first failure of a
/// call (a wrong shape, a non-finite action, an exception), after which the calls write zeros:
/// the audit checks it before writing a card.
#[derive(Clone)]
pub struct External {
    /// Its name on the card and in the files.
    pub name: String,
    /// Write the actions for a batch of observations, one row each.
    pub act: std::sync::Arc<dyn gym::BatchActor>,
    /// The first failure of a call so far, if any.
    pub errors: std::sync::Arc<ExternalErrors>,
    /// What tells this controller from any other (its process and the moment it was made):
    /// nothing identifies a callable's behaviour, so nothing stored is ever taken for it.
    pub key: String,
}

impl External {
    /// `name`, acting by `act(n, observations [n, d], actions [n, k])`, its failures reported
    /// by `errors`.
    pub fn new(
        name: impl Into<String>,
        act: impl Fn(usize, &[f32], &mut [f32]) + Send + Sync + 'static,
        errors: impl Fn() -> Option<String> + Send + Sync + 'static,
    ) -> Self {
        Self {
            name: name.into(),
            act: std::sync::Arc::new(act),
            errors: std::sync::Arc::new(errors),
            key: format!("{} {:?}", std::process::id(), std::time::SystemTime::now()),
        }
    }
}

impl std::fmt::Debug for External {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "External({})", self.name)
    }
}

impl PartialEq for External {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.act, &other.act)
    }
}

/// One observation at a time, as an evaluation episode plays it.
impl env::Policy for External {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        self.act.act_batch(1, obs, action)
    }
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
    /// A white-box attack on the protagonist's own network ([`env::white_box`]); not
    /// applicable to a controller without one (its cell is NaN).
    WhiteBox(WhiteBoxKind),
}

/// The matrix: rows are protagonists, columns environments.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Gauntlet {
    /// Row names (P0 …, PyWake, Greedy).
    pub rows: Vec<String>,
    /// Column names (clean, procedural, A0 …).
    pub cols: Vec<String>,
    /// Per cell the gains, one per evaluation case ([`evaluation_cases`]).
    #[serde(deserialize_with = "nan_from_null")]
    pub gains: Vec<Vec<Vec<f64>>>,
    /// The per-case gain columns of its CSV ([`case_columns`]); left out of the stored
    /// record for the five standard inflows, as before the turning set existed.
    #[serde(
        default = "standard_case_columns",
        skip_serializing_if = "is_standard_case_columns"
    )]
    pub case_columns: Vec<String>,
}

/// JSON has no NaN, and serde_json writes one as `null` (the white-box cells of a row without
/// a network): read `null` back as NaN, so that a stored table round-trips.
fn nan_from_null<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Vec<Vec<Vec<f64>>>, D::Error> {
    let cells: Vec<Vec<Vec<Option<f64>>>> = serde::Deserialize::deserialize(d)?;
    Ok(cells
        .into_iter()
        .map(|row| {
            row.into_iter()
                .map(|cell| cell.into_iter().map(|g| g.unwrap_or(f64::NAN)).collect())
                .collect()
        })
        .collect())
}

impl Gauntlet {
    /// Mean gain of a cell over the cases.
    pub fn mean(&self, r: usize, c: usize) -> f64 {
        mean(&self.gains[r][c])
    }
    /// Standard error (ddof 1) of a cell over the cases.
    pub fn se(&self, r: usize, c: usize) -> f64 {
        se(&self.gains[r][c])
    }
    /// Whether its cases are the five standard inflows in a constant wind (not the turning set).
    pub fn is_standard(&self) -> bool {
        is_standard_case_columns(&self.case_columns)
    }
    /// What its cells average over, for titles: "5 inflows" or "25 turning-wind cases".
    pub fn cases_label(&self) -> String {
        label(self.case_columns.len(), !self.is_standard())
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
            .fields(&self.case_columns)
            .end_row();
        for (r, row) in self.rows.iter().enumerate() {
            for (c, col) in self.cols.iter().enumerate() {
                t.field(row)
                    .field(col)
                    .field(self.mean(r, c))
                    .field(self.se(r, c))
                    .fields(&self.gains[r][c])
                    .end_row();
            }
        }
        t.into_string()
    }
}

/// The mean of a cell's per-case gains.
pub fn mean(gains: &[f64]) -> f64 {
    gains.iter().sum::<f64>() / gains.len() as f64
}

/// The standard error (ddof 1) of a cell's per-case gains.
pub fn se(gains: &[f64]) -> f64 {
    let n = gains.len() as f64;
    let m = mean(gains);
    let var = gains.iter().map(|g| (g - m).powi(2)).sum::<f64>() / (n - 1.0);
    (var / n).sqrt()
}

/// The cases every evaluation of `farm` plays (docs/decisions.md#evaluation-in-a-turning-wind):
/// the five standard inflows in a constant wind ([`env::constant_evaluation_set`]), or, for a
/// run that trains in a turning wind (its `inflow.wd_series` is not constant), the held-out
/// turning set ([`env::turning_evaluation_set`], 25 cases, none of which training draws).
pub fn evaluation_cases(farm: &RunFarm) -> Vec<TurningCase> {
    if farm.turning() {
        turning_evaluation_set()
    } else {
        constant_evaluation_set()
    }
}

/// The per-case gain columns of every table of `farm`: `gain_ws6.1_wd267.5`, … (the standard
/// inflows' names since the first gauntlet) in a constant wind, `gain_cross@6.1/267.5`, … in
/// a turning one, in the order of [`evaluation_cases`].
pub fn case_columns(farm: &RunFarm) -> Vec<String> {
    if farm.turning() {
        evaluation_cases(farm)
            .iter()
            .map(|c| format!("gain_{}", c.name))
            .collect()
    } else {
        standard_case_columns()
    }
}

fn standard_case_columns() -> Vec<String> {
    STANDARD_INFLOWS
        .iter()
        .map(|(ws, wd)| format!("gain_ws{ws}_wd{wd}"))
        .collect()
}

fn is_standard_case_columns(c: &[String]) -> bool {
    c == standard_case_columns().as_slice()
}

/// What the stored evaluations of `farm` are keyed by for their cases: the standard inflows'
/// form (as before the turning set, so stored results stay valid), or the turning set's.
pub fn cases_key(farm: &RunFarm) -> String {
    if farm.turning() {
        format!("{:?}", evaluation_cases(farm))
    } else {
        format!("{STANDARD_INFLOWS:?}")
    }
}

/// A word for the cases in titles: "5 inflows" or "25 turning-wind cases".
pub fn cases_label(farm: &RunFarm) -> String {
    label(evaluation_cases(farm).len(), farm.turning())
}

fn label(n: usize, turning: bool) -> String {
    if turning {
        format!("{n} turning-wind cases")
    } else {
        format!("{n} inflows")
    }
}

fn config_for(
    inflow: (f64, f64),
    wd_series: WdSchedule,
    inflow_seed: u64,
    seed: u64,
    farm: &RunFarm,
) -> EnvConfig {
    EnvConfig {
        inflow: InflowConfig {
            wd_series,
            ..InflowConfig::fixed(inflow.0, inflow.1)
        },
        seed,
        inflow_seed: Some(inflow_seed),
        ..farm.env.clone()
    }
}

/// The environment of the gauntlet's episode at evaluation case `k` ([`evaluation_cases`]) in
/// noise draw `j` on `farm` ([`episode_gain_drawn`]): the run's settings at that case's fixed
/// inflow and wind-direction schedule, with the turbulence realisation of its standard inflow
/// and the noise seed `k + n j` (n cases), which is also the seed its episode resets with.
/// An error for `k` past the cases.
pub fn standard_episode_config(farm: &RunFarm, k: usize, j: u64) -> Result<EnvConfig> {
    let mut cases = evaluation_cases(farm);
    let n = cases.len();
    anyhow::ensure!(k < n, "evaluation case {k}: there are {n} (0 to {})", n - 1);
    let case = cases.swap_remove(k);
    Ok(config_for(
        (case.ws, case.wd),
        case.schedule,
        case.inflow as u64,
        k as u64 + n as u64 * j,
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
        Agent::Oracle(o) => run_expert(env, Some(seed), &mut (**o).clone())?,
        Agent::External(x) => run_policy(env, Some(seed), &mut x.clone())?,
    };
    Ok(trace.power_gain())
}

/// G of `agent` against `opponent` at evaluation case `k` on `farm`, under its error bounds and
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
/// (the guard scores controllers on inflows drawn from the training distribution), turning as
/// the run's training wind does, with the turbulence realisation (and random schedule) of
/// `inflow_seed` and the sensor errors of `seed` (the reset seed; [`EnvConfig::inflow_seed`]).
/// Laminar inflow has one realisation, so there only `seed` matters.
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
        config_for(
            inflow,
            farm.env.inflow.wd_series.clone(),
            inflow_seed,
            seed,
            farm,
        ),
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
        Opponent::WhiteBox(kind) => match agent {
            Agent::Net(f) => {
                let attack = WhiteBoxAttack::new(*kind, &cfg.errors, (**f).clone())?;
                play(&mut FarmEnv::new(t, l, cfg, attack)?, farm, agent, seed)
            }
            _ => Ok(f64::NAN),
        },
    }
}

/// The white-box attacks ([`env::white_box`]) as opponents: `mad` and `critic`. Their cells
/// are NaN for a controller without a network (not applicable).
pub fn white_box_attacks() -> Vec<(String, Opponent)> {
    WhiteBoxKind::ALL
        .into_iter()
        .map(|k| (k.name().to_string(), Opponent::WhiteBox(k)))
        .collect()
}

/// The lowest of a row's white-box cells, or NaN where none applies.
pub fn white_box_worst_case(g: &Gauntlet, r: usize) -> f64 {
    (0..g.cols.len())
        .map(|c| g.mean(r, c))
        .filter(|m| !m.is_nan())
        .fold(f64::NAN, f64::min)
}

/// Every scripted attack ([`env::attacks`]) of `farm`'s error bounds as an opponent, the axis
/// crossing about the middle of its training wind directions.
pub fn scripted_attacks(farm: &RunFarm) -> Result<Vec<(String, Opponent)>> {
    let axis = 0.5 * (farm.env.inflow.wd[0] + farm.env.inflow.wd[1]);
    let mut kinds = AttackKind::all(&farm.env.errors, axis)?;
    if farm.turning() {
        kinds.extend(AttackKind::turning(&farm.env.errors)?);
    }
    Ok(kinds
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
/// plays case k with noise seed k + n j in its turbulence ([`episode_gain_drawn`]) and is the
/// mean G over the n cases, so draw 0 is the gauntlet's own procedural cell. All episodes in
/// parallel (the result does not depend on the thread count).
pub fn procedural_draws(
    farm: &RunFarm,
    agents: &[(String, Agent)],
    draws: u64,
) -> Result<Vec<Vec<f64>>> {
    let n = evaluation_cases(farm).len();
    let tasks: Vec<(usize, u64, usize)> = (0..agents.len())
        .flat_map(|r| (0..draws).flat_map(move |j| (0..n).map(move |k| (r, j, k))))
        .collect();
    let gains: Vec<f64> = tasks
        .par_iter()
        .map(|&(r, j, k)| episode_gain_drawn(farm, &agents[r].1, &Opponent::Procedural, k, j))
        .collect::<Result<_>>()?;
    Ok(gains
        .chunks(n * draws as usize)
        .map(|row| row.chunks(n).map(mean).collect())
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
    let mut gains = vec![vec![vec![]; opponents.len()]; agents.len()];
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
        case_columns: case_columns(farm),
    })
}

/// The per-case gains of the given (agent, opponent) cells on `farm`, all cells and cases in
/// parallel (the result does not depend on the thread count).
pub fn evaluate_cells(
    farm: &RunFarm,
    agents: &[(String, Agent)],
    opponents: &[(String, Opponent)],
    cells: &[(usize, usize)],
) -> Result<Vec<Vec<f64>>> {
    let n = evaluation_cases(farm).len();
    let tasks: Vec<(usize, usize)> = (0..cells.len())
        .flat_map(|i| (0..n).map(move |k| (i, k)))
        .collect();
    let results: Vec<Result<f64>> = tasks
        .par_iter()
        .map(|&(i, k)| {
            let (r, c) = cells[i];
            episode_gain(farm, &agents[r].1, &opponents[c].1, k)
        })
        .collect();
    let mut gains = vec![vec![0.0; n]; cells.len()];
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
        &cases_key(&farm),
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

/// The truth's best fixed plan at each evaluation case and its clean episode gain there, as
/// stored in `DIR/inflow_plans.json`. No deployable controller (it knows the true inflow, and
/// in a turning wind how it will turn); the reference for the clean ceiling from the DWM
/// itself, beside the compared controllers' clean gains (the ceiling is the best clean gain
/// found: the expert's, a network's or this).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InflowPlans {
    /// Per evaluation case, the plan's target yaw misalignment per turbine (deg).
    pub targets: Vec<Vec<f64>>,
    /// Per evaluation case, its clean episode gain G.
    pub gains: Vec<f64>,
    /// The mean of `gains`, which the clean ceiling compares with the rows' clean gains.
    pub mean_gain: f64,
    /// [`inputs_hash`] of the farm and game, and the cases ([`cases_key`]).
    pub inputs: String,
}

/// Bumped when the inflow plans' search or scoring changes, so stored ones are made again.
const INFLOW_PLANS_VERSION: u32 = 1;

/// The name of the inflow plans in the bounds' lines and figures.
pub const INFLOW_PLAN: &str = "the DWM's plan per inflow";

/// The [`InflowPlans`] of the run in `dir`: at each evaluation case, the coordinate search of
/// the sensor-blind plan ([`FixedPlan::search`], over the turbines steerable in the wind frame
/// of the direction it starts from) scored by the plan's clean episode gain there, exactly as the comparison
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
        &format!("{}|{PLAN_LIMIT_DEG}", cases_key(farm)),
    );
    if let Some(p) = read_stored::<InflowPlans>(&path) {
        if p.inputs == inputs {
            return Ok(p);
        }
    }
    let cases = evaluation_cases(farm);
    crate::progress::log(format!(
        "the DWM's plan per inflow for {}: searching at the {}",
        dir.display(),
        cases_label(farm)
    ));
    let found = (0..cases.len())
        .into_par_iter()
        .map(|k| {
            let steerable = FixedPlan::steerable(&farm.layout, cases[k].wd);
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

/// The tracking oracle of a run and its clean gain at every evaluation case, as stored in
/// `DIR/tracking_oracle.json`: a bound beside the ceiling, not a row (it reads the true wind).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OracleGains {
    /// Its table of plans by wind direction.
    pub oracle: TrackingOracle,
    /// Per evaluation case, its clean episode gain G.
    pub gains: Vec<f64>,
    /// The mean of `gains`, which the clean ceiling compares with the rows' clean gains.
    pub mean_gain: f64,
    /// [`inputs_hash`] of the farm and game, the cases and the table's grid.
    pub inputs: String,
}

/// The name of the tracking oracle in the bounds' lines.
pub const TRACKING_ORACLE: &str = "the tracking oracle";

/// The table's spacing (deg) and margin beyond the training directions (deg): the turning
/// set reaches 3° beyond the axis and random ramps 10° from the drawn direction.
const ORACLE_STEP_DEG: f64 = 1.0;
const ORACLE_MARGIN_DEG: f64 = 12.0;

/// The tracking oracle of the run in `dir` ([`TrackingOracle`]: the DWM's best steady plan for
/// the true wind direction, every [`ORACLE_STEP_DEG`] over the training directions widened by
/// [`ORACLE_MARGIN_DEG`], at the middle of the training wind speeds) and its clean gain at
/// each evaluation case. Reused from `DIR/tracking_oracle.json` while the farm, game and cases
/// are the same.
pub fn tracking_oracle(dir: &Path, farm: &RunFarm) -> Result<OracleGains> {
    let path = dir.join("tracking_oracle.json");
    let inputs = inputs_hash(
        "tracking-oracle-1",
        farm,
        &[],
        &[],
        &format!(
            "{}|{ORACLE_STEP_DEG}|{ORACLE_MARGIN_DEG}|{PLAN_LIMIT_DEG}",
            cases_key(farm)
        ),
    );
    if let Some(p) = read_stored::<OracleGains>(&path).filter(|p| p.inputs == inputs) {
        return Ok(p);
    }
    crate::progress::log(format!(
        "the tracking oracle for {}: a plan per degree, then the {}",
        dir.display(),
        cases_label(farm)
    ));
    let [wd_lo, wd_hi] = farm.env.inflow.wd;
    let oracle = TrackingOracle::optimise(
        &farm.turbine,
        &farm.layout,
        &farm.env,
        0.5 * (farm.env.inflow.ws[0] + farm.env.inflow.ws[1]),
        [wd_lo - ORACLE_MARGIN_DEG, wd_hi + ORACLE_MARGIN_DEG],
        ORACLE_STEP_DEG,
        PLAN_LIMIT_DEG,
        2.0,
    )?;
    let agent = Agent::Oracle(Box::new(oracle.clone()));
    let gains = (0..evaluation_cases(farm).len())
        .into_par_iter()
        .map(|k| episode_gain(farm, &agent, &Opponent::Clean, k))
        .collect::<Result<Vec<_>>>()?;
    let o = OracleGains {
        oracle,
        mean_gain: mean(&gains),
        gains,
        inputs,
    };
    if dir.is_dir() {
        write_atomic(&path, serde_json::to_string_pretty(&o)?)?;
    }
    Ok(o)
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
        assert!(e.contains("evaluation case 5"), "{e}");
        assert_eq!(case_columns(&farm)[0], "gain_ws6.1_wd267.5");
        assert_eq!(cases_key(&farm), format!("{STANDARD_INFLOWS:?}"));
    }

    #[test]
    fn a_turning_run_plays_the_held_out_set_in_its_inflows_turbulence() {
        let mut farm = RunFarm::default();
        farm.env.inflow.wd_series = WdSchedule::random();
        let set = turning_evaluation_set();
        assert_eq!(evaluation_cases(&farm), set);
        for (k, case) in set.iter().enumerate() {
            let c = standard_episode_config(&farm, k, 2).unwrap();
            assert_eq!(c.inflow.wd_series, case.schedule, "{}", case.name);
            assert_eq!((c.inflow.ws, c.inflow.wd), ([case.ws; 2], [case.wd; 2]));
            assert_eq!(c.inflow_seed, Some(case.inflow as u64));
            assert_eq!(c.seed, k as u64 + 50);
        }
        let cols = case_columns(&farm);
        assert_eq!(cols.len(), 25);
        assert_eq!(cols[1], format!("gain_{}", set[1].name));
        assert_ne!(cases_key(&farm), format!("{STANDARD_INFLOWS:?}"));
    }

    #[test]
    fn a_turning_gauntlet_has_a_gain_per_case_and_the_expert_feels_the_turn() {
        let mut farm = RunFarm::default();
        farm.env.inflow.wd_series = WdSchedule::random();
        let agents = [
            ("PyWake".to_string(), Agent::PyWake),
            ("Greedy".to_string(), Agent::Greedy),
        ];
        let g = evaluate(&farm, &agents, &fixed_opponents()[..1]).unwrap();
        assert_eq!(g.gains[0][0].len(), 25);
        assert_eq!(g.case_columns, case_columns(&farm));
        assert_eq!(g.cases_label(), "25 turning-wind cases");
        assert!(
            g.gains[1][0].iter().all(|&x| x == 0.0),
            "Greedy is the baseline"
        );
        // Each constant case is the constant farm's episode at its inflow, bit for bit.
        let constant =
            evaluate(&RunFarm::default(), &agents[..1], &fixed_opponents()[..1]).unwrap();
        let set = evaluation_cases(&farm);
        let mut k0 = 0;
        for (k, case) in set.iter().enumerate() {
            if case.schedule.is_constant() {
                assert_eq!(
                    g.gains[0][0][k].to_bits(),
                    constant.gains[0][0][case.inflow].to_bits(),
                    "{}",
                    case.name
                );
                k0 = k;
            }
        }
        // The crossing ramp of the last inflow moves the expert's gain.
        assert_ne!(
            g.gains[0][0][k0 + 1],
            g.gains[0][0][k0],
            "{}",
            set[k0 + 1].name
        );
        let csv = g.to_csv();
        assert!(
            csv.lines()
                .next()
                .unwrap()
                .ends_with("gain_real-5@6.9/271.5"),
            "{csv}"
        );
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

    #[test]
    fn the_tracking_oracle_steers_to_the_side_of_the_true_wind_and_beats_holding_a_plan() {
        let dir = std::env::temp_dir().join(format!("windarena-oracle-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut farm = RunFarm::default();
        farm.env.inflow.wd_series = WdSchedule::random();
        let o = tracking_oracle(&dir, &farm).unwrap();
        assert_eq!(o.oracle.wd_deg.first(), Some(&255.0));
        assert_eq!(o.oracle.wd_deg.last(), Some(&285.0));
        // The upstream turbine steers to opposite sides on either side of the row's axis.
        let (below, above) = (o.oracle.plan_at(265.0)[0], o.oracle.plan_at(275.0)[0]);
        assert!(below * above < 0.0, "{below} {above}");
        assert_eq!(o.oracle.plan_at(200.0), o.oracle.plan_at(255.0));
        // Through the crossing ramps it gains more than the sensor-blind plan of the run.
        let plan = blind_plan(&dir, &farm).unwrap().targets;
        let cases = evaluation_cases(&farm);
        let (mut oracle, mut blind) = (0.0, 0.0);
        for (k, c) in cases.iter().enumerate() {
            if c.name.starts_with("cross@") {
                oracle += o.gains[k];
                blind +=
                    episode_gain(&farm, &Agent::Blind(plan.clone()), &Opponent::Clean, k).unwrap();
            }
        }
        assert!(oracle > blind, "oracle {oracle} blind {blind}");
        // Stored and reused.
        assert!(dir.join("tracking_oracle.json").is_file());
        let again = tracking_oracle(&dir, &farm).unwrap();
        assert_eq!(again.inputs, o.inputs);
        assert!((again.mean_gain - o.mean_gain).abs() < 1e-12);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
