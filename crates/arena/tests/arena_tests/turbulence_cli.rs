//! `--turbulence` on the command line (docs/turbulence.md#turbulence-in-the-environment):
//! `simulate` in a Mann box (fluctuating power, a flow picture), a tiny training run whose
//! manifest records the turbulence and whose gauntlet runs in it, and bad flags refused with
//! exit code 2, naming the flag, nothing written.

use crate::common::{ok, train_args, windarena};
use std::path::{Path, PathBuf};

/// A small Mann box covering the paper's farm (640 m across at 8 m), so that tests are fast.
const SMALL_BOX: [&str; 4] = ["--box-grid", "512,80,16", "--box-spacing", "8,8,8"];

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("windarena-turb-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Copy the directory tree `from` to `to`.
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let dest = to.join(p.file_name().unwrap());
        if p.is_dir() {
            copy_dir(&p, &dest);
        } else {
            std::fs::copy(&p, &dest).unwrap();
        }
    }
}

fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = head.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn simulate_in_a_mann_box_fluctuates_and_draws_the_meandering_wake() {
    let dir = tmp("simulate");
    let (csv, png) = (dir.join("mann.csv"), dir.join("flow.png"));
    // 30 agent steps toward (−20°, 0°) in the small Mann box at TI 0.07, then `extra`.
    let simulate = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            "--turbulence",
            "mann",
            "--ti",
            "0.07",
            "--steps",
            "30",
            "--yaw-target=-20,0",
        ];
        args.extend(SMALL_BOX);
        args.extend(extra);
        ok(&windarena(&args));
    };
    let (csv_s, png_s) = (csv.to_str().unwrap(), png.to_str().unwrap());
    simulate(&["--json", "--csv", csv_s, "--flow-png", png_s]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let p0 = column(&text, "power_0");
    let spread =
        p0.iter().cloned().fold(f64::MIN, f64::max) - p0.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread > 10_000.0, "upstream power spread {spread} W");
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    // Laminar, the same command gives a constant upstream power once the yaw is reached.
    let lam = dir.join("laminar.csv");
    ok(&windarena(&[
        "simulate",
        "--steps",
        "30",
        "--yaw-target=-20,0",
        "--csv",
        lam.to_str().unwrap(),
    ]));
    let p0 = column(&std::fs::read_to_string(&lam).unwrap(), "power_0");
    assert_eq!(p0[p0.len() - 1], p0[p0.len() - 2]);
    // Wake-added turbulence changes what the waked turbine sees, not the upstream one.
    let added = dir.join("added.csv");
    simulate(&[
        "--added-turbulence",
        "autoscaling",
        "--csv",
        added.to_str().unwrap(),
    ]);
    let added = std::fs::read_to_string(&added).unwrap();
    assert_eq!(column(&added, "power_0"), column(&text, "power_0"));
    assert_ne!(column(&added, "power_1"), column(&text, "power_1"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_run_in_turbulence_records_it_and_is_evaluated_in_it() {
    let dir = tmp("train").join("arms-race");
    let mut args = train_args("arms-race", 1, 1024, "3", &dir);
    args.extend(["--turbulence", "random", "--ti", "0.06"].map(String::from));
    ok(&windarena(
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
    ));
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    let t = &manifest["config"]["env"]["twin"]["dwm"]["turbulence"];
    assert_eq!(t["kind"], "random", "{manifest}");
    assert_eq!(t["ti"], 0.06);
    let gauntlet = |d: &Path| -> Vec<serde_json::Value> {
        let out = windarena(&["gauntlet", d.to_str().unwrap(), "--json"]);
        ok(&out);
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let turbulent = gauntlet(&dir);
    // The same run with the turbulence taken out of its manifest (a laminar run's manifest has
    // no `turbulence` key) is evaluated again, to other gains in every non-Greedy cell: the
    // gauntlet plays in the run's turbulence, not in laminar flow.
    let laminar = dir.parent().unwrap().join("laminar");
    copy_dir(&dir, &laminar);
    let mut m = manifest.clone();
    let dwm = m["config"]["env"]["twin"]["dwm"].as_object_mut().unwrap();
    assert!(dwm.remove("turbulence").is_some());
    std::fs::write(laminar.join("manifest.json"), m.to_string()).unwrap();
    let laminar = gauntlet(&laminar);
    assert_eq!(turbulent.len(), laminar.len());
    for (t, l) in turbulent.iter().zip(&laminar) {
        assert_eq!(
            (&t["protagonist"], &t["environment"]),
            (&l["protagonist"], &l["environment"])
        );
        if t["protagonist"] != "Greedy" {
            assert_ne!(t["mean"], l["mean"], "{t} vs laminar {l}");
        }
    }
    // Every cell and noise draw meets the same turbulence at an inflow, so the sensor-blind
    // plan, which reads nothing, gains the same clean, under the procedural draws and against
    // every attack, bit for bit (the draws once met other turbulence too).
    let out = windarena(&["compare", dir.to_str().unwrap(), "--json"]);
    ok(&out);
    let rows: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
    let blind = rows
        .iter()
        .find(|r| r["protagonist"] == "sensor-blind")
        .expect("a sensor-blind row");
    let g = |k: &str| blind[k].as_f64().unwrap().to_bits();
    for k in [
        "procedural_expected",
        "scripted_worst_case",
        "worst_case_found",
    ] {
        assert_eq!(g(k), g("clean"), "{k}: {blind}");
    }
    std::fs::remove_dir_all(dir.parent().unwrap()).unwrap();
}

#[test]
fn paper_runs_the_study_in_turbulence_and_says_so() {
    let dir = tmp("paper");
    let mut args = vec![
        "paper",
        "--quick",
        "--methods",
        "arms-race",
        "--exploit-steps",
        "0",
        "--turbulence",
        "mann",
        "--out",
        dir.to_str().unwrap(),
    ];
    args.extend(SMALL_BOX);
    ok(&windarena(&args));
    let summary = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(
        summary.contains("**In turbulence:**") && summary.contains("TI 0.07"),
        "{summary}"
    );
    let manifest = std::fs::read_to_string(dir.join("arms-race/manifest.json")).unwrap();
    assert!(manifest.contains("\"kind\": \"mann\""), "{manifest}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_turbulence_flags_are_refused_naming_the_flag() {
    let dir = tmp("bad");
    // A box file of the wrong size (64 values, not 16·80·16).
    let base = dir.join("box_");
    for c in ["u", "v", "w"] {
        std::fs::write(format!("{}{c}.turb", base.display()), [0u8; 256]).unwrap();
    }
    let csv = dir.join("never.csv");
    let base = base.to_str().unwrap().to_string();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--turbulence", "mann", "--ti", "-0.1"], "--ti"),
        (
            vec!["--turbulence", "mann", "--box-grid", "512,40,16"],
            "--box-grid",
        ),
        (
            vec!["--turbulence", "mann", "--box-grid", "512,80"],
            "--box-grid",
        ),
        (
            vec!["--turbulence", "mann", "--box-spacing", "8,-1,8"],
            "--box-spacing",
        ),
        (
            vec!["--turbulence", "file", "--box-grid", "16,80,16"],
            "--turbulence-box",
        ),
        (
            vec![
                "--turbulence",
                "file",
                "--turbulence-box",
                &base,
                "--box-grid",
                "16,80,16",
                "--box-spacing",
                "8,8,8",
            ],
            "--turbulence-box",
        ),
        (vec!["--box-grid", "512,80,16"], "--box-grid"),
        // 2^40 points: far more memory than any machine has.
        (
            vec!["--turbulence", "mann", "--box-grid", "1048576,1024,1024"],
            "--box-grid",
        ),
        (vec!["--ti", "1.5"], "--ti"),
        (
            vec!["--added-turbulence", "autoscaling"],
            "--added-turbulence",
        ),
        (
            vec![
                "--turbulence",
                "random",
                "--added-turbulence",
                "synchronized",
            ],
            "--added-turbulence",
        ),
    ];
    for (flags, flag) in cases {
        let mut args = vec!["simulate", "--steps", "3", "--csv", csv.to_str().unwrap()];
        args.extend(&flags);
        let out = windarena(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flags:?}: {err}");
        assert!(err.contains(flag), "{flags:?} should name {flag}: {err}");
        assert!(!csv.exists(), "{flags:?} wrote its CSV");
    }
    // The wrong-size file's message names the file and both sizes.
    let out = windarena(&[
        "simulate",
        "--turbulence",
        "file",
        "--turbulence-box",
        &base,
        "--box-grid",
        "16,80,16",
        "--box-spacing",
        "8,8,8",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("box_u.turb") && err.contains("256 bytes"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
