//! `windarena audit` (issue "Audit any controller") on a tiny run: a run protagonist's card is
//! its row of `compare` and `exploit` with the same seeds and budget, number for number; the
//! sensor-blind plan's card sits on the floor; a policy file is audited in a run's game; bad
//! input is one line naming the problem, exit 2, nothing written.

use crate::common::{ok, train_tiny, windarena};
use serde_json::Value;

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn a_run_protagonists_card_is_its_row_of_compare_and_exploit() {
    let root = std::env::temp_dir().join(format!("windarena-audit-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let dir = root.join("ar");
    ok(&train_tiny("arms-race", "4", &dir));
    let d = dir.to_str().unwrap();
    let cmp_out = root.join("cmp");
    // The run's best protagonist, as compare selects it.
    let out = windarena(&["compare", d, "--out", cmp_out.to_str().unwrap(), "--json"]);
    ok(&out);
    let rows: Vec<Value> = serde_json::from_slice(&out.stdout).unwrap();
    let best = rows[0]["protagonist"].as_str().unwrap().to_string();
    let id = best.rsplit(' ').next().unwrap().to_string();
    assert!(id.starts_with('P'), "{best}");
    let row = rows[0].clone();
    assert!(row["best_response"].is_null(), "no best response yet");
    let out = windarena(&[
        "exploit",
        d,
        "--protagonist",
        &id,
        "--steps",
        "1024",
        "--replicates",
        "2",
        "--json",
    ]);
    ok(&out);
    let exploit: Value = serde_json::from_slice(&out.stdout).unwrap();
    // compare's row with its best response: what compare would print now.
    let best_response = f(&exploit["mean_gain"]);
    let row_worst = f(&row["worst_case_found"]).min(best_response);

    let out = windarena(&[
        "audit",
        &format!("{d}:{id}"),
        "--exploit-steps",
        "1024",
        "--exploit-replicates",
        "2",
        "--json",
    ]);
    ok(&out);
    let card: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(card["schema"], 2);
    assert_eq!(card["name"], id.as_str());
    assert_eq!(f(&card["clean"]["mean"]), f(&row["clean"]));
    assert_eq!(
        f(&card["procedural_expected"]),
        f(&row["procedural_expected"])
    );
    let scripted = card["scripted"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| f(&l["mean"]))
        .fold(f64::INFINITY, f64::min);
    assert_eq!(scripted, f(&row["scripted_worst_case"]));
    let white_box: Vec<f64> = card["white_box"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| f(&l["mean"]))
        .collect();
    assert_eq!(white_box.len(), 2, "mad and critic on a network");
    assert_eq!(
        white_box.iter().copied().fold(f64::INFINITY, f64::min),
        f(&row["white_box_worst_case"])
    );
    let brs: Vec<f64> = card["best_responses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| f(&l["mean"]))
        .collect();
    assert_eq!(brs.len(), 2);
    assert_eq!(
        brs.iter().copied().fold(f64::INFINITY, f64::min),
        best_response
    );
    assert_eq!(
        card["zoo"].as_array().unwrap().len(),
        1,
        "the run's adversary"
    );
    assert_eq!(f(&card["worst_case_found"]), row_worst);
    // The 10th percentile is of the draws, at or below their mean.
    let draws = card["procedural_draws"].as_array().unwrap();
    assert_eq!(draws.len(), 20);
    assert!(f(&card["procedural_p10"]) <= f(&card["procedural_expected"]));
    let audit_dir = dir.join("audit").join(&id);
    for file in ["audit.md", "audit.json", "audit.png"] {
        assert!(audit_dir.join(file).is_file(), "{file}");
    }
    let md = std::fs::read_to_string(audit_dir.join("audit.md")).unwrap();
    assert!(md.contains("**worst case found**"), "{md}");

    // The blind plan: nothing moves it, so its worst case found is the floor.
    let out = windarena(&[
        "audit",
        "sensor-blind",
        "--run",
        d,
        "--exploit-steps",
        "0",
        "--json",
    ]);
    ok(&out);
    let blind: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(f(&blind["worst_case_found"]), f(&blind["floor"]));
    assert_eq!(f(&blind["position"]), 0.0);
    assert_eq!(f(&blind["floor"]), f(&card["floor"]), "one game, one floor");
    assert!(
        blind["white_box"].as_array().unwrap().is_empty(),
        "no network, no white-box attack"
    );

    // Under two threat models: the run's own plays in the run (its card as above); the other
    // in a world of its own, where the protagonist plays as its policy file, without the zoo.
    let out = windarena(&[
        "audit",
        &format!("{d}:{id}"),
        "--threat-models",
        "zero,adversary",
        "--exploit-steps",
        "0",
        "--json",
    ]);
    ok(&out);
    let cards: Vec<Value> = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(cards.len(), 2);
    assert_eq!(
        [&cards[0]["errors_start"], &cards[1]["errors_start"]],
        ["zero", "adversary"]
    );
    assert_eq!(cards[0]["scripted"], card["scripted"]);
    assert_eq!(cards[0]["zoo"].as_array().unwrap().len(), 1);
    assert!(cards[1]["zoo"].as_array().unwrap().is_empty());
    assert_eq!(cards[1]["name"], format!("file-{id}").as_str());
    // Clean sensors know no threat model: the file plays as the run's protagonist.
    assert_eq!(f(&cards[1]["clean"]["mean"]), f(&card["clean"]["mean"]));
    let adversary_world = audit_dir.join("errors-adversary");
    let m: Value = serde_json::from_str(
        &std::fs::read_to_string(adversary_world.join("manifest.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(m["command"], "audit");
    assert_eq!(m["config"]["env"]["errors"]["start"], "adversary");
    assert!(
        audit_dir.join("audit.md").is_file(),
        "one page of both cards"
    );

    // A Stable-Baselines3 .zip, imported without Python, kept beside the card as `policy` and
    // audited as that file: its card is the file's.
    let sb3 = |name: &str| {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../rl/tests/data/sb3")
            .join(name)
            .to_str()
            .unwrap()
            .to_string()
    };
    let (zip, zip_out, file_out) = (sb3("ppo_mlp.zip"), root.join("sb3"), root.join("sb3-file"));
    let card_of = |controller: &str, out: &std::path::Path| -> Value {
        let out = windarena(&[
            "audit",
            controller,
            "--run",
            d,
            "--exploit-steps",
            "0",
            "--out",
            out.to_str().unwrap(),
            "--json",
        ]);
        ok(&out);
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let from_zip = card_of(&zip, &zip_out);
    assert_eq!(from_zip["controller"], zip.as_str());
    for ext in ["json", "safetensors"] {
        assert!(
            zip_out.join("policy").with_extension(ext).is_file(),
            "{ext}"
        );
    }
    let from_file = card_of(zip_out.join("policy").to_str().unwrap(), &file_out);
    for k in [
        "clean",
        "procedural_expected",
        "scripted",
        "worst_case_found",
    ] {
        assert_eq!(from_zip[k], from_file[k], "{k}");
    }

    // Bad input: one line, exit 2, nothing written.
    let nowhere = root.join("nowhere");
    let robust = ["--robust-observation", "--out", nowhere.to_str().unwrap()];
    let stem_json = dir.join("models").join(&id).with_extension("json");
    let not_policy = root.join("not-a-policy");
    std::fs::write(not_policy.with_extension("json"), "{}").unwrap();
    std::fs::write(not_policy.with_extension("safetensors"), "junk").unwrap();
    let junk_zip = root.join("junk.zip").to_str().unwrap().to_string();
    std::fs::write(&junk_zip, "junk").unwrap();
    let (relu, discrete, pendulum) = (
        sb3("ppo_relu.zip"),
        sb3("ppo_cartpole.zip"),
        sb3("ppo_pendulum.zip"),
    );
    let nowhere_s = nowhere.to_str().unwrap();
    let (p9, a1, run_p) = (format!("{d}:P9"), format!("{d}:A1"), format!("{d}:{id}"));
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["audit", &p9], "has 2 protagonists"),
        (vec!["audit", &a1], "expected DIR:P<n>"),
        (vec!["audit", "model.zip"], "no such file"),
        (vec!["audit", &junk_zip, "--out", nowhere_s], "not a zip"),
        (vec!["audit", &relu, "--out", nowhere_s], "ReLU"),
        (vec!["audit", &discrete, "--out", nowhere_s], "Discrete"),
        (
            vec!["audit", &pendulum, "--run", d, "--out", nowhere_s],
            "reads 3 observation entries",
        ),
        (vec!["audit", "/nonexistent/policy"], "must both exist"),
        (
            [vec!["audit", stem_json.to_str().unwrap()], robust.to_vec()].concat(),
            "observation entries",
        ),
        (
            vec![
                "audit",
                not_policy.to_str().unwrap(),
                "--out",
                nowhere.to_str().unwrap(),
            ],
            "not a windarena policy",
        ),
        (
            vec!["audit", &run_p, "--errors-start", "adversary"],
            "plays in",
        ),
        (
            vec!["audit", "pywake", "--run", "/nonexistent"],
            "not a run directory",
        ),
    ];
    for (args, says) in cases {
        let out = windarena(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(!nowhere.exists(), "{args:?} wrote {}", nowhere.display());
    }
    let _ = std::fs::remove_dir_all(&root);
}
