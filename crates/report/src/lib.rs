//! windarena's reports (docs/architecture.md#crates): what the evaluation's results mean and
//! the files that show them, as a library that the command line and the Python bindings both
//! call. The report of trained runs, gauntlets to comparison ([`runs`]); one comparison's files
//! ([`comparison`]); one replicate's headline rows and `comparison/headline.json`
//! ([`headline`]); their statistics over seed replicates ([`replicates`]), also from headline
//! files written anywhere ([`assemble`]); and how far the best responses had converged
//! ([`br_convergence`]).
//!
//! It sits above `train` (a report trains the best responses it needs and shows the Nash
//! meta-game of a run) and below the binary, which keeps argument parsing and printing.

pub mod assemble;
pub mod audit;
pub mod br_convergence;
pub mod comparison;
pub mod headline;
pub mod replicates;
pub mod runs;
