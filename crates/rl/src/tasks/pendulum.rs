//! Gymnasium's `Pendulum-v1`, exactly: swing a pendulum up and hold it upright.
//!
//! Dynamics and reward from `gymnasium/envs/classic_control/pendulum.py` (g = 10, m = 1, l = 1,
//! dt = 0.05, max speed 8, max torque 2):
//!
//! `θ̇' = clip(θ̇ + (3g/(2l) sin θ + 3/(m l²) u) dt, −8, 8)`, `θ' = θ + θ̇' dt`,
//! reward `−(norm(θ)² + 0.1 θ̇² + 0.001 u²)` with `norm(θ) = ((θ + π) mod 2π) − π`, computed on the
//! state *before* the step; observation `[cos θ, sin θ, θ̇]`; reset `θ ~ U[−π, π]`, `θ̇ ~ U[−1, 1]`;
//! truncated after 200 steps (Gymnasium's `TimeLimit`), never terminated. State in f64 like NumPy.

use gym::{BoxSpace, Env, Step};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Maximum angular speed (rad/s).
pub const MAX_SPEED: f64 = 8.0;
/// Maximum torque (N·m).
pub const MAX_TORQUE: f64 = 2.0;
/// Time step (s).
pub const DT: f64 = 0.05;
/// Gravity (m/s²).
pub const G: f64 = 10.0;
/// Mass (kg).
pub const M: f64 = 1.0;
/// Length (m).
pub const L: f64 = 1.0;
/// Episode length (Gymnasium's `max_episode_steps`).
pub const MAX_EPISODE_STEPS: u32 = 200;

/// The Pendulum-v1 environment with its own seeded RNG.
#[derive(Clone, Debug)]
pub struct Pendulum {
    theta: f64,
    theta_dot: f64,
    t: u32,
    rng: ChaCha8Rng,
}

impl Default for Pendulum {
    fn default() -> Self {
        Self::new()
    }
}

/// `((x + π) mod 2π) − π` with a floor modulo, as Python's `%`.
pub fn angle_normalize(x: f64) -> f64 {
    (x + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

impl Pendulum {
    /// A pendulum hanging still; call [`Env::reset_into`] before stepping.
    pub fn new() -> Self {
        Self {
            theta: std::f64::consts::PI,
            theta_dot: 0.0,
            t: 0,
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }

    /// Current `(θ, θ̇)`.
    pub fn state(&self) -> (f64, f64) {
        (self.theta, self.theta_dot)
    }

    /// Set `(θ, θ̇)` directly (for tests against reference trajectories).
    pub fn set_state(&mut self, theta: f64, theta_dot: f64) {
        self.theta = theta;
        self.theta_dot = theta_dot;
    }

    fn write_obs(&self, obs: &mut [f32]) {
        obs[0] = self.theta.cos() as f32;
        obs[1] = self.theta.sin() as f32;
        obs[2] = self.theta_dot as f32;
    }
}

impl Env for Pendulum {
    type Error = std::convert::Infallible;

    fn observation_space(&self) -> BoxSpace {
        BoxSpace::new(
            vec![-1.0, -1.0, -MAX_SPEED as f32],
            vec![1.0, 1.0, MAX_SPEED as f32],
        )
    }

    fn action_space(&self) -> BoxSpace {
        BoxSpace::uniform(1, -MAX_TORQUE as f32, MAX_TORQUE as f32)
    }

    fn reset_into(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<(), Self::Error> {
        if let Some(s) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(s);
        }
        self.theta = self
            .rng
            .gen_range(-std::f64::consts::PI..std::f64::consts::PI);
        self.theta_dot = self.rng.gen_range(-1.0..1.0);
        self.t = 0;
        self.write_obs(obs);
        Ok(())
    }

    fn step_into(&mut self, action: &[f32], obs: &mut [f32]) -> Result<Step, Self::Error> {
        let u = (action[0] as f64).clamp(-MAX_TORQUE, MAX_TORQUE);
        let (th, thdot) = (self.theta, self.theta_dot);
        let cost = angle_normalize(th).powi(2) + 0.1 * thdot * thdot + 0.001 * u * u;
        let new_thdot = (thdot + (3.0 * G / (2.0 * L) * th.sin() + 3.0 / (M * L * L) * u) * DT)
            .clamp(-MAX_SPEED, MAX_SPEED);
        self.theta = th + new_thdot * DT;
        self.theta_dot = new_thdot;
        self.t += 1;
        self.write_obs(obs);
        Ok(Step {
            reward: -cost,
            terminated: false,
            truncated: self.t >= MAX_EPISODE_STEPS,
        })
    }

    fn save_state(&self) -> Option<Vec<u8>> {
        let mut b = Vec::with_capacity(8 + 8 + 4 + 32 + 8 + 16);
        b.extend_from_slice(&self.theta.to_le_bytes());
        b.extend_from_slice(&self.theta_dot.to_le_bytes());
        b.extend_from_slice(&self.t.to_le_bytes());
        b.extend_from_slice(&self.rng.get_seed());
        b.extend_from_slice(&self.rng.get_stream().to_le_bytes());
        b.extend_from_slice(&self.rng.get_word_pos().to_le_bytes());
        Some(b)
    }

    fn load_state(&mut self, s: &[u8]) -> Result<(), String> {
        if s.len() != 76 {
            return Err(format!("Pendulum state must be 76 bytes, got {}", s.len()));
        }
        let f64_at = |i: usize| f64::from_le_bytes(s[i..i + 8].try_into().expect("8 bytes"));
        self.theta = f64_at(0);
        self.theta_dot = f64_at(8);
        self.t = u32::from_le_bytes(s[16..20].try_into().expect("4 bytes"));
        let seed: [u8; 32] = s[20..52].try_into().expect("32 bytes");
        let mut rng = ChaCha8Rng::from_seed(seed);
        rng.set_stream(u64::from_le_bytes(s[52..60].try_into().expect("8 bytes")));
        rng.set_word_pos(u128::from_le_bytes(s[60..76].try_into().expect("16 bytes")));
        self.rng = rng;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_step_matches_gymnasium_formulas() {
        let mut p = Pendulum::new();
        p.set_state(0.5, -0.3);
        let mut obs = [0.0f32; 3];
        let s = p.step_into(&[1.5], &mut obs).unwrap();
        let cost = 0.25 + 0.1 * 0.09 + 0.001 * 2.25;
        assert!((s.reward + cost).abs() < 1e-6);
        let thdot = -0.3 + (15.0 * 0.5f64.sin() + 3.0 * 1.5) * 0.05;
        let th = 0.5 + thdot * 0.05;
        let (a, b) = p.state();
        assert!((a - th).abs() < 1e-12 && (b - thdot).abs() < 1e-12);
        assert_eq!(obs, [th.cos() as f32, th.sin() as f32, thdot as f32]);
        // Torque clipped to ±2; speed clipped to ±8.
        p.set_state(1.0, 7.9);
        p.step_into(&[5.0], &mut obs).unwrap();
        assert_eq!(p.state().1, 8.0);
    }

    #[test]
    fn angle_normalize_is_python_floor_mod() {
        assert!((angle_normalize(3.0 * std::f64::consts::PI) + std::f64::consts::PI).abs() < 1e-12);
        assert!((angle_normalize(-0.5) + 0.5).abs() < 1e-12);
        assert!((angle_normalize(7.0) - (7.0 - std::f64::consts::TAU)).abs() < 1e-12);
    }

    #[test]
    fn truncates_at_200_and_resets_reproducibly() {
        let mut p = Pendulum::new();
        let mut o1 = [0.0f32; 3];
        p.reset_into(Some(5), &mut o1).unwrap();
        let (th, thd) = p.state();
        assert!(
            (-std::f64::consts::PI..std::f64::consts::PI).contains(&th)
                && (-1.0..1.0).contains(&thd)
        );
        for t in 1..=200 {
            let s = p.step_into(&[0.0], &mut [0.0; 3]).unwrap();
            assert!(!s.terminated);
            assert_eq!(s.truncated, t == 200);
        }
        let mut o2 = [0.0f32; 3];
        p.reset_into(Some(5), &mut o2).unwrap();
        assert_eq!(o1, o2);
        let snap = p.save_state().unwrap();
        let mut q = Pendulum::new();
        q.load_state(&snap).unwrap();
        let (mut a, mut b) = ([0.0f32; 3], [0.0f32; 3]);
        p.step_into(&[0.3], &mut a).unwrap();
        q.step_into(&[0.3], &mut b).unwrap();
        p.reset_into(None, &mut a).unwrap();
        q.reset_into(None, &mut b).unwrap();
        assert_eq!(a, b);
    }
}
