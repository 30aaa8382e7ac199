//! Radial axial-induction profile a(r) behind a rotor, DYNAMIKS' `InductionMatch`
//! (docs/physics.md#radial-induction-profile): tip and root losses shape the profile, scaled so
//! that its area mean equals the rotor-average induction from CT.

use super::ainslie::{node_radius, NR};

/// Shape of the radial induction profile on the Ainslie grid, normalised so that
/// a(r) = a_mean · shape(r).
#[derive(Debug, Clone)]
pub struct InductionProfile {
    shape: [f64; NR],
}

/// Blade count (docs/physics.md#radial-induction-profile: B = 3).
const BLADES: f64 = 3.0;
/// Tip-speed ratio hard-coded in DYNAMIKS (docs/physics.md#radial-induction-profile: λ = 7).
const TSR: f64 = 7.0;
/// Root-loss width δ (docs/physics.md#radial-induction-profile).
const ROOT_DELTA: f64 = 0.1;
/// Root-loss constant root_a (docs/physics.md#radial-induction-profile).
const ROOT_A: f64 = 1.256;

impl InductionProfile {
    /// The profile DYNAMIKS uses for every PyWake turbine (λ = 7, B = 3, δ = 0.1,
    /// root_a = 1.256).
    pub fn v80_default() -> Self {
        Self::new(BLADES, TSR, ROOT_DELTA, ROOT_A)
    }

    /// A profile for `blades`, tip-speed ratio `tsr`, root width `delta` and root constant
    /// `root_a`.
    pub fn new(blades: f64, tsr: f64, delta: f64, root_a: f64) -> Self {
        let f = |x: f64| loss_factor(x, blades, tsr, delta, root_a);
        // â = a_mean / (2 ∫₀¹ F_tip F_root x dx) (docs/physics.md#radial-induction-profile).
        let integral = loss_integral(&f);
        let mut shape = [0.0; NR];
        for (i, s) in shape.iter_mut().enumerate() {
            let x = node_radius(i);
            *s = if x <= 1.0 {
                f(x) / (2.0 * integral)
            } else {
                0.0
            };
        }
        Self { shape }
    }

    /// a(r) on the Ainslie grid for rotor-average induction `a_mean`.
    pub fn radial(&self, a_mean: f64) -> [f64; NR] {
        self.shape.map(|s| a_mean * s)
    }
}

/// F_tip(x)·F_root(x) at x = r/R (docs/physics.md#radial-induction-profile).
fn loss_factor(x: f64, blades: f64, tsr: f64, delta: f64, root_a: f64) -> f64 {
    let f_tip = std::f64::consts::FRAC_2_PI
        * (-(blades / 2.0) * (1.0 + tsr * tsr).sqrt() * (1.0 - x))
            .exp()
            .min(1.0)
            .acos();
    let root_b = (root_a.exp() - 1.0) / root_a;
    let f_root = 1.0 - (-root_a * (x / delta).powf(root_b)).exp();
    f_tip * f_root
}

/// ∫₀¹ f(x)·x dx for the loss factor f. F_tip behaves like √(1 − x) at the tip, so substitute
/// x = 1 − t² (dx = −2t dt), which makes the integrand smooth, then use Gauss–Legendre.
fn loss_integral(f: &impl Fn(f64) -> f64) -> f64 {
    gauss_legendre(
        |t| {
            let x = 1.0 - t * t;
            f(x) * x * 2.0 * t
        },
        0.0,
        1.0,
        200,
    )
}

/// Composite 5-point Gauss–Legendre quadrature of `f` on [a, b] with `n` panels.
fn gauss_legendre(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    const X: [f64; 5] = [
        0.0,
        -0.538_469_310_105_683,
        0.538_469_310_105_683,
        -0.906_179_845_938_664,
        0.906_179_845_938_664,
    ];
    const W: [f64; 5] = [
        0.568_888_888_888_889,
        0.478_628_670_499_366,
        0.478_628_670_499_366,
        0.236_926_885_056_189,
        0.236_926_885_056_189,
    ];
    let h = (b - a) / n as f64;
    let mut sum = 0.0;
    for k in 0..n {
        let c = a + (k as f64 + 0.5) * h;
        for j in 0..5 {
            sum += W[j] * f(c + 0.5 * h * X[j]);
        }
    }
    sum * 0.5 * h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integral_and_scaling_match_spec() {
        // docs/physics.md#radial-induction-profile: ∫₀¹ F_tip F_root x dx = 0.4364591 for
        // λ = 7, B = 3; docs/physics.md#profile-creation-madsen-boundary-condition:
        // â = 0.322838 at a_mean = 0.281811.
        let integral = loss_integral(&|x| loss_factor(x, BLADES, TSR, ROOT_DELTA, ROOT_A));
        assert!((integral - 0.4364591).abs() < 1e-7, "{integral}");
        let a_hat = 0.281811 / (2.0 * integral);
        assert!((a_hat - 0.322838).abs() < 1e-6, "{a_hat}");
        let p = InductionProfile::v80_default();
        let a = p.radial(0.281811);
        assert_eq!(a[0], 0.0); // the root correction makes a(0) = 0
        assert!(a[NR - 1] == 0.0 && a[17] == 0.0); // beyond the rotor (r > R)
    }
}
