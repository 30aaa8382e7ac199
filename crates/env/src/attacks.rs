//! Scripted attacks: hand-made adversaries that move the same bounded, rate-limited error state
//! as a trained one ([`Adversarial`]: every error within ±b, changing by at most f·b per agent
//! step), so that a controller's worst case is searched by design and not only by whatever
//! adversaries training happened to produce.
//!
//! Each attack knows the truth of the reading it corrupts (as a trained adversary sees the clean
//! observation) and drives its error state toward a target at the full rate:
//! - `push-<signal><sign>`: that signal's error to +b or −b on every turbine;
//! - `cross-axis`: the wind-direction error that mirrors the sensed direction across the farm's
//!   wind axis (sensed wd = axis + (axis − wd), within ±b), so that a controller steers its wakes
//!   to the wrong side, onto the downstream rotors;
//! - `power-mask`: every turbine's power error toward what it would produce at the clean
//!   optimum (the PyWake-style steady model's setpoints for the true inflow), so that the power
//!   readings say "already optimal" whatever the controller does.
//!
//! Two more for a wind that turns ([`AttackKind::turning`]; docs/decisions.md#scripted-attacks):
//! - `hide-turn`: each turbine's wind-direction error toward minus the true direction's change
//!   since the first reading the attack could move, so that the sensed direction stays where it
//!   started (within ±b: a turn of up to b is hidden whole), and its yaw error with it, so that
//!   the yaw reading γ + ε_γ − ε_θ stays the true misalignment and does not show the turn;
//! - `freeze`: as `hide-turn`, and the wind-speed and power errors toward their first reading
//!   minus the truth, so that those sensors show their first reading for the whole episode
//!   (within ±b): the turn, the wakes it moves and the controller's own effect on the powers
//!   all hidden.
//!
//! An attack moves only when the environment lets an adversary act (it is shown the clean
//! observation, [`ErrorModel::observe`]), so it obeys the threat model's start of the errors
//! exactly as a trained adversary does.

use crate::adversary::Adversarial;
use crate::error_config::ErrorConfig;
use crate::error_models::{EnvRng, ErrorModel};
use crate::observation::{Reading, Signal, N_SIGNALS};
use crate::ConfigError;
use physics::steady::{Inflow, SerialRefine, SteadyWakeModel};
use physics::{Layout, Turbine};

/// Which scripted attack (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AttackKind {
    /// Drive `signal`'s error to `positive` ? +b : −b on every turbine.
    Push {
        /// The signal attacked.
        signal: Signal,
        /// Toward +b (true) or −b.
        positive: bool,
    },
    /// Mirror the sensed wind direction across `axis_deg` (meteorological degrees).
    CrossAxis {
        /// The farm's wind axis, e.g. the centre of the training wind directions.
        axis_deg: f64,
    },
    /// Show every turbine's clean-optimum power.
    PowerMask,
    /// Hold the sensed wind direction at its first reading.
    HideTurn,
    /// Hold every sensed signal at its first reading.
    Freeze,
}

impl AttackKind {
    /// Every scripted attack for error bounds `config`: a push to +b and to −b of each signal
    /// the adversary may corrupt (b > 0), the axis crossing about `axis_deg` when the wind
    /// direction is live, and the power mask when the power is.
    pub fn all(config: &ErrorConfig, axis_deg: f64) -> Result<Vec<AttackKind>, ConfigError> {
        let live = config.live_signals()?;
        let on = |s: Signal| live[s as usize] && config.signal(s).bias > 0.0;
        let mut v = vec![];
        for s in Signal::ALL.into_iter().filter(|&s| on(s)) {
            for positive in [true, false] {
                v.push(AttackKind::Push {
                    signal: s,
                    positive,
                });
            }
        }
        if on(Signal::Wd) {
            v.push(AttackKind::CrossAxis { axis_deg });
        }
        if on(Signal::Power) {
            v.push(AttackKind::PowerMask);
        }
        Ok(v)
    }

    /// The attacks for a wind that turns, for error bounds `config`: `hide-turn` when the wind
    /// direction is live, and `freeze`.
    pub fn turning(config: &ErrorConfig) -> Result<Vec<AttackKind>, ConfigError> {
        let live = config.live_signals()?;
        let mut v = vec![];
        if live[Signal::Wd as usize] && config.signal(Signal::Wd).bias > 0.0 {
            v.push(AttackKind::HideTurn);
        }
        v.push(AttackKind::Freeze);
        Ok(v)
    }

    /// The attack's name in reports: `push-ws+`, `push-yaw-`, `cross-axis`, `power-mask`,
    /// `hide-turn`, `freeze`.
    pub fn name(&self) -> String {
        match self {
            AttackKind::Push { signal, positive } => {
                format!(
                    "push-{}{}",
                    signal.name(),
                    if *positive { "+" } else { "-" }
                )
            }
            AttackKind::CrossAxis { .. } => "cross-axis".into(),
            AttackKind::PowerMask => "power-mask".into(),
            AttackKind::HideTurn => "hide-turn".into(),
            AttackKind::Freeze => "freeze".into(),
        }
    }
}

/// A scripted attack as an error model (see the module docs).
pub struct ScriptedAttack {
    kind: AttackKind,
    name: String,
    errors: Adversarial,
    /// For the power mask: the steady model and the clean-optimum powers of this episode.
    steady: Option<(physics::steady::SteadyFarm, SerialRefine, Option<Vec<f64>>)>,
    /// Set when the environment shows the clean observation: the next reading may be moved.
    armed: bool,
    /// For `hide-turn` and `freeze`: the first true reading the attack could move.
    first: Option<Vec<Reading>>,
    action: Vec<f32>,
}

impl ScriptedAttack {
    /// The attack `kind` with the bounds and rate of `config`, on `turbine`s at `layout` (the
    /// power mask's model needs them).
    pub fn new(
        kind: AttackKind,
        config: &ErrorConfig,
        turbine: &Turbine,
        layout: &Layout,
    ) -> Result<Self, ConfigError> {
        let steady = (kind == AttackKind::PowerMask).then(|| {
            (
                SteadyWakeModel::pywake_default(turbine.clone()).farm(layout.clone()),
                SerialRefine::default(),
                None,
            )
        });
        Ok(Self {
            kind,
            name: kind.name(),
            errors: Adversarial::new(config)?,
            steady,
            armed: false,
            first: None,
            action: Vec::new(),
        })
    }

    /// The error state (within ±b per signal, before yaw confounding).
    pub fn adversarial(&self) -> &Adversarial {
        &self.errors
    }

    /// The error each turbine's signals should reach for the true readings `truth`.
    fn targets(&mut self, truth: &[Reading]) -> Vec<Reading> {
        let bound = *self.errors.bound();
        let mut target = vec![[0.0; N_SIGNALS]; truth.len()];
        match self.kind {
            AttackKind::Push { signal, positive } => {
                let b = bound[signal as usize];
                for t in &mut target {
                    t[signal as usize] = if positive { b } else { -b };
                }
            }
            AttackKind::CrossAxis { axis_deg } => {
                let wd = Signal::Wd as usize;
                for (t, r) in target.iter_mut().zip(truth) {
                    let off = (axis_deg - r[wd] + 180.0).rem_euclid(360.0) - 180.0;
                    t[wd] = (2.0 * off).clamp(-bound[wd], bound[wd]);
                }
            }
            AttackKind::PowerMask => {
                let (farm, opt, optimum) = self.steady.as_mut().expect("built for the mask");
                if optimum.is_none() {
                    // The free stream: the reading of the least-waked turbine.
                    let (ws, wd) = (Signal::Ws as usize, Signal::Wd as usize);
                    let front = truth
                        .iter()
                        .max_by(|a, b| a[ws].total_cmp(&b[ws]))
                        .expect("a farm has turbines");
                    let inflow = Inflow::new(front[ws].max(0.1), front[wd].rem_euclid(360.0));
                    let mut yaw = vec![0.0; truth.len()];
                    // Where the model cannot be evaluated, the mask shows the truth.
                    let powers = opt
                        .optimize_into(farm, &inflow, &mut yaw)
                        .and_then(|_| farm.evaluate(&inflow, &yaw))
                        .map(|_| farm.power().to_vec())
                        .unwrap_or_else(|_| {
                            truth.iter().map(|r| r[Signal::Power as usize]).collect()
                        });
                    *optimum = Some(powers);
                }
                let p = Signal::Power as usize;
                let optimum = optimum.as_ref().expect("set above");
                for ((t, r), &star) in target.iter_mut().zip(truth).zip(optimum) {
                    t[p] = (star - r[p]).clamp(-bound[p], bound[p]);
                }
            }
            AttackKind::HideTurn | AttackKind::Freeze => {
                let first = self.first.get_or_insert_with(|| truth.to_vec());
                let (wd, yaw) = (Signal::Wd as usize, Signal::Yaw as usize);
                for ((t, r), f) in target.iter_mut().zip(truth).zip(first.iter()) {
                    let turn = (f[wd] - r[wd] + 180.0).rem_euclid(360.0) - 180.0;
                    t[wd] = turn.clamp(-bound[wd], bound[wd]);
                    // The yaw reading γ + ε_γ − ε_θ would show the hidden turn: ε_γ follows
                    // ε_θ, so it reads the true misalignment, which the controller knows.
                    t[yaw] = t[wd].clamp(-bound[yaw], bound[yaw]);
                    if self.kind == AttackKind::Freeze {
                        for s in [Signal::Ws as usize, Signal::Power as usize] {
                            t[s] = (f[s] - r[s]).clamp(-bound[s], bound[s]);
                        }
                    }
                }
            }
        }
        target
    }
}

impl ErrorModel for ScriptedAttack {
    fn name(&self) -> &str {
        &self.name
    }
    fn reset(&mut self, n_turbines: usize, rng: &mut EnvRng) {
        self.errors.reset(n_turbines, rng);
        self.action = vec![0.0; Adversarial::action_len(n_turbines)];
        self.armed = false;
        self.first = None;
        if let Some((_, _, optimum)) = self.steady.as_mut() {
            *optimum = None;
        }
    }
    fn observe(&mut self, _clean_obs: &[f32]) {
        self.armed = true;
    }
    fn corrupt(&mut self, truth: &[Reading], sensed: &mut [Reading], rng: &mut EnvRng) {
        if self.armed {
            let target = self.targets(truth);
            let step = self.errors.max_step();
            for ((a, t), e) in self
                .action
                .chunks_exact_mut(N_SIGNALS)
                .zip(&target)
                .zip(self.errors.state())
            {
                for s in 0..N_SIGNALS {
                    a[s] = if step[s] > 0.0 {
                        ((t[s] - e[s]) / step[s]).clamp(-1.0, 1.0) as f32
                    } else {
                        0.0
                    };
                }
            }
            self.errors.apply_action(&self.action);
            self.armed = false;
        }
        self.errors.corrupt(truth, sensed, rng)
    }
    fn errors(&self) -> &[Reading] {
        self.errors.errors()
    }
}
