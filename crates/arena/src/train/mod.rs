//! Co-training of protagonists and adversaries (docs/decisions.md#arms-race-and-ssp), and the
//! gauntlet that scores every protagonist of a run against every environment of it.

pub mod compare;
pub mod exploit;
pub mod frozen;
pub mod gauntlet;
pub mod meta_game;
pub mod nash;
pub mod paradigm;

pub use frozen::Frozen;
pub use paradigm::{
    read_run_config, run_config, run_farm, train_run, FarmLayout, Method, RunConfig, RunFarm,
    RunSummary,
};
