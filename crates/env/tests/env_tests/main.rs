//! The integration tests of `windarena-env`, one module per topic, built as one test binary (a file
//! there is built only once it is named below): each test binary links the whole dependency graph
//! at the release profile, and one per crate instead of one per file (7 binaries, not 58) builds
//! the suite about 15 % faster from clean (2026-12-25, 2 cores). One module's tests: `cargo test
//! --release -p windarena-env --test env_tests <module>::`.

mod common;

mod anchor;
mod attacks;
mod blind;
mod config_file;
mod experts;
mod larger_farms;
mod observation_radii;
mod properties;
mod stateful_policy;
mod step_paths;
mod threat_model;
mod turbulence;
mod turning_wind;
mod vec_env;
mod white_box;
mod windgym_reference;
