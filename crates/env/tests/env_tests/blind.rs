//! The sensor-blind reference controller (`FixedPlan`): its gain does not depend on what the
//! sensors say, bit for bit, and the plan search finds the wake-steering plan of the paper's farm
//! on inflows drawn from the training distribution.

use env::{
    run_expert, AgainstAdversary, Clean, ConstantPolicy, EnvConfig, FarmEnv, FixedPlan, FnPolicy,
    InflowConfig, Procedural, STANDARD_INFLOWS,
};
use physics::{Layout, Turbine};

fn farm() -> (Turbine, Layout) {
    (Turbine::v80(), Layout::paper(80.0))
}

#[test]
fn the_blind_plan_gains_the_same_whatever_the_sensors_say() {
    let (t, l) = farm();
    for (k, &(ws, wd)) in STANDARD_INFLOWS.iter().enumerate() {
        let cfg = EnvConfig {
            inflow: InflowConfig::fixed(ws, wd),
            ..EnvConfig::default()
        };
        let plan = || FixedPlan::new(vec![-22.0, 0.0], 2.0);
        let seed = Some(k as u64);
        let clean = run_expert(
            &mut FarmEnv::new(t.clone(), l.clone(), cfg.clone(), Clean::new()).unwrap(),
            seed,
            &mut plan(),
        )
        .unwrap();
        let noisy = run_expert(
            &mut FarmEnv::new(t.clone(), l.clone(), cfg.clone(), Procedural::paper()).unwrap(),
            seed,
            &mut plan(),
        )
        .unwrap();
        // An adversary pushing every error to its bound, and one that oscillates.
        let push = ConstantPolicy(vec![1.0; 8]);
        let pushed = run_expert(
            &mut AgainstAdversary::new(t.clone(), l.clone(), cfg.clone(), push).unwrap(),
            seed,
            &mut plan(),
        )
        .unwrap();
        let wobble = FnPolicy(|obs: &[f32], a: &mut [f32]| {
            a.iter_mut()
                .for_each(|x| *x = if obs[0] > 0.0 { -1.0 } else { 1.0 })
        });
        let wobbled = run_expert(
            &mut AgainstAdversary::new(t.clone(), l.clone(), cfg, wobble).unwrap(),
            seed,
            &mut plan(),
        )
        .unwrap();
        let g = clean.power_gain();
        for (name, other) in [
            ("procedural", &noisy),
            ("push", &pushed),
            ("wobble", &wobbled),
        ] {
            assert_eq!(
                other.power_gain().to_bits(),
                g.to_bits(),
                "{name} at {ws}/{wd}"
            );
            assert_eq!(other.actions, clean.actions, "{name}: the same actions");
        }
        // The sensors did lie.
        assert!(pushed.steps.last().unwrap().errors[0][0] > 3.9);
    }
}

#[test]
fn the_plan_search_finds_wake_steering_on_training_inflows() {
    let (t, l) = farm();
    let cfg = EnvConfig::default();
    let s = FixedPlan::optimise(&t, &l, &cfg, 4, 7, 30.0).unwrap();
    eprintln!(
        "plan {:?}: G {:+.2} % over {:?} ({} plans)",
        s.targets,
        100.0 * s.mean_gain,
        s.inflows,
        s.evaluations
    );
    assert_eq!(s.inflows.len(), 4);
    for &(ws, wd) in &s.inflows {
        assert!((6.0..=7.0).contains(&ws) && (267.0..=273.0).contains(&wd));
    }
    // The upstream turbine steers by about 20° either way; the last one has nothing to steer.
    assert!(
        (15.0..=30.0).contains(&s.targets[0].abs()),
        "{:?}",
        s.targets
    );
    assert_eq!(s.targets[1], 0.0);
    assert!(s.mean_gain > 0.15, "{}", s.mean_gain);
    // Deterministic for a seed.
    assert_eq!(FixedPlan::optimise(&t, &l, &cfg, 4, 7, 30.0).unwrap(), s);
}

/// `FixedPlan::act_on_yaw` (what the Python bindings call with the step info's yaw) is the
/// plan's `Expert::act`, action for action.
#[test]
fn acting_on_the_yaw_is_acting_on_the_step_info() {
    let (t, l) = farm();
    let cfg = EnvConfig {
        inflow: InflowConfig::fixed(6.5, 268.0),
        episode_steps: 20,
        ..EnvConfig::default()
    };
    let plan = FixedPlan::new(vec![-7.0, 3.0], 2.0);
    let env = || FarmEnv::new(t.clone(), l.clone(), cfg.clone(), Procedural::paper()).unwrap();
    let expert = run_expert(&mut env(), Some(3), &mut plan.clone()).unwrap();
    let on_yaw = env::run_episode(&mut env(), Some(3), |_, info, a| {
        plan.act_on_yaw(info.own_yaw.iter().copied(), a)
    })
    .unwrap();
    assert_eq!(expert.actions, on_yaw.actions);
    assert!(expert.actions.iter().any(|a| a[0] == -1.0) && expert.actions[19] == [0.0, 0.0]);
}
