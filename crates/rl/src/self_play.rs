//! Self-Play: two PPO learners on one shared two-player rollout, updating independently, and
//! their checkpoints (the format is [`crate::checkpoint`]).

use crate::checkpoint::{
    check_spaces, corrupt, f32_tensor, f64_tensor, insert_env_states, mismatch, write_checkpoint,
    Checkpoint, TensorSet, TrainerMeta,
};
use crate::config::PpoConfig;
use crate::error::{Result, RlError};
use crate::ppo::{PpoLearner, UpdateStats};
use crate::trainer::EpisodeWindow;
use gym::{TwoPlayerEnv, VecSnapshot, VecTwoPlayerEnv};
use safetensors::tensor::Dtype;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

/// What one Self-Play update did, per player (`None` for a frozen player).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SelfPlayLog {
    /// Update statistics of player 0 and player 1.
    pub stats: [Option<UpdateStats>; 2],
    /// Mean undiscounted return of each player over the last 100 episodes.
    pub mean_episode_return: [Option<f64>; 2],
    /// Episodes finished during this rollout.
    pub episodes_in_rollout: usize,
    /// Environment steps per second over rollout + updates (not deterministic).
    pub steps_per_s: f64,
}

/// Two PPO learners sharing one rollout and updating independently (concurrent Self-Play).
pub struct SelfPlayTrainer<E: TwoPlayerEnv> {
    /// Player 0 and player 1.
    pub learners: [PpoLearner; 2],
    /// The environments.
    pub envs: VecTwoPlayerEnv<E>,
    pub(crate) training: [bool; 2],
    pub(crate) windows: [EpisodeWindow; 2],
    env_actions: [Vec<f32>; 2],
}

impl<E: TwoPlayerEnv> SelfPlayTrainer<E> {
    /// Two fresh learners (player p on RNG stream p, so equal seeds still give independent
    /// agents); env `i` is reset with seed `configs[0].seed + i`. Both configs need the same
    /// `n_steps` (the rollout is shared).
    pub fn new(configs: [PpoConfig; 2], envs: Vec<E>) -> Result<Self> {
        if configs[0].n_steps != configs[1].n_steps {
            return Err(RlError::Config {
                field: "n_steps",
                reason: format!(
                    "both players share one rollout, so n_steps must be equal (got {} and {})",
                    configs[0].n_steps, configs[1].n_steps
                ),
            });
        }
        for c in &configs {
            c.validate(envs.len())?;
        }
        let envs = VecTwoPlayerEnv::new(envs, configs[0].seed)?;
        let n = envs.num_envs();
        let [c0, c1] = configs;
        let learners = [
            PpoLearner::with_stream(
                c0,
                envs.observation_space(0).clone(),
                envs.action_space(0).clone(),
                n,
                0,
            )?,
            PpoLearner::with_stream(
                c1,
                envs.observation_space(1).clone(),
                envs.action_space(1).clone(),
                n,
                1,
            )?,
        ];
        let env_actions = [
            vec![0.0; n * envs.action_space(0).dim()],
            vec![0.0; n * envs.action_space(1).dim()],
        ];
        Ok(Self {
            learners,
            envs,
            training: [true; 2],
            windows: Default::default(),
            env_actions,
        })
    }

    /// Freeze (`false`) or unfreeze a player. A frozen player acts with its deterministic mean
    /// action and is not updated (a recurrent one on its per-env rollout states, still reset
    /// at each env's episode starts: [`PpoLearner::act_deterministic`]).
    pub fn set_training(&mut self, player: usize, training: bool) {
        self.training[player] = training;
    }

    /// Collect one shared rollout and update every training player; returns the log.
    pub fn train_one_update(&mut self) -> Result<SelfPlayLog> {
        let start = Instant::now();
        let n_steps = self.learners[0].config().n_steps;
        let n = self.envs.num_envs();
        let mut episodes = 0;
        for _ in 0..n_steps {
            // Both players act on the same state (each from its own observation).
            for p in 0..2 {
                let obs = self.envs.observations(p);
                if self.training[p] {
                    self.learners[p].act(obs, &mut self.env_actions[p]);
                } else if self.learners[p].is_recurrent() {
                    self.learners[p].act_deterministic(obs, &mut self.env_actions[p]);
                } else {
                    let (od, ad) = (
                        self.envs.observation_space(p).dim(),
                        self.envs.action_space(p).dim(),
                    );
                    for e in 0..n {
                        self.learners[p].predict(
                            &obs[e * od..(e + 1) * od],
                            &mut self.env_actions[p][e * ad..(e + 1) * ad],
                        );
                    }
                }
            }
            self.envs
                .step([&self.env_actions[0], &self.env_actions[1]])?;
            // Each training player records its own reward (and bootstraps its own value).
            for p in 0..2 {
                if self.training[p] {
                    self.learners[p].record(
                        self.envs.rewards(p),
                        self.envs.terminated(),
                        self.envs.truncated(),
                        self.envs.final_observations(p),
                    );
                } else if self.learners[p].is_recurrent() {
                    self.learners[p]
                        .observe_episode_ends(self.envs.terminated(), self.envs.truncated());
                }
            }
            for ep in self.envs.drain_episodes() {
                for (window, r) in self.windows.iter_mut().zip(ep.episode_return) {
                    window.push(r, ep.length as f64);
                }
                episodes += 1;
            }
        }
        // GAE and the update, independently per player.
        let mut stats = [None, None];
        for (p, (learner, s)) in self.learners.iter_mut().zip(stats.iter_mut()).enumerate() {
            if self.training[p] {
                learner.finish_rollout(self.envs.observations(p));
                *s = Some(learner.update()?);
            }
        }
        let secs = start.elapsed().as_secs_f64();
        Ok(SelfPlayLog {
            stats,
            mean_episode_return: [self.windows[0].means().0, self.windows[1].means().0],
            episodes_in_rollout: episodes,
            steps_per_s: (n_steps * n) as f64 / secs.max(1e-12),
        })
    }

    /// Run `updates` rollouts + updates, calling `on_update` after each.
    pub fn train(
        &mut self,
        updates: usize,
        mut on_update: impl FnMut(&SelfPlayLog),
    ) -> Result<Vec<SelfPlayLog>> {
        let mut logs = Vec::with_capacity(updates);
        for _ in 0..updates {
            let log = self.train_one_update()?;
            on_update(&log);
            logs.push(log);
        }
        Ok(logs)
    }

    /// Whether `player` is being trained (see [`SelfPlayTrainer::set_training`]).
    pub fn is_training(&self, player: usize) -> bool {
        self.training[player]
    }

    /// Save both learners (weights, Adam, RNG, counters; `player0.` / `player1.` prefixes), the
    /// frozen/training flags and, if the environments support [`TwoPlayerEnv::save_state`], their
    /// state, at stem `path`, between updates. Load one player for inference with
    /// [`crate::FrozenPolicy::load_player`], warm-start with [`PpoLearner::load_weights`], or
    /// continue exactly with [`SelfPlayTrainer::resume`].
    pub fn save_checkpoint(&self, path: impl AsRef<Path>) -> Result<()> {
        let extra = self_play_tensors(self);
        write_checkpoint(
            path.as_ref(),
            "self_play_trainer",
            &[
                (&self.learners[0], "player0."),
                (&self.learners[1], "player1."),
            ],
            Some(extra),
        )
    }

    /// Continue from a [`SelfPlayTrainer::save_checkpoint`] with fresh environment objects of the
    /// same kind (restored from the file when their state was saved). Errors if spaces or the
    /// number of environments differ.
    pub fn resume(path: impl AsRef<Path>, envs: Vec<E>) -> Result<Self> {
        resume_self_play(path.as_ref(), envs)
    }

    pub(crate) fn from_parts(learners: [PpoLearner; 2], envs: VecTwoPlayerEnv<E>) -> Self {
        let n = envs.num_envs();
        let env_actions = [
            vec![0.0; n * envs.action_space(0).dim()],
            vec![0.0; n * envs.action_space(1).dim()],
        ];
        Self {
            learners,
            envs,
            training: [true; 2],
            windows: Default::default(),
            env_actions,
        }
    }
}

/// Tensors and metadata of a Self-Play trainer besides its two learners.
pub(crate) fn self_play_tensors<E: TwoPlayerEnv>(
    t: &SelfPlayTrainer<E>,
) -> (TrainerMeta, TensorSet) {
    let mut set = TensorSet::default();
    for p in 0..2 {
        set.insert(
            format!("trainer.window_returns.{p}"),
            f64_tensor(t.windows[p].returns.iter().copied().collect()),
        );
        set.insert(
            format!("trainer.window_lengths.{p}"),
            f64_tensor(t.windows[p].lengths.iter().copied().collect()),
        );
    }
    let snap = t.envs.snapshot();
    let n = t.envs.num_envs();
    let meta = TrainerMeta {
        env_states_saved: snap.is_some(),
        vec_env_steps: t.envs.steps(),
        n_envs: n,
        training: t.training.to_vec(),
    };
    if let Some(s) = snap {
        for p in 0..2 {
            let od = t.envs.observation_space(p).dim();
            set.insert(
                format!("vec_env.obs.{p}"),
                f32_tensor(vec![n, od], s.obs[p].iter().copied()),
            );
            set.insert(
                format!("vec_env.ep_returns.{p}"),
                f64_tensor(s.ep_returns[p].clone()),
            );
        }
        insert_env_states(&mut set, s.env_states, &s.ep_lens);
    }
    (meta, set)
}

pub(crate) fn resume_self_play<E: TwoPlayerEnv>(
    path: &Path,
    envs: Vec<E>,
) -> Result<SelfPlayTrainer<E>> {
    let ck = Checkpoint::read(path)?;
    if ck.meta.kind != "self_play_trainer" {
        return Err(mismatch(path, "kind", "self_play_trainer", &ck.meta.kind));
    }
    let mut learners = [ck.learner(0)?, ck.learner(1)?];
    let t = ck
        .meta
        .trainer
        .clone()
        .ok_or_else(|| corrupt(path, "self-play checkpoint without trainer state"))?;
    let n = envs.len();
    if t.n_envs != n {
        return Err(mismatch(path, "number of environments", n, t.n_envs));
    }
    if let Some(e) = envs.first() {
        for p in 0..2 {
            check_spaces(
                path,
                ck.learner_meta(p)?,
                &e.observation_space(p),
                &e.action_space(p),
            )?;
        }
    }
    let st = ck.tensors();
    let mut windows: [EpisodeWindow; 2] = Default::default();
    for (p, w) in windows.iter_mut().enumerate() {
        let name = format!("trainer.window_returns.{p}");
        let len = ck.len_of(&st, &name)?;
        w.returns = ck.get_f64(&st, &name, &[len])?.into();
        w.lengths = ck
            .get_f64(&st, &format!("trainer.window_lengths.{p}"), &[len])?
            .into();
    }
    let mut venv = VecTwoPlayerEnv::new(envs, learners[0].config.seed)?;
    if t.env_states_saved {
        let mut env_states = Vec::with_capacity(n);
        for i in 0..n {
            let name = format!("vec_env.env.{i}.state");
            let len = ck.len_of(&st, &name)?;
            env_states.push(ck.get(&st, &name, Dtype::U8, &[len])?);
        }
        let obs = [0, 1].map(|p| {
            ck.get_f32(
                &st,
                &format!("vec_env.obs.{p}"),
                &[n, venv.observation_space(p).dim()],
            )
        });
        let rets = [0, 1].map(|p| ck.get_f64(&st, &format!("vec_env.ep_returns.{p}"), &[n]));
        let [o0, o1] = obs;
        let [r0, r1] = rets;
        let snap = VecSnapshot {
            env_states,
            obs: [o0?, o1?],
            ep_returns: [r0?, r1?],
            ep_lens: ck
                .get_f64(&st, "vec_env.ep_lens", &[n])?
                .into_iter()
                .map(|x| x as u64)
                .collect(),
            steps: t.vec_env_steps,
        };
        venv.restore(&snap).map_err(|e| corrupt(path, e))?;
    } else {
        for l in learners.iter_mut() {
            l.last_episode_starts.iter_mut().for_each(|s| *s = true);
        }
    }
    let mut trainer = SelfPlayTrainer::from_parts(learners, venv);
    for p in 0..2 {
        trainer.training[p] = t.training.get(p).copied().unwrap_or(true);
    }
    trainer.windows = windows;
    Ok(trainer)
}
