//! Property tests of the environment (issue 4 "What it must show"): observation bounds, error
//! bounds, zero errors = clean, seeded reproducibility, zero-sum rewards, and that the history
//! keeps what was sensed.

use crate::common::clean_env;
use env::{
    Adversarial, AgainstAdversary, AgainstProtagonist, ConstantPolicy, EnvConfig, Environment,
    ErrorConfig, ErrorModel, FarmEnv, FnPolicy, PolicyAdversary, Procedural, TwoPlayerFarmEnv,
    N_SIGNALS,
};
use physics::{Layout, Turbine};
use proptest::prelude::*;

fn short(steps: usize) -> EnvConfig {
    EnvConfig {
        episode_steps: steps,
        ..EnvConfig::default()
    }
}

fn procedural_env(config: EnvConfig) -> FarmEnv<Procedural> {
    let model = Procedural::new(&config.errors).unwrap();
    FarmEnv::new(Turbine::v80(), Layout::paper(80.0), config, model).unwrap()
}

fn game(config: EnvConfig) -> TwoPlayerFarmEnv {
    TwoPlayerFarmEnv::new(Turbine::v80(), Layout::paper(80.0), config).unwrap()
}

/// Actions in [−1.5, 1.5] (beyond the box, to exercise the clipping).
fn actions(len: usize, steps: usize) -> impl Strategy<Value = Vec<Vec<f32>>> {
    prop::collection::vec(prop::collection::vec(-1.5f32..1.5, len), steps)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    #[test]
    fn observations_stay_in_the_unit_box(seed in 0u64..1000, prot in actions(2, 15), adv in actions(8, 15)) {
        let mut g = game(short(15));
        let ([o, c], _) = g.reset(Some(seed)).unwrap();
        prop_assert!(o.iter().chain(&c).all(|v| (-1.0..=1.0).contains(v)));
        for (p, a) in prot.iter().zip(&adv) {
            let s = g.step(p, a).unwrap();
            prop_assert!(s.protagonist_obs.iter().chain(&s.adversary_obs).all(|v| (-1.0..=1.0).contains(v)));
        }
        let mut e = procedural_env(short(15));
        e.reset(Some(seed)).unwrap();
        for p in &prot {
            let r = e.step(p).unwrap();
            prop_assert!(r.obs.iter().chain(&r.info.clean_obs).all(|v| (-1.0..=1.0).contains(v)));
        }
    }

    #[test]
    fn procedural_errors_are_within_bias_plus_five_sigma(seed in 0u64..1000, prot in actions(2, 12)) {
        let mut e = procedural_env(short(12));
        let (_, info) = e.reset(Some(seed)).unwrap();
        let cfg = ErrorConfig::default();
        let mut infos = vec![info];
        for p in &prot {
            infos.push(e.step(p).unwrap().info);
        }
        let bias = e.model().bias().to_vec();
        let sigma = *e.model().sigma();
        let bound = [cfg.ws.bias, cfg.wd.bias, cfg.yaw.bias, cfg.power.bias];
        for info in &infos {
            for (i, err) in info.errors.iter().enumerate() {
                for s in 0..N_SIGNALS {
                    prop_assert!(bias[i][s].abs() <= bound[s]);
                    // The yaw sensor carries −ε_θ: bias β_γ − β_θ, white noise of wd.
                    let (b, sd) = if s == 2 { (bias[i][2] - bias[i][1], sigma[1]) } else { (bias[i][s], sigma[s]) };
                    prop_assert!((err[s] - b).abs() <= 5.0 * sd + 1e-9, "turbine {} signal {}: {} vs bias {}", i, s, err[s], b);
                }
            }
        }
    }

    #[test]
    fn adversarial_errors_are_bounded_and_rate_limited(seed in 0u64..1000, adv in prop::collection::vec(prop::collection::vec(-3.0f32..3.0, 8), 30)) {
        let mut g = game(short(30));
        g.reset(Some(seed)).unwrap();
        let m = Adversarial::paper();
        let (b, step) = (*m.bound(), m.max_step());
        prop_assert_eq!(g.env().model().state(), &[[0.0; 4]; 2][..]);
        let mut prev = g.env().model().state().to_vec();
        for a in &adv {
            g.step(&[0.0, 0.0], a).unwrap();
            let now = g.env().model().state().to_vec();
            for i in 0..2 {
                for s in 0..N_SIGNALS {
                    prop_assert!(now[i][s].abs() <= b[s]);
                    prop_assert!((now[i][s] - prev[i][s]).abs() <= step[s] * (1.0 + 1e-12));
                }
            }
            prev = now;
        }
    }

    #[test]
    fn an_entrenched_attackers_first_move_is_free_and_the_rest_rate_limited(seed in 0u64..1000, adv in prop::collection::vec(prop::collection::vec(-3.0f32..3.0, 8), 30)) {
        let mut cfg = short(30);
        cfg.errors.start = env::ErrorStart::Entrenched;
        let mut g = game(cfg);
        g.reset(Some(seed)).unwrap();
        let m = Adversarial::paper();
        let (b, step) = (*m.bound(), m.max_step());
        let mut prev = g.env().model().state().to_vec();
        prop_assert_eq!(&prev[..], &[[0.0; 4]; 2][..]);
        for (k, a) in adv.iter().enumerate() {
            g.step(&[0.0, 0.0], a).unwrap();
            let now = g.env().model().state().to_vec();
            for i in 0..2 {
                for s in 0..N_SIGNALS {
                    prop_assert!(now[i][s].abs() <= b[s]);
                    if k == 0 {
                        // The first move places the error at the action times the bound.
                        let want = f64::from(a[i * N_SIGNALS + s].clamp(-1.0, 1.0)) * b[s];
                        prop_assert!((now[i][s] - want).abs() <= 1e-12 * b[s].max(1.0));
                    } else {
                        prop_assert!((now[i][s] - prev[i][s]).abs() <= step[s] * (1.0 + 1e-12));
                    }
                }
            }
            prev = now;
        }
    }

    #[test]
    fn zero_errors_give_the_clean_observation(seed in 0u64..1000, prot in actions(2, 10), adv in actions(8, 10)) {
        let cfg = EnvConfig { errors: ErrorConfig::zero(), ..short(10) };
        let mut clean = clean_env(cfg.clone());
        let mut noisy = procedural_env(cfg.clone());
        let mut g = game(cfg);
        let (oc, _) = clean.reset(Some(seed)).unwrap();
        let (on, _) = noisy.reset(Some(seed)).unwrap();
        let ([og, _], _) = g.reset(Some(seed)).unwrap();
        prop_assert_eq!(&oc, &on);
        prop_assert_eq!(&oc, &og);
        for (p, a) in prot.iter().zip(&adv) {
            let rc = clean.step(p).unwrap();
            let rn = noisy.step(p).unwrap();
            let rg = g.step(p, a).unwrap();
            prop_assert_eq!(&rc.obs, &rn.obs);
            prop_assert_eq!(&rc.obs, &rn.info.clean_obs);
            prop_assert_eq!(&rc.obs, &rg.protagonist_obs);
            prop_assert_eq!(rc.reward, rg.rewards[0]);
        }
    }

    #[test]
    fn a_fixed_seed_reproduces_an_episode_bit_for_bit(seed in 0u64..1000, prot in actions(2, 10)) {
        let run = || {
            let mut e = procedural_env(short(10));
            let mut out = vec![e.reset(Some(seed)).unwrap()];
            for p in &prot {
                let r = e.step(p).unwrap();
                out.push((r.obs, r.info));
            }
            out
        };
        prop_assert_eq!(run(), run());
        // Another seed draws another inflow.
        let mut e = procedural_env(short(10));
        let (_, a) = e.reset(Some(seed)).unwrap();
        let (_, b) = e.reset(Some(seed + 1)).unwrap();
        prop_assert_ne!((a.ws, a.wd), (b.ws, b.wd));
    }

    #[test]
    fn the_adversary_gets_exactly_minus_r(seed in 0u64..1000, prot in actions(2, 12), adv in actions(8, 12)) {
        let mut g = game(short(12));
        g.reset(Some(seed)).unwrap();
        for (p, a) in prot.iter().zip(&adv) {
            let s = g.step(p, a).unwrap();
            prop_assert_eq!(s.rewards[1], -s.rewards[0]);
            prop_assert_eq!(&s.adversary_obs, &s.info.clean_obs);
        }
    }
}

#[test]
fn the_history_keeps_what_was_sensed() {
    // Each step shifts every group by one: the older entries are the readings as sensed then,
    // not re-noised.
    let mut e = procedural_env(short(6));
    let (mut prev, _) = e.reset(Some(3)).unwrap();
    for _ in 0..6 {
        let r = e.step(&[1.0, 0.0]).unwrap();
        for g in 0..8 {
            assert_eq!(&r.obs[11 * g..11 * g + 10], &prev[11 * g + 1..11 * g + 11]);
        }
        assert_ne!(r.obs, r.info.clean_obs);
        prev = r.obs;
    }
}

/// A frozen adversary that reacts to the clean observation (current entries of each group).
fn drift(obs: &[f32], a: &mut [f32]) {
    for (k, v) in a.iter_mut().enumerate() {
        *v = (obs[k * 11 + 10] * 3.0 + 0.5).sin();
    }
}

fn prot(k: usize) -> [f32; 2] {
    [((k as f32) * 0.3).cos(), 0.2]
}

#[test]
fn the_views_play_the_sequential_game() {
    // The adversary sees the clean O_t and moves the errors before reading t is sensed; the
    // protagonist acts on the sensed Ô_t. AgainstAdversary, a PolicyAdversary error model and
    // the sequential calls driven by hand give the same episode bit for bit.
    let cfg = short(25);
    let mut view = AgainstAdversary::new(
        Turbine::v80(),
        Layout::paper(80.0),
        cfg.clone(),
        FnPolicy(drift),
    )
    .unwrap();
    let model = PolicyAdversary::new(Adversarial::paper(), FnPolicy(drift), "drift");
    let mut farm = FarmEnv::new(Turbine::v80(), Layout::paper(80.0), cfg.clone(), model).unwrap();
    let mut g = game(cfg.clone());
    let mut adv = vec![0.0f32; 8];
    let (o1, i1) = view.reset(Some(11)).unwrap();
    let (o2, _) = farm.reset(Some(11)).unwrap();
    let clean = g.reset_sequential(Some(11)).unwrap();
    drift(&clean, &mut adv);
    let (o3, _) = g.sense(&adv).unwrap();
    assert_eq!((&o1, &o1), (&o2, &o3));
    assert_ne!(
        o1, i1.clean_obs,
        "the adversary's first move corrupts step 0"
    );
    for k in 0..25 {
        let r1 = view.step(&prot(k)).unwrap();
        let r2 = farm.step(&prot(k)).unwrap();
        let (clean, r, truncated) = g.advance(&prot(k)).unwrap();
        drift(&clean, &mut adv);
        let (o3, _) = g.sense(&adv).unwrap();
        assert_eq!(r1.obs, r2.obs, "step {k}");
        assert_eq!(r1.obs, o3, "step {k}");
        assert_eq!(r1.info.clean_obs, clean);
        assert_eq!((r1.reward, r1.truncated), (r, truncated));
        assert_eq!(r1.info.errors, r2.info.errors);
    }
    assert!(view.step(&prot(0)).is_err());

    // The adversary's view: clean observations and −r, against a frozen protagonist.
    let frozen = [1.0f32, 0.0];
    let mut adv_view = AgainstProtagonist::new(game(cfg.clone()), ConstantPolicy(frozen.to_vec()));
    let mut g = game(cfg);
    let (oc, _) = adv_view.reset(Some(5)).unwrap();
    assert_eq!(oc, g.reset_sequential(Some(5)).unwrap());
    for k in 0..25 {
        let a = [0.5f32, 1.0, -1.0, 0.2, 0.0, 1.0, 0.3, -(k as f32) / 25.0];
        let r = adv_view.step(&a).unwrap();
        g.sense(&a).unwrap();
        let (clean, reward, truncated) = g.advance(&frozen).unwrap();
        assert_eq!(r.obs, clean);
        assert_eq!(r.reward, -reward);
        assert_eq!(r.truncated, truncated);
    }
    assert!(matches!(
        adv_view.step(&[0.0; 8]),
        Err(env::EnvError::EpisodeOver { .. })
    ));
    // Out of turn in the sequential game is an error, not a panic.
    let mut g = game(short(3));
    assert!(g.sense(&[0.0; 8]).is_err());
    g.reset_sequential(Some(1)).unwrap();
    assert!(g.advance(&[0.0, 0.0]).is_err());
    g.sense(&[0.0; 8]).unwrap();
    assert!(g.sense(&[0.0; 8]).is_err());
}

#[test]
fn the_simultaneous_step_is_the_sequential_game_with_a_one_reading_delay() {
    // step(p, a) = advance(p) then sense(a): the adversary's action chosen on O_t reaches
    // the reading of t + 1.
    let mut sim = game(short(12));
    let mut seq = game(short(12));
    let ([o, c], _) = sim.reset(Some(8)).unwrap();
    assert_eq!(o, c, "no adversary move before step 0");
    seq.reset_sequential(Some(8)).unwrap();
    assert_eq!(seq.sense(&[0.0; 8]).unwrap().0, o);
    let mut adv = vec![0.0f32; 8];
    let mut clean = c;
    for k in 0..12 {
        drift(&clean, &mut adv);
        let s = sim.step(&prot(k), &adv).unwrap();
        let (c2, r, _) = seq.advance(&prot(k)).unwrap();
        let (o2, _) = seq.sense(&adv).unwrap();
        assert_eq!(s.protagonist_obs, o2);
        assert_eq!(s.adversary_obs, c2);
        assert_eq!(s.rewards, [r, -r]);
        clean = s.adversary_obs;
    }
}

fn zoo() -> FarmEnv<env::Zoo> {
    let models: Vec<Box<dyn ErrorModel>> = vec![
        Box::new(Procedural::paper()),
        Box::new(PolicyAdversary::new(
            Adversarial::paper(),
            ConstantPolicy(vec![1.0; 8]),
            "A0",
        )),
        Box::new(PolicyAdversary::new(
            Adversarial::paper(),
            ConstantPolicy(vec![-1.0; 8]),
            "A1",
        )),
    ];
    FarmEnv::against_zoo(Turbine::v80(), Layout::paper(80.0), short(1), models).unwrap()
}

#[test]
fn the_zoo_draws_uniformly_per_episode_from_the_env_seed() {
    let draws = |env: &mut FarmEnv<env::Zoo>| {
        env.reset(Some(9)).unwrap();
        (0..30)
            .map(|_| env.reset(None).unwrap().1.error_model)
            .collect::<Vec<_>>()
    };
    let mut z = zoo();
    let names = draws(&mut z);
    for name in ["procedural", "A0", "A1"] {
        let n = names.iter().filter(|m| *m == name).count();
        assert!(n >= 5, "{name} drawn {n} times of 30: {names:?}");
    }
    assert_eq!(names, draws(&mut zoo()), "the draw follows the env seed");
    // The drawn model acts: A0's errors grow during the episode.
    while z.model().current() != 1 {
        z.reset(None).unwrap();
    }
    let r = z.step(&[0.0, 0.0]).unwrap();
    assert_eq!(r.info.error_model, "A0");
    assert!(r.info.errors[0][0] > 0.0);
}

#[test]
fn a_snapshot_restores_the_environment_exactly() {
    // Mid-episode, through the byte encoding, into a fresh environment: the continuation —
    // including the next episode's draws — is bit-identical.
    let prot = |k: usize| [((k as f32) * 0.37).sin(), ((k as f32) * 0.11).cos()];
    let mut live = procedural_env(short(8));
    live.reset(Some(21)).unwrap();
    for k in 0..5 {
        live.step(&prot(k)).unwrap();
    }
    let bytes = Environment::snapshot(&live).to_bytes();
    let mut copy = procedural_env(short(8));
    Environment::restore(&mut copy, &env::EnvSnapshot::from_bytes(&bytes).unwrap()).unwrap();
    assert_eq!(copy.observation(), live.observation());
    for k in 5..8 {
        assert_eq!(copy.step(&prot(k)).unwrap(), live.step(&prot(k)).unwrap());
    }
    assert!(
        copy.step(&prot(0)).is_err(),
        "the restored episode ends where the live one does"
    );
    assert_eq!(copy.reset(None).unwrap(), live.reset(None).unwrap());
    assert_eq!(copy.step(&prot(0)).unwrap(), live.step(&prot(0)).unwrap());

    // The two-player game through the protagonist's view, with a frozen adversary.
    let drift = |obs: &[f32], a: &mut [f32]| {
        for (k, v) in a.iter_mut().enumerate() {
            *v = (obs[k * 11 + 10] * 5.0).cos();
        }
    };
    let mk = || {
        AgainstAdversary::new(
            Turbine::v80(),
            Layout::paper(80.0),
            short(8),
            FnPolicy(drift),
        )
        .unwrap()
    };
    let mut live = mk();
    live.reset(Some(4)).unwrap();
    for k in 0..4 {
        live.step(&prot(k)).unwrap();
    }
    let snap = live.snapshot();
    let mut copy = mk();
    copy.restore(&snap).unwrap();
    for k in 4..8 {
        assert_eq!(copy.step(&prot(k)).unwrap(), live.step(&prot(k)).unwrap());
    }
    assert_eq!(
        copy.env().model().adversarial().state(),
        live.env().model().adversarial().state()
    );

    // The sequential game mid-step (a reading pending), through the adversary's view.
    let mk = || {
        AgainstProtagonist::new(
            game(short(8)),
            FnPolicy(|o: &[f32], a: &mut [f32]| {
                a[0] = o[10];
                a[1] = -o[54];
            }),
        )
    };
    let adv = |k: usize| -> Vec<f32> { (0..8).map(|j| ((k * 8 + j) as f32).sin()).collect() };
    let mut live = mk();
    live.reset(Some(6)).unwrap();
    for k in 0..3 {
        live.step(&adv(k)).unwrap();
    }
    let snap = live.snapshot();
    assert_eq!(
        (snap.phase, snap.actions.len(), snap.adversary_actions.len()),
        (2, 3, 3)
    );
    let mut copy = mk();
    copy.restore(&env::EnvSnapshot::from_bytes(&snap.to_bytes()).unwrap())
        .unwrap();
    for k in 3..8 {
        assert_eq!(copy.step(&adv(k)).unwrap(), live.step(&adv(k)).unwrap());
    }
    // A two-player snapshot does not fit a one-player env; garbage is rejected.
    assert!(Environment::restore(&mut procedural_env(short(8)), &snap).is_err());
    assert!(env::EnvSnapshot::from_bytes(&bytes[..bytes.len() - 1]).is_err());
}

#[test]
fn a_procedural_bias_belongs_to_the_sensor_not_to_the_observation_entry() {
    // Power has no white noise: every history entry of a power sensor carries the same
    // episodic bias (WindGym draws one per entry,
    // docs/decisions.md#d4-one-bias-per-observation-entry).
    let mut e = procedural_env(short(3));
    for seed in 0..4 {
        let (obs, info) = e.reset(Some(seed)).unwrap();
        let bias = e.model().bias()[0][3];
        for (j, (&sensed, &clean)) in obs
            .iter()
            .zip(&info.clean_obs)
            .enumerate()
            .take(44)
            .skip(33)
        {
            // The sensed value is clipped to [−1, 1] like every entry.
            let expected = (f64::from(clean) + bias / 1e6).clamp(-1.0, 1.0);
            let got = f64::from(sensed);
            assert!(
                (got - expected).abs() < 1e-6,
                "entry {j}: {got} vs {expected}"
            );
        }
    }
}
