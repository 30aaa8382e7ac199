//! A fixed DWM workload for profilers: the paper's two turbines (upstream yawed 20°, the
//! downstream −10° so that both shed wakes), spun up, then 1000 steps.
//! `cargo run --release -p windarena-physics --example dwm_profile`, or under
//! `perf record` / `valgrind --tool=callgrind` (build without AVX-512 for valgrind).

use physics::dwm::{DwmConfig, DwmFarm};
use physics::{Layout, Turbine};
use std::time::Instant;

fn main() {
    let mut f = DwmFarm::new(
        Turbine::v80(),
        Layout::paper(80.0),
        6.5,
        270.0,
        DwmConfig::default(),
    )
    .expect("valid farm");
    f.set_yaw_deg(&[20.0, -10.0]);
    f.run(400.0);
    let t = Instant::now();
    for _ in 0..1000 {
        f.step();
    }
    println!(
        "{:.1} µs per DWM step; P = {:.1} W, {:.1} W",
        t.elapsed().as_secs_f64() * 1e3,
        f.power(0),
        f.power(1)
    );
}
