//! The DWM farm in a wind that turns within the episode, against the real DYNAMIKS 0.0.7
//! (`MetmastSite` with WindGym's rate limit; docs/physics.md#dwm-a-turning-wind). The episodes
//! (`crates/testdata/data/wind_direction/`, made by
//! `tools/reference/dynamiks_wind_direction_reference.py`) cover a slow ramp, a sine, a step far
//! faster than the frame may turn (the tilt), a ramp across the row's axis, zero yaw and a yaw
//! ramp, both yaw frames, laminar and in the committed Mann box of the turbulence reference; every
//! DWM step of each 455-step episode is compared per turbine.
//!
//! Measured (2026-12-24, release build), the largest difference over all twelve episodes and
//! steps: the waked rotor average 5.6e-12 m/s, power 6.7e-7 W, frame and yaw 4.9e-10° (the
//! CSV's 12 significant digits): exact to the printed digits, laminar and in the box, in both
//! yaw frames and through the tilt of the step. `TOL` keeps a 20–90× margin on that; the
//! issue's aim, < 1 W at every step, is checked too and is a million times wider.

use physics::dwm::{DwmConfig, DwmFarm, WindDirectionSeries, YawFrame};
use physics::{Layout, Turbine};
use serde_json::Value;
use std::sync::Arc;
use turbulence::hawc2::hawc2_file_names;
use turbulence::{Boundary, FrozenField, TurbulenceBox};

const DIR: &str = "wind_direction";

/// Tolerances on the waked rotor average (any component, m/s; measured 5.6e-12), on power
/// (W; measured 6.7e-7) and on the frame and yaw (degrees; measured 4.9e-10).
struct Tol {
    ws: f64,
    power: f64,
    angle: f64,
}
const TOL: Tol = Tol {
    ws: 5e-10,
    power: 5e-5,
    angle: 1e-8,
};
/// The acceptance bound of issue 32 (W).
const AIM_POWER: f64 = 1.0;

fn json(path: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(testdata::data_path(path)).unwrap()).unwrap()
}

fn arr3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [0, 1, 2].map(|i| a[i].as_f64().unwrap())
}

/// The turbulence reference's committed box, read as DYNAMIKS reads it, without its spectral
/// parameters (the farm's Ainslie TI is then `config.ti`, DYNAMIKS' 0.07 to the bit).
fn mann_field(ws: f64) -> FrozenField {
    let meta = json("turbulence/dynamiks/meta.json");
    let b = &meta["box"];
    let n = arr3(&b["Nxyz"]).map(|v| v as usize);
    let paths =
        hawc2_file_names("box_").map(|f| testdata::data_path(&format!("turbulence/dynamiks/{f}")));
    let boxed =
        TurbulenceBox::read_hawc2(paths, n, arr3(&b["dxyz"]), [Boundary::Repeat; 3]).unwrap();
    FrozenField::new(Arc::new(boxed), ws, arr3(&meta["turbulence_offset"])).unwrap()
}

/// Largest differences of one episode: (rotor average, power, angle), with their steps.
#[derive(Debug, Default)]
struct Worst {
    ws: (f64, usize),
    power: (f64, usize),
    angle: (f64, usize),
}

fn track(slot: &mut (f64, usize), err: f64, step: usize) {
    assert!(err.is_finite(), "step {step}: non-finite difference");
    if err > slot.0 {
        *slot = (err, step);
    }
}

fn replay(name: &str, case: &Value, meta: &Value) -> Worst {
    let ws = meta["ws"].as_f64().unwrap();
    let dt = meta["dt"].as_f64().unwrap();
    let layout = Layout::paper(80.0);
    let wd: Vec<f64> = case["wd_lst"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let series = WindDirectionSeries::windgym(&wd, dt, &layout, 80.0).unwrap();
    let frame = match case["frame"].as_str().unwrap() {
        "wind" => YawFrame::Wind,
        "ground" => YawFrame::Ground,
        f => panic!("{name}: unknown frame {f}"),
    };
    let config = DwmConfig {
        dt_s: dt,
        ti: meta["ti"].as_f64().unwrap(),
        ..DwmConfig::default()
    };
    let mut farm = DwmFarm::new(Turbine::v80(), layout, ws, wd[0], config).unwrap();
    if case["turbulence"] == "mann" {
        farm = farm.with_turbulence(mann_field(ws)).unwrap();
    }
    let mut farm = farm.with_wind_direction_series(series, frame).unwrap();
    let rows = testdata::read_rows(&format!("{DIR}/{}", case["file"].as_str().unwrap()));
    assert_eq!(rows.len(), meta["n_steps"].as_u64().unwrap() as usize + 1);
    let mut w = Worst::default();
    for (n, row) in rows.iter().enumerate() {
        if n > 0 {
            farm.set_yaw_deg(&[row["yawcmd_0"], row["yawcmd_1"]]);
            farm.step();
        }
        let ctx = format!("{name} step {n} (t = {} s)", farm.time());
        assert_eq!(farm.time(), row["t"], "{ctx}: time");
        let e = (farm.wd_deg() - row["frame"]).abs();
        assert!(
            e < TOL.angle,
            "{ctx}: frame {} vs {}",
            farm.wd_deg(),
            row["frame"]
        );
        track(&mut w.angle, e, n);
        for i in 0..2 {
            let e = (farm.yaw_deg(i) - row[&format!("yaw_{i}")]).abs();
            assert!(e < TOL.angle, "{ctx} turbine {i}: yaw {}", farm.yaw_deg(i));
            track(&mut w.angle, e, n);
            let v = farm.rotor_velocity(i);
            for (k, c) in ["u", "v", "w"].iter().enumerate() {
                let want = row[&format!("{c}_{i}")];
                let e = (v[k] - want).abs();
                assert!(e < TOL.ws, "{ctx} turbine {i}: {c} {} vs {want}", v[k]);
                track(&mut w.ws, e, n);
            }
            let (p, want) = (farm.power(i), row[&format!("power_{i}")]);
            let e = (p - want).abs();
            assert!(e < TOL.power, "{ctx} turbine {i}: power {p} W vs {want} W");
            assert!(e < AIM_POWER);
            track(&mut w.power, e, n);
        }
    }
    eprintln!("{name}: largest |difference| (value, step): {w:?}");
    w
}

#[test]
fn every_turning_episode_matches_dynamiks_at_every_step() {
    let meta = json(&format!("{DIR}/meta.json"));
    let cases = meta["cases"].as_object().unwrap();
    assert_eq!(cases.len(), 12, "the reference's twelve episodes");
    let step = physics::dwm::wind_direction::windgym_max_step_deg(&Layout::paper(80.0), 80.0);
    assert!((step - meta["max_wd_step_deg"].as_f64().unwrap()).abs() < 1e-14);
    let mut tilted = 0;
    for (name, case) in cases {
        replay(name, case, &meta);
        tilted += usize::from(case["max_abs_tilt_deg"].as_f64().unwrap() > 1.0);
    }
    // The set is not trivial: the step is carried by a tilt of more than 2° in four episodes.
    assert_eq!(tilted, 4);
}
