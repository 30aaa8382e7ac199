//! The GRU layer (`rl::gru`): backpropagation through time against central differences of an
//! independent f64 reference (scalar loops, exact `tanh` and `σ`), the single step against the
//! sequence pass bit for bit, episode resets, and deterministic initialisation.

use crate::common::{gru_ref, rel_err};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rl::gru::{Gru, GruWorkspace};

fn uniform(rng: &mut ChaCha8Rng, n: usize, bound: f32) -> Vec<f32> {
    (0..n).map(|_| rng.gen_range(-bound..bound)).collect()
}

fn to64(v: &[f32]) -> Vec<f64> {
    v.iter().map(|&x| x as f64).collect()
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Central differences of `loss` at `v` in every coordinate.
fn central_differences(v: &[f64], loss: impl Fn(&[f64]) -> f64) -> Vec<f64> {
    let h = 1e-6;
    let mut w = v.to_vec();
    (0..v.len())
        .map(|k| {
            w[k] = v[k] + h;
            let up = loss(&w);
            w[k] = v[k] - h;
            let down = loss(&w);
            w[k] = v[k];
            (up - down) / (2.0 * h)
        })
        .collect()
}

/// The states of a step loop over a sequence, the caller resetting rows at episode starts.
fn step_loop(gru: &Gru, x: &[f32], h0: &[f32], starts: &[bool], t: usize, b: usize) -> Vec<f32> {
    let (ni, nh) = (gru.input_dim(), gru.hidden_dim());
    let mut ws = GruWorkspace::new();
    let mut h = h0.to_vec();
    let mut out = Vec::with_capacity(t * b * nh);
    for s in 0..t {
        for (row, &start) in h.chunks_exact_mut(nh).zip(&starts[s * b..(s + 1) * b]) {
            if start {
                row.fill(0.0);
            }
        }
        gru.step(&x[s * b * ni..(s + 1) * b * ni], &mut h, b, &mut ws);
        out.extend_from_slice(&h);
    }
    out
}

/// Starts at the given `(t, row)` pairs.
fn starts_at(t: usize, b: usize, at: &[(usize, usize)]) -> Vec<bool> {
    let mut s = vec![false; t * b];
    for &(step, row) in at {
        s[step * b + row] = true;
    }
    s
}

/// L = Σ_t c ⊙ h_t: the analytic gradient w.r.t. every parameter, the inputs and h0 against
/// central differences of the f64 reference, with resets in the middle of rows' sequences.
#[test]
fn bptt_gradients_match_finite_differences_of_an_f64_reference() {
    let (ni, nh, t, b) = (5, 4, 6, 3);
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let mut gru = Gru::zeros(ni, nh);
    let np = gru.num_params();
    gru.params_mut()
        .copy_from_slice(&uniform(&mut rng, np, 0.7));
    let x = uniform(&mut rng, t * b * ni, 1.0);
    let h0 = uniform(&mut rng, b * nh, 0.8);
    let c = uniform(&mut rng, t * b * nh, 1.0);
    // Row 0 runs through; row 1 starts an episode at t = 0 and again at 3; row 2 at 2 and 4.
    let starts = starts_at(t, b, &[(0, 1), (3, 1), (2, 2), (4, 2)]);

    let mut ws = GruWorkspace::new();
    let out = gru
        .forward_sequence(&x, &h0, &starts, t, b, &mut ws)
        .to_vec();
    // d_params accumulates: start from a non-zero buffer.
    let offset = uniform(&mut rng, np, 1.0);
    let mut d_params = offset.clone();
    let mut d_x = vec![f32::NAN; x.len()];
    let mut d_h0 = vec![f32::NAN; h0.len()];
    gru.backward_sequence(&mut ws, &c, &mut d_params, Some(&mut d_x), Some(&mut d_h0));
    let d_params: Vec<f32> = d_params.iter().zip(&offset).map(|(g, o)| g - o).collect();

    let (p64, x64, h064) = (to64(gru.params()), to64(&x), to64(&h0));
    let reference = gru_ref(ni, nh, &p64, &x64, &h064, &starts, t, b);
    let forward_err = out
        .iter()
        .zip(&reference)
        .fold(0.0f64, |m, (&a, r)| m.max((a as f64 - r).abs()));
    assert!(forward_err < 1e-5, "forward: max abs error {forward_err:e}");

    let loss = |p: &[f64], x: &[f64], h0: &[f64]| -> f64 {
        gru_ref(ni, nh, p, x, h0, &starts, t, b)
            .iter()
            .zip(&c)
            .map(|(h, &c)| h * c as f64)
            .sum()
    };
    let fd_p = central_differences(&p64, |p| loss(p, &x64, &h064));
    let fd_x = central_differences(&x64, |x| loss(&p64, x, &h064));
    let fd_h0 = central_differences(&h064, |h0| loss(&p64, &x64, h0));

    let blocks = [
        ("W_i", gru.w_input_range()),
        ("W_h", gru.w_hidden_range()),
        ("b_i", gru.b_input_range()),
        ("b_h", gru.b_hidden_range()),
    ];
    let mut worst = 0.0f64;
    for (name, r) in blocks {
        let e = rel_err(&d_params[r.clone()], &fd_p[r]);
        eprintln!("relative error {name}: {e:.3e}");
        worst = worst.max(e);
    }
    let e_x = rel_err(&d_x, &fd_x);
    let e_h0 = rel_err(&d_h0, &fd_h0);
    let e_all = rel_err(&d_params, &fd_p);
    eprintln!("relative error x: {e_x:.3e}, h0: {e_h0:.3e}, all params: {e_all:.3e}");
    worst = worst.max(e_x).max(e_h0).max(e_all);
    assert!(worst <= 1e-3, "max relative gradient error {worst:e}");
    // Row 1 starts at t = 0: its h0 gets exactly nothing.
    assert!(d_h0[nh..2 * nh].iter().all(|&g| g == 0.0), "{d_h0:?}");
    assert!(d_h0[..nh].iter().any(|&g| g != 0.0));
}

/// `step` run T times (the caller resetting h at episode starts) equals `forward_sequence` bit
/// for bit, for shapes that take the GEMV path (B = 1) and sgemm's partial and full tiles.
#[test]
fn the_step_loop_equals_forward_sequence_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for &(ni, nh, t, b) in &[
        (5, 4, 6, 3),
        (7, 20, 9, 1),
        (3, 33, 5, 10),
        (16, 64, 4, 13),
        (1, 1, 3, 2),
    ] {
        let mut gru = Gru::init(ni, nh, &mut rng);
        for p in gru.params_mut() {
            *p += rng.gen_range(-0.1..0.1);
        }
        let x = uniform(&mut rng, t * b * ni, 1.0);
        let h0 = uniform(&mut rng, b * nh, 0.9);
        let starts: Vec<bool> = (0..t * b).map(|_| rng.gen_bool(0.2)).collect();
        let mut ws = GruWorkspace::new();
        let seq = gru
            .forward_sequence(&x, &h0, &starts, t, b, &mut ws)
            .to_vec();
        let stepped = step_loop(&gru, &x, &h0, &starts, t, b);
        assert_eq!(
            bits(&seq),
            bits(&stepped),
            "input {ni} hidden {nh} T {t} B {b}"
        );
    }
}

/// After a reset at t the state depends on nothing before t (inputs or h0), bit for bit, and no
/// gradient reaches back across it; d_h0 is zero for rows reset at t = 0.
#[test]
fn resets_cut_values_and_gradients_at_episode_starts() {
    let (ni, nh, t, b) = (4, 6, 7, 3);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut gru = Gru::init(ni, nh, &mut rng);
    for p in gru.params_mut() {
        *p += rng.gen_range(-0.2..0.2);
    }
    // Row 0 runs through, row 1 starts an episode at t = 3, row 2 at t = 0.
    let starts = starts_at(t, b, &[(3, 1), (0, 2)]);
    let x = uniform(&mut rng, t * b * ni, 1.0);
    let h0 = uniform(&mut rng, b * nh, 0.9);
    let mut x2 = x.clone();
    for v in &mut x2[..3 * b * ni] {
        *v += 0.5;
    }
    let h02: Vec<f32> = h0.iter().map(|v| -v).collect();

    let mut ws = GruWorkspace::new();
    let a = gru
        .forward_sequence(&x, &h0, &starts, t, b, &mut ws)
        .to_vec();
    let c = gru
        .forward_sequence(&x2, &h02, &starts, t, b, &mut ws)
        .to_vec();
    let row = |v: &[f32], s: usize, j: usize| bits(&v[(s * b + j) * nh..(s * b + j + 1) * nh]);
    for s in 3..t {
        assert_eq!(row(&a, s, 1), row(&c, s, 1), "row 1, step {s}");
    }
    // Row 2 is reset at t = 0: only h0 differs between c and d, and row 2 ignores it.
    let d = gru
        .forward_sequence(&x2, &h0, &starts, t, b, &mut ws)
        .to_vec();
    for s in 0..t {
        assert_eq!(row(&c, s, 2), row(&d, s, 2), "row 2, step {s}");
    }
    // The perturbation did reach the rows that were not reset.
    assert_ne!(row(&a, t - 1, 0), row(&c, t - 1, 0));
    assert_ne!(row(&a, 2, 1), row(&c, 2, 1));

    // A loss on row 1 after its reset sends nothing to row 1 before it, nor to its h0.
    gru.forward_sequence(&x, &h0, &starts, t, b, &mut ws);
    let mut d_h = vec![0.0f32; t * b * nh];
    for s in 3..t {
        d_h[(s * b + 1) * nh..(s * b + 2) * nh].fill(1.0);
    }
    let mut d_params = vec![0.0; gru.num_params()];
    let mut d_x = vec![f32::NAN; x.len()];
    let mut d_h0 = vec![f32::NAN; h0.len()];
    gru.backward_sequence(
        &mut ws,
        &d_h,
        &mut d_params,
        Some(&mut d_x),
        Some(&mut d_h0),
    );
    for s in 0..t {
        let g = &d_x[(s * b + 1) * ni..(s * b + 2) * ni];
        assert_eq!(
            g.iter().all(|&v| v == 0.0),
            s < 3,
            "d_x row 1 step {s}: {g:?}"
        );
    }
    assert!(d_h0.iter().all(|&v| v == 0.0), "{d_h0:?}");

    // Any loss: d_h0 of row 2 (reset at t = 0) is zero, the others' are not.
    let d_h = uniform(&mut rng, t * b * nh, 1.0);
    gru.backward_sequence(&mut ws, &d_h, &mut d_params, None, Some(&mut d_h0));
    assert!(d_h0[2 * nh..].iter().all(|&v| v == 0.0), "{d_h0:?}");
    assert!(d_h0[..nh].iter().any(|&v| v != 0.0) && d_h0[nh..2 * nh].iter().any(|&v| v != 0.0));
}

/// `Gru::init` is a pure function of the seed; its recurrent gate blocks are orthogonal and its
/// biases zero.
#[test]
fn init_is_deterministic_for_a_seed() {
    let make = |seed: u64| Gru::init(5, 8, &mut ChaCha8Rng::seed_from_u64(seed));
    let (a, b, c) = (make(3), make(3), make(4));
    assert_eq!(bits(a.params()), bits(b.params()));
    assert_ne!(bits(a.params()), bits(c.params()));
    assert!(a.params()[a.b_input_range().start..]
        .iter()
        .all(|&v| v == 0.0));
    let (nh, g3) = (8, 24);
    let w_h = &a.params()[a.w_hidden_range()];
    for gate in 0..3 {
        for p in 0..nh {
            for q in 0..nh {
                let dot: f64 = (0..nh)
                    .map(|k| {
                        w_h[k * g3 + gate * nh + p] as f64 * w_h[k * g3 + gate * nh + q] as f64
                    })
                    .sum();
                let want = if p == q { 1.0 } else { 0.0 };
                assert!((dot - want).abs() < 1e-5, "gate {gate} ({p}, {q}): {dot}");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// Over small random shapes: the sequence pass equals the step loop bit for bit, and every
    /// state is finite and inside (−1, 1).
    #[test]
    fn sequence_equals_step_loop_on_random_shapes(
        t in 1usize..5,
        b in 1usize..5,
        ni in 1usize..5,
        nh in 1usize..5,
        seed in any::<u64>(),
    ) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut gru = Gru::zeros(ni, nh);
        let np = gru.num_params();
        gru.params_mut().copy_from_slice(&uniform(&mut rng, np, 0.5));
        let x = uniform(&mut rng, t * b * ni, 1.0);
        let h0 = uniform(&mut rng, b * nh, 0.9);
        let starts: Vec<bool> = (0..t * b).map(|_| rng.gen_bool(0.3)).collect();
        let mut ws = GruWorkspace::new();
        let seq = gru.forward_sequence(&x, &h0, &starts, t, b, &mut ws).to_vec();
        let stepped = step_loop(&gru, &x, &h0, &starts, t, b);
        prop_assert_eq!(bits(&seq), bits(&stepped));
        prop_assert!(seq.iter().all(|v| v.is_finite() && v.abs() < 1.0), "{:?}", seq);
    }
}
