//! The `windarena` binary.

use clap::Parser;

fn main() {
    restore_sigpipe();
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

/// Rust ignores SIGPIPE, so a write to a closed pipe (`windarena gauntlet … | head`) fails and
/// `println!` panics. Restoring the default action ends the process quietly instead, as other
/// Unix tools do.
#[cfg(unix)]
fn restore_sigpipe() {
    // SAFETY: called first thing in `main`, before any other thread exists; SIG_DFL is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

#[cfg(not(unix))]
fn restore_sigpipe() {}
