//! A gated recurrent unit (GRU) layer, forward and backpropagation through time by hand: the
//! recurrent core a memory-carrying policy is built on.
//!
//! Gates follow PyTorch's `nn.GRU`: for an input row `x` and the state `h` entering the step,
//!
//! ```text
//! r  = σ(x W_ir + b_ir + h W_hr + b_hr)
//! z  = σ(x W_iz + b_iz + h W_hz + b_hz)
//! n  = tanh(x W_in + b_in + r ⊙ (h W_hn + b_hn))
//! h' = (1 − z) ⊙ n + z ⊙ h            (computed as n + z ⊙ (h − n), like PyTorch's kernel)
//! ```
//!
//! Layout: one flat `Vec<f32>`, in this order (each weight matrix row-major `[in, out]`, the
//! transpose of PyTorch's `weight_ih_l0` / `weight_hh_l0`, as in [`crate::mlp`]):
//!
//! | part  | shape                 | columns                    |
//! |-------|-----------------------|----------------------------|
//! | `W_i` | `[input, 3·hidden]`   | gate blocks r, z, n        |
//! | `W_h` | `[hidden, 3·hidden]`  | gate blocks r, z, n        |
//! | `b_i` | `[3·hidden]`          | `b_ir`, `b_iz`, `b_in`     |
//! | `b_h` | `[3·hidden]`          | `b_hr`, `b_hz`, `b_hn`     |
//!
//! so `W_i[k][g·hidden + j]` is at `k · 3·hidden + g·hidden + j` for gate `g` (0 r, 1 z, 2 n).
//! Gradients use the same layout. The two biases stay apart (rather than summed) because `b_hn`
//! sits inside `r ⊙ (…)`.
//!
//! A sequence is time-major: `x` is `[T, B, input]`, states `[T, B, hidden]`, and `starts`
//! (`[T, B]`) marks episode starts, where a row's state is reset to zero *before* that step, so
//! neither values nor gradients flow across an episode boundary. The input part of the gates is
//! one GEMM over all `T·B` rows; the recurrent part is one GEMM over the `B` rows per step (a
//! GEMV loop at `B = 1`). [`Gru::step`] runs exactly the same arithmetic as one step of
//! [`Gru::forward_sequence`], so a rollout's states equal the training pass's bit for bit at
//! the same batch size.
//!
//! `tanh` is [`crate::tanh::tanh_fast`] (clamped to `[−1, 1]`: it overshoots 1 by one ulp near
//! its own clamp, and a GRU's state feeds back), and `σ(a) = (1 + tanh(a/2)) / 2`, the exact
//! identity on the same kernel, so the gate loops vectorise and have no libm call.
//!
//! Everything a step keeps for the backward pass lives in a caller-owned [`GruWorkspace`] that
//! grows to the largest `T·B` seen and is then reused (no allocation per call from this module;
//! `matrixmultiply` allocates its own packing buffers inside each GEMM).

use crate::init::orthogonal;
use crate::simd::{add_bias_rows, add_column_sums, gemv_row};
use crate::tanh::tanh_fast;
use rand_chacha::ChaCha8Rng;
use std::ops::Range;

/// A single-layer GRU: `input` features in, a `hidden`-wide state out, one flat parameter vector
/// (layout in the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Gru {
    input: usize,
    hidden: usize,
    params: Vec<f32>,
}

/// Preallocated buffers for one [`Gru`]: what [`Gru::forward_sequence`] keeps for
/// [`Gru::backward_sequence`], and the backward pass's own scratch. Grows to the largest `T·B`
/// seen; reused across calls.
#[derive(Clone, Debug, Default)]
pub struct GruWorkspace {
    input: usize,
    hidden: usize,
    /// Rows (`T·B`) the forward buffers hold.
    rows_cap: usize,
    /// `T` and `B` of the last `forward_sequence`; `steps == 0` when there is nothing to
    /// backpropagate (never run, or a [`Gru::step`] since, which reuses the first `B` rows).
    steps: usize,
    batch: usize,
    /// The input sequence, `[T·B, input]` (the weight gradient needs it).
    x: Vec<f32>,
    /// Episode starts, `[T·B]`.
    starts: Vec<bool>,
    /// `x W_i + b_i`, `[T·B, 3·hidden]`.
    gi: Vec<f32>,
    /// `h W_h + b_h` with `h` the state entering each step, `[T·B, 3·hidden]`.
    gh: Vec<f32>,
    /// Gate activations r, z, n per row, `[T·B, 3·hidden]`.
    gates: Vec<f32>,
    /// The state entering each step (after resets), `[T·B, hidden]`.
    h_prev: Vec<f32>,
    /// The state after each step (the output), `[T·B, hidden]`.
    h_out: Vec<f32>,
    /// ∂L/∂ of the gates' input part and recurrent part (`[T·B, 3·hidden]` each).
    d_gi: Vec<f32>,
    d_gh: Vec<f32>,
    /// ∂L/∂h flowing back into the previous step, `[B, hidden]`.
    d_carry: Vec<f32>,
}

impl GruWorkspace {
    /// An empty workspace; it sizes itself on first use.
    pub fn new() -> Self {
        Self::default()
    }

    /// Make the forward buffers hold `rows` rows of a GRU of these widths.
    fn ensure(&mut self, input: usize, hidden: usize, rows: usize) {
        if self.input != input || self.hidden != hidden {
            *self = Self {
                input,
                hidden,
                ..Self::default()
            };
        }
        if rows <= self.rows_cap {
            return;
        }
        let cap = rows;
        self.rows_cap = cap;
        self.x.resize(cap * input, 0.0);
        self.starts.resize(cap, false);
        for v in [&mut self.gi, &mut self.gh, &mut self.gates] {
            v.resize(cap * 3 * hidden, 0.0);
        }
        for v in [&mut self.h_prev, &mut self.h_out] {
            v.resize(cap * hidden, 0.0);
        }
    }

    /// Make the backward scratch hold `rows` rows and a batch of `batch`.
    fn ensure_backward(&mut self, rows: usize, batch: usize) {
        let g = rows * 3 * self.hidden;
        if self.d_gi.len() < g {
            self.d_gi.resize(g, 0.0);
            self.d_gh.resize(g, 0.0);
        }
        if self.d_carry.len() < batch * self.hidden {
            self.d_carry.resize(batch * self.hidden, 0.0);
        }
    }
}

impl Gru {
    /// An all-zero GRU.
    ///
    /// # Panics
    /// If `input` or `hidden` is zero.
    pub fn zeros(input: usize, hidden: usize) -> Self {
        assert!(
            input > 0 && hidden > 0,
            "GRU sizes must be positive: input {input}, hidden {hidden}"
        );
        let g = 3 * hidden;
        Self {
            input,
            hidden,
            params: vec![0.0; input * g + hidden * g + 2 * g],
        }
    }

    /// Orthogonal initialisation, deterministic for the RNG's state: each gate's input block
    /// (`[input, hidden]`) and recurrent block (`[hidden, hidden]`) is a separate (semi-)
    /// orthogonal matrix of gain 1 (drawn in the order `W_ir, W_iz, W_in, W_hr, W_hz, W_hn`),
    /// biases zero. Orthogonal recurrent blocks keep the state's scale through time at the
    /// start of training; per gate because each gate's block acts on its own.
    pub fn init(input: usize, hidden: usize, rng: &mut ChaCha8Rng) -> Self {
        let mut gru = Self::zeros(input, hidden);
        let g = 3 * hidden;
        let mut block = vec![0.0f32; input.max(hidden) * hidden];
        for (range, rows) in [(gru.w_input_range(), input), (gru.w_hidden_range(), hidden)] {
            let w = &mut gru.params[range];
            for gate in 0..3 {
                let b = &mut block[..rows * hidden];
                orthogonal(b, rows, hidden, 1.0, rng);
                for (k, row) in b.chunks_exact(hidden).enumerate() {
                    w[k * g + gate * hidden..k * g + (gate + 1) * hidden].copy_from_slice(row);
                }
            }
        }
        gru
    }

    /// Input width.
    pub fn input_dim(&self) -> usize {
        self.input
    }
    /// State width.
    pub fn hidden_dim(&self) -> usize {
        self.hidden
    }
    /// Total number of parameters, `3·hidden·(input + hidden + 2)`.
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

    /// Index range of `W_i` (`[input, 3·hidden]` row-major) in the flat vector.
    pub fn w_input_range(&self) -> Range<usize> {
        0..self.input * 3 * self.hidden
    }
    /// Index range of `W_h` (`[hidden, 3·hidden]` row-major).
    pub fn w_hidden_range(&self) -> Range<usize> {
        let s = self.w_input_range().end;
        s..s + self.hidden * 3 * self.hidden
    }
    /// Index range of `b_i` (`[3·hidden]`).
    pub fn b_input_range(&self) -> Range<usize> {
        let s = self.w_hidden_range().end;
        s..s + 3 * self.hidden
    }
    /// Index range of `b_h` (`[3·hidden]`).
    pub fn b_hidden_range(&self) -> Range<usize> {
        let s = self.b_input_range().end;
        s..s + 3 * self.hidden
    }

    /// Forward pass over a time-major sequence: `x` `[T, B, input]`, initial state `h0`
    /// `[B, hidden]`, episode starts `starts` `[T, B]` (`starts[t·B + j]` resets row `j`'s state
    /// to zero before step `t`). Returns the state after every step, `[T, B, hidden]`, a view
    /// into `ws`, which keeps what [`Gru::backward_sequence`] needs.
    pub fn forward_sequence<'w>(
        &self,
        x: &[f32],
        h0: &[f32],
        starts: &[bool],
        t: usize,
        b: usize,
        ws: &'w mut GruWorkspace,
    ) -> &'w [f32] {
        let (ni, nh) = (self.input, self.hidden);
        let rows = t * b;
        assert!(t > 0 && b > 0, "Gru::forward_sequence: empty sequence");
        assert_eq!(
            x.len(),
            rows * ni,
            "Gru::forward_sequence: x is not [T, B, input]"
        );
        assert_eq!(
            h0.len(),
            b * nh,
            "Gru::forward_sequence: h0 is not [B, hidden]"
        );
        assert_eq!(
            starts.len(),
            rows,
            "Gru::forward_sequence: starts is not [T, B]"
        );
        ws.ensure(ni, nh, rows);
        ws.x[..rows * ni].copy_from_slice(x);
        ws.starts[..rows].copy_from_slice(starts);
        self.input_gates(x, &mut ws.gi[..rows * 3 * nh]);
        for s in 0..t {
            let cur = s * b * nh..(s + 1) * b * nh;
            let (done, rest) = ws.h_out.split_at_mut(cur.start);
            let prev: &[f32] = if s == 0 {
                h0
            } else {
                &done[(s - 1) * b * nh..]
            };
            let h_prev = &mut ws.h_prev[cur.clone()];
            h_prev.copy_from_slice(prev);
            for (row, &start) in h_prev.chunks_exact_mut(nh).zip(&starts[s * b..(s + 1) * b]) {
                if start {
                    row.fill(0.0);
                }
            }
            let g = s * b * 3 * nh..(s + 1) * b * 3 * nh;
            self.cell(
                h_prev,
                &ws.gi[g.clone()],
                &mut ws.gh[g.clone()],
                &mut ws.gates[g],
                &mut rest[..b * nh],
            );
        }
        ws.steps = t;
        ws.batch = b;
        &ws.h_out[..rows * nh]
    }

    /// One step for rollouts and evaluation: `x` `[B, input]`, state `h` `[B, hidden]` read and
    /// overwritten with the next state. The caller resets `h` (to zero) at episode starts. The
    /// same arithmetic as a step of [`Gru::forward_sequence`] at the same `B`, bit for bit.
    /// Reuses `ws`'s first rows: a later [`Gru::backward_sequence`] needs a new forward pass.
    pub fn step(&self, x: &[f32], h: &mut [f32], b: usize, ws: &mut GruWorkspace) {
        let (ni, nh) = (self.input, self.hidden);
        assert!(b > 0, "Gru::step: empty batch");
        assert_eq!(x.len(), b * ni, "Gru::step: x is not [B, input]");
        assert_eq!(h.len(), b * nh, "Gru::step: h is not [B, hidden]");
        ws.ensure(ni, nh, b);
        ws.steps = 0;
        let g = 0..b * 3 * nh;
        self.input_gates(x, &mut ws.gi[g.clone()]);
        let h_prev = &mut ws.h_prev[..b * nh];
        h_prev.copy_from_slice(h);
        self.cell(
            h_prev,
            &ws.gi[g.clone()],
            &mut ws.gh[g.clone()],
            &mut ws.gates[g],
            h,
        );
    }

    /// Backpropagation through time for the sequence last given to [`Gru::forward_sequence`]
    /// with this `ws`. `d_h` is ∂L/∂(each step's output) `[T, B, hidden]` from the layers above.
    /// Parameter gradients are *added* to `d_params` (the [`Gru::params`] layout); `d_x`
    /// (`[T, B, input]`) and `d_h0` (`[B, hidden]`), if given, are *overwritten* with ∂L/∂x and
    /// ∂L/∂h0. No gradient crosses a reset: a row reset at step `t` passes nothing back to its
    /// state before `t` (and `d_h0` of a row reset at `t = 0` is zero).
    pub fn backward_sequence(
        &self,
        ws: &mut GruWorkspace,
        d_h: &[f32],
        d_params: &mut [f32],
        d_x: Option<&mut [f32]>,
        d_h0: Option<&mut [f32]>,
    ) {
        let (ni, nh) = (self.input, self.hidden);
        let g3 = 3 * nh;
        assert!(
            ws.steps > 0 && ws.input == ni && ws.hidden == nh,
            "Gru::backward_sequence without a forward_sequence of this GRU before it"
        );
        let (t, b) = (ws.steps, ws.batch);
        let rows = t * b;
        assert_eq!(
            d_h.len(),
            rows * nh,
            "Gru::backward_sequence: d_h is not [T, B, hidden]"
        );
        assert_eq!(
            d_params.len(),
            self.params.len(),
            "Gru::backward_sequence: d_params length"
        );
        if let Some(d) = &d_x {
            assert_eq!(
                d.len(),
                rows * ni,
                "Gru::backward_sequence: d_x is not [T, B, input]"
            );
        }
        if let Some(d) = &d_h0 {
            assert_eq!(
                d.len(),
                b * nh,
                "Gru::backward_sequence: d_h0 is not [B, hidden]"
            );
        }
        ws.ensure_backward(rows, b);
        let w_h = &self.params[self.w_hidden_range()];
        let carry = &mut ws.d_carry[..b * nh];
        carry.fill(0.0);
        for s in (0..t).rev() {
            let g = s * b * g3..(s + 1) * b * g3;
            let hr = s * b * nh..(s + 1) * b * nh;
            cell_backward(
                nh,
                &d_h[hr.clone()],
                &ws.h_prev[hr],
                &ws.gh[g.clone()],
                &ws.gates[g.clone()],
                carry,
                &mut ws.d_gi[g.clone()],
                &mut ws.d_gh[g.clone()],
            );
            if s == 0 && d_h0.is_none() {
                break;
            }
            // ∂L/∂h_prev = (∂L/∂h' ⊙ z, already in carry) + ∂L/∂gh · W_hᵀ (Wᵀ by strides).
            gemm(
                (b, g3, nh),
                (&ws.d_gh[g], g3 as isize, 1),
                (w_h, 1, g3 as isize),
                1.0,
                carry,
            );
            for (row, &start) in carry
                .chunks_exact_mut(nh)
                .zip(&ws.starts[s * b..(s + 1) * b])
            {
                if start {
                    row.fill(0.0);
                }
            }
        }
        if let Some(d) = d_h0 {
            d.copy_from_slice(carry);
        }
        let d_gi = &ws.d_gi[..rows * g3];
        let d_gh = &ws.d_gh[..rows * g3];
        // ∂L/∂W_i += Xᵀ · ∂L/∂gi, ∂L/∂W_h += H_prevᵀ · ∂L/∂gh (transposes by strides), over all
        // T·B rows at once; the biases take the column sums.
        gemm(
            (ni, rows, g3),
            (&ws.x[..rows * ni], 1, ni as isize),
            (d_gi, g3 as isize, 1),
            1.0,
            &mut d_params[self.w_input_range()],
        );
        gemm(
            (nh, rows, g3),
            (&ws.h_prev[..rows * nh], 1, nh as isize),
            (d_gh, g3 as isize, 1),
            1.0,
            &mut d_params[self.w_hidden_range()],
        );
        add_column_sums(&mut d_params[self.b_input_range()], d_gi);
        add_column_sums(&mut d_params[self.b_hidden_range()], d_gh);
        if let Some(d) = d_x {
            // ∂L/∂x = ∂L/∂gi · W_iᵀ.
            let w_i = &self.params[self.w_input_range()];
            gemm(
                (rows, g3, ni),
                (d_gi, g3 as isize, 1),
                (w_i, 1, g3 as isize),
                0.0,
                d,
            );
        }
    }

    /// `gi = x W_i + b_i` for row-major `x` `[rows, input]` (one GEMM, then the bias).
    fn input_gates(&self, x: &[f32], gi: &mut [f32]) {
        let (ni, g3) = (self.input, 3 * self.hidden);
        let rows = x.len() / ni;
        let w_i = &self.params[self.w_input_range()];
        gemm(
            (rows, ni, g3),
            (x, ni as isize, 1),
            (w_i, g3 as isize, 1),
            0.0,
            gi,
        );
        add_bias_rows(gi, &self.params[self.b_input_range()]);
    }

    /// One step for every row: `gh = h_prev W_h + b_h`, then the gates (into `gates`, r z n per
    /// row) and the next state (into `h_out`) from `gi` (the input part) and `gh`. The one home
    /// of a step's arithmetic, shared by [`Gru::forward_sequence`] and [`Gru::step`].
    fn cell(
        &self,
        h_prev: &[f32],
        gi: &[f32],
        gh: &mut [f32],
        gates: &mut [f32],
        h_out: &mut [f32],
    ) {
        let (nh, g3) = (self.hidden, 3 * self.hidden);
        let w_h = &self.params[self.w_hidden_range()];
        let b_h = &self.params[self.b_hidden_range()];
        if h_prev.len() == nh {
            // One row: a GEMV loop (sgemm's packing dominates there).
            gemv_row(h_prev, w_h, b_h, gh);
        } else {
            let b = h_prev.len() / nh;
            gemm(
                (b, nh, g3),
                (h_prev, nh as isize, 1),
                (w_h, g3 as isize, 1),
                0.0,
                gh,
            );
            add_bias_rows(gh, b_h);
        }
        for ((((hp, gi), gh), ga), ho) in h_prev
            .chunks_exact(nh)
            .zip(gi.chunks_exact(g3))
            .zip(gh.chunks_exact(g3))
            .zip(gates.chunks_exact_mut(g3))
            .zip(h_out.chunks_exact_mut(nh))
        {
            let (gi_r, gi_z, gi_n) = (&gi[..nh], &gi[nh..2 * nh], &gi[2 * nh..g3]);
            let (gh_r, gh_z, gh_n) = (&gh[..nh], &gh[nh..2 * nh], &gh[2 * nh..g3]);
            let (r, zn) = ga.split_at_mut(nh);
            let (z, n) = zn.split_at_mut(nh);
            for k in 0..nh {
                let rk = sigmoid(gi_r[k] + gh_r[k]);
                let zk = sigmoid(gi_z[k] + gh_z[k]);
                let nk = tanh1(gi_n[k] + rk * gh_n[k]);
                r[k] = rk;
                z[k] = zk;
                n[k] = nk;
                ho[k] = nk + zk * (hp[k] - nk);
            }
        }
    }
}

/// One step of the backward pass for every row, element-wise. On entry `carry` holds the
/// gradient flowing into this step's output from the next step; `d_h` adds the one from above.
/// Writes ∂L/∂ of the gates' input part (`d_gi`: a_r, a_z, a_n) and recurrent part (`d_gh`:
/// a_r, a_z, r ⊙ ∂L/∂a_n) and leaves in `carry` the direct path to the previous state,
/// `∂L/∂h' ⊙ z` (the caller adds the part through `W_h`).
#[allow(clippy::too_many_arguments)]
fn cell_backward(
    nh: usize,
    d_h: &[f32],
    h_prev: &[f32],
    gh: &[f32],
    gates: &[f32],
    carry: &mut [f32],
    d_gi: &mut [f32],
    d_gh: &mut [f32],
) {
    let g3 = 3 * nh;
    for (((((dh, hp), gh), ga), c), (dgi, dgh)) in d_h
        .chunks_exact(nh)
        .zip(h_prev.chunks_exact(nh))
        .zip(gh.chunks_exact(g3))
        .zip(gates.chunks_exact(g3))
        .zip(carry.chunks_exact_mut(nh))
        .zip(d_gi.chunks_exact_mut(g3).zip(d_gh.chunks_exact_mut(g3)))
    {
        let gh_n = &gh[2 * nh..g3];
        let (r, z, n) = (&ga[..nh], &ga[nh..2 * nh], &ga[2 * nh..g3]);
        for k in 0..nh {
            let d = dh[k] + c[k];
            let (rk, zk, nk) = (r[k], z[k], n[k]);
            // h' = n + z (h − n): ∂h'/∂n = 1 − z, ∂h'/∂z = h − n, ∂h'/∂h = z.
            let da_n = d * (1.0 - zk) * (1.0 - nk * nk);
            let da_z = d * (hp[k] - nk) * zk * (1.0 - zk);
            // a_n = gi_n + r · gh_n.
            let da_r = da_n * gh_n[k] * rk * (1.0 - rk);
            dgi[k] = da_r;
            dgi[nh + k] = da_z;
            dgi[2 * nh + k] = da_n;
            dgh[k] = da_r;
            dgh[nh + k] = da_z;
            dgh[2 * nh + k] = da_n * rk;
            c[k] = d * zk;
        }
    }
}

/// `tanh_fast` clamped to `[−1, 1]` (it reaches 1 + 1 ulp near its own clamp).
#[inline(always)]
fn tanh1(x: f32) -> f32 {
    tanh_fast(x).clamp(-1.0, 1.0)
}

/// `σ(x) = (1 + tanh(x/2)) / 2`, in `[0, 1]`.
#[inline(always)]
fn sigmoid(x: f32) -> f32 {
    0.5 + 0.5 * tanh1(0.5 * x)
}

/// `C = A · B + beta · C` for `A` `[m, k]` and `B` `[k, n]` given as (slice, row stride, column
/// stride), `C` row-major `[m, n]`: `matrixmultiply::sgemm` behind a bounds check, the one
/// `unsafe` in this module.
fn gemm(
    (m, k, n): (usize, usize, usize),
    (a, rsa, csa): (&[f32], isize, isize),
    (b, rsb, csb): (&[f32], isize, isize),
    beta: f32,
    c: &mut [f32],
) {
    // The largest element each operand's strides reach must be inside its slice.
    let reach = |rows: usize, cols: usize, rs: isize, cs: isize| {
        (rows.max(1) - 1) * rs as usize + (cols.max(1) - 1) * cs as usize
    };
    assert!(m > 0 && k > 0 && n > 0, "gemm: empty shape");
    assert!(
        rsa > 0 && csa > 0 && rsb > 0 && csb > 0,
        "gemm: strides must be positive"
    );
    assert!(reach(m, k, rsa, csa) < a.len(), "gemm: A out of bounds");
    assert!(reach(k, n, rsb, csb) < b.len(), "gemm: B out of bounds");
    assert_eq!(c.len(), m * n, "gemm: C is not [m, n]");
    // SAFETY: every element A, B and C's shapes and strides address is inside its slice
    // (checked above); C is a unique borrow, so it aliases neither input.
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
            beta,
            c.as_mut_ptr(),
            n as isize,
            1,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn layout_ranges_partition_params() {
        let gru = Gru::zeros(5, 4);
        assert_eq!(gru.num_params(), 3 * 4 * (5 + 4 + 2));
        assert_eq!(gru.w_input_range(), 0..60);
        assert_eq!(gru.w_hidden_range(), 60..108);
        assert_eq!(gru.b_input_range(), 108..120);
        assert_eq!(gru.b_hidden_range(), 120..132);
    }

    #[test]
    fn sigmoid_and_tanh_stay_in_their_ranges() {
        for k in -4000..=4000 {
            let x = k as f32 * 0.01;
            let (s, t) = (sigmoid(x), tanh1(x));
            assert!(
                (0.0..=1.0).contains(&s) && (-1.0..=1.0).contains(&t),
                "{x}: {s} {t}"
            );
            let exact = 1.0 / (1.0 + (-(x as f64)).exp());
            assert!(
                (s as f64 - exact).abs() < 1e-6,
                "σ({x}) = {s}, exact {exact}"
            );
        }
    }

    #[test]
    fn the_workspace_is_reused_without_reallocating() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let gru = Gru::init(3, 6, &mut rng);
        let mut ws = GruWorkspace::new();
        let (t, b) = (5, 4);
        let x = vec![0.3f32; t * b * 3];
        let h0 = vec![0.1f32; b * 6];
        let starts = vec![false; t * b];
        let mut d_params = vec![0.0; gru.num_params()];
        let mut d_x = vec![0.0; x.len()];
        gru.forward_sequence(&x, &h0, &starts, t, b, &mut ws);
        gru.backward_sequence(
            &mut ws,
            &vec![1.0; t * b * 6],
            &mut d_params,
            Some(&mut d_x),
            None,
        );
        let ptrs = |ws: &GruWorkspace| {
            [
                ws.x.as_ptr(),
                ws.gi.as_ptr(),
                ws.gh.as_ptr(),
                ws.gates.as_ptr(),
                ws.h_prev.as_ptr(),
                ws.h_out.as_ptr(),
                ws.d_gi.as_ptr(),
                ws.d_gh.as_ptr(),
                ws.d_carry.as_ptr(),
            ]
        };
        let before = ptrs(&ws);
        // Shorter sequences, smaller batches and single steps reuse the same buffers.
        gru.forward_sequence(&x[..2 * b * 3], &h0, &starts[..2 * b], 2, b, &mut ws);
        gru.backward_sequence(&mut ws, &vec![1.0; 2 * b * 6], &mut d_params, None, None);
        let mut h = h0[..2 * 6].to_vec();
        gru.step(&x[..2 * 3], &mut h, 2, &mut ws);
        assert_eq!(ptrs(&ws), before);
    }

    #[test]
    #[should_panic(expected = "without a forward_sequence")]
    fn backward_after_a_step_panics() {
        let gru = Gru::zeros(2, 3);
        let mut ws = GruWorkspace::new();
        gru.forward_sequence(&[0.0; 4], &[0.0; 3], &[false; 2], 2, 1, &mut ws);
        let mut h = [0.0; 3];
        gru.step(&[0.0; 2], &mut h, 1, &mut ws);
        let mut d = vec![0.0; gru.num_params()];
        gru.backward_sequence(&mut ws, &[0.0; 6], &mut d, None, None);
    }
}
