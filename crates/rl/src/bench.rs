//! Micro-benchmarks of the learner, for `windarena bench --json` (docs/performance.md#targets).
//!
//! - [`ppo_update_us`]: one minibatch-64 PPO update of both nets (actor 88→128→128→2, critic
//!   88→128→128→1, tanh), loss + backward + global grad-norm clip + Adam — the set-up of the
//!   comparison in docs/decisions.md#hand-written-mlp-on-matrixmultiply, plus the grad-norm
//!   clip (that table has none).
//! - [`sa_ppo_update_us_with`]: the same update carrying SA-PPO's regulariser over every
//!   observation component: its default (3 steps through the network), 10 linearised steps,
//!   and the paper's 10 through the network.
//! - [`recurrent_ppo_update_us`]: the same update with a recurrent actor (observation → GRU of
//!   64 → actor 64→128→128→2): 4 sequences of 16 steps, backpropagated through time.
//! - [`rollout_step_us`], [`recurrent_rollout_step_us`]: one rollout step of the learner
//!   (`act` + `record`) for 6 envs, feed-forward and recurrent actor, environment excluded.
//! - [`inference_us`]: batch-1 deterministic action + value of the same nets.
//! - [`pendulum_ppo_env_steps_per_s`]: whole-learner throughput (rollout + updates) on Pendulum
//!   with 6 envs × 512 steps and the protagonist's settings.
//!
//! The µs figures are the *best* of many short timed repetitions after a warm-up: on a shared
//! machine the minimum estimates the code's own cost, while means and medians mostly measure the
//! neighbours. Times are wall-clock; compare figures measured in one run.

use crate::config::{PpoConfig, RecurrentConfig};
use crate::error::Result;
use crate::frozen::FrozenPolicy;
use crate::ppo::{Minibatch, PpoLearner};
use crate::recurrent::SequenceMinibatch;
use crate::sa_ppo::SaPpoConfig;
use crate::tasks::Pendulum;
use crate::trainer::PpoTrainer;
use gym::{BoxSpace, Env};
use serde::Serialize;
use std::hint::black_box;
use std::time::Instant;

/// Observation width of the benchmark nets (the 2-turbine wind env's 88).
pub const BENCH_OBS: usize = 88;
/// Action width of the benchmark actor (2 turbines' yaw).
pub const BENCH_ACT: usize = 2;
/// Minibatch size.
pub const BENCH_BATCH: usize = 64;
/// GRU width of the recurrent benchmark actor.
pub const BENCH_GRU: usize = 64;
/// Steps per sequence of the recurrent benchmark update (`BENCH_BATCH / BENCH_SEQ` sequences).
pub const BENCH_SEQ: usize = 16;
/// Envs of the rollout-step benchmarks (the paper's 6).
pub const BENCH_ENVS: usize = 6;

/// The learner's benchmark figures (JSON keys as in docs/decisions.md#benchmark-json-keys).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RlBench {
    /// One PPO minibatch-64 update of both nets, µs.
    pub ppo_update_us: f64,
    /// The same update with SA-PPO's regulariser at its default (3 inner steps through the
    /// network), µs.
    pub sa_ppo_update_us: f64,
    /// The same with 10 linearised inner steps, µs.
    pub sa_ppo_update_us_linearised: f64,
    /// The same with the paper's 10 inner steps through the network, µs.
    pub sa_ppo_update_us_paper: f64,
    /// The same update with a recurrent actor (GRU 64, 4 sequences of 16 steps), µs.
    pub recurrent_ppo_update_us: f64,
    /// One rollout step (act + record) of 6 envs, feed-forward actor, µs.
    pub rollout_step_us: f64,
    /// The same with the recurrent actor, µs.
    pub recurrent_rollout_step_us: f64,
    /// Batch-1 actor mean + value, µs.
    pub inference_us: f64,
    /// PPO on Pendulum, 6 envs × 512 steps, env steps per second including updates.
    pub pendulum_ppo_env_steps_per_s: f64,
}

/// Best of `reps` repetitions of `iters` calls of `f`, in µs per call.
fn best_us(reps: usize, iters: usize, mut f: impl FnMut()) -> f64 {
    (0..reps)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..iters {
                f();
            }
            t.elapsed().as_secs_f64() * 1e6 / iters as f64
        })
        .fold(f64::INFINITY, f64::min)
}

fn bench_learner() -> PpoLearner {
    learner_with(SaPpoConfig::default())
}

fn learner_with(sa_ppo: SaPpoConfig) -> PpoLearner {
    learner_for(
        PpoConfig {
            sa_ppo,
            ..bench_config()
        },
        1,
    )
}

/// The benchmark's settings: the paper's networks, minibatch 64, ent 0.01.
fn bench_config() -> PpoConfig {
    PpoConfig {
        n_steps: BENCH_BATCH,
        ent_coef: 0.01,
        seed: 0,
        ..Default::default()
    }
}

/// The recurrent actor of the benchmarks: GRU of [`BENCH_GRU`], sequences of [`BENCH_SEQ`].
fn recurrent_config() -> PpoConfig {
    PpoConfig {
        recurrent: Some(RecurrentConfig {
            hidden: BENCH_GRU,
            seq_len: BENCH_SEQ,
        }),
        ..bench_config()
    }
}

fn learner_for(config: PpoConfig, n_envs: usize) -> PpoLearner {
    PpoLearner::new(
        config,
        BoxSpace::uniform(BENCH_OBS, -1.0, 1.0),
        BoxSpace::uniform(BENCH_ACT, -1.0, 1.0),
        n_envs,
    )
    .expect("valid benchmark config")
}

/// A frozen policy of the paper's networks (2 × 128, 88 observations, 2 actions) at the
/// benchmark learner's initial weights: what the white-box attack's benchmark reads.
pub fn bench_policy() -> FrozenPolicy {
    FrozenPolicy::from_learner(&bench_learner())
}

/// Best-case µs of one PPO minibatch update (forward, loss, backward, clip, Adam) of both nets.
pub fn ppo_update_us() -> f64 {
    update_us(bench_learner())
}

/// Best-case µs of the same update carrying SA-PPO's regulariser (κ 0.1, radius 0.02 on every
/// component) with `steps` inner steps, `linearised` or through the network.
pub fn sa_ppo_update_us_with(steps: usize, linearised: bool) -> f64 {
    update_us(learner_with(SaPpoConfig {
        kappa: 0.1,
        eps: vec![0.02; BENCH_OBS],
        pgd_steps: steps,
        linearised,
        ..Default::default()
    }))
}

/// A fixed minibatch of [`BENCH_BATCH`] rows: observations, actions, old log-probs,
/// advantages, returns.
fn minibatch_data() -> [Vec<f32>; 5] {
    let b = BENCH_BATCH;
    [
        (0..b * BENCH_OBS)
            .map(|k| (0.37 * k as f32).sin())
            .collect(),
        (0..b * BENCH_ACT)
            .map(|k| 0.5 * (1.1 * k as f32).sin())
            .collect(),
        (0..b)
            .map(|k| -2.0 + 0.1 * (0.7 * k as f32).sin())
            .collect(),
        (0..b).map(|k| (0.3 * k as f32 + 0.5).sin()).collect(),
        (0..b).map(|k| 0.5 * (0.2 * k as f32).cos()).collect(),
    ]
}

fn minibatch(data: &[Vec<f32>; 5]) -> Minibatch<'_> {
    let [obs, actions, old, adv, ret] = data;
    Minibatch {
        obs,
        actions,
        old_log_probs: old,
        advantages: adv,
        returns: ret,
    }
}

fn update_us(mut learner: PpoLearner) -> f64 {
    let data = minibatch_data();
    let mb = minibatch(&data);
    for _ in 0..50 {
        black_box(learner.train_minibatch(mb).expect("finite"));
    }
    best_us(200, 10, || {
        black_box(learner.train_minibatch(mb).expect("finite"));
    })
}

/// Best-case µs of one PPO minibatch update with the recurrent actor (observation → GRU 64 →
/// actor 2×128; critic 2×128 on the observation): 64 transitions as 4 sequences of 16 steps,
/// one with an episode start inside, forward and backpropagation through time, loss, clip,
/// Adam. Beside [`ppo_update_us`], the feed-forward update of the same minibatch size.
pub fn recurrent_ppo_update_us() -> f64 {
    let mut learner = learner_for(recurrent_config(), 1);
    let data = minibatch_data();
    let n_seq = BENCH_BATCH / BENCH_SEQ;
    let mut starts = vec![false; BENCH_BATCH];
    starts[5 * n_seq + 2] = true;
    let h0: Vec<f32> = (0..n_seq * BENCH_GRU)
        .map(|k| 0.3 * (0.9 * k as f32).sin())
        .collect();
    let mb = SequenceMinibatch {
        steps: minibatch(&data),
        episode_starts: &starts,
        initial_hidden: &h0,
        seq_len: BENCH_SEQ,
    };
    for _ in 0..50 {
        black_box(learner.train_sequence_minibatch(mb).expect("finite"));
    }
    best_us(200, 10, || {
        black_box(learner.train_sequence_minibatch(mb).expect("finite"));
    })
}

/// Best-case µs of one rollout step of the learner for [`BENCH_ENVS`] envs with the
/// feed-forward actor: `act` (actor and critic forward, sampling, storing) and `record`; the
/// environments' own step is not included.
pub fn rollout_step_us() -> f64 {
    rollout_us(learner_for(bench_config(), BENCH_ENVS))
}

/// [`rollout_step_us`] with the recurrent actor (one GRU step of all envs before the actor).
pub fn recurrent_rollout_step_us() -> f64 {
    rollout_us(learner_for(recurrent_config(), BENCH_ENVS))
}

fn rollout_us(mut learner: PpoLearner) -> f64 {
    let n = BENCH_ENVS;
    let obs: Vec<f32> = (0..n * BENCH_OBS)
        .map(|k| (0.3 + 0.37 * k as f32).sin())
        .collect();
    let mut actions = vec![0.0f32; n * BENCH_ACT];
    let rewards = vec![0.1f32; n];
    let mut ended = vec![false; n];
    ended[n - 1] = true;
    let running = vec![false; n];
    let mut step = || {
        if learner.buffer.is_full() {
            learner.buffer.clear();
        }
        learner.act(black_box(&obs), &mut actions);
        // One env's episode ends every step, so a recurrent actor resets a state each time.
        learner.record(&rewards, &ended, &running, &obs);
        black_box(&actions);
    };
    for _ in 0..200 {
        step();
    }
    best_us(200, 20, step)
}

/// Best-case µs of one batch-1 deterministic action + value.
pub fn inference_us() -> f64 {
    let mut policy = FrozenPolicy::from_learner(&bench_learner());
    let obs: Vec<f32> = (0..BENCH_OBS)
        .map(|k| (0.3 + 0.37 * k as f32).sin())
        .collect();
    let mut a = [0.0f32; BENCH_ACT];
    for _ in 0..1000 {
        black_box(policy.act_and_value(black_box(&obs), &mut a));
    }
    best_us(200, 200, || {
        black_box(policy.act_and_value(black_box(&obs), &mut a));
    })
}

/// Env steps per second of PPO on any environment: `n_envs` envs from `make_env`, rollouts of
/// `n_steps` per env, the protagonist's settings (2×128 nets, 10 epochs of minibatch 64,
/// ent 0.01); `updates` updates (rollout + update) timed after one warm-up update. The envs are
/// stepped through rayon like any [`crate::VecEnv`]. This is `ppo_env_steps_per_s` of
/// docs/decisions.md#benchmark-json-keys when given the wind env with 6 × 512.
pub fn ppo_env_steps_per_s<E: Env>(
    make_env: impl Fn() -> E,
    n_envs: usize,
    n_steps: usize,
    updates: usize,
) -> Result<f64> {
    let config = PpoConfig {
        n_steps,
        ent_coef: 0.01,
        seed: 0,
        ..Default::default()
    };
    let mut trainer = PpoTrainer::new(config, (0..n_envs).map(|_| make_env()).collect())?;
    trainer.train_one_update()?;
    let t = Instant::now();
    for _ in 0..updates.max(1) {
        trainer.train_one_update()?;
    }
    Ok((updates.max(1) * n_envs * n_steps) as f64 / t.elapsed().as_secs_f64())
}

/// [`ppo_env_steps_per_s`] on Pendulum with 6 envs × 512 steps.
pub fn pendulum_ppo_env_steps_per_s(updates: usize) -> f64 {
    ppo_env_steps_per_s(Pendulum::new, 6, 512, updates)
        .expect("Pendulum is finite and the config valid")
}

/// All the figures (takes a few seconds).
pub fn run() -> RlBench {
    RlBench {
        ppo_update_us: ppo_update_us(),
        sa_ppo_update_us: sa_ppo_update_us_with(SaPpoConfig::default().pgd_steps, false),
        sa_ppo_update_us_linearised: sa_ppo_update_us_with(10, true),
        sa_ppo_update_us_paper: sa_ppo_update_us_with(10, false),
        recurrent_ppo_update_us: recurrent_ppo_update_us(),
        rollout_step_us: rollout_step_us(),
        recurrent_rollout_step_us: recurrent_rollout_step_us(),
        inference_us: inference_us(),
        pendulum_ppo_env_steps_per_s: pendulum_ppo_env_steps_per_s(3),
    }
}
