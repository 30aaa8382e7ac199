//! `windarena report DIR`: the figures and `report.md` of trained runs — each run's gauntlet
//! (CSV and Figure 3), the per-generation summary (Figure 4, `summary.csv`) and, with
//! adversaries present, the cross-method comparison (Figure 5, Figure 6), as
//! `report::runs::report_runs` makes them (`paper` uses the same code after training).

use crate::cli::ReportArgs;
use crate::usage;
use anyhow::{Context, Result};
use eval::exploit;
use report::runs::{report_runs, runs_in};

/// Run the command: DIR is one run directory or a folder of them (as `paper` writes).
pub fn run(args: &ReportArgs) -> Result<()> {
    let dir = &args.dir;
    if !dir.is_dir() {
        usage!("{} is not a directory", dir.display());
    }
    let runs: Vec<_> = runs_in(dir)?.into_iter().map(|d| (d, None)).collect();
    if runs.is_empty() {
        usage!(
            "{} holds no run directories (folders with models/ from `windarena train`)",
            dir.display()
        );
    }
    if args.exploit_steps == Some(0) || args.exploit_replicates == 0 {
        usage!("--exploit-steps and --exploit-replicates must be at least 1 (leave --exploit-steps out to train no best response)");
    }
    let budget = args.exploit_steps.map(|steps| exploit::ExploitBudget {
        steps,
        replicates: args.exploit_replicates,
    });
    let md = report_runs(dir, &runs, budget)?.markdown;
    let path = dir.join("report.md");
    std::fs::write(&path, format!("# windarena report\n\n{md}"))
        .with_context(|| format!("cannot write {}", path.display()))?;
    eprintln!("{}", path.display());
    Ok(())
}
