//! The particle train of one turbine (docs/physics.md#dwm-particles-and-the-ring-buffer to
//! docs/physics.md#dwm-wake-of-one-turbine-at-a-point-set): a ring buffer of wake particles
//! emitted at the rotor, each carrying its own Ainslie profile, and the evaluation of that
//! turbine's wake deficit at points of one downstream position.

use super::ainslie::{interp_r2, profile_gradient, AinslieProfile, NR};
use super::pchip::pchip;

/// All particles of one turbine, as structure of arrays. Slot `boundary` is the particle held at
/// the rotor; the others were emitted (or are inactive placeholders).
#[derive(Debug, Clone)]
pub struct ParticleTrain {
    /// Slot of the boundary particle (held at the rotor, not yet emitted).
    pub boundary: usize,
    /// Positions (m) in the wind frame.
    pub pos: Vec<[f64; 3]>,
    /// Base (filtered site) velocities (m/s).
    pub vel: Vec<[f64; 3]>,
    /// Whether the slot carries a wake.
    pub active: Vec<bool>,
    /// Whether the particle has left the rotor.
    pub emitted: Vec<bool>,
    /// Position at emission (reset) (m).
    pub origin: Vec<[f64; 3]>,
    /// x (m) as of the particle's last move: DYNAMIKS' per-particle `position`, which sets
    /// the travel distance its profile is read at and which a frame rotation does not update
    /// (docs/physics.md#dwm-a-turning-wind). Equal to `pos[p][0]` while the wind is constant.
    pub settled_x: Vec<f64>,
    /// Absolute rotor direction at emission, wd − γ (rad).
    pub yaw_abs: Vec<f64>,
    /// Velocity scale of the profile: the emitting rotor's waked axial speed (m/s).
    pub u_scale: Vec<f64>,
    /// The particle's Ainslie profile.
    pub profile: Vec<AinslieProfile>,
    /// Particles that can no longer influence any turbine: neither moved nor evolved.
    pub frozen: Vec<bool>,
    /// Scratch: active slots in order from the rotor, kept only where x increases strictly.
    order: Vec<usize>,
    /// Scratch: x of the slots in `order`.
    order_x: Vec<f64>,
}

impl ParticleTrain {
    /// `n` slots spaced `spacing` (m) downstream of `rotor`, all moving at `u0`; only slot 0
    /// (the boundary) is active (docs/physics.md#dwm-particles-and-the-ring-buffer).
    pub fn new(n: usize, rotor: [f64; 3], spacing: f64, u0: f64) -> Self {
        let pos: Vec<[f64; 3]> = (0..n)
            .map(|p| [rotor[0] + p as f64 * spacing, rotor[1], rotor[2]])
            .collect();
        let settled_x = pos.iter().map(|q| q[0]).collect();
        let mut active = vec![false; n];
        active[0] = true;
        Self {
            boundary: 0,
            pos,
            vel: vec![[u0, 0.0, 0.0]; n],
            active,
            emitted: vec![false; n],
            origin: vec![rotor; n],
            settled_x,
            yaw_abs: vec![0.0; n],
            u_scale: vec![0.0; n],
            profile: vec![AinslieProfile::none(); n],
            frozen: vec![false; n],
            order: Vec::with_capacity(n),
            order_x: Vec::with_capacity(n),
        }
    }

    /// Number of slots.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Always false: a train has at least one slot.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Rebuild the ordered, x-monotone list of active particles (steps 1–2 of
    /// docs/physics.md#particle-selection).
    /// Call after positions change and before [`ParticleTrain::deficit_at`].
    pub fn refresh_order(&mut self) {
        self.order.clear();
        self.order_x.clear();
        let n = self.len();
        let mut x_max = f64::NEG_INFINITY;
        for k in 0..n {
            let p = (self.boundary + k) % n;
            if !self.active[p] {
                continue;
            }
            let x = self.pos[p][0];
            if x > x_max {
                self.order.push(p);
                self.order_x.push(x);
                x_max = x;
            }
        }
    }

    /// Freeze the particles that cannot influence a turbine at x ≤ `limit` any more: those
    /// older than the second ordered particle beyond `limit` (the deficit at x uses the
    /// ordered particles up to the second one past x, docs/physics.md#particle-selection), or
    /// every emitted particle when `limit` is `None` (no turbine downstream). Particles only
    /// move downstream, so a frozen particle never matters again; observables are
    /// bit-identical to simulating all of them. Call right after
    /// [`ParticleTrain::refresh_order`].
    pub fn freeze_beyond(&mut self, limit: Option<f64>) {
        let n = self.len();
        let cut_age = match limit {
            None => 0,
            Some(lim) => {
                let mut seen = 0;
                let mut cut = None;
                for (&p, &x) in self.order.iter().zip(&self.order_x) {
                    if x > lim {
                        seen += 1;
                        if seen == 2 {
                            cut = Some((p + n - self.boundary) % n);
                            break;
                        }
                    }
                }
                match cut {
                    Some(a) => a,
                    None => return,
                }
            }
        };
        for age in cut_age + 1..n {
            self.frozen[(self.boundary + age) % n] = true;
        }
    }

    /// True when no particle of this train carries a deficit, so it cannot affect anyone.
    pub fn is_wakeless(&self) -> bool {
        self.order.iter().all(|&p| self.profile[p].trivial)
    }

    /// Where `xq` falls in the ordered particles: `(j, k)` with the pair
    /// `order[j] ≤ xq < order[j + 1]` and k = searchsorted_left(order_x, xq) (step 3 of
    /// docs/physics.md#particle-selection);
    /// `None` upstream of the rotor or beyond the last particle.
    fn bracket(&self, xq: f64) -> Option<(usize, usize)> {
        let m = self.order.len();
        if m < 2 || xq < self.order_x[0] || xq >= self.order_x[m - 1] {
            return None;
        }
        let k = self.order_x.partition_point(|&x| x < xq);
        let j = if self.order_x[k] == xq { k } else { k - 1 };
        Some((j, k))
    }

    /// The slots of the two particles whose profiles the deficit at `xq` reads, with their
    /// travel distances (R), for marching them ahead of [`ParticleTrain::deficit_at`].
    pub fn bracketing(&self, xq: f64, radius: f64) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.bracket(xq)
            .into_iter()
            .flat_map(move |(j, _)| [self.order[j], self.order[j + 1]])
            .filter(move |&p| !self.profile[p].trivial)
            .map(move |p| (p, self.profile_distance(p, radius)))
    }

    /// The travel distance (R) particle `p`'s profile is read at: 0 before emission, else its
    /// settled x less its emission x (DYNAMIKS' `get_rel_xyz`).
    pub fn profile_distance(&self, p: usize, radius: f64) -> f64 {
        if self.emitted[p] {
            (self.settled_x[p] - self.origin[p][0]) / radius
        } else {
            0.0
        }
    }

    /// Record every particle's x as settled (after a move; DYNAMIKS' `set_position`).
    pub fn settle(&mut self) {
        for (s, q) in self.settled_x.iter_mut().zip(&self.pos) {
            *s = q[0];
        }
    }

    /// Add this train's wake deficit vectors (m/s, wind frame) at the points `(y, z)` (m) of
    /// the plane x = `xq` to `out` (docs/physics.md#deficit-vector-and-yaw-projection,
    /// docs/physics.md#dwm-wake-of-one-turbine-at-a-point-set). The two particles bracketing
    /// `xq` are evolved to their own travel distances (that is the lazy part of
    /// docs/physics.md#lazy-marching).
    /// `wd_now` is the current wind direction (rad) for the yaw projection.
    ///
    /// With `norm` (one slot per point), also, per point, the normalised deficit vector d
    /// (the projected deficit without `u_scale`) and the radial gradient g = ∂U/∂(r/R) of the
    /// normalised profile, both interpolated between the two particles with the deficit's
    /// weights, added to `norm` as (d_u, d_v, d_w, g): what the wake-added turbulence needs
    /// (docs/turbulence.md#wake-added-turbulence). `out` gets the same either way.
    pub fn deficit_at(
        &mut self,
        xq: f64,
        points: &[(f64, f64)],
        radius: f64,
        wd_now: f64,
        out: &mut [[f64; 3]],
        norm: Option<&mut [[f64; 4]]>,
    ) {
        match norm {
            None => self.deficit_impl::<false>(xq, points, (radius, wd_now), out, &mut []),
            Some(norm) => {
                assert_eq!(norm.len(), points.len(), "one norm slot per point");
                self.deficit_impl::<true>(xq, points, (radius, wd_now), out, norm);
            }
        }
    }

    /// [`ParticleTrain::deficit_at`]; `NORM` selects whether `norm` is filled (one code path,
    /// so that `out` is the same bit for bit either way). `geometry` is (radius, wd_now).
    #[inline(always)]
    fn deficit_impl<const NORM: bool>(
        &mut self,
        xq: f64,
        points: &[(f64, f64)],
        geometry: (f64, f64),
        out: &mut [[f64; 3]],
        norm: &mut [[f64; 4]],
    ) {
        let (radius, wd_now) = geometry;
        let Some((j, k)) = self.bracket(xq) else {
            return;
        };
        let m = self.order.len();
        let lo = k.saturating_sub(2);
        let hi = (k + 1).min(m - 1);
        let (pa, pb) = (self.order[j], self.order[j + 1]);
        if self.profile[pa].trivial && self.profile[pb].trivial {
            return;
        }
        // Wake centre at xq: PCHIP through the selected particles
        // (docs/physics.md#wake-centre-by-pchip).
        let mut sx = [0.0; 4];
        let mut sy = [0.0; 4];
        let mut sz = [0.0; 4];
        let ns = hi - lo + 1;
        for (s, idx) in (lo..=hi).enumerate() {
            let p = self.order[idx];
            sx[s] = self.pos[p][0];
            sy[s] = self.pos[p][1];
            sz[s] = self.pos[p][2];
        }
        let yc = pchip(&sx[..ns], &sy[..ns], xq);
        let zc = if sz[..ns].iter().all(|&z| z == sz[0]) {
            sz[0]
        } else {
            pchip(&sx[..ns], &sz[..ns], xq)
        };
        let w = (self.pos[pb][0] - xq) / (self.pos[pb][0] - self.pos[pa][0]);
        for (p, weight) in [(pa, w), (pb, 1.0 - w)] {
            if self.profile[p].trivial {
                continue;
            }
            let rel_x = self.profile_distance(p, radius);
            self.profile[p].evolve_to(rel_x);
            // Yaw projection (docs/physics.md#deficit-vector-and-yaw-projection), only for
            // emitted, yawed particles.
            let b = if self.emitted[p] {
                -(self.yaw_abs[p] - wd_now)
            } else {
                0.0
            };
            let (sb, cb) = b.sin_cos();
            let scale = weight * self.u_scale[p];
            let prof = &self.profile[p];
            let grad = if NORM {
                profile_gradient(prof)
            } else {
                [0.0; NR]
            };
            for (idx, (o, &(y, z))) in out.iter_mut().zip(points).enumerate() {
                let (dy, dz) = (y - yc, z - zc);
                let dist = (dy * dy + dz * dz).sqrt();
                let (du, vr) = prof.deficit_at(dist / radius);
                let (cphi, sphi) = if dist > 0.0 {
                    (dy / dist, dz / dist)
                } else {
                    (1.0, 0.0)
                };
                let (dn_u, dn_v, dn_w) = (du, vr * cphi, vr * sphi);
                let (gu, gv) = if b != 0.0 {
                    (cb * dn_u - sb * dn_v, sb * dn_u + dn_v)
                } else {
                    (dn_u, dn_v)
                };
                o[0] += scale * gu;
                o[1] += scale * gv;
                o[2] += scale * dn_w;
                if NORM {
                    let (ry, rz) = (dy / radius, dz / radius);
                    let g = interp_r2(&grad, ry * ry + rz * rz);
                    let n = &mut norm[idx];
                    n[0] += weight * gu;
                    n[1] += weight * gv;
                    n[2] += weight * dn_w;
                    n[3] += weight * g;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_keeps_strictly_increasing_active_particles() {
        let mut t = ParticleTrain::new(5, [0.0, 0.0, 70.0], 16.0, 6.5);
        t.active = vec![true; 5];
        t.boundary = 3;
        t.pos[3][0] = 0.0;
        t.pos[4][0] = 0.0; // equal x: dropped by the monotone filter
        t.pos[0][0] = 30.0;
        t.pos[1][0] = 20.0; // behind its predecessor: dropped
        t.pos[2][0] = 60.0;
        t.refresh_order();
        assert_eq!(t.order, vec![3, 0, 2]);
        assert_eq!(t.order_x, vec![0.0, 30.0, 60.0]);
    }
}
