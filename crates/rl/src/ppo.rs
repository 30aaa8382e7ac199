//! The PPO learner: actor-critic, rollout collection bookkeeping and the clipped-surrogate update.
//!
//! Semantics are Stable-Baselines3's `PPO` (the defaults in [`PpoConfig`]); the code is laid out
//! CleanRL-style, one step per block with its equation, so it can be checked against "The 37
//! implementation details of PPO" in order:
//!
//! 1. Rollout ([`PpoLearner::act`], [`PpoLearner::record`]): sample `a ~ N(μ(s), σ²)`, store the
//!    unclipped `a`, `log π(a|s)` and `V(s)`; step the envs with `a` (each clips it to its box); on
//!    truncation add `γ V(final_obs)` to the reward.
//! 2. GAE ([`PpoLearner::finish_rollout`], [`crate::gae`]).
//! 3. Update ([`PpoLearner::update`]): `n_epochs` passes over shuffled minibatches
//!    ([`PpoLearner::train_minibatch`]) of the clipped surrogate, value MSE and entropy bonus,
//!    global gradient-norm clip, Adam.
//!
//! With [`PpoConfig::recurrent`] set the actor reads a GRU's state instead of the observation;
//! what differs (the per-env state in the rollout, minibatches of whole sequences) is in
//! [`crate::recurrent`], and the per-step loss is the same code.
//!
//! (About 900 lines, over the usual 600: the learner is kept in one file so that its rollout
//! bookkeeping and update read in order against the 37 details above; the policy's formulas
//! are in `policy.rs`, GAE in `gae.rs`, the buffer in `buffer.rs`, the recurrent actor's
//! sequence update in `recurrent.rs`.)

use crate::adam::{Adam, AdamConfig};
use crate::buffer::RolloutBuffer;
use crate::config::PpoConfig;
use crate::error::{Result, RlError};
use crate::mlp::{Grads, Mlp, MlpWorkspace};
use crate::policy::{clip_to_box, deterministic_action, entropy, log_prob, sample};
use crate::recurrent_core::RecurrentCore;
use crate::sa_ppo::{add_regulariser_gradient, worst_perturbation, Neighbourhood, SaScratch};
use crate::simd::sum_sq;
use gym::BoxSpace;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Orthogonal-init gain of hidden layers (√2, SB3/CleanRL).
pub const HIDDEN_GAIN: f64 = std::f64::consts::SQRT_2;
/// Orthogonal-init gain of the actor's output layer (0.01: initial actions ≈ 0).
pub const ACTOR_HEAD_GAIN: f64 = 0.01;
/// Orthogonal-init gain of the critic's output layer (1.0).
pub const CRITIC_HEAD_GAIN: f64 = 1.0;
/// Added to the advantage standard deviation when normalising (SB3: 1e-8).
pub const ADV_NORM_EPS: f32 = 1e-8;

/// One minibatch of transitions, each field row-major with `batch` rows.
#[derive(Clone, Copy, Debug)]
pub struct Minibatch<'a> {
    /// Observations `[batch, obs_dim]`.
    pub obs: &'a [f32],
    /// Unclipped actions taken `[batch, action_dim]`.
    pub actions: &'a [f32],
    /// log π_old(a|s) at collection time `[batch]`.
    pub old_log_probs: &'a [f32],
    /// Advantages `[batch]` (normalised inside if the config says so).
    pub advantages: &'a [f32],
    /// Value targets `[batch]`.
    pub returns: &'a [f32],
}

/// Losses and diagnostics of one minibatch step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MinibatchStats {
    /// Total loss `L_clip + vf_coef · L_V − ent_coef · H`.
    pub loss: f32,
    /// Clipped-surrogate loss `−mean(min(ρA, clip(ρ, 1±ε)A))`.
    pub policy_loss: f32,
    /// `mean((V − R)²)` (not multiplied by vf_coef).
    pub value_loss: f32,
    /// Mean policy entropy.
    pub entropy: f32,
    /// `mean((ρ − 1) − log ρ)`, an unbiased estimator of KL(old ‖ new).
    pub approx_kl: f32,
    /// Fraction of samples with `|ρ − 1| > ε`.
    pub clip_fraction: f32,
    /// Global gradient norm before clipping.
    pub grad_norm: f32,
    /// SA-PPO's `mean ‖(μ(ŝ) − μ(s))/σ‖²` at the perturbation found (0 with the regulariser
    /// off); the loss carries κ times it.
    #[serde(default)]
    pub smoothness: f32,
}

/// What one PPO update did (means over all minibatches of all epochs, as SB3 logs them).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct UpdateStats {
    /// 1-based index of this update.
    pub update: u64,
    /// Environment steps collected so far (all envs).
    pub total_steps: u64,
    /// Mean total loss.
    pub loss: f32,
    /// Mean clipped-surrogate loss.
    pub policy_loss: f32,
    /// Mean value MSE.
    pub value_loss: f32,
    /// Mean entropy.
    pub entropy: f32,
    /// Mean approximate KL.
    pub approx_kl: f32,
    /// Mean clip fraction.
    pub clip_fraction: f32,
    /// Mean pre-clip gradient norm.
    pub grad_norm: f32,
    /// `1 − Var(R − V_old) / Var(R)` over the rollout (NaN if Var(R) = 0).
    pub explained_variance: f32,
    /// Mean of σ = exp(log_std) after the update.
    pub std: f32,
    /// Mean SA-PPO smoothness term (0 with the regulariser off).
    #[serde(default)]
    pub smoothness: f32,
}

/// A minibatch's rows gathered from the rollout buffer into contiguous storage (kept between
/// minibatches so that gathering allocates nothing).
#[derive(Clone, Debug, Default)]
pub(crate) struct MinibatchRows {
    obs: Vec<f32>,
    actions: Vec<f32>,
    old_log_probs: Vec<f32>,
    advantages: Vec<f32>,
    returns: Vec<f32>,
}

impl MinibatchRows {
    /// Empty it for the next minibatch.
    fn clear(&mut self) {
        for v in [
            &mut self.obs,
            &mut self.actions,
            &mut self.old_log_probs,
            &mut self.advantages,
            &mut self.returns,
        ] {
            v.clear();
        }
    }

    /// Append buffer row `r` (`od` observation and `ad` action components a row).
    pub(crate) fn push(&mut self, buffer: &RolloutBuffer, r: usize, od: usize, ad: usize) {
        self.obs
            .extend_from_slice(&buffer.obs[r * od..(r + 1) * od]);
        self.actions
            .extend_from_slice(&buffer.actions[r * ad..(r + 1) * ad]);
        self.old_log_probs.push(buffer.log_probs[r]);
        self.advantages.push(buffer.advantages[r]);
        self.returns.push(buffer.returns[r]);
    }

    /// The rows as a minibatch.
    pub(crate) fn minibatch(&self) -> Minibatch<'_> {
        Minibatch {
            obs: &self.obs,
            actions: &self.actions,
            old_log_probs: &self.old_log_probs,
            advantages: &self.advantages,
            returns: &self.returns,
        }
    }
}

#[derive(Clone, Debug, Default)]
pub(crate) struct Scratch {
    pub(crate) ws_actor: MlpWorkspace,
    pub(crate) ws_critic: MlpWorkspace,
    pub(crate) indices: Vec<usize>,
    pub(crate) rows: MinibatchRows,
    pub(crate) loss: LossScratch,
    last_values: Vec<f32>,
    sa: SaScratch,
    sa_means: Vec<f32>,
    sa_eps: Vec<f32>,
    inv_sigma: Vec<f32>,
}

/// What the loss of a minibatch writes besides its value: the (normalised) advantages, and
/// ∂L/∂μ and ∂L/∂V for the networks' backward passes.
#[derive(Clone, Debug, Default)]
pub(crate) struct LossScratch {
    pub(crate) advantages: Vec<f32>,
    pub(crate) d_mean: Vec<f32>,
    pub(crate) d_value: Vec<f32>,
}

/// The per-step PPO loss of a minibatch, everything but the networks' backward passes.
pub(crate) struct LossTerms {
    pub(crate) policy_loss: f32,
    pub(crate) value_loss: f32,
    pub(crate) entropy: f32,
    pub(crate) approx_kl: f32,
    pub(crate) clip_fraction: f32,
}

impl LossTerms {
    /// `L_clip + vf_coef · L_V − ent_coef · H`.
    pub(crate) fn loss(&self, cfg: &PpoConfig) -> f32 {
        self.policy_loss + cfg.vf_coef * self.value_loss - cfg.ent_coef * self.entropy
    }

    /// The minibatch's statistics: these terms with its total `loss`, gradient norm and
    /// SA-PPO smoothness term.
    pub(crate) fn stats(&self, loss: f32, grad_norm: f32, smoothness: f32) -> MinibatchStats {
        MinibatchStats {
            loss,
            policy_loss: self.policy_loss,
            value_loss: self.value_loss,
            entropy: self.entropy,
            approx_kl: self.approx_kl,
            clip_fraction: self.clip_fraction,
            grad_norm,
            smoothness,
        }
    }
}

/// A PPO agent: actor and critic MLPs, log-std, Adam state, RNG and its rollout buffer (and,
/// with [`PpoConfig::recurrent`], the actor's GRU and each env's state: [`crate::recurrent`]).
///
/// Use it through a trainer ([`crate::PpoTrainer`], [`crate::SelfPlayTrainer`]) or drive it
/// directly: per step [`act`](Self::act) then [`record`](Self::record); after `n_steps` steps
/// [`finish_rollout`](Self::finish_rollout) and [`update`](Self::update).
#[derive(Clone, Debug)]
pub struct PpoLearner {
    pub(crate) config: PpoConfig,
    pub(crate) obs_space: BoxSpace,
    pub(crate) action_space: BoxSpace,
    pub(crate) n_envs: usize,
    pub(crate) actor: Mlp,
    pub(crate) critic: Mlp,
    pub(crate) log_std: Vec<f32>,
    pub(crate) actor_grad: Vec<f32>,
    pub(crate) critic_grad: Vec<f32>,
    pub(crate) log_std_grad: Vec<f32>,
    pub(crate) adam_actor: Adam,
    pub(crate) adam_critic: Adam,
    pub(crate) adam_log_std: Adam,
    pub(crate) rng: ChaCha8Rng,
    pub(crate) buffer: RolloutBuffer,
    pub(crate) last_episode_starts: Vec<bool>,
    pub(crate) num_timesteps: u64,
    pub(crate) num_updates: u64,
    pub(crate) scratch: Scratch,
    /// The recurrent actor's GRU, its gradient and Adam state, and the per-env states
    /// (`None` for a feed-forward actor).
    pub(crate) recurrent: Option<RecurrentCore>,
}

impl PpoLearner {
    /// A freshly initialised learner for `n_envs` environments with these spaces.
    ///
    /// Weights are drawn from a ChaCha8 RNG seeded with `config.seed` on stream 0 (actor, then
    /// critic, then a recurrent actor's GRU), and the same RNG then drives action sampling and
    /// minibatch shuffling.
    pub fn new(
        config: PpoConfig,
        obs_space: BoxSpace,
        action_space: BoxSpace,
        n_envs: usize,
    ) -> Result<Self> {
        Self::with_stream(config, obs_space, action_space, n_envs, 0)
    }

    /// Like [`PpoLearner::new`] but on RNG stream `stream`, so several learners sharing a seed
    /// (e.g. the two Self-Play agents) get independent randomness.
    pub fn with_stream(
        config: PpoConfig,
        obs_space: BoxSpace,
        action_space: BoxSpace,
        n_envs: usize,
        stream: u64,
    ) -> Result<Self> {
        config.validate(n_envs)?;
        config.sa_ppo.validate(obs_space.dim())?;
        if obs_space.dim() == 0 || action_space.dim() == 0 {
            return Err(RlError::Space(
                "observation and action spaces need at least one dimension".into(),
            ));
        }
        if action_space
            .low
            .iter()
            .chain(&action_space.high)
            .any(|v| !v.is_finite())
        {
            return Err(RlError::Space(
                "action bounds must be finite (actions are clipped to them)".into(),
            ));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        rng.set_stream(stream);
        let (od, ad) = (obs_space.dim(), action_space.dim());
        let sizes = |input: usize, hidden: &[usize], out: usize| {
            let mut s = vec![input];
            s.extend_from_slice(hidden);
            s.push(out);
            s
        };
        // A recurrent actor's MLP reads the GRU's state, a feed-forward one the observation.
        let actor_in = config.recurrent.as_ref().map_or(od, |r| r.hidden);
        let actor = Mlp::orthogonal(
            &sizes(actor_in, &config.actor_hidden, ad),
            HIDDEN_GAIN,
            ACTOR_HEAD_GAIN,
            &mut rng,
        );
        let critic = Mlp::orthogonal(
            &sizes(od, &config.critic_hidden, 1),
            HIDDEN_GAIN,
            CRITIC_HEAD_GAIN,
            &mut rng,
        );
        let adam = AdamConfig {
            lr: config.learning_rate,
            beta1: config.adam_beta1,
            beta2: config.adam_beta2,
            eps: config.adam_eps,
        };
        let recurrent = config
            .recurrent
            .as_ref()
            .map(|r| RecurrentCore::new(od, r.hidden, n_envs, adam, &mut rng));
        let hidden_dim = config.recurrent.as_ref().map_or(0, |r| r.hidden);
        Ok(Self {
            obs_space,
            action_space,
            n_envs,
            actor_grad: vec![0.0; actor.num_params()],
            critic_grad: vec![0.0; critic.num_params()],
            log_std_grad: vec![0.0; ad],
            adam_actor: Adam::new(actor.num_params(), adam),
            adam_critic: Adam::new(critic.num_params(), adam),
            adam_log_std: Adam::new(ad, adam),
            log_std: vec![config.log_std_init; ad],
            actor,
            critic,
            rng,
            buffer: RolloutBuffer::with_hidden(config.n_steps, n_envs, od, ad, hidden_dim),
            last_episode_starts: vec![true; n_envs],
            num_timesteps: 0,
            num_updates: 0,
            scratch: Scratch::default(),
            recurrent,
            config,
        })
    }

    /// The hyper-parameters.
    pub fn config(&self) -> &PpoConfig {
        &self.config
    }
    /// Observation space the learner was built for.
    pub fn observation_space(&self) -> &BoxSpace {
        &self.obs_space
    }
    /// Action space the learner was built for.
    pub fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }
    /// Number of environments per rollout step.
    pub fn num_envs(&self) -> usize {
        self.n_envs
    }
    /// The actor MLP (observation → action mean; GRU state → action mean for a recurrent
    /// actor).
    pub fn actor(&self) -> &Mlp {
        &self.actor
    }
    /// Mutable actor (e.g. to load or set weights; Adam state is not touched).
    pub fn actor_mut(&mut self) -> &mut Mlp {
        &mut self.actor
    }
    /// The critic MLP (observation → value).
    pub fn critic(&self) -> &Mlp {
        &self.critic
    }
    /// Mutable critic.
    pub fn critic_mut(&mut self) -> &mut Mlp {
        &mut self.critic
    }
    /// The state-independent log standard deviation.
    pub fn log_std(&self) -> &[f32] {
        &self.log_std
    }
    /// Mutable log standard deviation.
    pub fn log_std_mut(&mut self) -> &mut [f32] {
        &mut self.log_std
    }
    /// Environment steps recorded so far (all envs).
    pub fn num_timesteps(&self) -> u64 {
        self.num_timesteps
    }
    /// Updates done so far.
    pub fn num_updates(&self) -> u64 {
        self.num_updates
    }
    /// The rollout buffer (filled by [`act`](Self::act)/[`record`](Self::record)).
    pub fn buffer(&self) -> &RolloutBuffer {
        &self.buffer
    }

    /// Deterministic action for one observation: the Gaussian mean clipped to the action box
    /// (SB3's `predict(deterministic=True)`). Uses the batch-1 GEMV path.
    ///
    /// A recurrent actor runs on its own single-env *evaluation state*, apart from the
    /// rollout's per-env states: each call is one step of one episode and advances it. Call
    /// [`reset_eval_state`](Self::reset_eval_state) at every episode start (a new learner or
    /// one loaded from a checkpoint starts at zero). A [`crate::FrozenPolicy`] of the learner
    /// acts the same, bit for bit, from the same state.
    pub fn predict(&mut self, obs: &[f32], action: &mut [f32]) {
        match &mut self.recurrent {
            None => deterministic_action(
                &self.actor,
                &mut self.scratch.ws_actor,
                &self.action_space,
                obs,
                action,
            ),
            Some(rec) => {
                rec.gru.step(obs, &mut rec.eval_hidden, 1, &mut rec.ws);
                let mean = self
                    .actor
                    .forward(&rec.eval_hidden, 1, &mut self.scratch.ws_actor);
                clip_to_box(
                    mean,
                    &self.action_space.low,
                    &self.action_space.high,
                    action,
                );
            }
        }
    }

    /// Unclipped Gaussian mean μ(s) for one observation. For a recurrent actor: the mean
    /// [`predict`](Self::predict) would take from the evaluation state, which is *not*
    /// advanced (the state is held fixed).
    pub fn mean_action(&mut self, obs: &[f32], mean: &mut [f32]) {
        match &mut self.recurrent {
            None => mean.copy_from_slice(self.actor.forward(obs, 1, &mut self.scratch.ws_actor)),
            Some(rec) => {
                rec.eval_next.clone_from(&rec.eval_hidden);
                rec.gru.step(obs, &mut rec.eval_next, 1, &mut rec.ws);
                mean.copy_from_slice(self.actor.forward(
                    &rec.eval_next,
                    1,
                    &mut self.scratch.ws_actor,
                ));
            }
        }
    }

    /// V(s) for one observation.
    pub fn value(&mut self, obs: &[f32]) -> f32 {
        self.critic.forward(obs, 1, &mut self.scratch.ws_critic)[0]
    }

    // ---------------------------------------------------------------------------------------
    // 1. Rollout
    // ---------------------------------------------------------------------------------------

    /// Rollout step, first half: for the current observations of all envs (`[n_envs, obs_dim]`)
    /// sample `a ~ N(μ(s), σ²)`, store `s`, `a`, `log π(a|s)` and `V(s)` in the buffer, and write
    /// `a` into `env_actions` for the environments, which clip it to their action box.
    ///
    /// A recurrent actor first zeroes the state of each env whose previous step ended its
    /// episode, stores the state entering this step in the buffer, and advances every env's
    /// state by one GRU step (all envs in one batch); μ is read from the new state.
    pub fn act(&mut self, obs: &[f32], env_actions: &mut [f32]) {
        let (n, od, ad) = (self.n_envs, self.obs_space.dim(), self.action_space.dim());
        assert!(
            !self.buffer.is_full(),
            "PpoLearner::act on a full buffer: call finish_rollout and update"
        );
        assert_eq!(
            obs.len(),
            n * od,
            "PpoLearner::act: observations are not [n_envs, obs_dim]"
        );
        assert_eq!(
            env_actions.len(),
            n * ad,
            "PpoLearner::act: env_actions is not [n_envs, action_dim]"
        );
        let row = self.buffer.pos * n;
        let buf_obs = &mut self.buffer.obs[row * od..(row + n) * od];
        buf_obs.copy_from_slice(obs);
        let means = match &mut self.recurrent {
            None => self.actor.forward(obs, n, &mut self.scratch.ws_actor),
            Some(rec) => {
                let h = rec.hidden_dim();
                rec.reset_ended(&self.last_episode_starts);
                self.buffer.hidden_states[row * h..(row + n) * h].copy_from_slice(&rec.hidden);
                rec.gru.step(obs, &mut rec.hidden, n, &mut rec.ws);
                self.actor
                    .forward(&rec.hidden, n, &mut self.scratch.ws_actor)
            }
        };
        let values = self.critic.forward(obs, n, &mut self.scratch.ws_critic);
        for e in 0..n {
            let mean = &means[e * ad..(e + 1) * ad];
            let a = &mut self.buffer.actions[(row + e) * ad..(row + e + 1) * ad];
            sample(mean, &self.log_std, &mut self.rng, a);
            self.buffer.log_probs[row + e] = crate::policy::log_prob(mean, &self.log_std, a);
            self.buffer.values[row + e] = values[e];
            // The environment clips the sample to its box (the gym contract), once.
            env_actions[e * ad..(e + 1) * ad].copy_from_slice(a);
        }
    }

    /// Rollout step, second half: the envs' rewards and done flags for the actions of the last
    /// [`act`](Self::act). `final_obs` (`[n_envs, obs_dim]`) must hold the final observation of
    /// every env whose episode was truncated; SB3's time-limit bootstrap adds `γ V(final_obs)` to
    /// its reward (termination gets no bootstrap).
    pub fn record(
        &mut self,
        rewards: &[f32],
        terminated: &[bool],
        truncated: &[bool],
        final_obs: &[f32],
    ) {
        let (n, od) = (self.n_envs, self.obs_space.dim());
        assert!(rewards.len() == n && terminated.len() == n && truncated.len() == n);
        assert_eq!(final_obs.len(), n * od);
        let row = self.buffer.pos * n;
        for e in 0..n {
            let mut r = rewards[e];
            if truncated[e] && !terminated[e] {
                // r_t ← r_t + γ V(s_final)
                let v = self.critic.forward(
                    &final_obs[e * od..(e + 1) * od],
                    1,
                    &mut self.scratch.ws_critic,
                )[0];
                r += self.config.gamma * v;
            }
            self.buffer.rewards[row + e] = r;
            self.buffer.episode_starts[row + e] = self.last_episode_starts[e];
            self.last_episode_starts[e] = terminated[e] || truncated[e];
        }
        self.buffer.pos += 1;
        self.num_timesteps += n as u64;
    }

    // ---------------------------------------------------------------------------------------
    // 2. GAE
    // ---------------------------------------------------------------------------------------

    /// After `n_steps` steps: `V(s_T)` of the observations following the rollout, then GAE
    /// advantages and returns (see [`crate::gae`]).
    pub fn finish_rollout(&mut self, last_obs: &[f32]) {
        let n = self.n_envs;
        assert_eq!(last_obs.len(), n * self.obs_space.dim());
        let values = self
            .critic
            .forward(last_obs, n, &mut self.scratch.ws_critic);
        self.scratch.last_values.clear();
        self.scratch.last_values.extend_from_slice(values);
        self.buffer.compute_returns_and_advantage(
            &self.scratch.last_values,
            &self.last_episode_starts,
            self.config.gamma,
            self.config.gae_lambda,
        );
    }

    // ---------------------------------------------------------------------------------------
    // 3. Update
    // ---------------------------------------------------------------------------------------

    /// The PPO update on the full buffer: `n_epochs` passes, each over a fresh random permutation
    /// cut into minibatches of `batch_size` (a smaller last one if the rollout is not a
    /// multiple, as SB3 does). Clears the buffer. Returns SB3's logged means.
    ///
    /// A recurrent learner's minibatches are whole sequences instead
    /// ([`crate::recurrent`]); the rest is the same.
    pub fn update(&mut self) -> Result<UpdateStats> {
        assert!(
            self.buffer.is_full(),
            "PpoLearner::update before the rollout is complete"
        );
        if self.recurrent.is_some() {
            return self.update_sequences();
        }
        let (od, ad) = (self.obs_space.dim(), self.action_space.dim());
        self.run_epochs(
            self.buffer.len(),
            self.config.batch_size,
            |l, group, rows| {
                for &k in group {
                    rows.push(&l.buffer, k, od, ad);
                }
                l.train_minibatch(rows.minibatch())
            },
        )
    }

    /// The epochs of an update: `n_epochs` passes over `total` items (transitions, or a
    /// recurrent learner's chunks), each a fresh Fisher–Yates permutation cut into groups of
    /// `per_batch` (a smaller last one); `train` gathers a group's rows into the emptied
    /// `rows` and trains on them. The minibatches' statistics are averaged; the first failure
    /// ends the update.
    pub(crate) fn run_epochs(
        &mut self,
        total: usize,
        per_batch: usize,
        mut train: impl FnMut(&mut Self, &[usize], &mut MinibatchRows) -> Result<MinibatchStats>,
    ) -> Result<UpdateStats> {
        let mut sums = MinibatchStats::default();
        let mut count = 0usize;
        let mut indices = std::mem::take(&mut self.scratch.indices);
        indices.clear();
        indices.extend(0..total);
        let mut rows = std::mem::take(&mut self.scratch.rows);
        let mut result = Ok(());
        'epochs: for epoch in 0..self.config.n_epochs {
            for i in (1..total).rev() {
                let j = self.rng.gen_range(0..=i);
                indices.swap(i, j);
            }
            for group in indices.chunks(per_batch) {
                rows.clear();
                let step = train(self, group, &mut rows);
                if let Err(e) = accumulate(&mut sums, &mut count, step, self.num_updates, epoch) {
                    result = Err(e);
                    break 'epochs;
                }
            }
        }
        self.scratch.indices = indices;
        self.scratch.rows = rows;
        result?;
        Ok(self.finish_update(&sums, count))
    }

    /// After the last minibatch: clear the buffer, count the update, and average the
    /// minibatches' statistics (`count` of them summed in `sums`).
    pub(crate) fn finish_update(&mut self, sums: &MinibatchStats, count: usize) -> UpdateStats {
        let explained_variance = explained_variance(&self.buffer.values, &self.buffer.returns);
        self.buffer.clear();
        self.num_updates += 1;
        let c = count as f32;
        UpdateStats {
            update: self.num_updates,
            total_steps: self.num_timesteps,
            loss: sums.loss / c,
            policy_loss: sums.policy_loss / c,
            value_loss: sums.value_loss / c,
            entropy: sums.entropy / c,
            approx_kl: sums.approx_kl / c,
            clip_fraction: sums.clip_fraction / c,
            grad_norm: sums.grad_norm / c,
            explained_variance,
            std: self.log_std.iter().map(|l| l.exp()).sum::<f32>() / self.log_std.len() as f32,
            smoothness: sums.smoothness / c,
        }
    }

    /// One gradient step on one minibatch: [`compute_gradients`](Self::compute_gradients), then
    /// [`apply_gradients`](Self::apply_gradients) (global grad-norm clip and Adam). If the loss or
    /// gradient is non-finite the weights are left untouched and [`RlError::NonFiniteLoss`] is
    /// returned.
    pub fn train_minibatch(&mut self, mb: Minibatch<'_>) -> Result<MinibatchStats> {
        let stats = self.compute_gradients(mb);
        self.apply_if_finite(stats)
    }

    /// Apply the gradients just computed unless the loss or gradient is non-finite.
    pub(crate) fn apply_if_finite(&mut self, stats: MinibatchStats) -> Result<MinibatchStats> {
        if !stats.loss.is_finite() || !stats.grad_norm.is_finite() {
            return Err(RlError::NonFiniteLoss {
                update: self.num_updates + 1,
                epoch: 0,
            });
        }
        self.apply_gradients(stats.grad_norm);
        Ok(stats)
    }

    /// The PPO loss on one minibatch and its gradient with respect to every parameter (left in
    /// the learner, see [`gradients`](Self::gradients)); the weights are not changed. Uses the
    /// config's `normalize_advantage`, `clip_range`, `ent_coef` and `vf_coef`.
    ///
    /// # Panics
    /// On a recurrent learner, whose minibatches are sequences
    /// ([`compute_sequence_gradients`](Self::compute_sequence_gradients)).
    pub fn compute_gradients(&mut self, mb: Minibatch<'_>) -> MinibatchStats {
        assert!(
            self.recurrent.is_none(),
            "PpoLearner::compute_gradients on a recurrent learner: its minibatches are \
             sequences (compute_sequence_gradients)"
        );
        let (od, ad) = (self.obs_space.dim(), self.action_space.dim());
        let b = check_minibatch(&mb, od, ad);
        let cfg = &self.config;
        let Scratch {
            ws_actor,
            ws_critic,
            loss: loss_out,
            sa,
            sa_means,
            sa_eps,
            inv_sigma,
            ..
        } = &mut self.scratch;

        // Forward: μ(s) from the actor, V(s) from the critic.
        let means = self.actor.forward(mb.obs, b, ws_actor);
        let values = self.critic.forward(mb.obs, b, ws_critic);
        let terms = loss_terms(
            cfg,
            &self.log_std,
            means,
            values,
            &mb,
            loss_out,
            &mut self.log_std_grad,
        );
        let mut loss = terms.loss(cfg);
        let sa_on = cfg.sa_ppo.is_on();
        if sa_on {
            sa_means.clear();
            sa_means.extend_from_slice(means);
        }

        // Backward through both networks (gradients overwrite the previous minibatch's).
        let actor_grad = Grads::Overwrite(&mut self.actor_grad);
        self.actor
            .backward(mb.obs, b, ws_actor, &loss_out.d_mean, actor_grad, None);
        let critic_grad = Grads::Overwrite(&mut self.critic_grad);
        self.critic
            .backward(mb.obs, b, ws_critic, &loss_out.d_value, critic_grad, None);

        // SA-PPO: + κ · mean max_{ŝ ∈ B(s)} ‖(μ(ŝ) − μ(s))/σ‖², μ(s) and σ held fixed.
        let mut smoothness = 0.0;
        if sa_on {
            let sa_cfg = &cfg.sa_ppo;
            let fraction = sa_cfg.eps_fraction(self.num_updates + 1);
            sa_eps.clear();
            sa_eps.extend(sa_cfg.eps.iter().map(|e| e * fraction));
            inv_sigma.clear();
            inv_sigma.extend(self.log_std.iter().map(|l| (-l).exp()));
            let n = Neighbourhood {
                actor: &self.actor,
                obs: mb.obs,
                mean_s: sa_means,
                inv_sigma,
                eps: sa_eps,
                space: &self.obs_space,
            };
            worst_perturbation(
                &n,
                sa_cfg.pgd_steps,
                sa_cfg.linearised,
                ws_actor,
                &mut self.rng,
                sa,
            );
            smoothness = add_regulariser_gradient(
                &self.actor,
                sa_means,
                inv_sigma,
                sa_cfg.kappa,
                sa,
                &mut self.actor_grad,
                (!sa_cfg.detach_std).then_some(&mut self.log_std_grad[..]),
            );
            loss += sa_cfg.kappa * smoothness;
        }
        let grad_norm =
            (sum_sq(&self.actor_grad) + sum_sq(&self.critic_grad) + sum_sq(&self.log_std_grad))
                .sqrt() as f32;

        terms.stats(loss, grad_norm, smoothness)
    }

    /// Clip the gradients of [`compute_gradients`](Self::compute_gradients) to the global norm
    /// `max_grad_norm` (if set; `grad_norm` is their current norm) and take one Adam step.
    pub fn apply_gradients(&mut self, grad_norm: f32) {
        // Global gradient-norm clip over actor, critic, log-std and a recurrent actor's GRU
        // (torch.nn.utils.clip_grad_norm_):
        // g ← g · min(1, max_norm / (‖g‖ + 1e-6)), applied inside the Adam pass.
        let coef = match self.config.max_grad_norm {
            Some(max_norm) if max_norm / (grad_norm + 1e-6) < 1.0 => max_norm / (grad_norm + 1e-6),
            _ => 1.0,
        };
        // Adam step on every parameter group.
        self.adam_actor
            .step_scaled(self.actor.params_mut(), &self.actor_grad, coef);
        self.adam_critic
            .step_scaled(self.critic.params_mut(), &self.critic_grad, coef);
        self.adam_log_std
            .step_scaled(&mut self.log_std, &self.log_std_grad, coef);
        if let Some(rec) = &mut self.recurrent {
            rec.adam.step_scaled(rec.gru.params_mut(), &rec.grad, coef);
        }
    }

    /// Gradients of the last minibatch before clipping (the clip factor is applied inside the
    /// Adam pass): actor, critic, log-std, in the parameter layouts of [`Mlp`] (a recurrent
    /// actor's GRU: [`gru_gradient`](Self::gru_gradient)).
    pub fn gradients(&self) -> (&[f32], &[f32], &[f32]) {
        (&self.actor_grad, &self.critic_grad, &self.log_std_grad)
    }
}

/// The rows of a minibatch, after checking every field has as many.
pub(crate) fn check_minibatch(mb: &Minibatch<'_>, od: usize, ad: usize) -> usize {
    let b = mb.old_log_probs.len();
    assert!(b > 0, "empty minibatch");
    assert!(mb.obs.len() == b * od && mb.actions.len() == b * ad);
    assert!(mb.advantages.len() == b && mb.returns.len() == b);
    b
}

/// The per-step PPO loss of a minibatch given the actor's means and the critic's values on
/// its rows, and its gradient with respect to them (into `d_mean` `[b, act]`, `d_value` `[b]`)
/// and to log σ (overwriting `log_std_grad`); `advantages` receives the (normalised)
/// advantages. The one home of the loss, for feed-forward and recurrent actors alike.
pub(crate) fn loss_terms(
    cfg: &PpoConfig,
    log_std: &[f32],
    means: &[f32],
    values: &[f32],
    mb: &Minibatch<'_>,
    out: &mut LossScratch,
    log_std_grad: &mut [f32],
) -> LossTerms {
    let LossScratch {
        advantages,
        d_mean,
        d_value,
    } = out;
    let ad = log_std.len();
    let b = mb.old_log_probs.len();
    // Advantage normalisation per minibatch: Â ← (Â − mean) / (std + 1e-8), std with ddof 1
    // (torch.std), skipped for a single sample as in SB3.
    advantages.clear();
    advantages.extend_from_slice(mb.advantages);
    if cfg.normalize_advantage && b > 1 {
        let mean = advantages.iter().map(|&x| x as f64).sum::<f64>() / b as f64;
        let var = advantages
            .iter()
            .map(|&x| (x as f64 - mean).powi(2))
            .sum::<f64>()
            / (b - 1) as f64;
        let (mean, denom) = (mean as f32, var.sqrt() as f32 + ADV_NORM_EPS);
        for a in advantages.iter_mut() {
            *a = (*a - mean) / denom;
        }
    }

    d_mean.clear();
    d_mean.resize(b * ad, 0.0);
    d_value.clear();
    d_value.resize(b, 0.0);
    log_std_grad.iter_mut().for_each(|g| *g = 0.0);
    let (clip, inv_b) = (cfg.clip_range, 1.0 / b as f32);
    let (mut pg_sum, mut v_sum, mut kl_sum, mut clipped) = (0.0f64, 0.0f64, 0.0f64, 0usize);
    for i in 0..b {
        let mean = &means[i * ad..(i + 1) * ad];
        let act = &mb.actions[i * ad..(i + 1) * ad];
        // log π(a|s) = Σ_j −½ z_j² − log σ_j − ½ log 2π,  z = (a − μ)/σ
        let logp = log_prob(mean, log_std, act);
        // ρ = π(a|s) / π_old(a|s)
        let log_ratio = logp - mb.old_log_probs[i];
        let ratio = log_ratio.exp();
        let adv = advantages[i];
        // L_clip = −min(ρ Â, clip(ρ, 1 − ε, 1 + ε) Â)
        let surr1 = ratio * adv;
        let surr2 = ratio.clamp(1.0 - clip, 1.0 + clip) * adv;
        pg_sum += -(surr1.min(surr2)) as f64;
        // ∂L_clip/∂log π = −ρ Â where the unclipped term is the minimum, else 0.
        let d_logp = if surr1 <= surr2 {
            -ratio * adv * inv_b
        } else {
            0.0
        };
        // ∂log π/∂μ_j = z_j/σ_j,  ∂log π/∂log σ_j = z_j² − 1
        for j in 0..ad {
            let inv_sigma = (-log_std[j]).exp();
            let z = (act[j] - mean[j]) * inv_sigma;
            d_mean[i * ad + j] = d_logp * z * inv_sigma;
            log_std_grad[j] += d_logp * (z * z - 1.0);
        }
        // approx KL = (ρ − 1) − log ρ;  clip fraction counts |ρ − 1| > ε
        kl_sum += ((ratio - 1.0) - log_ratio) as f64;
        clipped += ((ratio - 1.0).abs() > clip) as usize;
        // L_V = vf_coef · mean((V − R)²)  (plain MSE, no ½, SB3):  ∂/∂V = vf_coef · 2(V − R)/B
        let err = values[i] - mb.returns[i];
        v_sum += (err as f64).powi(2);
        d_value[i] = cfg.vf_coef * 2.0 * err * inv_b;
    }
    // Entropy bonus −ent_coef · mean(H), H = Σ_j (½ + ½ log 2π + log σ_j): ∂/∂log σ_j = −ent_coef
    let entropy = entropy(log_std);
    for g in log_std_grad.iter_mut() {
        *g -= cfg.ent_coef;
    }
    LossTerms {
        policy_loss: (pg_sum / b as f64) as f32,
        value_loss: (v_sum / b as f64) as f32,
        entropy,
        approx_kl: (kl_sum / b as f64) as f32,
        clip_fraction: clipped as f32 * inv_b,
    }
}

/// Add one minibatch's statistics to `sums` (and count it), or turn its error into the
/// update's: a non-finite loss is reported with this update's index and `epoch`.
fn accumulate(
    sums: &mut MinibatchStats,
    count: &mut usize,
    step: Result<MinibatchStats>,
    num_updates: u64,
    epoch: usize,
) -> Result<()> {
    match step {
        Ok(s) => {
            sums.loss += s.loss;
            sums.policy_loss += s.policy_loss;
            sums.value_loss += s.value_loss;
            sums.entropy += s.entropy;
            sums.approx_kl += s.approx_kl;
            sums.clip_fraction += s.clip_fraction;
            sums.grad_norm += s.grad_norm;
            sums.smoothness += s.smoothness;
            *count += 1;
            Ok(())
        }
        Err(RlError::NonFiniteLoss { .. }) => Err(RlError::NonFiniteLoss {
            update: num_updates + 1,
            epoch,
        }),
        Err(e) => Err(e),
    }
}

/// `1 − Var(returns − values) / Var(returns)` (population variances, as SB3's helper); NaN when
/// the returns have zero variance.
pub fn explained_variance(values: &[f32], returns: &[f32]) -> f32 {
    let var_r = population_variance(returns.len(), |k| returns[k] as f64);
    if var_r == 0.0 {
        return f32::NAN;
    }
    let var_res = population_variance(returns.len(), |k| (returns[k] - values[k]) as f64);
    (1.0 - var_res / var_r) as f32
}

/// Population variance of `x(0..n)` in two passes (no allocation).
fn population_variance(n: usize, x: impl Fn(usize) -> f64) -> f64 {
    let mean = (0..n).map(&x).sum::<f64>() / n as f64;
    (0..n).map(|k| (x(k) - mean).powi(2)).sum::<f64>() / n as f64
}
