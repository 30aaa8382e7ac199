//! The environment in turbulent inflow (`twin.dwm.turbulence`,
//! docs/turbulence.md#turbulence-in-the-environment): one realisation per episode from its
//! seed, the baseline in the same turbulence (a zero-yaw controller gains exactly nothing),
//! one box for every environment copy, snapshots, and bad keys named.

use env::{Clean, EnvConfig, Environment, FarmEnv, Procedural};
use physics::dwm::TurbulentInflow;
use physics::{Layout, Turbine};
use std::sync::Arc;
use turbulence::{TurbulenceConfig, TurbulenceKind};

/// A small Mann box covering the paper's farm, so that the tests run in seconds.
fn small_mann() -> TurbulenceConfig {
    TurbulenceConfig {
        kind: TurbulenceKind::Mann,
        ti: 0.07,
        n: Some([512, 80, 16]),
        spacing: Some([8.0; 3]),
        ..TurbulenceConfig::default()
    }
}

fn config(t: TurbulenceConfig, steps: usize) -> EnvConfig {
    let mut c = EnvConfig {
        episode_steps: steps,
        ..EnvConfig::default()
    };
    c.twin.dwm.turbulence = t;
    c
}

fn env(t: TurbulenceConfig, steps: usize) -> FarmEnv<Clean> {
    FarmEnv::new(
        Turbine::v80(),
        Layout::paper(80.0),
        config(t, steps),
        Clean::new(),
    )
    .unwrap()
}

/// Rewards and upstream sensed wind speeds of an episode under a fixed action.
fn episode(e: &mut FarmEnv<Clean>, seed: u64, action: [f32; 2]) -> (Vec<f64>, Vec<f64>) {
    let (_, info) = e.reset(Some(seed)).unwrap();
    let mut ws = vec![info.truth[0][0]];
    let mut rewards = vec![];
    loop {
        let s = e.step(&action).unwrap();
        rewards.push(s.reward);
        ws.push(s.info.truth[0][0]);
        if s.truncated {
            return (rewards, ws);
        }
    }
}

#[test]
fn each_episode_is_its_own_realisation_and_the_baseline_shares_it() {
    for t in [
        small_mann(),
        TurbulenceConfig {
            kind: TurbulenceKind::Random,
            ..TurbulenceConfig::default()
        },
    ] {
        let mut e = env(t.clone(), 30);
        // Zero yaw: the controlled farm is its baseline in the same turbulence, so the reward
        // is exactly 0 at every step although the power fluctuates.
        let (rewards, ws) = episode(&mut e, 7, [0.0, 0.0]);
        assert!(
            rewards.iter().all(|&r| r == 0.0),
            "{:?}: {rewards:?}",
            t.kind
        );
        let spread = ws.iter().cloned().fold(f64::MIN, f64::max)
            - ws.iter().cloned().fold(f64::MAX, f64::min);
        assert!(
            spread > 0.05,
            "{:?}: upstream ws spread {spread} m/s",
            t.kind
        );
        // The same seed repeats the episode; another seed gives other turbulence.
        let again = episode(&mut e, 7, [0.0, 0.0]).1;
        assert_eq!(ws, again);
        let other = episode(&mut e, 8, [0.0, 0.0]).1;
        assert_ne!(ws, other);
        // Steering still changes the reward.
        let (steered, _) = episode(&mut e, 7, [-1.0, 0.0]);
        assert!(steered.iter().any(|&r| r != 0.0));
    }
}

#[test]
fn env_copies_share_one_box() {
    let a = env(small_mann(), 5);
    let b = env(small_mann(), 5);
    let mut envs = [a, b];
    let boxes: Vec<_> = envs
        .iter_mut()
        .enumerate()
        .map(|(k, e)| {
            e.reset(Some(k as u64)).unwrap();
            match e.twin().unwrap().agent().turbulence() {
                Some(TurbulentInflow::Frozen(f)) => Arc::clone(f.boxed()),
                other => panic!("{other:?}"),
            }
        })
        .collect();
    assert!(Arc::ptr_eq(&boxes[0], &boxes[1]));
    // The baseline holds the same box too.
    match envs[0].twin().unwrap().baseline().turbulence() {
        Some(TurbulentInflow::Frozen(f)) => assert!(Arc::ptr_eq(f.boxed(), &boxes[0])),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_snapshot_replays_the_turbulent_episode() {
    let mut e = FarmEnv::new(
        Turbine::v80(),
        Layout::paper(80.0),
        config(small_mann(), 20),
        Procedural::paper(),
    )
    .unwrap();
    e.reset(Some(3)).unwrap();
    for k in 0..6 {
        e.step(&[0.5, -0.2 * k as f32]).unwrap();
    }
    let snap = e.snapshot();
    let next = e.step(&[1.0, 0.0]).unwrap();
    let mut r = FarmEnv::new(
        Turbine::v80(),
        Layout::paper(80.0),
        config(small_mann(), 20),
        Procedural::paper(),
    )
    .unwrap();
    r.restore(&snap).unwrap();
    assert_eq!(r.step(&[1.0, 0.0]).unwrap(), next);
}

#[test]
fn laminar_configurations_keep_no_turbulence_key() {
    let text = toml::to_string(&EnvConfig::default()).unwrap();
    assert!(!text.contains("turbulence"), "{text}");
    let parsed: EnvConfig = toml::from_str(
        "[twin.dwm.turbulence]\nkind = \"mann\"\nti = 0.1\nn = [512, 80, 16]\nspacing = [8.0, 8.0, 8.0]\n",
    )
    .unwrap();
    assert_eq!(parsed.twin.dwm.turbulence.kind, TurbulenceKind::Mann);
    assert_eq!(parsed.twin.dwm.turbulence.length_scale, 33.6);
    let round: EnvConfig = toml::from_str(&toml::to_string(&parsed).unwrap()).unwrap();
    assert_eq!(round, parsed);
    let e = toml::from_str::<EnvConfig>("[twin.dwm.turbulence]\nkind = \"kaimal\"\n").unwrap_err();
    assert!(e.to_string().contains("kaimal"), "{e}");
    let e = toml::from_str::<EnvConfig>("[twin.dwm.turbulence]\nsigma = 1.0\n").unwrap_err();
    assert!(e.to_string().contains("sigma"), "{e}");
}

#[test]
fn bad_turbulence_is_refused_naming_the_key() {
    for (t, key) in [
        (
            TurbulenceConfig {
                ti: -0.1,
                ..small_mann()
            },
            "twin.dwm.turbulence.ti",
        ),
        (
            TurbulenceConfig {
                n: Some([512, 40, 16]),
                ..small_mann()
            },
            "twin.dwm.turbulence.n",
        ),
        (
            TurbulenceConfig {
                kind: TurbulenceKind::File,
                path: Some("/nonexistent/box_".into()),
                ..small_mann()
            },
            "twin.dwm.turbulence.path",
        ),
    ] {
        let e = FarmEnv::new(
            Turbine::v80(),
            Layout::paper(80.0),
            config(t, 5),
            Clean::new(),
        )
        .err()
        .expect("refused");
        assert_eq!(e.key, key, "{e}");
    }
}
