//! Throughput measurements of the environment for `windarena bench` (DESIGN §4:
//! `env_step_us`, and vectorised throughput). All on the paper's 2-turbine farm with
//! procedural noise and the paper's inflow ranges, seed 0; timings are medians of batches.

use crate::error_models::Procedural;
use crate::farm_env::{EnvConfig, FarmEnv};
use crate::vec_env::VecEnv;
use physics::dwm::bench::median;
use physics::{Layout, Turbine};
use std::time::Instant;

fn paper_env(episode_steps: usize) -> FarmEnv<Procedural> {
    let config = EnvConfig {
        episode_steps,
        ..EnvConfig::default()
    };
    FarmEnv::new(
        Turbine::v80(),
        Layout::paper(80.0),
        config,
        Procedural::paper(),
    )
    .expect("the paper's configuration is valid")
}

/// A deterministic, varied action sequence (turns the upstream turbine back and forth).
fn action(k: usize) -> [f32; 2] {
    [((k as f32) * 0.1).sin(), 0.3 * ((k as f32) * 0.07).cos()]
}

/// Median wall time (µs) of one agent step (both farms, sensing, noise, observations,
/// reward), resets excluded.
pub fn env_step_us(batches: usize, steps_per_batch: usize) -> f64 {
    let mut env = paper_env(batches * steps_per_batch + 1);
    env.reset(Some(0)).expect("reset");
    let mut times = Vec::with_capacity(batches);
    let mut k = 0;
    for _ in 0..batches {
        let t0 = Instant::now();
        for _ in 0..steps_per_batch {
            env.step(&action(k)).expect("step");
            k += 1;
        }
        times.push(t0.elapsed().as_secs_f64() * 1e6 / steps_per_batch as f64);
    }
    median(&mut times)
}

/// Median wall time (ms) of one reset (inflow draw, spin-up, warm-up of both farms).
pub fn reset_ms(resets: usize) -> f64 {
    let mut env = paper_env(200);
    let mut times: Vec<f64> = (0..resets as u64)
        .map(|seed| {
            let t0 = Instant::now();
            env.reset(Some(seed)).expect("reset");
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    median(&mut times)
}

/// Agent steps per second of `n_envs` paper envs (200-step episodes, auto-reset included)
/// stepped `steps` times in parallel on the current rayon pool.
pub fn vec_env_steps_per_s(n_envs: usize, steps: usize) -> f64 {
    let mut v = VecEnv::new((0..n_envs).map(|_| paper_env(200)).collect());
    v.reset(0).expect("reset");
    let t0 = Instant::now();
    for k in 0..steps {
        let a: Vec<f32> = (0..n_envs).flat_map(|j| action(k + 31 * j)).collect();
        v.step(&a).expect("step");
    }
    (n_envs * steps) as f64 / t0.elapsed().as_secs_f64()
}
