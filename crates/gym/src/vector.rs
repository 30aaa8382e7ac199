//! The one vectorised runner: N copies of a [`Game`] stepped together (in parallel on rayon's
//! current pool), with same-step autoreset, exactly like Gymnasium/SB3 vector environments.
//!
//! A runner steps its copies in parallel only while fewer runners are alive than the pool has
//! threads. Learners that train side by side (`paper`'s four methods, its best responses)
//! already keep every core busy, each on its own thread, and a fork-join per step among them
//! costs more than it gains: on 2 cores, twelve best responses at once took 1.42× the wall
//! time and 1.27× the CPU time when every runner forked, `paper --quick` 1.20× the wall time
//! (with 28 at once the forks cost little: docs/performance.md#learners-side-by-side).
//! Each copy's arithmetic is the same on any thread, so results do not depend on it.
//!
//! After [`VecGame::step`], [`VecGame::observations`] holds each copy's next observation (the
//! first of a new episode where one ended) and [`VecGame::final_observations`] the last
//! observation of an episode that just ended, for truncation bootstrapping. Non-finite
//! observations and rewards are refused, naming the step and the copy, before a learner sees
//! them. Rewards are stored as f32, the learner's precision.
//!
//! Copies that wait on an outside player ([`crate::Env::batch_player`], a Python controller)
//! are stepped in three phases instead: every copy begins its step (in parallel as above),
//! the player is called once with the observations of the copies that wait on it, stacked in
//! copy order, and every copy finishes its step with its row of the reply (in parallel). The
//! results are those of each copy calling the player alone.

use crate::contract::{BatchPlayer, Game, GameStep};
use crate::error::GymError;
use crate::space::BoxSpace;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Runners alive in this process (see the module documentation).
static ALIVE: AtomicUsize = AtomicUsize::new(0);

/// A runner's place in [`ALIVE`], given back when the runner is dropped.
struct Alive;

impl Alive {
    fn enter() -> Self {
        ALIVE.fetch_add(1, Ordering::Relaxed);
        Alive
    }
}

impl Drop for Alive {
    fn drop(&mut self) {
        ALIVE.fetch_sub(1, Ordering::Relaxed);
    }
}

/// Whether a runner of `n` copies that may fork should fork now: more than one copy, and fewer
/// runners alive than the current pool's threads.
fn forks(parallel: bool, n: usize) -> bool {
    parallel && n > 1 && ALIVE.load(Ordering::Relaxed) < rayon::current_num_threads()
}

/// The single-agent runner (PPO, the frozen-opponent views, Python).
pub type VecEnv<E> = VecGame<E, 1>;
/// The two-player runner (Self-Play).
pub type VecTwoPlayerEnv<E> = VecGame<E, 2>;

type BoxedError = Box<dyn std::error::Error + Send + Sync>;

/// One finished episode: which copy, each player's undiscounted return and its length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeRecord<const P: usize = 1> {
    /// Copy index in the vector.
    pub env: usize,
    /// Sum of each player's raw rewards (without the bootstrapping term PPO adds at truncation).
    pub episode_return: [f64; P],
    /// Number of steps.
    pub length: u64,
}

/// The resumable state of a [`VecGame`]: per copy its [`Game::save_state`], the current
/// observations and the episode accumulators.
#[derive(Clone, Debug, PartialEq)]
pub struct VecSnapshot<const P: usize> {
    /// Each copy's saved state.
    pub env_states: Vec<Vec<u8>>,
    /// Each player's current observations, `[n_envs, obs_dim]`.
    pub obs: [Vec<f32>; P],
    /// Each player's running episode return per copy.
    pub ep_returns: [Vec<f64>; P],
    /// Running episode length per copy.
    pub ep_lens: Vec<u64>,
    /// Vectorised steps taken.
    pub steps: u64,
}

struct Slot<E, const P: usize> {
    env: E,
    obs: [Vec<f32>; P],
    final_obs: [Vec<f32>; P],
    rewards: [f32; P],
    terminated: bool,
    truncated: bool,
    ep_return: [f64; P],
    ep_len: u64,
    finished: Option<EpisodeRecord<P>>,
    error: Option<BoxedError>,
}

impl<E: Game<P>, const P: usize> Slot<E, P> {
    fn done(&self) -> bool {
        self.terminated || self.truncated
    }

    /// Start a new episode of the copy: its reset and fresh episode accumulators.
    fn start_episode(&mut self, seed: Option<u64>) {
        let obs = self.obs.each_mut().map(|o| o.as_mut_slice());
        self.error = self.env.reset_into(seed, obs).err().map(Into::into);
        self.ep_return = [0.0; P];
        self.ep_len = 0;
    }

    /// A reset from outside a step: no step has ended an episode.
    fn reset(&mut self, seed: Option<u64>) {
        self.start_episode(seed);
        self.finished = None;
        (self.terminated, self.truncated) = (false, false);
    }

    /// Step with `actions`, look at the environment with `inspect` (before any autoreset),
    /// reset it if the episode ended.
    fn step<T>(
        &mut self,
        index: usize,
        actions: [&[f32]; P],
        inspect: &impl Fn(&E) -> T,
    ) -> Option<T> {
        self.finished = None;
        let obs = self.obs.each_mut().map(|o| o.as_mut_slice());
        let s = self.env.step_into(actions, obs);
        self.stepped(index, s, inspect)
    }

    /// The first phase of a split step with `actions`: whether the copy waits on the outside
    /// player (its observation then in `query`); `None` if the step was refused.
    fn begin(&mut self, actions: [&[f32]; P], query: &mut [f32]) -> Option<bool> {
        self.finished = None;
        match self.env.step_begin(actions, query) {
            Ok(waits) => Some(waits),
            Err(e) => {
                self.error = Some(e.into());
                None
            }
        }
    }

    /// The last phase of a split step: finish it with the outside player's `reply` (where the
    /// copy waited), then as [`Slot::step`].
    fn finish<T>(
        &mut self,
        index: usize,
        actions: [&[f32]; P],
        reply: Option<&[f32]>,
        inspect: &impl Fn(&E) -> T,
    ) -> Option<T> {
        let obs = self.obs.each_mut().map(|o| o.as_mut_slice());
        let s = self.env.step_finish(actions, reply, obs);
        self.stepped(index, s, inspect)
    }

    /// Book the step's outcome `s`: rewards, episode accumulators, `inspect`, autoreset.
    fn stepped<T>(
        &mut self,
        index: usize,
        s: Result<GameStep<P>, E::Error>,
        inspect: &impl Fn(&E) -> T,
    ) -> Option<T> {
        let s = match s {
            Ok(s) => s,
            Err(e) => {
                self.error = Some(e.into());
                return None;
            }
        };
        let seen = inspect(&self.env);
        self.rewards = s.rewards.map(|r| r as f32);
        for (ret, &r) in self.ep_return.iter_mut().zip(&self.rewards) {
            *ret += r as f64;
        }
        self.ep_len += 1;
        (self.terminated, self.truncated) = (s.terminated, s.truncated);
        if self.done() {
            for (f, o) in self.final_obs.iter_mut().zip(&self.obs) {
                f.copy_from_slice(o);
            }
            self.finished = Some(EpisodeRecord {
                env: index,
                episode_return: self.ep_return,
                length: self.ep_len,
            });
            // The flags stay those of the step that ended the episode.
            self.start_episode(None);
        }
        Some(seen)
    }
}

/// Check a vector for NaN/inf: the first offending (index, value).
fn first_non_finite(xs: &[f32]) -> Option<(usize, f32)> {
    xs.iter()
        .enumerate()
        .find(|(_, v)| !v.is_finite())
        .map(|(i, &v)| (i, v))
}

/// N copies of a `P`-player game stepped together with autoreset; [`VecEnv`] and
/// [`VecTwoPlayerEnv`] are its two forms.
pub struct VecGame<E, const P: usize> {
    slots: Vec<Slot<E, P>>,
    obs_space: [BoxSpace; P],
    action_space: [BoxSpace; P],
    obs: [Vec<f32>; P],
    final_obs: [Vec<f32>; P],
    rewards: [Vec<f32>; P],
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    steps: u64,
    parallel: bool,
    episodes: Vec<EpisodeRecord<P>>,
    batch: Option<Batch>,
    _alive: Alive,
}

/// Where a copy stands after the first phase of a split step.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Begun {
    /// Its step was refused (the error is in its slot).
    Refused,
    /// It does not wait on the outside player in this step.
    Alone,
    /// It waits on the outside player, its observation in its query row.
    Waits,
}

/// The outside player the copies wait on and its buffers: each copy's observation for it
/// (`[n_envs, obs_dim]`), then those of the copies waiting in a step, stacked, and its reply.
struct Batch {
    player: BatchPlayer,
    queries: Vec<f32>,
    obs: Vec<f32>,
    actions: Vec<f32>,
}

impl<E: Game<P>, const P: usize> VecGame<E, P> {
    /// Wrap `envs` (at least one, all with the same spaces) and reset copy `i` with seed
    /// `seed + i`. Fails if the spaces differ, a reset fails or an observation is non-finite.
    pub fn new(envs: Vec<E>, seed: u64) -> Result<Self, GymError> {
        let n = envs.len();
        let mut v = Self::unstarted(envs)?;
        let seeds: Vec<_> = (0..n).map(|i| Some(seed.wrapping_add(i as u64))).collect();
        v.reset_each(&seeds)?;
        Ok(v)
    }

    /// Wrap `envs` without resetting them: the first [`VecGame::reset_each`] starts them.
    pub fn unstarted(envs: Vec<E>) -> Result<Self, GymError> {
        if envs.is_empty() {
            return Err(GymError::Space(
                "a vector needs at least one environment".into(),
            ));
        }
        let obs_space: [BoxSpace; P] = std::array::from_fn(|p| envs[0].observation_space(p));
        let action_space: [BoxSpace; P] = std::array::from_fn(|p| envs[0].action_space(p));
        for (i, e) in envs.iter().enumerate() {
            for p in 0..P {
                if e.observation_space(p) != obs_space[p] || e.action_space(p) != action_space[p] {
                    return Err(GymError::Space(format!(
                        "env {i} has different spaces from env 0 (player {p})"
                    )));
                }
            }
        }
        let player = envs[0].batch_player();
        for (i, e) in envs.iter().enumerate().skip(1) {
            let same = match (&player, e.batch_player()) {
                (None, None) => true,
                (Some(a), Some(b)) => a.same_as(&b),
                _ => false,
            };
            if !same {
                return Err(GymError::Space(format!(
                    "env {i} does not wait on the outside player env 0 waits on"
                )));
            }
        }
        if let Some(p) = player
            .as_ref()
            .filter(|p| p.obs_dim == 0 || p.action_dim == 0)
        {
            return Err(GymError::Space(format!(
                "the outside player the copies wait on reads {} and writes {} entries; it needs both",
                p.obs_dim, p.action_dim
            )));
        }
        let n = envs.len();
        let batch = player.map(|player| Batch {
            queries: vec![0.0; n * player.obs_dim],
            obs: Vec::with_capacity(n * player.obs_dim),
            actions: Vec::with_capacity(n * player.action_dim),
            player,
        });
        let od: [usize; P] = std::array::from_fn(|p| obs_space[p].dim());
        let slots = envs
            .into_iter()
            .map(|env| Slot {
                env,
                obs: od.map(|d| vec![0.0; d]),
                final_obs: od.map(|d| vec![0.0; d]),
                rewards: [0.0; P],
                terminated: false,
                truncated: false,
                ep_return: [0.0; P],
                ep_len: 0,
                finished: None,
                error: None,
            })
            .collect();
        Ok(Self {
            slots,
            obs_space,
            action_space,
            obs: od.map(|d| vec![0.0; n * d]),
            final_obs: od.map(|d| vec![0.0; n * d]),
            rewards: [(); P].map(|_| vec![0.0; n]),
            terminated: vec![false; n],
            truncated: vec![false; n],
            steps: 0,
            parallel: true,
            episodes: Vec::new(),
            batch,
            _alive: Alive::enter(),
        })
    }

    /// Step the copies one after another on the calling thread instead of with rayon (faster
    /// for environments that cost less than a few µs per step; same results).
    pub fn sequential(mut self) -> Self {
        self.parallel = false;
        self
    }

    /// Reset copy k with `seeds[k]` (`None`: its random streams continue), in parallel where
    /// the runner forks.
    ///
    /// # Panics
    /// If `seeds` does not have one entry per copy.
    pub fn reset_each(&mut self, seeds: &[Option<u64>]) -> Result<(), GymError> {
        assert_eq!(seeds.len(), self.slots.len(), "one seed per copy");
        if forks(self.parallel, self.slots.len()) {
            self.slots
                .par_iter_mut()
                .zip(seeds)
                .for_each(|(s, &seed)| s.reset(seed));
        } else {
            self.slots
                .iter_mut()
                .zip(seeds)
                .for_each(|(s, &seed)| s.reset(seed));
        }
        self.gather()
    }

    /// Step every copy with each player's actions (`actions[p]` is `[n_envs, action_dim_p]`,
    /// as the learner drew them: each environment clips them to its box); copies that wait on
    /// an outside player are stepped in three phases (module docs). Errors (naming step and
    /// copy) on a refused step or a non-finite observation or reward; the offending data is not
    /// passed on.
    pub fn step(&mut self, actions: [&[f32]; P]) -> Result<(), GymError> {
        self.run(actions, &|_: &E| ()).map(|_| ())
    }

    /// [`VecGame::step`], also returning `inspect` of each copy right after its step (before
    /// an autoreset), e.g. the step information a binding reports.
    pub fn step_inspect<T: Send>(
        &mut self,
        actions: [&[f32]; P],
        inspect: impl Fn(&E) -> T + Sync,
    ) -> Result<Vec<T>, GymError> {
        self.run(actions, &inspect)
    }

    fn run<T: Send>(
        &mut self,
        actions: [&[f32]; P],
        inspect: &(impl Fn(&E) -> T + Sync),
    ) -> Result<Vec<T>, GymError> {
        let n = self.slots.len();
        let ad: [usize; P] = std::array::from_fn(|p| self.action_space[p].dim());
        for p in 0..P {
            assert_eq!(
                actions[p].len(),
                ad[p] * n,
                "VecGame::step: player {p}'s actions are not [n_envs, action_dim]"
            );
        }
        let row = |i: usize| -> [&[f32]; P] {
            std::array::from_fn(|p| &actions[p][i * ad[p]..(i + 1) * ad[p]])
        };
        if self.batch.is_some() {
            return self.run_split(row, inspect);
        }
        let seen: Vec<Option<T>> = if forks(self.parallel, n) {
            self.slots
                .par_iter_mut()
                .enumerate()
                .map(|(i, s)| s.step(i, row(i), inspect))
                .collect()
        } else {
            self.slots
                .iter_mut()
                .enumerate()
                .map(|(i, s)| s.step(i, row(i), inspect))
                .collect()
        };
        self.gather()?;
        self.steps += 1;
        Ok(seen.into_iter().flatten().collect())
    }

    /// [`VecGame::run`] for copies that wait on an outside player (module docs): every copy
    /// begins its step with its actions `row(i)`, the player acts once for the copies that
    /// wait (stacked in copy order; no call if none does), every copy that began finishes.
    fn run_split<'a, T: Send>(
        &mut self,
        row: impl Fn(usize) -> [&'a [f32]; P] + Sync,
        inspect: &(impl Fn(&E) -> T + Sync),
    ) -> Result<Vec<T>, GymError> {
        let fork = forks(self.parallel, self.slots.len());
        let Self { slots, batch, .. } = self;
        let b = batch
            .as_mut()
            .expect("run_split: copies that wait on a player");
        let (od, k) = (b.player.obs_dim, b.player.action_dim);
        let begin = |i: usize, s: &mut Slot<E, P>, query: &mut [f32]| match s.begin(row(i), query) {
            None => Begun::Refused,
            Some(false) => Begun::Alone,
            Some(true) => Begun::Waits,
        };
        let begun: Vec<Begun> = if fork {
            slots
                .par_iter_mut()
                .zip(b.queries.par_chunks_mut(od))
                .enumerate()
                .map(|(i, (s, q))| begin(i, s, q))
                .collect()
        } else {
            slots
                .iter_mut()
                .zip(b.queries.chunks_mut(od))
                .enumerate()
                .map(|(i, (s, q))| begin(i, s, q))
                .collect()
        };
        b.obs.clear();
        for (q, _) in b
            .queries
            .chunks(od)
            .zip(&begun)
            .filter(|(_, &w)| w == Begun::Waits)
        {
            b.obs.extend_from_slice(q);
        }
        let m = b.obs.len() / od;
        b.actions.clear();
        b.actions.resize(m * k, 0.0);
        if m > 0 {
            b.player.actor.act_batch(m, &b.obs, &mut b.actions);
        }
        // Each waiting copy's row of the reply, in copy order.
        let mut rows = b.actions.chunks(k);
        let replies: Vec<Option<&[f32]>> = begun
            .iter()
            .map(|&w| if w == Begun::Waits { rows.next() } else { None })
            .collect();
        let finish = |i: usize, s: &mut Slot<E, P>, w: Begun, reply: Option<&[f32]>| {
            if w == Begun::Refused {
                return None;
            }
            s.finish(i, row(i), reply, inspect)
        };
        let seen: Vec<Option<T>> = if fork {
            slots
                .par_iter_mut()
                .zip(begun.par_iter().zip(&replies))
                .enumerate()
                .map(|(i, (s, (&w, &r)))| finish(i, s, w, r))
                .collect()
        } else {
            slots
                .iter_mut()
                .zip(begun.iter().zip(&replies))
                .enumerate()
                .map(|(i, (s, (&w, &r)))| finish(i, s, w, r))
                .collect()
        };
        self.gather()?;
        self.steps += 1;
        Ok(seen.into_iter().flatten().collect())
    }

    /// Copy the copies' results into the contiguous arrays, checking everything is finite.
    fn gather(&mut self) -> Result<(), GymError> {
        for (i, s) in self.slots.iter_mut().enumerate() {
            if let Some(source) = s.error.take() {
                return Err(GymError::Env {
                    step: self.steps,
                    env: i,
                    source,
                });
            }
        }
        let step = self.steps;
        for (i, s) in self.slots.iter().enumerate() {
            for p in 0..P {
                let value = s.rewards[p];
                if !value.is_finite() {
                    return Err(GymError::NonFiniteReward {
                        step,
                        env: i,
                        value,
                    });
                }
                let finals = s.done().then_some(&s.final_obs[p][..]);
                for o in finals.into_iter().chain([&s.obs[p][..]]) {
                    if let Some((index, value)) = first_non_finite(o) {
                        return Err(GymError::NonFiniteObservation {
                            step,
                            env: i,
                            index,
                            value,
                        });
                    }
                }
                let od = self.obs_space[p].dim();
                self.obs[p][i * od..(i + 1) * od].copy_from_slice(&s.obs[p]);
                if let Some(f) = finals {
                    self.final_obs[p][i * od..(i + 1) * od].copy_from_slice(f);
                }
                self.rewards[p][i] = value;
            }
            self.terminated[i] = s.terminated;
            self.truncated[i] = s.truncated;
        }
        self.episodes
            .extend(self.slots.iter().filter_map(|s| s.finished));
        Ok(())
    }

    /// Number of copies.
    pub fn num_envs(&self) -> usize {
        self.slots.len()
    }
    /// Observation space of `player`.
    pub fn observation_space(&self, player: usize) -> &BoxSpace {
        &self.obs_space[player]
    }
    /// Action space of `player`.
    pub fn action_space(&self, player: usize) -> &BoxSpace {
        &self.action_space[player]
    }
    /// Current observations of `player`, `[n_envs, obs_dim]` row-major (after autoreset).
    pub fn observations(&self, player: usize) -> &[f32] {
        &self.obs[player]
    }
    /// Final observations of `player`, `[n_envs, obs_dim]`: row i is meaningful only where copy
    /// i's last step ended an episode (then it is [`VecGame::final_observation`]).
    pub fn final_observations(&self, player: usize) -> &[f32] {
        &self.final_obs[player]
    }
    /// The last observation of `player` in the episode copy `i` just finished, if its last step
    /// ended one.
    pub fn final_observation(&self, player: usize, i: usize) -> Option<&[f32]> {
        let s = &self.slots[i];
        s.done().then_some(&s.final_obs[player][..])
    }
    /// Rewards of `player` at the last step.
    pub fn rewards(&self, player: usize) -> &[f32] {
        &self.rewards[player]
    }
    /// `terminated` flags of the last step.
    pub fn terminated(&self) -> &[bool] {
        &self.terminated
    }
    /// `truncated` flags of the last step.
    pub fn truncated(&self) -> &[bool] {
        &self.truncated
    }
    /// Vectorised steps taken since construction (or restored from a snapshot).
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Take the episodes finished since the last call, in (step, copy index) order.
    pub fn drain_episodes(&mut self) -> Vec<EpisodeRecord<P>> {
        std::mem::take(&mut self.episodes)
    }
    /// The copies themselves.
    pub fn envs(&self) -> impl Iterator<Item = &E> {
        self.slots.iter().map(|s| &s.env)
    }

    /// The vector's state for a checkpoint; `None` if some copy cannot save its state.
    pub fn snapshot(&self) -> Option<VecSnapshot<P>> {
        let mut env_states = Vec::with_capacity(self.slots.len());
        for s in &self.slots {
            env_states.push(s.env.save_state()?);
        }
        Some(VecSnapshot {
            env_states,
            obs: self.obs.clone(),
            ep_returns: std::array::from_fn(|p| {
                self.slots.iter().map(|s| s.ep_return[p]).collect()
            }),
            ep_lens: self.slots.iter().map(|s| s.ep_len).collect(),
            steps: self.steps,
        })
    }

    /// Restore a [`VecGame::snapshot`].
    pub fn restore(&mut self, snap: &VecSnapshot<P>) -> Result<(), String> {
        let n = self.slots.len();
        if snap.env_states.len() != n
            || snap.ep_lens.len() != n
            || (0..P)
                .any(|p| snap.obs[p].len() != self.obs[p].len() || snap.ep_returns[p].len() != n)
        {
            return Err(format!(
                "snapshot is for {} envs, this vector has {n}",
                snap.env_states.len()
            ));
        }
        for (i, s) in self.slots.iter_mut().enumerate() {
            s.env
                .load_state(&snap.env_states[i])
                .map_err(|e| format!("env {i}: {e}"))?;
            for p in 0..P {
                let od = self.obs_space[p].dim();
                s.obs[p].copy_from_slice(&snap.obs[p][i * od..(i + 1) * od]);
                s.ep_return[p] = snap.ep_returns[p][i];
            }
            s.ep_len = snap.ep_lens[i];
            s.finished = None;
            s.rewards = [0.0; P];
            (s.terminated, s.truncated) = (false, false);
        }
        self.obs = snap.obs.clone();
        self.steps = snap.steps;
        self.episodes.clear();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contract::{Env, Step, TwoPlayerEnv, TwoPlayerStep};

    /// A runner forks only with more than one copy and while fewer runners are alive than the
    /// pool has threads (other tests' runners may be alive too, far fewer than 64).
    #[test]
    fn a_runner_forks_only_while_fewer_runners_are_alive_than_threads() {
        let _me = Alive::enter(); // the runner that asks
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        one.install(|| assert!(!forks(true, 6)));
        let wide = rayon::ThreadPoolBuilder::new()
            .num_threads(64)
            .build()
            .unwrap();
        wide.install(|| {
            assert!(forks(true, 6));
            assert!(!forks(true, 1) && !forks(false, 6));
            let held: Vec<Alive> = (0..63).map(|_| Alive::enter()).collect();
            assert!(!forks(true, 6));
            drop(held);
        });
    }

    /// Counts its steps; episodes last `len` steps; reward = the action (NaN passes through).
    struct Counter {
        t: u32,
        len: u32,
        start: f32,
    }

    impl Env for Counter {
        type Error = std::convert::Infallible;
        fn observation_space(&self) -> BoxSpace {
            BoxSpace::uniform(1, 0.0, 100.0)
        }
        fn action_space(&self) -> BoxSpace {
            BoxSpace::uniform(1, -1.0, 1.0)
        }
        fn reset_into(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<(), Self::Error> {
            if let Some(s) = seed {
                self.start = s as f32;
            }
            self.t = 0;
            obs[0] = self.start;
            Ok(())
        }
        fn step_into(&mut self, action: &[f32], obs: &mut [f32]) -> Result<Step, Self::Error> {
            self.t += 1;
            obs[0] = self.start + self.t as f32;
            Ok(Step {
                reward: action[0] as f64,
                terminated: false,
                truncated: self.t == self.len,
            })
        }
    }

    /// Two players whose rewards are the difference of their actions, zero-sum.
    struct Duel;

    impl TwoPlayerEnv for Duel {
        type Error = std::convert::Infallible;
        fn observation_space(&self, player: usize) -> BoxSpace {
            BoxSpace::uniform(player + 1, 0.0, 1.0)
        }
        fn action_space(&self, _player: usize) -> BoxSpace {
            BoxSpace::uniform(1, -1.0, 1.0)
        }
        fn reset_into(
            &mut self,
            _seed: Option<u64>,
            obs: [&mut [f32]; 2],
        ) -> Result<(), Self::Error> {
            obs.into_iter().for_each(|o| o.fill(0.5));
            Ok(())
        }
        fn step_into(
            &mut self,
            actions: [&[f32]; 2],
            obs: [&mut [f32]; 2],
        ) -> Result<TwoPlayerStep, Self::Error> {
            obs.into_iter().for_each(|o| o.fill(0.25));
            let r = (actions[0][0] - actions[1][0]) as f64;
            Ok(TwoPlayerStep {
                rewards: [r, -r],
                terminated: false,
                truncated: true,
            })
        }
    }

    /// Records each call's number of observations; acts 0.5 × each observation.
    #[derive(Default)]
    struct Recorder(std::sync::Mutex<Vec<usize>>);

    impl crate::contract::BatchActor for Recorder {
        fn act_batch(&self, n: usize, obs: &[f32], actions: &mut [f32]) {
            assert_eq!((obs.len(), actions.len()), (n, n));
            self.0.lock().unwrap().push(n);
            for (a, o) in actions.iter_mut().zip(obs) {
                *a = 0.5 * o;
            }
        }
    }

    /// Waits on an outside player except every third step (shifted by its start): reward = its
    /// action plus the player's; episodes of 4 steps; an action above 10 is refused. With
    /// `split`, it names the player and the runner calls it batched; without, it calls it
    /// alone for its own observation.
    struct Relay {
        t: u32,
        start: f32,
        actor: std::sync::Arc<Recorder>,
        split: bool,
    }

    impl Relay {
        fn copies(n: usize, split: bool) -> (Vec<Relay>, std::sync::Arc<Recorder>) {
            let actor = std::sync::Arc::new(Recorder::default());
            let relays = (0..n)
                .map(|_| Relay {
                    t: 0,
                    start: 0.0,
                    actor: actor.clone(),
                    split,
                })
                .collect();
            (relays, actor)
        }
    }

    impl Env for Relay {
        type Error = std::io::Error;
        fn observation_space(&self) -> BoxSpace {
            BoxSpace::uniform(1, 0.0, 100.0)
        }
        fn action_space(&self) -> BoxSpace {
            BoxSpace::uniform(1, -10.0, 10.0)
        }
        fn reset_into(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<(), Self::Error> {
            if let Some(s) = seed {
                self.start = s as f32;
            }
            self.t = 0;
            obs[0] = self.start;
            Ok(())
        }
        fn step_into(&mut self, action: &[f32], obs: &mut [f32]) -> Result<Step, Self::Error> {
            let mut query = [0.0];
            let reply = if Env::step_begin(self, action, &mut query)? {
                let mut a = [0.0];
                crate::contract::BatchActor::act_batch(&*self.actor, 1, &query, &mut a);
                Some(a)
            } else {
                None
            };
            self.finish(action, reply.as_ref().map(|a| &a[..]), obs)
        }
        fn batch_player(&self) -> Option<BatchPlayer> {
            self.split.then(|| BatchPlayer {
                actor: self.actor.clone(),
                obs_dim: 1,
                action_dim: 1,
            })
        }
        fn step_begin(&mut self, action: &[f32], query: &mut [f32]) -> Result<bool, Self::Error> {
            if action[0] > 10.0 {
                return Err(std::io::Error::other("an action above 10"));
            }
            self.t += 1;
            query[0] = self.start + self.t as f32;
            Ok((self.t + self.start as u32) % 3 != 0)
        }
        fn step_finish(
            &mut self,
            action: &[f32],
            reply: Option<&[f32]>,
            obs: &mut [f32],
        ) -> Result<Step, Self::Error> {
            self.finish(action, reply, obs)
        }
    }

    impl Relay {
        fn finish(
            &mut self,
            action: &[f32],
            reply: Option<&[f32]>,
            obs: &mut [f32],
        ) -> Result<Step, std::io::Error> {
            obs[0] = self.start + 10.0 * self.t as f32;
            Ok(Step {
                reward: (action[0] + reply.map_or(0.0, |r| r[0])) as f64,
                terminated: false,
                truncated: self.t == 4,
            })
        }
    }

    /// Per step: observations, rewards, truncation flags, final observations; the episodes.
    type RelayTrace = (
        Vec<(Vec<f32>, Vec<f32>, Vec<bool>, Vec<f32>)>,
        Vec<EpisodeRecord>,
    );

    fn relay_run(split: bool, sequential: bool) -> (RelayTrace, Vec<usize>) {
        let (relays, actor) = Relay::copies(3, split);
        let mut v = VecEnv::new(relays, 0).unwrap();
        if sequential {
            v = v.sequential();
        }
        let steps = (0..10)
            .map(|k| {
                let a = [k as f32 * 0.1, -0.2, 0.3];
                v.step([&a]).unwrap();
                (
                    v.observations(0).to_vec(),
                    v.rewards(0).to_vec(),
                    v.truncated().to_vec(),
                    v.final_observations(0).to_vec(),
                )
            })
            .collect();
        let calls = actor.0.lock().unwrap().clone();
        ((steps, v.drain_episodes()), calls)
    }

    /// Copies that wait on an outside player are stepped as if each called it alone, and it is
    /// called once per step with the observations of the copies that wait, never with none.
    #[test]
    fn an_outside_player_is_called_once_per_step_for_the_copies_that_wait() {
        let (alone, calls) = relay_run(false, true);
        assert_eq!(
            calls,
            vec![1; 20],
            "two of the three copies wait in each step"
        );
        for sequential in [true, false] {
            let (split, calls) = relay_run(true, sequential);
            assert_eq!(split, alone, "sequential: {sequential}");
            assert_eq!(calls, vec![2; 10]);
        }
        assert_eq!(alone.1.len(), 6);
        // All copies at a step where none waits: no call.
        let (relays, actor) = Relay::copies(2, true);
        let mut v = VecEnv::new(relays, 0).unwrap();
        v.reset_each(&[Some(3), Some(6)]).unwrap();
        v.step([&[0.0, 0.0]]).unwrap();
        v.step([&[0.0, 0.0]]).unwrap();
        v.step([&[0.0, 0.0]]).unwrap();
        assert_eq!(actor.0.lock().unwrap().clone(), vec![2, 2]);
    }

    #[test]
    fn a_split_step_refused_by_a_copy_names_it_and_copies_must_share_the_player() {
        let (relays, _) = Relay::copies(3, true);
        let mut v = VecEnv::new(relays, 0).unwrap();
        v.step([&[0.0, 0.0, 0.0]]).unwrap();
        let e = v.step([&[0.0, 11.0, 0.0]]).unwrap_err();
        assert!(
            matches!(
                e,
                GymError::Env {
                    step: 1,
                    env: 1,
                    ..
                }
            ),
            "{e}"
        );
        let (mut relays, _) = Relay::copies(2, true);
        relays.push(Relay::copies(1, true).0.pop().unwrap());
        let e = VecEnv::new(relays, 0).err().expect("refused");
        assert!(e.to_string().contains("env 2 does not wait on"), "{e}");
        let (mut relays, _) = Relay::copies(1, false);
        relays[0].split = true;
        let (alone, _) = Relay::copies(1, false);
        relays.extend(alone);
        assert!(VecEnv::new(relays, 0).is_err());
    }

    fn counters(n: usize) -> Vec<Counter> {
        (0..n)
            .map(|_| Counter {
                t: 0,
                len: 3,
                start: 0.0,
            })
            .collect()
    }

    #[test]
    fn autoreset_keeps_the_final_observation_and_records_the_episode() {
        let mut v = VecEnv::new(counters(2), 10).unwrap();
        assert_eq!(v.observations(0), &[10.0, 11.0]);
        for _ in 0..2 {
            v.step([&[0.5, -0.25]]).unwrap();
            assert!(v.final_observation(0, 0).is_none());
        }
        v.step([&[0.5, -0.25]]).unwrap();
        assert_eq!(v.truncated(), &[true, true]);
        assert_eq!(v.final_observations(0), &[13.0, 14.0]);
        assert_eq!(
            v.observations(0),
            &[10.0, 11.0],
            "reset at once, streams continue"
        );
        let eps = v.drain_episodes();
        assert_eq!(eps.len(), 2);
        assert_eq!(
            (eps[1].env, eps[1].episode_return, eps[1].length),
            (1, [-0.75], 3)
        );
        assert!(v.drain_episodes().is_empty());
    }

    #[test]
    fn sequential_and_parallel_agree() {
        let run = |seq: bool| {
            let mut v = VecEnv::new(counters(3), 0).unwrap();
            if seq {
                v = v.sequential();
            }
            let mut seen = Vec::new();
            for k in 0..7 {
                let a = [k as f32 * 0.1, -0.2, 0.3];
                let t = v.step_inspect([&a], |e| e.t).unwrap();
                seen.push((v.observations(0).to_vec(), v.rewards(0).to_vec(), t));
            }
            seen
        };
        assert_eq!(run(true), run(false));
    }

    #[test]
    fn two_players_each_get_their_own_arrays() {
        let mut v = VecTwoPlayerEnv::new(vec![Duel, Duel], 0).unwrap();
        assert_eq!(v.observations(1), &[0.5; 4]);
        v.step([&[0.5, 0.0], &[0.25, 1.0]]).unwrap();
        assert_eq!(v.rewards(0), &[0.25, -1.0]);
        assert_eq!(v.rewards(1), &[-0.25, 1.0]);
        assert_eq!(v.final_observations(1), &[0.25; 4]);
        let eps = v.drain_episodes();
        assert_eq!(eps[0].episode_return, [0.25, -0.25]);
    }

    #[test]
    fn a_non_finite_reward_is_refused_naming_the_copy() {
        let mut v = VecEnv::new(counters(2), 0).unwrap();
        let e = v.step([&[0.0, f32::NAN]]).unwrap_err();
        assert!(
            matches!(
                e,
                GymError::NonFiniteReward {
                    step: 0,
                    env: 1,
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn an_empty_vector_or_copies_with_other_spaces_are_refused() {
        assert!(matches!(
            VecEnv::<Counter>::new(Vec::new(), 0),
            Err(GymError::Space(_))
        ));
        // A copy whose observation is wider than the first copy's.
        struct Sized(usize);
        impl Env for Sized {
            type Error = std::convert::Infallible;
            fn observation_space(&self) -> BoxSpace {
                BoxSpace::uniform(self.0, 0.0, 1.0)
            }
            fn action_space(&self) -> BoxSpace {
                BoxSpace::uniform(1, -1.0, 1.0)
            }
            fn reset_into(&mut self, _: Option<u64>, o: &mut [f32]) -> Result<(), Self::Error> {
                o.fill(0.0);
                Ok(())
            }
            fn step_into(&mut self, _: &[f32], o: &mut [f32]) -> Result<Step, Self::Error> {
                o.fill(0.0);
                Ok(Step {
                    reward: 0.0,
                    terminated: false,
                    truncated: false,
                })
            }
        }
        let e = VecEnv::new(vec![Sized(2), Sized(3)], 0)
            .err()
            .expect("refused");
        assert!(e.to_string().contains("env 1 has different spaces"), "{e}");
    }
}
