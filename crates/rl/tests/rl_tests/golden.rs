//! The golden-value PPO/Adam test (docs/decisions.md#hand-written-mlp-on-matrixmultiply): a
//! deterministic set-up on which PyTorch, candle, burn and a hand-written version agree to 1e-6.

use rl::{BoxSpace, Minibatch, PpoConfig, PpoLearner};

const OBS: usize = 88;
const ACT: usize = 2;
const B: usize = 64;
/// PyTorch's values below are printed to 6 decimals, so no bound can be tighter than their
/// rounding, 5e-7. Measured on 2026-12-24: 7.3e-7 at worst (the probe's actor mean[0]; 4.7e-7
/// on the first loss), so the bound is the 1e-6 that PyTorch, candle, burn and this crate were
/// found to agree to (docs/decisions.md#hand-written-mlp-on-matrixmultiply), margin 1.4× over
/// the measured and 2× over the rounding; a wider margin needs the golden values to more digits.
const GOLDEN_TOL: f64 = 1e-6;

/// W[o][i] of layer `l` in net `n` (0 actor, 1 critic), given in PyTorch's [out, in] layout;
/// this crate stores [in, out], so it is written to index `i * out + o`.
///
/// The formula is evaluated in f32, as PyTorch's default dtype does: the sine's argument reaches
/// ~12,000 rad, where f32 rounding of the argument changes the weights by up to ~1e-3 and the
/// 50-step trajectory by ~1e-4 (an f64 evaluation misses the golden values by that much).
fn set_golden_weights(learner: &mut PpoLearner) {
    for n in 0..2 {
        let mlp = if n == 0 {
            learner.actor_mut()
        } else {
            learner.critic_mut()
        };
        for l in 0..mlp.num_layers() {
            let (inp, out) = (mlp.sizes()[l], mlp.sizes()[l + 1]);
            let w = mlp.weight_mut(l);
            for o in 0..out {
                for i in 0..inp {
                    let arg =
                        0.731f32 * (o * inp + i) as f32 + 1.37f32 * l as f32 + 0.5f32 * n as f32;
                    w[i * out + o] = 1.5f32 / (inp as f32).sqrt() * arg.sin();
                }
            }
            for (o, b) in mlp.bias_mut(l).iter_mut().enumerate() {
                *b = (0.01 * (0.5 * o as f64 + l as f64 + n as f64).cos()) as f32;
            }
        }
    }
    learner.log_std_mut().iter_mut().for_each(|x| *x = 0.0);
}

#[test]
fn golden_losses_and_probe_outputs_match_pytorch() {
    let config = PpoConfig {
        n_steps: B,
        batch_size: B,
        normalize_advantage: false,
        max_grad_norm: None,
        ent_coef: 0.01,
        vf_coef: 0.5,
        clip_range: 0.2,
        learning_rate: 3e-4,
        adam_eps: 1e-5,
        ..Default::default()
    };
    let mut learner = PpoLearner::new(
        config,
        BoxSpace::uniform(OBS, -1.0, 1.0),
        BoxSpace::uniform(ACT, -1.0, 1.0),
        1,
    )
    .unwrap();
    set_golden_weights(&mut learner);

    let obs: Vec<f32> = (0..B)
        .flat_map(|b| (0..OBS).map(move |j| (0.1 * b as f64 + 0.37 * j as f64).sin() as f32))
        .collect();
    let actions: Vec<f32> = (0..B)
        .flat_map(|b| {
            (0..ACT).map(move |j| (0.5 * (0.23 * b as f64 + 1.1 * j as f64).sin()) as f32)
        })
        .collect();
    let old_log_probs: Vec<f32> = (0..B)
        .map(|b| (-2.0 + 0.1 * (0.7 * b as f64).sin()) as f32)
        .collect();
    let advantages: Vec<f32> = (0..B)
        .map(|b| (0.3 * b as f64 + 0.5).sin() as f32)
        .collect();
    let returns: Vec<f32> = (0..B)
        .map(|b| (0.5 * (0.2 * b as f64).cos()) as f32)
        .collect();
    let mb = Minibatch {
        obs: &obs,
        actions: &actions,
        old_log_probs: &old_log_probs,
        advantages: &advantages,
        returns: &returns,
    };

    let mut losses = Vec::new();
    for _ in 0..50 {
        losses.push(learner.train_minibatch(mb).unwrap().loss);
    }
    let close = |got: f32, want: f64, what: &str| {
        assert!(
            (got as f64 - want).abs() <= GOLDEN_TOL,
            "{what}: got {got:.7}, want {want:.6}"
        );
    };
    close(losses[0], 0.025871, "loss at update 1");
    close(losses[49], -0.083669, "loss at update 50");

    let probe: Vec<f32> = (0..OBS)
        .map(|j| (0.3 + 0.37 * j as f64).sin() as f32)
        .collect();
    let mut mean = [0.0f32; ACT];
    learner.mean_action(&probe, &mut mean);
    close(mean[0], 0.326353, "probe actor mean[0]");
    close(mean[1], 0.458331, "probe actor mean[1]");
    close(learner.value(&probe), 0.112590, "probe value");
    close(learner.log_std()[0], -0.012683, "log_std[0]");
    close(learner.log_std()[1], -0.013906, "log_std[1]");
}
