//! A white-box attack on a recurrent network (`eval::frozen::Frozen` of a GRU policy): the
//! attack's copy of the network holds the protagonist's own state at every step, bit for bit,
//! under each threat model, and its gradients stay finite.

use env::{
    EnvConfig, ErrorConfig, ErrorStart, FarmEnv, InflowConfig, Policy, WhiteBoxAttack, WhiteBoxKind,
};
use eval::frozen::Frozen;
use physics::{Layout, Turbine};
use rl::{BoxSpace, FrozenPolicy, PpoConfig, PpoLearner, RecurrentConfig};

fn protagonist(obs: usize) -> Frozen {
    let config = PpoConfig {
        recurrent: Some(RecurrentConfig::default()),
        seed: 3,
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

#[test]
fn the_attacks_copy_of_a_recurrent_network_holds_the_protagonists_state() {
    for start in [
        ErrorStart::Zero,
        ErrorStart::Adversary,
        ErrorStart::Entrenched,
    ] {
        let cfg = EnvConfig {
            inflow: InflowConfig::fixed(6.5, 270.0),
            episode_steps: 10,
            errors: ErrorConfig {
                start,
                ..ErrorConfig::default()
            },
            ..EnvConfig::default()
        };
        let mut p = protagonist(cfg.observation_len(2));
        for kind in WhiteBoxKind::ALL {
            let attack = WhiteBoxAttack::new(kind, &cfg.errors, p.clone()).unwrap();
            let mut env =
                FarmEnv::new(Turbine::v80(), Layout::paper(80.0), cfg.clone(), attack).unwrap();
            for episode in 0..2u64 {
                let (mut obs, _) = env.reset(Some(episode)).unwrap();
                p.reset();
                let mut action = [0.0f32; 2];
                let mut moved = false;
                for step in 0.. {
                    p.act(&obs, &mut action);
                    let bits = |f: &Frozen| -> Vec<u32> {
                        f.0.hidden_state().iter().map(|h| h.to_bits()).collect()
                    };
                    assert_eq!(
                        bits(env.model().policy()),
                        bits(&p),
                        "{kind:?} {start:?} episode {episode} step {step}"
                    );
                    moved |= p.0.hidden_state().iter().any(|&h| h != 0.0);
                    let r = env.step(&action).unwrap();
                    assert!(r.info.errors.iter().flatten().all(|e| e.is_finite()));
                    obs = r.obs;
                    if r.truncated {
                        break;
                    }
                }
                assert!(moved, "the state moves");
            }
        }
    }
}
