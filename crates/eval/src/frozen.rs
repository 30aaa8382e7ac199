//! A trained network acting as a frozen player of the game: deterministic (the mean action,
//! clipped to the action box), as frozen opponents and evaluations act
//! (docs/decisions.md#evaluation).

use rl::FrozenPolicy;

/// A frozen policy seen by the environment crate.
#[derive(Clone)]
pub struct Frozen(pub FrozenPolicy);

impl env::Policy for Frozen {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        self.0.act(obs, action);
    }
    /// A recurrent network's state is zeroed at every episode start (a no-op otherwise).
    fn reset(&mut self) {
        self.0.reset_state();
    }
}

/// Load a frozen policy from a checkpoint written by the learner.
pub fn load(path: &std::path::Path) -> anyhow::Result<Frozen> {
    FrozenPolicy::load(path)
        .map(Frozen)
        .map_err(|e| anyhow::anyhow!("cannot load model {}: {e}", path.display()))
}

/// What the white-box attacks read ([`env::white_box`]): the actor's mean, the critic, and
/// their gradients to the observation (the hand-written MLP's backward pass); a recurrent
/// network's copy follows the protagonist's state through `advance`.
impl env::Differentiable for Frozen {
    fn is_stateful(&self) -> bool {
        self.0.is_recurrent()
    }
    /// One step of the recurrent state, exactly as [`FrozenPolicy::act`] takes it.
    fn advance(&mut self, obs: &[f32]) {
        if self.0.is_recurrent() {
            let mut action = vec![0.0; self.0.action_space().dim()];
            self.0.act(obs, &mut action);
        }
    }
    fn mean_action(&mut self, obs: &[f32], mean: &mut [f32]) {
        self.0.mean_action(obs, mean);
    }
    fn mean_input_gradient(&mut self, obs: &[f32], d_mean: &[f32], d_obs: &mut [f32]) {
        self.0.mean_input_gradient(obs, d_mean, d_obs);
    }
    fn value(&mut self, obs: &[f32]) -> f32 {
        self.0.value(obs)
    }
    fn value_input_gradient(&mut self, obs: &[f32], d_obs: &mut [f32]) {
        self.0.value_input_gradient(obs, d_obs);
    }
}
