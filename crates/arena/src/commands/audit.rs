//! `windarena audit CONTROLLER`: the robustness card of one controller (`eval::audit`), written
//! by `report::audit` as `audit.md`, `audit.json` and `audit.png`.

use crate::cli::{AuditArgs, Cli, Command};
use crate::usage;
use anyhow::Result;
use clap::Parser;
use eval::audit::{audit, check_controller, prepare_world, AuditSpec, Controller};
use eval::exploit::{ExploitBudget, BUDGET_FACTOR};
use eval::{FarmLayout, RunConfig};
use std::path::PathBuf;

/// The game the flags of `args` set (a world without a run): the paper's training settings
/// with the flags' farm, turbine, threat model, observation, wind and turbulence.
fn flag_world(args: &AuditArgs) -> Result<RunConfig> {
    let defaults = RunConfig::default();
    let (turbine, layout, env) = super::farm_args::game(
        &args.layout,
        &args.turbine,
        &args.game,
        &args.turbulence,
        defaults.n_envs,
    )?;
    Ok(RunConfig {
        layout: FarmLayout::from_layout(&layout),
        turbine,
        env,
        ..defaults
    })
}

/// Whether the game flags were left at their defaults (a run's controller plays its run's
/// game, so any other value would be ignored: refused instead).
fn game_flags_default(args: &AuditArgs) -> Result<bool> {
    let Command::Audit(plain) = Cli::try_parse_from(["windarena", "audit", "pywake"])?.command
    else {
        unreachable!("parsed an audit command line")
    };
    Ok(serde_json::to_value(flag_world(args)?.env)?
        == serde_json::to_value(flag_world(&plain)?.env)?
        && args.layout == plain.layout
        && args.turbine == plain.turbine)
}

/// Run the command.
pub fn run(args: &AuditArgs) -> Result<()> {
    let controller = Controller::parse(&args.controller)?;
    if let Some(r) = &args.run {
        if !r.join("manifest.json").is_file() {
            usage!(
                "--run {}: not a run directory (no manifest.json)",
                r.display()
            );
        }
        if controller.run().is_some() {
            usage!(
                "--run: {} names its run already; give --run only for a controller from outside one",
                args.controller
            );
        }
    }
    let run_world = controller.run().map(PathBuf::from).or(args.run.clone());
    if let Some(w) = &run_world {
        if !game_flags_default(args)? {
            usage!(
                "the game flags (--layout, --turbine, --errors-start, --wind, the observation, the turbulence) set the game of a controller from outside any run; {} plays in {}'s",
                args.controller,
                w.display()
            );
        }
    }
    if args.exploit_replicates == 0 {
        usage!("--exploit-replicates must be at least 1");
    }
    let file_name = match &controller {
        Controller::RunProtagonist { n, .. } => format!("P{n}"),
        Controller::RunGuarded { .. } => "guarded".into(),
        Controller::PyWake => "pywake".into(),
        Controller::Blind => eval::gauntlet::BLIND.into(),
        Controller::Greedy => "greedy".into(),
        Controller::File(stem) => format!(
            "file-{}",
            stem.file_name()
                .map_or_else(|| "policy".into(), |n| n.to_string_lossy().into_owned())
        ),
    };
    let (world, out) = match &run_world {
        Some(dir) => (
            dir.clone(),
            args.out
                .clone()
                .unwrap_or_else(|| dir.join("audit").join(&file_name)),
        ),
        None => {
            let out = args
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from("audit").join(&file_name));
            let cfg = flag_world(args)?;
            check_controller(&args.controller, &controller, &cfg.farm()?, &out)?;
            prepare_world(&out, &cfg)?;
            (out.clone(), out)
        }
    };
    if run_world.is_some() {
        check_controller(
            &args.controller,
            &controller,
            &eval::run_farm(&world)?,
            &world,
        )?;
    }
    let run = eval::run_config(&world)?;
    let rollout = (run.n_envs * run.n_steps) as u64;
    let steps = args.exploit_steps.unwrap_or(BUDGET_FACTOR * run.steps);
    if steps > 0 && steps < rollout {
        usage!(
            "--exploit-steps {steps} is less than one rollout of the game ({} envs × {} steps); 0 trains none",
            run.n_envs,
            run.n_steps
        );
    }
    let spec = AuditSpec {
        label: args.controller.clone(),
        controller,
        world,
        budget: ExploitBudget {
            steps,
            replicates: args.exploit_replicates,
        },
        seed: args.seed.unwrap_or(run.seed),
    };
    let t0 = std::time::Instant::now();
    let card = audit(&spec)?;
    report::audit::write_outputs(&card, &out)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&card)?);
    } else {
        print!("{}", report::audit::markdown(&card));
    }
    eprintln!(
        "{} ({:.1} s)",
        out.join("audit.md").display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
