//! How a policy of a run is learned: [`train_policy`], the one PPO training every model goes
//! through (the paradigms' protagonists and adversaries, and the best responses). The game's
//! environments speak the learner's contract ([`rl::Env`]) themselves, so no adapter sits
//! between them.

use crate::progress;
use crate::run_dir::RunConfig;
use anyhow::Result;
use env::Environment;
use indicatif::ProgressBar;
use rl::{PpoConfig, PpoLearner, PpoTrainer};
use std::time::Instant;

/// PPO's entropy bonus for every protagonist (WindGym's; docs/decisions.md#d2-adversary-network-and-entropy).
pub const PROTAGONIST_ENT_COEF: f32 = 0.01;
/// PPO's entropy bonus for every adversary, best responses included (WindGym's, SB3's default).
pub const ADVERSARY_ENT_COEF: f32 = 0.0;

/// Train one policy with PPO on `n_envs` copies of `make()`; advance `bar` per update and log
/// a line per few updates.
pub fn train_policy<E: Environment + 'static>(
    make: impl Fn() -> Result<E>,
    cfg: &RunConfig,
    seed: u64,
    ent_coef: f32,
    label: &str,
    bar: &ProgressBar,
) -> Result<PpoLearner> {
    train_policy_with_checkpoints(make, cfg, seed, ent_coef, label, bar, &[], |_, _| Ok(()))
}

/// [`train_policy`], calling `on_checkpoint(steps so far, learner)` once the learner has
/// trained past each of `checkpoints` (ascending; those ≥ the budget are skipped). Training is
/// the same to the last bit with or without checkpoints: PPO only stops between updates to
/// call it.
#[allow(clippy::too_many_arguments)]
pub fn train_policy_with_checkpoints<E: Environment + 'static>(
    make: impl Fn() -> Result<E>,
    cfg: &RunConfig,
    seed: u64,
    ent_coef: f32,
    label: &str,
    bar: &ProgressBar,
    checkpoints: &[u64],
    mut on_checkpoint: impl FnMut(u64, &PpoLearner) -> Result<()>,
) -> Result<PpoLearner> {
    bar.set_message(format!("{label} of {} gens", cfg.generations));
    let label = format!("{} {label}", cfg.method.name());
    let ppo = PpoConfig {
        n_steps: cfg.n_steps,
        ent_coef,
        seed,
        ..PpoConfig::default()
    };
    let envs = (0..cfg.n_envs)
        .map(|_| make())
        .collect::<Result<Vec<_>>>()?;
    let mut trainer = PpoTrainer::new(ppo, envs).map_err(|e| anyhow::anyhow!("{label}: {e}"))?;
    let t0 = Instant::now();
    let mut k = 0;
    let per_update = (cfg.n_steps * cfg.n_envs) as u64;
    let mut on_update = |log: &rl::UpdateLog| {
        k += 1;
        bar.inc(per_update);
        if k % 10 == 1 {
            progress::log(format!(
                "  {label}: update {k}, {:.0} steps/s, mean episode return {}",
                log.steps_per_s,
                log.mean_episode_return
                    .map_or("–".into(), |r| format!("{r:.2}"))
            ));
        }
    };
    for &c in checkpoints.iter().filter(|&&c| c < cfg.steps) {
        trainer
            .train(c, &mut on_update)
            .map_err(|e| anyhow::anyhow!("{label}: {e}"))?;
        on_checkpoint(trainer.learner.num_timesteps(), &trainer.learner)?;
    }
    trainer
        .train(cfg.steps, &mut on_update)
        .map_err(|e| anyhow::anyhow!("{label}: {e}"))?;
    progress::log(format!(
        "  {label}: done in {:.1} s",
        t0.elapsed().as_secs_f64()
    ));
    Ok(trainer.learner)
}
