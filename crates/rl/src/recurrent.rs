//! A recurrent actor for PPO: observation → GRU ([`crate::gru`]) → the actor MLP → Gaussian
//! mean μ, with σ state-independent as for the feed-forward actor. Switched on by
//! [`PpoConfig::recurrent`](crate::PpoConfig::recurrent).
//!
//! **The critic stays the feed-forward MLP on the observation.** PPO's value function is only
//! a baseline for the advantage: any function of the observation keeps the policy gradient
//! unbiased, and a worse baseline only costs variance. A second GRU would double the recurrent
//! work in the rollout and the update, and make the value of the observation after a rollout
//! (GAE's bootstrap) and of a truncated episode's final observation depend on a state the
//! critic would also have to carry. A memory-less critic is what lets those stay as they are.
//!
//! **Rollout** ([`PpoLearner::act`]). The learner keeps each env's GRU state `[n_envs, hidden]`,
//! zero at the start. Each step zeroes the state of every env whose previous step ended its
//! episode (the buffer's `episode_starts`), stores the state entering the step in the buffer
//! (`RolloutBuffer::hidden_states`), and advances all envs by one [`Gru::step`] in one batch.
//!
//! **Update** ([`PpoLearner::update`]). Each env's rollout is cut into chunks of `seq_len`
//! consecutive steps; a chunk starts from the state stored at its first step (the usual
//! "stored state" approach: the state the rollout had, computed with the weights of the
//! time), and an episode start inside a chunk resets the state there
//! ([`Gru::forward_sequence`]'s `starts`). Every epoch shuffles the chunks with the learner's
//! RNG (Fisher–Yates, as the transitions of a feed-forward learner) and cuts them into
//! minibatches of `batch_size / seq_len` whole chunks (a smaller last one if they do not
//! divide). The loss per step is the feed-forward learner's, from the same code; its gradient
//! flows through the actor MLP into the GRU ([`Gru::backward_sequence`], no gradient into the
//! stored initial states), and the GRU's parameters are one more block of the global
//! gradient-norm clip and of Adam, like actor, critic and log-std.
//!
//! The rollout steps all envs at once and the update all chunks of a minibatch at once; at
//! different batch sizes the kernels may differ (one env takes the batch-1 GEMV path), so the
//! first epoch's ratio is 1 to rounding, not necessarily bit for bit; nothing depends on it.
//!
//! **Evaluation.** [`PpoLearner::predict`] runs on a separate single-env evaluation state,
//! advanced by each call and zeroed by [`PpoLearner::reset_eval_state`];
//! [`PpoLearner::mean_action`] reads it without advancing it. A [`crate::FrozenPolicy`] of a
//! recurrent learner holds its own single-env state the same way
//! ([`crate::FrozenPolicy::reset_state`]).
//!
//! SA-PPO's regulariser is not defined for a recurrent actor yet (the configuration refuses
//! the combination).

use crate::error::Result;
use crate::gru::Gru;
use crate::mlp::Grads;
use crate::policy::clip_to_box;
use crate::ppo::{
    check_minibatch, loss_terms, Minibatch, MinibatchStats, PpoLearner, Scratch, UpdateStats,
};
use crate::simd::sum_sq;

/// A minibatch of whole sequences for a recurrent learner: `n_seq` sequences of `seq_len`
/// steps each, every field time-major (row `s · n_seq + j` is step `s` of sequence `j`).
#[derive(Clone, Copy, Debug)]
pub struct SequenceMinibatch<'a> {
    /// The transitions, `seq_len × n_seq` rows, time-major.
    pub steps: Minibatch<'a>,
    /// Episode starts `[seq_len, n_seq]`, time-major: a sequence's state is reset to zero
    /// before such a step.
    pub episode_starts: &'a [bool],
    /// Each sequence's GRU state entering its first step, `[n_seq, hidden]`.
    pub initial_hidden: &'a [f32],
    /// Steps per sequence.
    pub seq_len: usize,
}

impl PpoLearner {
    /// Whether the actor is recurrent ([`crate::PpoConfig::recurrent`]).
    pub fn is_recurrent(&self) -> bool {
        self.recurrent.is_some()
    }

    /// The recurrent actor's GRU (observation → state the actor MLP reads); `None` for a
    /// feed-forward actor.
    pub fn gru(&self) -> Option<&Gru> {
        self.recurrent.as_ref().map(|r| &r.gru)
    }

    /// Mutable GRU (e.g. to set weights; Adam state is not touched).
    pub fn gru_mut(&mut self) -> Option<&mut Gru> {
        self.recurrent.as_mut().map(|r| &mut r.gru)
    }

    /// Each env's rollout state after its last step, `[n_envs, hidden]` (`None` for a
    /// feed-forward actor).
    pub fn rollout_hidden(&self) -> Option<&[f32]> {
        self.recurrent.as_ref().map(|r| &r.hidden[..])
    }

    /// The single-env evaluation state of [`predict`](Self::predict), `[hidden]` (`None` for a
    /// feed-forward actor).
    pub fn eval_hidden(&self) -> Option<&[f32]> {
        self.recurrent.as_ref().map(|r| &r.eval_hidden[..])
    }

    /// Zero the evaluation state of [`predict`](Self::predict): call it at every episode start
    /// of an evaluation. A no-op for a feed-forward actor.
    pub fn reset_eval_state(&mut self) {
        if let Some(r) = &mut self.recurrent {
            r.eval_hidden.fill(0.0);
        }
    }

    /// The GRU's gradient of the last minibatch before clipping (the [`Gru::params`] layout);
    /// `None` for a feed-forward actor. The other blocks are in
    /// [`gradients`](Self::gradients).
    pub fn gru_gradient(&self) -> Option<&[f32]> {
        self.recurrent.as_ref().map(|r| &r.grad[..])
    }

    /// Deterministic actions (the clipped means) for all envs at once on the rollout's per-env
    /// states (`obs` `[n_envs, obs_dim]`, `actions` `[n_envs, action_dim]`), storing nothing:
    /// how a frozen player of a shared rollout acts ([`crate::SelfPlayTrainer`]). A recurrent
    /// actor resets the states of envs whose episode ended (see
    /// [`observe_episode_ends`](Self::observe_episode_ends)) and advances them, as
    /// [`act`](Self::act) does.
    pub fn act_deterministic(&mut self, obs: &[f32], actions: &mut [f32]) {
        let (n, od, ad) = (self.n_envs, self.obs_space.dim(), self.action_space.dim());
        assert_eq!(
            obs.len(),
            n * od,
            "act_deterministic: obs is not [n_envs, obs_dim]"
        );
        assert_eq!(
            actions.len(),
            n * ad,
            "act_deterministic: actions is not [n_envs, action_dim]"
        );
        let means = match &mut self.recurrent {
            None => self.actor.forward(obs, n, &mut self.scratch.ws_actor),
            Some(rec) => {
                rec.reset_ended(&self.last_episode_starts);
                rec.gru.step(obs, &mut rec.hidden, n, &mut rec.ws);
                self.actor
                    .forward(&rec.hidden, n, &mut self.scratch.ws_actor)
            }
        };
        for (m, a) in means.chunks_exact(ad).zip(actions.chunks_exact_mut(ad)) {
            clip_to_box(m, &self.action_space.low, &self.action_space.high, a);
        }
    }

    /// Note which envs' episodes ended at the last step without recording a transition (the
    /// counterpart of [`record`](Self::record) for [`act_deterministic`](Self::act_deterministic)),
    /// so that their recurrent states are reset before the next step.
    pub fn observe_episode_ends(&mut self, terminated: &[bool], truncated: &[bool]) {
        assert!(terminated.len() == self.n_envs && truncated.len() == self.n_envs);
        for ((s, &te), &tr) in self
            .last_episode_starts
            .iter_mut()
            .zip(terminated)
            .zip(truncated)
        {
            *s = te || tr;
        }
    }

    /// One gradient step on a minibatch of sequences:
    /// [`compute_sequence_gradients`](Self::compute_sequence_gradients), then
    /// [`apply_gradients`](Self::apply_gradients). A non-finite loss or gradient leaves the
    /// weights untouched and is [`crate::RlError::NonFiniteLoss`].
    pub fn train_sequence_minibatch(
        &mut self,
        mb: SequenceMinibatch<'_>,
    ) -> Result<MinibatchStats> {
        let stats = self.compute_sequence_gradients(mb);
        self.apply_if_finite(stats)
    }

    /// The PPO loss of a recurrent actor on a minibatch of sequences and its gradient with
    /// respect to every parameter (GRU, actor, critic, log-std; left in the learner, see
    /// [`gradients`](Self::gradients) and [`gru_gradient`](Self::gru_gradient)); the weights
    /// are not changed. The per-step loss (and advantage normalisation over the whole
    /// minibatch) is [`compute_gradients`](Self::compute_gradients)'s.
    ///
    /// # Panics
    /// On a feed-forward learner, or if the fields' shapes disagree.
    pub fn compute_sequence_gradients(&mut self, mb: SequenceMinibatch<'_>) -> MinibatchStats {
        let (od, ad) = (self.obs_space.dim(), self.action_space.dim());
        let rows = check_minibatch(&mb.steps, od, ad);
        let rec = self.recurrent.as_mut().expect(
            "PpoLearner::compute_sequence_gradients on a feed-forward learner (compute_gradients)",
        );
        let (t, h) = (mb.seq_len, rec.hidden_dim());
        assert!(
            t > 0 && rows % t == 0,
            "SequenceMinibatch: {rows} rows are not whole sequences of {t}"
        );
        let b = rows / t;
        assert_eq!(
            mb.episode_starts.len(),
            rows,
            "SequenceMinibatch: episode_starts is not [seq_len, n_seq]"
        );
        assert_eq!(
            mb.initial_hidden.len(),
            b * h,
            "SequenceMinibatch: initial_hidden is not [n_seq, hidden]"
        );
        let cfg = &self.config;
        let Scratch {
            ws_actor,
            ws_critic,
            loss: loss_out,
            ..
        } = &mut self.scratch;
        let obs = mb.steps.obs;

        // Forward: the GRU's states over the sequences, μ from them, V from the observations.
        let states =
            rec.gru
                .forward_sequence(obs, mb.initial_hidden, mb.episode_starts, t, b, &mut rec.ws);
        let means = self.actor.forward(states, rows, ws_actor);
        let values = self.critic.forward(obs, rows, ws_critic);
        let terms = loss_terms(
            cfg,
            &self.log_std,
            means,
            values,
            &mb.steps,
            loss_out,
            &mut self.log_std_grad,
        );

        // Backward: actor (also to its input, the states), then through time into the GRU.
        rec.d_hidden.resize(rows * h, 0.0);
        self.actor.backward(
            states,
            rows,
            ws_actor,
            &loss_out.d_mean,
            Grads::Overwrite(&mut self.actor_grad),
            Some(&mut rec.d_hidden),
        );
        rec.grad.fill(0.0);
        rec.gru
            .backward_sequence(&mut rec.ws, &rec.d_hidden, &mut rec.grad, None, None);
        let critic_grad = Grads::Overwrite(&mut self.critic_grad);
        self.critic
            .backward(obs, rows, ws_critic, &loss_out.d_value, critic_grad, None);

        let grad_norm = (sum_sq(&self.actor_grad)
            + sum_sq(&self.critic_grad)
            + sum_sq(&self.log_std_grad)
            + sum_sq(&rec.grad))
        .sqrt() as f32;
        terms.stats(terms.loss(cfg), grad_norm, 0.0)
    }

    /// [`update`](Self::update) of a recurrent learner: `n_epochs` passes, each over a fresh
    /// permutation of the rollout's chunks (env `e`'s steps `c·seq_len ..` are chunk
    /// `c·n_envs + e`), cut into minibatches of `batch_size / seq_len` chunks.
    pub(crate) fn update_sequences(&mut self) -> Result<UpdateStats> {
        let (n, od, ad) = (self.n_envs, self.obs_space.dim(), self.action_space.dim());
        let seq = self.config.recurrent.as_ref().expect("recurrent").seq_len;
        let h = self.recurrent.as_ref().expect("recurrent").hidden_dim();
        let per_batch = self.config.batch_size / seq;
        let total = n * (self.config.n_steps / seq);
        // Buffer row of step s of chunk k (step-major buffer: row = t · n_envs + e).
        let row = move |k: usize, s: usize| ((k / n) * seq + s) * n + k % n;
        self.run_epochs(total, per_batch, |l, group, rows| {
            let rec = l.recurrent.as_mut().expect("recurrent");
            let mut starts = std::mem::take(&mut rec.mb_starts);
            let mut h0 = std::mem::take(&mut rec.mb_h0);
            starts.clear();
            h0.clear();
            for &k in group {
                let r = row(k, 0);
                h0.extend_from_slice(&l.buffer.hidden_states[r * h..(r + 1) * h]);
            }
            // Time-major: all chunks' step 0, then all chunks' step 1, ...
            for s in 0..seq {
                for &k in group {
                    let r = row(k, s);
                    rows.push(&l.buffer, r, od, ad);
                    starts.push(l.buffer.episode_starts[r]);
                }
            }
            let step = l.train_sequence_minibatch(SequenceMinibatch {
                steps: rows.minibatch(),
                episode_starts: &starts,
                initial_hidden: &h0,
                seq_len: seq,
            });
            let rec = l.recurrent.as_mut().expect("recurrent");
            rec.mb_starts = starts;
            rec.mb_h0 = h0;
            step
        })
    }
}
