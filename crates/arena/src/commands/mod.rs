//! One module per subcommand.

pub mod bench;
pub mod compare;
pub mod exploit;
pub mod farm;
pub mod gauntlet;
pub mod optimize;
pub mod paper;
pub mod report;
pub mod simulate;
pub mod steady;
pub mod train;
