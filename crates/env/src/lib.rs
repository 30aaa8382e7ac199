//! The farm-control environment of windarena (DESIGN §2 `env`): a DWM farm controlled by the
//! protagonist and its zero-yaw baseline twin in the same inflow, the power-gain reward,
//! sensors and their error models, and expert agents. It knows no neural network.

pub mod bench;
pub mod config;
pub mod error_models;
pub mod experts;
pub mod farm_env;
pub mod observation;
pub mod policy;
pub mod reward;
pub mod twin;
pub mod two_player;
pub mod vec_env;

pub use config::ConfigError;
pub use error_models::{
    Adversarial, Clean, EnvRng, ErrorConfig, ErrorModel, PolicyAdversary, Procedural, SignalError,
    Zoo,
};
pub use experts::{Expert, Greedy, PyWakeExpert};
pub use farm_env::{EnvConfig, EnvError, Environment, FarmEnv, InflowConfig, StepInfo, StepResult};
pub use observation::{
    observation_index, observation_len, windgym_order, History, ObservationScale, Reading, Signal,
    N_SIGNALS,
};
pub use policy::{ConstantPolicy, FnPolicy, Policy};
pub use reward::RewardWindow;
pub use twin::{TurbineStep, TwinConfig, TwinError, TwinFarm, TwinStep};
pub use two_player::{
    AgainstAdversary, AgainstProtagonist, AgainstZoo, TwoPlayerFarmEnv, TwoPlayerStep,
};
pub use vec_env::{VecEnv, VecStep};
