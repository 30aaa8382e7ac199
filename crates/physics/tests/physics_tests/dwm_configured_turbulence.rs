//! The configured turbulence of a DWM farm (`DwmConfig::turbulence`,
//! docs/turbulence.md#turbulence-in-the-environment): realisations by draw, one shared box,
//! the target TI, and bad settings named by key.

use physics::dwm::{DwmConfig, DwmError, DwmFarm, TurbulentInflow};
use physics::{Layout, Turbine};
use std::sync::Arc;
use turbulence::{
    generate_mann, hawc2::hawc2_file_names, MannParams, TurbulenceConfig, TurbulenceKind,
};

/// A small Mann box that covers the paper's farm (640 m across, 128 m up at 8 m).
fn mann(ti: f64) -> TurbulenceConfig {
    TurbulenceConfig {
        kind: TurbulenceKind::Mann,
        ti,
        n: Some([256, 80, 16]),
        spacing: Some([8.0; 3]),
        seed: 11,
        ..TurbulenceConfig::default()
    }
}

fn config(t: TurbulenceConfig) -> DwmConfig {
    DwmConfig {
        turbulence: t,
        ..DwmConfig::default()
    }
}

fn farm(t: TurbulenceConfig, ws: f64, draw: u64) -> Result<DwmFarm, DwmError> {
    DwmFarm::new_draw(
        Turbine::v80(),
        Layout::paper(80.0),
        ws,
        270.0,
        config(t),
        draw,
    )
}

fn run(mut f: DwmFarm, steps: usize) -> Vec<[f64; 2]> {
    (0..steps)
        .map(|_| {
            f.step();
            [f.power(0), f.power(1)]
        })
        .collect()
}

fn frozen(f: &DwmFarm) -> &turbulence::FrozenField {
    match f.turbulence() {
        Some(TurbulentInflow::Frozen(z)) => z,
        other => panic!("expected a frozen box, got {other:?}"),
    }
}

#[test]
fn draws_are_realisations_of_one_shared_box_at_the_target_ti() {
    let a = farm(mann(0.07), 6.5, 3).unwrap();
    let b = farm(mann(0.07), 6.8, 4).unwrap();
    // One box for both (the process-wide cache), placed differently, scaled per mean speed.
    assert!(Arc::ptr_eq(frozen(&a).boxed(), frozen(&b).boxed()));
    assert_ne!(frozen(&a).offset(), frozen(&b).offset());
    for (f, ws) in [(&a, 6.5), (&b, 6.8)] {
        assert!((f.ainslie_ti() - 0.07).abs() < 1e-12, "{}", f.ainslie_ti());
        assert_eq!(frozen(f).transport_speed(), ws);
        assert_eq!(frozen(f).offset()[2], 0.0, "box z origin at the ground");
    }
    // The same draw is the same run, bit for bit; another draw is another run.
    let again = farm(mann(0.07), 6.5, 3).unwrap();
    let (ra, rb) = (run(a.clone(), 60), run(again, 60));
    assert_eq!(ra, rb);
    let other = run(farm(mann(0.07), 6.5, 5).unwrap(), 60);
    assert_ne!(ra, other);
    // The upstream power fluctuates (laminar: constant 371 kW once spun up).
    let p0: Vec<f64> = ra[40..].iter().map(|p| p[0]).collect();
    let spread =
        p0.iter().cloned().fold(f64::MIN, f64::max) - p0.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread > 10_000.0, "upstream power spread {spread} W");
}

#[test]
fn the_scaled_field_has_the_target_sample_ti_on_average() {
    // The box is scaled by its theoretical TI (hipersim's scale_TI): the sample σ_u of a box
    // scatters around the target, so check the sampled σ_u/U over a whole box plane set.
    let f = farm(mann(0.1), 6.5, 0).unwrap();
    let z = frozen(&f);
    let (n, s) = (z.boxed().n(), z.boxed().spacing());
    let mut sum = 0.0;
    let mut sq = 0.0;
    let mut k = 0.0;
    for i in 0..n[0] {
        for j in 0..n[1] {
            let u = z.velocity(i as f64 * s[0], j as f64 * s[1], 72.0, 0.0)[0];
            sum += u;
            sq += u * u;
            k += 1.0;
        }
    }
    let sigma = (sq / k - (sum / k).powi(2)).sqrt();
    let ti = sigma / 6.5;
    assert!((0.07..0.13).contains(&ti), "sample TI {ti} for target 0.1");
}

#[test]
fn white_noise_is_seeded_by_the_draw() {
    let noise = TurbulenceConfig {
        kind: TurbulenceKind::Random,
        ti: 0.05,
        ..TurbulenceConfig::default()
    };
    let a = run(farm(noise.clone(), 6.5, 1).unwrap(), 30);
    assert_eq!(a, run(farm(noise.clone(), 6.5, 1).unwrap(), 30));
    assert_ne!(a, run(farm(noise.clone(), 6.5, 2).unwrap(), 30));
    assert_eq!(farm(noise, 6.5, 1).unwrap().ainslie_ti(), 0.05);
}

#[test]
fn laminar_ignores_the_draw_and_is_the_plain_farm() {
    let plain = DwmFarm::new(
        Turbine::v80(),
        Layout::paper(80.0),
        6.5,
        270.0,
        DwmConfig::default(),
    )
    .unwrap();
    let drawn = farm(TurbulenceConfig::default(), 6.5, 99).unwrap();
    assert!(drawn.turbulence().is_none());
    assert_eq!(run(plain, 40), run(drawn, 40));
}

#[test]
fn a_file_box_is_scaled_by_its_sample_sigma() {
    let dir = std::env::temp_dir().join(format!("windarena-cfg-box-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = dir.join("box_");
    let n = [64, 80, 16];
    let boxed = generate_mann(&MannParams {
        n,
        spacing: [8.0; 3],
        seed: 3,
        ..MannParams::default()
    })
    .unwrap();
    boxed
        .write_hawc2(hawc2_file_names(&base.to_string_lossy()))
        .unwrap();
    let file = TurbulenceConfig {
        kind: TurbulenceKind::File,
        ti: 0.08,
        path: Some(base.clone()),
        n: Some(n),
        spacing: Some([8.0; 3]),
        ..TurbulenceConfig::default()
    };
    let f = farm(file.clone(), 6.5, 0).unwrap();
    let z = frozen(&f);
    let sigma_u = z.boxed().mean_and_std().1[0] * z.scale();
    assert!((sigma_u / 6.5 - 0.08).abs() < 1e-9, "{}", sigma_u / 6.5);
    assert!((f.ainslie_ti() - 0.08).abs() < 1e-15);
    // A grid that does not match the files' size: named, with both sizes.
    let wrong = TurbulenceConfig {
        n: Some([32, 80, 16]),
        ..file
    };
    let e = farm(wrong, 6.5, 0).unwrap_err();
    let DwmError::Turbulence(t) = &e else {
        panic!("{e}")
    };
    assert_eq!(t.key, "path");
    assert!(
        t.message.contains("box_u.turb") && t.message.contains("bytes"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_settings_name_their_key() {
    let key = |t: TurbulenceConfig| match farm(t, 6.5, 0).unwrap_err() {
        DwmError::Turbulence(e) => e.key,
        e => panic!("{e}"),
    };
    assert_eq!(key(mann(-0.07)), "ti");
    assert_eq!(
        key(TurbulenceConfig {
            length_scale: -1.0,
            ..mann(0.07)
        }),
        "length_scale"
    );
    // 40 points at 8 m are 320 m across: the farm spans 560 m plus a rotor.
    assert_eq!(
        key(TurbulenceConfig {
            n: Some([256, 40, 16]),
            ..mann(0.07)
        }),
        "n"
    );
    assert_eq!(
        key(TurbulenceConfig {
            kind: TurbulenceKind::File,
            path: Some("/nonexistent/box_".into()),
            ..mann(0.07)
        }),
        "path"
    );
}
