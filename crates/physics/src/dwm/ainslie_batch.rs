//! Lane-parallel marching of many Ainslie profiles at once.
//!
//! Each implicit Ainslie step is a tridiagonal solve whose Thomas sweep is one long chain of
//! dependent divisions; one profile at a time, the processor waits on that chain. Marching
//! [`LANES`] independent profiles side by side (node-major, lane-minor arrays) lets the
//! compiler turn every node update into vector instructions and keeps the pipeline full.
//! The arithmetic per lane is exactly that of [`AinslieProfile::evolve_to`], operation for
//! operation, so results are bit-identical to marching each profile alone (tested).

use super::ainslie::{
    madsen_filters, AinslieProfile, ANNULUS, DR, DX, INV_2R_DR, INV_R, K1, K2, NR, RADII,
};

/// Profiles marched together.
pub const LANES: usize = 32;
/// Lanes per vector register group the inner loops are sized in (8 × f64 = 512 bits).
const VECTOR: usize = 8;

/// Marching steps [`AinslieProfile::evolve_to`] takes from distance `x` to `xq` (R): the
/// whole 0.1 R steps and the partial step, as (whole, partial length or 0).
pub fn schedule(x: f64, xq: f64) -> (usize, f64) {
    let (mut x, mut k) = (x, 0);
    while x + DX < xq {
        x += DX;
        k += 1;
    }
    (k, if xq > x + 1e-6 { xq - x } else { 0.0 })
}

/// Up to [`LANES`] profiles laid out node-major for lane-parallel marching.
#[derive(Debug, Clone)]
pub struct LaneBlock {
    n: usize,
    u: [[f64; LANES]; NR],
    v: [[f64; LANES]; NR],
    x: [f64; LANES],
    ti: [f64; LANES],
    min_u: [f64; LANES],
    // Scratch of one step, fully overwritten before it is read (kept here so that no step
    // has to clear fresh arrays).
    cp: [[f64; LANES]; NR],
    dp: [[f64; LANES]; NR],
    g: [[f64; LANES]; NR],
    deficits: [[f64; LANES]; NR],
}

impl Default for LaneBlock {
    fn default() -> Self {
        Self::new()
    }
}

impl LaneBlock {
    /// An empty block.
    pub fn new() -> Self {
        Self {
            n: 0,
            u: [[1.0; LANES]; NR],
            v: [[0.0; LANES]; NR],
            x: [0.0; LANES],
            ti: [0.0; LANES],
            min_u: [1.0; LANES],
            cp: [[0.0; LANES]; NR],
            dp: [[0.0; LANES]; NR],
            g: [[0.0; LANES]; NR],
            deficits: [[0.0; LANES]; NR],
        }
    }

    /// Forget the loaded lanes (the block can then be reloaded).
    pub fn clear(&mut self) {
        self.n = 0;
    }

    /// Copy `p` into lane `lane` (lanes 0..n are used; `n` = highest loaded lane + 1).
    pub fn load(&mut self, lane: usize, p: &AinslieProfile) {
        for i in 0..NR {
            self.u[i][lane] = p.u[i];
            self.v[i][lane] = p.v[i];
        }
        self.x[lane] = p.x;
        self.ti[lane] = p.ti;
        self.min_u[lane] = p.min_u;
        self.n = self.n.max(lane + 1);
    }

    /// Copy lane `lane` back into `p`.
    pub fn store(&self, lane: usize, p: &mut AinslieProfile) {
        for i in 0..NR {
            p.u[i] = self.u[i][lane];
            p.v[i] = self.v[i][lane];
        }
        p.x = self.x[lane];
        p.min_u = self.min_u[lane];
    }

    /// March every loaded lane to its target distance (R), with the same lazy rule as
    /// [`AinslieProfile::evolve_to`]: whole steps of 0.1 R, then one partial step.
    pub fn evolve_to(&mut self, targets: &[f64]) {
        assert!(targets.len() >= self.n);
        // Each lane's step schedule, replaying the scalar loop's accumulation of x.
        let mut counts = [0usize; LANES];
        let mut partial = [0.0f64; LANES];
        for l in 0..self.n {
            let (k, part) = schedule(self.x[l], targets[l]);
            counts[l] = k + usize::from(part > 0.0);
            partial[l] = part;
        }
        let rounds = counts.iter().copied().max().unwrap_or(0);
        let full: [usize; LANES] = std::array::from_fn(|l| {
            if partial[l] > 0.0 {
                counts[l] - 1
            } else {
                counts[l]
            }
        });
        for r in 0..rounds {
            let mut dx = [1.0f64; LANES];
            let mut on = [false; LANES];
            for l in 0..self.n {
                if r < full[l] {
                    dx[l] = DX;
                    on[l] = true;
                } else if r < counts[l] {
                    dx[l] = partial[l];
                    on[l] = true;
                }
            }
            // Lanes loaded longest-first are active as a prefix: work on lanes 0..na only.
            let na = on.iter().rposition(|&o| o).map_or(0, |l| l + 1);
            // Constant lane counts let the compiler unroll and keep the sweeps in registers; a
            // block of a few lanes (the particles bracketing the rotors, marched on their own
            // when the wind turns) computes only a few. Lanes are independent: the same
            // numbers whatever the width.
            match na.div_ceil(VECTOR) {
                0 => {}
                1 if na <= 2 => self.step::<2>(&dx, &on, na),
                1 if na <= 4 => self.step::<4>(&dx, &on, na),
                1 => self.step::<VECTOR>(&dx, &on, na),
                2 => self.step::<{ 2 * VECTOR }>(&dx, &on, na),
                3 => self.step::<{ 3 * VECTOR }>(&dx, &on, na),
                _ => self.step::<LANES>(&dx, &on, na),
            }
        }
    }

    /// One implicit step of size `dx[l]` in every lane with `on[l]` (all below `na`); other
    /// lanes unchanged.
    fn step<const NV: usize>(&mut self, dx: &[f64; LANES], on: &[bool; LANES], na: usize) {
        // Work on whole vectors: lanes na..NV are computed and discarded, which keeps every
        // inner loop free of a scalar remainder.
        let nv = NV;
        debug_assert!(na <= NV && NV <= LANES);
        let x_new: [f64; LANES] = std::array::from_fn(|l| self.x[l] + dx[l]);
        let width = self.wake_width::<NV>();
        let mut nu = [0.0; LANES];
        for l in 0..nv {
            let (f1, f2) = madsen_filters(x_new[l]);
            nu[l] = f2 * K2 * width[l] * (1.0 - self.min_u[l]) + f1 * K1 * self.ti[l];
        }
        let c: [f64; LANES] = std::array::from_fn(|l| nu[l] / (DR * DR));
        let inv_dx: [f64; LANES] = std::array::from_fn(|l| 1.0 / dx[l]);
        let half_inv_dr = 0.5 / DR;
        let (cp, dp) = (&mut self.cp, &mut self.dp);
        for l in 0..nv {
            let u0 = self.u[0][l];
            let d0 = u0 * inv_dx[l] + 2.0 * c[l];
            let inv = 1.0 / d0;
            cp[0][l] = -2.0 * c[l] * inv;
            dp[0][l] = u0 * u0 * inv_dx[l] * inv;
        }
        for i in 1..NR - 1 {
            let k = INV_2R_DR[i];
            for l in 0..nv {
                let (ui, vi) = (self.u[i][l], self.v[i][l]);
                let nr = nu[l] * k;
                let lo = -vi * half_inv_dr + nr - c[l];
                let di = ui * inv_dx[l] + 2.0 * c[l];
                let up = vi * half_inv_dr - nr - c[l];
                let inv = 1.0 / (di - lo * cp[i - 1][l]);
                cp[i][l] = up * inv;
                dp[i][l] = (ui * ui * inv_dx[l] - lo * dp[i - 1][l]) * inv;
            }
        }
        // Back-substitution straight into U (the outer node is held), keeping each node's
        // g = r ∂U/∂x for the continuity pass; lanes that are not marching keep their values.
        let keep: [bool; LANES] = std::array::from_fn(|l| !on[l]);
        let g = &mut self.g;
        g[NR - 1] = [0.0; LANES];
        let mut next = self.u[NR - 1];
        let mut min_u = next;
        for i in (0..NR - 1).rev() {
            for l in 0..nv {
                let old = self.u[i][l];
                let new = dp[i][l] - cp[i][l] * next[l];
                g[i][l] = RADII[i] * (new - old) * inv_dx[l];
                min_u[l] = if new < min_u[l] { new } else { min_u[l] };
                next[l] = new;
                self.u[i][l] = if keep[l] { old } else { new };
            }
        }
        // Radial velocity from continuity, cumulative trapezoid of g (step 3 of
        // docs/physics.md#lazy-marching).
        let mut cum = [0.0; LANES];
        let v_all = &mut self.v;
        for j in 1..NR {
            let (g_lo, g_hi) = (&g[j - 1], &g[j]);
            let inv_r = INV_R[j];
            let row = &mut v_all[j];
            for l in 0..nv {
                cum[l] += g_hi[l] + g_lo[l];
                let v = -(DR / 2.0) * cum[l] * inv_r;
                // A select, not a branch around the store, so that the loop vectorises.
                row[l] = if keep[l] { row[l] } else { v };
            }
        }
        for l in 0..nv {
            if !keep[l] {
                self.v[0][l] = 0.0;
                self.min_u[l] = min_u[l];
                self.x[l] = x_new[l];
            }
        }
    }

    /// Per-lane wake width, as `ainslie::wake_width`.
    fn wake_width<const NV: usize>(&mut self) -> [f64; LANES] {
        let nv = NV;
        let mut total = [0.0; LANES];
        let deficits = &mut self.deficits;
        for k in 1..NR {
            for l in 0..nv {
                let d = (1.0 - self.u[k][l]) * ANNULUS[k];
                deficits[k][l] = d;
                total[l] += d;
            }
        }
        let mut cum = [0.0; LANES];
        let mut width = [0.0; LANES];
        let limit: [f64; LANES] = std::array::from_fn(|l| 0.95 * total[l]);
        for k in 1..NR {
            let r_mid = RADII[k - 1] + DR / 2.0;
            for l in 0..nv {
                cum[l] += deficits[k][l];
                if total[l] != 0.0 && cum[l] < limit[l] {
                    width[l] = r_mid;
                }
            }
        }
        width
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dwm::induction::InductionProfile;

    #[test]
    fn batch_marching_is_bit_identical_to_scalar() {
        let ind = InductionProfile::v80_default();
        let profiles: Vec<AinslieProfile> = (0..LANES)
            .map(|l| {
                let ct = 0.3 + 0.07 * l as f64;
                AinslieProfile::madsen(&ind.radial(crate::ct2a_madsen(ct)), 0.01 * l as f64)
            })
            .collect();
        let mut scalar = profiles.clone();
        let mut batch = profiles;
        for round in 1..40 {
            let targets: Vec<f64> = (0..LANES)
                .map(|l| round as f64 * (0.45 + 0.05 * l as f64))
                .collect();
            for (p, &t) in scalar.iter_mut().zip(&targets) {
                p.evolve_to(t);
            }
            let mut block = LaneBlock::new();
            for (l, p) in batch.iter().enumerate().take(5 + round % 4) {
                block.load(l, p);
            }
            let n = 5 + round % 4;
            block.evolve_to(&targets);
            for (l, p) in batch.iter_mut().enumerate().take(n) {
                block.store(l, p);
            }
            for (l, p) in batch.iter_mut().enumerate().skip(n) {
                p.evolve_to(targets[l]);
            }
            for l in 0..LANES {
                assert_eq!(scalar[l].u, batch[l].u, "lane {l} round {round}");
                assert_eq!(scalar[l].v, batch[l].v);
                assert_eq!(scalar[l].x, batch[l].x);
                assert_eq!(scalar[l].min_u, batch[l].min_u);
            }
        }
    }
}
