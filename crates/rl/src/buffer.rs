//! Rollout buffer: `n_steps × n_envs` transitions of one learner, step-major, plus GAE results.

use crate::gae::compute_gae;

/// Transitions collected by one learner during a rollout (SB3's `RolloutBuffer`).
///
/// Index `k = t * n_envs + e` is step t of env e. `actions` are the *unclipped* Gaussian samples
/// (their log-probability is `log_probs`); `episode_starts[k]` says `obs[k]` is the first
/// observation of an episode.
#[derive(Clone, Debug)]
pub struct RolloutBuffer {
    /// Steps per env.
    pub n_steps: usize,
    /// Number of envs.
    pub n_envs: usize,
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub action_dim: usize,
    /// Observations `[n_steps × n_envs, obs_dim]`.
    pub obs: Vec<f32>,
    /// Unclipped sampled actions `[n_steps × n_envs, action_dim]`.
    pub actions: Vec<f32>,
    /// log π_old(a|s) of the stored actions.
    pub log_probs: Vec<f32>,
    /// V_old(s) at collection time.
    pub values: Vec<f32>,
    /// Rewards, including `γ V(final_obs)` on truncated steps.
    pub rewards: Vec<f32>,
    /// Whether `obs[k]` starts an episode.
    pub episode_starts: Vec<bool>,
    /// GAE advantages (after [`RolloutBuffer::compute_returns_and_advantage`]).
    pub advantages: Vec<f32>,
    /// Returns `Â + V` (the value targets).
    pub returns: Vec<f32>,
    /// Next step index to fill (0..=n_steps).
    pub pos: usize,
    /// Width of the recurrent actor's state (0 for a feed-forward actor).
    pub hidden_dim: usize,
    /// The actor's GRU state entering each step, after the reset at an episode start
    /// `[n_steps × n_envs, hidden_dim]` (empty for a feed-forward actor): the initial state of
    /// each chunk the recurrent update replays ([`crate::recurrent`]).
    pub hidden_states: Vec<f32>,
}

impl RolloutBuffer {
    /// An empty buffer for `n_steps × n_envs` transitions.
    pub fn new(n_steps: usize, n_envs: usize, obs_dim: usize, action_dim: usize) -> Self {
        Self::with_hidden(n_steps, n_envs, obs_dim, action_dim, 0)
    }

    /// An empty buffer that also keeps a `hidden_dim`-wide recurrent state per transition.
    pub fn with_hidden(
        n_steps: usize,
        n_envs: usize,
        obs_dim: usize,
        action_dim: usize,
        hidden_dim: usize,
    ) -> Self {
        let n = n_steps * n_envs;
        Self {
            n_steps,
            n_envs,
            obs_dim,
            action_dim,
            obs: vec![0.0; n * obs_dim],
            actions: vec![0.0; n * action_dim],
            log_probs: vec![0.0; n],
            values: vec![0.0; n],
            rewards: vec![0.0; n],
            episode_starts: vec![false; n],
            advantages: vec![0.0; n],
            returns: vec![0.0; n],
            pos: 0,
            hidden_dim,
            hidden_states: vec![0.0; n * hidden_dim],
        }
    }

    /// Total transitions when full.
    pub fn len(&self) -> usize {
        self.n_steps * self.n_envs
    }
    /// True if the buffer holds no transitions.
    pub fn is_empty(&self) -> bool {
        self.pos == 0
    }
    /// True once `n_steps` steps have been recorded.
    pub fn is_full(&self) -> bool {
        self.pos == self.n_steps
    }
    /// Start a new rollout.
    pub fn clear(&mut self) {
        self.pos = 0;
    }

    /// Run GAE over the full buffer; `last_values` are V of the observations after the rollout,
    /// `last_dones` whether the final step of each env ended its episode.
    pub fn compute_returns_and_advantage(
        &mut self,
        last_values: &[f32],
        last_dones: &[bool],
        gamma: f32,
        gae_lambda: f32,
    ) {
        assert!(self.is_full(), "GAE on a partial rollout");
        compute_gae(
            &self.rewards,
            &self.values,
            &self.episode_starts,
            last_values,
            last_dones,
            self.n_envs,
            gamma,
            gae_lambda,
            &mut self.advantages,
            &mut self.returns,
        );
    }
}
