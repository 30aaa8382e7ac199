//! windarena's co-training (docs/decisions.md#arms-race-and-ssp): the paradigms that train
//! protagonists and adversaries generation by generation ([`paradigm`]), and the Nash meta-game
//! that weights the zoo ([`meta_game`]), several paradigms of one seed trained side by side
//! ([`concurrent`]), and seed replicates of them ([`replicates`]).

pub mod concurrent;
pub mod meta_game;
pub mod paradigm;
pub mod replicates;

pub use concurrent::train_concurrently;
pub use paradigm::{train_run, RunSummary};
