//! Wake-added turbulence against the real DYNAMIKS 0.0.7
//! (docs/turbulence.md#wake-added-turbulence): the two-turbine episodes of
//! `dwm_dynamiks_turbulence.rs` (same site box, placement, zero yaw and the +20° ramp) with
//! DYNAMIKS' `IsotropicMannTurbulence` on a small committed hipersim box (`added_*.turb`,
//! isotropic, L = D/16, 32³ points spanning DYNAMIKS' 200 × 80 × 80 m, `scale_TI(1, 1)`), made by
//! `tools/reference/dynamiks_added_turbulence_reference.py`. Every DWM step is compared per
//! turbine: the waked rotor average (u, v, w) and power. Measured maxima: see
//! docs/turbulence.md#wake-added-turbulence (printed by the test with `--nocapture`).

use physics::dwm::added_turbulence::{synchronized_offsets, KM1, KM2};
use physics::dwm::{AddedTurbulence, DwmConfig, DwmFarm};
use physics::{Layout, Turbine};
use serde_json::Value;
use std::sync::Arc;
use turbulence::hawc2::hawc2_file_names;
use turbulence::{Boundary, FrozenField, MannSpectrum, TurbulenceBox};

const DIR: &str = "turbulence/dynamiks";
const RATED: f64 = 2.0e6;

fn json(name: &str) -> Value {
    let path = testdata::data_path(&format!("{DIR}/{name}"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn arr3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [0, 1, 2].map(|i| a[i].as_f64().unwrap())
}

/// A committed periodic box (Repeat on every axis), optionally with Mann parameters.
fn read_box(b: &Value, base: &str, spectrum: Option<MannSpectrum>) -> Arc<TurbulenceBox> {
    let n = arr3(&b["Nxyz"]).map(|v| v as usize);
    assert_eq!(b["double_xyz"], serde_json::json!([false, false, false]));
    let paths = hawc2_file_names(base).map(|f| testdata::data_path(&format!("{DIR}/{f}")));
    let mut boxed =
        TurbulenceBox::read_hawc2(paths, n, arr3(&b["dxyz"]), [Boundary::Repeat; 3]).unwrap();
    boxed.set_spectrum(spectrum);
    Arc::new(boxed)
}

/// Largest |difference| per turbine: (rotor average any component, step), (power, step).
type Worst = [[(f64, usize); 2]; 2];

/// Replays both episodes in lockstep on one site box and one added box; returns, per case, the
/// largest differences. `with_spectrum`: the site box carries its Mann parameters (our Ainslie
/// TI, 1.9e-6 relative off DYNAMIKS'), else DYNAMIKS' Ainslie TI 0.07 via `DwmConfig::ti`.
fn replay(with_spectrum: bool, ws_tol: f64, power_tol: f64) -> Vec<(&'static str, Worst)> {
    let meta = json("meta.json");
    let added_meta = json("added_meta.json");
    let (ws, wd) = (meta["ws"].as_f64().unwrap(), meta["wd"].as_f64().unwrap());
    let b = &meta["box"];
    let spectrum = with_spectrum.then(|| MannSpectrum {
        alpha_epsilon: b["alphaepsilon_scaled"].as_f64().unwrap(),
        length_scale: b["L"].as_f64().unwrap(),
        gamma: b["Gamma"].as_f64().unwrap(),
    });
    let site = read_box(b, "box_", spectrum);
    let field = FrozenField::new(site, ws, arr3(&meta["turbulence_offset"])).unwrap();
    let added_box = read_box(&added_meta["added_box"], "added_", None);
    assert_eq!(added_meta["km1"].as_f64(), Some(KM1));
    assert_eq!(added_meta["km2"].as_f64(), Some(KM2));
    let model = AddedTurbulence::new(Arc::clone(&added_box));
    let config = DwmConfig {
        ti: meta["ti"].as_f64().unwrap(),
        ..DwmConfig::default()
    };
    let cases = ["ramp20", "yaw0"];
    let mut farms = Vec::new();
    let mut refs = Vec::new();
    for case in cases {
        refs.push(testdata::read_rows(&format!(
            "{DIR}/added_episode_{case}.csv"
        )));
        let farm = DwmFarm::new(Turbine::v80(), Layout::paper(80.0), ws, wd, config.clone())
            .unwrap()
            .with_turbulence(field.clone())
            .unwrap()
            .with_added_turbulence(model.clone())
            .unwrap();
        farms.push(farm);
    }
    // The controlled and the baseline farm share the one added box.
    assert!(Arc::ptr_eq(
        farms[0].added_turbulence().unwrap().boxed(),
        farms[1].added_turbulence().unwrap().boxed()
    ));
    let n_steps = meta["n_steps"].as_u64().unwrap() as usize;
    assert!(refs.iter().all(|r| r.len() == n_steps + 1));
    let mut worst: Vec<Worst> = vec![[[(0.0, 0); 2]; 2]; cases.len()];
    let mut rows: Vec<_> = refs.iter().map(|r| r.iter()).collect();
    for n in 0..=n_steps {
        for (k, farm) in farms.iter_mut().enumerate() {
            let row = rows[k].next().unwrap();
            if n > 0 {
                farm.set_yaw_deg(&[row["yaw_0"], row["yaw_1"]]);
                farm.step();
            }
            assert_eq!(farm.time(), row["t"]);
            for i in 0..2 {
                let ctx = format!("{} step {n} (t = {} s) turbine {i}", cases[k], farm.time());
                let v = farm.rotor_velocity(i);
                for (c, name) in ["u", "v", "w"].iter().enumerate() {
                    let want = row[&format!("{name}_{i}")];
                    let e = (v[c] - want).abs();
                    assert!(e < ws_tol, "{ctx}: rotor {name} {} vs {want}", v[c]);
                    if e > worst[k][i][0].0 {
                        worst[k][i][0] = (e, n);
                    }
                }
                let (p, want) = (farm.power(i), row[&format!("power_{i}")]);
                assert!((0.0..=RATED).contains(&p), "{ctx}: power {p}");
                let e = (p - want).abs();
                assert!(e < power_tol, "{ctx}: power {p} W vs {want} W");
                assert!(e < 0.01 * RATED, "{ctx}: the issue's bound");
                if e > worst[k][i][1].0 {
                    worst[k][i][1] = (e, n);
                }
            }
        }
    }
    for (case, w) in cases.iter().zip(&worst) {
        eprintln!(
            "added turbulence, {case} (site box parameters attached: {with_spectrum}): \
             largest |difference| per turbine [(rotor average m/s, step), (power W, step)]: {w:?}"
        );
    }
    // The added turbulence matters here: the mean waked power differs from the episode
    // without it (episode_yaw0.csv) by more than the tolerance.
    let plain = testdata::read_rows(&format!("{DIR}/episode_yaw0.csv"));
    let mean = |rows: &[std::collections::HashMap<String, f64>]| {
        rows[1..].iter().map(|r| r["power_1"]).sum::<f64>() / n_steps as f64
    };
    let shift = mean(&plain) - mean(&refs[1]);
    assert!(shift > 1e3, "mean P2 shift {shift} W");
    cases.iter().copied().zip(worst).collect()
}

#[test]
fn added_turbulence_matches_dynamiks_with_its_ainslie_ti() {
    replay(false, 1e-9, 1e-4);
}

#[test]
fn added_turbulence_matches_dynamiks_with_the_box_parameters() {
    replay(true, 1e-4, 20.0);
}

#[test]
fn synchronized_offsets_are_numpys() {
    let m = json("added_meta.json");
    let want: Vec<Vec<u64>> = m["synchronized_ioffsets_seed1_nwt2"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| {
            a.as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_u64().unwrap())
                .collect()
        })
        .collect();
    let got = synchronized_offsets(1, 2);
    for (axis, row) in want.iter().enumerate() {
        for (wt, &v) in row.iter().enumerate() {
            assert_eq!(got[wt][axis] as u64, v, "axis {axis} turbine {wt}");
        }
    }
}
