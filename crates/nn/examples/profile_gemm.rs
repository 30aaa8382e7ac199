//! Time the individual GEMM shapes of one PPO update (diagnostics for the benchmark).

use std::time::Instant;

fn time(name: &str, m: usize, k: usize, n: usize, a_t: bool, b_t: bool) {
    let a = vec![0.5f32; m * k];
    let b = vec![0.25f32; k * n];
    let mut c = vec![0.0f32; m * n];
    let (rsa, csa) = if a_t {
        (1, m as isize)
    } else {
        (k as isize, 1)
    };
    let (rsb, csb) = if b_t {
        (1, k as isize)
    } else {
        (n as isize, 1)
    };
    let iters = 2000;
    let t = Instant::now();
    for _ in 0..iters {
        unsafe {
            matrixmultiply::sgemm(
                m,
                k,
                n,
                1.0,
                a.as_ptr(),
                rsa,
                csa,
                b.as_ptr(),
                rsb,
                csb,
                1.0,
                c.as_mut_ptr(),
                n as isize,
                1,
            );
        }
    }
    let us = t.elapsed().as_secs_f64() * 1e6 / iters as f64;
    println!(
        "{name:28} {m:4}x{k:4}x{n:4}  {us:7.2} us  {:6.1} GFLOP/s",
        2.0 * (m * k * n) as f64 / us / 1e3
    );
}

fn main() {
    time("fwd L0", 64, 88, 128, false, false);
    time("fwd L1", 64, 128, 128, false, false);
    time("fwd head actor", 64, 128, 2, false, false);
    time("fwd head critic", 64, 128, 1, false, false);
    time("dW L0 (A^T)", 88, 64, 128, true, false);
    time("dW L1 (A^T)", 128, 64, 128, true, false);
    time("dW head (A^T)", 128, 64, 2, true, false);
    time("dX L1 (B^T)", 64, 128, 128, false, true);
    time("dX head (B^T)", 64, 2, 128, false, true);
}
