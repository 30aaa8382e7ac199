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
