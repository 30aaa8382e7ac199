//! Train PPO on Pendulum-v1 and print one line per update.
//!
//! `cargo run -p windarena-rl --release --example pendulum -- [KEY=VALUE ...]`, where keys are
//! `steps`, `envs`, and any [`rl::PpoConfig`] field given as JSON (e.g. `learning_rate=1e-3`,
//! `actor_hidden=[64,64]`).

use rl::{tasks::Pendulum, PpoConfig, PpoTrainer};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut steps = 100_000u64;
    let mut envs = 8usize;
    let mut cfg = serde_json::to_value(PpoConfig {
        n_steps: 256,
        gamma: 0.9,
        learning_rate: 1e-3,
        actor_hidden: vec![64, 64],
        critic_hidden: vec![64, 64],
        ..Default::default()
    })?;
    for arg in std::env::args().skip(1) {
        let (k, v) = arg.split_once('=').ok_or("arguments are KEY=VALUE")?;
        match k {
            "steps" => steps = v.parse()?,
            "envs" => envs = v.parse()?,
            _ => cfg[k] = serde_json::from_str(v)?,
        }
    }
    let config: PpoConfig = serde_json::from_value(cfg)?;
    eprintln!("{}", serde_json::to_string(&config)?);
    let start = std::time::Instant::now();
    let mut trainer = PpoTrainer::new(config, (0..envs).map(|_| Pendulum::new()).collect())?;
    trainer.train(steps, |log| {
        println!(
            "update {:3} steps {:7} return {:8.1} kl {:.4} clip {:.3} ev {:.3} std {:.3} fps {:.0}",
            log.stats.update,
            log.stats.total_steps,
            log.mean_episode_return.unwrap_or(f64::NAN),
            log.stats.approx_kl,
            log.stats.clip_fraction,
            log.stats.explained_variance,
            log.stats.std,
            log.steps_per_s
        );
    })?;
    eprintln!("{:.1} s", start.elapsed().as_secs_f64());
    Ok(())
}
