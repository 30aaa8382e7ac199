//! The gamma function Γ(x) for x > 0, needed by the super-Gaussian deficit's normalisation Γ(2/n)
//! (docs/physics.md#steady-state-super-gaussian-deficit).
//!
//! Lanczos approximation with g = 7 and nine coefficients (relative error ≈ 1e-15 for
//! x > 0.5), and Euler's reflection formula Γ(x) = π / (sin(πx) Γ(1 − x)) below 0.5, where
//! the super-Gaussian needs it (2/n ranges over about 0.36–0.83).

use std::f64::consts::PI;

/// Lanczos parameter g.
const LANCZOS_G: f64 = 7.0;

/// Lanczos series coefficients for g = 7, n = 9.
const LANCZOS_COEFFS: [f64; 9] = [
    0.999_999_999_999_809_9,
    676.520_368_121_885_1,
    -1_259.139_216_722_402_8,
    771.323_428_777_653_1,
    -176.615_029_162_140_6,
    12.507_343_278_686_905,
    -0.138_571_095_265_720_12,
    9.984_369_578_019_572e-6,
    1.505_632_735_149_311_6e-7,
];

/// The Lanczos approximation's pieces for x ≥ 0.5: (x − 1, t = x − 1 + g + ½, the series),
/// shared by [`gamma`] and [`ln_gamma`].
fn lanczos(x: f64) -> (f64, f64, f64) {
    let x = x - 1.0;
    let mut a = LANCZOS_COEFFS[0];
    for (i, c) in LANCZOS_COEFFS.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    (x, x + LANCZOS_G + 0.5, a)
}

/// ln Γ(x) for x > 0: the same series in log form, which does not overflow for large x
/// (the Student-t quantiles of `windarena`'s statistics need it at many degrees of freedom).
pub fn ln_gamma(x: f64) -> f64 {
    if x < 0.5 {
        (PI / (PI * x).sin()).ln() - ln_gamma(1.0 - x)
    } else {
        let (x, t, a) = lanczos(x);
        0.5 * (2.0 * PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
    }
}

/// Γ(x) for real x that is not a non-positive integer.
pub fn gamma(x: f64) -> f64 {
    if x < 0.5 {
        PI / ((PI * x).sin() * gamma(1.0 - x))
    } else {
        let (x, t, a) = lanczos(x);
        (2.0 * PI).sqrt() * t.powf(x + 0.5) * (-t).exp() * a
    }
}

#[cfg(test)]
mod tests {
    use super::gamma;

    #[test]
    fn known_values() {
        assert!((gamma(1.0) - 1.0).abs() < 1e-14);
        assert!((gamma(5.0) - 24.0).abs() < 1e-12);
        assert!((gamma(0.5) - std::f64::consts::PI.sqrt()).abs() < 1e-14);
        // Γ(1/3) = 2.678938534707747…
        assert!((gamma(1.0 / 3.0) - 2.678_938_534_707_747_6).abs() < 1e-13);
        // docs/physics.md#c2-steady-state-aligned: Γ(2/n) at n = 2.436639.
        assert!((gamma(2.0 / 2.436_639) - 1.141_651).abs() < 2e-6);
    }
}
