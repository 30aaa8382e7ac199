//! The guard end to end on a tiny run: `train --guard` writes the choice, which is reused
//! while its inputs match and scored again, to the same bits, when they do not; the choice is
//! the candidate with the highest worst case on training inflows, the comparison's guarded row
//! plays exactly the chosen controller, and a choice that no longer matches the run's weights
//! is refused by name.

use crate::common::{ok, train_args, windarena};

#[test]
fn the_guard_deploys_the_best_worst_case_and_the_comparison_plays_it() {
    let root = std::env::temp_dir().join(format!("windarena-guard-{}", std::process::id()));
    let dir = root.join("arms-race");
    let mut args = train_args("arms-race", 2, 1024, "11", &dir);
    args.push("--guard".into());
    ok(&windarena(
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
    ));
    let path = dir.join("guard.json");
    let stored: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();

    // While the record's inputs hash matches the run, `windarena guard` reuses it (a marked
    // score comes back as written) ...
    assert_eq!(stored["inputs"].as_str().unwrap().len(), 16, "{stored}");
    let mut marked = stored.clone();
    marked["scores"][1]["clean"] = 9.0.into();
    std::fs::write(&path, serde_json::to_string(&marked).unwrap()).unwrap();
    let out = windarena(&["guard", dir.to_str().unwrap(), "--json"]);
    ok(&out);
    let g: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(g, marked);
    assert!(String::from_utf8_lossy(&out.stderr).contains("reused"));
    // ... and when the inputs differ it scores the run again, to the same choice bit for bit.
    let mut other = stored.clone();
    other["inputs"] = "0000000000000000".into();
    std::fs::write(&path, serde_json::to_string(&other).unwrap()).unwrap();
    let out = windarena(&["guard", dir.to_str().unwrap(), "--json"]);
    ok(&out);
    let g: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(g, stored);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("reused"));

    // The plan first, then P0 and P1; each worst case is the lowest of its parts, the plan's
    // parts are all one number (it reads nothing), and the chosen one has the highest.
    let scores = g["scores"].as_array().unwrap();
    let names: Vec<&str> = scores.iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["sensor-blind", "P0", "P1"]);
    // The white-box attacks play the networks only.
    for s in scores {
        let f = |k: &str| s[k].as_f64().unwrap();
        let mut parts = vec![f("clean"), f("procedural"), f("adversaries"), f("scripted")];
        if s["name"] == "sensor-blind" {
            assert!(s["white_box"].is_null(), "{s}");
        } else {
            parts.push(f("white_box"));
        }
        assert_eq!(
            f("worst_case"),
            parts.iter().cloned().fold(f64::INFINITY, f64::min),
            "{s}"
        );
    }
    let plan = &scores[0];
    for k in ["procedural", "adversaries", "scripted", "worst_case"] {
        assert_eq!(plan[k], plan["clean"], "{k}");
    }
    let best = scores
        .iter()
        .map(|s| s["worst_case"].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    let chosen = scores.iter().find(|s| s["name"] == g["chosen"]).unwrap();
    assert_eq!(chosen["worst_case"].as_f64().unwrap(), best);

    // The comparison's guarded row is the chosen controller's: every number the same.
    let out = windarena(&["compare", dir.to_str().unwrap(), "--json"]);
    ok(&out);
    let rows: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        rows.len(),
        5,
        "run's best, P0, PyWake, sensor-blind, guarded"
    );
    let guarded = rows
        .iter()
        .find(|r| r["protagonist"] == "arms-race guarded")
        .expect("a guarded row");
    let twin_name = match g["chosen"].as_str().unwrap() {
        "sensor-blind" => "sensor-blind".to_string(),
        "P0" => "procedural P0".to_string(),
        p => format!("arms-race {p}"),
    };
    let twin = rows
        .iter()
        .find(|r| r["protagonist"] == twin_name.as_str())
        .unwrap_or_else(|| panic!("no row {twin_name} to compare the guarded one with: {rows:?}"));
    for k in [
        "clean",
        "worst_case",
        "procedural_expected",
        "scripted_worst_case",
    ] {
        assert!(guarded[k].is_f64(), "{k}: {guarded}");
        assert_eq!(guarded[k], twin[k], "{k}: {guarded} vs {twin}");
    }
    let md = std::fs::read_to_string(root.join("comparison/comparison.md")).unwrap();
    assert!(md.contains("arms-race guarded"), "{md}");

    // A guard choice made for other weights is refused, naming the file.
    let mut stale = stored.clone();
    stale["scores"][1]["hash"] = "0000000000000000".into();
    std::fs::write(&path, serde_json::to_string(&stale).unwrap()).unwrap();
    let out = windarena(&["compare", dir.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("guard.json") && err.contains("stale"), "{err}");

    let out = windarena(&["guard", root.join("nothing").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn paper_with_the_guard_reports_the_guarded_row() {
    let out = std::env::temp_dir().join(format!("windarena-paper-guard-{}", std::process::id()));
    ok(&windarena(&[
        "paper",
        "--quick",
        "--methods",
        "arms-race",
        "--exploit-steps",
        "0",
        "--guard",
        "--out",
        out.to_str().unwrap(),
    ]));
    let g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("arms-race/guard.json")).unwrap())
            .unwrap();
    let chosen = g["chosen"].as_str().unwrap();
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["guard"], true);
    let csv = std::fs::read_to_string(out.join("replicates.csv")).unwrap();
    assert!(
        csv.lines()
            .any(|l| l.contains("arms-race guarded") && l.contains(chosen)),
        "{csv}"
    );
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("arms-race guarded"), "{md}");
    let _ = std::fs::remove_dir_all(&out);
}
