//! Wake-added turbulence (docs/turbulence.md#wake-added-turbulence): DYNAMIKS 0.0.7's
//! `IsotropicMannTurbulence` family (`dwm/added_turbulence_models.py`, turbulence spec §5.2).
//!
//! Each wake source adds a fluctuation vector a to its deficit, so that a with-wake velocity is
//! u = u_site − Σ_src (u_s·d + a), with, per component i,
//!
//! a_i = M_i(q)·(km1·|d_i| + km2·|g|),
//!
//! d the source's normalised, yaw-projected deficit vector and g = ∂U/∂(r/R) of its normalised
//! Ainslie profile (numpy's `gradient` on the radial grid, interpolated linearly in r²), both
//! interpolated between the two bracketing particles with the deficit's weights; M an isotropic
//! Mann box (m/s) sampled without advection of its own at q = (x − r_x − U_T·t, y − r_y,
//! z − r_z), r the source's rotor centre (or minus a per-source offset, the synchronised
//! variant), U_T the site's transport speed and t the farm's time t_n. It changes only with-wake
//! velocities (the rotor averages of waked turbines, flow pictures), never particle motion or
//! the Ainslie TI.

use super::particles::ParticleTrain;
use super::TurbulentInflow;
use std::sync::Arc;
use turbulence::{
    check_non_negative, check_positive, shared_mann, MannParams, TurbulenceBox, TurbulenceConfig,
    TurbulenceConfigError, TurbulenceError,
};

/// DYNAMIKS' weight of the normalised deficit, km1.
pub const KM1: f64 = 0.6;
/// DYNAMIKS' weight of the normalised deficit gradient, km2.
pub const KM2: f64 = 0.35;
/// Points per axis of DYNAMIKS' auto-scaling added-turbulence box.
pub const AUTO_N: usize = 128;
/// Seed of DYNAMIKS' auto-scaling box (and of the synchronised offsets).
pub const AUTO_SEED: u64 = 1;

/// Where each source's copy of the box sits.
#[derive(Debug, Clone, PartialEq)]
pub enum Anchor {
    /// At the source's rotor centre (`IsotropicMannTurbulence`, `AutoScaling…`).
    Rotor,
    /// Source i samples M at (x + o_x − U_T·t, y + o_y, z + o_z) with o = `offsets[i]` (m)
    /// (`SynchronizedAutoScaling…`: integer grid offsets from numpy's seeded stream).
    Offsets(Vec<[f64; 3]>),
}

/// A wake-added turbulence model: the box M (shared), a factor on its values, km1, km2 and
/// where each source's copy sits. Cheap to clone; a controlled farm and its baseline share M.
#[derive(Debug, Clone)]
pub struct AddedTurbulence {
    boxed: Arc<TurbulenceBox>,
    scale: f64,
    km1: f64,
    km2: f64,
    anchor: Anchor,
}

impl AddedTurbulence {
    /// `IsotropicMannTurbulence(boxed)`: M = `boxed` as it is (m/s), anchored at each source's
    /// rotor, with DYNAMIKS' km1 = 0.6 and km2 = 0.35.
    pub fn new(boxed: Arc<TurbulenceBox>) -> Self {
        AddedTurbulence {
            boxed,
            scale: 1.0,
            km1: KM1,
            km2: KM2,
            anchor: Anchor::Rotor,
        }
    }

    /// The Mann parameters of DYNAMIKS' auto-scaling box for a farm whose largest rotor is
    /// `d_max` (m): αε 1, L = D/16, Γ 0, 128³ points at (2.5, 1, 1)·D/128, seed 1, no doubling.
    pub fn autoscaling_params(d_max: f64) -> MannParams {
        MannParams {
            alpha_epsilon: 1.0,
            length_scale: d_max / 16.0,
            gamma: 0.0,
            n: [AUTO_N; 3],
            spacing: [
                2.5 * d_max / AUTO_N as f64,
                d_max / AUTO_N as f64,
                d_max / AUTO_N as f64,
            ],
            double: [false; 3],
            seed: AUTO_SEED,
        }
    }

    /// `AutoScalingIsotropicMannTurbulence()`: the box of [`AddedTurbulence::autoscaling_params`]
    /// made by windarena's generator (a box per process, `shared_mann`; statistically, not bit
    /// for bit, hipersim's), scaled to theoretical TI 1 at 1 m/s (`scale_TI(1, 1)`, σ_u = 1 m/s in
    /// the box band) by a factor on the sampled values, so that the shared box is not copied.
    pub fn autoscaling(d_max: f64) -> Result<Self, TurbulenceError> {
        Self::scaled_unit_box(&Self::autoscaling_params(d_max), Anchor::Rotor)
    }

    /// `SynchronizedAutoScalingIsotropicMannTurbulence()` for `n_wt` turbines in a site box of
    /// spacing `site_spacing` (m): the auto-scaling box on the site's grid spacing, and per
    /// turbine integer grid offsets ι ∈ [0, 128)³ drawn as numpy's `np.random.seed(1);
    /// randint(0, 128, (3, n_wt))` draws them (MT19937), so source i samples M at
    /// (x + ι_x·dx − U_T·t, y + ι_y·dy, z + ι_z·dz).
    pub fn synchronized(
        d_max: f64,
        site_spacing: [f64; 3],
        n_wt: usize,
    ) -> Result<Self, TurbulenceError> {
        let spacing = site_spacing.map(f64::abs);
        let params = MannParams {
            spacing,
            ..Self::autoscaling_params(d_max)
        };
        let offsets = synchronized_offsets(AUTO_SEED as u32, n_wt)
            .into_iter()
            .map(|io| [0, 1, 2].map(|a| io[a] as f64 * spacing[a]))
            .collect();
        Self::scaled_unit_box(&params, Anchor::Offsets(offsets))
    }

    fn scaled_unit_box(params: &MannParams, anchor: Anchor) -> Result<Self, TurbulenceError> {
        let boxed = shared_mann(params)?;
        let scale = 1.0 / boxed.theoretical_ti(1.0)?;
        check_positive("added-turbulence scale factor", scale)?;
        Ok(AddedTurbulence {
            boxed,
            scale,
            km1: KM1,
            km2: KM2,
            anchor,
        })
    }

    /// This model with weights `km1` and `km2` (≥ 0, finite).
    pub fn with_coefficients(mut self, km1: f64, km2: f64) -> Result<Self, TurbulenceError> {
        check_non_negative("km1", km1)?;
        check_non_negative("km2", km2)?;
        self.km1 = km1;
        self.km2 = km2;
        Ok(self)
    }

    /// This model with per-source offsets (m): source i samples M at (x + o_x − U_T·t,
    /// y + o_y, z + o_z) instead of relative to its rotor.
    pub fn with_offsets(mut self, offsets: Vec<[f64; 3]>) -> Result<Self, TurbulenceError> {
        for o in offsets.iter().flatten() {
            if !o.is_finite() {
                return Err(TurbulenceError::NotFinite {
                    name: "added-turbulence offset",
                    value: *o,
                });
            }
        }
        self.anchor = Anchor::Offsets(offsets);
        Ok(self)
    }

    /// The box M (shared).
    pub fn boxed(&self) -> &Arc<TurbulenceBox> {
        &self.boxed
    }
    /// The factor on M's sampled values (1 for [`AddedTurbulence::new`]).
    pub fn scale(&self) -> f64 {
        self.scale
    }
    /// (km1, km2).
    pub fn coefficients(&self) -> (f64, f64) {
        (self.km1, self.km2)
    }
    /// Where each source's copy of the box sits.
    pub fn anchor(&self) -> &Anchor {
        &self.anchor
    }

    /// `Err(message)` unless the model fits a farm of `n_wt` turbines.
    pub(crate) fn check(&self, n_wt: usize) -> Result<(), String> {
        match &self.anchor {
            Anchor::Offsets(o) if o.len() != n_wt => Err(format!(
                "{} per-source offsets for {n_wt} turbines",
                o.len()
            )),
            _ => Ok(()),
        }
    }

    /// M at internal-frame point (x, y, z) for source `src` with rotor centre `rotor`, at
    /// time `t` (s), transport speed `u_t` (m/s).
    #[inline]
    fn sample(&self, src: usize, rotor: [f64; 3], p: [f64; 3], u_t: f64, t: f64) -> [f64; 3] {
        let r = match &self.anchor {
            Anchor::Rotor => rotor,
            Anchor::Offsets(o) => o[src].map(|v| -v),
        };
        let x = (p[0] - r[0]) - u_t * t;
        let m = self.boxed.sample(x, p[1] - r[1], p[2] - r[2]);
        if self.scale == 1.0 {
            m
        } else {
            m.map(|v| v * self.scale)
        }
    }

    /// Adds source `src`'s wake at the points (y, z) of the plane x = `xq`, its deficit and
    /// its added turbulence, to `out` (m/s, to be subtracted from the site velocity).
    /// `norm` is scratch of at least `points.len()` slots.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn add_wake(
        &self,
        train: &mut ParticleTrain,
        src: usize,
        rotor: [f64; 3],
        xq: f64,
        points: &[(f64, f64)],
        geometry: (f64, f64),
        time: (f64, f64),
        out: &mut [[f64; 3]],
        norm: &mut [[f64; 4]],
    ) {
        let (radius, wd_now) = geometry;
        let (u_t, t) = time;
        let norm = &mut norm[..points.len()];
        norm.fill([0.0; 4]);
        train.deficit_at(xq, points, radius, wd_now, out, Some(norm));
        for ((o, n), &(y, z)) in out.iter_mut().zip(norm.iter()).zip(points) {
            if n == &[0.0; 4] {
                continue; // no wake here: a = 0
            }
            let g = self.km2 * n[3].abs();
            let m = self.sample(src, rotor, [xq, y, z], u_t, t);
            for c in 0..3 {
                o[c] += m[c] * (self.km1 * n[c].abs() + g);
            }
        }
    }
}

/// The per-turbine integer offsets of DYNAMIKS' synchronised model: numpy's legacy
/// `np.random.seed(seed); np.random.randint(0, 128, (3, n_wt))` (MT19937; a range of 128 takes
/// the low 7 bits of each 32-bit draw), as ι[turbine] = (ι_x, ι_y, ι_z).
pub fn synchronized_offsets(seed: u32, n_wt: usize) -> Vec<[u32; 3]> {
    let mut mt = Mt19937::new(seed);
    let draws: Vec<u32> = (0..3 * n_wt).map(|_| mt.next_u32() & 127).collect();
    (0..n_wt)
        .map(|i| [draws[i], draws[n_wt + i], draws[2 * n_wt + i]])
        .collect()
}

/// The Mersenne Twister MT19937 with Matsumoto and Nishimura's `init_genrand` seeding.
struct Mt19937 {
    state: [u32; 624],
    index: usize,
}

impl Mt19937 {
    fn new(seed: u32) -> Self {
        let mut state = [0u32; 624];
        state[0] = seed;
        for i in 1..624 {
            let prev = state[i - 1];
            state[i] = 1_812_433_253u32
                .wrapping_mul(prev ^ (prev >> 30))
                .wrapping_add(i as u32);
        }
        Mt19937 { state, index: 624 }
    }

    fn next_u32(&mut self) -> u32 {
        const UPPER: u32 = 0x8000_0000;
        const LOWER: u32 = 0x7fff_ffff;
        if self.index >= 624 {
            for i in 0..624 {
                let y = (self.state[i] & UPPER) | (self.state[(i + 1) % 624] & LOWER);
                let mut v = self.state[(i + 397) % 624] ^ (y >> 1);
                if y & 1 != 0 {
                    v ^= 0x9908_b0df;
                }
                self.state[i] = v;
            }
            self.index = 0;
        }
        let mut y = self.state[self.index];
        self.index += 1;
        y ^= y >> 11;
        y ^= (y << 7) & 0x9d2c_5680;
        y ^= (y << 15) & 0xefc6_0000;
        y ^ (y >> 18)
    }
}

/// The added-turbulence model `config.added` describes for a farm of `n_wt` turbines of
/// diameter `d_max` in the ambient `inflow`; `None` for `added = "none"`. The synchronised
/// variant needs a gridded site field (a box, not white noise).
pub(crate) fn configured_added(
    config: &TurbulenceConfig,
    inflow: &TurbulentInflow,
    d_max: f64,
    n_wt: usize,
) -> Result<Option<AddedTurbulence>, TurbulenceConfigError> {
    use turbulence::config::AddedTurbulenceKind as K;
    let err = |e: TurbulenceError| TurbulenceConfigError {
        key: "added",
        message: e.to_string(),
    };
    match config.added {
        K::None => Ok(None),
        K::Autoscaling => AddedTurbulence::autoscaling(d_max).map(Some).map_err(err),
        K::Synchronized => match inflow {
            TurbulentInflow::Frozen(f) => {
                AddedTurbulence::synchronized(d_max, f.boxed().spacing(), n_wt)
                    .map(Some)
                    .map_err(err)
            }
            TurbulentInflow::Random(_) => Err(TurbulenceConfigError {
                key: "added",
                message: turbulence::config::SYNCHRONIZED_NEEDS_A_BOX.into(),
            }),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mt19937_matches_the_reference_stream() {
        // Matsumoto & Nishimura's init_genrand(5489): the 1st and 10000th outputs.
        let mut mt = Mt19937::new(5489);
        assert_eq!(mt.next_u32(), 3_499_211_612);
        for _ in 1..9999 {
            mt.next_u32();
        }
        assert_eq!(mt.next_u32(), 4_123_659_995);
    }
}
