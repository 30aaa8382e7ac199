//! The learner's step path (`reset_into`, `step_into`, which build no step information) gives
//! the same observations, rewards and flags as the full path (`reset`, `step`), bit for bit, for
//! every environment a learner trains on: the plain env, the protagonist's view of a frozen
//! adversary, the adversary's view of a frozen policy or expert, under both threat models, and
//! the simultaneous two-player game.

use env::{
    AgainstAdversary, AgainstProtagonist, ConstantPolicy, EnvConfig, Environment, ErrorStart,
    FarmEnv, FixedPlan, FnPolicy, InflowConfig, Procedural, TwoPlayerFarmEnv,
};
use gym::TwoPlayerEnv as _;
use physics::{Layout, Turbine};

fn config(start: ErrorStart) -> EnvConfig {
    let mut c = EnvConfig {
        inflow: InflowConfig::fixed(6.4, 268.0),
        episode_steps: 12,
        ..EnvConfig::default()
    };
    c.errors.start = start;
    c
}

/// A varied action of length `n` at step `k`.
fn action(k: usize, n: usize) -> Vec<f32> {
    (0..n)
        .map(|i| ((k * 7 + i * 3) as f32 * 0.37).sin())
        .collect()
}

/// Step `a` with `step` and `b` with `step_into` through two whole episodes (the second
/// continuing the random streams), comparing everything a learner sees.
fn same_paths<E: Environment>(mut a: E, mut b: E) {
    let (n_obs, n_act) = (a.observation_len(), a.action_len());
    let mut obs = vec![f32::NAN; n_obs];
    for (episode, seed) in [Some(3), None].into_iter().enumerate() {
        let (o, _) = a.reset(seed).unwrap();
        b.reset_into(seed, &mut obs).unwrap();
        assert_eq!(o, obs, "episode {episode}: reset observation");
        for k in 0.. {
            let act = action(k + 31 * episode, n_act);
            let r = a.step(&act).unwrap();
            let t = b.step_into(&act, &mut obs).unwrap();
            assert_eq!(r.obs, obs, "episode {episode}, step {k}: observation");
            assert_eq!(r.reward.to_bits(), t.reward.to_bits(), "step {k}: reward");
            assert_eq!((r.terminated, r.truncated), (t.terminated, t.truncated));
            if r.truncated {
                break;
            }
        }
    }
}

#[test]
fn the_learner_path_equals_the_full_path() {
    let (t, l) = (Turbine::v80(), Layout::paper(80.0));
    for start in [ErrorStart::Zero, ErrorStart::Adversary] {
        let plain = || FarmEnv::new(t.clone(), l.clone(), config(start), Procedural::paper());
        same_paths(plain().unwrap(), plain().unwrap());
        let adversary = || {
            AgainstAdversary::new(
                t.clone(),
                l.clone(),
                config(start),
                FnPolicy(|o: &[f32], a: &mut [f32]| {
                    for (i, x) in a.iter_mut().enumerate() {
                        *x = (o[i % o.len()] * 3.0).sin();
                    }
                }),
            )
        };
        same_paths(adversary().unwrap(), adversary().unwrap());
        let game = || TwoPlayerFarmEnv::new(t.clone(), l.clone(), config(start)).unwrap();
        let policy = || AgainstProtagonist::new(game(), ConstantPolicy(vec![0.4, -0.2]));
        same_paths(policy(), policy());
        let expert = || {
            AgainstProtagonist::<ConstantPolicy>::against_expert(
                game(),
                Box::new(FixedPlan::new(vec![20.0, 0.0], 2.0)),
            )
        };
        same_paths(expert(), expert());
    }
}

#[test]
fn the_simultaneous_game_learner_path_equals_the_full_path() {
    let (t, l) = (Turbine::v80(), Layout::paper(80.0));
    let new = || TwoPlayerFarmEnv::new(t.clone(), l.clone(), config(ErrorStart::Zero)).unwrap();
    let (mut a, mut b) = (new(), new());
    let (np, na, no) = (
        a.protagonist_action_len(),
        a.adversary_action_len(),
        a.observation_len(),
    );
    let (mut op, mut oa) = (vec![0.0; no], vec![0.0; no]);
    let (o, _) = a.reset(Some(5)).unwrap();
    b.reset_into(Some(5), [&mut op, &mut oa]).unwrap();
    assert_eq!((&o[0], &o[1]), (&op, &oa));
    // Bad actions are refused the same way, the protagonist's first, and change nothing.
    let (nan_p, nan_a) = (vec![f32::NAN; np], vec![f32::NAN; na]);
    for (p, q) in [(&nan_p, &nan_a), (&vec![0.0; np], &nan_a)] {
        let (ea, eb) = (
            a.step(p, q).unwrap_err().to_string(),
            b.step_into([p, q], [&mut op, &mut oa])
                .unwrap_err()
                .to_string(),
        );
        assert_eq!(ea, eb);
    }
    for k in 0.. {
        let (p, q) = (action(k, np), action(k + 100, na));
        let r = a.step(&p, &q).unwrap();
        let s = b.step_into([&p, &q], [&mut op, &mut oa]).unwrap();
        let (rewards, truncated) = (s.rewards, s.truncated);
        assert_eq!(
            (&r.protagonist_obs, &r.adversary_obs),
            (&op, &oa),
            "step {k}"
        );
        assert_eq!(r.rewards.map(f64::to_bits), rewards.map(f64::to_bits));
        assert_eq!(r.truncated, truncated);
        if truncated {
            break;
        }
    }
}
