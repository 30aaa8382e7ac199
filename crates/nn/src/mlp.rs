//! Multi-layer perceptron with tanh hidden layers and a linear head, forward and backward by hand.
//!
//! Layout: parameters live in one flat `Vec<f32>`; layer `l` is its weight matrix `W_l`, stored
//! row-major as `[in, out]` (so `W_l[i][o]` is at `i * out + o`, the *transpose* of PyTorch's
//! `[out, in]`), followed by its bias `b_l` (`[out]`). Gradients use the same layout, which makes
//! Adam and the global gradient-norm clip single loops over flat slices.
//!
//! Forward, for a row-major batch `X` of shape `[B, in]`:
//! `Z_l = A_{l-1} W_l + b_l`, `A_l = tanh(Z_l)` for hidden layers, `A_L = Z_L` for the head.
//! Backward, given `δ_L = ∂L/∂Z_L`:
//! `∂L/∂W_l += A_{l-1}ᵀ δ_l`, `∂L/∂b_l += Σ_batch δ_l`, `δ_{l-1} = (δ_l W_lᵀ) ⊙ (1 − A_{l-1}²)`.
//! The transposes are expressed as strides to `matrixmultiply::sgemm`; nothing is copied.
//! At batch 1 the forward pass uses a GEMV loop instead (sgemm's packing dominates there).
//!
//! Activations and deltas live in a caller-owned [`MlpWorkspace`] that grows to the largest batch
//! seen and is then reused: no allocation per update.

use crate::init::orthogonal;
use crate::simd::{
    add_bias_rows, add_column_sums, bias_tanh, gemv_row, gemv_rows_dot, mul_tanh_derivative,
    tanh_inplace, thin_backward, thin_forward,
};
use rand_chacha::ChaCha8Rng;
use std::ops::Range;

/// Layers with at most this many outputs (the actor and critic heads) use hand-written thin
/// kernels instead of `sgemm`, which would pad them to its kernel width.
pub const THIN_MAX_OUT: usize = 4;

/// A tanh MLP: layer sizes `[in, h1, …, out]` and one flat parameter vector.
#[derive(Clone, Debug, PartialEq)]
pub struct Mlp {
    sizes: Vec<usize>,
    params: Vec<f32>,
}

/// Preallocated activations and delta buffers for one [`Mlp`] (reused across calls).
#[derive(Clone, Debug, Default)]
pub struct MlpWorkspace {
    batch_capacity: usize,
    /// Output of each layer (`tanh` for hidden layers, linear for the head), `[capacity, size]`.
    acts: Vec<Vec<f32>>,
    delta: Vec<f32>,
    delta_prev: Vec<f32>,
}

impl MlpWorkspace {
    /// An empty workspace; it sizes itself on first use.
    pub fn new() -> Self {
        Self::default()
    }

    fn ensure(&mut self, sizes: &[usize], batch: usize) {
        let layers = sizes.len() - 1;
        if self.acts.len() == layers
            && self.batch_capacity >= batch
            && self
                .acts
                .iter()
                .zip(&sizes[1..])
                .all(|(a, &s)| a.len() == s * self.batch_capacity)
        {
            return;
        }
        let cap = batch.max(self.batch_capacity).max(1);
        let widest = sizes.iter().copied().max().unwrap_or(1);
        self.batch_capacity = cap;
        self.acts = sizes[1..].iter().map(|&s| vec![0.0; s * cap]).collect();
        self.delta = vec![0.0; widest * cap];
        self.delta_prev = vec![0.0; widest * cap];
    }

    /// The start of a backward pass: δ ← `d_out` (`forward` sized δ for the widest layer at
    /// the batch capacity). Returns the activations it reads and the two δ buffers it swaps.
    fn seed_delta(&mut self, d_out: &[f32]) -> (&[Vec<f32>], &mut Vec<f32>, &mut Vec<f32>) {
        let MlpWorkspace {
            acts,
            delta,
            delta_prev,
            ..
        } = self;
        delta[..d_out.len()].copy_from_slice(d_out);
        (acts, delta, delta_prev)
    }
}

/// Where [`Mlp::backward`] puts the parameter gradient.
pub enum Grads<'g> {
    /// Added to what the slice holds (zero it first for a fresh gradient).
    Add(&'g mut [f32]),
    /// Written over it (saves zeroing it and reading it in the GEMMs; what the PPO update uses).
    Overwrite(&'g mut [f32]),
}

impl Mlp {
    /// An all-zero MLP with the given layer sizes `[in, hidden…, out]`.
    ///
    /// # Panics
    /// If fewer than two sizes are given or any size is zero.
    pub fn zeros(sizes: &[usize]) -> Self {
        assert!(
            sizes.len() >= 2,
            "an MLP needs at least input and output sizes"
        );
        assert!(
            sizes.iter().all(|&s| s > 0),
            "MLP layer sizes must be positive: {sizes:?}"
        );
        let n: usize = sizes.windows(2).map(|w| w[0] * w[1] + w[1]).sum();
        Self {
            sizes: sizes.to_vec(),
            params: vec![0.0; n],
        }
    }

    /// SB3/CleanRL initialisation: orthogonal weights (gain `hidden_gain` for hidden layers,
    /// `head_gain` for the last layer) and zero biases. SB3 uses √2 for hidden layers, 0.01 for
    /// the actor head and 1.0 for the critic head.
    pub fn orthogonal(
        sizes: &[usize],
        hidden_gain: f64,
        head_gain: f64,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let mut mlp = Self::zeros(sizes);
        let layers = mlp.num_layers();
        for l in 0..layers {
            let (i, o) = (sizes[l], sizes[l + 1]);
            let gain = if l + 1 == layers {
                head_gain
            } else {
                hidden_gain
            };
            let w = mlp.weight_range(l);
            orthogonal(&mut mlp.params[w], i, o, gain, rng);
        }
        mlp
    }

    /// Layer sizes `[in, hidden…, out]`.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }
    /// Number of affine layers.
    pub fn num_layers(&self) -> usize {
        self.sizes.len() - 1
    }
    /// Input width.
    pub fn input_dim(&self) -> usize {
        self.sizes[0]
    }
    /// Output width.
    pub fn output_dim(&self) -> usize {
        *self.sizes.last().expect("non-empty")
    }
    /// Total number of parameters.
    pub fn num_params(&self) -> usize {
        self.params.len()
    }
    /// All parameters, flat (see the module docs for the layout).
    pub fn params(&self) -> &[f32] {
        &self.params
    }
    /// All parameters, flat and mutable.
    pub fn params_mut(&mut self) -> &mut [f32] {
        &mut self.params
    }

    /// Index range of layer `l`'s weight matrix (`[in, out]` row-major) in the flat vector.
    pub fn weight_range(&self, l: usize) -> Range<usize> {
        let start: usize = self.sizes[..=l]
            .windows(2)
            .map(|w| w[0] * w[1] + w[1])
            .sum();
        start..start + self.sizes[l] * self.sizes[l + 1]
    }
    /// Index range of layer `l`'s bias in the flat vector.
    pub fn bias_range(&self, l: usize) -> Range<usize> {
        let w = self.weight_range(l);
        w.end..w.end + self.sizes[l + 1]
    }
    /// Layer `l`'s weights, `[in, out]` row-major: `W[i][o]` at `i * out + o`.
    pub fn weight(&self, l: usize) -> &[f32] {
        &self.params[self.weight_range(l)]
    }
    /// Mutable layer `l` weights, `[in, out]` row-major.
    pub fn weight_mut(&mut self, l: usize) -> &mut [f32] {
        let r = self.weight_range(l);
        &mut self.params[r]
    }
    /// Layer `l`'s bias.
    pub fn bias(&self, l: usize) -> &[f32] {
        &self.params[self.bias_range(l)]
    }
    /// Mutable layer `l` bias.
    pub fn bias_mut(&mut self, l: usize) -> &mut [f32] {
        let r = self.bias_range(l);
        &mut self.params[r]
    }

    /// Forward pass of a row-major batch `x` (`[batch, in]`); returns the head output
    /// `[batch, out]`, a view into `ws`. Activations stay in `ws` for [`Mlp::backward`].
    pub fn forward<'w>(&self, x: &[f32], batch: usize, ws: &'w mut MlpWorkspace) -> &'w [f32] {
        assert_eq!(
            x.len(),
            batch * self.input_dim(),
            "Mlp::forward: input is not [batch, in]"
        );
        ws.ensure(&self.sizes, batch);
        let layers = self.num_layers();
        for l in 0..layers {
            let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
            let (before, after) = ws.acts.split_at_mut(l);
            let input: &[f32] = if l == 0 {
                x
            } else {
                &before[l - 1][..batch * n_in]
            };
            let z = &mut after[0][..batch * n_out];
            let w = self.weight(l);
            let b = self.bias(l);
            if batch == 1 {
                gemv_row(input, w, b, z);
            } else if n_out <= THIN_MAX_OUT {
                thin_forward(input, w, b, z, n_in);
            } else {
                // Z = X · W, then the bias (fused with tanh below for hidden layers).
                // SAFETY: X is [batch, n_in], W is [n_in, n_out], Z is [batch, n_out], all
                // row-major and in bounds (checked by the slice lengths above).
                unsafe {
                    matrixmultiply::sgemm(
                        batch,
                        n_in,
                        n_out,
                        1.0,
                        input.as_ptr(),
                        n_in as isize,
                        1,
                        w.as_ptr(),
                        n_out as isize,
                        1,
                        0.0,
                        z.as_mut_ptr(),
                        n_out as isize,
                        1,
                    );
                }
                if l + 1 < layers {
                    bias_tanh(z, b);
                } else {
                    add_bias_rows(z, b);
                }
                continue;
            }
            if l + 1 < layers {
                tanh_inplace(z);
            }
        }
        &ws.acts[layers - 1][..batch * self.output_dim()]
    }

    /// The gradient of a loss with respect to the input: `d_x` (`[batch, in]`) = ∂L/∂x for the
    /// batch last given to [`Mlp::forward`] with the same `ws`, where `d_out` is ∂L/∂output
    /// (`[batch, out]`). No parameter gradient; what a white-box attack on the observation and
    /// SA-PPO's inner maximisation need (the policy's sensitivity to what it reads). One row
    /// goes through dot products, a batch through GEMMs as in the backward pass.
    pub fn input_gradient(&self, ws: &mut MlpWorkspace, d_out: &[f32], d_x: &mut [f32]) {
        let layers = self.num_layers();
        assert!(
            ws.acts.len() == layers && ws.batch_capacity > 0,
            "Mlp::input_gradient before forward"
        );
        let batch = d_out.len() / self.output_dim();
        assert!(
            d_out.len() == batch * self.output_dim() && batch <= ws.batch_capacity,
            "Mlp::input_gradient: d_out is not [batch, out]"
        );
        self.check_input_gradient("Mlp::input_gradient", d_x, batch);
        let (acts, delta, delta_prev) = ws.seed_delta(d_out);
        for l in (0..layers).rev() {
            let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
            let w = self.weight(l);
            let d = &delta[..batch * n_out];
            // δ_{l−1} = δ_l · W_lᵀ (W is [in, out] row-major), then ⊙ (1 − A_{l−1}²) below.
            let dp = &mut delta_prev[..batch * n_in];
            if batch == 1 || n_out <= THIN_MAX_OUT {
                for (r, p) in dp.chunks_exact_mut(n_in).enumerate() {
                    gemv_rows_dot(w, &d[r * n_out..(r + 1) * n_out], p);
                }
            } else {
                delta_times_weights_t(d, w, dp, batch, n_in, n_out);
            }
            if l > 0 {
                mul_tanh_derivative(dp, &acts[l - 1][..batch * n_in]);
            }
            std::mem::swap(delta, delta_prev);
        }
        d_x.copy_from_slice(&delta[..batch * self.input_dim()]);
    }

    /// The same network in f64, one scalar loop per output (no GEMM, no fast tanh): the
    /// reference the fast paths are checked against, and fine enough for finite differences
    /// that f32 cannot resolve. `x` is `[batch, in]`; returns `[batch, out]`.
    pub fn forward_f64(&self, x: &[f64], batch: usize) -> Vec<f64> {
        assert_eq!(
            x.len(),
            batch * self.input_dim(),
            "Mlp::forward_f64: input is not [batch, in]"
        );
        let mut cur = x.to_vec();
        for l in 0..self.num_layers() {
            let (ni, no) = (self.sizes[l], self.sizes[l + 1]);
            let (w, b) = (self.weight(l), self.bias(l));
            let mut next = vec![0.0; batch * no];
            for r in 0..batch {
                for o in 0..no {
                    let mut s = b[o] as f64;
                    for i in 0..ni {
                        s += cur[r * ni + i] * w[i * no + o] as f64;
                    }
                    next[r * no + o] = if l + 1 < self.num_layers() {
                        s.tanh()
                    } else {
                        s
                    };
                }
            }
            cur = next;
        }
        cur
    }

    /// Panics unless `d_x` is `[batch, in]` (`who` names the caller).
    fn check_input_gradient(&self, who: &str, d_x: &[f32], batch: usize) {
        assert_eq!(
            d_x.len(),
            batch * self.input_dim(),
            "{who}: d_x is not [batch, in]"
        );
    }

    /// Backward pass for the batch last given to [`Mlp::forward`] with the same `ws`.
    ///
    /// `x` is that input again, `d_out` is `∂L/∂output` (`[batch, out]`). The parameter
    /// gradient goes into `grads` (same layout as [`Mlp::params`]), added or written over;
    /// with `d_x` (`[batch, in]`), ∂L/∂x too, from the same pass (layer 0's δ times its Wᵀ):
    /// what a layer below the MLP needs (the recurrent actor's GRU).
    pub fn backward(
        &self,
        x: &[f32],
        batch: usize,
        ws: &mut MlpWorkspace,
        d_out: &[f32],
        grads: Grads<'_>,
        mut d_x: Option<&mut [f32]>,
    ) {
        let (grads, overwrite) = match grads {
            Grads::Add(g) => (g, false),
            Grads::Overwrite(g) => (g, true),
        };
        if let Some(d_x) = &d_x {
            self.check_input_gradient("Mlp::backward", d_x, batch);
        }
        assert_eq!(
            grads.len(),
            self.params.len(),
            "Mlp::backward: grads length"
        );
        assert_eq!(
            d_out.len(),
            batch * self.output_dim(),
            "Mlp::backward: d_out is not [batch, out]"
        );
        assert_eq!(
            x.len(),
            batch * self.input_dim(),
            "Mlp::backward: input is not [batch, in]"
        );
        assert!(
            ws.batch_capacity >= batch && ws.acts.len() == self.num_layers(),
            "Mlp::backward before forward"
        );
        let (acts, delta, delta_prev) = ws.seed_delta(d_out);
        for l in (0..self.num_layers()).rev() {
            let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
            let input: &[f32] = if l == 0 {
                x
            } else {
                &acts[l - 1][..batch * n_in]
            };
            let d = &delta[..batch * n_out];
            let (wr, br) = (self.weight_range(l), self.bias_range(l));
            if overwrite {
                grads[br.clone()].iter_mut().for_each(|g| *g = 0.0);
            }
            if n_out <= THIN_MAX_OUT {
                if overwrite {
                    grads[wr.clone()].iter_mut().for_each(|g| *g = 0.0);
                }
                // Thin head: the same three products by hand (see `simd::thin_backward`).
                let dp: &mut [f32] = if l == 0 {
                    d_x.take().unwrap_or(&mut [])
                } else {
                    &mut delta_prev[..batch * n_in]
                };
                thin_backward(input, d, self.weight(l), &mut grads[wr], dp, n_in, n_out);
                add_column_sums(&mut grads[br], d);
                if l == 0 {
                    break;
                }
                mul_tanh_derivative(dp, input);
                std::mem::swap(delta, delta_prev);
                continue;
            }
            // ∂L/∂W_l (+)= A_{l-1}ᵀ · δ_l   (Aᵀ by strides: row stride 1, column stride n_in)
            // SAFETY: Aᵀ is [n_in, batch], δ is [batch, n_out], dW is [n_in, n_out], in bounds.
            unsafe {
                matrixmultiply::sgemm(
                    n_in,
                    batch,
                    n_out,
                    1.0,
                    input.as_ptr(),
                    1,
                    n_in as isize,
                    d.as_ptr(),
                    n_out as isize,
                    1,
                    if overwrite { 0.0 } else { 1.0 },
                    grads[wr].as_mut_ptr(),
                    n_out as isize,
                    1,
                );
            }
            // ∂L/∂b_l += Σ_batch δ_l
            add_column_sums(&mut grads[br], d);
            if l == 0 {
                if let Some(dx) = d_x.take() {
                    // ∂L/∂x = δ_0 · W_0ᵀ (no activation below the input).
                    delta_times_weights_t(d, self.weight(0), dx, batch, n_in, n_out);
                }
                break;
            }
            // δ_{l-1} = (δ_l · W_lᵀ) ⊙ (1 − A_{l-1}²)   (Wᵀ by strides)
            let dp = &mut delta_prev[..batch * n_in];
            let w = self.weight(l);
            delta_times_weights_t(d, w, dp, batch, n_in, n_out);
            mul_tanh_derivative(dp, input);
            std::mem::swap(delta, delta_prev);
        }
    }
}

/// `dp = δ · Wᵀ` for δ `[batch, n_out]` and a layer's W `[n_in, n_out]` (row-major; Wᵀ by
/// strides): the gradient passed back through a layer, in the backward pass and the input
/// gradient.
fn delta_times_weights_t(
    d: &[f32],
    w: &[f32],
    dp: &mut [f32],
    batch: usize,
    n_in: usize,
    n_out: usize,
) {
    assert!(d.len() == batch * n_out && w.len() == n_in * n_out && dp.len() == batch * n_in);
    // SAFETY: δ is [batch, n_out], Wᵀ is [n_out, n_in], dp is [batch, n_in], in bounds (checked).
    unsafe {
        matrixmultiply::sgemm(
            batch,
            n_out,
            n_in,
            1.0,
            d.as_ptr(),
            n_out as isize,
            1,
            w.as_ptr(),
            1,
            n_out as isize,
            0.0,
            dp.as_mut_ptr(),
            n_in as isize,
            1,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// The f64 reference forward pass on an f32 input.
    fn reference_forward(mlp: &Mlp, x: &[f32], batch: usize) -> Vec<f64> {
        let x: Vec<f64> = x.iter().map(|&v| v as f64).collect();
        mlp.forward_f64(&x, batch)
    }

    #[test]
    fn the_input_gradient_matches_finite_differences() {
        // One row (dot products) and a batch (GEMMs); widths above the thin-head limit.
        for (batch, hidden) in [(1usize, 16usize), (2, 16), (5, 40)] {
            input_gradient_case(&mut mlp_with(hidden), batch);
        }
    }

    fn mlp_with(hidden: usize) -> Mlp {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut mlp = Mlp::orthogonal(&[9, hidden, 12, 3], 2f64.sqrt(), 1.0, &mut rng);
        for (k, b) in mlp.params_mut().iter_mut().enumerate() {
            *b += 0.05 * (k as f32 * 0.7).sin();
        }
        mlp
    }

    fn input_gradient_case(mlp: &mut Mlp, batch: usize) {
        let mlp = &*mlp;
        let x: Vec<f32> = (0..batch * 9).map(|k| (k as f32 * 0.37).sin()).collect();
        // L = Σ c · output, c fixed.
        let c: Vec<f32> = (0..batch * 3).map(|k| 1.0 - 0.4 * k as f32).collect();
        let mut ws = MlpWorkspace::new();
        mlp.forward(&x, batch, &mut ws);
        let mut d_x = vec![0.0f32; x.len()];
        mlp.input_gradient(&mut ws, &c, &mut d_x);
        let loss = |x: &[f64]| -> f64 {
            let out = mlp.forward_f64(x, batch);
            out.iter().zip(&c).map(|(o, &c)| o * c as f64).sum()
        };
        let x64: Vec<f64> = x.iter().map(|&v| v as f64).collect();
        let scale = d_x.iter().fold(0.0f64, |m, g| m.max(g.abs() as f64));
        for k in 0..x.len() {
            let h = 1e-5;
            let (mut a, mut b) = (x64.clone(), x64.clone());
            a[k] += h;
            b[k] -= h;
            let fd = (loss(&a) - loss(&b)) / (2.0 * h);
            let err = (d_x[k] as f64 - fd).abs();
            assert!(
                err <= 1e-4 * fd.abs().max(0.1 * scale),
                "entry {k}: {} against finite differences {fd}",
                d_x[k]
            );
        }
    }

    #[test]
    fn the_backward_pass_with_input_gradient_agrees_with_both_halves() {
        // A wide first layer (GEMM) and a thin one (the hand-written kernel).
        for sizes in [&[9usize, 16, 12, 3][..], &[7, 3]] {
            let mut rng = ChaCha8Rng::seed_from_u64(4);
            let mlp = Mlp::orthogonal(sizes, 2f64.sqrt(), 1.0, &mut rng);
            let (ni, no, batch) = (sizes[0], *sizes.last().unwrap(), 5);
            let x: Vec<f32> = (0..batch * ni).map(|k| (k as f32 * 0.37).sin()).collect();
            let c: Vec<f32> = (0..batch * no).map(|k| 1.0 - 0.3 * k as f32).collect();
            let mut ws = MlpWorkspace::new();
            let (mut g1, mut g2) = (vec![1.0; mlp.num_params()], vec![2.0; mlp.num_params()]);
            let (mut dx1, mut dx2) = (vec![0.0; x.len()], vec![0.0; x.len()]);
            mlp.forward(&x, batch, &mut ws);
            mlp.backward(&x, batch, &mut ws, &c, Grads::Overwrite(&mut g1), None);
            mlp.forward(&x, batch, &mut ws);
            mlp.input_gradient(&mut ws, &c, &mut dx1);
            mlp.forward(&x, batch, &mut ws);
            mlp.backward(
                &x,
                batch,
                &mut ws,
                &c,
                Grads::Overwrite(&mut g2),
                Some(&mut dx2),
            );
            assert_eq!(g1, g2, "{sizes:?}: parameter gradients");
            for (a, b) in dx1.iter().zip(&dx2) {
                assert!(
                    (a - b).abs() <= 1e-5 * a.abs().max(1.0),
                    "{sizes:?}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn forward_matches_reference_for_batch_1_and_many() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut mlp = Mlp::orthogonal(&[5, 7, 6, 3], 2f64.sqrt(), 1.0, &mut rng);
        for (k, b) in mlp.params_mut().iter_mut().enumerate() {
            *b += 0.01 * (k as f32).sin();
        }
        let mut ws = MlpWorkspace::new();
        for batch in [1usize, 2, 9] {
            let x: Vec<f32> = (0..batch * 5).map(|k| (0.3 * k as f32).cos()).collect();
            let out = mlp.forward(&x, batch, &mut ws).to_vec();
            let want = reference_forward(&mlp, &x, batch);
            for (a, b) in out.iter().zip(&want) {
                assert!((*a as f64 - b).abs() < 1e-5, "batch {batch}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn layout_accessors_partition_params() {
        let mlp = Mlp::zeros(&[4, 3, 2]);
        assert_eq!(mlp.num_params(), 4 * 3 + 3 + 3 * 2 + 2);
        assert_eq!(mlp.weight_range(0), 0..12);
        assert_eq!(mlp.bias_range(0), 12..15);
        assert_eq!(mlp.weight_range(1), 15..21);
        assert_eq!(mlp.bias_range(1), 21..23);
    }
}
