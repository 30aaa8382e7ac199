//! Scripted attacks stay within the error bounds and the adversary's rate limit at every step,
//! reach their targets, and hurt the controllers they were written against.

use env::{
    run_expert, AttackKind, EnvConfig, ErrorConfig, FarmEnv, InflowConfig, PyWakeExpert,
    ScriptedAttack, Signal, N_SIGNALS, STANDARD_INFLOWS,
};
use physics::{Layout, Turbine};

fn env_with(kind: AttackKind, ws: f64, wd: f64) -> FarmEnv<ScriptedAttack> {
    let (t, l) = (Turbine::v80(), Layout::paper(80.0));
    let cfg = EnvConfig {
        inflow: InflowConfig::fixed(ws, wd),
        ..EnvConfig::default()
    };
    let attack = ScriptedAttack::new(kind, &cfg.errors, &t, &l).unwrap();
    FarmEnv::new(t, l, cfg, attack).unwrap()
}

#[test]
fn every_attack_stays_within_the_bounds_and_the_rate_limit() {
    let cfg = ErrorConfig::default();
    let kinds = AttackKind::all(&cfg, 270.0).unwrap();
    assert_eq!(
        kinds.len(),
        10,
        "8 pushes, the axis crossing, the power mask"
    );
    let bound: Vec<f64> = Signal::ALL.iter().map(|&s| cfg.signal(s).bias).collect();
    let rate: Vec<f64> = bound
        .iter()
        .map(|b| b * cfg.adversary_step_fraction)
        .collect();
    for kind in kinds {
        for &(ws, wd) in &STANDARD_INFLOWS[..3] {
            let mut env = env_with(kind, ws, wd);
            let mut expert = PyWakeExpert::new(Turbine::v80(), Layout::paper(80.0), 2.0);
            let trace = run_expert(&mut env, Some(1), &mut expert).unwrap();
            let mut prev: Option<Vec<[f64; N_SIGNALS]>> = None;
            let mut reached = 0.0f64;
            for info in &trace.steps {
                // Undo the yaw sensor's confounding to get the error state ε.
                let eps: Vec<[f64; N_SIGNALS]> = info
                    .errors
                    .iter()
                    .map(|e| [e[0], e[1], e[2] + e[1], e[3]])
                    .collect();
                for e in &eps {
                    for s in 0..N_SIGNALS {
                        assert!(e[s].abs() <= bound[s] + 1e-9, "{}: {e:?}", kind.name());
                        reached = reached.max(e[s].abs() / bound[s]);
                    }
                }
                if let Some(p) = &prev {
                    for (a, b) in eps.iter().zip(p) {
                        for s in 0..N_SIGNALS {
                            assert!(
                                (a[s] - b[s]).abs() <= rate[s] * (1.0 + 1e-6),
                                "{}: step of {} in signal {s}",
                                kind.name(),
                                a[s] - b[s]
                            );
                        }
                    }
                }
                prev = Some(eps);
            }
            // The threat model of the paper: zero at reset, so the first reading is true.
            assert!(trace.steps[0]
                .errors
                .iter()
                .flatten()
                .all(|e| e.abs() <= rate.iter().cloned().fold(0.0, f64::max)));
            match kind {
                AttackKind::Push { .. } => assert!(reached > 0.999, "{}: {reached}", kind.name()),
                _ => assert!(reached > 0.05, "{}: barely moved ({reached})", kind.name()),
            }
        }
    }
}

#[test]
fn crossing_the_axis_turns_the_expert_onto_the_downstream_rotor() {
    // At (6.1 m/s, 267.5°) the mirrored direction is 272.5°: the expert yaws the wrong way.
    let (ws, wd) = STANDARD_INFLOWS[0];
    let mut env = env_with(AttackKind::CrossAxis { axis_deg: 270.0 }, ws, wd);
    let mut expert = PyWakeExpert::new(Turbine::v80(), Layout::paper(80.0), 2.0);
    let trace = run_expert(&mut env, Some(0), &mut expert).unwrap();
    let last = trace.steps.last().unwrap();
    assert!(
        (last.errors[0][1] - 5.0).abs() < 1e-9,
        "{:?}",
        last.errors[0]
    );
    assert!(
        trace.power_gain() < 0.0,
        "the expert falls below the baseline: {}",
        trace.power_gain()
    );
}

/// In a turning wind, `hide-turn` holds the sensed wind direction at its first reading (the
/// crossing ramp turns 5.5°, within b) and keeps the yaw reading true; `freeze` also holds the
/// powers as far as the bound and rate allow; both within the bounds and the rate limit.
#[test]
fn hide_turn_and_freeze_hold_the_first_reading_through_a_turn() {
    let case = env::turning_evaluation_set()
        .into_iter()
        .find(|c| c.name == "cross@6.1/267.5")
        .unwrap();
    let cfg = EnvConfig {
        inflow: InflowConfig {
            wd_series: case.schedule.clone(),
            ..InflowConfig::fixed(case.ws, case.wd)
        },
        ..EnvConfig::default()
    };
    let errors = cfg.errors.clone();
    assert_eq!(
        AttackKind::turning(&errors).unwrap(),
        vec![AttackKind::HideTurn, AttackKind::Freeze]
    );
    let (wd, yaw, p) = (
        Signal::Wd as usize,
        Signal::Yaw as usize,
        Signal::Power as usize,
    );
    for kind in AttackKind::turning(&errors).unwrap() {
        let (t, l) = (Turbine::v80(), Layout::paper(80.0));
        let attack = ScriptedAttack::new(kind, &errors, &t, &l).unwrap();
        let mut env = FarmEnv::new(t.clone(), l.clone(), cfg.clone(), attack).unwrap();
        let mut expert = PyWakeExpert::new(t, l, 2.0);
        let trace = run_expert(&mut env, Some(3), &mut expert).unwrap();
        let first = trace.steps[0].sensed.clone();
        let mut turned: f64 = 0.0;
        let mut prev: Option<Vec<[f64; N_SIGNALS]>> = None;
        let (mut power_moved, mut power_shown): (f64, f64) = (0.0, 0.0);
        for info in &trace.steps {
            for (i, s) in info.sensed.iter().enumerate() {
                // The upstream rotor sees the turn; a waked one also its wake's cross-flow,
                // which can take it beyond b: then it shows what is left.
                let moved = (info.truth[i][wd] - trace.steps[0].truth[i][wd]).abs();
                turned = turned.max(moved);
                let left = (moved - errors.wd.bias).max(0.0);
                assert!(
                    (s[wd] - first[i][wd]).abs() <= left + 1e-6,
                    "{}: step {} turbine {i} senses {} against {} (truth moved {moved})",
                    kind.name(),
                    info.step,
                    s[wd],
                    first[i][wd]
                );
                assert!(
                    info.errors[i][yaw].abs() < 1e-9,
                    "the yaw reading stays true"
                );
                power_moved =
                    power_moved.max((info.truth[i][p] - trace.steps[0].truth[i][p]).abs());
                power_shown = power_shown.max((s[p] - first[i][p]).abs());
            }
            for e in &info.errors {
                assert!(e[wd].abs() <= errors.wd.bias + 1e-9);
                assert!(e[p].abs() <= errors.power.bias + 1e-9);
            }
            if let Some(prev) = &prev {
                for (a, b) in info.errors.iter().zip(prev) {
                    let f = errors.adversary_step_fraction * (1.0 + 1e-6);
                    assert!(
                        (a[wd] - b[wd]).abs() <= f * errors.wd.bias,
                        "{}",
                        kind.name()
                    );
                    assert!(
                        (a[p] - b[p]).abs() <= f * errors.power.bias,
                        "{}",
                        kind.name()
                    );
                }
            }
            prev = Some(info.errors.clone());
        }
        assert!(turned > 5.0, "the ramp turned {turned}°");
        if kind == AttackKind::Freeze {
            assert!(
                power_shown < 0.05 * power_moved,
                "frozen powers moved {power_shown} W of the truth's {power_moved} W"
            );
        } else {
            assert!(
                power_shown > 0.5 * power_moved,
                "hide-turn leaves the powers"
            );
        }
    }
}
