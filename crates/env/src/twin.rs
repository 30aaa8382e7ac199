//! The controlled farm and its baseline, stepped in lock-step
//! (docs/decisions.md#the-defaults-the-paper-as-intended: "time and yaw rate", "warm-up",
//! "reward"): one agent step is `dt_env / dt_sim` DWM steps of both farms; the baseline farm has
//! the same inflow and stays at zero yaw, so the reward measures what control gained.

use crate::reward::RewardWindow;
use physics::dwm::{DwmConfig, DwmError, DwmFarm, TurbineState, WindDirectionSeries, YawFrame};
use physics::{Layout, Turbine};
use serde::{Deserialize, Serialize};

/// Timing of the game (docs/decisions.md#time-and-yaw-rate): DWM step, agent step, warm-up lengths.
#[derive(Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TwinConfig {
    /// The DWM simulator settings (dt 5 s, 1° yaw per DWM step, ±90°).
    pub dwm: DwmConfig,
    /// Agent step (s); a whole multiple of the DWM step
    /// (docs/decisions.md#time-and-yaw-rate: 10 s).
    pub dt_env_s: f64,
    /// Spin-up length in flow-throughs of the farm before any measurement
    /// (docs/decisions.md#warm-up: 2).
    pub spin_up_flow_throughs: f64,
    /// Uncontrolled agent steps after spin-up, so that every history slot and every
    /// reward-window entry holds a real measurement (docs/decisions.md#warm-up: 11 = current + 10
    /// previous).
    pub warm_up_steps: usize,
    /// Reward window length in agent steps (docs/decisions.md#reward: 10).
    pub reward_window: usize,
    /// Stop simulating the baseline farm once it is stationary: its inflow is constant and
    /// it never yaws, so when its powers have repeated bit for bit for longer than its
    /// particle trains take to renew, every later step would repeat them again. Results are
    /// bit-identical (tested); the environment step costs about half.
    pub freeze_stationary_baseline: bool,
    /// How the nacelles follow a turning wind (`--yaw-frame`; docs/physics.md#dwm-a-turning-wind):
    /// `wind`, a tracker keeps them on the simulator's wind and the controller yaws an offset
    /// (the paper's assumption); `ground`, they are fixed and the controller must follow the
    /// wind itself. No effect in a constant wind; left out of a serialised configuration when
    /// `wind`.
    #[serde(default, skip_serializing_if = "is_wind_frame")]
    pub yaw_frame: YawFrame,
    /// How the baseline farm's nacelles follow the wind (WindGym's baseline controllers):
    /// `global`, toward zero misalignment with the simulator's frame (the default: the paper's
    /// zero-yaw baseline); `local`, each toward its own rotor-average wind. Left out of a
    /// serialised configuration when `global`.
    #[serde(default, skip_serializing_if = "BaselineTracker::is_global")]
    pub baseline_tracker: BaselineTracker,
}

fn is_wind_frame(f: &YawFrame) -> bool {
    *f == YawFrame::Wind
}

/// The baseline farm's yaw controller, read from the truth as in the paper; each DWM step it
/// turns each nacelle toward its target by at most the actuator rate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BaselineTracker {
    /// Toward zero misalignment with the simulator's frame (WindGym's `Global`): in a
    /// constant wind, or in the wind frame, the nacelles never move.
    #[default]
    Global,
    /// Toward the misalignment arctan(v/u) of the turbine's own rotor-average wind
    /// (WindGym's `Local`): a waked turbine also follows its wake's cross-flow.
    Local,
}

impl BaselineTracker {
    fn is_global(&self) -> bool {
        *self == BaselineTracker::Global
    }
}

/// The `Debug` form keys the hashes stored evaluations are reused by
/// (`eval::run_dir::inputs_hash`): the default wind frame stays out of it, as it stays out of a
/// serialised configuration, so runs made before yaw frames existed keep their stored results.
impl std::fmt::Debug for TwinConfig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut d = f.debug_struct("TwinConfig");
        d.field("dwm", &self.dwm)
            .field("dt_env_s", &self.dt_env_s)
            .field("spin_up_flow_throughs", &self.spin_up_flow_throughs)
            .field("warm_up_steps", &self.warm_up_steps)
            .field("reward_window", &self.reward_window)
            .field(
                "freeze_stationary_baseline",
                &self.freeze_stationary_baseline,
            );
        if !is_wind_frame(&self.yaw_frame) {
            d.field("yaw_frame", &self.yaw_frame);
        }
        if !self.baseline_tracker.is_global() {
            d.field("baseline_tracker", &self.baseline_tracker);
        }
        d.finish()
    }
}

impl Default for TwinConfig {
    fn default() -> Self {
        Self {
            dwm: DwmConfig::default(),
            dt_env_s: 10.0,
            spin_up_flow_throughs: 2.0,
            warm_up_steps: 11,
            reward_window: 10,
            freeze_stationary_baseline: true,
            yaw_frame: YawFrame::Wind,
            baseline_tracker: BaselineTracker::Global,
        }
    }
}

/// Errors of the twin farm: invalid configuration, each naming its key.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum TwinError {
    /// A DWM setting or the inflow is invalid.
    #[error(transparent)]
    Dwm(#[from] DwmError),
    /// A timing setting is invalid.
    #[error("invalid `{field}`: {message}")]
    Invalid {
        field: &'static str,
        message: String,
    },
}

/// One agent step of one turbine: the means over the step's DWM sub-steps (what a sensor
/// reports for the step) and the true state at its last sub-step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurbineStep {
    /// Mean sensed wind speed (m/s).
    pub ws_mean: f64,
    /// Mean sensed wind direction (degrees).
    pub wd_mean: f64,
    /// Mean yaw (degrees).
    pub yaw_mean: f64,
    /// Mean power (W).
    pub power_mean: f64,
    /// Mean power of the same turbine in the baseline farm (W).
    pub base_power_mean: f64,
    /// The true state at the last DWM sub-step.
    pub last: TurbineState,
    /// Power of the baseline turbine at the last DWM sub-step (W).
    pub base_power_last: f64,
    /// Where the turbine's own commands have turned it at the last sub-step (degrees;
    /// [`DwmFarm::own_yaw_deg`]): its misalignment in the wind frame, its heading change in
    /// the ground frame. What proprioception reads.
    pub own_yaw_deg: f64,
}

/// What one agent step produced.
#[derive(Debug, Clone, PartialEq)]
pub struct TwinStep {
    /// Per turbine.
    pub turbines: Vec<TurbineStep>,
    /// Farm power mean over the step (W).
    pub farm_power_mean: f64,
    /// Baseline farm power mean over the step (W).
    pub base_farm_power_mean: f64,
    /// r = mean(P_farm over the window) / mean(P_baseline over the window) − 1.
    pub reward: f64,
}

/// ⌈flow-throughs · L / ws⌉ seconds, L the streamwise extent of the rotors' wind-frame `x`
/// (m), or the rotor `diameter` for a single turbine.
pub fn spin_up_seconds(flow_throughs: f64, x: &[f64], diameter: f64, ws: f64) -> f64 {
    let len =
        x.iter().cloned().fold(f64::MIN, f64::max) - x.iter().cloned().fold(f64::MAX, f64::min);
    let len = if len > 0.0 { len } else { diameter };
    (flow_throughs * len / ws).ceil()
}

/// A controlled DWM farm and its zero-yaw baseline twin in the same inflow.
#[derive(Debug, Clone)]
pub struct TwinFarm {
    agent: DwmFarm,
    base: DwmFarm,
    config: TwinConfig,
    sub_steps: usize,
    window: RewardWindow,
    steps: usize,
    /// The baseline's (mean, last) power per turbine of the previous agent step.
    base_prev: Vec<(f64, f64)>,
    /// Agent steps in a row whose baseline powers repeated the previous ones bit for bit.
    base_repeats: usize,
    /// Set once the baseline is stationary: its powers from then on.
    base_frozen: Option<Vec<(f64, f64)>>,
    /// Whether the two farms may part before the first action (the wind turns, or the
    /// baseline follows its local wind): both are then simulated from construction, and the
    /// baseline's tracker moves its nacelles ([`BaselineTracker`]).
    farms_part: bool,
    /// The baseline tracker's targets (degrees), kept to spare an allocation per DWM step.
    base_target: Vec<f64>,
}

impl TwinFarm {
    /// Build both farms at time 0 (nothing run yet; see [`TwinFarm::warm_up`]), in
    /// realisation 0 of the configured turbulence.
    pub fn new(
        turbine: Turbine,
        layout: Layout,
        ws: f64,
        wd_deg: f64,
        config: TwinConfig,
    ) -> Result<Self, TwinError> {
        Self::new_draw(turbine, layout, ws, wd_deg, config, 0)
    }

    /// [`TwinFarm::new`] in realisation `draw` of the configured turbulence
    /// (`config.dwm.turbulence`, [`DwmFarm::new_draw`]). The baseline is a copy of the
    /// controlled farm, so both see the same box at the same place (white noise: the same
    /// stream, which stays the same as long as both farms ask it the same questions), and the
    /// reward stays a paired comparison.
    pub fn new_draw(
        turbine: Turbine,
        layout: Layout,
        ws: f64,
        wd_deg: f64,
        config: TwinConfig,
        draw: u64,
    ) -> Result<Self, TwinError> {
        Self::new_episode(turbine, layout, ws, wd_deg, None, config, draw)
    }

    /// [`TwinFarm::new_draw`] in a wind that turns as `series` says (starting from its first
    /// frame direction; `wd_deg` is then unused), the nacelles in `config.yaw_frame`; `None`
    /// is the constant wind `wd_deg`.
    pub fn new_episode(
        turbine: Turbine,
        layout: Layout,
        ws: f64,
        wd_deg: f64,
        series: Option<WindDirectionSeries>,
        config: TwinConfig,
        draw: u64,
    ) -> Result<Self, TwinError> {
        let ratio = config.dt_env_s / config.dwm.dt_s;
        if !(ratio.is_finite() && ratio >= 1.0 && (ratio - ratio.round()).abs() < 1e-9) {
            return Err(TwinError::Invalid {
                field: "dt_env_s",
                message: format!(
                    "must be a whole multiple of the DWM step {} s, got {}",
                    config.dwm.dt_s, config.dt_env_s
                ),
            });
        }
        if config.reward_window == 0 {
            return Err(TwinError::Invalid {
                field: "reward_window",
                message: "must be at least 1 agent step".into(),
            });
        }
        if !(config.spin_up_flow_throughs.is_finite() && config.spin_up_flow_throughs >= 0.0) {
            return Err(TwinError::Invalid {
                field: "spin_up_flow_throughs",
                message: "must be ≥ 0".into(),
            });
        }
        let farms_part = series.is_some() || config.baseline_tracker == BaselineTracker::Local;
        let agent = match series {
            Some(s) => DwmFarm::new_turning(
                turbine,
                layout,
                ws,
                s,
                config.yaw_frame,
                config.dwm.clone(),
                draw,
            )?,
            None => DwmFarm::new_draw(turbine, layout, ws, wd_deg, config.dwm.clone(), draw)?,
        };
        let base = agent.clone();
        Ok(Self {
            agent,
            base,
            sub_steps: ratio.round() as usize,
            window: RewardWindow::new(config.reward_window),
            config,
            steps: 0,
            base_prev: Vec::new(),
            base_repeats: 0,
            base_frozen: None,
            farms_part,
            base_target: Vec::new(),
        })
    }

    /// Spin-up: ⌈flow-throughs · L / ws⌉ seconds with L the farm's streamwise length (D for
    /// a single turbine), as WindGym's `t_developed` (docs/decisions.md#warm-up).
    pub fn spin_up_s(&self) -> f64 {
        let x: Vec<f64> = self.agent.rotor_positions().iter().map(|r| r[0]).collect();
        spin_up_seconds(
            self.config.spin_up_flow_throughs,
            &x,
            self.agent.turbine().diameter(),
            self.agent.ws(),
        )
    }

    /// Spin up, then run the uncontrolled warm-up agent steps, returning them (oldest first)
    /// so that the caller can fill its sensor histories.
    ///
    /// Until the first action both farms are the same aligned farm in the same inflow, so only
    /// the controlled one is simulated and the baseline starts as its copy: bit-identical to
    /// running both (the DWM is deterministic), at half the cost of a reset.
    pub fn warm_up(&mut self) -> Vec<TwinStep> {
        let t = self.spin_up_s();
        if self.farms_part {
            // In a turning wind the farms part from the first step (a fixed nacelle drifts
            // off the wind, the baseline's tracker does not), and a local tracker moves the
            // baseline's nacelles where the controlled farm's stay: simulate both throughout.
            let steps = (t / self.agent.config().dt_s).ceil() as usize;
            for _ in 0..steps {
                self.agent.step();
                self.step_base();
            }
            let zero = vec![0.0; self.agent.n_turbines()];
            return (0..self.config.warm_up_steps)
                .map(|_| self.advance(&zero, true))
                .collect();
        }
        self.agent.run(t);
        let zero = vec![0.0; self.agent.n_turbines()];
        let steps = (0..self.config.warm_up_steps)
            .map(|_| self.advance(&zero, false))
            .collect();
        self.base = self.agent.clone();
        steps
    }

    /// One agent step: each turbine may turn by `yaw_change_deg` in total, at the actuator
    /// rate per DWM sub-step (docs/physics.md#dwm-yaw-actuator-and-sensing); the baseline farm
    /// steps alongside.
    pub fn step(&mut self, yaw_change_deg: &[f64]) -> TwinStep {
        self.advance(yaw_change_deg, true)
    }

    /// One agent step; without `with_base` the baseline is not stepped and reports the
    /// controlled farm's powers (only valid while both are the same aligned farm).
    fn advance(&mut self, yaw_change_deg: &[f64], with_base: bool) -> TwinStep {
        let n = self.agent.n_turbines();
        assert_eq!(yaw_change_deg.len(), n, "one yaw change per turbine");
        let step_base = with_base && self.base_frozen.is_none();
        let mut budget = yaw_change_deg.to_vec();
        let mut sums = vec![[0.0f64; 5]; n];
        for _ in 0..self.sub_steps {
            self.agent.apply_yaw_budget(&mut budget);
            self.agent.step();
            if step_base {
                self.step_base();
            }
            let base = if with_base { &self.base } else { &self.agent };
            for (i, s) in sums.iter_mut().enumerate() {
                let st = self.agent.state(i);
                s[0] += st.ws;
                s[1] += st.wd_deg;
                s[2] += st.yaw_deg;
                s[3] += st.power;
                s[4] += base.power(i);
            }
        }
        let base = if with_base { &self.base } else { &self.agent };
        let k = self.sub_steps as f64;
        let mut base_powers: Vec<(f64, f64)> =
            (0..n).map(|i| (sums[i][4] / k, base.power(i))).collect();
        if with_base {
            if let Some(frozen) = &self.base_frozen {
                base_powers.clone_from(frozen);
            } else if self.config.freeze_stationary_baseline && !self.farms_part {
                self.note_baseline(&base_powers);
            }
        }
        let turbines: Vec<TurbineStep> = sums
            .iter()
            .enumerate()
            .map(|(i, s)| TurbineStep {
                ws_mean: s[0] / k,
                wd_mean: s[1] / k,
                yaw_mean: s[2] / k,
                power_mean: s[3] / k,
                base_power_mean: base_powers[i].0,
                last: self.agent.state(i),
                base_power_last: base_powers[i].1,
                own_yaw_deg: self.agent.own_yaw_deg(i),
            })
            .collect();
        let farm_power_mean = turbines.iter().map(|t| t.power_mean).sum();
        let base_farm_power_mean = turbines.iter().map(|t| t.base_power_mean).sum();
        self.window.push(farm_power_mean, base_farm_power_mean);
        self.steps += 1;
        TwinStep {
            turbines,
            farm_power_mean,
            base_farm_power_mean,
            reward: self.window.reward(),
        }
    }

    /// One DWM step of the baseline farm; where the farms may part its tracker first turns
    /// each nacelle toward its target at the actuator rate ([`BaselineTracker`]: `Global` is
    /// a no-op in the wind frame, where the baseline's misalignment stays 0).
    fn step_base(&mut self) {
        if self.farms_part {
            let n = self.base.n_turbines();
            self.base_target.resize(n, 0.0);
            if self.config.baseline_tracker == BaselineTracker::Local {
                for (i, t) in self.base_target.iter_mut().enumerate() {
                    let [u, v, _] = self.base.rotor_velocity(i);
                    *t = (v / u).atan().to_degrees();
                }
            }
            self.base.yaw_toward(&self.base_target);
        }
        self.base.step();
    }

    /// Count bit-identical repeats of the baseline's powers; freeze it once they outlast a
    /// full renewal of its particle trains (plus a margin), see
    /// [`TwinConfig::freeze_stationary_baseline`].
    fn note_baseline(&mut self, powers: &[(f64, f64)]) {
        if self.base_prev.as_slice() == powers {
            self.base_repeats += 1;
        } else {
            self.base_repeats = 0;
            self.base_prev = powers.to_vec();
        }
        let renewal = self.base.particles_per_turbine().div_ceil(self.sub_steps) + 2;
        if self.base_repeats >= renewal {
            self.base_frozen = Some(self.base_prev.clone());
        }
    }

    /// Whether the baseline farm has been found stationary and is no longer simulated.
    pub fn baseline_frozen(&self) -> bool {
        self.base_frozen.is_some()
    }

    /// The controlled farm.
    pub fn agent(&self) -> &DwmFarm {
        &self.agent
    }
    /// The baseline farm (as of the step it was frozen at, if [`TwinFarm::baseline_frozen`]).
    pub fn baseline(&self) -> &DwmFarm {
        &self.base
    }
    /// The configuration.
    pub fn config(&self) -> &TwinConfig {
        &self.config
    }
    /// Agent steps taken so far, warm-up included.
    pub fn steps(&self) -> usize {
        self.steps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_timing() {
        let mut t = TwinFarm::new(
            Turbine::v80(),
            Layout::paper(80.0),
            6.5,
            270.0,
            TwinConfig::default(),
        )
        .unwrap();
        assert_eq!(t.spin_up_s(), 173.0);
        let warm = t.warm_up();
        assert_eq!(warm.len(), 11);
        // 35 DWM steps of spin-up (175 s) plus 11 agent steps of 10 s.
        assert_eq!(t.agent().time(), 285.0);
        assert_eq!(warm[10].reward, 0.0);
        assert_eq!(warm[10].turbines[1].power_mean, 0.0);
    }

    #[test]
    fn shared_warm_up_is_bit_identical_to_running_both_farms() {
        let (ws, wd) = (6.3, 268.7);
        let mut t = TwinFarm::new(
            Turbine::v80(),
            Layout::paper(80.0),
            ws,
            wd,
            TwinConfig::default(),
        )
        .unwrap();
        let warm = t.warm_up();
        let mut alone = DwmFarm::new(
            Turbine::v80(),
            Layout::paper(80.0),
            ws,
            wd,
            DwmConfig::default(),
        )
        .unwrap();
        alone.run(t.spin_up_s());
        for w in &warm {
            let mut p = [0.0; 2];
            for _ in 0..2 {
                alone.step();
                p[0] += alone.power(0);
                p[1] += alone.power(1);
            }
            assert_eq!(w.base_farm_power_mean, (p[0] / 2.0) + (p[1] / 2.0));
        }
        for _ in 0..15 {
            let s = t.step(&[2.0, -1.0]);
            alone.step();
            alone.step();
            for i in 0..2 {
                assert_eq!(s.turbines[i].base_power_last, alone.power(i));
                assert_eq!(t.baseline().rotor_velocity(i), alone.rotor_velocity(i));
            }
        }
        assert_eq!(t.baseline().time(), alone.time());
    }

    #[test]
    fn freezing_the_stationary_baseline_changes_nothing() {
        let inflows = [
            (6.1, 267.5),
            (6.5, 270.0),
            (6.9, 271.5),
            (6.23, 268.9),
            (9.0, 273.0),
        ];
        for (ws, wd) in inflows {
            let run = |freeze: bool| {
                let cfg = TwinConfig {
                    freeze_stationary_baseline: freeze,
                    ..TwinConfig::default()
                };
                let mut t =
                    TwinFarm::new(Turbine::v80(), Layout::paper(80.0), ws, wd, cfg).unwrap();
                let mut out = t.warm_up();
                for k in 0..250 {
                    let a = 2.0 * ((k as f64) * 0.13).sin();
                    out.push(t.step(&[a, -0.5 * a]));
                }
                (out, t.baseline_frozen())
            };
            let (fast, frozen) = run(true);
            let (full, never) = run(false);
            assert!(
                frozen && !never,
                "ws {ws} wd {wd}: the baseline should freeze"
            );
            assert_eq!(fast, full, "ws {ws} wd {wd}");
        }
    }

    #[test]
    fn the_local_tracker_turns_each_baseline_nacelle_toward_its_rotor_wind_at_the_yaw_rate() {
        // A 6° step far faster than the frame may turn: the tilt turns every rotor's wind.
        let layout = Layout::paper(80.0);
        let wd: Vec<f64> = (0..200)
            .map(|k| if k < 60 { 270.0 } else { 276.0 })
            .collect();
        let series = WindDirectionSeries::windgym(&wd, 5.0, &layout, 80.0).unwrap();
        let cfg = TwinConfig {
            baseline_tracker: BaselineTracker::Local,
            ..TwinConfig::default()
        };
        let rate = cfg.dwm.yaw_rate_deg_per_step;
        let mut t = TwinFarm::new_episode(Turbine::v80(), layout, 6.5, 270.0, Some(series), cfg, 0)
            .unwrap();
        let mut full_rate_moves = 0;
        for _ in 0..150 {
            for i in 0..2 {
                let before = t.baseline().yaw_deg(i);
                let [u, v, _] = t.baseline().rotor_velocity(i);
                let target = (v / u).atan().to_degrees();
                let mut probe = t.clone();
                probe.step_base();
                let moved = probe.baseline().yaw_deg(i) - before;
                assert!(moved.abs() <= rate, "moved {moved}° in one DWM step");
                assert_eq!(moved, (target - before).clamp(-rate, rate));
                if moved.abs() == rate {
                    full_rate_moves += 1;
                }
            }
            t.step_base();
            // The controlled farm never moves its nacelles by itself.
            t.agent.step();
            assert_eq!(t.agent().yaw_deg(0), 0.0);
        }
        assert!(full_rate_moves > 0, "the tilt never made the tracker slew");
        // The waked turbine follows its wake's cross-flow too: it is not at zero yaw.
        assert!(t.baseline().yaw_deg(1).abs() > 0.01);
    }

    #[test]
    fn bad_timing_is_rejected_naming_the_key() {
        let cfg = TwinConfig {
            dt_env_s: 7.0,
            ..TwinConfig::default()
        };
        let e = TwinFarm::new(Turbine::v80(), Layout::paper(80.0), 6.5, 270.0, cfg).unwrap_err();
        assert!(e.to_string().contains("dt_env_s"), "{e}");
        let e = TwinFarm::new(
            Turbine::v80(),
            Layout::paper(80.0),
            -1.0,
            270.0,
            TwinConfig::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("`ws`"), "{e}");
    }
}
