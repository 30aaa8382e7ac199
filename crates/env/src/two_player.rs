//! The two-player game (DESIGN §1 "adversary", "reward"; issue 4 item 3): a protagonist steers
//! yaw, an adversary moves the sensor-error state; rewards r and −r.
//!
//! # Timing
//!
//! Both players act simultaneously on what they see at step t — the adversary the clean
//! observation O_t, the protagonist the sensed Ô_t. [`TwoPlayerFarmEnv::step`] then moves the
//! error state by the adversary's action, turns the turbines by the protagonist's action,
//! advances both farms and takes the reading of step t + 1, corrupted by the new error state.
//! It returns O_{t+1} to the adversary and Ô_{t+1} (the same reading, corrupted) to the
//! protagonist. Errors are zero at reset, so the first observation of an episode is clean.
//!
//! The one-player views train one side against the other frozen, with exactly this timing:
//! [`AgainstAdversary`] (the protagonist learns), [`AgainstProtagonist`] (the adversary learns)
//! and [`AgainstZoo`] (the protagonist learns against a per-episode uniform draw of error
//! models, Synthetic Self-Play); a frozen adversary inside a zoo is a
//! [`crate::PolicyAdversary`], which acts with the same timing.

use crate::config::ConfigError;
use crate::error_models::{Adversarial, ErrorModel, Zoo};
use crate::farm_env::{EnvConfig, EnvError, Environment, FarmEnv, StepInfo, StepResult};
use crate::observation::observation_len;
use crate::policy::Policy;
use crate::snapshot::EnvSnapshot;
use physics::{Layout, Turbine};

/// What one two-player step produced.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoPlayerStep {
    /// The sensed observation (the protagonist's).
    pub protagonist_obs: Vec<f32>,
    /// The clean observation of the same step (the adversary's).
    pub adversary_obs: Vec<f32>,
    /// Rewards of the protagonist and the adversary: [r, −r].
    pub rewards: [f64; 2],
    /// Always false.
    pub terminated: bool,
    /// The episode reached its length.
    pub truncated: bool,
    /// Details (true and sensed readings, errors, powers).
    pub info: StepInfo,
}

/// The farm environment with an adversarial error state moved by a second player.
pub struct TwoPlayerFarmEnv {
    env: FarmEnv<Adversarial>,
    /// The adversary's actions since the reset (for snapshots).
    log: Vec<Vec<f32>>,
}

impl TwoPlayerFarmEnv {
    /// The game for `turbine`s at `layout`; the adversary's bounds are `config.errors`.
    pub fn new(turbine: Turbine, layout: Layout, config: EnvConfig) -> Result<Self, ConfigError> {
        let model = Adversarial::new(&config.errors)?;
        Ok(Self {
            env: FarmEnv::new(turbine, layout, config, model)?,
            log: Vec::new(),
        })
    }

    /// The underlying environment (its error model is the adversary's error state).
    pub fn env(&self) -> &FarmEnv<Adversarial> {
        &self.env
    }

    /// Observation length of either player (88 for 2 turbines).
    pub fn observation_len(&self) -> usize {
        observation_len(self.env.n_turbines(), self.env.config().history)
    }

    /// Protagonist action length: one per turbine.
    pub fn protagonist_action_len(&self) -> usize {
        self.env.n_turbines()
    }

    /// Adversary action length: one per turbine and signal (8 for 2 turbines).
    pub fn adversary_action_len(&self) -> usize {
        Adversarial::action_len(self.env.n_turbines())
    }

    /// Start an episode; returns [protagonist (sensed), adversary (clean)] observations, which
    /// are equal because the errors start at zero.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<([Vec<f32>; 2], StepInfo), EnvError> {
        let (obs, info) = self.env.reset(seed)?;
        self.log.clear();
        Ok(([obs, info.clean_obs.clone()], info))
    }

    /// One simultaneous step (see the module docs for the timing).
    pub fn step(
        &mut self,
        protagonist: &[f32],
        adversary: &[f32],
    ) -> Result<TwoPlayerStep, EnvError> {
        self.env.check_action(protagonist, "protagonist")?;
        let expected = self.adversary_action_len();
        if adversary.len() != expected {
            return Err(EnvError::ActionLength {
                who: "adversary",
                expected,
                got: adversary.len(),
            });
        }
        if let Some(index) = adversary.iter().position(|a| !a.is_finite()) {
            return Err(EnvError::NonFiniteAction {
                who: "adversary",
                index,
            });
        }
        self.env.model_mut().apply_action(adversary);
        self.log.push(adversary.to_vec());
        let r = self.env.step(protagonist)?;
        Ok(TwoPlayerStep {
            protagonist_obs: r.obs,
            adversary_obs: r.info.clean_obs.clone(),
            rewards: [r.reward, -r.reward],
            terminated: r.terminated,
            truncated: r.truncated,
            info: r.info,
        })
    }
}

impl TwoPlayerFarmEnv {
    /// The snapshot of the game (both players' actions since the reset).
    pub fn snapshot(&self) -> EnvSnapshot {
        EnvSnapshot {
            adversary_actions: self.log.clone(),
            ..self.env.snapshot()
        }
    }

    /// Restore a snapshot of [`TwoPlayerFarmEnv::snapshot`] by replaying the episode.
    pub fn restore(&mut self, snapshot: &EnvSnapshot) -> Result<(), EnvError> {
        if snapshot.adversary_actions.len() != snapshot.actions.len() {
            return Err(EnvError::Snapshot(format!(
                "{} protagonist but {} adversary actions",
                snapshot.actions.len(),
                snapshot.adversary_actions.len()
            )));
        }
        let adv = &snapshot.adversary_actions;
        let len = self.adversary_action_len();
        if let Some(a) = adv.iter().find(|a| a.len() != len) {
            return Err(EnvError::Snapshot(format!(
                "adversary action of {} entries, expected {len}",
                a.len()
            )));
        }
        self.env
            .replay(snapshot, |env, k| env.model_mut().apply_action(&adv[k]))?;
        self.log = adv.clone();
        Ok(())
    }
}

/// The protagonist learns; the errors come from a frozen adversary policy acting on the clean
/// observation (deterministically).
pub struct AgainstAdversary<P> {
    game: TwoPlayerFarmEnv,
    adversary: P,
    clean: Vec<f32>,
    action: Vec<f32>,
}

impl<P: Policy> AgainstAdversary<P> {
    /// `adversary` plays the error state of `game`.
    pub fn new(game: TwoPlayerFarmEnv, adversary: P) -> Self {
        let action = vec![0.0; game.adversary_action_len()];
        Self {
            game,
            adversary,
            clean: Vec::new(),
            action,
        }
    }

    /// The game.
    pub fn game(&self) -> &TwoPlayerFarmEnv {
        &self.game
    }
}

impl<P: Policy> Environment for AgainstAdversary<P> {
    fn observation_len(&self) -> usize {
        self.game.observation_len()
    }
    fn action_len(&self) -> usize {
        self.game.protagonist_action_len()
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f32>, StepInfo), EnvError> {
        let ([sensed, clean], info) = self.game.reset(seed)?;
        self.clean = clean;
        Ok((sensed, info))
    }
    fn step(&mut self, action: &[f32]) -> Result<StepResult, EnvError> {
        self.game.env.check_action(action, "protagonist")?;
        self.adversary.act(&self.clean, &mut self.action);
        let s = self.game.step(action, &self.action)?;
        self.clean = s.adversary_obs;
        Ok(StepResult {
            obs: s.protagonist_obs,
            reward: s.rewards[0],
            terminated: s.terminated,
            truncated: s.truncated,
            info: s.info,
        })
    }
    fn snapshot(&self) -> EnvSnapshot {
        self.game.snapshot()
    }
    fn restore(&mut self, snapshot: &EnvSnapshot) -> Result<(), EnvError> {
        self.game.restore(snapshot)?;
        self.clean = self.game.env.clean_observation().to_vec();
        Ok(())
    }
}

/// The adversary learns against a frozen protagonist policy acting on the sensed observation;
/// it observes the clean observation and is rewarded −r.
pub struct AgainstProtagonist<P> {
    game: TwoPlayerFarmEnv,
    protagonist: P,
    sensed: Vec<f32>,
    action: Vec<f32>,
}

impl<P: Policy> AgainstProtagonist<P> {
    /// `protagonist` steers the farm of `game`.
    pub fn new(game: TwoPlayerFarmEnv, protagonist: P) -> Self {
        let action = vec![0.0; game.protagonist_action_len()];
        Self {
            game,
            protagonist,
            sensed: Vec::new(),
            action,
        }
    }

    /// The game.
    pub fn game(&self) -> &TwoPlayerFarmEnv {
        &self.game
    }
}

impl<P: Policy> Environment for AgainstProtagonist<P> {
    fn observation_len(&self) -> usize {
        self.game.observation_len()
    }
    fn action_len(&self) -> usize {
        self.game.adversary_action_len()
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f32>, StepInfo), EnvError> {
        let ([sensed, clean], info) = self.game.reset(seed)?;
        self.sensed = sensed;
        Ok((clean, info))
    }
    fn step(&mut self, action: &[f32]) -> Result<StepResult, EnvError> {
        self.game.env.check_action(&self.action, "protagonist")?;
        self.protagonist.act(&self.sensed, &mut self.action);
        let s = self.game.step(&self.action, action)?;
        self.sensed = s.protagonist_obs;
        Ok(StepResult {
            obs: s.adversary_obs,
            reward: s.rewards[1],
            terminated: s.terminated,
            truncated: s.truncated,
            info: s.info,
        })
    }
    fn snapshot(&self) -> EnvSnapshot {
        self.game.snapshot()
    }
    fn restore(&mut self, snapshot: &EnvSnapshot) -> Result<(), EnvError> {
        self.game.restore(snapshot)?;
        self.sensed = self.game.env.observation().to_vec();
        Ok(())
    }
}

/// The protagonist learns against a pool of error models, one drawn uniformly per episode
/// (Synthetic Self-Play: procedural noise plus frozen adversaries as
/// [`crate::PolicyAdversary`]).
pub type AgainstZoo = FarmEnv<Zoo>;

impl AgainstZoo {
    /// The zoo environment; the draw comes from the env's noise stream (seeded by the env).
    pub fn against_zoo(
        turbine: Turbine,
        layout: Layout,
        config: EnvConfig,
        models: Vec<Box<dyn ErrorModel>>,
    ) -> Result<Self, ConfigError> {
        FarmEnv::new(turbine, layout, config, Zoo::new(models)?)
    }
}
