//! The turbulent DWM farm against the real DYNAMIKS 0.0.7 in a hipersim Mann box
//! (docs/turbulence.md#the-dynamiks-reference-episode). Both sides read the same HAWC2
//! float32 files (`crates/testdata/data/turbulence/dynamiks/`, made by
//! `tools/reference/dynamiks_turbulence_reference.py`), and every DWM step of a 455-step
//! episode (t = 0…2275 s: WindGym's 175 s spin-up, 10 uncontrolled and 200 controlled agent
//! steps of 10 s) is compared per turbine, for two farms that share the box as WindGym's
//! controlled and baseline farms do: the upstream turbine yawed from 0 to +20° at 1° per DWM
//! step from t = 280 s (`episode_ramp20.csv`), and zero yaw throughout (`episode_yaw0.csv`).
//!
//! Measured (2026-12-19, release build), both cases, the largest difference over all steps:
//!
//! * the free-stream rotor average, 5.0e-12 m/s (the CSV's 12 digits);
//! * with the box's Mann parameters attached (our theoretical TI, 0.0700000130, is 1.9e-6
//!   relative above hipersim's 0.07, which sets every wake's eddy viscosity): the waked rotor
//!   average 1.9e-6 m/s (downstream u; the unwaked upstream rotor 5e-12), power 0.17 W;
//! * with DYNAMIKS' Ainslie TI itself (0.07 through `DwmConfig::ti`, the box without
//!   parameters): the waked rotor average 5.1e-12 m/s, power 5.1e-7 W, i.e. exact to the
//!   printed digits. So the whole residual is the TI's last digits, nothing in the DWM model.
//!
//! The tolerances keep at least 50× margin (200× for the exact-TI replay); the acceptance bound
//! of issue 17, 1 % of rated power (20 kW), is checked too and is a thousand times wider.

use physics::dwm::rotor::CGI7;
use physics::dwm::{DwmConfig, DwmFarm};
use physics::{Layout, Turbine};
use serde_json::Value;
use std::collections::HashMap;
use std::sync::Arc;
use turbulence::hawc2::hawc2_file_names;
use turbulence::{Boundary, FrozenField, MannSpectrum, TurbulenceBox};

const DIR: &str = "turbulence/dynamiks";
/// Free-stream rotor average (box sampling and advection only), any component (m/s).
const FREE_TOL: f64 = 1e-9;
const RATED: f64 = 2.0e6;

/// Tolerances on the waked rotor average (any component, m/s) and on power (W).
#[derive(Clone, Copy)]
struct Tol {
    ws: f64,
    power: f64,
}
/// The box with its Mann parameters: our Ainslie TI is 1.9e-6 relative off DYNAMIKS'.
const TOL_SPECTRUM: Tol = Tol {
    ws: 1e-4,
    power: 20.0,
};
/// DYNAMIKS' Ainslie TI: the same arithmetic up to rounding.
const TOL_EXACT_TI: Tol = Tol {
    ws: 1e-9,
    power: 1e-4,
};

fn meta() -> Value {
    let path = testdata::data_path(&format!("{DIR}/meta.json"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn arr3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [0, 1, 2].map(|i| a[i].as_f64().unwrap())
}

/// The committed box, read as DYNAMIKS reads it (`MannTurbulenceField.from_hawc2`; periodic:
/// Repeat on every axis), with the scaled αε and the box's L and Γ attached (they set only the
/// TI) if `with_spectrum`.
fn reference_box(meta: &Value, with_spectrum: bool) -> Arc<TurbulenceBox> {
    let b = &meta["box"];
    let n = arr3(&b["Nxyz"]).map(|v| v as usize);
    let spacing = arr3(&b["dxyz"]);
    assert_eq!(b["double_xyz"], serde_json::json!([false, false, false]));
    let paths = hawc2_file_names("box_").map(|f| testdata::data_path(&format!("{DIR}/{f}")));
    let mut boxed = TurbulenceBox::read_hawc2(paths, n, spacing, [Boundary::Repeat; 3]).unwrap();
    if with_spectrum {
        boxed.set_spectrum(Some(MannSpectrum {
            alpha_epsilon: b["alphaepsilon_scaled"].as_f64().unwrap(),
            length_scale: b["L"].as_f64().unwrap(),
            gamma: b["Gamma"].as_f64().unwrap(),
        }));
    }
    Arc::new(boxed)
}

/// Largest absolute differences over the episode, per turbine, and where they occur.
#[derive(Default, Debug)]
struct Worst {
    free: [(f64, usize); 2],
    ws: [(f64, usize); 2],
    power: [(f64, usize); 2],
}

fn track(slot: &mut (f64, usize), err: f64, step: usize) {
    assert!(err.is_finite(), "step {step}: non-finite difference");
    if err > slot.0 {
        *slot = (err, step);
    }
}

/// Checks one farm against one row of its reference after step `n`.
fn compare(
    case: &str,
    farm: &DwmFarm,
    field: &FrozenField,
    row: &HashMap<String, f64>,
    n: usize,
    tol: Tol,
    w: &mut Worst,
) {
    let ws = farm.ws();
    let radius = 0.5 * farm.turbine().diameter();
    assert_eq!(farm.time(), row["t"], "{case} step {n}: time");
    for i in 0..farm.n_turbines() {
        let ctx = format!("{case} step {n} (t = {} s) turbine {i}", farm.time());
        let yaw = farm.yaw_deg(i);
        assert!(
            (yaw - row[&format!("yaw_{i}")]).abs() < 1e-9,
            "{ctx}: yaw {yaw}"
        );
        // The free stream: the CGI-7 average of ws + the box at t_n.
        let r = farm.rotor_positions()[i];
        let mut free = [0.0; 3];
        for node in CGI7 {
            let a = field.velocity(
                r[0],
                r[1] + node.0 * radius,
                r[2] + node.1 * radius,
                farm.time(),
            );
            free[0] += node.2 * (ws + a[0]);
            free[1] += node.2 * a[1];
            free[2] += node.2 * a[2];
        }
        let v = farm.rotor_velocity(i);
        for (k, c) in ["u", "v", "w"].iter().enumerate() {
            let want = row[&format!("{c}free_{i}")];
            let e = (free[k] - want).abs();
            assert!(e < FREE_TOL, "{ctx}: free-stream {c} {} vs {want}", free[k]);
            track(&mut w.free[i], e, n);
            let want = row[&format!("{c}_{i}")];
            let e = (v[k] - want).abs();
            assert!(e < tol.ws, "{ctx}: rotor {c} {} vs {want}", v[k]);
            track(&mut w.ws[i], e, n);
        }
        let (p, want) = (farm.power(i), row[&format!("power_{i}")]);
        let e = (p - want).abs();
        assert!(e < tol.power, "{ctx}: power {p} W vs {want} W");
        assert!(e < 0.01 * RATED);
        track(&mut w.power[i], e, n);
    }
}

/// Replays both episodes at once on one shared box and returns the largest differences.
fn replay(with_spectrum: bool, tol: Tol) -> Vec<Worst> {
    let meta = meta();
    let ws = meta["ws"].as_f64().unwrap();
    let wd = meta["wd"].as_f64().unwrap();
    let offset = arr3(&meta["turbulence_offset"]);
    assert_eq!(meta["turbulence_transport_speed"].as_f64(), Some(ws));
    let field = FrozenField::new(reference_box(&meta, with_spectrum), ws, offset).unwrap();
    // What DYNAMIKS hands Ainslie: spectrum_TI(U_T) of the scaled box, 0.07. Ours, from the
    // box's parameters, agrees with hipersim's to 1.9e-6 relative
    // (docs/turbulence.md#agreement-with-hipersim); without them the farm takes `config.ti`.
    let config = DwmConfig {
        ti: meta["ti"].as_f64().unwrap(),
        ..DwmConfig::default()
    };
    let ti = field.turbulence_intensity().unwrap_or(config.ti);
    let cases = ["ramp20", "yaw0"];
    let mut refs = Vec::new();
    let mut farms = Vec::new();
    for case in cases {
        let c = &meta["cases"][case];
        for t in c["ainslie_ti"].as_array().unwrap() {
            let t = t.as_f64().unwrap();
            assert!((ti - t).abs() < 1e-5 * t, "Ainslie TI {ti} vs DYNAMIKS {t}");
        }
        refs.push(testdata::read_rows(&format!(
            "{DIR}/{}",
            c["file"].as_str().unwrap()
        )));
        let farm = DwmFarm::new(Turbine::v80(), Layout::paper(80.0), ws, wd, config.clone())
            .unwrap()
            .with_turbulence(field.clone())
            .unwrap();
        assert_eq!(farm.ainslie_ti(), ti);
        assert_eq!(
            farm.particles_per_turbine() as u64,
            c["n_particles"].as_u64().unwrap()
        );
        farms.push(farm);
    }
    let n_steps = meta["n_steps"].as_u64().unwrap() as usize;
    assert!(refs.iter().all(|r| r.len() == n_steps + 1));
    let mut worst: Vec<Worst> = cases.iter().map(|_| Worst::default()).collect();
    // Step the two farms in lockstep, as WindGym steps its controlled and baseline farms.
    let mut rows: Vec<_> = refs.iter().map(|r| r.iter()).collect();
    for n in 0..=n_steps {
        for (k, farm) in farms.iter_mut().enumerate() {
            let row = rows[k].next().unwrap();
            if n > 0 {
                // the recorded yaw is the one in force during the step (set before it)
                farm.set_yaw_deg(&[row["yaw_0"], row["yaw_1"]]);
                farm.step();
            }
            compare(cases[k], farm, &field, row, n, tol, &mut worst[k]);
        }
    }
    for (case, w) in cases.iter().zip(&worst) {
        eprintln!("{case} (box parameters attached: {with_spectrum}): largest |difference| (value, step): {w:?}");
    }
    // The episodes are not trivial: the wake is on the downstream rotor, the ramp moves it off,
    // and power fluctuates with the turbulence.
    let mean = |k: usize, i: usize| {
        refs[k][1..]
            .iter()
            .map(|r| r[&format!("power_{i}")])
            .sum::<f64>()
            / n_steps as f64
    };
    assert!(
        mean(0, 1) > mean(1, 1) + 80e3,
        "the yaw ramp raises the waked power"
    );
    assert!(mean(1, 1) < 0.5 * mean(1, 0), "the zero-yaw farm is waked");
    worst
}

#[test]
fn both_farms_match_dynamiks_at_every_step_of_the_episode() {
    replay(true, TOL_SPECTRUM);
}

#[test]
fn with_dynamiks_ainslie_ti_the_replay_is_exact_to_the_printed_digits() {
    replay(false, TOL_EXACT_TI);
}
