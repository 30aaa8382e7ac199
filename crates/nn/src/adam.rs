//! Adam with PyTorch's update formula (`torch.optim.Adam`, no weight decay, no AMSGrad).
//!
//! Per parameter, at step t (starting at 1):
//! `m ← β₁ m + (1 − β₁) g`, `v ← β₂ v + (1 − β₂) g²`,
//! `θ ← θ − (lr / (1 − β₁ᵗ)) · m / (√v / √(1 − β₂ᵗ) + ε)`.
//! Note ε is added *after* the bias correction of √v (PyTorch), not to √v̂ of the paper's
//! "ε-hat" form; with SB3's ε = 1e-5 the difference is visible in early steps.

use serde::{Deserialize, Serialize};

/// Adam hyper-parameters (SB3's PPO: lr 3e-4, β (0.9, 0.999), ε 1e-5).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdamConfig {
    /// Learning rate.
    pub lr: f32,
    /// Decay of the first moment.
    pub beta1: f32,
    /// Decay of the second moment.
    pub beta2: f32,
    /// Denominator epsilon (SB3 sets 1e-5 for PPO; PyTorch's own default is 1e-8).
    pub eps: f32,
}

impl Default for AdamConfig {
    fn default() -> Self {
        Self {
            lr: 3e-4,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-5,
        }
    }
}

/// Adam state for one flat parameter vector: first and second moments and the step count.
#[derive(Clone, Debug, PartialEq)]
pub struct Adam {
    /// Hyper-parameters.
    pub config: AdamConfig,
    /// First moment estimate `m` (PyTorch's `exp_avg`).
    pub m: Vec<f32>,
    /// Second moment estimate `v` (PyTorch's `exp_avg_sq`).
    pub v: Vec<f32>,
    /// Number of steps taken so far.
    pub t: u64,
}

impl Adam {
    /// Fresh state (zero moments, t = 0) for `n` parameters.
    pub fn new(n: usize, config: AdamConfig) -> Self {
        Self {
            config,
            m: vec![0.0; n],
            v: vec![0.0; n],
            t: 0,
        }
    }

    /// One Adam step: update `params` in place from `grads` (both of the length given to `new`).
    pub fn step(&mut self, params: &mut [f32], grads: &[f32]) {
        self.step_scaled(params, grads, 1.0);
    }

    /// One Adam step on the gradient `grad_scale · grads`, computed element by element exactly as
    /// scaling the gradient in place first would (`torch.nn.utils.clip_grad_norm_` then
    /// `optimizer.step()`), but in one pass over memory.
    pub fn step_scaled(&mut self, params: &mut [f32], grads: &[f32], grad_scale: f32) {
        assert_eq!(params.len(), self.m.len(), "Adam::step: parameter count");
        assert_eq!(grads.len(), self.m.len(), "Adam::step: gradient count");
        self.t += 1;
        let AdamConfig {
            lr,
            beta1,
            beta2,
            eps,
        } = self.config;
        let t = self.t as i32;
        let bias_correction1 = 1.0 - (beta1 as f64).powi(t);
        let bias_correction2 = 1.0 - (beta2 as f64).powi(t);
        let step_size = (lr as f64 / bias_correction1) as f32;
        let inv_bc2_sqrt = (1.0 / bias_correction2.sqrt()) as f32;
        let (one_m_b1, one_m_b2) = (1.0 - beta1, 1.0 - beta2);
        crate::simd::adam_update(
            params,
            grads,
            &mut self.m,
            &mut self.v,
            grad_scale,
            one_m_b1,
            beta2,
            one_m_b2,
            step_size,
            inv_bc2_sqrt,
            eps,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_step_moves_by_lr_times_sign() {
        // At t = 1, m̂ = g and √v̂ = |g|, so Δθ = −lr · g / (|g| + ε).
        let mut adam = Adam::new(
            3,
            AdamConfig {
                eps: 1e-8,
                ..Default::default()
            },
        );
        let mut p = [1.0f32, 2.0, 3.0];
        adam.step(&mut p, &[0.5, -2.0, 0.0]);
        assert!((p[0] - (1.0 - 3e-4)).abs() < 1e-7);
        assert!((p[1] - (2.0 + 3e-4)).abs() < 1e-7);
        assert_eq!(p[2], 3.0);
    }

    #[test]
    fn matches_scalar_reference_over_steps() {
        let cfg = AdamConfig::default();
        let mut adam = Adam::new(1, cfg);
        let mut p = [0.3f32];
        let (mut m, mut v, mut q) = (0.0f64, 0.0f64, 0.3f64);
        for t in 1..=20 {
            let g = (t as f64 * 0.7).sin();
            adam.step(&mut p, &[g as f32]);
            m = 0.9 * m + 0.1 * g;
            v = 0.999 * v + 0.001 * g * g;
            let bc1 = 1.0 - 0.9f64.powi(t);
            let bc2 = 1.0 - 0.999f64.powi(t);
            q -= 3e-4 / bc1 * m / (v.sqrt() / bc2.sqrt() + 1e-5);
        }
        assert!((p[0] as f64 - q).abs() < 1e-6, "{} vs {q}", p[0]);
    }
}
