//! A larger farm end to end (issue 6): `train --farm 3x3` trains on a 3 × 3 grid at 7 D × 5 D,
//! records the layout in the manifest, and the gauntlet evaluates on that farm; bad layout
//! specifications are refused naming the argument.

use crate::common::windarena;

#[test]
fn a_3x3_farm_trains_and_runs_the_gauntlet() {
    let dir = std::env::temp_dir().join(format!("windarena-3x3-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let out = windarena(&[
        "train",
        "--method",
        "arms-race",
        "--farm",
        "3x3",
        "--generations",
        "1",
        "--steps",
        "128",
        "--n-envs",
        "2",
        "--n-steps",
        "64",
        "--out",
        d,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    let layout = &manifest["config"]["layout"];
    assert_eq!(layout["x_m"].as_array().unwrap().len(), 9);
    // 7 D downwind, 5 D across (D = 80 m).
    let mut xs: Vec<f64> = layout["x_m"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    assert_eq!(xs, vec![0.0, 560.0, 1120.0]);
    // The protagonist's network reads 9 turbines × 4 signals × 11 steps.
    let p0: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("models/P0.json")).unwrap())
            .unwrap();
    let arch = &p0["learners"][0]["architecture"];
    let first_and_last = |net: &str| {
        let sizes = arch[net]
            .as_array()
            .unwrap_or_else(|| panic!("no {net} in {p0}"));
        (sizes[0].as_u64(), sizes[sizes.len() - 1].as_u64())
    };
    assert_eq!(first_and_last("actor"), (Some(396), Some(9)), "{arch}");
    assert_eq!(first_and_last("critic"), (Some(396), Some(1)), "{arch}");

    let out = windarena(&["gauntlet", d, "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.join("gauntlet.csv")).unwrap();
    let cell = |row: &str, col: &str| -> f64 {
        csv.lines()
            .find(|l| l.starts_with(&format!("{row},{col},")))
            .unwrap_or_else(|| panic!("no cell {row} × {col} in\n{csv}"))
            .split(',')
            .nth(2)
            .unwrap()
            .parse()
            .unwrap()
    };
    assert_eq!(cell("Greedy", "clean"), 0.0);
    // The expert steers the front column's wakes: a clear gain on the 3 × 3 farm too.
    assert!(cell("PyWake", "clean") > 0.05, "{csv}");
    for col in ["clean", "procedural", "A0"] {
        assert!(cell("P0", col).is_finite());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_layouts_are_refused_naming_the_argument() {
    let dir = std::env::temp_dir().join(format!("windarena-badlayout-{}", std::process::id()));
    for spec in ["3x0", "3x3@7", "3x3@-1x5", "nowhere.csv"] {
        let out = windarena(&["train", "--farm", spec, "--out", dir.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{spec}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--layout"), "{spec}: {err}");
        assert!(!dir.exists(), "{spec}: nothing is written");
    }
}
