//! The one thing the environment asks of a policy (docs/architecture.md#crates: "defines the small
//! traits a policy must satisfy; knows no neural network").

/// A deterministic map from the observations of an episode to an action, e.g. a frozen PPO
/// actor's mean.
///
/// `&mut self` lets an implementation keep scratch buffers, and a policy with memory (a
/// recurrent actor) its state; the action must depend on nothing but the observations of its
/// episode so far, the state being zeroed by [`Policy::reset`] at each episode start (frozen
/// opponents are deterministic, docs/decisions.md#evaluation).
pub trait Policy: Send {
    /// Write the action for `obs` into `action` (its length is the action dimension).
    fn act(&mut self, obs: &[f32], action: &mut [f32]);

    /// A new episode starts: a policy with memory zeroes it here. Called before the first
    /// [`Policy::act`] of every episode; nothing to do for a memory-less policy (the default).
    fn reset(&mut self) {}
}

impl<P: Policy + ?Sized> Policy for Box<P> {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        (**self).act(obs, action)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

/// A policy from a closure, for scripted opponents and tests.
pub struct FnPolicy<F>(pub F);

impl<F: FnMut(&[f32], &mut [f32]) + Send> Policy for FnPolicy<F> {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        (self.0)(obs, action)
    }
}

/// The same action whatever the observation (e.g. an adversary that drifts at a fixed rate).
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantPolicy(pub Vec<f32>);

impl Policy for ConstantPolicy {
    fn act(&mut self, _obs: &[f32], action: &mut [f32]) {
        action.copy_from_slice(&self.0);
    }
}
