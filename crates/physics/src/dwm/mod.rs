//! The Dynamic Wake Meandering simulator (docs/physics.md#dwm-configuration): DYNAMIKS 0.0.7
//! with the jDWM Ainslie deficit and Hill-vortex particle motion, as WindGym runs it.
//!
//! - [`added_turbulence`]: DYNAMIKS' wake-added turbulence models
//!   (docs/turbulence.md#wake-added-turbulence);
//! - [`ainslie`]: the eddy-viscosity deficit profile each particle carries
//!   (docs/physics.md#dwm-ainslie-deficit);
//! - [`ainslie_batch`]: the same marching for many profiles at once, lane-parallel;
//! - [`inflow`]: turbulent inflow fields a farm can sample and the particle low-pass filter
//!   (docs/turbulence.md#the-dwm-coupling);
//! - [`induction`]: the radial induction a(r) that starts a profile
//!   (docs/physics.md#radial-induction-profile);
//! - [`particles`]: one turbine's particle train and its wake deficit at a point
//!   (docs/physics.md#dwm-particles-and-the-ring-buffer to
//!   docs/physics.md#dwm-wake-of-one-turbine-at-a-point-set);
//! - [`pchip`]: the wake-centre interpolation between particles
//!   (docs/physics.md#wake-centre-by-pchip);
//! - [`rotor`]: the CGI-7 rotor-average nodes (docs/physics.md#rotor-average-cgi-7);
//! - [`farm`]: the farm that wires them in the order of
//!   docs/physics.md#dwm-order-of-operations-in-one-step;
//! - [`flow`]: hub-height flow-field sampling for pictures;
//! - [`wind_direction`]: a wind direction that turns within an episode (DYNAMIKS'
//!   `MetmastSite`: the turning frame and the tilt; docs/physics.md#dwm-a-turning-wind).

pub mod added_turbulence;
pub mod ainslie;
pub mod ainslie_batch;
pub mod bench;
pub mod farm;
pub mod flow;
pub mod induction;
pub mod inflow;
pub mod particles;
pub mod pchip;
pub mod rotor;
pub mod wind_direction;

pub use added_turbulence::AddedTurbulence;
pub use farm::{DwmConfig, DwmError, DwmFarm, TurbineState};
pub use flow::FlowField;
pub use inflow::TurbulentInflow;
pub use wind_direction::{SeriesError, WdTable, WindDirectionSeries, YawFrame};
