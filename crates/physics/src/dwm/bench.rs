//! Throughput measurements of the DWM simulator and of its turbulent inflow for `windarena
//! bench` (docs/performance.md#targets, docs/turbulence.md#performance).
//! Timings are medians over several batches (or repeats), DWM steps measured on a farm that
//! has been spun up so that its wakes are fully developed (the steady working regime).

use super::{DwmConfig, DwmFarm, TurbulentInflow};
use crate::timing::median;
use crate::{Layout, Turbine};
use std::sync::Arc;
use std::time::Instant;
use turbulence::{generate_mann, FrozenField, MannParams};

/// Median wall time (µs) of one DWM step of a spun-up farm at `layout`, ws 6.5, wd 270,
/// upstream turbines yawed alternately ±20° so that wakes partially hit their neighbours.
pub fn dwm_step_us(layout: Layout, batches: usize, steps_per_batch: usize) -> f64 {
    let farm = DwmFarm::new(Turbine::v80(), layout, 6.5, 270.0, DwmConfig::default())
        .expect("benchmark farm is valid");
    time_steps(farm, batches, steps_per_batch)
}

/// The same as [`dwm_step_us`] with the farm in turbulent `inflow` (advected at 6.5 m/s for a
/// box; docs/turbulence.md#the-dwm-coupling).
pub fn dwm_turbulent_step_us(
    layout: Layout,
    inflow: TurbulentInflow,
    batches: usize,
    steps_per_batch: usize,
) -> f64 {
    let farm = DwmFarm::new(Turbine::v80(), layout, 6.5, 270.0, DwmConfig::default())
        .and_then(|f| f.with_turbulence(inflow))
        .expect("benchmark farm is valid");
    time_steps(farm, batches, steps_per_batch)
}

/// The paper's farm in a Mann box against laminar inflow, interleaved batch by batch so that
/// both see the same host: the median laminar step (µs), the median step in the box (µs), and
/// the box's size in MB. The box: 2048 × 64 × 32 points at (4, 8, 8) m with DYNAMIKS' spectral
/// defaults, scaled to TI 0.07 at 6.5 m/s (docs/turbulence.md#the-dwm-coupling).
pub fn dwm_mann_vs_laminar_us(batches: usize, steps_per_batch: usize) -> (f64, f64, f64) {
    let p = MannParams {
        n: [2048, 64, 32],
        spacing: [4.0, 8.0, 8.0],
        ..MannParams::default()
    };
    let mut b = generate_mann(&p).expect("benchmark box parameters are valid");
    b.scale_to_ti(0.07, 6.5)
        .expect("a generated box has its spectrum");
    let mb = (3 * 4 * p.n[0] * p.n[1] * p.n[2]) as f64 / 1_048_576.0;
    let field = FrozenField::new(Arc::new(b), 6.5, [-500.0, -256.0, 0.0])
        .expect("benchmark field is valid");
    let d = Turbine::v80().diameter();
    let (mut lam, mut mann) = (vec![], vec![]);
    for _ in 0..batches.max(1) {
        lam.push(dwm_step_us(Layout::paper(d), 1, steps_per_batch));
        mann.push(dwm_turbulent_step_us(
            Layout::paper(d),
            TurbulentInflow::Frozen(field.clone()),
            1,
            steps_per_batch,
        ));
    }
    (median(&mut lam), median(&mut mann), mb)
}

/// The paper's farm in a wind that turns all the time (270° ± 5°, 600 s period: the frame
/// turns at every step; docs/physics.md#dwm-a-turning-wind) against the same farm in a
/// constant wind, interleaved batch by batch: the median constant step (µs) and the median
/// turning step (µs).
pub fn dwm_turning_vs_constant_us(batches: usize, steps_per_batch: usize) -> (f64, f64) {
    use super::{WindDirectionSeries, YawFrame};
    let d = Turbine::v80().diameter();
    let dt = DwmConfig::default().dt_s;
    // Long enough for the spin-up and every batch.
    let n = 200 + batches.max(1) * steps_per_batch + 2;
    let wd: Vec<f64> = (0..n)
        .map(|k| 270.0 + 5.0 * (2.0 * std::f64::consts::PI * k as f64 * dt / 600.0).sin())
        .collect();
    let (mut constant, mut turning) = (vec![], vec![]);
    for _ in 0..batches.max(1) {
        constant.push(dwm_step_us(Layout::paper(d), 1, steps_per_batch));
        let series = WindDirectionSeries::windgym(&wd, dt, &Layout::paper(d), d)
            .expect("benchmark series is valid");
        let farm = DwmFarm::new_turning(
            Turbine::v80(),
            Layout::paper(d),
            6.5,
            series,
            YawFrame::Wind,
            DwmConfig::default(),
            0,
        )
        .expect("benchmark farm is valid");
        turning.push(time_steps(farm, 1, steps_per_batch));
    }
    (median(&mut constant), median(&mut turning))
}

fn time_steps(mut farm: DwmFarm, batches: usize, steps_per_batch: usize) -> f64 {
    let yaw: Vec<f64> = (0..farm.n_turbines())
        .map(|i| if i % 2 == 0 { 20.0 } else { -10.0 })
        .collect();
    farm.set_yaw_deg(&yaw);
    // Spin up: two flow-throughs of the farm.
    let x = farm.rotor_positions().iter().map(|r| r[0]);
    let len = x.clone().fold(f64::MIN, f64::max) - x.fold(f64::MAX, f64::min);
    farm.run(2.0 * len.max(80.0) / 6.5 + 60.0);
    let mut times = Vec::with_capacity(batches);
    for _ in 0..batches {
        let t0 = Instant::now();
        for _ in 0..steps_per_batch {
            farm.step();
        }
        times.push(t0.elapsed().as_secs_f64() * 1e6 / steps_per_batch as f64);
    }
    median(&mut times)
}

/// Median wall time (ms) of generating a box of `n` points at `spacing` with DYNAMIKS'
/// spectral defaults (αε 1, L 33.6 m, Γ 3.9, no doubling), seeds 1…`repeats`.
pub fn generate_box_ms(n: [usize; 3], spacing: [f64; 3], repeats: usize) -> f64 {
    let mut times: Vec<f64> = (1..=repeats.max(1) as u64)
        .map(|seed| {
            let p = MannParams {
                n,
                spacing,
                seed,
                ..MannParams::default()
            };
            let t0 = Instant::now();
            let b = generate_mann(&p).expect("benchmark box parameters are valid");
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            std::hint::black_box(&b);
            ms
        })
        .collect();
    median(&mut times)
}

/// Median time (ns) of one advected point sample in a 1024 × 32 × 32 box at (2, 4, 4) m,
/// over `points` scattered points per batch and `batches` batches.
pub fn sample_point_ns(points: usize, batches: usize) -> f64 {
    let p = MannParams {
        n: [1024, 32, 32],
        spacing: [2.0, 4.0, 4.0],
        ..MannParams::default()
    };
    let field = FrozenField::new(Arc::new(generate_mann(&p).expect("valid")), 8.0, [0.0; 3])
        .expect("valid");
    let pts: Vec<[f64; 3]> = (0..points.max(1))
        .map(|i| {
            let f = i as f64;
            [
                (f * 37.3) % 2048.0,
                (f * 11.7) % 300.0 - 150.0,
                (f * 5.3) % 120.0,
            ]
        })
        .collect();
    let mut times = Vec::with_capacity(batches.max(1));
    for b in 0..batches.max(1) {
        let t = b as f64 * 5.0;
        let t0 = Instant::now();
        let mut acc = 0.0;
        for q in &pts {
            acc += field.velocity(q[0], q[1], q[2], t)[0];
        }
        std::hint::black_box(acc);
        times.push(t0.elapsed().as_secs_f64() * 1e9 / pts.len() as f64);
    }
    median(&mut times)
}
