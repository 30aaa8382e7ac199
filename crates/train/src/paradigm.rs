//! Arms Race and Synthetic Self-Play (docs/decisions.md#arms-race-and-ssp, as the paper intends:
//! the adversary's actions reach its training environment, unlike WindGym's
//! docs/decisions.md#d1-adversary-actions-never-reach-training).
//!
//! Generation n trains a protagonist P_n, then an adversary A_n against P_n frozen:
//! - P_0 learns against procedural noise;
//! - Arms Race: P_{n+1} learns against A_n only;
//! - SSP: P_{n+1} learns against a uniform per-episode draw from {procedural, A_0 … A_n};
//! - Nash-weighted zoo: the same pool, drawn per episode by the environments' Nash mixture of
//!   the meta-game P_0 … P_n × {procedural, A_0 … A_n} on the gauntlet cells
//!   ([`crate::meta_game`]; A_n still trains against P_n alone, as in SSP).
//!
//! Every run starts from scratch. Models go to `DIR/models/{P,A}{n}.{safetensors,json}`,
//! and `DIR/manifest.json` lists what is done; a rerun skips finished models (resume at
//! model granularity).

use anyhow::{Context, Result};
use env::{
    Adversarial, AgainstAdversary, AgainstProtagonist, AgainstZoo, EnvConfig, Environment,
    ErrorModel, FarmEnv, PolicyAdversary, Procedural, TwoPlayerFarmEnv,
};
use eval::frozen::{load, Frozen};
use eval::learn::{protagonist_sa_ppo, train_policy, Role, TrainJob};
use eval::progress;
use eval::run_dir::{
    derive_seed, model_stem, model_steps, read_run_config, Method, ModelId, RunConfig, RunFarm,
    RunManifest,
};
use indicatif::ProgressBar;
use rl::{PpoConfig, PpoLearner};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What a finished run produced.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// Protagonist checkpoints, P_0 first.
    pub protagonists: Vec<PathBuf>,
    /// Adversary checkpoints, A_0 first.
    pub adversaries: Vec<PathBuf>,
}

fn exists(stem: &Path) -> bool {
    stem.with_extension("json").is_file() && stem.with_extension("safetensors").is_file()
}

/// Whether the model at `stem` is finished: both files present and readable. A corrupt or
/// truncated model is an error (never loaded, never silently retrained over).
fn finished(stem: &Path) -> Result<bool> {
    if !exists(stem) {
        return Ok(false);
    }
    match rl::Checkpoint::read(stem) {
        Ok(_) => Ok(true),
        Err(e) => anyhow::bail!(
            "model {} is corrupt or truncated ({e}); delete its .json and .safetensors to train it again",
            stem.display()
        ),
    }
}

/// Train (or resume) a whole run into `dir`.
pub fn train_run(cfg: &RunConfig, dir: &Path) -> Result<RunSummary> {
    let farm = cfg.farm()?;
    start_run(cfg, dir)?;
    if cfg.method == Method::SelfPlay {
        return self_play(cfg, dir);
    }
    let mut summary = RunSummary {
        protagonists: vec![],
        adversaries: vec![],
    };
    let t_run = Instant::now();
    let per_model = model_steps(cfg);
    let bar = progress::run_bar(cfg.method.name(), 2 * cfg.generations as u64 * per_model, 0);
    let name = cfg.method.name();
    for n in 0..cfg.generations {
        let p_stem = model_stem(dir, ModelId::P(n));
        train_or_resume(&p_stem, &format!("P{n}"), &bar, per_model, || {
            progress::log(format!("{name} generation {n}: protagonist P{n}"));
            protagonist(cfg, dir, &farm, n, &bar)
        })?;
        summary.protagonists.push(p_stem.clone());
        let a_stem = model_stem(dir, ModelId::A(n));
        train_or_resume(&a_stem, &format!("A{n}"), &bar, per_model, || {
            progress::log(format!(
                "{name} generation {n}: adversary A{n} against P{n}"
            ));
            let prot = load(&p_stem)?;
            let seed = derive_seed(cfg.seed, 'A', n);
            train_policy(
                || {
                    let game = TwoPlayerFarmEnv::new(
                        farm.turbine.clone(),
                        farm.layout.clone(),
                        env_config(cfg, seed),
                    )?;
                    Ok(AgainstProtagonist::new(game, prot.clone()))
                },
                &TrainJob {
                    cfg,
                    seed,
                    role: Role::Adversary,
                    label: &format!("A{n}"),
                    bar: &bar,
                },
            )
        })?;
        summary.adversaries.push(a_stem);
        write_manifest(cfg, dir, &summary, t_run.elapsed().as_secs_f64())?;
    }
    bar.finish_with_message("done");
    Ok(summary)
}

/// The model at `stem` (`label`, e.g. `P3`), trained by `train` and saved unless it is
/// finished already, in which case its `steps` count as done on `bar`.
fn train_or_resume(
    stem: &Path,
    label: &str,
    bar: &ProgressBar,
    steps: u64,
    train: impl FnOnce() -> Result<PpoLearner>,
) -> Result<()> {
    if finished(stem)? {
        bar.inc(steps);
        return Ok(());
    }
    train()?
        .save(stem)
        .map_err(|e| anyhow::anyhow!("cannot save {label}: {e}"))
}

/// The run's environment configuration with the copies' `seed`.
fn env_config(cfg: &RunConfig, seed: u64) -> EnvConfig {
    EnvConfig {
        seed,
        ..cfg.env.clone()
    }
}

/// Train protagonist P_n of a zoo paradigm: against procedural noise for n = 0, then against
/// A_{n-1} (Arms Race) or the pool {procedural, A_0 … A_{n-1}} drawn uniformly (SSP) or by
/// the Nash mixture (the Nash zoo).
fn protagonist(
    cfg: &RunConfig,
    dir: &Path,
    farm: &RunFarm,
    n: usize,
    bar: &ProgressBar,
) -> Result<PpoLearner> {
    let (turbine, layout) = (&farm.turbine, &farm.layout);
    let seed = derive_seed(cfg.seed, 'P', n);
    // Every protagonist learns the same way; only its environment differs.
    fn learn<E: Environment + 'static>(
        make: impl Fn() -> Result<E>,
        cfg: &RunConfig,
        seed: u64,
        n: usize,
        bar: &ProgressBar,
    ) -> Result<PpoLearner> {
        let job = TrainJob {
            cfg,
            seed,
            role: Role::Protagonist,
            label: &format!("P{n}"),
            bar,
        };
        train_policy(make, &job)
    }
    if n == 0 {
        return learn(
            || {
                Ok(FarmEnv::new(
                    turbine.clone(),
                    layout.clone(),
                    env_config(cfg, seed),
                    Procedural::new(&cfg.env.errors)?,
                )?)
            },
            cfg,
            seed,
            n,
            bar,
        );
    }
    match cfg.method {
        Method::ArmsRace => {
            let adv = load(&model_stem(dir, ModelId::A(n - 1)))?;
            learn(
                || {
                    Ok(AgainstAdversary::new(
                        turbine.clone(),
                        layout.clone(),
                        env_config(cfg, seed),
                        adv.clone(),
                    )?)
                },
                cfg,
                seed,
                n,
                bar,
            )
        }
        Method::SelfPlay => unreachable!("self-play is trained by self_play()"),
        Method::Ssp | Method::Nash => {
            let advs = (0..n)
                .map(|k| load(&model_stem(dir, ModelId::A(k))))
                .collect::<Result<Vec<Frozen>>>()?;
            // The Nash zoo's draw; SSP keeps its uniform draw (and random stream).
            let weights = if cfg.method == Method::Nash {
                let game = super::meta_game::solve_for_generation(dir, farm, n)?;
                progress::log(format!(
                    "  nash P{n}: {}",
                    super::meta_game::describe(&game)
                ));
                Some(game.environment_mixture)
            } else {
                None
            };
            learn(
                || {
                    let mut pool: Vec<Box<dyn ErrorModel>> =
                        vec![Box::new(Procedural::new(&cfg.env.errors)?)];
                    for (k, a) in advs.iter().enumerate() {
                        pool.push(Box::new(PolicyAdversary::new(
                            Adversarial::new(&cfg.env.errors)?,
                            a.clone(),
                            format!("A{k}"),
                        )));
                    }
                    let (t, l, c) = (turbine.clone(), layout.clone(), env_config(cfg, seed));
                    Ok(match &weights {
                        None => AgainstZoo::against_zoo(t, l, c, pool)?,
                        Some(w) => AgainstZoo::against_weighted_zoo(t, l, c, pool, w.clone())?,
                    })
                },
                cfg,
                seed,
                n,
                bar,
            )
        }
    }
}

/// Check that `dir` can hold the run `cfg` and record it there before anything is trained.
///
/// A directory with a manifest is resumed only with the same settings (`generations` may
/// grow: that extends the run); otherwise the error names every key that differs and nothing
/// is written. A new directory gets a manifest naming no models yet, so that every model ever
/// saved in it is covered by a recorded configuration.
fn start_run(cfg: &RunConfig, dir: &Path) -> Result<()> {
    match read_run_config(dir)? {
        Some(old) => {
            let diff = config_differences(&old, cfg)?;
            if !diff.is_empty() {
                let path = dir.join("manifest.json");
                return Err(anyhow::Error::new(eval::error::UsageError(format!(
                    "{} was trained with other settings ({}); resume it with the same ones or choose another --out",
                    path.display(),
                    diff.join("; ")
                ))));
            }
            if cfg.generations < old.generations {
                return Err(anyhow::Error::new(eval::error::UsageError(format!(
                    "--generations {} is fewer than the {} of {}: a run can be extended, not shortened",
                    cfg.generations,
                    old.generations,
                    dir.join("manifest.json").display()
                ))));
            }
            std::fs::create_dir_all(dir.join("models"))
                .with_context(|| format!("cannot create {}", dir.display()))
        }
        None => {
            std::fs::create_dir_all(dir.join("models"))
                .with_context(|| format!("cannot create {}", dir.display()))?;
            let empty = RunSummary {
                protagonists: vec![],
                adversaries: vec![],
            };
            write_manifest(cfg, dir, &empty, 0.0)
        }
    }
}

/// The settings in which `new` differs from the recorded `old`, as `key: old → new` (dotted
/// keys for nested settings; the turbine and the layout as one key each); `generations` is
/// left out. Exact: serde_json parses floats with round-trip precision (`float_roundtrip`).
fn config_differences(old: &RunConfig, new: &RunConfig) -> Result<Vec<String>> {
    fn walk(key: &str, a: &serde_json::Value, b: &serde_json::Value, out: &mut Vec<String>) {
        use serde_json::Value::Object;
        match (a, b) {
            (Object(x), Object(y)) if key != "turbine" && key != "layout" => {
                let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
                keys.sort();
                keys.dedup();
                for k in keys {
                    let sub = if key.is_empty() {
                        k.clone()
                    } else {
                        format!("{key}.{k}")
                    };
                    let null = serde_json::Value::Null;
                    walk(
                        &sub,
                        x.get(k).unwrap_or(&null),
                        y.get(k).unwrap_or(&null),
                        out,
                    );
                }
            }
            _ if a == b => {}
            _ if key == "turbine" || key == "layout" => {
                out.push(format!("{key}: the run's differs from the one given"))
            }
            _ => out.push(format!("{key}: {a} → {b}")),
        }
    }
    let (mut a, b) = (serde_json::to_value(old)?, serde_json::to_value(new)?);
    a["generations"] = b["generations"].clone();
    let mut out = vec![];
    walk("", &a, &b, &mut out);
    Ok(out)
}

/// Rollout length of Self-Play (docs/decisions.md#self-play: one env × 2048 steps).
const SELF_PLAY_STEPS: usize = 2048;

/// Self-Play: two learners on one shared game, snapshot both every `cfg.steps`; the trainer's
/// state is checkpointed after each generation, so a rerun continues from the last one.
fn self_play(cfg: &RunConfig, dir: &Path) -> Result<RunSummary> {
    use rl::SelfPlayTrainer;
    let RunFarm {
        turbine, layout, ..
    } = cfg.farm()?;
    let seed = derive_seed(cfg.seed, 'S', 0);
    let game = || -> Result<Vec<TwoPlayerFarmEnv>> {
        Ok(vec![TwoPlayerFarmEnv::new(
            turbine.clone(),
            layout.clone(),
            env_config(cfg, seed),
        )?])
    };
    // The trainer's checkpoint is written before a generation's models, so it alone says how
    // many generations are done; a generation whose models are missing (a kill in between) is
    // saved again from it, since the trainer stands exactly at that generation's end.
    let state = dir.join("models").join("self_play_state");
    let updates = (cfg.steps as usize).div_ceil(SELF_PLAY_STEPS).max(1);
    let per_generation = (updates * SELF_PLAY_STEPS) as u64;
    let mut trainer = if finished(&state)? {
        SelfPlayTrainer::resume(&state, game()?).map_err(|e| anyhow::anyhow!("resume: {e}"))?
    } else {
        let p = PpoConfig {
            n_steps: SELF_PLAY_STEPS,
            ent_coef: Role::Protagonist.ent_coef(),
            seed,
            // One learner through every generation: the radius ramps over all of them.
            sa_ppo: protagonist_sa_ppo(cfg, (cfg.generations * updates) as u64)?,
            recurrent: Role::Protagonist.recurrent(cfg),
            ..PpoConfig::default()
        };
        let a = PpoConfig {
            ent_coef: Role::Adversary.ent_coef(),
            seed: derive_seed(cfg.seed, 'S', 1),
            sa_ppo: rl::SaPpoConfig::default(),
            recurrent: Role::Adversary.recurrent(cfg),
            ..p.clone()
        };
        SelfPlayTrainer::new([p, a], game()?).map_err(|e| anyhow::anyhow!("self-play: {e}"))?
    };
    let start = (trainer.learners[0].num_timesteps() / per_generation) as usize;
    if start > 0 {
        let (p, a) = (
            model_stem(dir, ModelId::P(start - 1)),
            model_stem(dir, ModelId::A(start - 1)),
        );
        if !finished(&p)? || !finished(&a)? {
            save_pair(&trainer, &p, &a, start - 1)?;
        }
    }
    let mut summary = RunSummary {
        protagonists: (0..start).map(|n| model_stem(dir, ModelId::P(n))).collect(),
        adversaries: (0..start).map(|n| model_stem(dir, ModelId::A(n))).collect(),
    };
    let t_run = Instant::now();
    let bar = progress::run_bar(
        cfg.method.name(),
        cfg.generations as u64 * per_generation,
        start as u64 * per_generation,
    );
    for n in start..cfg.generations {
        progress::log(format!(
            "self-play generation {n}: {updates} updates of {SELF_PLAY_STEPS} steps"
        ));
        bar.set_message(format!("P{n}/A{n} of {} gens", cfg.generations));
        let mut k = 0;
        trainer
            .train(updates, |log| {
                k += 1;
                bar.inc(SELF_PLAY_STEPS as u64);
                if k % 10 == 1 {
                    let r = log.mean_episode_return[0].map_or("–".into(), |r| format!("{r:.2}"));
                    progress::log(format!(
                        "  self-play P{n}/A{n}: update {k}, {:.0} steps/s, protagonist return {r}",
                        log.steps_per_s
                    ));
                }
            })
            .map_err(|e| anyhow::anyhow!("self-play generation {n}: {e}"))?;
        let (p, a) = (
            model_stem(dir, ModelId::P(n)),
            model_stem(dir, ModelId::A(n)),
        );
        trainer
            .save_checkpoint(&state)
            .map_err(|e| anyhow::anyhow!("cannot save the self-play state: {e}"))?;
        save_pair(&trainer, &p, &a, n)?;
        summary.protagonists.push(p);
        summary.adversaries.push(a);
        write_manifest(cfg, dir, &summary, t_run.elapsed().as_secs_f64())?;
    }
    bar.finish_with_message("done");
    Ok(summary)
}

/// Save both Self-Play learners as generation `n`'s protagonist and adversary.
fn save_pair(
    trainer: &rl::SelfPlayTrainer<TwoPlayerFarmEnv>,
    p: &Path,
    a: &Path,
    n: usize,
) -> Result<()> {
    trainer.learners[0]
        .save(p)
        .map_err(|e| anyhow::anyhow!("cannot save P{n}: {e}"))?;
    trainer.learners[1]
        .save(a)
        .map_err(|e| anyhow::anyhow!("cannot save A{n}: {e}"))?;
    Ok(())
}

fn write_manifest(cfg: &RunConfig, dir: &Path, s: &RunSummary, wall_s: f64) -> Result<()> {
    let ids = |v: &[PathBuf]| -> Result<Vec<ModelId>> {
        v.iter()
            .map(|p| {
                let name = p.file_name().unwrap_or_default().to_string_lossy();
                ModelId::parse(&name)
                    .with_context(|| format!("{} is not a model of the run", p.display()))
            })
            .collect()
    };
    RunManifest::new(
        cfg.clone(),
        ids(&s.protagonists)?,
        ids(&s.adversaries)?,
        wall_s,
    )
    .write(dir)
}
