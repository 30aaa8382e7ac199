//! Timing helpers for `windarena bench` (keys `steady_farm_us` and `optimize_us`,
//! docs/decisions.md#benchmark-json-keys).
//!
//! Both use the paper's case (two V80s 7 D apart, ws 6.5 m/s, wd 270°, TI 0.07) and return the
//! median over several batches of the mean time per call, in microseconds, measured with
//! `std::time::Instant`. The median of batches damps interference from other processes.

use super::{Inflow, SerialRefine, SteadyFarm, SteadyWakeModel};
use crate::timing::median;
use crate::{Layout, Turbine};
use std::hint::black_box;
use std::time::Instant;

/// Batches per measurement; the median is reported.
const BATCHES: usize = 7;

fn paper_farm() -> SteadyFarm {
    SteadyWakeModel::pywake_default(Turbine::v80()).farm(Layout::paper(80.0))
}

/// Median over batches of the mean time per call of `f` (µs), `per_batch` calls per batch.
fn median_us(per_batch: usize, mut f: impl FnMut()) -> f64 {
    // Warm up caches and branch predictors.
    for _ in 0..per_batch.min(100) {
        f();
    }
    let mut times: Vec<f64> = (0..BATCHES)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..per_batch {
                f();
            }
            t.elapsed().as_secs_f64() * 1e6 / per_batch as f64
        })
        .collect();
    median(&mut times)
}

/// One steady-state farm evaluation (2 turbines, upstream yaw 20°), µs.
pub fn steady_farm_us() -> f64 {
    let mut farm = paper_farm();
    let inflow = Inflow::new(6.5, 270.0);
    let yaw = [20.0, 0.0];
    median_us(20_000, || {
        black_box(farm.evaluate(black_box(&inflow), black_box(&yaw)).ok());
    })
}

/// One serial-refine optimisation with the PyWake agent's settings (2 turbines), µs.
pub fn optimize_us() -> f64 {
    let mut farm = paper_farm();
    let inflow = Inflow::new(6.5, 270.0);
    let opt = SerialRefine::default();
    let mut yaw = [0.0; 2];
    median_us(300, || {
        black_box(
            opt.optimize_into(&mut farm, black_box(&inflow), &mut yaw)
                .ok(),
        );
    })
}
