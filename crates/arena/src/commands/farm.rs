//! Turning the farm arguments into physics inputs, with errors that name the argument.

use crate::cli::FarmArgs;
use crate::usage;
use anyhow::Result;
use physics::{Layout, Turbine};

/// Validated farm and inflow.
pub struct Farm {
    /// Turbine model.
    pub turbine: Turbine,
    /// Layout (ground frame).
    pub layout: Layout,
    /// Free-stream wind speed (m/s).
    pub ws: f64,
    /// Wind direction (degrees).
    pub wd: f64,
}

/// Check `--ws`, `--wd`, `--turbine` and `--layout`.
pub fn resolve(args: &FarmArgs) -> Result<Farm> {
    if !(args.ws.is_finite() && args.ws > 0.0) {
        usage!("--ws must be a positive wind speed in m/s, got {}", args.ws);
    }
    if !(args.wd.is_finite() && (0.0..360.0).contains(&args.wd)) {
        usage!(
            "--wd must be a wind direction in [0, 360) degrees, got {}",
            args.wd
        );
    }
    let turbine = match &args.turbine {
        None => Turbine::v80(),
        Some(p) => match Turbine::load(p) {
            Ok(t) => t,
            Err(e) => usage!("--turbine: {e}"),
        },
    };
    let layout = parse_layout(&args.layout, turbine.diameter())?;
    Ok(Farm {
        turbine,
        layout,
        ws: args.ws,
        wd: args.wd,
    })
}

/// `paper`, `NXxNY` (a grid at 7 D × 5 D), `NXxNY@SXxSY` (spacings in D) or a CSV path.
pub fn parse_layout(spec: &str, d: f64) -> Result<Layout> {
    if spec == "paper" {
        return Ok(Layout::paper(d));
    }
    let (grid, spacing) = match spec.split_once('@') {
        Some((g, s)) => (g, Some(s)),
        None => (spec, None),
    };
    if let Some((a, b)) = grid.split_once('x') {
        if let (Ok(nx), Ok(ny)) = (a.parse::<usize>(), b.parse::<usize>()) {
            if nx == 0 || ny == 0 {
                usage!("--layout {spec}: a grid needs at least one turbine per side");
            }
            let (sx, sy) = match spacing {
                None => (7.0, 5.0),
                Some(s) => match s
                    .split_once('x')
                    .map(|(x, y)| (x.parse::<f64>(), y.parse::<f64>()))
                {
                    Some((Ok(x), Ok(y))) if x.is_finite() && y.is_finite() && x > 0.0 && y > 0.0 => {
                        (x, y)
                    }
                    _ => usage!(
                        "--layout {spec}: the spacings after `@` must be two positive numbers of rotor diameters, like `@7x5`"
                    ),
                },
            };
            return match Layout::grid(nx, ny, sx * d, sy * d) {
                Ok(l) => Ok(l),
                Err(e) => usage!("--layout {spec}: {e}"),
            };
        }
    }
    let path = std::path::Path::new(spec);
    if !path.is_file() {
        usage!(
            "--layout: `{spec}` is neither `paper`, a grid like `3x3` or `3x3@7x5`, nor a CSV file"
        );
    }
    match Layout::load_csv(path) {
        Ok(l) => Ok(l),
        Err(e) => usage!("--layout: {e}"),
    }
}

/// Check a per-turbine list (`--yaw`, `--yaw-target`): one finite value per turbine within
/// ±`limit` degrees; `None` gives zeros.
pub fn per_turbine(name: &str, v: &Option<Vec<f64>>, n: usize, limit: f64) -> Result<Vec<f64>> {
    let Some(v) = v else {
        return Ok(vec![0.0; n]);
    };
    if v.len() != n {
        usage!(
            "--{name} needs one value per turbine: the layout has {n}, got {}",
            v.len()
        );
    }
    if let Some((i, x)) = v
        .iter()
        .enumerate()
        .find(|(_, x)| !(x.is_finite() && x.abs() <= limit))
    {
        usage!("--{name}: turbine {i} has {x}°, outside ±{limit}°");
    }
    Ok(v.clone())
}

/// Check a turbulence intensity.
pub fn check_ti(ti: f64) -> Result<()> {
    if !(ti.is_finite() && (0.0..1.0).contains(&ti)) {
        usage!("--ti must be a turbulence intensity in [0, 1), got {ti}");
    }
    Ok(())
}
