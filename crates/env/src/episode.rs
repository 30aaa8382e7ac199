//! Running whole episodes and scoring them (docs/decisions.md#evaluation): the five standard
//! inflows, and the power gain G = mean(P_agent)/mean(P_base) − 1 over an episode's steps.

use crate::environment::{EnvError, Environment, StepInfo};
use crate::experts::Expert;
use crate::policy::Policy;

/// The five standard evaluation inflows (ws m/s, wd °), docs/decisions.md#evaluation.
pub const STANDARD_INFLOWS: [(f64, f64); 5] = [
    (6.1, 267.5),
    (6.3, 272.5),
    (6.5, 270.0),
    (6.7, 268.5),
    (6.9, 271.5),
];

/// Every step of one episode: `steps[0]` is the reset (step 0), `steps[k]` the state after
/// k actions; `actions[k]` was applied to go from step k to step k + 1.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeTrace {
    /// Step information, reset included.
    pub steps: Vec<StepInfo>,
    /// The actions taken.
    pub actions: Vec<Vec<f32>>,
}

impl EpisodeTrace {
    /// G = mean(P_agent)/mean(P_base) − 1 over the controlled steps (1 … end; agent-step
    /// mean powers); 0 if the baseline made nothing.
    pub fn power_gain(&self) -> f64 {
        let (p, b) = self.steps[1..].iter().fold((0.0, 0.0), |(p, b), s| {
            (p + s.farm_power, b + s.base_farm_power)
        });
        crate::reward::gain(p, b)
    }

    /// Sum of the rewards of the controlled steps.
    pub fn total_reward(&self) -> f64 {
        self.steps[1..].iter().map(|s| s.reward).sum()
    }
}

/// Run one episode from `reset(seed)` to truncation, choosing each action with `choose`
/// from the observation and the step information.
pub fn run_episode(
    env: &mut impl Environment,
    seed: Option<u64>,
    mut choose: impl FnMut(&[f32], &StepInfo, &mut [f32]),
) -> Result<EpisodeTrace, EnvError> {
    let (mut obs, info) = env.reset(seed)?;
    let mut trace = EpisodeTrace {
        steps: vec![info],
        actions: Vec::new(),
    };
    let mut action = vec![0.0f32; env.action_len()];
    loop {
        choose(&obs, trace.steps.last().expect("non-empty"), &mut action);
        let r = env.step(&action)?;
        trace.actions.push(action.clone());
        trace.steps.push(r.info);
        obs = r.obs;
        if r.terminated || r.truncated {
            return Ok(trace);
        }
    }
}

/// One episode of an [`Expert`] (it reads the sensed readings and its own yaw from the info).
pub fn run_expert(
    env: &mut impl Environment,
    seed: Option<u64>,
    expert: &mut impl Expert,
) -> Result<EpisodeTrace, EnvError> {
    run_episode(env, seed, |_, info, a| expert.act(info, a))
}

/// One episode of a [`Policy`] acting on the observation (reset first: a policy with memory
/// starts the episode from none).
pub fn run_policy(
    env: &mut impl Environment,
    seed: Option<u64>,
    policy: &mut impl Policy,
) -> Result<EpisodeTrace, EnvError> {
    policy.reset();
    run_episode(env, seed, |obs, _, a| policy.act(obs, a))
}
