//! The adversary's error models: its error state moved by an action each step
//! ([`Adversarial`], what a learning adversary controls) and a frozen adversary policy moving it
//! ([`PolicyAdversary`]). The error model contract and the bounds are in
//! [`crate::error_models`].

use crate::config_error::ConfigError;
use crate::error_config::{ErrorConfig, ErrorStart};
use crate::error_models::{apply, EnvRng, ErrorModel};
use crate::observation::{Reading, Signal, N_SIGNALS};
use crate::policy::Policy;

/// The adversary's error state (docs/decisions.md#adversary): one error per turbine × signal, zero
/// at reset, moved by the action Δε ∈ [−1, 1] (one per turbine × signal, in the order
/// `[T0 ws, T0 wd, T0 yaw, T0 power, T1 ws, …]`) by Δε·f·b per step (f = 0.1) and clipped to ±b;
/// an entrenched attacker's first move after a reset is Δε·b.
/// Every live signal acts, power included (not WindGym's dead power dimension,
/// docs/decisions.md#d3-the-power-error-is-never-applied).
#[derive(Debug, Clone, PartialEq)]
pub struct Adversarial {
    bound: Reading,
    step: Reading,
    /// The first move after a reset is free (`errors.start = "entrenched"`).
    first_free: bool,
    /// Whether the state has moved since the reset.
    moved: bool,
    state: Vec<Reading>,
    errors: Vec<Reading>,
}

impl Adversarial {
    /// From the configuration (validated).
    pub fn new(config: &ErrorConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let live = config.live_signals()?;
        let bound = Signal::ALL.map(|s| {
            if live[s as usize] {
                config.signal(s).bias
            } else {
                0.0
            }
        });
        Ok(Self {
            bound,
            step: bound.map(|b| b * config.adversary_step_fraction),
            first_free: config.start == ErrorStart::Entrenched,
            moved: false,
            state: Vec::new(),
            errors: Vec::new(),
        })
    }

    /// The paper's bounds.
    pub fn paper() -> Self {
        Self::new(&ErrorConfig::default()).expect("the defaults are valid")
    }

    /// Action dimension for `n_turbines`: 4 per turbine.
    pub fn action_len(n_turbines: usize) -> usize {
        N_SIGNALS * n_turbines
    }

    /// Move the error state by one action (clipped to [−1, 1]; a non-finite entry counts as 0).
    ///
    /// # Panics
    /// If `delta` does not hold 4 entries per turbine of the last reset.
    pub fn apply_action(&mut self, delta: &[f32]) {
        assert_eq!(
            delta.len(),
            N_SIGNALS * self.state.len(),
            "one error change per turbine and signal (reset first)"
        );
        let step = self.max_step();
        for (e, d) in self.state.iter_mut().zip(delta.chunks_exact(N_SIGNALS)) {
            *e = moved(e, d, &step, &self.bound);
        }
        self.moved = true;
    }

    /// What the readings `truth` would be sensed as after the move `delta`
    /// ([`Adversarial::apply_action`], then the corruption), without moving: how a white-box
    /// attack weighs a move.
    ///
    /// # Panics
    /// If `delta`, `truth` or `sensed` do not match the turbines of the last reset.
    pub fn sensed_after(&self, delta: &[f32], truth: &[Reading], sensed: &mut [Reading]) {
        let n = self.state.len();
        assert!(
            delta.len() == N_SIGNALS * n && truth.len() == n && sensed.len() == n,
            "one error change per turbine and signal, one reading per turbine (reset first)"
        );
        let step = self.max_step();
        for (((e, d), t), s) in self
            .state
            .iter()
            .zip(delta.chunks_exact(N_SIGNALS))
            .zip(truth)
            .zip(sensed.iter_mut())
        {
            let mut raw = [moved(e, d, &step, &self.bound)];
            apply(std::slice::from_ref(t), &mut raw, std::slice::from_mut(s));
        }
    }

    /// The error state ε per turbine and signal (before yaw confounding), within ±b.
    pub fn state(&self) -> &[Reading] {
        &self.state
    }

    /// The bound b per signal (0 for signals the adversary may not touch).
    pub fn bound(&self) -> &Reading {
        &self.bound
    }

    /// The largest change of the next move: f·b per signal, or b for an entrenched attacker's
    /// first move after a reset.
    pub fn max_step(&self) -> Reading {
        if self.first_free && !self.moved {
            self.bound
        } else {
            self.step
        }
    }
}

/// One turbine's error state `e` after the move `d` (clipped to [−1, 1], a non-finite entry
/// counts as 0) of at most `step`, within ±`bound`.
fn moved(e: &Reading, d: &[f32], step: &Reading, bound: &Reading) -> Reading {
    std::array::from_fn(|s| {
        let a = if d[s].is_finite() {
            f64::from(d[s]).clamp(-1.0, 1.0)
        } else {
            0.0
        };
        (e[s] + a * step[s]).clamp(-bound[s], bound[s])
    })
}

impl ErrorModel for Adversarial {
    fn name(&self) -> &str {
        "adversarial"
    }
    fn reset(&mut self, n_turbines: usize, _rng: &mut EnvRng) {
        self.state = vec![[0.0; N_SIGNALS]; n_turbines];
        self.errors = vec![[0.0; N_SIGNALS]; n_turbines];
        self.moved = false;
    }
    fn corrupt(&mut self, truth: &[Reading], sensed: &mut [Reading], _rng: &mut EnvRng) {
        assert_eq!(self.state.len(), truth.len(), "reset before corrupt");
        self.errors.copy_from_slice(&self.state);
        apply(truth, &mut self.errors, sensed);
    }
    fn errors(&self) -> &[Reading] {
        &self.errors
    }
}

/// An [`Adversarial`] error state driven by a frozen adversary [`Policy`]: at every step of
/// the episode the policy sees the clean observation and its action moves the error state
/// before that step's reading is corrupted (docs/decisions.md#adversary: "sees the true state, acts
/// on the reading of the same step"; the sequential order of [`crate::two_player`]).
pub struct PolicyAdversary<P> {
    errors: Adversarial,
    policy: P,
    name: String,
    action: Vec<f32>,
}

impl<P: Policy> PolicyAdversary<P> {
    /// `policy` drives `errors`; `name` identifies it in reports.
    pub fn new(errors: Adversarial, policy: P, name: impl Into<String>) -> Self {
        Self {
            errors,
            policy,
            name: name.into(),
            action: Vec::new(),
        }
    }

    /// The error state.
    pub fn adversarial(&self) -> &Adversarial {
        &self.errors
    }
}

impl<P: Policy> ErrorModel for PolicyAdversary<P> {
    fn name(&self) -> &str {
        &self.name
    }
    fn reset(&mut self, n_turbines: usize, rng: &mut EnvRng) {
        self.errors.reset(n_turbines, rng);
        self.action = vec![0.0; Adversarial::action_len(n_turbines)];
        self.policy.reset();
    }
    fn corrupt(&mut self, truth: &[Reading], sensed: &mut [Reading], rng: &mut EnvRng) {
        self.errors.corrupt(truth, sensed, rng)
    }
    fn observe(&mut self, clean_obs: &[f32]) {
        self.policy.act(clean_obs, &mut self.action);
        self.errors.apply_action(&self.action);
    }
    fn errors(&self) -> &[Reading] {
        self.errors.errors()
    }
}
