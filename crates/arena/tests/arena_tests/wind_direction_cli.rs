//! `windarena simulate --wd-series FILE [--yaw-frame ground]` against DYNAMIKS 0.0.7 step by
//! step (docs/physics.md#dwm-a-turning-wind): the environment's whole episode (spin-up, warm-up,
//! agent steps of two DWM steps with the yaw budget, the baseline farm and its tracker, the
//! reward window) rebuilt on DYNAMIKS by
//! `tools/reference/dynamiks_env_wind_direction_reference.py`
//! (`crates/testdata/data/wind_direction/env/`): a ramp across the row's axis in both yaw
//! frames, a step far faster than the frame may turn (the tilt) in the ground frame, and a sine,
//! each 100 agent steps toward fixed yaw targets; every column of every row is compared.
//!
//! Measured (2026-12-24, release build), the largest difference over the four episodes: rotor
//! wind speed 6.7e-11 m/s, power 6.7e-6 W, angles (wd, yaw, frame, sensed wd) 8.9e-10°, reward
//! 1.1e-11 (the reference CSV has 12 significant digits). The tolerances keep a margin of 5–10×
//! on that; the aim, < 1 W at every step, is checked too. The reference farm's Ainslie
//! TI is 0.07 (`--ti 0.07`), as in the physics reference.
//!
//! The Mann-box half of the aim is the physics'
//! (crates/physics/tests/physics_tests/dwm_dynamiks_wind_direction.rs replays the same series in
//! DYNAMIKS' box); the episode logic checked here does not depend on the inflow.

use crate::common::{ok, windarena};
use serde_json::Value;
use std::collections::HashMap;

const DIR: &str = "wind_direction/env";

/// Tolerance of a column (by its name's prefix).
fn tolerance(column: &str) -> f64 {
    if column.starts_with("ws_") {
        5e-10
    } else if column.contains("power") {
        5e-5
    } else if column == "reward" {
        1e-10
    } else {
        // wd_i, yaw_i, wd_frame, sensed_wd_i (degrees), time_s, step.
        5e-9
    }
}

fn parse(csv: &str) -> Vec<HashMap<String, f64>> {
    let mut lines = csv.lines();
    let head: Vec<String> = lines
        .next()
        .expect("a header")
        .split(',')
        .map(String::from)
        .collect();
    lines
        .map(|l| {
            head.iter()
                .cloned()
                .zip(l.split(',').map(|v| v.parse::<f64>().expect("a number")))
                .collect()
        })
        .collect()
}

#[test]
fn simulate_with_a_wind_direction_file_matches_dynamiks_at_every_step() {
    let meta: Value = serde_json::from_str(
        &std::fs::read_to_string(testdata::data_path(&format!("{DIR}/meta.json"))).unwrap(),
    )
    .unwrap();
    let steps = meta["steps"].as_u64().unwrap().to_string();
    let cases = meta["cases"].as_object().unwrap();
    assert_eq!(cases.len(), 4);
    let mut worst: HashMap<String, f64> = HashMap::new();
    for (name, case) in cases {
        let schedule =
            testdata::data_path(&format!("{DIR}/{}", case["schedule"].as_str().unwrap()));
        let target: Vec<String> = case["yaw_target"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap().to_string())
            .collect();
        let target = format!("--yaw-target={}", target.join(","));
        let out = windarena(&[
            "simulate",
            "--wd-series",
            &schedule,
            "--yaw-frame",
            case["frame"].as_str().unwrap(),
            "--agent",
            "target",
            &target,
            "--steps",
            &steps,
            // The reference farm's Ainslie TI (the laminar physics reference's 0.07).
            "--ti",
            "0.07",
            "--csv",
            "-",
        ]);
        ok(&out);
        let ours = parse(&String::from_utf8(out.stdout).unwrap());
        let theirs = testdata::read_rows(&format!("{DIR}/{}", case["file"].as_str().unwrap()));
        assert_eq!(ours.len(), theirs.len(), "{name}: rows");
        for (k, (a, b)) in ours.iter().zip(&theirs).enumerate() {
            assert_eq!(a.len(), b.len(), "{name} row {k}: columns {a:?} vs {b:?}");
            for (col, &want) in b {
                let got = *a
                    .get(col)
                    .unwrap_or_else(|| panic!("{name}: no column {col}"));
                let err = (got - want).abs();
                assert!(
                    err <= tolerance(col),
                    "{name} step {k}: {col} {got} vs DYNAMIKS {want} (difference {err:e})"
                );
                if col.contains("power") {
                    assert!(err < 1.0, "{name} step {k}: {col} misses the 1 W aim");
                }
                let w = worst.entry(col.clone()).or_default();
                *w = w.max(err);
            }
        }
        // The episode really turned: the frame moved, and in the step case the tilt carried
        // the sensed direction ahead of it.
        let frames: Vec<f64> = ours.iter().map(|r| r["wd_frame"]).collect();
        let span = frames.iter().cloned().fold(f64::MIN, f64::max)
            - frames.iter().cloned().fold(f64::MAX, f64::min);
        assert!(span > 4.0, "{name}: the frame moved only {span}°");
    }
    let mut w: Vec<_> = worst.into_iter().collect();
    w.sort_by(|a, b| a.0.cmp(&b.0));
    eprintln!("largest differences: {w:?}");
}

/// `simulate --wd-case NAME` plays a case of the held-out turning set: its inflow and schedule
/// (the crossing ramp at 6.5 m/s, 270° turns the frame toward 273°); an unknown name is one
/// line naming the set's cases, exit 2, nothing written.
#[test]
fn simulate_plays_a_case_of_the_turning_set_by_name() {
    let out = windarena(&[
        "simulate",
        "--wd-case",
        "cross@6.5/270",
        "--steps",
        "150",
        "--csv",
        "-",
    ]);
    ok(&out);
    let rows = parse(&String::from_utf8_lossy(&out.stdout));
    let (first, last) = (&rows[0], rows.last().unwrap());
    assert_eq!(first["wd_frame"], 270.0);
    assert!(last["wd_frame"] > 271.0, "{}", last["wd_frame"]);
    let dir = std::env::temp_dir().join(format!("windarena-wdcase-{}", std::process::id()));
    let csv = dir.join("x.csv");
    let out = windarena(&[
        "simulate",
        "--wd-case",
        "cross@6.5/271",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("cross@6.5/271") && err.contains("cross@6.5/270"),
        "{err}"
    );
    assert!(!csv.exists());
}
