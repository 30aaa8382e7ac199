//! N independent environments stepped in parallel (issue 4 item 5): each copy has its own seed
//! and random streams, so results do not depend on the number of threads; an episode that ends
//! is reset at once and its final observation handed back for bootstrapping (Gymnasium's
//! autoreset with `final_observation`, SB3's `terminal_observation`).

use crate::environment::{EnvError, Environment, StepInfo};
use crate::snapshot::EnvSnapshot;
use rayon::prelude::*;

/// One copy's result of a vector step.
#[derive(Debug, Clone, PartialEq)]
pub struct VecStep {
    /// The observation to act on next: after an episode end, the first of the new episode.
    pub obs: Vec<f32>,
    /// Reward of the step.
    pub reward: f64,
    /// The step ended the episode in a terminal state (never for the farm).
    pub terminated: bool,
    /// The step ended the episode at its time limit.
    pub truncated: bool,
    /// The last observation of the finished episode, when the step ended one.
    pub final_obs: Option<Vec<f32>>,
    /// Information of the step (of the finished episode when it ended one).
    pub info: StepInfo,
}

/// Step one environment, and reset it (continuing its random streams) when the step ended
/// its episode: the copy's part of a vector step with same-step autoreset.
pub fn step_with_reset<E: Environment + ?Sized>(
    e: &mut E,
    action: &[f32],
) -> Result<VecStep, EnvError> {
    let r = e.step(action)?;
    let (obs, final_obs) = if r.terminated || r.truncated {
        (e.reset(None)?.0, Some(r.obs))
    } else {
        (r.obs, None)
    };
    Ok(VecStep {
        obs,
        reward: r.reward,
        terminated: r.terminated,
        truncated: r.truncated,
        final_obs,
        info: r.info,
    })
}

/// N environments of the same kind, stepped in parallel with rayon.
pub struct VecEnv<E> {
    envs: Vec<E>,
}

impl<E: Environment> VecEnv<E> {
    /// The vector of `envs`.
    ///
    /// # Panics
    /// If `envs` is empty or the copies' observation or action lengths differ.
    pub fn new(envs: Vec<E>) -> Self {
        assert!(!envs.is_empty(), "a vector of at least one environment");
        let (o, a) = (envs[0].observation_len(), envs[0].action_len());
        assert!(
            envs.iter()
                .all(|e| e.observation_len() == o && e.action_len() == a),
            "every copy has the same spaces"
        );
        Self { envs }
    }

    /// Number of copies.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Always false.
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// Observation length of each copy.
    pub fn observation_len(&self) -> usize {
        self.envs[0].observation_len()
    }

    /// Action length of each copy.
    pub fn action_len(&self) -> usize {
        self.envs[0].action_len()
    }

    /// The copies.
    pub fn envs(&self) -> &[E] {
        &self.envs
    }

    /// Reset every copy; copy k is seeded with `seed + k` (its own streams), as Gymnasium's
    /// vector environments do.
    pub fn reset(&mut self, seed: u64) -> Result<Vec<Vec<f32>>, EnvError> {
        self.envs
            .par_iter_mut()
            .enumerate()
            .map(|(k, e)| e.reset(Some(seed.wrapping_add(k as u64))).map(|(o, _)| o))
            .collect()
    }

    /// Step every copy with its slice of `actions` (copy-major, `len · action_len` values);
    /// copies whose episode ends are reset (their stream continues) and report the final
    /// observation in [`VecStep::final_obs`].
    pub fn step(&mut self, actions: &[f32]) -> Result<Vec<VecStep>, EnvError> {
        let a = self.action_len();
        if actions.len() != a * self.envs.len() {
            return Err(EnvError::ActionLength {
                who: "vector",
                expected: a * self.envs.len(),
                got: actions.len(),
            });
        }
        self.envs
            .par_iter_mut()
            .zip(actions.par_chunks(a))
            .map(|(e, act)| step_with_reset(e, act))
            .collect()
    }

    /// Snapshots of every copy (for exact resumption).
    pub fn snapshot(&self) -> Vec<EnvSnapshot> {
        self.envs.iter().map(|e| e.snapshot()).collect()
    }

    /// Restore every copy from [`VecEnv::snapshot`] (in parallel).
    pub fn restore(&mut self, snapshots: &[EnvSnapshot]) -> Result<(), EnvError> {
        if snapshots.len() != self.envs.len() {
            return Err(EnvError::Snapshot(format!(
                "{} snapshots for {} environments",
                snapshots.len(),
                self.envs.len()
            )));
        }
        self.envs
            .par_iter_mut()
            .zip(snapshots)
            .try_for_each(|(e, s)| e.restore(s))
    }
}
