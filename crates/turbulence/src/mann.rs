//! The seeded Mann box generator, following hipersim 0.1.22 (docs/turbulence.md#mann-boxes):
//! the wavenumber grid of a box with the square root of the Mann (1994) spectral tensor
//! ([`super::spectrum`]) and Mann's (1998, eq. 47) low-wavenumber correction, and the synthesis.
//!
//! A box is the inverse FFT of complex Gaussian coefficients Ĉ(k) = B(k)·n(k)/√2 on the
//! wavenumber grid of a periodic box, where B·Bᵀ·Δk₁Δk₂Δk₃ is the tensor Φ(k) (or its
//! integral over the grid cell near k = 0) and n has independent standard-normal real and
//! imaginary parts. The random numbers come from one ChaCha8 stream seeded with
//! [`MannParams::seed`], so a box is bit-identical for the same parameters on any machine;
//! it cannot be hipersim's box of the same seed (numpy's PCG64 stream), only statistically the
//! same field.
//!
//! (About 750 lines with its unit tests, over the usual 600: the low-wavenumber correction
//! and the synthesis are one chain of formulas whose tests check them together against
//! hipersim's numbers.)

use super::field::{Boundary, TurbulenceBox};
use super::spectrum::{MannSpectrum, Tensor};
use super::{check_non_negative, check_positive, grid_len, TurbulenceError, AXES};
use num_complex::Complex;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// Parameters of a Mann box, with DYNAMIKS' `MannTurbulenceField.generate` defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct MannParams {
    /// Spectral level αε^{2/3} of Mann (1994), in m^{4/3}/s²; the variance is proportional to
    /// it. Boxes are usually made with 1 and scaled to a TI afterwards.
    pub alpha_epsilon: f64,
    /// Length scale L of the energy-containing eddies (m).
    pub length_scale: f64,
    /// Shear anisotropy Γ (0 = isotropic; about 3.9 in the IEC neutral surface layer).
    pub gamma: f64,
    /// Output grid points (nx, ny, nz).
    pub n: [usize; 3],
    /// Grid spacing (dx, dy, dz) in m.
    pub spacing: [f64; 3],
    /// Per axis: generate on a grid twice as long and keep the first half, so that the box is
    /// not periodic on that axis (it then gets Mirror bounds).
    pub double: [bool; 3],
    /// Seed of the ChaCha8 stream of the random coefficients.
    pub seed: u64,
}

impl Default for MannParams {
    /// DYNAMIKS' defaults: αε 1, L 33.6 m, Γ 3.9, 8192 × 64 × 64 points at 1 m, no doubling,
    /// seed 1.
    fn default() -> Self {
        MannParams {
            alpha_epsilon: 1.0,
            length_scale: 33.6,
            gamma: 3.9,
            n: [8192, 64, 64],
            spacing: [1.0, 1.0, 1.0],
            double: [false; 3],
            seed: 1,
        }
    }
}

const SPACING_NAMES: [&str; 3] = ["spacing dx", "spacing dy", "spacing dz"];

impl MannParams {
    /// Checks every parameter; the error names the first bad one.
    pub fn validate(&self) -> Result<(), TurbulenceError> {
        check_positive("alpha_epsilon", self.alpha_epsilon)?;
        check_positive("length_scale", self.length_scale)?;
        check_non_negative("gamma", self.gamma)?;
        for (a, &d) in self.spacing.iter().enumerate() {
            check_positive(SPACING_NAMES[a], d)?;
        }
        grid_len(self.n)?;
        let fft_n = self.fft_n();
        // three complex spectra of (N1/2 + 1)·N2·N3 values must be addressable
        grid_len([fft_n[0] / 2 + 1, fft_n[1], fft_n[2].saturating_mul(3)])?;
        for (a, &v) in fft_n.iter().enumerate() {
            if v % 2 != 0 {
                return Err(TurbulenceError::OddGrid {
                    axis: AXES[a],
                    value: self.n[a],
                });
            }
        }
        Ok(())
    }

    /// Grid the FFT runs on: N_i = n_i, doubled where [`Self::double`] asks.
    pub fn fft_n(&self) -> [usize; 3] {
        [0, 1, 2].map(|a| self.n[a].saturating_mul(1 + self.double[a] as usize))
    }

    /// The spectral parameters (αε, L, Γ).
    pub fn spectrum(&self) -> MannSpectrum {
        MannSpectrum {
            alpha_epsilon: self.alpha_epsilon,
            length_scale: self.length_scale,
            gamma: self.gamma,
        }
    }

    /// hipersim's default bounds: Repeat on an axis the box is periodic on, Mirror on a
    /// doubled one.
    pub fn bounds(&self) -> [Boundary; 3] {
        self.double.map(|d| {
            if d {
                Boundary::Mirror
            } else {
                Boundary::Repeat
            }
        })
    }
}

/// Truncation of the sinc² integral to its main lobe (hipersim's `SincCorrectionFactors[0]`).
const SINC_CORRECTION: f64 = 1.22686;

/// The wavenumber grid of a box with its square-root tensor per grid point: B(k) times the
/// cell volume factor √(Δk₁Δk₂Δk₃), or, near k = 0, the symmetric square root of Mann's (1998)
/// eq. 47 cell integral (see [`Self::sqrt_tensor`]). αε = 1.
#[derive(Debug, Clone)]
pub struct MannGrid {
    tensor: Tensor,
    n: [usize; 3],
    spacing: [f64; 3],
    volume: f64,
    /// Number of k1 indices (from 0) with |k1| < 3/L.
    n1_corrected: usize,
    /// Corrected square roots by (ik1, m2 + 1, m3 + 1), m2, m3 ∈ {−1, 0, 1}.
    corrected: Vec<Option<[[f64; 3]; 3]>>,
}

impl MannGrid {
    /// The FFT grid of `params` (doubled where asked) and its low-wavenumber corrections.
    pub fn new(params: &MannParams) -> Result<Self, TurbulenceError> {
        params.validate()?;
        let n = params.fft_n();
        let spacing = params.spacing;
        let len = [0, 1, 2].map(|a| n[a] as f64 * spacing[a]);
        let volume = (8.0 * PI.powi(3) / (len[0] * len[1] * len[2])).sqrt();
        let mut grid = MannGrid {
            tensor: Tensor::new(params.length_scale, params.gamma),
            n,
            spacing,
            volume,
            n1_corrected: 0,
            corrected: Vec::new(),
        };
        let k1_limit = 3.0 / params.length_scale;
        let n1r = n[0] / 2 + 1;
        grid.n1_corrected = (0..n1r)
            .take_while(|&i| grid.wavenumber([i, 0, 0])[0].abs() < k1_limit)
            .count();
        let mut corrected = vec![None; grid.n1_corrected * 9];
        for ik1 in 0..grid.n1_corrected {
            for m2 in -1i64..=1 {
                for m3 in -1i64..=1 {
                    let ik2 = m2.rem_euclid(n[1] as i64) as usize;
                    let ik3 = m3.rem_euclid(n[2] as i64) as usize;
                    // a 2-point axis has no m = +1 (index 1 is the Nyquist −1)
                    if index_to_m(ik2, n[1]) != m2 || index_to_m(ik3, n[2]) != m3 {
                        continue;
                    }
                    if !grid.in_correction_range([ik1, ik2, ik3]) {
                        continue;
                    }
                    let c = grid.cell_integral([ik1, ik2, ik3]);
                    corrected[(ik1 * 3 + (m2 + 1) as usize) * 3 + (m3 + 1) as usize] =
                        Some(symmetric_sqrt(c));
                }
            }
        }
        grid.corrected = corrected;
        Ok(grid)
    }

    /// FFT grid sizes (N1, N2, N3).
    pub fn fft_n(&self) -> [usize; 3] {
        self.n
    }

    /// Wavenumber (rad/m) of grid index (ik1, ik2, ik3): k1 = m1·2π/L1 for ik1 = m1 <
    /// N1/2 and −N1/2·2π/L1 for ik1 = N1/2 (the half-spectrum axis); k2, k3 in FFT order.
    pub fn wavenumber(&self, idx: [usize; 3]) -> [f64; 3] {
        [0, 1, 2].map(|a| {
            let m = if a == 0 && idx[0] < self.n[0] / 2 {
                idx[0] as i64
            } else {
                index_to_m(idx[a], self.n[a])
            };
            m as f64 * 2.0 * PI / (self.n[a] as f64 * self.spacing[a])
        })
    }

    /// hipersim's set of corrected wavenumbers: |k1| < 3/L, |m2|, |m3| ≤ 1, and its index
    /// condition (ik1+1)/N1 + (ik2+1)/N2 + (ik3+1)/N3 − 3/2 − 1/N3 ≤ 0 (which leaves out
    /// m2 = m3 = −1).
    fn in_correction_range(&self, idx: [usize; 3]) -> bool {
        let [n1, n2, n3] = self.n.map(|v| v as f64);
        let [i1, i2, i3] = idx.map(|v| v as f64);
        (i1 + 1.0) / n1 + (i2 + 1.0) / n2 + (i3 + 1.0) / n3 - 1.5 - 1.0 / n3 <= 0.0
    }

    /// Mann (1998) eq. 47: C = 1.22686·(2π/L1)·∬ Φ(k1, k2 − κ2, k3 − κ3)·sinc²(κ2L2/2)·
    /// sinc²(κ3L3/2) dκ2 dκ3 over the main lobe |κ2| ≤ 2π/L2, |κ3| ≤ 2π/L3, by the trapezoid
    /// rule on N2 × N3 points, as hipersim does. Returns the symmetric 3 × 3 matrix.
    fn cell_integral(&self, idx: [usize; 3]) -> [[f64; 3]; 3] {
        let [k1, k2, k3] = self.wavenumber(idx);
        let [n1, n2, n3] = self.n;
        let len = [0, 1, 2].map(|a| self.n[a] as f64 * self.spacing[a]);
        let local = |n: usize, l: f64| -> (Vec<f64>, Vec<f64>, f64) {
            let half = 2.0 * PI / l;
            let step = 2.0 * half / (n - 1) as f64;
            let kappa: Vec<f64> = (0..n)
                .map(|i| {
                    if i + 1 == n {
                        half
                    } else {
                        -half + i as f64 * step
                    }
                })
                .collect();
            let weight = kappa
                .iter()
                .enumerate()
                .map(|(i, &kap)| {
                    let s = kap * l / 2.0;
                    let sinc2 = if s == 0.0 { 1.0 } else { (s.sin() / s).powi(2) };
                    let trapezoid = if i == 0 || i + 1 == n { 0.5 } else { 1.0 };
                    sinc2 * trapezoid
                })
                .collect();
            (kappa, weight, step)
        };
        let (kap2, w2, h2) = local(n2, len[1]);
        let (kap3, w3, h3) = local(n3, len[2]);
        let mut sum = [0.0; 6];
        for (&a2, &b2) in kap2.iter().zip(&w2) {
            for (&a3, &b3) in kap3.iter().zip(&w3) {
                let p = self.tensor.phi([k1, k2 - a2, k3 - a3]);
                let w = b2 * b3;
                for (s, v) in sum.iter_mut().zip(p) {
                    *s += w * v;
                }
            }
        }
        let f = SINC_CORRECTION * 2.0 * PI / (n1 as f64 * self.spacing[0]) * h2 * h3;
        let [c11, c22, c33, c12, c13, c23] = sum.map(|s| s * f);
        [[c11, c12, c13], [c12, c22, c23], [c13, c23, c33]]
    }

    /// Square-root tensor at grid index (ik1 < N1/2 + 1, ik2 < N2, ik3 < N3), αε = 1, in
    /// m/s per unit-variance complex coefficient: E[Ĉ_a Ĉ_b*] = (B·Bᵀ)_ab for Ĉ = B·n/√2.
    pub fn sqrt_tensor(&self, idx: [usize; 3]) -> [[f64; 3]; 3] {
        if idx[0] < self.n1_corrected {
            let m2 = index_to_m(idx[1], self.n[1]);
            let m3 = index_to_m(idx[2], self.n[2]);
            if m2.abs() <= 1 && m3.abs() <= 1 {
                if let Some(b) =
                    self.corrected[(idx[0] * 3 + (m2 + 1) as usize) * 3 + (m3 + 1) as usize]
                {
                    return b;
                }
            }
        }
        let b = self.tensor.sqrt(self.wavenumber(idx));
        b.map(|row| row.map(|v| v * self.volume))
    }

    /// [`Self::sqrt_tensor`] for a whole plane ik1, in (ik2, ik3) C order, into `out`
    /// (N2·N3 entries). Equal to point-wise calls (exactly, up to the sign of zeros) at about
    /// half the cost: the tensor is mirror-symmetric in k2, B(k1, −k2, k3) =
    /// diag(1, −1, 1)·B(k1, k2, k3)·diag(−1, 1, −1) (v changes sign with y), exactly in floating
    /// point, so rows of negative k2 are copied with sign flips.
    pub fn sqrt_tensor_plane(&self, ik1: usize, out: &mut [[[f64; 3]; 3]]) {
        let [_, n2, n3] = self.n;
        assert_eq!(out.len(), n2 * n3, "one entry per (ik2, ik3)");
        const FLIP: [[f64; 3]; 3] = [[-1.0, 1.0, -1.0], [1.0, -1.0, 1.0], [-1.0, 1.0, -1.0]];
        for ik2 in 0..n2 {
            let (row, rest) = out.split_at_mut(ik2 * n3);
            let dst = &mut rest[..n3];
            if ik2 > n2 / 2 {
                let src = &row[(n2 - ik2) * n3..(n2 - ik2 + 1) * n3];
                for (d, s) in dst.iter_mut().zip(src) {
                    for i in 0..3 {
                        for j in 0..3 {
                            d[i][j] = FLIP[i][j] * s[i][j];
                        }
                    }
                }
            } else {
                let k1 = self.wavenumber([ik1, 0, 0])[0];
                let k2 = self.wavenumber([0, ik2, 0])[1];
                for (ik3, d) in dst.iter_mut().enumerate() {
                    let k3 = self.wavenumber([0, 0, ik3])[2];
                    *d = self
                        .tensor
                        .sqrt([k1, k2, k3])
                        .map(|r| r.map(|v| v * self.volume));
                }
            }
        }
        if ik1 < self.n1_corrected {
            for m2 in -1i64..=1 {
                for m3 in -1i64..=1 {
                    let slot = (ik1 * 3 + (m2 + 1) as usize) * 3 + (m3 + 1) as usize;
                    if let Some(b) = self.corrected[slot] {
                        let ik2 = m2.rem_euclid(n2 as i64) as usize;
                        let ik3 = m3.rem_euclid(n3 as i64) as usize;
                        out[ik2 * n3 + ik3] = b;
                    }
                }
            }
        }
    }
}

/// Signed wavenumber index of FFT index `i` on an axis of `n` points (Nyquist negative).
fn index_to_m(i: usize, n: usize) -> i64 {
    if i < n / 2 {
        i as i64
    } else {
        i as i64 - n as i64
    }
}

/// Symmetric square root V·diag(√λ)·Vᵀ of a symmetric positive semi-definite 3 × 3 matrix, by
/// cyclic Jacobi rotations (negative round-off eigenvalues are taken as 0).
pub(crate) fn symmetric_sqrt(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut a = m;
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..64 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        let diag = a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2);
        if off <= 1e-32 * diag || off == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // A ← Jᵀ A J, V ← V J with the rotation J in the (p, q) plane
            for row in a.iter_mut() {
                let (x, y) = (row[p], row[q]);
                row[p] = c * x - s * y;
                row[q] = s * x + c * y;
            }
            let (ap, aq) = (a[p], a[q]);
            a[p] = std::array::from_fn(|k| c * ap[k] - s * aq[k]);
            a[q] = std::array::from_fn(|k| s * ap[k] + c * aq[k]);
            for row in v.iter_mut() {
                let (x, y) = (row[p], row[q]);
                row[p] = c * x - s * y;
                row[q] = s * x + c * y;
            }
        }
    }
    let root = [0, 1, 2].map(|i| a[i][i].max(0.0).sqrt());
    let mut r = [[0.0; 3]; 3];
    for (i, ri) in r.iter_mut().enumerate() {
        for (j, rij) in ri.iter_mut().enumerate() {
            *rij = (0..3).map(|k| v[i][k] * root[k] * v[j][k]).sum();
        }
    }
    r
}

/// Generates a Mann box (docs/turbulence.md#mann-boxes): coefficients Ĉ = B·n/√2 on the
/// half spectrum (k1 ≥ 0), hipersim's Hermitian fixes on the self-conjugate planes k1 = 0 and
/// k1 = Nyquist, an unnormalised inverse FFT u(x) = √αε·Σ_k Ĉ(k)·e^{ik·x}, and the first
/// (nx, ny, nz) points of the FFT grid. The noise is drawn per wavenumber in (ik1, ik2, ik3)
/// order, six standard normals each (Re, Im of n_u, n_v, n_w). Single-threaded, so the box
/// does not depend on the machine's thread count. The box gets [`MannParams::bounds`] and
/// carries (αε, L, Γ) for TI scaling.
pub fn generate_mann(params: &MannParams) -> Result<TurbulenceBox, TurbulenceError> {
    let grid = MannGrid::new(params)?;
    let [n1, n2, n3] = grid.fft_n();
    let n1r = n1 / 2 + 1;
    let len = n1r * n2 * n3;
    let mut spectra: Vec<Vec<Complex<f32>>> = (0..3).map(|_| Vec::with_capacity(len)).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let mut plane = vec![[[0.0; 3]; 3]; n2 * n3];
    for ik1 in 0..n1r {
        grid.sqrt_tensor_plane(ik1, &mut plane);
        for b in &plane {
            let noise: [f64; 6] = std::array::from_fn(|_| rng.sample(StandardNormal));
            for (row, spec) in b.iter().zip(spectra.iter_mut()) {
                let re = row[0] * noise[0] + row[1] * noise[2] + row[2] * noise[4];
                let im = row[0] * noise[1] + row[1] * noise[3] + row[2] * noise[5];
                spec.push(Complex::new(
                    (re * FRAC_1_SQRT_2) as f32,
                    (im * FRAC_1_SQRT_2) as f32,
                ));
            }
        }
    }
    let scale = params.alpha_epsilon.sqrt();
    let mut out: Vec<Vec<f32>> = Vec::with_capacity(3);
    for spec in spectra.iter_mut() {
        let mut s = std::mem::take(spec);
        hermitian_fix(&mut s, [n1, n2, n3]);
        out.push(inverse_fft(s, [n1, n2, n3], params.n, scale));
    }
    let w = out.pop().expect("three components");
    let v = out.pop().expect("three components");
    let u = out.pop().expect("three components");
    let mut b = TurbulenceBox::new(params.n, params.spacing, params.bounds(), [u, v, w])?;
    b.set_spectrum(Some(params.spectrum()));
    Ok(b)
}

/// hipersim's symmetry on the planes k1 = 0 and k1 = Nyquist, which the half-spectrum inverse
/// FFT treats as their own conjugates: Ĉ(−k2, −k3) = conj Ĉ(k2, k3) for 0 < ik2 < N2/2, then
/// for ik2 ∈ {0, N2/2} with 0 < ik3 < N3/2, and the 4 points with ik2, ik3 ∈ {0, N/2} real.
fn hermitian_fix(c: &mut [Complex<f32>], n: [usize; 3]) {
    let [n1, n2, n3] = n;
    let plane = n2 * n3;
    for p in [0, n1 / 2] {
        let at = |i2: usize, i3: usize| p * plane + i2 * n3 + i3;
        for i2 in 1..n2 / 2 {
            for i3 in 0..n3 {
                c[at(n2 - i2, (n3 - i3) % n3)] = c[at(i2, i3)].conj();
            }
        }
        for i2 in [0, n2 / 2] {
            for i3 in 1..n3 / 2 {
                c[at((n2 - i2) % n2, n3 - i3)] = c[at(i2, i3)].conj();
            }
        }
        for i2 in [0, n2 / 2] {
            for i3 in [0, n3 / 2] {
                c[at(i2, i3)].im = 0.0;
            }
        }
    }
}

/// Columns transformed together along k1, so that the strided gathers read whole cache lines.
const TILE: usize = 16;

/// `scale`·Σ_k Ĉ(k)·e^{ik·x} of one component's half spectrum (N1/2+1, N2, N3), kept on the
/// first `out_n` points of the FFT grid, C order (x slowest). Complex inverse FFTs along k3 and
/// k2 plane by plane, then half-complex-to-real along k1 for the kept (y, z) columns only.
fn inverse_fft(
    mut spec: Vec<Complex<f32>>,
    n: [usize; 3],
    out_n: [usize; 3],
    scale: f64,
) -> Vec<f32> {
    let [n1, n2, n3] = n;
    let [nx, ny, nz] = out_n;
    let n1r = n1 / 2 + 1;
    let plane = n2 * n3;
    let zero = Complex::new(0.0f32, 0.0);

    let mut planner = rustfft::FftPlanner::<f32>::new();
    let fft3 = planner.plan_fft_inverse(n3);
    let fft2 = planner.plan_fft_inverse(n2);
    let mut scratch = vec![
        zero;
        fft3.get_inplace_scratch_len()
            .max(fft2.get_inplace_scratch_len())
    ];
    let mut transposed = vec![zero; plane];
    for p in spec.chunks_exact_mut(plane) {
        fft3.process_with_scratch(p, &mut scratch);
        for i2 in 0..n2 {
            for i3 in 0..n3 {
                transposed[i3 * n2 + i2] = p[i2 * n3 + i3];
            }
        }
        fft2.process_with_scratch(&mut transposed, &mut scratch);
        for i2 in 0..ny {
            for i3 in 0..nz {
                p[i2 * n3 + i3] = transposed[i3 * n2 + i2];
            }
        }
    }

    let c2r = realfft::RealFftPlanner::<f32>::new().plan_fft_inverse(n1);
    let mut c2r_scratch = c2r.make_scratch_vec();
    let mut tile = vec![zero; TILE * n1r];
    let mut lines = vec![0.0f32; TILE * n1];
    let mut out = vec![0.0f32; nx * ny * nz];
    let scale = scale as f32;
    for j in 0..ny {
        let mut k0 = 0;
        while k0 < nz {
            let w = TILE.min(nz - k0);
            let base = j * n3 + k0;
            for ik1 in 0..n1r {
                let src = &spec[ik1 * plane + base..ik1 * plane + base + w];
                for (b, &v) in src.iter().enumerate() {
                    tile[b * n1r + ik1] = v;
                }
            }
            for b in 0..w {
                let t = &mut tile[b * n1r..(b + 1) * n1r];
                // the k1 = 0 and Nyquist values are real after the (k2, k3) transforms up to
                // round-off; the half-complex transform ignores their imaginary parts
                t[0].im = 0.0;
                t[n1r - 1].im = 0.0;
                c2r.process_with_scratch(t, &mut lines[b * n1..(b + 1) * n1], &mut c2r_scratch)
                    .expect("input lengths and real end points are set above");
            }
            for i in 0..nx {
                let dst = &mut out[(i * ny + j) * nz + k0..(i * ny + j) * nz + k0 + w];
                for (b, d) in dst.iter_mut().enumerate() {
                    *d = lines[b * n1 + i] * scale;
                }
            }
            k0 += w;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symmetric_sqrt_squares_back() {
        let m = [[4.0, 1.0, -0.5], [1.0, 3.0, 0.2], [-0.5, 0.2, 1.0]];
        let r = symmetric_sqrt(m);
        for i in 0..3 {
            for j in 0..3 {
                assert!((r[i][j] - r[j][i]).abs() < 1e-14);
                let sq: f64 = (0..3).map(|k| r[i][k] * r[k][j]).sum();
                assert!((sq - m[i][j]).abs() < 1e-13, "{r:?}");
            }
        }
        let d = symmetric_sqrt([[9.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 4.0]]);
        assert_eq!(d, [[3.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 2.0]]);
    }

    fn small() -> MannParams {
        MannParams {
            n: [64, 8, 8],
            spacing: [2.0, 4.0, 4.0],
            seed: 3,
            ..MannParams::default()
        }
    }

    #[test]
    fn correction_set_is_hipersims() {
        let g = MannGrid::new(&small()).unwrap();
        // 3/L = 0.0893 rad/m, Δk1 = 2π/128 m: m1 = 0..=1
        assert_eq!(g.n1_corrected, 2);
        let count = g.corrected.iter().filter(|c| c.is_some()).count();
        assert_eq!(count, 2 * 8, "every (m2, m3) but (−1, −1)");
        assert!(g.corrected[0].is_none(), "m2 = m3 = −1 is left out");
        // a corrected B is symmetric, an uncorrected one is not
        let b = g.sqrt_tensor([1, 1, 0]);
        assert!((b[0][1] - b[1][0]).abs() < 1e-15 * b[0][0].abs());
        let b = g.sqrt_tensor([1, 7, 7]);
        assert!((b[0][2] - b[2][0]).abs() > 1e-3 * b[0][0].abs());
        // the corrected value at k = 0 is not zero (it carries the cell's variance)
        assert!(g.sqrt_tensor([0, 0, 0])[0][0] > 0.0);
    }

    #[test]
    fn plane_evaluation_equals_points_exactly() {
        for n in [[64, 8, 6], [32, 2, 4], [16, 10, 2]] {
            let g = MannGrid::new(&MannParams { n, ..small() }).unwrap();
            let mut plane = vec![[[0.0; 3]; 3]; n[1] * n[2]];
            for ik1 in [0, 1, 2, 5, n[0] / 2] {
                g.sqrt_tensor_plane(ik1, &mut plane);
                for ik2 in 0..n[1] {
                    for ik3 in 0..n[2] {
                        let a = plane[ik2 * n[2] + ik3];
                        let b = g.sqrt_tensor([ik1, ik2, ik3]);
                        // == on f64: identical values, a zero may differ in sign
                        assert_eq!(a, b, "({ik1}, {ik2}, {ik3})");
                    }
                }
            }
        }
    }

    #[test]
    fn generation_is_deterministic_and_seeded() {
        let a = generate_mann(&small()).unwrap();
        let b = generate_mann(&small()).unwrap();
        for c in 0..3 {
            let (x, y) = (a.component(c), b.component(c));
            assert!(x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()));
        }
        let other = generate_mann(&MannParams { seed: 4, ..small() }).unwrap();
        assert_ne!(a.component(0), other.component(0));
        assert_eq!(a.bounds(), [Boundary::Repeat; 3]);
        assert!(a.spectrum().is_some());
    }

    #[test]
    fn field_is_real_sum_of_coefficients() {
        // A periodic box must equal the direct sum of its Hermitian-completed coefficients:
        // checks the axes order, the FFT signs, the symmetry fixes and the normalisation.
        let p = MannParams {
            n: [8, 4, 6],
            spacing: [3.0, 2.0, 5.0],
            alpha_epsilon: 2.0,
            seed: 11,
            ..MannParams::default()
        };
        let bx = generate_mann(&p).unwrap();
        let grid = MannGrid::new(&p).unwrap();
        let [n1, n2, n3] = p.n;
        let n1r = n1 / 2 + 1;
        let mut rng = ChaCha8Rng::seed_from_u64(p.seed);
        let mut c = vec![vec![Complex::new(0.0f32, 0.0); n1r * n2 * n3]; 3];
        for ik1 in 0..n1r {
            for ik2 in 0..n2 {
                for ik3 in 0..n3 {
                    let nz: [f64; 6] = std::array::from_fn(|_| rng.sample(StandardNormal));
                    let b = grid.sqrt_tensor([ik1, ik2, ik3]);
                    for j in 0..3 {
                        let re = (0..3).map(|i| b[j][i] * nz[2 * i]).sum::<f64>();
                        let im = (0..3).map(|i| b[j][i] * nz[2 * i + 1]).sum::<f64>();
                        c[j][(ik1 * n2 + ik2) * n3 + ik3] =
                            Complex::new((re * FRAC_1_SQRT_2) as f32, (im * FRAC_1_SQRT_2) as f32);
                    }
                }
            }
        }
        for cj in c.iter_mut() {
            hermitian_fix(cj, [n1, n2, n3]);
        }
        for (comp, cc) in c.iter().enumerate() {
            for i in 0..n1 {
                for j in 0..n2 {
                    for k in 0..n3 {
                        let mut s = 0.0;
                        for ik1 in 0..n1 {
                            for ik2 in 0..n2 {
                                for ik3 in 0..n3 {
                                    // full spectrum from the half: Ĉ(−k) = conj Ĉ(k)
                                    let (h, conj) = if ik1 < n1r {
                                        ((ik1, ik2, ik3), false)
                                    } else {
                                        ((n1 - ik1, (n2 - ik2) % n2, (n3 - ik3) % n3), true)
                                    };
                                    let v = cc[(h.0 * n2 + h.1) * n3 + h.2];
                                    let v = Complex::new(v.re as f64, v.im as f64);
                                    let v = if conj { v.conj() } else { v };
                                    let ph = 2.0
                                        * PI
                                        * ((ik1 * i) as f64 / n1 as f64
                                            + (ik2 * j) as f64 / n2 as f64
                                            + (ik3 * k) as f64 / n3 as f64);
                                    let e = Complex::new(ph.cos(), ph.sin());
                                    let t = v * e;
                                    // the k1 = 0 and Nyquist planes enter by their real part
                                    // once the (k2, k3) sums are done; their imaginary sums
                                    // vanish by the Hermitian fix
                                    s += t.re;
                                }
                            }
                        }
                        let want = s * 2f64.sqrt();
                        let got = bx.component(comp)[(i * n2 + j) * n3 + k] as f64;
                        assert!(
                            (got - want).abs() < 1e-4 * (1.0 + want.abs()),
                            "comp {comp} ({i},{j},{k}): {got} vs {want}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn doubling_keeps_the_first_half() {
        let p = MannParams {
            n: [16, 4, 4],
            double: [true, true, false],
            ..small()
        };
        let b = generate_mann(&p).unwrap();
        assert_eq!(b.n(), [16, 4, 4]);
        assert_eq!(
            b.bounds(),
            [Boundary::Mirror, Boundary::Mirror, Boundary::Repeat]
        );
        // the kept part of the doubled box is the corner of the full FFT grid
        let full = generate_mann(&MannParams {
            n: [32, 8, 4],
            double: [false; 3],
            ..p.clone()
        })
        .unwrap();
        for i in 0..16 {
            for j in 0..4 {
                for k in 0..4 {
                    let a = b.component(1)[(i * 4 + j) * 4 + k];
                    let f = full.component(1)[(i * 8 + j) * 4 + k];
                    assert!((a - f).abs() <= 1e-6 * (1.0 + f.abs()), "{a} {f}");
                }
            }
        }
    }

    #[test]
    fn validation_names_the_bad_parameter() {
        let msg = |p: MannParams| p.validate().unwrap_err().to_string();
        assert!(msg(MannParams {
            length_scale: 0.0,
            ..small()
        })
        .contains("length_scale"));
        assert!(msg(MannParams {
            alpha_epsilon: -1.0,
            ..small()
        })
        .contains("alpha_epsilon"));
        assert!(msg(MannParams {
            gamma: -0.1,
            ..small()
        })
        .contains("gamma"));
        assert!(msg(MannParams {
            spacing: [2.0, f64::NAN, 1.0],
            ..small()
        })
        .contains("dy"));
        assert!(msg(MannParams {
            n: [64, 0, 8],
            ..small()
        })
        .contains("ny"));
        assert!(msg(MannParams {
            n: [64, 8, 7],
            ..small()
        })
        .contains("nz = 7"));
        // an odd size is fine on a doubled axis
        MannParams {
            n: [63, 8, 8],
            double: [true, false, false],
            ..small()
        }
        .validate()
        .unwrap();
    }
}
