//! Helpers shared by the learner's integration tests: bit comparisons, and the f64 reference
//! implementations (scalar loops, exact `tanh` and `σ`) the gradient checks differentiate.

use rl::PpoLearner;

/// Every parameter of a learner (actor, critic, log-std) as bits, for bit-for-bit comparisons.
pub fn bits(l: &PpoLearner) -> Vec<u32> {
    l.actor()
        .params()
        .iter()
        .chain(l.critic().params())
        .chain(l.log_std())
        .map(|x| x.to_bits())
        .collect()
}

/// f64 reference forward in the crate's layout (`W_i`, `W_h`, `b_i`, `b_h`; gates r, z, n):
/// the states after every step, `[T, B, hidden]`.
#[allow(clippy::too_many_arguments)]
pub fn gru_ref(
    ni: usize,
    nh: usize,
    p: &[f64],
    x: &[f64],
    h0: &[f64],
    starts: &[bool],
    t: usize,
    b: usize,
) -> Vec<f64> {
    let g3 = 3 * nh;
    let w_i = &p[..ni * g3];
    let w_h = &p[ni * g3..(ni + nh) * g3];
    let b_i = &p[(ni + nh) * g3..(ni + nh + 1) * g3];
    let b_h = &p[(ni + nh + 1) * g3..];
    let sigma = |a: f64| 1.0 / (1.0 + (-a).exp());
    let mut h = h0.to_vec();
    let mut out = Vec::with_capacity(t * b * nh);
    for s in 0..t {
        let mut next = vec![0.0; b * nh];
        for j in 0..b {
            if starts[s * b + j] {
                h[j * nh..(j + 1) * nh].iter_mut().for_each(|v| *v = 0.0);
            }
            let xr = &x[(s * b + j) * ni..(s * b + j + 1) * ni];
            let hr = &h[j * nh..(j + 1) * nh];
            // Pre-activations of the input part and the recurrent part, per gate column.
            let lin = |col: usize| -> (f64, f64) {
                let gi = b_i[col] + (0..ni).map(|k| xr[k] * w_i[k * g3 + col]).sum::<f64>();
                let gh = b_h[col] + (0..nh).map(|k| hr[k] * w_h[k * g3 + col]).sum::<f64>();
                (gi, gh)
            };
            for k in 0..nh {
                let (ir, hr_) = lin(k);
                let (iz, hz) = lin(nh + k);
                let (in_, hn) = lin(2 * nh + k);
                let r = sigma(ir + hr_);
                let z = sigma(iz + hz);
                let n = (in_ + r * hn).tanh();
                next[j * nh + k] = (1.0 - z) * n + z * hr[k];
            }
        }
        h = next;
        out.extend_from_slice(&h);
    }
    out
}

/// f64 reference forward of an MLP in this crate's layout (per layer W `[in, out]` then b).
pub fn mlp_ref(sizes: &[usize], p: &[f64], x: &[f64], batch: usize) -> Vec<f64> {
    let mut cur = x.to_vec();
    let mut off = 0;
    let layers = sizes.len() - 1;
    for l in 0..layers {
        let (ni, no) = (sizes[l], sizes[l + 1]);
        let (w, b) = (
            &p[off..off + ni * no],
            &p[off + ni * no..off + ni * no + no],
        );
        off += ni * no + no;
        let mut next = vec![0.0; batch * no];
        for r in 0..batch {
            for o in 0..no {
                let mut s = b[o];
                for i in 0..ni {
                    s += cur[r * ni + i] * w[i * no + o];
                }
                next[r * no + o] = if l + 1 < layers { s.tanh() } else { s };
            }
        }
        cur = next;
    }
    cur
}

/// `‖a − fd‖ / ‖fd‖` (both as f64).
pub fn rel_err(analytic: &[f32], fd: &[f64]) -> f64 {
    let diff: f64 = analytic
        .iter()
        .zip(fd)
        .map(|(&a, &f)| (a as f64 - f).powi(2))
        .sum();
    let norm: f64 = fd.iter().map(|f| f * f).sum();
    (diff / norm.max(1e-300)).sqrt()
}
