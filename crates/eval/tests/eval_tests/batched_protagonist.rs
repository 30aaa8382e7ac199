//! A best response trains against an outside controller called batched (`eval::gauntlet::External`
//! as `env::FrozenProtagonist::Batched`: one call per vector step for every copy whose
//! protagonist acts) exactly as against the same network played as a policy, to the last bit,
//! under both threat models; each call carries all the copies.

use env::{AgainstProtagonist, ErrorStart, Policy, TwoPlayerFarmEnv};
use eval::frozen::Frozen;
use eval::gauntlet::External;
use eval::learn::{train_policy, Role, TrainJob};
use eval::RunConfig;
use rl::{BoxSpace, FrozenPolicy, PpoConfig, PpoLearner};
use std::sync::{Arc, Mutex};

fn network(obs: usize) -> Frozen {
    let config = PpoConfig {
        seed: 5,
        ..PpoConfig::default()
    };
    let l = PpoLearner::new(
        config,
        BoxSpace::uniform(obs, -1.0, 1.0),
        BoxSpace::uniform(2, -1.0, 1.0),
        1,
    )
    .unwrap();
    Frozen(FrozenPolicy::from_learner(&l))
}

/// The trained adversary's weights: actor, critic, log σ.
fn weights(l: &PpoLearner) -> Vec<u32> {
    let f = FrozenPolicy::from_learner(l);
    let (a, c) = (f.actor().params(), f.critic().params());
    a.iter()
        .chain(c)
        .chain(f.log_std())
        .map(|x| x.to_bits())
        .collect()
}

#[test]
fn a_best_response_to_a_batched_controller_is_the_one_to_its_network() {
    for start in [ErrorStart::Zero, ErrorStart::Adversary] {
        let mut cfg = RunConfig {
            steps: 2 * 6 * 32,
            n_steps: 32,
            ..RunConfig::default()
        };
        cfg.env.episode_steps = 20;
        cfg.env.errors.start = start;
        let farm = cfg.farm().unwrap();
        let net = network(farm.env.observation_len(farm.layout.len()));
        let game =
            || TwoPlayerFarmEnv::new(farm.turbine.clone(), farm.layout.clone(), cfg.env.clone());
        let train = |make: &dyn Fn() -> anyhow::Result<AgainstProtagonist<Frozen>>| {
            let bar = indicatif::ProgressBar::hidden();
            let job = TrainJob {
                cfg: &cfg,
                seed: 11,
                role: Role::Adversary,
                label: "BR",
                bar: &bar,
            };
            train_policy(make, &job).unwrap()
        };
        let direct = train(&|| Ok(AgainstProtagonist::new(game()?, net.clone())));

        let calls = Arc::new(Mutex::new(vec![]));
        let (seen, shared) = (calls.clone(), Mutex::new(net.clone()));
        let x = External::new(
            "net",
            move |n: usize, obs: &[f32], actions: &mut [f32]| {
                seen.lock().unwrap().push(n);
                let (d, k) = (obs.len() / n, actions.len() / n);
                let mut f = shared.lock().unwrap();
                for (o, a) in obs.chunks(d).zip(actions.chunks_mut(k)) {
                    f.act(o, a);
                }
            },
            || None,
        );
        let batched = train(&|| Ok(AgainstProtagonist::against_batched(game()?, x.act.clone())));
        assert_eq!(weights(&direct), weights(&batched), "{start:?}");
        let calls = calls.lock().unwrap();
        let steps = cfg.steps as usize / cfg.n_envs;
        assert!(
            calls.iter().all(|&n| n == cfg.n_envs),
            "{start:?}: {calls:?}"
        );
        match start {
            ErrorStart::Zero => assert_eq!(calls.len(), steps),
            _ => assert!(calls.len() < steps, "{start:?}: called on warm-up readings"),
        }
    }
}
