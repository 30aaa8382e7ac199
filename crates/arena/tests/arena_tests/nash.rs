//! The Nash-weighted zoo end to end on a tiny budget: the meta-game of each generation is
//! recorded and solved (mixtures sum to 1, exploitability 0 up to rounding), its cells are the
//! gauntlet's cells bit for bit, cached cells are not evaluated again, a model trained again
//! gets its cells evaluated again, a resumed run gives the same models and records, and the
//! thread count changes nothing.

use crate::common;

use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

fn windarena(args: &[&str], threads: Option<usize>) -> std::process::Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_windarena"));
    cmd.args(args);
    if let Some(t) = threads {
        cmd.env("RAYON_NUM_THREADS", t.to_string());
    }
    let out = cmd.output().expect("the binary runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn train(dir: &Path, threads: Option<usize>) -> String {
    let args = common::train_args("nash", 3, 1024, "5", dir);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    String::from_utf8_lossy(&windarena(&args, threads).stderr).into_owned()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&read(path)).unwrap()
}

/// Every model file's bytes, by name.
fn models(dir: &Path) -> HashMap<String, Vec<u8>> {
    std::fs::read_dir(dir.join("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect()
}

fn remove_generation(dir: &Path, n: usize) {
    for f in [
        format!("models/P{n}.json"),
        format!("models/P{n}.safetensors"),
        format!("models/A{n}.json"),
        format!("models/A{n}.safetensors"),
        format!("meta/P{n}.json"),
    ] {
        std::fs::remove_file(dir.join(f)).unwrap();
    }
}

#[test]
fn nash_zoo_records_solves_caches_and_resumes() {
    let root = std::env::temp_dir().join(format!("windarena-nash-{}", std::process::id()));
    let dir = root.join("nash");
    let log = train(&dir, None);
    assert!(log.contains("Nash mixture"), "{log}");
    for n in 0..3 {
        for kind in ['P', 'A'] {
            assert!(dir.join(format!("models/{kind}{n}.safetensors")).is_file());
        }
    }
    // One record per protagonist after P0; rows P_0 … P_{n−1}, columns procedural, A_0 … A_{n−1}.
    assert!(!dir.join("meta/P0.json").exists());
    for n in 1..3 {
        let m = json(&dir.join(format!("meta/P{n}.json")));
        assert_eq!(m["generation"], n);
        let rows: Vec<String> = (0..n).map(|k| format!("P{k}")).collect();
        let mut cols = vec!["procedural".to_string()];
        cols.extend((0..n).map(|k| format!("A{k}")));
        assert_eq!(m["protagonists"], serde_json::json!(rows));
        assert_eq!(m["environments"], serde_json::json!(cols));
        let payoff = m["payoff"].as_array().unwrap();
        assert_eq!(payoff.len(), n);
        assert!(payoff.iter().all(|r| r.as_array().unwrap().len() == n + 1));
        for (key, len) in [("protagonist_mixture", n), ("environment_mixture", n + 1)] {
            let w: Vec<f64> = m[key]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            assert_eq!(w.len(), len, "{key}");
            assert!(w.iter().all(|&v| v >= 0.0), "{key}: {w:?}");
            assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{key}: {w:?}");
        }
        assert!(m["exploitability"].as_f64().unwrap().abs() < 1e-9, "{m}");
    }
    let mixtures = read(&dir.join("meta/mixtures.csv"));
    assert_eq!(
        mixtures.lines().next().unwrap(),
        "protagonist,side,player,weight,value"
    );
    // P1: 2 environments + 1 protagonist; P2: 3 + 2.
    assert_eq!(mixtures.lines().count(), 1 + 3 + 5);

    // Each cell once: P0 × {procedural, A0}, then P1 × {procedural, A0, A1} and P0 × A1.
    let cells = read(&dir.join("meta/cells.csv"));
    assert_eq!(cells.lines().count(), 1 + 6, "{cells}");
    // The meta-game's cells are the gauntlet's, bit for bit.
    windarena(&["gauntlet", dir.to_str().unwrap()], None);
    let gauntlet = read(&dir.join("gauntlet.csv"));
    let per_inflow = |line: &str, skip: usize| -> Vec<String> {
        line.split(',').skip(skip).map(String::from).collect()
    };
    for line in cells.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let row = gauntlet
            .lines()
            .find(|l| l.starts_with(&format!("{},{},", f[0], f[2])))
            .unwrap_or_else(|| panic!("{} × {} not in the gauntlet", f[0], f[2]));
        assert_eq!(per_inflow(line, 4), per_inflow(row, 4), "{line} vs {row}");
    }

    // Resume: without the last generation, the rerun evaluates nothing (every cell of its
    // meta-game is cached) and writes the same models and record.
    let (before, record) = (models(&dir), read(&dir.join("meta/P2.json")));
    remove_generation(&dir, 2);
    let log = train(&dir, None);
    assert!(
        log.contains("protagonist P2") && !log.contains("evaluating"),
        "{log}"
    );
    assert_eq!(models(&dir), before, "resumed models differ");
    assert_eq!(read(&dir.join("meta/P2.json")), record);
    assert_eq!(read(&dir.join("meta/cells.csv")), cells);

    // A cell whose model hash no longer matches is evaluated again, to the same value.
    let p1_a0 = cells
        .lines()
        .find(|l| l.starts_with("P1,") && l.contains(",A0,"))
        .unwrap();
    let mut f: Vec<&str> = p1_a0.split(',').collect();
    f[3] = "0000000000000000";
    let stale = cells.replace(p1_a0, &f.join(","));
    std::fs::write(dir.join("meta/cells.csv"), &stale).unwrap();
    remove_generation(&dir, 2);
    let log = train(&dir, None);
    assert!(log.contains("evaluating 1 new cells"), "{log}");
    assert_eq!(models(&dir), before);
    assert_eq!(read(&dir.join("meta/P2.json")), record);

    // The same run on one thread is bit-identical.
    let one = root.join("nash-1-thread");
    train(&one, Some(1));
    assert_eq!(models(&one), before, "thread count changed the models");
    for f in ["meta/P1.json", "meta/P2.json", "meta/mixtures.csv"] {
        assert_eq!(read(&one.join(f)), read(&dir.join(f)), "{f}");
    }

    let _ = std::fs::remove_dir_all(&root);
}

/// On a 3 × 3 farm the meta-game plays on the run's farm (a 9-turbine network would not even
/// run on the paper's two turbines).
#[test]
fn nash_zoo_plays_its_meta_game_on_the_runs_farm() {
    let dir = std::env::temp_dir().join(format!("windarena-nash-3x3-{}", std::process::id()));
    let args = [
        "train",
        "--method",
        "nash",
        "--farm",
        "3x3",
        "--generations",
        "2",
        "--steps",
        "128",
        "--n-envs",
        "2",
        "--n-steps",
        "64",
        "--out",
        dir.to_str().unwrap(),
    ];
    windarena(&args, None);
    let m = json(&dir.join("meta/P1.json"));
    let payoff = m["payoff"][0].as_array().unwrap();
    assert_eq!(payoff.len(), 2, "{m}");
    assert!(
        payoff.iter().all(|v| v.as_f64().unwrap().is_finite()),
        "{m}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
