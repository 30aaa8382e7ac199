//! The farm-control environment of windarena (DESIGN §2 `env`): a DWM farm controlled by the
//! protagonist and its zero-yaw baseline twin in the same inflow, the power-gain reward,
//! sensors and their error models, and expert agents. It knows no neural network.

pub mod reward;
pub mod twin;

pub use reward::RewardWindow;
pub use twin::{TurbineStep, TwinConfig, TwinError, TwinFarm, TwinStep};
