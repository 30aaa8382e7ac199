//! Diagonal Gaussian policy with a state-independent log-std (SB3's `DiagGaussianDistribution`).
//!
//! The actor MLP gives the mean μ(s); a learned vector `log_std` (initialised to 0) gives σ = exp(log_std),
//! the same for every state. Log-probability and entropy are summed over action dimensions:
//!
//! - `log π(a|s) = Σ_j [ −½ ((a_j − μ_j)/σ_j)² − log σ_j − ½ log 2π ]`
//! - `H = Σ_j [ ½ + ½ log 2π + log σ_j ]`
//!
//! Sampling is `a = μ + σ ε` with ε ~ N(0, I). As in SB3, the *unclipped* sample is what the rollout
//! stores (its log-probability is what the ratio uses); only the copy sent to the environment is clipped
//! to the action box ([`clip_to_box`]).

use crate::init::standard_normal;
use crate::mlp::{Mlp, MlpWorkspace};
use gym::BoxSpace;
use rand_chacha::ChaCha8Rng;

/// ½ log(2π).
pub const HALF_LOG_2PI: f32 = 0.918_938_5;

/// Log-probability of `action` under N(`mean`, diag(exp(`log_std`))²), summed over dimensions.
pub fn log_prob(mean: &[f32], log_std: &[f32], action: &[f32]) -> f32 {
    let mut s = 0.0f32;
    for ((&m, &ls), &a) in mean.iter().zip(log_std).zip(action) {
        let z = (a - m) * (-ls).exp();
        s += -0.5 * z * z - ls - HALF_LOG_2PI;
    }
    s
}

/// Entropy of the diagonal Gaussian, summed over dimensions (independent of the state).
pub fn entropy(log_std: &[f32]) -> f32 {
    log_std.iter().map(|&ls| 0.5 + HALF_LOG_2PI + ls).sum()
}

/// Draw `a = μ + σ ε` into `action` (ε ~ N(0, I) from `rng`, one normal per dimension in order).
pub fn sample(mean: &[f32], log_std: &[f32], rng: &mut ChaCha8Rng, action: &mut [f32]) {
    for ((a, &m), &ls) in action.iter_mut().zip(mean).zip(log_std) {
        *a = m + ls.exp() * standard_normal(rng) as f32;
    }
}

/// The deterministic action for one observation: the actor's Gaussian mean μ(s) clipped to
/// the action box (SB3's `predict(deterministic=True)`), on the batch-1 GEMV path; what a
/// learner's `predict` and a frozen policy's `act` both are.
pub fn deterministic_action(
    actor: &Mlp,
    ws: &mut MlpWorkspace,
    space: &BoxSpace,
    obs: &[f32],
    action: &mut [f32],
) {
    let mean = actor.forward(obs, 1, ws);
    clip_to_box(mean, &space.low, &space.high, action);
}

/// Clip `action` element-wise to `[low, high]` (what SB3 does before `env.step`).
pub fn clip_to_box(action: &[f32], low: &[f32], high: &[f32], out: &mut [f32]) {
    for (((o, &a), &lo), &hi) in out.iter_mut().zip(action).zip(low).zip(high) {
        *o = a.max(lo).min(hi);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn log_prob_matches_closed_form_1d() {
        // N(0.5, 2²) at 1.5: −½(0.5)² − ln 2 − ½ ln 2π
        let lp = log_prob(&[0.5], &[2f32.ln()], &[1.5]);
        let want = -0.125 - 2f64.ln() - 0.5 * (2.0 * std::f64::consts::PI).ln();
        assert!((lp as f64 - want).abs() < 1e-6);
        let h = entropy(&[0.0, 0.0]);
        assert!((h as f64 - 2.0 * (0.5 + 0.5 * (2.0 * std::f64::consts::PI).ln())).abs() < 1e-6);
    }

    #[test]
    fn sample_statistics_and_clip() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (mean, log_std) = ([1.0f32, -2.0], [0.0f32, 1f32.ln() - 1.0]);
        let n = 50_000;
        let mut sum = [0.0f64; 2];
        let mut sq = [0.0f64; 2];
        let mut a = [0.0f32; 2];
        for _ in 0..n {
            sample(&mean, &log_std, &mut rng, &mut a);
            for j in 0..2 {
                sum[j] += a[j] as f64;
                sq[j] += (a[j] as f64).powi(2);
            }
        }
        for j in 0..2 {
            let m = sum[j] / n as f64;
            let sd = (sq[j] / n as f64 - m * m).sqrt();
            assert!((m - mean[j] as f64).abs() < 0.02);
            assert!((sd - (log_std[j] as f64).exp()).abs() < 0.02);
        }
        let mut out = [0.0; 3];
        clip_to_box(&[-3.0, 0.5, 9.0], &[-1.0; 3], &[1.0; 3], &mut out);
        assert_eq!(out, [-1.0, 0.5, 1.0]);
    }
}
