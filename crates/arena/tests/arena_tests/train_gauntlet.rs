//! Co-training and the gauntlet end to end on a tiny budget (one rollout per model): models and
//! manifest are written, a rerun resumes without retraining, and the gauntlet and the
//! comparison are well formed and reused while their inputs match.

use crate::common::{self, ok, train_tiny, windarena};

#[test]
fn every_paradigm_trains_resumes_and_runs_the_gauntlet() {
    let root = std::env::temp_dir().join(format!("windarena-train-{}", std::process::id()));
    for method in ["arms-race", "ssp", "self-play", "nash"] {
        let dir = root.join(method);
        ok(&train_tiny(method, "7", &dir));
        for m in ["P0", "A0", "P1", "A1"] {
            for ext in ["json", "safetensors"] {
                assert!(
                    dir.join("models").join(format!("{m}.{ext}")).is_file(),
                    "{m}.{ext}"
                );
            }
        }
        let manifest: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap())
                .unwrap();
        assert_eq!(manifest["protagonists"].as_array().unwrap().len(), 2);
        assert_eq!(manifest["config"]["method"], method);
        // A rerun finds every model and trains nothing.
        let before = std::fs::metadata(dir.join("models/P1.safetensors"))
            .unwrap()
            .modified()
            .unwrap();
        let out = train_tiny(method, "7", &dir);
        ok(&out);
        assert!(!String::from_utf8_lossy(&out.stderr).contains("protagonist P"));
        let after = std::fs::metadata(dir.join("models/P1.safetensors"))
            .unwrap()
            .modified()
            .unwrap();
        assert_eq!(before, after);
    }
    let dir = root.join("arms-race");
    let out = windarena(&["gauntlet", dir.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cells: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
    // (P0, P1, PyWake, sensor-blind, Greedy) × (clean, procedural, A0, A1).
    assert_eq!(cells.len(), 20);
    // Each cell's mean and standard error are those of its five stored per-inflow gains.
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("gauntlet.json")).unwrap()).unwrap();
    let index = |key: &str, name: &serde_json::Value| {
        record[key]
            .as_array()
            .unwrap()
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("{name} not in the record's {key}"))
    };
    for c in &cells {
        let (m, se) = (c["mean"].as_f64().unwrap(), c["se"].as_f64().unwrap());
        let (r, k) = (
            index("rows", &c["protagonist"]),
            index("cols", &c["environment"]),
        );
        let gains: Vec<f64> = record["gains"][r][k]
            .as_array()
            .unwrap()
            .iter()
            .map(|g| g.as_f64().unwrap())
            .collect();
        let (want_m, want_se) = common::mean_se(&gains);
        assert_eq!(gains.len(), 5, "{c}");
        assert!(
            (m - want_m).abs() <= 1e-15 && (se - want_se).abs() <= 1e-15,
            "{c}: {gains:?}"
        );
        if c["protagonist"] == "Greedy" {
            assert_eq!(m, 0.0, "Greedy is the baseline: {c}");
        }
        if c["protagonist"] == "PyWake" && c["environment"] == "clean" {
            assert!(m > 0.1, "the clean expert gains: {c}");
            // ... by different amounts at the five inflows.
            assert!(se > 0.0, "{c}");
        }
    }
    let blind: Vec<f64> = cells
        .iter()
        .filter(|c| c["protagonist"] == "sensor-blind")
        .map(|c| c["mean"].as_f64().unwrap())
        .collect();
    assert!(blind.len() == 4 && blind.iter().all(|&g| g == blind[0]) && blind[0] > 0.2);
    let csv = std::fs::read_to_string(dir.join("gauntlet.csv")).unwrap();
    assert_eq!(csv.lines().count(), 21);
    // The matrix is stored with its inputs' hash and reused while they match: a marked record
    // comes back as written; with other inputs the run is evaluated again, to the same bits.
    let record = dir.join("gauntlet.json");
    let stored: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&record).unwrap()).unwrap();
    let again = |rec: &serde_json::Value| {
        std::fs::write(&record, serde_json::to_string(rec).unwrap()).unwrap();
        let out = windarena(&["gauntlet", dir.to_str().unwrap(), "--json"]);
        assert!(out.status.success());
        let cells: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
        (
            cells,
            String::from_utf8_lossy(&out.stderr).contains("reused"),
        )
    };
    let mut marked = stored.clone();
    marked["gains"][0][0] = serde_json::json!([9.0, 9.0, 9.0, 9.0, 9.0]);
    let (cells_marked, reused) = again(&marked);
    assert!(reused);
    assert_eq!(cells_marked[0]["mean"].as_f64(), Some(9.0));
    let mut other = stored.clone();
    other["inputs"] = "0000000000000000".into();
    let (cells_again, reused) = again(&other);
    assert!(!reused);
    assert_eq!(cells_again, cells);
    // The plan is stored beside the run and reused.
    assert!(dir.join("blind_plan.json").is_file());
    // The comparison of the four runs: 4 best protagonists + P0 + PyWake + the sensor-blind
    // plan, worst cases finite, the worst case found never above any of its parts (clean, the
    // expected procedural gain, the scripted attacks), and the blind plan's procedural draws
    // all its clean gain.
    let dirs: Vec<String> = ["arms-race", "ssp", "self-play", "nash"]
        .iter()
        .map(|m| root.join(m).to_str().unwrap().to_string())
        .collect();
    let mut args = vec!["compare".to_string(), "--json".into()];
    args.extend(dirs);
    let out = windarena(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(rows.len(), 7);
    for r in &rows {
        let g = |k: &str| r[k].as_f64().unwrap();
        let found = g("worst_case_found");
        assert!(g("worst_case").is_finite() && found.is_finite(), "{r}");
        for part in ["clean", "procedural_expected", "scripted_worst_case"] {
            assert!(found <= g(part), "{part}: {r}");
        }
        if r["protagonist"] == "sensor-blind" {
            assert_eq!(g("procedural_expected"), g("clean"), "{r}");
        }
        // The white-box attacks apply to the networks only, and join the worst case found.
        let without = g("worst_case_found_without_white_box");
        let has_network = !["PyWake", "sensor-blind"].contains(&r["protagonist"].as_str().unwrap());
        if has_network {
            let wb = g("white_box_worst_case");
            assert!(wb.is_finite(), "{r}");
            assert_eq!(found, without.min(wb), "{r}");
        } else {
            assert!(r["white_box_worst_case"].is_null(), "{r}");
            assert_eq!(found, without, "{r}");
        }
    }
    for f in [
        "comparison.csv",
        "comparison.png",
        "comparison.md",
        "attacks.csv",
        "attacks.png",
        "white_box.csv",
    ] {
        assert!(root.join("comparison").join(f).is_file(), "{f}");
    }
    // The ceiling's reference, the DWM's best fixed plan at each standard inflow, is stored
    // beside the first run, reused by the next comparison, and above the sensor-blind plan,
    // which must serve every inflow with one plan.
    let plans_path = root.join("arms-race").join("inflow_plans.json");
    let stored = std::fs::read_to_string(&plans_path).unwrap();
    let plans: serde_json::Value = serde_json::from_str(&stored).unwrap();
    let targets = plans["targets"].as_array().unwrap();
    assert_eq!(targets.len(), 5);
    for t in targets {
        assert!(t
            .as_array()
            .unwrap()
            .iter()
            .all(|d| d.as_f64().unwrap().abs() <= 30.0));
    }
    let blind = rows
        .iter()
        .find(|r| r["protagonist"] == "sensor-blind")
        .unwrap();
    assert!(
        plans["mean_gain"].as_f64().unwrap() > blind["clean"].as_f64().unwrap(),
        "{plans}"
    );
    let md = std::fs::read_to_string(root.join("comparison").join("comparison.md")).unwrap();
    assert!(
        md.contains("The DWM's best fixed plan at each inflow"),
        "{md}"
    );
    let out = windarena(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(out.status.success());
    assert!(
        !String::from_utf8_lossy(&out.stderr).contains("plan per inflow"),
        "searched again"
    );
    assert_eq!(std::fs::read_to_string(&plans_path).unwrap(), stored);
    // The comparison's tables are stored beside its outputs with their inputs' hash: the rerun
    // played no episode and gave the same rows to the bit (the NaN white-box cells of the rows
    // without a network included); a marked record comes back as written; with other inputs
    // the episodes are played again, to the same bits.
    let reused = |out: &std::process::Output| {
        String::from_utf8_lossy(&out.stderr).contains("evaluation of the comparison: reused")
    };
    assert!(reused(&out));
    let rows_of = |out: &std::process::Output| -> Vec<serde_json::Value> {
        serde_json::from_slice(&out.stdout).unwrap()
    };
    assert_eq!(rows_of(&out), rows);
    let evaluation = root.join("comparison").join("evaluation.json");
    let stored: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&evaluation).unwrap()).unwrap();
    let compare_with = |record: &serde_json::Value| {
        std::fs::write(&evaluation, serde_json::to_string(record).unwrap()).unwrap();
        let out = windarena(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(out.status.success());
        out
    };
    let mut marked = stored.clone();
    let cases = marked["matrix"]["gains"][0][0].as_array().unwrap().len();
    marked["matrix"]["gains"][0][0] = serde_json::json!(vec![9.0; cases]);
    let out = compare_with(&marked);
    assert!(reused(&out));
    assert_eq!(rows_of(&out)[0]["clean"].as_f64(), Some(9.0));
    let mut other = stored.clone();
    other["inputs"] = "0000000000000000".into();
    let out = compare_with(&other);
    assert!(!reused(&out));
    assert_eq!(rows_of(&out), rows);
    // The report of the folder of runs: report.md, Figure 4 and the comparison.
    let out = windarena(&["report", root.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let md = std::fs::read_to_string(root.join("report.md")).unwrap();
    assert!(
        md.contains("### arms-race") && md.contains("### self-play") && md.contains("worst case")
    );
    assert!(
        md.contains("### nash") && md.contains("Nash mixture"),
        "{md}"
    );
    assert!(root.join("summary.png").is_file() && root.join("summary.csv").is_file());
    let out = windarena(&["gauntlet", root.join("nothing").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
}
