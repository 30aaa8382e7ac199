//! `pareto.png` for runs trained one seed at a time: reads the `windarena compare --json`
//! output of each seed's run, groups the rows by their place in the comparison (the run's
//! protagonist, procedural P0, PyWake, the sensor-blind plan, the guarded row) and draws each group's mean clean
//! gain against its mean worst case found, with Student-t 95 % intervals over the seeds.
//!
//! `cargo run --release -p windarena --example pareto_seeds -- OUT.png \
//!    "paper's threat model=runs/robust-zero-s0-cmp.json,…" "persistent attacker=…"`

use anyhow::{Context, Result};
use eval::stats::{t_interval, LEVEL};
use figures::pareto::{draw_pareto, ParetoPoint};
use std::path::PathBuf;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (out, groups) = args
        .split_first()
        .context("usage: pareto_seeds OUT.png LABEL=FILE,FILE,… [LABEL=…]")?;
    let mut points = vec![];
    let mut floor = f64::NAN;
    let mut ceiling = f64::NEG_INFINITY;
    for (gi, g) in groups.iter().enumerate() {
        let (label, files) = g.split_once('=').context("a group is LABEL=FILE,FILE,…")?;
        let runs: Vec<Vec<serde_json::Value>> = files
            .split(',')
            .map(|f| -> Result<_> {
                let text = std::fs::read_to_string(f).with_context(|| f.to_string())?;
                serde_json::from_str(&text).with_context(|| f.to_string())
            })
            .collect::<Result<_>>()?;
        for row in 0..runs[0].len() {
            let get =
                |k: &str| -> Vec<f64> { runs.iter().filter_map(|r| r[row][k].as_f64()).collect() };
            let name = runs[0][row]["protagonist"].as_str().unwrap_or("?");
            // The run's own protagonist is named after its run; the others are shared names.
            // So is its guarded row (`<run> guarded`).
            let role = if row == 0 {
                "protagonist"
            } else if name.ends_with(" guarded") {
                "guarded"
            } else {
                name
            };
            // The experts and the plan are drawn once, from the first group.
            let shared = role == "PyWake" || role == "sensor-blind";
            if shared && gi > 0 {
                continue;
            }
            let interval = |x: &[f64]| {
                let i = t_interval(x, LEVEL);
                [i.mean, i.lo, i.hi]
            };
            let (clean, worst) = (get("clean"), get("worst_case_found"));
            if role == "sensor-blind" {
                floor = worst[0];
            }
            ceiling = clean.iter().copied().fold(ceiling, f64::max);
            points.push(ParetoPoint {
                label: if shared {
                    role.to_string()
                } else {
                    format!("{role} ({label})")
                },
                clean: interval(&clean),
                worst: interval(&worst),
            });
        }
    }
    draw_pareto(
        &points,
        floor,
        ceiling,
        "Clean gain and worst case found over the seeds",
        &PathBuf::from(out),
    )
}
