//! A run's protagonists, the sensor-blind plan and the PyWake expert against every scripted
//! attack of the run's game (`eval::gauntlet::scripted_attacks`: in a turning wind also
//! `hide-turn` and `freeze`), on the run's evaluation cases: the numbers the comparison's
//! `attacks.csv` holds for those rows, without the rest of the comparison.
//!
//! `cargo run --release -p windarena-eval --example scripted_attacks -- RUN_DIR P1 [P2 …]`

use eval::gauntlet::{blind_plan, evaluate, scripted_attacks, Agent};
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((dir, models)) = args.split_first() else {
        anyhow::bail!("usage: scripted_attacks RUN_DIR P<n> [P<m> …]");
    };
    let dir = PathBuf::from(dir);
    let farm = eval::run_farm(&dir)?;
    let mut agents = vec![];
    for m in models {
        agents.push((
            m.clone(),
            Agent::Net(Box::new(eval::frozen::load(&dir.join("models").join(m))?)),
        ));
    }
    agents.push((
        "sensor-blind".into(),
        Agent::Blind(blind_plan(&dir, &farm)?.targets),
    ));
    agents.push(("PyWake".into(), Agent::PyWake));
    let attacks = scripted_attacks(&farm)?;
    let g = evaluate(&farm, &agents, &attacks)?;
    println!("| row | {} |", g.cols.join(" | "));
    println!("|---|{}", "---|".repeat(g.cols.len()));
    for (r, name) in g.rows.iter().enumerate() {
        let cells: Vec<String> = (0..g.cols.len())
            .map(|c| format!("{:+.1} %", 100.0 * g.mean(r, c)))
            .collect();
        println!("| {name} | {} |", cells.join(" | "));
    }
    Ok(())
}
