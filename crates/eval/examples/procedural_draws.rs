//! The procedural cell of a gauntlet rests on one noise draw per inflow (seed k at inflow k).
//! This plays a run's protagonist, the sensor-blind plan and the PyWake expert against the
//! procedural model with many draws per inflow (`eval::gauntlet::procedural_draws`, which the
//! worst case found takes with 20), to tell a protagonist's expected procedural gain from the
//! luck of the gauntlet's five draws.
//!
//! `cargo run --release -p windarena-eval --example procedural_draws -- RUN_DIR P1 [DRAWS]`
//! (draw j at inflow k uses noise seed k + 5 j; j = 0 is the gauntlet's own draw).

use eval::gauntlet::{blind_plan, procedural_draws, Agent};
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (dir, model) = match args.as_slice() {
        [d, m, ..] => (PathBuf::from(d), m.clone()),
        _ => anyhow::bail!("usage: procedural_draws RUN_DIR P<n> [DRAWS]"),
    };
    let draws: u64 = args.get(2).map_or(Ok(20), |d| d.parse())?;
    let farm = eval::run_farm(&dir)?;
    let net = eval::frozen::load(&dir.join("models").join(&model))?;
    let plan = blind_plan(&dir, &farm)?;
    let agents = [
        (model.clone(), Agent::Net(Box::new(net))),
        (
            "sensor-blind".to_string(),
            Agent::Blind(plan.targets.clone()),
        ),
        ("PyWake".to_string(), Agent::PyWake),
    ];
    println!(
        "agent | gauntlet's draw | mean over {draws} draws | 95 % of draws' G within | worst draw"
    );
    for ((name, _), per_draw) in agents.iter().zip(procedural_draws(&farm, &agents, draws)?) {
        let mean = per_draw.iter().sum::<f64>() / draws as f64;
        let mut sorted = per_draw.clone();
        sorted.sort_by(f64::total_cmp);
        let q = |p: f64| sorted[((p * (draws - 1) as f64).round()) as usize];
        println!(
            "{name} | {:+.1} % | {:+.1} % | {:+.1} … {:+.1} % | {:+.1} %",
            100.0 * per_draw[0],
            100.0 * mean,
            100.0 * q(0.025),
            100.0 * q(0.975),
            100.0 * sorted[0]
        );
    }
    Ok(())
}
