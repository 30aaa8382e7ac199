//! Piecewise-cubic Hermite interpolation (Fritsch–Carlson, SciPy's `pchip_interpolate`
//! derivative rules) through at most four points: the wake-centre path between the particles
//! around a query point (docs/physics.md#wake-centre-by-pchip).

/// Interpolate y(x) through the points `(xs[k], ys[k])` (xs strictly increasing, 2 ≤ n ≤ 4)
/// at `xq`. Outside the points the end cubics are extended, as SciPy does.
pub fn pchip(xs: &[f64], ys: &[f64], xq: f64) -> f64 {
    let n = xs.len();
    debug_assert!(n >= 2 && n == ys.len() && n <= 4);
    let mut h = [0.0; 3];
    let mut m = [0.0; 3];
    for k in 0..n - 1 {
        h[k] = xs[k + 1] - xs[k];
        m[k] = (ys[k + 1] - ys[k]) / h[k];
    }
    let mut d = [0.0; 4];
    if n == 2 {
        d[0] = m[0];
        d[1] = m[0];
    } else {
        for k in 1..n - 1 {
            let (m0, m1) = (m[k - 1], m[k]);
            d[k] = if m0 == 0.0 || m1 == 0.0 || m0.signum() != m1.signum() {
                0.0
            } else {
                let w1 = 2.0 * h[k] + h[k - 1];
                let w2 = h[k] + 2.0 * h[k - 1];
                (w1 + w2) / (w1 / m0 + w2 / m1)
            };
        }
        d[0] = edge_slope(h[0], h[1], m[0], m[1]);
        d[n - 1] = edge_slope(h[n - 2], h[n - 3], m[n - 2], m[n - 3]);
    }
    // Interval containing xq (the end intervals extend outwards).
    let mut j = 0;
    while j + 2 < n && xq >= xs[j + 1] {
        j += 1;
    }
    let hj = h[j];
    let t = (xq - xs[j]) / hj;
    let t2 = t * t;
    let t3 = t2 * t;
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + t;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = t3 - t2;
    h00 * ys[j] + h10 * hj * d[j] + h01 * ys[j + 1] + h11 * hj * d[j + 1]
}

/// One-sided three-point end slope with SciPy's shape-preserving limits.
fn edge_slope(h0: f64, h1: f64, m0: f64, m1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
    if sign(d) != sign(m0) {
        0.0
    } else if sign(m0) != sign(m1) && d.abs() > 3.0 * m0.abs() {
        3.0 * m0
    } else {
        d
    }
}

/// numpy's sign: −1, 0 or 1.
fn sign(v: f64) -> i8 {
    if v > 0.0 {
        1
    } else if v < 0.0 {
        -1
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_with_two_points() {
        assert!((pchip(&[0.0, 2.0], &[1.0, 3.0], 0.5) - 1.5).abs() < 1e-15);
    }

    #[test]
    fn reproduces_nodes_and_lines() {
        let xs = [0.0, 1.0, 2.5, 4.0];
        let ys = [1.0, 3.0, 6.0, 9.0];
        for k in 0..4 {
            assert!((pchip(&xs, &ys, xs[k]) - ys[k]).abs() < 1e-12);
        }
        let line = [0.0, -2.0, -5.0, -8.0];
        assert!((pchip(&xs, &line, 3.3) + 6.6).abs() < 1e-12);
    }

    #[test]
    fn monotone_data_stays_monotone() {
        let xs = [0.0, 1.0, 2.0, 3.0];
        let ys = [0.0, 0.1, 5.0, 5.1];
        let mut prev = f64::MIN;
        for k in 0..=300 {
            let v = pchip(&xs, &ys, k as f64 * 0.01);
            assert!(v >= prev - 1e-12);
            prev = v;
        }
    }

    #[test]
    fn matches_scipy_values() {
        // scipy.interpolate.pchip_interpolate([0,1,3,4], [0,2,1,4], x) at x = 0.5, 2, 3.5:
        // slopes d = [8.5/3, 0, 0, 12.5/3] (interior signs change → 0; ends by the 3-point rule).
        let xs = [0.0, 1.0, 3.0, 4.0];
        let ys = [0.0, 2.0, 1.0, 4.0];
        // Hand evaluation of the Hermite cubic with those slopes.
        let at = |x: f64| pchip(&xs, &ys, x);
        let t: f64 = 0.5;
        let expect0 =
            (t.powi(3) - 2.0 * t * t + t) * (8.5 / 3.0) + (-2.0 * t.powi(3) + 3.0 * t * t) * 2.0;
        assert!((at(0.5) - expect0).abs() < 1e-12);
        assert!((at(2.0) - 1.5).abs() < 1e-12);
    }
}
