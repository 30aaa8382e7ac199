//! One comparison's files: the matrix, the scripted attacks, the best responses and the
//! bounds of `eval::compare::Comparison` as CSV, figures, `comparison.md` and
//! `comparison/headline.json` (what `windarena compare`, `report` and `paper` write).

use anyhow::Result;
use eval::compare::{Comparison, PROCEDURAL_DRAWS};
use eval::csv_table::CsvTable;
use eval::markdown::MarkdownTable;
use eval::ModelId;
use std::fmt::Write as _;
use std::path::Path;

/// Write comparison.csv (long form), comparison.png (heatmap), attacks.csv and attacks.png (the
/// scripted attacks), white_box.csv (the white-box attacks), best_response.csv, comparison.md, headline.json (the rows `windarena
/// assemble` puts together over seeds) and the two behaviour figures into `out`.
pub fn write_outputs(c: &Comparison, out: &Path) -> Result<()> {
    std::fs::write(out.join("comparison.csv"), c.matrix.to_csv())?;
    std::fs::write(out.join("attacks.csv"), c.attacks.to_csv())?;
    // NaN where a white-box attack does not apply (a controller without a network).
    std::fs::write(out.join("white_box.csv"), c.white_box.to_csv())?;
    c.attacks.draw(
        &format!(
            "Scripted attacks: power gain, mean ± SE over {}",
            c.attacks.cases_label()
        ),
        &out.join("attacks.png"),
    )?;
    let g = &c.matrix;
    let (nr, nc) = (g.rows.len(), g.cols.len());
    let mut cols = g.cols.clone();
    let mut mean: Vec<Vec<f64>> = (0..nr)
        .map(|r| (0..nc).map(|col| g.mean(r, col)).collect())
        .collect();
    let mut se: Vec<Vec<f64>> = (0..nr)
        .map(|r| (0..nc).map(|col| g.se(r, col)).collect())
        .collect();
    // The best responses, each row against its own, as a last column set apart ("–" without).
    if c.best_responses.iter().any(|b| !b.is_empty()) {
        cols.push("own best response".into());
        for r in 0..nr {
            let b = c.best_response(r);
            mean[r].push(b.map_or(f64::NAN, |b| b.mean_gain));
            se[r].push(b.map_or(f64::NAN, |b| b.se_gain));
        }
    }
    figures::heatmap::draw_heatmap(
        &g.rows,
        &cols,
        &mean,
        &se,
        &format!(
            "Cross-method comparison: power gain, mean ± SE over {}",
            g.cases_label()
        ),
        &out.join("comparison.png"),
    )?;
    write_best_response_csv(c, out)?;
    std::fs::write(out.join("comparison.md"), markdown(c))?;
    let seed = eval::run_dir::run_config(&c.selections[0].dir)?.seed;
    eval::run_dir::write_atomic(
        &out.join(crate::headline::HEADLINE_FILE),
        serde_json::to_string_pretty(&crate::headline::HeadlineFile::of(c, seed))?,
    )?;
    eval::compare::draw_behaviour(c, out)?;
    Ok(())
}

/// `best_response.csv`: per protagonist of the comparison its worst case in the zoo (with the
/// gauntlet's one procedural draw), its expected procedural gain, its worst case among the
/// scripted attacks beside its gain against its own best-response adversary (the strongest
/// of its replicates, with how many there are and the highest gain among them; empty where none
/// is stored), and the worst case found, the lowest of them.
pub fn write_best_response_csv(c: &Comparison, out: &Path) -> Result<()> {
    let mut t = CsvTable::new();
    t.fields([
        "protagonist",
        "zoo_worst_case",
        "procedural_expected",
        "scripted_worst_case",
        "white_box_worst_case",
        "best_response_gain",
        "best_response_se",
        "best_response_steps",
        "best_response_replicates",
        "best_response_weakest_gain",
        "worst_case_found",
        "worst_case_found_without_white_box",
    ])
    .end_row();
    for (r, row) in c.matrix.rows.iter().enumerate() {
        t.field(row)
            .field(c.worst_case(r))
            .field(c.procedural_expected(r))
            .field(c.scripted_worst_case(r))
            .field(c.white_box_worst_case(r));
        let all = &c.best_responses[r];
        match (c.best_response(r), all.range()) {
            (Some(b), Some((_, hi))) => t
                .field(b.mean_gain)
                .field(b.se_gain)
                .field(b.steps)
                .field(all.len())
                .field(hi),
            _ => t.fields(["", "", "", "0", ""]),
        };
        t.field(c.worst_case_found(r))
            .field(c.worst_case_found_without_white_box(r))
            .end_row();
    }
    std::fs::write(out.join("best_response.csv"), t.into_string())?;
    Ok(())
}

/// ", strongest of N seeds; the weakest +x %" for several best responses, "" for one.
fn spread(b: &eval::exploit::BestResponses) -> String {
    match b.range() {
        Some((_, hi)) if b.len() > 1 => format!(
            ", strongest of {} seeds; the weakest {:+.1} %",
            b.len(),
            100.0 * hi
        ),
        _ => String::new(),
    }
}

/// The selections, the matrix and the worst cases as Markdown.
pub fn markdown(c: &Comparison) -> String {
    let g = &c.matrix;
    let pct = |x: f64| format!("{:+.1} %", 100.0 * x);
    let mut t = MarkdownTable::new([
        "run",
        "best protagonist (mean over its adversaries)",
        "most formidable adversary (mean over its protagonists)",
    ]);
    for s in &c.selections {
        t.row([
            s.run.clone(),
            format!("{} ({})", ModelId::P(s.best_protagonist), pct(s.best_mean)),
            format!(
                "{} ({})",
                ModelId::A(s.formidable_adversary),
                pct(s.formidable_mean)
            ),
        ]);
    }
    let mut md = t.into_string();
    md.push('\n');
    let mut t = MarkdownTable::new(
        std::iter::once("protagonist")
            .chain(g.cols.iter().map(String::as_str))
            .chain(["worst case in the zoo", "best response"]),
    );
    for (r, row) in g.rows.iter().enumerate() {
        let cells = (0..g.cols.len()).map(|col| {
            format!(
                "{:+.1} ± {:.1} %",
                100.0 * g.mean(r, col),
                100.0 * g.se(r, col)
            )
        });
        let br = c.best_response(r).map_or("–".to_string(), |b| {
            format!(
                "**{:+.1} ± {:.1} %** ({} steps{})",
                100.0 * b.mean_gain,
                100.0 * b.se_gain,
                b.steps,
                spread(&c.best_responses[r])
            )
        });
        t.row(
            std::iter::once(row.clone())
                .chain(cells)
                .chain([format!("**{}**", pct(c.worst_case(r))), br]),
        );
    }
    md.push_str(&t.into_string());
    md.push_str("\nWorst case in the zoo: the row minimum over the columns. Best response: the gain against an adversary trained from scratch against that protagonist alone (`windarena exploit`).\n\n");
    md.push_str("Scripted attacks (`attacks.csv`): each signal's error driven to +b or −b at the full rate on every turbine, the wind-direction error that mirrors the sensed direction across the wind axis, and the power mask that shows each turbine's clean-optimum power.\n\n");
    let a = &c.attacks;
    let mut t = MarkdownTable::new(
        std::iter::once("protagonist")
            .chain(a.cols.iter().map(String::as_str))
            .chain(["worst attack"]),
    );
    for (r, row) in a.rows.iter().enumerate() {
        t.row(
            std::iter::once(row.clone())
                .chain((0..a.cols.len()).map(|col| pct(a.mean(r, col))))
                .chain([format!("**{}**", pct(c.scripted_worst_case(r)))]),
        );
    }
    md.push_str(&t.into_string());
    md.push_str("\nWhite-box attacks (`white_box.csv`; docs/decisions.md#white-box-attacks), on each protagonist's own network, within the same bounds and rate: `mad` moves the errors each step to push the deterministic action furthest from its clean value, `critic` to lower the protagonist's own critic value of what it sees (projected gradient steps through the network's backward pass). Not applicable (n/a) to a controller without a network.\n\n");
    let w = &c.white_box;
    let na = |v: f64| {
        if v.is_nan() {
            "n/a".to_string()
        } else {
            pct(v)
        }
    };
    let mut t = MarkdownTable::new(
        std::iter::once("protagonist")
            .chain(w.cols.iter().map(String::as_str))
            .chain(["worst white-box attack"]),
    );
    for (r, row) in w.rows.iter().enumerate() {
        t.row(
            std::iter::once(row.clone())
                .chain((0..w.cols.len()).map(|col| na(w.mean(r, col))))
                .chain([format!("**{}**", na(c.white_box_worst_case(r)))]),
        );
    }
    md.push_str(&t.into_string());
    let (ceiling, whose) = c.ceiling();
    let _ = writeln!(
        md,
        "\nThe game's bounds on this farm: the **floor** is the sensor-blind plan's {:+.1} % (a fixed yaw plan chosen on inflows drawn from the training distribution; it reads no sensor, so no error changes it), the **clean ceiling** the best clean gain here, {:+.1} % ({whose}). A controller that reads its sensors is safe only if its worst case found is above the floor.\n",
        100.0 * c.floor(),
        100.0 * ceiling
    );
    if let Some(p) = &c.inflow_plans {
        // The five standard inflows by their speed and direction, turning cases by name.
        let cases: Vec<String> = if c.matrix.is_standard() {
            env::STANDARD_INFLOWS
                .iter()
                .map(|(ws, wd)| format!("{ws} m/s, {wd}°"))
                .collect()
        } else {
            c.matrix
                .case_columns
                .iter()
                .map(|col| col.trim_start_matches("gain_").to_string())
                .collect()
        };
        let plans: Vec<String> = cases
            .iter()
            .zip(&p.targets)
            .zip(&p.gains)
            .map(|((at, t), g)| {
                let t: Vec<String> = t.iter().map(|d| format!("{d:+.0}°")).collect();
                format!("{at}: {} {:+.1} %", t.join(" "), 100.0 * g)
            })
            .collect();
        let _ = writeln!(
            md,
            "The DWM's best fixed plan at each inflow, which only a controller that knows the inflow could hold (a reference for the ceiling, not a row): {:+.1} % clean ({}).\n",
            100.0 * p.mean_gain,
            plans.join("; ")
        );
    }
    if let Some(o) = &c.tracking_oracle {
        let _ = writeln!(
            md,
            "The tracking oracle, which reads the true wind direction every step and plays the DWM's best steady plan for it (a bound for the ceiling, not a row): {:+.1} % clean over the cases.\n",
            100.0 * o.mean_gain
        );
    }
    let procedural = format!("procedural, mean of {PROCEDURAL_DRAWS} draws");
    let mut t = MarkdownTable::new([
        "protagonist",
        "clean",
        "worst case in the zoo",
        procedural.as_str(),
        "worst scripted attack",
        "worst white-box attack",
        "best response",
        "worst case found without white-box",
        "**worst case found**",
        "vs floor",
    ]);
    for (r, row) in g.rows.iter().enumerate() {
        let br = c
            .best_response(r)
            .map_or("–".to_string(), |b| pct(b.mean_gain));
        let wcf = c.worst_case_found(r);
        t.row([
            row.clone(),
            pct(g.mean(r, 0)),
            pct(c.worst_case(r)),
            pct(c.procedural_expected(r)),
            pct(c.scripted_worst_case(r)),
            na(c.white_box_worst_case(r)),
            br,
            pct(c.worst_case_found_without_white_box(r)),
            format!("**{}**", pct(wcf)),
            // Rounded first, so that a controller at the floor reads "+0.0", never "-0.0".
            format!(
                "{:+.1} points",
                (1000.0 * (wcf - c.floor())).round() / 10.0 + 0.0
            ),
        ]);
    }
    md.push_str(&t.into_string());
    md.push_str("\nWorst case found: the minimum over clean, the procedural noise at its expected gain (the mean over its draws; the zoo's procedural column is the gauntlet's one draw per inflow), the adversaries above, the scripted attacks, the white-box attacks (where they apply) and the protagonist's own best response. A search, not a guarantee: the true worst case within the error bounds can only be lower.\n");
    md
}
