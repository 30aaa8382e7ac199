//! The integration tests of `windarena-physics`, one module per topic, built as one test binary (a
//! file there is built only once it is named below): each test binary links the whole dependency
//! graph at the release profile, and one per crate instead of one per file (7 binaries, not 58)
//! builds the suite about 15 % faster from clean (2026-12-25, 2 cores). One module's tests: `cargo
//! test --release -p windarena-physics --test physics_tests <module>::`.
//!
//! Proptest keeps a module's failing cases in `tests/proptest-regressions/<module>.txt` (its
//! default for a source file beside a `main.rs`).

mod alloc_count;

mod dwm_added_turbulence;
mod dwm_configured_turbulence;
mod dwm_dynamiks_added_turbulence;
mod dwm_dynamiks_turbulence;
mod dwm_dynamiks_wind_direction;
mod dwm_memory;
mod dwm_properties;
mod dwm_reference;
mod dwm_turbulence;
mod no_allocation;
mod steady_properties;
mod steady_reference;
