//! Blondel & Cathelain (2020) super-Gaussian wake deficit
//! (docs/physics.md#steady-state-super-gaussian-deficit), the deficit of PyWake's
//! `Blondel_Cathelain_2020` literature model that WindGym's PyWake agent uses.

use super::{DeficitSample, WakeDeficit};
use crate::steady::gamma_function::gamma;
use crate::steady::{WakeOffset, WakeSource};

/// Wake-width growth with TI: σ̃ = (a_s·TI + b_s)·x̃ + c_s·√β
/// (docs/physics.md#steady-state-super-gaussian-deficit).
const A_S: f64 = 0.17;
/// See [`A_S`].
const B_S: f64 = 0.005;
/// See [`A_S`].
const C_S: f64 = 0.2;
/// Super-Gaussian order n = a_f·exp(b_f·x̃) + c_f
/// (docs/physics.md#steady-state-super-gaussian-deficit).
const A_F: f64 = 3.11;
/// See [`A_F`].
const B_F: f64 = -0.68;
/// See [`A_F`].
const C_F: f64 = 2.41;
/// CT is capped here inside β only (docs/physics.md#steady-state-super-gaussian-deficit, `ctlim`).
const CT_LIM: f64 = 0.999;
/// Points with dw below this (m) are upstream and see no deficit
/// (docs/physics.md#steady-state-super-gaussian-deficit).
const UPSTREAM_DW: f64 = -1e-10;

/// Super-Gaussian deficit whose shape goes from top-hat near the rotor (n ≈ 5.5) to Gaussian far
/// downstream (n → 2.41), with a centreline value fixed by momentum conservation.
///
/// deficit = WS_ref·C·exp(−r̃ⁿ/(2σ̃²)), with x̃ = dw/D, r̃ = cw/D and
/// C = 2^{2/n−1} − √(2^{4/n−2} − n·CT/(16·Γ(2/n)·σ̃^{4/n}))
/// (docs/physics.md#steady-state-super-gaussian-deficit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlondelSuperGaussian2020 {
    /// Scale the deficit with the source's effective (waked) speed instead of the free stream. True
    /// in PyWake's `Blondel_Cathelain_2020` wrapper
    /// (docs/physics.md#steady-state-the-wind-farm-model).
    pub use_effective_ws: bool,
    /// Grow the wake with the source's effective TI instead of the ambient TI. True in the wrapper
    /// (docs/physics.md#steady-state-the-wind-farm-model).
    pub use_effective_ti: bool,
    /// Report the wake radius 2σ̃ in rotor diameters, as PyWake 2.6.12 does, rather than in metres
    /// (2σ̃·D). The Crespo overlap factor then sees a tiny radius and acts as a top-hat of the
    /// destination rotor's radius around the wake centre (the quirk of
    /// docs/physics.md#steady-state-crespo-hernandez-added-turbulence). True by default, to
    /// reproduce WindGym's PyWake agent; it matters only for ≥ 3 turbines.
    pub wake_radius_in_diameters: bool,
}

impl Default for BlondelSuperGaussian2020 {
    /// The configuration of PyWake's `Blondel_Cathelain_2020` wrapper
    /// (docs/physics.md#steady-state-the-wind-farm-model).
    fn default() -> Self {
        Self {
            use_effective_ws: true,
            use_effective_ti: true,
            wake_radius_in_diameters: true,
        }
    }
}

impl BlondelSuperGaussian2020 {
    /// Normalised centreline deficit C and the wake width σ̃ (in D) at x̃ = dw/D ≥ 0.
    fn centreline(ct: f64, ti: f64, x: f64) -> (f64, f64, f64) {
        let ct_lim = ct.min(CT_LIM);
        let root = (1.0 - ct_lim).sqrt();
        let beta = 0.5 * (1.0 + root) / root;
        let sigma = (A_S * ti + B_S) * x + C_S * beta.sqrt();
        let n = A_F * (B_F * x).exp() + C_F;
        let inv_n = 1.0 / n;
        let first = (2.0 * inv_n - 1.0).exp2();
        let under = (4.0 * inv_n - 2.0).exp2()
            - n * ct / (16.0 * gamma(2.0 * inv_n) * sigma.powf(4.0 * inv_n));
        // PyWake returns NaN when `under` < 0 (CT far above any real turbine's); cap it at 0 so
        // the deficit stays at its physical maximum 2^{2/n−1} instead.
        let c = first - under.max(0.0).sqrt();
        (c, sigma, n)
    }
}

impl WakeDeficit for BlondelSuperGaussian2020 {
    fn evaluate(&self, source: &WakeSource, at: &WakeOffset) -> DeficitSample {
        let d = source.diameter;
        let ti = if self.use_effective_ti {
            source.ti_eff
        } else {
            source.ti_ambient
        };
        let ws_ref = if self.use_effective_ws {
            source.ws_eff
        } else {
            source.ws_ambient
        };
        let x = at.dw.max(0.0) / d;
        let (c, sigma, n) = Self::centreline(source.ct, ti, x);
        let wake_radius = if self.wake_radius_in_diameters {
            2.0 * sigma
        } else {
            2.0 * sigma * d
        };
        if at.dw < UPSTREAM_DW {
            return DeficitSample {
                deficit: 0.0,
                wake_radius,
            };
        }
        let r = at.hcw.hypot(at.dh) / d;
        let shape = (-r.powf(n) / (2.0 * sigma * sigma)).exp();
        DeficitSample {
            deficit: ws_ref * c * shape,
            wake_radius,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoint_c2_centreline() {
        // docs/physics.md#c2-steady-state-aligned: 7 D, CT 0.8045, TI 0.07.
        let (c, sigma, n) = BlondelSuperGaussian2020::centreline(0.8045, 0.07, 7.0);
        assert!((sigma - 0.373708).abs() < 1e-6, "σ̃ {sigma}");
        assert!((n - 2.436639).abs() < 1e-6, "n {n}");
        assert!((c - 0.393268).abs() < 1e-6, "C {c}");
    }

    #[test]
    fn checkpoint_c3_centreline() {
        // docs/physics.md#c3-steady-state-yawed: γ1 = 20°, CT 0.710045 → σ̃ 0.357344, C 0.366400.
        let (c, sigma, _) = BlondelSuperGaussian2020::centreline(0.710045, 0.07, 7.0);
        assert!((sigma - 0.357344).abs() < 1e-6, "σ̃ {sigma}");
        assert!((c - 0.366400).abs() < 1e-6, "C {c}");
    }

    #[test]
    fn no_deficit_upstream_and_zero_ct() {
        let m = BlondelSuperGaussian2020::default();
        let mut src = WakeSource {
            diameter: 80.0,
            ws_ambient: 8.0,
            ws_eff: 8.0,
            ti_ambient: 0.07,
            ti_eff: 0.07,
            ct: 0.8,
            yaw: 0.0,
        };
        let up = WakeOffset {
            dw: -1.0,
            hcw: 0.0,
            dh: 0.0,
        };
        assert_eq!(m.evaluate(&src, &up).deficit, 0.0);
        src.ct = 0.0;
        let down = WakeOffset { dw: 400.0, ..up };
        assert_eq!(m.evaluate(&src, &down).deficit, 0.0);
    }
}
