//! The time-domain wind farm: DYNAMIKS' `DWMFlowSimulation` as WindGym configures it
//! (docs/physics.md#dwm-configuration): particles emitted at each rotor, moved by Hill-vortex
//! self-induction, carrying Ainslie deficits; the turbines sense CGI-7 rotor averages of the
//! summed wakes.
//!
//! (About 1100 lines with its unit tests, over the usual 600, the turbulent branches and the
//! wake-added turbulence hooks beside the laminar ones included: the farm's state and the one step
//! that advances it — emission, particle motion, Ainslie marching, the rotor averages — share
//! the farm's private arrays, and the order of those operations is the model; the parts that
//! stand alone already live beside it: `ainslie.rs`, `particles.rs`, `flow.rs`,
//! `added_turbulence.rs`.)

use super::added_turbulence::{configured_added, AddedTurbulence};
use super::ainslie::AinslieProfile;
use super::ainslie_batch::{schedule, LaneBlock, LANES};
use super::induction::InductionProfile;
use super::inflow::{configured_inflow, low_pass_alpha, TurbulentInflow};
use super::particles::ParticleTrain;
use super::rotor::CGI7;
use super::wind_direction::{WindDirectionSeries, YawFrame};
use crate::{ct2a_madsen, Layout, Turbine};
use serde::{Deserialize, Serialize};
use turbulence::{TurbulenceConfig, TurbulenceConfigError};

/// Settings of the DWM simulator; the defaults are WindGym's (docs/physics.md#dwm-configuration).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DwmConfig {
    /// Time step (s). WindGym's training scripts use 5 s.
    pub dt_s: f64,
    /// Particle spacing in rotor diameters (docs/physics.md#dwm-particles-and-the-ring-buffer:
    /// 0.2 D).
    pub particle_spacing_d: f64,
    /// Ambient turbulence intensity seen by the Ainslie eddy viscosity (WindGym: 0).
    pub ti: f64,
    /// Hill-vortex self-induction factor (docs/physics.md#hill-vortex-self-induction: 0.4).
    pub hill_vortex_factor: f64,
    /// Low-pass cut-off divisor: f_c = U / (divisor · D)
    /// (docs/physics.md#base-velocity-and-the-cut-off-filter: `CutOffFrq(4)`).
    pub cutoff_divisor: f64,
    /// Particles per turbine; `None` sizes the train from the farm length
    /// (docs/physics.md#dwm-particles-and-the-ring-buffer).
    pub particles_per_turbine: Option<usize>,
    /// Yaw actuator rate (degrees per time step; docs/physics.md#dwm-yaw-actuator-and-sensing:
    /// 1° per sim step).
    pub yaw_rate_deg_per_step: f64,
    /// Yaw limit (degrees, symmetric; docs/physics.md#dwm-yaw-actuator-and-sensing: ±90°).
    pub yaw_limit_deg: f64,
    /// Simulate every wake particle, even those that can no longer reach a turbine. Off by
    /// default: turbine observables are bit-identical either way, and skipping the far wake
    /// and the wakes of the last row is much faster. Turn it on for flow-field pictures.
    pub all_wakes: bool,
    /// The ambient turbulence (docs/turbulence.md#turbulence-in-the-environment); laminar by
    /// default, and then left out of a serialised configuration.
    #[serde(skip_serializing_if = "TurbulenceConfig::is_none")]
    pub turbulence: TurbulenceConfig,
}

impl Default for DwmConfig {
    fn default() -> Self {
        Self {
            dt_s: 5.0,
            particle_spacing_d: 0.2,
            ti: 0.0,
            hill_vortex_factor: 0.4,
            cutoff_divisor: 4.0,
            particles_per_turbine: None,
            yaw_rate_deg_per_step: 1.0,
            yaw_limit_deg: 90.0,
            all_wakes: false,
            turbulence: TurbulenceConfig::default(),
        }
    }
}

/// Errors constructing a [`DwmFarm`]; each names the offending input.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DwmError {
    /// A value is outside its physical range.
    #[error("invalid `{field}`: {message}")]
    Invalid {
        field: &'static str,
        message: String,
    },
    /// The configured turbulence is invalid or does not fit the farm (names its key).
    #[error(transparent)]
    Turbulence(#[from] TurbulenceConfigError),
}

fn invalid(field: &'static str, message: impl Into<String>) -> DwmError {
    DwmError::Invalid {
        field,
        message: message.into(),
    }
}

/// What a turbine senses after a step (true values, before any sensor error).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurbineState {
    /// Rotor-average velocity (u, v, w) in the wind frame (m/s).
    pub velocity: [f64; 3],
    /// Sensed wind speed |U_rot| (m/s).
    pub ws: f64,
    /// Sensed wind direction wd + atan2(v, u) (degrees, meteorological).
    pub wd_deg: f64,
    /// Yaw misalignment (degrees).
    pub yaw_deg: f64,
    /// Power P_tab(u cos γ) (W).
    pub power: f64,
    /// Thrust coefficient CT_tab(u cos γ)·cos²γ.
    pub ct: f64,
}

/// A wind farm simulated in time with the Dynamic Wake Meandering model.
///
/// ```
/// use physics::{dwm::{DwmConfig, DwmFarm}, Layout, Turbine};
/// let mut farm = DwmFarm::new(Turbine::v80(), Layout::paper(80.0), 6.5, 270.0, DwmConfig::default()).unwrap();
/// farm.run(300.0);
/// assert!((farm.power(0) - 371_000.0).abs() < 1.0); // upstream turbine in free stream
/// assert_eq!(farm.power(1), 0.0); // fully waked: below cut-in (docs/physics.md#c6-full-dwm)
/// ```
#[derive(Debug, Clone)]
pub struct DwmFarm {
    turbine: Turbine,
    layout: Layout,
    config: DwmConfig,
    ws: f64,
    wd_deg: f64,
    time: f64,
    /// Rotor centres in the wind frame (m).
    rotor: Vec<[f64; 3]>,
    /// Yaw misalignment per turbine (degrees: the actuator's, DYNAMIKS' and WindGym's unit, so
    /// rate limits and frame turns add exactly; radians only where a cosine is taken).
    yaw_deg: Vec<f64>,
    /// Per turbine, the sum of the yaw changes the actuator executed (degrees): in a ground
    /// frame the nacelle's heading change, which no turn of the wind moves.
    executed_deg: Vec<f64>,
    trains: Vec<ParticleTrain>,
    /// Rotor-average velocity with wakes (wind frame).
    rotor_vel: Vec<[f64; 3]>,
    induction: InductionProfile,
    /// Low-pass coefficient α of the particle base velocity
    /// (docs/physics.md#base-velocity-and-the-cut-off-filter).
    alpha: f64,
    spacing: f64,
    /// Per turbine: the x (wind frame) up to which its wake must stay exact, `None` when no
    /// turbine is downstream (see [`ParticleTrain::freeze_beyond`]).
    wake_reach: Vec<Option<f64>>,
    /// Scratch: profiles to march this step (turbine, slot, target distance in R).
    jobs: Vec<(usize, usize, f64)>,
    /// Scratch: the lane block the marches run in.
    block: Box<LaneBlock>,
    /// Scratch: per-node deficit accumulator.
    nodes: [(f64, f64); 7],
    /// Turbulent inflow, `None` for the laminar case (uniform ws, no fluctuations).
    turbulence: Option<Turbulence>,
    /// A wind direction that turns within the episode, `None` for a constant one.
    turning: Option<TurningWind>,
}

/// A turning wind attached to a farm (DYNAMIKS' `MetmastSite`).
#[derive(Debug, Clone)]
struct TurningWind {
    series: WindDirectionSeries,
    frame: YawFrame,
    /// When the frame was last set (s).
    last_update: f64,
}

/// The turbulent inflow a farm samples and what it implies for the model.
#[derive(Debug, Clone)]
struct Turbulence {
    inflow: TurbulentInflow,
    /// Transport speed U_T (m/s): particle x speed and the filter's cut-off U_T/(d·D).
    u_t: f64,
    /// TI of the Madsen eddy viscosity of new profiles (turbulence spec §1.9, §5.1).
    ainslie_ti: f64,
    /// Wake-added turbulence, if any (turbulence spec §5.2).
    added: Option<AddedTurbulence>,
}

/// Particles per turbine: the configured count, or enough to cover 1.2 × the streamwise
/// extent of the wind-frame positions `xw` at `spacing` (m), at least 10.
/// Hill-vortex self-induction velocity of particle `p` of train `t` (tilt 0):
/// f·ΔU·(−cos θy, sin θy, 0) for an emitted, active particle with a non-trivial deficit, zero
/// otherwise; `hv` is f, `wd` the current wind direction (rad).
fn self_induction(t: &ParticleTrain, p: usize, hv: f64, wd: f64) -> [f64; 3] {
    if t.emitted[p] && t.active[p] && !t.profile[p].trivial {
        let du = t.u_scale[p] * (1.0 - t.profile[p].min_u);
        let th_y = t.yaw_abs[p] - wd;
        [-hv * du * th_y.cos(), hv * du * th_y.sin(), 0.0]
    } else {
        [0.0; 3]
    }
}

/// What summing wakes at a plane needs besides the trains: the rotor radius, the wind
/// direction now (rad), the farm's time t_n, and the wake-added turbulence model with the
/// inflow's advection speed when the farm has one.
struct WakeSum<'a> {
    radius: f64,
    wd_now: f64,
    time: f64,
    added: Option<(&'a AddedTurbulence, f64)>,
}

impl<'a> WakeSum<'a> {
    fn new(turbulence: &'a Option<Turbulence>, radius: f64, wd_now: f64, time: f64) -> Self {
        let added = turbulence
            .as_ref()
            .and_then(|t| Some((t.added.as_ref()?, t.u_t)));
        WakeSum {
            radius,
            wd_now,
            time,
            added,
        }
    }

    /// Adds train `i`'s wake (its source rotor at `src`) at the points (y, z) of the plane
    /// x = `x` to `acc`: the deficit, plus its added turbulence when modelled. `norm` is
    /// scratch of at least `points.len()` slots when the added turbulence is modelled.
    #[allow(clippy::too_many_arguments)]
    fn add(
        &self,
        train: &mut ParticleTrain,
        i: usize,
        src: [f64; 3],
        x: f64,
        points: &[(f64, f64)],
        acc: &mut [[f64; 3]],
        norm: &mut [[f64; 4]],
    ) {
        let geometry = (self.radius, self.wd_now);
        match self.added {
            Some((m, u_t)) => m.add_wake(
                train,
                i,
                src,
                x,
                points,
                geometry,
                (u_t, self.time),
                acc,
                norm,
            ),
            None => train.deficit_at(x, points, self.radius, self.wd_now, acc, None),
        }
    }
}

fn particle_count(xw: &[f64], spacing: f64, c: &DwmConfig) -> Result<usize, DwmError> {
    match c.particles_per_turbine {
        Some(n) if n >= 2 => Ok(n),
        Some(n) => Err(invalid(
            "particles_per_turbine",
            format!("need at least 2, got {n}"),
        )),
        None => {
            if !(spacing.is_finite() && spacing > 0.0) {
                return Err(invalid("particle_spacing_d", "must be > 0"));
            }
            let x0 = xw.iter().cloned().fold(f64::INFINITY, f64::min);
            let x1 = xw.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            Ok((((1.2 * (x1 - x0)) / spacing).ceil() as usize).max(10))
        }
    }
}

impl DwmFarm {
    /// A farm of identical `turbine`s at `layout`, in inflow `ws` (m/s) from `wd_deg`
    /// (meteorological degrees), at zero yaw, at time 0 (no wakes yet): uniform, or with the
    /// configured turbulence in its realisation 0 ([`DwmFarm::new_draw`]).
    pub fn new(
        turbine: Turbine,
        layout: Layout,
        ws: f64,
        wd_deg: f64,
        config: DwmConfig,
    ) -> Result<Self, DwmError> {
        Self::new_draw(turbine, layout, ws, wd_deg, config, 0)
    }

    /// [`DwmFarm::new`] in realisation `draw` of the configured turbulence
    /// (`config.turbulence`; where the farm starts in the box, the noise seed): an
    /// environment draws one per episode. Laminar inflow ignores `draw`.
    pub fn new_draw(
        turbine: Turbine,
        layout: Layout,
        ws: f64,
        wd_deg: f64,
        config: DwmConfig,
        draw: u64,
    ) -> Result<Self, DwmError> {
        let farm = Self::laminar(turbine, layout, ws, wd_deg, config)?;
        match configured_inflow(
            &farm.config.turbulence,
            &farm.turbine,
            &farm.layout,
            ws,
            draw,
        )? {
            Some(inflow) => {
                let farm = farm.with_turbulence(inflow)?;
                let inflow = farm.turbulence().expect("just attached");
                let (d, n) = (farm.turbine.diameter(), farm.n_turbines());
                match configured_added(&farm.config.turbulence, inflow, d, n)? {
                    Some(model) => farm.with_added_turbulence(model),
                    None => Ok(farm),
                }
            }
            None => Ok(farm),
        }
    }

    /// The farm in uniform inflow, whatever `config.turbulence` says.
    fn laminar(
        turbine: Turbine,
        layout: Layout,
        ws: f64,
        wd_deg: f64,
        config: DwmConfig,
    ) -> Result<Self, DwmError> {
        if !(ws.is_finite() && ws > 0.0) {
            return Err(invalid("ws", format!("must be > 0 m/s, got {ws}")));
        }
        if !wd_deg.is_finite() {
            return Err(invalid("wd", format!("must be finite, got {wd_deg}")));
        }
        let c = &config;
        if !(c.dt_s.is_finite() && c.dt_s > 0.0) {
            return Err(invalid("dt_s", format!("must be > 0 s, got {}", c.dt_s)));
        }
        if !(c.particle_spacing_d.is_finite() && c.particle_spacing_d > 0.0) {
            return Err(invalid("particle_spacing_d", "must be > 0"));
        }
        if !(c.ti >= 0.0 && c.ti < 1.0) {
            return Err(invalid("ti", format!("must be in [0, 1), got {}", c.ti)));
        }
        if !(c.cutoff_divisor.is_finite() && c.cutoff_divisor > 0.0) {
            return Err(invalid("cutoff_divisor", "must be > 0"));
        }
        if !(c.yaw_rate_deg_per_step.is_finite() && c.yaw_rate_deg_per_step >= 0.0) {
            return Err(invalid("yaw_rate_deg_per_step", "must be ≥ 0"));
        }
        if !(c.yaw_limit_deg > 0.0 && c.yaw_limit_deg <= 90.0) {
            return Err(invalid("yaw_limit_deg", "must be in (0, 90]"));
        }
        let d = turbine.diameter();
        // Temporal filter (docs/physics.md#base-velocity-and-the-cut-off-filter): f_c = U/(4 D),
        // α from ω = 2π f_c dt.
        let fc = ws / (c.cutoff_divisor * d);
        let Some(alpha) = low_pass_alpha(fc, c.dt_s) else {
            return Err(invalid(
                "dt_s",
                format!("low-pass cut-off {fc:.4} Hz exceeds the Nyquist limit 0.5/dt"),
            ));
        };

        let (xw, yw) = layout.wind_frame(wd_deg);
        let h = turbine.hub_height();
        let rotor: Vec<[f64; 3]> = xw.iter().zip(&yw).map(|(&x, &y)| [x, y, h]).collect();
        let spacing = c.particle_spacing_d * d;
        let n_particles = particle_count(&xw, spacing, c)?;
        let u0 = ws.max(1.0);
        let trains = rotor
            .iter()
            .map(|&r| ParticleTrain::new(n_particles, r, spacing, u0))
            .collect();
        let n = layout.len();
        let mut farm = Self {
            turbine,
            layout,
            config,
            ws,
            wd_deg,
            time: 0.0,
            rotor,
            yaw_deg: vec![0.0; n],
            executed_deg: vec![0.0; n],
            trains,
            rotor_vel: vec![[ws, 0.0, 0.0]; n],
            induction: InductionProfile::v80_default(),
            alpha,
            spacing,
            wake_reach: Vec::new(),
            jobs: Vec::new(),
            block: Box::new(LaneBlock::new()),
            nodes: [(0.0, 0.0); 7],
            turbulence: None,
            turning: None,
        };
        farm.wake_reach = farm.compute_wake_reach();
        // At t = 0 the sensors see no wakes; slot 0 of each turbine gets its profile from them.
        for i in 0..n {
            let b = farm.trains[i].boundary;
            farm.reset_boundary(i, b, 0.0);
        }
        for t in &mut farm.trains {
            t.refresh_order();
        }
        Ok(farm)
    }

    /// This farm in turbulent inflow (docs/turbulence.md#the-dwm-coupling): the rotors sense
    /// mean wind + `inflow` at their CGI nodes, the particles meander with its low-pass
    /// filtered v and w, and new profiles get the field's TI in the eddy viscosity (the
    /// field's theoretical TI for a Mann box, the noise TI for white noise; `config.ti` for a
    /// box without spectral parameters). Call on a new farm, before the first step: the
    /// initial particle velocities and the first profiles are redone with the field at t = 0.
    /// The filter cut-off becomes U_T/(cutoff_divisor·D) with the field's transport speed.
    pub fn with_turbulence(mut self, inflow: impl Into<TurbulentInflow>) -> Result<Self, DwmError> {
        let inflow = inflow.into();
        if self.time != 0.0 {
            return Err(invalid(
                "turbulence",
                format!(
                    "attach before the first step (the farm is at t = {} s)",
                    self.time
                ),
            ));
        }
        let u_t = inflow.transport_speed(self.ws);
        if !(u_t.is_finite() && u_t > 0.0) {
            return Err(invalid(
                "turbulence",
                format!("transport speed must be > 0 m/s, got {u_t}"),
            ));
        }
        let ainslie_ti = inflow.ainslie_ti().unwrap_or(self.config.ti);
        if !(0.0..1.0).contains(&ainslie_ti) {
            return Err(invalid(
                "turbulence",
                format!("the field's TI must be in [0, 1), got {ainslie_ti}"),
            ));
        }
        let fc = u_t / (self.config.cutoff_divisor * self.turbine.diameter());
        let Some(alpha) = low_pass_alpha(fc, self.config.dt_s) else {
            return Err(invalid(
                "dt_s",
                format!(
                    "low-pass cut-off {fc:.4} Hz (U_T {u_t} m/s) exceeds the Nyquist limit 0.5/dt"
                ),
            ));
        };
        self.alpha = alpha;
        let mut turb = Turbulence {
            inflow,
            u_t,
            ainslie_ti,
            added: None,
        };
        // Every particle starts with the reset velocity at its initial position, t = 0
        // (turbulence spec §4.4), with the tilted mean wind's v if the wind turns.
        let v0 = self.turning.as_ref().map(|_| self.mean_wind(0.0)[1]);
        for t in &mut self.trains {
            for p in 0..t.len() {
                let q = t.pos[p];
                let a = turb.inflow.velocity(q[0], q[1], q[2], 0.0);
                t.vel[p] = [u_t.max(1.0), a[1], a[2]];
                if let Some(v0) = v0 {
                    t.vel[p][1] += v0;
                }
            }
        }
        self.turbulence = Some(turb);
        // The first profiles from the t = 0 sensors (ambient field, no wakes yet).
        self.update_sensors(0.0);
        for i in 0..self.n_turbines() {
            let b = self.trains[i].boundary;
            self.reset_boundary(i, b, 0.0);
        }
        Ok(self)
    }

    /// This turbulent farm with wake-added turbulence (docs/turbulence.md#wake-added-turbulence):
    /// every wake source adds `model`'s fluctuation a = M(q)·(km1·|d| + km2·|g|) to its deficit
    /// in with-wake velocities (the rotor averages, so waked power; flow pictures), not in
    /// particle motion or the Ainslie TI. Call after [`DwmFarm::with_turbulence`], before the
    /// first step; refused in laminar inflow and for offsets that do not match the turbines.
    pub fn with_added_turbulence(mut self, model: AddedTurbulence) -> Result<Self, DwmError> {
        if self.time != 0.0 {
            return Err(invalid(
                "added_turbulence",
                format!(
                    "attach before the first step (the farm is at t = {} s)",
                    self.time
                ),
            ));
        }
        model
            .check(self.n_turbines())
            .map_err(|m| invalid("added_turbulence", m))?;
        let Some(turb) = self.turbulence.as_mut() else {
            return Err(invalid(
                "added_turbulence",
                "wake-added turbulence needs a turbulent inflow (attach one with `with_turbulence` first)",
            ));
        };
        // At t = 0 there are no wakes yet, so the sensors are unchanged.
        turb.added = Some(model);
        Ok(self)
    }

    /// A farm in a wind that turns within the episode (docs/physics.md#dwm-a-turning-wind):
    /// built as [`DwmFarm::new_draw`] in the frame `series` starts in, then turned as the series
    /// says at every frame update, with the nacelles following the frame (`YawFrame::Wind`) or
    /// fixed in the ground (`YawFrame::Ground`).
    #[allow(clippy::too_many_arguments)]
    pub fn new_turning(
        turbine: Turbine,
        layout: Layout,
        ws: f64,
        series: WindDirectionSeries,
        frame: YawFrame,
        config: DwmConfig,
        draw: u64,
    ) -> Result<Self, DwmError> {
        let wd0 = series.frame_deg(0.0);
        Self::new_draw(turbine, layout, ws, wd0, config, draw)?
            .with_wind_direction_series(series, frame)
    }

    /// This farm in a wind that turns as `series` says (see [`DwmFarm::new_turning`]). Call on
    /// a new farm built at the series' first frame direction, before the first step; with or
    /// after [`DwmFarm::with_turbulence`].
    pub fn with_wind_direction_series(
        mut self,
        series: WindDirectionSeries,
        frame: YawFrame,
    ) -> Result<Self, DwmError> {
        if self.time != 0.0 {
            return Err(invalid(
                "wd_series",
                format!(
                    "attach before the first step (the farm is at t = {} s)",
                    self.time
                ),
            ));
        }
        let wd0 = series.frame_deg(0.0);
        if wd0 != self.wd_deg {
            return Err(invalid(
                "wd_series",
                format!(
                    "the series' frame starts at {wd0}° but the farm was built at {}°: build it at the series' start (DwmFarm::new_turning)",
                    self.wd_deg
                ),
            ));
        }
        self.turning = Some(TurningWind {
            series,
            frame,
            last_update: 0.0,
        });
        // The mean wind at t = 0 is tilted if the series starts faster than the frame may
        // turn: every particle starts with it, and the first profiles see it.
        let [_, v0] = self.mean_wind(0.0);
        if v0 != 0.0 {
            for t in &mut self.trains {
                for v in &mut t.vel {
                    v[1] += v0;
                }
            }
            self.update_sensors(0.0);
            for i in 0..self.n_turbines() {
                let b = self.trains[i].boundary;
                self.reset_boundary(i, b, 0.0);
            }
        }
        Ok(self)
    }

    /// The turning wind's series and yaw frame, if the farm has one.
    pub fn wind_direction_series(&self) -> Option<(&WindDirectionSeries, YawFrame)> {
        self.turning.as_ref().map(|w| (&w.series, w.frame))
    }

    /// The mean wind (u, v) in the frame at `t` (m/s): (ws, 0), or tilted by the turning
    /// wind's fast remainder θ to ws·(cos θ, −sin θ).
    fn mean_wind(&self, t: f64) -> [f64; 2] {
        match &self.turning {
            Some(w) => {
                let (s, c) = w.series.tilt_deg(t).to_radians().sin_cos();
                [c * self.ws, -s * self.ws]
            }
            None => [self.ws, 0.0],
        }
    }

    /// The wake-added turbulence model, if any.
    pub fn added_turbulence(&self) -> Option<&AddedTurbulence> {
        self.turbulence.as_ref().and_then(|t| t.added.as_ref())
    }

    /// The turbulent inflow, if any.
    pub fn turbulence(&self) -> Option<&TurbulentInflow> {
        self.turbulence.as_ref().map(|t| &t.inflow)
    }

    /// The TI new wake profiles get in the Madsen eddy viscosity: the field's (see
    /// [`DwmFarm::with_turbulence`]) or `config.ti`.
    pub fn ainslie_ti(&self) -> f64 {
        match &self.turbulence {
            Some(t) => t.ainslie_ti,
            None => self.config.ti,
        }
    }

    /// The memory (bytes) a farm of `turbine`s at `layout`, seen from `wd_deg`, would hold
    /// under `config`, estimated without allocating it: turbines × particles per turbine × one
    /// particle's state (its Ainslie profile dominates), plus the per-turbine state. Particles
    /// per turbine grow with the farm's streamwise length, so a row of N turbines costs about
    /// N² (time per step too). Lets a caller refuse a farm that cannot fit before building it.
    pub fn estimated_bytes(
        turbine: &Turbine,
        layout: &Layout,
        wd_deg: f64,
        config: &DwmConfig,
    ) -> Result<u64, DwmError> {
        let (xw, _) = layout.wind_frame(wd_deg);
        let spacing = config.particle_spacing_d * turbine.diameter();
        let n_particles = particle_count(&xw, spacing, config)? as u64;
        // The slots of one `ParticleTrain`: profile, pos, vel, origin, settled_x, yaw_abs, u_scale, the
        // three flags and the two scratch orders.
        let per_particle = (std::mem::size_of::<AinslieProfile>()
            + 3 * std::mem::size_of::<[f64; 3]>()
            + 4 * std::mem::size_of::<f64>()
            + 3 * std::mem::size_of::<bool>()
            + std::mem::size_of::<usize>()) as u64;
        let per_turbine = (std::mem::size_of::<ParticleTrain>()
            + 3 * std::mem::size_of::<[f64; 3]>()
            + std::mem::size_of::<f64>()) as u64;
        let n = layout.len() as u64;
        Ok(
            n.saturating_mul(n_particles.saturating_mul(per_particle) + per_turbine)
                + std::mem::size_of::<LaneBlock>() as u64,
        )
    }

    /// Number of turbines.
    pub fn n_turbines(&self) -> usize {
        self.rotor.len()
    }
    /// The turbine model.
    pub fn turbine(&self) -> &Turbine {
        &self.turbine
    }
    /// The layout (ground frame).
    pub fn layout(&self) -> &Layout {
        &self.layout
    }
    /// The configuration.
    pub fn config(&self) -> &DwmConfig {
        &self.config
    }
    /// Free-stream wind speed (m/s).
    pub fn ws(&self) -> f64 {
        self.ws
    }
    /// Current wind direction (degrees).
    pub fn wd_deg(&self) -> f64 {
        self.wd_deg
    }
    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Particles per turbine.
    pub fn particles_per_turbine(&self) -> usize {
        self.trains[0].len()
    }
    /// Rotor centres in the wind frame (m).
    pub fn rotor_positions(&self) -> &[[f64; 3]] {
        &self.rotor
    }

    /// Yaw misalignment of turbine `i` (degrees).
    pub fn yaw_deg(&self, i: usize) -> f64 {
        self.yaw_deg[i]
    }

    /// Where turbine `i`'s own commands have turned it (degrees): in the wind frame (or a
    /// constant wind) its yaw misalignment, in the ground frame the sum of the changes its
    /// actuator executed, the nacelle's heading change. Proprioception: it never reads the
    /// wind.
    pub fn own_yaw_deg(&self, i: usize) -> f64 {
        match &self.turning {
            Some(w) if w.frame == YawFrame::Ground => self.executed_deg[i],
            _ => self.yaw_deg[i],
        }
    }

    /// Set the yaw of every turbine directly (degrees), clipped to the yaw limit.
    pub fn set_yaw_deg(&mut self, yaw_deg: &[f64]) {
        assert_eq!(yaw_deg.len(), self.n_turbines(), "one yaw per turbine");
        let lim = self.config.yaw_limit_deg;
        for ((y, &v), e) in self
            .yaw_deg
            .iter_mut()
            .zip(yaw_deg)
            .zip(&mut self.executed_deg)
        {
            let before = *y;
            *y = v.clamp(-lim, lim);
            *e += *y - before;
        }
    }

    /// Turn each turbine by up to the actuator rate toward its share of `budget_deg`, then
    /// spend what was used: Δ = clip(budget, ±rate), γ ← clip(γ + Δ, ±limit), budget −= Δ
    /// (docs/physics.md#dwm-yaw-actuator-and-sensing, WindGym's "yaw" action). Call once per DWM
    /// step, before [`step`].
    ///
    /// [`step`]: DwmFarm::step
    pub fn apply_yaw_budget(&mut self, budget_deg: &mut [f64]) {
        self.turn_each("budget", budget_deg.len(), |i, _| budget_deg[i]);
        let rate = self.config.yaw_rate_deg_per_step;
        for b in budget_deg {
            *b -= b.clamp(-rate, rate);
        }
    }

    /// Turn each turbine toward `target_deg` at the actuator rate (one step's worth):
    /// [`DwmFarm::apply_yaw_budget`] with the budget `target − γ`, without allocating one.
    pub fn yaw_toward(&mut self, target_deg: &[f64]) {
        self.turn_each("target", target_deg.len(), |i, yaw| target_deg[i] - yaw);
    }

    /// The yaw actuator's one DWM step for each turbine i
    /// (docs/physics.md#dwm-yaw-actuator-and-sensing): Δ = clip(`wanted(i, γ_i)`, ±rate),
    /// γ_i ← clip(γ_i + Δ, ±limit), the executed change added to what the turbine executed.
    /// `n` is the caller's count of `what` (one per turbine).
    fn turn_each(&mut self, what: &str, n: usize, mut wanted: impl FnMut(usize, f64) -> f64) {
        assert_eq!(n, self.n_turbines(), "one {what} per turbine");
        let (rate, lim) = (self.config.yaw_rate_deg_per_step, self.config.yaw_limit_deg);
        for (i, (y, e)) in self
            .yaw_deg
            .iter_mut()
            .zip(&mut self.executed_deg)
            .enumerate()
        {
            let delta = wanted(i, *y).clamp(-rate, rate);
            let before = *y;
            *y = (*y + delta).clamp(-lim, lim);
            *e += *y - before;
        }
    }

    /// Turn the frame to `wd_deg` (degrees), as DYNAMIKS' `wind_direction` setter does
    /// (docs/physics.md#dwm-a-turning-wind): every particle's position and velocity rotate
    /// about the layout's bounding-box centre, the rotors take their places in the new frame,
    /// and the sensors are re-evaluated. Each particle keeps the emission point it recorded in
    /// the frame it was emitted in (DYNAMIKS' `initial_position`), so its travelled distance
    /// jumps with the turn, as there. `YawFrame::Wind` keeps the yaw misalignments (the
    /// nacelles follow); `YawFrame::Ground` keeps the nacelles' headings, so each misalignment
    /// grows by the turn (WindGym's `_shift_yaw_frame`).
    pub fn set_wind_direction(&mut self, wd_deg: f64, frame: YawFrame) {
        self.rotate_frame(wd_deg, frame);
        self.update_sensors(self.time);
    }

    /// [`DwmFarm::set_wind_direction`] without the sensors.
    fn rotate_frame(&mut self, wd_deg: f64, frame: YawFrame) {
        let delta = wd_deg - self.wd_deg;
        if delta == 0.0 {
            return;
        }
        let (ce, cn) = self.layout.bbox_centre();
        let (s, c) = delta.to_radians().sin_cos();
        let rot = |p: &mut [f64; 3]| {
            let (dx, dy) = (p[0] - ce, p[1] - cn);
            p[0] = c * dx - s * dy + ce;
            p[1] = c * dy + s * dx + cn;
        };
        let rotv = |v: &mut [f64; 3]| {
            let (a, b) = (v[0], v[1]);
            v[0] = c * a - s * b;
            v[1] = c * b + s * a;
        };
        for t in &mut self.trains {
            for p in &mut t.pos {
                rot(p);
            }
            for v in &mut t.vel {
                rotv(v);
            }
        }
        let (xw, yw) = self.layout.wind_frame(wd_deg);
        for (i, r) in self.rotor.iter_mut().enumerate() {
            r[0] = xw[i];
            r[1] = yw[i];
        }
        if frame == YawFrame::Ground {
            let lim = self.config.yaw_limit_deg;
            for y in &mut self.yaw_deg {
                *y = (*y + delta).clamp(-lim, lim);
            }
        }
        self.wd_deg = wd_deg;
        // A wake that must now reach further than before lost its frozen tail: drop it.
        let reach = self.compute_wake_reach();
        for (i, t) in self.trains.iter_mut().enumerate() {
            let grew = match (self.wake_reach[i], reach[i]) {
                (_, None) => false,
                (None, Some(_)) => true,
                (Some(a), Some(b)) => b > a,
            };
            if grew {
                for p in 0..t.len() {
                    if t.frozen[p] {
                        t.active[p] = false;
                        t.frozen[p] = false;
                    }
                }
                self.wake_reach[i] = reach[i];
            }
        }
        for t in &mut self.trains {
            t.refresh_order();
        }
    }

    /// Run for `seconds` (rounded up to whole steps), as DYNAMIKS' `run`.
    pub fn run(&mut self, seconds: f64) {
        let steps = (seconds / self.config.dt_s).ceil() as usize;
        for _ in 0..steps {
            self.step();
        }
    }

    /// Advance one time step (docs/physics.md#dwm-order-of-operations-in-one-step): emission,
    /// particle motion, sensors.
    pub fn step(&mut self) {
        let dt = self.config.dt_s;
        // In turbulence, emission and motion sample the field at the previous time and the
        // final sensors at the new one (turbulence spec §1.6, §4.6).
        let t_prev = self.time;
        self.time = ((self.time + dt) * 1e6).round() / 1e6;
        let n = self.n_turbines();
        // 1. Emission (docs/physics.md#dwm-emission).
        let mut emit_list: Vec<usize> = Vec::new();
        for i in 0..n {
            let t = &self.trains[i];
            let next = (t.boundary + 1) % t.len();
            if t.pos[next][0] - self.rotor[i][0] >= self.spacing {
                emit_list.push(i);
            }
        }
        if !emit_list.is_empty() {
            let wd = self.wd_deg.to_radians();
            for &i in &emit_list {
                let rotor = self.rotor[i];
                let yaw = self.yaw_deg[i].to_radians();
                let t = &mut self.trains[i];
                let b = t.boundary;
                t.emitted[b] = true;
                t.origin[b] = rotor;
                t.yaw_abs[b] = wd - yaw;
                let nb = (b + t.len() - 1) % t.len();
                t.boundary = nb;
                t.pos[nb] = rotor;
            }
            for t in &mut self.trains {
                t.refresh_order();
            }
            self.update_sensors(t_prev);
            for &i in &emit_list {
                let b = self.trains[i].boundary;
                self.reset_boundary(i, b, t_prev);
            }
        }
        // 2. Motion (docs/physics.md#dwm-particle-motion): filtered site velocity plus Hill-vortex
        // self-induction, which needs every live emitted particle's profile at its pre-move
        // distance. Those marches are independent, so they run lane-parallel in blocks.
        self.march_live_particles();
        if self.turbulence.is_some() {
            self.move_particles_turbulent(t_prev);
        } else {
            self.move_particles_laminar(t_prev);
        }
        for (t, &reach) in self.trains.iter_mut().zip(&self.wake_reach) {
            t.freeze_beyond(reach);
        }
        // 3. Sensors with wakes at the new positions (step 4 of
        // docs/physics.md#dwm-order-of-operations-in-one-step). Every live particle is
        // marched to its new distance first, in one block: the sensors need the particles
        // bracketing each rotor there, and the next step's motion needs all of them there
        // (its pre-move distance), so this is the same work done once in full lanes rather
        // than twice in part-empty ones. Under a constant wind direction the results are
        // those of DYNAMIKS' on-demand order bit for bit (a march depends only on the profile
        // and its target; checked on a 4-turbine, 400-step trace when this was written, and
        // the reference traces hold to 2e-12). When the direction changes between steps, the rotation
        // moves the targets after this march, so the march path differs by a partial step:
        // seen at most 9e-5 m/s and 8 W at a rotor (`set_wind_direction` every 250 s).
        // In turbulence these are the sensors at t_n (MetmastSite's re-evaluation after
        // `site.step`, turbulence spec §1.6), which WindGym observes.
        let Some(turning) = &self.turning else {
            self.march_live_particles();
            self.update_sensors(self.time);
            return;
        };
        // A turning wind (docs/physics.md#dwm-a-turning-wind): MetmastSite's `step` sets the
        // frame at each update, after the particles moved and the sensors were evaluated at
        // the site's previous time; the rotation then moves every particle before its next
        // march, so only the particles the sensors need are marched before it, as DYNAMIKS
        // marches on demand. Without a turn this is the constant wind's step exactly.
        let due = self.time >= turning.last_update + turning.series.update_interval();
        let target = turning.series.frame_deg(self.time);
        let frame = turning.frame;
        if due && target != self.wd_deg {
            // The sensors at t_{n−1} are overwritten below: only their marches last, unless
            // white noise draws its stream there (DYNAMIKS asks it then, so windarena does).
            if matches!(
                self.turbulence.as_ref().map(|t| &t.inflow),
                Some(TurbulentInflow::Random(_))
            ) {
                self.update_sensors(t_prev);
            } else {
                self.march_brackets();
            }
            self.rotate_frame(target, frame);
            self.update_sensors(self.time);
        } else {
            self.march_live_particles();
            self.update_sensors(if due { self.time } else { t_prev });
        }
        if due {
            self.turning.as_mut().expect("checked").last_update = self.time;
        }
    }

    /// Laminar particle motion (docs/physics.md#dwm-particle-motion): the base velocity is
    /// filtered toward the uniform (ws, 0, 0), plus Hill-vortex self-induction.
    fn move_particles_laminar(&mut self, t_prev: f64) {
        let dt = self.config.dt_s;
        let alpha = self.alpha;
        let hv = self.config.hill_vortex_factor;
        let wd_now = self.wd_deg.to_radians();
        // The site's lateral wind: 0, or −ws·sin θ at the site's time t_{n−1} when tilted.
        let v_site = self.turning.as_ref().map(|_| self.mean_wind(t_prev)[1]);
        for t in &mut self.trains {
            let b = t.boundary;
            for p in 0..t.len() {
                if p == b || t.frozen[p] {
                    continue;
                }
                let old = t.vel[p];
                // The lateral and vertical speeds relax toward the site's (0, 0); XSpeed.Global
                // keeps the x speed, clipped to u ≥ 1 m/s.
                let mut v = [
                    old[0].max(1.0),
                    (1.0 - alpha) * old[1],
                    (1.0 - alpha) * old[2],
                ];
                if let Some(vs) = v_site {
                    v[1] += alpha * vs;
                }
                let si = self_induction(t, p, hv, wd_now);
                for k in 0..3 {
                    t.pos[p][k] += (v[k] + si[k]) * dt;
                }
                t.vel[p] = v;
            }
            t.settle();
            t.refresh_order();
        }
    }

    /// Particle motion in turbulence (turbulence spec §4.3–4.5): every particle's base
    /// velocity is filtered toward (U_T, v′, w′) sampled at its old position at `t_prev`
    /// (XSpeed.Global: the x speed stays U_T, at least 1 m/s), then it moves by that plus the
    /// Hill-vortex self-induction. The boundary particle is filtered too (its velocity is what
    /// it carries when it is emitted) but stays at the rotor.
    fn move_particles_turbulent(&mut self, t_prev: f64) {
        let dt = self.config.dt_s;
        let alpha = self.alpha;
        let hv = self.config.hill_vortex_factor;
        let wd_now = self.wd_deg.to_radians();
        // The tilt's lateral mean wind −ws·sin θ at t_{n−1}, when the wind turns.
        let v_mean = self.turning.as_ref().map(|_| self.mean_wind(t_prev)[1]);
        let turb = self.turbulence.as_mut().expect("turbulent inflow");
        for t in &mut self.trains {
            let b = t.boundary;
            for p in 0..t.len() {
                if t.frozen[p] {
                    continue;
                }
                let old = t.vel[p];
                let q = t.pos[p];
                let mut s = turb.inflow.velocity(q[0], q[1], q[2], t_prev);
                if let Some(vm) = v_mean {
                    s[1] += vm;
                }
                let v = [
                    old[0].max(1.0),
                    (1.0 - alpha) * old[1] + alpha * s[1],
                    (1.0 - alpha) * old[2] + alpha * s[2],
                ];
                t.vel[p] = v;
                if p == b {
                    continue;
                }
                let si = self_induction(t, p, hv, wd_now);
                for k in 0..3 {
                    t.pos[p][k] += (v[k] + si[k]) * dt;
                }
            }
            t.settle();
            t.refresh_order();
        }
    }

    /// March every live emitted particle's profile to its current travel distance.
    fn march_live_particles(&mut self) {
        let radius = 0.5 * self.turbine.diameter();
        self.jobs.clear();
        for (i, t) in self.trains.iter().enumerate() {
            let b = t.boundary;
            for p in 0..t.len() {
                if p != b && !t.frozen[p] && t.emitted[p] && t.active[p] && !t.profile[p].trivial {
                    let rel_x = (t.pos[p][0] - t.origin[p][0]) / radius;
                    if rel_x > t.profile[p].x + 1e-6 {
                        self.jobs.push((i, p, rel_x));
                    }
                }
            }
        }
        self.march_jobs();
    }

    /// March the profiles listed in `jobs` to their targets, lane-parallel in blocks.
    fn march_jobs(&mut self) {
        // Longest marches first, so that in each block the lanes still marching are a prefix.
        let trains = &self.trains;
        self.jobs.sort_by_cached_key(|&(i, p, x)| {
            let (k, part) = schedule(trains[i].profile[p].x, x);
            std::cmp::Reverse(k + usize::from(part > 0.0))
        });
        let block = &mut self.block;
        for chunk in self.jobs.chunks(LANES) {
            block.clear();
            let mut targets = [0.0; LANES];
            for (l, &(i, p, x)) in chunk.iter().enumerate() {
                block.load(l, &self.trains[i].profile[p]);
                targets[l] = x;
            }
            block.evolve_to(&targets);
            for (l, &(i, p, _)) in chunk.iter().enumerate() {
                block.store(l, &mut self.trains[i].profile[p]);
            }
        }
    }

    /// Build a fresh Ainslie profile for the boundary slot `b` of turbine `i` from its current
    /// sensors (docs/physics.md#dwm-emission step 2.4,
    /// docs/physics.md#profile-creation-madsen-boundary-condition).
    /// In turbulence the reset velocity is (U_T, v′, w′) at the rotor centre at `t` (s),
    /// unfiltered (turbulence spec §4.4).
    fn reset_boundary(&mut self, i: usize, b: usize, t_amb: f64) {
        let u = self.rotor_vel[i][0];
        let yaw = self.yaw_deg[i].to_radians();
        let ct = self.turbine.ct(u, yaw);
        let a = self.induction.radial(ct2a_madsen(ct));
        let rotor = self.rotor[i];
        let ti = self.ainslie_ti();
        let v_mean = self.turning.as_ref().map(|_| self.mean_wind(t_amb)[1]);
        let mut vel = match &mut self.turbulence {
            Some(turb) => {
                let s = turb.inflow.velocity(rotor[0], rotor[1], rotor[2], t_amb);
                [turb.u_t.max(1.0), s[1], s[2]]
            }
            None => [self.ws.max(1.0), 0.0, 0.0],
        };
        if let Some(vm) = v_mean {
            vel[1] += vm;
        }
        let t = &mut self.trains[i];
        t.profile[b] = AinslieProfile::madsen(&a, ti);
        t.u_scale[b] = u;
        t.active[b] = true;
        t.emitted[b] = false;
        t.origin[b] = rotor;
        t.pos[b] = rotor;
        t.settled_x[b] = rotor[0];
        t.vel[b] = vel;
        t.frozen[b] = false;
    }

    /// For each turbine, how far downstream (wind-frame x) its wake must stay exact: the
    /// furthest turbine downstream of it plus a margin of 2 D (so that small wind-direction
    /// changes keep it valid), `None` if no turbine is downstream; unlimited with `all_wakes`.
    fn compute_wake_reach(&self) -> Vec<Option<f64>> {
        let margin = 2.0 * self.turbine.diameter();
        (0..self.n_turbines())
            .map(|i| {
                if self.config.all_wakes {
                    return Some(f64::INFINITY);
                }
                let xi = self.rotor[i][0];
                self.rotor
                    .iter()
                    .enumerate()
                    .filter(|&(j, r)| j != i && r[0] > xi)
                    .map(|(_, r)| r[0] + margin)
                    .reduce(f64::max)
            })
            .collect()
    }

    /// Recompute every turbine's rotor-average velocity with wakes
    /// (docs/physics.md#rotor-average-cgi-7,
    /// docs/physics.md#dwm-wake-of-one-turbine-at-a-point-set):
    /// CGI-7 nodes, linear sum of all other turbines' deficit vectors. In turbulence each node
    /// also gets the field's fluctuation at time `t_amb` (s) (turbulence spec §3.1).
    fn update_sensors(&mut self, t_amb: f64) {
        // March the particles bracketing each rotor first, all together (the evaluation
        // below would otherwise march them one by one; the result is the same).
        self.march_brackets();
        let n = self.n_turbines();
        let mean = self.turning.as_ref().map(|_| self.mean_wind(t_amb));
        let radius = 0.5 * self.turbine.diameter();
        let wd_now = self.wd_deg.to_radians();
        for j in 0..n {
            let r = self.rotor[j];
            for (k, node) in CGI7.iter().enumerate() {
                self.nodes[k] = (r[1] + node.0 * radius, r[2] + node.1 * radius);
            }
            let mut acc = [[0.0; 3]; 7];
            let mut norm = [[0.0; 4]; 7];
            // The added turbulence at the farm's time t_n (DYNAMIKS' fs.time), also when the
            // ambient field is sampled at t_{n−1} (emission).
            let wakes = WakeSum::new(&self.turbulence, radius, wd_now, self.time);
            for i in (0..n).filter(|&i| i != j) {
                let (t, src) = (&mut self.trains[i], self.rotor[i]);
                wakes.add(t, i, src, r[0], &self.nodes, &mut acc, &mut norm);
            }
            let mut vel = [0.0; 3];
            if let Some([um, vm]) = mean {
                // A turning wind: the tilted mean (MetmastSite's mean_wind) plus the field.
                for (k, node) in CGI7.iter().enumerate() {
                    let (y, z) = self.nodes[k];
                    let a = match &mut self.turbulence {
                        Some(turb) => turb.inflow.velocity(r[0], y, z, t_amb),
                        None => [0.0; 3],
                    };
                    vel[0] += node.2 * (a[0] + um - acc[k][0]);
                    vel[1] += node.2 * (a[1] + vm - acc[k][1]);
                    vel[2] += node.2 * (a[2] - acc[k][2]);
                }
            } else if let Some(turb) = &mut self.turbulence {
                for (k, node) in CGI7.iter().enumerate() {
                    let (y, z) = self.nodes[k];
                    let a = turb.inflow.velocity(r[0], y, z, t_amb);
                    vel[0] += node.2 * (self.ws + a[0] - acc[k][0]);
                    vel[1] += node.2 * (a[1] - acc[k][1]);
                    vel[2] += node.2 * (a[2] - acc[k][2]);
                }
            } else {
                for (k, node) in CGI7.iter().enumerate() {
                    vel[0] += node.2 * (self.ws - acc[k][0]);
                    vel[1] += node.2 * (-acc[k][1]);
                    vel[2] += node.2 * (-acc[k][2]);
                }
            }
            self.rotor_vel[j] = vel;
        }
    }

    /// March the particles bracketing each rotor to their profile distances, all together in
    /// lane blocks: what the sensors' evaluation needs first, and all of the sensors' lasting
    /// effect on the particles.
    fn march_brackets(&mut self) {
        let n = self.n_turbines();
        let radius = 0.5 * self.turbine.diameter();
        self.jobs.clear();
        for j in 0..n {
            for i in (0..n).filter(|&i| i != j) {
                let t = &self.trains[i];
                for (p, x) in t.bracketing(self.rotor[j][0], radius) {
                    if x > t.profile[p].x + 1e-6
                        && !self.jobs.iter().any(|&(a, b, _)| a == i && b == p)
                    {
                        self.jobs.push((i, p, x));
                    }
                }
            }
        }
        self.march_jobs();
    }

    /// Rotor-average velocity of turbine `i` in the wind frame (m/s).
    pub fn rotor_velocity(&self, i: usize) -> [f64; 3] {
        self.rotor_vel[i]
    }

    /// Power of turbine `i` (W): P_tab(u cos γ) with u the rotor-average axial speed.
    pub fn power(&self, i: usize) -> f64 {
        self.turbine
            .power(self.rotor_vel[i][0], self.yaw_deg[i].to_radians())
    }

    /// Total farm power (W).
    pub fn farm_power(&self) -> f64 {
        (0..self.n_turbines()).map(|i| self.power(i)).sum()
    }

    /// Everything turbine `i` senses now (true values).
    pub fn state(&self, i: usize) -> TurbineState {
        let v = self.rotor_vel[i];
        TurbineState {
            velocity: v,
            ws: (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
            wd_deg: self.wd_deg + v[1].atan2(v[0]).to_degrees(),
            yaw_deg: self.yaw_deg[i],
            power: self.power(i),
            ct: self.turbine.ct(v[0], self.yaw_deg[i].to_radians()),
        }
    }

    /// The flow velocity (u, v, w) in the wind frame at points of the plane x = `x` (wind
    /// frame, m), `points` = (y, z). All wakes are summed, plus the turbulent fluctuations at
    /// the current time if the farm has a field. This evolves particle profiles
    /// lazily, so it is kept off the simulation path: call it on a clone (as
    /// [`DwmFarm::flow_field`] does).
    pub(crate) fn velocity_in_plane(&mut self, x: f64, points: &[(f64, f64)]) -> Vec<[f64; 3]> {
        let radius = 0.5 * self.turbine.diameter();
        let wd_now = self.wd_deg.to_radians();
        let mut acc = vec![[0.0; 3]; points.len()];
        let wakes = WakeSum::new(&self.turbulence, radius, wd_now, self.time);
        let mut norm = vec![
            [0.0; 4];
            if wakes.added.is_some() {
                points.len()
            } else {
                0
            }
        ];
        for (i, t) in self.trains.iter_mut().enumerate() {
            wakes.add(t, i, self.rotor[i], x, points, &mut acc, &mut norm);
        }
        if let Some(turb) = &mut self.turbulence {
            let time = self.time;
            return acc
                .iter()
                .zip(points)
                .map(|(d, &(y, z))| {
                    let a = turb.inflow.velocity(x, y, z, time);
                    [self.ws + a[0] - d[0], a[1] - d[1], a[2] - d[2]]
                })
                .collect();
        }
        acc.iter().map(|d| [self.ws - d[0], -d[1], -d[2]]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skipping_unreachable_particles_changes_no_observable() {
        let mut cfg = DwmConfig::default();
        let layout =
            Layout::new(vec![0.0, 560.0, 1120.0, 300.0], vec![0.0, 0.0, 40.0, 400.0]).unwrap();
        let mut fast =
            DwmFarm::new(Turbine::v80(), layout.clone(), 7.0, 268.0, cfg.clone()).unwrap();
        cfg.all_wakes = true;
        let mut full = DwmFarm::new(Turbine::v80(), layout, 7.0, 268.0, cfg).unwrap();
        for k in 0..150 {
            let target = [25.0 * ((k / 30) % 2) as f64, -10.0, 5.0, 0.0];
            fast.yaw_toward(&target);
            full.yaw_toward(&target);
            fast.step();
            full.step();
            for i in 0..4 {
                assert_eq!(
                    fast.rotor_velocity(i),
                    full.rotor_velocity(i),
                    "step {k} turbine {i}"
                );
            }
        }
    }

    fn paper_farm(ws: f64, wd: f64, dt: f64) -> DwmFarm {
        let cfg = DwmConfig {
            dt_s: dt,
            ..DwmConfig::default()
        };
        DwmFarm::new(Turbine::v80(), Layout::paper(80.0), ws, wd, cfg).unwrap()
    }

    #[test]
    fn particle_count_and_filter_match_spec() {
        // docs/physics.md#dwm-particles-and-the-ring-buffer: P = 42 for 7 D;
        // docs/physics.md#c7-low-pass-filter: α = 0.460712 at dt 5, 0.119666 at dt 1.
        let f = paper_farm(6.5, 270.0, 5.0);
        assert_eq!(f.particles_per_turbine(), 42);
        assert!((f.alpha - 0.460712).abs() < 1e-6);
        assert!((paper_farm(6.5, 270.0, 1.0).alpha - 0.119666).abs() < 1e-6);
        assert_eq!(paper_farm(6.5, 273.0, 5.0).particles_per_turbine(), 42);
    }

    /// u2 against the C6 value to its printed digits (half a unit of the fifth decimal) and
    /// against DYNAMIKS' own, `u_1` of `dwm_yaw_sweep_ws6.5.csv` at dt 5, to 1e-9 m/s
    /// (measured 2026-12-24: below 1e-12 m/s at γ = 0 and 20°; the margin leaves room for a
    /// rounding-level change of the yaw arithmetic, as in
    /// `tests/physics_tests/dwm_reference.rs`).
    fn assert_u2(u2: f64, printed: f64, dynamiks: f64) {
        assert!((u2 - printed).abs() <= 5e-6, "u2 = {u2}, C6 {printed}");
        assert!(
            (u2 - dynamiks).abs() <= 1e-9,
            "u2 = {u2}, DYNAMIKS {dynamiks}"
        );
    }

    #[test]
    fn aligned_steady_state_matches_c6() {
        // docs/physics.md#c6-full-dwm: dt 5, γ = 0: u2 = 2.87645 m/s, P1 = 371 kW, P2 = 0.
        let mut f = paper_farm(6.5, 270.0, 5.0);
        f.run(400.0);
        assert_u2(f.rotor_velocity(1)[0], 2.87645, 2.8764452105085763);
        assert_eq!(f.power(1), 0.0);
        assert!((f.power(0) - 371_000.0).abs() < 1e-6);
    }

    #[test]
    fn yawed_steady_state_matches_c6() {
        // docs/physics.md#c6-full-dwm: dt 5, γ = 20°: u2 = 5.73756 m/s.
        let mut f = paper_farm(6.5, 270.0, 5.0);
        f.set_yaw_deg(&[20.0, 0.0]);
        f.run(600.0);
        assert_u2(f.rotor_velocity(1)[0], 5.73756, 5.737557553028546);
    }

    fn ramp(n: usize, from: f64, per_step: f64) -> Vec<f64> {
        (0..n).map(|k| from + per_step * k as f64).collect()
    }

    #[test]
    fn a_turn_keeps_every_particle_at_its_distance_from_the_centre() {
        let mut f = paper_farm(6.5, 268.0, 5.0);
        f.set_yaw_deg(&[15.0, 0.0]);
        f.run(300.0);
        let (ce, cn) = f.layout.bbox_centre();
        let radii = |f: &DwmFarm| -> Vec<f64> {
            f.trains
                .iter()
                .flat_map(|t| t.pos.iter().map(|p| (p[0] - ce).hypot(p[1] - cn)))
                .collect()
        };
        let speeds = |f: &DwmFarm| -> Vec<f64> {
            f.trains
                .iter()
                .flat_map(|t| t.vel.iter().map(|v| v[0].hypot(v[1])))
                .collect()
        };
        for turn in [0.4, -3.0, 17.0, -90.0, 181.0] {
            let (r0, s0) = (radii(&f), speeds(&f));
            let wd = f.wd_deg() + turn;
            f.set_wind_direction(wd, YawFrame::Wind);
            for (a, b) in r0.iter().zip(radii(&f)) {
                assert!(
                    (a - b).abs() < 1e-9 * a.max(1.0),
                    "turn {turn}: radius {a} -> {b}"
                );
            }
            for (a, b) in s0.iter().zip(speeds(&f)) {
                assert!(
                    (a - b).abs() < 1e-12 * a.max(1.0),
                    "turn {turn}: speed {a} -> {b}"
                );
            }
            assert_eq!(f.yaw_deg(0), 15.0, "the wind frame keeps the misalignment");
            let (xw, yw) = f.layout.wind_frame(wd);
            for i in 0..2 {
                assert_eq!(f.rotor[i][..2], [xw[i], yw[i]]);
            }
        }
    }

    #[test]
    fn a_constant_series_is_the_constant_farm_bit_for_bit() {
        use crate::dwm::inflow::TurbulentInflow;
        use turbulence::RandomTurbulence;
        let cfg = DwmConfig::default();
        let layout = Layout::new(vec![0.0, 560.0, 1120.0], vec![0.0, 30.0, -20.0]).unwrap();
        for turbulent in [false, true] {
            let build = |series: Option<WindDirectionSeries>| {
                let mut f =
                    DwmFarm::new(Turbine::v80(), layout.clone(), 7.0, 268.0, cfg.clone()).unwrap();
                if turbulent {
                    let field = RandomTurbulence::new(0.1, 7.0, 11).unwrap();
                    f = f.with_turbulence(TurbulentInflow::from(field)).unwrap();
                }
                match series {
                    Some(s) => f.with_wind_direction_series(s, YawFrame::Ground).unwrap(),
                    None => f,
                }
            };
            let series = WindDirectionSeries::windgym(&[268.0; 300], 5.0, &layout, 80.0).unwrap();
            let (mut a, mut b) = (build(None), build(Some(series)));
            for k in 0..250 {
                let target = [20.0 * ((k / 40) % 2) as f64, -10.0, 0.0];
                a.yaw_toward(&target);
                b.yaw_toward(&target);
                a.step();
                b.step();
                for i in 0..3 {
                    let (va, vb) = (a.rotor_velocity(i), b.rotor_velocity(i));
                    assert_eq!(
                        va.map(f64::to_bits),
                        vb.map(f64::to_bits),
                        "step {k} turbine {i}"
                    );
                    assert_eq!(a.power(i).to_bits(), b.power(i).to_bits());
                    assert_eq!(a.yaw_deg(i).to_bits(), b.yaw_deg(i).to_bits());
                }
            }
        }
    }

    #[test]
    fn the_ground_frame_adds_each_turn_to_the_yaw_and_the_wind_frame_does_not() {
        let layout = Layout::paper(80.0);
        // 0.3° per step, under the 0.409° limit: the frame is the series.
        let wd = ramp(80, 266.0, 0.3);
        for frame in [YawFrame::Wind, YawFrame::Ground] {
            let series = WindDirectionSeries::windgym(&wd, 5.0, &layout, 80.0).unwrap();
            let mut f = DwmFarm::new_turning(
                Turbine::v80(),
                layout.clone(),
                6.5,
                series,
                frame,
                DwmConfig::default(),
                0,
            )
            .unwrap();
            assert_eq!(f.wd_deg(), 266.0);
            f.set_yaw_deg(&[5.0, 0.0]);
            for (k, &want_wd) in wd.iter().enumerate().take(60).skip(1) {
                let (wd0, y0) = (f.wd_deg(), f.yaw_deg(0));
                f.step();
                assert!(
                    (f.wd_deg() - want_wd).abs() < 1e-12,
                    "step {k}: frame {}",
                    f.wd_deg()
                );
                let turn = f.wd_deg() - wd0;
                let want = if frame == YawFrame::Ground {
                    y0 + turn
                } else {
                    y0
                };
                assert!((f.yaw_deg(0) - want).abs() < 1e-12, "{frame:?} step {k}");
            }
        }
    }

    #[test]
    fn a_series_is_attached_before_the_first_step_at_its_own_start() {
        let layout = Layout::paper(80.0);
        let series =
            WindDirectionSeries::windgym(&ramp(10, 265.0, 0.1), 5.0, &layout, 80.0).unwrap();
        let e = paper_farm(6.5, 270.0, 5.0)
            .with_wind_direction_series(series.clone(), YawFrame::Wind)
            .unwrap_err();
        assert!(
            e.to_string().contains("`wd_series`") && e.to_string().contains("265"),
            "{e}"
        );
        let mut f = paper_farm(6.5, 265.0, 5.0);
        f.step();
        let e = f
            .with_wind_direction_series(series, YawFrame::Wind)
            .unwrap_err();
        assert!(e.to_string().contains("before the first step"), "{e}");
    }

    #[test]
    fn wake_arrives_at_the_spec_time() {
        // docs/physics.md#c6-full-dwm: at dt 5 the aligned wake reaches WT2 at t = 120 s.
        let mut f = paper_farm(6.5, 270.0, 5.0);
        let mut arrival = None;
        for _ in 0..40 {
            f.step();
            if arrival.is_none() && f.rotor_velocity(1)[0] < 6.4 {
                arrival = Some(f.time());
            }
        }
        assert_eq!(arrival, Some(120.0));
    }
}

#[cfg(test)]
#[path = "farm_turbulence_tests.rs"]
mod turbulence_tests;
