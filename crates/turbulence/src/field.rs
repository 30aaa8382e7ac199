//! Box storage, per-axis boundaries, trilinear sampling and frozen advection
//! (docs/turbulence.md#sampling-a-box), as hipersim's `TurbulenceField.__call__` and
//! DYNAMIKS' `TurbulenceField` do it.

use super::spectrum::MannSpectrum;
use super::{check_positive, grid_len, TurbulenceError, AXES};
use std::sync::{Arc, OnceLock};

/// What a box axis does outside its grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Boundary {
    /// Periodic with period n·d: the last cell interpolates between points n−1 and 0. Exact
    /// for an axis the box was generated periodic on.
    Repeat,
    /// Folded back and forth between 0 and (n−1)·d (period 2(n−1)·d), for doubled axes,
    /// whose box is not periodic. Needs n ≥ 2.
    Mirror,
}

/// A turbulence box: the velocity fluctuations (u, v, w) at grid points (i·dx, j·dy, k·dz),
/// each component in C order of shape (nx, ny, nz) (z fastest), as `f32`.
#[derive(Debug, Clone)]
pub struct TurbulenceBox {
    n: [usize; 3],
    spacing: [f64; 3],
    bounds: [Boundary; 3],
    data: [Vec<f32>; 3],
    spectrum: Option<MannSpectrum>,
    /// The theoretical σ_u of the box band from `spectrum`, computed at its first use (an
    /// integral of the spectrum, about 0.1 s; an environment asks at every reset).
    band_sigma_u: OnceLock<f64>,
    /// [`TurbulenceBox::mean_and_std`], computed at its first use.
    sample_stats: OnceLock<([f64; 3], [f64; 3])>,
}

/// Boxes are equal when their grids, bounds, values and spectral parameters are (the cached
/// σ_u and sample statistics follow from those).
impl PartialEq for TurbulenceBox {
    fn eq(&self, other: &Self) -> bool {
        self.n == other.n
            && self.spacing == other.spacing
            && self.bounds == other.bounds
            && self.data == other.data
            && self.spectrum == other.spectrum
    }
}

const SPACING_NAMES: [&str; 3] = ["spacing dx", "spacing dy", "spacing dz"];
const COMPONENTS: [char; 3] = ['u', 'v', 'w'];

impl TurbulenceBox {
    /// A box from its three components (each nx·ny·nz values, C order).
    pub fn new(
        n: [usize; 3],
        spacing: [f64; 3],
        bounds: [Boundary; 3],
        uvw: [Vec<f32>; 3],
    ) -> Result<Self, TurbulenceError> {
        let expected = grid_len(n)?;
        for (a, &d) in spacing.iter().enumerate() {
            check_positive(SPACING_NAMES[a], d)?;
        }
        for (c, v) in uvw.iter().enumerate() {
            if v.len() != expected {
                return Err(TurbulenceError::LengthMismatch {
                    component: COMPONENTS[c],
                    len: v.len(),
                    n,
                    expected,
                });
            }
        }
        check_bounds(n, bounds)?;
        Ok(TurbulenceBox {
            n,
            spacing,
            bounds,
            data: uvw,
            spectrum: None,
            band_sigma_u: OnceLock::new(),
            sample_stats: OnceLock::new(),
        })
    }

    /// Grid points (nx, ny, nz).
    pub fn n(&self) -> [usize; 3] {
        self.n
    }

    /// Grid spacing (dx, dy, dz) in m.
    pub fn spacing(&self) -> [f64; 3] {
        self.spacing
    }

    /// Box extent n·d per axis (m): the Repeat period.
    pub fn extent(&self) -> [f64; 3] {
        [0, 1, 2].map(|a| self.n[a] as f64 * self.spacing[a])
    }

    /// Per-axis bounds.
    pub fn bounds(&self) -> [Boundary; 3] {
        self.bounds
    }

    /// Changes the bounds (Mirror needs at least 2 points on its axis).
    pub fn set_bounds(&mut self, bounds: [Boundary; 3]) -> Result<(), TurbulenceError> {
        check_bounds(self.n, bounds)?;
        self.bounds = bounds;
        Ok(())
    }

    /// Component `c` (0 = u, 1 = v, 2 = w), C order.
    pub fn component(&self, c: usize) -> &[f32] {
        &self.data[c]
    }

    /// The Mann parameters the box follows (for theoretical TI and scaling), if known.
    pub fn spectrum(&self) -> Option<&MannSpectrum> {
        self.spectrum.as_ref()
    }

    /// Attaches (or removes) the Mann parameters, e.g. after reading a HAWC2 box.
    pub fn set_spectrum(&mut self, spectrum: Option<MannSpectrum>) {
        self.spectrum = spectrum;
        self.band_sigma_u = OnceLock::new();
    }

    /// Sample mean and standard deviation of each component (over all grid points), computed
    /// at the first call (a pass over the whole box; an environment scaling a file box asks at
    /// every reset).
    pub fn mean_and_std(&self) -> ([f64; 3], [f64; 3]) {
        *self
            .sample_stats
            .get_or_init(|| self.compute_mean_and_std())
    }

    fn compute_mean_and_std(&self) -> ([f64; 3], [f64; 3]) {
        let mut mean = [0.0; 3];
        let mut std = [0.0; 3];
        for c in 0..3 {
            let d = &self.data[c];
            let m = d.iter().map(|&v| v as f64).sum::<f64>() / d.len() as f64;
            let var = d.iter().map(|&v| (v as f64 - m).powi(2)).sum::<f64>() / d.len() as f64;
            mean[c] = m;
            std[c] = var.sqrt();
        }
        (mean, std)
    }

    /// Velocity fluctuation (u, v, w) at box coordinates (x, y, z) in m: trilinear in the order
    /// x, y, z between the 8 grid points around the point after each axis' boundary is
    /// applied, exactly as hipersim (the x differences of corner pairs are taken in `f32`,
    /// everything else in `f64`). Allocation-free; a non-finite coordinate gives NaN.
    #[inline]
    pub fn sample(&self, x: f64, y: f64, z: f64) -> [f64; 3] {
        let (i0, i1, fx) = axis_cell(x / self.spacing[0], self.n[0], self.bounds[0]);
        let (j0, j1, fy) = axis_cell(y / self.spacing[1], self.n[1], self.bounds[1]);
        let (k0, k1, fz) = axis_cell(z / self.spacing[2], self.n[2], self.bounds[2]);
        let (ny, nz) = (self.n[1], self.n[2]);
        let at = |i: usize, j: usize, k: usize| (i * ny + j) * nz + k;
        let (a00, a01, a10, a11) = (
            at(i0, j0, k0),
            at(i0, j0, k1),
            at(i0, j1, k0),
            at(i0, j1, k1),
        );
        let (b00, b01, b10, b11) = (
            at(i1, j0, k0),
            at(i1, j0, k1),
            at(i1, j1, k0),
            at(i1, j1, k1),
        );
        let mut out = [0.0; 3];
        for (o, d) in out.iter_mut().zip(&self.data) {
            let lerp_x = |a: usize, b: usize| d[a] as f64 + (d[b] - d[a]) as f64 * fx;
            let v00 = lerp_x(a00, b00);
            let v01 = lerp_x(a01, b01);
            let v10 = lerp_x(a10, b10);
            let v11 = lerp_x(a11, b11);
            let v0 = v00 + (v10 - v00) * fy;
            let v1 = v01 + (v11 - v01) * fy;
            *o = v0 + (v1 - v0) * fz;
        }
        out
    }

    /// Multiplies every value by `factor` (rounded back to `f32`), and αε by factor².
    pub fn scale(&mut self, factor: f64) {
        for d in self.data.iter_mut() {
            for v in d.iter_mut() {
                *v = (*v as f64 * factor) as f32;
            }
        }
        if let Some(s) = self.spectrum.as_mut() {
            s.alpha_epsilon *= factor * factor;
        }
        self.band_sigma_u = OnceLock::new();
        self.sample_stats = OnceLock::new();
    }

    /// Theoretical TI at mean speed `u` of the box band (lx = nx·dx, shortest wave 2·dx), from
    /// the box's Mann parameters (hipersim's `spectrum_TI(U)`).
    pub fn theoretical_ti(&self, u: f64) -> Result<f64, TurbulenceError> {
        let s = self.spectrum.ok_or(TurbulenceError::NoSpectrum {
            what: "the theoretical TI",
        })?;
        // TI_th(U) = σ_u,th/U: the band's σ is the TI at 1 m/s.
        let sigma = match self.band_sigma_u.get() {
            Some(&sigma) => sigma,
            None => {
                let sigma = s.theoretical_ti(1.0, self.extent()[0], self.spacing[0])?;
                *self.band_sigma_u.get_or_init(|| sigma)
            }
        };
        check_positive("mean wind speed", u)?;
        Ok(sigma / u)
    }

    /// Scales the box linearly so that its theoretical TI at `u` is `ti` (hipersim's
    /// `scale_TI(TI, U)`): factor = ti/TI_th, values ← f32(values·factor), αε ← αε·factor².
    /// The sample TI of the result scatters around `ti` (a few low-k1 modes carry much of the
    /// u variance). Returns the factor.
    pub fn scale_to_ti(&mut self, ti: f64, u: f64) -> Result<f64, TurbulenceError> {
        check_positive("target TI", ti)?;
        let factor = ti / self.theoretical_ti(u)?;
        self.scale(factor);
        Ok(factor)
    }
}

fn check_bounds(n: [usize; 3], bounds: [Boundary; 3]) -> Result<(), TurbulenceError> {
    for a in 0..3 {
        if bounds[a] == Boundary::Mirror && n[a] < 2 {
            return Err(TurbulenceError::MirrorTooShort {
                axis: AXES[a],
                n: n[a],
            });
        }
    }
    Ok(())
}

/// Lower and upper grid index and the fraction toward the upper one, for a coordinate `xi`
/// in grid units on an axis of `n` points (hipersim's `modf`).
#[inline]
fn axis_cell(xi: f64, n: usize, bound: Boundary) -> (usize, usize, f64) {
    let nf = n as f64;
    match bound {
        Boundary::Repeat => {
            let mut xf = xi.rem_euclid(nf);
            if xf == nf {
                xf = 0.0; // a tiny negative coordinate rounds up to n
            }
            let x0 = xf.floor();
            let i0 = (x0 as usize).min(n - 1);
            let i1 = if i0 + 1 == n { 0 } else { i0 + 1 };
            (i0, i1, xf - x0)
        }
        Boundary::Mirror => {
            // fold into [0, n−1] with the triangle wave of period 2(n−1)
            let n1 = nf - 1.0;
            let xf = n1 - (xi.rem_euclid(2.0 * n1) - n1).abs();
            let (mut x0, mut x1) = (xf.floor(), xf.ceil());
            // on a descending leg the "lower" corner is the one the point moves away from
            if n1 - (xi.floor().rem_euclid(2.0 * n1) - n1).abs() > xf {
                std::mem::swap(&mut x0, &mut x1);
            }
            let last = n - 1;
            (
                (x0 as usize).min(last),
                (x1 as usize).min(last),
                (xf - x0).abs(),
            )
        }
    }
}

/// A box advected through the internal frame at a constant transport speed (frozen
/// turbulence, DYNAMIKS' `TurbulenceField.__call__`): u'(x, y, z, t) = B(x − o_x − U_T·t,
/// y − o_y, z − o_z), with B the box interpolant ([`TurbulenceBox::sample`]). A fixed point
/// sees box planes of decreasing x as time goes on. Cheap to clone (the box is shared).
#[derive(Debug, Clone)]
pub struct FrozenField {
    boxed: Arc<TurbulenceBox>,
    transport_speed: f64,
    offset: [f64; 3],
    ti: Option<f64>,
    /// Factor on every sampled value (1 unless [`FrozenField::scaled`]).
    scale: f64,
}

impl FrozenField {
    /// `boxed` moving downstream at `transport_speed` (m/s, DYNAMIKS' default is the mean
    /// wind speed), its origin at `offset` (m, internal frame) at t = 0. The theoretical TI at
    /// the transport speed (what DYNAMIKS hands the Ainslie model for a Mann box) is computed
    /// here once, from the box as it is now.
    pub fn new(
        boxed: Arc<TurbulenceBox>,
        transport_speed: f64,
        offset: [f64; 3],
    ) -> Result<Self, TurbulenceError> {
        check_positive("transport speed", transport_speed)?;
        for (a, &o) in offset.iter().enumerate() {
            if !o.is_finite() {
                return Err(TurbulenceError::NotFinite {
                    name: ["offset x", "offset y", "offset z"][a],
                    value: o,
                });
            }
        }
        let ti = match boxed.spectrum() {
            Some(_) => Some(boxed.theoretical_ti(transport_speed)?),
            None => None,
        };
        Ok(FrozenField {
            boxed,
            transport_speed,
            offset,
            ti,
            scale: 1.0,
        })
    }

    /// This field with every sampled value multiplied by `factor` (> 0), and its TI with it:
    /// one shared box (say of αε = 1) serves episodes at different mean speeds, each scaled to
    /// its target TI, without a copy of the box. A factor of 1 changes nothing, bit for bit.
    pub fn scaled(mut self, factor: f64) -> Result<Self, TurbulenceError> {
        check_positive("scale factor", factor)?;
        self.scale *= factor;
        self.ti = self.ti.map(|t| t * factor);
        Ok(self)
    }

    /// Velocity fluctuation at internal-frame point (x, y, z) and time t (s). Allocation-free.
    #[inline]
    pub fn velocity(&self, x: f64, y: f64, z: f64, t: f64) -> [f64; 3] {
        self.boxed
            .sample(
                x - self.offset[0] - self.transport_speed * t,
                y - self.offset[1],
                z - self.offset[2],
            )
            .map(|v| v * self.scale)
    }

    /// This field reporting turbulence intensity `ti` (in [0, 1)) to the Ainslie model, e.g. for
    /// a box without Mann parameters scaled to a target by its sample σ_u.
    pub fn with_turbulence_intensity(mut self, ti: f64) -> Result<Self, TurbulenceError> {
        super::check_non_negative("TI", ti)?;
        self.ti = Some(ti);
        Ok(self)
    }

    /// The factor on every sampled value ([`FrozenField::scaled`]).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The theoretical TI of the box at the transport speed (`None` without Mann parameters).
    pub fn turbulence_intensity(&self) -> Option<f64> {
        self.ti
    }

    /// Transport speed U_T (m/s).
    pub fn transport_speed(&self) -> f64 {
        self.transport_speed
    }

    /// Box origin at t = 0 in the internal frame (m).
    pub fn offset(&self) -> [f64; 3] {
        self.offset
    }

    /// The advected box.
    pub fn boxed(&self) -> &Arc<TurbulenceBox> {
        &self.boxed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// u = i + 10 j + 100 k, v = 2u, w = −u: a trilinear function of the indices.
    fn ramp(n: [usize; 3], bounds: [Boundary; 3]) -> TurbulenceBox {
        let mut u = Vec::new();
        for i in 0..n[0] {
            for j in 0..n[1] {
                for k in 0..n[2] {
                    u.push((i + 10 * j + 100 * k) as f32);
                }
            }
        }
        let v = u.iter().map(|x| 2.0 * x).collect();
        let w = u.iter().map(|x| -x).collect();
        TurbulenceBox::new(n, [2.0, 3.0, 5.0], bounds, [u, v, w]).unwrap()
    }

    #[test]
    fn interpolation_is_exact_for_trilinear_data_inside() {
        let b = ramp([4, 3, 5], [Boundary::Repeat; 3]);
        for &(x, y, z) in &[
            (0.0, 0.0, 0.0),
            (3.1, 2.0, 7.5),
            (5.9, 5.99, 19.9),
            (1.0, 4.5, 0.2),
        ] {
            let want = x / 2.0 + 10.0 * y / 3.0 + 100.0 * z / 5.0;
            let s = b.sample(x, y, z);
            assert!((s[0] - want).abs() < 1e-9, "{x} {y} {z}: {s:?} vs {want}");
            assert!((s[1] - 2.0 * want).abs() < 1e-9);
            assert!((s[2] + want).abs() < 1e-9);
        }
    }

    #[test]
    fn repeat_wraps_the_last_cell_to_the_first_point() {
        let b = ramp([4, 3, 5], [Boundary::Repeat; 3]);
        // halfway between i = 3 (x = 6 m) and i = 0 (x = 8 m ≡ 0)
        assert!((b.sample(7.0, 0.0, 0.0)[0] - 1.5).abs() < 1e-12);
        assert_eq!(b.sample(-8.0, 0.0, 0.0), b.sample(0.0, 0.0, 0.0));
        let p = b.sample(2.5 - 80.0, 4.0 + 9.0 * 7.0, 3.0 - 25.0);
        let q = b.sample(2.5, 4.0, 3.0);
        for c in 0..3 {
            assert!((p[c] - q[c]).abs() < 1e-9);
        }
        // a tiny negative coordinate that rounds to n maps to 0
        assert_eq!(b.sample(-1e-300, 0.0, 0.0)[0], 0.0);
    }

    #[test]
    fn mirror_folds_at_both_ends() {
        let b = ramp([4, 3, 5], [Boundary::Mirror; 3]);
        // x = −1 m reflects to +1 m; x = 7 m (beyond the last point at 6 m) reflects to 5 m
        assert!((b.sample(-1.0, 0.0, 0.0)[0] - 0.5).abs() < 1e-12);
        assert!((b.sample(7.0, 0.0, 0.0)[0] - 2.5).abs() < 1e-12);
        // period 2(n−1)d = 12 m
        let p = b.sample(-1.0 + 36.0, 2.0, 3.0);
        let q = b.sample(1.0, 2.0, 3.0);
        assert!((p[0] - q[0]).abs() < 1e-9);
        // at the mirror points the value is the edge value
        assert_eq!(b.sample(6.0, 6.0, 20.0)[0], 3.0 + 20.0 + 400.0);
    }

    #[test]
    fn frozen_field_advects_downstream() {
        let b = Arc::new(ramp([4, 3, 5], [Boundary::Repeat; 3]));
        let f = FrozenField::new(b.clone(), 2.0, [1.0, -3.0, 5.0]).unwrap();
        assert_eq!(f.turbulence_intensity(), None);
        // at t the point x sees the box at x − o_x − U_T t
        assert_eq!(f.velocity(4.0, 0.0, 5.0, 0.5), b.sample(2.0, 3.0, 0.0));
        assert_eq!(f.velocity(1.0, -3.0, 5.0, 0.0), b.sample(0.0, 0.0, 0.0));
        assert!(FrozenField::new(b.clone(), 0.0, [0.0; 3])
            .unwrap_err()
            .to_string()
            .contains("transport"));
        assert!(FrozenField::new(b, 1.0, [0.0, f64::NAN, 0.0])
            .unwrap_err()
            .to_string()
            .contains("offset y"));
    }

    #[test]
    fn the_cached_ti_and_statistics_follow_scaling_and_the_spectrum() {
        let mut b = ramp([64, 4, 4], [Boundary::Repeat; 3]);
        let spec = MannSpectrum {
            alpha_epsilon: 1.0,
            length_scale: 33.6,
            gamma: 3.9,
        };
        b.set_spectrum(Some(spec));
        let direct = spec
            .theoretical_ti(6.5, b.extent()[0], b.spacing()[0])
            .unwrap();
        assert_eq!(b.theoretical_ti(6.5).unwrap(), direct);
        assert_eq!(b.theoretical_ti(6.5).unwrap(), direct, "cached");
        let copy = b.clone();
        let sd = b.mean_and_std().1;
        assert_eq!(b.mean_and_std(), b.compute_mean_and_std(), "cached");
        b.scale(2.0);
        assert!((b.theoretical_ti(6.5).unwrap() / direct - 2.0).abs() < 1e-12);
        for (after, before) in b.mean_and_std().1.iter().zip(sd) {
            assert!((after / before - 2.0).abs() < 1e-12, "{after} vs {before}");
        }
        assert_ne!(b, copy);
        b.set_spectrum(None);
        assert!(b.theoretical_ti(6.5).is_err());
        assert!(copy.theoretical_ti(0.0).is_err());
    }

    #[test]
    fn construction_checks_sizes_and_bounds() {
        let e = TurbulenceBox::new(
            [2, 2, 2],
            [1.0; 3],
            [Boundary::Repeat; 3],
            [vec![0.0; 8], vec![0.0; 7], vec![0.0; 8]],
        )
        .unwrap_err();
        assert!(e.to_string().contains("component v has 7 values"), "{e}");
        let e = TurbulenceBox::new(
            [2, 1, 2],
            [1.0; 3],
            [Boundary::Mirror; 3],
            [vec![0.0; 4], vec![0.0; 4], vec![0.0; 4]],
        )
        .unwrap_err();
        assert!(e.to_string().contains("axis y need at least 2"), "{e}");
        let e = TurbulenceBox::new(
            [2, 2, 2],
            [1.0, 0.0, 1.0],
            [Boundary::Repeat; 3],
            [vec![0.0; 8], vec![0.0; 8], vec![0.0; 8]],
        )
        .unwrap_err();
        assert!(e.to_string().contains("dy"), "{e}");
        let mut b = ramp([2, 2, 2], [Boundary::Repeat; 3]);
        assert!(b
            .theoretical_ti(8.0)
            .unwrap_err()
            .to_string()
            .contains("Mann"));
        assert!(b
            .scale_to_ti(0.0, 8.0)
            .unwrap_err()
            .to_string()
            .contains("TI"));
    }
}
