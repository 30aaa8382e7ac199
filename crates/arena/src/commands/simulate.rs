//! `windarena simulate`: one episode of the farm environment with a chosen controller and
//! sensor-error model: the DWM farm and its zero-yaw baseline in time, reset and warm-up as
//! docs/decisions.md#warm-up, the CSV columns of docs/decisions.md#simulate-csv-columns, and the
//! paper's pictures.

use super::farm_args::{apply_turbulence, check_memory, per_turbine, resolve};
use crate::cli::{AgentKind, NoiseKind, SimulateArgs};
use crate::usage;
use anyhow::{Context, Result};
use env::{
    run_episode, Clean, EnvConfig, EpisodeTrace, ErrorModel, Expert, FarmEnv, Greedy, InflowConfig,
    Procedural, PyWakeExpert,
};
use eval::csv_table::CsvTable;
use figures::flow::draw_flow_field;
use figures::timeseries::draw_episode;
use physics::dwm::FlowField;
use serde_json::json;
use std::time::Instant;

/// Run the command.
pub fn run(args: &SimulateArgs) -> Result<()> {
    let farm = resolve(&args.farm)?;
    let n = farm.layout.len();
    if args.yaw_target.is_some() && args.agent != AgentKind::Target {
        usage!("--yaw-target applies to --agent target only");
    }
    let target = per_turbine("yaw-target", &args.yaw_target, n, 90.0)?;
    if !(args.dt.is_finite() && args.dt > 0.0) {
        usage!("--dt must be a positive time step in s, got {}", args.dt);
    }
    if args.steps == 0 {
        usage!("--steps must be at least 1");
    }
    let csv_to_stdout = args.csv.as_deref() == Some(std::path::Path::new("-"));
    if csv_to_stdout && args.json {
        usage!("--csv - and --json both write to stdout; give --csv a file name");
    }
    // A case of the held-out turning set sets the inflow and its schedule.
    let case = match &args.wd_case {
        None => None,
        Some(name) => {
            let set = env::turning_evaluation_set();
            let Some(c) = set.iter().find(|c| &c.name == name) else {
                let names: Vec<&str> = set.iter().map(|c| c.name.as_str()).collect();
                usage!(
                    "--wd-case: no case `{name}` in the turning set ({})",
                    names.join(", ")
                );
            };
            Some(c.clone())
        }
    };
    let (ws, wd) = case.as_ref().map_or((farm.ws, farm.wd), |c| (c.ws, c.wd));
    let mut config = EnvConfig {
        inflow: InflowConfig::fixed(ws, wd),
        episode_steps: args.steps,
        seed: args.seed,
        ..EnvConfig::default()
    };
    config.twin.dwm.dt_s = args.dt;
    config.twin.yaw_frame = args.yaw_frame.into();
    if let Some(path) = &args.wd_series {
        config.inflow.wd_series = env::WdSchedule::File {
            path: path.display().to_string(),
        };
    }
    if let Some(c) = &case {
        config.inflow.wd_series = c.schedule.clone();
    }
    apply_turbulence(
        &args.turbulence,
        &mut config.twin.dwm,
        &farm.turbine,
        &farm.layout,
        ws,
    )?;
    config.twin.dwm.all_wakes = args.flow_png.is_some();
    // The controlled farm and its baseline.
    check_memory(
        &args.farm.layout,
        &farm.turbine,
        &farm.layout,
        [wd, wd],
        &config.twin.dwm,
        2,
    )?;
    let errors = config.errors.clone();
    let model: Box<dyn ErrorModel> = match args.noise {
        NoiseKind::Clean => Box::new(Clean::new()),
        NoiseKind::Procedural => Box::new(Procedural::new(&errors)?),
    };
    let mut env = match FarmEnv::new(farm.turbine.clone(), farm.layout.clone(), config, model) {
        Ok(e) => e,
        Err(e) => usage!("{e}"),
    };
    let max_change = env.max_yaw_change_deg();
    let mut expert: Option<Box<dyn Expert>> = match args.agent {
        AgentKind::Target => None,
        AgentKind::Greedy => Some(Box::new(Greedy::new(n, max_change))),
        AgentKind::Pywake => Some(Box::new(PyWakeExpert::new(
            farm.turbine.clone(),
            farm.layout.clone(),
            max_change,
        ))),
    };
    let t0 = Instant::now();
    let trace = run_episode(&mut env, Some(args.seed), |_, info, a| {
        match expert.as_mut() {
            Some(e) => e.act(info, a),
            None => {
                for ((a, &t), s) in a.iter_mut().zip(&target).zip(&info.last) {
                    *a = ((t - s.yaw_deg) / max_change).clamp(-1.0, 1.0) as f32;
                }
            }
        }
    })?;
    let elapsed = t0.elapsed().as_secs_f64();
    if let Some(p) = &args.csv {
        let table = csv_table(&trace);
        if csv_to_stdout {
            std::io::Write::write_all(&mut std::io::stdout().lock(), table.as_bytes())
                .context("--csv -: cannot write to stdout")?;
        } else {
            std::fs::write(p, table)
                .with_context(|| format!("--csv: cannot write {}", p.display()))?;
        }
    }
    let twin = env.twin().expect("the episode ran");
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
    let gain = trace.power_gain();
    if let Some(path) = &args.plot_png {
        let wd = match (&args.wd_series, &case) {
            (Some(p), _) => format!("wd from {}", p.display()),
            (None, Some(c)) => format!("wd {}", c.name),
            (None, None) => format!("wd {wd}°"),
        };
        let title = format!(
            "{} agent, {} sensors: ws {} m/s, {wd}, power gain {:+.1} %",
            agent_name(args.agent),
            noise_name(args.noise),
            ws,
            100.0 * gain
        );
        let bands = (args.noise != NoiseKind::Clean).then_some(&errors);
        draw_episode(&trace, bands, &title, path)
            .with_context(|| format!("--plot-png: cannot draw {}", path.display()))?;
    }
    let last = trace.steps.last().expect("at least the reset");
    if args.json {
        let out = json!({
            "agent": agent_name(args.agent), "noise": noise_name(args.noise),
            "steps": args.steps, "time_s": last.time_s, "power_gain": gain,
            "final_power_w": last.last.iter().map(|s| s.power).collect::<Vec<_>>(),
            "final_base_power_w": last.base_power_last,
            "final_reward": last.reward, "wall_s": elapsed,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        let line = format!(
            "{} agent steps ({} s simulated) in {:.3} s; power gain over baseline {:+.2} %",
            args.steps,
            10 * args.steps,
            elapsed,
            100.0 * gain
        );
        // With `--csv -` stdout holds the table alone, so the summary goes to stderr.
        if csv_to_stdout {
            eprintln!("{line}");
        } else {
            println!("{line}");
        }
    }
    Ok(())
}

fn agent_name(a: AgentKind) -> &'static str {
    match a {
        AgentKind::Target => "yaw-target",
        AgentKind::Greedy => "greedy",
        AgentKind::Pywake => "PyWake expert",
    }
}

fn noise_name(n: NoiseKind) -> &'static str {
    match n {
        NoiseKind::Clean => "clean",
        NoiseKind::Procedural => "procedural",
    }
}

/// One row per agent step (docs/decisions.md#simulate-csv-columns): true values at the last DWM
/// sub-step, then the frame's direction and the sensed directions (agent-step means).
fn csv_table(trace: &EpisodeTrace) -> String {
    let n = trace.steps[0].last.len();
    let mut t = CsvTable::new();
    t.fields(["step", "time_s"]);
    for i in 0..n {
        t.fields(["ws", "wd", "yaw", "power", "base_power"].map(|c| format!("{c}_{i}")));
    }
    t.fields(["farm_power", "base_farm_power", "reward", "wd_frame"]);
    t.fields((0..n).map(|i| format!("sensed_wd_{i}"))).end_row();
    for s in &trace.steps {
        t.field(s.step).field(s.time_s);
        let (mut farm, mut base) = (0.0, 0.0);
        for (l, b) in s.last.iter().zip(&s.base_power_last) {
            t.fields([l.ws, l.wd_deg, l.yaw_deg, l.power, *b]);
            farm += l.power;
            base += b;
        }
        t.fields([farm, base, s.reward, s.wd_frame]);
        t.fields(s.sensed.iter().map(|r| r[1])).end_row();
    }
    t.into_string()
}
