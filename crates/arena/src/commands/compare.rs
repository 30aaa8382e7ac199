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
            .map(|r| serde_json::json!({"protagonist": c.matrix.rows[r], "worst_case": c.worst_case(r)}))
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
    c.matrix.draw(
        "Cross-method comparison: power gain, mean ± SE over 5 inflows",
        &out.join("comparison.png"),
    )?;
    std::fs::write(out.join("comparison.md"), markdown(c))?;
    crate::train::compare::draw_behaviour(c, out)?;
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
    md.push_str(" worst case |\n|---|");
    md.push_str(&"---|".repeat(g.cols.len() + 1));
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
        let _ = writeln!(md, " **{:+.1} %** |", 100.0 * c.worst_case(r));
    }
    md
}
