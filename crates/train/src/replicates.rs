//! Seed replicates (issue 6 item 1): K independent trainings of the methods, each replicate
//! from its own training seed; their statistics are `report::replicates`.
//!
//! Seeds: replicate 0 trains with the run seed itself (so one replicate is the single run of
//! `windarena train --seed S`), replicate k ≥ 1 with the k-th output of SplitMix64 seeded by
//! the run seed ([`replicate_seed`]). Every model's seed then derives from its replicate's seed
//! (`eval::run_dir::derive_seed`), so replicate k run alone with `train --seed
//! <replicate_seed(S, k)>` gives the same models as inside the K-replicate run. Evaluation
//! inflows and noise seeds are the gauntlet's, the same for every replicate.
//!
//! Replicates run one after another, the four methods of a replicate side by side (as `paper`
//! trains them): four concurrent trainings already keep both cores busy, so more replicates
//! at once would not be faster on this machine.

use anyhow::Result;
use eval::{Method, RunConfig};
use std::path::{Path, PathBuf};

/// The training seed of replicate `k` of a run seeded `run_seed`: the seed itself for k = 0,
/// the k-th output of SplitMix64 seeded by it for k ≥ 1.
pub fn replicate_seed(run_seed: u64, k: usize) -> u64 {
    if k == 0 {
        return run_seed;
    }
    rl::seed::mix(run_seed.wrapping_add((k as u64).wrapping_mul(rl::seed::GOLDEN)))
}

/// Directory of replicate `k` of `count` under `out`: `out` itself for a single replicate,
/// `out/replicate-<k>` otherwise.
pub fn replicate_dir(out: &Path, k: usize, count: usize) -> PathBuf {
    if count == 1 {
        out.to_path_buf()
    } else {
        out.join(format!("replicate-{k}"))
    }
}

/// One replicate's run directories, each with its training wall time (s) if known.
pub type ReplicateRuns = Vec<(PathBuf, Option<f64>)>;

/// Train `count` replicates of the four methods into [`replicate_dir`]s, one replicate after
/// another, the methods of one replicate concurrently ([`crate::train_concurrently`],
/// as `paper` does), with `base` as the config and seeds from [`replicate_seed`]`(base.seed,
/// k)`; returns per replicate the run directories with their training wall times.
pub fn train_replicates(base: &RunConfig, count: usize, out: &Path) -> Result<Vec<ReplicateRuns>> {
    (0..count)
        .map(|k| train_replicate(base, &Method::ALL, k, count, out))
        .collect()
}

/// Train replicate `k` of `count` (the `methods` concurrently) into its
/// [`replicate_dir`], seeded by [`replicate_seed`]`(base.seed, k)`; finished generations are
/// reused, so an interrupted replicate resumes.
pub fn train_replicate(
    base: &RunConfig,
    methods: &[Method],
    k: usize,
    count: usize,
    out: &Path,
) -> Result<ReplicateRuns> {
    let seed = replicate_seed(base.seed, k);
    eval::progress::log(format!(
        "replicate {}/{count} (seed {seed}): {}, {} generations × {} steps per model",
        k + 1,
        methods
            .iter()
            .map(|m| m.name())
            .collect::<Vec<_>>()
            .join(", "),
        base.generations,
        base.steps
    ));
    let cfg = RunConfig {
        seed,
        ..base.clone()
    };
    crate::train_concurrently(&replicate_dir(out, k, count), &cfg, methods)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replicate_seeds_are_distinct_streams() {
        // Every model seed of 50 replicates (P, A, S, B kinds × 20 generations) and the env
        // copies seeded from them (seed + i, i < 6) are distinct: no two replicates share a
        // random stream.
        use eval::run_dir::derive_seed;
        for run_seed in [0u64, 1, 42, u64::MAX] {
            assert_eq!(replicate_seed(run_seed, 0), run_seed);
            let mut seen = std::collections::HashSet::new();
            for k in 0..50 {
                let s = replicate_seed(run_seed, k);
                for kind in ['P', 'A', 'S', 'B'] {
                    for n in 0..20 {
                        let d = derive_seed(s, kind, n);
                        for i in 0..6 {
                            assert!(seen.insert(d.wrapping_add(i)), "k {k} {kind}{n} env {i}");
                        }
                    }
                }
            }
        }
        assert_eq!(replicate_dir(Path::new("o"), 0, 1), Path::new("o"));
        assert_eq!(
            replicate_dir(Path::new("o"), 1, 3),
            Path::new("o/replicate-1")
        );
    }
}
