//! Invariants of the turbulence crate as property tests: Mann boxes scaled to a TI (mean and
//! variance against their exact statistics), the mirror symmetry that makes v uncorrelated with
//! u and w, trilinear sampling, Repeat/Mirror bounds, frozen advection, and HAWC2 round trips
//! (that sampling allocates nothing is in
//! `crates/physics/tests/physics_tests/no_allocation.rs`).

use proptest::prelude::*;
use std::sync::Arc;
use turbulence::{generate_mann, Boundary, FrozenField, MannGrid, MannParams, TurbulenceBox};

/// A small periodic box (≤ 64 × 16 × 16, a few ms to make).
fn mann_params() -> impl Strategy<Value = MannParams> {
    (
        5.0f64..60.0,
        0.0f64..4.5,
        any::<u64>(),
        prop::sample::select(vec![
            [64usize, 8, 8],
            [32, 16, 8],
            [64, 4, 16],
            [16, 16, 16],
            [48, 6, 2],
        ]),
        prop::array::uniform3(0.5f64..6.0),
    )
        .prop_map(|(l, g, seed, n, spacing)| MannParams {
            alpha_epsilon: 1.0,
            length_scale: l,
            gamma: g,
            n,
            spacing,
            double: [false; 3],
            seed,
        })
}

/// Exact mean and variance of the sample variance of each component of a periodic box with
/// `p`, from its square-root tensor: the field is Σ_k û(k)e^{ik·x} with û(−k) = conj û(k), so
/// the sample variance (mean removed) is Σ_{k≠0} |û(k)|². A coefficient with E|Ĉ|² = P that
/// appears with its conjugate adds 2|Ĉ|² (mean 2P, variance 4P²); the real points of the
/// self-conjugate planes add Re(Ĉ)² (mean P/2, variance P²/2).
fn sample_variance_statistics(p: &MannParams) -> [(f64, f64); 3] {
    let g = MannGrid::new(p).unwrap();
    let [n1, n2, n3] = g.fft_n();
    let mut plane = vec![[[0.0; 3]; 3]; n2 * n3];
    let mut out = [(0.0, 0.0); 3];
    for ik1 in 0..=n1 / 2 {
        g.sqrt_tensor_plane(ik1, &mut plane);
        let self_conjugate = ik1 == 0 || ik1 == n1 / 2;
        for ik2 in 0..n2 {
            for ik3 in 0..n3 {
                let edge2 = ik2 == 0 || ik2 == n2 / 2;
                let edge3 = ik3 == 0 || ik3 == n3 / 2;
                // which points are independent in a self-conjugate plane (the others are
                // conjugate copies): hipersim's source set
                let (weight, var_weight) = if !self_conjugate {
                    (2.0, 4.0)
                } else if edge2 && edge3 {
                    if ik1 == 0 && ik2 == 0 && ik3 == 0 {
                        continue; // the mean
                    }
                    (0.5, 0.5)
                } else if (ik2 > 0 && ik2 < n2 / 2) || (edge2 && ik3 > 0 && ik3 < n3 / 2) {
                    (2.0, 4.0)
                } else {
                    continue;
                };
                let b = plane[ik2 * n3 + ik3];
                for (c, o) in out.iter_mut().enumerate() {
                    let pc: f64 = b[c].iter().map(|v| v * v).sum::<f64>() * p.alpha_epsilon;
                    o.0 += weight * pc;
                    o.1 += var_weight * pc * pc;
                }
            }
        }
    }
    out
}

proptest! {
    // These bounds are statistical (5 σ, and the sample variance has an exponential upper
    // tail), so the 24 cases come from a fixed seed: the same boxes on every run.
    #![proptest_config(ProptestConfig {
        cases: 24,
        rng_seed: proptest::test_runner::RngSeed::Fixed(20261218),
        ..ProptestConfig::default()
    })]

    /// After `scale_to_ti` the theoretical TI is the target, every value is the old one times
    /// the factor, the box mean is within 5 σ of 0 (σ from the k = 0 coefficient, which the
    /// low-wavenumber correction makes non-zero) and the sample variance is within 5 σ of its
    /// exact expectation.
    #[test]
    fn scaled_box_has_the_target_ti_zero_mean_and_expected_variance(
        p in mann_params(), ti in 0.02f64..0.3, u in 3.0f64..25.0,
    ) {
        let raw = generate_mann(&p).unwrap();
        let mut b = raw.clone();
        let factor = b.scale_to_ti(ti, u).unwrap();
        prop_assert!((b.theoretical_ti(u).unwrap() / ti - 1.0).abs() < 1e-9);
        let ae = b.spectrum().unwrap().alpha_epsilon;
        prop_assert!((ae / (factor * factor) - 1.0).abs() < 1e-12);
        for c in 0..3 {
            for (x, y) in raw.component(c).iter().zip(b.component(c)) {
                prop_assert_eq!(((*x as f64) * factor) as f32, *y);
            }
        }
        let scaled = MannParams { alpha_epsilon: ae, ..p.clone() };
        let b0 = MannGrid::new(&p).unwrap().sqrt_tensor([0, 0, 0]);
        let (mean, std) = b.mean_and_std();
        let stats = sample_variance_statistics(&scaled);
        for c in 0..3 {
            let sd_mean = (ae * b0[c].iter().map(|v| v * v).sum::<f64>() / 2.0).sqrt();
            prop_assert!(
                mean[c].abs() <= 5.0 * sd_mean + 1e-6,
                "mean {c}: {} vs σ {sd_mean}",
                mean[c]
            );
            let (e, var) = stats[c];
            let s2 = std[c] * std[c];
            prop_assert!(
                (s2 - e).abs() <= 5.0 * var.sqrt(),
                "variance {c}: {s2} vs {e} ± {}",
                var.sqrt()
            );
        }
    }

    /// Zero-mean lateral velocity: the tensor is mirror-symmetric in y (v changes sign), so
    /// B(k1, −k2, k3) = diag(1, −1, 1)·B·diag(−1, 1, −1) point by point, the u–v and v–w
    /// cross-spectral densities are odd in k2 and vanish when summed over ±k2, and the box mean
    /// of v is within 5 σ of 0.
    #[test]
    fn lateral_velocity_is_mirror_symmetric(p in mann_params()) {
        let g = MannGrid::new(&p).unwrap();
        let [n1, n2, n3] = g.fft_n();
        let signs = [[-1.0, 1.0, -1.0], [1.0, -1.0, 1.0], [-1.0, 1.0, -1.0]];
        let corrected = |ik1: usize, ik2: usize, ik3: usize| {
            let k = g.wavenumber([ik1, ik2, ik3]);
            let small = |m: usize, n: usize| m <= 1 || m + 1 >= n;
            k[0].abs() < 3.0 / p.length_scale && small(ik2, n2) && small(ik3, n3)
        };
        for ik1 in [0, 1, 2, n1 / 4, n1 / 2] {
            for ik2 in 1..n2 / 2 {
                let mut uv = 0.0;
                let mut vw = 0.0;
                let mut scale = 0.0;
                for ik3 in 0..n3 {
                    if corrected(ik1, ik2, ik3) || corrected(ik1, n2 - ik2, ik3) {
                        continue;
                    }
                    let a = g.sqrt_tensor([ik1, ik2, ik3]);
                    let b = g.sqrt_tensor([ik1, n2 - ik2, ik3]);
                    for i in 0..3 {
                        for j in 0..3 {
                            let want = signs[i][j] * a[i][j];
                            prop_assert!((b[i][j] - want).abs() <= 1e-14 * want.abs());
                        }
                    }
                    let dot = |m: &[[f64; 3]; 3], r: usize, s: usize| {
                        (0..3).map(|q| m[r][q] * m[s][q]).sum::<f64>()
                    };
                    uv += dot(&a, 0, 1) + dot(&b, 0, 1);
                    vw += dot(&a, 1, 2) + dot(&b, 1, 2);
                    scale += (dot(&a, 0, 0) * dot(&a, 1, 1)).sqrt()
                        + (dot(&a, 1, 1) * dot(&a, 2, 2)).sqrt();
                }
                prop_assert!(uv.abs() <= 1e-12 * scale && vw.abs() <= 1e-12 * scale);
            }
        }
        let b = generate_mann(&p).unwrap();
        let b0 = g.sqrt_tensor([0, 0, 0]);
        let sd_mean = (b0[1].iter().map(|v| v * v).sum::<f64>() / 2.0).sqrt();
        prop_assert!(b.mean_and_std().0[1].abs() <= 5.0 * sd_mean + 1e-6);
    }
}

/// A box of arbitrary values: n ∈ 2…6 per axis, spacing 0.5…5 m, any bounds.
fn any_box() -> impl Strategy<Value = TurbulenceBox> {
    let bound = prop_oneof![Just(Boundary::Repeat), Just(Boundary::Mirror)];
    (
        prop::array::uniform3(2usize..7),
        prop::array::uniform3(0.5f64..5.0),
        prop::array::uniform3(bound),
    )
        .prop_flat_map(|(n, d, bounds)| {
            let len = n[0] * n[1] * n[2];
            prop::array::uniform3(prop::collection::vec(-10.0f32..10.0, len))
                .prop_map(move |uvw| TurbulenceBox::new(n, d, bounds, uvw).unwrap())
        })
}

fn value(b: &TurbulenceBox, c: usize, i: usize, j: usize, k: usize) -> f64 {
    let n = b.n();
    b.component(c)[(i * n[1] + j) * n[2] + k] as f64
}

/// Sampling takes the x differences of corner pairs in f32 (as hipersim does), which rounds
/// by up to 2⁻²⁴ of a difference (≤ 20 here): values agree to about 1.2e-6, not exactly.
const TOL: f64 = 2e-6;

fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= tol)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Sampling at a grid point returns its value; inside the grid the value lies between the
    /// smallest and largest of the 8 surrounding grid values.
    #[test]
    fn interpolation_reproduces_grid_values_and_stays_within_corners(
        b in any_box(), f in prop::array::uniform3(0.0f64..1.0),
    ) {
        let [nx, ny, nz] = b.n();
        let d = b.spacing();
        for (i, j, k) in [(0, 0, 0), (nx - 1, ny - 1, nz - 1), (nx / 2, 1, nz - 1)] {
            let s = b.sample(i as f64 * d[0], j as f64 * d[1], k as f64 * d[2]);
            for (c, sc) in s.iter().enumerate() {
                prop_assert!((sc - value(&b, c, i, j, k)).abs() <= TOL);
            }
        }
        // a point inside the grid: corners by floor and floor + 1
        let xi = [0, 1, 2].map(|a| f[a] * (b.n()[a] - 1) as f64);
        let lo = xi.map(|x| x.floor() as usize);
        let hi = [0, 1, 2].map(|a| (lo[a] + 1).min(b.n()[a] - 1));
        let s = b.sample(xi[0] * d[0], xi[1] * d[1], xi[2] * d[2]);
        for (c, &sc) in s.iter().enumerate() {
            let mut corners = Vec::new();
            for i in [lo[0], hi[0]] {
                for j in [lo[1], hi[1]] {
                    for k in [lo[2], hi[2]] {
                        corners.push(value(&b, c, i, j, k));
                    }
                }
            }
            let min = corners.iter().copied().fold(f64::INFINITY, f64::min);
            let max = corners.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            prop_assert!(sc >= min - TOL && sc <= max + TOL, "{sc} not in [{min}, {max}]");
        }
    }

    /// Repeat is periodic with n·d and joins the last point to the first; Mirror is even about
    /// 0 and about (n−1)·d and periodic with 2(n−1)·d.
    #[test]
    fn boundaries_are_periodic_or_mirrored(
        b in any_box(),
        f in prop::array::uniform3(0.0f64..1.0),
        m in prop::array::uniform3(-20i32..20),
    ) {
        let n = b.n();
        let d = b.spacing();
        let p = [0, 1, 2].map(|a| f[a] * (n[a] - 1) as f64 * d[a]);
        let base = b.sample(p[0], p[1], p[2]);
        let mut q = p;
        let mut r = p;
        for a in 0..3 {
            match b.bounds()[a] {
                Boundary::Repeat => {
                    q[a] = p[a] + m[a] as f64 * n[a] as f64 * d[a];
                    r[a] = p[a] - n[a] as f64 * d[a];
                }
                Boundary::Mirror => {
                    let period = 2.0 * (n[a] - 1) as f64 * d[a];
                    q[a] = p[a] + m[a] as f64 * period;
                    r[a] = if m[a] % 2 == 0 { -p[a] } else { period - p[a] };
                }
            }
        }
        prop_assert!(close(b.sample(q[0], q[1], q[2]), base, TOL));
        prop_assert!(close(b.sample(r[0], r[1], r[2]), base, TOL));
        // the Repeat seam: between the last point and the first
        if b.bounds()[0] == Boundary::Repeat {
            let x = (n[0] as f64 - 1.0 + f[0]) * d[0];
            let s = b.sample(x, 0.0, 0.0);
            for (c, sc) in s.iter().enumerate() {
                let want =
                    value(&b, c, n[0] - 1, 0, 0) * (1.0 - f[0]) + value(&b, c, 0, 0, 0) * f[0];
                prop_assert!((sc - want).abs() <= TOL);
            }
        }
    }

    /// Frozen advection: what is at x at time t is at x + U_T·τ at t + τ.
    #[test]
    fn frozen_field_is_carried_at_the_transport_speed(
        b in any_box(), ut in 0.5f64..20.0, t in 0.0f64..100.0, tau in 0.0f64..30.0,
        x in -50.0f64..50.0, y in -20.0f64..20.0, z in -20.0f64..20.0,
        o in prop::array::uniform3(-100.0f64..100.0),
    ) {
        let f = FrozenField::new(Arc::new(b), ut, o).unwrap();
        let now = f.velocity(x, y, z, t);
        let later = f.velocity(x + ut * tau, y, z, t + tau);
        prop_assert!(close(now, later, TOL), "{now:?} {later:?}");
    }

    /// HAWC2 write → read is bit for bit, NaN payloads and signed zeros included.
    #[test]
    fn hawc2_round_trip_is_bit_exact(
        n in prop::array::uniform3(1usize..6), bits in prop::collection::vec(any::<u32>(), 3 * 125),
    ) {
        let len = n[0] * n[1] * n[2];
        let uvw = [0, 1, 2].map(|c| {
            bits[c * len..(c + 1) * len].iter().map(|&b| f32::from_bits(b)).collect::<Vec<_>>()
        });
        let b = TurbulenceBox::new(n, [1.0, 2.0, 3.0], [Boundary::Repeat; 3], uvw).unwrap();
        let dir = std::env::temp_dir().join(format!("windarena-turb-prop-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let paths = ["u", "v", "w"].map(|c| dir.join(format!("{c}.bin")));
        b.write_hawc2(paths.each_ref()).unwrap();
        let r = TurbulenceBox::read_hawc2(paths.each_ref(), n, [1.0, 2.0, 3.0], [Boundary::Repeat; 3])
            .unwrap();
        for (c, path) in paths.iter().enumerate() {
            let a: Vec<u32> = b.component(c).iter().map(|v| v.to_bits()).collect();
            let e: Vec<u32> = r.component(c).iter().map(|v| v.to_bits()).collect();
            prop_assert_eq!(a, e);
            prop_assert_eq!(std::fs::metadata(path).unwrap().len(), 4 * len as u64);
        }
    }
}
