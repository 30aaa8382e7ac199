//! Random numbers for the learner: standard normal samples and orthogonal weight initialisation.
//!
//! Everything draws from a caller-owned, seeded [`ChaCha8Rng`], so a run is a pure function of its
//! seed (no global or thread-local RNG anywhere in this crate).

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// One standard normal sample by the Box–Muller transform (computed in f64).
///
/// Uses exactly two uniforms per sample and keeps no cached second value, so the RNG word
/// position alone is the sampler's state (which makes checkpoints of the RNG exact).
pub fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    // u1 in (0, 1] so ln(u1) is finite.
    let u1: f64 = 1.0 - rng.gen::<f64>();
    let u2: f64 = rng.gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Fill `w`, a row-major `[rows, cols]` matrix, with a scaled (semi-)orthogonal matrix, like
/// `torch.nn.init.orthogonal_(w, gain)`.
///
/// A Gaussian matrix of shape `[max, min]` is QR-factorised (modified Gram–Schmidt, twice, in f64),
/// the signs fixed so `diag(R) > 0` (as PyTorch does with `q *= sign(diag(r))`), and transposed
/// back if needed: the result has orthonormal rows or columns, whichever are fewer, times `gain`.
/// Orthogonality is preserved under transposition, so it does not matter that this crate stores
/// weights `[in, out]` while PyTorch stores `[out, in]`.
pub fn orthogonal(w: &mut [f32], rows: usize, cols: usize, gain: f64, rng: &mut ChaCha8Rng) {
    assert_eq!(
        w.len(),
        rows * cols,
        "orthogonal: buffer size does not match shape"
    );
    if rows == 0 || cols == 0 {
        return;
    }
    let tall = rows.max(cols);
    let narrow = rows.min(cols);
    // Column-major `[tall, narrow]`: column c is q[c * tall .. (c + 1) * tall].
    let mut q: Vec<f64> = (0..tall * narrow).map(|_| standard_normal(rng)).collect();
    for c in 0..narrow {
        // Two passes of modified Gram–Schmidt against earlier columns ("twice is enough").
        for _pass in 0..2 {
            for p in 0..c {
                let (done, rest) = q.split_at_mut(c * tall);
                let qp = &done[p * tall..(p + 1) * tall];
                let qc = &mut rest[..tall];
                let dot: f64 = qp.iter().zip(qc.iter()).map(|(a, b)| a * b).sum();
                for (x, y) in qc.iter_mut().zip(qp) {
                    *x -= dot * y;
                }
            }
        }
        let col = &mut q[c * tall..(c + 1) * tall];
        let norm = col.iter().map(|x| x * x).sum::<f64>().sqrt();
        // Gram–Schmidt gives diag(R) = norm > 0, i.e. PyTorch's sign convention.
        for x in col.iter_mut() {
            *x /= norm;
        }
    }
    for r in 0..rows {
        for c in 0..cols {
            // If rows >= cols, w = Q; otherwise w = Qᵀ.
            let v = if rows >= cols {
                q[c * tall + r]
            } else {
                q[r * tall + c]
            };
            w[r * cols + c] = (gain * v) as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn gram(w: &[f32], rows: usize, cols: usize, by_cols: bool) -> Vec<f64> {
        let n = if by_cols { cols } else { rows };
        let mut g = vec![0.0; n * n];
        for a in 0..n {
            for b in 0..n {
                let mut s = 0.0;
                let len = if by_cols { rows } else { cols };
                for k in 0..len {
                    let (x, y) = if by_cols {
                        (w[k * cols + a], w[k * cols + b])
                    } else {
                        (w[a * cols + k], w[b * cols + k])
                    };
                    s += x as f64 * y as f64;
                }
                g[a * n + b] = s;
            }
        }
        g
    }

    #[test]
    fn orthogonal_is_orthonormal_times_gain() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for &(rows, cols, gain) in &[
            (88, 128, 2f64.sqrt()),
            (128, 2, 0.01),
            (128, 128, 1.0),
            (3, 5, 1.0),
        ] {
            let mut w = vec![0.0; rows * cols];
            orthogonal(&mut w, rows, cols, gain, &mut rng);
            let by_cols = rows >= cols;
            let g = gram(&w, rows, cols, by_cols);
            let n = rows.min(cols);
            for a in 0..n {
                for b in 0..n {
                    let want = if a == b { gain * gain } else { 0.0 };
                    assert!(
                        (g[a * n + b] - want).abs() < 1e-5 * (1.0 + gain * gain),
                        "{rows}x{cols} G[{a},{b}]"
                    );
                }
            }
        }
    }

    #[test]
    fn normal_moments() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| standard_normal(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(
            mean.abs() < 0.01 && (var - 1.0).abs() < 0.02,
            "mean {mean} var {var}"
        );
    }
}
