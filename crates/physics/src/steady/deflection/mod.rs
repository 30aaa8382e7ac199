//! Wake deflection models: where a yawed turbine's wake centre lies behind it.
//!
//! A model shifts the destination's crosswind offsets relative to the source so that the deficit
//! and added-turbulence models, which assume a straight wake, see the offset to the deflected wake
//! centre (docs/physics.md#steady-state-the-wind-farm-model,
//! docs/physics.md#steady-state-jimenez-deflection).

mod jimenez;

pub use jimenez::JimenezDeflection;

use super::{WakeOffset, WakeSource};

/// A steady-state wake deflection model (PyWake's `DeflectionModel`,
/// docs/physics.md#steady-state-jimenez-deflection).
pub trait WakeDeflection: Send + Sync + std::fmt::Debug {
    /// The offset of `at` from `source`'s deflected wake centre: `dw` unchanged, `hcw` and `dh`
    /// shifted.
    fn deflect(&self, source: &WakeSource, at: &WakeOffset) -> WakeOffset;
}

/// Straight wakes: the offset is returned unchanged.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NoDeflection;

impl WakeDeflection for NoDeflection {
    fn deflect(&self, _source: &WakeSource, at: &WakeOffset) -> WakeOffset {
        *at
    }
}
