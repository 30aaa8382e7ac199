//! Shared helpers of the arena integration tests: running the binary, a tiny training run.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

/// Run the `windarena` binary with `args`.
pub fn windarena(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_windarena"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Assert that a run succeeded, showing its stderr if not.
pub fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `windarena train` of `method` on a tiny budget (2 generations, one 2 × 512 rollout per
/// model) with run seed `seed` into `dir`.
pub fn train_tiny(method: &str, seed: &str, dir: &Path) -> Output {
    windarena(&[
        "train",
        "--method",
        method,
        "--generations",
        "2",
        "--steps",
        "1024",
        "--n-envs",
        "2",
        "--n-steps",
        "512",
        "--seed",
        seed,
        "--out",
        dir.to_str().expect("a UTF-8 path"),
    ])
}
