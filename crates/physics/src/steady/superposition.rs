//! Superposition models: how the contributions of several upstream wakes combine at one turbine
//! (docs/physics.md#steady-state-the-wind-farm-model,
//! docs/physics.md#steady-state-superposition-and-rotor-averaging).
//!
//! The farm calls a deficit superposition with the deficits (m/s) and subtracts the result
//! from the free stream, and a turbulence superposition with the ambient TI first followed by
//! the added intensities, which gives the effective TI.

/// Combines per-wake contributions at one destination.
pub trait Superposition: Send + Sync + std::fmt::Debug {
    /// The combined value of `parts` (each ≥ 0). For turbulence `parts[0]` is the ambient TI and
    /// the rest are the wake-added intensities; for deficits all parts are deficits.
    fn combine(&self, parts: &[f64]) -> f64;
}

/// Plain sum: the total deficit is Σ deficits (PyWake `LinearSum`, the default of
/// `Blondel_Cathelain_2020`, docs/physics.md#steady-state-superposition-and-rotor-averaging).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LinearSum;

impl Superposition for LinearSum {
    fn combine(&self, parts: &[f64]) -> f64 {
        parts.iter().sum()
    }
}

/// Root of the sum of squares, √Σ vᵢ² (PyWake `SquaredSum`, used by its NOJ model,
/// docs/physics.md#steady-state-other-models).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SquaredSum;

impl Superposition for SquaredSum {
    fn combine(&self, parts: &[f64]) -> f64 {
        parts.iter().map(|v| v * v).sum::<f64>().sqrt()
    }
}

/// √(v₀² + maxᵢ₌₁ vᵢ²): the first part (the ambient TI) combined in quadrature with the strongest
/// of the rest (PyWake `SqrMaxSum`, CrespoHernandez's default,
/// docs/physics.md#steady-state-the-wind-farm-model).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SqrMaxSum;

impl Superposition for SqrMaxSum {
    fn combine(&self, parts: &[f64]) -> f64 {
        match parts.split_first() {
            None => 0.0,
            Some((first, rest)) => {
                let max = rest.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                first.hypot(max)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combinations() {
        assert_eq!(LinearSum.combine(&[1.0, 2.0, 0.5]), 3.5);
        assert_eq!(LinearSum.combine(&[]), 0.0);
        assert!((SquaredSum.combine(&[3.0, 4.0]) - 5.0).abs() < 1e-15);
        assert!((SqrMaxSum.combine(&[0.07, 0.1, 0.1488, 0.02]) - 0.164_42).abs() < 5e-5);
        assert_eq!(SqrMaxSum.combine(&[0.07]), 0.07);
    }
}
