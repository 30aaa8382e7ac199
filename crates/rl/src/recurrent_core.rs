//! A learner's recurrent part ([`RecurrentCore`]): the state [`crate::recurrent`]'s update and
//! rollout work on, held by [`PpoLearner`](crate::PpoLearner) (kept apart from the update so
//! that `ppo` and `recurrent` do not import each other).

use crate::adam::{Adam, AdamConfig};
use crate::gru::{Gru, GruWorkspace};
use rand_chacha::ChaCha8Rng;

/// A learner's recurrent part: the actor's GRU, its gradient and Adam state, the per-env
/// rollout states and the single-env evaluation state.
#[derive(Clone, Debug)]
pub(crate) struct RecurrentCore {
    pub(crate) gru: Gru,
    pub(crate) grad: Vec<f32>,
    pub(crate) adam: Adam,
    /// Each env's state after its last rollout step, `[n_envs, hidden]`; zeroed at that env's
    /// next step if its episode ended.
    pub(crate) hidden: Vec<f32>,
    /// The evaluation state of [`PpoLearner::predict`](crate::PpoLearner::predict), `[hidden]`.
    pub(crate) eval_hidden: Vec<f32>,
    /// Scratch for [`PpoLearner::mean_action`](crate::PpoLearner::mean_action)'s step from the evaluation state.
    pub(crate) eval_next: Vec<f32>,
    pub(crate) ws: GruWorkspace,
    /// ∂L/∂(GRU outputs) of a minibatch, `[rows, hidden]`.
    pub(crate) d_hidden: Vec<f32>,
    /// A minibatch's episode starts and initial states.
    pub(crate) mb_starts: Vec<bool>,
    pub(crate) mb_h0: Vec<f32>,
}

impl RecurrentCore {
    /// A GRU from `obs_dim` to `hidden` ([`Gru::init`] on `rng`) for `n_envs` envs, all states
    /// zero.
    pub(crate) fn new(
        obs_dim: usize,
        hidden: usize,
        n_envs: usize,
        adam: AdamConfig,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let gru = Gru::init(obs_dim, hidden, rng);
        let n = gru.num_params();
        Self {
            grad: vec![0.0; n],
            adam: Adam::new(n, adam),
            hidden: vec![0.0; n_envs * hidden],
            eval_hidden: vec![0.0; hidden],
            eval_next: vec![0.0; hidden],
            ws: GruWorkspace::new(),
            d_hidden: Vec::new(),
            mb_starts: Vec::new(),
            mb_h0: Vec::new(),
            gru,
        }
    }

    pub(crate) fn hidden_dim(&self) -> usize {
        self.gru.hidden_dim()
    }

    /// Zero the rollout state of every env whose previous step ended its episode.
    pub(crate) fn reset_ended(&mut self, ended: &[bool]) {
        let h = self.hidden_dim();
        for (row, &e) in self.hidden.chunks_exact_mut(h).zip(ended) {
            if e {
                row.fill(0.0);
            }
        }
    }
}
