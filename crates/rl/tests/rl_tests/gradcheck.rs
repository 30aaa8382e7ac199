//! Finite-difference gradient checks (property tests): the hand-written backward passes of the
//! MLP and of the full PPO loss against central differences of an independent f64 reference
//! implementation (scalar loops, exact `tanh`).

use crate::common::mlp_ref;
use proptest::prelude::*;
use rl::{BoxSpace, Grads, Minibatch, Mlp, MlpWorkspace, PpoConfig, PpoLearner};

fn close(analytic: f32, fd: f64) -> bool {
    (analytic as f64 - fd).abs() <= 2e-4 + 2e-3 * fd.abs()
}

fn shape() -> impl Strategy<Value = Vec<usize>> {
    (1usize..6, prop::collection::vec(1usize..9, 1..3), 1usize..4).prop_map(|(i, h, o)| {
        let mut s = vec![i];
        s.extend(h);
        s.push(o);
        s
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// L = Σ c ⊙ MLP(x): backward(d_out = c) equals ∂L/∂θ by central differences.
    #[test]
    fn mlp_backward_matches_finite_differences(
        sizes in shape(),
        batch in 1usize..7,
        seed in any::<u64>(),
    ) {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut mlp = Mlp::zeros(&sizes);
        for p in mlp.params_mut() { *p = rng.gen_range(-1.0..1.0); }
        let (ni, no) = (sizes[0], *sizes.last().unwrap());
        let x: Vec<f32> = (0..batch * ni).map(|_| rng.gen_range(-2.0..2.0)).collect();
        let c: Vec<f32> = (0..batch * no).map(|_| rng.gen_range(-1.0..1.0)).collect();
        let mut ws = MlpWorkspace::new();
        mlp.forward(&x, batch, &mut ws);
        let mut grads = vec![0.0f32; mlp.num_params()];
        mlp.backward(&x, batch, &mut ws, &c, Grads::Add(&mut grads), None);

        let p64: Vec<f64> = mlp.params().iter().map(|&v| v as f64).collect();
        let x64: Vec<f64> = x.iter().map(|&v| v as f64).collect();
        let loss = |p: &[f64]| -> f64 {
            mlp_ref(&sizes, p, &x64, batch).iter().zip(&c).map(|(o, &ci)| o * ci as f64).sum()
        };
        let h = 1e-6;
        for k in 0..p64.len() {
            let (mut a, mut b) = (p64.clone(), p64.clone());
            a[k] += h;
            b[k] -= h;
            let fd = (loss(&a) - loss(&b)) / (2.0 * h);
            prop_assert!(close(grads[k], fd), "param {k}: analytic {} vs fd {fd}", grads[k]);
        }
    }

    /// The full PPO loss (clipped surrogate, value MSE, entropy, optional advantage
    /// normalisation) and its gradient w.r.t. actor, critic and log-std.
    #[test]
    fn ppo_loss_gradient_matches_finite_differences(
        obs_dim in 1usize..5,
        act_dim in 1usize..3,
        hidden in prop::collection::vec(1usize..7, 1..3),
        batch in 2usize..9,
        normalize in any::<bool>(),
        seed in any::<u64>(),
    ) {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let ent_coef = rng.gen_range(0.0..0.1f32);
        let vf_coef = rng.gen_range(0.1..1.0f32);
        let clip = 0.2f32;
        let config = PpoConfig {
            n_steps: batch, batch_size: batch, normalize_advantage: normalize, ent_coef, vf_coef,
            clip_range: clip, max_grad_norm: None, actor_hidden: hidden.clone(), critic_hidden: hidden.clone(),
            ..Default::default()
        };
        let mut learner = PpoLearner::new(
            config, BoxSpace::uniform(obs_dim, -1.0, 1.0), BoxSpace::uniform(act_dim, -1.0, 1.0), 1).unwrap();
        for p in learner.actor_mut().params_mut() { *p = rng.gen_range(-0.8..0.8); }
        for p in learner.critic_mut().params_mut() { *p = rng.gen_range(-0.8..0.8); }
        for p in learner.log_std_mut() { *p = rng.gen_range(-0.5..0.5); }
        let obs: Vec<f32> = (0..batch * obs_dim).map(|_| rng.gen_range(-1.5..1.5)).collect();
        let actions: Vec<f32> = (0..batch * act_dim).map(|_| rng.gen_range(-1.5..1.5)).collect();
        let adv: Vec<f32> = (0..batch).map(|_| rng.gen_range(-2.0..2.0)).collect();
        let ret: Vec<f32> = (0..batch).map(|_| rng.gen_range(-1.0..1.0)).collect();

        let a_sizes = learner.actor().sizes().to_vec();
        let c_sizes = learner.critic().sizes().to_vec();
        let na = learner.actor().num_params();
        let nc = learner.critic().num_params();
        let obs64: Vec<f64> = obs.iter().map(|&v| v as f64).collect();
        // θ = [actor, critic, log_std] in f64.
        let theta: Vec<f64> = learner.actor().params().iter()
            .chain(learner.critic().params()).chain(learner.log_std()).map(|&v| v as f64).collect();
        let log_probs = |t: &[f64]| -> Vec<f64> {
            let mu = mlp_ref(&a_sizes, &t[..na], &obs64, batch);
            let ls = &t[na + nc..];
            (0..batch).map(|i| (0..act_dim).map(|j| {
                let z = (actions[i * act_dim + j] as f64 - mu[i * act_dim + j]) / ls[j].exp();
                -0.5 * z * z - ls[j] - 0.5 * (2.0 * std::f64::consts::PI).ln()
            }).sum()).collect()
        };
        // Old log-probs: current ones shifted, so ratios fall both inside and outside [0.8, 1.2].
        let lp0 = log_probs(&theta);
        let old: Vec<f32> = lp0.iter().map(|&l| (l + rng.gen_range(-0.4..0.4)) as f32).collect();
        // Skip cases sitting on a kink of the clipped objective (finite differences are wrong there).
        for i in 0..batch {
            let r = (lp0[i] - old[i] as f64).exp();
            prop_assume!((r - (1.0 + clip as f64)).abs() > 1e-3 && (r - (1.0 - clip as f64)).abs() > 1e-3);
        }
        let adv_used: Vec<f64> = if normalize {
            let m = adv.iter().map(|&a| a as f64).sum::<f64>() / batch as f64;
            let sd = (adv.iter().map(|&a| (a as f64 - m).powi(2)).sum::<f64>() / (batch - 1) as f64).sqrt();
            adv.iter().map(|&a| (a as f64 - m) / (sd + 1e-8)).collect()
        } else {
            adv.iter().map(|&a| a as f64).collect()
        };
        let loss = |t: &[f64]| -> f64 {
            let lp = log_probs(t);
            let v = mlp_ref(&c_sizes, &t[na..na + nc], &obs64, batch);
            let mut pg = 0.0;
            let mut vl = 0.0;
            for i in 0..batch {
                let r = (lp[i] - old[i] as f64).exp();
                let a = adv_used[i];
                pg += -(r * a).min(r.clamp(1.0 - clip as f64, 1.0 + clip as f64) * a);
                vl += (v[i] - ret[i] as f64).powi(2);
            }
            let h: f64 = t[na + nc..].iter().map(|l| 0.5 + 0.5 * (2.0 * std::f64::consts::PI).ln() + l).sum();
            pg / batch as f64 + vf_coef as f64 * vl / batch as f64 - ent_coef as f64 * h
        };
        let mb = Minibatch { obs: &obs, actions: &actions, old_log_probs: &old, advantages: &adv, returns: &ret };
        let stats = learner.compute_gradients(mb);
        prop_assert!((stats.loss as f64 - loss(&theta)).abs() < 1e-4 * (1.0 + loss(&theta).abs()));
        let (ga, gc, gl) = learner.gradients();
        let analytic: Vec<f32> = ga.iter().chain(gc).chain(gl).copied().collect();
        let h = 1e-6;
        for k in 0..theta.len() {
            let (mut a, mut b) = (theta.clone(), theta.clone());
            a[k] += h;
            b[k] -= h;
            let fd = (loss(&a) - loss(&b)) / (2.0 * h);
            prop_assert!(close(analytic[k], fd), "param {k} of {}: analytic {} vs fd {fd}", theta.len(), analytic[k]);
        }
    }
}
