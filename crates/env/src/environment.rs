//! The environment contract: the trait every environment of the game implements
//! ([`Environment`]), what one step returns ([`StepResult`], and [`Transition`] on the
//! learner's path), the step's information ([`StepInfo`]) and the errors ([`EnvError`]).

use crate::config_error::ConfigError;
use crate::observation::Reading;
use crate::snapshot::EnvSnapshot;
use physics::dwm::{TurbineState, YawFrame};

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
    /// This episode's wind direction (deg): the drawn one, where a schedule starts.
    pub wd: f64,
    /// The simulator's frame direction at the last DWM sub-step (deg): `wd` in a constant
    /// wind; in a turning one the rate-limited direction the wakes are carried in
    /// (docs/physics.md#dwm-a-turning-wind).
    pub wd_frame: f64,
    /// True readings per turbine: the agent-step means `[ws, wd, yaw, power]`.
    pub truth: Vec<Reading>,
    /// Sensed readings per turbine (truth + errors, wd wrapped into [0, 360)).
    pub sensed: Vec<Reading>,
    /// Sensor errors of this reading per turbine, sensed − truth (yaw includes −ε_θ).
    pub errors: Vec<Reading>,
    /// True state of each turbine at the last DWM sub-step (yaw, power, …).
    pub last: Vec<TurbineState>,
    /// Where each turbine's own commands have turned it at the last DWM sub-step (deg; what
    /// proprioception reads): its misalignment in the wind frame, its heading change since the
    /// farm's construction in the ground frame. Never the true wind.
    pub own_yaw: Vec<f64>,
    /// How the nacelles follow the wind in this episode: [`YawFrame::Wind`] in a constant wind
    /// whatever the configuration (the frames differ only when the wind turns).
    pub yaw_frame: YawFrame,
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

/// What [`FarmEnv::step`](crate::FarmEnv::step) returns (Gymnasium's 5-tuple).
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

/// The game's environments (FarmEnv and the one-player views of the two-player game) on top
/// of the learner's contract [`gym::Env`]: its `reset_into`/`step_into` are the lean path a
/// learner calls, building no step information; [`Environment::reset`] and
/// [`Environment::step`] add the information (a dozen vectors) for those who ask for it (the
/// Python `info` dict, `simulate --csv`, the experts). What [`gym::VecEnv`] runs.
pub trait Environment: gym::Env<Error = EnvError> {
    /// Length of every observation.
    fn observation_len(&self) -> usize;
    /// Length of every action; each entry in [−1, 1] (clipped).
    fn action_len(&self) -> usize;
    /// The information of the latest step (its sensed readings, truth, powers, reward).
    fn step_info(&self) -> StepInfo;
    /// [`gym::Env::reset_into`] with the observation and the step information returned.
    fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f32>, StepInfo), EnvError> {
        let mut obs = vec![0.0; self.observation_len()];
        self.reset_into(seed, &mut obs)?;
        Ok((obs, self.step_info()))
    }
    /// [`gym::Env::step_into`] with the observation and the step information returned.
    fn step(&mut self, action: &[f32]) -> Result<StepResult, EnvError> {
        let mut obs = vec![0.0; self.observation_len()];
        let t = self.step_into(action, &mut obs)?;
        Ok(StepResult {
            obs,
            reward: t.reward,
            terminated: t.terminated,
            truncated: t.truncated,
            info: self.step_info(),
        })
    }
    /// Everything needed to put the environment back exactly where it is (see
    /// [`crate::snapshot`]).
    fn snapshot(&self) -> EnvSnapshot;
    /// Put the environment where `snapshot` was taken (replaying the running episode).
    fn restore(&mut self, snapshot: &EnvSnapshot) -> Result<(), EnvError>;
}

/// The part of a [`gym::Env`] implementation every [`Environment`] shares: the error type,
/// the unit boxes of observation and action (every entry in [−1, 1]) and the state as
/// [`EnvSnapshot`] bytes. Used inside `impl gym::Env for …`.
macro_rules! gym_env_from_environment {
    () => {
        type Error = $crate::environment::EnvError;
        fn observation_space(&self) -> gym::BoxSpace {
            gym::BoxSpace::uniform($crate::Environment::observation_len(self), -1.0, 1.0)
        }
        fn action_space(&self) -> gym::BoxSpace {
            gym::BoxSpace::uniform($crate::Environment::action_len(self), -1.0, 1.0)
        }
        fn save_state(&self) -> Option<Vec<u8>> {
            Some($crate::Environment::snapshot(self).to_bytes())
        }
        fn load_state(&mut self, state: &[u8]) -> Result<(), String> {
            let snap = $crate::snapshot::EnvSnapshot::from_bytes(state)?;
            $crate::Environment::restore(self, &snap).map_err(|e| e.to_string())
        }
    };
}
pub(crate) use gym_env_from_environment;
