//! The environment's configuration ([`EnvConfig`], [`InflowConfig`]; the defaults are the paper's
//! and `config/paper.toml` spells them out). Its errors are [`ConfigError`]s, each naming the
//! offending key as it is spelled in the TOML configuration.

use crate::config_error::ConfigError;
use crate::error_models::ErrorConfig;
use crate::observation::{observation_len, ObservationScale};
use crate::twin::TwinConfig;
use crate::wd_schedule::WdSchedule;
use serde::{Deserialize, Serialize};

/// Inflow of each episode: a uniform draw from each range, or a fixed value when lo = hi.
#[derive(Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InflowConfig {
    /// Free-stream wind speed range [lo, hi] (m/s); paper [6, 7].
    pub ws: [f64; 2],
    /// Wind direction range [lo, hi] (deg, meteorological); paper [267, 273].
    pub wd: [f64; 2],
    /// How the wind turns within an episode from the drawn direction
    /// (docs/physics.md#dwm-a-turning-wind); constant by default (the paper), and then left
    /// out of a serialised configuration.
    #[serde(default, skip_serializing_if = "WdSchedule::is_constant")]
    pub wd_series: WdSchedule,
}

impl Default for InflowConfig {
    fn default() -> Self {
        Self {
            ws: [6.0, 7.0],
            wd: [267.0, 273.0],
            wd_series: WdSchedule::Constant,
        }
    }
}

/// The `Debug` form keys the hashes that stored evaluations are reused by
/// (`eval::run_dir::inputs_hash`): a constant schedule stays out of it, as it stays out of a
/// serialised configuration, so runs made before schedules existed keep their stored results.
impl std::fmt::Debug for InflowConfig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut d = f.debug_struct("InflowConfig");
        d.field("ws", &self.ws).field("wd", &self.wd);
        if !self.wd_series.is_constant() {
            d.field("wd_series", &self.wd_series);
        }
        d.finish()
    }
}

impl InflowConfig {
    /// A fixed inflow (every episode the same).
    pub fn fixed(ws: f64, wd: f64) -> Self {
        Self {
            ws: [ws, ws],
            wd: [wd, wd],
            wd_series: WdSchedule::Constant,
        }
    }
}

/// Configuration of a [`FarmEnv`](crate::FarmEnv); the defaults are the paper's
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
    /// Sense the first reading: the sensed part of the observation holds the episode's first
    /// reading (the first warm-up reading) in every age slot, for the whole episode. It is
    /// sensing once on the one reading the persistent attacker cannot yet have moved by more
    /// than one step's change (docs/decisions.md#sensing-the-first-reading). Exclusive with
    /// `sense_once`; off in the paper, and left out of a serialised configuration when off.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub sense_first: bool,
    /// Seed of the environment's random streams until a `reset(Some(seed))`.
    pub seed: u64,
    /// Seed of the inflow stream (each episode's wind speed and direction draws and its
    /// turbulence realisation) at construction and at every `reset(Some(seed))`, in place of
    /// that seed, which then seeds the sensor errors alone. Unset (the default) one seed sets
    /// both. Evaluation sets it so that its noise draws, other reset seeds, meet the same
    /// turbulence: its cells then differ only in who plays and how the sensors err.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inflow_seed: Option<u64>,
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
            sense_first: false,
            seed: 0,
            inflow_seed: None,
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
        self.inflow.wd_series.validate("inflow.wd_series")?;
        if self.episode_steps == 0 {
            return Err(ConfigError::new(
                "episode_steps",
                "must be at least 1 agent step",
            ));
        }
        if self.sense_first && self.sense_once {
            return Err(ConfigError::new(
                "sense_first",
                "already senses once (on the first reading); set sense_first or sense_once, not both",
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
