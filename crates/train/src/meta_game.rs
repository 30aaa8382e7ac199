//! The meta-game of the Nash-weighted zoo ([`super::Method::Nash`], PSRO-style).
//!
//! Before protagonist P_n (n ≥ 1) trains, the run's protagonists P_0 … P_{n−1} (rows, they
//! maximise) play its environments {procedural, A_0 … A_{n−1}} (columns, they minimise); the
//! payoff is the gauntlet cell, the protagonist's mean power gain over the five standard
//! inflows ([`super::gauntlet`], the same farm, episodes and seeds, so a meta-game cell equals
//! the run's gauntlet cell bit for bit). The game is solved exactly ([`super::nash`]) and P_n
//! trains against the environments drawn per episode by the column player's Nash mixture.
//!
//! Files in the run directory:
//! - `meta/cells.csv`: every cell evaluated so far with the five per-inflow gains, keyed by the
//!   players' names and a hash of each model's files, so no cell is computed twice (a model
//!   trained again after a deletion gets a new hash and its cells are evaluated again);
//! - `meta/P{n}.json`: the meta-game solved to train P_n: rows, columns, payoff matrix, both
//!   mixtures, value and exploitability of the solution;
//! - `meta/mixtures.csv`: every generation's mixtures in long form
//!   (`protagonist,side,player,weight,value`).

use anyhow::{Context, Result};
use eval::csv_table::CsvTable;
use eval::frozen::load;
use eval::gauntlet::{case_columns, evaluate_cells, evaluation_cases, Agent, Gauntlet, Opponent};
use eval::markdown::MarkdownTable;
use eval::nash::{solve, Equilibrium};
use eval::run_dir::write_atomic;
use eval::run_dir::{model_stem, ModelId, RunFarm};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The meta-game solved before training protagonist P_n, as written to `meta/P{n}.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MetaGame {
    /// n: the protagonist trained against this game's environment mixture.
    pub generation: usize,
    /// Rows: P_0 … P_{n−1}.
    pub protagonists: Vec<String>,
    /// Columns: procedural, A_0 … A_{n−1}.
    pub environments: Vec<String>,
    /// Mean power gain of each row against each column (fractions).
    pub payoff: Vec<Vec<f64>>,
    /// The protagonists' Nash mixture (rows).
    pub protagonist_mixture: Vec<f64>,
    /// The environments' Nash mixture (columns): P_n's per-episode draw.
    pub environment_mixture: Vec<f64>,
    /// The game's value at the equilibrium.
    pub value: f64,
    /// max_i (A y)_i − min_j (xᵀ A)_j of the returned mixtures (0 up to rounding).
    pub exploitability: f64,
}

/// Key of a cached cell: (protagonist, its hash, environment, its hash).
type CellKey = (String, String, String, String);

/// The content hash of a model's sidecar and tensor files together; "-" for the procedural
/// environment.
fn fingerprint(stem: &Path) -> Result<String> {
    let files = ["json", "safetensors"].map(|ext| {
        let path = stem.with_extension(ext);
        std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))
    });
    let [a, b] = files;
    let (a, b) = (a?, b?);
    Ok(rl::files::content_hash([&a[..], &b[..]]))
}

fn cells_path(dir: &Path) -> PathBuf {
    dir.join("meta").join("cells.csv")
}

/// The cache's header for `n` evaluation cases: the cell's key, then `gain_0` … `gain_{n−1}`.
fn cells_header(n: usize) -> Vec<String> {
    [
        "protagonist",
        "protagonist_hash",
        "environment",
        "environment_hash",
    ]
    .map(String::from)
    .into_iter()
    .chain((0..n).map(|k| format!("gain_{k}")))
    .collect()
}

/// The cached cells of `n` per-case gains; a missing file is an empty cache, an unreadable
/// line (or one of another number of cases) is skipped with a warning (the cell is evaluated
/// again: cells are deterministic).
fn read_cells(dir: &Path, n: usize) -> BTreeMap<CellKey, Vec<f64>> {
    let mut cells = BTreeMap::new();
    let Ok(text) = std::fs::read_to_string(cells_path(dir)) else {
        return cells;
    };
    for (i, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let gains: Option<Vec<f64>> = (f.len() == 4 + n)
            .then(|| f[4..].iter().map(|v| v.parse().ok()).collect())
            .flatten();
        match gains {
            Some(g) => {
                let key = (f[0].into(), f[1].into(), f[2].into(), f[3].into());
                cells.insert(key, g);
            }
            None => eprintln!(
                "warning: {} line {}: not a cell of {n} cases, ignored",
                cells_path(dir).display(),
                i + 1
            ),
        }
    }
    cells
}

/// Write the cache of `n`-case cells atomically (a kill mid-write leaves the old file).
fn write_cells(dir: &Path, n: usize, cells: &BTreeMap<CellKey, Vec<f64>>) -> Result<()> {
    let mut t = CsvTable::new();
    t.fields(cells_header(n)).end_row();
    for ((p, ph, e, eh), g) in cells {
        t.fields([p, ph, e, eh]).fields(g).end_row();
    }
    write_atomic(&cells_path(dir), t.into_string())
}

/// The gauntlet restricted to P_0 … P_{n−1} × {procedural, A_0 … A_{n−1}} of the run in
/// `dir` on its `farm`, each cell from the cache or evaluated (and then cached).
pub fn meta_gauntlet(dir: &Path, farm: &RunFarm, n: usize) -> Result<Gauntlet> {
    anyhow::ensure!(n >= 1, "the meta-game needs at least one generation");
    std::fs::create_dir_all(dir.join("meta"))
        .with_context(|| format!("cannot create {}", dir.join("meta").display()))?;
    let mut agents = vec![];
    let mut opponents = vec![("procedural".to_string(), Opponent::Procedural)];
    let mut hashes = (vec![], vec!["-".to_string()]);
    for k in 0..n {
        let (p, a) = (
            model_stem(dir, ModelId::P(k)),
            model_stem(dir, ModelId::A(k)),
        );
        agents.push((format!("P{k}"), Agent::Net(Box::new(load(&p)?))));
        hashes.0.push(fingerprint(&p)?);
        opponents.push((format!("A{k}"), Opponent::Adversary(Box::new(load(&a)?))));
        hashes.1.push(fingerprint(&a)?);
    }
    let key = |r: usize, c: usize| -> CellKey {
        (
            agents[r].0.clone(),
            hashes.0[r].clone(),
            opponents[c].0.clone(),
            hashes.1[c].clone(),
        )
    };
    let n_cases = evaluation_cases(farm).len();
    let mut cache = read_cells(dir, n_cases);
    let missing: Vec<(usize, usize)> = (0..agents.len())
        .flat_map(|r| (0..opponents.len()).map(move |c| (r, c)))
        .filter(|&(r, c)| !cache.contains_key(&key(r, c)))
        .collect();
    if !missing.is_empty() {
        eval::progress::log(format!(
            "  nash meta-game for P{n}: evaluating {} new cells ({} cached)",
            missing.len(),
            agents.len() * opponents.len() - missing.len()
        ));
        let gains = evaluate_cells(farm, &agents, &opponents, &missing)?;
        for (&(r, c), g) in missing.iter().zip(gains) {
            cache.insert(key(r, c), g);
        }
        write_cells(dir, n_cases, &cache)?;
    }
    Ok(Gauntlet {
        rows: agents.iter().map(|a| a.0.clone()).collect(),
        cols: opponents.iter().map(|o| o.0.clone()).collect(),
        gains: (0..agents.len())
            .map(|r| {
                (0..opponents.len())
                    .map(|c| cache[&key(r, c)].clone())
                    .collect()
            })
            .collect(),
        case_columns: case_columns(farm),
    })
}

/// Solve the meta-game for P_n of the run in `dir` on its `farm`, record it
/// (`meta/P{n}.json`, `meta/mixtures.csv`) and return it; its `environment_mixture` is the
/// draw over [procedural, A_0 … A_{n−1}].
pub fn solve_for_generation(dir: &Path, farm: &RunFarm, n: usize) -> Result<MetaGame> {
    let g = meta_gauntlet(dir, farm, n)?;
    let payoff: Vec<Vec<f64>> = (0..g.rows.len())
        .map(|r| (0..g.cols.len()).map(|c| g.mean(r, c)).collect())
        .collect();
    let eq: Equilibrium = solve(&payoff).map_err(|e| anyhow::anyhow!("meta-game for P{n}: {e}"))?;
    let game = MetaGame {
        generation: n,
        exploitability: eq.exploitability(&payoff),
        protagonists: g.rows,
        environments: g.cols,
        payoff,
        protagonist_mixture: eq.row,
        environment_mixture: eq.col,
        value: eq.value,
    };
    write_atomic(
        &dir.join("meta").join(format!("P{n}.json")),
        &serde_json::to_string_pretty(&game)?,
    )?;
    let games = read_games(dir)?;
    let mut t = CsvTable::new();
    t.fields(["protagonist", "side", "player", "weight", "value"])
        .end_row();
    for m in &games {
        for (side, names, w) in [
            ("environment", &m.environments, &m.environment_mixture),
            ("protagonist", &m.protagonists, &m.protagonist_mixture),
        ] {
            for (name, w) in names.iter().zip(w) {
                t.field(ModelId::P(m.generation))
                    .field(side)
                    .field(name)
                    .field(w)
                    .field(m.value)
                    .end_row();
            }
        }
    }
    write_atomic(&dir.join("meta").join("mixtures.csv"), t.into_string())?;
    Ok(game)
}

/// The recorded meta-games of a run (`meta/P1.json`, `meta/P2.json`, … while they exist).
pub fn read_games(dir: &Path) -> Result<Vec<MetaGame>> {
    let mut games = vec![];
    for n in 1.. {
        let path = dir.join("meta").join(format!("P{n}.json"));
        if !path.is_file() {
            break;
        }
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        games.push(
            serde_json::from_str(&text)
                .with_context(|| format!("{} is not a meta-game record", path.display()))?,
        );
    }
    Ok(games)
}

/// One line for the training log: the environment mixture's support and the value.
pub fn describe(m: &MetaGame) -> String {
    let support: Vec<String> = m
        .environments
        .iter()
        .zip(&m.environment_mixture)
        .filter(|(_, &w)| w > 0.0)
        .map(|(e, w)| format!("{e} {:.2}", w))
        .collect();
    format!(
        "Nash mixture {} (value {:+.1} %)",
        support.join(", "),
        100.0 * m.value
    )
}

/// The Markdown table of a run's environment mixtures (one row per trained protagonist), or
/// `None` when the run recorded no meta-game.
pub fn mixtures_markdown(dir: &Path) -> Result<Option<String>> {
    let games = read_games(dir)?;
    let Some(last) = games.last() else {
        return Ok(None);
    };
    let mut md = String::from("Nash mixture of the environments each protagonist trained against (meta-game of the earlier protagonists × environments, `meta/`):\n\n");
    let mut t = MarkdownTable::new(
        std::iter::once("protagonist")
            .chain(last.environments.iter().map(String::as_str))
            .chain(["value of the meta-game"]),
    );
    for m in &games {
        let weights = (0..last.environments.len()).map(|k| {
            m.environment_mixture
                .get(k)
                .map_or(String::new(), |w| format!("{:.0} %", 100.0 * w))
        });
        t.row(
            std::iter::once(ModelId::P(m.generation).to_string())
                .chain(weights)
                .chain([format!("{:+.1} %", 100.0 * m.value)]),
        );
    }
    md.push_str(&t.into_string());
    Ok(Some(md))
}

/// The zero-sum meta-game of a whole run, solved from its gauntlet: the trained protagonists
/// P_0 … (rows) against procedural noise and the run's adversaries A_0 … (columns). Its value
/// is what the run's protagonists guarantee as a mixture against any mixture of those
/// environments, a population-level summary for any method. `None` without an adversary.
pub fn population_game(g: &Gauntlet) -> Result<Option<MetaGame>> {
    let rows: Vec<usize> = (0..g.rows.len())
        .filter(|&r| ModelId::is_protagonist(&g.rows[r]))
        .collect();
    let cols: Vec<usize> = (0..g.cols.len())
        .filter(|&c| g.cols[c] == "procedural" || ModelId::is_adversary(&g.cols[c]))
        .collect();
    if rows.is_empty() || !cols.iter().any(|&c| ModelId::is_adversary(&g.cols[c])) {
        return Ok(None);
    }
    let payoff: Vec<Vec<f64>> = rows
        .iter()
        .map(|&r| cols.iter().map(|&c| g.mean(r, c)).collect())
        .collect();
    let eq = solve(&payoff).map_err(|e| anyhow::anyhow!("population meta-game: {e}"))?;
    Ok(Some(MetaGame {
        generation: rows.len(),
        exploitability: eq.exploitability(&payoff),
        protagonists: rows.iter().map(|&r| g.rows[r].clone()).collect(),
        environments: cols.iter().map(|&c| g.cols[c].clone()).collect(),
        payoff,
        protagonist_mixture: eq.row,
        environment_mixture: eq.col,
        value: eq.value,
    }))
}

/// The Nash part of a run's report: the mixtures the Nash zoo trained against (if it is one)
/// and the population meta-game of its gauntlet `g` (for every method). Empty when neither.
pub fn report_markdown(dir: &Path, g: &Gauntlet) -> Result<String> {
    let mut md = mixtures_markdown(dir)?.map_or_else(String::new, |t| {
        t + "
"
    });
    if let Some(m) = population_game(g)? {
        let support = |names: &[String], w: &[f64]| -> String {
            let v: Vec<String> = names
                .iter()
                .zip(w)
                .filter(|(_, &w)| w > 0.0)
                .map(|(n, w)| format!("{n} {:.0} %", 100.0 * w))
                .collect();
            v.join(", ")
        };
        writeln!(
            md,
            "Meta-game of the whole run (its protagonists × procedural and its adversaries, solved exactly): value {:+.1} %; the protagonists' Nash mixture {}; the environments' {}.\n",
            100.0 * m.value,
            support(&m.protagonists, &m.protagonist_mixture),
            support(&m.environments, &m.environment_mixture)
        )?;
    }
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cached_cells_round_trip_bit_for_bit_and_bad_lines_are_skipped() {
        let dir = std::env::temp_dir().join(format!("windarena-meta-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("meta")).unwrap();
        let mut cells = BTreeMap::new();
        let g = vec![
            0.1 + 0.2,
            -1.0 / 3.0,
            5e-324,
            -0.0,
            0.123_456_789_012_345_68,
        ];
        cells.insert(("P0".into(), "ab".into(), "A1".into(), "cd".into()), g);
        cells.insert(
            ("P1".into(), "ef".into(), "procedural".into(), "-".into()),
            vec![1.0; 5],
        );
        write_cells(&dir, 5, &cells).unwrap();
        let text = std::fs::read_to_string(cells_path(&dir)).unwrap();
        assert!(text.starts_with("protagonist,protagonist_hash,environment,environment_hash,gain_0,gain_1,gain_2,gain_3,gain_4\n"), "{text}");
        let back = read_cells(&dir, 5);
        assert_eq!(back.len(), 2);
        assert!(
            read_cells(&dir, 25).is_empty(),
            "cells of another case count are not reused"
        );
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for (k, v) in &cells {
            assert_eq!(bits(&back[k]), bits(v), "{k:?}");
        }
        let mut text = std::fs::read_to_string(cells_path(&dir)).unwrap();
        text.push_str("P2,xx,A0,yy,0.1,not-a-number,0,0,0\ntruncated,line\n");
        std::fs::write(cells_path(&dir), text).unwrap();
        assert_eq!(read_cells(&dir, 5).len(), 2, "bad lines are ignored");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_mixture_table_has_a_row_per_generation() {
        let dir = std::env::temp_dir().join(format!("windarena-mix-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("meta")).unwrap();
        assert_eq!(mixtures_markdown(&dir).unwrap(), None);
        for n in 1..3 {
            let m = MetaGame {
                generation: n,
                protagonists: (0..n).map(|k| format!("P{k}")).collect(),
                environments: std::iter::once("procedural".to_string())
                    .chain((0..n).map(|k| format!("A{k}")))
                    .collect(),
                payoff: vec![vec![0.0; n + 1]; n],
                protagonist_mixture: vec![1.0 / n as f64; n],
                environment_mixture: (0..=n).map(|k| if k == n { 1.0 } else { 0.0 }).collect(),
                value: -0.25,
                exploitability: 0.0,
            };
            std::fs::write(
                dir.join("meta").join(format!("P{n}.json")),
                serde_json::to_string(&m).unwrap(),
            )
            .unwrap();
            assert!(describe(&m).contains(&format!("A{} 1.00", n - 1)));
        }
        let md = mixtures_markdown(&dir).unwrap().unwrap();
        assert!(
            md.contains("| protagonist | procedural | A0 | A1 |"),
            "{md}"
        );
        assert!(md.contains("| P1 | 0 % | 100 % | | -25.0 % |"), "{md}");
        assert!(md.contains("| P2 | 0 % | 0 % | 100 % | -25.0 % |"), "{md}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_population_game_is_the_gauntlet_without_experts_and_clean() {
        let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        // Rows P0, P1, PyWake; columns clean, procedural, A0: P0 vs procedural/A0 is
        // matching pennies against P1 (value 0), the experts and clean are left out.
        let cell = |v: f64| vec![v; 5];
        let g = Gauntlet {
            rows: names(&["P0", "P1", "PyWake"]),
            cols: names(&["clean", "procedural", "A0"]),
            gains: vec![
                vec![cell(0.9), cell(0.1), cell(-0.1)],
                vec![cell(0.9), cell(-0.1), cell(0.1)],
                vec![cell(0.9), cell(0.5), cell(0.5)],
            ],
            case_columns: case_columns(&RunFarm::default()),
        };
        let m = population_game(&g).unwrap().unwrap();
        assert_eq!(m.protagonists, names(&["P0", "P1"]));
        assert_eq!(m.environments, names(&["procedural", "A0"]));
        assert!(m.value.abs() < 1e-12 && m.exploitability.abs() < 1e-12);
        assert!((m.environment_mixture[0] - 0.5).abs() < 1e-12);
        let dir = std::env::temp_dir().join(format!("windarena-pop-{}", std::process::id()));
        let md = report_markdown(&dir, &g).unwrap();
        assert!(
            md.contains("value +0.0 %") && md.contains("P0 50 %, P1 50 %"),
            "{md}"
        );
        let no_adv = Gauntlet {
            cols: names(&["clean", "procedural"]),
            gains: vec![vec![cell(0.1), cell(0.2)]; 3],
            ..g
        };
        assert_eq!(population_game(&no_adv).unwrap(), None);
    }
}
