//! One module per subcommand.

pub mod bench;
pub mod farm;
pub mod optimize;
pub mod paper;
pub mod simulate;
pub mod steady;
