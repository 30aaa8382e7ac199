//! The report of trained runs: each run's gauntlet (CSV and Figure 3), the per-generation
//! summary (Figure 4, `summary.csv`), the best responses it needs and the cross-method
//! comparison (Figure 5, Figure 6), with their Markdown; `windarena report` writes it for a
//! run or a folder of runs, `paper` for each replicate.

use anyhow::{Context, Result};
use eval::compare::{compare_gauntlets, Comparison};
use eval::csv_table::CsvTable;
use eval::exploit;
use eval::gauntlet::{run_gauntlet, Gauntlet};
use eval::markdown::MarkdownTable;
use eval::run_dir::{model_stem, ModelId};
use eval::Method;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What [`report_runs`] evaluated.
pub struct Report {
    /// The gauntlet tables and the comparison as Markdown.
    pub markdown: String,
    /// Each run's gauntlet.
    pub gauntlets: Vec<(PathBuf, Gauntlet)>,
    /// The cross-method comparison, with the best responses stored or trained.
    pub comparison: Comparison,
}

/// The run directories `dir` stands for: itself if it is one (it has `models/`), otherwise
/// the run directories in it (as `paper` writes them), methods in `paper`'s order (so each
/// keeps its colour in the figures), then by name; empty if there are none.
pub fn runs_in(dir: &Path) -> Result<Vec<PathBuf>> {
    let is_run = |d: &Path| d.join("models").is_dir();
    if is_run(dir) {
        return Ok(vec![dir.to_path_buf()]);
    }
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| is_run(p))
        .collect();
    v.sort_by_key(|d| (method_rank(d), d.clone()));
    Ok(v)
}

/// Position of a run's method (from its manifest) in [`Method::ALL`]; unknown runs last.
fn method_rank(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("manifest.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|m| serde_json::from_value::<Method>(m["config"]["method"].clone()).ok())
        .and_then(|m| Method::ALL.iter().position(|&k| k == m))
        .unwrap_or(Method::ALL.len())
}

/// Evaluate `runs` (directory, training wall time if known) and write their figures under
/// `out`. With `exploit` = Some(budget of N > 0 steps), that many best-response adversaries
/// (one per replicate) are trained (or reused) against every protagonist of the comparison
/// before it is written; otherwise only stored best responses are shown.
pub fn report_runs(
    out: &Path,
    runs: &[(PathBuf, Option<f64>)],
    exploit: Option<exploit::ExploitBudget>,
) -> Result<Report> {
    let name = |d: &Path| eval::compare::row_name(d);
    let mut gauntlets: Vec<(PathBuf, Gauntlet)> = vec![];
    let over = match runs.first() {
        Some((d, _)) if eval::run_farm(d)?.turning() => {
            "the 25 cases of the held-out turning set (docs/decisions.md#evaluation-in-a-turning-wind)"
        }
        _ => "the five standard inflows",
    };
    let mut md = format!("## Co-training and gauntlets\n\nPower gain G = mean(P_agent)/mean(P_base) − 1 over 200 agent steps, mean ± SE over {over}; worst case = the row's minimum over procedural noise and the adversaries.\n\n");
    for (dir, wall) in runs {
        eprintln!("gauntlet of {}", dir.display());
        let g = run_gauntlet(dir)?;
        std::fs::write(dir.join("gauntlet.csv"), g.to_csv())?;
        g.draw(
            &format!(
                "Gauntlet, {}: power gain, mean ± SE over {}",
                name(dir),
                g.cases_label()
            ),
            &dir.join("gauntlet.png"),
        )?;
        match wall {
            Some(w) => writeln!(md, "### {} (trained in {w:.0} s)\n", name(dir))?,
            None => writeln!(md, "### {}\n", name(dir))?,
        }
        let mut t = MarkdownTable::new(
            std::iter::once("protagonist")
                .chain(g.cols.iter().map(String::as_str))
                .chain(["worst case"]),
        );
        for (r, row) in g.rows.iter().enumerate() {
            // The worst case over the environments other than the first (clean).
            let worst = (1..g.cols.len()).fold(f64::INFINITY, |w, c| w.min(g.mean(r, c)));
            t.row(
                std::iter::once(row.clone())
                    .chain((0..g.cols.len()).map(|c| {
                        format!("{:+.1} ± {:.1} %", 100.0 * g.mean(r, c), 100.0 * g.se(r, c))
                    }))
                    .chain([format!("{:+.1} %", 100.0 * worst)]),
            );
        }
        md.push_str(&t.into_string());
        writeln!(md)?;
        md.push_str(&train::meta_game::report_markdown(dir, &g)?);
        gauntlets.push((dir.clone(), g));
    }
    let named: Vec<(String, &Gauntlet)> = gauntlets.iter().map(|(d, g)| (name(d), g)).collect();
    eval::summary::draw_summary(&named, &out.join("summary.png"))?;
    // The figure's data: method, generation, then the six panels' values.
    let mut csv = CsvTable::new();
    csv.fields(["method", "generation"])
        .fields(eval::summary::PANEL_COLUMNS)
        .end_row();
    for (name, g) in &named {
        let s = eval::summary::series(g);
        for n in 0..s[0].len() {
            csv.field(name)
                .field(n)
                .fields(s.iter().map(|panel| panel[n]));
            csv.end_row();
        }
    }
    std::fs::write(out.join("summary.csv"), csv.into_string())?;
    writeln!(md, "Figure 4 (`summary.png`, data in `summary.csv`): the six per-generation panels, one line per run.\n")?;
    eprintln!("comparison of {} runs", gauntlets.len());
    let cmp_dir = out.join("comparison");
    std::fs::create_dir_all(&cmp_dir)?;
    let mut comparison = compare_gauntlets(&gauntlets, Some(&cmp_dir))?;
    if let Some(b) = exploit.filter(|b| b.steps > 0 && b.replicates > 0) {
        best_responses(&mut comparison, b.steps, b.replicates)?;
    }
    crate::comparison::write_outputs(&comparison, &cmp_dir)?;
    writeln!(md, "## Cross-method comparison\n")?;
    writeln!(md, "Each run's best protagonist (highest mean gain over its own adversaries) and most formidable adversary (lowest mean gain over its own protagonists), with the procedurally trained P0, the PyWake expert and the sensor-blind plan, against them, clean, procedural and every scripted attack; worst case in the zoo = row minimum, worst case found = the lowest of clean, the procedural noise's mean over {} draws, the adversaries, the worst scripted attack and the own best response (`comparison/`).\n", eval::compare::PROCEDURAL_DRAWS)?;
    md.push_str(&crate::comparison::markdown(&comparison));
    writeln!(md, "\nThe paper's headline (worst case): Arms Race +7.9 %, procedural −39 %; compare with it only at the full budget. Figure 6 (`comparison/behaviour_procedural.png`, `comparison/behaviour_robust.png`): P0 and the most robust protagonist under the most formidable adversary.")?;
    Ok(Report {
        markdown: md,
        gauntlets,
        comparison,
    })
}

/// Train (or reuse) the best responses of the comparison's protagonists, `steps` each, seeded
/// by each run's seed, side by side (each is one PPO learner; all are started at once, and as
/// many train at a time as the pool has threads, `eval::exploit`; every result is the same as
/// trained alone). A protagonist whose weights, index
/// and seed equal one already listed (the P0 that Arms Race, SSP and the Nash zoo share) gets
/// a copy of that result instead of a second training.
pub fn best_responses(c: &mut Comparison, steps: u64, replicates: usize) -> Result<()> {
    let targets = c.exploit_targets();
    // (what the protagonist is, its name, seed) of each target, and the first target with
    // the same key.
    let mut keys = vec![];
    for (_, dir, target) in &targets {
        let seed = eval::run_config(dir)?.seed;
        let what = match target {
            exploit::Target::Net(n) => eval::run_dir::file_hash(
                &model_stem(dir, ModelId::P(*n)).with_extension("safetensors"),
            )?,
            other => format!("{other:?}"),
        };
        keys.push((what, target.name(), seed));
    }
    let owner: Vec<usize> = keys
        .iter()
        .map(|k| keys.iter().position(|o| o == k).unwrap_or(0))
        .collect();
    // Every replicate of every distinct target at once (they share the cores).
    let trained: Vec<(usize, Result<exploit::BestResponses>)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..targets.len())
            .filter(|&t| owner[t] == t)
            .map(|t| {
                let (row, dir, target) = &targets[t];
                eprintln!(
                    "best responses to {} ({} of {}): {}",
                    c.matrix.rows[*row],
                    target.name(),
                    dir.display(),
                    exploit::replicates_for(target, replicates)
                );
                let seed = keys[t].2;
                let h = s.spawn(move || {
                    exploit::best_responses_to(dir, target, steps, seed, replicates)
                });
                (t, h)
            })
            .collect();
        handles
            .into_iter()
            .map(|(t, h)| {
                let r = h
                    .join()
                    .unwrap_or_else(|_| Err(anyhow::anyhow!("a best-response thread panicked")));
                (t, r)
            })
            .collect()
    });
    for (t, r) in trained {
        c.best_responses[targets[t].0] = r?;
    }
    let mut dirs: Vec<&PathBuf> = vec![];
    for (t, (row, dir, target)) in targets.iter().enumerate() {
        let (o_row, src, _) = &targets[owner[t]];
        if owner[t] != t {
            if src != dir {
                std::fs::create_dir_all(dir.join("exploit"))?;
                for k in 0..exploit::replicates_for(target, replicates) {
                    let name = exploit::replicate_name(&target.name(), k);
                    for f in [
                        format!("BR-{name}.json"),
                        format!("BR-{name}.safetensors"),
                        format!("{name}.json"),
                    ] {
                        std::fs::copy(src.join("exploit").join(&f), dir.join("exploit").join(&f))?;
                    }
                }
            }
            c.best_responses[*row] = c.best_responses[*o_row].clone();
        }
        if !dirs.contains(&dir) {
            dirs.push(dir);
        }
    }
    for dir in dirs {
        exploit::write_table(dir)?;
    }
    Ok(())
}

/// Figure 4 over the seeds: per run (named by its directory, as the comparison's rows are:
/// the method, `+sa-ppo` or `+gru` for its variants; the same runs in the same order in every
/// replicate) and generation the mean of each panel over the replicates with its 95 %
/// t-interval (`summary.png`), data in `summary.csv`.
pub fn write_summary_over_seeds(reports: &[Report], out: &Path) -> Result<()> {
    use eval::summary::{series_over_seeds, style};
    use figures::summary::draw_summary_intervals;
    let mut csv = CsvTable::new();
    csv.fields(["method", "generation", "seeds"]);
    for p in eval::summary::PANEL_COLUMNS {
        csv.fields([
            format!("{p}_mean"),
            format!("{p}_ci_lo"),
            format!("{p}_ci_hi"),
        ]);
    }
    csv.end_row();
    let names = |r: &Report| -> Vec<String> {
        r.gauntlets
            .iter()
            .map(|(dir, _)| eval::compare::row_name(dir))
            .collect()
    };
    let runs = reports.first().map(names).unwrap_or_default();
    if let Some(r) = reports.iter().find(|r| names(r) != runs) {
        anyhow::bail!(
            "the replicates hold other runs: {} and {}",
            runs.join(", "),
            names(r).join(", ")
        );
    }
    let mut data = vec![];
    for (m, name) in runs.iter().enumerate() {
        let gs: Vec<_> = reports.iter().map(|r| &r.gauntlets[m].1).collect();
        let s = series_over_seeds(&gs);
        for n in 0..s[0].len() {
            csv.field(name).field(n).field(gs.len());
            for panel in &s {
                let i = panel[n];
                csv.fields([i.mean, i.lo, i.hi]);
            }
            csv.end_row();
        }
        data.push((
            name.clone(),
            style(name),
            s.map(|p| p.into_iter().map(Into::into).collect()),
        ));
    }
    std::fs::write(out.join("summary.csv"), csv.into_string())?;
    draw_summary_intervals(
        &data,
        &format!(
            "Power gain G by generation: mean over {} seeds with 95 % t-interval (each seed: mean over five inflows)",
            reports.len()
        ),
        &out.join("summary.png"),
    )
}
