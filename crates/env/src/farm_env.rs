//! The farm-control environment with Gymnasium semantics
//! (docs/decisions.md#the-defaults-the-paper-as-intended: "time and yaw rate", "warm-up",
//! "episode length", "observation", "reward"; STYLE: Gymnasium's nouns).
//!
//! One [`FarmEnv`] is a [`TwinFarm`] (the protagonist's DWM farm and its zero-yaw baseline),
//! the sensors of every turbine behind an [`ErrorModel`], and two histories of readings: the
//! true ones (the clean observation an adversary sees) and the sensed ones (what the
//! protagonist sees).
//!
//! * [`FarmEnv::reset`] draws the inflow (paper: ws U[6, 7] m/s, wd U[267, 273]°, or fixed when
//!   a range is a single value), resets the error model, spins both farms up and runs the
//!   uncontrolled warm-up steps until every history slot and reward-window entry holds a real
//!   measurement, and returns the first observation.
//! * [`FarmEnv::step`] takes one action a ∈ [−1, 1] per turbine (clipped): the turbine turns by
//!   2a° over the 10 s agent step at 1° per 5 s DWM step; the next readings are taken (the
//!   clean observation is built), the error model sees the clean observation (a frozen
//!   adversary moves here) and corrupts the readings once; both are stored; the reward is r = mean(P_farm)/mean(P_baseline) − 1 over the
//!   last 10 agent steps. `terminated` is always false; after `episode_steps` (200) steps the
//!   episode is `truncated` and the next call must be a reset.
//!
//! Step `k` of an episode is the state after `k` actions (step 0: right after reset), as in
//! the reference CSVs and `windarena simulate --csv` (docs/decisions.md#simulate-csv-columns).

use crate::config::ConfigError;
use crate::error_models::{EnvRng, ErrorConfig, ErrorModel, ErrorStart};
use crate::observation::{observation_len, History, ObservationScale, Reading, Signal};
use crate::snapshot::{EnvSnapshot, RngState};
use crate::twin::{TwinConfig, TwinError, TwinFarm, TwinStep};
use physics::dwm::{DwmError, TurbineState};
use physics::{Layout, Turbine};
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

/// Inflow of each episode: a uniform draw from each range, or a fixed value when lo = hi.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InflowConfig {
    /// Free-stream wind speed range [lo, hi] (m/s); paper [6, 7].
    pub ws: [f64; 2],
    /// Wind direction range [lo, hi] (deg, meteorological); paper [267, 273].
    pub wd: [f64; 2],
}

impl Default for InflowConfig {
    fn default() -> Self {
        Self {
            ws: [6.0, 7.0],
            wd: [267.0, 273.0],
        }
    }
}

impl InflowConfig {
    /// A fixed inflow (every episode the same).
    pub fn fixed(ws: f64, wd: f64) -> Self {
        Self {
            ws: [ws, ws],
            wd: [wd, wd],
        }
    }
}

/// Configuration of a [`FarmEnv`]; the defaults are the paper's
/// (docs/decisions.md#the-defaults-the-paper-as-intended). TOML-friendly: every table and key is
/// optional and unknown keys are rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// DWM step, agent step, spin-up and warm-up, reward window.
    pub twin: TwinConfig,
    /// Inflow ranges.
    pub inflow: InflowConfig,
    /// Agent steps per episode before truncation (docs/decisions.md#episode-length: 200).
    pub episode_steps: usize,
    /// Previous agent steps observed per signal, besides the current one
    /// (docs/decisions.md#observation: 10).
    pub history: usize,
    /// Observation scaling ranges.
    pub scale: ObservationScale,
    /// Sensor error bounds (paper Table 1), used by the procedural and adversarial models.
    pub errors: ErrorConfig,
    /// Proprioception: append to the observation where each turbine's own actuator points (its
    /// yaw misalignment at the end of the step, what the controller's own commands made it),
    /// one value per turbine scaled like the yaw signal. No sensor error touches it: a
    /// controller remembers what it ordered. Off in the paper.
    pub proprioception: bool,
    /// Sense once: the sensed part of the observation is the one of step 0 (the reading the
    /// protagonist first acts on) for the whole episode; later readings are still taken, sensed
    /// and reported in the step information, but the controller never sees them. With the
    /// errors starting at zero an adversary has then moved them by at most one step's change
    /// (docs/results.md#what-the-game-allows); with proprioception the controller still knows
    /// where it has turned. Off in the paper.
    #[serde(default)]
    pub sense_once: bool,
    /// Seed of the environment's random streams until a `reset(Some(seed))`.
    pub seed: u64,
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self {
            twin: TwinConfig::default(),
            inflow: InflowConfig::default(),
            episode_steps: 200,
            history: 10,
            scale: ObservationScale::default(),
            errors: ErrorConfig::default(),
            proprioception: false,
            sense_once: false,
            seed: 0,
        }
    }
}

impl EnvConfig {
    /// The observation's length for `n_turbines`: the sensed history (4 signals × (history + 1)
    /// per turbine), plus one own-yaw value per turbine with proprioception.
    pub fn observation_len(&self, n_turbines: usize) -> usize {
        observation_len(n_turbines, self.history) + if self.proprioception { n_turbines } else { 0 }
    }

    /// Check every setting that does not need the farm, naming the key of the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (key, [lo, hi], min) in [
            ("inflow.ws", self.inflow.ws, 0.0),
            ("inflow.wd", self.inflow.wd, f64::NEG_INFINITY),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi && lo >= min) {
                return Err(ConfigError::new(
                    key,
                    format!("must be a finite range [lo, hi] with lo ≤ hi (lo ≥ {min}), got [{lo}, {hi}]"),
                ));
            }
        }
        if self.episode_steps == 0 {
            return Err(ConfigError::new(
                "episode_steps",
                "must be at least 1 agent step",
            ));
        }
        if self.history == 0 {
            return Err(ConfigError::new(
                "history",
                "must be at least 1 previous step",
            ));
        }
        let need = (self.history + 1).max(self.twin.reward_window);
        if self.twin.warm_up_steps < need {
            return Err(ConfigError::new(
                "twin.warm_up_steps",
                format!(
                    "must fill the {} history slots and the {}-step reward window: at least {need}, got {}",
                    self.history + 1,
                    self.twin.reward_window,
                    self.twin.warm_up_steps
                ),
            ));
        }
        self.scale.validate("scale.")?;
        self.errors.validate()
    }
}

/// Why a call to the environment was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnvError {
    /// `step` before the first `reset`.
    #[error("step called before reset")]
    NotReset,
    /// `step` after the episode was truncated: call `reset`.
    #[error("step called after the episode ended (truncated after {steps} steps): call reset")]
    EpisodeOver {
        /// Length of the finished episode.
        steps: usize,
    },
    /// An action of the wrong length.
    #[error("{who} action has {got} entries, expected {expected}")]
    ActionLength {
        /// Whose action (`protagonist`, `adversary`).
        who: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// An action with a NaN or infinite entry.
    #[error("{who} action has a non-finite entry at {index}")]
    NonFiniteAction {
        /// Whose action.
        who: &'static str,
        /// Index of the first bad entry.
        index: usize,
    },
    /// The drawn inflow could not be simulated.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A move out of turn in the sequential two-player game.
    #[error("out of turn: {0}")]
    OutOfTurn(&'static str),
    /// A snapshot does not fit this environment.
    #[error("cannot restore the snapshot: {0}")]
    Snapshot(String),
}

/// Everything one step (or reset) produced besides the observation and the reward.
#[derive(Debug, Clone, PartialEq)]
pub struct StepInfo {
    /// Agent steps taken in this episode (0 right after reset).
    pub step: usize,
    /// Simulated time of both farms (s).
    pub time_s: f64,
    /// This episode's free-stream wind speed (m/s).
    pub ws: f64,
    /// This episode's wind direction (deg).
    pub wd: f64,
    /// True readings per turbine: the agent-step means `[ws, wd, yaw, power]`.
    pub truth: Vec<Reading>,
    /// Sensed readings per turbine (truth + errors, wd wrapped into [0, 360)).
    pub sensed: Vec<Reading>,
    /// Sensor errors of this reading per turbine, sensed − truth (yaw includes −ε_θ).
    pub errors: Vec<Reading>,
    /// True state of each turbine at the last DWM sub-step (yaw, power, …).
    pub last: Vec<TurbineState>,
    /// Baseline power of each turbine, agent-step mean (W).
    pub base_power: Vec<f64>,
    /// Baseline power of each turbine at the last DWM sub-step (W).
    pub base_power_last: Vec<f64>,
    /// Controlled farm power, agent-step mean (W).
    pub farm_power: f64,
    /// Baseline farm power, agent-step mean (W).
    pub base_farm_power: f64,
    /// The reward of this step (0 at reset, when both windows hold the same warm-up).
    pub reward: f64,
    /// The clean (true) observation of this step, what an adversary sees.
    pub clean_obs: Vec<f32>,
    /// Name of the error model of this episode.
    pub error_model: String,
}

/// What [`Environment::step_into`] returns: the step's reward and flags, without the
/// observation (written into the caller's buffer) or the information.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition {
    /// As [`StepResult::reward`].
    pub reward: f64,
    /// As [`StepResult::terminated`].
    pub terminated: bool,
    /// As [`StepResult::truncated`].
    pub truncated: bool,
}

/// What [`FarmEnv::step`] returns (Gymnasium's 5-tuple).
#[derive(Debug, Clone, PartialEq)]
pub struct StepResult {
    /// The observation after the step (sensed, scaled, clipped).
    pub obs: Vec<f32>,
    /// r = mean(P_farm)/mean(P_baseline) − 1 over the reward window.
    pub reward: f64,
    /// Always false: the farm has no terminal state.
    pub terminated: bool,
    /// The episode reached its length.
    pub truncated: bool,
    /// Details.
    pub info: StepInfo,
}

/// Gymnasium's reset/step contract, for [`FarmEnv`] and the one-player views of the
/// two-player game; what [`crate::VecEnv`] runs.
pub trait Environment: Send {
    /// Length of every observation.
    fn observation_len(&self) -> usize;
    /// Length of every action; each entry in [−1, 1] (clipped).
    fn action_len(&self) -> usize;
    /// Start an episode; `Some(seed)` reseeds every random stream, `None` continues them.
    fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f32>, StepInfo), EnvError>;
    /// Advance one agent step.
    fn step(&mut self, action: &[f32]) -> Result<StepResult, EnvError>;
    /// [`Environment::reset`] writing the first observation into `obs` and building no step
    /// information (what a learner calls).
    fn reset_into(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<(), EnvError> {
        let (o, _) = self.reset(seed)?;
        obs.copy_from_slice(&o);
        Ok(())
    }
    /// [`Environment::step`] writing the observation into `obs` and returning only the reward
    /// and the flags: the step information (a dozen vectors) is built only by `step`, so a
    /// learner that never reads it does not pay for it.
    fn step_into(&mut self, action: &[f32], obs: &mut [f32]) -> Result<Transition, EnvError> {
        let r = self.step(action)?;
        obs.copy_from_slice(&r.obs);
        Ok(Transition {
            reward: r.reward,
            terminated: r.terminated,
            truncated: r.truncated,
        })
    }
    /// Everything needed to put the environment back exactly where it is (see
    /// [`crate::snapshot`]).
    fn snapshot(&self) -> EnvSnapshot;
    /// Put the environment where `snapshot` was taken (replaying the running episode).
    fn restore(&mut self, snapshot: &EnvSnapshot) -> Result<(), EnvError>;
}

/// Where the environment is within an agent step.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// No episode yet.
    NotReset,
    /// The latest reading is taken (clean observation ready) but not yet sensed.
    Sensing,
    /// The latest reading is sensed; waiting for the protagonist's action (or, when the
    /// episode has reached its length, for a reset).
    Acting,
}

/// The farm-control environment (see the module docs), generic over its error model.
pub struct FarmEnv<M: ErrorModel = Box<dyn ErrorModel>> {
    turbine: Turbine,
    layout: Layout,
    config: EnvConfig,
    model: M,
    twin: Option<TwinFarm>,
    rng_inflow: EnvRng,
    rng_noise: EnvRng,
    truth_hist: History,
    sensed_hist: History,
    truth: Vec<Reading>,
    sensed: Vec<Reading>,
    clean_obs: Vec<f32>,
    obs: Vec<f32>,
    inflow: (f64, f64),
    phase: Phase,
    t: usize,
    max_change_deg: f64,
    /// The latest agent step of the twin farm.
    last: Option<TwinStep>,
    /// The random streams as they were at the start of the episode (for snapshots).
    episode_start: (RngState, RngState),
    /// The protagonist's actions since the reset (for snapshots).
    log: Vec<Vec<f32>>,
    /// With the persistent attacker (`errors.start = "adversary"`): the warm-up readings, each
    /// sensed in turn like an episode's, and the index of the next one to take.
    warm: Vec<TwinStep>,
    warm_next: usize,
}

/// Stream numbers of the ChaCha generator, one per consumer, all from the same seed.
const STREAM_INFLOW: u64 = 0;
/// See [`STREAM_INFLOW`].
const STREAM_NOISE: u64 = 1;

fn twin_error(e: TwinError) -> ConfigError {
    match e {
        TwinError::Invalid { field, message } => ConfigError::new(format!("twin.{field}"), message),
        TwinError::Dwm(DwmError::Invalid { field, message }) => match field {
            "ws" => ConfigError::new("inflow.ws", message),
            "wd" | "wd_deg" => ConfigError::new("inflow.wd", message),
            f => ConfigError::new(format!("twin.dwm.{f}"), message),
        },
    }
}

impl<M: ErrorModel> FarmEnv<M> {
    /// An environment for `turbine`s at `layout` with error model `model`. Every setting is
    /// checked here (a bad one is named in the error); nothing is simulated until
    /// [`FarmEnv::reset`].
    pub fn new(
        turbine: Turbine,
        layout: Layout,
        config: EnvConfig,
        model: M,
    ) -> Result<Self, ConfigError> {
        config.validate()?;
        // Build (not run) one twin at each inflow corner to check the farm settings now.
        for ws in config.inflow.ws {
            TwinFarm::new(
                turbine.clone(),
                layout.clone(),
                ws,
                config.inflow.wd[0],
                config.twin.clone(),
            )
            .map_err(twin_error)?;
        }
        let n = layout.len();
        let sub_steps = (config.twin.dt_env_s / config.twin.dwm.dt_s).round();
        let max_change_deg = config.twin.dwm.yaw_rate_deg_per_step * sub_steps;
        let len = config.observation_len(n);
        let mut env = Self {
            truth_hist: History::new(n, config.history),
            sensed_hist: History::new(n, config.history),
            truth: vec![[0.0; 4]; n],
            sensed: vec![[0.0; 4]; n],
            clean_obs: vec![0.0; len],
            obs: vec![0.0; len],
            rng_inflow: EnvRng::seed_from_u64(0),
            rng_noise: EnvRng::seed_from_u64(0),
            turbine,
            layout,
            model,
            twin: None,
            inflow: (f64::NAN, f64::NAN),
            phase: Phase::NotReset,
            t: 0,
            max_change_deg,
            last: None,
            episode_start: (
                RngState::of(&EnvRng::seed_from_u64(0)),
                RngState::of(&EnvRng::seed_from_u64(0)),
            ),
            log: Vec::new(),
            warm: Vec::new(),
            warm_next: 0,
            config,
        };
        env.seed(env.config.seed);
        Ok(env)
    }

    /// Reseed every random stream from `seed` (what `reset(Some(seed))` does).
    fn seed(&mut self, seed: u64) {
        self.rng_inflow = EnvRng::seed_from_u64(seed);
        self.rng_inflow.set_stream(STREAM_INFLOW);
        self.rng_noise = EnvRng::seed_from_u64(seed);
        self.rng_noise.set_stream(STREAM_NOISE);
    }

    /// Number of turbines (= action length).
    pub fn n_turbines(&self) -> usize {
        self.layout.len()
    }

    /// The yaw change (deg) of a full action a = ±1 over one agent step (paper: 2°).
    pub fn max_yaw_change_deg(&self) -> f64 {
        self.max_change_deg
    }

    /// The configuration.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// The turbine type.
    pub fn turbine(&self) -> &Turbine {
        &self.turbine
    }

    /// The layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The error model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The error model, mutable (e.g. to move an adversarial error state).
    pub fn model_mut(&mut self) -> &mut M {
        &mut self.model
    }

    /// The twin farm of the running episode (`None` before the first reset).
    pub fn twin(&self) -> Option<&TwinFarm> {
        self.twin.as_ref()
    }

    /// The clean observation of the latest step (what an adversary sees).
    pub fn clean_observation(&self) -> &[f32] {
        &self.clean_obs
    }

    /// The sensed observation of the latest step (what the protagonist sees).
    pub fn observation(&self) -> &[f32] {
        &self.obs
    }

    /// Agent steps taken in this episode.
    pub fn episode_step(&self) -> usize {
        self.t
    }

    /// Start an episode (see the module docs); `Some(seed)` reseeds every stream first.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f32>, StepInfo), EnvError> {
        self.reset_unsensed(seed)?;
        // With the persistent attacker every warm-up reading is sensed here in turn, the
        // error model seeing each first (a frozen adversary moves on it).
        while self.is_pending() {
            self.sense_pending();
        }
        Ok((self.obs.clone(), self.current_info()))
    }

    /// Whether the pending reading is a warm-up reading before step 0's (only with the
    /// persistent attacker, `errors.start = "adversary"`).
    pub fn in_warm_up(&self) -> bool {
        self.phase == Phase::Sensing && self.warm_next < self.warm.len()
    }

    /// Whether the episode has reached its length (the next call must be a reset).
    pub fn is_over(&self) -> bool {
        self.phase != Phase::NotReset && self.t >= self.config.episode_steps
    }

    /// Check an action without stepping: the phase, its length and finiteness.
    pub fn check_action(&self, action: &[f32], who: &'static str) -> Result<(), EnvError> {
        match self.phase {
            Phase::NotReset => return Err(EnvError::NotReset),
            _ if self.is_over() => return Err(EnvError::EpisodeOver { steps: self.t }),
            Phase::Sensing => return Err(EnvError::OutOfTurn(
                "the latest reading must be sensed (adversary's move) before the protagonist acts",
            )),
            Phase::Acting => {}
        }
        let expected = self.n_turbines();
        if action.len() != expected {
            return Err(EnvError::ActionLength {
                who,
                expected,
                got: action.len(),
            });
        }
        if let Some(index) = action.iter().position(|a| !a.is_finite()) {
            return Err(EnvError::NonFiniteAction { who, index });
        }
        Ok(())
    }

    /// One agent step with the protagonist's `action` (one entry per turbine, clipped to
    /// [−1, 1]): yaw change 2a° per turbine; the new reading is taken and sensed.
    pub fn step(&mut self, action: &[f32]) -> Result<StepResult, EnvError> {
        let reward = self.advance(action)?;
        self.sense_pending();
        Ok(StepResult {
            obs: self.obs.clone(),
            reward,
            terminated: false,
            truncated: self.is_over(),
            info: self.current_info(),
        })
    }

    /// The snapshot of this environment (protagonist actions only).
    pub fn snapshot(&self) -> EnvSnapshot {
        let (phase, (inflow_rng, noise_rng)) = match self.phase {
            Phase::NotReset => (
                0,
                (
                    RngState::of(&self.rng_inflow),
                    RngState::of(&self.rng_noise),
                ),
            ),
            Phase::Acting => (1, self.episode_start),
            Phase::Sensing => (2, self.episode_start),
        };
        EnvSnapshot {
            phase,
            inflow_rng,
            noise_rng,
            actions: self.log.clone(),
            adversary_actions: Vec::new(),
        }
    }

    /// Restore `snapshot` by replaying its episode: `senses` readings sensed in order (warm-up
    /// readings with the persistent attacker first, then step 0's, …), each protagonist action
    /// applied once its step's reading is sensed, calling `before_sense(self, k)` before reading
    /// k is sensed (the two-player game moves its error state there). `None` counts the
    /// readings of a snapshot whose warm-up was sensed whole at its reset.
    pub fn replay(
        &mut self,
        snapshot: &EnvSnapshot,
        senses: Option<usize>,
        mut before_sense: impl FnMut(&mut Self, usize),
    ) -> Result<(), EnvError> {
        let n = snapshot.actions.len();
        if n > self.config.episode_steps {
            return Err(EnvError::Snapshot(format!(
                "{n} actions in an episode of {} steps",
                self.config.episode_steps
            )));
        }
        self.rng_inflow = snapshot.inflow_rng.rng();
        self.rng_noise = snapshot.noise_rng.rng();
        if snapshot.phase == 0 {
            self.phase = Phase::NotReset;
            self.twin = None;
            self.last = None;
            self.log.clear();
            self.t = 0;
            return Ok(());
        }
        let senses = senses
            .unwrap_or(self.lazy_warm_up_readings() + if snapshot.phase == 1 { n + 1 } else { n });
        self.reset_unsensed(None)?;
        for k in 0..senses {
            if self.phase != Phase::Sensing {
                return Err(EnvError::Snapshot(format!(
                    "{senses} sensed readings for {n} actions"
                )));
            }
            before_sense(self, k);
            self.sense_pending();
            if self.phase == Phase::Acting && self.t < n {
                self.advance(&snapshot.actions[self.t])?;
            }
        }
        if self.t != n {
            return Err(EnvError::Snapshot(format!(
                "{n} actions but only {} could be replayed from {senses} sensed readings",
                self.t
            )));
        }
        Ok(())
    }

    /// Draw the inflow, reset the error model, spin up and warm up; every warm-up reading but
    /// the last is sensed (with the error model's reset state: an adversary does not act
    /// before the episode starts); the last is step 0's reading, left for
    /// [`FarmEnv::sense_pending`].
    pub(crate) fn reset_unsensed(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        if let Some(s) = seed {
            self.seed(s);
        }
        self.episode_start = (
            RngState::of(&self.rng_inflow),
            RngState::of(&self.rng_noise),
        );
        self.log.clear();
        let draw = |rng: &mut EnvRng, [lo, hi]: [f64; 2]| lo + (hi - lo) * rng.gen::<f64>();
        let ws = draw(&mut self.rng_inflow, self.config.inflow.ws);
        let wd = draw(&mut self.rng_inflow, self.config.inflow.wd);
        let mut twin = TwinFarm::new(
            self.turbine.clone(),
            self.layout.clone(),
            ws,
            wd,
            self.config.twin.clone(),
        )
        .map_err(twin_error)?;
        self.inflow = (ws, wd);
        self.model.reset(self.n_turbines(), &mut self.rng_noise);
        self.truth_hist.clear();
        self.sensed_hist.clear();
        let mut warm = twin.warm_up();
        if self.config.errors.start == ErrorStart::Adversary {
            // The persistent attacker: the readings are sensed one by one, each after the
            // error model has seen it (see `sense_pending`).
            self.take_truth(&warm[0]);
            self.last = Some(warm[0].clone());
            self.warm = warm;
            self.warm_next = 1;
        } else {
            let last = warm.pop().expect("validated: warm-up has steps");
            for s in &warm {
                self.take_truth(s);
                self.take_sensed(false);
            }
            self.take_truth(&last);
            self.last = Some(last);
            self.warm.clear();
            self.warm_next = 0;
        }
        self.twin = Some(twin);
        self.t = 0;
        self.phase = Phase::Sensing;
        Ok(())
    }

    /// Turn the turbines by `action`, advance both farms one agent step and take the true
    /// reading (the clean observation is then ready; sensing is pending). Returns the reward.
    pub(crate) fn advance(&mut self, action: &[f32]) -> Result<f64, EnvError> {
        self.check_action(action, "protagonist")?;
        Ok(self.advance_checked(action))
    }

    /// [`FarmEnv::advance`] for an action [`FarmEnv::check_action`] has passed.
    pub(crate) fn advance_checked(&mut self, action: &[f32]) -> f64 {
        let change: Vec<f64> = action
            .iter()
            .map(|&a| f64::from(a).clamp(-1.0, 1.0) * self.max_change_deg)
            .collect();
        let s = self.twin.as_mut().expect("running").step(&change);
        self.log.push(action.to_vec());
        self.take_truth(&s);
        let reward = s.reward;
        self.last = Some(s);
        self.t += 1;
        self.phase = Phase::Sensing;
        reward
    }

    /// Sense the pending reading: the error model sees the clean observation of this step
    /// (a frozen adversary moves here), then corrupts the reading once.
    pub(crate) fn sense_pending(&mut self) {
        assert_eq!(self.phase, Phase::Sensing, "a reading is pending");
        self.take_sensed(true);
        if self.warm_next < self.warm.len() {
            // The next warm-up reading (the last is step 0's) is now pending.
            let s = self.warm[self.warm_next].clone();
            self.warm_next += 1;
            self.take_truth(&s);
            self.last = Some(s);
        } else {
            self.phase = Phase::Acting;
        }
    }

    /// Readings sensed before step 0's by `reset`: the warm-up readings with the persistent
    /// attacker (the twin farm's warm-up less one), none otherwise.
    pub(crate) fn lazy_warm_up_readings(&self) -> usize {
        if self.config.errors.start == ErrorStart::Adversary {
            self.config.twin.warm_up_steps.saturating_sub(1)
        } else {
            0
        }
    }

    /// Whether a reading is waiting to be sensed.
    pub(crate) fn is_pending(&self) -> bool {
        self.phase == Phase::Sensing
    }

    /// The true reading of a step: stored in the true history, clean observation rebuilt.
    fn take_truth(&mut self, s: &TwinStep) {
        for (r, t) in self.truth.iter_mut().zip(&s.turbines) {
            *r = [t.ws_mean, t.wd_mean, t.yaw_mean, t.power_mean];
        }
        self.truth_hist.push(&self.truth);
        let base = observation_len(self.n_turbines(), self.config.history);
        self.truth_hist
            .write_observation(&self.config.scale, &mut self.clean_obs[..base]);
        if self.config.proprioception {
            // Where each actuator points at the end of the step: the same in the clean and
            // the sensed observation (no sensor is involved).
            for (k, t) in s.turbines.iter().enumerate() {
                let v = self.config.scale.scale(Signal::Yaw, t.last.yaw_deg);
                self.clean_obs[base + k] = v;
                self.obs[base + k] = v;
            }
        }
    }

    /// Corrupt the latest true reading once (after letting the model see the clean
    /// observation when `observe`), store it, rebuild the sensed observation.
    fn take_sensed(&mut self, observe: bool) {
        if observe {
            self.model.observe(&self.clean_obs);
        }
        self.model
            .corrupt(&self.truth, &mut self.sensed, &mut self.rng_noise);
        self.sensed_hist.push(&self.sensed);
        if self.config.sense_once && self.t > 0 {
            // The controller keeps step 0's sensed observation (see `EnvConfig::sense_once`).
            return;
        }
        let base = observation_len(self.n_turbines(), self.config.history);
        self.sensed_hist
            .write_observation(&self.config.scale, &mut self.obs[..base]);
    }

    /// The information of the latest step (its sensed fields are those of the latest sensed
    /// reading); `None` before the first reset.
    pub fn info(&self) -> Option<StepInfo> {
        self.twin.as_ref().map(|_| self.current_info())
    }

    /// [`FarmEnv::info`] of a running episode.
    pub(crate) fn current_info(&self) -> StepInfo {
        let twin = self.twin.as_ref().expect("reset first");
        let s = self.last.as_ref().expect("reset first");
        StepInfo {
            step: self.t,
            time_s: twin.agent().time(),
            ws: self.inflow.0,
            wd: self.inflow.1,
            truth: self.truth.clone(),
            sensed: self.sensed.clone(),
            errors: self.model.errors().to_vec(),
            last: s.turbines.iter().map(|t| t.last).collect(),
            base_power: s.turbines.iter().map(|t| t.base_power_mean).collect(),
            base_power_last: s.turbines.iter().map(|t| t.base_power_last).collect(),
            farm_power: s.farm_power_mean,
            base_farm_power: s.base_farm_power_mean,
            reward: s.reward,
            clean_obs: self.clean_obs.clone(),
            error_model: self.model.name().to_string(),
        }
    }
}

impl<M: ErrorModel> Environment for FarmEnv<M> {
    fn observation_len(&self) -> usize {
        self.config.observation_len(self.n_turbines())
    }
    fn action_len(&self) -> usize {
        self.n_turbines()
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f32>, StepInfo), EnvError> {
        FarmEnv::reset(self, seed)
    }
    fn step(&mut self, action: &[f32]) -> Result<StepResult, EnvError> {
        FarmEnv::step(self, action)
    }
    fn reset_into(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<(), EnvError> {
        self.reset_unsensed(seed)?;
        while self.is_pending() {
            self.sense_pending();
        }
        obs.copy_from_slice(&self.obs);
        Ok(())
    }
    fn step_into(&mut self, action: &[f32], obs: &mut [f32]) -> Result<Transition, EnvError> {
        let reward = self.advance(action)?;
        self.sense_pending();
        obs.copy_from_slice(&self.obs);
        Ok(Transition {
            reward,
            terminated: false,
            truncated: self.is_over(),
        })
    }
    fn snapshot(&self) -> EnvSnapshot {
        FarmEnv::snapshot(self)
    }
    fn restore(&mut self, snapshot: &EnvSnapshot) -> Result<(), EnvError> {
        if !snapshot.adversary_actions.is_empty() {
            return Err(EnvError::Snapshot(
                "a two-player snapshot: restore it into a TwoPlayerFarmEnv".into(),
            ));
        }
        self.replay(snapshot, None, |_, _| {})
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error_models::{Clean, Procedural};

    fn env(config: EnvConfig) -> FarmEnv<Clean> {
        FarmEnv::new(Turbine::v80(), Layout::paper(80.0), config, Clean::new()).unwrap()
    }

    #[test]
    fn episode_contract() {
        let mut e = env(EnvConfig {
            episode_steps: 3,
            ..EnvConfig::default()
        });
        assert_eq!(e.step(&[0.0, 0.0]), Err(EnvError::NotReset));
        let (obs, info) = e.reset(Some(7)).unwrap();
        assert_eq!(obs.len(), 88);
        assert!((6.0..=7.0).contains(&info.ws) && (267.0..=273.0).contains(&info.wd));
        assert_eq!(info.reward, 0.0);
        assert!(matches!(
            e.step(&[0.0]),
            Err(EnvError::ActionLength { expected: 2, .. })
        ));
        assert!(matches!(
            e.step(&[f32::NAN, 0.0]),
            Err(EnvError::NonFiniteAction { index: 0, .. })
        ));
        for k in 1..=3 {
            let r = e.step(&[5.0, 0.0]).unwrap();
            assert!(!r.terminated);
            assert_eq!(r.truncated, k == 3);
            // Clipped to a = 1: 2° per step.
            assert!((r.info.last[0].yaw_deg - 2.0 * k as f64).abs() < 1e-9);
        }
        assert_eq!(e.step(&[0.0, 0.0]), Err(EnvError::EpisodeOver { steps: 3 }));
        e.reset(None).unwrap();
        assert!(e.step(&[0.0, 0.0]).is_ok());
    }

    #[test]
    fn bad_configuration_names_the_key() {
        let cases: Vec<(EnvConfig, &str)> = vec![
            (
                EnvConfig {
                    inflow: InflowConfig {
                        ws: [7.0, 6.0],
                        ..InflowConfig::default()
                    },
                    ..EnvConfig::default()
                },
                "inflow.ws",
            ),
            (
                EnvConfig {
                    history: 0,
                    ..EnvConfig::default()
                },
                "history",
            ),
            (
                EnvConfig {
                    history: 12,
                    ..EnvConfig::default()
                },
                "twin.warm_up_steps",
            ),
            (
                EnvConfig {
                    episode_steps: 0,
                    ..EnvConfig::default()
                },
                "episode_steps",
            ),
            (
                EnvConfig {
                    twin: TwinConfig {
                        dt_env_s: 7.0,
                        ..TwinConfig::default()
                    },
                    ..EnvConfig::default()
                },
                "twin.dt_env_s",
            ),
        ];
        for (config, key) in cases {
            let e = FarmEnv::new(Turbine::v80(), Layout::paper(80.0), config, Clean::new())
                .err()
                .expect("rejected");
            assert_eq!(e.key, key, "{e}");
        }
        let mut c = EnvConfig::default();
        c.errors.power.bias = -0.5e6;
        let e = FarmEnv::new(Turbine::v80(), Layout::paper(80.0), c, Procedural::paper())
            .err()
            .unwrap();
        assert!(e.to_string().contains("errors.power.bias"), "{e}");
    }

    #[test]
    fn toml_config_defaults_are_the_paper_and_unknown_keys_fail() {
        let c: EnvConfig = toml::from_str("[inflow]\nws = [6.5, 6.5]\n").unwrap();
        assert_eq!(c.inflow.ws, [6.5, 6.5]);
        assert_eq!(c.inflow.wd, [267.0, 273.0]);
        assert_eq!(c.episode_steps, 200);
        assert_eq!(c.errors.wd.bias, 10.0);
        let e =
            toml::from_str::<EnvConfig>("[errors.pitch]\nsigma = 1.0\nbias = 1.0\n").unwrap_err();
        assert!(e.to_string().contains("pitch"), "{e}");
        let round: EnvConfig = toml::from_str(&toml::to_string(&c).unwrap()).unwrap();
        assert_eq!(round, c);
    }
}
