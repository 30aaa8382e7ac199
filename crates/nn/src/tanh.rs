//! A vectorisable rational approximation of `tanh` for f32.
//!
//! Profiles of a hand-written PPO with libm's `tanhf` spent 63 % of the update in it
//! (docs/decisions.md#hand-written-mlp-on-matrixmultiply). This is the [13/6] odd/even rational fit
//! used by Eigen (`generic_fast_tanh_float`), clamped to ±7.905 where `tanh` rounds to ±1 in f32.
//! It is a branch-free polynomial + one division, so a loop over a slice compiles to SIMD code.
//! Maximum absolute error against f64 `tanh` is below 1e-6 (tested over [−20, 20]).

/// Clamp bound: for |x| ≥ this, f32 `tanh(x)` is within one ulp of ±1.
const CLAMP: f32 = 7.905_311;

// Numerator (odd) and denominator (even) monomial coefficients, Eigen's fit.
const A1: f32 = 4.893_524_6e-3;
const A3: f32 = 6.372_619_3e-4;
const A5: f32 = 1.485_722_4e-5;
const A7: f32 = 5.122_297e-8;
const A9: f32 = -8.604_672e-11;
const A11: f32 = 2.000_188e-13;
const A13: f32 = -2.760_768_5e-16;
const B0: f32 = 4.893_525e-3;
const B2: f32 = 2.268_434_6e-3;
const B4: f32 = 1.185_347e-4;
const B6: f32 = 1.198_258_4e-6;

/// Fast `tanh` of one value (max abs error < 1e-6). NaN propagates.
#[inline(always)]
pub fn tanh_fast(x: f32) -> f32 {
    // `f32::clamp` keeps NaN as NaN and compiles to branch-free min/max.
    let x = x.clamp(-CLAMP, CLAMP);
    let x2 = x * x;
    let p = x2 * A13 + A11;
    let p = x2 * p + A9;
    let p = x2 * p + A7;
    let p = x2 * p + A5;
    let p = x2 * p + A3;
    let p = x2 * p + A1;
    let p = x * p;
    let q = x2 * B6 + B4;
    let q = x2 * q + B2;
    let q = x2 * q + B0;
    p / q
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_abs_error_below_1e_minus_6_over_range() {
        let mut worst = 0.0f64;
        let n = 2_000_001;
        for k in 0..n {
            let x = -20.0 + 40.0 * (k as f64) / ((n - 1) as f64);
            let approx = tanh_fast(x as f32) as f64;
            let exact = (x as f32 as f64).tanh();
            worst = worst.max((approx - exact).abs());
        }
        assert!(worst <= 1e-6, "max abs error {worst:e}");
        // Extremes and special values.
        assert_eq!(tanh_fast(0.0), 0.0);
        assert_eq!(tanh_fast(f32::INFINITY), tanh_fast(CLAMP));
        assert!((tanh_fast(f32::NEG_INFINITY) + 1.0).abs() < 1e-6);
        assert!(tanh_fast(f32::NAN).is_nan());
    }

    #[test]
    fn odd_symmetric() {
        for k in -4000..=4000 {
            let x = k as f32 * 0.0025;
            assert_eq!(tanh_fast(x), -tanh_fast(-x));
        }
    }
}
