//! `windarena optimize`: PyWake-style yaw setpoints by serial refine.

use super::farm_args::{check_ti, resolve};
use crate::cli::OptimizeArgs;
use crate::usage;
use anyhow::Result;
use physics::steady::{Inflow, SerialRefine, SteadyWakeModel};
use serde_json::json;
use std::time::Instant;

/// Run the command.
pub fn run(args: &OptimizeArgs) -> Result<()> {
    let farm = resolve(&args.farm)?;
    check_ti(args.ti)?;
    if !(args.yaw_max.is_finite() && args.yaw_max > 0.0 && args.yaw_max <= 90.0) {
        usage!("--yaw-max must be in (0, 90] degrees, got {}", args.yaw_max);
    }
    let model = SteadyWakeModel::pywake_default(farm.turbine.clone());
    let mut eval = model.farm(farm.layout.clone());
    let inflow = Inflow::new(farm.ws, farm.wd).with_ti(args.ti);
    let opt = SerialRefine {
        yaw_max_deg: args.yaw_max,
        ..SerialRefine::default()
    };
    let t0 = Instant::now();
    let best = match opt.optimize(&mut eval, &inflow) {
        Ok(b) => b,
        Err(e) => usage!("{e}"),
    };
    let us = t0.elapsed().as_secs_f64() * 1e6;
    if args.json {
        let out = json!({
            "ws": farm.ws, "wd": farm.wd, "ti": args.ti, "yaw_max_deg": args.yaw_max,
            "setpoints_deg": best.yaw_deg,
            "farm_power_w": best.power, "farm_power_zero_yaw_w": best.power_zero_yaw,
            "gain": best.gain(), "evaluations": best.evaluations, "time_us": us,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "serial-refine optimum at ws {} m/s, wd {}°, TI {} (±{}°, {} evaluations, {:.0} µs)",
            farm.ws, farm.wd, args.ti, args.yaw_max, best.evaluations, us
        );
        for (i, y) in best.yaw_deg.iter().enumerate() {
            println!("  WT{i}: {y:+.5}°");
        }
        println!(
            "farm power {:.1} W vs {:.1} W at zero yaw: {:+.2} %",
            best.power,
            best.power_zero_yaw,
            100.0 * best.gain()
        );
    }
    Ok(())
}
