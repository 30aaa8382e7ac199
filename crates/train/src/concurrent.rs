//! Training several paradigms of one seed side by side, sharing their generation 0.

use crate::paradigm::train_run;
use anyhow::{Context, Result};
use eval::{read_run_config, Method, RunConfig};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Train the paradigms `methods` into `out/<name>` at once, each named by
/// [`RunConfig::run_name`] (its method, `+sa-ppo` when `base` sets SA-PPO's κ, `+gru` when its
/// protagonists are recurrent). Self-Play steps one environment
/// on one core and every PPO update runs on the caller's thread, so one run alone leaves a
/// core idle much of the time; side by side they keep both busy. Results do not depend on this
/// (every run is deterministic whatever the scheduling). Arms Race, SSP and the Nash zoo share
/// generation 0 (P0 on procedural noise, A0 against P0: same seeds, same environments), so the
/// first of them in `methods` trains it first and the others start from a copy. Returns each
/// run's directory and wall time, in `methods`' order. `base` gives everything but the method
/// (budget, seed, rollout); `windarena paper` calls this once per seed replicate.
pub fn train_concurrently(
    out: &Path,
    base: &RunConfig,
    methods: &[Method],
) -> Result<Vec<(PathBuf, Option<f64>)>> {
    anyhow::ensure!(!methods.is_empty(), "--methods: give at least one method");
    let generations = base.generations;
    let cfg = |method| RunConfig {
        method,
        ..base.clone()
    };
    let dir = |m: Method| out.join(cfg(m).run_name());
    let timed = |c: RunConfig| -> Result<f64> {
        let t0 = Instant::now();
        train_run(&c, &dir(c.method))?;
        Ok(t0.elapsed().as_secs_f64())
    };
    let joined = |h: std::thread::ScopedJoinHandle<'_, Result<f64>>, m: Method| {
        h.join()
            .map_err(|_| anyhow::anyhow!("the {} training thread panicked", m.name()))?
    };
    // The methods sharing generation 0, and the first of them, which trains it.
    let zoo: Vec<Method> = methods
        .iter()
        .copied()
        .filter(|&m| m != Method::SelfPlay)
        .collect();
    let walls = std::thread::scope(|s| -> Result<Vec<(Method, f64)>> {
        let mut handles = vec![];
        if methods.contains(&Method::SelfPlay) {
            handles.push((Method::SelfPlay, s.spawn(|| timed(cfg(Method::SelfPlay)))));
        }
        let mut walls = vec![];
        if let Some((&first, rest)) = zoo.split_first() {
            let t0 = Instant::now();
            let gen0 = RunConfig {
                generations: generations.min(1),
                ..cfg(first)
            };
            // A run that records more generations has finished its generation 0 (its full
            // training starts only after it), and a run is never shortened.
            let recorded = read_run_config(&dir(first))?.map_or(0, |c| c.generations);
            let shared = if recorded > gen0.generations {
                Ok(())
            } else {
                train_run(&gen0, &dir(first)).map(|_| ())
            };
            let shared = shared.and_then(|_| {
                rest.iter()
                    .try_for_each(|&m| copy_generation_zero(&dir(first), &dir(m)))
            });
            if shared.is_ok() {
                for &m in rest {
                    handles.push((m, s.spawn(move || timed(cfg(m)))));
                }
            }
            // The first method's time counts its generation 0, trained above.
            let own = shared
                .and_then(|_| train_run(&cfg(first), &dir(first)))
                .map(|_| t0.elapsed().as_secs_f64());
            let others: Vec<_> = handles.drain(..).map(|(m, h)| (m, joined(h, m))).collect();
            walls.push((first, own?));
            for (m, w) in others {
                walls.push((m, w?));
            }
        }
        for (m, h) in handles {
            walls.push((m, joined(h, m)?));
        }
        Ok(walls)
    })?;
    Ok(methods
        .iter()
        .map(|&m| (dir(m), walls.iter().find(|w| w.0 == m).map(|w| w.1)))
        .collect())
}

/// Copy generation 0's finished models (P0, A0) of `from` into `to`, unless `to` has them.
fn copy_generation_zero(from: &Path, to: &Path) -> Result<()> {
    let models = to.join("models");
    std::fs::create_dir_all(&models)
        .with_context(|| format!("cannot create {}", models.display()))?;
    for stem in ["P0", "A0"] {
        for ext in ["json", "safetensors"] {
            let (src, dst) = (
                from.join("models").join(format!("{stem}.{ext}")),
                models.join(format!("{stem}.{ext}")),
            );
            if src.is_file() && !dst.is_file() {
                let bytes = std::fs::read(&src)
                    .with_context(|| format!("cannot read {}", src.display()))?;
                eval::run_dir::write_atomic(&dst, bytes)?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With SA-PPO's κ the runs are named `<method>+sa-ppo` and carry κ; the methods sharing
    /// generation 0 share its P0, trained with the regulariser.
    #[test]
    fn sa_ppo_runs_are_named_by_their_method_and_the_regulariser() {
        let out = std::env::temp_dir().join(format!("windarena-concurrent-{}", std::process::id()));
        let base = RunConfig {
            generations: 1,
            steps: 1024,
            n_envs: 2,
            n_steps: 512,
            sa_ppo_kappa: 0.5,
            ..RunConfig::default()
        };
        let runs = train_concurrently(&out, &base, &[Method::ArmsRace, Method::Ssp]).unwrap();
        let dirs: Vec<PathBuf> = runs.into_iter().map(|r| r.0).collect();
        assert_eq!(dirs, [out.join("arms-race+sa-ppo"), out.join("ssp+sa-ppo")]);
        for d in &dirs {
            assert_eq!(read_run_config(d).unwrap().unwrap().sa_ppo_kappa, 0.5);
        }
        let p0 = |d: &Path| std::fs::read(d.join("models/P0.safetensors")).unwrap();
        assert_eq!(p0(&dirs[0]), p0(&dirs[1]));
        let _ = std::fs::remove_dir_all(&out);
    }
}
