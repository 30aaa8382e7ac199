//! The Dynamic Wake Meandering simulator (physics-spec §1): DYNAMIKS 0.0.7 with the jDWM
//! Ainslie deficit and Hill-vortex particle motion, as WindGym runs it.
//!
//! - [`ainslie`]: the eddy-viscosity deficit profile each particle carries (§1.7);
//! - [`ainslie_batch`]: the same marching for many profiles at once, lane-parallel;
//! - [`induction`]: the radial induction a(r) that starts a profile (§1.3);
//! - [`particles`]: one turbine's particle train and its wake deficit at a point (§1.4–1.8);
//! - [`pchip`]: the wake-centre interpolation between particles (§1.8);
//! - [`rotor`]: the CGI-7 rotor-average nodes (§1.3);
//! - [`farm`]: the farm that wires them in the order of §1.12;
//! - [`flow`]: hub-height flow-field sampling for pictures.

pub mod ainslie;
pub mod ainslie_batch;
pub mod bench;
pub mod farm;
pub mod flow;
pub mod induction;
pub mod particles;
pub mod pchip;
pub mod rotor;

pub use farm::{DwmConfig, DwmError, DwmFarm, TurbineState};
pub use flow::FlowField;
