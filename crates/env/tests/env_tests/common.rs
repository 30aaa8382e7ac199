//! Shared helpers of the env integration tests: a few environment builders (the reference
//! data comes from the `testdata` crate).

use env::{Clean, EnvConfig, FarmEnv, InflowConfig};
use physics::{Layout, Turbine};

/// The paper's 2-turbine farm with a fixed inflow and the given episode length.
pub fn config(ws: f64, wd: f64, steps: usize) -> EnvConfig {
    EnvConfig {
        inflow: InflowConfig::fixed(ws, wd),
        episode_steps: steps,
        ..EnvConfig::default()
    }
}

/// A clean paper env.
pub fn clean_env(config: EnvConfig) -> FarmEnv<Clean> {
    FarmEnv::new(Turbine::v80(), Layout::paper(80.0), config, Clean::new()).unwrap()
}
