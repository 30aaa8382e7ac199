//! A wind-direction estimate from the sensed readings: WindGym's per-turbine circular EWMA
//! (`EnvConfig::wd_ewma_s`, docs/decisions.md#the-anchored-observation).
//!
//! # Formula
//!
//! WindGym's `WindGym/core/wd_estimator.py` (`WdEstimator`, DTUWindEnergy/WindGym) filters each
//! turbine's measured wind direction θ on the unit circle,
//!
//! ```text
//! z ← (1 − α)·z + α·e^{iθ},    α = 1 − exp(−Δt/τ),
//! ```
//!
//! warm-started at the first measurement (z = e^{iθ₀}, no cold-start transient), and reports
//! arg z. Averaging unit vectors rather than degrees is what keeps the mean circular: 359° and
//! 1° average to 0°, not 180°. Here Δt is the agent step (`twin.dt_env_s`): one update per
//! sensed reading (an agent step's mean), where WindGym updates at every simulation step; τ is
//! `wd_ewma_s`. WindGym's consensus across turbines (a circular median) is not taken: each
//! turbine's estimate is its own observation entry, and a network can combine them.
//!
//! arg z is reported on the branch within 180° of the turbine's latest reading (WindGym reports
//! it modulo 360°), so the estimate lives where the wind-direction signal it is scaled with
//! lives: a reading of 361° and its estimate of 0.5° would otherwise sit at opposite ends of
//! the scaling range.

use crate::observation::{Reading, Signal};

/// WindGym's per-turbine circular EWMA of the wind direction (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct WdEwma {
    /// The weight of a new reading, α = 1 − exp(−Δt/τ).
    alpha: f64,
    /// Per turbine the filtered unit vector (cos, sin) — a convex combination of unit vectors,
    /// so of length ≤ 1.
    z: Vec<[f64; 2]>,
    /// Whether the first reading has warm-started the filter.
    started: bool,
}

impl WdEwma {
    /// A filter for `n_turbines`, one update every `dt_s` seconds, time constant `tau_s`
    /// seconds (both > 0, checked by the configuration).
    pub fn new(n_turbines: usize, dt_s: f64, tau_s: f64) -> Self {
        Self {
            alpha: 1.0 - (-dt_s / tau_s).exp(),
            z: vec![[0.0; 2]; n_turbines],
            started: false,
        }
    }

    /// The weight of a new reading, α = 1 − exp(−Δt/τ).
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// Whether a reading has been folded in since the last clear.
    pub fn is_started(&self) -> bool {
        self.started
    }

    /// Forget everything (start of an episode): the next update warm-starts the filter.
    pub fn clear(&mut self) {
        self.started = false;
    }

    /// Fold one wind direction (deg) per turbine into the filter.
    pub fn update(&mut self, wd_deg: impl IntoIterator<Item = f64>) {
        let (a, started) = (self.alpha, self.started);
        let mut k = 0;
        for (z, wd) in self.z.iter_mut().zip(wd_deg) {
            let (s, c) = wd.to_radians().sin_cos();
            *z = if started {
                [(1.0 - a) * z[0] + a * c, (1.0 - a) * z[1] + a * s]
            } else {
                [c, s]
            };
            k += 1;
        }
        assert_eq!(k, self.z.len(), "one wind direction per turbine");
        self.started = true;
    }

    /// Fold the wind direction of one reading per turbine into the filter.
    pub fn update_readings(&mut self, readings: &[Reading]) {
        self.update(readings.iter().map(|r| r[Signal::Wd as usize]));
    }

    /// The estimate of `turbine` (deg): arg z on the branch within 180° of `near_deg` (its
    /// latest reading, module docs).
    ///
    /// # Panics
    /// Before the first update.
    pub fn estimate(&self, turbine: usize, near_deg: f64) -> f64 {
        assert!(self.started, "no reading folded in yet");
        let [c, s] = self.z[turbine];
        let arg = s.atan2(c).to_degrees();
        near_deg + (arg - near_deg + 180.0).rem_euclid(360.0) - 180.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The signed difference a − b on the circle, in [−180°, 180°).
    fn circ_diff(a: f64, b: f64) -> f64 {
        (a - b + 180.0).rem_euclid(360.0) - 180.0
    }

    #[test]
    fn the_weight_is_one_minus_exp_of_the_step_over_the_time_constant() {
        let f = WdEwma::new(2, 10.0, 60.0);
        assert_eq!(f.alpha(), 1.0 - (-10.0f64 / 60.0).exp());
    }

    #[test]
    fn the_first_reading_warm_starts_the_filter() {
        let mut f = WdEwma::new(2, 10.0, 60.0);
        assert!(!f.is_started());
        f.update([270.0, 93.0]);
        assert!((f.estimate(0, 270.0) - 270.0).abs() < 1e-12);
        assert!((f.estimate(1, 93.0) - 93.0).abs() < 1e-12);
        f.clear();
        f.update([10.0, 20.0]);
        assert!(
            (f.estimate(0, 10.0) - 10.0).abs() < 1e-12,
            "cleared: no memory"
        );
    }

    /// A synthetic sequence crossing north: 350°, 355°, 359°, 1°, 5°, 10°. The hand-computed
    /// weighted circular mean (weights of the warm-started EWMA: (1 − α)^(n−1) for the first,
    /// α(1 − α)^(n−1−k) for reading k) matches, on the branch of the latest reading.
    #[test]
    fn the_ewma_is_the_weighted_circular_mean_across_north() {
        let seq = [350.0, 355.0, 359.0, 1.0, 5.0, 10.0];
        let (dt, tau): (f64, f64) = (10.0, 30.0);
        let mut f = WdEwma::new(1, dt, tau);
        let a = 1.0 - (-dt / tau).exp();
        for (n, &wd) in seq.iter().enumerate() {
            f.update([wd]);
            let (mut c, mut s) = (0.0, 0.0);
            for (k, &x) in seq[..=n].iter().enumerate() {
                let w = if k == 0 {
                    (1.0 - a).powi(n as i32)
                } else {
                    a * (1.0 - a).powi((n - k) as i32)
                };
                c += w * f64::to_radians(x).cos();
                s += w * f64::to_radians(x).sin();
            }
            let hand = s.atan2(c).to_degrees();
            let got = f.estimate(0, wd);
            assert!(circ_diff(got, hand).abs() < 1e-9, "{n}: {got} vs {hand}");
            assert!((got - wd).abs() < 180.0, "on the latest reading's branch");
        }
        // Well past north by the end, and never near 180° (the linear mean's answer).
        let end = f.estimate(0, 10.0);
        assert!((-10.0..10.0).contains(&end), "{end}");
    }

    #[test]
    fn three_fifty_nine_and_one_average_to_zero() {
        // τ = Δt / ln 2: α = 1/2, so two readings weigh the same.
        let mut f = WdEwma::new(1, 10.0, 10.0 / std::f64::consts::LN_2);
        assert!((f.alpha() - 0.5).abs() < 1e-15);
        f.update([359.0]);
        f.update([1.0]);
        assert!(f.estimate(0, 1.0).abs() < 1e-12);
        assert!(
            (f.estimate(0, 359.0) - 360.0).abs() < 1e-12,
            "the branch of 359°"
        );
    }

    proptest! {
        /// Inputs within an arc of less than 180° keep the estimate within that arc: a convex
        /// combination of unit vectors in the arc's cone points into the arc.
        #[test]
        fn the_ewma_stays_within_the_arc_of_its_inputs(
            centre in 0.0f64..360.0,
            half_span in 0.0f64..89.9,
            tau in 1.0f64..600.0,
            offsets in prop::collection::vec(-1.0f64..=1.0, 1..40),
            wraps in prop::collection::vec(-1i32..=1, 40),
        ) {
            let mut f = WdEwma::new(1, 10.0, tau);
            for (k, u) in offsets.iter().enumerate() {
                // Each input on any branch: the filter must not care.
                let wd = centre + u * half_span + 360.0 * f64::from(wraps[k]);
                f.update([wd]);
                let est = f.estimate(0, wd);
                let lo = offsets[..=k].iter().cloned().fold(f64::INFINITY, f64::min);
                let hi = offsets[..=k].iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                let off = circ_diff(est, centre);
                prop_assert!(
                    off >= lo * half_span - 1e-9 && off <= hi * half_span + 1e-9,
                    "estimate {est} ({off:+} from {centre}) outside [{}, {}]",
                    lo * half_span,
                    hi * half_span
                );
            }
        }
    }
}
