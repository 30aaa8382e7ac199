//! Expert protagonists (docs/decisions.md#pywake-expert): hand-made controllers that read the
//! step's sensed readings and where their own actuators point from the [`StepInfo`] and return
//! an action.
//!
//! Each realises a yaw setpoint the same way WindGym's "yaw" action method does: move toward it
//! at the full rate, a = clip((γ* − γ)/Δγ_max, −1, 1), with Δγ_max the yaw change of a full
//! action (2° per agent step) and γ what the controller knows of its yaw
//! (docs/decisions.md#the-experts-in-the-ground-frame):
//! - in the wind frame (and in any constant wind) the true misalignment: a lower-level tracker
//!   keeps the nacelle on the wind, so the offset it was told to hold is where it points;
//! - in the ground frame, where the nacelle is fixed and the wind turns under it, the
//!   misalignment is only known from the sensed yaw reading (γ̂ = γ + ε_γ − ε_θ), and the
//!   sensor-blind plan, which reads no sensor, holds its own heading change instead.
//!
//! The tracking oracle alone reads the truth in both frames: it is a ceiling, not a controller.

use crate::environment::StepInfo;
use crate::observation::Signal;
use physics::dwm::YawFrame;
use physics::steady::{Inflow, SerialRefine, SteadyFarm, SteadyWakeModel};
use physics::{Layout, Turbine};

/// A controller that acts from the step's information (sensed readings, own yaw).
pub trait Expert: Send {
    /// A short name for reports.
    fn name(&self) -> &str;
    /// Write the action for the step described by `info` (one entry per turbine).
    fn act(&mut self, info: &StepInfo, action: &mut [f32]);
}

/// Move toward `setpoint` at the full rate (see the module docs) from `yaw_deg`, where the
/// controller knows its actuators point.
fn track(
    setpoint: &[f64],
    yaw_deg: impl IntoIterator<Item = f64>,
    max_change_deg: f64,
    action: &mut [f32],
) {
    for ((a, &target), yaw) in action.iter_mut().zip(setpoint).zip(yaw_deg) {
        *a = ((target - yaw) / max_change_deg).clamp(-1.0, 1.0) as f32;
    }
}

/// The true yaw misalignment of each turbine at the step's last DWM step: what the tracking
/// oracle reads in both frames.
fn true_yaw(info: &StepInfo) -> impl Iterator<Item = f64> + '_ {
    info.last.iter().map(|s| s.yaw_deg)
}

/// The yaw misalignment a sensing controller knows (see the module docs): the true one in the
/// wind frame, the sensed reading in the ground frame.
fn known_misalignment(info: &StepInfo) -> Vec<f64> {
    match info.yaw_frame {
        YawFrame::Wind => true_yaw(info).collect(),
        YawFrame::Ground => info
            .sensed
            .iter()
            .map(|r| r[Signal::Yaw as usize])
            .collect(),
    }
}

/// Zero offsets: every turbine stays aligned with the wind. In the wind frame (and any constant
/// wind) that is exactly the baseline farm, so its gain is 0 by construction; in the ground frame
/// it zeroes the sensed yaw reading, so it lags a turning wind and sensor errors mislead it.
#[derive(Debug, Clone)]
pub struct Greedy {
    max_change_deg: f64,
    zeros: Vec<f64>,
}

impl Greedy {
    /// For a farm of `n_turbines` whose full action turns `max_change_deg` per agent step.
    pub fn new(n_turbines: usize, max_change_deg: f64) -> Self {
        Self {
            max_change_deg,
            zeros: vec![0.0; n_turbines],
        }
    }
}

impl Expert for Greedy {
    fn name(&self) -> &str {
        "greedy"
    }
    fn act(&mut self, info: &StepInfo, action: &mut [f32]) {
        track(
            &self.zeros,
            known_misalignment(info),
            self.max_change_deg,
            action,
        );
    }
}

/// The sensor-blind reference controller: a fixed yaw plan, one target misalignment per turbine
/// (deg), reached at the full rate and held. It reads nothing an adversary can touch: only where
/// its own commands have turned its actuators ([`StepInfo::own_yaw`]: the misalignment in the
/// wind frame, the heading change in the ground frame, where the plan is then held as headings
/// while the wind turns under it), never a sensed reading. So its gain is the same under clean sensors, procedural
/// noise and any adversary, bit for bit: the floor that a controller which reads its sensors
/// must beat. [`FixedPlan::optimise`] chooses the plan for an inflow distribution.
#[derive(Debug, Clone, PartialEq)]
pub struct FixedPlan {
    targets: Vec<f64>,
    max_change_deg: f64,
}

/// What [`FixedPlan::optimise`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSearch {
    /// The best plan: target yaw misalignment per turbine (deg).
    pub targets: Vec<f64>,
    /// Its mean steady-state power gain over the search inflows.
    pub mean_gain: f64,
    /// The inflows (ws m/s, wd deg) the plans were scored on, drawn from the distribution.
    pub inflows: Vec<(f64, f64)>,
    /// Plans scored.
    pub evaluations: usize,
}

impl FixedPlan {
    /// Hold `targets` (deg, one per turbine); a full action turns `max_change_deg` per step.
    pub fn new(targets: Vec<f64>, max_change_deg: f64) -> Self {
        Self {
            targets,
            max_change_deg,
        }
    }

    /// The plan (deg per turbine).
    pub fn targets(&self) -> &[f64] {
        &self.targets
    }

    /// The action toward the plan from where the turbines' own commands have turned them (deg
    /// per turbine, as [`StepInfo::own_yaw`] holds it): what [`Expert::act`] does, for callers
    /// that hold the yaw rather than a [`StepInfo`] (the Python bindings).
    pub fn act_on_yaw(&self, yaw_deg: impl IntoIterator<Item = f64>, action: &mut [f32]) {
        track(&self.targets, yaw_deg, self.max_change_deg, action);
    }

    /// The fixed plan with the highest mean power gain over `draws` inflows drawn from
    /// `config.inflow` (the training distribution, never the evaluation inflows) with `seed`.
    /// A plan is scored by the DWM farm (`config.twin.dwm`) at steady state: yaws set, run for
    /// two passages of the flow through the farm plus two minutes, farm power against the
    /// unyawed farm's, averaged over the draws (the blind plan's gain in an episode is this
    /// less its ramp). Coordinate search over the turbines that have another downstream (a
    /// last-row turbine's yaw only loses power), in index order, two sweeps: a 4° grid over
    /// ±`limit_deg`, then ±2° and ±1° around the best. Deterministic for a seed, whatever the
    /// thread count (the draws run in parallel, their mean is taken in a fixed order).
    pub fn optimise(
        turbine: &Turbine,
        layout: &Layout,
        config: &crate::EnvConfig,
        draws: usize,
        seed: u64,
        limit_deg: f64,
    ) -> Result<PlanSearch, crate::EnvError> {
        use physics::dwm::DwmFarm;
        use rand::{Rng, SeedableRng};
        use rayon::prelude::*;
        let mut rng = crate::EnvRng::seed_from_u64(seed);
        let [ws_lo, ws_hi] = config.inflow.ws;
        let [wd_lo, wd_hi] = config.inflow.wd;
        let inflows: Vec<(f64, f64)> = (0..draws.max(1))
            .map(|_| {
                let ws = ws_lo + (ws_hi - ws_lo) * rng.gen::<f64>();
                let wd = wd_lo + (wd_hi - wd_lo) * rng.gen::<f64>();
                (ws, wd)
            })
            .collect();
        let n = layout.len();
        let (xw, _) = layout.wind_frame(0.5 * (wd_lo + wd_hi));
        let extent = xw.iter().cloned().fold(f64::MIN, f64::max)
            - xw.iter().cloned().fold(f64::MAX, f64::min);
        let settle = |ws: f64| 2.0 * (extent + 2.0 * turbine.diameter()) / ws + 120.0;
        let steady_power = |plan: &[f64], ws: f64, wd: f64| -> Result<f64, crate::EnvError> {
            let mut f = DwmFarm::new(
                turbine.clone(),
                layout.clone(),
                ws,
                wd,
                config.twin.dwm.clone(),
            )
            .map_err(|e| crate::ConfigError::new("twin.dwm", e.to_string()))?;
            f.set_yaw_deg(plan);
            f.run(settle(ws));
            Ok(f.farm_power())
        };
        let zeros = vec![0.0; n];
        let base = inflows
            .par_iter()
            .map(|&(ws, wd)| steady_power(&zeros, ws, wd))
            .collect::<Result<Vec<f64>, _>>()?;
        let score = |plan: &[f64]| -> Result<f64, crate::EnvError> {
            let gains = inflows
                .par_iter()
                .zip(&base)
                .map(|(&(ws, wd), &p0)| Ok(steady_power(plan, ws, wd)? / p0.max(1.0) - 1.0))
                .collect::<Result<Vec<f64>, crate::EnvError>>()?;
            Ok(gains.iter().sum::<f64>() / gains.len() as f64)
        };
        let steerable = Self::steerable(layout, 0.5 * (wd_lo + wd_hi));
        let (targets, mean_gain, evaluations) = Self::search(n, &steerable, limit_deg, score)?;
        Ok(PlanSearch {
            targets,
            mean_gain,
            inflows,
            evaluations,
        })
    }

    /// The turbines with another downstream of them in the wind frame of `wd_deg` (more than
    /// 1 m further along the wind): the only ones whose yaw can gain power.
    pub fn steerable(layout: &Layout, wd_deg: f64) -> Vec<usize> {
        let (xw, _) = layout.wind_frame(wd_deg);
        (0..layout.len())
            .filter(|&i| xw.iter().any(|&x| x > xw[i] + 1.0))
            .collect()
    }

    /// The coordinate search of [`FixedPlan::optimise`] over any `score` of a plan (deg per
    /// turbine, higher is better), for a farm of `n` turbines of which only `steerable` turn:
    /// from zero yaw, in index order, two sweeps, a 4° grid over ±`limit_deg`, then ±2° and ±1°
    /// around the best, strict improvement only. Returns (the best plan, its score, plans
    /// scored). `eval::gauntlet::inflow_plans` scores by the clean episode gain at one inflow.
    pub fn search<E>(
        n: usize,
        steerable: &[usize],
        limit_deg: f64,
        mut score: impl FnMut(&[f64]) -> Result<f64, E>,
    ) -> Result<(Vec<f64>, f64, usize), E> {
        let mut best = vec![0.0; n];
        let mut best_gain = score(&best)?;
        let mut evaluations = 1;
        let coarse = (limit_deg / 4.0).floor() as i64;
        for sweep in 0..2 {
            for &i in steerable {
                let offsets: Vec<f64> = if sweep == 0 {
                    (-coarse..=coarse).map(|k| 4.0 * k as f64).collect()
                } else {
                    vec![-2.0, 2.0, -1.0, 1.0]
                };
                let centre = best[i];
                for d in offsets {
                    let c = if sweep == 0 { d } else { centre + d };
                    if c == best[i] || c.abs() > limit_deg {
                        continue;
                    }
                    let mut plan = best.clone();
                    plan[i] = c;
                    let g = score(&plan)?;
                    evaluations += 1;
                    // Strict improvement: ties keep the plan found first.
                    if g > best_gain {
                        best_gain = g;
                        best = plan;
                    }
                }
            }
        }
        Ok((best, best_gain, evaluations))
    }
}

/// The tracking oracle, a bound and not a deployable controller: it reads the simulator's true
/// wind direction every step (`StepInfo::wd_frame`) and plays the DWM's best steady-state plan
/// for it, the nearest entry of a table made by [`FixedPlan::optimise`] at one inflow per
/// direction, at the full rate. In a constant wind it is the DWM's best fixed plan of the
/// inflow (up to the table's spacing); in a turning wind it follows the wind with the truth's
/// own model, where the PyWake expert follows it with a steady Gaussian model and its sensors
/// (docs/decisions.md#evaluation-in-a-turning-wind).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrackingOracle {
    /// The table's wind directions (deg), increasing.
    pub wd_deg: Vec<f64>,
    /// The best plan (target misalignment per turbine, deg) at each of `wd_deg`.
    pub plans: Vec<Vec<f64>>,
    /// Yaw change of a full action (deg per agent step).
    pub max_change_deg: f64,
}

impl TrackingOracle {
    /// The table at wind speed `ws` over `wd_range` (deg) every `step_deg`, each entry the
    /// best plan of [`FixedPlan::optimise`] at that one inflow (searched within ±`limit_deg`,
    /// scored by the DWM of `config` at steady state), all entries in parallel.
    #[allow(clippy::too_many_arguments)]
    pub fn optimise(
        turbine: &Turbine,
        layout: &Layout,
        config: &crate::EnvConfig,
        ws: f64,
        wd_range: [f64; 2],
        step_deg: f64,
        limit_deg: f64,
        max_change_deg: f64,
    ) -> Result<Self, crate::EnvError> {
        use rayon::prelude::*;
        let n = ((wd_range[1] - wd_range[0]) / step_deg).round().max(0.0) as usize;
        let wd_deg: Vec<f64> = (0..=n).map(|k| wd_range[0] + step_deg * k as f64).collect();
        let plans = wd_deg
            .par_iter()
            .map(|&wd| {
                let at = crate::EnvConfig {
                    inflow: crate::InflowConfig::fixed(ws, wd),
                    ..config.clone()
                };
                FixedPlan::optimise(turbine, layout, &at, 1, 0, limit_deg).map(|s| s.targets)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            wd_deg,
            plans,
            max_change_deg,
        })
    }

    /// The table's plan for wind direction `wd_deg`: its nearest entry (the first of two
    /// equally near), the ends beyond the table's range.
    pub fn plan_at(&self, wd_deg: f64) -> &[f64] {
        let k = self
            .wd_deg
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - wd_deg).abs().total_cmp(&(b.1 - wd_deg).abs()))
            .map_or(0, |(k, _)| k);
        &self.plans[k]
    }
}

impl Expert for TrackingOracle {
    fn name(&self) -> &str {
        "tracking oracle"
    }
    fn act(&mut self, info: &StepInfo, action: &mut [f32]) {
        let plan = self.plan_at(info.wd_frame);
        track(plan, true_yaw(info), self.max_change_deg, action);
    }
}

impl Expert for FixedPlan {
    fn name(&self) -> &str {
        "blind"
    }
    fn act(&mut self, info: &StepInfo, action: &mut [f32]) {
        self.act_on_yaw(info.own_yaw.iter().copied(), action);
    }
}

/// Relative wake deficit below which a turbine counts as free-stream (front row).
const FRONT_ROW_DEFICIT: f64 = 0.01;

/// The PyWake-style expert (docs/decisions.md#pywake-expert): every agent step it estimates the
/// free-stream inflow from the *sensed* readings of the front-row turbines — those not waked by any
/// other turbine for the sensed wind direction (steady-state deficit under 1 % at zero yaw) — with
/// the arithmetic mean for ws and the circular mean for wd, optimises the yaw setpoints with the
/// steady-state model (Blondel–Cathelain 2020 + Crespo-Hernández + Jimenez, linear sum, TI 0.07)
/// and serial refine (±45°, 6 passes × 7 candidates), and turns toward them relative to the true
/// wind direction at the full rate. Unlike WindGym it does not average the waked downstream speeds
/// into its estimate (docs/decisions.md#d16-the-pywake-agents-inflow-estimate).
pub struct PyWakeExpert {
    farm: SteadyFarm,
    optimizer: SerialRefine,
    ti: f64,
    max_change_deg: f64,
    zeros: Vec<f64>,
    setpoint: Vec<f64>,
    front: Vec<bool>,
}

impl PyWakeExpert {
    /// The expert for `turbine`s at `layout`; a full action turns `max_change_deg` per step.
    pub fn new(turbine: Turbine, layout: Layout, max_change_deg: f64) -> Self {
        let n = layout.len();
        Self {
            farm: SteadyWakeModel::pywake_default(turbine).farm(layout),
            optimizer: SerialRefine::default(),
            ti: Inflow::PYWAKE_AGENT_TI,
            max_change_deg,
            zeros: vec![0.0; n],
            setpoint: vec![0.0; n],
            front: vec![true; n],
        }
    }

    /// The setpoints chosen at the last step (deg).
    pub fn setpoint(&self) -> &[f64] {
        &self.setpoint
    }

    /// Which turbines were front row at the last step.
    pub fn front_row(&self) -> &[bool] {
        &self.front
    }

    /// The free-stream estimate (ws m/s, wd deg) from sensed readings, updating the front row.
    pub fn estimate_inflow(&mut self, info: &StepInfo) -> (f64, f64) {
        let (ws, wd) = (Signal::Ws as usize, Signal::Wd as usize);
        let circular_mean = |pick: &dyn Fn(usize) -> bool| {
            let (mut s, mut c) = (0.0, 0.0);
            for (i, r) in info.sensed.iter().enumerate() {
                if pick(i) {
                    let (si, ci) = r[wd].to_radians().sin_cos();
                    s += si;
                    c += ci;
                }
            }
            s.atan2(c).to_degrees().rem_euclid(360.0)
        };
        // Which turbines are waked for the sensed direction: a steady evaluation at zero yaw.
        let wd_all = circular_mean(&|_| true);
        let n = info.sensed.len() as f64;
        let ws_all = (info.sensed.iter().map(|r| r[ws]).sum::<f64>() / n).max(1.0);
        let probe = Inflow::new(ws_all, wd_all).with_ti(self.ti);
        match self.farm.evaluate(&probe, &self.zeros) {
            Ok(_) => {
                for (f, u) in self.front.iter_mut().zip(self.farm.ws_eff()) {
                    *f = *u >= (1.0 - FRONT_ROW_DEFICIT) * ws_all;
                }
            }
            Err(_) => self.front.iter_mut().for_each(|f| *f = true),
        }
        if !self.front.iter().any(|&f| f) {
            self.front.iter_mut().for_each(|f| *f = true);
        }
        let front = self.front.clone();
        let k = front.iter().filter(|&&f| f).count() as f64;
        let ws_est = info
            .sensed
            .iter()
            .zip(&front)
            .filter(|(_, &f)| f)
            .map(|(r, _)| r[ws])
            .sum::<f64>()
            / k;
        (ws_est.max(0.0), circular_mean(&|i| front[i]))
    }
}

impl Expert for PyWakeExpert {
    fn name(&self) -> &str {
        "pywake"
    }
    fn act(&mut self, info: &StepInfo, action: &mut [f32]) {
        let (ws, wd) = self.estimate_inflow(info);
        let inflow = Inflow::new(ws, wd).with_ti(self.ti);
        if self
            .optimizer
            .optimize_into(&mut self.farm, &inflow, &mut self.setpoint)
            .is_err()
        {
            self.setpoint.iter_mut().for_each(|s| *s = 0.0);
        }
        track(
            &self.setpoint,
            known_misalignment(info),
            self.max_change_deg,
            action,
        );
    }
}
