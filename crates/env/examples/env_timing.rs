//! Wall time of the environment's reset and step (2 turbines, procedural noise, paper
//! settings). `cargo run --release -p windarena-env --example env_timing`
use env::{EnvConfig, FarmEnv, Procedural};
use physics::{Layout, Turbine};
use std::time::Instant;

fn main() {
    twin_only();
    for inflow in [None, Some((6.5, 270.0)), Some((6.5, 268.0))] {
        let mut config = EnvConfig::default();
        if let Some((ws, wd)) = inflow {
            config.inflow = env::InflowConfig::fixed(ws, wd);
        }
        time(config, inflow);
    }
}

fn time(config: EnvConfig, inflow: Option<(f64, f64)>) {
    let mut e = FarmEnv::new(
        Turbine::v80(),
        Layout::paper(80.0),
        config,
        Procedural::paper(),
    )
    .unwrap();
    let t = Instant::now();
    let resets = 20;
    for k in 0..resets {
        e.reset(Some(k)).unwrap();
    }
    let reset_ms = t.elapsed().as_secs_f64() * 1e3 / resets as f64;
    let mut steps = 0;
    let t = Instant::now();
    for k in 0..5 {
        e.reset(Some(k)).unwrap();
        for j in 0..200 {
            let a = ((j as f32) * 0.1).sin();
            e.step(&[a, 0.0]).unwrap();
            steps += 1;
        }
    }
    let total = t.elapsed().as_secs_f64();
    let step_us = (total - 5.0 * reset_ms / 1e3) * 1e6 / steps as f64;
    println!("inflow {inflow:?}: reset {reset_ms:.2} ms, step {step_us:.1} µs (episode of 200 steps {:.1} ms)", total * 1e3 / 5.0);
}

/// The twin farm alone, for the overhead of sensing, noise and observations.
fn twin_only() {
    let mut t = env::TwinFarm::new(
        Turbine::v80(),
        Layout::paper(80.0),
        6.5,
        270.0,
        env::TwinConfig::default(),
    )
    .unwrap();
    t.warm_up();
    let start = Instant::now();
    for j in 0..1000 {
        let a = ((j as f64) * 0.1).sin() * 2.0;
        t.step(&[a, 0.0]);
    }
    println!(
        "twin step alone {:.1} µs",
        start.elapsed().as_secs_f64() * 1e3
    );
}
