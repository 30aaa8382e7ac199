//! The DWM simulator against the Python original (WindGym on DYNAMIKS 0.0.7):
//! `dwm_yaw_sweep_ws6.5.csv` (steady powers vs upstream yaw) and the two episode traces
//! `windgym_{zero_action,yaw20}_ws6.5_wd270.csv` (true ws and power of the controlled and the
//! baseline farm at every agent step, including the wake's arrival after a yaw change).

use physics::dwm::{DwmConfig, DwmFarm};
use physics::{Layout, Turbine};
use testdata::read_rows;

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
fn steady_yaw_sweep_matches_within_half_a_percent() {
    let rows = read_rows("dwm_yaw_sweep_ws6.5.csv");
    assert_eq!(rows.len(), 61);
    let mut worst = 0.0f64;
    for row in &rows {
        let yaw = row["yaw_upstream"];
        let mut farm = paper_farm(row["ws"], row["wd"]);
        farm.set_yaw_deg(&[yaw, row["yaw_downstream"]]);
        farm.run(400.0);
        for i in 0..2 {
            let want = row[&format!("power_{i}")];
            let got = farm.power(i);
            // 0.5 % of the value; a turbine below cut-in (P = 0) must be exactly 0.
            assert!(
                (got - want).abs() <= 5e-3 * want,
                "yaw {yaw}: P{i} = {got:.1} W, reference {want:.1} W"
            );
            if want > 0.0 {
                worst = worst.max((got - want).abs() / want);
            }
        }
        let ws1 = farm.state(1).ws;
        assert!((ws1 - row["ws_1"]).abs() < 5e-3, "yaw {yaw}: ws1 {ws1}");
    }
    eprintln!("DWM yaw sweep: worst relative power error {worst:.2e}");
}

#[test]
fn steady_sweep_optimum_is_22_degrees() {
    // docs/physics.md#reference-runs-of-the-python-original: DWM optimum at wd 270, ws 6.5 is ±22°
    // (+49.8 %), symmetric in ±yaw.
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
    assert!((best.1 / 371_000.0 - 1.0 - 0.498).abs() < 0.003);
    assert!((farm_power(22.0) - farm_power(-22.0)).abs() < 1e-6 * best.1);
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
    let rated = 2.0e6;
    let mut worst = 0.0f64;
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
                (s.yaw_deg - row[&format!("yaw_{i}")]).abs() < 1e-9,
                "{ctx}: yaw"
            );
            let (p, p_ref) = (s.power, row[&format!("power_{i}")]);
            assert!(
                (p - p_ref).abs() <= 0.01 * rated,
                "{ctx}: P {p:.0} vs {p_ref:.0}"
            );
            assert!(
                (s.ws - row[&format!("ws_{i}")]).abs() < 0.05,
                "{ctx}: ws {}",
                s.ws
            );
            let bp = base.power(i);
            let bp_ref = row[&format!("base_power_{i}")];
            assert!(
                (bp - bp_ref).abs() <= 0.01 * rated,
                "{ctx}: base P {bp} vs {bp_ref}"
            );
            worst = worst.max((p - p_ref).abs());
        }
    }
    eprintln!("{name}: worst per-step power error {worst:.0} W (tolerance 20 kW)");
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
