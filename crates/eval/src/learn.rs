//! How a policy of a run is learned: the bridge between the wind-farm game (`env`) and the
//! generic learner (`rl`) — any [`env::Environment`] is an [`rl::Env`] with observations and
//! actions in [−1, 1] — and [`train_policy`], the one PPO training every model goes through
//! (the paradigms' protagonists and adversaries, and the best responses).

use crate::progress;
use crate::run_dir::RunConfig;
use anyhow::Result;
use env::Environment;
use indicatif::ProgressBar;
use rl::{BoxSpace, Env, PpoConfig, PpoLearner, PpoTrainer, Step};
use std::time::Instant;

/// An [`env::Environment`] seen by the PPO learner.
pub struct WindEnv<E: Environment> {
    inner: E,
    obs_len: usize,
    act_len: usize,
}

impl<E: Environment> WindEnv<E> {
    /// Wrap `inner`.
    pub fn new(inner: E) -> Self {
        let (obs_len, act_len) = (inner.observation_len(), inner.action_len());
        Self {
            inner,
            obs_len,
            act_len,
        }
    }

    /// The wrapped environment.
    pub fn inner(&self) -> &E {
        &self.inner
    }
}

impl<E: Environment> Env for WindEnv<E> {
    fn observation_space(&self) -> BoxSpace {
        BoxSpace::uniform(self.obs_len, -1.0, 1.0)
    }

    fn action_space(&self) -> BoxSpace {
        BoxSpace::uniform(self.act_len, -1.0, 1.0)
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]) {
        // A validated environment cannot fail to reset: its settings were checked when built.
        self.inner
            .reset_into(seed, obs)
            .unwrap_or_else(|e| panic!("reset of a validated wind env failed: {e}"));
    }

    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Step {
        // The learner resets after every truncation, so stepping cannot be out of phase.
        let r = self
            .inner
            .step_into(action, obs)
            .unwrap_or_else(|e| panic!("step of the wind env failed: {e}"));
        Step {
            reward: r.reward as f32,
            terminated: r.terminated,
            truncated: r.truncated,
        }
    }

    fn save_state(&self) -> Option<Vec<u8>> {
        Some(self.inner.snapshot().to_bytes())
    }

    fn load_state(&mut self, state: &[u8]) -> std::result::Result<(), String> {
        let snap = env::EnvSnapshot::from_bytes(state)?;
        self.inner.restore(&snap).map_err(|e| e.to_string())
    }
}

/// The two-player wind-farm game seen by the Self-Play learner: player 0 the protagonist
/// (sensed observation, yaw actions), player 1 the adversary (clean observation, error
/// changes), rewards r and −r.
pub struct WindGame {
    inner: env::TwoPlayerFarmEnv,
}

impl WindGame {
    /// Wrap `inner`.
    pub fn new(inner: env::TwoPlayerFarmEnv) -> Self {
        Self { inner }
    }
}

impl rl::TwoPlayerEnv for WindGame {
    fn observation_space(&self, _player: usize) -> BoxSpace {
        BoxSpace::uniform(self.inner.observation_len(), -1.0, 1.0)
    }

    fn action_space(&self, player: usize) -> BoxSpace {
        let n = if player == 0 {
            self.inner.protagonist_action_len()
        } else {
            self.inner.adversary_action_len()
        };
        BoxSpace::uniform(n, -1.0, 1.0)
    }

    fn reset(&mut self, seed: Option<u64>, obs: [&mut [f32]; 2]) {
        self.inner
            .reset_into(seed, obs)
            .unwrap_or_else(|e| panic!("reset of a validated wind game failed: {e}"));
    }

    fn step(&mut self, actions: [&[f32]; 2], obs: [&mut [f32]; 2]) -> rl::TwoPlayerStep {
        let (rewards, truncated) = self
            .inner
            .step_into(actions[0], actions[1], obs)
            .unwrap_or_else(|e| panic!("step of the wind game failed: {e}"));
        rl::TwoPlayerStep {
            rewards: [rewards[0] as f32, rewards[1] as f32],
            terminated: false,
            truncated,
        }
    }

    fn save_state(&self) -> Option<Vec<u8>> {
        Some(self.inner.snapshot().to_bytes())
    }

    fn load_state(&mut self, state: &[u8]) -> std::result::Result<(), String> {
        let snap = env::EnvSnapshot::from_bytes(state)?;
        self.inner.restore(&snap).map_err(|e| e.to_string())
    }
}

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
    bar.set_message(format!("{label} of {} gens", cfg.generations));
    let label = format!("{} {label}", cfg.method.name());
    let ppo = PpoConfig {
        n_steps: cfg.n_steps,
        ent_coef,
        seed,
        ..PpoConfig::default()
    };
    let envs = (0..cfg.n_envs)
        .map(|_| make().map(WindEnv::new))
        .collect::<Result<Vec<_>>>()?;
    let mut trainer = PpoTrainer::new(ppo, envs).map_err(|e| anyhow::anyhow!("{label}: {e}"))?;
    let t0 = Instant::now();
    let mut k = 0;
    let per_update = (cfg.n_steps * cfg.n_envs) as u64;
    trainer
        .train(cfg.steps, |log| {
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
        })
        .map_err(|e| anyhow::anyhow!("{label}: {e}"))?;
    progress::log(format!(
        "  {label}: done in {:.1} s",
        t0.elapsed().as_secs_f64()
    ));
    Ok(trainer.learner)
}
