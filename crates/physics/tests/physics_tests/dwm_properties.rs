//! Physical invariants of the DWM simulator, as property tests over inflows, yaws and layouts.

use physics::dwm::{DwmConfig, DwmFarm};
use physics::{Layout, Turbine};
use proptest::prelude::*;

/// Equal up to summation-order rounding (the CGI-7 weights and the wake sum).
fn same(a: [f64; 3], b: [f64; 3]) -> bool {
    a.iter()
        .zip(&b)
        .all(|(x, y)| (x - y).abs() <= 1e-12 * (1.0 + x.abs()))
}

fn farm(layout: Layout, ws: f64, wd: f64) -> DwmFarm {
    DwmFarm::new(Turbine::v80(), layout, ws, wd, DwmConfig::default()).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn power_within_zero_and_rated(ws in 3.0f64..20.0, wd in 250.0f64..290.0,
                                   y0 in -40.0f64..40.0, y1 in -40.0f64..40.0) {
        let mut f = farm(Layout::row(3, 400.0).unwrap(), ws, wd);
        f.set_yaw_deg(&[y0, y1, 0.0]);
        for _ in 0..60 {
            f.step();
            for i in 0..3 {
                let p = f.power(i);
                prop_assert!((0.0..=2.0e6).contains(&p), "P{i} = {p}");
                // Waked speeds never exceed the free stream by more than the radial outflow.
                prop_assert!(f.state(i).ws <= ws * 1.05);
            }
        }
    }

    #[test]
    fn yaw_sign_mirrors_the_flow_at_270(ws in 5.0f64..10.0, yaw in 0.0f64..35.0) {
        let mut plus = farm(Layout::paper(80.0), ws, 270.0);
        let mut minus = farm(Layout::paper(80.0), ws, 270.0);
        plus.set_yaw_deg(&[yaw, 0.0]);
        minus.set_yaw_deg(&[-yaw, 0.0]);
        plus.run(300.0);
        minus.run(300.0);
        for i in 0..2 {
            prop_assert!((plus.power(i) - minus.power(i)).abs() <= 1e-6 * plus.power(i).max(1.0));
            let (vp, vm) = (plus.rotor_velocity(i), minus.rotor_velocity(i));
            prop_assert!((vp[0] - vm[0]).abs() < 1e-9 && (vp[1] + vm[1]).abs() < 1e-9);
        }
    }

    #[test]
    fn no_wake_upstream_and_a_lone_turbine_sees_the_free_stream(
        ws in 4.0f64..15.0, wd in 240.0f64..300.0, yaw in -30.0f64..30.0) {
        let mut lone = farm(Layout::new(vec![0.0], vec![0.0]).unwrap(), ws, wd);
        lone.set_yaw_deg(&[yaw]);
        lone.run(200.0);
        prop_assert!(same(lone.rotor_velocity(0), [ws, 0.0, 0.0]));
        // In a row the most upstream turbine is never waked by those behind it.
        let mut row = farm(Layout::row(3, 560.0).unwrap(), ws, wd);
        row.set_yaw_deg(&[0.0, yaw, -yaw]);
        row.run(400.0);
        prop_assert!(same(row.rotor_velocity(0), [ws, 0.0, 0.0]));
        let t = Turbine::v80();
        prop_assert!((row.power(0) - t.power(ws, 0.0)).abs() < 1e-6);
    }

    #[test]
    fn results_do_not_depend_on_turbine_order(ws in 5.0f64..9.0, wd in 262.0f64..278.0,
                                              yaw in -25.0f64..25.0) {
        let (x, y) = (vec![0.0, 560.0, 280.0], vec![0.0, 30.0, 400.0]);
        let mut a = farm(Layout::new(x.clone(), y.clone()).unwrap(), ws, wd);
        let perm = [2usize, 0, 1];
        let xp: Vec<f64> = perm.iter().map(|&k| x[k]).collect();
        let yp: Vec<f64> = perm.iter().map(|&k| y[k]).collect();
        let mut b = farm(Layout::new(xp, yp).unwrap(), ws, wd);
        a.set_yaw_deg(&[yaw, 0.0, 10.0]);
        b.set_yaw_deg(&[10.0, yaw, 0.0]);
        a.run(300.0);
        b.run(300.0);
        for (new, &old) in perm.iter().enumerate() {
            prop_assert!(same(a.rotor_velocity(old), b.rotor_velocity(new)));
        }
    }
}

#[test]
fn time_varying_wind_direction_is_followed() {
    // A wind-direction series: the wake swings off the downstream rotor when the wind veers,
    // and the yaw misalignment changes so that the rotor keeps its absolute orientation.
    let mut f = farm(Layout::paper(80.0), 6.5, 270.0);
    f.run(400.0);
    assert_eq!(f.power(1), 0.0);
    for k in 1..=20 {
        f.set_wind_direction(270.0 + 0.5 * k as f64, physics::dwm::YawFrame::Ground);
        f.step();
    }
    assert!((f.yaw_deg(0) - 10.0).abs() < 1e-9, "{}", f.yaw_deg(0));
    f.run(400.0);
    assert!(
        f.power(1) > 50_000.0,
        "wake should miss at wd 280: P1 = {}",
        f.power(1)
    );
}
