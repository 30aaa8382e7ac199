//! Steady-state engineering wake model and yaw optimiser
//! (docs/physics.md#steady-state-the-wind-farm-model): the model WindGym's PyWake agent uses to
//! choose yaw setpoints, re-implemented from its description there.
//!
//! The model is composed the way PyWake composes it: a [`WakeDeficit`], a [`WakeDeflection`], an
//! [`AddedTurbulence`] model and two [`Superposition`]s, each a small trait object with one job,
//! held by a [`SteadyWakeModel`]. A [`SteadyFarm`] wires them over a [`Layout`] with
//! PropagateDownwind and reuses its buffers between evaluations. [`SerialRefine`] is the agent's
//! yaw optimiser (docs/physics.md#steady-state-serial-refine-yaw-optimiser).
//!
//! ```
//! use physics::{Layout, Turbine};
//! use physics::steady::{Inflow, SerialRefine, SteadyWakeModel};
//!
//! let model = SteadyWakeModel::pywake_default(Turbine::v80());
//! let mut farm = model.farm(Layout::paper(80.0));
//! let inflow = Inflow::new(6.5, 270.0); // TI 0.07, the agent's default
//! let aligned = farm.evaluate(&inflow, &[0.0, 0.0]).unwrap();
//! assert!((aligned - 433_854.26).abs() < 1.0); // docs/physics.md#c2-steady-state-aligned
//! let best = SerialRefine::default().optimize(&mut farm, &inflow).unwrap();
//! assert!((best.yaw_deg[0] - 20.625).abs() < 1e-9); // docs/physics.md#c4-serial-refine-optima
//! ```
//!
//! Units: m, m/s, W; the wind direction is meteorological (deg, 270 = from the west) and yaw is
//! in degrees at the public boundary ([`SteadyFarm::evaluate`]) and radians inside
//! ([`SteadyFarm::evaluate_rad`], [`WakeSource::yaw`]).
//!
//! [`Layout`]: crate::Layout

pub mod bench;
pub mod deficit;
pub mod deflection;
mod farm;
mod gamma_function;
mod model;
mod optimize;
pub mod superposition;
pub mod turbulence;

pub use deficit::{
    BastankhahGaussian, BlondelSuperGaussian2020, DeficitSample, WakeDeficit, WakeExpansion,
};
pub use deflection::{JimenezDeflection, NoDeflection, WakeDeflection};
pub use farm::{SteadyFarm, SteadyResult};
pub use gamma_function::{gamma, ln_gamma};
pub use model::SteadyWakeModel;
pub use optimize::{OptimizedPower, SerialRefine, YawOptimum};
pub use superposition::{LinearSum, SqrMaxSum, SquaredSum, Superposition};
pub use turbulence::{AddedTurbulence, CrespoHernandez, NoAddedTurbulence};

/// What the wake models need to know about the turbine shedding a wake, as the farm has computed it
/// when the wake is shed (docs/physics.md#steady-state-the-wind-farm-model).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WakeSource {
    /// Rotor diameter D (m).
    pub diameter: f64,
    /// Free-stream wind speed at the source (m/s).
    pub ws_ambient: f64,
    /// Effective (waked) wind speed at the source (m/s).
    pub ws_eff: f64,
    /// Ambient turbulence intensity at the source.
    pub ti_ambient: f64,
    /// Effective turbulence intensity at the source.
    pub ti_eff: f64,
    /// Yawed thrust coefficient CT(WS_eff, γ) (docs/physics.md#steady-state-the-v80-turbine).
    pub ct: f64,
    /// Yaw misalignment γ (rad); γ > 0 deflects the wake towards −hcw.
    pub yaw: f64,
}

/// Position of a destination relative to a source in the wind frame (m): `dw` downwind,
/// `hcw` horizontal crosswind (+ to the left looking downstream), `dh` vertical
/// (docs/physics.md#steady-state-the-wind-farm-model).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WakeOffset {
    /// Downwind distance (m).
    pub dw: f64,
    /// Horizontal crosswind distance (m).
    pub hcw: f64,
    /// Vertical distance (m).
    pub dh: f64,
}

/// Uniform inflow for a steady-state evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inflow {
    /// Free-stream wind speed (m/s), ≥ 0.
    pub ws: f64,
    /// Meteorological wind direction (deg): where the wind comes from, 270 = west.
    pub wd_deg: f64,
    /// Ambient turbulence intensity (fraction, e.g. 0.07), ≥ 0.
    pub ti: f64,
}

impl Inflow {
    /// The TI WindGym's PyWake agent optimises with
    /// (docs/physics.md#steady-state-serial-refine-yaw-optimiser: the env's 0.07).
    pub const PYWAKE_AGENT_TI: f64 = 0.07;

    /// Inflow with the PyWake agent's TI of 0.07.
    pub fn new(ws: f64, wd_deg: f64) -> Self {
        Self {
            ws,
            wd_deg,
            ti: Self::PYWAKE_AGENT_TI,
        }
    }

    /// The same inflow with another ambient TI.
    pub fn with_ti(self, ti: f64) -> Self {
        Self { ti, ..self }
    }

    /// Check the values are finite and non-negative where they must be.
    pub fn validate(&self) -> Result<(), SteadyError> {
        let bad = |field: &'static str, value: f64, reason: &'static str| {
            Err(SteadyError::InvalidInflow {
                field,
                value,
                reason,
            })
        };
        if !self.ws.is_finite() || self.ws < 0.0 {
            return bad("ws", self.ws, "must be a finite speed ≥ 0 m/s");
        }
        if !self.wd_deg.is_finite() {
            return bad("wd", self.wd_deg, "must be a finite direction in degrees");
        }
        if !self.ti.is_finite() || self.ti < 0.0 {
            return bad("ti", self.ti, "must be a finite intensity ≥ 0");
        }
        Ok(())
    }
}

/// Errors of steady-state evaluation and optimisation (bad inputs only; the physics itself does
/// not fail).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SteadyError {
    /// The yaw list does not have one entry per turbine.
    #[error("yaw list has {got} entries but the farm has {expected} turbines")]
    YawLength {
        /// Turbines in the farm.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A yaw value is NaN or infinite.
    #[error("yaw of turbine {index} is not a finite angle")]
    NonFiniteYaw {
        /// Turbine index.
        index: usize,
    },
    /// An inflow value is out of range.
    #[error("inflow {field} = {value} {reason}")]
    InvalidInflow {
        /// `ws`, `wd` or `ti`.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What it must be.
        reason: &'static str,
    },
    /// The optimiser settings are unusable.
    #[error("invalid yaw optimiser settings: {reason}")]
    InvalidOptimizer {
        /// What is wrong.
        reason: &'static str,
    },
}
