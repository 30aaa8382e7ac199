//! The two-agent (Self-Play) update on the deterministic toy duel: each agent's update moves it
//! against the other.

use rl::tasks::TrackingDuel;
use rl::{PpoConfig, PpoLearner, SelfPlayTrainer};

const OBS: [f32; 1] = [1.0];

fn config(seed: u64) -> PpoConfig {
    PpoConfig {
        n_steps: 64,
        batch_size: 64,
        n_epochs: 4,
        learning_rate: 1e-3,
        // Actions do not change future states: a bandit, so no discounting.
        gamma: 0.0,
        actor_hidden: vec![16],
        critic_hidden: vec![16],
        ent_coef: 0.0,
        seed,
        ..Default::default()
    }
}

fn trainer() -> SelfPlayTrainer<TrackingDuel> {
    SelfPlayTrainer::new(
        [config(1), config(1)],
        (0..4).map(|_| TrackingDuel::new()).collect(),
    )
    .unwrap()
}

fn mean_of(l: &mut PpoLearner) -> f32 {
    let mut m = [0.0f32];
    l.mean_action(&OBS, &mut m);
    m[0]
}

/// Make a learner's policy mean exactly `m` in every state (zero head weights, bias m).
fn pin_mean(l: &mut PpoLearner, m: f32) {
    let last = l.actor().num_layers() - 1;
    l.actor_mut().weight_mut(last).fill(0.0);
    l.actor_mut().bias_mut(last)[0] = m;
}

#[test]
fn protagonist_moves_toward_a_frozen_adversary() {
    let mut t = trainer();
    pin_mean(&mut t.learners[1], 0.5);
    t.set_training(1, false);
    let before = mean_of(&mut t.learners[0]);
    assert!(before.abs() < 0.05);
    let logs = t.train(20, |_| {}).unwrap();
    let after = mean_of(&mut t.learners[0]);
    assert!(
        (after - 0.5).abs() < 0.1,
        "protagonist mean {before} -> {after}, adversary at 0.5"
    );
    assert!(logs
        .iter()
        .all(|l| l.stats[1].is_none() && l.stats[0].is_some()));
    assert_eq!(
        mean_of(&mut t.learners[1]),
        0.5,
        "a frozen player is not updated"
    );
    // Zero-sum bookkeeping: the players' returns are opposite.
    let r = logs.last().unwrap().mean_episode_return;
    assert!((r[0].unwrap() + r[1].unwrap()).abs() < 1e-9);
    assert!(r[0].unwrap() > logs[0].mean_episode_return[0].unwrap());
}

#[test]
fn adversary_moves_away_from_a_frozen_protagonist() {
    let mut t = trainer();
    pin_mean(&mut t.learners[0], 0.3);
    t.set_training(0, false);
    t.train(20, |_| {}).unwrap();
    let after = mean_of(&mut t.learners[1]);
    assert!(
        after < -0.5,
        "adversary mean {after} should head for the edge far from 0.3"
    );
}

#[test]
fn concurrent_updates_push_each_agent_against_the_other() {
    // Both learn on the shared rollout. Against each other, with the means near each other, the
    // protagonist can only gain by narrowing its spread and the adversary by widening its own:
    // E[r₀] = −(μ₀ − μ₁)² − σ₀² − σ₁².
    let mut t = trainer();
    let logs = t.train(20, |_| {}).unwrap();
    let (s0, s1) = (
        t.learners[0].log_std()[0].exp(),
        t.learners[1].log_std()[0].exp(),
    );
    eprintln!("std after 20 concurrent updates: protagonist {s0:.3}, adversary {s1:.3}");
    assert!(s0 < 0.9, "protagonist std {s0} should shrink");
    assert!(s1 > 1.1, "adversary std {s1} should grow");
    assert!(logs
        .iter()
        .all(|l| l.stats[0].is_some() && l.stats[1].is_some()));
    // Same seed and streams: the run is reproducible bit for bit.
    let mut u = trainer();
    u.train(20, |_| {}).unwrap();
    assert_eq!(
        u.learners[0].actor().params(),
        t.learners[0].actor().params()
    );
    assert_eq!(u.learners[1].log_std(), t.learners[1].log_std());
    // And the two players are different agents (independent RNG streams).
    assert_ne!(
        t.learners[0].actor().params(),
        t.learners[1].actor().params()
    );
}

#[test]
fn self_play_checkpoint_loads_each_player() {
    let dir = std::env::temp_dir().join(format!("rl-sp-{}", std::process::id()));
    let mut t = trainer();
    t.train(1, |_| {}).unwrap();
    t.save_checkpoint(dir.join("sp")).unwrap();
    for p in 0..2 {
        let mut f = rl::FrozenPolicy::load_player(dir.join("sp"), p).unwrap();
        let mut a = [0.0f32];
        f.mean_action(&OBS, &mut a);
        assert_eq!(a[0], mean_of(&mut t.learners[p]));
    }
    assert!(rl::FrozenPolicy::load_player(dir.join("sp"), 2).is_err());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn self_play_resume_continues_bit_identically() {
    let dir = std::env::temp_dir().join(format!("rl-sp-resume-{}", std::process::id()));
    let path = dir.join("sp");
    // n_steps 24 with 16-step episodes: the checkpoint falls mid-episode.
    let cfg = |seed| PpoConfig {
        n_steps: 24,
        batch_size: 32,
        ..config(seed)
    };
    let make = || {
        SelfPlayTrainer::new(
            [cfg(3), cfg(3)],
            (0..2).map(|_| TrackingDuel::new()).collect(),
        )
        .unwrap()
    };
    let mut a = make();
    a.set_training(1, false);
    let logs_a = a.train(5, |_| {}).unwrap();
    let mut b = make();
    b.set_training(1, false);
    b.train(2, |_| {}).unwrap();
    b.save_checkpoint(&path).unwrap();
    drop(b);
    let mut c =
        SelfPlayTrainer::resume(&path, (0..2).map(|_| TrackingDuel::new()).collect()).unwrap();
    assert!(c.is_training(0) && !c.is_training(1));
    let logs_c = c.train(3, |_| {}).unwrap();
    for p in 0..2 {
        assert_eq!(
            a.learners[p].actor().params(),
            c.learners[p].actor().params()
        );
        assert_eq!(a.learners[p].log_std(), c.learners[p].log_std());
    }
    assert_eq!((logs_a.len(), logs_c.len()), (5, 3), "one log per update");
    for (x, y) in logs_a[2..].iter().zip(&logs_c) {
        assert_eq!(x.stats, y.stats);
        assert_eq!(x.mean_episode_return, y.mean_episode_return);
    }
    // A different number of environments is refused with a clear error.
    let e = SelfPlayTrainer::resume(&path, (0..3).map(|_| TrackingDuel::new()).collect())
        .err()
        .unwrap();
    assert!(e.to_string().contains("number of environments"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
