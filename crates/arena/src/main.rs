//! The `windarena` binary.

use clap::Parser;

fn main() {
    let cli = arena::cli::Cli::parse();
    if let Err(e) = arena::run(cli) {
        // Bad input: one line naming the argument, exit code 2 (as clap does for its own).
        if let Some(u) = e.downcast_ref::<eval::error::UsageError>() {
            eprintln!("error: {u}");
            std::process::exit(2);
        }
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
