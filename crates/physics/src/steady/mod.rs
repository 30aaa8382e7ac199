//! Steady-state engineering wake model (physics-spec §2). Under construction.
