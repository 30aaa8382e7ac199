//! windarena's evaluation library (docs/architecture.md#crates): what a run directory records
//! ([`run_dir`]), how a policy is learned ([`learn`]), and how protagonists are scored: the
//! gauntlet, best responses ([`exploit`]), the cross-method comparison with its scripted attacks
//! and bounds ([`compare`]), the guard that deploys a run's controller or the sensor-blind plan
//! by their worst cases ([`guard`]), the matrix-game solver ([`nash`]) and the statistics.

pub mod audit;
pub mod compare;
pub mod csv_table;
pub mod error;
pub mod exploit;
pub mod frozen;
pub mod gauntlet;
pub mod guard;
pub mod learn;
pub mod markdown;
pub mod nash;
pub mod progress;
pub mod run_dir;
pub mod stats;
pub mod summary;

pub use frozen::Frozen;
pub use run_dir::{
    read_run_config, run_config, run_farm, FarmLayout, Method, ModelId, RunConfig, RunFarm,
    RunManifest,
};
