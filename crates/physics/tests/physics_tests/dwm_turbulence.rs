//! The DWM farm in turbulent inflow (docs/turbulence.md#the-dwm-coupling): the laminar path is
//! unchanged bit for bit, a zero field reproduces it, rotors sense the field at the spec's
//! times, the field's TI reaches the eddy viscosity, and runs are deterministic.

use physics::dwm::rotor::CGI7;
use physics::dwm::{DwmConfig, DwmFarm, TurbulentInflow};
use physics::{Layout, Turbine};
use std::sync::Arc;
use turbulence::{
    generate_mann, Boundary, FrozenField, MannParams, MannSpectrum, RandomTurbulence, TurbulenceBox,
};

/// FNV-1a over the bits of every rotor velocity and power of a 200-step episode on a
/// 4-turbine farm with yaw moves and a wind-direction change (the laminar path's fingerprint).
fn trace_hash(farm: &mut DwmFarm) -> (u64, f64) {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut mix = |x: f64| {
        for b in x.to_bits().to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    let mut energy = 0.0;
    for k in 0..200 {
        let target = [25.0 * ((k / 40) % 2) as f64, -10.0, 5.0, 0.0];
        farm.yaw_toward(&target);
        if k == 120 {
            farm.set_wind_direction(271.5, physics::dwm::YawFrame::Ground);
        }
        farm.step();
        for i in 0..farm.n_turbines() {
            for c in farm.rotor_velocity(i) {
                mix(c);
            }
            mix(farm.power(i));
            energy += farm.power(i);
        }
    }
    (h, energy)
}

const WS: f64 = 7.0;

fn four_turbines(cfg: DwmConfig) -> DwmFarm {
    let layout = Layout::new(vec![0.0, 560.0, 1120.0, 300.0], vec![0.0, 0.0, 40.0, 200.0]).unwrap();
    DwmFarm::new(Turbine::v80(), layout, WS, 268.0, cfg).unwrap()
}

/// The fingerprint of `trace_hash` on `four_turbines(DwmConfig::default())` and the summed
/// power (W), recorded with the code of main at 0dbe377 (before the turbulent path existed),
/// re-recorded when the DWM yaw became one unit (degrees, 2026-12-24: the last bits of the yaw
/// and one ulp of the power), and again the same day when `set_wind_direction` took DYNAMIKS'
/// semantics (each particle keeps its emission point and settled x through a turn; checked
/// step by step against DYNAMIKS in `dwm_dynamiks_wind_direction.rs`), which changes the trace
/// from the turn at step 120 on (246257432.53338453 W before).
const LAMINAR_HASH: u64 = 0xf6c4_d669_1eed_532d;
const LAMINAR_ENERGY: f64 = 246258534.9557928;

#[test]
fn laminar_farm_is_bit_identical_to_the_code_before_turbulence() {
    let mut farm = four_turbines(DwmConfig::default());
    assert!(farm.turbulence().is_none());
    let (h, e) = trace_hash(&mut farm);
    assert_eq!(e.to_bits(), LAMINAR_ENERGY.to_bits(), "summed power {e}");
    assert_eq!(h, LAMINAR_HASH);
}

fn zero_box(n: [usize; 3], spacing: [f64; 3]) -> TurbulenceBox {
    let len = n[0] * n[1] * n[2];
    TurbulenceBox::new(
        n,
        spacing,
        [Boundary::Repeat; 3],
        [vec![0.0; len], vec![0.0; len], vec![0.0; len]],
    )
    .unwrap()
}

#[test]
fn zero_field_takes_the_turbulent_path_and_equals_the_laminar_farm_bit_for_bit() {
    // A box of zeros without spectral parameters (Ainslie TI falls back to config.ti = 0),
    // advected at ws; and white noise of TI 0. Both run every turbulent branch.
    let field = FrozenField::new(Arc::new(zero_box([16, 8, 8], [20.0; 3])), WS, [0.0; 3]).unwrap();
    let noise = RandomTurbulence::new(0.0, WS, 3).unwrap();
    for inflow in [TurbulentInflow::from(field), noise.into()] {
        let mut farm = four_turbines(DwmConfig::default())
            .with_turbulence(inflow)
            .unwrap();
        assert!(farm.turbulence().is_some());
        assert_eq!(farm.ainslie_ti(), 0.0);
        let (h, e) = trace_hash(&mut farm);
        assert_eq!(e.to_bits(), LAMINAR_ENERGY.to_bits(), "summed power {e}");
        assert_eq!(h, LAMINAR_HASH);
    }
}

/// A small periodic Mann box scaled to `ti` at `WS`, covering the paper farm's rotors.
fn mann_box(ti: f64, seed: u64) -> Arc<TurbulenceBox> {
    let p = MannParams {
        length_scale: 29.4,
        n: [256, 16, 16],
        spacing: [8.0, 10.0, 10.0],
        seed,
        ..MannParams::default()
    };
    let mut b = generate_mann(&p).unwrap();
    b.scale_to_ti(ti, WS).unwrap();
    Arc::new(b)
}

fn paper_farm() -> DwmFarm {
    DwmFarm::new(
        Turbine::v80(),
        Layout::paper(80.0),
        WS,
        270.0,
        DwmConfig::default(),
    )
    .unwrap()
}

#[test]
fn rotor_sensors_see_mean_wind_plus_the_box_at_the_new_time() {
    // Turbulence spec §1.6/§3.1: after step n the upstream rotor (no wake on it) senses the
    // CGI-7 average of ws + u′(node, t_n) exactly, for all three components.
    let field = FrozenField::new(mann_box(0.07, 4), WS, [0.0, 0.0, 0.0]).unwrap();
    let mut farm = paper_farm().with_turbulence(field.clone()).unwrap();
    let r = farm.rotor_positions()[0];
    let radius = 40.0;
    let expect = |t: f64| {
        let mut v = [0.0; 3];
        for node in CGI7 {
            let a = field.velocity(r[0], r[1] + node.0 * radius, r[2] + node.1 * radius, t);
            v[0] += node.2 * (WS + a[0] - 0.0);
            v[1] += node.2 * (a[1] - 0.0);
            v[2] += node.2 * (a[2] - 0.0);
        }
        v
    };
    assert_eq!(farm.rotor_velocity(0), expect(0.0));
    let mut powers = Vec::new();
    for _ in 0..120 {
        farm.step();
        assert_eq!(
            farm.rotor_velocity(0),
            expect(farm.time()),
            "t = {}",
            farm.time()
        );
        let u = farm.rotor_velocity(0)[0];
        assert_eq!(farm.power(0), Turbine::v80().power(u, 0.0));
        powers.push(farm.power(1));
    }
    // Power fluctuates, and the sensed direction follows atan2(v, u).
    let mean = powers.iter().sum::<f64>() / powers.len() as f64;
    let sd = (powers.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / powers.len() as f64).sqrt();
    assert!(sd > 5_000.0, "waked power std {sd} W");
    let s = farm.state(0);
    assert_eq!(
        s.wd_deg,
        270.0 + s.velocity[1].atan2(s.velocity[0]).to_degrees()
    );
}

#[test]
fn the_mann_box_theoretical_ti_feeds_the_eddy_viscosity() {
    // Turbulence spec §1.9/§5.1: the Ainslie TI of a Mann box is its theoretical TI at U_T,
    // here 0.07 after scaling, whatever config.ti says.
    let field = FrozenField::new(mann_box(0.07, 1), WS, [0.0; 3]).unwrap();
    let farm = paper_farm().with_turbulence(field).unwrap();
    assert!(
        (farm.ainslie_ti() - 0.07).abs() < 1e-12,
        "{}",
        farm.ainslie_ti()
    );
    // A field without fluctuations but with TI 0.07 (DYNAMIKS' NoTurbulenceField(ti=0.07))
    // is the laminar farm at config.ti = 0.07, bit for bit, and the TI lifts the waked
    // turbine off zero (turbulence spec §5.1: P2 = 79.6 kW at ws 6.5).
    let mut calm = zero_box([64, 8, 8], [8.0, 10.0, 10.0]);
    calm.set_spectrum(Some(MannSpectrum {
        alpha_epsilon: 1.0,
        length_scale: 29.4,
        gamma: 3.9,
    }));
    let ti1 = calm.theoretical_ti(6.5).unwrap();
    calm.set_spectrum(Some(MannSpectrum {
        alpha_epsilon: (0.07 / ti1).powi(2),
        length_scale: 29.4,
        gamma: 3.9,
    }));
    let field = FrozenField::new(Arc::new(calm), 6.5, [0.0; 3]).unwrap();
    let mk = |ti: f64| {
        let cfg = DwmConfig {
            ti,
            ..DwmConfig::default()
        };
        DwmFarm::new(Turbine::v80(), Layout::paper(80.0), 6.5, 270.0, cfg).unwrap()
    };
    let mut turb = mk(0.0).with_turbulence(field).unwrap();
    let mut lam = mk(turb.ainslie_ti());
    assert!((turb.ainslie_ti() - 0.07).abs() < 1e-9);
    for _ in 0..100 {
        turb.step();
        lam.step();
        assert_eq!(turb.rotor_velocity(1), lam.rotor_velocity(1));
    }
    assert!(
        (lam.power(1) - 79_605.0).abs() < 100.0,
        "P2 = {}",
        lam.power(1)
    );
}

#[test]
fn shared_box_runs_are_deterministic_across_farms_and_threads() {
    let boxed = mann_box(0.1, 7);
    let run = |boxed: Arc<TurbulenceBox>| {
        let field = FrozenField::new(boxed, WS, [0.0, -100.0, 0.0]).unwrap();
        let mut farm = four_turbines(DwmConfig::default())
            .with_turbulence(field)
            .unwrap();
        trace_hash(&mut farm)
    };
    let a = run(boxed.clone());
    let handles: Vec<_> = (0..2)
        .map(|_| {
            let b = boxed.clone();
            std::thread::spawn(move || run(b))
        })
        .collect();
    for h in handles {
        assert_eq!(h.join().unwrap(), a);
    }
    assert_ne!(a.0, LAMINAR_HASH);
    // White noise: the same seed gives the same run.
    let noise = |seed| {
        let mut f = four_turbines(DwmConfig::default())
            .with_turbulence(RandomTurbulence::new(0.1, WS, seed).unwrap())
            .unwrap();
        trace_hash(&mut f)
    };
    assert_eq!(noise(5), noise(5));
    assert_ne!(noise(5), noise(6));
}

#[test]
fn attaching_turbulence_is_refused_after_the_first_step_and_names_the_parameter() {
    let mut farm = paper_farm();
    farm.step();
    let field = FrozenField::new(mann_box(0.07, 1), WS, [0.0; 3]).unwrap();
    let err = farm.with_turbulence(field).unwrap_err();
    assert!(err.to_string().contains("`turbulence`"), "{err}");
    // A transport speed whose cut-off exceeds Nyquist names dt_s.
    let fast = FrozenField::new(mann_box(0.07, 1), 200.0, [0.0; 3]).unwrap();
    let err = paper_farm().with_turbulence(fast).unwrap_err();
    assert!(err.to_string().contains("`dt_s`"), "{err}");
}
