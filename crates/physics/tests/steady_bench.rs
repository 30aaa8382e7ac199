//! Timing smoke test of the steady-state bench helpers. The timing itself is only printed (run
//! `cargo test --release -p windarena-physics --test steady_bench -- --nocapture`); the test
//! checks the helpers return sane positive numbers and the optimiser's DESIGN §4 budget
//! (≤ 0.5 ms for 2 turbines) with a wide margin for unoptimised, shared-machine builds.

use physics::steady::bench::{optimize_us, steady_farm_us};

#[test]
fn bench_helpers_report_microseconds() {
    let farm = steady_farm_us();
    let opt = optimize_us();
    eprintln!("steady_farm_us = {farm:.3}, optimize_us = {opt:.2}");
    assert!(farm.is_finite() && farm > 0.0);
    assert!(opt.is_finite() && opt > farm);
    assert!(opt < 5_000.0, "optimiser took {opt} µs");
}
