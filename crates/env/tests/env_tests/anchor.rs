//! The anchored observation (`anchor`, `wd_ewma_s`; docs/decisions.md#the-anchored-observation):
//! the full sensed history read at every step, then step 0's sensed reading held for the
//! episode, then each turbine's circular EWMA of its sensed wind direction, then own yaw; off,
//! the environment is what it was, bit for bit; a snapshot brings both back exactly.

use env::{
    AgainstAdversary, ConstantPolicy, EnvConfig, Environment, ErrorStart, FarmEnv, InflowConfig,
    Procedural, Signal, TwoPlayerFarmEnv, WdSchedule,
};
use physics::{Layout, Turbine};

/// A turning wind (a ramp across the row's axis from 300 s on), 30 steps.
fn turning(anchor: bool, wd_ewma_s: Option<f64>) -> EnvConfig {
    EnvConfig {
        inflow: InflowConfig {
            wd_series: WdSchedule::Ramp {
                start_s: 300.0,
                rate_deg_s: 0.05,
                excursion_deg: 6.0,
            },
            ..InflowConfig::fixed(6.5, 268.0)
        },
        episode_steps: 30,
        proprioception: true,
        anchor,
        wd_ewma_s,
        ..EnvConfig::default()
    }
}

fn noisy(c: EnvConfig) -> FarmEnv<Procedural> {
    FarmEnv::new(Turbine::v80(), Layout::paper(80.0), c, Procedural::paper()).unwrap()
}

fn action(k: usize) -> [f32; 2] {
    [if k < 12 { -1.0 } else { 0.3 }, 0.1]
}

/// The anchored observation is the plain one with two blocks inserted before own yaw: its
/// history and own yaw are bit for bit the plain environment's (the history keeps moving with
/// the turning wind), the anchor is step 0's sensed reading at every later step, and the
/// rewards are the same (the observation changes nothing in the farm).
#[test]
fn the_anchor_is_step_zeros_reading_beside_the_moving_history() {
    let on = turning(true, Some(60.0));
    let layout = on.observation_layout(2);
    let (mut plain, mut anchored) = (noisy(turning(false, None)), noisy(on.clone()));
    assert_eq!(Environment::observation_len(&anchored), 88 + 8 + 2 + 2);
    let history = layout.history_len();
    let (p0, _) = plain.reset(Some(5)).unwrap();
    let (a0, info0) = anchored.reset(Some(5)).unwrap();
    let own = |obs: &[f32]| obs[obs.len() - 2..].to_vec();
    assert_eq!(a0[..history], p0[..history]);
    assert_eq!(own(&a0), own(&p0));
    let anchor_of = |obs: &[f32]| -> Vec<f32> {
        (0..2)
            .flat_map(|i| Signal::ALL.map(|s| obs[layout.anchor_index(i, s).unwrap()]))
            .collect()
    };
    let step0: Vec<f32> = (0..2)
        .flat_map(|i| Signal::ALL.map(|s| on.scale.scale(s, info0.sensed[i][s as usize])))
        .collect();
    assert_eq!(
        anchor_of(&a0),
        step0,
        "the anchor is step 0's sensed reading"
    );
    // The clean observation's anchor is step 0's true reading.
    let clean0: Vec<f32> = (0..2)
        .flat_map(|i| Signal::ALL.map(|s| on.scale.scale(s, info0.truth[i][s as usize])))
        .collect();
    assert_eq!(anchor_of(&info0.clean_obs), clean0);
    assert_ne!(
        step0, clean0,
        "the procedural noise is in the sensed anchor"
    );
    let current_wd = |obs: &[f32]| obs[layout.history_index(1, Signal::Wd, 0)];
    for k in 0..30 {
        let (rp, ra) = (
            plain.step(&action(k)).unwrap(),
            anchored.step(&action(k)).unwrap(),
        );
        assert_eq!(ra.reward.to_bits(), rp.reward.to_bits(), "step {k}");
        assert_eq!(
            ra.obs[..history],
            rp.obs[..history],
            "step {k}: the history"
        );
        assert_eq!(own(&ra.obs), own(&rp.obs), "step {k}: own yaw, last");
        assert_eq!(anchor_of(&ra.obs), step0, "step {k}: the anchor holds");
        assert_eq!(anchor_of(&ra.info.clean_obs), clean0, "step {k}");
        // The history's current entry is this step's sensed reading.
        let wd = on
            .scale
            .scale(Signal::Wd, ra.info.sensed[1][Signal::Wd as usize]);
        assert_eq!(current_wd(&ra.obs), wd, "step {k}");
        if ra.truncated {
            break;
        }
    }
    // The wind turned by 6° (about 0.033 in the wd scaling): the history followed it.
    let moved = current_wd(anchored.observation()) - current_wd(&a0);
    assert!(moved > 0.025, "the history moved by {moved}");
}

/// Off (`anchor = false`, `wd_ewma_s` unset, written out or left to the defaults) the
/// environment is the one before the options existed: the same configuration, the same
/// observation and clean observation, rewards and snapshots, bit for bit over an episode.
#[test]
fn off_the_observation_is_what_it_was_bit_for_bit() {
    let spelled: EnvConfig = toml::from_str("anchor = false\n").unwrap();
    assert_eq!(spelled, EnvConfig::default());
    let mut off = turning(false, None);
    off.proprioception = false;
    let base = EnvConfig {
        inflow: off.inflow.clone(),
        episode_steps: off.episode_steps,
        ..EnvConfig::default()
    };
    assert_eq!(format!("{off:?}"), format!("{base:?}"));
    assert_eq!(
        serde_json::to_string(&off).unwrap(),
        serde_json::to_string(&base).unwrap()
    );
    let (mut a, mut b) = (noisy(off), noisy(base));
    assert_eq!(Environment::observation_len(&a), 88);
    let (oa, ia) = a.reset(Some(9)).unwrap();
    let (ob, ib) = b.reset(Some(9)).unwrap();
    assert_eq!((oa, ia), (ob, ib));
    for k in 0..30 {
        let (ra, rb) = (a.step(&action(k)).unwrap(), b.step(&action(k)).unwrap());
        assert_eq!(ra, rb, "step {k}");
    }
    assert_eq!(a.snapshot().to_bytes(), b.snapshot().to_bytes());
}

/// The estimate is WindGym's circular EWMA of each turbine's sensed wind direction, one update
/// per reading from the episode's first (warm-up) reading on, reported beside the latest
/// reading. Checked by hand in a wind that swings across north (a sine of 3° about 0.5°): every
/// reading of the persistent attacker's sequential game is seen, its wind-direction errors
/// swung between ±5° at the full rate (a triangle of 20 readings).
#[test]
fn the_estimate_is_the_circular_ewma_of_the_sensed_wind_direction_across_north() {
    let tau = 40.0;
    let mut c = EnvConfig {
        inflow: InflowConfig {
            wd_series: WdSchedule::Sine {
                amplitude_deg: 3.0,
                period_s: 300.0,
            },
            ..InflowConfig::fixed(6.5, 0.5)
        },
        episode_steps: 25,
        anchor: true,
        wd_ewma_s: Some(tau),
        ..EnvConfig::default()
    };
    c.errors.start = ErrorStart::Adversary;
    let layout = c.observation_layout(2);
    let mut game = TwoPlayerFarmEnv::new(Turbine::v80(), Layout::paper(80.0), c.clone()).unwrap();
    // The adversary's action before reading n: wd errors up, down, down, up by 5° (5 readings
    // each at the full rate), the rest still.
    let push = |n: usize| {
        let mut a = vec![0.0f32; 8];
        for i in 0..2 {
            a[4 * i + Signal::Wd as usize] = if matches!((n / 5) % 4, 0 | 3) {
                1.0
            } else {
                -1.0
            };
        }
        a
    };
    let alpha = 1.0 - (-c.twin.dt_env_s / tau).exp();
    let mut z: Vec<[f64; 2]> = Vec::new();
    let (mut below, mut above, mut seam) = (false, false, false);
    let mut check = |obs: &[f32], sensed: &[[f64; 4]]| {
        for (i, r) in sensed.iter().enumerate() {
            let wd = r[Signal::Wd as usize];
            eprintln!("turbine {i}: {wd}");
            below |= wd.rem_euclid(360.0) > 350.0;
            above |= wd.rem_euclid(360.0) < 10.0;
            let u = [wd.to_radians().cos(), wd.to_radians().sin()];
            if z.len() < 2 {
                z.push(u);
            } else {
                z[i] = [
                    (1.0 - alpha) * z[i][0] + alpha * u[0],
                    (1.0 - alpha) * z[i][1] + alpha * u[1],
                ];
            }
        }
        for (i, r) in sensed.iter().enumerate() {
            let mean = z[i][1].atan2(z[i][0]).to_degrees();
            // On the branch within 180° of the reading (the readings wrap into [0°, 360°)).
            let wd = r[Signal::Wd as usize];
            let beside = wd + (mean - wd + 180.0).rem_euclid(360.0) - 180.0;
            let got = obs[layout.wd_estimate_index(i).unwrap()];
            let want = c.scale.scale(Signal::Wd, beside);
            seam |= (beside - mean).abs() > 1.0;
            assert!(
                (got - want).abs() < 1e-6,
                "turbine {i}: {got} vs {want} ({mean}°)"
            );
        }
    };
    game.reset_sequential(Some(3)).unwrap();
    let mut readings = 0;
    while game.in_warm_up() {
        let (obs, info) = game.sense(&push(readings)).unwrap();
        check(&obs, &info.sensed);
        readings += 1;
    }
    assert_eq!(readings, c.twin.warm_up_steps - 1);
    let (obs0, info0) = game.sense(&push(readings)).unwrap();
    check(&obs0, &info0.sensed);
    let anchor_wd = |obs: &[f32], i| obs[layout.anchor_index(i, Signal::Wd).unwrap()];
    for k in 0..25 {
        let (_, _, truncated) = game.advance(&[0.0, 0.0]).unwrap();
        let (obs, info) = game.sense(&push(readings + 1 + k)).unwrap();
        check(&obs, &info.sensed);
        for i in 0..2 {
            assert_eq!(anchor_wd(&obs, i), anchor_wd(&obs0, i), "step {k}");
        }
        if truncated {
            break;
        }
    }
    assert!(below && above, "the readings cross north");
    assert!(seam, "an estimate beside a reading across the seam at 360°");
}

/// A snapshot taken mid-episode, restored into an environment that has run another episode
/// (so its anchor and estimate hold other values), continues bit for bit: the replay rebuilds
/// the anchor and the estimate from the episode's own readings. Also through the bytes, and for
/// the two-player game under the persistent attacker.
#[test]
fn a_snapshot_restores_the_anchor_and_the_estimate_bit_for_bit() {
    let c = turning(true, Some(30.0));
    let mut a = noisy(c.clone());
    a.reset(Some(21)).unwrap();
    for k in 0..9 {
        a.step(&action(k)).unwrap();
    }
    let snap = a.snapshot();
    let bytes = snap.to_bytes();
    let mut b = noisy(c.clone());
    b.reset(Some(8)).unwrap();
    for k in 0..4 {
        b.step(&action(k + 3)).unwrap();
    }
    assert_ne!(b.observation(), a.observation());
    Environment::restore(&mut b, &env::EnvSnapshot::from_bytes(&bytes).unwrap()).unwrap();
    assert_eq!(b.observation(), a.observation());
    assert_eq!(b.clean_observation(), a.clean_observation());
    for k in 9..30 {
        let (ra, rb) = (a.step(&action(k)).unwrap(), b.step(&action(k)).unwrap());
        assert_eq!(ra, rb, "step {k}");
        if ra.truncated {
            break;
        }
    }

    // The two-player game, the persistent attacker: snapshot inside the episode.
    let mut c = c;
    c.errors.start = ErrorStart::Adversary;
    let farm = || (Turbine::v80(), Layout::paper(80.0));
    let (t, l) = farm();
    let mut g = TwoPlayerFarmEnv::new(t, l, c.clone()).unwrap();
    let adv = |k: usize| -> Vec<f32> { (0..8).map(|j| ((k + j) % 3) as f32 - 1.0).collect() };
    g.reset_sequential(Some(4)).unwrap();
    let mut k = 0;
    while g.in_warm_up() {
        g.sense(&adv(k)).unwrap();
        k += 1;
    }
    for _ in 0..6 {
        g.sense(&adv(k)).unwrap();
        g.advance(&action(k)).unwrap();
        k += 1;
    }
    let snap = g.snapshot();
    let (t, l) = farm();
    let mut h = TwoPlayerFarmEnv::new(t, l, c).unwrap();
    h.reset_sequential(Some(99)).unwrap();
    h.sense(&adv(1)).unwrap();
    h.restore(&snap).unwrap();
    assert_eq!(h.env().clean_observation(), g.env().clean_observation());
    for j in 0..8 {
        let (og, ig) = g.sense(&adv(k + j)).unwrap();
        let (oh, ih) = h.sense(&adv(k + j)).unwrap();
        assert_eq!((og, ig), (oh, ih), "reading {j} after the restore");
        assert_eq!(
            g.advance(&action(j)).unwrap(),
            h.advance(&action(j)).unwrap()
        );
    }
}

/// The options are checked when the environment is built, each refusal naming its key.
#[test]
fn the_environment_refuses_the_anchor_with_sensing_once_naming_the_key() {
    let build = |c: EnvConfig| {
        FarmEnv::new(Turbine::v80(), Layout::paper(80.0), c, Procedural::paper())
            .err()
            .expect("refused")
    };
    let mut c = turning(true, None);
    c.sense_once = true;
    assert_eq!(build(c).key, "anchor");
    let mut c = turning(true, None);
    c.sense_first = true;
    assert_eq!(build(c).key, "anchor");
    let e = build(turning(true, Some(0.0)));
    assert_eq!(e.key, "wd_ewma_s");
    assert!(e.to_string().contains("wd_ewma_s"), "{e}");
    let e = toml::from_str::<EnvConfig>("anchor = \"yes\"\n").unwrap_err();
    assert!(e.to_string().contains("anchor"), "{e}");
}

/// Under the paper's threat model an adversary has moved the errors by at most one step's
/// change when step 0's reading is sensed: the anchor is within 0.1 b of the truth however
/// hard it pushes, while the history it keeps reading walks to the bound.
#[test]
fn the_anchor_is_nearly_true_under_the_papers_threat_model() {
    let c = turning(true, None);
    let layout = c.observation_layout(2);
    let b = c.errors.wd.bias;
    let mut env = AgainstAdversary::new(
        Turbine::v80(),
        Layout::paper(80.0),
        c.clone(),
        ConstantPolicy(vec![1.0; 8]),
    )
    .unwrap();
    let (obs0, info0) = env.reset(Some(2)).unwrap();
    let error = |obs: &[f32], truth: f64| c.scale.unscale(Signal::Wd, obs[0]) - truth;
    let anchor = layout.anchor_index(0, Signal::Wd).unwrap();
    let anchored_error = error(&obs0[anchor..], info0.truth[0][Signal::Wd as usize]);
    assert!(anchored_error.abs() <= 0.1 * b + 1e-3, "{anchored_error}");
    let mut last = None;
    for k in 0..25 {
        let r = env.step(&action(k)).unwrap();
        assert_eq!(r.obs[anchor], obs0[anchor], "step {k}");
        last = Some(r);
    }
    let r = last.unwrap();
    let current = layout.history_index(0, Signal::Wd, 0);
    let history_error = error(&r.obs[current..], r.info.truth[0][Signal::Wd as usize]);
    assert!(
        history_error > 0.9 * b,
        "the history carries {history_error}"
    );
}
