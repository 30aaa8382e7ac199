//! Hot element-wise and thin-matrix loops, compiled twice: for the baseline target and with
//! AVX2 (chosen at run time, once per call, by a cached CPUID check).
//!
//! The bodies are plain Rust loops written so LLVM vectorises them (fixed-size accumulator
//! blocks, no early exits). Rust never contracts `a * b + c` into an FMA, and every loop keeps
//! the same association order in both versions, so both give bit-identical results: a run does
//! not depend on which CPU it ran on (the GEMMs of `matrixmultiply` aside).

/// Define `pub fn $name` that runs `$body` with AVX2 enabled when the CPU has it.
macro_rules! dispatch {
    ($(#[$m:meta])* pub fn $name:ident($($arg:ident : $ty:ty),* $(,)?) $body:block) => {
        $(#[$m])*
        #[allow(clippy::too_many_arguments)]
        pub fn $name($($arg: $ty),*) {
            #[inline(always)]
            #[allow(clippy::too_many_arguments)]
            fn body($($arg: $ty),*) $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                #[allow(clippy::too_many_arguments)]
                unsafe fn avx2($($arg: $ty),*) { body($($arg),*) }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU supports AVX2 (checked just above).
                    return unsafe { avx2($($arg),*) };
                }
            }
            body($($arg),*)
        }
    };
}

/// Width of the register blocks used below (a multiple of every SIMD width in use).
const BLOCK: usize = 16;

dispatch! {
    /// `z = b + x · W` for one row `x` (`[in]`) and row-major `W` (`[in, out]`): outputs in
    /// blocks of 16 kept in registers across the input loop (the batch-1 GEMV path).
    pub fn gemv_row(x: &[f32], w: &[f32], b: &[f32], z: &mut [f32]) {
        let n_out = b.len();
        let full = n_out / BLOCK * BLOCK;
        let mut o = 0;
        while o < full {
            let mut acc = [0.0f32; BLOCK];
            acc.copy_from_slice(&b[o..o + BLOCK]);
            for (i, &xi) in x.iter().enumerate() {
                let row = &w[i * n_out + o..i * n_out + o + BLOCK];
                for k in 0..BLOCK {
                    acc[k] += xi * row[k];
                }
            }
            z[o..o + BLOCK].copy_from_slice(&acc);
            o += BLOCK;
        }
        for oo in full..n_out {
            let mut s = b[oo];
            for (i, &xi) in x.iter().enumerate() {
                s += xi * w[i * n_out + oo];
            }
            z[oo] = s;
        }
    }
}

dispatch! {
    /// `p = W · d` for row-major `W` (`[in, out]`) and one row `d` (`[out]`): each output the
    /// dot product of a row of W with d, in partial sums of 16 lanes (the batch-1 input
    /// gradient, the white-box attacks' backward pass).
    pub fn gemv_rows_dot(w: &[f32], d: &[f32], p: &mut [f32]) {
        let n_out = d.len();
        let full = n_out / BLOCK * BLOCK;
        for (row, pi) in w.chunks_exact(n_out).zip(p.iter_mut()) {
            let mut acc = [0.0f32; BLOCK];
            for (r, dd) in row[..full]
                .chunks_exact(BLOCK)
                .zip(d[..full].chunks_exact(BLOCK))
            {
                for k in 0..BLOCK {
                    acc[k] += r[k] * dd[k];
                }
            }
            let mut s = 0.0f32;
            for a in acc {
                s += a;
            }
            for (r, dd) in row[full..].iter().zip(&d[full..]) {
                s += r * dd;
            }
            *pi = s;
        }
    }
}

dispatch! {
    /// Apply [`crate::tanh::tanh_fast`] in place.
    pub fn tanh_inplace(xs: &mut [f32]) {
        for x in xs.iter_mut() {
            *x = crate::tanh::tanh_fast(*x);
        }
    }
}

dispatch! {
    /// `Z ← tanh(Z + b)` row by row (bias broadcast over the rows of a row-major `Z`).
    pub fn bias_tanh(z: &mut [f32], b: &[f32]) {
        for row in z.chunks_exact_mut(b.len()) {
            for (x, &bb) in row.iter_mut().zip(b) {
                *x = crate::tanh::tanh_fast(*x + bb);
            }
        }
    }
}

dispatch! {
    /// `Z ← Z + b` row by row.
    pub fn add_bias_rows(z: &mut [f32], b: &[f32]) {
        for row in z.chunks_exact_mut(b.len()) {
            for (x, &bb) in row.iter_mut().zip(b) {
                *x += bb;
            }
        }
    }
}

dispatch! {
    /// `d ← d ⊙ (1 − a²)`: the tanh derivative expressed through the tanh output `a`.
    pub fn mul_tanh_derivative(d: &mut [f32], a: &[f32]) {
        for (g, &y) in d.iter_mut().zip(a) {
            *g *= 1.0 - y * y;
        }
    }
}

dispatch! {
    /// `db += Σ_rows d` for a row-major `d` of width `db.len()` (bias gradient).
    pub fn add_column_sums(db: &mut [f32], d: &[f32]) {
        for row in d.chunks_exact(db.len()) {
            for (g, v) in db.iter_mut().zip(row) {
                *g += v;
            }
        }
    }
}

/// Inputs per stack-resident chunk in the thin kernels (covers the usual widths in one chunk).
const CHUNK: usize = 256;

dispatch! {
    /// Thin-output forward layer `Z = b + X · W` for `X` `[batch, in]`, `W` `[in, out]` with
    /// `out` small (the actor and critic heads): each column of `W` is copied to a contiguous
    /// stack chunk, then one 16-lane dot product per row. (matrixmultiply would pad `out` to its
    /// kernel width.)
    pub fn thin_forward(x: &[f32], w: &[f32], b: &[f32], z: &mut [f32], n_in: usize) {
        let n_out = b.len();
        let batch = x.len() / n_in;
        for r in 0..batch {
            z[r * n_out..(r + 1) * n_out].copy_from_slice(b);
        }
        let mut col = [0.0f32; CHUNK];
        let mut start = 0;
        while start < n_in {
            let len = CHUNK.min(n_in - start);
            for o in 0..n_out {
                for (k, c) in col[..len].iter_mut().enumerate() {
                    *c = w[(start + k) * n_out + o];
                }
                for r in 0..batch {
                    let xr = &x[r * n_in + start..r * n_in + start + len];
                    z[r * n_out + o] += dot(xr, &col[..len]);
                }
            }
            start += len;
        }
    }
}

/// 16-lane dot product (same association order everywhere).
#[inline(always)]
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; BLOCK];
    let full = a.len() / BLOCK * BLOCK;
    for (ca, cb) in a[..full]
        .chunks_exact(BLOCK)
        .zip(b[..full].chunks_exact(BLOCK))
    {
        for k in 0..BLOCK {
            acc[k] += ca[k] * cb[k];
        }
    }
    let mut s = 0.0f32;
    for v in acc {
        s += v;
    }
    for (x, y) in a[full..].iter().zip(&b[full..]) {
        s += x * y;
    }
    s
}

dispatch! {
    /// Thin-output backward: `dW += Xᵀ · δ` (`dW` `[in, out]`) and, if `dx` is not empty,
    /// `dX = δ · Wᵀ` (`[batch, in]`), for a small `out`; contiguous axpys over stack chunks.
    pub fn thin_backward(x: &[f32], delta: &[f32], w: &[f32], dw: &mut [f32], dx: &mut [f32], n_in: usize, n_out: usize) {
        let batch = delta.len() / n_out;
        let mut col = [0.0f32; CHUNK];
        let mut start = 0;
        while start < n_in {
            let len = CHUNK.min(n_in - start);
            for o in 0..n_out {
                // dW[:, o] += Σ_r δ[r, o] · X[r, :]
                col[..len].iter_mut().for_each(|c| *c = 0.0);
                for r in 0..batch {
                    let d = delta[r * n_out + o];
                    let xr = &x[r * n_in + start..r * n_in + start + len];
                    for (c, &xv) in col[..len].iter_mut().zip(xr) {
                        *c += d * xv;
                    }
                }
                for (k, c) in col[..len].iter().enumerate() {
                    dw[(start + k) * n_out + o] += c;
                }
                if dx.is_empty() {
                    continue;
                }
                // dX[r, :] (+)= δ[r, o] · W[:, o]
                for (k, c) in col[..len].iter_mut().enumerate() {
                    *c = w[(start + k) * n_out + o];
                }
                for r in 0..batch {
                    let d = delta[r * n_out + o];
                    let dxr = &mut dx[r * n_in + start..r * n_in + start + len];
                    if o == 0 {
                        for (g, &wv) in dxr.iter_mut().zip(&col[..len]) {
                            *g = d * wv;
                        }
                    } else {
                        for (g, &wv) in dxr.iter_mut().zip(&col[..len]) {
                            *g += d * wv;
                        }
                    }
                }
            }
            start += len;
        }
    }
}

dispatch! {
    /// One Adam update of `params` (PyTorch's formula; see [`crate::adam`]).
    pub fn adam_update(
        params: &mut [f32],
        grads: &[f32],
        m: &mut [f32],
        v: &mut [f32],
        grad_scale: f32,
        one_m_b1: f32,
        beta2: f32,
        one_m_b2: f32,
        step_size: f32,
        inv_bc2_sqrt: f32,
        eps: f32,
    ) {
        for (((p, &g), m), v) in params.iter_mut().zip(grads).zip(m.iter_mut()).zip(v.iter_mut()) {
            let g = g * grad_scale;
            // m.lerp_(g, 1 − β₁), as PyTorch writes it.
            *m += one_m_b1 * (g - *m);
            *v = beta2 * *v + one_m_b2 * g * g;
            let denom = v.sqrt() * inv_bc2_sqrt + eps;
            *p -= step_size * *m / denom;
        }
    }
}

/// Σ x² with 16 independent f32 lanes (vectorisable), summed in f64.
pub fn sum_sq(xs: &[f32]) -> f64 {
    let mut out = 0.0f64;
    sum_sq_into(xs, std::slice::from_mut(&mut out));
    out
}

dispatch! {
    /// `out[0] = Σ x²` (the body of [`sum_sq`]).
    pub fn sum_sq_into(xs: &[f32], out: &mut [f64]) {
        let mut acc = [0.0f32; BLOCK];
        let chunks = xs.chunks_exact(BLOCK);
        let rest = chunks.remainder();
        for c in chunks {
            for k in 0..BLOCK {
                acc[k] += c[k] * c[k];
            }
        }
        let mut s: f64 = acc.iter().map(|&a| a as f64).sum();
        for &x in rest {
            s += (x as f64) * (x as f64);
        }
        out[0] = s;
    }
}

dispatch! {
    /// `xs *= c`.
    pub fn scale(xs: &mut [f32], c: f32) {
        for x in xs.iter_mut() {
            *x *= c;
        }
    }
}
