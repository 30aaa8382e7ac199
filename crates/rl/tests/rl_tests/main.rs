//! The integration tests of `windarena-rl`, one module per topic, built as one test binary (a file
//! there is built only once it is named below): each test binary links the whole dependency graph
//! at the release profile, and one per crate instead of one per file (7 binaries, not 58) builds
//! the suite about 15 % faster from clean (2026-12-25, 2 cores). One module's tests: `cargo test
//! --release -p windarena-rl --test rl_tests <module>::`.

mod common;

mod golden;
mod gradcheck;
mod gru;
mod recurrent;
mod sa_ppo;
mod sb3_import;
mod training;
mod two_player;
