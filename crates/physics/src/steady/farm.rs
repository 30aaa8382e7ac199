//! PropagateDownwind over a layout: the allocation-free evaluator of a [`SteadyWakeModel`].

use super::{Inflow, SteadyError, SteadyWakeModel, WakeOffset, WakeSource};
use crate::Layout;

/// A [`SteadyWakeModel`] bound to a layout, with every buffer it needs allocated once, so that
/// [`evaluate`](Self::evaluate) does not allocate: the yaw optimiser calls it 75 times per decision
/// (docs/physics.md#steady-state-serial-refine-yaw-optimiser).
///
/// The algorithm is PyWake's PropagateDownwind (docs/physics.md#steady-state-the-wind-farm-model):
/// turbines are visited in order of downwind position for the wind direction; each gets
/// WS_eff = WS − ⊕ deficits and TI_eff = ⊕(TI, added TIs) from the turbines already visited, then
/// its yawed CT, and then sheds its wake (deflected, rotor-centre deficit and added TI) onto every
/// turbine after it. Distances follow PyWake's `site/distance.py` convention: with ϑ = 90° − wd and
/// Δ = destination − source, dw = −cos ϑ·Δx − sin ϑ·Δy and hcw = sin ϑ·Δx − cos ϑ·Δy
/// (+hcw is to the left looking downstream).
///
/// The wind-direction geometry (distances and order) is cached and recomputed only when the
/// direction changes.
#[derive(Debug, Clone)]
pub struct SteadyFarm {
    model: SteadyWakeModel,
    layout: Layout,
    /// Wind direction (deg) the geometry below belongs to; NaN before the first evaluation.
    geometry_wd: f64,
    /// Turbine indices, most upstream first.
    order: Vec<usize>,
    /// Pairwise offsets, `[source * n + destination]` (m).
    dw: Vec<f64>,
    hcw: Vec<f64>,
    dh: Vec<f64>,
    yaw_rad: Vec<f64>,
    ws_eff: Vec<f64>,
    ti_eff: Vec<f64>,
    ct: Vec<f64>,
    power: Vec<f64>,
    farm_power: f64,
    /// Deficits received, `[destination * n + k]`, the first `n_parts[destination]` valid.
    deficit_parts: Vec<f64>,
    /// Ambient TI then added TIs received, `[destination * (n + 1) + k]`.
    ti_parts: Vec<f64>,
    n_parts: Vec<usize>,
    /// Scratch for the yaw optimiser (turbine order and candidate yaws, deg).
    pub(crate) opt_order: Vec<usize>,
    pub(crate) opt_yaw_deg: Vec<f64>,
}

/// Per-turbine results of one evaluation (owned copy of a [`SteadyFarm`]'s outputs).
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyResult {
    /// Effective (rotor-centre) wind speed per turbine (m/s).
    pub ws_eff: Vec<f64>,
    /// Effective turbulence intensity per turbine.
    pub ti_eff: Vec<f64>,
    /// Yawed thrust coefficient per turbine.
    pub ct: Vec<f64>,
    /// Power per turbine (W).
    pub power: Vec<f64>,
    /// Sum of `power` (W).
    pub farm_power: f64,
}

impl SteadyFarm {
    /// Bind `model` to `layout` and allocate all buffers.
    pub fn new(model: SteadyWakeModel, layout: Layout) -> Self {
        let n = layout.len();
        Self {
            model,
            layout,
            geometry_wd: f64::NAN,
            order: (0..n).collect(),
            dw: vec![0.0; n * n],
            hcw: vec![0.0; n * n],
            dh: vec![0.0; n * n],
            yaw_rad: vec![0.0; n],
            ws_eff: vec![0.0; n],
            ti_eff: vec![0.0; n],
            ct: vec![0.0; n],
            power: vec![0.0; n],
            farm_power: 0.0,
            deficit_parts: vec![0.0; n * n],
            ti_parts: vec![0.0; n * (n + 1)],
            n_parts: vec![0; n],
            opt_order: (0..n).collect(),
            opt_yaw_deg: vec![0.0; n],
        }
    }

    /// Number of turbines.
    pub fn len(&self) -> usize {
        self.layout.len()
    }
    /// Always false: a layout has at least one turbine.
    pub fn is_empty(&self) -> bool {
        self.layout.is_empty()
    }
    /// The wake model.
    pub fn model(&self) -> &SteadyWakeModel {
        &self.model
    }
    /// The layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Evaluate the farm for `inflow` with yaw misalignments `yaw_deg` (degrees, one per turbine;
    /// γ > 0 deflects the wake to the right looking downstream, docs/physics.md#conventions).
    /// Returns the farm power (W); the per-turbine values are then in [`ws_eff`](Self::ws_eff),
    /// [`ti_eff`](Self::ti_eff), [`ct`](Self::ct) and [`power`](Self::power).
    pub fn evaluate(&mut self, inflow: &Inflow, yaw_deg: &[f64]) -> Result<f64, SteadyError> {
        inflow.validate()?;
        self.check_yaw(yaw_deg)?;
        for (r, d) in self.yaw_rad.iter_mut().zip(yaw_deg) {
            *r = d.to_radians();
        }
        Ok(self.propagate(inflow))
    }

    /// As [`evaluate`](Self::evaluate) with yaw in radians.
    pub fn evaluate_rad(&mut self, inflow: &Inflow, yaw_rad: &[f64]) -> Result<f64, SteadyError> {
        inflow.validate()?;
        self.check_yaw(yaw_rad)?;
        self.yaw_rad.copy_from_slice(yaw_rad);
        Ok(self.propagate(inflow))
    }

    /// Evaluation for the optimiser: inputs already validated, yaw (deg) in `opt_yaw_deg`.
    pub(crate) fn evaluate_opt_yaw(&mut self, inflow: &Inflow) -> f64 {
        for (r, d) in self.yaw_rad.iter_mut().zip(&self.opt_yaw_deg) {
            *r = d.to_radians();
        }
        self.propagate(inflow)
    }

    fn check_yaw(&self, yaw: &[f64]) -> Result<(), SteadyError> {
        if yaw.len() != self.len() {
            return Err(SteadyError::YawLength {
                expected: self.len(),
                got: yaw.len(),
            });
        }
        if let Some(index) = yaw.iter().position(|v| !v.is_finite()) {
            return Err(SteadyError::NonFiniteYaw { index });
        }
        Ok(())
    }

    /// Effective wind speed per turbine (m/s) of the last evaluation.
    pub fn ws_eff(&self) -> &[f64] {
        &self.ws_eff
    }
    /// Effective TI per turbine of the last evaluation.
    pub fn ti_eff(&self) -> &[f64] {
        &self.ti_eff
    }
    /// Yawed CT per turbine of the last evaluation.
    pub fn ct(&self) -> &[f64] {
        &self.ct
    }
    /// Power per turbine (W) of the last evaluation.
    pub fn power(&self) -> &[f64] {
        &self.power
    }
    /// Farm power (W) of the last evaluation.
    pub fn farm_power(&self) -> f64 {
        self.farm_power
    }
    /// Turbine indices from most upstream to most downstream for the last wind direction.
    pub fn downwind_order(&self) -> &[usize] {
        &self.order
    }

    /// An owned copy of the last evaluation's outputs.
    pub fn result(&self) -> SteadyResult {
        SteadyResult {
            ws_eff: self.ws_eff.clone(),
            ti_eff: self.ti_eff.clone(),
            ct: self.ct.clone(),
            power: self.power.clone(),
            farm_power: self.farm_power,
        }
    }

    /// Pairwise wind-frame offsets and the downwind order for `wd_deg`
    /// (docs/physics.md#steady-state-the-wind-farm-model).
    fn set_geometry(&mut self, wd_deg: f64) {
        if self.geometry_wd == wd_deg {
            return;
        }
        let n = self.len();
        let (sin_t, cos_t) = (90.0 - wd_deg).to_radians().sin_cos();
        let (x, y) = (self.layout.x(), self.layout.y());
        for i in 0..n {
            for j in 0..n {
                let (dx, dy) = (x[j] - x[i], y[j] - y[i]);
                self.dw[i * n + j] = -cos_t * dx - sin_t * dy;
                self.hcw[i * n + j] = sin_t * dx - cos_t * dy;
                self.dh[i * n + j] = 0.0; // one turbine type: equal hub heights
            }
        }
        // Sort by downwind coordinate; exact ties (e.g. a grid's columns) by crosswind
        // coordinate so the result does not depend on the input order.
        let downwind = |k: usize| -cos_t * x[k] - sin_t * y[k];
        let crosswind = |k: usize| sin_t * x[k] - cos_t * y[k];
        self.order.sort_unstable_by(|&a, &b| {
            downwind(a)
                .total_cmp(&downwind(b))
                .then(crosswind(a).total_cmp(&crosswind(b)))
        });
        self.geometry_wd = wd_deg;
    }

    /// PropagateDownwind (docs/physics.md#steady-state-the-wind-farm-model) with the current
    /// `yaw_rad`.
    fn propagate(&mut self, inflow: &Inflow) -> f64 {
        self.set_geometry(inflow.wd_deg);
        let n = self.len();
        let m = &self.model;
        let turbine = &m.turbine;
        let diameter = turbine.diameter();
        self.n_parts.fill(0);
        let mut total = 0.0;
        for k in 0..n {
            let i = self.order[k];
            let received = self.n_parts[i];
            let deficit = m
                .deficit_superposition
                .combine(&self.deficit_parts[i * n..i * n + received]);
            // PyWake leaves a negative speed when many wakes overlap; floor it at 0 so deficits
            // and power stay physical. A deficit that rounds to a hair below 0 (the
            // super-Gaussian's C is a difference of nearly equal terms far off the centreline)
            // must not lift the speed above the free stream either.
            let ws_i = (inflow.ws - deficit).clamp(0.0, inflow.ws);
            let ti_row = i * (n + 1);
            self.ti_parts[ti_row] = inflow.ti;
            let ti_i = m
                .turbulence_superposition
                .combine(&self.ti_parts[ti_row..ti_row + 1 + received]);
            let yaw = self.yaw_rad[i];
            let ct_i = turbine.ct(ws_i, yaw);
            let p_i = turbine.power(ws_i, yaw);
            self.ws_eff[i] = ws_i;
            self.ti_eff[i] = ti_i;
            self.ct[i] = ct_i;
            self.power[i] = p_i;
            total += p_i;
            let source = WakeSource {
                diameter,
                ws_ambient: inflow.ws,
                ws_eff: ws_i,
                ti_ambient: inflow.ti,
                ti_eff: ti_i,
                ct: ct_i,
                yaw,
            };
            for &j in &self.order[k + 1..] {
                let straight = WakeOffset {
                    dw: self.dw[i * n + j],
                    hcw: self.hcw[i * n + j],
                    dh: self.dh[i * n + j],
                };
                let at = m.deflection.deflect(&source, &straight);
                let sample = m.deficit.evaluate(&source, &at);
                let added = m
                    .turbulence
                    .added_ti(&source, &at, sample.wake_radius, diameter);
                let c = self.n_parts[j];
                self.deficit_parts[j * n + c] = sample.deficit;
                self.ti_parts[j * (n + 1) + 1 + c] = added;
                self.n_parts[j] = c + 1;
            }
        }
        self.farm_power = total;
        total
    }
}
