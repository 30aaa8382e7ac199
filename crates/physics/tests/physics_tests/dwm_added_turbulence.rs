//! Wake-added turbulence (docs/turbulence.md#wake-added-turbulence): what it must leave alone
//! and what it must keep, its configuration key, and the shared box.

use physics::dwm::flow::FlowField;
use physics::dwm::{AddedTurbulence, DwmConfig, DwmError, DwmFarm, TurbulentInflow};
use physics::{Layout, Turbine};
use proptest::prelude::*;
use std::sync::Arc;
use turbulence::config::AddedTurbulenceKind;
use turbulence::{
    generate_mann, Boundary, FrozenField, MannParams, RandomTurbulence, TurbulenceBox,
    TurbulenceConfig, TurbulenceKind,
};

const RATED: f64 = 2.0e6;

/// A periodic site box around the paper's farm (2048 × 320 × 160 m at 8 m), scaled to TI 0.1.
fn site_field(seed: u64) -> FrozenField {
    let p = MannParams {
        n: [256, 40, 20],
        spacing: [8.0; 3],
        seed,
        ..MannParams::default()
    };
    let mut b = generate_mann(&p).unwrap();
    b.scale_to_ti(0.1, 6.5).unwrap();
    FrozenField::new(Arc::new(b), 6.5, [-500.0, -160.0, 0.0]).unwrap()
}

/// A small isotropic added-turbulence box (200 × 80 × 80 m) scaled to σ_u,th `sigma` m/s.
fn added_box(seed: u64, sigma: f64) -> Arc<TurbulenceBox> {
    let p = MannParams {
        alpha_epsilon: 1.0,
        length_scale: 5.0,
        gamma: 0.0,
        n: [32, 32, 32],
        spacing: [6.25, 2.5, 2.5],
        double: [false; 3],
        seed,
    };
    let mut b = generate_mann(&p).unwrap();
    b.scale_to_ti(sigma, 1.0).unwrap();
    Arc::new(b)
}

fn turbulent_farm(field: &FrozenField, layout: Layout, wd: f64) -> DwmFarm {
    DwmFarm::new(Turbine::v80(), layout, 6.5, wd, DwmConfig::default())
        .unwrap()
        .with_turbulence(field.clone())
        .unwrap()
}

/// Rotor velocities of every turbine at every step of a run with a yaw ramp on turbine 0.
fn trace(mut f: DwmFarm, steps: usize) -> Vec<Vec<[f64; 3]>> {
    (0..steps)
        .map(|k| {
            let mut target = vec![0.0; f.n_turbines()];
            target[0] = if k > 40 { 25.0 } else { 0.0 };
            f.yaw_toward(&target);
            f.step();
            (0..f.n_turbines()).map(|i| f.rotor_velocity(i)).collect()
        })
        .collect()
}

#[test]
fn a_zero_box_changes_nothing_bit_for_bit() {
    let field = site_field(3);
    let layout = Layout::new(vec![0.0, 560.0, 1120.0], vec![0.0, 30.0, -20.0]).unwrap();
    let zero = TurbulenceBox::new(
        [8, 8, 8],
        [5.0; 3],
        [Boundary::Repeat; 3],
        [vec![0.0; 512], vec![0.0; 512], vec![0.0; 512]],
    )
    .unwrap();
    let plain = turbulent_farm(&field, layout.clone(), 272.0);
    let with = plain
        .clone()
        .with_added_turbulence(AddedTurbulence::new(Arc::new(zero)))
        .unwrap();
    assert!(with.added_turbulence().is_some() && plain.added_turbulence().is_none());
    assert_eq!(trace(plain.clone(), 150), trace(with.clone(), 150));
    // Flow pictures too.
    let (mut a, mut b) = (plain, with);
    a.run(500.0);
    b.run(500.0);
    let fa = FlowField::sample(&a, (-100.0, 1300.0), (-150.0, 150.0), 29, 13);
    let fb = FlowField::sample(&b, (-100.0, 1300.0), (-150.0, 150.0), 29, 13);
    assert_eq!((fa.u, fa.v), (fb.u, fb.v));
}

#[test]
fn the_added_term_is_zero_without_deficit_and_gradient() {
    let field = site_field(5);
    let plain = turbulent_farm(&field, Layout::paper(80.0), 270.0);
    let with = plain
        .clone()
        .with_added_turbulence(AddedTurbulence::new(added_box(9, 1.0)))
        .unwrap();
    let (ta, tb) = (trace(plain.clone(), 200), trace(with.clone(), 200));
    // The upstream turbine is in no wake: unchanged bit for bit. The downstream one changes.
    assert!(ta.iter().zip(&tb).all(|(a, b)| a[0] == b[0]));
    let changed = ta.iter().zip(&tb).filter(|(a, b)| a[1] != b[1]).count();
    assert!(changed > 150, "only {changed} of 200 waked steps changed");
    // Upstream of every rotor and far to the side of the wakes, the flow is unchanged.
    let (mut a, mut b) = (plain, with);
    a.run(300.0);
    b.run(300.0);
    let fa = FlowField::sample(&a, (-300.0, -10.0), (-200.0, 200.0), 9, 9);
    let fb = FlowField::sample(&b, (-300.0, -10.0), (-200.0, 200.0), 9, 9);
    assert_eq!((fa.u, fa.v), (fb.u, fb.v));
}

#[test]
fn farms_share_the_added_box() {
    let field = site_field(6);
    let model = AddedTurbulence::new(added_box(2, 1.0));
    let a = turbulent_farm(&field, Layout::paper(80.0), 270.0)
        .with_added_turbulence(model.clone())
        .unwrap();
    let b = a.clone(); // an environment's baseline is a copy of its farm
    let c = turbulent_farm(&field, Layout::paper(80.0), 270.0)
        .with_added_turbulence(model)
        .unwrap();
    let boxed = |f: &DwmFarm| Arc::clone(f.added_turbulence().unwrap().boxed());
    assert!(Arc::ptr_eq(&boxed(&a), &boxed(&b)));
    assert!(Arc::ptr_eq(&boxed(&a), &boxed(&c)));
}

#[test]
fn refused_in_laminar_inflow_and_for_wrong_offsets() {
    let laminar = DwmFarm::new(
        Turbine::v80(),
        Layout::paper(80.0),
        6.5,
        270.0,
        DwmConfig::default(),
    )
    .unwrap();
    let model = AddedTurbulence::new(added_box(2, 1.0));
    let e = laminar.with_added_turbulence(model.clone()).unwrap_err();
    assert!(
        matches!(
            &e,
            DwmError::Invalid {
                field: "added_turbulence",
                ..
            }
        ),
        "{e}"
    );
    let field = site_field(6);
    let e = turbulent_farm(&field, Layout::paper(80.0), 270.0)
        .with_added_turbulence(model.clone().with_offsets(vec![[0.0; 3]; 3]).unwrap())
        .unwrap_err();
    assert!(e.to_string().contains("3 per-source offsets"), "{e}");
    let mut stepped = turbulent_farm(&field, Layout::paper(80.0), 270.0);
    stepped.step();
    assert!(stepped.with_added_turbulence(model).is_err());
}

fn configured(kind: TurbulenceKind, added: AddedTurbulenceKind) -> TurbulenceConfig {
    TurbulenceConfig {
        kind,
        ti: 0.07,
        n: Some([256, 80, 16]),
        spacing: Some([8.0; 3]),
        seed: 11,
        added,
        ..TurbulenceConfig::default()
    }
}

fn farm_from(t: TurbulenceConfig, draw: u64) -> Result<DwmFarm, DwmError> {
    let config = DwmConfig {
        turbulence: t,
        ..DwmConfig::default()
    };
    DwmFarm::new_draw(
        Turbine::v80(),
        Layout::paper(80.0),
        6.5,
        270.0,
        config,
        draw,
    )
}

#[test]
fn the_config_key_attaches_dynamiks_autoscaling_model() {
    let t = configured(TurbulenceKind::Mann, AddedTurbulenceKind::Autoscaling);
    let a = farm_from(t.clone(), 1).unwrap();
    let b = farm_from(t.clone(), 2).unwrap();
    let (ma, mb) = (a.added_turbulence().unwrap(), b.added_turbulence().unwrap());
    // One 128³ box per process (DYNAMIKS' auto-scaling parameters), σ_u,th 1 m/s at 1 m/s.
    assert!(Arc::ptr_eq(ma.boxed(), mb.boxed()));
    assert_eq!(ma.boxed().n(), [128; 3]);
    assert_eq!(ma.boxed().spacing(), [1.5625, 0.625, 0.625]);
    assert_eq!(ma.coefficients(), (0.6, 0.35));
    let ti = ma.boxed().theoretical_ti(1.0).unwrap() * ma.scale();
    assert!((ti - 1.0).abs() < 1e-12, "{ti}");
    assert_eq!(
        ma.boxed().spectrum().map(|s| (s.length_scale, s.gamma)),
        Some((5.0, 0.0))
    );
    // Without the key: no model, and the run is the one it was.
    let plain = farm_from(
        configured(TurbulenceKind::Mann, AddedTurbulenceKind::None),
        1,
    )
    .unwrap();
    assert!(plain.added_turbulence().is_none());
    let (pa, pp) = (trace(a, 80), trace(plain, 80));
    assert!(pa.iter().zip(&pp).all(|(x, y)| x[0] == y[0]));
    assert!(pa.iter().zip(&pp).any(|(x, y)| x[1] != y[1]));
    // The synchronised variant: the site box's spacing, numpy's offsets.
    let s = farm_from(
        configured(TurbulenceKind::Mann, AddedTurbulenceKind::Synchronized),
        1,
    )
    .unwrap();
    let ms = s.added_turbulence().unwrap();
    assert_eq!(ms.boxed().spacing(), [8.0; 3]);
    assert_eq!(
        ms.anchor(),
        &physics::dwm::added_turbulence::Anchor::Offsets(vec![
            [37.0 * 8.0, 12.0 * 8.0, 127.0 * 8.0],
            [107.0 * 8.0, 72.0 * 8.0, 9.0 * 8.0]
        ])
    );
}

#[test]
fn the_config_key_is_refused_where_it_cannot_apply_and_serialises_only_when_set() {
    // Laminar inflow names the key.
    let e = farm_from(
        configured(TurbulenceKind::None, AddedTurbulenceKind::Autoscaling),
        0,
    )
    .unwrap_err();
    match e {
        DwmError::Turbulence(e) => assert_eq!(e.key, "added", "{e}"),
        other => panic!("{other}"),
    }
    // The synchronised model needs a site grid, not white noise; auto-scaling works with noise.
    let e = farm_from(
        configured(TurbulenceKind::Random, AddedTurbulenceKind::Synchronized),
        0,
    )
    .unwrap_err();
    assert!(
        matches!(&e, DwmError::Turbulence(t) if t.key == "added"),
        "{e}"
    );
    let noise = farm_from(
        configured(TurbulenceKind::Random, AddedTurbulenceKind::Autoscaling),
        0,
    )
    .unwrap();
    assert!(matches!(
        noise.turbulence(),
        Some(TurbulentInflow::Random(_))
    ));
    assert!(noise.added_turbulence().is_some());
    // Serialisation: absent when "none", so older configurations are written as before.
    let plain = configured(TurbulenceKind::Mann, AddedTurbulenceKind::None);
    let s = serde_json::to_string(&plain).unwrap();
    assert!(!s.contains("added"), "{s}");
    let set = configured(TurbulenceKind::Mann, AddedTurbulenceKind::Autoscaling);
    let s = serde_json::to_string(&set).unwrap();
    assert!(s.contains("\"added\":\"autoscaling\""), "{s}");
    assert_eq!(serde_json::from_str::<TurbulenceConfig>(&s).unwrap(), set);
    let laminar = serde_json::to_string(&DwmConfig::default()).unwrap();
    assert!(!laminar.contains("turbulence"), "{laminar}");
    let old: TurbulenceConfig = serde_json::from_str(r#"{"kind": "mann"}"#).unwrap();
    assert_eq!(old.added, AddedTurbulenceKind::None);
    let bad = serde_json::from_str::<TurbulenceConfig>(r#"{"kind": "mann", "added": "lots"}"#);
    assert!(bad.is_err());
    // White noise also carries added turbulence through a RandomTurbulence farm built by hand.
    let hand = DwmFarm::new(
        Turbine::v80(),
        Layout::paper(80.0),
        6.5,
        270.0,
        DwmConfig::default(),
    )
    .unwrap()
    .with_turbulence(RandomTurbulence::new(0.05, 6.5, 3).unwrap())
    .unwrap()
    .with_added_turbulence(AddedTurbulence::new(added_box(4, 1.0)))
    .unwrap();
    assert!(hand.added_turbulence().is_some());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, .. ProptestConfig::default() })]

    /// Power stays in [0, rated] and every sensor finite, also with a strong added field.
    #[test]
    fn power_stays_in_range(seed in 1u64..1000, sigma in 0.5f64..4.0, yaw in -30.0f64..30.0,
                            wd in 265.0f64..275.0) {
        let field = site_field(seed % 7 + 1);
        let layout = Layout::new(vec![0.0, 400.0, 800.0], vec![0.0, 0.0, 20.0]).unwrap();
        let mut f = turbulent_farm(&field, layout, wd)
            .with_added_turbulence(AddedTurbulence::new(added_box(seed, sigma)))
            .unwrap();
        for _ in 0..120 {
            f.yaw_toward(&[yaw, 0.0, 0.0]);
            f.step();
            for i in 0..3 {
                let p = f.power(i);
                prop_assert!((0.0..=RATED).contains(&p), "power {} of turbine {}", p, i);
                prop_assert!(f.rotor_velocity(i).iter().all(|v| v.is_finite()));
            }
        }
    }
}
