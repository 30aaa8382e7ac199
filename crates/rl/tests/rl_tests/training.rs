//! Learning, determinism, bad input and checkpoint/resume tests of the single-agent trainer.

use crate::common::bits;
use gym::GymError;
use rl::tasks::Pendulum;
use rl::{BoxSpace, Env, FrozenPolicy, PpoConfig, PpoLearner, PpoTrainer, RlError, Step};

fn small_config(seed: u64) -> PpoConfig {
    PpoConfig {
        n_steps: 32,
        batch_size: 32,
        n_epochs: 2,
        actor_hidden: vec![16, 16],
        critic_hidden: vec![16, 16],
        ent_coef: 0.01,
        seed,
        ..Default::default()
    }
}

/// Mean return of `episodes` deterministic (mean-action) episodes on fresh seeds.
fn evaluate(policy: &mut FrozenPolicy, episodes: u64) -> f64 {
    let mut total = 0.0;
    for k in 0..episodes {
        let mut env = Pendulum::new();
        let mut obs = [0.0f32; 3];
        env.reset_into(Some(10_000 + k), &mut obs).unwrap();
        let mut a = [0.0f32; 1];
        loop {
            policy.act(&obs, &mut a);
            let s = env.step_into(&a, &mut obs).unwrap();
            total += s.reward as f32 as f64; // the learner's f32 reward, as before
            if s.terminated || s.truncated {
                break;
            }
        }
    }
    total / episodes as f64
}

/// Pendulum-v1 swing-up. Budget: 81,920 env steps = 40 updates of 8 envs × 256 steps, actor and
/// critic 2×64 tanh, γ 0.9, λ 0.95, lr 1e-3, minibatch 64, 10 epochs, clip 0.2, ent 0, grad-norm
/// 0.5, seed 1 (SB3 defaults otherwise). About 3 s in release on this 2-core machine. Random
/// policy ≈ −1200; the bar is −400 for both the training return (last 100 episodes) and a
/// 10-episode deterministic evaluation on unseen seeds.
#[test]
fn pendulum_reaches_better_than_minus_400() {
    let config = PpoConfig {
        n_steps: 256,
        gamma: 0.9,
        gae_lambda: 0.95,
        learning_rate: 1e-3,
        actor_hidden: vec![64, 64],
        critic_hidden: vec![64, 64],
        seed: 1,
        ..Default::default()
    };
    let mut trainer = PpoTrainer::new(config, (0..8).map(|_| Pendulum::new()).collect()).unwrap();
    let logs = trainer.train(81_920, |_| {}).unwrap();
    assert_eq!(logs.len(), 40);
    let train_return = logs.last().unwrap().mean_episode_return.unwrap();
    let mut policy = FrozenPolicy::from_learner(&trainer.learner);
    let eval_return = evaluate(&mut policy, 10);
    eprintln!(
        "pendulum: training return {train_return:.1}, deterministic evaluation {eval_return:.1}"
    );
    assert!(
        logs[0].mean_episode_return.unwrap() < -900.0,
        "the task is not trivially solved at the start"
    );
    assert!(train_return > -400.0, "training return {train_return}");
    assert!(eval_return > -400.0, "evaluation return {eval_return}");
}

#[test]
fn same_seed_gives_bit_identical_weights_with_1_or_2_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut t = PpoTrainer::new(small_config(7), (0..4).map(|_| Pendulum::new()).collect())
                .unwrap();
            let logs = t.train(4 * 32 * 3, |_| {}).unwrap();
            (
                bits(&t.learner),
                logs.iter()
                    .map(|l| l.stats.loss.to_bits())
                    .collect::<Vec<_>>(),
            )
        })
    };
    let (w1, l1) = run(1);
    let (w2, l2) = run(2);
    assert_eq!(l1, l2);
    assert!(w1 == w2, "weights differ between 1 and 2 threads");
    // And a different seed really gives different weights (the comparison can fail).
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let w3 = pool.install(|| {
        let mut t =
            PpoTrainer::new(small_config(8), (0..4).map(|_| Pendulum::new()).collect()).unwrap();
        t.train(4 * 32 * 3, |_| {}).unwrap();
        bits(&t.learner)
    });
    assert_ne!(w1, w3);
}

/// Pendulum that returns a NaN (observation or reward) at one step.
struct Faulty {
    inner: Pendulum,
    bad: bool,
    at: u64,
    t: u64,
    obs: bool,
}

impl Env for Faulty {
    type Error = std::convert::Infallible;
    fn observation_space(&self) -> BoxSpace {
        self.inner.observation_space()
    }
    fn action_space(&self) -> BoxSpace {
        self.inner.action_space()
    }
    fn reset_into(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<(), Self::Error> {
        self.inner.reset_into(seed, obs)
    }
    fn step_into(&mut self, action: &[f32], obs: &mut [f32]) -> Result<Step, Self::Error> {
        let mut s = self.inner.step_into(action, obs)?;
        if self.bad && self.t == self.at {
            if self.obs {
                obs[2] = f32::NAN;
            } else {
                s.reward = f64::INFINITY;
            }
        }
        self.t += 1;
        Ok(s)
    }
}

#[test]
fn non_finite_observation_or_reward_stops_training_naming_step_and_env() {
    for obs in [true, false] {
        let envs = (0..3)
            .map(|i| Faulty {
                inner: Pendulum::new(),
                bad: i == 1,
                at: 45,
                t: 0,
                obs,
            })
            .collect();
        let mut t = PpoTrainer::new(small_config(3), envs).unwrap();
        let err = t.train(10_000, |_| {}).unwrap_err();
        let msg = err.to_string();
        match (&err, obs) {
            (
                RlError::Env(GymError::NonFiniteObservation {
                    step: 45,
                    env: 1,
                    index: 2,
                    ..
                }),
                true,
            ) => {}
            (
                RlError::Env(GymError::NonFiniteReward {
                    step: 45, env: 1, ..
                }),
                false,
            ) => {}
            _ => panic!("unexpected error {err:?}"),
        }
        assert!(msg.contains("env 1") && msg.contains("step 45"), "{msg}");
        // One update (32 steps) happened before the fault; the weights stayed finite.
        assert_eq!(t.learner.num_updates(), 1);
        assert!(t.learner.actor().params().iter().all(|x| x.is_finite()));
    }
}

#[test]
fn batch_size_larger_than_rollout_is_a_config_error() {
    let config = PpoConfig {
        n_steps: 16,
        batch_size: 64,
        ..small_config(0)
    };
    let err = PpoTrainer::new(config, (0..2).map(|_| Pendulum::new()).collect())
        .err()
        .unwrap();
    assert!(
        matches!(
            err,
            RlError::Config {
                field: "batch_size",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn resume_from_checkpoint_continues_bit_identically() {
    let dir = std::env::temp_dir().join(format!("rl-resume-{}", std::process::id()));
    let path = dir.join("run");
    let envs = || (0..3).map(|_| Pendulum::new()).collect::<Vec<_>>();
    // Uninterrupted: 5 updates.
    let mut a = PpoTrainer::new(small_config(11), envs()).unwrap();
    let logs_a: Vec<_> = (0..5).map(|_| a.train_one_update().unwrap()).collect();
    // Interrupted after 2 (episodes are 200 steps, so some are mid-episode), resumed, 3 more.
    let mut b = PpoTrainer::new(small_config(11), envs()).unwrap();
    b.train_one_update().unwrap();
    b.train_one_update().unwrap();
    b.save_checkpoint(&path).unwrap();
    drop(b);
    let mut c = PpoTrainer::resume(&path, envs()).unwrap();
    let logs_c: Vec<_> = (0..3).map(|_| c.train_one_update().unwrap()).collect();
    assert_eq!(bits(&a.learner), bits(&c.learner));
    for (x, y) in logs_a[2..].iter().zip(&logs_c) {
        assert_eq!(x.stats, y.stats);
        assert_eq!(x.mean_episode_return, y.mean_episode_return);
    }
    assert_eq!(a.envs.observations(0), c.envs.observations(0));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn checkpoint_errors_are_clear_and_nothing_half_loads() {
    let dir = std::env::temp_dir().join(format!("rl-ckpt-{}", std::process::id()));
    let path = dir.join("agent");
    let mut t =
        PpoTrainer::new(small_config(5), (0..2).map(|_| Pendulum::new()).collect()).unwrap();
    t.train_one_update().unwrap();
    t.learner.save(&path).unwrap();

    // Round trip: the same learner, and a frozen view with the same outputs.
    let back = PpoLearner::load(&path).unwrap();
    assert_eq!(bits(&back), bits(&t.learner));
    let mut frozen = FrozenPolicy::load(&path).unwrap();
    let obs = [0.3f32, -0.2, 1.0];
    let (mut a1, mut a2) = ([0.0f32], [0.0f32]);
    frozen.act(&obs, &mut a1);
    t.learner.predict(&obs, &mut a2);
    assert_eq!(a1, a2);
    assert_eq!(frozen.value(&obs), t.learner.value(&obs));

    // Different architecture.
    let cfg = PpoConfig {
        actor_hidden: vec![8],
        ..small_config(5)
    };
    let mut other = PpoLearner::new(
        cfg,
        Pendulum::new().observation_space(),
        Pendulum::new().action_space(),
        2,
    )
    .unwrap();
    let e = other.load_weights(&path, 0).unwrap_err();
    assert!(
        matches!(
            e,
            RlError::CheckpointMismatch {
                what: "architecture",
                ..
            }
        ),
        "{e}"
    );
    // Different action space.
    let mut other = PpoLearner::new(
        small_config(5),
        Pendulum::new().observation_space(),
        BoxSpace::uniform(1, -1.0, 1.0),
        2,
    )
    .unwrap();
    let e = other.load_weights(&path, 0).unwrap_err();
    assert!(
        matches!(
            e,
            RlError::CheckpointMismatch {
                what: "action space",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("action space"), "{e}");
    // A learner checkpoint is not a trainer checkpoint.
    let e = PpoTrainer::resume(&path, (0..2).map(|_| Pendulum::new()).collect())
        .err()
        .unwrap();
    assert!(
        matches!(e, RlError::CheckpointMismatch { what: "kind", .. }),
        "{e}"
    );

    // Truncated tensor file.
    let st = path.with_extension("safetensors");
    let bytes = std::fs::read(&st).unwrap();
    std::fs::write(&st, &bytes[..bytes.len() - 100]).unwrap();
    let e = PpoLearner::load(&path).unwrap_err();
    assert!(
        matches!(e, RlError::CorruptCheckpoint { .. }) && e.to_string().contains("truncated"),
        "{e}"
    );
    // One flipped byte (same length).
    let mut flipped = bytes.clone();
    let k = flipped.len() - 10;
    flipped[k] ^= 0x40;
    std::fs::write(&st, &flipped).unwrap();
    let e = FrozenPolicy::load(&path).unwrap_err();
    assert!(
        matches!(e, RlError::CorruptCheckpoint { .. }) && e.to_string().contains("checksum"),
        "{e}"
    );
    // Corrupt sidecar.
    std::fs::write(&st, &bytes).unwrap();
    let js = path.with_extension("json");
    let json = std::fs::read_to_string(&js).unwrap();
    std::fs::write(&js, &json[..json.len() / 2]).unwrap();
    let e = PpoLearner::load(&path).unwrap_err();
    assert!(matches!(e, RlError::CorruptCheckpoint { .. }), "{e}");
    std::fs::write(&js, &json).unwrap();
    PpoLearner::load(&path).unwrap();
    // No temporary files are left behind.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    std::fs::remove_dir_all(&dir).ok();
}

/// SB3's time-limit bootstrap: a truncated step's reward gets `γ V(final_obs)`, a terminated
/// one does not; the stored action and the env's are the unclipped sample (the env clips).
#[test]
fn truncation_bootstraps_from_the_final_observation_and_termination_does_not() {
    let cfg = PpoConfig {
        n_steps: 2,
        batch_size: 2,
        gamma: 0.9,
        log_std_init: 2.0,
        ..small_config(0)
    };
    let space = BoxSpace::uniform(1, -1.0, 1.0);
    let mut l = PpoLearner::new(cfg, BoxSpace::uniform(1, -10.0, 10.0), space, 3).unwrap();
    // A constant critic, V(s) = 5 (zero head weights, bias 5).
    let last = l.critic().num_layers() - 1;
    l.critic_mut().weight_mut(last).fill(0.0);
    l.critic_mut().bias_mut(last)[0] = 5.0;
    let obs = [0.1f32, 0.2, 0.3];
    let mut env_actions = [0.0f32; 3];
    l.act(&obs, &mut env_actions);
    // σ = e² ≈ 7.4: samples leave [-1, 1]; the env gets them as drawn (it clips them to its
    // box, the one clip), and the buffer stores them unclipped.
    let stored = &l.buffer().actions[..3];
    assert_eq!(stored, &env_actions[..]);
    assert!(
        stored.iter().any(|a| a.abs() > 1.0),
        "test needs at least one sample outside the box: {stored:?}"
    );
    let final_obs = [7.0f32, 8.0, 9.0];
    l.record(
        &[1.0, 1.0, 1.0],
        &[false, true, false],
        &[true, false, false],
        &final_obs,
    );
    let r = &l.buffer().rewards[..3];
    assert_eq!(r[0], 1.0 + 0.9 * 5.0, "truncated: bootstrapped");
    assert_eq!(r[1], 1.0, "terminated: no bootstrap");
    assert_eq!(r[2], 1.0, "still running: no change");
    // The next step of envs 0 and 1 starts an episode.
    l.act(&obs, &mut env_actions);
    l.record(&[0.0; 3], &[false; 3], &[false; 3], &final_obs);
    assert_eq!(&l.buffer().episode_starts[3..6], &[true, true, false]);
}

/// A non-finite loss (here from a NaN value target) is an error and leaves the weights untouched.
#[test]
fn non_finite_loss_is_an_error_and_weights_stay() {
    use rl::Minibatch;
    let mut l = PpoLearner::new(
        small_config(1),
        BoxSpace::uniform(2, -1.0, 1.0),
        BoxSpace::uniform(1, -1.0, 1.0),
        1,
    )
    .unwrap();
    let before = bits(&l);
    let obs = [0.1f32, 0.2, 0.3, 0.4];
    let mb = Minibatch {
        obs: &obs,
        actions: &[0.1, -0.1],
        old_log_probs: &[-1.0, -1.0],
        advantages: &[1.0, -1.0],
        returns: &[0.5, f32::NAN],
    };
    let e = l.train_minibatch(mb).unwrap_err();
    assert!(matches!(e, RlError::NonFiniteLoss { .. }), "{e}");
    assert_eq!(bits(&l), before);
}

#[test]
fn explained_variance_matches_definition() {
    let r = [1.0f32, 2.0, 3.0, 4.0];
    assert_eq!(rl::ppo::explained_variance(&r, &r), 1.0);
    let ev = rl::ppo::explained_variance(&[0.0; 4], &r);
    assert!(ev.abs() < 1e-7);
    assert!(rl::ppo::explained_variance(&[0.0; 4], &[2.0; 4]).is_nan());
}
