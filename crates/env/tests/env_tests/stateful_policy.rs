//! A policy with memory (`env::Policy::reset`): every place that plays a policy for whole
//! episodes starts each from a reset, so an episode depends on its own observations only.

use env::{
    run_policy, AgainstProtagonist, Clean, EnvConfig, Environment, FarmEnv, InflowConfig, Policy,
    TwoPlayerFarmEnv,
};
use physics::{Layout, Turbine};
use std::sync::{Arc, Mutex};

/// Acts by how many steps it has acted since its last reset (and on the observation), and
/// logs, at each act, that count and how many resets it has had.
#[derive(Clone, Default)]
struct Counting {
    steps: usize,
    resets: usize,
    log: Arc<Mutex<Vec<(usize, usize)>>>,
}

impl Policy for Counting {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        self.log.lock().unwrap().push((self.resets, self.steps));
        let t = self.steps as f32;
        for (k, a) in action.iter_mut().enumerate() {
            *a = (0.7 * t + k as f32).sin() * 0.8 + 0.01 * obs[k];
        }
        self.steps += 1;
    }
    fn reset(&mut self) {
        self.steps = 0;
        self.resets += 1;
    }
}

fn config() -> EnvConfig {
    EnvConfig {
        inflow: InflowConfig::fixed(7.0, 270.0),
        episode_steps: 12,
        ..EnvConfig::default()
    }
}

#[test]
fn a_policy_with_memory_plays_the_same_episode_twice() {
    let mut env =
        FarmEnv::new(Turbine::v80(), Layout::paper(80.0), config(), Clean::new()).unwrap();
    let mut policy = Counting::default();
    let first = run_policy(&mut env, Some(3), &mut policy).unwrap();
    let second = run_policy(&mut env, Some(3), &mut policy).unwrap();
    assert_eq!(
        first.actions, second.actions,
        "the second episode starts from no memory"
    );
    assert_eq!(first.power_gain().to_bits(), second.power_gain().to_bits());
    // The memory did change the actions within an episode.
    assert_ne!(first.actions[0], first.actions[1]);
    let log = policy.log.lock().unwrap();
    assert_eq!(log[0], (1, 0), "reset before the first act");
    assert_eq!(log[12], (2, 0), "and before the second episode's");
}

#[test]
fn the_two_player_env_resets_its_frozen_protagonist_at_every_reset() {
    let policy = Counting::default();
    let log = policy.log.clone();
    let game = TwoPlayerFarmEnv::new(Turbine::v80(), Layout::paper(80.0), config()).unwrap();
    let mut env = AgainstProtagonist::new(game, policy);
    let no_move = vec![0.0; env.action_len()];
    for episode in 1..=3 {
        env.reset(Some(episode as u64)).unwrap();
        for _ in 0..4 {
            env.step(&no_move).unwrap();
        }
        let log = log.lock().unwrap();
        let this: Vec<_> = log.iter().filter(|(r, _)| *r == episode).collect();
        assert_eq!(this.len(), 4, "episode {episode}: {log:?}");
        for (k, (_, steps)) in this.iter().enumerate() {
            assert_eq!(*steps, k, "episode {episode}: counted from its reset");
        }
    }
}
