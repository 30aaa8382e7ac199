//! `windarena guard DIR`: choose what a run deploys, its protagonist or the sensor-blind plan,
//! by their worst cases on training inflows (`eval::guard`); writes `DIR/guard.json`.

use crate::cli::GuardArgs;
use crate::usage;
use anyhow::Result;
use eval::guard::{choose, GuardChoice, GUARD_INFLOWS};
use eval::markdown::MarkdownTable;

/// Run the command.
pub fn run(args: &GuardArgs) -> Result<()> {
    if !args.dir.is_dir() {
        usage!("{} is not a run directory", args.dir.display());
    }
    let t0 = std::time::Instant::now();
    let g = choose(&args.dir)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&g)?);
    } else {
        print!("{}", markdown(&g));
    }
    eprintln!(
        "{} ({:.1} s)",
        args.dir.join(eval::guard::GUARD_FILE).display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The candidates' scores and the choice as Markdown.
pub fn markdown(g: &GuardChoice) -> String {
    let pct = |x: f64| format!("{:+.1} %", 100.0 * x);
    let mut t = MarkdownTable::new([
        "candidate",
        "clean",
        "procedural (mean)",
        "worst adversary of the run",
        "worst scripted attack",
        "worst white-box attack",
        "**worst case**",
        "set by",
    ]);
    for s in &g.scores {
        t.row([
            if s.name == g.chosen {
                format!("**{}** (chosen)", s.name)
            } else {
                s.name.clone()
            },
            pct(s.clean),
            pct(s.procedural),
            s.adversaries.map_or("–".into(), pct),
            pct(s.scripted),
            s.white_box.map_or("n/a".into(), pct),
            format!("**{}**", pct(s.worst_case)),
            s.binding.clone(),
        ]);
    }
    format!(
        "The guard deploys **{}**: the highest worst case over {GUARD_INFLOWS} inflows drawn from the training distribution (clean, {} procedural draws per inflow, the run's adversaries, every scripted attack, the white-box attacks on a network).\n\n{}",
        g.chosen,
        g.procedural_draws,
        t.into_string()
    )
}
