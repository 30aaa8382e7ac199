//! Statistics over seed replicates (issue 6 item 1): mean, standard deviation, the Student-t
//! confidence interval of a mean with an exact t quantile for any number of degrees of freedom
//! (Student's t from `statrs`),
//! a seeded percentile bootstrap, the paired t-test and Holm's correction.
//!
//! Why t and not only the bootstrap: with K = 2 … 5 seeds the percentile bootstrap's interval is
//! too narrow (with K = 2 it is the range of the two values), while the t interval has its
//! nominal coverage for normal data at any K. The t interval is the headline; the bootstrap is
//! reported beside it (`docs/decisions.md`).
//!
//! ```
//! use eval::stats::{mean, t_interval};
//! let x = [1.0, 2.0, 3.0, 4.0, 5.0];
//! let ci = t_interval(&x, 0.95);
//! assert_eq!(mean(&x), 3.0);
//! // 3 ± t(0.975; 4) · s/√5 = 3 ± 2.776445 · 0.707107
//! assert!((ci.lo - 1.036757).abs() < 1e-6 && (ci.hi - 4.963243).abs() < 1e-6);
//! ```

/// Confidence level of every interval windarena reports.
pub const LEVEL: f64 = 0.95;

use statrs::distribution::{ContinuousCDF, StudentsT};

/// Arithmetic mean; NaN for an empty sample.
pub fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    x.iter().sum::<f64>() / x.len() as f64
}

/// Sample standard deviation (ddof 1); NaN for fewer than two values.
pub fn std_dev(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return f64::NAN;
    }
    let m = mean(x);
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

/// A point estimate with a two-sided confidence interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// The sample mean.
    pub mean: f64,
    /// Lower bound (NaN when the sample is too small for an interval).
    pub lo: f64,
    /// Upper bound (NaN when the sample is too small for an interval).
    pub hi: f64,
}

impl Interval {
    /// Half the width (NaN without an interval).
    pub fn half_width(&self) -> f64 {
        0.5 * (self.hi - self.lo)
    }
}

/// Student's t with `df` > 0 degrees of freedom (`statrs`), or `None` for a bad `df`.
fn students_t(df: f64) -> Option<StudentsT> {
    StudentsT::new(0.0, 1.0, df).ok()
}

/// Cumulative distribution function of Student's t with `df` > 0 degrees of freedom (NaN
/// for a NaN argument or a bad `df`).
pub fn t_cdf(t: f64, df: f64) -> f64 {
    match students_t(df) {
        Some(d) if !t.is_nan() => d.cdf(t),
        _ => f64::NAN,
    }
}

/// The quantile t(p; df): the value with `t_cdf(q, df) = p`, for p in (0, 1) (NaN outside),
/// exact for small df (df = 1: 12.706 at p = 0.975). `statrs` agrees with the bisection on
/// the continued-fraction CDF this crate used before to 6e-13 over df 1 … 100.
pub fn t_quantile(p: f64, df: f64) -> f64 {
    match students_t(df) {
        Some(d) if p > 0.0 && p < 1.0 => d.inverse_cdf(p),
        _ => f64::NAN,
    }
}

/// The Student-t confidence interval of the mean at `level` (e.g. 0.95):
/// mean ± t((1+level)/2; n−1) · s/√n. Bounds are NaN for fewer than two values.
pub fn t_interval(x: &[f64], level: f64) -> Interval {
    let m = mean(x);
    let n = x.len();
    if n < 2 {
        return Interval {
            mean: m,
            lo: f64::NAN,
            hi: f64::NAN,
        };
    }
    let half = t_quantile(0.5 * (1.0 + level), (n - 1) as f64) * std_dev(x) / (n as f64).sqrt();
    Interval {
        mean: m,
        lo: m - half,
        hi: m + half,
    }
}

/// Quantile of sorted values by linear interpolation (type 7, as numpy's default).
pub fn sorted_quantile(sorted: &[f64], q: f64) -> f64 {
    let h = q * (sorted.len() - 1) as f64;
    let (i, f) = (h.floor() as usize, h - h.floor());
    if i + 1 >= sorted.len() {
        sorted[sorted.len() - 1]
    } else {
        sorted[i] + f * (sorted[i + 1] - sorted[i])
    }
}

/// The percentile bootstrap interval of the mean: `resamples` resamples with replacement drawn
/// from a stream seeded by `seed` (the same seed gives the same interval), the interval between
/// the (1−level)/2 and (1+level)/2 quantiles of the resampled means. Bounds are NaN for fewer
/// than two values. Too narrow for very small samples (see the module's note).
pub fn bootstrap_interval(x: &[f64], level: f64, resamples: usize, seed: u64) -> Interval {
    let m = mean(x);
    let n = x.len();
    if n < 2 || resamples == 0 {
        return Interval {
            mean: m,
            lo: f64::NAN,
            hi: f64::NAN,
        };
    }
    let mut rng = rl::seed::SplitMix64(seed);
    let mut means: Vec<f64> = (0..resamples)
        .map(|_| (0..n).map(|_| x[rng.below(n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    Interval {
        mean: m,
        lo: sorted_quantile(&means, 0.5 * (1.0 - level)),
        hi: sorted_quantile(&means, 0.5 * (1.0 + level)),
    }
}

/// The result of a t-test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TTest {
    /// The mean of the differences.
    pub mean_diff: f64,
    /// The t statistic.
    pub t: f64,
    /// Degrees of freedom.
    pub df: f64,
    /// Two-sided p-value.
    pub p: f64,
}

/// The paired t-test of H0 "mean(a − b) = 0" on paired samples of equal length (two-sided).
/// With fewer than two pairs p is NaN; with identical differences p is 0 (or 1 if they are 0).
pub fn paired_t_test(a: &[f64], b: &[f64]) -> TTest {
    assert_eq!(a.len(), b.len(), "paired samples of equal length");
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let (m, n) = (mean(&d), d.len());
    if n < 2 {
        return TTest {
            mean_diff: m,
            t: f64::NAN,
            df: f64::NAN,
            p: f64::NAN,
        };
    }
    let se = std_dev(&d) / (n as f64).sqrt();
    let df = (n - 1) as f64;
    if se == 0.0 {
        let (t, p) = if m == 0.0 {
            (0.0, 1.0)
        } else {
            (m.signum() * f64::INFINITY, 0.0)
        };
        return TTest {
            mean_diff: m,
            t,
            df,
            p,
        };
    }
    let t = m / se;
    TTest {
        mean_diff: m,
        t,
        df,
        p: (2.0 * t_cdf(-t.abs(), df)).min(1.0),
    }
}

/// Holm–Bonferroni adjusted p-values (same order as `p`; NaN stays NaN and is not counted).
pub fn holm(p: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..p.len()).filter(|&i| !p[i].is_nan()).collect();
    idx.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let m = idx.len();
    let mut out = vec![f64::NAN; p.len()];
    let mut running = 0.0f64;
    for (rank, &i) in idx.iter().enumerate() {
        running = running.max(((m - rank) as f64 * p[i]).min(1.0));
        out[i] = running;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) {
        assert!((a - b).abs() <= tol, "{a} vs {b}");
    }

    #[test]
    fn mean_and_standard_deviation_of_known_samples() {
        close(mean(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]), 5.0, 1e-15);
        // Σ(x − 5)² = 32, ddof 1: √(32/7).
        close(
            std_dev(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]),
            (32.0f64 / 7.0).sqrt(),
            1e-15,
        );
        assert!(mean(&[]).is_nan() && std_dev(&[1.0]).is_nan());
    }

    #[test]
    fn t_cdf_matches_closed_forms() {
        // df = 1 is Cauchy: F(t) = 1/2 + atan(t)/π; df = 2: F(t) = 1/2 + t / (2√(2 + t²)).
        for t in [-30.0, -3.0, -1.0, -0.2, 0.0, 0.5, 1.7, 4.0, 100.0] {
            close(
                t_cdf(t, 1.0),
                0.5 + f64::atan(t) / std::f64::consts::PI,
                1e-13,
            );
            close(t_cdf(t, 2.0), 0.5 + t / (2.0 * (2.0 + t * t).sqrt()), 1e-13);
            // df = 4: F(t) = 1/2 + (3/8)·u·(1 − u²/12), u = t/√(1 + t²/4).
            let u = t / (1.0 + t * t / 4.0).sqrt();
            close(t_cdf(t, 4.0), 0.5 + 0.375 * u * (1.0 - u * u / 12.0), 1e-13);
        }
        // Large df tends to the normal: Φ(1.96) = 0.9750021.
        close(t_cdf(1.959_963_984_540_054, 1e7), 0.975, 1e-6);
    }

    #[test]
    fn t_quantiles_match_the_tables() {
        // t(0.975; df) from standard tables (scipy.stats.t.ppf to 9 digits).
        for (df, q) in [
            (1.0, 12.706_204_736),
            (2.0, 4.302_652_730),
            (3.0, 3.182_446_305),
            (4.0, 2.776_445_105),
            (5.0, 2.570_581_836),
            (9.0, 2.262_157_163),
            (10.0, 2.228_138_852),
            (30.0, 2.042_272_456),
        ] {
            close(t_quantile(0.975, df), q, 1e-8);
            close(t_quantile(0.025, df), -q, 1e-8);
        }
        close(t_quantile(0.995, 4.0), 4.604_094_871, 1e-8);
        assert!(t_quantile(1.0, 3.0).is_nan() && t_quantile(0.5, 0.0).is_nan());
    }

    #[test]
    fn t_intervals_by_hand() {
        // 1..5: mean 3, s = √2.5, s/√5 = √0.5; t(0.975; 4) = 2.776445105.
        let ci = t_interval(&[1.0, 2.0, 3.0, 4.0, 5.0], 0.95);
        let half = 2.776_445_105 * 0.5f64.sqrt();
        close(ci.mean, 3.0, 1e-15);
        close(ci.lo, 3.0 - half, 1e-8);
        close(ci.hi, 3.0 + half, 1e-8);
        // Two seeds, −0.40 and −0.20: mean −0.30, s = √0.02, s/√2 = 0.1, t(0.975; 1) = 12.7062.
        let ci = t_interval(&[-0.40, -0.20], 0.95);
        close(ci.mean, -0.30, 1e-15);
        close(ci.half_width(), 1.270_620_473_6, 1e-8);
        // One seed: no interval.
        let ci = t_interval(&[0.1], 0.95);
        assert!(ci.mean == 0.1 && ci.lo.is_nan() && ci.hi.is_nan());
    }

    #[test]
    fn bootstrap_is_seeded_and_bounded() {
        let x = [0.1, -0.3, 0.25, 0.05, -0.1, 0.4];
        let a = bootstrap_interval(&x, 0.95, 4000, 7);
        assert_eq!(a, bootstrap_interval(&x, 0.95, 4000, 7), "same seed");
        assert_ne!(a, bootstrap_interval(&x, 0.95, 4000, 8), "another seed");
        assert!(a.lo < a.mean && a.mean < a.hi);
        // Resampled means lie within the sample's range, and are narrower than the t interval.
        assert!(a.lo >= -0.3 && a.hi <= 0.4);
        let t = t_interval(&x, 0.95);
        assert!(a.hi - a.lo < t.hi - t.lo);
        // Two values: the resampled means are 0, ½ and 1 with probabilities ¼, ½, ¼, so the
        // 95 % interval is the sample's range.
        let b = bootstrap_interval(&[0.0, 1.0], 0.95, 2000, 1);
        assert_eq!((b.lo, b.hi), (0.0, 1.0));
        // A constant sample: a zero-width interval.
        let c = bootstrap_interval(&[0.2; 4], 0.95, 100, 1);
        assert_eq!((c.lo, c.hi), (0.2, 0.2));
    }

    #[test]
    fn paired_t_test_of_known_samples() {
        // d = (1, 2, 3, 4, 5) − 0: t = 3/√0.5 = 4.2426, df 4; p = 2·(1 − F(4.2426; 4)).
        let t = paired_t_test(&[1.0, 2.0, 3.0, 4.0, 5.0], &[0.0; 5]);
        close(t.t, 3.0 / 0.5f64.sqrt(), 1e-12);
        assert_eq!(t.df, 4.0);
        close(t.p, 2.0 * (1.0 - t_cdf(t.t, 4.0)), 1e-15);
        // At the critical value the two-sided p is 0.05: d = m + (−1, 0, 1), s = 1, t = m√3.
        let q = t_quantile(0.975, 2.0);
        let m = q / 3.0f64.sqrt();
        let r = paired_t_test(&[m - 1.0, m, m + 1.0], &[0.0; 3]);
        close(r.t, q, 1e-12);
        close(r.p, 0.05, 1e-12);
        // Identical differences.
        assert_eq!(paired_t_test(&[1.0, 2.0], &[0.0, 1.0]).p, 0.0);
        assert_eq!(paired_t_test(&[1.0, 2.0], &[1.0, 2.0]).p, 1.0);
        assert!(paired_t_test(&[1.0], &[0.0]).p.is_nan());
    }

    #[test]
    fn holm_adjusts_in_order() {
        // p = (0.01, 0.04, 0.03): sorted 0.01·3 = 0.03, 0.03·2 = 0.06, 0.04·1 → max(0.06, 0.04).
        let h = holm(&[0.01, 0.04, 0.03]);
        close(h[0], 0.03, 1e-15);
        close(h[2], 0.06, 1e-15);
        close(h[1], 0.06, 1e-15);
        let h = holm(&[f64::NAN, 0.2]);
        assert!(h[0].is_nan());
        close(h[1], 0.2, 1e-15);
    }
}
