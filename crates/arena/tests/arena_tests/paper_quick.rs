//! `windarena paper --quick` end to end (the README's first command): every output exists and
//! is well formed, numbers are finite and consistent (the figure's diagonal is the gauntlet's,
//! each mean and SE those of its five per-inflow gains, Greedy's gain is 0; the headline rows
//! are the comparison's worst cases and the best responses stored in the runs).

use crate::common::{self, ok, windarena};
use std::collections::HashMap;

/// A row's mean_gain and se_gain are the mean and standard error of its five per-inflow gains
/// (the `gain_ws…` columns).
fn check_mean_se(row: &HashMap<String, String>) {
    let gains: Vec<f64> = row
        .iter()
        .filter(|(k, _)| k.starts_with("gain_ws"))
        .map(|(_, v)| v.parse().unwrap())
        .collect();
    assert_eq!(gains.len(), 5, "{row:?}");
    let (m, se) = common::mean_se(&gains);
    let f = |k: &str| -> f64 { row[k].parse().unwrap() };
    assert!(
        (f("mean_gain") - m).abs() <= 1e-15 && (f("se_gain") - se).abs() <= 1e-15,
        "{row:?}"
    );
}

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
    ok(&windarena(&[
        "paper",
        "--quick",
        "--out",
        out.to_str().unwrap(),
    ]));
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
        "comparison/best_response.csv",
        "headline.png",
        "replicates.csv",
        "replicates_summary.csv",
        "significance.csv",
        "exploit_convergence.csv",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // Before the comparisons below rewrite comparison/.
    assemble_reproduces_the_replicates_table(&out);
    for png in [
        "summary.png",
        "flow_field.png",
        "comparison/comparison.png",
        "headline.png",
    ] {
        assert_eq!(
            &std::fs::read(out.join(png)).unwrap()[1..4],
            b"PNG",
            "{png}"
        );
    }
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["quick"], true);
    assert_eq!(manifest["replicate_seeds"], serde_json::json!([0]));
    let exploit_steps = manifest["exploit_steps"].as_u64().unwrap();
    assert_eq!(exploit_steps, 2 * 12_288);
    let summary = read_csv(&out.join("summary.csv"));
    for method in ["arms-race", "ssp", "self-play", "nash"] {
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
            check_mean_se(c);
            if c["protagonist"] == "Greedy" {
                assert_eq!(c["mean_gain"].parse::<f64>().unwrap(), 0.0);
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
    // Headline rows: the comparison's worst cases (row minima of comparison.csv) and the best
    // responses stored in the run directories, one training seed.
    let cmp = read_csv(&out.join("comparison/comparison.csv"));
    let attacks = read_csv(&out.join("comparison/attacks.csv"));
    let br = read_csv(&out.join("comparison/best_response.csv"));
    let white = read_csv(&out.join("comparison/white_box.csv"));
    assert_eq!(
        white.len(),
        7 * 2,
        "every controller against mad and critic"
    );
    let heads = read_csv(&out.join("replicates.csv"));
    assert_eq!(
        heads.len(),
        7,
        "4 methods, P0, PyWake, the sensor-blind plan"
    );
    assert_eq!(br.len(), 7);
    // replicates.csv leaves a metric that does not apply (NaN) empty.
    let f = |s: &str| -> f64 {
        if s.is_empty() {
            f64::NAN
        } else {
            s.parse().unwrap()
        }
    };
    let min_of_except =
        |rows: &[std::collections::HashMap<String, String>], who: &str, except: &str| {
            rows.iter()
                .filter(|c| c["protagonist"] == who && c["environment"] != except)
                .map(|c| f(&c["mean_gain"]))
                .fold(f64::INFINITY, f64::min)
        };
    let min_of = |rows: &[std::collections::HashMap<String, String>], who: &str| {
        min_of_except(rows, who, "")
    };
    assert_eq!(
        attacks.len(),
        7 * 10,
        "every controller against 8 pushes, the axis crossing and the power mask"
    );
    // The sensor-blind plan reads no sensor: the same gain in every environment and attack.
    let blind: Vec<f64> = cmp
        .iter()
        .chain(&attacks)
        .filter(|c| c["protagonist"] == "sensor-blind")
        .map(|c| f(&c["mean_gain"]))
        .collect();
    assert_eq!(blind.len(), 6 + 10);
    assert!(blind.iter().all(|&g| g == blind[0]), "{blind:?}");
    assert!(blind[0] > 0.2, "the plan steers the wake: {}", blind[0]);
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("**floor**"), "summary.md states the bounds");
    assert!(out.join("pareto.png").is_file() && out.join("comparison/attacks.png").is_file());
    for (h, b) in heads.iter().zip(&br) {
        assert_eq!(h["replicate"], "0");
        let row_min = min_of(&cmp, &b["protagonist"]);
        let scripted = min_of(&attacks, &b["protagonist"]);
        assert_eq!(f(&h["zoo_worst_case"]), row_min, "{h:?}");
        assert_eq!(f(&b["zoo_worst_case"]), row_min, "{b:?}");
        assert_eq!(f(&h["scripted_worst_case"]), scripted, "{h:?}");
        assert_eq!(f(&b["scripted_worst_case"]), scripted, "{b:?}");
        assert_eq!(f(&b["worst_case_found"]), f(&h["worst_case"]));
        // The white-box attacks: on the networks only, part of the worst case found.
        let white_box = min_of(&white, &b["protagonist"]);
        let without = f(&h["worst_case_without_white_box"]);
        if ["PyWake", "sensor-blind"].contains(&b["protagonist"].as_str()) {
            assert!(f(&h["white_box_worst_case"]).is_nan(), "{h:?}");
            assert_eq!(f(&h["worst_case"]), without, "{h:?}");
        } else {
            assert_eq!(f(&h["white_box_worst_case"]), white_box, "{h:?}");
            assert_eq!(f(&h["worst_case"]), without.min(white_box), "{h:?}");
        }
        let g = f(&h["best_response"]);
        if h["protagonist"] == "sensor-blind" {
            assert_eq!(g, blind[0], "a best response cannot move the blind plan");
        }
        assert!(g.is_finite() && g > -1.0 && g < 1.0, "{h:?}");
        assert_eq!(g, f(&b["best_response_gain"]));
        assert_eq!(f(&b["best_response_steps"]), exploit_steps as f64);
        // The worst case found without the white-box attacks takes the procedural noise at its
        // expected gain, the zoo's other columns as they are.
        let adversaries = min_of_except(&cmp, &b["protagonist"], "procedural");
        let procedural = f(&b["procedural_expected"]);
        assert!(procedural.is_finite(), "{b:?}");
        assert_eq!(without, adversaries.min(procedural).min(scripted).min(g));
        // The same number in the run's exploit.csv, for the model the role stands for.
        let dir = match h["protagonist"].as_str() {
            "procedural P0" | "PyWake" | "sensor-blind" => "arms-race",
            method => method,
        };
        // Three best responses per protagonist (replicates 0, 1, 2, each from its own seed):
        // the strongest is the best response, the weakest is reported beside it.
        let stored = read_csv(&out.join(dir).join("exploit.csv"));
        let mine: Vec<_> = stored
            .iter()
            .filter(|s| s["protagonist"] == h["model"])
            .collect();
        // The sensor-blind plan gets one: no adversary moves it (exploit::replicates_for).
        let expected: &[&str] = if h["protagonist"] == "sensor-blind" {
            &["0"]
        } else {
            &["0", "1", "2"]
        };
        let replicates: Vec<&str> = mine.iter().map(|s| s["replicate"].as_str()).collect();
        assert_eq!(replicates, expected, "{dir}/exploit.csv for {}", h["model"]);
        assert_eq!(f(&b["best_response_replicates"]), expected.len() as f64);
        let gains: Vec<f64> = mine.iter().map(|s| f(&s["mean_gain"])).collect();
        assert_eq!(gains.iter().copied().fold(f64::INFINITY, f64::min), g);
        assert_eq!(
            gains.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            f(&b["best_response_weakest_gain"])
        );
        let seeds: Vec<&str> = mine.iter().map(|s| s["seed"].as_str()).collect();
        assert!(
            seeds.iter().all(|s| *s == seeds[0]),
            "one run seed, derived per replicate"
        );
        if h["protagonist"] == "sensor-blind" {
            assert!(
                gains.iter().all(|&x| x == blind[0]),
                "no seed moves the blind plan"
            );
        }
        for s in &mine {
            check_mean_se(s);
        }
        // Each best response's learning curve: four points at 1/8, 1/4, 1/2 and 3/4 of its
        // 24 576 steps (whole updates of 3 072), then its end; its result is the lowest of
        // them (it keeps its strongest adversary), at the steps it names.
        let curves = read_csv(&out.join(dir).join("exploit_curves.csv"));
        for s in &mine {
            let c: Vec<_> = curves
                .iter()
                .filter(|c| {
                    c["protagonist"] == s["protagonist"] && c["replicate"] == s["replicate"]
                })
                .collect();
            let steps: Vec<&str> = c.iter().map(|c| c["steps"].as_str()).collect();
            assert_eq!(steps, ["3072", "6144", "12288", "18432", "24576"], "{s:?}");
            let lowest = c
                .iter()
                .map(|c| f(&c["mean_gain"]))
                .fold(f64::INFINITY, f64::min);
            assert_eq!(lowest, f(&s["mean_gain"]), "{s:?}");
            // The end's adversary on a tie, else the first checkpoint that found the lowest.
            let kept = if f(&c[4]["mean_gain"]) == lowest {
                c[4]
            } else {
                c.iter().find(|c| f(&c["mean_gain"]) == lowest).unwrap()
            };
            assert_eq!(kept["steps"], s["kept_steps"], "{s:?}");
            if h["protagonist"] == "sensor-blind" {
                assert!(c.iter().all(|c| f(&c["mean_gain"]) == blind[0]));
            }
        }
        // exploit_convergence.csv: at each checkpoint the lowest gain over those curves so
        // far, which at the end is the best response's.
        let conv = read_csv(&out.join("exploit_convergence.csv"));
        for steps in ["3072", "6144", "12288", "18432", "24576"] {
            let at: u64 = steps.parse().unwrap();
            let lowest = curves
                .iter()
                .filter(|c| c["protagonist"] == h["model"] && f(&c["steps"]) <= at as f64)
                .map(|c| f(&c["mean_gain"]))
                .fold(f64::INFINITY, f64::min);
            let row = conv
                .iter()
                .find(|c| c["protagonist"] == h["protagonist"] && c["steps"] == steps)
                .unwrap_or_else(|| panic!("no convergence row for {h:?} at {steps}"));
            assert_eq!(f(&row["min_gain"]), lowest, "{row:?}");
            assert_eq!(f(&row["min_gain_at_end"]), g, "{row:?}");
        }
    }
    let sums = read_csv(&out.join("replicates_summary.csv"));
    assert_eq!(sums.len(), 7 * 8, "7 roles × 8 metrics");
    assert!(sums.iter().all(|s| s["seeds"] == "1" || s["seeds"] == "0"));
    // The Nash zoo's meta-games: one per protagonist after P0, each mixture a distribution.
    for n in 1..3 {
        let m: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(format!("nash/meta/P{n}.json"))).unwrap(),
        )
        .unwrap();
        let w = m["environment_mixture"].as_array().unwrap();
        assert_eq!(w.len(), n + 1);
        let sum: f64 = w.iter().map(|v| v.as_f64().unwrap()).sum();
        assert!((sum - 1.0).abs() < 1e-12, "{m}");
    }
    // The best responses trained side by side equal one trained alone: Self-Play's, again
    // with `windarena exploit` in a copy of the run without its stored result.
    let sp = out.join("self-play");
    let alone = out.join("self-play-alone");
    std::fs::create_dir_all(alone.join("models")).unwrap();
    std::fs::copy(sp.join("manifest.json"), alone.join("manifest.json")).unwrap();
    for e in std::fs::read_dir(sp.join("models")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), alone.join("models").join(e.file_name())).unwrap();
    }
    let row = &read_csv(&sp.join("exploit.csv"))[0];
    let p = &row["protagonist"];
    let steps = exploit_steps.to_string();
    ok(&windarena(&[
        "exploit",
        alone.to_str().unwrap(),
        "--protagonist",
        p,
        "--steps",
        &steps,
    ]));
    let br = |d: &std::path::Path| {
        std::fs::read(d.join("exploit").join(format!("BR-{p}.safetensors"))).unwrap()
    };
    assert!(br(&sp) == br(&alone), "BR-{p} differs when trained alone");
    assert_eq!(
        row["mean_gain"],
        read_csv(&alone.join("exploit.csv"))[0]["mean_gain"]
    );
    // A comparison of Self-Play runs alone shows their P0 under the run's name: it learned
    // against A0, never against procedural noise alone.
    let cmp = windarena(&["compare", alone.to_str().unwrap(), "--json"]);
    ok(&cmp);
    let rows: Vec<serde_json::Value> = serde_json::from_slice(&cmp.stdout).unwrap();
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["protagonist"].as_str().unwrap())
        .collect();
    assert!(names.contains(&"self-play-alone P0"), "{names:?}");
    assert!(!names.contains(&"procedural P0"), "{names:?}");

    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    for needle in [
        "## Physics stage",
        "## Co-training and gauntlets",
        "## Cross-method comparison",
        "worst case",
        "## Headline over 1 seed",
        "worst case in the zoo",
        "best response",
        "### nash",
        "Nash mixture",
        "How far the best responses had converged",
    ] {
        assert!(md.contains(needle), "summary.md lacks {needle}");
    }
}

/// `windarena assemble` from the run's `comparison/headline.json` writes the run's own
/// `replicates.csv` and convergence to the byte; two sources make a two-seed table; its rows
/// split in two files and joined with `--merge` make the same table; sources with other
/// rows, or none, and a merged controller measured otherwise are refused with code 2 and
/// nothing written.
fn assemble_reproduces_the_replicates_table(out: &std::path::Path) {
    let asm = out.join("assembled");
    ok(&windarena(&[
        "assemble",
        "--out",
        asm.to_str().unwrap(),
        out.to_str().unwrap(),
    ]));
    for f in ["replicates.csv", "exploit_convergence.csv"] {
        assert_eq!(
            std::fs::read_to_string(asm.join(f)).unwrap(),
            std::fs::read_to_string(out.join(f)).unwrap(),
            "{f}"
        );
    }
    assert!(asm.join("pareto.png").is_file() && asm.join("headline.png").is_file());
    let file = out.join("comparison").join("headline.json");
    let two = out.join("assembled-2");
    ok(&windarena(&[
        "assemble",
        "--out",
        two.to_str().unwrap(),
        file.to_str().unwrap(),
        out.to_str().unwrap(),
    ]));
    let md = std::fs::read_to_string(two.join("summary.md")).unwrap();
    assert!(md.contains("## Headline over 2 seeds"), "{md}");
    // The same rows split between two files of the seed (two methods each, P0, PyWake and
    // the plan in both) and joined with --merge: the same table to the byte.
    let whole: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let half = |drop: [&str; 2]| {
        let mut h = whole.clone();
        h["rows"] = whole["rows"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|r| !drop.contains(&r["role"].as_str().unwrap()))
            .cloned()
            .collect();
        h
    };
    let (first, second) = (out.join("first-half.json"), out.join("second-half.json"));
    std::fs::write(&first, half(["self-play", "nash"]).to_string()).unwrap();
    std::fs::write(&second, half(["arms-race", "ssp"]).to_string()).unwrap();
    let merged = out.join("assembled-merged");
    let (first_s, second_s) = (first.to_str().unwrap(), second.to_str().unwrap());
    ok(&windarena(&[
        "assemble",
        "--out",
        merged.to_str().unwrap(),
        first_s,
        "--merge",
        second_s,
    ]));
    assert_eq!(
        std::fs::read_to_string(merged.join("replicates.csv")).unwrap(),
        std::fs::read_to_string(out.join("replicates.csv")).unwrap()
    );
    // Other rows: the first row renamed; a merged P0 measured otherwise.
    let mut other: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    other["rows"][0]["role"] = "something else".into();
    let other_path = out.join("other-headline.json");
    std::fs::write(&other_path, other.to_string()).unwrap();
    let mut other_p0 = half(["arms-race", "ssp"]);
    for r in other_p0["rows"].as_array_mut().unwrap() {
        if r["role"] == "procedural P0" {
            r["clean"] = 0.0.into();
        }
    }
    let other_p0_path = out.join("other-p0-headline.json");
    std::fs::write(&other_p0_path, other_p0.to_string()).unwrap();
    let refused = out.join("refused");
    for bad in [
        vec![file.to_str().unwrap(), other_path.to_str().unwrap()],
        vec![out.join("nothing-here").to_str().unwrap()],
        vec![first_s, "--merge", other_p0_path.to_str().unwrap()],
    ] {
        let mut args = vec!["assemble", "--out", refused.to_str().unwrap()];
        args.extend(bad);
        let r = windarena(&args);
        assert_eq!(
            r.status.code(),
            Some(2),
            "{}",
            String::from_utf8_lossy(&r.stderr)
        );
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(
            err.contains("other-headline.json")
                || err.contains("nothing-here")
                || (err.contains("other-p0-headline.json") && err.contains("procedural P0")),
            "{err}"
        );
        assert!(!refused.exists(), "nothing written");
    }
}

/// `paper --quick --methods ssp,self-play --exploit-steps 0 --out OUT`.
fn paper_ssp_and_self_play(out: &std::path::Path) -> std::process::Output {
    windarena(&[
        "paper",
        "--quick",
        "--methods",
        "ssp,self-play",
        "--exploit-steps",
        "0",
        "--out",
        out.to_str().unwrap(),
    ])
}

#[test]
fn paper_quick_trains_only_the_methods_asked_for() {
    let out = std::env::temp_dir().join(format!("windarena-paper-m-{}", std::process::id()));
    ok(&paper_ssp_and_self_play(&out));
    // SSP trains its own generation 0 when Arms Race is not there to share it.
    for m in ["ssp", "self-play"] {
        assert!(out.join(m).join("models").join("P0.safetensors").is_file());
        assert!(out.join(m).join("gauntlet.csv").is_file());
    }
    for m in ["arms-race", "nash"] {
        assert!(!out.join(m).exists(), "{m} was not asked for");
    }
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["methods"], serde_json::json!(["ssp", "self-play"]));
    assert_eq!(manifest["exploit_steps"], 0);
    assert!(
        !out.join("ssp").join("exploit").exists(),
        "no best responses with 0 steps"
    );
    let roles: Vec<String> = read_csv(&out.join("replicates.csv"))
        .iter()
        .map(|r| r["protagonist"].clone())
        .collect();
    assert!(roles.iter().any(|r| r.contains("ssp")), "{roles:?}");
    assert!(roles.iter().any(|r| r.contains("self-play")), "{roles:?}");
    assert!(
        !roles
            .iter()
            .any(|r| r.contains("arms-race") || r.contains("nash")),
        "{roles:?}"
    );
    assert_eq!(manifest["replicates"][0]["uninterrupted"], true);

    // A rerun on the same directory reuses every model: it adds a session to timing.json that
    // trained nothing and leaves the replicate's totals and results as they were.
    let train_s = manifest["replicates"][0]["train_wall_s"].clone();
    let before = std::fs::read_to_string(out.join("replicates.csv")).unwrap();
    ok(&paper_ssp_and_self_play(&out));
    let timing: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("timing.json")).unwrap()).unwrap();
    let sessions = timing["sessions"].as_array().unwrap();
    assert_eq!(sessions.len(), 2, "{timing}");
    assert_eq!(sessions[0]["reused_all"], false);
    assert_eq!(sessions[1]["reused_all"], true);
    assert_eq!(sessions[1]["resumed"], true);
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["replicates"][0]["train_wall_s"], train_s);
    assert_eq!(manifest["replicates"][0]["uninterrupted"], true);
    assert_eq!(
        before,
        std::fs::read_to_string(out.join("replicates.csv")).unwrap()
    );
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("Wall time per replicate"), "{md}");
    std::fs::remove_dir_all(&out).ok();

    let bad = windarena(&[
        "paper",
        "--quick",
        "--methods",
        "ssp,evolution",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--methods"));
    assert!(!out.exists(), "a bad argument writes nothing");
}
