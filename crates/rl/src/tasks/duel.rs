//! A deterministic toy two-player task: the protagonist (player 0) tries to match the adversary's
//! action, the adversary (player 1) tries to be far from it.
//!
//! Both see the constant observation `[1]`; actions `a, b ∈ [−4, 4]` (wide, so that clipping a
//! unit-variance Gaussian near the centre hardly biases the protagonist); rewards
//! `r₀ = −(a − b)²`, `r₁ = +(a − b)²` (zero-sum); episodes are 16 steps, truncated. The best
//! response of the protagonist is `a = b`; of the adversary, the box edge farther from `a`. No
//! randomness at all: every outcome depends only on the two policies.

use gym::{BoxSpace, TwoPlayerEnv, TwoPlayerStep};

/// Action bound of both players in [`TrackingDuel`].
pub const DUEL_ACTION_BOUND: f32 = 4.0;
/// Episode length of [`TrackingDuel`].
pub const DUEL_EPISODE_STEPS: u32 = 16;

/// The toy duel (see the module docs).
#[derive(Clone, Debug, Default)]
pub struct TrackingDuel {
    t: u32,
}

impl TrackingDuel {
    /// A new duel.
    pub fn new() -> Self {
        Self { t: 0 }
    }
}

impl TwoPlayerEnv for TrackingDuel {
    type Error = std::convert::Infallible;
    fn observation_space(&self, _player: usize) -> BoxSpace {
        BoxSpace::uniform(1, 1.0, 1.0)
    }
    fn action_space(&self, _player: usize) -> BoxSpace {
        BoxSpace::uniform(1, -DUEL_ACTION_BOUND, DUEL_ACTION_BOUND)
    }
    fn reset_into(&mut self, _seed: Option<u64>, obs: [&mut [f32]; 2]) -> Result<(), Self::Error> {
        self.t = 0;
        obs[0][0] = 1.0;
        obs[1][0] = 1.0;
        Ok(())
    }
    fn step_into(
        &mut self,
        actions: [&[f32]; 2],
        obs: [&mut [f32]; 2],
    ) -> Result<TwoPlayerStep, Self::Error> {
        let clip = |a: f32| a.clamp(-DUEL_ACTION_BOUND, DUEL_ACTION_BOUND);
        let gap = clip(actions[0][0]) - clip(actions[1][0]);
        self.t += 1;
        obs[0][0] = 1.0;
        obs[1][0] = 1.0;
        Ok(TwoPlayerStep {
            rewards: [(-gap * gap) as f64, (gap * gap) as f64],
            terminated: false,
            truncated: self.t >= DUEL_EPISODE_STEPS,
        })
    }
}
