//! A run directory tells the truth about its models: a resume with other settings is refused
//! (exit 2, the differing keys named, not a byte changed), a manifest that does not parse is
//! reported and kept, `--generations` may grow but not shrink, and a run trained on a custom
//! turbine is evaluated on that turbine.

use crate::common::{ok, train_args, windarena};
use eval::frozen::load;
use eval::gauntlet::{episode_gain, Agent, Opponent};
use eval::{run_farm, RunFarm};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn root(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("windarena-rundir-{}-{name}", std::process::id()))
}

/// Every file below `dir` with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.insert(p.clone(), std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

fn train(
    method: &str,
    generations: u32,
    steps: u32,
    seed: &str,
    dir: &Path,
) -> std::process::Output {
    let args = train_args(method, generations, steps, seed, dir);
    windarena(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

#[test]
fn a_resume_with_other_settings_is_refused_and_changes_nothing() {
    let dir = root("ssp");
    ok(&train("ssp", 2, 2048, "7", &dir));
    let before = snapshot(&dir);
    for (generations, steps, seed, needles) in [
        (2, 2048, "9", vec!["seed: 7 → 9"]),
        (2, 1024, "7", vec!["steps: 2048 → 1024"]),
        (2, 1024, "9", vec!["seed", "steps"]),
    ] {
        let out = train("ssp", generations, steps, seed, &dir);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
        assert!(err.contains("manifest.json"), "{err}");
        for n in needles {
            assert!(err.contains(n), "`{n}` not in: {err}");
        }
        assert_eq!(snapshot(&dir), before, "the run directory changed");
    }
    // Another method or farm is another configuration too.
    let out = train("arms-race", 2, 2048, "7", &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("method"));
    let mut args = train_args("ssp", 2, 2048, "7", &dir);
    args.extend(["--layout".into(), "3x1".into()]);
    let out = windarena(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("layout"));
    // Fewer generations would leave models the manifest does not list: refused.
    let out = train("ssp", 1, 2048, "7", &dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--generations"), "{err}");
    assert_eq!(snapshot(&dir), before, "the run directory changed");
    // The same settings resume (nothing to train); more generations extend the run.
    ok(&train("ssp", 2, 2048, "7", &dir));
    ok(&train("ssp", 3, 2048, "7", &dir));
    assert!(dir.join("models/P2.json").is_file() && dir.join("models/A2.json").is_file());
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["config"]["generations"], 3);
    assert_eq!(m["protagonists"].as_array().unwrap().len(), 3);
}

#[test]
fn a_corrupt_manifest_is_reported_and_kept() {
    let dir = root("corrupt");
    ok(&train("arms-race", 1, 1024, "3", &dir));
    let manifest = dir.join("manifest.json");
    std::fs::write(&manifest, "{ not json").unwrap();
    let before = snapshot(&dir);
    let out = train("arms-race", 1, 1024, "3", &dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains(&*manifest.to_string_lossy()),
        "names the file: {err}"
    );
    let out = windarena(&["gauntlet", dir.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("manifest.json"),
        "{err}"
    );
    assert_eq!(snapshot(&dir), before, "the manifest was overwritten");
    // Valid JSON whose config is not a run's is refused the same way.
    std::fs::write(&manifest, r#"{"config": {"method": "zigzag"}}"#).unwrap();
    let out = train("arms-race", 1, 1024, "3", &dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("config"), "{err}");
    assert_eq!(
        std::fs::read_to_string(&manifest).unwrap(),
        r#"{"config": {"method": "zigzag"}}"#
    );
}

/// A 100 m turbine rated 3 MW: another power curve, diameter and layout spacing than the V80.
const TOY: &str = r#"
name = "Toy100"
diameter_m = 100.0
hub_height_m = 90.0
ws_m_s = [3.0, 4.0, 6.0, 8.0, 10.0, 12.0, 25.0]
power_w = [0.0, 120000.0, 600000.0, 1400000.0, 2500000.0, 3000000.0, 3000000.0]
ct = [0.85, 0.84, 0.82, 0.80, 0.75, 0.60, 0.08]
"#;

#[test]
fn a_run_on_a_custom_turbine_is_trained_and_evaluated_on_it() {
    let dir = root("toy");
    let file = root("toy.toml");
    std::fs::write(&file, TOY).unwrap();
    let mut args = train_args("arms-race", 1, 1024, "5", &dir);
    args.extend(["--turbine".into(), file.to_string_lossy().into_owned()]);
    ok(&windarena(
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
    ));
    // The manifest records the table itself; the paper layout is 7 D of this turbine.
    let farm = run_farm(&dir).unwrap();
    let toy = physics::Turbine::from_toml_str(TOY).unwrap();
    assert_eq!(farm.turbine, toy);
    assert_eq!(farm.layout.x(), &[0.0, 700.0]);
    // The gauntlet's cells are episodes on the toy farm, not on the V80 one.
    let out = windarena(&["gauntlet", dir.to_str().unwrap(), "--json"]);
    ok(&out);
    let cells: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
    let cell = |p: &str, e: &str| -> f64 {
        let c = cells
            .iter()
            .find(|c| c["protagonist"] == p && c["environment"] == e)
            .unwrap_or_else(|| panic!("no cell {p} × {e}"));
        c["mean"].as_f64().unwrap()
    };
    let p0 = Agent::Net(Box::new(load(&dir.join("models/P0")).unwrap()));
    let v80 = RunFarm::default();
    for (name, agent) in [("PyWake", Agent::PyWake), ("P0", p0)] {
        let mean = |f: &RunFarm| {
            (0..5)
                .map(|k| episode_gain(f, &agent, &Opponent::Clean, k).unwrap())
                .sum::<f64>()
                / 5.0
        };
        let (on_toy, on_v80) = (mean(&farm), mean(&v80));
        assert_eq!(cell(name, "clean"), on_toy, "{name}: the gauntlet's cell");
        assert!(
            (on_toy - on_v80).abs() > 1e-6,
            "{name}: the toy farm must play differently ({on_toy} vs {on_v80})"
        );
    }
}

#[test]
fn the_persistent_attacker_runs_through_training_and_evaluation() {
    let dir = root("persistent");
    let mut args = train_args("arms-race", 1, 1024, "4", &dir);
    args.extend(["--errors-start".into(), "adversary".into()]);
    ok(&windarena(
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
    ));
    let farm = run_farm(&dir).unwrap();
    assert_eq!(farm.env.errors.start, env::ErrorStart::Adversary);
    // The run's gauntlet plays A0 as a persistent attacker: its cells are the episodes under
    // that threat model, not the paper's.
    let out = windarena(&["gauntlet", dir.to_str().unwrap(), "--json"]);
    ok(&out);
    let cells: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
    let cell = cells
        .iter()
        .find(|c| c["protagonist"] == "P0" && c["environment"] == "A0")
        .unwrap()["mean"]
        .as_f64()
        .unwrap();
    let p0 = Agent::Net(Box::new(load(&dir.join("models/P0")).unwrap()));
    let a0 = Opponent::Adversary(Box::new(load(&dir.join("models/A0")).unwrap()));
    let mean = |f: &RunFarm| {
        (0..5)
            .map(|k| episode_gain(f, &p0, &a0, k).unwrap())
            .sum::<f64>()
            / 5.0
    };
    assert_eq!(cell, mean(&farm));
    let paper_threat = RunFarm {
        env: env::EnvConfig::default(),
        ..farm.clone()
    };
    assert_ne!(
        cell,
        mean(&paper_threat),
        "the threat model changes the episodes"
    );
    // Self-Play's simultaneous game trains in it too: its episodes open with the adversary's
    // moves on the readings before control starts.
    let sp = root("persistent-sp");
    let mut args = train_args("self-play", 1, 2048, "4", &sp);
    args.extend(["--errors-start".into(), "adversary".into()]);
    ok(&windarena(
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
    ));
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sp.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["config"]["env"]["errors"]["start"], "adversary");
    assert!(sp.join("models/P0.safetensors").is_file());
}
