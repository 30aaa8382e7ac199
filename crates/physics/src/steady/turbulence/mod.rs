//! Wake-added turbulence models: how much turbulence a source's wake adds at a destination.
//!
//! The added intensities from all upstream sources are combined with the ambient TI by the farm's
//! turbulence [`Superposition`](super::Superposition)
//! (docs/physics.md#steady-state-the-wind-farm-model,
//! docs/physics.md#steady-state-crespo-hernandez-added-turbulence). The effective TI matters
//! because the deficit model grows waked turbines' wakes with it.

mod crespo;

pub use crespo::{overlap_fraction, CrespoHernandez};

use super::{WakeOffset, WakeSource};

/// A wake-added turbulence model (PyWake's `TurbulenceModel`,
/// docs/physics.md#steady-state-crespo-hernandez-added-turbulence).
pub trait AddedTurbulence: Send + Sync + std::fmt::Debug {
    /// Added turbulence intensity (≥ 0) from `source`'s wake at `at` (offsets already
    /// deflected), given the deficit model's `wake_radius` there and the destination rotor
    /// diameter `dst_diameter` (m).
    fn added_ti(
        &self,
        source: &WakeSource,
        at: &WakeOffset,
        wake_radius: f64,
        dst_diameter: f64,
    ) -> f64;
}

/// No wake-added turbulence: every turbine sees the ambient TI.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NoAddedTurbulence;

impl AddedTurbulence for NoAddedTurbulence {
    fn added_ti(&self, _: &WakeSource, _: &WakeOffset, _: f64, _: f64) -> f64 {
        0.0
    }
}
