//! Wake deficit models: how much a source turbine slows the flow at a point behind it.
//!
//! Each model is one file implementing [`WakeDeficit`]; the farm model
//! ([`SteadyFarm`](super::SteadyFarm)) only calls the trait, so adding a model touches one new
//! file plus its `pub use` line here.

mod bastankhah;
mod blondel;

pub use bastankhah::{BastankhahGaussian, WakeExpansion};
pub use blondel::BlondelSuperGaussian2020;

use super::{WakeOffset, WakeSource};

/// The deficit at one point and the wake radius an added-turbulence model needs there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeficitSample {
    /// Velocity deficit (m/s), ≥ 0; subtracted from the free stream by the superposition.
    pub deficit: f64,
    /// Wake radius handed to the added-turbulence model, in the units that model's overlap factor
    /// receives (see [`BlondelSuperGaussian2020::wake_radius_in_diameters`] for the PyWake quirk,
    /// docs/physics.md#steady-state-super-gaussian-deficit and
    /// docs/physics.md#steady-state-crespo-hernandez-added-turbulence).
    pub wake_radius: f64,
}

/// A steady-state wake deficit model (PyWake's `WakeDeficitModel`,
/// docs/physics.md#steady-state-super-gaussian-deficit).
pub trait WakeDeficit: Send + Sync + std::fmt::Debug {
    /// Deficit of `source`'s wake at `at` (wind frame, m, the crosswind offsets already
    /// deflected), and the wake radius there. Points upstream of the source get no deficit.
    fn evaluate(&self, source: &WakeSource, at: &WakeOffset) -> DeficitSample;
}
