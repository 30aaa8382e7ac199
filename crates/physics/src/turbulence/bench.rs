//! Generation and sampling timings of Mann boxes for `windarena bench`
//! (docs/turbulence.md#performance). Medians over repeats.

use super::{generate_mann, FrozenField, MannParams};
use crate::timing::median;
use std::sync::Arc;
use std::time::Instant;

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
