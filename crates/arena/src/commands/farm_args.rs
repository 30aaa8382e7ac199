//! Turning the farm arguments into physics inputs, with errors that name the argument.

use crate::cli::FarmArgs;
use crate::usage;
use anyhow::Result;
use physics::{Layout, Turbine};
use turbulence::memory::format_bytes;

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
    let turbine = load_turbine(&args.turbine)?;
    let layout = parse_layout(&args.layout, turbine.diameter())?;
    Ok(Farm {
        turbine,
        layout,
        ws: args.ws,
        wd: args.wd,
    })
}

/// `--turbine`: the file's turbine, or the Vestas V80 when none is given.
pub fn load_turbine(path: &Option<std::path::PathBuf>) -> Result<Turbine> {
    match path {
        None => Ok(Turbine::v80()),
        Some(p) => match Turbine::load(p) {
            Ok(t) => Ok(t),
            Err(e) => usage!("--turbine: {e}"),
        },
    }
}

/// `--layout`: [`Layout::from_spec`], its errors naming the flag.
pub fn parse_layout(spec: &str, d: f64) -> Result<Layout> {
    match Layout::from_spec(spec, d) {
        Ok(l) => Ok(l),
        Err(e) => usage!("--layout {spec}: {e}"),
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

/// Refuse, naming `--layout`, a farm whose DWM state cannot fit in the memory available now:
/// `farms` DWM farms (an environment holds two: the controlled one and its baseline) at any
/// wind direction in `wd_range` (degrees), estimated before anything is allocated
/// ([`physics::dwm::DwmFarm::estimated_bytes`]). Without a readable `/proc/meminfo` nothing is
/// checked.
pub fn check_memory(
    spec: &str,
    turbine: &Turbine,
    layout: &Layout,
    wd_range: [f64; 2],
    dwm: &physics::dwm::DwmConfig,
    farms: u64,
) -> Result<()> {
    let Some(limit) = turbulence::memory::available() else {
        return Ok(());
    };
    let mut per_farm = 0u64;
    for k in 0..=6 {
        let wd = wd_range[0] + (wd_range[1] - wd_range[0]) * k as f64 / 6.0;
        match physics::dwm::DwmFarm::estimated_bytes(turbine, layout, wd, dwm) {
            Ok(b) => per_farm = per_farm.max(b),
            Err(e) => usage!("{e}"),
        }
    }
    let need = per_farm.saturating_mul(farms);
    if need > limit {
        usage!(
            "--layout {spec}: {} turbines need about {} of DWM state ({farms} farms × {}), more than the {} of memory available; choose a smaller farm",
            layout.len(),
            format_bytes(need),
            format_bytes(per_farm),
            format_bytes(limit)
        );
    }
    Ok(())
}

/// Check a turbulence intensity.
pub fn check_ti(ti: f64) -> Result<()> {
    if !(ti.is_finite() && (0.0..1.0).contains(&ti)) {
        usage!("--ti must be a turbulence intensity in [0, 1), got {ti}");
    }
    Ok(())
}

/// Set `--turbulence` and its flags in `dwm`, and check them on the farm now (generating or
/// reading the box once; it stays cached for the environments), so that a bad value is a usage
/// error naming its flag before anything is written.
pub fn apply_turbulence(
    args: &crate::cli::TurbulenceArgs,
    dwm: &mut physics::dwm::DwmConfig,
    turbine: &Turbine,
    layout: &Layout,
    ws: f64,
) -> Result<()> {
    use crate::cli::TurbulenceKindArg as K;
    use turbulence::{AddedTurbulenceKind, TurbulenceConfig, TurbulenceKind};
    let kind = match args.turbulence {
        K::None => TurbulenceKind::None,
        K::Mann => TurbulenceKind::Mann,
        K::Random => TurbulenceKind::Random,
        K::File => TurbulenceKind::File,
    };
    fn triple<T: Copy>(flag: &str, v: &Option<Vec<T>>) -> Result<Option<[T; 3]>> {
        match v.as_deref() {
            None => Ok(None),
            Some(&[a, b, c]) => Ok(Some([a, b, c])),
            Some(v) => usage!("--{flag} takes three values, got {}", v.len()),
        }
    }
    let n = triple("box-grid", &args.box_grid)?;
    let spacing = triple("box-spacing", &args.box_spacing)?;
    if kind == TurbulenceKind::None {
        for (given, flag) in [
            (args.turbulence_box.is_some(), "--turbulence-box"),
            (n.is_some(), "--box-grid"),
            (spacing.is_some(), "--box-spacing"),
            (
                args.added_turbulence != crate::cli::AddedTurbulenceArg::None,
                "--added-turbulence",
            ),
        ] {
            if given {
                usage!("{flag} needs --turbulence mann, random or file");
            }
        }
        let ti = args.ti.unwrap_or(0.0);
        check_ti(ti)?;
        dwm.ti = ti;
        dwm.turbulence = TurbulenceConfig::default();
        return Ok(());
    }
    if args.turbulence_box.is_some() && kind != TurbulenceKind::File {
        usage!("--turbulence-box needs --turbulence file");
    }
    let added = match args.added_turbulence {
        crate::cli::AddedTurbulenceArg::None => AddedTurbulenceKind::None,
        crate::cli::AddedTurbulenceArg::Autoscaling => AddedTurbulenceKind::Autoscaling,
        crate::cli::AddedTurbulenceArg::Synchronized => AddedTurbulenceKind::Synchronized,
    };
    let cfg = TurbulenceConfig {
        kind,
        added,
        ti: args.ti.unwrap_or(TurbulenceConfig::default().ti),
        seed: args.turbulence_seed,
        path: args.turbulence_box.clone(),
        n,
        spacing,
        ..TurbulenceConfig::default()
    };
    // A box the host has no memory for is refused here too, before it is made (its key is
    // `n`, or `path` for a file box).
    if let Err(e) = physics::dwm::inflow::configured_inflow(&cfg, turbine, layout, ws, 0) {
        let flag = match e.key {
            "ti" => "--ti",
            "n" => "--box-grid",
            "spacing" => "--box-spacing",
            "path" => "--turbulence-box",
            "added" => "--added-turbulence",
            _ => "--turbulence",
        };
        usage!("{flag}: {e}");
    }
    dwm.turbulence = cfg;
    Ok(())
}

/// The game `train` (and `audit` without a run) sets up from its flags: the turbine, the
/// checked layout and the environment settings, with the memory of `n_envs` environment copies
/// (each holds the controlled farm and its baseline) checked before anything is written.
pub fn game(
    world: &crate::cli::WorldArgs,
    n_envs: usize,
) -> Result<(Turbine, Layout, env::EnvConfig)> {
    let layout_spec = world.layout.as_str();
    let turbine = load_turbine(&world.turbine)?;
    let layout = parse_layout(layout_spec, turbine.diameter())?;
    let mut env = env::EnvConfig::default();
    world.game.apply(&mut env)?;
    apply_turbulence(
        &world.turbulence,
        &mut env.twin.dwm,
        &turbine,
        &layout,
        env.inflow.ws[0],
    )?;
    check_memory(
        layout_spec,
        &turbine,
        &layout,
        env.inflow.wd,
        &env.twin.dwm,
        2 * n_envs as u64,
    )?;
    Ok((turbine, layout, env))
}
