//! `FarmEnv.render()`: the hub-height flow field of the controlled DWM farm as an RGB image,
//! framed and coloured as `windarena simulate --flow-png` (viridis over the streamwise
//! velocity, rotors as black segments turned by their yaw), without axes or text.

use figures::colormap::viridis;
use physics::dwm::{DwmFarm, FlowField};

/// `(height, width, row-major RGB bytes)` of the flow field of `farm`, `mpp` metres per pixel;
/// image row 0 is the largest lateral y (looking from above, downstream to the right).
pub fn flow_rgb(farm: &DwmFarm, mpp: f64) -> (usize, usize, Vec<u8>) {
    let mpp = if mpp.is_finite() && mpp > 0.0 {
        mpp
    } else {
        4.0
    };
    let d = farm.turbine().diameter();
    let xs = farm.rotor_positions().iter().map(|r| r[0]);
    let ys = farm.rotor_positions().iter().map(|r| r[1]);
    let (x0, x1) = (
        xs.clone().fold(f64::MAX, f64::min) - 2.0 * d,
        xs.fold(f64::MIN, f64::max) + 6.0 * d,
    );
    let (y0, y1) = (
        ys.clone().fold(f64::MAX, f64::min) - 2.5 * d,
        ys.fold(f64::MIN, f64::max) + 2.5 * d,
    );
    let nx = (((x1 - x0) / mpp) as usize).clamp(50, 2000);
    let ny = (((y1 - y0) / mpp) as usize).clamp(30, 2000);
    let field = FlowField::sample(farm, (x0, x1), (y0, y1), nx, ny);
    let (u_min, u_max) = field.u_range();
    let mut px = vec![0u8; nx * ny * 3];
    for row in 0..ny {
        let iy = ny - 1 - row;
        for ix in 0..nx {
            let c = viridis((field.u[iy * nx + ix] - u_min) / (u_max - u_min));
            let o = (row * nx + ix) * 3;
            px[o..o + 3].copy_from_slice(&[c.0, c.1, c.2]);
        }
    }
    // Rotors: a segment of length D normal to the rotor axis (as figures::flow).
    let to_px = |x: f64, y: f64| {
        (
            (x - x0) / (x1 - x0) * (nx - 1) as f64,
            (y1 - y) / (y1 - y0) * (ny - 1) as f64,
        )
    };
    for (k, &(cx, cy)) in field.rotors.iter().enumerate() {
        let g = field.yaw_deg[k].to_radians();
        let r = d / 2.0;
        let samples = (4.0 * d / mpp) as usize + 2;
        for s in 0..=samples {
            let t = -1.0 + 2.0 * s as f64 / samples as f64;
            let (fx, fy) = to_px(cx + t * r * g.sin(), cy + t * r * g.cos());
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let (ix, iy) = (fx.round() as i64 + dx, fy.round() as i64 + dy);
                if (0..nx as i64).contains(&ix) && (0..ny as i64).contains(&iy) {
                    let o = (iy as usize * nx + ix as usize) * 3;
                    px[o..o + 3].copy_from_slice(&[0, 0, 0]);
                }
            }
        }
    }
    (ny, nx, px)
}
