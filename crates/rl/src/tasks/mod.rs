//! Small tasks written here to test and benchmark the learner (no wind physics).

pub mod duel;
pub mod pendulum;

pub use duel::TrackingDuel;
pub use pendulum::Pendulum;
