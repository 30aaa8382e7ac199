//! Turbulent inflow for the DWM farm (docs/turbulence.md#the-dwm-coupling): which field a farm
//! samples, the TI it hands the Ainslie eddy viscosity, and the first-order low-pass filter
//! of the particle velocities (DYNAMIKS 0.0.7 `FirstOrderLowPass`).

use crate::{Layout, Turbine};
use turbulence::{
    shared_hawc2, shared_mann, FrozenField, RandomTurbulence, TurbulenceConfig,
    TurbulenceConfigError, TurbulenceKind,
};

/// The ambient fluctuations a [`DwmFarm`](super::DwmFarm) samples, on top of its mean wind.
///
/// A frozen box is cheap to clone and shares its data (`Arc`), so the controlled farm and its
/// baseline can see the same turbulence. White noise carries its own random stream: each farm
/// needs its own, and a run is reproducible because the farm queries it in a fixed order.
#[derive(Debug, Clone)]
pub enum TurbulentInflow {
    /// A Mann or HAWC2 box advected at its transport speed (DYNAMIKS' `MannTurbulenceField`).
    Frozen(FrozenField),
    /// Uncorrelated white noise (DYNAMIKS' `RandomTurbulence`), advected at the mean wind.
    /// (Boxed: its stream state is large beside a shared box.)
    Random(Box<RandomTurbulence>),
}

impl TurbulentInflow {
    /// Fluctuation (u′, v′, w′) in m/s at internal-frame point (x, y, z) and time `t` (s).
    #[inline]
    pub(crate) fn velocity(&mut self, x: f64, y: f64, z: f64, t: f64) -> [f64; 3] {
        match self {
            TurbulentInflow::Frozen(f) => f.velocity(x, y, z, t),
            TurbulentInflow::Random(r) => r.next_velocity(),
        }
    }

    /// The TI DYNAMIKS hands the Ainslie model for this field (turbulence spec §1.9): the
    /// theoretical TI at the transport speed for a box with Mann parameters, the noise TI for
    /// white noise, `None` for a box without spectral parameters.
    pub fn ainslie_ti(&self) -> Option<f64> {
        match self {
            TurbulentInflow::Frozen(f) => f.turbulence_intensity(),
            TurbulentInflow::Random(r) => Some(r.ti()),
        }
    }

    /// Transport speed U_T (m/s): the box's for a frozen field, the mean wind `ws` for noise.
    pub fn transport_speed(&self, ws: f64) -> f64 {
        match self {
            TurbulentInflow::Frozen(f) => f.transport_speed(),
            TurbulentInflow::Random(_) => ws,
        }
    }
}

impl From<FrozenField> for TurbulentInflow {
    fn from(f: FrozenField) -> Self {
        TurbulentInflow::Frozen(f)
    }
}

impl From<RandomTurbulence> for TurbulentInflow {
    fn from(r: RandomTurbulence) -> Self {
        TurbulentInflow::Random(Box::new(r))
    }
}

/// The largest distance between two turbines of `layout` (m): the lateral extent the farm can
/// take at any wind direction, so one box grid serves every direction of a run.
pub fn farm_span(layout: &Layout) -> f64 {
    let (x, y) = (layout.x(), layout.y());
    let mut span: f64 = 0.0;
    for i in 0..x.len() {
        for j in 0..i {
            span = span.max((x[i] - x[j]).hypot(y[i] - y[j]));
        }
    }
    span
}

/// The inflow `config` describes, realisation `draw`, for a farm of `turbine`s at `layout` in
/// mean wind `ws` (m/s) whose rotor centres are at `rotor` (internal frame); `None` for
/// laminar inflow (docs/turbulence.md#turbulence-in-the-environment).
///
/// A Mann or file box is fetched from the process-wide cache (one per description), checked to
/// cover the farm, and placed with the draw's x and y offsets, its z origin at the ground; it
/// moves at `ws` and is scaled to `config.ti` at `ws` (a Mann box by its theoretical TI, as
/// hipersim's `scale_TI`; a file box by its sample σ_u). White noise gets the draw's seed.
pub fn configured_inflow(
    config: &TurbulenceConfig,
    turbine: &Turbine,
    layout: &Layout,
    ws: f64,
    draw: u64,
) -> Result<Option<TurbulentInflow>, TurbulenceConfigError> {
    config.validate()?;
    let real = config.realisation(draw);
    let err = |key: &'static str| {
        move |e: turbulence::TurbulenceError| TurbulenceConfigError {
            key,
            message: e.to_string(),
        }
    };
    let (d, hub) = (turbine.diameter(), turbine.hub_height());
    let span = farm_span(layout);
    let (boxed, factor) = match config.kind {
        TurbulenceKind::None => return Ok(None),
        TurbulenceKind::Random => {
            let noise = RandomTurbulence::new(config.ti, ws, real.noise_seed).map_err(err("ti"))?;
            return Ok(Some(noise.into()));
        }
        TurbulenceKind::Mann => {
            let (n, spacing) = config.grid(d, hub, span);
            config.check_coverage(n, spacing, d, hub, span)?;
            let boxed = shared_mann(&config.mann_params(n, spacing)).map_err(err("n"))?;
            let factor = config.ti / boxed.theoretical_ti(ws).map_err(err("ti"))?;
            (boxed, factor)
        }
        TurbulenceKind::File => {
            let (n, spacing) = config.grid(d, hub, span);
            config.check_coverage(n, spacing, d, hub, span)?;
            let base = config
                .path
                .as_deref()
                .expect("validated: a file box has a path");
            let boxed = shared_hawc2(base, n, spacing).map_err(err("path"))?;
            let sigma_u = boxed.mean_and_std().1[0];
            if sigma_u.is_nan() || sigma_u <= 0.0 {
                return Err(TurbulenceConfigError {
                    key: "path",
                    message: format!("the box's u has no variance (σ_u = {sigma_u}), so it cannot be scaled to TI {}", config.ti),
                });
            }
            (boxed, config.ti * ws / sigma_u)
        }
    };
    let extent = boxed.extent();
    let offset = [
        real.offset_fraction[0] * extent[0],
        real.offset_fraction[1] * extent[1],
        0.0,
    ];
    let field = FrozenField::new(boxed, ws, offset)
        .and_then(|f| f.scaled(factor))
        .map_err(err("ti"))?;
    // A file box has no Mann parameters: after scaling, its TI is the target by construction.
    let field = match field.turbulence_intensity() {
        Some(_) => field,
        None => field
            .with_turbulence_intensity(config.ti)
            .map_err(err("ti"))?,
    };
    Ok(Some(field.into()))
}

/// Coefficient α of the first-order low-pass y_n = (1 − α)·y_{n−1} + α·x_n with cut-off `fc`
/// (Hz) at time step `dt` (s): ω = 2π·fc·dt, α = cos ω − 1 + √(cos²ω − 4 cos ω + 3), which puts
/// the −3 dB point exactly at fc (docs/physics.md#base-velocity-and-the-cut-off-filter). `None`
/// above the Nyquist limit fc > 0.5/dt, which DYNAMIKS refuses.
pub fn low_pass_alpha(fc: f64, dt: f64) -> Option<f64> {
    if fc > 0.5 / dt {
        return None;
    }
    let om = 2.0 * std::f64::consts::PI * fc * dt;
    let co = om.cos();
    Some(co - 1.0 + (co * co - 4.0 * co + 3.0).sqrt())
}

/// |H(f)| of that filter at frequency `f` (Hz): α/|1 − (1 − α)·e^{−iω}|, ω = 2π·f·dt.
pub fn low_pass_gain(alpha: f64, f: f64, dt: f64) -> f64 {
    let om = 2.0 * std::f64::consts::PI * f * dt;
    let (s, c) = om.sin_cos();
    let re = 1.0 - (1.0 - alpha) * c;
    let im = (1.0 - alpha) * s;
    alpha / (re * re + im * im).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_matches_checkpoint_c_t1() {
        // turbulence spec C-T1: ws 6.5, D 80, f_c = U/(4D).
        let fc: f64 = 6.5 / (4.0 * 80.0);
        assert!((fc - 0.0203125).abs() < 1e-15);
        let a5 = low_pass_alpha(fc, 5.0).unwrap();
        let a1 = low_pass_alpha(fc, 1.0).unwrap();
        assert!((a5 - 0.460712066).abs() < 1e-9, "α(dt 5) = {a5}");
        assert!((a1 - 0.119666365).abs() < 1e-9, "α(dt 1) = {a1}");
        for (a, dt) in [
            (a5, 5.0),
            (a1, 1.0),
            (low_pass_alpha(fc, 0.1).unwrap(), 0.1),
        ] {
            assert!((low_pass_gain(a, fc, dt) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
        }
        assert!((low_pass_gain(a5, fc / 2.0, 5.0) - 0.892121).abs() < 1e-6);
        assert!((low_pass_gain(a5, 2.0 * fc, 5.0) - 0.465928).abs() < 1e-6);
        // White-noise variance ratio α/(2 − α).
        assert!((a5 / (2.0 - a5) - 0.299302).abs() < 1e-6);
        assert!((a1 / (2.0 - a1) - 0.0636410).abs() < 1e-7);
    }

    #[test]
    fn filter_passes_slow_and_stops_fast_fluctuations() {
        let fc: f64 = 6.5 / (4.0 * 80.0);
        let dt = 1.0;
        let a = low_pass_alpha(fc, dt).unwrap();
        // f ≪ f_c: gain ≈ 1; f ≫ f_c (up to Nyquist): gain ≪ 1, and falling.
        assert!((low_pass_gain(a, fc / 100.0, dt) - 1.0).abs() < 1e-4);
        assert!((low_pass_gain(a, 0.0, dt) - 1.0).abs() < 1e-14);
        let g10 = low_pass_gain(a, 10.0 * fc, dt);
        let gn = low_pass_gain(a, 0.5 / dt, dt);
        assert!(
            g10 < 0.12 && gn < g10,
            "gain {g10} at 10 f_c, {gn} at Nyquist"
        );
        // The time-domain recursion gives the same gain: a sinusoid well above f_c is damped.
        for (f, expect) in [
            (fc / 50.0, low_pass_gain(a, fc / 50.0, dt)),
            (10.0 * fc, g10),
        ] {
            let mut y = 0.0;
            let mut peak: f64 = 0.0;
            let n = (200.0 / (f * dt)) as usize;
            for k in 0..n {
                let x = (2.0 * std::f64::consts::PI * f * k as f64 * dt).sin();
                y = (1.0 - a) * y + a * x;
                if k > n / 2 {
                    peak = peak.max(y.abs());
                }
            }
            assert!(
                (peak - expect).abs() < 0.01 * expect + 1e-3,
                "f {f}: {peak} vs {expect}"
            );
        }
        // Refused above Nyquist, as DYNAMIKS' constructor.
        assert_eq!(low_pass_alpha(0.6, 1.0), None);
    }
}
