//! The wind farm in the one vectorised runner (`gym::VecEnv`): own seeds per copy, autoreset
//! with the final observation, the same results on 1 and 2 threads, the step information
//! before the reset, exact resumption, and refusals that keep the environment's own error.

use env::{EnvConfig, EnvError, Environment, FarmEnv, Procedural};
use gym::{GymError, VecEnv};
use physics::{Layout, Turbine};

fn farms(n: usize) -> Vec<FarmEnv<Procedural>> {
    let config = EnvConfig {
        episode_steps: 5,
        ..EnvConfig::default()
    };
    (0..n)
        .map(|_| {
            FarmEnv::new(
                Turbine::v80(),
                Layout::paper(80.0),
                config.clone(),
                Procedural::paper(),
            )
            .unwrap()
        })
        .collect()
}

fn act(k: usize, n: usize) -> Vec<f32> {
    (0..n).map(|j| ((k * n + j) as f32 * 0.7).sin()).collect()
}

/// Per step: observations, rewards, truncation flags, final observations, info steps.
type Trace = Vec<(Vec<f32>, Vec<f32>, Vec<bool>, Vec<f32>, Vec<usize>)>;

fn run(threads: usize) -> (Vec<f32>, Trace) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut v = VecEnv::new(farms(3), 100).unwrap();
        let first = v.observations(0).to_vec();
        let steps = (0..12)
            .map(|k| {
                let info = v
                    .step_inspect([&act(k, 6)], |e| e.step_info().step)
                    .unwrap();
                (
                    v.observations(0).to_vec(),
                    v.rewards(0).to_vec(),
                    v.truncated().to_vec(),
                    v.final_observations(0).to_vec(),
                    info,
                )
            })
            .collect();
        (first, steps)
    })
}

#[test]
fn one_and_two_threads_agree_and_episodes_auto_reset() {
    let (first, steps) = run(1);
    assert_eq!((first.clone(), steps.clone()), run(2));
    let od = first.len() / 3;
    // Each copy has its own seed: different inflows, so different observations.
    assert_ne!(steps[0].0[..od], steps[0].0[od..2 * od]);
    for (k, (obs, _, truncated, finals, info)) in steps.iter().enumerate() {
        let ends = (k + 1) % 5 == 0;
        assert_eq!(truncated, &vec![ends; 3], "step {k}");
        // The information is the step's, taken before the autoreset.
        assert_eq!(info, &vec![k % 5 + 1; 3], "step {k}");
        if ends {
            // The returned observation starts the new episode; the final one is kept apart.
            assert_ne!(finals, obs);
        }
    }
    // A copy on its own reproduces its slot in the vector.
    let single = VecEnv::new(farms(1), 101).unwrap();
    assert_eq!(single.observations(0), &first[od..2 * od]);
}

#[test]
fn a_refused_step_names_the_copy_and_keeps_the_environments_error() {
    let mut v = VecEnv::unstarted(farms(2)).unwrap();
    match v.step([&[0.0; 4]]).unwrap_err() {
        GymError::Env { env, step, source } => {
            assert_eq!((env, step), (0, 0));
            assert_eq!(source.downcast_ref::<EnvError>(), Some(&EnvError::NotReset));
        }
        e => panic!("unexpected {e}"),
    }
    v.reset_each(&[Some(1), Some(2)]).unwrap();
    let nan = [0.0, 0.0, f32::NAN, 0.0];
    let e = v.step([&nan]).unwrap_err();
    assert!(e.to_string().contains("env 1"), "{e}");
}

#[test]
fn a_vector_snapshot_resumes_exactly_across_auto_resets() {
    let mut live = VecEnv::new(farms(2), 7).unwrap();
    for k in 0..7 {
        live.step([&act(k, 4)]).unwrap();
    }
    live.drain_episodes();
    let snap = live.snapshot().expect("the farm saves its state");
    let mut copy = VecEnv::new(farms(2), 99).unwrap();
    copy.restore(&snap).unwrap();
    for k in 7..14 {
        live.step([&act(k, 4)]).unwrap();
        copy.step([&act(k, 4)]).unwrap();
        assert_eq!(copy.observations(0), live.observations(0), "step {k}");
        assert_eq!(copy.rewards(0), live.rewards(0), "step {k}");
        assert_eq!(copy.drain_episodes(), live.drain_episodes(), "step {k}");
    }
    assert!(VecEnv::new(farms(3), 0).unwrap().restore(&snap).is_err());
}

/// A deterministic protagonist reading its whole observation.
fn steer(o: &[f32], a: &mut [f32]) {
    for (i, x) in a.iter_mut().enumerate() {
        *x = (o.iter().skip(i).step_by(7).sum::<f32>() * 0.9).sin();
    }
}

/// The adversary's view of a protagonist called batched (an outside controller,
/// `FrozenProtagonist::Batched`) steps as the same protagonist played as a policy, bit for bit,
/// under both threat models and across autoresets; the runner calls it once per vector step
/// with every copy's sensed observation, and not at all on the persistent attacker's warm-up
/// readings (the protagonist does not act on them).
#[test]
fn a_batched_protagonist_plays_as_the_same_policy_and_is_called_once_per_step() {
    use env::{AgainstProtagonist, ErrorStart, FnPolicy, TwoPlayerFarmEnv};
    use std::sync::{Arc, Mutex};
    type Steer = FnPolicy<fn(&[f32], &mut [f32])>;
    for start in [ErrorStart::Zero, ErrorStart::Adversary] {
        let mut config = EnvConfig {
            episode_steps: 5,
            ..EnvConfig::default()
        };
        config.errors.start = start;
        let game = || TwoPlayerFarmEnv::new(Turbine::v80(), Layout::paper(80.0), config.clone());
        let calls = Arc::new(Mutex::new(vec![]));
        let seen = calls.clone();
        let actor: Arc<dyn gym::BatchActor> =
            Arc::new(move |n: usize, obs: &[f32], actions: &mut [f32]| {
                seen.lock().unwrap().push(n);
                let (d, k) = (obs.len() / n, actions.len() / n);
                for (o, a) in obs.chunks(d).zip(actions.chunks_mut(k)) {
                    steer(o, a);
                }
            });
        let policy: Vec<_> = (0..3)
            .map(|_| {
                AgainstProtagonist::new(game().unwrap(), FnPolicy(steer as fn(&[f32], &mut [f32])))
            })
            .collect();
        let batched: Vec<_> = (0..3)
            .map(|_| AgainstProtagonist::<Steer>::against_batched(game().unwrap(), actor.clone()))
            .collect();
        let (mut a, mut b) = (
            VecEnv::new(policy, 7).unwrap(),
            VecEnv::new(batched, 7).unwrap(),
        );
        let steps = 14;
        for k in 0..steps {
            let adversary = act(k, 3 * 8);
            a.step([&adversary]).unwrap();
            b.step([&adversary]).unwrap();
            assert_eq!(a.observations(0), b.observations(0), "{start:?} step {k}");
            assert_eq!(a.final_observations(0), b.final_observations(0));
            assert_eq!(a.rewards(0), b.rewards(0), "{start:?} step {k}");
            assert_eq!(a.truncated(), b.truncated());
        }
        assert_eq!(a.drain_episodes(), b.drain_episodes());
        let calls = calls.lock().unwrap().clone();
        assert!(calls.iter().all(|&n| n == 3), "{start:?}: {calls:?}");
        match start {
            ErrorStart::Zero => assert_eq!(calls.len(), steps),
            _ => assert!(calls.len() < steps, "{start:?}: warm-up readings called it"),
        }
    }
}
