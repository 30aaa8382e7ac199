//! `windarena gauntlet DIR`: the evaluation matrix of a run, written to `DIR/gauntlet.csv`.

use crate::cli::GauntletArgs;
use crate::usage;
use anyhow::{Context, Result};
use eval::gauntlet::run_gauntlet;

/// Run the command.
pub fn run(args: &GauntletArgs) -> Result<()> {
    if !args.dir.is_dir() {
        usage!("{} is not a run directory", args.dir.display());
    }
    let t0 = std::time::Instant::now();
    let g = run_gauntlet(&args.dir)?;
    let path = args.dir.join("gauntlet.csv");
    std::fs::write(&path, g.to_csv())
        .with_context(|| format!("cannot write {}", path.display()))?;
    let name = args.dir.file_name().unwrap_or_default().to_string_lossy();
    g.draw(
        &format!(
            "Gauntlet of {name}: power gain, mean ± SE over {}",
            g.cases_label()
        ),
        &args.dir.join("gauntlet.png"),
    )?;
    if args.json {
        let cells: Vec<_> = (0..g.rows.len())
            .flat_map(|r| (0..g.cols.len()).map(move |c| (r, c)))
            .map(|(r, c)| serde_json::json!({"protagonist": g.rows[r], "environment": g.cols[c], "mean": g.mean(r, c), "se": g.se(r, c)}))
            .collect();
        println!("{}", serde_json::to_string_pretty(&cells)?);
    } else {
        print!("{:>12}", "");
        for c in &g.cols {
            print!(" {c:>16}");
        }
        println!();
        for (r, row) in g.rows.iter().enumerate() {
            print!("{row:>12}");
            for c in 0..g.cols.len() {
                print!(
                    " {:>+7.2}% ±{:>5.2}",
                    100.0 * g.mean(r, c),
                    100.0 * g.se(r, c)
                );
            }
            println!();
        }
    }
    eprintln!("{} ({:.1} s)", path.display(), t0.elapsed().as_secs_f64());
    Ok(())
}
