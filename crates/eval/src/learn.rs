//! How a policy of a run is learned: [`train_policy`], the one PPO training every model goes
//! through (the paradigms' protagonists and adversaries, and the best responses), and what
//! differs by [`Role`]: the entropy bonus, and SA-PPO's regulariser on the protagonists when
//! the run asks for it ([`protagonist_sa_ppo`]). The game's environments speak the learner's
//! contract ([`rl::Env`]) themselves, so no adapter sits between them.

use crate::progress;
use crate::run_dir::RunConfig;
use anyhow::Result;
use env::Environment;
use indicatif::ProgressBar;
use rl::{PpoConfig, PpoLearner, PpoTrainer, SaPpoConfig};
use std::time::Instant;

/// PPO's entropy bonus for every protagonist (WindGym's; docs/decisions.md#d2-adversary-network-and-entropy).
pub const PROTAGONIST_ENT_COEF: f32 = 0.01;
/// PPO's entropy bonus for every adversary, best responses included (WindGym's, SB3's default).
pub const ADVERSARY_ENT_COEF: f32 = 0.0;
/// The share of a protagonist's updates over which SA-PPO's radius ramps up to the threat
/// model's bounds (the paper's runs: 732 of 976 and 3 662 of 4 882 iterations).
pub const SA_PPO_RAMP_FRACTION: f64 = 0.75;

/// Which side of the game a policy learns for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A protagonist: entropy bonus 0.01, SA-PPO's regulariser if the run sets κ, recurrent
    /// if the run is.
    Protagonist,
    /// An adversary or a best response: no entropy bonus, no regulariser.
    Adversary,
}

impl Role {
    /// The recurrent actor of this role in run `cfg`: the run's (`RunConfig::recurrent`) for a
    /// protagonist, none for an adversary or a best response.
    pub fn recurrent(self, cfg: &RunConfig) -> Option<rl::RecurrentConfig> {
        match self {
            Role::Protagonist => cfg.recurrent.clone(),
            Role::Adversary => None,
        }
    }

    /// PPO's entropy bonus for this role.
    pub fn ent_coef(self) -> f32 {
        match self {
            Role::Protagonist => PROTAGONIST_ENT_COEF,
            Role::Adversary => ADVERSARY_ENT_COEF,
        }
    }
}

/// SA-PPO's regulariser for the run's protagonists: κ = `cfg.sa_ppo_kappa` (off at 0), the box
/// the threat model's sensor bounds span in the protagonist's observation
/// ([`env::observation_radii`]), its radius ramped over the first
/// [`SA_PPO_RAMP_FRACTION`] of the learner's `updates`, the other settings SA-PPO's.
pub fn protagonist_sa_ppo(cfg: &RunConfig, updates: u64) -> Result<SaPpoConfig> {
    if cfg.sa_ppo_kappa == 0.0 {
        return Ok(SaPpoConfig::default());
    }
    let n_turbines = cfg.layout.layout()?.len();
    let eps = env::observation_radii(&cfg.env, n_turbines)?;
    Ok(SaPpoConfig {
        kappa: cfg.sa_ppo_kappa,
        eps,
        eps_ramp_updates: (updates as f64 * SA_PPO_RAMP_FRACTION).ceil() as u64,
        ..SaPpoConfig::default()
    })
}

/// One policy to train: the run whose settings it learns with, its seed and [`Role`], the
/// name its progress lines carry (`P3`, `A3`, `BR(…)`) and the bar it advances per update.
pub struct TrainJob<'a> {
    /// The run's configuration (PPO's n_steps, the copies, the budget, SA-PPO, recurrence).
    pub cfg: &'a RunConfig,
    /// PPO's seed.
    pub seed: u64,
    /// Which side of the game it learns for.
    pub role: Role,
    /// The model's name in progress lines.
    pub label: &'a str,
    /// Advanced by each update's steps.
    pub bar: &'a ProgressBar,
}

/// Train one policy with PPO on the job's `n_envs` copies of `make()`; advance its bar per
/// update and log a line per few updates.
pub fn train_policy<E: Environment + 'static>(
    make: impl Fn() -> Result<E>,
    job: &TrainJob<'_>,
) -> Result<PpoLearner> {
    train_policy_with_checkpoints(make, job, &[], |_, _| Ok(()))
}

/// [`train_policy`], calling `on_checkpoint(steps so far, learner)` once the learner has
/// trained past each of `checkpoints` (ascending; those ≥ the budget are skipped). Training is
/// the same to the last bit with or without checkpoints: PPO only stops between updates to
/// call it.
pub fn train_policy_with_checkpoints<E: Environment + 'static>(
    make: impl Fn() -> Result<E>,
    job: &TrainJob<'_>,
    checkpoints: &[u64],
    mut on_checkpoint: impl FnMut(u64, &PpoLearner) -> Result<()>,
) -> Result<PpoLearner> {
    let &TrainJob {
        cfg,
        seed,
        role,
        label,
        bar,
    } = job;
    bar.set_message(format!("{label} of {} gens", cfg.generations));
    let label = format!("{} {label}", cfg.method.name());
    let ppo = PpoConfig {
        n_steps: cfg.n_steps,
        ent_coef: role.ent_coef(),
        seed,
        sa_ppo: match role {
            Role::Protagonist => protagonist_sa_ppo(
                cfg,
                crate::run_dir::model_steps(cfg) / (cfg.n_steps * cfg.n_envs) as u64,
            )?,
            Role::Adversary => SaPpoConfig::default(),
        },
        recurrent: role.recurrent(cfg),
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
