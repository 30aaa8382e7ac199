//! Crespo & Hernández (1996) wake-added turbulence with PyWake's area-overlap factor
//! (docs/physics.md#steady-state-crespo-hernandez-added-turbulence).

use super::AddedTurbulence;
use crate::steady::{WakeOffset, WakeSource};
use crate::turbine::ct2a_madsen;
use std::f64::consts::PI;

/// TI_add = C0·a^C1·TI^C2·(dw/D)^C3
/// (docs/physics.md#steady-state-crespo-hernandez-added-turbulence).
const C0: f64 = 0.73;
/// See [`C0`].
const C1: f64 = 0.8325;
/// See [`C0`].
const C2: f64 = -0.0325;
/// See [`C0`].
const C3: f64 = -0.32;
/// Floor on the induction a and on dw (m) before the powers
/// (docs/physics.md#steady-state-crespo-hernandez-added-turbulence).
const FLOOR: f64 = 1e-10;

/// Crespo–Hernández added turbulence: TI_add = 0.73·a^0.8325·TI^−0.0325·(dw/D)^−0.32, with a the
/// source's induction (Madsen's polynomial of its yawed CT) and TI the *ambient* TI at the source,
/// multiplied by the fraction of the destination rotor covered by the wake ([`overlap_fraction`]
/// with the deficit model's wake radius and the deflected centre distance,
/// docs/physics.md#steady-state-crespo-hernandez-added-turbulence).
///
/// With the default super-Gaussian deficit the wake radius arrives in rotor diameters (≈ 0.5–0.85)
/// and is compared with the rotor radius in metres, so the factor is a top-hat of radius ≈ D/2
/// around the deflected wake centre: PyWake 2.6.12's behaviour, reproduced on purpose
/// (see `BlondelSuperGaussian2020::wake_radius_in_diameters`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CrespoHernandez;

impl AddedTurbulence for CrespoHernandez {
    fn added_ti(
        &self,
        source: &WakeSource,
        at: &WakeOffset,
        wake_radius: f64,
        dst_diameter: f64,
    ) -> f64 {
        let cw = at.hcw.hypot(at.dh);
        let overlap = overlap_fraction(wake_radius, 0.5 * dst_diameter, cw);
        if overlap == 0.0 {
            return 0.0;
        }
        let a = ct2a_madsen(source.ct).max(FLOOR);
        // PyWake has no floor on TI: TI = 0 would give an infinite TI_add. Floor it so a
        // zero-turbulence inflow stays finite.
        let ti = source.ti_ambient.max(FLOOR);
        let x = at.dw.max(FLOOR) / source.diameter;
        C0 * a.powf(C1) * ti.powf(C2) * x.powf(C3) * overlap
    }
}

/// Fraction of a rotor disc (radius `rotor_radius`) covered by a wake disc (radius `wake_radius`)
/// whose centre is `distance` away, as PyWake's area-overlap factor computes it
/// (docs/physics.md#steady-state-crespo-hernandez-added-turbulence): 1 when one disc lies inside
/// the other (even if the wake is the smaller: the "full wake" case), the lens area over the rotor
/// area when they cut, 0 when apart.
pub fn overlap_fraction(wake_radius: f64, rotor_radius: f64, distance: f64) -> f64 {
    let (r_max, r_min) = if wake_radius < rotor_radius {
        (rotor_radius, wake_radius)
    } else {
        (wake_radius, rotor_radius)
    };
    let d = distance.abs();
    if d <= r_max - r_min {
        return 1.0;
    }
    if d >= r_max + r_min {
        return 0.0;
    }
    let acos_clamped = |v: f64| v.clamp(-1.0, 1.0).acos();
    let alpha = acos_clamped((r_max * r_max + d * d - r_min * r_min) / (2.0 * r_max * d));
    let beta = acos_clamped((r_min * r_min + d * d - r_max * r_max) / (2.0 * r_min * d));
    // Heron's formula for the triangle of the two centres and one intersection point.
    let p = 0.5 * (r_max + r_min + d);
    let triangle = (p * (p - r_min) * (p - r_max) * (p - d)).max(0.0).sqrt();
    let lens = alpha * r_max * r_max + beta * r_min * r_min - 2.0 * triangle;
    lens / (PI * rotor_radius * rotor_radius)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoint_c2_added_ti() {
        // docs/physics.md#c2-steady-state-aligned: TI_add at 7 D behind an aligned V80 at
        // 6.5 m/s ≈ 0.1488.
        let src = WakeSource {
            diameter: 80.0,
            ws_ambient: 6.5,
            ws_eff: 6.5,
            ti_ambient: 0.07,
            ti_eff: 0.07,
            ct: 0.8045,
            yaw: 0.0,
        };
        let at = WakeOffset {
            dw: 560.0,
            hcw: 0.0,
            dh: 0.0,
        };
        let add = CrespoHernandez.added_ti(&src, &at, 0.747, 80.0);
        assert!((add - 0.1488).abs() < 1e-4, "{add}");
        let ti_eff = (0.07f64.powi(2) + add * add).sqrt();
        assert!((ti_eff - 0.16442).abs() < 1e-5, "{ti_eff}");
    }

    #[test]
    fn overlap_quirk_is_a_top_hat_of_the_rotor_radius() {
        // docs/physics.md#steady-state-crespo-hernandez-added-turbulence: a dimensionless wake
        // radius ≈ 0.75 against a 40 m rotor radius.
        let rw = 0.75;
        assert_eq!(overlap_fraction(rw, 40.0, 0.0), 1.0);
        assert_eq!(overlap_fraction(rw, 40.0, 39.2), 1.0);
        let band = overlap_fraction(rw, 40.0, 40.0);
        assert!(band > 0.0 && band < (rw / 40.0f64).powi(2), "{band}");
        assert_eq!(overlap_fraction(rw, 40.0, 40.8), 0.0);
    }

    #[test]
    fn overlap_of_equal_discs() {
        assert_eq!(overlap_fraction(40.0, 40.0, 0.0), 1.0);
        assert_eq!(overlap_fraction(40.0, 40.0, 80.0), 0.0);
        // Two unit discs one radius apart: lens = 2π/3 − √3/2.
        let want = (2.0 * PI / 3.0 - 3f64.sqrt() / 2.0) / PI;
        assert!((overlap_fraction(1.0, 1.0, 1.0) - want).abs() < 1e-12);
    }
}
