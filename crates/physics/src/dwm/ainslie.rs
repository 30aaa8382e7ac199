//! The Ainslie eddy-viscosity wake deficit as jDWM 0.8 computes it
//! (docs/physics.md#dwm-ainslie-deficit).
//!
//! A profile is the normalised axial velocity U(r) and radial velocity V(r) on the fixed radial
//! grid r = 0…3 R (51 nodes), marched downstream lazily: only when it is queried at a travel
//! distance beyond the one reached so far (docs/physics.md#lazy-marching). All lengths are in
//! rotor radii and all velocities are normalised by the profile's `u_scale`.

/// Number of radial nodes (docs/physics.md#dwm-configuration: n_r = 51).
pub const NR: usize = 51;
/// Outer edge of the radial grid in rotor radii (docs/physics.md#dwm-configuration: r_max = 3 R).
pub const R_MAX: f64 = 3.0;
/// Radial spacing in rotor radii (0.06 R).
pub const DR: f64 = R_MAX / (NR as f64 - 1.0);
/// Marching step in rotor radii (docs/physics.md#dwm-configuration: dx = 0.1 R).
pub const DX: f64 = 0.1;
/// Madsen eddy-viscosity constant for the ambient-turbulence term
/// (docs/physics.md#madsen-eddy-viscosity).
pub(crate) const K1: f64 = 0.07;
/// Madsen eddy-viscosity constant for the wake-shear term (docs/physics.md#madsen-eddy-viscosity).
pub(crate) const K2: f64 = 0.008;
/// Induction clip of the Madsen boundary condition
/// (docs/physics.md#profile-creation-madsen-boundary-condition).
const A_CLIP: f64 = 0.47;

/// Node radii r_i (R), as numpy's `linspace(0, 3, 51)`.
pub(crate) const RADII: [f64; NR] = {
    let mut r = [0.0; NR];
    let mut i = 0;
    while i < NR {
        r[i] = if i == NR - 1 { R_MAX } else { i as f64 * DR };
        i += 1;
    }
    r
};
/// 1/r_i (0 on the axis, where it is never used).
pub(crate) const INV_R: [f64; NR] = {
    let mut v = [0.0; NR];
    let mut i = 1;
    while i < NR {
        v[i] = 1.0 / RADII[i];
        i += 1;
    }
    v
};
/// 1/(2 r_i dr) for the 1/r ∂U/∂r term (0 on the axis).
pub(crate) const INV_2R_DR: [f64; NR] = {
    let mut v = [0.0; NR];
    let mut i = 1;
    while i < NR {
        v[i] = 1.0 / (2.0 * RADII[i] * DR);
        i += 1;
    }
    v
};
/// Annulus areas r_k² − r_{k−1}² (π cancels in the wake-width ratio).
pub(crate) const ANNULUS: [f64; NR] = {
    let mut v = [0.0; NR];
    let mut i = 1;
    while i < NR {
        v[i] = RADII[i] * RADII[i] - RADII[i - 1] * RADII[i - 1];
        i += 1;
    }
    v
};

/// Radius (R) of node `i` of the radial grid, as numpy's `linspace(0, 3, 51)`.
#[inline]
pub fn node_radius(i: usize) -> f64 {
    RADII[i]
}

/// One particle's wake profile: U(r), V(r) at the distance `x` (R) reached so far.
#[derive(Debug, Clone)]
pub struct AinslieProfile {
    /// Normalised axial velocity on the radial grid.
    pub u: [f64; NR],
    /// Normalised radial velocity on the radial grid.
    pub v: [f64; NR],
    /// Travel distance reached so far (R).
    pub x: f64,
    /// Ambient turbulence intensity seen by the eddy viscosity.
    pub ti: f64,
    /// min_r U(r) of the current profile (kept up to date; the Hill vortex needs it).
    pub min_u: f64,
    /// True while the profile carries no deficit at all (U ≡ 1, V ≡ 0): it then never changes
    /// and marching it can be skipped (turbines below cut-in shed no wake,
    /// docs/physics.md#power-thrust-and-the-yaw-model).
    pub trivial: bool,
}

impl AinslieProfile {
    /// A profile with no deficit.
    pub fn none() -> Self {
        Self {
            u: [1.0; NR],
            v: [0.0; NR],
            x: 0.0,
            ti: 0.0,
            min_u: 1.0,
            trivial: true,
        }
    }

    /// The Madsen boundary condition (docs/physics.md#profile-creation-madsen-boundary-condition)
    /// from the radial induction `a` on the radial grid, at distance 0.
    pub fn madsen(a: &[f64; NR], ti: f64) -> Self {
        let mut a_c = [0.0; NR];
        for i in 0..NR {
            a_c[i] = a[i].clamp(-A_CLIP, A_CLIP);
        }
        if a_c.iter().all(|&v| v == 0.0) {
            let mut p = Self::none();
            p.ti = ti;
            return p;
        }
        // a_ave = 2 ∫₀¹ a x dx: a interpolated linearly onto linspace(0, 1, 100), trapezoid rule.
        let m = 100;
        let step = 1.0 / (m as f64 - 1.0);
        let mut integral = 0.0;
        let mut prev = 0.0;
        for k in 0..m {
            let x = if k == m - 1 { 1.0 } else { k as f64 * step };
            let f = interp_grid(&a_c, x) * x;
            if k > 0 {
                integral += 0.5 * (f + prev) * step;
            }
            prev = f;
        }
        let a_ave = 2.0 * integral;
        let f_w = 1.0 - 0.45 * a_ave * a_ave;
        // Expanded radii r_out and the velocities 1 − 2a there.
        let mut r_out = [0.0; NR];
        for i in 0..NR - 1 {
            let (ri, rn) = (node_radius(i), node_radius(i + 1));
            r_out[i + 1] = ((1.0 - a_c[i]) / (1.0 - 2.0 * a_c[i]) * (rn * rn - ri * ri)
                + r_out[i] * r_out[i])
                .sqrt();
        }
        let mut u_out = [0.0; NR];
        for i in 0..NR {
            r_out[i] *= f_w;
            u_out[i] = 1.0 - 2.0 * a_c[i];
        }
        let mut u = [0.0; NR];
        for (i, ui) in u.iter_mut().enumerate() {
            *ui = crate::turbine::interp(&r_out, &u_out, node_radius(i));
        }
        let min_u = u.iter().cloned().fold(f64::INFINITY, f64::min);
        Self {
            u,
            v: [0.0; NR],
            x: 0.0,
            ti,
            min_u,
            trivial: false,
        }
    }

    /// Evolve lazily to travel distance `xq` (R): full steps of 0.1 R while x + 0.1 < xq, then
    /// one partial step onto xq (docs/physics.md#lazy-marching). Never marches backwards.
    pub fn evolve_to(&mut self, xq: f64) {
        if self.trivial {
            if xq > self.x {
                self.x = xq;
            }
            return;
        }
        while self.x + DX < xq {
            self.step(DX);
        }
        if xq > self.x + 1e-6 {
            self.step(xq - self.x);
        }
    }

    /// One implicit march of size `dx` (R) (docs/physics.md#lazy-marching).
    fn step(&mut self, dx: f64) {
        let x_new = self.x + dx;
        let nu = eddy_viscosity(x_new, &self.u, self.min_u, self.ti);
        let c = nu / (DR * DR);
        let inv_dx = 1.0 / dx;
        let half_inv_dr = 0.5 / DR;
        // Tridiagonal system A·U_new = B, built row by row inside the Thomas forward sweep
        // (the system is diagonally dominant, so no pivoting is needed):
        //   axis   A00 = U0/dx + 2ν/dr², A01 = −2ν/dr², B0 = U0²/dx
        //   inner  A_{i,i∓1} = ∓V_i/(2dr) ± ν/(2 r_i dr) − ν/dr², A_ii = U_i/dx + 2ν/dr²,
        //          B_i = U_i²/dx
        //   edge   U_{N−1} held.
        let mut cp = [0.0; NR];
        let mut dp = [0.0; NR];
        let d0 = self.u[0] * inv_dx + 2.0 * c;
        let inv = 1.0 / d0;
        cp[0] = -2.0 * c * inv;
        dp[0] = self.u[0] * self.u[0] * inv_dx * inv;
        for i in 1..NR - 1 {
            let (ui, vi) = (self.u[i], self.v[i]);
            let nr = nu * INV_2R_DR[i];
            let lo = -vi * half_inv_dr + nr - c;
            let di = ui * inv_dx + 2.0 * c;
            let up = vi * half_inv_dr - nr - c;
            let inv = 1.0 / (di - lo * cp[i - 1]);
            cp[i] = up * inv;
            dp[i] = (ui * ui * inv_dx - lo * dp[i - 1]) * inv;
        }
        let mut u_new = [0.0; NR];
        u_new[NR - 1] = self.u[NR - 1];
        for i in (0..NR - 1).rev() {
            u_new[i] = dp[i] - cp[i] * u_new[i + 1];
        }
        // Radial velocity from continuity, cumulative trapezoid of g = r ∂U/∂x.
        let mut v_new = [0.0; NR];
        let mut g_prev = 0.0; // g_0 = r_0 (…) = 0
        let mut cum = 0.0;
        let mut min_u = u_new[0];
        for j in 1..NR {
            let g = RADII[j] * (u_new[j] - self.u[j]) * inv_dx;
            cum += g + g_prev;
            v_new[j] = -(DR / 2.0) * cum * INV_R[j];
            g_prev = g;
            min_u = min_u.min(u_new[j]);
        }
        self.u = u_new;
        self.v = v_new;
        self.min_u = min_u;
        self.x = x_new;
    }

    /// Normalised deficit at radial distance `rho` (R) from the wake centre:
    /// (1 − U(ρ), V(ρ)), linear in ρ and held beyond 3 R
    /// (docs/physics.md#deficit-vector-and-yaw-projection).
    #[inline]
    pub fn deficit_at(&self, rho: f64) -> (f64, f64) {
        if self.trivial {
            return (0.0, 0.0);
        }
        let s = rho / DR;
        if s >= (NR - 1) as f64 {
            return (1.0 - self.u[NR - 1], self.v[NR - 1]);
        }
        let i = s as usize;
        let t = s - i as f64;
        let du = (1.0 - self.u[i]) + t * (self.u[i] - self.u[i + 1]);
        let v = self.v[i] + t * (self.v[i + 1] - self.v[i]);
        (du, v)
    }
}

/// numpy's `gradient(U, dr)` of a profile's normalised U (second-order central differences
/// inside, one-sided at the ends), or zeros for a profile that has not been marched yet
/// (DYNAMIKS' `dUdr` starts at zero and is updated by each march).
pub(crate) fn profile_gradient(p: &AinslieProfile) -> [f64; NR] {
    let mut g = [0.0; NR];
    if p.trivial || p.x == 0.0 {
        return g;
    }
    let u = &p.u;
    g[0] = (u[1] - u[0]) / DR;
    for i in 1..NR - 1 {
        g[i] = (u[i + 1] - u[i - 1]) / (2.0 * DR);
    }
    g[NR - 1] = (u[NR - 1] - u[NR - 2]) / DR;
    g
}

/// r_i² of the radial grid.
const RADII_SQ: [f64; NR] = {
    let mut v = [0.0; NR];
    let mut i = 0;
    while i < NR {
        v[i] = RADII[i] * RADII[i];
        i += 1;
    }
    v
};

/// numpy's `interp(rho2, r**2, f)`: linear in r², ends held.
#[inline]
pub(crate) fn interp_r2(f: &[f64; NR], rho2: f64) -> f64 {
    if rho2 >= RADII_SQ[NR - 1] {
        return f[NR - 1];
    }
    if rho2 <= 0.0 {
        return f[0];
    }
    let j = RADII_SQ.partition_point(|&v| v <= rho2) - 1;
    if RADII_SQ[j] == rho2 {
        return f[j];
    }
    let slope = (f[j + 1] - f[j]) / (RADII_SQ[j + 1] - RADII_SQ[j]);
    slope * (rho2 - RADII_SQ[j]) + f[j]
}

/// Madsen eddy viscosity (docs/physics.md#madsen-eddy-viscosity), x in rotor radii, scalar in r:
/// ν = F2(x)·k2·W(U)·(1 − min U) + F1(x)·k1·TI.
fn eddy_viscosity(x: f64, u: &[f64; NR], min_u: f64, ti: f64) -> f64 {
    let (f1, f2) = madsen_filters(x);
    f2 * K2 * wake_width(u) * (1.0 - min_u) + f1 * K1 * ti
}

/// Madsen's filter functions F1 (ambient term) and F2 (shear term), x in R
/// (docs/physics.md#madsen-eddy-viscosity).
#[inline]
pub(crate) fn madsen_filters(x: f64) -> (f64, f64) {
    let f1 = if x < 4.0 { x / 4.0 } else { 1.0 };
    let f2 = if x < 4.0 {
        0.0625
    } else if x < 12.0 {
        0.025 * x - 0.0375
    } else if x < 20.0 {
        0.00105 * (x - 12.0).powi(3) + 0.025 * x - 0.0375
    } else {
        1.0
    };
    (f1, f2)
}

/// Wake width W (R): the largest annulus mid-radius whose cumulative share of the total
/// deficit is below 95 % (docs/physics.md#madsen-eddy-viscosity); 0 when there is no deficit.
fn wake_width(u: &[f64; NR]) -> f64 {
    // Annulus k spans [r_{k-1}, r_k]; its deficit uses U at the outer node. π cancels.
    let mut deficits = [0.0; NR];
    let mut total = 0.0;
    for k in 1..NR {
        let d = (1.0 - u[k]) * ANNULUS[k];
        deficits[k] = d;
        total += d;
    }
    if total == 0.0 {
        return 0.0;
    }
    let mut cum = 0.0;
    let mut width = 0.0;
    let limit = 0.95 * total; // cum/total < 0.95 without a division per annulus
    for (k, d) in deficits.iter().enumerate().skip(1) {
        cum += d;
        if cum < limit {
            // r_mid,k = r_{k−1} + dr/2 grows with k, so the last qualifying one is the largest.
            width = RADII[k - 1] + DR / 2.0;
        }
    }
    width
}

/// Linear interpolation of a grid array at radius `x` (R), ends held.
#[inline]
fn interp_grid(a: &[f64; NR], x: f64) -> f64 {
    let s = x / DR;
    if s <= 0.0 {
        return a[0];
    }
    if s >= (NR - 1) as f64 {
        return a[NR - 1];
    }
    let i = s as usize;
    let t = s - i as f64;
    a[i] + t * (a[i + 1] - a[i])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dwm::induction::InductionProfile;

    fn profile_at_ct(ct: f64) -> AinslieProfile {
        let ind = InductionProfile::v80_default();
        let a = ind.radial(crate::ct2a_madsen(ct));
        AinslieProfile::madsen(&a, 0.0)
    }

    #[test]
    fn boundary_condition_matches_c5() {
        // docs/physics.md#c5-ainslie-deficit: min U0 = 0.354650 at r ≈ 0.36 R, U0(0) = 1.
        let p = profile_at_ct(0.8045);
        assert!((p.min_u - 0.354650).abs() < 2e-6, "{}", p.min_u);
        assert!((p.u[0] - 1.0).abs() < 1e-12);
        let imin = (0..NR).min_by(|&a, &b| p.u[a].total_cmp(&p.u[b])).unwrap();
        assert!((node_radius(imin) - 0.36).abs() < 1e-9);
    }

    #[test]
    fn centreline_deficit_matches_c5() {
        // docs/physics.md#c5-ainslie-deficit: uniform dx = 0.1 R, TI 0, on-axis 1 − U at 1, 2,
        // 4, 7 D.
        let mut p = profile_at_ct(0.8045);
        for (xd, expect) in [
            (1.0, 0.09429),
            (2.0, 0.17901),
            (4.0, 0.38410),
            (7.0, 0.55521),
        ] {
            p.evolve_to(2.0 * xd);
            let got = 1.0 - p.u[0];
            assert!((got - expect).abs() < 5e-5, "x/D {xd}: {got} vs {expect}");
        }
    }

    #[test]
    fn deficits_stay_in_unit_interval_while_marching() {
        let mut p = profile_at_ct(0.8045);
        for k in 1..200 {
            p.evolve_to(k as f64 * 0.37);
            for &u in &p.u {
                assert!((0.0..=1.0 + 1e-12).contains(&u), "U = {u} at x = {}", p.x);
            }
        }
    }

    #[test]
    fn gradient_and_r2_interpolation() {
        let mut p = AinslieProfile::none();
        p.trivial = false;
        for (u, r) in p.u.iter_mut().zip(RADII) {
            *u = 0.5 + 0.1 * r * r;
        }
        // Not yet marched: zero (DYNAMIKS' dUdr starts at 0).
        assert_eq!(profile_gradient(&p), [0.0; NR]);
        p.x = 0.1;
        let g = profile_gradient(&p);
        // Central differences of a parabola are exact inside: 0.2 r.
        for i in 1..NR - 1 {
            assert!((g[i] - 0.2 * RADII[i]).abs() < 1e-12, "{i}: {}", g[i]);
        }
        assert!((g[0] - 0.1 * DR).abs() < 1e-12);
        // Linear in r²: halfway in r² between nodes 2 and 3.
        let rho2 = 0.5 * (RADII_SQ[2] + RADII_SQ[3]);
        assert!((interp_r2(&g, rho2) - 0.5 * (g[2] + g[3])).abs() < 1e-15);
        assert_eq!(interp_r2(&g, RADII_SQ[7]), g[7]);
        assert_eq!(interp_r2(&g, 100.0), g[NR - 1]);
        assert_eq!(interp_r2(&g, 0.0), g[0]);
    }
}
