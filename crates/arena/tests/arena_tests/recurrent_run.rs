//! `train --recurrent`: protagonists with memory (a GRU before the actor MLP) on a tiny budget.
//! The run records its setting and is named by it in a comparison (`GRU P0`); its networks
//! carry GRU tensors (its adversaries none) and learn otherwise than a plain run's; a rerun
//! resumes without training; another setting is refused by name; every evaluation of it,
//! the white-box attacks included, gives finite numbers; `train --recurrent` with SA-PPO's κ
//! is a usage error that writes nothing (in `paper` they are runs of their own).

use crate::common::{ok, train_args, windarena};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    std::env::temp_dir().join(format!("windarena-recurrent-run-{}", std::process::id()))
}

fn run(args: &[String]) -> std::process::Output {
    windarena(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

/// Arms Race of two generations (P0, A0, P1, A1 on one 2 × 512 rollout each) into `dir`.
fn args(dir: &Path, extra: &[&str]) -> Vec<String> {
    let mut a = train_args("arms-race", 2, 1024, "5", dir);
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

/// The tensor names of model `stem` of run `dir` (from its safetensors header).
fn tensors(dir: &Path, stem: &str) -> Vec<String> {
    let bytes = std::fs::read(dir.join("models").join(format!("{stem}.safetensors"))).unwrap();
    let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    let header: serde_json::Value = serde_json::from_slice(&bytes[8..8 + n]).unwrap();
    header
        .as_object()
        .unwrap()
        .keys()
        .filter(|k| *k != "__metadata__")
        .cloned()
        .collect()
}

fn models(dir: &Path) -> Vec<(PathBuf, Vec<u8>, std::time::SystemTime)> {
    let mut v: Vec<_> = std::fs::read_dir(dir.join("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            let m = std::fs::metadata(&p).unwrap().modified().unwrap();
            (p.clone(), std::fs::read(&p).unwrap(), m)
        })
        .collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

#[test]
fn a_recurrent_run_trains_resumes_and_is_compared() {
    let root = root();
    let plain = root.join("plain").join("arms-race");
    let gru = root.join("gru").join("arms-race+gru");
    ok(&run(&args(&plain, &[])));
    ok(&run(&args(&gru, &["--recurrent"])));

    // The setting is recorded; a plain run's manifest has no `recurrent` at all.
    let manifest = |d: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("manifest.json")).unwrap()).unwrap()
    };
    assert_eq!(
        manifest(&gru)["config"]["recurrent"],
        serde_json::json!({"hidden": 64, "seq_len": 16})
    );
    assert!(manifest(&plain)["config"].get("recurrent").is_none());
    let cfg = eval::read_run_config(&gru).unwrap().unwrap();
    assert_eq!(cfg.recurrent, Some(rl::RecurrentConfig::default()));
    assert_eq!(cfg.run_name(), "arms-race+gru");

    // Protagonists with memory, adversaries without.
    for p in ["P0", "P1"] {
        let t = tensors(&gru, p);
        for name in rl::checkpoint::GRU_TENSORS {
            assert!(t.iter().any(|k| k == name), "{p}: {t:?}");
        }
        let f = rl::FrozenPolicy::load(gru.join("models").join(p)).unwrap();
        assert!(f.is_recurrent(), "{p}");
        assert_eq!(f.hidden_state().len(), 64);
    }
    for a in ["A0", "A1"] {
        assert!(!tensors(&gru, a).iter().any(|k| k.contains("gru")), "{a}");
    }
    assert!(!tensors(&plain, "P0").iter().any(|k| k.contains("gru")));
    let p0 = |d: &Path| std::fs::read(d.join("models/P0.safetensors")).unwrap();
    assert_ne!(p0(&plain), p0(&gru), "memory changes how P0 learns");

    // A rerun with the same settings resumes: nothing is trained or rewritten.
    let before = models(&gru);
    ok(&run(&args(&gru, &["--recurrent"])));
    assert_eq!(models(&gru), before, "no model retrained");

    // Another setting is refused by name, and nothing changes.
    for (dir, extra, key) in [
        (&gru, &[][..], "recurrent"),
        (
            &gru,
            &["--recurrent", "--recurrent-hidden", "32"][..],
            "recurrent.hidden",
        ),
        (&plain, &["--recurrent"][..], "recurrent"),
    ] {
        let out = run(&args(dir, extra));
        assert!(!out.status.success(), "{extra:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(key), "{extra:?}: {err}");
    }
    assert_eq!(models(&gru), before);

    // The comparison plays the recurrent networks: their rows, white-box attacks included,
    // are finite, and its P0 is told apart from the feed-forward one.
    let out = windarena(&[
        "compare",
        plain.to_str().unwrap(),
        gru.to_str().unwrap(),
        "--out",
        root.join("comparison").to_str().unwrap(),
        "--json",
    ]);
    ok(&out);
    let rows: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["protagonist"].as_str().unwrap())
        .collect();
    assert!(names[0].starts_with("arms-race P"), "{names:?}");
    assert!(names[1].starts_with("arms-race+gru P"), "{names:?}");
    assert_eq!(names[2..4], ["procedural P0", "GRU P0"], "{names:?}");
    for r in &rows {
        let name = r["protagonist"].as_str().unwrap();
        let mut keys = vec![
            "clean",
            "procedural_expected",
            "scripted_worst_case",
            "worst_case",
        ];
        if name.contains('P') && !name.starts_with("PyWake") {
            keys.push("white_box_worst_case");
            keys.push("worst_case_found");
        }
        for k in keys {
            let v = r[k].as_f64();
            assert!(v.is_some_and(f64::is_finite), "{name} {k}: {}", r[k]);
        }
    }
    let clean =
        |name: &str| rows.iter().find(|r| r["protagonist"] == name).unwrap()["clean"].as_f64();
    assert_ne!(clean("procedural P0"), clean("GRU P0"));
}

#[test]
fn memory_with_sa_ppo_is_a_usage_error_that_writes_nothing() {
    let dir = root().join("with-sa-ppo");
    let out = run(&args(&dir, &["--recurrent", "--sa-ppo-kappa", "0.5"]));
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--recurrent") && err.contains("--sa-ppo-kappa"),
        "{err}"
    );
    assert!(!dir.exists());
    // A chunk that does not divide the rollout, or the GRU's settings without the GRU.
    for extra in [
        &["--recurrent", "--recurrent-seq-len", "24"][..],
        &["--recurrent-hidden", "32"][..],
    ] {
        let out = run(&args(&dir, extra));
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        assert!(!dir.exists(), "{extra:?}");
    }
}
