//! Serial-refine yaw optimisation, as WindGym's `PyWakeAgent` does it
//! (docs/physics.md#steady-state-serial-refine-yaw-optimiser).

use super::{Inflow, SteadyError, SteadyFarm};

/// WindGym's `PyWakeAgent` defaults (docs/physics.md#steady-state-serial-refine-yaw-optimiser):
/// yaw_max 45°, 6 passes, 7 candidates, and a +0.001° wind-direction nudge that breaks the ±γ
/// symmetry at exact alignment.
const YAW_MAX_DEG: f64 = 45.0;
/// See [`YAW_MAX_DEG`].
const PASSES: usize = 6;
/// See [`YAW_MAX_DEG`].
const CANDIDATES: usize = 7;
/// See [`YAW_MAX_DEG`].
const WD_TIE_BREAK_DEG: f64 = 0.001;

/// Serial-refine (coordinate-wise, shrinking-window) search for the yaw setpoints that maximise the
/// steady-state farm power (docs/physics.md#steady-state-serial-refine-yaw-optimiser):
///
/// 1. evaluate at wd + `wd_tie_break_deg`, starting from γ = 0 everywhere;
/// 2. visit turbines upstream first, by x·cos ϑ' + y·sin ϑ' with ϑ' = (270° − wd) mod 360°;
/// 3. in pass s = 0 … passes−1, try offsets linspace(−R_s, R_s, candidates) with
///    R_s = yaw_max/2^s on each turbine in turn (the others fixed), and keep the best only if
///    it is strictly better than the current farm power;
/// 4. clip the result to ±yaw_max.
///
/// The zero offset is not re-evaluated (it reproduces the current power exactly, and the
/// strict-improvement rule means it never wins), so the search costs
/// 1 + passes·(candidates−1)·N evaluations instead of WindGym's 1 + passes·candidates·N, with
/// identical results; two more report the powers at the requested (un-nudged) direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SerialRefine {
    /// Half-width of the first pass's window and the final clip (deg).
    pub yaw_max_deg: f64,
    /// Number of refinement passes; each halves the window.
    pub passes: usize,
    /// Candidates per turbine and pass, evenly spaced over the window (≥ 2).
    pub candidates: usize,
    /// Added to the wind direction while searching (deg).
    pub wd_tie_break_deg: f64,
}

impl Default for SerialRefine {
    /// WindGym's `PyWakeAgent` settings (docs/physics.md#steady-state-serial-refine-yaw-optimiser).
    fn default() -> Self {
        Self {
            yaw_max_deg: YAW_MAX_DEG,
            passes: PASSES,
            candidates: CANDIDATES,
            wd_tie_break_deg: WD_TIE_BREAK_DEG,
        }
    }
}

/// The powers that go with optimised setpoints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimizedPower {
    /// Farm power at the setpoints (W) at the requested wind direction (as the reference
    /// `pywake_agent_setpoints.csv` reports it).
    pub power: f64,
    /// Farm power with every turbine aligned (W) at the requested wind direction.
    pub power_zero_yaw: f64,
    /// The maximised objective: farm power at the setpoints at wd + tie-break (W), the value
    /// docs/physics.md#c4-serial-refine-optima tabulates.
    pub objective: f64,
    /// Number of farm evaluations made.
    pub evaluations: usize,
}

/// Optimised setpoints and their powers.
#[derive(Debug, Clone, PartialEq)]
pub struct YawOptimum {
    /// Yaw setpoint per turbine (deg), within ±yaw_max.
    pub yaw_deg: Vec<f64>,
    /// Farm power at `yaw_deg` (W) at the requested wind direction.
    pub power: f64,
    /// Farm power at zero yaw (W) at the requested wind direction.
    pub power_zero_yaw: f64,
    /// Farm power at `yaw_deg` at wd + tie-break (W), the value the search maximised.
    pub objective: f64,
    /// Number of farm evaluations made.
    pub evaluations: usize,
}

impl YawOptimum {
    /// Relative gain of the optimum over zero yaw (0.082 = +8.2 %); 0 if the aligned farm makes
    /// no power.
    pub fn gain(&self) -> f64 {
        if self.power_zero_yaw > 0.0 {
            self.power / self.power_zero_yaw - 1.0
        } else {
            0.0
        }
    }
}

impl SerialRefine {
    /// Optimise the yaw of every turbine of `farm` for `inflow` (allocates the result).
    pub fn optimize(
        &self,
        farm: &mut SteadyFarm,
        inflow: &Inflow,
    ) -> Result<YawOptimum, SteadyError> {
        let mut yaw_deg = vec![0.0; farm.len()];
        let p = self.optimize_into(farm, inflow, &mut yaw_deg)?;
        Ok(YawOptimum {
            yaw_deg,
            power: p.power,
            power_zero_yaw: p.power_zero_yaw,
            objective: p.objective,
            evaluations: p.evaluations,
        })
    }

    /// Optimise into `yaw_deg_out` (one entry per turbine) without allocating. On return the
    /// farm holds the evaluation at the setpoints and the requested wind direction.
    pub fn optimize_into(
        &self,
        farm: &mut SteadyFarm,
        inflow: &Inflow,
        yaw_deg_out: &mut [f64],
    ) -> Result<OptimizedPower, SteadyError> {
        inflow.validate()?;
        let n = farm.len();
        if yaw_deg_out.len() != n {
            return Err(SteadyError::YawLength {
                expected: n,
                got: yaw_deg_out.len(),
            });
        }
        if !(self.yaw_max_deg.is_finite() && self.yaw_max_deg >= 0.0)
            || self.candidates < 2
            || !self.wd_tie_break_deg.is_finite()
        {
            return Err(SteadyError::InvalidOptimizer {
                reason: "yaw_max_deg and wd_tie_break_deg must be finite, yaw_max_deg ≥ 0 and candidates ≥ 2",
            });
        }
        let nudged = Inflow {
            wd_deg: inflow.wd_deg + self.wd_tie_break_deg,
            ..*inflow
        };

        // Upstream-first order (step 2 of
        // docs/physics.md#steady-state-serial-refine-yaw-optimiser).
        let (s, c) = (270.0 - nudged.wd_deg)
            .rem_euclid(360.0)
            .to_radians()
            .sin_cos();
        let mut order = std::mem::take(&mut farm.opt_order);
        {
            let (x, y) = (farm.layout().x(), farm.layout().y());
            let key = |k: usize| x[k] * c + y[k] * s;
            order.sort_unstable_by(|&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
        }
        farm.opt_order = order;

        // Steps 1 and 3 of docs/physics.md#steady-state-serial-refine-yaw-optimiser.
        farm.opt_yaw_deg.fill(0.0);
        let mut p_cur = farm.evaluate_opt_yaw(&nudged);
        let mut evaluations = 1;
        let last = (self.candidates - 1) as f64;
        for pass in 0..self.passes {
            let half = self.yaw_max_deg / 2f64.powi(pass as i32);
            for rank in 0..n {
                let t = farm.opt_order[rank];
                let base = farm.opt_yaw_deg[t];
                let mut best = (f64::NEG_INFINITY, base);
                for ci in 0..self.candidates {
                    // numpy linspace: start + i·step, the last point exactly `stop`.
                    let offset = if ci + 1 == self.candidates {
                        half
                    } else {
                        -half + ci as f64 * (2.0 * half / last)
                    };
                    if offset == 0.0 {
                        continue;
                    }
                    farm.opt_yaw_deg[t] = base + offset;
                    let p = farm.evaluate_opt_yaw(&nudged);
                    evaluations += 1;
                    if p > best.0 {
                        best = (p, base + offset);
                    }
                }
                if best.0 > p_cur {
                    p_cur = best.0;
                    farm.opt_yaw_deg[t] = best.1;
                } else {
                    farm.opt_yaw_deg[t] = base;
                }
            }
        }

        // Final clip (step 4 of docs/physics.md#steady-state-serial-refine-yaw-optimiser);
        // re-evaluate only if it changed anything.
        let mut clipped = false;
        for v in farm.opt_yaw_deg.iter_mut() {
            let w = v.clamp(-self.yaw_max_deg, self.yaw_max_deg);
            clipped |= w != *v;
            *v = w;
        }
        if clipped {
            p_cur = farm.evaluate_opt_yaw(&nudged);
            evaluations += 1;
        }
        yaw_deg_out.copy_from_slice(&farm.opt_yaw_deg);

        // Report both powers at the requested direction, the setpoints last so the farm's
        // per-turbine outputs belong to them.
        farm.opt_yaw_deg.fill(0.0);
        let power_zero_yaw = farm.evaluate_opt_yaw(inflow);
        farm.opt_yaw_deg.copy_from_slice(yaw_deg_out);
        let power = farm.evaluate_opt_yaw(inflow);
        Ok(OptimizedPower {
            power,
            power_zero_yaw,
            objective: p_cur,
            evaluations: evaluations + 2,
        })
    }
}
