//! Uncorrelated Gaussian "turbulence" (DYNAMIKS' `RandomTurbulence`,
//! docs/turbulence.md#white-noise-inflow): every query returns fresh independent
//! N(0, σ_c²) values with σ = TI·U·(1, 0.8, 0.5). No spatial or temporal correlation, no grid,
//! no advection. The values come from one explicitly seeded ChaCha8 stream, so a run is
//! reproducible given the order of the queries (DYNAMIKS' numpy stream can only be matched
//! statistically).

use super::{check_non_negative, TurbulenceError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// White-noise inflow fluctuations with a fixed TI.
#[derive(Debug, Clone)]
pub struct RandomTurbulence {
    ti: f64,
    sigma: [f64; 3],
    rng: ChaCha8Rng,
}

impl RandomTurbulence {
    /// σ_v/σ_u and σ_w/σ_u of DYNAMIKS' `RandomTurbulence`.
    pub const COMPONENT_RATIOS: [f64; 3] = [1.0, 0.8, 0.5];

    /// Noise with turbulence intensity `ti` (≥ 0; 0 gives zeros) at mean speed `ws` (m/s,
    /// ≥ 0), drawn from a ChaCha8 stream seeded with `seed`.
    pub fn new(ti: f64, ws: f64, seed: u64) -> Result<Self, TurbulenceError> {
        check_non_negative("TI", ti)?;
        check_non_negative("wind speed", ws)?;
        Ok(RandomTurbulence {
            ti,
            sigma: Self::COMPONENT_RATIOS.map(|r| ti * ws * r),
            rng: ChaCha8Rng::seed_from_u64(seed),
        })
    }

    /// The next independent fluctuation (u, v, w) in m/s. Position and time do not matter.
    #[inline]
    pub fn next_velocity(&mut self) -> [f64; 3] {
        self.sigma.map(|s| {
            let z: f64 = self.rng.sample(StandardNormal);
            s * z
        })
    }

    /// Fills `out` with independent fluctuations, one per point, in order.
    pub fn fill(&mut self, out: &mut [[f64; 3]]) {
        for o in out {
            *o = self.next_velocity();
        }
    }

    /// The TI this noise was made for (DYNAMIKS hands it to the Ainslie model).
    pub fn ti(&self) -> f64 {
        self.ti
    }

    /// Standard deviations (σ_u, σ_v, σ_w) in m/s.
    pub fn sigma(&self) -> [f64; 3] {
        self.sigma
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_and_reproducibility() {
        let mut r = RandomTurbulence::new(0.1, 8.0, 5).unwrap();
        let n = 40_000;
        let mut v = vec![[0.0; 3]; n];
        r.fill(&mut v);
        for c in 0..3 {
            let mean = v.iter().map(|x| x[c]).sum::<f64>() / n as f64;
            let var = v.iter().map(|x| (x[c] - mean).powi(2)).sum::<f64>() / n as f64;
            let sigma = 0.8 * RandomTurbulence::COMPONENT_RATIOS[c];
            // 5 standard errors: mean σ/√n, std σ/√(2n)
            assert!(mean.abs() < 5.0 * sigma / (n as f64).sqrt(), "{c}: {mean}");
            assert!((var.sqrt() - sigma).abs() < 5.0 * sigma / (2.0 * n as f64).sqrt());
        }
        // consecutive values are uncorrelated
        let lag: f64 = v.windows(2).map(|w| w[0][0] * w[1][0]).sum::<f64>() / (n - 1) as f64;
        assert!(lag.abs() < 5.0 * 0.64 / (n as f64).sqrt());
        let mut a = RandomTurbulence::new(0.1, 8.0, 5).unwrap();
        assert_eq!(a.next_velocity(), v[0]);
        assert_ne!(a.next_velocity(), v[0]);
        let mut zero = RandomTurbulence::new(0.0, 8.0, 1).unwrap();
        assert_eq!(zero.next_velocity(), [0.0; 3]);
        assert!(RandomTurbulence::new(-0.1, 8.0, 1)
            .unwrap_err()
            .to_string()
            .contains("TI"));
    }
}
