//! The vectorised environment: own seeds per copy, auto-reset with the final observation, the
//! same results on 1 and 2 threads.

use env::{EnvConfig, FarmEnv, Procedural, VecEnv, VecStep};
use physics::{Layout, Turbine};

fn envs(n: usize) -> VecEnv<FarmEnv<Procedural>> {
    let config = EnvConfig {
        episode_steps: 5,
        ..EnvConfig::default()
    };
    VecEnv::new(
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
            .collect(),
    )
}

fn run(threads: usize) -> (Vec<Vec<f32>>, Vec<Vec<VecStep>>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut v = envs(3);
        let first = v.reset(100).unwrap();
        let steps = (0..12)
            .map(|k| {
                let a: Vec<f32> = (0..6).map(|j| ((k * 6 + j) as f32 * 0.7).sin()).collect();
                v.step(&a).unwrap()
            })
            .collect();
        (first, steps)
    })
}

#[test]
fn one_and_two_threads_agree_and_episodes_auto_reset() {
    let (first, steps) = run(1);
    assert_eq!((first, steps.clone()), run(2));
    // Each copy has its own seed: different inflows, so different observations.
    assert_ne!(steps[0][0].obs, steps[0][1].obs);
    for (k, row) in steps.iter().enumerate() {
        for s in row {
            let ends = (k + 1) % 5 == 0;
            assert_eq!(s.truncated, ends);
            assert_eq!(s.final_obs.is_some(), ends);
            if ends {
                // The new episode starts clean of control: step 0 and reward 0 are not here,
                // but the returned observation is not the final one.
                assert_ne!(s.final_obs.as_ref(), Some(&s.obs));
                assert_eq!(s.info.step, 5);
            }
        }
    }
    // A copy on its own reproduces its slot in the vector.
    let mut single = envs(1);
    let obs = single.reset(101).unwrap();
    let (first, _) = run(1);
    assert_eq!(obs[0], first[1]);
}

#[test]
fn wrong_action_length_is_an_error() {
    let mut v = envs(2);
    v.reset(0).unwrap();
    assert!(v.step(&[0.0; 3]).is_err());
}

#[test]
fn a_vector_snapshot_resumes_exactly_across_auto_resets() {
    let act = |k: usize| -> Vec<f32> { (0..4).map(|j| ((k * 4 + j) as f32 * 0.3).sin()).collect() };
    let mut live = envs(2);
    live.reset(7).unwrap();
    for k in 0..7 {
        live.step(&act(k)).unwrap();
    }
    let snaps = live.snapshot();
    let mut copy = envs(2);
    copy.restore(&snaps).unwrap();
    for k in 7..14 {
        assert_eq!(
            copy.step(&act(k)).unwrap(),
            live.step(&act(k)).unwrap(),
            "step {k}"
        );
    }
    assert!(envs(3).restore(&snaps).is_err());
}
