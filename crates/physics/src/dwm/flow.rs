//! Hub-height flow field of a DWM farm, for pictures (the paper's Figure 2).

use super::DwmFarm;

/// Horizontal velocity (u, v) sampled on a regular grid of the hub-height plane, in the wind
/// frame (x downstream, y to the left looking downstream; the ground frame at wd 270).
#[derive(Debug, Clone)]
pub struct FlowField {
    /// Grid x coordinates (m), ascending.
    pub x: Vec<f64>,
    /// Grid y coordinates (m), ascending.
    pub y: Vec<f64>,
    /// Streamwise velocity (m/s), row-major: `u[iy * x.len() + ix]`.
    pub u: Vec<f64>,
    /// Lateral velocity (m/s), same layout as `u`.
    pub v: Vec<f64>,
    /// Rotor centres (x, y) in the same frame (m).
    pub rotors: Vec<(f64, f64)>,
    /// Yaw of each rotor (degrees).
    pub yaw_deg: Vec<f64>,
    /// Rotor diameter (m).
    pub diameter: f64,
}

impl FlowField {
    /// The smallest and largest sampled u (m/s), the smallest kept below the largest so that
    /// a colour scale over them never divides by zero (a field without wakes is uniform).
    pub fn u_range(&self) -> (f64, f64) {
        let u_max = self.u.iter().cloned().fold(f64::MIN, f64::max);
        let u_min = self
            .u
            .iter()
            .cloned()
            .fold(f64::MAX, f64::min)
            .min(u_max - 1e-9);
        (u_min, u_max)
    }

    /// Sample `farm` on an `nx` × `ny` grid spanning `[x0, x1] × [y0, y1]` (m, wind frame).
    /// All wakes are summed. The farm itself is left untouched (sampling marches particle
    /// profiles lazily, so it works on a copy). Build the farm with `all_wakes = true` to see
    /// the far wake and the wakes of the last row in full.
    pub fn sample(
        farm: &DwmFarm,
        (x0, x1): (f64, f64),
        (y0, y1): (f64, f64),
        nx: usize,
        ny: usize,
    ) -> Self {
        assert!(
            nx >= 2 && ny >= 2,
            "a flow field needs at least 2 × 2 points"
        );
        let lin = |a: f64, b: f64, n: usize| -> Vec<f64> {
            (0..n)
                .map(|k| a + (b - a) * k as f64 / (n - 1) as f64)
                .collect()
        };
        let (xs, ys) = (lin(x0, x1, nx), lin(y0, y1, ny));
        let mut work = farm.clone();
        let hub = farm.turbine().hub_height();
        let column: Vec<(f64, f64)> = ys.iter().map(|&y| (y, hub)).collect();
        let mut u = vec![0.0; nx * ny];
        let mut v = vec![0.0; nx * ny];
        for (ix, &x) in xs.iter().enumerate() {
            let vel = work.velocity_in_plane(x, &column);
            for (iy, w) in vel.iter().enumerate() {
                u[iy * nx + ix] = w[0];
                v[iy * nx + ix] = w[1];
            }
        }
        Self {
            x: xs,
            y: ys,
            u,
            v,
            rotors: farm
                .rotor_positions()
                .iter()
                .map(|r| (r[0], r[1]))
                .collect(),
            yaw_deg: (0..farm.n_turbines()).map(|i| farm.yaw_deg(i)).collect(),
            diameter: farm.turbine().diameter(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dwm::DwmConfig;
    use crate::{Layout, Turbine};

    #[test]
    fn wake_is_deflected_to_the_right_for_positive_yaw() {
        let cfg = DwmConfig {
            all_wakes: true,
            ..DwmConfig::default()
        };
        let mut farm = DwmFarm::new(Turbine::v80(), Layout::paper(80.0), 6.5, 270.0, cfg).unwrap();
        farm.set_yaw_deg(&[25.0, 0.0]);
        farm.run(400.0);
        let before = farm.power(1);
        let f = FlowField::sample(&farm, (-100.0, 900.0), (-200.0, 200.0), 51, 41);
        assert_eq!(farm.power(1), before, "sampling leaves the farm untouched");
        // Upstream of the first rotor the flow is free.
        let free = f.u[20 * 51];
        assert!((free - 6.5).abs() < 1e-12, "u {free} at x {}", f.x[0]);
        // 4 D downstream of WT1 (x = 320 m): the deficit centre lies at y < 0.
        let ix = f.x.iter().position(|&x| (x - 320.0).abs() < 1e-9).unwrap();
        let (mut best, mut best_y) = (f64::MAX, 0.0);
        for (iy, &y) in f.y.iter().enumerate() {
            if f.u[iy * 51 + ix] < best {
                best = f.u[iy * 51 + ix];
                best_y = y;
            }
        }
        assert!(best < 5.0 && best_y < -10.0, "min u {best} at y {best_y}");
        for (k, (&u, &v)) in f.u.iter().zip(&f.v).enumerate() {
            // Linear superposition can overshoot in the near wake of a waked rotor (the
            // second wake is scaled by that rotor's own inflow, DYNAMIKS' LinearSum): allow it
            // only there.
            let (x, y) = (f.x[k % 51], f.y[k / 51]);
            assert!(
                u.is_finite() && v.is_finite() && u <= 6.5 * 1.05,
                "u {u} v {v}"
            );
            assert!(
                u > 0.0 || (x >= 560.0 && y.abs() < 80.0),
                "u {u} at ({x}, {y})"
            );
        }
    }

    #[test]
    fn u_range_spans_the_field_and_is_never_empty() {
        let farm = DwmFarm::new(
            Turbine::v80(),
            Layout::paper(80.0),
            6.5,
            270.0,
            DwmConfig::default(),
        )
        .unwrap();
        // Upstream of every rotor the field is uniform: the range stays open.
        let f = FlowField::sample(&farm, (-400.0, -200.0), (-50.0, 50.0), 5, 3);
        let (lo, hi) = f.u_range();
        assert_eq!(hi, 6.5);
        assert!(lo < hi && hi - lo < 1e-8);
        let mut farm = farm;
        farm.run(400.0);
        let f = FlowField::sample(&farm, (-100.0, 900.0), (-200.0, 200.0), 21, 11);
        let (lo, hi) = f.u_range();
        assert!(f.u.iter().all(|&u| lo <= u && u <= hi));
        assert!(f.u.contains(&lo) && f.u.contains(&hi));
    }
}
