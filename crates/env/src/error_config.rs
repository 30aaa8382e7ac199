//! The sensor errors a configuration asks for (`[errors]`): each signal's noise σ and bound b,
//! the adversary's rate and signals, and the threat model [`ErrorStart`]; the defaults are the
//! paper's Table 1. The models that apply them are in [`crate::error_models`].

use crate::config_error::ConfigError;
use crate::observation::{Signal, N_SIGNALS};
use serde::{Deserialize, Serialize};

/// The error of one signal: white-noise standard deviation σ and the bound b of the episodic
/// bias (procedural) or of the error state (adversarial).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SignalError {
    /// σ of the white noise added to every reading (signal units).
    pub sigma: f64,
    /// b: bias β ~ U[−b, b] per episode (procedural); error state within ±b (adversarial).
    pub bias: f64,
}

/// Error bounds of all four signals and the adversary's settings; the defaults are the paper's
/// Table 1 (docs/decisions.md#procedural-noise): ws σ 0.5 m/s b 4 m/s; wd σ 2° b 10°; yaw b 20°;
/// power b 0.5 MW.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ErrorConfig {
    /// Wind speed (m/s).
    pub ws: SignalError,
    /// Wind direction (deg).
    pub wd: SignalError,
    /// Yaw (deg).
    pub yaw: SignalError,
    /// Power (W).
    pub power: SignalError,
    /// The adversary's largest error change per agent step, as a fraction of b (paper: 0.1).
    pub adversary_step_fraction: f64,
    /// The signals the adversary may corrupt (paper: all four).
    pub adversary_signals: Vec<String>,
    /// When an adversary's errors start: `zero` (the paper: zero at reset, the adversary acts
    /// from step 0, so the first readings are nearly true) or `adversary` (the persistent
    /// attacker: it also acts on every warm-up reading, so its errors can be at ±b when the
    /// protagonist first acts).
    pub start: ErrorStart,
}

/// When an adversary's error state starts to move; see [`ErrorConfig::start`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ErrorStart {
    /// Zero at reset; the adversary's first move corrupts step 0's reading (the paper).
    #[default]
    Zero,
    /// The adversary moves on every warm-up reading too (the persistent attacker).
    Adversary,
    /// As `Adversary`, and the adversary's first move places its errors anywhere within ±b
    /// (the action times b) instead of moving them by at most f·b: an attacker entrenched
    /// before the episode, whose errors can be at their bounds through the whole history.
    Entrenched,
}

impl ErrorStart {
    /// Whether the adversary moves on the warm-up readings (`Adversary`, `Entrenched`).
    pub fn moves_on_warm_up(self) -> bool {
        self != ErrorStart::Zero
    }
}

impl Default for ErrorConfig {
    fn default() -> Self {
        Self {
            ws: SignalError {
                sigma: 0.5,
                bias: 4.0,
            },
            wd: SignalError {
                sigma: 2.0,
                bias: 10.0,
            },
            yaw: SignalError {
                sigma: 0.0,
                bias: 20.0,
            },
            power: SignalError {
                sigma: 0.0,
                bias: 0.5e6,
            },
            adversary_step_fraction: 0.1,
            adversary_signals: Signal::ALL.iter().map(|s| s.name().to_string()).collect(),
            start: ErrorStart::Zero,
        }
    }
}

impl ErrorConfig {
    /// Every bound zero: procedural and adversarial models then sense the truth.
    pub fn zero() -> Self {
        let z = SignalError {
            sigma: 0.0,
            bias: 0.0,
        };
        Self {
            ws: z,
            wd: z,
            yaw: z,
            power: z,
            ..Self::default()
        }
    }

    /// The setting of `signal`.
    pub fn signal(&self, signal: Signal) -> SignalError {
        match signal {
            Signal::Ws => self.ws,
            Signal::Wd => self.wd,
            Signal::Yaw => self.yaw,
            Signal::Power => self.power,
        }
    }

    /// Reject negative or non-finite bounds, a step fraction outside (0, 1] and unknown signal
    /// names, naming the key (under `errors.`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        for s in Signal::ALL {
            let e = self.signal(s);
            for (field, v) in [("sigma", e.sigma), ("bias", e.bias)] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(ConfigError::new(
                        format!("errors.{}.{field}", s.name()),
                        format!("must be finite and ≥ 0, got {v}"),
                    ));
                }
            }
        }
        let f = self.adversary_step_fraction;
        if !(f.is_finite() && f > 0.0 && f <= 1.0) {
            return Err(ConfigError::new(
                "errors.adversary_step_fraction",
                format!("must be in (0, 1], got {f}"),
            ));
        }
        self.live_signals()?;
        Ok(())
    }

    /// Which signals the adversary may corrupt, indexed by [`Signal`].
    pub fn live_signals(&self) -> Result<[bool; N_SIGNALS], ConfigError> {
        let mut live = [false; N_SIGNALS];
        for name in &self.adversary_signals {
            live[Signal::parse(name, "errors.adversary_signals")? as usize] = true;
        }
        Ok(live)
    }
}
