//! The environment's configuration ([`EnvConfig`], [`InflowConfig`]; the defaults are the paper's
//! and `config/paper.toml` spells them out). Its errors are [`ConfigError`]s, each naming the
//! offending key as it is spelled in the TOML configuration.

use crate::config_error::ConfigError;
use crate::error_config::ErrorConfig;
use crate::observation::{ObservationLayout, ObservationScale};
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
#[derive(Clone, PartialEq, Serialize, Deserialize)]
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
    /// The anchored observation (docs/decisions.md#the-anchored-observation): the full sensed
    /// history, read at every step, followed by the **anchor**, step 0's sensed reading of every
    /// turbine (the reading the protagonist first acts on; 4 values per turbine scaled like
    /// the signals), held for the whole episode. Under the paper's threat model the anchor is
    /// nearly true; in a turning wind the history still follows the wind. Layout in
    /// [`crate::observation`]. Exclusive with `sense_once` and `sense_first`; off in the paper,
    /// and left out of a serialised configuration (and of the `Debug` form) when off.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub anchor: bool,
    /// Time constant τ (s, > 0) of a wind-direction estimate appended per turbine after the
    /// anchor: WindGym's circular EWMA of the sensed wind direction, updated once per reading
    /// ([`crate::wd_estimate`]), scaled like the wind direction. It reads every step, so it is
    /// refused with `sense_once` and `sense_first`. Unset in the paper, and then left out of
    /// a serialised configuration (and of the `Debug` form).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wd_ewma_s: Option<f64>,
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
            anchor: false,
            wd_ewma_s: None,
            seed: 0,
            inflow_seed: None,
        }
    }
}

/// The `Debug` form keys the hashes that stored evaluations are reused by
/// (`eval::run_dir::inputs_hash`): it is the derived form, field by field, except that `anchor`
/// and `wd_ewma_s` appear only when set, as they appear in a serialised configuration only
/// when set, so every configuration made before they existed keeps its form (and its stored
/// results). Tested against a derived copy of the struct as it was.
impl std::fmt::Debug for EnvConfig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut d = f.debug_struct("EnvConfig");
        d.field("twin", &self.twin)
            .field("inflow", &self.inflow)
            .field("episode_steps", &self.episode_steps)
            .field("history", &self.history)
            .field("scale", &self.scale)
            .field("errors", &self.errors)
            .field("proprioception", &self.proprioception)
            .field("sense_once", &self.sense_once)
            .field("sense_first", &self.sense_first);
        if self.anchor {
            d.field("anchor", &self.anchor);
        }
        if let Some(tau) = &self.wd_ewma_s {
            d.field("wd_ewma_s", tau);
        }
        d.field("seed", &self.seed)
            .field("inflow_seed", &self.inflow_seed)
            .finish()
    }
}

impl EnvConfig {
    /// Where each block of the observation for `n_turbines` starts (layout in
    /// [`crate::observation`]): the sensed history (4 signals × (history + 1) per turbine), then
    /// the anchor (4 per turbine), the wind-direction estimate (1 per turbine) and own yaw
    /// (1 per turbine, proprioception), each where on.
    pub fn observation_layout(&self, n_turbines: usize) -> ObservationLayout {
        ObservationLayout::new(
            n_turbines,
            self.history,
            self.anchor,
            self.wd_ewma_s.is_some(),
            self.proprioception,
        )
    }

    /// The observation's length for `n_turbines`: the sensed history (4 signals × (history + 1)
    /// per turbine), plus 4 anchor values per turbine with `anchor`, one wind-direction estimate
    /// per turbine with `wd_ewma_s` and one own-yaw value per turbine with proprioception.
    pub fn observation_len(&self, n_turbines: usize) -> usize {
        self.observation_layout(n_turbines).total_len()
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
        for (on, other) in [
            (self.sense_once, "sense_once"),
            (self.sense_first, "sense_first"),
        ] {
            if self.anchor && on {
                return Err(ConfigError::new(
                    "anchor",
                    format!(
                        "reads every step and holds step 0's reading beside it; set anchor or {other}, not both"
                    ),
                ));
            }
            if self.wd_ewma_s.is_some() && on {
                return Err(ConfigError::new(
                    "wd_ewma_s",
                    format!(
                        "an estimate that reads every step contradicts {other}; unset one of them"
                    ),
                ));
            }
        }
        if let Some(tau) = self.wd_ewma_s {
            if !(tau.is_finite() && tau > 0.0) {
                return Err(ConfigError::new(
                    "wd_ewma_s",
                    format!("must be a finite time constant > 0 s, got {tau}"),
                ));
            }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observation::Signal;

    /// `EnvConfig` as it was before `anchor` and `wd_ewma_s`, with the derived `Debug`.
    mod before {
        use crate::error_config::ErrorConfig;
        use crate::observation::ObservationScale;
        use crate::twin::TwinConfig;

        #[derive(Debug)]
        #[allow(dead_code)] // read by the derived Debug only
        pub struct EnvConfig {
            pub twin: TwinConfig,
            pub inflow: super::InflowConfig,
            pub episode_steps: usize,
            pub history: usize,
            pub scale: ObservationScale,
            pub errors: ErrorConfig,
            pub proprioception: bool,
            pub sense_once: bool,
            pub sense_first: bool,
            pub seed: u64,
            pub inflow_seed: Option<u64>,
        }
    }

    fn before(c: &EnvConfig) -> before::EnvConfig {
        before::EnvConfig {
            twin: c.twin.clone(),
            inflow: c.inflow.clone(),
            episode_steps: c.episode_steps,
            history: c.history,
            scale: c.scale.clone(),
            errors: c.errors.clone(),
            proprioception: c.proprioception,
            sense_once: c.sense_once,
            sense_first: c.sense_first,
            seed: c.seed,
            inflow_seed: c.inflow_seed,
        }
    }

    /// Off, the new options leave the `Debug` form (which keys stored evaluations) and the
    /// serialised form exactly as they were; on, both show them.
    #[test]
    fn the_anchor_off_leaves_the_debug_and_serialised_forms_unchanged() {
        let mut c = EnvConfig {
            proprioception: true,
            sense_once: true,
            inflow_seed: Some(4),
            ..EnvConfig::default()
        };
        for config in [EnvConfig::default(), c.clone()] {
            let old = before(&config);
            assert_eq!(format!("{config:?}"), format!("{old:?}"));
            assert_eq!(format!("{config:#?}"), format!("{old:#?}"));
            let toml = toml::to_string(&config).unwrap();
            assert!(
                !toml.contains("anchor") && !toml.contains("wd_ewma_s"),
                "{toml}"
            );
        }
        c.sense_once = false;
        c.anchor = true;
        c.wd_ewma_s = Some(60.0);
        let debug = format!("{c:?}");
        assert!(
            debug.contains("sense_first: false, anchor: true, wd_ewma_s: 60.0, seed: 0"),
            "{debug}"
        );
        let toml = toml::to_string(&c).unwrap();
        assert!(
            toml.contains("anchor = true") && toml.contains("wd_ewma_s = 60.0"),
            "{toml}"
        );
        let round: EnvConfig = toml::from_str(&toml).unwrap();
        assert_eq!(round, c);
    }

    #[test]
    fn the_anchor_and_the_estimate_are_counted_in_the_observation() {
        let mut c = EnvConfig::default();
        assert_eq!(c.observation_len(2), 88);
        c.anchor = true;
        assert_eq!(c.observation_len(2), 88 + 8);
        c.wd_ewma_s = Some(60.0);
        assert_eq!(c.observation_len(2), 88 + 8 + 2);
        c.proprioception = true;
        assert_eq!(c.observation_len(3), 132 + 12 + 3 + 3);
        let l = c.observation_layout(3);
        assert_eq!(l.anchor_index(0, Signal::Ws), Some(132));
        assert_eq!(l.anchor_index(2, Signal::Power), Some(143));
        assert_eq!(l.wd_estimate_index(1), Some(145));
        assert_eq!(l.own_yaw_index(2), Some(149), "own yaw stays last");
        c.anchor = false;
        let l = c.observation_layout(3);
        assert_eq!(l.anchor_index(0, Signal::Ws), None);
        assert_eq!(l.wd_estimate_index(0), Some(132));
        assert_eq!(l.own_yaw_index(0), Some(135));
    }

    #[test]
    fn the_anchor_and_the_estimate_refuse_sensing_once_naming_their_key() {
        let refused = |c: EnvConfig| c.validate().unwrap_err();
        for (once, first) in [(true, false), (false, true)] {
            let c = EnvConfig {
                anchor: true,
                sense_once: once,
                sense_first: first,
                ..EnvConfig::default()
            };
            assert_eq!(refused(c).key, "anchor");
            let c = EnvConfig {
                wd_ewma_s: Some(60.0),
                sense_once: once,
                sense_first: first,
                ..EnvConfig::default()
            };
            assert_eq!(refused(c).key, "wd_ewma_s");
        }
        for tau in [0.0, -5.0, f64::NAN, f64::INFINITY] {
            let e = refused(EnvConfig {
                wd_ewma_s: Some(tau),
                ..EnvConfig::default()
            });
            assert_eq!(e.key, "wd_ewma_s", "{e}");
        }
        let ok = EnvConfig {
            anchor: true,
            wd_ewma_s: Some(60.0),
            proprioception: true,
            ..EnvConfig::default()
        };
        ok.validate().unwrap();
        // The estimate alone, on the plain history, is allowed too.
        EnvConfig {
            wd_ewma_s: Some(60.0),
            ..EnvConfig::default()
        }
        .validate()
        .unwrap();
    }
}
