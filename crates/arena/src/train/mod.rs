//! Co-training of protagonists and adversaries (DESIGN §1 "Arms Race / SSP"), and the
//! gauntlet that scores every protagonist of a run against every environment of it.

pub mod compare;
pub mod exploit;
pub mod frozen;
pub mod gauntlet;
pub mod meta_game;
pub mod nash;
pub mod paradigm;

pub use frozen::Frozen;
pub use paradigm::{run_layout, train_run, FarmLayout, Method, RunConfig, RunSummary};
