//! `windarena simulate`: the DWM farm and its zero-yaw baseline in time, as the environment
//! runs them (reset and warm-up as DESIGN §1), with the CSV columns of DESIGN §3.

use super::farm::{check_ti, per_turbine, resolve};
use crate::cli::SimulateArgs;
use crate::figures::flow::draw_flow_field;
use crate::usage;
use anyhow::{Context, Result};
use env::{TwinConfig, TwinFarm, TwinStep};
use physics::dwm::{DwmConfig, FlowField};
use serde_json::json;
use std::io::Write;
use std::time::Instant;

/// Largest yaw change per agent step (degrees): a = ±1 turns 2° (DESIGN §1 "time").
const MAX_YAW_CHANGE_DEG: f64 = 2.0;

/// Run the command.
pub fn run(args: &SimulateArgs) -> Result<()> {
    let farm = resolve(&args.farm)?;
    check_ti(args.ti)?;
    let n = farm.layout.len();
    let target = per_turbine("yaw-target", &args.yaw_target, n, 90.0)?;
    if !(args.dt.is_finite() && args.dt > 0.0) {
        usage!("--dt must be a positive time step in s, got {}", args.dt);
    }
    let config = TwinConfig {
        dwm: DwmConfig {
            dt_s: args.dt,
            ti: args.ti,
            all_wakes: args.flow_png.is_some(),
            ..DwmConfig::default()
        },
        ..TwinConfig::default()
    };
    let mut twin = match TwinFarm::new(farm.turbine, farm.layout, farm.ws, farm.wd, config) {
        Ok(t) => t,
        Err(e) => usage!("{e}"),
    };
    let mut csv = match &args.csv {
        Some(p) => Some(std::io::BufWriter::new(
            std::fs::File::create(p)
                .with_context(|| format!("--csv: cannot create {}", p.display()))?,
        )),
        None => None,
    };
    if let Some(w) = csv.as_mut() {
        let mut head = vec!["step".to_string(), "time_s".into()];
        for i in 0..n {
            for c in ["ws", "wd", "yaw", "power", "base_power"] {
                head.push(format!("{c}_{i}"));
            }
        }
        head.extend(["farm_power", "base_farm_power", "reward"].map(String::from));
        writeln!(w, "{}", head.join(","))?;
    }
    let t0 = Instant::now();
    let warm = twin.warm_up();
    let mut last = warm.last().cloned().expect("warm-up has at least one step");
    let mut gains = Vec::with_capacity(args.steps);
    let (mut sum_farm, mut sum_base) = (0.0, 0.0);
    write_row(csv.as_mut(), 0, &twin, &last)?;
    for k in 1..=args.steps {
        let change: Vec<f64> = (0..n)
            .map(|i| {
                (target[i] - twin.agent().yaw_deg(i)).clamp(-MAX_YAW_CHANGE_DEG, MAX_YAW_CHANGE_DEG)
            })
            .collect();
        last = twin.step(&change);
        sum_farm += last.farm_power_mean;
        sum_base += last.base_farm_power_mean;
        gains.push(last.reward);
        write_row(csv.as_mut(), k, &twin, &last)?;
    }
    if let Some(mut w) = csv {
        w.flush()?;
    }
    let elapsed = t0.elapsed().as_secs_f64();
    if let Some(path) = &args.flow_png {
        let a = twin.agent();
        let d = a.turbine().diameter();
        let xs = a.rotor_positions().iter().map(|r| r[0]);
        let ys = a.rotor_positions().iter().map(|r| r[1]);
        let (x0, x1) = (
            xs.clone().fold(f64::MAX, f64::min),
            xs.fold(f64::MIN, f64::max),
        );
        let (y0, y1) = (
            ys.clone().fold(f64::MAX, f64::min),
            ys.fold(f64::MIN, f64::max),
        );
        let (xr, yr) = ((x0 - 2.0 * d, x1 + 6.0 * d), (y0 - 2.5 * d, y1 + 2.5 * d));
        let nx = (((xr.1 - xr.0) / 4.0) as usize).clamp(50, 500);
        let ny = (((yr.1 - yr.0) / 4.0) as usize).clamp(30, 300);
        let field = FlowField::sample(a, xr, yr, nx, ny);
        let yaws: Vec<String> = (0..n).map(|i| format!("{:.1}°", a.yaw_deg(i))).collect();
        let title = format!(
            "DWM hub-height flow: ws {} m/s, wd {}°, yaw ({}), t = {:.0} s",
            a.ws(),
            a.wd_deg(),
            yaws.join(", "),
            a.time()
        );
        draw_flow_field(&field, &title, path)
            .with_context(|| format!("--flow-png: cannot draw {}", path.display()))?;
    }
    let gain = if sum_base > 0.0 {
        sum_farm / sum_base - 1.0
    } else {
        0.0
    };
    if args.json {
        let out = json!({
            "steps": args.steps, "time_s": twin.agent().time(),
            "power_gain": gain,
            "final_power_w": (0..n).map(|i| last.turbines[i].last.power).collect::<Vec<_>>(),
            "final_base_power_w": (0..n).map(|i| last.turbines[i].base_power_last).collect::<Vec<_>>(),
            "final_reward": last.reward,
            "wall_s": elapsed,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "{} agent steps ({} s simulated) in {:.3} s; power gain over baseline {:+.2} %",
            args.steps,
            10 * args.steps,
            elapsed,
            100.0 * gain
        );
    }
    Ok(())
}

fn write_row(w: Option<&mut impl Write>, k: usize, twin: &TwinFarm, s: &TwinStep) -> Result<()> {
    let Some(w) = w else { return Ok(()) };
    let mut row = format!("{k},{}", twin.agent().time());
    let (mut farm, mut base) = (0.0, 0.0);
    for t in &s.turbines {
        let l = &t.last;
        row.push_str(&format!(
            ",{},{},{},{},{}",
            l.ws, l.wd_deg, l.yaw_deg, l.power, t.base_power_last
        ));
        farm += l.power;
        base += t.base_power_last;
    }
    writeln!(w, "{row},{farm},{base},{}", s.reward)?;
    Ok(())
}
