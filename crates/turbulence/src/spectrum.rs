//! The Mann (1994) spectral tensor and its analytic one-point spectra: the sheared tensor Φ(k)
//! with the square root B(k) the generator of [`super::mann`] synthesises with, the one-point
//! spectra Ψ(k1) = ∬ Φ(k1, k2, k3) dk2 dk3, and the theoretical TI of a box band that
//! hipersim's `spectrum_TI`/`scale_TI` use (docs/turbulence.md#one-point-spectra-and-ti). The
//! spectra measured on a box and their exact expectation are in [`super::box_spectra`].
//!
//! All spectra are two-sided in k1: σ² = ∫_{−∞}^{∞} Ψ dk1, and on a box
//! σ² ≈ Σ_{n ≥ 1} 2·F(k_n)·Δk. hipersim reads Ψ from a table (kL = 10⁻³…10³, Γ = 0…5);
//! here Ψ is integrated numerically from `Tensor`, so it is the spectrum of exactly the
//! tensor the generator uses.

use super::{check_non_negative, check_positive, TurbulenceError};
use std::f64::consts::PI;

/// The sheared Mann tensor at αε = 1 for one (L, Γ): Φ(k) and its square root B(k), B·Bᵀ = Φ.
/// The eddy lifetime is hipersim's rational fit (its "lifetime model 2") of Mann's
/// hypergeometric expression.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tensor {
    l: f64,
    gamma: f64,
    /// L^{5/3}
    l53: f64,
}

/// Wavenumber quantities shared by Φ and B.
struct Sheared {
    k1: f64,
    k2: f64,
    ksq: f64,
    k0sq: f64,
    k30: f64,
    /// E(k0), the von Kármán energy spectrum at the undistorted wavenumber.
    e: f64,
    zeta1: f64,
    zeta2: f64,
}

/// Mann's non-dimensional eddy lifetime τ(kL) (the shear distortion is β = Γ·τ), by
/// hipersim's rational fit of (kL)^{−2/3}·₂F₁(1/3, 17/6; 4/3; −(kL)^{−2})^{−1/2}; the caller
/// clamps kL below at 0.005.
pub(crate) fn eddy_lifetime(kl: f64) -> f64 {
    let kl2 = kl * kl;
    (1.0 + kl2).powf(1.0 / 6.0) / kl
        * ((1.2050983316598936 - 0.04079766636961979 * kl + 1.1050803451576134 * kl2)
            / (1.0 - 0.04103886513006046 * kl + 1.1050902034670118 * kl2))
}

impl Tensor {
    pub(crate) fn new(length_scale: f64, gamma: f64) -> Self {
        Tensor {
            l: length_scale,
            gamma,
            l53: length_scale.powf(5.0 / 3.0),
        }
    }

    fn sheared(&self, k: [f64; 3]) -> Sheared {
        let [k1, k2, k3] = k;
        let k1sq = k1 * k1;
        let k2sq = k2 * k2;
        let ksq = k1sq + k2sq + k3 * k3;
        let kl = (ksq.sqrt() * self.l).max(0.005);
        let beta = self.gamma * eddy_lifetime(kl);
        let k30 = k3 + beta * k1;
        let k0sq = k1sq + k2sq + k30 * k30;
        let x = k0sq * self.l * self.l; // (k0 L)²
        let onex = 1.0 + x;
        // (1 + x)^{17/6} = (1 + x)³ / (1 + x)^{1/6}
        let e = self.l53 * x * x * onex.powf(1.0 / 6.0) / (onex * onex * onex);
        let (zeta1, zeta2) = if k1 == 0.0 {
            (-beta, 0.0)
        } else {
            let s = k1sq + k2sq;
            let c1 = beta * k1sq * (k0sq - 2.0 * k30 * k30 + beta * k1 * k30) / (ksq * s);
            let c2 =
                k2 * k0sq / (s * s.sqrt()) * (beta * k1 * s.sqrt()).atan2(k0sq - k30 * k1 * beta);
            (c1 - k2 / k1 * c2, k2 / k1 * c1 + c2)
        };
        Sheared {
            k1,
            k2,
            ksq,
            k0sq,
            k30,
            e,
            zeta1,
            zeta2,
        }
    }

    /// Φ11, Φ22, Φ33, Φ12, Φ13, Φ23 at αε = 1 (m³/s² per (rad/m)³); 0 at k = 0.
    pub(crate) fn phi(&self, k: [f64; 3]) -> [f64; 6] {
        let q = self.sheared(k);
        if q.ksq == 0.0 {
            return [0.0; 6];
        }
        let Sheared {
            k1,
            k2,
            ksq,
            k0sq,
            k30,
            e,
            zeta1: z1,
            zeta2: z2,
        } = q;
        let s = k1 * k1 + k2 * k2;
        let a = e / (4.0 * PI * k0sq * k0sq);
        let c = e / (4.0 * PI * k0sq * ksq);
        [
            a * (k0sq - k1 * k1 - 2.0 * k1 * k30 * z1 + s * z1 * z1),
            a * (k0sq - k2 * k2 - 2.0 * k2 * k30 * z2 + s * z2 * z2),
            e / (4.0 * PI * ksq * ksq) * s,
            a * (-k1 * k2 - k1 * k30 * z2 - k2 * k30 * z1 + s * z1 * z2),
            c * (-k1 * k30 + s * z1),
            c * (-k2 * k30 + s * z2),
        ]
    }

    /// The square root B (rows: u, v, w) of Φ used for synthesis, B·Bᵀ = Φ; 0 at k = 0.
    pub(crate) fn sqrt(&self, k: [f64; 3]) -> [[f64; 3]; 3] {
        let q = self.sheared(k);
        if q.ksq == 0.0 {
            return [[0.0; 3]; 3];
        }
        let a = (q.e / (4.0 * PI * q.k0sq * q.k0sq)).sqrt();
        let kappa = q.k0sq / q.ksq;
        let (k1, k2) = (q.k1, q.k2);
        [
            [a * q.zeta1 * k2, a * (q.k30 - q.zeta1 * k1), -a * k2],
            [a * (q.zeta2 * k2 - q.k30), -a * q.zeta2 * k1, a * k1],
            [a * kappa * k2, -a * kappa * k1, 0.0],
        ]
    }
}

/// The Mann spectral parameters (αε, L, Γ) that a box's variance, TI and spectra follow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MannSpectrum {
    /// αε^{2/3} (m^{4/3}/s²).
    pub alpha_epsilon: f64,
    /// Length scale L (m).
    pub length_scale: f64,
    /// Shear anisotropy Γ.
    pub gamma: f64,
}

/// Radial quadrature nodes per decade and the least angular nodes of
/// [`MannSpectrum::one_point`] (converged to 1e-7 relative for k1·L ≥ 0.005 and to about 1e-5
/// below, see the unit test).
const PSI_PER_DECADE: f64 = 20.0;
const PSI_ANGLES: usize = 64;
const PSI_MAX_ANGLES: usize = 8192;
/// Direct sums up to this many wavenumbers; above, Ψ_uu is interpolated from a log table.
const DIRECT_SUM_MAX: usize = 48;
const TABLE_PER_DECADE: f64 = 16.0;

impl MannSpectrum {
    /// Checks αε > 0, L > 0, Γ ≥ 0.
    pub fn validate(&self) -> Result<(), TurbulenceError> {
        check_positive("alpha_epsilon", self.alpha_epsilon)?;
        check_positive("length_scale", self.length_scale)?;
        check_non_negative("gamma", self.gamma)
    }

    /// Two-sided one-point spectra [Ψ_uu, Ψ_vv, Ψ_ww, Ψ_uw](k1) in m³/s², by integrating the
    /// tensor over the (k2, k3) plane in polar coordinates: log-spaced radii from 10⁻⁴ to 10⁶
    /// times the scales |k1| and 1/L, and uniformly spaced angles (trapezoid rules, which
    /// converge fast for these smooth, decaying, periodic integrands).
    pub fn one_point(&self, k1: f64) -> [f64; 4] {
        // below kL = 0.005 the eddy lifetime's clamp puts a kink in the integrand, which the
        // trapezoid rule resolves only to O(h²): a finer radial grid there
        let per_decade = if k1.abs() * self.length_scale < 0.005 {
            3.0 * PSI_PER_DECADE
        } else {
            PSI_PER_DECADE
        };
        self.one_point_with(k1, per_decade, self.angles(k1))
    }

    /// Angular nodes for k1: the shear moves the tensor's k0 → 0 point to
    /// (k2, k3) ≈ (0, −β·k1), a feature of angular width about √(|k1|L/(1.2Γ)) at low k1L,
    /// which gets at least two nodes.
    fn angles(&self, k1: f64) -> usize {
        let kl = k1.abs() * self.length_scale;
        if kl == 0.0 || self.gamma == 0.0 {
            return PSI_ANGLES;
        }
        let n = (4.0 * PI * (1.2 * self.gamma / kl).sqrt()).ceil() as usize;
        n.clamp(PSI_ANGLES, PSI_MAX_ANGLES).div_ceil(8) * 8
    }

    fn one_point_with(&self, k1: f64, per_decade: f64, angles: usize) -> [f64; 4] {
        let t = Tensor::new(self.length_scale, self.gamma);
        let inv_l = 1.0 / self.length_scale;
        let a = k1.abs();
        let lo = if a > 0.0 { a.min(inv_l) } else { inv_l } * 1e-4;
        let hi = a.max(inv_l) * 1e6;
        let (ln_lo, ln_hi) = (lo.ln(), hi.ln());
        let n_r = ((ln_hi - ln_lo) / std::f64::consts::LN_10 * per_decade).ceil() as usize + 1;
        let h = (ln_hi - ln_lo) / (n_r - 1) as f64;
        let dtheta = 2.0 * PI / angles as f64;
        let trig: Vec<(f64, f64)> = (0..angles)
            .map(|j| ((j as f64 + 0.5) * dtheta).sin_cos())
            .collect();
        let mut sum = [0.0; 4];
        for i in 0..n_r {
            let r = (ln_lo + i as f64 * h).exp();
            // dk2 dk3 = r dr dθ = r² d(ln r) dθ
            let w = if i == 0 || i + 1 == n_r { 0.5 } else { 1.0 } * r * r;
            for &(s, c) in &trig {
                let p = t.phi([k1, r * c, r * s]);
                sum[0] += w * p[0];
                sum[1] += w * p[1];
                sum[2] += w * p[2];
                sum[3] += w * p[4];
            }
        }
        sum.map(|v| v * h * dtheta * self.alpha_epsilon)
    }

    /// Theoretical u variance of a box band (hipersim's `spectrum_variance`): with
    /// k_n = n·2π/lx for n = 1…⌊lx/(2dx)⌋, σ_u² = Σ_n Ψ_uu(k_n)·2·(2π/lx). `lx` is the
    /// longest resolved wavelength (box length nx·dx, or U·T) and `dx` half the shortest
    /// (the spacing, or U/f_c).
    pub fn band_variance(&self, lx: f64, dx: f64) -> f64 {
        let nk = ((lx / dx) / 2.0).floor() as usize;
        let dk = 2.0 * PI / lx;
        if nk <= DIRECT_SUM_MAX {
            return (1..=nk)
                .map(|n| self.one_point(n as f64 * dk)[0])
                .sum::<f64>()
                * 2.0
                * dk;
        }
        // ln Ψ_uu tabulated on a uniform ln k grid and interpolated by 4-point Lagrange
        // polynomials (error < 1e-7 relative; Ψ_uu > 0 is smooth in log-log)
        let (t0, t1) = (dk.ln(), (nk as f64 * dk).ln());
        let m = ((t1 - t0) / std::f64::consts::LN_10 * TABLE_PER_DECADE).ceil() as usize + 1;
        let m = m.max(4);
        let h = (t1 - t0) / (m - 1) as f64;
        let table: Vec<f64> = (0..m)
            .map(|i| self.one_point((t0 + i as f64 * h).exp())[0].ln())
            .collect();
        let mut sum = 0.0;
        for n in 1..=nk {
            let x = ((n as f64 * dk).ln() - t0) / h;
            let j = (x.floor() as isize - 1).clamp(0, m as isize - 4) as usize;
            let s = x - j as f64;
            // Lagrange basis on nodes 0, 1, 2, 3
            let l0 = -(s - 1.0) * (s - 2.0) * (s - 3.0) / 6.0;
            let l1 = s * (s - 2.0) * (s - 3.0) / 2.0;
            let l2 = -s * (s - 1.0) * (s - 3.0) / 2.0;
            let l3 = s * (s - 1.0) * (s - 2.0) / 6.0;
            let y = l0 * table[j] + l1 * table[j + 1] + l2 * table[j + 2] + l3 * table[j + 3];
            sum += y.exp();
        }
        sum * 2.0 * dk
    }

    /// Theoretical TI σ_u,th/U of the band (lx, dx) at mean speed `u` (hipersim's
    /// `spectrum_TI`).
    pub fn theoretical_ti(&self, u: f64, lx: f64, dx: f64) -> Result<f64, TurbulenceError> {
        self.validate()?;
        check_positive("mean wind speed", u)?;
        check_positive("band length lx", lx)?;
        check_positive("band spacing dx", dx)?;
        if lx < 2.0 * dx {
            return Err(TurbulenceError::Unsupported {
                what: "a TI band (lx, dx) with lx < 2·dx holds no wavenumber",
            });
        }
        Ok(self.band_variance(lx, dx).sqrt() / u)
    }

    /// αε that gives theoretical TI `ti` in the band (hipersim's `get_alpha_epsilon`): the
    /// variance is linear in αε.
    pub fn alpha_epsilon_for_ti(
        &self,
        ti: f64,
        u: f64,
        lx: f64,
        dx: f64,
    ) -> Result<f64, TurbulenceError> {
        check_positive("target TI", ti)?;
        let s = ti / self.theoretical_ti(u, lx, dx)?;
        Ok(self.alpha_epsilon * s * s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(1e-300)
    }

    /// Checkpoint C-T2 of the turbulence spec (hipersim's functions at one wavenumber).
    #[test]
    fn tensor_matches_hipersim_at_one_wavenumber() {
        let t = Tensor::new(29.4, 3.9);
        let k = [0.05, 0.03, 0.02];
        let kl = (0.05f64 * 0.05 + 0.03 * 0.03 + 0.02 * 0.02).sqrt() * 29.4;
        assert!(close(kl, 1.8123377, 1e-7));
        assert!(close(eddy_lifetime(kl), 0.73492271, 1e-7));
        assert!(close(3.9 * eddy_lifetime(kl), 2.86619857, 1e-7));
        let phi = t.phi(k);
        let want = [
            125.481821,
            68.4283821,
            312.225125,
            -83.4666819,
            -188.504529,
            106.024132,
        ];
        for (p, w) in phi.iter().zip(want) {
            assert!(close(*p, w, 1e-7), "{phi:?}");
        }
        let b = t.sqrt(k);
        let want_b = [
            [-2.72960080, 10.8032976, -1.14885170],
            [-1.51138869, -7.90429047, 1.91475284],
            [9.09108504, -15.1518084, 0.0],
        ];
        for (row, want_row) in b.iter().zip(want_b) {
            for (v, w) in row.iter().zip(want_row) {
                assert!((v - w).abs() <= 1e-7 * w.abs().max(1.0), "{b:?}");
            }
        }
        for (kl, tau) in [(0.1, 12.0570507), (1.0, 1.2341234), (10.0, 0.216202213)] {
            assert!(close(eddy_lifetime(kl), tau, 1e-7));
        }
    }

    #[test]
    fn sqrt_tensor_squares_to_tensor() {
        let t = Tensor::new(33.6, 3.9);
        for k in [
            [0.01, -0.2, 0.03],
            [0.0, 0.05, -0.01],
            [-0.3, 0.0, 0.0],
            [0.002, 0.001, 0.5],
            [0.0, 0.0, 0.07],
        ] {
            let b = t.sqrt(k);
            let p = t.phi(k);
            let bbt = |i: usize, j: usize| (0..3).map(|m| b[i][m] * b[j][m]).sum::<f64>();
            let got = [
                bbt(0, 0),
                bbt(1, 1),
                bbt(2, 2),
                bbt(0, 1),
                bbt(0, 2),
                bbt(1, 2),
            ];
            let scale = p[0].abs().max(p[1].abs()).max(p[2].abs());
            for (g, w) in got.iter().zip(p) {
                assert!((g - w).abs() <= 1e-10 * scale, "k {k:?}: {got:?} vs {p:?}");
            }
        }
        assert_eq!(t.phi([0.0; 3]), [0.0; 6]);
        assert_eq!(t.sqrt([0.0; 3]), [[0.0; 3]; 3]);
    }

    #[test]
    fn isotropic_tensor_is_divergence_free_and_isotropic() {
        let t = Tensor::new(10.0, 0.0);
        let k = [0.03, -0.04, 0.12];
        let p = t.phi(k);
        let m = [[p[0], p[3], p[4]], [p[3], p[1], p[5]], [p[4], p[5], p[2]]];
        for row in m {
            let dot: f64 = row.iter().zip(k).map(|(a, b)| a * b).sum();
            assert!(dot.abs() < 1e-12 * p[0]);
        }
        let ksq: f64 = k.iter().map(|v| v * v).sum();
        // Φ_ij = E(k)/(4πk⁴)(δ_ij k² − k_i k_j)
        let e =
            10f64.powf(5.0 / 3.0) * (ksq * 100.0).powi(2) / (1.0 + ksq * 100.0).powf(17.0 / 6.0);
        assert!(close(
            p[0],
            e / (4.0 * PI * ksq * ksq) * (ksq - k[0] * k[0]),
            1e-12
        ));
    }

    fn spec(l: f64, g: f64) -> MannSpectrum {
        MannSpectrum {
            alpha_epsilon: 1.0,
            length_scale: l,
            gamma: g,
        }
    }

    #[test]
    fn isotropic_inertial_range_has_kolmogorov_level() {
        // Ψ_uu → (9/55)·αε·k^{-5/3}, Ψ_vv = Ψ_ww → (4/3)·Ψ_uu as kL → ∞
        let s = spec(1.0, 0.0);
        let k = 1e3;
        let p = s.one_point(k);
        let kolm = 9.0 / 55.0 * k.powf(-5.0 / 3.0);
        assert!((p[0] / kolm - 1.0).abs() < 2e-3, "{}", p[0] / kolm);
        assert!((p[1] / p[0] - 4.0 / 3.0).abs() < 3e-3);
        assert!((p[1] - p[2]).abs() < 1e-9 * p[1]);
        assert!(p[3].abs() < 1e-9 * p[0]);
    }

    #[test]
    fn quadrature_is_converged() {
        // the same integral on a twice finer grid, written out independently
        let s = spec(33.6, 3.9);
        let t = Tensor::new(33.6, 3.9);
        for k1 in [0.0003, 0.01, 0.2, 5.0] {
            let coarse = s.one_point(k1);
            assert!(s.angles(k1) < 512);
            let inv_l = 1.0 / 33.6;
            let (lo, hi) = (k1.min(inv_l) * 1e-5, k1.max(inv_l) * 1e7);
            let n_r = 1500;
            let h = (hi / lo).ln() / (n_r - 1) as f64;
            let n_t = 512;
            let mut fine = [0.0; 4];
            for i in 0..n_r {
                let r = lo * (i as f64 * h).exp();
                for j in 0..n_t {
                    let th = 2.0 * PI * j as f64 / n_t as f64;
                    let p = t.phi([k1, r * th.cos(), r * th.sin()]);
                    let w = r * r * h * 2.0 * PI / n_t as f64;
                    for (f, v) in fine.iter_mut().zip([p[0], p[1], p[2], p[4]]) {
                        *f += w * v;
                    }
                }
            }
            for c in 0..4 {
                assert!(
                    (coarse[c] - fine[c]).abs() < 2e-7 * fine[c].abs(),
                    "k1 {k1} comp {c}: {} vs {}",
                    coarse[c],
                    fine[c]
                );
            }
        }
    }

    #[test]
    fn quadrature_below_the_lifetime_clamp_is_close() {
        let s = spec(33.6, 3.9);
        let k1 = 3e-5; // k1·L = 0.001
        let a = s.one_point(k1);
        let f = s.one_point_with(k1, 200.0, 2 * s.angles(k1));
        for c in 0..4 {
            assert!(
                (a[c] - f[c]).abs() < 3e-5 * f[c].abs(),
                "{c}: {} {}",
                a[c],
                f[c]
            );
        }
    }

    #[test]
    fn band_variance_table_matches_direct_sum() {
        let s = spec(29.4, 3.9);
        let (lx, dx) = (400.0 * 2.0, 2.0); // 200 wavenumbers, through the table
        let dk = 2.0 * PI / lx;
        let direct: f64 = (1..=200)
            .map(|n| s.one_point(n as f64 * dk)[0])
            .sum::<f64>()
            * 2.0
            * dk;
        let table = s.band_variance(lx, dx);
        assert!((table / direct - 1.0).abs() < 1e-7, "{table} {direct}");
    }

    #[test]
    fn variance_scales_with_alpha_epsilon() {
        let a = spec(33.6, 3.9);
        let b = MannSpectrum {
            alpha_epsilon: 0.25,
            ..a
        };
        let ta = a.theoretical_ti(8.0, 2048.0, 2.0).unwrap();
        let tb = b.theoretical_ti(8.0, 2048.0, 2.0).unwrap();
        assert!((tb / ta - 0.5).abs() < 1e-12);
        let ae = a.alpha_epsilon_for_ti(0.1, 8.0, 2048.0, 2.0).unwrap();
        let c = MannSpectrum {
            alpha_epsilon: ae,
            ..a
        };
        assert!((c.theoretical_ti(8.0, 2048.0, 2.0).unwrap() - 0.1).abs() < 1e-12);
        assert!(a.theoretical_ti(0.0, 2048.0, 2.0).is_err());
        assert!(a
            .theoretical_ti(8.0, 3.0, 2.0)
            .unwrap_err()
            .to_string()
            .contains("lx < 2"));
        assert!(a
            .alpha_epsilon_for_ti(-0.1, 8.0, 2048.0, 2.0)
            .unwrap_err()
            .to_string()
            .contains("TI"));
    }
}
