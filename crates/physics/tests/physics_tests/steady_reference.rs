//! Reference tests of the steady-state wake model and yaw optimiser against the Python original's
//! outputs (`crates/testdata/data/`, docs/physics.md#reference-runs-of-the-python-original) and the
//! checkpoints C2–C4 (docs/physics.md#checkpoints).

use physics::steady::{Inflow, SerialRefine, SteadyFarm, SteadyWakeModel};
use physics::{Layout, Turbine};
use std::collections::HashMap;

use testdata::read_rows;

// Measured on 2026-12-24 (release; the sweep prints its worst differences): per-turbine and
// farm power 2.3e-10 W, WS_eff 1.8e-15 m/s, TI_eff 8.3e-17, CT 7.8e-16; the expert's setpoints
// exactly equal, its powers 6.3e-16 relative, its gain 8.5e-14 percentage points. The bounds
// keep 40–160× margin; the acceptance bounds (0.1 % or 100 W per turbine, 200 W for the farm,
// 0.05° per setpoint, 1e-5 relative in power) are far wider and implied.

/// Power, per turbine and of the farm (W): measured 2.3e-10 W, margin 43×.
const POWER_TOL: f64 = 1e-8;
/// WS_eff (m/s) and CT: measured 1.8e-15 and 7.8e-16, margins 56× and 130×.
const WS_CT_TOL: f64 = 1e-13;
/// TI_eff: measured 8.3e-17, margin 120×.
const TI_TOL: f64 = 1e-14;
/// The expert's setpoints (deg): measured exactly equal (the serial refine's grid).
const SETPOINT_TOL: f64 = 1e-9;
/// The expert's optimised and zero-yaw powers, relative: measured 6.3e-16, margin 160×.
const EXPERT_POWER_REL: f64 = 1e-13;
/// The expert's gain (percentage points): measured 8.5e-14, margin 120×.
const GAIN_TOL: f64 = 1e-11;

fn paper_farm() -> SteadyFarm {
    SteadyWakeModel::pywake_default(Turbine::v80()).farm(Layout::paper(80.0))
}

fn inflow_of(row: &HashMap<String, f64>) -> Inflow {
    Inflow::new(row["ws"], row["wd"]).with_ti(row["TI"])
}

#[test]
fn yaw_sweep_matches_pywake_at_every_row() {
    let rows = read_rows("pywake_yaw_sweep.csv");
    assert_eq!(rows.len(), 3 * 61, "3 wind speeds × 61 yaws");
    let mut farm = paper_farm();
    let (mut worst_p, mut worst_ws, mut worst_ti, mut worst_ct) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for row in &rows {
        let yaw = [row["yaw_upstream"], row["yaw_downstream"]];
        let total = farm.evaluate(&inflow_of(row), &yaw).unwrap();
        let ctx = format!("ws {} yaw {:?}", row["ws"], yaw);
        for i in 0..2 {
            let want = row[&format!("power_{i}")];
            let got = farm.power()[i];
            let tol = (1e-3 * want).max(100.0);
            assert!((got - want).abs() <= tol, "{ctx}: P{i} {got} vs {want}");
            // In fact the model agrees to rounding error.
            assert!(
                (got - want).abs() <= POWER_TOL,
                "{ctx}: P{i} {got} vs {want}"
            );
            worst_p = worst_p.max((got - want).abs());
            let dws = (farm.ws_eff()[i] - row[&format!("ws_eff_{i}")]).abs();
            let dti = (farm.ti_eff()[i] - row[&format!("ti_eff_{i}")]).abs();
            let dct = (farm.ct()[i] - row[&format!("ct_{i}")]).abs();
            assert!(dws <= WS_CT_TOL, "{ctx}: WS_eff{i} off by {dws}");
            assert!(dti <= TI_TOL, "{ctx}: TI_eff{i} off by {dti}");
            assert!(dct <= WS_CT_TOL, "{ctx}: CT{i} off by {dct}");
            worst_ws = worst_ws.max(dws);
            worst_ti = worst_ti.max(dti);
            worst_ct = worst_ct.max(dct);
        }
        let dtotal = (total - row["power_total"]).abs();
        assert!(dtotal <= POWER_TOL, "{ctx}: total off by {dtotal}");
        worst_p = worst_p.max(dtotal);
    }
    eprintln!(
        "worst |ΔP| {worst_p:.3e} W, |ΔWS| {worst_ws:.3e}, |ΔTI| {worst_ti:.3e}, |ΔCT| {worst_ct:.3e}"
    );
}

#[test]
fn yaw_sweep_optimum_and_gain_per_wind_speed() {
    // docs/physics.md#reference-runs-of-the-python-original (steady-state sweep): optimum on the 1°
    // grid at wd 270, total at it, gain.
    let mut farm = paper_farm();
    for (ws, opt_deg, p_opt, p0, gain) in [
        (6.0, 20.0, 364_829.28, 324_677.62, 0.1237),
        (6.5, 21.0, 469_289.57, 433_854.26, 0.0817),
        (7.0, 21.0, 603_268.60, 548_157.08, 0.1005),
    ] {
        let inflow = Inflow::new(ws, 270.0);
        let (mut best, mut best_yaw) = (f64::NEG_INFINITY, 0.0);
        for deg in -30..=30 {
            // Visit +γ first so exact ±γ ties report the positive side.
            let deg = -f64::from(deg);
            let p = farm.evaluate(&inflow, &[deg, 0.0]).unwrap();
            if p > best + 1e-6 {
                (best, best_yaw) = (p, deg);
            }
        }
        let aligned = farm.evaluate(&inflow, &[0.0, 0.0]).unwrap();
        assert_eq!(best_yaw.abs(), opt_deg, "ws {ws}: optimum at {best_yaw}");
        assert!((best - p_opt).abs() < 1.0, "ws {ws}: P_opt {best}");
        assert!((aligned - p0).abs() < 1.0, "ws {ws}: P(0) {aligned}");
        let g = best / aligned - 1.0;
        assert!((g - gain).abs() < 5e-5, "ws {ws}: gain {g}");
    }
}

#[test]
fn agent_setpoints_match_for_all_nine_cases() {
    let rows = read_rows("pywake_agent_setpoints.csv");
    assert_eq!(rows.len(), 9);
    let mut farm = paper_farm();
    let opt = SerialRefine::default();
    for row in &rows {
        let inflow = inflow_of(row);
        let best = opt.optimize(&mut farm, &inflow).unwrap();
        let ctx = format!("ws {} wd {}", row["ws"], row["wd"]);
        for i in 0..2 {
            let want = row[&format!("setpoint_yaw_{i}")];
            let d = (best.yaw_deg[i] - want).abs();
            assert!(
                d <= SETPOINT_TOL,
                "{ctx}: setpoint {i} {} vs {want}",
                best.yaw_deg[i]
            );
        }
        let (p_opt, p0) = (row["power_total_opt"], row["power_total_yaw0"]);
        for (got, want, what) in [
            (best.power, p_opt, "P_opt"),
            (best.power_zero_yaw, p0, "P(0)"),
        ] {
            let rel = (got - want).abs() / want;
            assert!(rel <= EXPERT_POWER_REL, "{ctx}: {what} {got} vs {want}");
        }
        let gain = 100.0 * best.gain();
        assert!(
            (gain - row["gain_pct"]).abs() <= GAIN_TOL,
            "{ctx}: gain {gain} % vs {}",
            row["gain_pct"]
        );
        // WindGym costs 1 + 6·7·N = 85 evaluations; the zero offset is skipped here, and two
        // more give the powers at the un-nudged direction.
        assert_eq!(best.evaluations, 1 + 6 * 6 * 2 + 2, "{ctx}");
    }
}

#[test]
fn checkpoint_c2_aligned_at_7d() {
    // docs/physics.md#c2-steady-state-aligned: ws 6.5, TI 0.07, γ1 = 0, wd 270.
    let mut farm = paper_farm();
    let total = farm
        .evaluate(&Inflow::new(6.5, 270.0), &[0.0, 0.0])
        .unwrap();
    assert!((farm.ws_eff()[0] - 6.5).abs() < 1e-12);
    assert!(
        (farm.ws_eff()[1] - 3.94376).abs() < 5e-6,
        "{:?}",
        farm.ws_eff()
    );
    assert!(
        (farm.power()[1] - 62_854.0).abs() < 1.0,
        "{:?}",
        farm.power()
    );
    assert!((total - 433_854.0).abs() < 1.0, "{total}");
    assert!(
        (farm.ti_eff()[1] - 0.16442).abs() < 5e-6,
        "{:?}",
        farm.ti_eff()
    );
    assert!((farm.ct()[1] - 0.77199).abs() < 5e-6, "{:?}", farm.ct());
}

#[test]
fn checkpoint_c3_yawed_and_misaligned() {
    // docs/physics.md#c3-steady-state-yawed.
    let mut farm = paper_farm();
    let total = farm
        .evaluate(&Inflow::new(6.5, 270.001), &[20.0, 0.0])
        .unwrap();
    assert!(
        (farm.ws_eff()[1] - 5.10881).abs() < 5e-6,
        "{:?}",
        farm.ws_eff()
    );
    assert!(
        (farm.power()[1] - 167_930.0).abs() < 5.0,
        "{:?}",
        farm.power()
    );
    assert!((total - 469_150.0).abs() < 5.0, "{total}");

    let total = farm
        .evaluate(&Inflow::new(6.5, 273.0), &[0.0, 0.0])
        .unwrap();
    assert!(
        (farm.ws_eff()[1] - 4.62368).abs() < 5e-6,
        "{:?}",
        farm.ws_eff()
    );
    assert!((total - 492_110.0).abs() < 5.0, "{total}");

    let total = farm
        .evaluate(&Inflow::new(6.5, 273.0), &[20.0, 0.0])
        .unwrap();
    assert!(
        (farm.ws_eff()[1] - 6.26924).abs() < 5e-6,
        "{:?}",
        farm.ws_eff()
    );
    assert!((total - 631_150.0).abs() < 5.0, "{total}");
    // docs/physics.md#steady-state-crespo-hernandez-added-turbulence: at wd 273 with γ1 ≥ 10° the
    // wake misses WT2's rotor, so no added TI.
    assert_eq!(farm.ti_eff()[1], 0.07);
}

#[test]
fn checkpoint_c4_optimum_table() {
    // docs/physics.md#c4-serial-refine-optima (the nine cases, independent of the CSV above).
    let mut farm = paper_farm();
    let opt = SerialRefine::default();
    for (ws, wd, yaw0, p_opt, p0) in [
        (6.0, 267.0, -17.34375, 493.04e3, 372.04e3),
        (6.0, 270.0, 20.15625, 364.90e3, 324.68e3),
        (6.5, 270.0, 20.625, 469.40e3, 433.85e3),
        (7.0, 270.0, 20.625, 603.39e3, 548.16e3),
        (7.0, 273.0, 17.34375, 804.98e3, 612.18e3),
    ] {
        let best = opt.optimize(&mut farm, &Inflow::new(ws, wd)).unwrap();
        assert_eq!(best.yaw_deg, vec![yaw0, 0.0], "ws {ws} wd {wd}");
        // C4 tabulates the objective, i.e. at wd + 0.001° (the CSV above: at wd), rounded to
        // 10 W. Its aligned powers are at wd + 0.001° too.
        assert!(
            (best.objective - p_opt).abs() < 10.0,
            "ws {ws} wd {wd}: {}",
            best.objective
        );
        let mut farm0 = paper_farm();
        let aligned = farm0
            .evaluate(&Inflow::new(ws, wd + 0.001), &[0.0, 0.0])
            .unwrap();
        assert!((aligned - p0).abs() < 10.0, "ws {ws} wd {wd}: {aligned}");
    }
}
