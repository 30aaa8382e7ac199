//! Property tests of the steady-state wake model (issue 2): bounded powers and deficits, ±yaw
//! symmetry, no wake upstream, free stream for a lone turbine, independence of turbine order,
//! and an optimiser that never loses power.

use physics::steady::{
    BastankhahGaussian, BlondelSuperGaussian2020, Inflow, NoAddedTurbulence, NoDeflection,
    SerialRefine, SquaredSum, SteadyWakeModel, WakeDeficit, WakeOffset, WakeSource,
};
use physics::{Layout, Turbine};
use proptest::prelude::*;

fn model() -> SteadyWakeModel {
    SteadyWakeModel::pywake_default(Turbine::v80())
}

/// 1–6 turbines anywhere in a 3 km square (coincident draws are rejected).
fn layouts() -> impl Strategy<Value = Layout> {
    prop::collection::vec((0.0..3000.0f64, 0.0..3000.0f64), 1..=6).prop_filter_map(
        "distinct positions",
        |pts| {
            let (x, y) = pts.into_iter().unzip();
            Layout::new(x, y).ok()
        },
    )
}

fn inflows() -> impl Strategy<Value = Inflow> {
    (0.0..30.0f64, 0.0..360.0f64, 0.01..0.25f64)
        .prop_map(|(ws, wd, ti)| Inflow::new(ws, wd).with_ti(ti))
}

/// A layout with a yaw angle (deg) per turbine.
fn yawed_layouts() -> impl Strategy<Value = (Layout, Vec<f64>)> {
    layouts().prop_flat_map(|l| {
        let n = l.len();
        (Just(l), prop::collection::vec(-45.0..45.0f64, n))
    })
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn powers_and_flow_are_bounded((layout, yaw) in yawed_layouts(), inflow in inflows()) {
        let t = Turbine::v80();
        let mut farm = model().farm(layout);
        let total = farm.evaluate(&inflow, &yaw).unwrap();
        let mut sum = 0.0;
        for i in 0..farm.len() {
            let p = farm.power()[i];
            prop_assert!((0.0..=t.rated_power()).contains(&p), "P{i} = {p}");
            let ws = farm.ws_eff()[i];
            prop_assert!((0.0..=inflow.ws).contains(&ws), "WS_eff{i} = {ws}");
            prop_assert!(farm.ti_eff()[i] >= inflow.ti && farm.ti_eff()[i].is_finite());
            prop_assert!(farm.ct()[i] >= 0.0);
            sum += p;
        }
        prop_assert!(close(sum, total));
    }

    #[test]
    fn swapped_parts_compose((layout, yaw) in yawed_layouts(), inflow in inflows()) {
        // Another deficit, straight wakes, no added turbulence, squared-sum superposition.
        let t = Turbine::v80();
        let m = SteadyWakeModel::new(t.clone(), BastankhahGaussian::niayifar())
            .with_deflection(NoDeflection)
            .with_turbulence(NoAddedTurbulence)
            .with_superposition(SquaredSum);
        let mut farm = m.farm(layout);
        farm.evaluate(&inflow, &yaw).unwrap();
        for i in 0..farm.len() {
            prop_assert_eq!(farm.ti_eff()[i], inflow.ti);
            prop_assert!((0.0..=inflow.ws).contains(&farm.ws_eff()[i]));
            prop_assert!((0.0..=t.rated_power()).contains(&farm.power()[i]));
        }
    }

    #[test]
    fn deficit_is_between_zero_and_the_reference_speed(
        ws in 0.1..30.0f64,
        waked in 0.0..1.0f64,
        ct in 0.0..1.0f64,
        ti in 0.0..0.4f64,
        dw in -800.0..4000.0f64,
        hcw in -400.0..400.0f64,
        dh in -100.0..100.0f64,
    ) {
        let models: [(Box<dyn WakeDeficit>, bool); 4] = [
            (Box::new(BlondelSuperGaussian2020::default()), true),
            (Box::new(BlondelSuperGaussian2020 { use_effective_ws: false, use_effective_ti: false, wake_radius_in_diameters: false }), false),
            (Box::new(BastankhahGaussian::default()), false),
            (Box::new(BastankhahGaussian::niayifar()), true),
        ];
        for (m, effective) in models {
            let src = WakeSource {
                diameter: 80.0, ws_ambient: ws, ws_eff: ws * waked, ti_ambient: ti, ti_eff: ti,
                ct, yaw: 0.0,
            };
            let s = m.evaluate(&src, &WakeOffset { dw, hcw, dh });
            let ws_ref = if effective { src.ws_eff } else { ws };
            prop_assert!(s.deficit >= 0.0 && s.deficit <= ws_ref, "deficit {} of {ws_ref}", s.deficit);
            prop_assert!(s.wake_radius > 0.0);
            if dw < 0.0 {
                prop_assert_eq!(s.deficit, 0.0);
            }
        }
    }

    #[test]
    fn plus_and_minus_yaw_are_symmetric_at_270(
        ws in 4.0..15.0f64,
        gamma in 0.0..45.0f64,
        spacing_d in 3.0..12.0f64,
        ti in 0.02..0.2f64,
    ) {
        let layout = Layout::row(3, spacing_d * 80.0).unwrap();
        let mut farm = model().farm(layout);
        let inflow = Inflow::new(ws, 270.0).with_ti(ti);
        let plus = farm.evaluate(&inflow, &[gamma, 0.0, 0.0]).unwrap();
        let p0_plus = farm.power()[0];
        let minus = farm.evaluate(&inflow, &[-gamma, 0.0, 0.0]).unwrap();
        let p0_minus = farm.power()[0];
        prop_assert!(close(p0_plus, p0_minus));
        prop_assert!((plus - minus).abs() <= 1e-6 * plus.max(1.0), "{plus} vs {minus}");
    }

    #[test]
    fn no_wake_travels_upstream((layout, yaw) in yawed_layouts(), inflow in inflows()) {
        let mut farm = model().farm(layout.clone());
        farm.evaluate(&inflow, &yaw).unwrap();
        let first = farm.downwind_order()[0];
        prop_assert_eq!(farm.ws_eff()[first], inflow.ws);
        prop_assert_eq!(farm.ti_eff()[first], inflow.ti);
        let before = farm.result();

        // Add a turbine 5 km downstream of the farm's centre: nobody else may notice it.
        let (s, c) = (90.0 - inflow.wd_deg).to_radians().sin_cos();
        let (mut x, mut y) = (layout.x().to_vec(), layout.y().to_vec());
        x.push(1500.0 - 5000.0 * c);
        y.push(1500.0 - 5000.0 * s);
        let mut bigger = model().farm(Layout::new(x, y).unwrap());
        let mut yaw2 = yaw.clone();
        yaw2.push(0.0);
        bigger.evaluate(&inflow, &yaw2).unwrap();
        for i in 0..layout.len() {
            prop_assert!(close(bigger.ws_eff()[i], before.ws_eff[i]));
            prop_assert!(close(bigger.ti_eff()[i], before.ti_eff[i]));
            prop_assert!(close(bigger.power()[i], before.power[i]));
        }
    }

    #[test]
    fn a_lone_turbine_sees_the_free_stream(
        inflow in inflows(), yaw in -45.0..45.0f64, x in -1e4..1e4f64, y in -1e4..1e4f64,
    ) {
        let t = Turbine::v80();
        let mut farm = model().farm(Layout::new(vec![x], vec![y]).unwrap());
        let total = farm.evaluate(&inflow, &[yaw]).unwrap();
        prop_assert_eq!(farm.ws_eff()[0], inflow.ws);
        prop_assert_eq!(farm.ti_eff()[0], inflow.ti);
        prop_assert_eq!(total, t.power(inflow.ws, yaw.to_radians()));
        prop_assert_eq!(farm.ct()[0], t.ct(inflow.ws, yaw.to_radians()));
    }

    #[test]
    fn results_do_not_depend_on_turbine_order(
        ((layout, yaw), perm) in yawed_layouts().prop_flat_map(|(l, yaw)| {
            let idx: Vec<usize> = (0..l.len()).collect();
            (Just((l, yaw)), Just(idx).prop_shuffle())
        }),
        inflow in inflows(),
    ) {
        let mut farm = model().farm(layout.clone());
        let total = farm.evaluate(&inflow, &yaw).unwrap();
        let px: Vec<f64> = perm.iter().map(|&k| layout.x()[k]).collect();
        let py: Vec<f64> = perm.iter().map(|&k| layout.y()[k]).collect();
        let pyaw: Vec<f64> = perm.iter().map(|&k| yaw[k]).collect();
        let mut permuted = model().farm(Layout::new(px, py).unwrap());
        let total_p = permuted.evaluate(&inflow, &pyaw).unwrap();
        prop_assert!(close(total, total_p), "{total} vs {total_p}");
        for (new, &old) in perm.iter().enumerate() {
            prop_assert!(close(permuted.power()[new], farm.power()[old]));
            prop_assert!(close(permuted.ws_eff()[new], farm.ws_eff()[old]));
            prop_assert!(close(permuted.ti_eff()[new], farm.ti_eff()[old]));
            prop_assert!(close(permuted.ct()[new], farm.ct()[old]));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    #[test]
    fn the_optimiser_never_loses_power_and_respects_the_limit(
        layout in layouts(), inflow in inflows(), yaw_max in 5.0..60.0f64,
    ) {
        let mut farm = model().farm(layout);
        let opt = SerialRefine { yaw_max_deg: yaw_max, ..SerialRefine::default() };
        let best = opt.optimize(&mut farm, &inflow).unwrap();
        let nudged = Inflow { wd_deg: inflow.wd_deg + opt.wd_tie_break_deg, ..inflow };
        let zero = vec![0.0; farm.len()];
        let aligned = farm.evaluate(&nudged, &zero).unwrap();
        prop_assert!(best.objective >= aligned, "{} < {aligned}", best.objective);
        prop_assert!(best.yaw_deg.iter().all(|g| g.abs() <= yaw_max));
        let at_setpoints = farm.evaluate(&inflow, &best.yaw_deg).unwrap();
        prop_assert_eq!(at_setpoints, best.power);
    }
}
