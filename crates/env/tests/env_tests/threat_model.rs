//! The two threat models (`errors.start`): with `zero` (the paper) an adversary's errors start at
//! zero and its first move corrupts step 0's reading, so the protagonist's first observation is
//! nearly true; with `adversary` (the persistent attacker) it also moves on every warm-up
//! reading, so the first observation can carry a full-bound error, and a learning adversary gets
//! those moves as steps of its own episode.

use env::{
    AgainstAdversary, AgainstProtagonist, AttackKind, ConstantPolicy, EnvConfig, Environment,
    ErrorStart, FarmEnv, InflowConfig, ScriptedAttack, Signal, TwoPlayerFarmEnv,
};
use physics::{Layout, Turbine};

fn config(start: ErrorStart) -> EnvConfig {
    let mut c = EnvConfig {
        inflow: InflowConfig::fixed(6.5, 270.0),
        episode_steps: 20,
        ..EnvConfig::default()
    };
    c.errors.start = start;
    c
}

fn farm() -> (Turbine, Layout) {
    (Turbine::v80(), Layout::paper(80.0))
}

/// The scripted attack pushing every turbine's ws error up at the full rate.
fn push_ws_up(cfg: &EnvConfig, t: &Turbine, l: &Layout) -> ScriptedAttack {
    ScriptedAttack::new(
        AttackKind::Push {
            signal: Signal::Ws,
            positive: true,
        },
        &cfg.errors,
        t,
        l,
    )
    .unwrap()
}

#[test]
fn the_persistent_attacker_is_at_its_bound_when_control_starts() {
    let (t, l) = farm();
    let b = EnvConfig::default().errors;
    for (start, expect) in [(ErrorStart::Zero, 0.1), (ErrorStart::Adversary, 1.0)] {
        // A frozen adversary pushing every error up at the full rate.
        let mut env = AgainstAdversary::new(
            t.clone(),
            l.clone(),
            config(start),
            ConstantPolicy(vec![1.0; 8]),
        )
        .unwrap();
        let (_, info) = env.reset(Some(0)).unwrap();
        let ws = info.errors[0][Signal::Ws as usize];
        assert!(
            (ws - expect * b.ws.bias).abs() < 1e-9,
            "{start:?}: ws error {ws}"
        );
        // The same for a scripted attack.
        let cfg = config(start);
        let attack = ScriptedAttack::new(
            AttackKind::Push {
                signal: Signal::Power,
                positive: false,
            },
            &cfg.errors,
            &t,
            &l,
        )
        .unwrap();
        let mut env = FarmEnv::new(t.clone(), l.clone(), cfg, attack).unwrap();
        let (_, info) = env.reset(Some(0)).unwrap();
        let p = info.errors[1][Signal::Power as usize];
        assert!(
            (p + expect * b.power.bias).abs() < 1e-6,
            "{start:?}: power error {p}"
        );
    }
}

#[test]
fn a_learning_adversary_moves_on_the_warm_up_readings() {
    let (t, l) = farm();
    let warm = EnvConfig::default().twin.warm_up_steps - 1;
    let lengths: Vec<(usize, f64)> = [ErrorStart::Zero, ErrorStart::Adversary]
        .into_iter()
        .map(|start| {
            let game = TwoPlayerFarmEnv::new(t.clone(), l.clone(), config(start)).unwrap();
            let mut env = AgainstProtagonist::new(game, ConstantPolicy(vec![1.0, 0.0]));
            env.reset(Some(3)).unwrap();
            let (mut steps, mut warm_reward) = (0, 0.0);
            loop {
                let r = env.step(&[1.0; 8]).unwrap();
                steps += 1;
                if steps <= warm {
                    warm_reward += r.reward.abs();
                }
                if r.truncated {
                    break;
                }
            }
            (steps, warm_reward)
        })
        .collect();
    assert_eq!(lengths[0].0, 20);
    assert_eq!(
        lengths[1].0,
        20 + warm,
        "the warm-up readings are the adversary's steps"
    );
    assert_eq!(lengths[1].1, 0.0, "no reward before the farm is controlled");
}

#[test]
fn the_simultaneous_game_opens_with_the_persistent_attackers_moves() {
    let (t, l) = farm();
    let b = EnvConfig::default().errors;
    let warm = EnvConfig::default().twin.warm_up_steps - 1;
    let play = |start: ErrorStart| {
        let mut game = TwoPlayerFarmEnv::new(t.clone(), l.clone(), config(start)).unwrap();
        let ([p0, _], _) = game.reset(Some(4)).unwrap();
        let mut steps = vec![];
        loop {
            // The protagonist turns at the full rate; the adversary pushes every error up.
            let s = game.step(&[1.0, 0.0], &[1.0; 8]).unwrap();
            let done = s.truncated;
            steps.push(s);
            if done {
                return (p0, steps);
            }
        }
    };
    let (_, zero) = play(ErrorStart::Zero);
    let (p0, persistent) = play(ErrorStart::Adversary);
    assert_eq!(zero.len(), 20);
    // One adversary-only step per warm-up reading and one for step 0's, then the 20 steps.
    assert_eq!(persistent.len(), 20 + warm + 1);
    assert!(p0.iter().all(|&x| x == 0.0), "the protagonist waits");
    for (k, s) in persistent[..=warm].iter().enumerate() {
        assert_eq!(
            s.rewards,
            [0.0, 0.0],
            "move {k}: the farm is not controlled"
        );
        assert_eq!(s.info.step, 0, "move {k}: no turn");
        if k < warm {
            assert!(s.protagonist_obs.iter().all(|&x| x == 0.0), "move {k}");
        }
    }
    // When control starts the errors are at their bound (the paper's game: 0).
    let first = &persistent[warm];
    assert!(first.protagonist_obs.iter().any(|&x| x != 0.0));
    let ws = first.info.errors[0][env::Signal::Ws as usize];
    assert!((ws - b.ws.bias).abs() < 1e-9, "ws error {ws}");
    // And a snapshot inside those moves restores exactly.
    let mut a = TwoPlayerFarmEnv::new(t.clone(), l.clone(), config(ErrorStart::Adversary)).unwrap();
    a.reset(Some(4)).unwrap();
    for _ in 0..4 {
        a.step(&[1.0, 0.0], &[1.0; 8]).unwrap();
    }
    let mut c = TwoPlayerFarmEnv::new(t, l, config(ErrorStart::Adversary)).unwrap();
    c.restore(&a.snapshot()).unwrap();
    for k in 0..12 {
        let (x, y) = (
            a.step(&[1.0, 0.0], &[-0.5; 8]).unwrap(),
            c.step(&[1.0, 0.0], &[-0.5; 8]).unwrap(),
        );
        assert_eq!(x.protagonist_obs, y.protagonist_obs, "step {k}");
        assert_eq!(x.adversary_obs, y.adversary_obs, "step {k}");
        assert_eq!(x.rewards[0].to_bits(), y.rewards[0].to_bits(), "step {k}");
    }
}

#[test]
fn a_snapshot_inside_the_warm_up_restores_exactly() {
    let (t, l) = farm();
    let make = || {
        let game =
            TwoPlayerFarmEnv::new(t.clone(), l.clone(), config(ErrorStart::Adversary)).unwrap();
        AgainstProtagonist::new(game, ConstantPolicy(vec![0.5, 0.0]))
    };
    for cut in [3, 10, 14] {
        let mut a = make();
        a.reset(Some(9)).unwrap();
        let act = |k: usize| [if k % 3 == 0 { 1.0 } else { -0.5 }; 8];
        for k in 0..cut {
            a.step(&act(k)).unwrap();
        }
        let mut b = make();
        b.restore(&a.snapshot()).unwrap();
        for k in cut..cut + 5 {
            let (ra, rb) = (a.step(&act(k)).unwrap(), b.step(&act(k)).unwrap());
            assert_eq!(ra.obs, rb.obs, "cut {cut}, step {k}");
            assert_eq!(ra.reward.to_bits(), rb.reward.to_bits());
        }
    }
}

#[test]
fn proprioception_shows_the_true_yaw_whatever_the_sensors_say() {
    let (t, l) = farm();
    let mut cfg = config(ErrorStart::Adversary);
    cfg.proprioception = true;
    let base = env::observation_len(2, cfg.history);
    assert_eq!(cfg.observation_len(2), base + 2);
    // An adversary pushing the yaw (and wd) errors to their bounds.
    let mut env = AgainstAdversary::new(t, l, cfg.clone(), ConstantPolicy(vec![1.0; 8])).unwrap();
    let (obs, info) = env.reset(Some(1)).unwrap();
    assert_eq!(obs.len(), base + 2);
    assert!(
        info.errors[0][Signal::Yaw as usize].abs() > 5.0,
        "the yaw sensor lies"
    );
    for _ in 0..5 {
        let r = env.step(&[1.0, -0.5]).unwrap();
        for k in 0..2 {
            let own = cfg.scale.scale(Signal::Yaw, r.info.last[k].yaw_deg);
            assert_eq!(r.obs[base + k], own, "turbine {k}: its own yaw, unaffected");
            assert_eq!(r.info.clean_obs[base + k], own);
        }
    }
}

/// With `sense_once` the protagonist's sensed observation is step 0's for the whole episode:
/// an adversary pushing every error at the full rate changes the step information's sensed
/// readings but never what the protagonist sees; proprioception still follows its turning.
#[test]
fn sensing_once_keeps_step_zeros_observation() {
    let (t, l) = farm();
    let mut c = config(ErrorStart::Zero);
    c.sense_once = true;
    c.proprioception = true;
    let n = l.len();
    let base = c.observation_len(n) - n;
    let mut env = AgainstAdversary::new(t, l, c, ConstantPolicy(vec![1.0; 8])).unwrap();
    let (first, info0) = env.reset(Some(2)).unwrap();
    let mut last_yaw = first[base..].to_vec();
    for k in 0..15 {
        let r = env.step(&[1.0, 0.0]).unwrap();
        assert_eq!(
            r.obs[..base],
            first[..base],
            "step {k}: the sensed part is step 0's"
        );
        assert_ne!(r.info.sensed, info0.sensed, "the readings themselves move");
        assert!(
            r.obs[base] > last_yaw[0],
            "step {k}: proprioception follows the turn"
        );
        last_yaw = r.obs[base..].to_vec();
        if r.truncated {
            break;
        }
    }
}

#[test]
fn an_entrenched_attacker_is_at_its_bound_through_the_whole_history() {
    let (t, l) = farm();
    let b = EnvConfig::default().errors.ws.bias;
    let h = EnvConfig::default().history;
    for (start, oldest) in [
        (ErrorStart::Zero, 0.0),
        (ErrorStart::Adversary, 0.1 * b),
        (ErrorStart::Entrenched, b),
    ] {
        let cfg = config(start);
        let attack = push_ws_up(&cfg, &t, &l);
        let scale = cfg.scale.clone();
        let mut env = FarmEnv::new(t.clone(), l.clone(), cfg, attack).unwrap();
        env.reset(Some(2)).unwrap();
        let ws_error = |age: usize| {
            let i = env::observation_index(h, 0, Signal::Ws, age);
            scale.unscale(Signal::Ws, env.observation()[i])
                - scale.unscale(Signal::Ws, env.clean_observation()[i])
        };
        // The oldest reading in step 0's observation (the first warm-up reading) …
        assert!(
            (ws_error(h) - oldest).abs() < 1e-5,
            "{start:?}: oldest ws error {}",
            ws_error(h)
        );
        // … and step 0's own, at the bound unless the errors start at zero.
        let now = if start == ErrorStart::Zero {
            0.1 * b
        } else {
            b
        };
        assert!(
            (ws_error(0) - now).abs() < 1e-5,
            "{start:?}: {}",
            ws_error(0)
        );
    }
}

/// With `sense_first` every slot of the sensed observation holds the episode's first reading,
/// for the whole episode: against the persistent attacker pushing every ws error up at the
/// full rate, that reading is off by one step's change (0.1 b) where step 0's own is at the
/// bound.
#[test]
fn sensing_the_first_reading_holds_it_in_every_slot() {
    let (t, l) = farm();
    let mut cfg = config(ErrorStart::Adversary);
    cfg.sense_first = true;
    let (b, h, n) = (cfg.errors.ws.bias, cfg.history, l.len());
    let attack = push_ws_up(&cfg, &t, &l);
    let scale = cfg.scale.clone();
    let mut env = FarmEnv::new(t, l, cfg, attack).unwrap();
    let (first, info0) = env.reset(Some(2)).unwrap();
    let clean = env.clean_observation().to_vec();
    let ws_error = |obs: &[f32], age: usize| {
        let i = env::observation_index(h, 0, Signal::Ws, age);
        scale.unscale(Signal::Ws, obs[i]) - scale.unscale(Signal::Ws, clean[i])
    };
    // The clean observation's oldest slot is the first reading's truth.
    let oldest_truth = env::observation_index(h, 0, Signal::Ws, h);
    for age in 0..=h {
        let i = env::observation_index(h, 0, Signal::Ws, age);
        let error =
            scale.unscale(Signal::Ws, first[i]) - scale.unscale(Signal::Ws, clean[oldest_truth]);
        assert!(
            (error - 0.1 * b).abs() < 1e-5,
            "age {age}: ws error {error}"
        );
    }
    assert!(ws_error(&first, h) > 0.0);
    // Step 0's own reading carries the full bound, and the protagonist never sees it.
    assert!((info0.errors[0][Signal::Ws as usize] - b).abs() < 1e-9);
    for turbine in 0..n {
        for s in Signal::ALL {
            let slot = |age| first[env::observation_index(h, turbine, s, age)];
            assert!((0..=h).all(|age| slot(age) == slot(h)), "{turbine} {s:?}");
        }
    }
    for k in 0..10 {
        let r = env.step(&[1.0, 0.0]).unwrap();
        assert_eq!(r.obs, first, "step {k}: the first reading, still");
    }
}

/// `sense_first` already senses once: both at once is refused, naming the key.
#[test]
fn sensing_first_and_once_together_is_refused() {
    let mut cfg = config(ErrorStart::Zero);
    cfg.sense_first = true;
    cfg.sense_once = true;
    let e = cfg.validate().unwrap_err();
    assert_eq!(e.key, "sense_first");
}
