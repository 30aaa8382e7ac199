//! Shared helpers of the arena integration tests: running the binary, a tiny training run.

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

/// The arguments of `windarena train` of `method` for `generations` generations of `steps`
/// steps per model, in 2 environments × 512-step rollouts, with run seed `seed`, into `out`.
pub fn train_args(
    method: &str,
    generations: u32,
    steps: u32,
    seed: &str,
    out: &Path,
) -> Vec<String> {
    let (generations, steps) = (generations.to_string(), steps.to_string());
    [
        "train",
        "--method",
        method,
        "--generations",
        &generations,
        "--steps",
        &steps,
        "--n-envs",
        "2",
        "--n-steps",
        "512",
        "--seed",
        seed,
        "--out",
        out.to_str().expect("a UTF-8 path"),
    ]
    .map(String::from)
    .to_vec()
}

/// `windarena train` of `method` on a tiny budget (2 generations, one 2 × 512 rollout per
/// model) with run seed `seed` into `dir`.
pub fn train_tiny(method: &str, seed: &str, dir: &Path) -> Output {
    let args = train_args(method, 2, 1024, seed, dir);
    windarena(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

/// The mean and standard error (ddof 1) of `gains`, computed here independently of
/// `eval::gauntlet` so that a test can check the numbers a command reports.
pub fn mean_se(gains: &[f64]) -> (f64, f64) {
    let n = gains.len() as f64;
    let mean = gains.iter().sum::<f64>() / n;
    let var = gains.iter().map(|g| (g - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}
