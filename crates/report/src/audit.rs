//! The audit's files (`windarena audit`, docs/decisions.md#the-audit): `audit.md` (one table,
//! the card), `audit.json` (the card, `eval::audit::Card`, schema `CARD_SCHEMA`) and
//! `audit.png` (the controller on the picture of clean gain against worst case, with the
//! game's floor and ceiling and the PyWake expert and the sensor-blind plan for scale).

use anyhow::{Context, Result};
use eval::audit::Card;
use eval::markdown::MarkdownTable;
use figures::pareto::{draw_pareto, ParetoPoint};
use std::fmt::Write as _;
use std::path::Path;

fn pct(g: f64) -> String {
    format!("{:+.1} %", 100.0 * g)
}

fn pct_se(mean: f64, se: f64) -> String {
    format!("{:+.1} ± {:.1} %", 100.0 * mean, 100.0 * se)
}

/// The card as markdown: what was audited in which game, then one table.
pub fn markdown(c: &Card) -> String {
    let mut md = format!(
        "# Audit of {}\n\nPlayed in the game of `{}` (errors start: {}); every gain G = mean(P_farm)/mean(P_baseline) − 1 is a mean ± SE over {}.\n\n",
        c.controller, c.world, c.errors_start, c.cases
    );
    let mut t = MarkdownTable::new(["against", "G"]);
    t.row(["clean".to_string(), pct_se(c.clean.mean, c.clean.se)]);
    t.row([
        format!(
            "procedural noise, expected over {} draws",
            c.procedural_draws.len()
        ),
        pct(c.procedural_expected),
    ]);
    t.row([
        "procedural noise, 10th percentile of the draws".to_string(),
        pct(c.procedural_p10),
    ]);
    let named = |name: String, l: &eval::audit::Line| [name, pct_se(l.mean, l.se)];
    for l in &c.scripted {
        t.row(named(format!("scripted: {}", l.name), l));
    }
    if c.white_box.is_empty() {
        t.row([
            "white-box attacks (mad, critic)".to_string(),
            "not applicable: no network".to_string(),
        ]);
    }
    for l in &c.white_box {
        t.row(named(format!("white-box: {}", l.name), l));
    }
    for l in &c.zoo {
        t.row(named(format!("the run's adversary {}", l.name), l));
    }
    for l in &c.best_responses {
        t.row(named(
            format!("{} ({} steps)", l.name, c.best_response_steps),
            l,
        ));
    }
    t.row([
        format!("**worst case found** ({})", c.worst_case_by),
        format!("**{}**", pct(c.worst_case_found)),
    ]);
    t.row([
        "floor (the sensor-blind plan; no error moves it)".to_string(),
        pct(c.floor),
    ]);
    t.row([format!("clean ceiling ({})", c.ceiling_by), pct(c.ceiling)]);
    md.push_str(&t.into_string());
    let _ = writeln!(
        md,
        "\nThe worst case found sits at {:.2} of the way from the floor to the ceiling ({}).",
        c.position,
        if c.worst_case_found < c.floor {
            "below the floor: a controller that reads no sensor is safer"
        } else {
            "above the floor"
        }
    );
    if c.best_responses.is_empty() {
        md.push_str(
            "\nNo best response was trained (`--exploit-steps 0`): the worst case found is an upper bound from the scripted attacks and the noise only.\n",
        );
    }
    for r in &c.references {
        let _ = writeln!(
            md,
            "\nFor scale, {}: clean {}, worst case over the noise and the scripted attacks {} (no best response).",
            r.name,
            pct(r.clean),
            pct(r.worst_case)
        );
    }
    md
}

/// Write `audit.md`, `audit.json` and `audit.png` of `c` into `out`.
pub fn write_outputs(c: &Card, out: &Path) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    std::fs::write(out.join("audit.md"), markdown(c))?;
    std::fs::write(out.join("audit.json"), serde_json::to_string_pretty(c)?)?;
    let nan = f64::NAN;
    let points: Vec<ParetoPoint> = std::iter::once(ParetoPoint {
        label: c.controller.clone(),
        clean: [c.clean.mean, nan, nan],
        worst: [c.worst_case_found, nan, nan],
    })
    .chain(c.references.iter().map(|r| ParetoPoint {
        label: format!("{} (no best response)", r.name),
        clean: [r.clean, nan, nan],
        worst: [r.worst_case, nan, nan],
    }))
    .collect();
    draw_pareto(
        &points,
        c.floor,
        c.ceiling,
        &format!(
            "Audit of {}: clean gain against worst case found",
            c.controller
        ),
        &out.join("audit.png"),
    )
}
