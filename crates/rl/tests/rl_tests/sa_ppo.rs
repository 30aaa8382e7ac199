//! SA-PPO's regulariser inside the learner: off it is PPO bit for bit, on it makes the policy
//! smoother where the box lets an adversary push, it resumes from a checkpoint exactly, and a
//! bad setting is refused by name.

use crate::common::bits;
use rand::SeedableRng;
use rl::sa_ppo::{add_regulariser_gradient, worst_perturbation, Neighbourhood, SaScratch};
use rl::tasks::Pendulum;
use rl::{Env, MlpWorkspace, PpoConfig, PpoLearner, PpoTrainer, RlError, SaPpoConfig};

fn config(seed: u64, sa_ppo: SaPpoConfig) -> PpoConfig {
    PpoConfig {
        n_steps: 64,
        batch_size: 64,
        n_epochs: 4,
        actor_hidden: vec![32, 32],
        critic_hidden: vec![32, 32],
        ent_coef: 0.01,
        seed,
        sa_ppo,
        ..Default::default()
    }
}

fn regulariser(kappa: f32) -> SaPpoConfig {
    SaPpoConfig {
        kappa,
        pgd_steps: 5,
        eps_ramp_updates: 3,
        eps: vec![0.1, 0.1, 0.5],
        ..Default::default()
    }
}

fn trained(c: PpoConfig, updates: usize) -> PpoTrainer<Pendulum> {
    let mut t = PpoTrainer::new(c, (0..4).map(|_| Pendulum::new()).collect()).unwrap();
    for _ in 0..updates {
        t.train_one_update().unwrap();
    }
    t
}

#[test]
fn with_kappa_zero_it_is_ppo_bit_for_bit() {
    let ppo = trained(config(3, SaPpoConfig::default()), 3);
    let zero = trained(config(3, regulariser(0.0)), 3);
    assert_eq!(bits(&ppo.learner), bits(&zero.learner));
    // And with κ > 0 the weights do move differently (the comparison can fail).
    let on = trained(config(3, regulariser(1.0)), 3);
    assert_ne!(bits(&ppo.learner), bits(&on.learner));
}

/// The worst `mean ‖(μ(ŝ) − μ(s))/σ‖²` over the box, for a learner's actor on a fixed set of
/// observations (σ = 1), found by `steps` signed steps through the network or its linearisation.
fn worst_divergence(l: &PpoLearner, steps: usize, linearised: bool) -> f32 {
    let obs: Vec<f32> = (0..64)
        .flat_map(|k| {
            let th = k as f32 * 0.1;
            [th.cos(), th.sin(), 4.0 * (k as f32 * 0.37).sin()]
        })
        .collect();
    let mut ws = MlpWorkspace::new();
    let mean = l.actor().forward(&obs, 64, &mut ws).to_vec();
    let mut s = SaScratch::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let space = Pendulum::new().observation_space();
    let n = Neighbourhood {
        actor: l.actor(),
        obs: &obs,
        mean_s: &mean,
        inv_sigma: &[1.0],
        eps: &[0.1, 0.1, 0.5],
        space: &space,
    };
    worst_perturbation(&n, steps, linearised, &mut ws, &mut rng, &mut s);
    let mut g = vec![0.0; l.actor().num_params()];
    add_regulariser_gradient(l.actor(), &mean, &[1.0], 0.0, &mut s, &mut g, None)
}

#[test]
fn the_regulariser_makes_the_policy_smoother_in_the_box() {
    let ppo = trained(config(5, SaPpoConfig::default()), 60);
    let sa = trained(config(5, regulariser(30.0)), 60);
    let (p, s) = (
        worst_divergence(&ppo.learner, 20, false),
        worst_divergence(&sa.learner, 20, false),
    );
    eprintln!("worst divergence in the box: SA-PPO {s}, PPO {p}");
    assert!(s < 0.25 * p, "SA-PPO {s} against PPO {p}");
    // On Pendulum's narrow box the linearised search finds nearly what the full one finds.
    for l in [&ppo.learner, &sa.learner] {
        let (full, lin) = (
            worst_divergence(l, 10, false),
            worst_divergence(l, 10, true),
        );
        eprintln!("10 steps: through the network {full}, linearised {lin}");
        assert!(lin >= 0.9 * full, "linearised {lin} against {full}");
    }
}

#[test]
fn it_resumes_from_a_checkpoint_bit_for_bit() {
    let dir = std::env::temp_dir().join(format!("rl-sa-resume-{}", std::process::id()));
    let path = dir.join("run");
    let envs = || (0..4).map(|_| Pendulum::new()).collect::<Vec<_>>();
    let c = config(9, regulariser(1.0));
    let mut a = PpoTrainer::new(c.clone(), envs()).unwrap();
    let logs_a: Vec<_> = (0..4).map(|_| a.train_one_update().unwrap()).collect();
    let mut b = PpoTrainer::new(c, envs()).unwrap();
    b.train_one_update().unwrap();
    b.train_one_update().unwrap();
    b.save_checkpoint(&path).unwrap();
    drop(b);
    let mut r = PpoTrainer::resume(&path, envs()).unwrap();
    let logs_r: Vec<_> = (0..2).map(|_| r.train_one_update().unwrap()).collect();
    assert_eq!(bits(&a.learner), bits(&r.learner));
    for (x, y) in logs_a[2..].iter().zip(&logs_r) {
        assert_eq!(x.stats, y.stats);
        assert!(x.stats.smoothness > 0.0);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_bad_setting_is_refused_by_name_before_training() {
    let bad = SaPpoConfig {
        eps: vec![0.1; 2],
        ..regulariser(1.0)
    };
    let e = PpoTrainer::new(config(1, bad), vec![Pendulum::new()])
        .err()
        .expect("two radii for three components");
    match e {
        RlError::Config { field, reason } => {
            assert_eq!(field, "sa_ppo.eps");
            assert!(reason.contains("(3)"), "{reason}");
        }
        e => panic!("{e}"),
    }
}
