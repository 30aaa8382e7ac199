//! `windarena audit CONTROLLER`: the robustness card of one controller (`eval::audit`), written
//! by `report::audit` as `audit.md`, `audit.json` and `audit.png`.

use crate::cli::{AuditArgs, Cli, Command};
use crate::usage;
use anyhow::Result;
use clap::Parser;
use eval::audit::{audit_request, AuditRequest, Controller};
use eval::{FarmLayout, RunConfig};

/// The game the flags of `args` set (a world without a run): the paper's training settings
/// with the flags' farm, turbine, threat model, observation, wind and turbulence.
fn flag_world(args: &AuditArgs) -> Result<RunConfig> {
    let defaults = RunConfig::default();
    let (turbine, layout, env) = super::farm_args::game(&args.world, defaults.n_envs)?;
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
        && args.world.layout == plain.world.layout
        && args.world.turbine == plain.world.turbine)
}

/// Run the command.
pub fn run(args: &AuditArgs) -> Result<()> {
    let in_run = args.run.is_some() || Controller::parse(&args.controller)?.run().is_some();
    if in_run && !game_flags_default(args)? {
        usage!(
            "the game flags (--layout, --turbine, --errors-start, --wind, the observation, the turbulence) set the game of a controller from outside any run; {} plays in its run's",
            args.controller
        );
    }
    let req = AuditRequest {
        controller: args.controller.clone(),
        label: None,
        run: args.run.clone(),
        game: if in_run {
            None
        } else {
            Some(flag_world(args)?)
        },
        out: args.out.clone(),
        exploit_steps: args.exploit_steps,
        exploit_replicates: args.exploit_replicates,
        seed: args.seed,
    };
    let t0 = std::time::Instant::now();
    let (card, out) = audit_request(&req)?;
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
