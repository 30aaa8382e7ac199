//! `rl::sb3::import_ppo` against Stable-Baselines3 itself: the models and SB3's own deterministic
//! actions in `tests/data/sb3/` were made by `tools/reference/sb3_fixtures.py` (SB3 2.9.2).

use rl::sb3::import_ppo;
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/sb3")
        .join(name)
}

fn refused(name: &str) -> String {
    match import_ppo(&data(name)) {
        Ok(_) => panic!("{name} was imported"),
        Err(e) => e.to_string(),
    }
}

/// `tools/reference/sb3_fixtures.py`'s observations: `n` of `d` entries in [−1, 1], by the
/// same exact operations.
fn observations(n: usize, d: usize) -> Vec<Vec<f32>> {
    (0..n)
        .map(|i| {
            (0..d)
                .map(|j| {
                    let k = (i * 37 + j * 11 + (i * j) % 7) % 201;
                    (k as f64 / 100.0 - 1.0) as f32
                })
                .collect()
        })
        .collect()
}

#[test]
fn an_imported_policy_acts_as_sb3_predicts_and_values_as_its_critic() {
    let mut p = import_ppo(&data("ppo_mlp.zip")).unwrap();
    let want: serde_json::Value =
        serde_json::from_slice(&std::fs::read(data("ppo_mlp.json")).unwrap()).unwrap();
    let rows = |k: &str| -> Vec<Vec<f32>> { serde_json::from_value(want[k].clone()).unwrap() };
    let actions = rows("actions");
    let obs = observations(200, 88);
    let values: Vec<f32> = serde_json::from_value(want["values"].clone()).unwrap();
    assert_eq!(obs.len(), 200);
    assert_eq!(p.observation_space().dim(), 88);
    assert_eq!(p.action_space().dim(), 2);
    let mut a = [0.0f32; 2];
    let (mut clipped, mut worst) = (0, 0.0f32);
    for ((o, want_a), want_v) in obs.iter().zip(&actions).zip(&values) {
        p.act(o, &mut a);
        for (x, y) in a.iter().zip(want_a) {
            worst = worst.max((x - y).abs());
            clipped += (y.abs() == 1.0) as usize;
        }
        let v = p.value(o);
        assert!(
            (v - want_v).abs() < 1e-5,
            "value {v} against SB3's {want_v}"
        );
    }
    assert!(worst < 1e-5, "largest action difference {worst}");
    // The scaled head puts actions across the box and some on its edges: the clip is tested.
    assert!(clipped > 20 && clipped < 380, "{clipped} clipped actions");
}

#[test]
fn what_windarenas_network_cannot_be_is_refused_by_name() {
    for (name, says) in [
        ("ppo_relu.zip", "ReLU"),
        ("ppo_sde.zip", "gSDE"),
        ("ppo_cartpole.zip", "Discrete"),
    ] {
        let e = refused(name);
        assert!(e.contains(says), "{name}: {e}");
        assert!(e.contains(name), "{name}: the error names the file: {e}");
    }
    // Another observation size imports (the game's check names both sizes: `windarena audit`).
    let p = import_ppo(&data("ppo_pendulum.zip")).unwrap();
    assert_eq!(p.observation_space().dim(), 3);
    assert_eq!(p.action_space().low, vec![-2.0]);
}

#[test]
fn a_file_that_is_not_a_model_is_refused_not_a_panic() {
    let dir = std::env::temp_dir().join(format!("windarena-sb3-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let junk = dir.join("junk.zip");
    std::fs::write(&junk, b"not a zip").unwrap();
    assert!(import_ppo(&junk)
        .unwrap_err()
        .to_string()
        .contains("not a zip"));
    // A zip of the right entries with a truncated state dict.
    let bytes = std::fs::read(data("ppo_mlp.zip")).unwrap();
    let cut = dir.join("cut.zip");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    assert!(import_ppo(&cut).is_err());
    assert!(import_ppo(&dir.join("missing.zip"))
        .unwrap_err()
        .to_string()
        .contains("missing.zip"));
    std::fs::remove_dir_all(&dir).unwrap();
}
