//! The farm-control environment of windarena (`env` in docs/architecture.md#crates): a DWM farm
//! controlled by the protagonist and its zero-yaw baseline twin in the same inflow, the power-gain
//! reward, sensors and their error models, the two-player protagonist/adversary step, expert agents
//! and vectorised environments. It knows no neural network: policies enter through [`Policy`].
//!
//! The path of one agent step: action → [`TwinFarm`] (both farms, 2 DWM steps) → true
//! readings → [`ErrorModel`] (corrupts each reading once) → [`History`] → observation
//! (88 values for 2 turbines, layout in [`observation`]) and reward.
//!
//! ```
//! use env::{EnvConfig, FarmEnv, InflowConfig, Procedural, PyWakeExpert, Expert};
//! use physics::{Layout, Turbine};
//!
//! let config = EnvConfig { inflow: InflowConfig::fixed(6.5, 270.0), episode_steps: 20, ..EnvConfig::default() };
//! let mut env = FarmEnv::new(Turbine::v80(), Layout::paper(80.0), config, Procedural::paper()).unwrap();
//! let mut expert = PyWakeExpert::new(Turbine::v80(), Layout::paper(80.0), env.max_yaw_change_deg());
//! let (obs, mut info) = env.reset(Some(1)).unwrap();
//! assert_eq!(obs.len(), 88);
//! let mut action = [0.0f32; 2];
//! loop {
//!     expert.act(&info, &mut action);
//!     let r = env.step(&action).unwrap();
//!     assert!(r.obs.iter().all(|v| (-1.0..=1.0).contains(v)));
//!     info = r.info;
//!     if r.truncated { break; }
//! }
//! assert!(env.step(&action).is_err()); // the episode is over: reset first
//! ```

pub mod adversary;
pub mod attacks;
pub mod bench;
pub mod config;
pub mod config_error;
pub mod environment;
pub mod episode;
pub mod error_config;
pub mod error_models;
pub mod experts;
pub mod farm_env;
pub mod observation;
pub mod policy;
pub mod reward;
pub mod sensing;
pub mod snapshot;
pub mod twin;
pub mod two_player;
pub mod wd_estimate;
pub mod wd_schedule;
pub mod white_box;
pub mod zoo;

pub use adversary::{Adversarial, PolicyAdversary};
pub use attacks::{AttackKind, ScriptedAttack};
pub use config::{EnvConfig, InflowConfig};
pub use config_error::ConfigError;
pub use environment::{EnvError, Environment, StepInfo, StepResult};
pub use episode::{run_episode, run_expert, run_policy, EpisodeTrace, STANDARD_INFLOWS};
pub use error_config::{ErrorConfig, ErrorStart, SignalError};
pub use error_models::{Clean, EnvRng, ErrorModel, Procedural};
pub use experts::{Expert, FixedPlan, Greedy, PlanSearch, PyWakeExpert, TrackingOracle};
pub use farm_env::FarmEnv;
pub use observation::{
    observation_index, observation_len, windgym_order, History, ObservationLayout,
    ObservationScale, Reading, Signal, N_SIGNALS,
};
pub use policy::{ConstantPolicy, FnPolicy, Policy};
pub use reward::RewardWindow;
pub use sensing::{observation_radii, ObservationPreview};
pub use snapshot::{EnvSnapshot, RngState};
pub use twin::{BaselineTracker, TurbineStep, TwinConfig, TwinError, TwinFarm, TwinStep};
pub use two_player::{
    AgainstAdversary, AgainstProtagonist, AgainstZoo, FrozenProtagonist, TwoPlayerFarmEnv,
    TwoPlayerStep,
};
pub use wd_estimate::WdEwma;
pub use wd_schedule::{
    constant_evaluation_set, turning_evaluation_set, TurningCase, WdSchedule, EXCERPT_NAMES,
};
pub use white_box::{Differentiable, WhiteBoxAttack, WhiteBoxKind};
pub use zoo::Zoo;
