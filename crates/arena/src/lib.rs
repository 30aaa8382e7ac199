//! windarena's experiments, evaluation, reports and command line (`arena` in
//! docs/architecture.md#crates).

pub mod cli;
pub mod commands;
pub mod error;
pub mod figures;
pub mod learn;
pub mod progress;
pub mod replicates;
pub mod run_dir;
pub mod stats;
pub mod train;

use anyhow::Result;
use cli::{Cli, Command};

/// Run a parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Steady(a) => commands::steady::run(&a),
        Command::Optimize(a) => commands::optimize::run(&a),
        Command::Simulate(a) => commands::simulate::run(&a),
        Command::Train(a) => commands::train::run(&a),
        Command::Gauntlet(a) => commands::gauntlet::run(&a),
        Command::Compare(a) => commands::compare::run(&a),
        Command::Exploit(a) => commands::exploit::run(&a),
        Command::Report(a) => commands::report::run(&a),
        Command::Bench(a) => commands::bench::run(&a),
        Command::Paper(a) => commands::paper::run(&a),
    }
}
