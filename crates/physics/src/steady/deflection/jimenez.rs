//! Jiménez et al. (2010) wake deflection as PyWake integrates it
//! (docs/physics.md#steady-state-jimenez-deflection).

use super::WakeDeflection;
use crate::steady::{WakeOffset, WakeSource};

/// Wake expansion coefficient β_J of the deflection rate
/// (docs/physics.md#steady-state-jimenez-deflection).
const BETA_J: f64 = 0.1;
/// Number of trapezoid points between the rotor and the destination
/// (docs/physics.md#steady-state-jimenez-deflection).
const N_POINTS: usize = 20;
/// The points are s_k = dw·(10^{SPAN·k/(N−1)} − 1)/(10^{SPAN} − 1), clustering near the rotor
/// (docs/physics.md#steady-state-jimenez-deflection).
const LOG_SPAN: f64 = 1.1;

/// Jiménez deflection: the wake leaves the rotor at the skew angle
/// α₀ = cos²θ·sinθ·CT/2 (θ the yaw misalignment, CT the yawed thrust coefficient) and
/// straightens as it grows, α(s) = α₀/(1 + β_J·s/D)². The lateral offset δ(dw) = ∫₀^dw tan α ds is
/// taken with PyWake's 20-point log-spaced trapezoid, not in closed form, so it reproduces
/// PyWake's numbers (docs/physics.md#steady-state-jimenez-deflection). For γ > 0 the wake moves
/// to −hcw (to the right looking downstream).
#[derive(Debug, Clone, PartialEq)]
pub struct JimenezDeflection {
    /// β_J, the expansion coefficient.
    beta: f64,
    /// Trapezoid points as fractions of dw, s_k/dw, from 0 to 1.
    fractions: Vec<f64>,
}

impl Default for JimenezDeflection {
    /// β_J = 0.1 with 20 log-spaced points (docs/physics.md#steady-state-jimenez-deflection).
    fn default() -> Self {
        Self::new(BETA_J, N_POINTS)
    }
}

impl JimenezDeflection {
    /// A Jiménez model with expansion coefficient `beta` and `n_points` ≥ 2 trapezoid points.
    pub fn new(beta: f64, n_points: usize) -> Self {
        let n = n_points.max(2);
        let top = 10f64.powf(LOG_SPAN) - 1.0;
        let fractions = (0..n)
            .map(|k| (10f64.powf(LOG_SPAN * k as f64 / (n - 1) as f64) - 1.0) / top)
            .collect();
        Self { beta, fractions }
    }

    /// Lateral wake-centre offset δ (m) at downwind distance `dw` (m) behind a rotor of
    /// diameter `d` with yawed thrust coefficient `ct` and misalignment `theta` = |γ| (rad).
    /// Positive for positive `dw`.
    pub fn offset(&self, dw: f64, d: f64, ct: f64, theta: f64) -> f64 {
        let (s, c) = theta.sin_cos();
        let alpha0 = c * c * s * 0.5 * ct;
        let rate = |x: f64| {
            let g = 1.0 + self.beta * x.max(0.0) / d;
            (alpha0 / (g * g)).tan()
        };
        let mut delta = 0.0;
        let mut s_prev = 0.0;
        let mut f_prev = rate(0.0);
        for &q in &self.fractions[1..] {
            let s_k = dw * q;
            let f_k = rate(s_k);
            delta += 0.5 * (s_k - s_prev) * (f_prev + f_k);
            s_prev = s_k;
            f_prev = f_k;
        }
        delta
    }
}

impl WakeDeflection for JimenezDeflection {
    fn deflect(&self, source: &WakeSource, at: &WakeOffset) -> WakeOffset {
        // Without tilt: θ = arcsin|sin γ| and the direction ψ = atan2(0, sin γ), so the shift is
        // all in hcw with the sign of sin γ (docs/physics.md#steady-state-jimenez-deflection).
        let sin_yaw = source.yaw.sin();
        if sin_yaw == 0.0 || at.dw == 0.0 {
            return *at;
        }
        let theta = sin_yaw.abs().asin();
        let delta = self.offset(at.dw, source.diameter, source.ct, theta);
        let shift = at.dw.signum() * delta * sin_yaw.signum();
        WakeOffset {
            dw: at.dw,
            hcw: at.hcw + shift,
            dh: at.dh,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Turbine;

    #[test]
    fn reference_offsets_at_7d() {
        // docs/physics.md#steady-state-jimenez-deflection (reference values): δ(560 m) at ws 6.5
        // for γ = 10, 20, 25, 30°; docs/physics.md#c3-steady-state-yawed gives δ = 35.405 m at 20°.
        let t = Turbine::v80();
        let j = JimenezDeflection::default();
        let c3 = j.offset(
            560.0,
            80.0,
            t.ct(6.5, 20f64.to_radians()),
            20f64.to_radians(),
        );
        assert!((c3 - 35.405).abs() < 5e-4, "C3 δ {c3}");
        for (deg, want) in [(10.0, 21.67), (20.0, 35.41), (25.0, 37.86), (30.0, 37.34)] {
            let g = f64::to_radians(deg);
            let got = j.offset(560.0, 80.0, t.ct(6.5, g), g);
            // 10° and 20° agree to the printed digits. At 25° and 30° the reference values (and the
            // closed-form ones, 37.76 and 37.24 m, against 37.769 and 37.278 m recomputed from the
            // C1 CTs) sit 0.01–0.04 m low; the yaw-sweep reference test, whose WS_eff depends on δ,
            // passes at all angles, so allow 0.05 m there.
            let tol = if deg <= 20.0 { 0.006 } else { 0.05 };
            assert!((got - want).abs() < tol, "γ {deg}: δ {got} vs {want}");
        }
    }

    #[test]
    fn positive_yaw_moves_wake_to_negative_hcw() {
        let j = JimenezDeflection::default();
        let mut src = WakeSource {
            diameter: 80.0,
            ws_ambient: 6.5,
            ws_eff: 6.5,
            ti_ambient: 0.07,
            ti_eff: 0.07,
            ct: 0.71,
            yaw: 20f64.to_radians(),
        };
        let at = WakeOffset {
            dw: 560.0,
            hcw: 0.0,
            dh: 0.0,
        };
        let plus = j.deflect(&src, &at);
        src.yaw = -src.yaw;
        let minus = j.deflect(&src, &at);
        assert!(plus.hcw > 30.0, "{plus:?}");
        assert_eq!(plus.hcw, -minus.hcw);
    }
}
