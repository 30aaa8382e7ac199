//! One module per subcommand, and `farm_args`: the farm arguments several of them share, turned
//! into physics inputs.

pub mod assemble;
pub mod audit;
pub mod bench;
pub mod bench_robustness;
pub mod compare;
pub mod exploit;
pub mod farm_args;
pub mod gauntlet;
pub mod guard;
pub mod optimize;
pub mod paper;
pub mod report;
pub mod simulate;
pub mod steady;
pub mod train;
