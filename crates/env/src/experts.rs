//! Expert protagonists (docs/decisions.md#pywake-expert): hand-made controllers that read the
//! step's sensed readings and the true yaw of their own actuators from the [`StepInfo`] and return
//! an action.
//!
//! Both realise a yaw setpoint the same way WindGym's "yaw" action method does: move toward it
//! at the full rate, a = clip((γ* − γ)/Δγ_max, −1, 1), with γ the true current yaw misalignment
//! (relative to the true wind direction — the actuator knows where it points) and Δγ_max the
//! yaw change of a full action (2° per agent step).

use crate::farm_env::StepInfo;
use crate::observation::Signal;
use physics::steady::{Inflow, SerialRefine, SteadyFarm, SteadyWakeModel};
use physics::{Layout, Turbine};

/// A controller that acts from the step's information (sensed readings, own yaw).
pub trait Expert: Send {
    /// A short name for reports.
    fn name(&self) -> &str;
    /// Write the action for the step described by `info` (one entry per turbine).
    fn act(&mut self, info: &StepInfo, action: &mut [f32]);
}

/// Move toward `setpoint` at the full rate (see the module docs).
fn track(setpoint: &[f64], info: &StepInfo, max_change_deg: f64, action: &mut [f32]) {
    for ((a, &target), state) in action.iter_mut().zip(setpoint).zip(&info.last) {
        *a = ((target - state.yaw_deg) / max_change_deg).clamp(-1.0, 1.0) as f32;
    }
}

/// Zero offsets: every turbine stays aligned with the wind, which is exactly the baseline farm,
/// so its gain is 0 by construction.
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
        track(&self.zeros, info, self.max_change_deg, action);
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
        track(&self.setpoint, info, self.max_change_deg, action);
    }
}
