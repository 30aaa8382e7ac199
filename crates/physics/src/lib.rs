//! Wind-farm physics for windarena: turbines, layouts, the steady-state Gaussian wake model
//! with its yaw optimiser (PyWake-style), and the Dynamic Wake Meandering (DWM) simulator
//! (DYNAMIKS-style), plus flow-field sampling for pictures. The DWM runs in the turbulent
//! inflow fields of the `turbulence` crate (windarena-turbulence: Mann boxes as hipersim makes
//! them, HAWC2 box files, frozen advection, white noise; `docs/turbulence.md`), placed for a
//! farm by `dwm::inflow`.
//!
//! Everything is in SI units (m, s, m/s, W) and radians; degrees appear only where the
//! field's conventions put them (meteorological wind direction at the API boundary).
//! The equations and constants are those of `docs/physics.md`; each is cited by its heading
//! where it is used.

pub mod dwm;
pub mod layout;
pub mod steady;
pub mod timing;
pub mod turbine;

pub use layout::{Layout, LayoutError};
pub use steady::{Inflow, SerialRefine, SteadyFarm, SteadyResult, SteadyWakeModel, YawOptimum};
pub use turbine::{ct2a_madsen, Turbine, TurbineError};
