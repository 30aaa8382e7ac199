//! `windarena paper --quick` end to end (the README's first command): every output exists and
//! is well formed, numbers are finite and consistent (the figure's diagonal is the gauntlet's,
//! SE ≥ 0, Greedy's gain is 0).

use std::collections::HashMap;
use std::process::Command;

fn read_csv(path: &std::path::Path) -> Vec<HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            head.iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

#[test]
fn paper_quick_writes_every_output_consistently() {
    let out = std::env::temp_dir().join(format!("windarena-paper-{}", std::process::id()));
    let run = Command::new(env!("CARGO_BIN_EXE_windarena"))
        .args(["paper", "--quick", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for f in [
        "summary.md",
        "manifest.json",
        "summary.png",
        "summary.csv",
        "yaw_sweep.csv",
        "yaw_sweep.png",
        "expert_setpoints.csv",
        "flow_field.png",
        "comparison/comparison.csv",
        "comparison/comparison.png",
        "comparison/comparison.md",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    for png in ["summary.png", "flow_field.png", "comparison/comparison.png"] {
        assert_eq!(
            &std::fs::read(out.join(png)).unwrap()[1..4],
            b"PNG",
            "{png}"
        );
    }
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["quick"], true);
    let summary = read_csv(&out.join("summary.csv"));
    for method in ["arms-race", "ssp", "self-play"] {
        let dir = out.join(method);
        assert!(dir.join("gauntlet.png").is_file() && dir.join("manifest.json").is_file());
        let cells = read_csv(&dir.join("gauntlet.csv"));
        let cell = |p: &str, e: &str| -> f64 {
            cells
                .iter()
                .find(|c| c["protagonist"] == p && c["environment"] == e)
                .unwrap()["mean_gain"]
                .parse()
                .unwrap()
        };
        for c in &cells {
            let (m, se): (f64, f64) = (
                c["mean_gain"].parse().unwrap(),
                c["se_gain"].parse().unwrap(),
            );
            assert!(m.is_finite() && se.is_finite() && se >= 0.0, "{c:?}");
            if c["protagonist"] == "Greedy" {
                assert_eq!(m, 0.0);
            }
        }
        let rows: Vec<_> = summary.iter().filter(|r| r["method"] == method).collect();
        assert_eq!(rows.len(), 3, "{method}: 3 generations");
        for r in rows {
            let n = &r["generation"];
            let diag: f64 = r["p_vs_a"].parse().unwrap();
            assert_eq!(
                diag,
                cell(&format!("P{n}"), &format!("A{n}")),
                "{method} diagonal {n}"
            );
            let clean: f64 = r["p_clean"].parse().unwrap();
            assert_eq!(clean, cell(&format!("P{n}"), "clean"));
        }
    }
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    for needle in [
        "## Physics stage",
        "## Co-training and gauntlets",
        "## Cross-method comparison",
        "worst case",
    ] {
        assert!(md.contains(needle), "summary.md lacks {needle}");
    }
}
