//! Turbulent inflow for the DWM farm (docs/turbulence.md#the-dwm-coupling): which field a farm
//! samples, the TI it hands the Ainslie eddy viscosity, and the first-order low-pass filter
//! of the particle velocities (DYNAMIKS 0.0.7 `FirstOrderLowPass`).

use crate::turbulence::{FrozenField, RandomTurbulence};

/// The ambient fluctuations a [`DwmFarm`](super::DwmFarm) samples, on top of its mean wind.
///
/// A frozen box is cheap to clone and shares its data (`Arc`), so the controlled farm and its
/// baseline can see the same turbulence. White noise carries its own random stream: each farm
/// needs its own, and a run is reproducible because the farm queries it in a fixed order.
#[derive(Debug, Clone)]
pub enum TurbulentInflow {
    /// A Mann or HAWC2 box advected at its transport speed (DYNAMIKS' `MannTurbulenceField`).
    Frozen(FrozenField),
    /// Uncorrelated white noise (DYNAMIKS' `RandomTurbulence`), advected at the mean wind.
    /// (Boxed: its stream state is large beside a shared box.)
    Random(Box<RandomTurbulence>),
}

impl TurbulentInflow {
    /// Fluctuation (u′, v′, w′) in m/s at internal-frame point (x, y, z) and time `t` (s).
    #[inline]
    pub(crate) fn velocity(&mut self, x: f64, y: f64, z: f64, t: f64) -> [f64; 3] {
        match self {
            TurbulentInflow::Frozen(f) => f.velocity(x, y, z, t),
            TurbulentInflow::Random(r) => r.next_velocity(),
        }
    }

    /// The TI DYNAMIKS hands the Ainslie model for this field (turbulence spec §1.9): the
    /// theoretical TI at the transport speed for a box with Mann parameters, the noise TI for
    /// white noise, `None` for a box without spectral parameters.
    pub fn ainslie_ti(&self) -> Option<f64> {
        match self {
            TurbulentInflow::Frozen(f) => f.turbulence_intensity(),
            TurbulentInflow::Random(r) => Some(r.ti()),
        }
    }

    /// Transport speed U_T (m/s): the box's for a frozen field, the mean wind `ws` for noise.
    pub fn transport_speed(&self, ws: f64) -> f64 {
        match self {
            TurbulentInflow::Frozen(f) => f.transport_speed(),
            TurbulentInflow::Random(_) => ws,
        }
    }
}

impl From<FrozenField> for TurbulentInflow {
    fn from(f: FrozenField) -> Self {
        TurbulentInflow::Frozen(f)
    }
}

impl From<RandomTurbulence> for TurbulentInflow {
    fn from(r: RandomTurbulence) -> Self {
        TurbulentInflow::Random(Box::new(r))
    }
}

/// Coefficient α of the first-order low-pass y_n = (1 − α)·y_{n−1} + α·x_n with cut-off `fc`
/// (Hz) at time step `dt` (s): ω = 2π·fc·dt, α = cos ω − 1 + √(cos²ω − 4 cos ω + 3), which puts
/// the −3 dB point exactly at fc (docs/physics.md#base-velocity-and-the-cut-off-filter). `None`
/// above the Nyquist limit fc > 0.5/dt, which DYNAMIKS refuses.
pub fn low_pass_alpha(fc: f64, dt: f64) -> Option<f64> {
    if fc > 0.5 / dt {
        return None;
    }
    let om = 2.0 * std::f64::consts::PI * fc * dt;
    let co = om.cos();
    Some(co - 1.0 + (co * co - 4.0 * co + 3.0).sqrt())
}

/// |H(f)| of that filter at frequency `f` (Hz): α/|1 − (1 − α)·e^{−iω}|, ω = 2π·f·dt.
pub fn low_pass_gain(alpha: f64, f: f64, dt: f64) -> f64 {
    let om = 2.0 * std::f64::consts::PI * f * dt;
    let (s, c) = om.sin_cos();
    let re = 1.0 - (1.0 - alpha) * c;
    let im = (1.0 - alpha) * s;
    alpha / (re * re + im * im).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_matches_checkpoint_c_t1() {
        // turbulence spec C-T1: ws 6.5, D 80, f_c = U/(4D).
        let fc: f64 = 6.5 / (4.0 * 80.0);
        assert!((fc - 0.0203125).abs() < 1e-15);
        let a5 = low_pass_alpha(fc, 5.0).unwrap();
        let a1 = low_pass_alpha(fc, 1.0).unwrap();
        assert!((a5 - 0.460712066).abs() < 1e-9, "α(dt 5) = {a5}");
        assert!((a1 - 0.119666365).abs() < 1e-9, "α(dt 1) = {a1}");
        for (a, dt) in [
            (a5, 5.0),
            (a1, 1.0),
            (low_pass_alpha(fc, 0.1).unwrap(), 0.1),
        ] {
            assert!((low_pass_gain(a, fc, dt) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
        }
        assert!((low_pass_gain(a5, fc / 2.0, 5.0) - 0.892121).abs() < 1e-6);
        assert!((low_pass_gain(a5, 2.0 * fc, 5.0) - 0.465928).abs() < 1e-6);
        // White-noise variance ratio α/(2 − α).
        assert!((a5 / (2.0 - a5) - 0.299302).abs() < 1e-6);
        assert!((a1 / (2.0 - a1) - 0.0636410).abs() < 1e-7);
    }

    #[test]
    fn filter_passes_slow_and_stops_fast_fluctuations() {
        let fc: f64 = 6.5 / (4.0 * 80.0);
        let dt = 1.0;
        let a = low_pass_alpha(fc, dt).unwrap();
        // f ≪ f_c: gain ≈ 1; f ≫ f_c (up to Nyquist): gain ≪ 1, and falling.
        assert!((low_pass_gain(a, fc / 100.0, dt) - 1.0).abs() < 1e-4);
        assert!((low_pass_gain(a, 0.0, dt) - 1.0).abs() < 1e-14);
        let g10 = low_pass_gain(a, 10.0 * fc, dt);
        let gn = low_pass_gain(a, 0.5 / dt, dt);
        assert!(
            g10 < 0.12 && gn < g10,
            "gain {g10} at 10 f_c, {gn} at Nyquist"
        );
        // The time-domain recursion gives the same gain: a sinusoid well above f_c is damped.
        for (f, expect) in [
            (fc / 50.0, low_pass_gain(a, fc / 50.0, dt)),
            (10.0 * fc, g10),
        ] {
            let mut y = 0.0;
            let mut peak: f64 = 0.0;
            let n = (200.0 / (f * dt)) as usize;
            for k in 0..n {
                let x = (2.0 * std::f64::consts::PI * f * k as f64 * dt).sin();
                y = (1.0 - a) * y + a * x;
                if k > n / 2 {
                    peak = peak.max(y.abs());
                }
            }
            assert!(
                (peak - expect).abs() < 0.01 * expect + 1e-3,
                "f {f}: {peak} vs {expect}"
            );
        }
        // Refused above Nyquist, as DYNAMIKS' constructor.
        assert_eq!(low_pass_alpha(0.6, 1.0), None);
    }
}
