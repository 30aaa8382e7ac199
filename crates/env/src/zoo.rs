//! The zoo: a pool of error models with one drawn per episode, uniformly or by weights.

use crate::config_error::ConfigError;
use crate::error_models::{EnvRng, ErrorModel};
use crate::observation::Reading;
use rand::distributions::WeightedIndex;
use rand::Rng;
use rand_distr::Distribution;

/// A pool of error models with one drawn per episode: uniformly (Synthetic Self-Play's
/// opponent, docs/decisions.md#arms-race-and-ssp) or by given weights (the Nash-weighted zoo, whose
/// weights are a meta-game's equilibrium mixture). The draw uses the stream the environment passes
/// to [`ErrorModel::reset`], so it is derived from the env seed; a model of weight 0 is never
/// drawn.
pub struct Zoo {
    models: Vec<Box<dyn ErrorModel>>,
    weights: Option<(Vec<f64>, WeightedIndex<f64>)>,
    current: usize,
}

impl Zoo {
    /// A pool with a uniform draw; it must not be empty.
    pub fn new(models: Vec<Box<dyn ErrorModel>>) -> Result<Self, ConfigError> {
        if models.is_empty() {
            return Err(ConfigError::new("zoo", "needs at least one error model"));
        }
        Ok(Self {
            models,
            weights: None,
            current: 0,
        })
    }

    /// A pool drawn by `weights` (one per model, finite, ≥ 0, not all 0; normalised here).
    pub fn weighted(
        models: Vec<Box<dyn ErrorModel>>,
        weights: Vec<f64>,
    ) -> Result<Self, ConfigError> {
        let mut zoo = Self::new(models)?;
        if weights.len() != zoo.models.len() {
            return Err(ConfigError::new(
                "zoo.weights",
                format!(
                    "needs one weight per model ({}), got {}",
                    zoo.models.len(),
                    weights.len()
                ),
            ));
        }
        if let Some(w) = weights.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
            return Err(ConfigError::new(
                "zoo.weights",
                format!("weights must be finite and ≥ 0, got {w}"),
            ));
        }
        let total: f64 = weights.iter().sum();
        if total <= 0.0 {
            return Err(ConfigError::new(
                "zoo.weights",
                "at least one weight must be positive",
            ));
        }
        let weights: Vec<f64> = weights.iter().map(|w| w / total).collect();
        let index = WeightedIndex::new(&weights)
            .map_err(|e| ConfigError::new("zoo.weights", e.to_string()))?;
        zoo.weights = Some((weights, index));
        Ok(zoo)
    }

    /// Index of this episode's model.
    pub fn current(&self) -> usize {
        self.current
    }

    /// Number of models in the pool.
    pub fn len(&self) -> usize {
        self.models.len()
    }

    /// Always false (a zoo is never empty).
    pub fn is_empty(&self) -> bool {
        self.models.is_empty()
    }

    /// The probability of drawing each model (uniform unless built by [`Zoo::weighted`]).
    pub fn probabilities(&self) -> Vec<f64> {
        match &self.weights {
            Some((w, _)) => w.clone(),
            None => vec![1.0 / self.models.len() as f64; self.models.len()],
        }
    }
}

impl ErrorModel for Zoo {
    fn name(&self) -> &str {
        self.models[self.current].name()
    }
    fn reset(&mut self, n_turbines: usize, rng: &mut EnvRng) {
        self.current = match &self.weights {
            Some((_, index)) => index.sample(rng),
            None => rng.gen_range(0..self.models.len()),
        };
        self.models[self.current].reset(n_turbines, rng);
    }
    fn corrupt(&mut self, truth: &[Reading], sensed: &mut [Reading], rng: &mut EnvRng) {
        self.models[self.current].corrupt(truth, sensed, rng)
    }
    fn observe(&mut self, clean_obs: &[f32]) {
        self.models[self.current].observe(clean_obs)
    }
    fn observe_previewed(
        &mut self,
        clean_obs: &[f32],
        preview: &crate::sensing::ObservationPreview<'_>,
    ) {
        self.models[self.current].observe_previewed(clean_obs, preview)
    }
    fn errors(&self) -> &[Reading] {
        self.models[self.current].errors()
    }
}
