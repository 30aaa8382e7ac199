//! Sensor error models (docs/decisions.md#the-defaults-the-paper-as-intended: "sensing",
//! "procedural noise", "yaw sensor", "adversary"; the paper's Table 1 for the bounds).
//!
//! An [`ErrorModel`] sits between the true readings of an agent step and what the sensors
//! report. It corrupts each reading once, when it is taken ([`ErrorModel::corrupt`]); the
//! environment keeps the sensed readings in its history, so the past is never re-noised
//! (unlike WindGym, docs/decisions.md#d4-one-bias-per-observation-entry,
//! docs/decisions.md#d20-the-current-bias-rewrites-the-history).
//!
//! For every model the yaw sensor is confounded with the wind-direction error of the same
//! turbine: γ̂ = γ + ε_γ − ε_θ, with ε_θ the full wd error of that reading (the yaw is measured
//! relative to the sensed wind direction; docs/decisions.md#yaw-sensor, not WindGym's bias-only
//! docs/decisions.md#d5-yaw-confounded-by-the-bias-only). Sensed wind directions are wrapped into
//! [0°, 360°).

use crate::config_error::ConfigError;
use crate::error_config::ErrorConfig;
use crate::observation::{Reading, Signal, N_SIGNALS};
use crate::sensing::ObservationPreview;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// The random stream type of the environment (every stream is derived from the env seed).
pub type EnvRng = ChaCha8Rng;

/// A sensor error model (see the module docs).
pub trait ErrorModel: Send {
    /// A short name for reports (`clean`, `procedural`, `adversarial`, …).
    fn name(&self) -> &str;
    /// Start an episode for `n_turbines`: draw episodic biases, zero error states.
    fn reset(&mut self, n_turbines: usize, rng: &mut EnvRng);
    /// Corrupt one agent step's true readings (one per turbine) into `sensed`.
    fn corrupt(&mut self, truth: &[Reading], sensed: &mut [Reading], rng: &mut EnvRng);
    /// See the clean observation of the step whose reading is about to be corrupted: a frozen
    /// adversary moves its error state here. Not called for the warm-up readings before step
    /// 0. Default: nothing.
    fn observe(&mut self, _clean_obs: &[f32]) {}
    /// [`ErrorModel::observe`], shown as well how the protagonist's observation would read for
    /// any sensed reading of this step (`preview`): a white-box attack ([`crate::white_box`])
    /// weighs its move with it. What the environment calls; default: `observe`.
    fn observe_previewed(&mut self, clean_obs: &[f32], _preview: &ObservationPreview<'_>) {
        self.observe(clean_obs)
    }
    /// The errors of the last corrupted reading, sensed − true per turbine and signal (the yaw
    /// entry includes the −ε_θ confounding; wd before wrapping).
    fn errors(&self) -> &[Reading];
}

impl<M: ErrorModel + ?Sized> ErrorModel for Box<M> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn reset(&mut self, n_turbines: usize, rng: &mut EnvRng) {
        (**self).reset(n_turbines, rng)
    }
    fn corrupt(&mut self, truth: &[Reading], sensed: &mut [Reading], rng: &mut EnvRng) {
        (**self).corrupt(truth, sensed, rng)
    }
    fn observe(&mut self, clean_obs: &[f32]) {
        (**self).observe(clean_obs)
    }
    fn observe_previewed(&mut self, clean_obs: &[f32], preview: &ObservationPreview<'_>) {
        (**self).observe_previewed(clean_obs, preview)
    }
    fn errors(&self) -> &[Reading] {
        (**self).errors()
    }
}

/// sensed = truth + error with the yaw error confounded (ε_γ − ε_θ) and wd wrapped into
/// [0, 360). `raw` holds the per-signal errors ε; on return it holds the applied ones.
pub(crate) fn apply(truth: &[Reading], raw: &mut [Reading], sensed: &mut [Reading]) {
    let (ws, wd, yaw, p) = (
        Signal::Ws as usize,
        Signal::Wd as usize,
        Signal::Yaw as usize,
        Signal::Power as usize,
    );
    for ((t, e), s) in truth.iter().zip(raw.iter_mut()).zip(sensed.iter_mut()) {
        e[yaw] -= e[wd];
        s[ws] = t[ws] + e[ws];
        s[wd] = (t[wd] + e[wd]).rem_euclid(360.0);
        s[yaw] = t[yaw] + e[yaw];
        s[p] = t[p] + e[p];
    }
}

/// Perfect sensors.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Clean {
    errors: Vec<Reading>,
}

impl Clean {
    /// Perfect sensors.
    pub fn new() -> Self {
        Self::default()
    }
}

impl ErrorModel for Clean {
    fn name(&self) -> &str {
        "clean"
    }
    fn reset(&mut self, n_turbines: usize, _rng: &mut EnvRng) {
        self.errors = vec![[0.0; N_SIGNALS]; n_turbines];
    }
    fn corrupt(&mut self, truth: &[Reading], sensed: &mut [Reading], _rng: &mut EnvRng) {
        sensed.copy_from_slice(truth);
        self.errors.resize(truth.len(), [0.0; N_SIGNALS]);
    }
    fn errors(&self) -> &[Reading] {
        &self.errors
    }
}

/// The paper's procedural noise x̂ = x + N(0, σ) + β (docs/decisions.md#procedural-noise): per
/// sensor (turbine × signal) one bias β ~ U[−b, b] drawn at reset, plus white noise N(0, σ) drawn
/// for every reading.
#[derive(Debug, Clone, PartialEq)]
pub struct Procedural {
    sigma: Reading,
    bound: Reading,
    bias: Vec<Reading>,
    errors: Vec<Reading>,
}

impl Procedural {
    /// From the configuration (validated: negative bounds are rejected naming the key).
    pub fn new(config: &ErrorConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self {
            sigma: Signal::ALL.map(|s| config.signal(s).sigma),
            bound: Signal::ALL.map(|s| config.signal(s).bias),
            bias: Vec::new(),
            errors: Vec::new(),
        })
    }

    /// The paper's Table 1.
    pub fn paper() -> Self {
        Self::new(&ErrorConfig::default()).expect("the defaults are valid")
    }

    /// This episode's bias per turbine and signal (before yaw confounding).
    pub fn bias(&self) -> &[Reading] {
        &self.bias
    }

    /// White-noise σ per signal.
    pub fn sigma(&self) -> &Reading {
        &self.sigma
    }
}

impl ErrorModel for Procedural {
    fn name(&self) -> &str {
        "procedural"
    }
    fn reset(&mut self, n_turbines: usize, rng: &mut EnvRng) {
        let bound = self.bound;
        self.bias = (0..n_turbines)
            .map(|_| bound.map(|b| if b > 0.0 { rng.gen_range(-b..=b) } else { 0.0 }))
            .collect();
        self.errors = vec![[0.0; N_SIGNALS]; n_turbines];
    }
    fn corrupt(&mut self, truth: &[Reading], sensed: &mut [Reading], rng: &mut EnvRng) {
        assert_eq!(self.bias.len(), truth.len(), "reset before corrupt");
        for (e, b) in self.errors.iter_mut().zip(&self.bias) {
            for s in 0..N_SIGNALS {
                let white = if self.sigma[s] > 0.0 {
                    let n: f64 = StandardNormal.sample(rng);
                    self.sigma[s] * n
                } else {
                    0.0
                };
                e[s] = b[s] + white;
            }
        }
        apply(truth, &mut self.errors, sensed);
    }
    fn errors(&self) -> &[Reading] {
        &self.errors
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adversary::Adversarial;
    use crate::error_config::SignalError;
    use crate::zoo::Zoo;
    use rand::SeedableRng;

    fn truth() -> Vec<Reading> {
        vec![[6.5, 270.0, 0.0, 371e3], [2.9, 270.0, 0.0, 0.0]]
    }

    #[test]
    fn procedural_bias_is_per_sensor_and_fixed_for_the_episode() {
        let mut rng = EnvRng::seed_from_u64(1);
        let mut m = Procedural::new(&ErrorConfig {
            ws: SignalError {
                sigma: 0.0,
                bias: 4.0,
            },
            wd: SignalError {
                sigma: 0.0,
                bias: 10.0,
            },
            ..ErrorConfig::default()
        })
        .unwrap();
        m.reset(2, &mut rng);
        let mut a = vec![[0.0; 4]; 2];
        let mut b = vec![[0.0; 4]; 2];
        m.corrupt(&truth(), &mut a, &mut rng);
        m.corrupt(&truth(), &mut b, &mut rng);
        assert_eq!(a, b, "no white noise: the same bias every reading");
        let bias = m.bias().to_vec();
        assert_ne!(bias[0], bias[1], "each turbine has its own sensors");
        // Yaw confounding: γ̂ = γ + β_γ − ε_θ.
        assert!((a[0][2] - (bias[0][2] - bias[0][1])).abs() < 1e-12);
        assert!((a[1][3] - bias[1][3]).abs() < 1e-9);
    }

    #[test]
    fn adversarial_state_is_rate_limited_and_bounded() {
        let mut rng = EnvRng::seed_from_u64(1);
        let mut m = Adversarial::paper();
        m.reset(2, &mut rng);
        let mut s = vec![[0.0; 4]; 2];
        m.corrupt(&truth(), &mut s, &mut rng);
        assert_eq!(s, truth(), "zero at reset");
        for _ in 0..15 {
            m.apply_action(&[1.0, 5.0, -1.0, 0.5, 0.0, f32::NAN, 0.0, -1.0]);
        }
        assert_eq!(m.state()[0], [4.0, 10.0, -20.0, 0.5 * 15.0 * 0.05e6]);
        assert_eq!(m.state()[1], [0.0, 0.0, 0.0, -0.5e6]);
        m.corrupt(&truth(), &mut s, &mut rng);
        assert_eq!(s[0][2], -30.0, "yaw error −20° minus the wd error 10°");
        assert_eq!(m.errors()[0][2], -30.0);
    }

    #[test]
    fn bad_bounds_and_signal_names_are_rejected_naming_the_key() {
        let mut c = ErrorConfig::default();
        c.wd.bias = -1.0;
        let e = Procedural::new(&c).unwrap_err();
        assert_eq!(e.key, "errors.wd.bias");
        let c = ErrorConfig {
            adversary_signals: vec!["ws".into(), "pitch".into()],
            ..ErrorConfig::default()
        };
        let e = Adversarial::new(&c).unwrap_err();
        assert_eq!(e.key, "errors.adversary_signals");
        assert!(e.to_string().contains("pitch"), "{e}");
    }

    #[test]
    fn dead_signals_stay_clean() {
        let c = ErrorConfig {
            adversary_signals: vec!["ws".into()],
            ..ErrorConfig::default()
        };
        let mut rng = EnvRng::seed_from_u64(1);
        let mut m = Adversarial::new(&c).unwrap();
        m.reset(2, &mut rng);
        m.apply_action(&[1.0; 8]);
        let mut s = vec![[0.0; 4]; 2];
        m.corrupt(&truth(), &mut s, &mut rng);
        assert_eq!(s[0], [6.9, 270.0, 0.0, 371e3]);
    }

    #[test]
    fn a_weighted_zoo_draws_by_its_weights_and_never_a_zero_weight() {
        let models = || -> Vec<Box<dyn ErrorModel>> {
            vec![
                Box::new(Clean::new()),
                Box::new(Procedural::paper()),
                Box::new(Adversarial::paper()),
            ]
        };
        let mut zoo = Zoo::weighted(models(), vec![3.0, 0.0, 1.0]).unwrap();
        assert_eq!(zoo.probabilities(), vec![0.75, 0.0, 0.25]);
        let mut rng = EnvRng::seed_from_u64(5);
        let mut counts = [0usize; 3];
        let mut draws = vec![];
        for _ in 0..20_000 {
            zoo.reset(2, &mut rng);
            counts[zoo.current()] += 1;
            draws.push(zoo.current());
        }
        assert_eq!(counts[1], 0, "weight 0 is never drawn");
        let share = counts[0] as f64 / 20_000.0;
        assert!((share - 0.75).abs() < 0.015, "{counts:?}");
        // The same seed gives the same draws.
        let mut zoo = Zoo::weighted(models(), vec![3.0, 0.0, 1.0]).unwrap();
        let mut rng = EnvRng::seed_from_u64(5);
        let again: Vec<usize> = (0..20_000)
            .map(|_| {
                zoo.reset(2, &mut rng);
                zoo.current()
            })
            .collect();
        assert_eq!(draws, again);
        assert_eq!(
            Zoo::new(models()).unwrap().probabilities(),
            vec![1.0 / 3.0; 3]
        );
    }

    #[test]
    fn bad_zoo_weights_are_rejected_naming_the_key() {
        let models = || -> Vec<Box<dyn ErrorModel>> {
            vec![Box::new(Clean::new()), Box::new(Procedural::paper())]
        };
        for w in [
            vec![1.0],
            vec![0.0, 0.0],
            vec![1.0, -0.5],
            vec![f64::NAN, 1.0],
        ] {
            let e = Zoo::weighted(models(), w.clone()).err().expect("rejected");
            assert_eq!(e.key, "zoo.weights", "{w:?}: {e}");
        }
    }
}
