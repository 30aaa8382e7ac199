//! SA-PPO's state-adversarial smoothness regulariser (Zhang et al., "Robust Deep Reinforcement
//! Learning against Adversarial Perturbations on State Observations", NeurIPS 2020), as a term
//! any PPO update can carry:
//!
//! ```text
//! L = L_PPO + κ · mean_batch max_{ŝ ∈ B(s)} ‖(μ(ŝ) − μ(s)) / σ‖²
//! ```
//!
//! `‖(μ(ŝ) − μ(s))/σ‖²` is 2·KL(π(·|s) ‖ π(·|ŝ)) for two Gaussians with the same σ. `B(s)` is
//! the box `|ŝ_k − s_k| ≤ ε_k` inside the observation space: ε_k is how far the threat model's
//! sensor bounds can move observation component k (zero for components no sensor feeds), so
//! the smoothness is asked for exactly where an adversary can push.
//!
//! As in the paper's code and configurations: the inner maximum is sought by `pgd_steps`
//! signed-gradient steps of ε/`pgd_steps` through the network from a random corner step (its
//! SGLD noise, at inverse temperature 1e-5, only breaks ties and is left out); μ(s) is held
//! fixed and σ is not (`detach_std` holds it too); the radius ramps linearly from 0 to ε over
//! `eps_ramp_updates` updates (the paper's runs: the first 75 % of training). The default of 3
//! steps (the paper's code: 10; its ATLA configurations: 2) keeps the update within 3× PPO's
//! and finds 90 % of the 10-step maximum on a trained wind protagonist; `linearised` steps on
//! the actor's first-order model instead, cheaper, but in the wind game's wide box it finds
//! only 69 %. docs/decisions.md#sa-ppo has the numbers.

use crate::error::{config_err, Result};
use crate::mlp::{Grads, Mlp, MlpWorkspace};
use crate::simd::gemv_rows_dot;
use gym::BoxSpace;
use rand::Rng;
use serde::{Deserialize, Serialize};

/// The regulariser's settings (`PpoConfig::sa_ppo`); κ = 0, the default, is plain PPO.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SaPpoConfig {
    /// κ, the regulariser's weight (0: off, the update is PPO's bit for bit).
    pub kappa: f32,
    /// Signed-gradient steps of the inner maximisation (3; the paper's code: 10).
    pub pgd_steps: usize,
    /// Updates over which the radius ramps linearly from 0 to ε (0: full ε from the first).
    pub eps_ramp_updates: u64,
    /// Hold σ fixed in the regulariser (false, as the paper's configurations: the term then
    /// also pulls log σ up, which smooths π as a distribution).
    pub detach_std: bool,
    /// Take the inner steps on the actor's first-order model at s instead of through the
    /// network at every step (false, the paper's); cheaper per step, weaker where the box is
    /// wide. The regulariser itself is always evaluated through the network.
    pub linearised: bool,
    /// Half-width ε_k of the perturbation box per observation component, in observation units
    /// (one per component when κ > 0).
    pub eps: Vec<f32>,
}

impl Default for SaPpoConfig {
    fn default() -> Self {
        Self {
            kappa: 0.0,
            pgd_steps: 3,
            eps_ramp_updates: 0,
            detach_std: false,
            linearised: false,
            eps: Vec::new(),
        }
    }
}

impl SaPpoConfig {
    /// Whether the regulariser is on (κ > 0).
    pub fn is_on(&self) -> bool {
        self.kappa > 0.0
    }

    /// Check the settings for an observation of `obs_dim` components, naming the bad field.
    pub fn validate(&self, obs_dim: usize) -> Result<()> {
        if !(self.kappa.is_finite() && self.kappa >= 0.0) {
            return Err(config_err(
                "sa_ppo.kappa",
                format!("must be finite and >= 0, got {}", self.kappa),
            ));
        }
        if !self.is_on() {
            return Ok(());
        }
        if self.pgd_steps == 0 {
            return Err(config_err("sa_ppo.pgd_steps", "must be at least 1"));
        }
        if self.eps.len() != obs_dim {
            return Err(config_err(
                "sa_ppo.eps",
                format!(
                    "needs one radius per observation component ({obs_dim}), got {}",
                    self.eps.len()
                ),
            ));
        }
        if let Some(k) = self.eps.iter().position(|e| !(e.is_finite() && *e >= 0.0)) {
            return Err(config_err(
                "sa_ppo.eps",
                format!(
                    "component {k} is {}; radii must be finite and >= 0",
                    self.eps[k]
                ),
            ));
        }
        if self.eps.iter().all(|&e| e == 0.0) {
            return Err(config_err(
                "sa_ppo.eps",
                "every radius is 0, so the regulariser is 0: set kappa = 0 instead",
            ));
        }
        Ok(())
    }

    /// The fraction of ε in force at `update` (1-based): `min(1, update / eps_ramp_updates)`.
    pub fn eps_fraction(&self, update: u64) -> f32 {
        if self.eps_ramp_updates == 0 {
            1.0
        } else {
            (update as f64 / self.eps_ramp_updates as f64).min(1.0) as f32
        }
    }
}

/// Buffers of the regulariser, reused across minibatches.
#[derive(Clone, Debug, Default)]
pub struct SaScratch {
    ws: MlpWorkspace,
    /// The perturbed observations `[batch, obs_dim]`.
    pub x: Vec<f32>,
    lo: Vec<f32>,
    hi: Vec<f32>,
    step: Vec<f32>,
    d_mean: Vec<f32>,
    d_x: Vec<f32>,
    jacobian: Vec<f32>,
    delta: Vec<f32>,
}

/// `Σ_j ((μ(x) − μ(s)) / σ)_j²` per row and its gradient with respect to μ(x), scaled by
/// `coef`, into `d_mean`; returns the sum over rows.
fn divergence(
    mean_x: &[f32],
    mean_s: &[f32],
    inv_sigma: &[f32],
    coef: f32,
    d_mean: &mut [f32],
) -> f64 {
    let ad = inv_sigma.len();
    let mut total = 0.0f64;
    for ((mx, ms), d) in mean_x
        .chunks_exact(ad)
        .zip(mean_s.chunks_exact(ad))
        .zip(d_mean.chunks_exact_mut(ad))
    {
        for j in 0..ad {
            let z = (mx[j] - ms[j]) * inv_sigma[j];
            total += f64::from(z * z);
            d[j] = coef * 2.0 * z * inv_sigma[j];
        }
    }
    total
}

/// What the inner maximisation searches: the actor, a minibatch `obs` (`[batch, obs_dim]`)
/// with its means `mean_s`, the σ it measures in (`inv_sigma` = 1/σ) and the box of
/// half-widths `eps` (already ramped) inside `space`.
#[derive(Clone, Copy, Debug)]
pub struct Neighbourhood<'a> {
    /// The actor whose mean is perturbed.
    pub actor: &'a Mlp,
    /// The observations `[batch, obs_dim]`.
    pub obs: &'a [f32],
    /// μ(s) for them `[batch, action_dim]`.
    pub mean_s: &'a [f32],
    /// 1/σ per action component.
    pub inv_sigma: &'a [f32],
    /// Half-width of the box per observation component.
    pub eps: &'a [f32],
    /// The observation space the perturbed observation stays in.
    pub space: &'a BoxSpace,
}

/// The inner maximisation: find `ŝ` in the box that makes μ(ŝ) differ most from μ(s) in units
/// of σ, by `steps` signed-gradient steps of `eps / steps` from a random corner step drawn from
/// `rng`, and leave it in `scratch.x`. With `linearised` the steps follow the first-order model
/// μ(s) + J(s)(ŝ − s), J from one input-gradient pass per action component through `ws_at_s`,
/// which must hold the actor's forward pass at `obs`; otherwise each step runs the network
/// forward and back at the current ŝ, as the paper's code does.
pub fn worst_perturbation(
    n: &Neighbourhood<'_>,
    steps: usize,
    linearised: bool,
    ws_at_s: &mut MlpWorkspace,
    rng: &mut impl Rng,
    scratch: &mut SaScratch,
) {
    let (od, ad) = (n.eps.len(), n.inv_sigma.len());
    let batch = n.obs.len() / od;
    let SaScratch {
        ws,
        x,
        lo,
        hi,
        step,
        d_mean,
        d_x,
        jacobian,
        delta,
    } = scratch;
    lo.clear();
    hi.clear();
    x.clear();
    // One step's length per observation component.
    step.clear();
    step.extend(n.eps.iter().map(|e| e / steps as f32));
    for row in n.obs.chunks_exact(od) {
        for (k, &s) in row.iter().enumerate() {
            let (l, h) = (
                (s - n.eps[k]).max(n.space.low[k]),
                (s + n.eps[k]).min(n.space.high[k]),
            );
            lo.push(l);
            hi.push(h);
            let a = step[k];
            // The random start: one step to a random side (none where nothing can move).
            let start = if a > 0.0 {
                s + if rng.gen::<bool>() { a } else { -a }
            } else {
                s
            };
            x.push(start.clamp(l, h));
        }
    }
    d_mean.resize(n.mean_s.len(), 0.0);
    d_x.resize(n.obs.len(), 0.0);
    // x ← clamp(x + sign(g) · step) (sign 0 for g = 0), branch-free so it vectorises.
    let signed_step = |x: &mut [f32], g: &[f32]| {
        for (((x, g), l), h) in x
            .chunks_exact_mut(od)
            .zip(g.chunks_exact(od))
            .zip(lo.chunks_exact(od))
            .zip(hi.chunks_exact(od))
        {
            for ((((x, &g), &a), &l), &h) in x.iter_mut().zip(g).zip(step.iter()).zip(l).zip(h) {
                let sign = f32::from(u8::from(g > 0.0)) - f32::from(u8::from(g < 0.0));
                *x = (*x + sign * a).max(l).min(h);
            }
        }
    };
    if !linearised {
        for _ in 0..steps {
            let mean_x = n.actor.forward(x, batch, ws);
            divergence(mean_x, n.mean_s, n.inv_sigma, 1.0, d_mean);
            n.actor.input_gradient(ws, d_mean, d_x);
            signed_step(x, d_x);
        }
        return;
    }
    // J[i][j][k] = ∂μ_j/∂s_k at row i, one pass per action component j.
    jacobian.resize(ad * n.obs.len(), 0.0);
    for j in 0..ad {
        d_mean
            .iter_mut()
            .enumerate()
            .for_each(|(m, d)| *d = f32::from(u8::from(m % ad == j)));
        n.actor.input_gradient(ws_at_s, d_mean, d_x);
        for i in 0..batch {
            jacobian[(i * ad + j) * od..(i * ad + j + 1) * od]
                .copy_from_slice(&d_x[i * od..(i + 1) * od]);
        }
    }
    // ∂/∂ŝ Σ_j ((J(ŝ − s))_j / σ_j)² = Σ_j 2 (J(ŝ − s))_j / σ_j² · J_j.
    let mut u = vec![0.0f32; ad];
    delta.resize(od, 0.0);
    for _ in 0..steps {
        for i in 0..batch {
            let row = i * od..(i + 1) * od;
            for ((d, &x), &s) in delta
                .iter_mut()
                .zip(&x[row.clone()])
                .zip(&n.obs[row.clone()])
            {
                *d = x - s;
            }
            let ji = &jacobian[i * ad * od..(i + 1) * ad * od];
            gemv_rows_dot(ji, delta, &mut u);
            let g = &mut d_x[row];
            g.iter_mut().for_each(|v| *v = 0.0);
            for (j, jr) in ji.chunks_exact(od).enumerate() {
                let c = 2.0 * u[j] * n.inv_sigma[j] * n.inv_sigma[j];
                g.iter_mut().zip(jr).for_each(|(v, a)| *v += c * a);
            }
        }
        signed_step(x, d_x);
    }
}

/// The regulariser at the perturbed observations `scratch.x` (from [`worst_perturbation`]):
/// returns `R = mean_batch ‖(μ(ŝ) − μ(s))/σ‖²` and *adds* κ · ∂R/∂θ to the actor's gradient
/// `actor_grad` (μ(s) held fixed) and, unless σ is detached (`log_std_grad` `None`),
/// κ · ∂R/∂log σ_j = −2κ · mean_batch z_j² to `log_std_grad`.
pub fn add_regulariser_gradient(
    actor: &Mlp,
    mean_s: &[f32],
    inv_sigma: &[f32],
    kappa: f32,
    scratch: &mut SaScratch,
    actor_grad: &mut [f32],
    log_std_grad: Option<&mut [f32]>,
) -> f32 {
    let ad = inv_sigma.len();
    let batch = mean_s.len() / ad;
    let SaScratch { ws, x, d_mean, .. } = scratch;
    d_mean.resize(mean_s.len(), 0.0);
    let mean_x = actor.forward(x, batch, ws);
    if let Some(g) = log_std_grad {
        for (j, g) in g.iter_mut().enumerate() {
            let sum: f64 = (0..batch)
                .map(|i| {
                    let z = (mean_x[i * ad + j] - mean_s[i * ad + j]) * inv_sigma[j];
                    f64::from(z * z)
                })
                .sum();
            *g += -2.0 * kappa * (sum / batch as f64) as f32;
        }
    }
    let total = divergence(mean_x, mean_s, inv_sigma, kappa / batch as f32, d_mean);
    actor.backward(x, batch, ws, d_mean, Grads::Add(actor_grad), None);
    (total / batch as f64) as f32
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn config(n: usize) -> SaPpoConfig {
        SaPpoConfig {
            kappa: 0.1,
            eps: vec![0.01; n],
            ..Default::default()
        }
    }

    #[test]
    fn bad_settings_name_their_field() {
        let field = |c: SaPpoConfig| match c.validate(3).unwrap_err() {
            crate::RlError::Config { field, .. } => field,
            e => panic!("{e}"),
        };
        config(3).validate(3).unwrap();
        SaPpoConfig::default().validate(3).unwrap();
        assert_eq!(
            field(SaPpoConfig {
                kappa: -1.0,
                ..config(3)
            }),
            "sa_ppo.kappa"
        );
        assert_eq!(
            field(SaPpoConfig {
                pgd_steps: 0,
                ..config(3)
            }),
            "sa_ppo.pgd_steps"
        );
        assert_eq!(field(config(2)), "sa_ppo.eps");
        assert_eq!(
            field(SaPpoConfig {
                eps: vec![0.0, f32::NAN, 0.1],
                ..config(3)
            }),
            "sa_ppo.eps"
        );
        assert_eq!(
            field(SaPpoConfig {
                eps: vec![0.0; 3],
                ..config(3)
            }),
            "sa_ppo.eps"
        );
    }

    #[test]
    fn the_radius_ramps_linearly_then_holds() {
        let c = SaPpoConfig {
            eps_ramp_updates: 4,
            ..config(1)
        };
        let f: Vec<f32> = (1..=6).map(|u| c.eps_fraction(u)).collect();
        assert_eq!(f, [0.25, 0.5, 0.75, 1.0, 1.0, 1.0]);
        assert_eq!(config(1).eps_fraction(1), 1.0);
    }

    /// A linear actor μ = w·s: the worst perturbation in a box is ε·sign(w) (or its negative),
    /// worth (Σ|w_k| ε_k)²/σ²; signed steps from a random corner step reach at least
    /// ((K − 1)/K)² of it and never leave the box, through the network or its linearisation
    /// (here the same model).
    #[test]
    fn the_inner_maximisation_nears_the_known_worst_case_and_stays_in_the_box() {
        let od = 6;
        let mut actor = Mlp::zeros(&[od, 1]);
        let w = [0.8f32, -0.5, 0.0, 0.3, -1.2, 0.6];
        actor.weight_mut(0).copy_from_slice(&w);
        let eps = [0.02f32, 0.05, 0.1, 0.0, 0.01, 0.03];
        let space = BoxSpace::new(vec![-1.0; od], vec![1.0; od]);
        let batch = 4;
        let obs: Vec<f32> = (0..batch * od)
            .map(|k| 0.5 * (k as f32 * 0.9).sin())
            .collect();
        let mut ws = MlpWorkspace::new();
        let mean_s = actor.forward(&obs, batch, &mut ws).to_vec();
        let inv_sigma = [2.0f32];
        let n = Neighbourhood {
            actor: &actor,
            obs: &obs,
            mean_s: &mean_s,
            inv_sigma: &inv_sigma,
            eps: &eps,
            space: &space,
        };
        let steps = 10;
        for linearised in [false, true] {
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            let mut s = SaScratch::default();
            worst_perturbation(&n, steps, linearised, &mut ws, &mut rng, &mut s);
            for (k, (&x, &o)) in s.x.iter().zip(&obs).enumerate() {
                assert!((x - o).abs() <= eps[k % od] * (1.0 + 1e-5), "component {k}");
            }
            let best = w.iter().zip(&eps).map(|(w, e)| (w * e).abs()).sum::<f32>() * inv_sigma[0];
            let mut grad = vec![0.0f32; actor.num_params()];
            let r =
                add_regulariser_gradient(&actor, &mean_s, &inv_sigma, 1.0, &mut s, &mut grad, None);
            let floor = ((steps as f32 - 1.0) / steps as f32).powi(2) * best * best;
            assert!(
                r >= floor * 0.999 && r <= best * best * 1.001,
                "linearised {linearised}: {r} not in [{floor}, {}]",
                best * best
            );
        }
    }

    /// κ · ∂R/∂θ and κ · ∂R/∂log σ at fixed ŝ against central differences of R in f64.
    #[test]
    fn the_regulariser_gradient_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (od, ad, batch) = (5, 2, 3);
        let actor = Mlp::orthogonal(&[od, 8, 8, ad], 2f64.sqrt(), 1.0, &mut rng);
        let obs: Vec<f32> = (0..batch * od)
            .map(|k| 0.4 * (k as f32 * 0.7).cos())
            .collect();
        let mut ws = MlpWorkspace::new();
        let mean_s = actor.forward(&obs, batch, &mut ws).to_vec();
        let inv_sigma = [1.5f32, 0.8];
        let space = BoxSpace::new(vec![-1.0; od], vec![1.0; od]);
        let mut s = SaScratch::default();
        let n = Neighbourhood {
            actor: &actor,
            obs: &obs,
            mean_s: &mean_s,
            inv_sigma: &inv_sigma,
            eps: &[0.1; 5],
            space: &space,
        };
        worst_perturbation(&n, 3, false, &mut ws, &mut rng, &mut s);
        let kappa = 0.7;
        let mut grad = vec![0.0f32; actor.num_params()];
        let mut grad_log_std = [0.0f32; 2];
        add_regulariser_gradient(
            &actor,
            &mean_s,
            &inv_sigma,
            kappa,
            &mut s.clone(),
            &mut grad,
            Some(&mut grad_log_std),
        );
        // R in f64 through the reference forward pass, the step the one f32 really took.
        let x64: Vec<f64> = s.x.iter().map(|&v| f64::from(v)).collect();
        let r_at = |a: &Mlp, log_std: [f64; 2]| -> f64 {
            let m = a.forward_f64(&x64, batch);
            let mut total = 0.0;
            for (i, mu) in m.iter().enumerate() {
                let z = (mu - f64::from(mean_s[i])) * (-log_std[i % ad]).exp();
                total += z * z;
            }
            total / batch as f64
        };
        let log_std = inv_sigma.map(|v| -f64::from(v).ln());
        let r = |a: &Mlp| r_at(a, log_std);
        for j in 0..ad {
            let (mut up, mut down) = (log_std, log_std);
            up[j] += 1e-6;
            down[j] -= 1e-6;
            let fd = f64::from(kappa) * (r_at(&actor, up) - r_at(&actor, down)) / 2e-6;
            let err = (f64::from(grad_log_std[j]) - fd).abs();
            assert!(
                err <= 1e-3 * fd.abs(),
                "log σ_{j}: {} against {fd}",
                grad_log_std[j]
            );
        }
        let scale = grad.iter().fold(0.0f32, |m, g| m.max(g.abs()));
        for (p, &g) in grad.iter().enumerate() {
            let (mut a, mut b) = (actor.clone(), actor.clone());
            a.params_mut()[p] += 1e-3;
            b.params_mut()[p] -= 1e-3;
            let h = f64::from(a.params()[p]) - f64::from(b.params()[p]);
            let fd = f64::from(kappa) * (r(&a) - r(&b)) / h;
            let err = (f64::from(g) - fd).abs();
            assert!(
                err <= 1e-3 * fd.abs().max(0.01 * f64::from(scale)),
                "param {p}: {g} against {fd}"
            );
        }
    }
}
