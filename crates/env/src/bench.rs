//! Throughput measurements of the environment for `windarena bench` (docs/performance.md#targets:
//! `env_step_us`, and vectorised throughput). All on the paper's 2-turbine farm with procedural
//! noise and the paper's inflow ranges, seed 0; timings are medians of batches.

use crate::config::EnvConfig;
use crate::error_models::Procedural;
use crate::farm_env::FarmEnv;
use gym::{Env as _, VecEnv};
use physics::timing::median;
use physics::{Layout, Turbine};
use std::time::Instant;

fn paper_env(episode_steps: usize) -> FarmEnv<Procedural> {
    env_on(Layout::paper(80.0), episode_steps)
}

fn env_on(layout: Layout, episode_steps: usize) -> FarmEnv<Procedural> {
    let config = EnvConfig {
        episode_steps,
        ..EnvConfig::default()
    };
    env_with(layout, config)
}

/// `config` in the default Mann box (`twin.dwm.turbulence = { kind = "mann" }`, TI 0.07).
fn in_mann_box(mut config: EnvConfig) -> EnvConfig {
    config.twin.dwm.turbulence = turbulence::TurbulenceConfig {
        kind: turbulence::TurbulenceKind::Mann,
        ..Default::default()
    };
    config
}

/// The env of V80s at `layout` under `config`, with the paper's procedural noise.
fn env_with(layout: Layout, config: EnvConfig) -> FarmEnv<Procedural> {
    FarmEnv::new(Turbine::v80(), layout, config, Procedural::paper())
        .expect("the benchmark's configuration is valid")
}

/// The farms throughput is reported for: 2 turbines as in the paper (7 D apart), otherwise a
/// √n × √n grid at 7 D × 5 D (4, 9, 16, …); `None` if `n` is neither 2 nor a square.
pub fn farm_of(n: usize) -> Option<Layout> {
    let d = Turbine::v80().diameter();
    if n == 2 {
        return Some(Layout::paper(d));
    }
    let side = (n as f64).sqrt().round() as usize;
    (side * side == n && side > 0)
        .then(|| Layout::grid(side, side, 7.0 * d, 5.0 * d).expect("a grid of distinct points"))
}

/// A deterministic, varied action sequence (turns the upstream turbine back and forth).
fn action(k: usize) -> [f32; 2] {
    [((k as f32) * 0.1).sin(), 0.3 * ((k as f32) * 0.07).cos()]
}

/// The same kind of sequence for `n` turbines (the first two as [`action`]).
fn action_n(k: usize, n: usize) -> impl Iterator<Item = f32> {
    let a = action(k);
    (0..n).map(move |i| match i {
        0 | 1 => a[i],
        _ => 0.5 * ((k as f32) * 0.05 + i as f32).sin(),
    })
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

/// Median wall times (µs) of one agent step on the two paths, measured in alternating batches
/// on two copies of the same env (same seed and actions) so that both see the same load:
/// `(step, step_into)`. `step` builds the step information (what the gauntlet and Python read);
/// `step_into` writes the observation into a buffer and builds none (what learners call).
pub fn env_step_paths_us(batches: usize, steps_per_batch: usize) -> (f64, f64) {
    use crate::environment::Environment;
    let mut full = paper_env(batches * steps_per_batch + 1);
    let mut lean = paper_env(batches * steps_per_batch + 1);
    full.reset(Some(0)).expect("reset");
    let mut obs = vec![0.0; Environment::observation_len(&lean)];
    lean.reset_into(Some(0), &mut obs).expect("reset");
    let (mut t_full, mut t_lean) = (Vec::with_capacity(batches), Vec::with_capacity(batches));
    let mut k = 0;
    for _ in 0..batches {
        let t0 = Instant::now();
        for j in 0..steps_per_batch {
            full.step(&action(k + j)).expect("step");
        }
        t_full.push(t0.elapsed().as_secs_f64() * 1e6 / steps_per_batch as f64);
        let t0 = Instant::now();
        for j in 0..steps_per_batch {
            lean.step_into(&action(k + j), &mut obs).expect("step");
        }
        t_lean.push(t0.elapsed().as_secs_f64() * 1e6 / steps_per_batch as f64);
        k += steps_per_batch;
    }
    (median(&mut t_full), median(&mut t_lean))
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
/// stepped `steps` times in parallel on the current rayon pool by the learner's runner
/// ([`gym::VecEnv`], no step information built).
pub fn vec_env_steps_per_s(n_envs: usize, steps: usize) -> f64 {
    vec_env_steps_per_s_on(Layout::paper(80.0), n_envs, steps)
}

/// [`vec_env_steps_per_s`] on any layout (procedural noise, the paper's inflow ranges).
pub fn vec_env_steps_per_s_on(layout: Layout, n_envs: usize, steps: usize) -> f64 {
    let n = layout.len();
    let envs = (0..n_envs).map(|_| env_on(layout.clone(), 200)).collect();
    let mut v = VecEnv::new(envs, 0).expect("reset");
    let t0 = Instant::now();
    for k in 0..steps {
        let a: Vec<f32> = (0..n_envs).flat_map(|j| action_n(k + 31 * j, n)).collect();
        v.step([&a]).expect("step");
    }
    (n_envs * steps) as f64 / t0.elapsed().as_secs_f64()
}

/// What [`env_step_mann_vs_laminar_us`] measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MannEnvTiming {
    /// Agent step of the laminar env as it runs (µs): its baseline farm stops being simulated
    /// once stationary ([`crate::twin::TwinConfig::freeze_stationary_baseline`]).
    pub laminar_us: f64,
    /// Agent step of the laminar env with its baseline simulated every step (µs): the same
    /// work as in turbulence, where the baseline never becomes stationary.
    pub laminar_both_farms_us: f64,
    /// Agent step of the env in the Mann box (µs).
    pub mann_us: f64,
    /// The box's size (MB).
    pub box_mb: f64,
    /// One reset in the box (ms).
    pub mann_reset_ms: f64,
}

/// The paper's env in Mann turbulence against laminar (docs/turbulence.md#performance). The
/// box is the default one for `twin.dwm.turbulence = { kind = "mann", ti = 0.07 }` (sized from
/// the farm, 2048 × 112 × 32 at 8 m), shared by every episode; the three envs (laminar as it
/// runs, laminar with both farms every step, Mann) step the same actions in alternating batches
/// so that all see the same host.
pub fn env_step_mann_vs_laminar_us(batches: usize, steps_per_batch: usize) -> MannEnvTiming {
    let steps = batches * steps_per_batch + 1;
    let mut lam = paper_env(steps);
    let mut config = EnvConfig {
        episode_steps: steps,
        ..EnvConfig::default()
    };
    config.twin.freeze_stationary_baseline = false;
    let mut lam_both = env_with(Layout::paper(80.0), config.clone());
    let config = in_mann_box(config);
    let d = Turbine::v80().diameter();
    let layout = Layout::paper(d);
    let (n, _) = config.twin.dwm.turbulence.grid(
        d,
        Turbine::v80().hub_height(),
        physics::dwm::inflow::farm_span(&layout),
    );
    let box_mb = (12 * n.iter().product::<usize>()) as f64 / 1_048_576.0;
    let mut mann = env_with(layout, config);
    let t0 = Instant::now();
    mann.reset(Some(0)).expect("reset");
    let mann_reset_ms = t0.elapsed().as_secs_f64() * 1e3;
    lam.reset(Some(0)).expect("reset");
    lam_both.reset(Some(0)).expect("reset");
    let [t_lam, t_both, t_mann] = interleaved_step_us(
        [&mut lam, &mut lam_both, &mut mann],
        batches,
        steps_per_batch,
    );
    MannEnvTiming {
        laminar_us: t_lam,
        laminar_both_farms_us: t_both,
        mann_us: t_mann,
        box_mb,
        mann_reset_ms,
    }
}

/// The paper's env in a wind that turns all the time (270° ± 5°, 600 s period, the wind frame)
/// against the same env in a constant wind as it runs (its stationary baseline frozen) and with
/// its baseline simulated every step, as a turning wind needs, interleaved batch by batch:
/// (constant µs, constant with both farms µs, turning µs) per agent step.
pub fn env_step_turning_vs_constant_us(batches: usize, steps_per_batch: usize) -> (f64, f64, f64) {
    let steps = batches * steps_per_batch + 1;
    let config = EnvConfig {
        inflow: crate::InflowConfig::fixed(6.5, 270.0),
        episode_steps: steps,
        ..EnvConfig::default()
    };
    let mut constant = env_with(Layout::paper(80.0), config.clone());
    let mut both = config.clone();
    both.twin.freeze_stationary_baseline = false;
    let mut both = env_with(Layout::paper(80.0), both);
    let mut turning = config;
    turning.inflow.wd_series = crate::WdSchedule::Sine {
        amplitude_deg: 5.0,
        period_s: 600.0,
    };
    let mut turning = env_with(Layout::paper(80.0), turning);
    for env in [&mut constant, &mut both, &mut turning] {
        env.reset(Some(0)).expect("reset");
    }
    let [a, b, c] = interleaved_step_us(
        [&mut constant, &mut both, &mut turning],
        batches.max(1),
        steps_per_batch,
    );
    (a, b, c)
}

/// The paper's env at 6.5 m/s, 270° under the procedural noise (a plain step) and under each
/// white-box attack on `policy` ([`crate::white_box`]: `mad`, then `critic`), interleaved
/// batch by batch: (plain µs, [mad µs, critic µs]) per agent step.
pub fn env_step_white_box_us<P: crate::Differentiable + Clone + 'static>(
    policy: &P,
    batches: usize,
    steps_per_batch: usize,
) -> (f64, [f64; 2]) {
    use crate::{ErrorModel, WhiteBoxAttack, WhiteBoxKind};
    let config = EnvConfig {
        inflow: crate::InflowConfig::fixed(6.5, 270.0),
        episode_steps: batches.max(1) * steps_per_batch + 1,
        ..EnvConfig::default()
    };
    let make = |model: Box<dyn ErrorModel>| {
        FarmEnv::new(Turbine::v80(), Layout::paper(80.0), config.clone(), model)
            .expect("the benchmark's configuration is valid")
    };
    let attack = |kind| -> Box<dyn ErrorModel> {
        Box::new(WhiteBoxAttack::new(kind, &config.errors, policy.clone()).expect("valid"))
    };
    let mut plain = make(Box::new(Procedural::paper()));
    let mut mad = make(attack(WhiteBoxKind::Mad));
    let mut critic = make(attack(WhiteBoxKind::Critic));
    for env in [&mut plain, &mut mad, &mut critic] {
        env.reset(Some(0)).expect("reset");
    }
    let [p, m, c] = interleaved_step_us(
        [&mut plain, &mut mad, &mut critic],
        batches.max(1),
        steps_per_batch,
    );
    (p, [m, c])
}

/// Median µs per agent step of each env, stepped batch by batch in turn (the same actions),
/// so that all see the same host.
fn interleaved_step_us<M: crate::ErrorModel, const N: usize>(
    mut envs: [&mut FarmEnv<M>; N],
    batches: usize,
    steps_per_batch: usize,
) -> [f64; N] {
    let mut times: [Vec<f64>; N] = std::array::from_fn(|_| Vec::with_capacity(batches));
    let mut k = 0;
    for _ in 0..batches {
        for (env, times) in envs.iter_mut().zip(&mut times) {
            let t0 = Instant::now();
            for j in 0..steps_per_batch {
                env.step(&action(k + j)).expect("step");
            }
            times.push(t0.elapsed().as_secs_f64() * 1e6 / steps_per_batch as f64);
        }
        k += steps_per_batch;
    }
    times.map(|mut t| median(&mut t))
}

/// What one more copy of the paper's env costs to hold, and what making the Mann box costs
/// ([`env_copy_memory`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvCopyMemory {
    /// Memory one more laminar env holds (bytes); `None` without `/proc/self/status`.
    pub laminar_bytes: Option<f64>,
    /// Memory one more env in the default Mann box holds, the shared box not counted (bytes).
    pub mann_bytes: Option<f64>,
    /// Making the first env in the box (ms): in a fresh process, mostly generating the box.
    pub box_ms: f64,
}

/// Memory one more copy of the paper's env holds, laminar and in the default Mann box: the
/// growth of this process's resident memory over `copies` envs of each kind, each reset and
/// stepped 40 times (its particle trains full), divided by `copies`. Every env stays alive until
/// both are measured (memory freed in between would be reused and hide the growth), and the box
/// is made (and timed) before the Mann envs are counted: it is shared, so it is not in the
/// figure. Call it before other work in the process, for the same two reasons.
pub fn env_copy_memory(copies: usize) -> EnvCopyMemory {
    let laminar = EnvConfig {
        episode_steps: 200,
        ..EnvConfig::default()
    };
    let mann = in_mann_box(laminar.clone());
    let make = |config: &EnvConfig| {
        let mut env = env_with(Layout::paper(80.0), config.clone());
        env.reset(Some(0)).expect("reset");
        for k in 0..40 {
            env.step(&action(k)).expect("step");
        }
        env
    };
    let grow = |kept: &mut Vec<FarmEnv<Procedural>>, config: &EnvConfig| {
        let before = turbulence::memory::resident()?;
        kept.extend((0..copies).map(|_| make(config)));
        let after = turbulence::memory::resident()?;
        Some(after.saturating_sub(before) as f64 / copies as f64)
    };
    let mut kept = vec![make(&laminar)];
    let laminar_bytes = grow(&mut kept, &laminar);
    let t0 = Instant::now();
    kept.push(make(&mann));
    let box_ms = t0.elapsed().as_secs_f64() * 1e3;
    let mann_bytes = grow(&mut kept, &mann);
    EnvCopyMemory {
        laminar_bytes,
        mann_bytes,
        box_ms,
    }
}
