//! windarena's command line (`arena` in docs/architecture.md#crates): the clap interface and
//! one module per command, wiring the libraries below (`report`, `train`, `eval`, `figures`),
//! plus the `paper` pipeline.

pub mod cli;
pub mod commands;

pub use eval::{error, usage};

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
        Command::Audit(a) => commands::audit::run(&a),
        Command::Guard(a) => commands::guard::run(&a),
        Command::Report(a) => commands::report::run(&a),
        Command::Bench(a) => commands::bench::run(&a),
        Command::Paper(a) => commands::paper::run(&a),
        Command::Assemble(a) => commands::assemble::run(&a),
    }
}
