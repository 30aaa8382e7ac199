//! Timing smoke test of the steady-state bench helpers. The timing itself is only printed (run
//! `cargo test --release -p windarena-physics --test steady_bench -- --nocapture`); the test
//! checks the helpers return sane positive numbers and the optimiser's DESIGN §4 budget
//! (≤ 0.5 ms for 2 turbines) with a wide margin for unoptimised, shared-machine builds.

use physics::steady::bench::{optimize_us, steady_farm_us};
use physics::steady::{Inflow, SerialRefine, SteadyWakeModel};
use physics::{Layout, Turbine};
use std::time::Instant;

#[test]
fn bench_helpers_report_microseconds() {
    let farm = steady_farm_us();
    let opt = optimize_us();
    eprintln!("steady_farm_us = {farm:.3}, optimize_us = {opt:.2}");
    assert!(farm.is_finite() && farm > 0.0);
    assert!(opt.is_finite() && opt > farm);
    assert!(opt < 5_000.0, "optimiser took {opt} µs");
}

#[test]
fn larger_farms_cost_about_pairs_times_evaluations() {
    // Printed for the README's performance table: a 4×4 grid (7 D × 5 D) at wd 270.
    let model = SteadyWakeModel::pywake_default(Turbine::v80());
    let mut farm = model.farm(Layout::grid(4, 4, 560.0, 400.0).unwrap());
    let inflow = Inflow::new(8.0, 270.0);
    let opt = SerialRefine::default();
    let mut yaw = [0.0; 16];
    let reps = 5;
    let t = Instant::now();
    let mut evaluations = 0;
    for _ in 0..reps {
        evaluations = opt
            .optimize_into(&mut farm, &inflow, &mut yaw)
            .unwrap()
            .evaluations;
    }
    let us = t.elapsed().as_secs_f64() * 1e6 / reps as f64;
    eprintln!("4x4 grid: optimize {us:.0} µs ({evaluations} evaluations), setpoints {yaw:?}");
    assert_eq!(evaluations, 1 + 6 * 6 * 16 + 2);
    assert!(farm.farm_power() > 0.0);
}
