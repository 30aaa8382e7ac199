//! Progress of long work: one bar per training run (generation, model, steps/s, ETA) on a
//! terminal, plain log lines otherwise.
//!
//! Bars live in one process-wide [`MultiProgress`], so that runs trained concurrently (as
//! `windarena paper` does) each keep their own line. When stderr is not a terminal (CI, a
//! log file) the bars draw nothing and [`log`] falls back to `eprintln!`, so logs keep the
//! same content.

use indicatif::{MultiProgress, ProgressBar, ProgressState, ProgressStyle};
use std::sync::OnceLock;

fn multi() -> &'static MultiProgress {
    static MULTI: OnceLock<MultiProgress> = OnceLock::new();
    MULTI.get_or_init(MultiProgress::new)
}

/// Print one line of progress (above the bars on a terminal).
pub fn log(line: impl AsRef<str>) {
    let m = multi();
    if m.is_hidden() || m.println(line.as_ref()).is_err() {
        eprintln!("{}", line.as_ref());
    }
}

/// A bar for a run named `name` of `total` environment steps, `done` of them already done
/// (a resumed run). Its message says which generation and model is training.
pub fn run_bar(name: &str, total: u64, done: u64) -> ProgressBar {
    let bar = multi().add(ProgressBar::new(total.max(1)));
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix:>10} [{bar:28}] {percent:>3}% {msg:<16} {rate:>13} ETA {eta}",
        )
        .expect("the template is valid")
        .with_key("rate", |s: &ProgressState, w: &mut dyn std::fmt::Write| {
            let _ = write!(w, "{:.0} steps/s", s.per_sec());
        })
        .progress_chars("=> "),
    );
    bar.set_prefix(name.to_string());
    bar.set_position(done.min(total));
    bar.reset_eta();
    bar
}
