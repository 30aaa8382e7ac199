//! Bastankhah & Porté-Agel (2014) Gaussian deficit, with constant or Niayifar TI-dependent wake
//! expansion (docs/physics.md#steady-state-other-models). Not used by WindGym; an alternative
//! deficit for studies.

use super::{DeficitSample, WakeDeficit};
use crate::steady::{WakeOffset, WakeSource};
use crate::turbine::ct2a_madsen;

/// PyWake's default constant expansion rate k (docs/physics.md#steady-state-other-models).
const K_DEFAULT: f64 = 0.032_455_5;
/// Niayifar & Porté-Agel: k = 0.38·TI_eff + 0.004 (docs/physics.md#steady-state-other-models).
const NIAYIFAR_A: f64 = 0.38;
/// See [`NIAYIFAR_A`].
const NIAYIFAR_B: f64 = 0.004;
/// CT is capped here inside β, which sets the initial width ε = 0.2·√β
/// (docs/physics.md#steady-state-other-models).
const CT_LIM: f64 = 0.899;

/// How the Gaussian wake widens with distance: σ = k·dw + ε·D.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WakeExpansion {
    /// A fixed rate k.
    Constant(f64),
    /// k = a·TI + b with the source's TI (Niayifar: a = 0.38, b = 0.004).
    TurbulenceDependent {
        /// Slope a.
        a: f64,
        /// Offset b.
        b: f64,
    },
}

/// Gaussian deficit: deficit = WS_ref·min(1, 2·a(CT·D²/(8σ²)))·exp(−cw²/(2σ²)), with a Madsen's
/// CT→induction polynomial and σ = k·dw + 0.2·√β·D (docs/physics.md#steady-state-other-models).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BastankhahGaussian {
    /// Wake expansion law.
    pub expansion: WakeExpansion,
    /// Scale with the source's effective speed instead of the free stream.
    pub use_effective_ws: bool,
    /// Use the source's effective TI (for [`WakeExpansion::TurbulenceDependent`]).
    pub use_effective_ti: bool,
}

impl Default for BastankhahGaussian {
    /// Constant k = 0.0324555 on free-stream speeds (docs/physics.md#steady-state-other-models).
    fn default() -> Self {
        Self {
            expansion: WakeExpansion::Constant(K_DEFAULT),
            use_effective_ws: false,
            use_effective_ti: false,
        }
    }
}

impl BastankhahGaussian {
    /// Niayifar & Porté-Agel's variant, k = 0.38·TI_eff + 0.004, on effective speed and TI.
    /// (PyWake's effective-ws/TI defaults for it were not checked, see
    /// docs/physics.md#steady-state-other-models; these are assumed.)
    pub fn niayifar() -> Self {
        Self {
            expansion: WakeExpansion::TurbulenceDependent {
                a: NIAYIFAR_A,
                b: NIAYIFAR_B,
            },
            use_effective_ws: true,
            use_effective_ti: true,
        }
    }

    /// Wake width σ (m) at `dw` ≥ 0.
    fn sigma(&self, source: &WakeSource, dw: f64) -> f64 {
        let ti = if self.use_effective_ti {
            source.ti_eff
        } else {
            source.ti_ambient
        };
        let k = match self.expansion {
            WakeExpansion::Constant(k) => k,
            WakeExpansion::TurbulenceDependent { a, b } => a * ti + b,
        };
        let root = (1.0 - source.ct.min(CT_LIM)).sqrt();
        let beta = 0.5 * (1.0 + root) / root;
        k * dw + 0.2 * beta.sqrt() * source.diameter
    }
}

impl WakeDeficit for BastankhahGaussian {
    fn evaluate(&self, source: &WakeSource, at: &WakeOffset) -> DeficitSample {
        let sigma = self.sigma(source, at.dw.max(0.0));
        let wake_radius = 2.0 * sigma;
        if at.dw <= 0.0 {
            return DeficitSample {
                deficit: 0.0,
                wake_radius,
            };
        }
        let ws_ref = if self.use_effective_ws {
            source.ws_eff
        } else {
            source.ws_ambient
        };
        let d = source.diameter;
        let ct_factor = source.ct * d * d / (8.0 * sigma * sigma);
        let centre = (2.0 * ct2a_madsen(ct_factor)).min(1.0);
        let cw2 = at.hcw * at.hcw + at.dh * at.dh;
        DeficitSample {
            deficit: ws_ref * centre * (-cw2 / (2.0 * sigma * sigma)).exp(),
            wake_radius,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn source(ct: f64) -> WakeSource {
        WakeSource {
            diameter: 80.0,
            ws_ambient: 8.0,
            ws_eff: 6.0,
            ti_ambient: 0.07,
            ti_eff: 0.1,
            ct,
            yaw: 0.0,
        }
    }

    #[test]
    fn hand_computed_centreline_at_7d() {
        // CT 0.8, k 0.0324555: β = 1.618034, σ = 18.17508 + 20.35231 = 38.52739 m,
        // CT·D²/(8σ²) = 0.431163, 2·a_madsen = 0.248076, times WS 8 m/s.
        let at = WakeOffset {
            dw: 560.0,
            hcw: 0.0,
            dh: 0.0,
        };
        let s = BastankhahGaussian::default().evaluate(&source(0.8), &at);
        assert!((s.wake_radius - 2.0 * 38.52739).abs() < 1e-4, "{s:?}");
        assert!((s.deficit - 8.0 * 0.248076).abs() < 5e-5, "{s:?}");
        // One σ off-centre the Gaussian gives e^(−1/2).
        let off = WakeOffset {
            hcw: 38.52739,
            ..at
        };
        let s1 = BastankhahGaussian::default().evaluate(&source(0.8), &off);
        assert!((s1.deficit / s.deficit - (-0.5f64).exp()).abs() < 1e-6);
    }

    #[test]
    fn niayifar_widens_with_effective_ti() {
        let m = BastankhahGaussian::niayifar();
        let at = WakeOffset {
            dw: 400.0,
            hcw: 0.0,
            dh: 0.0,
        };
        let s = m.evaluate(&source(0.8), &at);
        // k = 0.38·0.1 + 0.004 = 0.042 → σ = 16.8 + 20.35231 m.
        assert!(
            (s.wake_radius - 2.0 * (16.8 + 20.35231)).abs() < 1e-4,
            "{s:?}"
        );
        assert!(s.deficit > 0.0 && s.deficit <= 6.0);
    }
}
