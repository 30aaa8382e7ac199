//! windarena-turbulence: turbulent inflow fields, a Rust counterpart of hipersim 0.1.22 that
//! is usable without the rest of windarena (it depends on no other windarena crate;
//! docs/turbulence.md). It makes Mann (1994, 1998) turbulence boxes as hipersim generates them,
//! reads and writes HAWC2 binary box files, samples a box trilinearly with per-axis
//! Repeat/Mirror bounds, advects it as a frozen (Taylor) field as DYNAMIKS 0.0.7 does, and
//! makes uncorrelated white noise (DYNAMIKS' `RandomTurbulence`). windarena's physics feeds
//! these fields to its DWM simulator.
//!
//! - [`spectrum`]: the spectral tensor and its square root, the analytic one-point spectra and
//!   the theoretical TI of a box band ([`MannSpectrum`]);
//! - [`field`]: box storage, boundaries, interpolation, scaling to a TI, [`FrozenField`];
//! - [`mann`]: the wavenumber grid with the low-wavenumber correction, and the seeded
//!   generator [`generate_mann`];
//! - [`box_spectra`]: the one-point spectra of a box and their exact expectation;
//! - [`hawc2`]: reading and writing HAWC2 binary boxes;
//! - [`random`]: uncorrelated white noise, [`RandomTurbulence`];
//! - [`config`]: the configured inflow of a farm ([`TurbulenceConfig`], windarena's
//!   `twin.dwm.turbulence`) and its per-episode realisations;
//! - [`shared`]: one box per description, shared by every user in the process;
//! - [`memory`]: the host's memory, so that a box too large for it is refused before it is
//!   made (windarena's other crates use it for farms and benchmarks too).
//!
//! The modules form a DAG: `spectrum` ← `field` ← `mann` ← `box_spectra`, `config`, `shared`;
//! `hawc2` and `random` need only `field` and this file.
//!
//! Conventions: SI units (m, s, m/s; wavenumbers in rad/m); the box frame has grid point
//! (i, j, k) at (i·dx, j·dy, k·dz) with x downstream, y to the left looking downstream and z
//! up; values are the fluctuations only (no mean wind), stored as `f32` like hipersim's boxes,
//! and sampled in `f64`.
//!
//! Reference tests (`tests/turbulence_tests/reference.rs`, against hipersim 0.1.22 numbers in
//! `tests/data/`, made by `tools/reference/mann_reference.py`): hipersim's square-root tensor
//! with its low-wavenumber correction, the expected box spectra built from it, the analytic
//! one-point spectra and the theoretical TI (`spectrum_TI`) of several boxes, a hipersim HAWC2
//! box read and sampled in and far outside its grid under each bounds choice, and its one-point
//! spectra, all to float tolerances; generated boxes, which cannot be hipersim's bit for bit (it
//! draws from numpy's PCG64), statistically: seed-mean spectra and σ_u, σ_v/σ_u, σ_w/σ_u, ρ_uw
//! against the exact expectation and against hipersim's seed means.
//! `tests/turbulence_tests/properties.rs` checks invariants (TI scaling, symmetries, sampling,
//! bounds, advection, HAWC2 round trips).

pub mod box_spectra;
pub mod config;
pub mod field;
pub mod hawc2;
pub mod mann;
pub mod memory;
pub mod random;
pub mod shared;
pub mod spectrum;

pub use box_spectra::{expected_box_spectra, one_point_spectra, OnePointSpectra};
pub use config::{
    AddedTurbulenceKind, Realisation, TurbulenceConfig, TurbulenceConfigError, TurbulenceKind,
};
pub use field::{Boundary, FrozenField, TurbulenceBox};
pub use mann::{generate_mann, MannGrid, MannParams};
pub use random::RandomTurbulence;
pub use shared::{shared_hawc2, shared_mann};
pub use spectrum::MannSpectrum;

use std::path::PathBuf;

/// Why a turbulence parameter, box or file was refused. Each variant names what was wrong.
#[derive(Debug, thiserror::Error)]
pub enum TurbulenceError {
    /// A physical parameter that must be positive (length scale, spacing, αε, TI, speed) is
    /// zero, negative or not finite.
    #[error("{name} must be positive and finite, got {value}")]
    NotPositive { name: &'static str, value: f64 },
    /// A parameter that may be zero (Γ, a noise TI) is negative or not finite.
    #[error("{name} must be non-negative and finite, got {value}")]
    Negative { name: &'static str, value: f64 },
    /// A value that may have any sign (an offset) is not finite.
    #[error("{name} must be finite, got {value}")]
    NotFinite { name: &'static str, value: f64 },
    /// A grid size is too small for what it is used for.
    #[error("grid size n{axis} = {value} is too small: at least {min} points are needed here")]
    GridTooSmall {
        axis: char,
        value: usize,
        min: usize,
    },
    /// Mirror bounds fold between the first and the last point, so they need two.
    #[error("Mirror bounds on axis {axis} need at least 2 points, the grid has {n}")]
    MirrorTooShort { axis: char, n: usize },
    /// The FFT grid (after doubling) must have an even number of points on every axis.
    #[error("grid size n{axis} = {value} must be even (or doubled) for the Mann FFT")]
    OddGrid { axis: char, value: usize },
    /// The grid has more points than memory can address.
    #[error("grid {n:?} is too large")]
    GridTooLarge { n: [usize; 3] },
    /// Making or reading the box would need more memory than the host has available.
    #[error("a box of {n:?} points needs about {need} of memory, more than the {available} available; choose a smaller or coarser grid")]
    OutOfMemory {
        n: [usize; 3],
        need: String,
        available: String,
    },
    /// A component array does not hold nx·ny·nz values.
    #[error("component {component} has {len} values, the grid {n:?} needs {expected}")]
    LengthMismatch {
        component: char,
        len: usize,
        n: [usize; 3],
        expected: usize,
    },
    /// A HAWC2 box file does not hold exactly nx·ny·nz float32 values.
    #[error(
        "HAWC2 box file {path} has {bytes} bytes, the grid {n:?} needs nx·ny·nz·4 = {expected}"
    )]
    FileSize {
        path: PathBuf,
        bytes: u64,
        n: [usize; 3],
        expected: u64,
    },
    /// A file could not be opened, read or written.
    #[error("cannot {action} {path}: {source}")]
    Io {
        action: &'static str,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Theoretical TI and TI scaling need the Mann parameters of the box.
    #[error("the box carries no Mann spectral parameters (alpha_epsilon, L, Gamma), so {what} is undefined")]
    NoSpectrum { what: &'static str },
    /// A request the implementation does not cover (named in `what`).
    #[error("{what}")]
    Unsupported { what: &'static str },
}

/// `Ok` if `value` is finite and > 0, else [`TurbulenceError::NotPositive`] naming it (public
/// so that code built on these fields, such as windarena's wake-added turbulence, checks its
/// parameters the same way).
pub fn check_positive(name: &'static str, value: f64) -> Result<(), TurbulenceError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(TurbulenceError::NotPositive { name, value })
    }
}

/// `Ok` if `value` is finite and ≥ 0, else [`TurbulenceError::Negative`] naming it.
pub fn check_non_negative(name: &'static str, value: f64) -> Result<(), TurbulenceError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(TurbulenceError::Negative { name, value })
    }
}

/// nx·ny·nz, refusing zero sizes and overflow.
pub(crate) fn grid_len(n: [usize; 3]) -> Result<usize, TurbulenceError> {
    for (a, &v) in n.iter().enumerate() {
        if v == 0 {
            return Err(TurbulenceError::GridTooSmall {
                axis: AXES[a],
                value: v,
                min: 1,
            });
        }
    }
    n[0].checked_mul(n[1])
        .and_then(|p| p.checked_mul(n[2]))
        .filter(|&p| p <= isize::MAX as usize / 8)
        .ok_or(TurbulenceError::GridTooLarge { n })
}

/// Axis names for messages.
pub(crate) const AXES: [char; 3] = ['x', 'y', 'z'];
