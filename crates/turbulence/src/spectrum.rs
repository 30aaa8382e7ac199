//! One-point spectra: the analytic Mann spectra Ψ(k1) = ∬ Φ(k1, k2, k3) dk2 dk3, the
//! theoretical TI of a box band that hipersim's `spectrum_TI`/`scale_TI` use, the one-point
//! spectra measured on a box (hipersim's `spectra`), and their exact expectation for a
//! generated box (docs/turbulence.md#one-point-spectra-and-ti).
//!
//! All spectra are two-sided in k1: σ² = ∫_{−∞}^{∞} Ψ dk1, and on a box
//! σ² ≈ Σ_{n ≥ 1} 2·F(k_n)·Δk. hipersim reads Ψ from a table (kL = 10⁻³…10³, Γ = 0…5);
//! here Ψ is integrated numerically from the tensor of [`super::mann`], so it is the spectrum
//! of exactly the tensor the generator uses.

use super::field::TurbulenceBox;
use super::mann::{MannGrid, MannParams, Tensor};
use super::{check_non_negative, check_positive, TurbulenceError};
use std::f64::consts::PI;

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

/// One-point spectra of a box along x, or their expectation or variance: [`Self::k1`] and
/// F_uu, F_vv, F_ww and the real part of F_uw at each wavenumber (m³/s², two-sided).
#[derive(Debug, Clone, PartialEq)]
pub struct OnePointSpectra {
    pub k1: Vec<f64>,
    pub uu: Vec<f64>,
    pub vv: Vec<f64>,
    pub ww: Vec<f64>,
    pub uw: Vec<f64>,
}

impl OnePointSpectra {
    /// The four spectra in the order uu, vv, ww, uw.
    pub fn components(&self) -> [&[f64]; 4] {
        [&self.uu, &self.vv, &self.ww, &self.uw]
    }

    /// hipersim's `logbin_values`: bins of `log10_bin` decades on ln k (edges at integer
    /// multiples of the bin width), keeping bins with at least `min_count` values; each kept
    /// bin holds the mean k and the mean of each spectrum.
    pub fn log_binned(&self, log10_bin: f64, min_count: usize) -> OnePointSpectra {
        let width = std::f64::consts::LN_10 * log10_bin;
        let x: Vec<f64> = self.k1.iter().map(|k| k.ln() / width).collect();
        let lo = x.iter().copied().fold(f64::INFINITY, f64::min).floor();
        let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max).ceil();
        let bins = ((hi - lo) as usize).max(1);
        let index = |v: f64| (((v - lo).floor()) as usize).min(bins - 1);
        let bin = |vals: &[f64]| -> Vec<f64> {
            let mut sum = vec![0.0; bins];
            let mut count = vec![0usize; bins];
            for (&xi, &v) in x.iter().zip(vals) {
                sum[index(xi)] += v;
                count[index(xi)] += 1;
            }
            sum.iter()
                .zip(&count)
                .filter(|(_, &c)| c >= min_count.max(1))
                .map(|(s, &c)| s / c as f64)
                .collect()
        };
        OnePointSpectra {
            k1: bin(&self.k1),
            uu: bin(&self.uu),
            vv: bin(&self.vv),
            ww: bin(&self.ww),
            uw: bin(&self.uw),
        }
    }
}

/// One-point spectra of a box along x (hipersim's `turb_utils.spectra`): with X the DFT along
/// x of each (y, z) column, F_ab(k_n) = dx/(2π·nx)·mean_{y,z} Re(conj X_a·X_b) for
/// k_n = n·2π/(nx·dx), n = 1…⌊nx/2⌋.
pub fn one_point_spectra(b: &TurbulenceBox) -> OnePointSpectra {
    let [nx, ny, nz] = b.n();
    let dx = b.spacing()[0];
    let nk = nx / 2;
    let fft = realfft::RealFftPlanner::<f64>::new().plan_fft_forward(nx);
    let mut line = fft.make_input_vec();
    let mut spec = [(); 3].map(|_| fft.make_output_vec());
    let mut scratch = fft.make_scratch_vec();
    let mut acc = [vec![0.0; nk], vec![0.0; nk], vec![0.0; nk], vec![0.0; nk]];
    for j in 0..ny {
        for k in 0..nz {
            for (c, out) in spec.iter_mut().enumerate() {
                let data = b.component(c);
                for (i, l) in line.iter_mut().enumerate() {
                    *l = data[(i * ny + j) * nz + k] as f64;
                }
                fft.process_with_scratch(&mut line, out, &mut scratch)
                    .expect("buffer lengths come from the plan");
            }
            for n in 1..=nk {
                let (u, v, w) = (spec[0][n], spec[1][n], spec[2][n]);
                acc[0][n - 1] += u.norm_sqr();
                acc[1][n - 1] += v.norm_sqr();
                acc[2][n - 1] += w.norm_sqr();
                acc[3][n - 1] += (u.conj() * w).re;
            }
        }
    }
    let f = dx / (2.0 * PI * nx as f64) / (ny * nz) as f64;
    let [uu, vv, ww, uw] = acc.map(|a| a.into_iter().map(|v| v * f).collect::<Vec<_>>());
    OnePointSpectra {
        k1: (1..=nk)
            .map(|n| n as f64 * 2.0 * PI / (nx as f64 * dx))
            .collect(),
        uu,
        vv,
        ww,
        uw,
    }
}

/// Expectation (and, for a box periodic in y and z, variance) of the one-point spectra of
/// boxes generated by [`super::generate_mann`] with `params`, at k_m = m·Δk1 for
/// m = 1…N1/2 − 1 (the Nyquist plane is left out: its Hermitian fix changes the statistics).
#[derive(Debug, Clone, PartialEq)]
pub struct ExpectedSpectra {
    /// E[F_ab(k_m)] = αε/Δk1·Σ_{k2,k3} (B·Bᵀ)_ab(k_m, k2, k3).
    pub mean: OnePointSpectra,
    /// Var[F_ab(k_m)] of one box: the coefficients are independent complex Gaussians, so
    /// Var F_aa = Σ P_aa²/Δk1² and Var Re F_ab = Σ (P_aa·P_bb + P_ab²)/(2Δk1²). `None` if y or z
    /// is doubled (then the kept columns are correlated and the sum is not Parseval's).
    pub variance: Option<OnePointSpectra>,
}

/// The exact expected one-point spectra of boxes with `params` (docs/turbulence.md): what
/// the seed average of [`one_point_spectra`] converges to, including the finite (k2, k3) grid
/// and the low-wavenumber correction. Boxes doubled in x are not covered (their spectra are
/// a windowed convolution).
pub fn expected_box_spectra(params: &MannParams) -> Result<ExpectedSpectra, TurbulenceError> {
    if params.double[0] {
        return Err(TurbulenceError::Unsupported {
            what: "expected_box_spectra needs a box that is not doubled in x",
        });
    }
    let grid = MannGrid::new(params)?;
    let [n1, n2, n3] = grid.fft_n();
    let periodic = !params.double[1] && !params.double[2];
    let dk1 = 2.0 * PI / (n1 as f64 * params.spacing[0]);
    let ae = params.alpha_epsilon;
    let m_max = n1 / 2 - 1;
    let mut mean = [(); 4].map(|_| vec![0.0; m_max]);
    let mut var = [(); 4].map(|_| vec![0.0; m_max]);
    let mut plane = vec![[[0.0; 3]; 3]; n2 * n3];
    for m in 1..=m_max {
        grid.sqrt_tensor_plane(m, &mut plane);
        for b in &plane {
            let p = |a: usize, c: usize| ae * (0..3).map(|i| b[a][i] * b[c][i]).sum::<f64>();
            let (uu, vv, ww, uw) = (p(0, 0), p(1, 1), p(2, 2), p(0, 2));
            mean[0][m - 1] += uu;
            mean[1][m - 1] += vv;
            mean[2][m - 1] += ww;
            mean[3][m - 1] += uw;
            var[0][m - 1] += uu * uu;
            var[1][m - 1] += vv * vv;
            var[2][m - 1] += ww * ww;
            var[3][m - 1] += 0.5 * (uu * ww + uw * uw);
        }
    }
    let k1: Vec<f64> = (1..=m_max).map(|m| m as f64 * dk1).collect();
    let pack = |a: [Vec<f64>; 4], f: f64| {
        let [uu, vv, ww, uw] = a.map(|v| v.into_iter().map(|x| x * f).collect::<Vec<_>>());
        OnePointSpectra {
            k1: k1.clone(),
            uu,
            vv,
            ww,
            uw,
        }
    };
    Ok(ExpectedSpectra {
        mean: pack(mean, 1.0 / dk1),
        variance: periodic.then(|| pack(var, 1.0 / (dk1 * dk1))),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn log_binning_follows_hipersim() {
        // 4 values per 0.2-decade bin, away from the bin edges; the last value is alone in
        // its bin and dropped (fewer than 2)
        let k: Vec<f64> = (0..41)
            .map(|i| 10f64.powf(0.05 * i as f64 + 0.01))
            .collect();
        let s = OnePointSpectra {
            k1: k.clone(),
            uu: k.iter().map(|k| 2.0 * k).collect(),
            vv: vec![1.0; 41],
            ww: (0..41).map(|i| i as f64).collect(),
            uw: vec![0.0; 41],
        };
        let b = s.log_binned(0.2, 2);
        assert_eq!(b.k1.len(), 10);
        for j in 0..10 {
            let want = k[4 * j..4 * j + 4].iter().sum::<f64>() / 4.0;
            assert!((b.k1[j] - want).abs() < 1e-12 * want);
            assert!((b.uu[j] - 2.0 * want).abs() < 1e-12 * want);
            assert_eq!(b.ww[j], 4.0 * j as f64 + 1.5);
        }
        assert!(b.vv.iter().all(|&v| v == 1.0));
    }
}
