//! `windarena bench`: throughput figures (docs/performance.md#targets), measured in this process.

use crate::cli::BenchArgs;
use anyhow::Result;
use env::{EnvConfig, FarmEnv, Procedural};
use physics::dwm::bench::dwm_step_us;
use physics::dwm::{DwmConfig, DwmFarm};
use physics::steady::bench::{optimize_us, steady_farm_us};
use physics::{Layout, Turbine};
use serde_json::{json, Map, Value};

/// Run the command.
pub fn run(args: &BenchArgs) -> Result<()> {
    let d = Turbine::v80().diameter();
    let batches = if args.quick { 3 } else { 7 };
    // Memory per env copy first, while the heap is fresh (memory the other benchmarks free
    // would be reused by the copies and hide part of their growth) and no box is cached
    // (it times making the default Mann box).
    let copies = if args.quick { 64 } else { 256 };
    let memory = env::bench::env_copy_memory(copies);
    let kb = |b: Option<f64>| b.map(|b| b / 1024.0);
    let (env_kb_laminar, env_kb_mann) = (kb(memory.laminar_bytes), kb(memory.mann_bytes));
    let mut farms: Vec<(String, Layout)> = [2usize, 4, 8, 16, 32]
        .iter()
        .map(|&n| (n.to_string(), Layout::row(n, 7.0 * d).expect("a row")))
        .collect();
    farms.push((
        "4x4".into(),
        Layout::grid(4, 4, 7.0 * d, 5.0 * d).expect("a grid"),
    ));
    if args.quick {
        farms.retain(|(k, _)| k != "32");
    }
    let mut by_turbines = Map::new();
    let mut particles = Map::new();
    for (key, layout) in &farms {
        let n = layout.len();
        let p = DwmFarm::new(
            Turbine::v80(),
            layout.clone(),
            6.5,
            270.0,
            DwmConfig::default(),
        )?
        .particles_per_turbine();
        let steps = (400 / (n * n)).clamp(3, 200);
        let us = dwm_step_us(layout.clone(), batches, steps);
        if !args.json {
            eprintln!("DWM step, {key} turbines ({p} particles each): {us:.1} µs");
        }
        by_turbines.insert(key.clone(), json!(us));
        particles.insert(key.clone(), json!(n * p));
    }
    let steady = steady_farm_us();
    let opt = optimize_us();
    let (env_step, env_step_into) =
        env::bench::env_step_paths_us(batches, if args.quick { 50 } else { 200 });
    let env_reset = env::bench::reset_ms(if args.quick { 3 } else { 7 });
    let vec_env = env::bench::vec_env_steps_per_s(6, if args.quick { 100 } else { 400 });
    let rl = rl::bench::run();
    let updates = if args.quick { 1 } else { 3 };
    let wind_ppo = rl::bench::ppo_env_steps_per_s(
        || {
            FarmEnv::new(
                Turbine::v80(),
                Layout::paper(d),
                EnvConfig::default(),
                Procedural::paper(),
            )
            .expect("the paper's env is valid")
        },
        6,
        512,
        updates,
    )?;
    // Throughput against farm size (issue 6: 2, 4, 9 and 16 turbines; grids at 7 D × 5 D).
    let mut env_by_turbines = Map::new();
    let mut ppo_by_turbines = Map::new();
    for n in [2usize, 4, 9, 16] {
        let layout = env::bench::farm_of(n).expect("2 or a square");
        let (steps, n_steps) = match (n, args.quick) {
            (..=4, false) => (200, 512),
            (..=4, true) => (50, 256),
            (_, false) => (40, 128),
            (_, true) => (10, 64),
        };
        let vec_env = env::bench::vec_env_steps_per_s_on(layout.clone(), 6, steps);
        let ppo = rl::bench::ppo_env_steps_per_s(
            || {
                FarmEnv::new(
                    Turbine::v80(),
                    layout.clone(),
                    EnvConfig::default(),
                    Procedural::paper(),
                )
                .expect("a valid farm")
            },
            6,
            n_steps,
            1,
        )?;
        if !args.json {
            eprintln!(
                "{n} turbines: 6 envs {vec_env:.0} env steps/s, PPO 6 × {n_steps} {ppo:.0} env steps/s"
            );
        }
        env_by_turbines.insert(n.to_string(), json!(vec_env));
        ppo_by_turbines.insert(n.to_string(), json!(ppo));
    }
    let train_run = if args.full {
        let envs = (0..6)
            .map(|_| {
                FarmEnv::new(
                    Turbine::v80(),
                    Layout::paper(d),
                    EnvConfig::default(),
                    Procedural::paper(),
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        let cfg = rl::PpoConfig {
            ent_coef: eval::learn::Role::Protagonist.ent_coef(),
            ..rl::PpoConfig::default()
        };
        let mut trainer = rl::PpoTrainer::new(cfg, envs).map_err(|e| anyhow::anyhow!("{e}"))?;
        let t0 = std::time::Instant::now();
        trainer
            .train(250_000, |_| {})
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        Some(t0.elapsed().as_secs_f64())
    } else {
        None
    };
    let robustness = super::bench_robustness::measure(updates, eval::exploit::DEFAULT_SEEDS)?;
    // Turbulent inflow (docs/turbulence.md#performance): generating a box (with --quick a
    // 2048 × 64 × 32 box at (4, 8, 8) m, else DYNAMIKS' default 8192 × 64 × 64 at 1 m), one
    // advected point sample, and the paper farm's DWM step in a Mann box against laminar.
    let (box_n, box_dx, repeats) = if args.quick {
        ([2048, 64, 32], [4.0, 8.0, 8.0], 1)
    } else {
        ([8192, 64, 64], [1.0, 1.0, 1.0], 3)
    };
    let box_ms = physics::dwm::bench::generate_box_ms(box_n, box_dx, repeats);
    let sample_ns = physics::dwm::bench::sample_point_ns(4096, batches);
    let (laminar_us, mann_us, mann_mb) =
        physics::dwm::bench::dwm_mann_vs_laminar_us(batches, if args.quick { 20 } else { 60 });
    let env_mann =
        env::bench::env_step_mann_vs_laminar_us(batches, if args.quick { 20 } else { 60 });
    // A wind that turns at every step (docs/physics.md#dwm-a-turning-wind) against a constant
    // one, the paper's farm, interleaved.
    let (constant_us, turning_us) =
        physics::dwm::bench::dwm_turning_vs_constant_us(batches, if args.quick { 40 } else { 120 });
    let (env_constant_us, env_both_us, env_turning_us) =
        env::bench::env_step_turning_vs_constant_us(batches, if args.quick { 20 } else { 60 });
    // The white-box attacks (docs/decisions.md#white-box-attacks) against a plain step.
    let (plain_us, [mad_us, critic_us]) = env::bench::env_step_white_box_us(
        &eval::frozen::Frozen(rl::bench::bench_policy()),
        batches,
        if args.quick { 20 } else { 60 },
    );
    let white_box = json!({
        "env_step_us_plain": plain_us,
        "env_step_us_mad": mad_us,
        "env_step_us_critic": critic_us,
        "mad_over_plain": mad_us / plain_us,
        "critic_over_plain": critic_us / plain_us,
    });
    let turbulence = json!({
        "box_points": box_n,
        "box_spacing_m": box_dx,
        "box_mb": (3 * 4 * box_n.iter().product::<usize>()) as f64 / 1_048_576.0,
        "box_generation_ms": box_ms,
        "sample_point_ns": sample_ns,
        "dwm_step_us_laminar": laminar_us,
        "dwm_step_us_mann": mann_us,
        "dwm_step_mann_box_mb": mann_mb,
        "env_step_us_laminar": env_mann.laminar_us,
        "env_step_us_laminar_both_farms": env_mann.laminar_both_farms_us,
        "env_step_us_mann": env_mann.mann_us,
        "env_mann_box_generation_ms": memory.box_ms,
        "env_mann_box_mb": env_mann.box_mb,
        "env_mann_reset_ms": env_mann.mann_reset_ms,
        "env_kb_per_copy_laminar": env_kb_laminar,
        "env_kb_per_copy_mann": env_kb_mann,
    });
    let mut out = json!({
        "dwm_step_us": by_turbines["2"],
        "dwm_step_us_by_turbines": Value::Object(by_turbines),
        "dwm_particles_by_turbines": Value::Object(particles),
        "steady_farm_us": steady,
        "optimize_us": opt,
        "env_step_us": env_step,
        "env_step_into_us": env_step_into,
        "env_reset_ms": env_reset,
        "vec_env_steps_per_s": vec_env,
        "ppo_update_us": rl.ppo_update_us,
        "sa_ppo_update_us": rl.sa_ppo_update_us,
        "sa_ppo_over_ppo": rl.sa_ppo_update_us / rl.ppo_update_us,
        "sa_ppo_update_us_linearised": rl.sa_ppo_update_us_linearised,
        "sa_ppo_update_us_paper": rl.sa_ppo_update_us_paper,
        "recurrent_ppo_update_us": rl.recurrent_ppo_update_us,
        "rollout_step_us": rl.rollout_step_us,
        "recurrent_rollout_step_us": rl.recurrent_rollout_step_us,
        "inference_us": rl.inference_us,
        "ppo_env_steps_per_s": wind_ppo,
        "vec_env_steps_per_s_by_turbines": Value::Object(env_by_turbines),
        "ppo_env_steps_per_s_by_turbines": Value::Object(ppo_by_turbines),
        "pendulum_ppo_env_steps_per_s": rl.pendulum_ppo_env_steps_per_s,
        "robustness": serde_json::to_value(&robustness)?,
        "turbulence": turbulence,
        "white_box": white_box,
        "dwm_step_us_constant_wd": constant_us,
        "dwm_step_us_turning_wd": turning_us,
        "env_step_us_constant_wd": env_constant_us,
        "env_step_us_constant_wd_both_farms": env_both_us,
        "env_step_us_turning_wd": env_turning_us,
        "threads": rayon::current_num_threads(),
        "machine": machine(),
    });
    if let Some(t) = train_run {
        out["train_run_s"] = json!(t);
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        eprintln!("steady-state farm evaluation (2 turbines): {steady:.2} µs");
        eprintln!("serial-refine optimisation (2 turbines): {opt:.1} µs");
        eprintln!(
            "env step (2 turbines, both farms, procedural noise): {env_step:.1} µs with its information, {env_step_into:.1} µs without (a learner's step)"
        );
        eprintln!(
            "PPO update (minibatch 64, both nets): {:.0} µs; with SA-PPO's regulariser: {:.0} µs ({:.2}×; 3 inner steps), {:.0} µs with 10 linearised, {:.0} µs with the paper's 10",
            rl.ppo_update_us,
            rl.sa_ppo_update_us,
            rl.sa_ppo_update_us / rl.ppo_update_us,
            rl.sa_ppo_update_us_linearised,
            rl.sa_ppo_update_us_paper
        );
        eprintln!(
            "with a recurrent actor (GRU 64, 4 × 16 steps): PPO update {:.0} µs; rollout step of 6 envs {:.1} µs ({:.1} µs feed-forward)",
            rl.recurrent_ppo_update_us, rl.recurrent_rollout_step_us, rl.rollout_step_us
        );
        eprintln!("batch-1 inference: {:.1} µs", rl.inference_us);
        eprintln!("PPO on the wind env, 6 envs × 512: {wind_ppo:.0} env steps/s");
        let b = &robustness.replicate_min;
        eprintln!(
            "robustness evaluation of one paper-budget replicate ({} best responses of {} steps per protagonist), modelled: {:.0} min = {:.0} best responses to networks and the blind plan ({:.0} env steps/s) + {:.0} to PyWake ({:.0} env steps/s) + {:.1} evaluation ({:.0} ms per attacked episode)",
            eval::exploit::DEFAULT_SEEDS,
            super::bench_robustness::br_steps(),
            b.total,
            b.best_responses_networks,
            robustness.br_env_steps_per_s,
            b.best_responses_pywake,
            robustness.br_pywake_env_steps_per_s,
            b.evaluation,
            robustness.attack_episode_ms
        );
        eprintln!(
            "Mann box {box_n:?} ({:.0} MB): generated in {box_ms:.0} ms; one advected sample {sample_ns:.0} ns; DWM step of the paper farm {laminar_us:.1} µs laminar, {mann_us:.1} µs in a Mann box ({:.2}×)",
            turbulence["box_mb"].as_f64().unwrap_or(f64::NAN),
            mann_us / laminar_us
        );
        let m = &env_mann;
        eprintln!(
            "env step in the default Mann box ({:.0} MB, made once in {:.0} ms and shared by every env copy): {:.1} µs against {:.1} µs laminar ({:.2}×) and {:.1} µs laminar with the baseline simulated every step, as in turbulence ({:.2}×); a reset in it {:.1} ms",
            m.box_mb,
            memory.box_ms,
            m.mann_us,
            m.laminar_us,
            m.mann_us / m.laminar_us,
            m.laminar_both_farms_us,
            m.mann_us / m.laminar_both_farms_us,
            m.mann_reset_ms
        );
        if let (Some(lam), Some(mann)) = (env_kb_laminar, env_kb_mann) {
            eprintln!(
                "memory per env copy (resident growth over {copies} copies, the box not counted): {lam:.0} kB laminar, {mann:.0} kB in the Mann box"
            );
        }
        eprintln!(
            "DWM step of the paper farm in a wind that turns every step (270 ± 5°, 600 s): {turning_us:.1} µs against {constant_us:.1} µs constant ({:.2}×)",
            turning_us / constant_us
        );
        eprintln!(
            "env step in that turning wind: {env_turning_us:.1} µs against {env_constant_us:.1} µs constant as it runs ({:.2}×) and {env_both_us:.1} µs constant with the baseline simulated every step, as a turning wind needs ({:.2}×)",
            env_turning_us / env_constant_us,
            env_turning_us / env_both_us
        );
        if let Some(t) = train_run {
            eprintln!("one 250 000-step protagonist training run: {t:.1} s");
        }
    }
    Ok(())
}

/// A short description of the machine (CPU model and logical cores).
fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{cpu}, {cores} logical cores")
}
