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
