//! The DWM simulator against the Python original (WindGym on DYNAMIKS 0.0.7):
//! `dwm_yaw_sweep_ws6.5.csv` (steady powers vs upstream yaw) and the two episode traces
//! `windgym_{zero_action,yaw20}_ws6.5_wd270.csv` (true ws and power of the controlled and the
//! baseline farm at every agent step, including the wake's arrival after a yaw change).
//!
//! Measured on 2026-12-24 (release build; `-- --nocapture` prints the worst differences): the
//! sweep's powers 1.8e-12 relative and the waked ws 1.7e-13 m/s; the episodes' powers 1.3e-8 W
//! (both farms), ws 1.9e-13 m/s, yaw 1.8e-15°. The tolerances below keep at least 200× margin
//! and, on the quantities the wake model computes, enough (about 1e-9 relative) to survive a
//! rounding-level change of the yaw arithmetic (a yaw kept in radians moves these traces by up
//! to ~1e-10 relative). The original acceptance bounds, 0.5 % of the power in the sweep and 1 %
//! of rated power in the episodes, are millions of times wider and implied.

use physics::dwm::{DwmConfig, DwmFarm};
use physics::{Layout, Turbine};
use testdata::read_rows;

/// Relative power in the steady sweep: measured 1.8e-12, margin 550×.
const SWEEP_POWER_REL: f64 = 1e-9;
/// Rotor-average ws (m/s), sweep and episodes: measured 1.9e-13 m/s, margin 5 000× (1.5e-10
/// relative of 6.5 m/s, the scale of a rounding-level change of the arithmetic).
const WS_TOL: f64 = 1e-9;
/// Per-turbine power in the episodes (W): measured 1.3e-8 W, margin 80 000× (5e-10 of
/// rated power; a 1e-10-relative change in ws moves ~300 kW by ~1e-4 W).
const EPISODE_POWER_TOL: f64 = 1e-3;
/// Yaw (deg) after the recorded 1°-per-DWM-step ramp: measured 1.8e-15°, margin 5 600×.
const YAW_TOL: f64 = 1e-11;

fn paper_farm(ws: f64, wd: f64) -> DwmFarm {
    DwmFarm::new(
        Turbine::v80(),
        Layout::paper(80.0),
        ws,
        wd,
        DwmConfig::default(),
    )
    .unwrap()
}

#[test]
fn steady_yaw_sweep_matches_to_rounding() {
    let rows = read_rows("dwm_yaw_sweep_ws6.5.csv");
    assert_eq!(rows.len(), 61);
    let (mut worst, mut worst_ws) = (0.0f64, 0.0f64);
    for row in &rows {
        let yaw = row["yaw_upstream"];
        let mut farm = paper_farm(row["ws"], row["wd"]);
        farm.set_yaw_deg(&[yaw, row["yaw_downstream"]]);
        farm.run(400.0);
        for i in 0..2 {
            let want = row[&format!("power_{i}")];
            let got = farm.power(i);
            // Relative to the value: a turbine below cut-in (P = 0) must be exactly 0.
            assert!(
                (got - want).abs() <= SWEEP_POWER_REL * want,
                "yaw {yaw}: P{i} = {got:.1} W, reference {want:.1} W"
            );
            if want > 0.0 {
                worst = worst.max((got - want).abs() / want);
            }
        }
        let ws1 = farm.state(1).ws;
        let dws = (ws1 - row["ws_1"]).abs();
        worst_ws = worst_ws.max(dws);
        assert!(dws <= WS_TOL, "yaw {yaw}: ws1 {ws1} off by {dws:.1e}");
    }
    eprintln!("DWM yaw sweep: worst relative power error {worst:.2e}, ws1 {worst_ws:.2e} m/s");
}

#[test]
fn steady_sweep_optimum_is_22_degrees() {
    // docs/physics.md#reference-runs-of-the-python-original: DWM optimum at wd 270, ws 6.5 is ±22°
    // (+49.8 %), symmetric in ±yaw. The gain is checked to the printed digit (±0.05 %; measured
    // +49.802 %, 2.0e-5 off, margin 25×), the symmetry to rounding (measured exactly equal).
    let farm_power = |yaw: f64| {
        let mut f = paper_farm(6.5, 270.0);
        f.set_yaw_deg(&[yaw, 0.0]);
        f.run(400.0);
        f.farm_power()
    };
    let best = (10..=35)
        .map(|y| (y, farm_power(y as f64)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert_eq!(best.0, 22);
    let gain = best.1 / 371_000.0 - 1.0;
    assert!((gain - 0.498).abs() <= 5e-4, "gain {gain}");
    assert!((farm_power(22.0) - farm_power(-22.0)).abs() <= 1e-12 * best.1);
}

/// Replay one WindGym episode trace: spin-up ⌈2·560/ws⌉ s, 10 uncontrolled agent steps, then
/// the recorded actions (2a° of yaw per 10 s agent step at 1° per 5 s DWM step). Compare both
/// farms' true per-turbine ws and power at the last DWM step of every agent step.
fn replay(name: &str) {
    let rows = read_rows(name);
    let (ws, wd) = (6.5, 270.0);
    let mut agent = paper_farm(ws, wd);
    let mut base = paper_farm(ws, wd);
    let spin_up = (2.0f64 * 560.0 / ws).ceil();
    agent.run(spin_up);
    base.run(spin_up);
    for _ in 0..20 {
        agent.step();
        base.step();
    }
    // The worst power, ws and baseline power differences.
    let mut worst = [0.0f64; 3];
    for (k, row) in rows.iter().enumerate() {
        if k > 0 {
            let mut budget = [2.0 * row["action_0"], 2.0 * row["action_1"]];
            for _ in 0..2 {
                agent.apply_yaw_budget(&mut budget);
                agent.step();
                base.step();
            }
        }
        assert_eq!(agent.time(), row["sim_time_s"], "row {k}: sim time");
        for i in 0..2 {
            let s = agent.state(i);
            let ctx = format!("{name} step {k} turbine {i}");
            assert!(
                (s.yaw_deg - row[&format!("yaw_{i}")]).abs() <= YAW_TOL,
                "{ctx}: yaw {}",
                s.yaw_deg
            );
            let (p, p_ref) = (s.power, row[&format!("power_{i}")]);
            let dws = (s.ws - row[&format!("ws_{i}")]).abs();
            let bp = base.power(i);
            let bp_ref = row[&format!("base_power_{i}")];
            for (w, d) in worst
                .iter_mut()
                .zip([(p - p_ref).abs(), dws, (bp - bp_ref).abs()])
            {
                *w = w.max(d);
            }
            assert!(
                (p - p_ref).abs() <= EPISODE_POWER_TOL,
                "{ctx}: P {p} vs {p_ref}"
            );
            assert!(dws <= WS_TOL, "{ctx}: ws {} off by {dws:.1e}", s.ws);
            assert!(
                (bp - bp_ref).abs() <= EPISODE_POWER_TOL,
                "{ctx}: base P {bp} vs {bp_ref}"
            );
        }
    }
    let [p, ws, bp] = worst;
    eprintln!("{name}: worst power {p:.1e} W, ws {ws:.1e} m/s, baseline power {bp:.1e} W");
}

#[test]
fn zero_action_episode_matches_step_by_step() {
    replay("windgym_zero_action_ws6.5_wd270.csv");
}

#[test]
fn yaw_ramp_episode_matches_step_by_step_including_wake_arrival() {
    replay("windgym_yaw20_ws6.5_wd270.csv");
    // The downstream power starts to change 1–3 agent steps after the ramp begins and settles
    // by step 21–22 (docs/physics.md#reference-runs-of-the-python-original): check the shape, not
    // only the tolerance.
    let rows = read_rows("windgym_yaw20_ws6.5_wd270.csv");
    let mut agent = paper_farm(6.5, 270.0);
    agent.run(175.0 + 100.0);
    let mut p1 = vec![agent.power(1)];
    for row in rows.iter().skip(1) {
        let mut budget = [2.0 * row["action_0"], 2.0 * row["action_1"]];
        for _ in 0..2 {
            agent.apply_yaw_budget(&mut budget);
            agent.step();
        }
        p1.push(agent.power(1));
    }
    let first_change = p1.iter().position(|&p| p > 1.0).unwrap();
    let ref_first = rows.iter().position(|r| r["power_1"] > 1.0).unwrap();
    assert_eq!(
        first_change, ref_first,
        "wake response starts at the same agent step"
    );
}
