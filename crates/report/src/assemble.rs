//! The headline table over seeds from comparisons run anywhere, one seed each (a replicate of
//! `paper`, a `compare` of a `train --seed S` run), from the small `comparison/headline.json`
//! each wrote, without their models: the same `replicates.csv`, intervals, significance,
//! convergence, `headline.png`, `pareto.png` and `summary.md` as `paper --seeds K` writes for
//! its own replicates ([`assemble`]). Merge files join the rows of comparisons of the same
//! seeds run separately (other methods, say) to their seeds, so that one table holds every
//! controller ([`HeadlineFile::merge`]).

use crate::headline::HeadlineFile;
use crate::replicates::Replicates;
use anyhow::{Context, Result};
use eval::usage;
use std::path::{Path, PathBuf};

/// Assemble `sources` (headline files or folders holding one), with the rows of `merge`
/// joined to their seeds, into `out`: the headline files and `summary.md`, whose path it
/// returns. Bad input (an unreadable source, a merge file without its one seed, other rows
/// in one source) is an `eval::error::UsageError`, found before anything is written.
pub fn assemble(sources: &[PathBuf], merge: &[PathBuf], out: &Path) -> Result<PathBuf> {
    let files = read_all(sources, merge)?;
    let k = files.len();
    let reps = Replicates::from_files(files);
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    reps.write(out)?;
    let listed = |paths: &[PathBuf]| -> String {
        let names: Vec<String> = paths.iter().map(|s| format!("`{}`", s.display())).collect();
        names.join(", ")
    };
    let merged = if merge.is_empty() {
        String::new()
    } else {
        format!(", with the rows of {} joined to their seeds", listed(merge))
    };
    let md = format!(
        "# windarena assemble\n\nFrom {} ({}{merged}).\n\n{}",
        if k == 1 {
            "one comparison".to_string()
        } else {
            format!("{k} comparisons, one per seed")
        },
        listed(sources),
        reps.markdown()
    );
    let path = out.join("summary.md");
    std::fs::write(&path, md).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

/// Every source's headline file with the `merge` files' rows joined to their seeds, checked
/// before anything is written: each readable, each merge file's seed that of exactly one
/// source and its shared controllers the same, and the same roles in the same order in all
/// of them (the rows a table over seeds pairs).
pub fn read_all(sources: &[PathBuf], merge: &[PathBuf]) -> Result<Vec<HeadlineFile>> {
    let read = |s: &Path| -> Result<HeadlineFile> {
        let f = match HeadlineFile::read(s) {
            Ok(f) => f,
            Err(e) => usage!("{e:#}"),
        };
        if f.rows.is_empty() {
            usage!("{}: the headline file has no rows", s.display());
        }
        Ok(f)
    };
    let mut read_sources = vec![];
    for s in sources {
        read_sources.push(read(s)?);
    }
    for m in merge {
        let extra = read(m)?;
        let n = read_sources.iter().filter(|f| f.seed == extra.seed).count();
        if n != 1 {
            usage!(
                "{}: its seed {} is that of {n} sources, where its rows need exactly one to join",
                m.display(),
                extra.seed
            );
        }
        let target = read_sources
            .iter_mut()
            .find(|f| f.seed == extra.seed)
            .expect("counted above");
        if let Err(e) = target.merge(extra) {
            usage!("{}: {e}", m.display());
        }
    }
    let mut files: Vec<HeadlineFile> = vec![];
    for (s, f) in sources.iter().zip(read_sources) {
        if let Some(first) = files.first() {
            let roles = |h: &HeadlineFile| -> Vec<String> {
                h.rows.iter().map(|r| r.role.clone()).collect()
            };
            if roles(first) != roles(&f) {
                usage!(
                    "{}: its rows ({}) are not those of {} ({}); a table over seeds needs the same controllers in each",
                    s.display(),
                    roles(&f).join(", "),
                    sources[0].display(),
                    roles(first).join(", ")
                );
            }
        }
        files.push(f);
    }
    Ok(files)
}
