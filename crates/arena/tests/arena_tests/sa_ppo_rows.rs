//! SA-PPO's rows in the comparison: a run trained with `--sa-ppo-kappa` beside a plain one
//! gives its own rows (its selected protagonist under its directory's name, and `SA-PPO P0`,
//! SA-PPO the baseline), each playing its own run's network; runs of one name are refused;
//! `paper --sa-ppo-kappa` takes only a finite κ ≥ 0.

use crate::common::{ok, train_args, windarena};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    std::env::temp_dir().join(format!("windarena-sa-ppo-rows-{}", std::process::id()))
}

/// Train an Arms Race run of one generation (P0, A0, P1, A1 on one 2 × 512 rollout each) into
/// `dir`, with SA-PPO's κ if given.
fn train(dir: &Path, kappa: Option<&str>) {
    let mut args = train_args("arms-race", 2, 1024, "5", dir);
    if let Some(k) = kappa {
        args.extend(["--sa-ppo-kappa".into(), k.into()]);
    }
    ok(&windarena(
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
    ));
}

/// The mean clean gain of model `name` in the gauntlet `compare` stored in `dir`.
fn gauntlet_clean(dir: &Path, name: &str) -> f64 {
    let g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("gauntlet.json")).unwrap()).unwrap();
    let pos = |key: &str, n: &str| {
        g[key]
            .as_array()
            .unwrap()
            .iter()
            .position(|x| x == n)
            .unwrap_or_else(|| panic!("{n} in {key}"))
    };
    let gains: Vec<f64> = g["gains"][pos("rows", name)][pos("cols", "clean")]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    gains.iter().sum::<f64>() / gains.len() as f64
}

#[test]
fn an_sa_ppo_run_has_its_own_rows_beside_a_plain_one() {
    let root = root();
    let plain = root.join("plain").join("arms-race");
    let sa = root.join("sa").join("arms-race+sa-ppo");
    train(&plain, None);
    train(&sa, Some("0.5"));
    let out = windarena(&[
        "compare",
        plain.to_str().unwrap(),
        sa.to_str().unwrap(),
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
    assert_eq!(names.len(), 6, "{names:?}");
    assert!(names[0].starts_with("arms-race P"), "{names:?}");
    assert!(names[1].starts_with("arms-race+sa-ppo P"), "{names:?}");
    assert_eq!(
        names[2..],
        ["procedural P0", "SA-PPO P0", "PyWake", "sensor-blind"]
    );
    // Each P0 row plays its own run's P0: its clean gain is that run's gauntlet's.
    let clean = |name: &str| {
        rows.iter().find(|r| r["protagonist"] == name).unwrap()["clean"]
            .as_f64()
            .unwrap()
    };
    assert_eq!(clean("procedural P0"), gauntlet_clean(&plain, "P0"));
    assert_eq!(clean("SA-PPO P0"), gauntlet_clean(&sa, "P0"));
    assert_ne!(clean("procedural P0"), clean("SA-PPO P0"));
    // The headline names the SA-PPO baseline's model P0, like the procedural one.
    let headline: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("comparison").join("headline.json")).unwrap(),
    )
    .unwrap();
    let sa_p0 = headline["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["role"] == "SA-PPO P0")
        .unwrap_or_else(|| panic!("{headline}"));
    assert_eq!(sa_p0["model"], "P0");

    // Two runs of one directory name could not be told apart in the table: refused by name.
    let twin = root.join("twin").join("arms-race");
    std::fs::create_dir_all(twin.parent().unwrap()).unwrap();
    std::os::unix::fs::symlink(&plain, &twin).unwrap();
    let out = windarena(&["compare", plain.to_str().unwrap(), twin.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("both named arms-race"), "{err}");
}

#[test]
fn paper_refuses_a_negative_kappa_and_writes_nothing() {
    let out_dir = root().join("paper-negative");
    for bad in ["-0.1", "nan", "inf"] {
        let out = windarena(&[
            "paper",
            "--quick",
            &format!("--sa-ppo-kappa={bad}"),
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains("--sa-ppo-kappa"),
            "{bad}"
        );
        assert!(!out_dir.exists(), "{bad}");
    }
}

#[test]
fn paper_refuses_variants_of_outside_the_methods_and_writes_nothing() {
    let out_dir = root().join("paper-variants-of");
    let o = out_dir.to_str().unwrap();
    let cases: [(&[&str], &str); 2] = [
        (
            &[
                "--methods",
                "arms-race",
                "--sa-ppo-kappa",
                "0.3",
                "--variants-of",
                "ssp",
            ],
            "ssp is not one of --methods",
        ),
        (&["--variants-of", "arms-race"], "give one of them"),
    ];
    for (flags, says) in cases {
        let mut a = vec!["paper", "--quick", "--out", o];
        a.extend_from_slice(flags);
        let out = windarena(&a);
        assert_eq!(out.status.code(), Some(2), "{flags:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--variants-of") && err.contains(says), "{err}");
        assert!(!out_dir.exists(), "{flags:?}");
    }
}
