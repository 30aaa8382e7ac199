//! The environment in a wind that turns within the episode (`inflow.wd_series`,
//! `twin.yaw_frame`; docs/physics.md#dwm-a-turning-wind): the farms follow the schedule, the
//! baseline's tracker keeps it on the wind, proprioception is the controller's own commands in
//! both frames, and a constant schedule is today's environment bit for bit.

use env::{
    run_expert, Clean, EnvConfig, Environment, FarmEnv, FixedPlan, Greedy, InflowConfig,
    Procedural, WdSchedule,
};
use physics::dwm::YawFrame;
use physics::{Layout, Turbine};

fn config(schedule: WdSchedule, frame: YawFrame, proprioception: bool) -> EnvConfig {
    let mut c = EnvConfig {
        inflow: InflowConfig {
            wd_series: schedule,
            ..InflowConfig::fixed(6.5, 268.0)
        },
        episode_steps: 60,
        proprioception,
        ..EnvConfig::default()
    };
    c.twin.yaw_frame = frame;
    c
}

fn ramp() -> WdSchedule {
    // From the end of the warm-up on, +0.05°/s up to +6°: a turn across the row's axis.
    WdSchedule::Ramp {
        start_s: 300.0,
        rate_deg_s: 0.05,
        excursion_deg: 6.0,
    }
}

fn env(c: EnvConfig) -> FarmEnv<Clean> {
    FarmEnv::new(Turbine::v80(), Layout::paper(80.0), c, Clean::new()).unwrap()
}

#[test]
fn a_constant_schedule_is_the_constant_environment_bit_for_bit() {
    let plain = EnvConfig {
        inflow: InflowConfig::fixed(6.5, 268.0),
        episode_steps: 60,
        ..EnvConfig::default()
    };
    // The serialised configuration does not change either (manifests stay byte-identical).
    assert_eq!(
        serde_json::to_string(&plain).unwrap(),
        serde_json::to_string(&config(WdSchedule::Constant, YawFrame::Wind, false)).unwrap()
    );
    // Without a turn the ground frame changes nothing.
    let constant = config(WdSchedule::Constant, YawFrame::Ground, false);
    let (mut a, mut b) = (env(plain), env(constant));
    let (oa, _) = a.reset(Some(3)).unwrap();
    let (ob, _) = b.reset(Some(3)).unwrap();
    assert_eq!(oa, ob);
    for k in 0..60 {
        let act = [if k < 10 { -1.0 } else { 0.0 }, 0.0];
        let (ra, rb) = (a.step(&act).unwrap(), b.step(&act).unwrap());
        assert_eq!(ra.obs, rb.obs, "step {k}");
        assert_eq!(ra.reward.to_bits(), rb.reward.to_bits(), "step {k}");
    }
}

#[test]
fn the_frame_follows_the_schedule_and_the_baseline_stays_on_the_wind() {
    for frame in [YawFrame::Wind, YawFrame::Ground] {
        let mut e = env(config(ramp(), frame, true));
        e.reset(Some(0)).unwrap();
        let twin = e.twin().unwrap();
        let t0 = twin.agent().time();
        let wd0 = twin.agent().wd_deg();
        for _ in 0..60 {
            e.step(&[0.0, 0.0]).unwrap();
        }
        let twin = e.twin().unwrap();
        let t = twin.agent().time();
        // 0.05°/s is under the paper farm's 0.082°/s limit: the frame is the schedule.
        let want = |t: f64| 268.0 + (0.05 * (t - 300.0).max(0.0)).min(6.0);
        assert!((wd0 - want(t0)).abs() < 1e-9, "{frame:?}: {wd0} at {t0} s");
        assert!(
            (twin.agent().wd_deg() - want(t)).abs() < 1e-9,
            "{frame:?} at {t} s"
        );
        assert!(
            !twin.baseline_frozen(),
            "a turning baseline is never frozen"
        );
        // The baseline's tracker keeps it within one DWM step's turn of the wind.
        for i in 0..2 {
            assert!(
                twin.baseline().yaw_deg(i).abs() < 0.3,
                "{frame:?}: baseline yaw"
            );
        }
        let own: Vec<f64> = (0..2).map(|i| twin.agent().own_yaw_deg(i)).collect();
        let yaw: Vec<f64> = (0..2).map(|i| twin.agent().yaw_deg(i)).collect();
        match frame {
            // No command: the nacelles follow the tracker, nothing turned.
            YawFrame::Wind => assert_eq!(yaw, vec![0.0, 0.0]),
            // Fixed nacelles drift off the wind by the whole turn, which the controller's own
            // record (proprioception) never sees.
            YawFrame::Ground => {
                assert_eq!(own, vec![0.0, 0.0]);
                for y in &yaw {
                    assert!((y - (want(t) - want(0.0))).abs() < 1e-9, "drift {y}");
                }
            }
        }
        // Proprioception (the last two observation entries) reads the own record: 0.
        let obs = e.observation();
        assert_eq!(&obs[obs.len() - 2..], &[0.0, 0.0], "{frame:?}");
    }
}

#[test]
fn proprioception_is_the_sum_of_executed_commands_in_both_frames() {
    for frame in [YawFrame::Wind, YawFrame::Ground] {
        let mut e = env(config(ramp(), frame, true));
        e.reset(Some(1)).unwrap();
        // Five steps of full left (2° each), then hold.
        for k in 0..30 {
            e.step(&[if k < 5 { -1.0 } else { 0.0 }, 0.0]).unwrap();
        }
        let twin = e.twin().unwrap();
        assert!(
            (twin.agent().own_yaw_deg(0) + 10.0).abs() < 1e-9,
            "{frame:?}"
        );
        assert_eq!(twin.agent().own_yaw_deg(1), 0.0);
    }
}

/// In the ground frame the experts read only what a controller there could: the sensor-blind
/// plan its own heading change (so it plays the same whatever the sensors say, and the wind turns
/// under it), greedy the yaw sensor (so it follows the turn, and sensor errors move it).
#[test]
fn in_the_ground_frame_the_blind_plan_holds_headings_and_greedy_reads_its_yaw_sensor() {
    let c = config(ramp(), YawFrame::Ground, false);
    let noisy = || {
        FarmEnv::new(
            Turbine::v80(),
            Layout::paper(80.0),
            c.clone(),
            Procedural::paper(),
        )
        .unwrap()
    };
    let plan = || FixedPlan::new(vec![-10.0, 0.0], 2.0);
    let clean = run_expert(&mut env(c.clone()), Some(1), &mut plan()).unwrap();
    let lied = run_expert(&mut noisy(), Some(1), &mut plan()).unwrap();
    assert_eq!(
        lied.actions, clean.actions,
        "the blind plan reads no sensor"
    );
    assert_eq!(lied.power_gain().to_bits(), clean.power_gain().to_bits());
    let end = clean.steps.last().unwrap();
    assert_eq!(end.yaw_frame, YawFrame::Ground);
    assert_eq!(end.own_yaw, vec![-10.0, 0.0], "the headings are held");
    let turned = end.wd_frame - clean.steps[0].wd_frame;
    assert!((turned - 6.0).abs() < 1e-9, "{turned}");
    assert!(
        (end.last[0].yaw_deg - (-10.0 + turned)).abs() < 1e-6,
        "the wind turned under the plan: {}",
        end.last[0].yaw_deg
    );

    let greedy = || Greedy::new(2, 2.0);
    let clean = run_expert(&mut env(c.clone()), Some(1), &mut greedy()).unwrap();
    for s in &clean.steps {
        for l in &s.last {
            assert!(
                l.yaw_deg.abs() < 1.0,
                "greedy lags by {} at {} s",
                l.yaw_deg,
                s.time_s
            );
        }
    }
    let own = clean.steps.last().unwrap().own_yaw[0];
    assert!((own + 6.0).abs() < 1.0, "it turned with the wind: {own}");
    let lied = run_expert(&mut noisy(), Some(1), &mut greedy()).unwrap();
    assert_ne!(lied.actions, clean.actions, "greedy reads its yaw sensor");
    // In a constant wind the frames agree, and greedy is the baseline exactly.
    let calm = config(WdSchedule::Constant, YawFrame::Ground, false);
    let g = run_expert(&mut env(calm), Some(1), &mut greedy()).unwrap();
    assert_eq!(g.steps[1].yaw_frame, YawFrame::Wind);
    assert_eq!(g.power_gain(), 0.0);
}

#[test]
fn bad_schedules_are_refused_naming_the_key() {
    let bad = config(
        WdSchedule::Sine {
            amplitude_deg: 3.0,
            period_s: -1.0,
        },
        YawFrame::Wind,
        false,
    );
    let Err(e) = FarmEnv::new(Turbine::v80(), Layout::paper(80.0), bad, Clean::new()) else {
        panic!("a negative period was accepted");
    };
    assert!(e.to_string().contains("inflow.wd_series.period_s"), "{e}");
}

#[test]
fn a_schedule_and_a_frame_read_from_a_toml_configuration() {
    let c: EnvConfig = toml::from_str(
        "[twin]\nyaw_frame = \"ground\"\n[inflow.wd_series]\nkind = \"sine\"\namplitude_deg = 5.0\nperiod_s = 600.0\n",
    )
    .unwrap();
    assert_eq!(c.twin.yaw_frame, YawFrame::Ground);
    assert_eq!(
        c.inflow.wd_series,
        WdSchedule::Sine {
            amplitude_deg: 5.0,
            period_s: 600.0
        }
    );
    assert_eq!(c.inflow.ws, InflowConfig::default().ws);
}

#[test]
fn defaults_stay_out_of_the_debug_form_that_keys_stored_evaluations() {
    let plain = format!("{:?}", EnvConfig::default());
    assert!(
        !plain.contains("wd_series") && !plain.contains("yaw_frame"),
        "{plain}"
    );
    let turning = format!("{:?}", config(ramp(), YawFrame::Ground, false));
    assert!(
        turning.contains("wd_series: Ramp") && turning.contains("yaw_frame: Ground"),
        "{turning}"
    );
}

#[test]
fn random_ramps_turn_each_episode_its_own_way_from_its_seed_and_replay_bit_for_bit() {
    let mut e = env(config(WdSchedule::random(), YawFrame::Wind, false));
    let frames = |e: &mut FarmEnv<Clean>, seed: u64| {
        e.reset(Some(seed)).unwrap();
        let mut f = vec![e.info().unwrap().wd_frame];
        for _ in 0..60 {
            e.step(&[0.3, 0.0]).unwrap();
            f.push(e.info().unwrap().wd_frame);
        }
        f
    };
    let a = frames(&mut e, 11);
    assert_eq!(a, frames(&mut e, 11), "the same seed turns the same way");
    assert_ne!(a, frames(&mut e, 12), "another seed, another schedule");
    // The drawn inflow is the constant schedule's: the ramps take their own draw, last.
    let mut plain = env(config(WdSchedule::Constant, YawFrame::Wind, false));
    let (_, pi) = plain.reset(Some(11)).unwrap();
    let (_, ri) = e.reset(Some(11)).unwrap();
    assert_eq!((pi.ws, pi.wd), (ri.ws, ri.wd));
    // A snapshot mid-episode restores the same schedule.
    for _ in 0..20 {
        e.step(&[0.5, 0.0]).unwrap();
    }
    let snap = e.snapshot();
    let next = e.step(&[-0.5, 0.0]).unwrap();
    let mut other = env(config(WdSchedule::random(), YawFrame::Wind, false));
    other.restore(&snap).unwrap();
    assert_eq!(other.step(&[-0.5, 0.0]).unwrap(), next);
}
