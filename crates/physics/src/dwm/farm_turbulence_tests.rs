//! Particle meandering in turbulence (turbulence spec §4), checked on the farm's particles.

use super::*;
use proptest::prelude::*;
use std::sync::Arc;
use turbulence::{generate_mann, Boundary, FrozenField, MannParams, TurbulenceBox};

/// A box whose fluctuation is the constant `c` everywhere.
fn uniform_box(c: [f32; 3]) -> Arc<TurbulenceBox> {
    let n = [8, 4, 4];
    let len = 8 * 4 * 4;
    let b =
        TurbulenceBox::new(n, [50.0; 3], [Boundary::Repeat; 3], c.map(|v| vec![v; len])).unwrap();
    Arc::new(b)
}

fn paper(ws: f64) -> DwmFarm {
    DwmFarm::new(
        Turbine::v80(),
        Layout::paper(80.0),
        ws,
        270.0,
        DwmConfig::default(),
    )
    .unwrap()
}

#[test]
fn a_steady_crosswind_carries_the_wake_sideways_at_the_filtered_speed() {
    // v′ = 0.5 m/s, w′ = −0.2 m/s everywhere: the filter's DC gain is 1, so every particle's
    // base velocity tends to (U_T, 0.5, −0.2), and the wake drifts by v′ per second of travel
    // (the x speed being U_T minus the Hill-vortex term, at most 0.4·ΔU at zero yaw).
    let (ws, c) = (6.5, [0.0f32, 0.5, -0.2]);
    let field = FrozenField::new(uniform_box(c), ws, [0.0; 3]).unwrap();
    let mut f = paper(ws).with_turbulence(field).unwrap();
    // Every particle starts with the reset velocity (spec §4.4).
    for t in &f.trains {
        assert!(t.vel.iter().all(|v| *v == [ws, 0.5, -0.2f32 as f64]));
    }
    f.run(600.0);
    let t = &f.trains[0];
    let mut checked = 0;
    for p in 0..t.len() {
        if t.frozen[p] || !t.active[p] {
            continue;
        }
        let v = t.vel[p];
        assert_eq!(v[0], ws);
        assert!(
            (v[1] - 0.5).abs() < 1e-12 && (v[2] + 0.2).abs() < 1e-8,
            "{v:?}"
        );
        let dx = t.pos[p][0] - t.origin[p][0];
        if t.emitted[p] && dx > 0.0 {
            let (dy, dz) = (t.pos[p][1] - t.origin[p][1], t.pos[p][2] - t.origin[p][2]);
            // Δy/Δx = v′/u_x with u_x in [0.6 U, U]; z follows w′ the same way.
            assert!(dy >= 0.5 / ws * dx * (1.0 - 1e-9), "dy {dy} dx {dx}");
            assert!(
                dy <= 0.5 / (0.6 * ws) * dx * (1.0 + 1e-9),
                "dy {dy} dx {dx}"
            );
            assert!((dz / dy + 0.4).abs() < 1e-6, "dz {dz} dy {dy}");
            checked += 1;
        }
    }
    assert!(checked > 20, "{checked} particles checked");
    // The wake passes WT2 off-centre, so it produces more than in the aligned laminar wake.
    let mut lam = paper(ws);
    lam.run(600.0);
    assert!(
        f.power(1) > lam.power(1) + 50_000.0,
        "{} vs {}",
        f.power(1),
        lam.power(1)
    );
}

#[test]
fn the_boundary_particle_is_filtered_at_the_rotor_and_emitted_with_that_velocity() {
    // Spec §4.4: after a step that reset it, the boundary particle's stored velocity is the
    // reset value (U_T, v′, w′)(rotor, t_{n−1}), to rounding; it never leaves the rotor.
    let ws = 8.0;
    let p = MannParams {
        n: [128, 8, 8],
        spacing: [8.0, 20.0, 20.0],
        seed: 11,
        ..MannParams::default()
    };
    let mut b = generate_mann(&p).unwrap();
    b.scale_to_ti(0.1, ws).unwrap();
    let field = FrozenField::new(Arc::new(b), ws, [0.0; 3]).unwrap();
    let mut f = paper(ws).with_turbulence(field.clone()).unwrap();
    let mut resets = 0;
    for _ in 0..60 {
        let t_prev = f.time();
        let before = f.trains[0].boundary;
        f.step();
        let t = &f.trains[0];
        let r = f.rotor[0];
        assert_eq!(t.pos[t.boundary], r);
        if t.boundary != before {
            let s = field.velocity(r[0], r[1], r[2], t_prev);
            let v = t.vel[t.boundary];
            assert_eq!(v[0], ws);
            assert!((v[1] - s[1]).abs() < 1e-14 && (v[2] - s[2]).abs() < 1e-14);
            resets += 1;
        }
    }
    assert!(resets > 10);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10, rng_seed: proptest::test_runner::RngSeed::Fixed(17), ..ProptestConfig::default() })]

    /// In random small Mann boxes at random TIs, wind speeds and yaws, every deficit stays in
    /// [0, 1], every power in [0, rated] and every sensor finite.
    #[test]
    fn deficits_and_powers_stay_physical_in_random_boxes(
        ws in 4.0f64..14.0, ti in 0.02f64..0.25, gamma in 0.0f64..4.0,
        seed in 0u64..1000, yaw in -30.0f64..30.0, wd in 262.0f64..278.0,
    ) {
        let p = MannParams {
            length_scale: 29.4,
            gamma,
            n: [64, 8, 8],
            spacing: [16.0, 20.0, 20.0],
            seed,
            ..MannParams::default()
        };
        let mut b = generate_mann(&p).unwrap();
        b.scale_to_ti(ti, ws).unwrap();
        let field = FrozenField::new(Arc::new(b), ws, [0.0, -80.0, 0.0]).unwrap();
        let layout = Layout::new(vec![0.0, 400.0, 800.0], vec![0.0, 30.0, -20.0]).unwrap();
        let mut f = DwmFarm::new(Turbine::v80(), layout, ws, wd, DwmConfig::default())
            .unwrap()
            .with_turbulence(field)
            .unwrap();
        prop_assert!((f.ainslie_ti() - ti).abs() < 1e-9);
        f.set_yaw_deg(&[yaw, -yaw / 2.0, 0.0]);
        let rated = f.turbine().rated_power();
        for _ in 0..80 {
            f.step();
            for i in 0..3 {
                let pw = f.power(i);
                prop_assert!((0.0..=rated).contains(&pw), "P{} = {}", i, pw);
                prop_assert!(f.rotor_velocity(i).iter().all(|v| v.is_finite()));
            }
            for t in &f.trains {
                for q in 0..t.len() {
                    if t.active[q] {
                        let m = t.profile[q].min_u;
                        prop_assert!((0.0..=1.0).contains(&m), "min U = {}", m);
                    }
                }
            }
        }
    }
}
