//! Generation time and peak memory of one Mann box (docs/turbulence.md#performance), and the
//! cost of a point sample:
//! `cargo run --release -p windarena-physics --example turbulence_bench -- NX NY NZ DX DY DZ`
//! (default: DYNAMIKS' 8192 64 64 1 1 1). Peak memory is the process's VmHWM.

use physics::dwm::bench::{generate_box_ms, sample_point_ns};

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("numbers: NX NY NZ DX DY DZ"))
        .collect();
    let a = if args.len() == 6 {
        args
    } else {
        vec![8192.0, 64.0, 64.0, 1.0, 1.0, 1.0]
    };
    let n = [a[0] as usize, a[1] as usize, a[2] as usize];
    let d = [a[3], a[4], a[5]];
    let ms = generate_box_ms(n, d, 1);
    let points = n[0] * n[1] * n[2];
    println!(
        "box {n:?} at {d:?} m: {ms:.0} ms ({:.0} ns per point), peak RSS {:.0} MB, output {:.0} MB",
        ms * 1e6 / points as f64,
        turbulence::memory::peak_resident().map_or(f64::NAN, |b| b as f64 / 1_048_576.0),
        (3 * 4 * points) as f64 / 1048576.0
    );
    println!(
        "FrozenField::velocity: {:.1} ns per point (1024 × 32 × 32 box, scattered points)",
        sample_point_ns(100_000, 20)
    );
}
