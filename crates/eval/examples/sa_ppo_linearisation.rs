//! How much of SA-PPO's inner maximum the linearised search finds on a run's trained
//! protagonist, in the box its threat model spans (docs/decisions.md#sa-ppo): the
//! observations of clean episodes at the five standard inflows, each searched with 10 steps
//! through the network and with 10 on its first-order model, σ the protagonist's own.
//!
//! `cargo run --release -p windarena-eval --example sa_ppo_linearisation -- RUN_DIR P<n>`

use env::{Clean, FarmEnv, InflowConfig, STANDARD_INFLOWS};
use rand::SeedableRng;
use rl::sa_ppo::{worst_perturbation, Neighbourhood, SaScratch};
use rl::MlpWorkspace;
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [dir, model] = args.as_slice() else {
        anyhow::bail!("usage: sa_ppo_linearisation RUN_DIR P<n>");
    };
    let dir = PathBuf::from(dir);
    let farm = eval::run_farm(&dir)?;
    let mut policy = eval::frozen::load(&dir.join("models").join(model))?.0;
    // Observations along clean episodes, the protagonist acting.
    let mut obs_batch = vec![];
    for (k, &(ws, wd)) in STANDARD_INFLOWS.iter().enumerate() {
        let cfg = env::EnvConfig {
            inflow: InflowConfig::fixed(ws, wd),
            ..farm.env.clone()
        };
        let mut e = FarmEnv::new(farm.turbine.clone(), farm.layout.clone(), cfg, Clean::new())?;
        let (mut obs, _) = e.reset(Some(k as u64))?;
        let mut action = vec![0.0f32; policy.action_space().dim()];
        loop {
            obs_batch.extend_from_slice(&obs);
            policy.act(&obs, &mut action);
            let r = e.step(&action)?;
            if r.terminated || r.truncated {
                break;
            }
            obs = r.obs;
        }
    }
    let od = policy.observation_space().dim();
    let batch = obs_batch.len() / od;
    let eps = env::observation_radii(&farm.env, farm.layout.len())?;
    let inv_sigma: Vec<f32> = policy.log_std().iter().map(|l| (-l).exp()).collect();
    let actor = policy.actor().clone();
    let mut ws = MlpWorkspace::new();
    let mean_s = actor.forward(&obs_batch, batch, &mut ws).to_vec();
    let space = policy.observation_space().clone();
    let n = Neighbourhood {
        actor: &actor,
        obs: &obs_batch,
        mean_s: &mean_s,
        inv_sigma: &inv_sigma,
        eps: &eps,
        space: &space,
    };
    let ad = inv_sigma.len();
    // Per observation ‖(μ(ŝ) − μ(s))/σ‖² at the ŝ a search found.
    let mut found = |steps: usize, linearised: bool| -> Vec<f64> {
        let mut rng = rand::rngs::StdRng::seed_from_u64(0);
        let mut s = SaScratch::default();
        worst_perturbation(&n, steps, linearised, &mut ws, &mut rng, &mut s);
        let mut w = MlpWorkspace::new();
        let m = actor.forward(&s.x, batch, &mut w);
        (0..batch)
            .map(|i| {
                (0..ad)
                    .map(|j| {
                        let z = (m[i * ad + j] - mean_s[i * ad + j]) * inv_sigma[j];
                        f64::from(z * z)
                    })
                    .sum()
            })
            .collect()
    };
    let full = found(10, false);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    println!(
        "{model} of {}: {batch} observations; mean divergence {:.4e} with 10 steps through the network",
        dir.display(),
        mean(&full)
    );
    for (steps, linearised) in [(10, true), (3, false), (5, false), (20, false)] {
        let v = found(steps, linearised);
        let below = full.iter().zip(&v).filter(|(f, l)| **l < 0.9 * **f).count();
        println!(
            "  {steps} steps {}: {:.4e} ({:.1} %), {below} observations below 90 %",
            if linearised {
                "linearised"
            } else {
                "through the network"
            },
            mean(&v),
            100.0 * mean(&v) / mean(&full)
        );
    }
    Ok(())
}
