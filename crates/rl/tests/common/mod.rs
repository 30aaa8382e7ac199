//! Helpers shared by the learner's integration tests.

use rl::PpoLearner;

/// Every parameter of a learner (actor, critic, log-std) as bits, for bit-for-bit comparisons.
pub fn bits(l: &PpoLearner) -> Vec<u32> {
    l.actor()
        .params()
        .iter()
        .chain(l.critic().params())
        .chain(l.log_std())
        .map(|x| x.to_bits())
        .collect()
}
