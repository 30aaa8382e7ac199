//! `windarena steady`: steady-state powers at given yaws.

use super::farm_args::{check_ti, per_turbine, resolve};
use crate::cli::SteadyArgs;
use crate::usage;
use anyhow::Result;
use physics::steady::{Inflow, SteadyWakeModel};
use serde_json::json;

/// Run the command.
pub fn run(args: &SteadyArgs) -> Result<()> {
    let farm = resolve(&args.farm)?;
    check_ti(args.ti)?;
    let n = farm.layout.len();
    let yaw = per_turbine("yaw", &args.yaw, n, 90.0)?;
    let model = SteadyWakeModel::pywake_default(farm.turbine.clone());
    let mut eval = model.farm(farm.layout.clone());
    let inflow = Inflow::new(farm.ws, farm.wd).with_ti(args.ti);
    let total = match eval.evaluate(&inflow, &yaw) {
        Ok(p) => p,
        Err(e) => usage!("{e}"),
    };
    if args.json {
        let turbines: Vec<_> = (0..n)
            .map(|i| {
                json!({
                    "x_m": farm.layout.x()[i], "y_m": farm.layout.y()[i], "yaw_deg": yaw[i],
                    "ws_eff": eval.ws_eff()[i], "ti_eff": eval.ti_eff()[i],
                    "ct": eval.ct()[i], "power_w": eval.power()[i],
                })
            })
            .collect();
        let out = json!({
            "model": "Blondel_Cathelain_2020 + CrespoHernandez + Jimenez (linear sum)",
            "ws": farm.ws, "wd": farm.wd, "ti": args.ti,
            "turbines": turbines, "farm_power_w": total,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "steady state at ws {} m/s, wd {}°, TI {} ({} turbines)",
            farm.ws, farm.wd, args.ti, n
        );
        println!(
            "{:>4} {:>9} {:>9} {:>8} {:>8} {:>8} {:>7} {:>12}",
            "wt", "x (m)", "y (m)", "yaw (°)", "ws_eff", "ti_eff", "ct", "power (W)"
        );
        for (i, y) in yaw.iter().enumerate() {
            println!(
                "{:>4} {:>9.1} {:>9.1} {:>8.2} {:>8.4} {:>8.4} {:>7.4} {:>12.1}",
                i,
                farm.layout.x()[i],
                farm.layout.y()[i],
                y,
                eval.ws_eff()[i],
                eval.ti_eff()[i],
                eval.ct()[i],
                eval.power()[i]
            );
        }
        println!("farm power: {total:.1} W");
    }
    Ok(())
}
