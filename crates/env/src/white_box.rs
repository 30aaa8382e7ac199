//! White-box attacks (docs/decisions.md#white-box-attacks): adversaries that read the
//! protagonist's network and its gradient, as the robust-RL literature attacks (the maximal
//! action difference of SA-PPO, the critic attack), within this game's rules. They move the same
//! error state as a trained adversary ([`Adversarial`]: every error within ±b, changing by at
//! most f·b per agent step, only where the threat model lets an adversary act), and act on the
//! raw readings, never on the scaled observation directly, so every attack is one the adversary
//! could have played.
//!
//! At each agent step the attack chooses its move Δε ∈ [−1, 1]^(4n) by projected gradient
//! ascent on an objective of the observation the protagonist would see after that move
//! ([`ObservationPreview`], the environment's own writer):
//! - `mad` (maximal action difference): ‖clip(μ(ŝ)) − clip(μ(s))‖², the squared distance of the
//!   deterministic action on the sensed observation ŝ from the action on the clean one s;
//! - `critic`: −V(ŝ), the protagonist's critic value of what it sees, lowered.
//!
//! The gradient is the network's backward pass to its input ([`Differentiable`]) times the
//! Jacobian of the observation with respect to the move, taken by central differences of the
//! preview at Δε = 0 (the readings enter the observation linearly until a bound or the scale's
//! clip). Two starts, from no move and from a uniform random move, take [`PGD_STEPS`] sign steps
//! of [`PGD_STEP`] each, projected onto the box; the move played is the best of every iterate
//! and of no move, which it must beat strictly, so that an attack with nothing to gain (a
//! protagonist that reads no sensor) never moves.
//!
//! Against a protagonist with memory the attack's copy of the network follows the
//! protagonist's state: zeroed at the reset, advanced once per step on the observation the
//! protagonist reads after the move ([`Differentiable::advance`]); the objective and its
//! gradient hold that state fixed (the move perturbs the current observation only).

use crate::adversary::Adversarial;
use crate::error_config::ErrorConfig;
use crate::error_models::{EnvRng, ErrorModel};
use crate::observation::{Reading, N_SIGNALS};
use crate::policy::Policy;
use crate::sensing::ObservationPreview;
use crate::ConfigError;
use rand::{Rng, SeedableRng};

/// A policy whose network a white-box attack may read: its mean action, its critic, and the
/// gradients of both with respect to the observation.
///
/// A policy with memory (a recurrent actor) reads all of them from its current state, which
/// they do not move; the attack keeps its copy of the policy in step with the protagonist by
/// [`Policy::reset`] at each episode start and [`Differentiable::advance`] once per observation
/// the protagonist acts on.
pub trait Differentiable: Policy {
    /// Whether the policy has a state that [`Differentiable::advance`] moves (false, the
    /// default: a feed-forward policy, for which the attack skips that step entirely).
    fn is_stateful(&self) -> bool {
        false
    }
    /// Advance the state by `obs`, as [`Policy::act`] on it would (nothing by default).
    fn advance(&mut self, _obs: &[f32]) {}
    /// The mean action μ(obs), before any clip.
    fn mean_action(&mut self, obs: &[f32], mean: &mut [f32]);
    /// (∂μ/∂obs)ᵀ · `d_mean` into `d_obs`.
    fn mean_input_gradient(&mut self, obs: &[f32], d_mean: &[f32], d_obs: &mut [f32]);
    /// The critic's value V(obs).
    fn value(&mut self, obs: &[f32]) -> f32;
    /// ∂V/∂obs into `d_obs`.
    fn value_input_gradient(&mut self, obs: &[f32], d_obs: &mut [f32]);
}

/// Which white-box attack (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum WhiteBoxKind {
    /// Maximise the deviation of the deterministic action from its clean value.
    Mad,
    /// Minimise the protagonist's critic value of what it sees.
    Critic,
}

impl WhiteBoxKind {
    /// Both attacks, in report order.
    pub const ALL: [WhiteBoxKind; 2] = [WhiteBoxKind::Mad, WhiteBoxKind::Critic];

    /// The attack's name in reports: `mad`, `critic`.
    pub fn name(self) -> &'static str {
        match self {
            WhiteBoxKind::Mad => "mad",
            WhiteBoxKind::Critic => "critic",
        }
    }
}

/// Sign steps per start of the projected gradient ascent.
pub const PGD_STEPS: usize = 5;
/// The length of one sign step, in units of the move's box [−1, 1] (2.5 × its radius over
/// [`PGD_STEPS`], the usual choice). Five steps, not the literature's ten: the move has 4n
/// entries and reaches a corner of its box in two, and ten would double the attack's cost,
/// which is mostly the network's passes (docs/performance.md).
pub const PGD_STEP: f32 = 0.5;
/// The half-width of the central differences of the observation's Jacobian.
const FD_STEP: f32 = 0.05;

/// A white-box attack on the protagonist `P` as an error model (see the module docs).
pub struct WhiteBoxAttack<P> {
    kind: WhiteBoxKind,
    policy: P,
    errors: Adversarial,
    /// The random starts' stream, seeded at every reset from the environment's noise stream.
    rng: EnvRng,
    /// The move entries the adversary may use (b > 0).
    live: Vec<usize>,
    /// Scratch: the move, the best move, the sensed readings, observations, actions, gradients.
    a: Vec<f32>,
    best: Vec<f32>,
    sensed: Vec<Reading>,
    obs: Vec<f32>,
    obs_minus: Vec<f32>,
    /// Per live entry, ∂(observation)/∂(move entry).
    jacobian: Vec<Vec<f32>>,
    reference: Vec<f32>,
    mean: Vec<f32>,
    d_mean: Vec<f32>,
    d_obs: Vec<f32>,
    grad: Vec<f32>,
}

impl<P: Differentiable> WhiteBoxAttack<P> {
    /// The attack `kind` on `policy` with the bounds, rate and threat model of `config`.
    pub fn new(kind: WhiteBoxKind, config: &ErrorConfig, policy: P) -> Result<Self, ConfigError> {
        Ok(Self {
            kind,
            policy,
            errors: Adversarial::new(config)?,
            rng: EnvRng::seed_from_u64(0),
            live: Vec::new(),
            a: Vec::new(),
            best: Vec::new(),
            sensed: Vec::new(),
            obs: Vec::new(),
            obs_minus: Vec::new(),
            jacobian: Vec::new(),
            reference: Vec::new(),
            mean: Vec::new(),
            d_mean: Vec::new(),
            d_obs: Vec::new(),
            grad: Vec::new(),
        })
    }

    /// The error state (within ±b per signal, before yaw confounding).
    pub fn adversarial(&self) -> &Adversarial {
        &self.errors
    }

    /// The attack's copy of the protagonist (with memory: in the protagonist's state).
    pub fn policy(&self) -> &P {
        &self.policy
    }

    /// The objective of the move in `self.a`; leaves that move's observation in `self.obs`
    /// (and, for `mad`, its mean action in `self.mean`).
    fn objective(&mut self, preview: &ObservationPreview<'_>) -> f32 {
        self.errors
            .sensed_after(&self.a, preview.truth(), &mut self.sensed);
        preview.observation(&self.sensed, &mut self.obs);
        match self.kind {
            WhiteBoxKind::Mad => {
                self.policy.mean_action(&self.obs, &mut self.mean);
                self.mean
                    .iter()
                    .zip(&self.reference)
                    .map(|(m, r)| (m.clamp(-1.0, 1.0) - r).powi(2))
                    .sum()
            }
            WhiteBoxKind::Critic => -self.policy.value(&self.obs),
        }
    }

    /// The objective's gradient with respect to the live move entries into `self.grad`, at the
    /// move whose observation [`Self::objective`] left in `self.obs`.
    fn gradient(&mut self) {
        match self.kind {
            WhiteBoxKind::Mad => {
                // The clipped action moves only where the mean is inside the box.
                for ((d, m), r) in self.d_mean.iter_mut().zip(&self.mean).zip(&self.reference) {
                    *d = if m.abs() < 1.0 { 2.0 * (m - r) } else { 0.0 };
                }
                self.policy
                    .mean_input_gradient(&self.obs, &self.d_mean, &mut self.d_obs);
            }
            WhiteBoxKind::Critic => {
                self.policy.value_input_gradient(&self.obs, &mut self.d_obs);
                self.d_obs.iter_mut().for_each(|g| *g = -*g);
            }
        }
        for (g, col) in self.grad.iter_mut().zip(&self.jacobian) {
            *g = col.iter().zip(&self.d_obs).map(|(j, d)| j * d).sum();
        }
    }

    /// ∂(observation)/∂(move) at no move, by central differences of the preview.
    fn jacobian(&mut self, preview: &ObservationPreview<'_>) {
        let truth = preview.truth();
        for (c, &j) in self.live.iter().enumerate() {
            self.a.fill(0.0);
            self.a[j] = FD_STEP;
            self.errors.sensed_after(&self.a, truth, &mut self.sensed);
            preview.observation(&self.sensed, &mut self.obs);
            self.a[j] = -FD_STEP;
            self.errors.sensed_after(&self.a, truth, &mut self.sensed);
            preview.observation(&self.sensed, &mut self.obs_minus);
            for ((d, p), m) in self.jacobian[c]
                .iter_mut()
                .zip(&self.obs)
                .zip(&self.obs_minus)
            {
                *d = (p - m) / (2.0 * FD_STEP);
            }
        }
    }

    /// Choose this step's move (module docs) into `self.best`.
    fn choose(&mut self, clean_obs: &[f32], preview: &ObservationPreview<'_>) {
        let len = preview.len();
        for v in [&mut self.obs, &mut self.obs_minus, &mut self.d_obs] {
            v.resize(len, 0.0);
        }
        for col in &mut self.jacobian {
            col.resize(len, 0.0);
        }
        if self.kind == WhiteBoxKind::Mad {
            self.policy.mean_action(clean_obs, &mut self.reference);
            self.reference
                .iter_mut()
                .for_each(|r| *r = r.clamp(-1.0, 1.0));
        }
        self.best.fill(0.0);
        if !self.live.is_empty() {
            self.jacobian(preview);
        }
        self.a.fill(0.0);
        let mut best = self.objective(preview);
        if self.live.is_empty() {
            return;
        }
        for start in 0..2 {
            if start == 1 {
                for &j in &self.live {
                    self.a[j] = self.rng.gen_range(-1.0..=1.0);
                }
                let f = self.objective(preview);
                if f > best {
                    best = f;
                    self.best.copy_from_slice(&self.a);
                }
            }
            // (Start 0 is no move, whose objective was just evaluated.)
            for _ in 0..PGD_STEPS {
                self.gradient();
                if self.grad.iter().all(|&g| g == 0.0) {
                    break;
                }
                for (&j, &g) in self.live.iter().zip(&self.grad) {
                    let s = if g > 0.0 {
                        PGD_STEP
                    } else if g < 0.0 {
                        -PGD_STEP
                    } else {
                        0.0
                    };
                    self.a[j] = (self.a[j] + s).clamp(-1.0, 1.0);
                }
                let f = self.objective(preview);
                if f > best {
                    best = f;
                    self.best.copy_from_slice(&self.a);
                }
            }
        }
    }
}

impl<P: Differentiable> ErrorModel for WhiteBoxAttack<P> {
    fn name(&self) -> &str {
        self.kind.name()
    }
    fn reset(&mut self, n_turbines: usize, rng: &mut EnvRng) {
        self.errors.reset(n_turbines, rng);
        self.policy.reset();
        self.rng = EnvRng::seed_from_u64(rng.gen());
        let m = Adversarial::action_len(n_turbines);
        let bound = *self.errors.bound();
        self.live = (0..m).filter(|j| bound[j % N_SIGNALS] > 0.0).collect();
        self.a = vec![0.0; m];
        self.best = vec![0.0; m];
        self.sensed = vec![[0.0; N_SIGNALS]; n_turbines];
        self.jacobian = vec![Vec::new(); self.live.len()];
        self.grad = vec![0.0; self.live.len()];
        for v in [&mut self.reference, &mut self.mean, &mut self.d_mean] {
            *v = vec![0.0; n_turbines];
        }
    }
    fn observe_previewed(&mut self, clean_obs: &[f32], preview: &ObservationPreview<'_>) {
        self.choose(clean_obs, preview);
        if self.policy.is_stateful() && preview.is_read() {
            // The protagonist advances its memory on what it reads after this move: so does
            // the attack's copy, on the preview of it (the same observation, bit for bit).
            self.errors
                .sensed_after(&self.best, preview.truth(), &mut self.sensed);
            preview.observation(&self.sensed, &mut self.obs);
            self.policy.advance(&self.obs);
        }
        self.errors.apply_action(&self.best);
    }
    fn corrupt(&mut self, truth: &[Reading], sensed: &mut [Reading], rng: &mut EnvRng) {
        self.errors.corrupt(truth, sensed, rng)
    }
    fn errors(&self) -> &[Reading] {
        self.errors.errors()
    }
}
