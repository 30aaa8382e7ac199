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
}

/// Load a frozen policy from a checkpoint written by the learner.
pub fn load(path: &std::path::Path) -> anyhow::Result<Frozen> {
    FrozenPolicy::load(path)
        .map(Frozen)
        .map_err(|e| anyhow::anyhow!("cannot load model {}: {e}", path.display()))
}
