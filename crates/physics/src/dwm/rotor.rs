//! CGI-7 rotor-average nodes (docs/physics.md#rotor-average-cgi-7; PyWake `CGIRotorAvg(7)`): the
//! rotor-average velocity of a turbine is the weighted sum of the flow at these seven points of
//! its rotor disc. The nodes lie in the wind-frame (y, z) plane and are not rotated with yaw.

/// Node offsets in rotor radii (lateral y, vertical z) and weights.
pub const CGI7: [(f64, f64, f64); 7] = {
    // √(2/3), √(1/6), √(1/2)
    const A: f64 = 0.816_496_580_927_726;
    const B: f64 = 0.408_248_290_463_863;
    const C: f64 = std::f64::consts::FRAC_1_SQRT_2;
    [
        (0.0, 0.0, 0.25),
        (A, 0.0, 0.125),
        (-A, 0.0, 0.125),
        (B, C, 0.125),
        (B, -C, 0.125),
        (-B, C, 0.125),
        (-B, -C, 0.125),
    ]
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_sum_to_one_and_nodes_are_exact() {
        let w: f64 = CGI7.iter().map(|n| n.2).sum();
        assert!((w - 1.0).abs() < 1e-15);
        assert!((CGI7[1].0 - (2.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!((CGI7[3].0 - (1.0f64 / 6.0).sqrt()).abs() < 1e-15);
        assert!((CGI7[3].1 - 0.5f64.sqrt()).abs() < 1e-15);
    }
}
