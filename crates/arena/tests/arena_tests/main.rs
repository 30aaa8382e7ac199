//! The integration tests of `windarena`, one module per topic, built as one test binary (a file
//! there is built only once it is named below): each test binary links the whole dependency graph
//! at the release profile, and one per crate instead of one per file (7 binaries, not 58) builds
//! the suite about 15 % faster from clean (2026-12-25, 2 cores). One module's tests: `cargo test
//! --release -p windarena --test arena_tests <module>::`.

mod common;

mod architecture;
mod audit;
mod cli;
mod exploit;
mod guard;
mod larger_farm;
mod nash;
mod paper_quick;
mod readme;
mod recurrent_run;
mod replicates;
mod resume;
mod run_dir;
mod sa_ppo_rows;
mod train_gauntlet;
mod turbulence_cli;
mod turning_run;
mod wind_direction_cli;
