//! `windarena compare DIR…`: the cross-method comparison (the paper's Figure 5 and headline).

use crate::cli::CompareArgs;
use crate::usage;
use anyhow::{Context, Result};
use eval::compare::compare;
use report::comparison::{markdown, write_outputs};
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
    let c = compare(&args.dirs, Some(&out))?;
    write_outputs(&c, &out)?;
    if args.json {
        let rows: Vec<_> = (0..c.matrix.rows.len())
            .map(|r| serde_json::json!({"protagonist": c.matrix.rows[r], "clean": c.matrix.mean(r, 0), "worst_case": c.worst_case(r), "procedural_expected": c.procedural_expected(r), "scripted_worst_case": c.scripted_worst_case(r), "white_box_worst_case": c.white_box_worst_case(r), "best_response": c.best_response(r).map(|b| b.mean_gain), "best_response_replicates": c.best_responses[r].len(), "worst_case_found_without_white_box": c.worst_case_found_without_white_box(r), "worst_case_found": c.worst_case_found(r)}))
            .collect();
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        print!("{}", markdown(&c));
    }
    Ok(())
}
