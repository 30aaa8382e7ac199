//! PPO hyper-parameters, with Stable-Baselines3's defaults, and their validation.

use crate::error::{config_err, Result};
use crate::sa_ppo::SaPpoConfig;
use serde::{Deserialize, Serialize};

/// Every PPO hyper-parameter. Defaults are SB3 2.x `PPO("MlpPolicy")` except the network width,
/// which follows windarena's docs/decisions.md#ppo (actor and critic 2×128 tanh, as WindGym's
/// protagonist).
///
/// Serialises to JSON/TOML field by field; missing fields take the defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PpoConfig {
    /// Steps per environment per rollout (SB3 `n_steps`, default 2048; windarena's paper runs use 512).
    pub n_steps: usize,
    /// Minibatch size (SB3 `batch_size`, 64).
    pub batch_size: usize,
    /// Passes over the rollout per update (SB3 `n_epochs`, 10).
    pub n_epochs: usize,
    /// Discount γ (0.99).
    pub gamma: f32,
    /// GAE λ (0.95).
    pub gae_lambda: f32,
    /// PPO clip range ε for the probability ratio (0.2).
    pub clip_range: f32,
    /// Normalise advantages per minibatch, `(A − mean) / (std + 1e-8)` (true).
    pub normalize_advantage: bool,
    /// Entropy-bonus coefficient (SB3 default 0.0; windarena's protagonist uses 0.01).
    pub ent_coef: f32,
    /// Value-loss coefficient on the plain MSE (0.5).
    pub vf_coef: f32,
    /// Global gradient-norm clip over actor, critic and log-std (0.5); `None` disables it.
    pub max_grad_norm: Option<f32>,
    /// Adam learning rate (3e-4, constant).
    pub learning_rate: f32,
    /// Adam ε (SB3 passes 1e-5).
    pub adam_eps: f32,
    /// Adam β₁ (0.9).
    pub adam_beta1: f32,
    /// Adam β₂ (0.999).
    pub adam_beta2: f32,
    /// Hidden layer widths of the actor MLP ([128, 128]).
    pub actor_hidden: Vec<usize>,
    /// Hidden layer widths of the critic MLP ([128, 128]).
    pub critic_hidden: Vec<usize>,
    /// Initial value of the state-independent log-std (0.0).
    pub log_std_init: f32,
    /// Seed for weight initialisation, action sampling and minibatch shuffling.
    pub seed: u64,
    /// SA-PPO's smoothness regulariser ([`crate::sa_ppo`]); off (κ = 0) by default.
    pub sa_ppo: SaPpoConfig,
    /// A recurrent actor (observation → GRU → actor MLP → μ, [`crate::recurrent`]); `None`, the
    /// default, is the feed-forward actor. Absent from the JSON when `None`, so configs and
    /// checkpoints written before it existed read and write unchanged.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recurrent: Option<RecurrentConfig>,
}

/// The recurrent actor's settings ([`PpoConfig::recurrent`]): the GRU's width and the length
/// of the chunks the update backpropagates through.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecurrentConfig {
    /// Width of the GRU's state, which is also the actor MLP's input width (64).
    pub hidden: usize,
    /// Steps per backpropagation-through-time chunk (16): each env's rollout is cut into chunks
    /// of this many consecutive steps, a minibatch is `batch_size / seq_len` whole chunks, and
    /// no gradient flows between chunks. `n_steps` and `batch_size` must be multiples of it.
    pub seq_len: usize,
}

impl Default for RecurrentConfig {
    fn default() -> Self {
        Self {
            hidden: 64,
            seq_len: 16,
        }
    }
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            n_steps: 2048,
            batch_size: 64,
            n_epochs: 10,
            gamma: 0.99,
            gae_lambda: 0.95,
            clip_range: 0.2,
            normalize_advantage: true,
            ent_coef: 0.0,
            vf_coef: 0.5,
            max_grad_norm: Some(0.5),
            learning_rate: 3e-4,
            adam_eps: 1e-5,
            adam_beta1: 0.9,
            adam_beta2: 0.999,
            actor_hidden: vec![128, 128],
            critic_hidden: vec![128, 128],
            log_std_init: 0.0,
            seed: 0,
            sa_ppo: SaPpoConfig::default(),
            recurrent: None,
        }
    }
}

fn unit_interval(field: &'static str, v: f32) -> Result<()> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(config_err(field, format!("must be in [0, 1], got {v}")))
    }
}

fn positive(field: &'static str, v: f32) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(config_err(
            field,
            format!("must be finite and > 0, got {v}"),
        ))
    }
}

fn non_negative(field: &'static str, v: f32) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(config_err(
            field,
            format!("must be finite and >= 0, got {v}"),
        ))
    }
}

impl PpoConfig {
    /// Rollout size: `n_steps × n_envs` transitions per update.
    pub fn rollout_size(&self, n_envs: usize) -> usize {
        self.n_steps * n_envs
    }

    /// Check every field for a learner that will collect from `n_envs` environments.
    ///
    /// The error names the field (e.g. `batch_size` larger than the rollout, `n_epochs` 0).
    pub fn validate(&self, n_envs: usize) -> Result<()> {
        if n_envs == 0 {
            return Err(config_err("n_envs", "must be at least 1"));
        }
        if self.n_steps == 0 {
            return Err(config_err("n_steps", "must be at least 1"));
        }
        if self.batch_size < 2 {
            return Err(config_err(
                "batch_size",
                format!(
                    "must be at least 2 (advantage normalisation needs 2 samples), got {}",
                    self.batch_size
                ),
            ));
        }
        let rollout = self.rollout_size(n_envs);
        if self.batch_size > rollout {
            return Err(config_err(
                "batch_size",
                format!(
                    "{} is larger than the rollout ({} steps × {} envs = {}); lower it or raise n_steps",
                    self.batch_size, self.n_steps, n_envs, rollout
                ),
            ));
        }
        if self.n_epochs == 0 {
            return Err(config_err("n_epochs", "must be at least 1"));
        }
        unit_interval("gamma", self.gamma)?;
        unit_interval("gae_lambda", self.gae_lambda)?;
        positive("clip_range", self.clip_range)?;
        non_negative("ent_coef", self.ent_coef)?;
        non_negative("vf_coef", self.vf_coef)?;
        if let Some(g) = self.max_grad_norm {
            positive("max_grad_norm", g)?;
        }
        positive("learning_rate", self.learning_rate)?;
        positive("adam_eps", self.adam_eps)?;
        if !(0.0..1.0).contains(&self.adam_beta1) {
            return Err(config_err(
                "adam_beta1",
                format!("must be in [0, 1), got {}", self.adam_beta1),
            ));
        }
        if !(0.0..1.0).contains(&self.adam_beta2) {
            return Err(config_err(
                "adam_beta2",
                format!("must be in [0, 1), got {}", self.adam_beta2),
            ));
        }
        if self.actor_hidden.contains(&0) {
            return Err(config_err("actor_hidden", "layer widths must be positive"));
        }
        if self.critic_hidden.contains(&0) {
            return Err(config_err("critic_hidden", "layer widths must be positive"));
        }
        if !self.log_std_init.is_finite() {
            return Err(config_err("log_std_init", "must be finite"));
        }
        if let Some(r) = &self.recurrent {
            r.validate(self)?;
        }
        Ok(())
    }
}

impl RecurrentConfig {
    /// Check the settings against the rest of `config`, naming the bad field.
    fn validate(&self, config: &PpoConfig) -> Result<()> {
        if self.hidden == 0 {
            return Err(config_err("recurrent.hidden", "must be at least 1"));
        }
        if self.seq_len == 0 {
            return Err(config_err("recurrent.seq_len", "must be at least 1"));
        }
        if config.n_steps % self.seq_len != 0 {
            return Err(config_err(
                "recurrent.seq_len",
                format!(
                    "{} does not divide n_steps {} (each env's rollout is cut into whole chunks)",
                    self.seq_len, config.n_steps
                ),
            ));
        }
        if config.batch_size % self.seq_len != 0 {
            return Err(config_err(
                "recurrent.seq_len",
                format!(
                    "{} does not divide batch_size {} (a minibatch is whole chunks)",
                    self.seq_len, config.batch_size
                ),
            ));
        }
        if config.sa_ppo.is_on() {
            return Err(config_err(
                "recurrent",
                "cannot be combined with SA-PPO (sa_ppo.kappa > 0) yet: its regulariser \
                 perturbs one observation of a feed-forward actor",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RlError;

    fn field_of(e: RlError) -> &'static str {
        match e {
            RlError::Config { field, .. } => field,
            other => panic!("expected a config error, got {other}"),
        }
    }

    #[test]
    fn defaults_are_valid_and_sb3() {
        let c = PpoConfig::default();
        c.validate(1).unwrap();
        assert_eq!((c.n_steps, c.batch_size, c.n_epochs), (2048, 64, 10));
        assert_eq!(
            (c.gamma, c.gae_lambda, c.clip_range, c.vf_coef),
            (0.99, 0.95, 0.2, 0.5)
        );
        assert_eq!(
            (c.max_grad_norm, c.learning_rate, c.adam_eps),
            (Some(0.5), 3e-4, 1e-5)
        );
    }

    #[test]
    fn batch_larger_than_rollout_names_batch_size() {
        let c = PpoConfig {
            n_steps: 16,
            batch_size: 64,
            ..Default::default()
        };
        let e = c.validate(2).unwrap_err();
        assert!(
            e.to_string().contains("batch_size") && e.to_string().contains("32"),
            "{e}"
        );
        assert_eq!(field_of(e), "batch_size");
        c.validate(4).unwrap();
    }

    #[test]
    fn each_bad_field_is_named() {
        let bad: Vec<(PpoConfig, &str)> = vec![
            (
                PpoConfig {
                    n_epochs: 0,
                    ..Default::default()
                },
                "n_epochs",
            ),
            (
                PpoConfig {
                    n_steps: 0,
                    ..Default::default()
                },
                "n_steps",
            ),
            (
                PpoConfig {
                    gamma: 1.5,
                    ..Default::default()
                },
                "gamma",
            ),
            (
                PpoConfig {
                    gae_lambda: -0.1,
                    ..Default::default()
                },
                "gae_lambda",
            ),
            (
                PpoConfig {
                    clip_range: 0.0,
                    ..Default::default()
                },
                "clip_range",
            ),
            (
                PpoConfig {
                    learning_rate: f32::NAN,
                    ..Default::default()
                },
                "learning_rate",
            ),
            (
                PpoConfig {
                    max_grad_norm: Some(-1.0),
                    ..Default::default()
                },
                "max_grad_norm",
            ),
            (
                PpoConfig {
                    actor_hidden: vec![64, 0],
                    ..Default::default()
                },
                "actor_hidden",
            ),
            (
                PpoConfig {
                    batch_size: 1,
                    ..Default::default()
                },
                "batch_size",
            ),
        ];
        for (c, f) in bad {
            assert_eq!(field_of(c.validate(1).unwrap_err()), f);
        }
    }

    #[test]
    fn the_recurrent_settings_are_checked_and_absent_by_default() {
        let r = |hidden, seq_len| PpoConfig {
            recurrent: Some(RecurrentConfig { hidden, seq_len }),
            ..Default::default()
        };
        r(64, 16).validate(1).unwrap();
        assert_eq!(r(64, 16).recurrent, Some(RecurrentConfig::default()));
        for (c, f) in [
            (r(0, 16), "recurrent.hidden"),
            (r(64, 0), "recurrent.seq_len"),
            (r(64, 48), "recurrent.seq_len"),
            (
                PpoConfig {
                    batch_size: 80,
                    ..r(64, 32)
                },
                "recurrent.seq_len",
            ),
            (
                PpoConfig {
                    sa_ppo: SaPpoConfig {
                        kappa: 0.1,
                        ..Default::default()
                    },
                    ..r(64, 16)
                },
                "recurrent",
            ),
        ] {
            assert_eq!(field_of(c.validate(1).unwrap_err()), f);
        }
        // Old configs read as feed-forward, and a feed-forward config writes no `recurrent`.
        let c: PpoConfig = serde_json::from_str(r#"{"n_steps": 512}"#).unwrap();
        assert_eq!(c.recurrent, None);
        assert!(!serde_json::to_string(&c).unwrap().contains("recurrent"));
        let c: PpoConfig = serde_json::from_str(r#"{"recurrent": {"seq_len": 8}}"#).unwrap();
        assert_eq!(
            c.recurrent,
            Some(RecurrentConfig {
                hidden: 64,
                seq_len: 8
            })
        );
        let back: PpoConfig = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn serde_roundtrip_and_defaults_for_missing_fields() {
        let c: PpoConfig = serde_json::from_str(r#"{"n_steps": 512, "ent_coef": 0.01}"#).unwrap();
        assert_eq!(c.n_steps, 512);
        assert_eq!(c.batch_size, 64);
        let back: PpoConfig = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
        assert_eq!(back, c);
        assert!(serde_json::from_str::<PpoConfig>(r#"{"n_step": 5}"#).is_err());
    }
}
