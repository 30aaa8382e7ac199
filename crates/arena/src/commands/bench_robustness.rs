//! `windarena bench`'s robustness-evaluation figures: what one replicate's search for every
//! controller's worst case costs on this machine (docs/performance.md#robustness-evaluation).
//!
//! Measured: the PPO throughput of best-response adversaries, one per core side by side,
//! against a network protagonist and against the PyWake expert (which re-optimises its
//! setpoints as the sensed inflow moves), and
//! the wall time of one 200-step evaluation episode under a scripted attack. Modelled from
//! them: one paper-budget replicate's robustness evaluation, the best responses (7 targets —
//! 4 selected protagonists, P0, PyWake × replicates, the sensor-blind plan once; the default budget each, [`br_steps`]) and
//! the evaluation episodes (7 rows × (2 + 4 zoo + 10 scripted + replicates + 19 more procedural
//! draws) opponents × 5 inflows), which the gauntlet spreads over the cores.

use anyhow::Result;
use env::{
    AgainstProtagonist, AttackKind, EnvConfig, FarmEnv, InflowConfig, PyWakeExpert, ScriptedAttack,
    TwoPlayerFarmEnv,
};
use eval::frozen::Frozen;
use physics::{Layout, Turbine};
use rl::{BoxSpace, FrozenPolicy, PpoConfig, PpoLearner};
use serde::Serialize;
use std::time::Instant;

/// The robustness-evaluation figures (see the module docs).
#[derive(Debug, Clone, Serialize)]
pub struct Robustness {
    /// Best-response training against a network protagonist, env steps/s of one learner per
    /// core side by side (as `paper` trains them).
    pub br_env_steps_per_s: f64,
    /// The same against the PyWake expert.
    pub br_pywake_env_steps_per_s: f64,
    /// One 200-step evaluation episode under a scripted attack (ms, one core).
    pub attack_episode_ms: f64,
    /// The model of one paper-budget replicate: best responses against the networks and the
    /// sensor-blind plan, against the PyWake expert, and the evaluation episodes (minutes).
    pub replicate_min: Breakdown,
}

/// Where one replicate's robustness evaluation spends its time (minutes on 2 cores).
#[derive(Debug, Clone, Serialize)]
pub struct Breakdown {
    /// Best responses to the 5 networks and the sensor-blind plan.
    pub best_responses_networks: f64,
    /// Best responses to the PyWake expert.
    pub best_responses_pywake: f64,
    /// Comparison, scripted attacks and best-response evaluation episodes.
    pub evaluation: f64,
    /// The sum.
    pub total: f64,
}

/// Steps of one best response at the paper's budget: `exploit::BUDGET_FACTOR` × the paper's
/// steps per model, run to whole updates of the paper's rollout as every training is
/// (`exploit::trained_steps`; 752 640 since 2026-12-23, 1 001 472 before).
pub fn br_steps() -> u64 {
    let paper = eval::RunConfig::default();
    eval::exploit::trained_steps(&paper, eval::exploit::BUDGET_FACTOR * paper.steps)
}

/// The env steps/s of as many best responses as there are cores, trained side by side as
/// `paper` trains them (each runner then steps its copies on its own thread, `gym::vector`),
/// `updates` PPO updates of the paper's rollout (6 × 512) each: the sum of their throughputs.
fn side_by_side<E: rl::Env>(make_env: impl Fn() -> E + Sync, updates: usize) -> Result<f64> {
    let cores = rayon::current_num_threads();
    let paper = eval::RunConfig::default();
    let rates: Vec<Result<f64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..cores)
            .map(|_| {
                s.spawn(|| {
                    rl::bench::ppo_env_steps_per_s(&make_env, paper.n_envs, paper.n_steps, updates)
                        .map_err(|e| anyhow::anyhow!("{e}"))
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(anyhow::anyhow!("a bench thread panicked")))
            })
            .collect()
    });
    rates.into_iter().sum()
}

/// Measure and model (`updates` PPO updates of 6 × 512 steps per throughput figure).
pub fn measure(updates: usize, replicates: usize) -> Result<Robustness> {
    let (turbine, layout) = (Turbine::v80(), Layout::paper(Turbine::v80().diameter()));
    let config = EnvConfig::default();
    let n = layout.len();
    let obs = BoxSpace::uniform(config.observation_len(n), -1.0, 1.0);
    let act = BoxSpace::uniform(n, -1.0, 1.0);
    let learner =
        PpoLearner::new(PpoConfig::default(), obs, act, 1).map_err(|e| anyhow::anyhow!("{e}"))?;
    let protagonist = Frozen(FrozenPolicy::from_learner(&learner));
    let game = || {
        TwoPlayerFarmEnv::new(turbine.clone(), layout.clone(), config.clone())
            .expect("the paper's game is valid")
    };
    let br_net = side_by_side(
        || AgainstProtagonist::new(game(), protagonist.clone()),
        updates,
    )?;
    let br_pywake = side_by_side(
        || {
            AgainstProtagonist::<Frozen>::against_expert(
                game(),
                Box::new(PyWakeExpert::new(turbine.clone(), layout.clone(), 2.0)),
            )
        },
        updates,
    )?;
    let attack = AttackKind::all(&config.errors, 270.0)?
        .into_iter()
        .next()
        .expect("the paper's bounds give attacks");
    let eval_config = EnvConfig {
        inflow: InflowConfig::fixed(6.5, 270.0),
        ..config.clone()
    };
    let model = ScriptedAttack::new(attack, &eval_config.errors, &turbine, &layout)?;
    let mut env = FarmEnv::new(turbine.clone(), layout.clone(), eval_config, model)?;
    let mut p = protagonist.clone();
    let t0 = Instant::now();
    let episodes = 3;
    for k in 0..episodes {
        env::run_policy(&mut env, Some(k), &mut p)?;
    }
    let episode_ms = 1e3 * t0.elapsed().as_secs_f64() / episodes as f64;
    let r = replicates as f64;
    // The four methods' protagonists and P0 get `replicates` best responses each, the
    // sensor-blind plan one (`exploit::replicates_for`).
    let steps = br_steps() as f64;
    let networks = (5.0 * r + 1.0) * steps / br_net / 60.0;
    let pywake = r * steps / br_pywake / 60.0;
    let draws = (eval::compare::PROCEDURAL_DRAWS - 1) as f64;
    let cells = 7.0 * (2.0 + 4.0 + 10.0 + r + draws) * 5.0;
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get()) as f64;
    let evaluation = cells * episode_ms / 1e3 / cores / 60.0;
    Ok(Robustness {
        br_env_steps_per_s: br_net,
        br_pywake_env_steps_per_s: br_pywake,
        attack_episode_ms: episode_ms,
        replicate_min: Breakdown {
            best_responses_networks: networks,
            best_responses_pywake: pywake,
            evaluation,
            total: networks + pywake + evaluation,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_modelled_best_response_is_the_documented_budget_in_whole_rollouts() {
        // docs/performance.md and docs/decisions.md quote this figure.
        assert_eq!(br_steps(), 752_640);
        assert_eq!(br_steps() % 3072, 0);
    }
}
