//! Generalised Advantage Estimation (Schulman et al. 2016), SB3's `compute_returns_and_advantage`.
//!
//! For each env, backwards over the rollout (arrays are `[n_steps, n_envs]`, step-major):
//!
//! `δ_t = r_t + γ V(s_{t+1}) (1 − d_{t+1}) − V(s_t)`,
//! `Â_t = δ_t + γ λ (1 − d_{t+1}) Â_{t+1}`,  `R_t = Â_t + V(s_t)`,
//!
//! where `d_{t+1}` says the step *after* t starts a new episode (the episode ended at t), and at
//! the last step `V(s_T)` is the value of the observation after the rollout with `d` the last
//! done flags. Truncation is not special here: the caller has already added `γ V(final_obs)` to
//! the reward of a truncated step (SB3's time-limit bootstrap), and a termination simply ends the
//! sum with no bootstrap.

/// Compute advantages and returns in place (all slices `[n_steps × n_envs]` except `last_*`).
#[allow(clippy::too_many_arguments)]
pub fn compute_gae(
    rewards: &[f32],
    values: &[f32],
    episode_starts: &[bool],
    last_values: &[f32],
    last_dones: &[bool],
    n_envs: usize,
    gamma: f32,
    gae_lambda: f32,
    advantages: &mut [f32],
    returns: &mut [f32],
) {
    let n = rewards.len();
    assert!(
        n_envs > 0 && n % n_envs == 0,
        "compute_gae: length is not n_steps × n_envs"
    );
    assert!(
        values.len() == n
            && episode_starts.len() == n
            && advantages.len() == n
            && returns.len() == n
    );
    assert!(last_values.len() == n_envs && last_dones.len() == n_envs);
    let n_steps = n / n_envs;
    for e in 0..n_envs {
        let mut last_gae = 0.0f32;
        for t in (0..n_steps).rev() {
            let k = t * n_envs + e;
            let (next_non_terminal, next_value) = if t + 1 == n_steps {
                (if last_dones[e] { 0.0 } else { 1.0 }, last_values[e])
            } else {
                let k1 = (t + 1) * n_envs + e;
                (if episode_starts[k1] { 0.0 } else { 1.0 }, values[k1])
            };
            let delta = rewards[k] + gamma * next_value * next_non_terminal - values[k];
            last_gae = delta + gamma * gae_lambda * next_non_terminal * last_gae;
            advantages[k] = last_gae;
            returns[k] = last_gae + values[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Direct definition: Â_t = Σ_k (γλ)^k δ_{t+k} within the episode.
    #[test]
    fn matches_direct_sum_with_episode_boundary() {
        let (g, l) = (0.9f32, 0.8f32);
        // One env, 5 steps; the episode ends after step 2 (so step 3 starts a new one).
        let r = [1.0, 0.5, -1.0, 2.0, 0.25];
        let v = [0.1, 0.2, 0.3, 0.4, 0.5];
        let starts = [true, false, false, true, false];
        let (last_v, last_d) = ([0.7], [false]);
        let (mut a, mut ret) = ([0.0; 5], [0.0; 5]);
        compute_gae(&r, &v, &starts, &last_v, &last_d, 1, g, l, &mut a, &mut ret);
        let next_v = [v[1], v[2], 0.0, v[4], last_v[0]];
        let delta: Vec<f32> = (0..5).map(|t| r[t] + g * next_v[t] - v[t]).collect();
        let want = [
            delta[0] + g * l * delta[1] + (g * l).powi(2) * delta[2],
            delta[1] + g * l * delta[2],
            delta[2],
            delta[3] + g * l * delta[4],
            delta[4],
        ];
        for t in 0..5 {
            assert!(
                (a[t] - want[t]).abs() < 1e-6,
                "t={t}: {} vs {}",
                a[t],
                want[t]
            );
            assert!((ret[t] - (want[t] + v[t])).abs() < 1e-6);
        }
    }

    #[test]
    fn envs_are_independent_and_last_done_stops_bootstrap() {
        // Two envs interleaved step-major; env 1 is done at the end, env 0 is not.
        let r = [1.0, 1.0, 1.0, 1.0];
        let v = [0.0; 4];
        let starts = [true, true, false, false];
        let (mut a, mut ret) = ([0.0; 4], [0.0; 4]);
        compute_gae(
            &r,
            &v,
            &starts,
            &[10.0, 10.0],
            &[false, true],
            2,
            1.0,
            1.0,
            &mut a,
            &mut ret,
        );
        assert_eq!(a, [12.0, 2.0, 11.0, 1.0]);
    }
}
