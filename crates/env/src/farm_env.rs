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
//!
//! (About 680 lines with its unit tests, over the usual 600: reset, warm-up sensing, the step,
//! snapshot replay and the two-player game's sensing hooks are one state machine over the same
//! fields, whose invariants are easier to check in one file. Its configuration is in
//! [`crate::config`], the contract it implements in [`crate::environment`].)

use crate::config::EnvConfig;
use crate::config_error::ConfigError;
use crate::environment::{gym_env_from_environment, EnvError, Environment, StepInfo, StepResult};
use crate::error_models::{EnvRng, ErrorModel};
use crate::observation::{History, ObservationLayout, Reading, Signal};
use crate::sensing::{write_anchor_and_estimate, write_sensed_observation, ObservationPreview};
use crate::snapshot::{EnvSnapshot, RngState};
use crate::twin::{TwinError, TwinFarm, TwinStep};
use crate::wd_estimate::WdEwma;
use physics::dwm::{DwmError, YawFrame};
use physics::{Layout, Turbine};
use rand::{Rng, SeedableRng};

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
    /// Where each block of the observation starts (`EnvConfig::observation_layout`).
    obs_layout: ObservationLayout,
    /// With `wd_ewma_s`: the circular EWMA of the true and of the sensed wind directions (the
    /// clean and the sensed observation's estimates), folded in at every reading.
    wd_ewma: Option<[WdEwma; 2]>,
    /// A file schedule's table (`inflow.wd_series`), read once at construction.
    wd_table: Option<physics::dwm::WdTable>,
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
        TwinError::Dwm(DwmError::Turbulence(e)) => {
            ConfigError::new(format!("twin.dwm.turbulence.{}", e.key), e.message)
        }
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
        let wd_ewma = config
            .wd_ewma_s
            .map(|tau| [0, 1].map(|_| WdEwma::new(n, config.twin.dt_env_s, tau)));
        let mut env = Self {
            obs_layout: config.observation_layout(n),
            wd_ewma,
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
            wd_table: config.inflow.wd_series.table()?,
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

    /// Reseed every random stream from `seed` (what `reset(Some(seed))` does); the inflow
    /// stream from [`EnvConfig::inflow_seed`] instead where that is set.
    fn seed(&mut self, seed: u64) {
        self.rng_inflow = EnvRng::seed_from_u64(self.config.inflow_seed.unwrap_or(seed));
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
        Environment::reset(self, seed)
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
        Environment::step(self, action)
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

    /// The episode's wind-direction series for an inflow drawn at (`ws`, `wd`): `None` in a
    /// constant wind; else the schedule from construction to the episode's end (spin-up,
    /// warm-up and every agent step).
    fn wd_series(&self, ws: f64, wd: f64, draw: u64) -> Option<physics::dwm::WindDirectionSeries> {
        let schedule = &self.config.inflow.wd_series;
        if schedule.is_constant() {
            return None;
        }
        let tw = &self.config.twin;
        let (x, _) = self.layout.wind_frame(wd);
        let d = self.turbine.diameter();
        let duration = crate::twin::spin_up_seconds(tw.spin_up_flow_throughs, &x, d, ws)
            + (tw.warm_up_steps + self.config.episode_steps) as f64 * tw.dt_env_s;
        schedule.series(
            wd,
            duration,
            tw.dwm.dt_s,
            &self.layout,
            d,
            self.wd_table.as_ref(),
            draw,
        )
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
        // The episode's turbulence realisation; laminar inflow draws nothing, so its stream
        // (and every laminar result) is what it was before turbulence existed.
        let realisation = if self.config.twin.dwm.turbulence.is_none() {
            0
        } else {
            self.rng_inflow.gen::<u64>()
        };
        // A random schedule's ramps; other schedules draw nothing, so their streams (and
        // every result made before random schedules) are unchanged.
        let ramps = if self.config.inflow.wd_series.is_random() {
            self.rng_inflow.gen::<u64>()
        } else {
            0
        };
        let series = self.wd_series(ws, wd, ramps);
        let mut twin = TwinFarm::new_episode(
            self.turbine.clone(),
            self.layout.clone(),
            ws,
            wd,
            series,
            self.config.twin.clone(),
            realisation,
        )
        .map_err(twin_error)?;
        self.inflow = (ws, wd);
        self.model.reset(self.n_turbines(), &mut self.rng_noise);
        self.truth_hist.clear();
        self.sensed_hist.clear();
        for f in self.wd_ewma.iter_mut().flatten() {
            f.clear();
        }
        let mut warm = twin.warm_up();
        if self.config.errors.start.moves_on_warm_up() {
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
        // The one clip of the protagonist's action (a learner hands on its samples as drawn);
        // the snapshot keeps what the actuators were ordered.
        let clipped: Vec<f32> = action.iter().map(|a| a.clamp(-1.0, 1.0)).collect();
        let change: Vec<f64> = clipped
            .iter()
            .map(|&a| f64::from(a) * self.max_change_deg)
            .collect();
        let s = self.twin.as_mut().expect("running").step(&change);
        self.log.push(clipped);
        // Step t + 1's reading (the anchor, written while t = 0, stays step 0's).
        self.t += 1;
        self.take_truth(&s);
        let reward = s.reward;
        self.last = Some(s);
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
        if self.config.errors.start.moves_on_warm_up() {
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
        let base = self.obs_layout.history_len();
        self.truth_hist
            .write_observation(&self.config.scale, &mut self.clean_obs[..base]);
        let ewma = self.wd_ewma.as_mut().map(|[truth, _]| truth);
        write_anchor_and_estimate(
            &self.obs_layout,
            &self.config.scale,
            self.t,
            &self.truth,
            ewma,
            &mut self.clean_obs,
        );
        if self.config.proprioception {
            // Where each actuator points at the end of the step: the same in the clean and
            // the sensed observation (no sensor is involved).
            for (k, t) in s.turbines.iter().enumerate() {
                let v = self.config.scale.scale(Signal::Yaw, t.own_yaw_deg);
                let i = self.obs_layout.own_yaw_index(k).expect("proprioception");
                self.clean_obs[i] = v;
                self.obs[i] = v;
            }
        }
    }

    /// Corrupt the latest true reading once (after letting the model see the clean
    /// observation, and the preview of the protagonist's, when `observe`), store it, rebuild
    /// the sensed observation.
    fn take_sensed(&mut self, observe: bool) {
        if observe {
            let preview = ObservationPreview {
                config: &self.config,
                layout: &self.obs_layout,
                t: self.t,
                hist: &self.sensed_hist,
                ewma: self.wd_ewma.as_ref().map(|[_, sensed]| sensed),
                obs: &self.obs,
                truth: &self.truth,
                // A warm-up reading is followed by another one before step 0's.
                read: self.warm_next >= self.warm.len(),
            };
            self.model.observe_previewed(&self.clean_obs, &preview);
        }
        self.model
            .corrupt(&self.truth, &mut self.sensed, &mut self.rng_noise);
        self.sensed_hist.push(&self.sensed);
        write_sensed_observation(
            &self.config,
            &self.obs_layout,
            self.t,
            &self.sensed_hist,
            &self.sensed,
            self.wd_ewma.as_mut().map(|[_, sensed]| sensed),
            &mut self.obs,
        );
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
            wd_frame: twin.agent().wd_deg(),
            truth: self.truth.clone(),
            sensed: self.sensed.clone(),
            errors: self.model.errors().to_vec(),
            last: s.turbines.iter().map(|t| t.last).collect(),
            own_yaw: s.turbines.iter().map(|t| t.own_yaw_deg).collect(),
            yaw_frame: twin
                .agent()
                .wind_direction_series()
                .map_or(YawFrame::Wind, |(_, f)| f),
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
    fn step_info(&self) -> StepInfo {
        self.current_info()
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

impl<M: ErrorModel> gym::Env for FarmEnv<M> {
    gym_env_from_environment!();
    fn reset_into(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<(), EnvError> {
        self.reset_unsensed(seed)?;
        // With the persistent attacker every warm-up reading is sensed here in turn, the
        // error model seeing each first (a frozen adversary moves on it).
        while self.is_pending() {
            self.sense_pending();
        }
        obs.copy_from_slice(&self.obs);
        Ok(())
    }
    fn step_into(&mut self, action: &[f32], obs: &mut [f32]) -> Result<gym::Step, EnvError> {
        let reward = self.advance(action)?;
        self.sense_pending();
        obs.copy_from_slice(&self.obs);
        Ok(gym::Step {
            reward,
            terminated: false,
            truncated: self.is_over(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::InflowConfig;
    use crate::error_models::{Clean, Procedural};
    use crate::twin::TwinConfig;

    fn env(config: EnvConfig) -> FarmEnv<Clean> {
        FarmEnv::new(Turbine::v80(), Layout::paper(80.0), config, Clean::new()).unwrap()
    }

    /// The environment is where an action is clipped (a learner hands on its samples): an
    /// action beyond the box steps, and is recorded, exactly as its clipped value.
    #[test]
    fn an_action_beyond_the_box_is_its_clipped_value_bit_for_bit() {
        let config = EnvConfig {
            episode_steps: 4,
            ..EnvConfig::default()
        };
        let (mut wide, mut unit) = (env(config.clone()), env(config));
        let (mut a, mut b) = (vec![0.0; 88], vec![0.0; 88]);
        gym::Env::reset_into(&mut wide, Some(3), &mut a).unwrap();
        gym::Env::reset_into(&mut unit, Some(3), &mut b).unwrap();
        for (far, near) in [([5.0, -3.0], [1.0, -1.0]), ([-1.5, 0.25], [-1.0, 0.25])] {
            let ra = gym::Env::step_into(&mut wide, &far, &mut a).unwrap();
            let rb = gym::Env::step_into(&mut unit, &near, &mut b).unwrap();
            assert_eq!(ra.reward.to_bits(), rb.reward.to_bits());
            assert_eq!(a, b);
        }
        assert_eq!(wide.snapshot(), unit.snapshot());
    }

    /// With `inflow_seed` set, reset seeds change the sensor errors alone: the same wind speed
    /// and direction draws (and so the same turbulence realisation), other noise.
    #[test]
    fn the_inflow_seed_holds_the_inflow_while_the_noise_changes() {
        let make = |inflow_seed| {
            let config = EnvConfig {
                episode_steps: 2,
                inflow_seed,
                ..EnvConfig::default()
            };
            FarmEnv::new(
                Turbine::v80(),
                Layout::paper(80.0),
                config,
                Procedural::paper(),
            )
            .unwrap()
        };
        let (mut pinned, mut free) = (make(Some(11)), make(None));
        let (obs_a, a) = pinned.reset(Some(1)).unwrap();
        let (obs_b, b) = pinned.reset(Some(2)).unwrap();
        assert_eq!(
            (a.ws.to_bits(), a.wd.to_bits()),
            (b.ws.to_bits(), b.wd.to_bits())
        );
        assert_ne!(obs_a, obs_b, "other sensor errors");
        // Unset, the reset seed moves the inflow too; set, it is the inflow of seed 11.
        let (_, c) = free.reset(Some(2)).unwrap();
        assert_ne!(c.ws.to_bits(), b.ws.to_bits());
        let (_, d) = free.reset(Some(11)).unwrap();
        assert_eq!(
            (d.ws.to_bits(), d.wd.to_bits()),
            (a.ws.to_bits(), a.wd.to_bits())
        );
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
