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
    Ok(args.world == plain.world)
}

/// Run the command.
pub fn run(args: &AuditArgs) -> Result<()> {
    let in_run = args.run.is_some() || Controller::parse(&args.controller)?.run().is_some();
    if in_run && !game_flags_default(args)? {
        usage!(
            "the game flags (--layout, --turbine, --errors-start, --wind, the observation, the turbulence) set the game of a controller from outside any run; {} plays in its run's (another threat model: --threat-models)",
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
        threat_models: args.threat_models.iter().map(|&t| t.into()).collect(),
        external: None,
    };
    let t0 = std::time::Instant::now();
    let cards = audit_request(&req)?;
    let mut md = String::new();
    for (card, out) in &cards {
        report::audit::write_outputs(card, out)?;
        md.push_str(&report::audit::markdown(card));
        md.push('\n');
    }
    if !args.threat_models.is_empty() {
        // One page of every threat model's card, above theirs.
        if let Some(root) = cards[0].1.parent() {
            std::fs::write(root.join("audit.md"), &md)?;
        }
    }
    if args.json {
        let v: Vec<_> = cards.iter().map(|(c, _)| c).collect();
        if args.threat_models.is_empty() {
            println!("{}", serde_json::to_string_pretty(v[0])?);
        } else {
            println!("{}", serde_json::to_string_pretty(&v)?);
        }
    } else {
        print!("{md}");
    }
    for (_, out) in &cards {
        eprintln!("{}", out.join("audit.md").display());
    }
    eprintln!("({:.1} s)", t0.elapsed().as_secs_f64());
    Ok(())
}
