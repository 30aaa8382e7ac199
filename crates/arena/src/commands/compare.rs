//! `windarena compare DIR…`: the cross-method comparison (the paper's Figure 5 and headline).

use crate::cli::CompareArgs;
use crate::train::compare::{compare, Comparison};
use crate::usage;
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::Path;

/// Run the command.
pub fn run(args: &CompareArgs) -> Result<()> {
    for d in &args.dirs {
        if !d.is_dir() {
            usage!("{} is not a run directory", d.display());
        }
    }
    let out = args.out.clone().unwrap_or_else(|| {
        args.dirs[0]
            .parent()
            .unwrap_or_else(|| Path::new("."))
            .join("comparison")
    });
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let c = compare(&args.dirs)?;
    write_outputs(&c, &out)?;
    if args.json {
        let rows: Vec<_> = (0..c.matrix.rows.len())
            .map(|r| serde_json::json!({"protagonist": c.matrix.rows[r], "worst_case": c.worst_case(r), "best_response": c.best_response[r].as_ref().map(|b| b.mean_gain)}))
            .collect();
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        print!("{}", markdown(&c));
    }
    Ok(())
}

/// Write comparison.csv (long form), comparison.png (heatmap), comparison.md and the two
/// behaviour figures into `out`.
pub fn write_outputs(c: &Comparison, out: &Path) -> Result<()> {
    std::fs::write(out.join("comparison.csv"), c.matrix.to_csv())?;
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
    if c.best_response.iter().any(Option::is_some) {
        cols.push("own best response".into());
        for r in 0..nr {
            let b = c.best_response[r].as_ref();
            mean[r].push(b.map_or(f64::NAN, |b| b.mean_gain));
            se[r].push(b.map_or(f64::NAN, |b| b.se_gain));
        }
    }
    crate::figures::heatmap::draw_heatmap(
        &g.rows,
        &cols,
        &mean,
        &se,
        "Cross-method comparison: power gain, mean ± SE over 5 inflows",
        &out.join("comparison.png"),
    )?;
    write_best_response_csv(c, out)?;
    std::fs::write(out.join("comparison.md"), markdown(c))?;
    crate::train::compare::draw_behaviour(c, out)?;
    Ok(())
}

/// `best_response.csv`: per protagonist of the comparison its worst case in the zoo beside its
/// gain against its own best-response adversary (empty where none is stored).
pub fn write_best_response_csv(c: &Comparison, out: &Path) -> Result<()> {
    let mut s = String::from(
        "protagonist,zoo_worst_case,best_response_gain,best_response_se,best_response_steps\n",
    );
    for (r, row) in c.matrix.rows.iter().enumerate() {
        match &c.best_response[r] {
            Some(b) => writeln!(
                s,
                "{row},{},{},{},{}",
                c.worst_case(r),
                b.mean_gain,
                b.se_gain,
                b.steps
            )?,
            None => writeln!(s, "{row},{},,,", c.worst_case(r))?,
        }
    }
    std::fs::write(out.join("best_response.csv"), s)?;
    Ok(())
}

/// The selections, the matrix and the worst cases as Markdown.
pub fn markdown(c: &Comparison) -> String {
    let g = &c.matrix;
    let mut md = String::from("| run | best protagonist (mean over its adversaries) | most formidable adversary (mean over its protagonists) |\n|---|---|---|\n");
    for s in &c.selections {
        let _ = writeln!(
            md,
            "| {} | P{} ({:+.1} %) | A{} ({:+.1} %) |",
            s.run,
            s.best_protagonist,
            100.0 * s.best_mean,
            s.formidable_adversary,
            100.0 * s.formidable_mean
        );
    }
    md.push_str("\n| protagonist |");
    for col in &g.cols {
        let _ = write!(md, " {col} |");
    }
    md.push_str(" worst case in the zoo | best response |\n|---|");
    md.push_str(&"---|".repeat(g.cols.len() + 2));
    md.push('\n');
    for (r, row) in g.rows.iter().enumerate() {
        let _ = write!(md, "| {row} |");
        for col in 0..g.cols.len() {
            let _ = write!(
                md,
                " {:+.1} ± {:.1} % |",
                100.0 * g.mean(r, col),
                100.0 * g.se(r, col)
            );
        }
        let _ = write!(md, " **{:+.1} %** |", 100.0 * c.worst_case(r));
        let _ = match &c.best_response[r] {
            Some(b) => writeln!(
                md,
                " **{:+.1} ± {:.1} %** ({} steps) |",
                100.0 * b.mean_gain,
                100.0 * b.se_gain,
                b.steps
            ),
            None => writeln!(md, " – |"),
        };
    }
    md.push_str("\nWorst case in the zoo: the row minimum over the columns. Best response: the gain against an adversary trained from scratch against that protagonist alone (`windarena exploit`); its true worst case within the error bounds is at most the lower of the two.\n");
    md
}
