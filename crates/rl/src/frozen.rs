//! A frozen policy: inference only (deterministic mean action and value), no optimiser, no RNG.
//!
//! This is what other crates evaluate: a trained protagonist or adversary loaded from a
//! checkpoint and acted deterministically (SB3's `predict(deterministic=True)`), e.g. in a gauntlet.
//!
//! A recurrent policy ([`crate::recurrent`]) also holds its GRU and the state of the one
//! episode it is acting in: [`FrozenPolicy::act`] advances the state, everything else
//! ([`FrozenPolicy::mean_action`], [`FrozenPolicy::mean_input_gradient`]) reads it without
//! advancing it, and the caller zeroes it with [`FrozenPolicy::reset_state`] at every episode
//! start (a no-op for a feed-forward policy, so callers can always call it). The critic is
//! feed-forward either way.

use crate::error::{Result, RlError};
use crate::gru::{Gru, GruWorkspace};
use crate::mlp::{Mlp, MlpWorkspace};
use crate::policy::deterministic_action;
use crate::ppo::PpoLearner;
use gym::BoxSpace;

/// Actor, critic and log-std of a trained agent (and a recurrent actor's GRU and state), for
/// inference only. `Clone` it per thread (a clone carries the state it had).
#[derive(Clone, Debug)]
pub struct FrozenPolicy {
    pub(crate) actor: Mlp,
    pub(crate) critic: Mlp,
    pub(crate) log_std: Vec<f32>,
    pub(crate) obs_space: BoxSpace,
    pub(crate) action_space: BoxSpace,
    ws_actor: MlpWorkspace,
    ws_critic: MlpWorkspace,
    /// The input of the last forward pass whose activations each workspace holds (empty:
    /// unknown), so that a gradient at the observation just evaluated needs no second pass.
    last_actor_obs: Vec<f32>,
    last_critic_obs: Vec<f32>,
    /// A recurrent actor's GRU and its state (`None` for a feed-forward actor).
    pub(crate) recurrent: Option<FrozenGru>,
}

/// The GRU of a recurrent frozen policy and the state of its current episode.
#[derive(Clone, Debug)]
pub(crate) struct FrozenGru {
    pub(crate) gru: Gru,
    ws: GruWorkspace,
    /// The state entering the next step, `[hidden]`.
    hidden: Vec<f32>,
    /// ∂L/∂(the step's new state), and a parameter-gradient sink, for the input gradient.
    d_hidden: Vec<f32>,
    d_params: Vec<f32>,
}

/// Whether `last` is `obs`.
fn last_input_is(last: &[f32], obs: &[f32]) -> bool {
    !last.is_empty() && *last == *obs
}

/// Remember `obs` as the last forward pass's input.
fn remember(last: &mut Vec<f32>, obs: &[f32]) {
    last.clear();
    last.extend_from_slice(obs);
}

/// A policy's networks and spaces: actor, critic, log-std, observation space, action space.
type Parts = (Mlp, Mlp, Vec<f32>, BoxSpace, BoxSpace);

impl FrozenPolicy {
    /// Assemble from parts (checked for consistent dimensions).
    pub fn new(
        actor: Mlp,
        critic: Mlp,
        log_std: Vec<f32>,
        obs_space: BoxSpace,
        action_space: BoxSpace,
    ) -> Result<Self> {
        Self::assemble(None, (actor, critic, log_std, obs_space, action_space))
    }

    /// [`new`](Self::new), or with `gru` a recurrent policy: `gru` reads the observation, the
    /// actor its state, which starts at zero. Dimensions are checked.
    fn assemble(gru: Option<Gru>, parts: Parts) -> Result<Self> {
        let (actor, critic, log_std, obs_space, action_space) = parts;
        if let Some(gru) = &gru {
            if gru.input_dim() != obs_space.dim() || actor.input_dim() != gru.hidden_dim() {
                return Err(RlError::Space(format!(
                    "GRU {} → {} does not fit observations of dim {} and an actor reading {}",
                    gru.input_dim(),
                    gru.hidden_dim(),
                    obs_space.dim(),
                    actor.input_dim()
                )));
            }
        }
        // What reads the observation: the GRU (checked above), or the actor itself.
        let reads = gru.as_ref().map_or(actor.input_dim(), Gru::input_dim);
        if reads != obs_space.dim() || critic.input_dim() != obs_space.dim() {
            return Err(RlError::Space(
                "actor/critic input width differs from the observation space".into(),
            ));
        }
        if actor.output_dim() != action_space.dim()
            || log_std.len() != action_space.dim()
            || critic.output_dim() != 1
        {
            return Err(RlError::Space(
                "actor/log-std width differs from the action space, or critic is not scalar".into(),
            ));
        }
        Ok(Self {
            actor,
            critic,
            log_std,
            obs_space,
            action_space,
            ws_actor: MlpWorkspace::new(),
            ws_critic: MlpWorkspace::new(),
            last_actor_obs: Vec::new(),
            last_critic_obs: Vec::new(),
            recurrent: gru.map(|gru| {
                let h = gru.hidden_dim();
                FrozenGru {
                    ws: GruWorkspace::new(),
                    hidden: vec![0.0; h],
                    d_hidden: vec![0.0; h],
                    d_params: vec![0.0; gru.num_params()],
                    gru,
                }
            }),
        })
    }

    /// A snapshot of a learner's current networks (a recurrent one's state starts at zero,
    /// not at the learner's evaluation state).
    pub fn from_learner(learner: &PpoLearner) -> Self {
        let parts = (
            learner.actor().clone(),
            learner.critic().clone(),
            learner.log_std().to_vec(),
            learner.observation_space().clone(),
            learner.action_space().clone(),
        );
        Self::assemble(learner.gru().cloned(), parts).expect("a learner's parts are consistent")
    }

    /// Whether the actor is recurrent (holds a state between calls of [`act`](Self::act)).
    pub fn is_recurrent(&self) -> bool {
        self.recurrent.is_some()
    }

    /// The recurrent actor's GRU (`None` for a feed-forward actor).
    pub fn gru(&self) -> Option<&Gru> {
        self.recurrent.as_ref().map(|r| &r.gru)
    }

    /// The recurrent state entering the next [`act`](Self::act), `[hidden]` (empty for a
    /// feed-forward actor).
    pub fn hidden_state(&self) -> &[f32] {
        self.recurrent.as_ref().map_or(&[], |r| &r.hidden[..])
    }

    /// Start a new episode: zero the recurrent state. Call it before the first step of every
    /// episode; a no-op for a feed-forward actor.
    pub fn reset_state(&mut self) {
        if let Some(r) = &mut self.recurrent {
            r.hidden.fill(0.0);
            self.last_actor_obs.clear();
        }
    }

    /// Deterministic action: the Gaussian mean clipped to the action box (batch-1 GEMV path).
    /// A recurrent actor first advances its state by this observation and reads μ from the new
    /// state (the same arithmetic as the learner's [`PpoLearner::predict`], bit for bit).
    pub fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        match &mut self.recurrent {
            None => deterministic_action(
                &self.actor,
                &mut self.ws_actor,
                &self.action_space,
                obs,
                action,
            ),
            Some(r) => {
                r.gru.step(obs, &mut r.hidden, 1, &mut r.ws);
                deterministic_action(
                    &self.actor,
                    &mut self.ws_actor,
                    &self.action_space,
                    &r.hidden,
                    action,
                );
            }
        }
        self.last_actor_obs.clear();
    }

    /// The unclipped Gaussian mean μ(s). A recurrent actor reads it from the state one step
    /// on from its current one, which is *not* advanced: the mean [`act`](Self::act) would
    /// take for `obs` now.
    pub fn mean_action(&mut self, obs: &[f32], mean: &mut [f32]) {
        mean.copy_from_slice(self.mean_forward(obs));
        remember(&mut self.last_actor_obs, obs);
    }

    /// The forward pass of [`mean_action`](Self::mean_action) (its activations stay in the
    /// workspaces for the input gradient); returns μ.
    fn mean_forward(&mut self, obs: &[f32]) -> &[f32] {
        match &mut self.recurrent {
            None => self.actor.forward(obs, 1, &mut self.ws_actor),
            Some(r) => {
                // One step from the held state (the same arithmetic as `Gru::step`).
                let next = r
                    .gru
                    .forward_sequence(obs, &r.hidden, &[false], 1, 1, &mut r.ws);
                self.actor.forward(next, 1, &mut self.ws_actor)
            }
        }
    }

    /// ∂L/∂s for a loss L of the Gaussian mean μ(s), given `d_mean` = ∂L/∂μ: the gradient a
    /// white-box attack on the observation follows (the deterministic action is μ clipped, so
    /// inside the box this is its gradient). For a recurrent actor, the gradient of
    /// [`mean_action`](Self::mean_action)'s μ through this one GRU step, with the state
    /// entering it held fixed (an attack perturbs the current observation only).
    pub fn mean_input_gradient(&mut self, obs: &[f32], d_mean: &[f32], d_obs: &mut [f32]) {
        if !last_input_is(&self.last_actor_obs, obs) {
            self.mean_forward(obs);
        }
        match &mut self.recurrent {
            None => self.actor.input_gradient(&mut self.ws_actor, d_mean, d_obs),
            Some(r) => {
                self.actor
                    .input_gradient(&mut self.ws_actor, d_mean, &mut r.d_hidden);
                r.d_params.fill(0.0);
                r.gru
                    .backward_sequence(&mut r.ws, &r.d_hidden, &mut r.d_params, Some(d_obs), None);
            }
        }
    }

    /// ∂V/∂s, the critic's sensitivity to the observation (a value-guided attack lowers V).
    /// The critic is feed-forward for a recurrent actor too, so this needs no state.
    pub fn value_input_gradient(&mut self, obs: &[f32], d_obs: &mut [f32]) {
        if !last_input_is(&self.last_critic_obs, obs) {
            self.critic.forward(obs, 1, &mut self.ws_critic);
        }
        self.critic
            .input_gradient(&mut self.ws_critic, &[1.0], d_obs);
    }

    /// The critic's value V(s).
    pub fn value(&mut self, obs: &[f32]) -> f32 {
        let v = self.critic.forward(obs, 1, &mut self.ws_critic)[0];
        remember(&mut self.last_critic_obs, obs);
        v
    }

    /// Deterministic action and value in one call (what `inference_us` measures).
    pub fn act_and_value(&mut self, obs: &[f32], action: &mut [f32]) -> f32 {
        self.act(obs, action);
        self.value(obs)
    }

    /// Observation space.
    pub fn observation_space(&self) -> &BoxSpace {
        &self.obs_space
    }
    /// Action space.
    pub fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }
    /// The log-std the policy was trained with (not used by deterministic actions).
    pub fn log_std(&self) -> &[f32] {
        &self.log_std
    }
    /// The actor network.
    pub fn actor(&self) -> &Mlp {
        &self.actor
    }
    /// The critic network.
    pub fn critic(&self) -> &Mlp {
        &self.critic
    }

    /// Error unless this policy was trained for exactly these spaces.
    pub fn expect_spaces(&self, obs_space: &BoxSpace, action_space: &BoxSpace) -> Result<()> {
        for (mine, theirs, what, given) in [
            (&self.obs_space, obs_space, "expects observations", "got"),
            (
                &self.action_space,
                action_space,
                "produces actions",
                "env wants",
            ),
        ] {
            if mine != theirs {
                return Err(RlError::Space(format!(
                    "policy {what} of dim {} in {:?}..{:?}, {given} dim {}",
                    mine.dim(),
                    mine.low,
                    mine.high,
                    theirs.dim()
                )));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn the_input_gradients_of_mean_and_value_match_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let actor = Mlp::orthogonal(&[12, 16, 16, 2], 2f64.sqrt(), 1.0, &mut rng);
        let critic = Mlp::orthogonal(&[12, 16, 16, 1], 2f64.sqrt(), 1.0, &mut rng);
        let mut p = FrozenPolicy::new(
            actor,
            critic,
            vec![0.0; 2],
            BoxSpace::uniform(12, -1.0, 1.0),
            BoxSpace::uniform(2, -1.0, 1.0),
        )
        .unwrap();
        let obs: Vec<f32> = (0..12).map(|j| 0.5 * ((j as f32) * 0.41).sin()).collect();
        let (mut g_mean, mut g_value) = (vec![0.0f32; 12], vec![0.0f32; 12]);
        // L = μ_0 − 2 μ_1.
        p.mean_input_gradient(&obs, &[1.0, -2.0], &mut g_mean);
        p.value_input_gradient(&obs, &mut g_value);
        let mut mean = [0.0f32; 2];
        let mut at = |o: &[f32], p: &mut FrozenPolicy| -> (f64, f64) {
            p.mean_action(o, &mut mean);
            (mean[0] as f64 - 2.0 * mean[1] as f64, p.value(o) as f64)
        };
        let h = 1e-2f32;
        for k in 0..12 {
            let (mut a, mut b) = (obs.clone(), obs.clone());
            a[k] += h;
            b[k] -= h;
            let ((la, va), (lb, vb)) = (at(&a, &mut p), at(&b, &mut p));
            let fd = [(la - lb) / (2.0 * h as f64), (va - vb) / (2.0 * h as f64)];
            for (what, g, fd) in [("mean", g_mean[k], fd[0]), ("value", g_value[k], fd[1])] {
                assert!(
                    (g as f64 - fd).abs() <= 1e-3 * fd.abs().max(0.1),
                    "{what} entry {k}: {g} against finite differences {fd}"
                );
            }
        }
    }
}
