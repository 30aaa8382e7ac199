//! The two-player game (docs/decisions.md#adversary, docs/decisions.md#reward; issue 4 item 3): a
//! protagonist steers yaw, an adversary moves the sensor-error state; rewards r and −r.
//!
//! # Timing
//!
//! docs/decisions.md#adversary: the adversary "sees the true state, acts on the reading of the same
//! step". At each step t the true reading is taken and the clean observation O_t built; the
//! adversary moves the error state from O_t; the reading is corrupted by the new state into the
//! sensed observation Ô_t; the protagonist acts on Ô_t; both farms advance to t + 1. The error
//! state is zero at reset and the adversary's first move corrupts step 0's reading. This
//! *sequential* order is what [`AgainstAdversary`] (a frozen adversary, the protagonist learns),
//! [`AgainstProtagonist`] (a frozen protagonist, the adversary learns), [`AgainstZoo`] (frozen
//! adversaries as [`crate::PolicyAdversary`]) and the split calls
//! [`TwoPlayerFarmEnv::reset_sequential`], [`TwoPlayerFarmEnv::sense`],
//! [`TwoPlayerFarmEnv::advance`] implement.
//!
//! [`TwoPlayerFarmEnv::step`] is the *simultaneous* form for learners that act at the same
//! time (Self-Play with a parallel two-agent API): one call takes both actions, chosen on
//! O_t and Ô_t; it advances the farms with the protagonist's, moves the error state with the
//! adversary's and senses reading t + 1 with it, returning O_{t+1} and Ô_{t+1}. The adversary's
//! move thus reaches the protagonist one reading later than in the sequential order — the
//! one-step delay WindGym's self-play also has (docs/decisions.md#two-player-step,
//! docs/decisions.md#d12-self-play-budget-and-semantics), inherent to simultaneous moves. Its reset
//! observation is clean (no adversary move before step 0). With the persistent attacker the
//! simultaneous episode opens instead with one step per reading before control starts (the
//! warm-up readings, then step 0's), in which only the adversary's move counts.

use crate::adversary::{Adversarial, PolicyAdversary};
use crate::config::EnvConfig;
use crate::config_error::ConfigError;
use crate::environment::{gym_env_from_environment, EnvError, Environment, StepInfo};
use crate::error_models::ErrorModel;
use crate::farm_env::FarmEnv;
use crate::policy::Policy;
use crate::snapshot::EnvSnapshot;
use crate::zoo::Zoo;
use physics::{Layout, Turbine};
use std::sync::Arc;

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
    /// The adversary's action before each sensed reading since the reset (for snapshots).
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
        self.env.config().observation_len(self.env.n_turbines())
    }

    /// Protagonist action length: one per turbine.
    pub fn protagonist_action_len(&self) -> usize {
        self.env.n_turbines()
    }

    /// Adversary action length: one per turbine and signal (8 for 2 turbines).
    pub fn adversary_action_len(&self) -> usize {
        Adversarial::action_len(self.env.n_turbines())
    }

    fn check_adversary(&self, adversary: &[f32]) -> Result<(), EnvError> {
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
        Ok(())
    }

    fn move_errors(&mut self, adversary: &[f32]) {
        self.env.model_mut().apply_action(adversary);
        // Recorded as the error model took it, clipped to [−1, 1] (replays clip nothing new).
        self.log
            .push(adversary.iter().map(|a| a.clamp(-1.0, 1.0)).collect());
    }

    /// Simultaneous form: start an episode; returns [protagonist (sensed), adversary (clean)]
    /// observations, equal because the errors start at zero.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<([Vec<f32>; 2], StepInfo), EnvError> {
        let n = self.observation_len();
        let (mut p, mut a) = (vec![0.0; n], vec![0.0; n]);
        gym::TwoPlayerEnv::reset_into(self, seed, [&mut p, &mut a])?;
        Ok(([p, a], self.env.current_info()))
    }

    /// Simultaneous form: one step with both players' actions (see the module docs).
    pub fn step(
        &mut self,
        protagonist: &[f32],
        adversary: &[f32],
    ) -> Result<TwoPlayerStep, EnvError> {
        let n = self.observation_len();
        let (mut p, mut a) = (vec![0.0; n], vec![0.0; n]);
        let s = gym::TwoPlayerEnv::step_into(self, [protagonist, adversary], [&mut p, &mut a])?;
        Ok(TwoPlayerStep {
            protagonist_obs: p,
            adversary_obs: a,
            rewards: s.rewards,
            terminated: false,
            truncated: s.truncated,
            info: self.env.current_info(),
        })
    }

    /// Sequential form: start an episode and return step 0's clean observation (the
    /// adversary's); its reading waits for [`TwoPlayerFarmEnv::sense`]. With the persistent
    /// attacker (`errors.start = "adversary"`) it is the first warm-up reading's instead, and the
    /// adversary senses every warm-up reading in turn ([`TwoPlayerFarmEnv::in_warm_up`]) before
    /// step 0's.
    pub fn reset_sequential(&mut self, seed: Option<u64>) -> Result<Vec<f32>, EnvError> {
        self.start_sequential(seed)?;
        Ok(self.env.clean_observation().to_vec())
    }

    /// [`TwoPlayerFarmEnv::reset_sequential`] without returning the observation.
    pub(crate) fn start_sequential(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        self.env.reset_unsensed(seed)?;
        self.log.clear();
        Ok(())
    }

    /// Sequential form, the adversary's move: change the error state and sense the pending
    /// reading; returns the protagonist's observation of this step and the step's info.
    pub fn sense(&mut self, adversary: &[f32]) -> Result<(Vec<f32>, StepInfo), EnvError> {
        self.sense_only(adversary)?;
        Ok((self.env.observation().to_vec(), self.env.current_info()))
    }

    /// [`TwoPlayerFarmEnv::sense`] without building its results (the protagonist's
    /// observation is then [`FarmEnv::observation`] of [`TwoPlayerFarmEnv::env`]).
    pub(crate) fn sense_only(&mut self, adversary: &[f32]) -> Result<(), EnvError> {
        if self.env.twin().is_none() {
            return Err(EnvError::NotReset);
        }
        if !self.env.is_pending() {
            return Err(EnvError::OutOfTurn(
                "this step's reading is already sensed: the protagonist moves next",
            ));
        }
        self.check_adversary(adversary)?;
        self.move_errors(adversary);
        self.env.sense_pending();
        Ok(())
    }

    /// Whether the pending reading is a warm-up reading (the persistent attacker's moves before
    /// step 0; the protagonist does not act on them).
    pub fn in_warm_up(&self) -> bool {
        self.env.in_warm_up()
    }

    /// Sequential form, the protagonist's move: turn, advance and take the next reading;
    /// returns its clean observation (the adversary's next input), the reward r and whether
    /// the episode is truncated.
    pub fn advance(&mut self, protagonist: &[f32]) -> Result<(Vec<f32>, f64, bool), EnvError> {
        let reward = self.env.advance(protagonist)?;
        Ok((
            self.env.clean_observation().to_vec(),
            reward,
            self.env.is_over(),
        ))
    }

    /// The snapshot of the game (both players' actions since the reset).
    pub fn snapshot(&self) -> EnvSnapshot {
        EnvSnapshot {
            adversary_actions: self.log.clone(),
            ..self.env.snapshot()
        }
    }

    /// Restore a snapshot of [`TwoPlayerFarmEnv::snapshot`] by replaying the episode.
    pub fn restore(&mut self, snapshot: &EnvSnapshot) -> Result<(), EnvError> {
        let n = snapshot.actions.len();
        let warm = self.env.lazy_warm_up_readings();
        let sensed = match snapshot.phase {
            0 => 0,
            1 => warm + n + 1,
            _ => warm + n,
        };
        let adv = &snapshot.adversary_actions;
        // A snapshot inside the persistent attacker's warm-up has fewer.
        let in_warm_up = snapshot.phase == 2 && n == 0 && adv.len() <= warm;
        if adv.len() != sensed && !in_warm_up {
            return Err(EnvError::Snapshot(format!(
                "{} adversary actions for {sensed} sensed readings",
                adv.len()
            )));
        }
        let len = self.adversary_action_len();
        if let Some(a) = adv.iter().find(|a| a.len() != len) {
            return Err(EnvError::Snapshot(format!(
                "adversary action of {} entries, expected {len}",
                a.len()
            )));
        }
        self.env.replay(snapshot, Some(adv.len()), |env, k| {
            env.model_mut().apply_action(&adv[k])
        })?;
        self.log = adv.clone();
        Ok(())
    }
}

/// The protagonist learns; the errors come from a frozen adversary policy that sees the clean
/// observation of each step and moves the error state before that step's reading is sensed
/// (sequential order, module docs).
pub struct AgainstAdversary<P: Policy> {
    env: FarmEnv<PolicyAdversary<P>>,
}

/// The simultaneous game as the Self-Play learner sees it: player 0 the protagonist (sensed
/// observation, yaw actions), player 1 the adversary (clean observation, error changes),
/// rewards r and −r.
impl gym::TwoPlayerEnv for TwoPlayerFarmEnv {
    type Error = EnvError;
    fn observation_space(&self, _player: usize) -> gym::BoxSpace {
        gym::BoxSpace::uniform(self.observation_len(), -1.0, 1.0)
    }
    fn action_space(&self, player: usize) -> gym::BoxSpace {
        let n = if player == 0 {
            self.protagonist_action_len()
        } else {
            self.adversary_action_len()
        };
        gym::BoxSpace::uniform(n, -1.0, 1.0)
    }
    /// [`TwoPlayerFarmEnv::reset`] writing the two observations into `obs` and building no
    /// step information (what the Self-Play learner calls).
    ///
    /// With the persistent attacker (`errors.start = "adversary"`) the episode opens with the
    /// adversary's moves on the warm-up readings and on step 0's, one per step: the
    /// protagonist's action is ignored, its observation is all zeros until step 0's reading is
    /// sensed, and both rewards are 0 (the farm is not controlled yet).
    fn reset_into(&mut self, seed: Option<u64>, obs: [&mut [f32]; 2]) -> Result<(), EnvError> {
        self.env.reset_unsensed(seed)?;
        self.log.clear();
        let [p, a] = obs;
        if self.env.in_warm_up() {
            p.fill(0.0);
            a.copy_from_slice(self.env.clean_observation());
            return Ok(());
        }
        self.move_errors(&vec![0.0; self.adversary_action_len()]);
        self.env.sense_pending();
        p.copy_from_slice(self.env.observation());
        a.copy_from_slice(self.env.clean_observation());
        Ok(())
    }

    /// [`TwoPlayerFarmEnv::step`] writing the two observations into `obs` and returning the
    /// rewards and flags, with no step information built.
    fn step_into(
        &mut self,
        [protagonist, adversary]: [&[f32]; 2],
        obs: [&mut [f32]; 2],
    ) -> Result<gym::TwoPlayerStep, EnvError> {
        if self.env.twin().is_some() && self.env.is_pending() && self.env.episode_step() == 0 {
            // The persistent attacker's move on a reading before control starts.
            self.check_adversary(adversary)?;
            self.move_errors(adversary);
            self.env.sense_pending();
            let [p, a] = obs;
            if self.env.is_pending() {
                p.fill(0.0);
            } else {
                p.copy_from_slice(self.env.observation());
            }
            a.copy_from_slice(self.env.clean_observation());
            return Ok(gym::TwoPlayerStep {
                rewards: [0.0, 0.0],
                terminated: false,
                truncated: false,
            });
        }
        self.env.check_action(protagonist, "protagonist")?;
        self.check_adversary(adversary)?;
        let reward = self.env.advance_checked(protagonist);
        self.move_errors(adversary);
        self.env.sense_pending();
        let [p, a] = obs;
        p.copy_from_slice(self.env.observation());
        a.copy_from_slice(self.env.clean_observation());
        Ok(gym::TwoPlayerStep {
            rewards: [reward, -reward],
            terminated: false,
            truncated: self.env.is_over(),
        })
    }
    fn save_state(&self) -> Option<Vec<u8>> {
        Some(self.snapshot().to_bytes())
    }
    fn load_state(&mut self, state: &[u8]) -> Result<(), String> {
        let snap = EnvSnapshot::from_bytes(state)?;
        self.restore(&snap).map_err(|e| e.to_string())
    }
}

impl<P: Policy> AgainstAdversary<P> {
    /// `adversary` plays an error state with the bounds of `config.errors`.
    pub fn new(
        turbine: Turbine,
        layout: Layout,
        config: EnvConfig,
        adversary: P,
    ) -> Result<Self, ConfigError> {
        let model = PolicyAdversary::new(Adversarial::new(&config.errors)?, adversary, "adversary");
        Ok(Self {
            env: FarmEnv::new(turbine, layout, config, model)?,
        })
    }

    /// The environment (its error model holds the adversary and its error state).
    pub fn env(&self) -> &FarmEnv<PolicyAdversary<P>> {
        &self.env
    }
}

impl<P: Policy> Environment for AgainstAdversary<P> {
    fn observation_len(&self) -> usize {
        self.env.observation_len()
    }
    fn action_len(&self) -> usize {
        self.env.action_len()
    }
    fn step_info(&self) -> StepInfo {
        self.env.current_info()
    }
    fn snapshot(&self) -> EnvSnapshot {
        self.env.snapshot()
    }
    fn restore(&mut self, snapshot: &EnvSnapshot) -> Result<(), EnvError> {
        Environment::restore(&mut self.env, snapshot)
    }
}

impl<P: Policy> gym::Env for AgainstAdversary<P> {
    gym_env_from_environment!();
    fn reset_into(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<(), EnvError> {
        self.env.reset_into(seed, obs)
    }
    fn step_into(&mut self, action: &[f32], obs: &mut [f32]) -> Result<gym::Step, EnvError> {
        self.env.step_into(action, obs)
    }
}

/// Who plays the frozen protagonist of [`AgainstProtagonist`].
pub enum FrozenProtagonist<P> {
    /// A policy acting on the sensed observation (a trained network).
    Policy(P),
    /// An expert acting on the step's information: its sensed readings and where its own
    /// actuators point (the PyWake-style expert, the sensor-blind plan).
    Expert(Box<dyn crate::Expert>),
    /// A deterministic controller from outside the game acting on the sensed observation, best
    /// called for many copies at once (a Python callable): the environment names it as its
    /// [`gym::Env::batch_player`], so that the vector runner calls it once per step for all
    /// copies whose protagonist acts. Memoryless: nothing is reset between episodes.
    Batched(Arc<dyn gym::BatchActor>),
}

/// The adversary learns against a frozen protagonist acting on the sensed observation (or, for
/// an expert, on the sensed readings of the step); it observes the clean observation and is
/// rewarded −r (sequential order: its action moves the error state before the reading it saw is
/// sensed).
///
/// The info of a step has that step's truth, powers and reward; its sensed readings and errors
/// are those of the previous step's reading (the new one is sensed on the next move).
///
/// With a [`FrozenProtagonist::Batched`] protagonist its step splits in two for the vector
/// runner ([`gym::Env::step_begin`]: the adversary's move and the sensed observation;
/// [`gym::Env::step_finish`]: the protagonist's action and the advance), the same step as
/// [`gym::Env::step_into`], which calls the controller for its one observation.
pub struct AgainstProtagonist<P> {
    game: TwoPlayerFarmEnv,
    protagonist: FrozenProtagonist<P>,
    action: Vec<f32>,
    /// Between [`gym::Env::step_begin`] and [`gym::Env::step_finish`].
    begun: bool,
}

impl<P: Policy> AgainstProtagonist<P> {
    /// `protagonist` steers the farm of `game`.
    pub fn new(game: TwoPlayerFarmEnv, protagonist: P) -> Self {
        Self::with(game, FrozenProtagonist::Policy(protagonist))
    }

    /// The expert `protagonist` steers the farm of `game`.
    pub fn against_expert(game: TwoPlayerFarmEnv, protagonist: Box<dyn crate::Expert>) -> Self {
        Self::with(game, FrozenProtagonist::Expert(protagonist))
    }

    /// The outside controller `protagonist` ([`FrozenProtagonist::Batched`]) steers the farm
    /// of `game`.
    pub fn against_batched(game: TwoPlayerFarmEnv, protagonist: Arc<dyn gym::BatchActor>) -> Self {
        Self::with(game, FrozenProtagonist::Batched(protagonist))
    }

    fn with(game: TwoPlayerFarmEnv, protagonist: FrozenProtagonist<P>) -> Self {
        let action = vec![0.0; game.protagonist_action_len()];
        Self {
            game,
            protagonist,
            action,
            begun: false,
        }
    }

    /// The adversary's move of a step (its `action` changes the error state and the pending
    /// reading is sensed): whether the protagonist acts on it (not on a warm-up reading).
    /// Refused while a split step is begun and not finished, or after the episode's end.
    fn sense_for(&mut self, action: &[f32]) -> Result<bool, EnvError> {
        if self.begun {
            return Err(EnvError::OutOfTurn(
                "a split step was begun: step_finish comes next",
            ));
        }
        if self.game.env.is_over() {
            return Err(EnvError::EpisodeOver {
                steps: self.game.env.episode_step(),
            });
        }
        self.game.sense_only(action)?;
        Ok(!self.game.env.is_pending())
    }

    /// The rest of the step after [`AgainstProtagonist::sense_for`]: on a warm-up reading
    /// nothing more; otherwise the protagonist acts (`reply`, the outside controller's action
    /// given by the runner, or its own) and the farm advances.
    fn finish(&mut self, reply: Option<&[f32]>, obs: &mut [f32]) -> Result<gym::Step, EnvError> {
        if self.game.env.is_pending() {
            // The persistent attacker's move on a warm-up reading: the farm is not yet
            // controlled, so there is no reward; the next reading is its input.
            obs.copy_from_slice(self.game.env.clean_observation());
            return Ok(gym::Step {
                reward: 0.0,
                terminated: false,
                truncated: false,
            });
        }
        match (reply, &mut self.protagonist) {
            (Some(a), _) => self.action.copy_from_slice(a),
            (None, FrozenProtagonist::Policy(p)) => {
                p.act(self.game.env.observation(), &mut self.action)
            }
            (None, FrozenProtagonist::Expert(e)) => {
                e.act(&self.game.env.current_info(), &mut self.action)
            }
            (None, FrozenProtagonist::Batched(b)) => {
                b.act_batch(1, self.game.env.observation(), &mut self.action)
            }
        }
        let reward = self.game.env.advance(&self.action)?;
        obs.copy_from_slice(self.game.env.clean_observation());
        Ok(gym::Step {
            reward: -reward,
            terminated: false,
            truncated: self.game.env.is_over(),
        })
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
    fn step_info(&self) -> StepInfo {
        self.game.env.current_info()
    }
    fn snapshot(&self) -> EnvSnapshot {
        self.game.snapshot()
    }
    fn restore(&mut self, snapshot: &EnvSnapshot) -> Result<(), EnvError> {
        self.begun = false;
        self.game.restore(snapshot)
    }
}

impl<P: Policy> gym::Env for AgainstProtagonist<P> {
    gym_env_from_environment!();
    fn reset_into(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<(), EnvError> {
        self.begun = false;
        self.game.start_sequential(seed)?;
        // A protagonist with memory starts every episode from none.
        if let FrozenProtagonist::Policy(p) = &mut self.protagonist {
            p.reset();
        }
        obs.copy_from_slice(self.game.env.clean_observation());
        Ok(())
    }
    fn step_into(&mut self, action: &[f32], obs: &mut [f32]) -> Result<gym::Step, EnvError> {
        self.sense_for(action)?;
        self.finish(None, obs)
    }
    /// The outside controller of [`FrozenProtagonist::Batched`]; none for the others.
    fn batch_player(&self) -> Option<gym::BatchPlayer> {
        match &self.protagonist {
            FrozenProtagonist::Batched(actor) => Some(gym::BatchPlayer {
                actor: actor.clone(),
                obs_dim: self.game.observation_len(),
                action_dim: self.game.protagonist_action_len(),
            }),
            _ => None,
        }
    }
    /// The adversary's move; the outside controller waits on the sensed observation (`query`)
    /// unless the reading is a warm-up one. Any other protagonist acts in
    /// [`gym::Env::step_finish`], as in [`gym::Env::step_into`].
    fn step_begin(&mut self, action: &[f32], query: &mut [f32]) -> Result<bool, EnvError> {
        let acts = self.sense_for(action)?;
        self.begun = true;
        let waits = acts && matches!(self.protagonist, FrozenProtagonist::Batched(_));
        if waits {
            query.copy_from_slice(self.game.env.observation());
        }
        Ok(waits)
    }
    fn step_finish(
        &mut self,
        _action: &[f32],
        reply: Option<&[f32]>,
        obs: &mut [f32],
    ) -> Result<gym::Step, EnvError> {
        if !std::mem::take(&mut self.begun) {
            return Err(EnvError::OutOfTurn(
                "step_finish without step_begin: the adversary moves first",
            ));
        }
        if let Some(a) = reply {
            let expected = self.action.len();
            if a.len() != expected {
                return Err(EnvError::ActionLength {
                    who: "protagonist",
                    expected,
                    got: a.len(),
                });
            }
        }
        self.finish(reply, obs)
    }
}

/// The protagonist learns against a pool of error models, one drawn per episode: uniformly
/// (Synthetic Self-Play: procedural noise plus frozen adversaries as
/// [`crate::PolicyAdversary`]) or by weights (the Nash-weighted zoo).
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

    /// The zoo environment with a draw by `weights`, one per model (see [`Zoo::weighted`]).
    pub fn against_weighted_zoo(
        turbine: Turbine,
        layout: Layout,
        config: EnvConfig,
        models: Vec<Box<dyn ErrorModel>>,
        weights: Vec<f64>,
    ) -> Result<Self, ConfigError> {
        FarmEnv::new(turbine, layout, config, Zoo::weighted(models, weights)?)
    }
}
