//! Small tasks written here to test and benchmark the learner (no wind physics).

pub mod pendulum;

pub use pendulum::Pendulum;
