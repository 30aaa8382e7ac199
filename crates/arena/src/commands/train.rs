//! `windarena train`: one co-training run into a run directory.

use crate::cli::TrainArgs;
use crate::usage;
use anyhow::Result;
use eval::{FarmLayout, RunConfig};
use train::train_run;

/// Run the command.
pub fn run(args: &TrainArgs) -> Result<()> {
    if args.generations == 0 {
        usage!("--generations must be at least 1");
    }
    if args.n_envs == 0 || args.n_steps == 0 {
        usage!("--n-envs and --n-steps must be at least 1");
    }
    if args.steps < (args.n_envs * args.n_steps) as u64 {
        usage!(
            "--steps {} is less than one rollout (--n-envs {} × --n-steps {})",
            args.steps,
            args.n_envs,
            args.n_steps
        );
    }
    let recurrent = recurrent_config(args)?;
    let (turbine, layout, env) = super::farm_args::game(&args.world, args.n_envs)?;
    let cfg = RunConfig {
        method: args.method,
        generations: args.generations,
        steps: args.steps,
        seed: args.seed,
        n_envs: args.n_envs,
        n_steps: args.n_steps,
        layout: FarmLayout::from_layout(&layout),
        turbine,
        env,
        sa_ppo_kappa: args.sa_ppo_kappa,
        recurrent,
    };
    let t0 = std::time::Instant::now();
    let s = train_run(&cfg, &args.out)?;
    eprintln!(
        "{} protagonists and {} adversaries in {} ({:.1} s)",
        s.protagonists.len(),
        s.adversaries.len(),
        args.out.display(),
        t0.elapsed().as_secs_f64()
    );
    if args.guard {
        let g = eval::guard::choose(&args.out)?;
        eprintln!(
            "the guard deploys {} (worst case {:+.1} % on training inflows): {}",
            g.chosen,
            100.0 * g.chosen_score().worst_case,
            args.out.join(eval::guard::GUARD_FILE).display()
        );
    }
    Ok(())
}

/// `--recurrent` and its settings, checked before anything is written: PPO refuses a GRU with
/// SA-PPO's regulariser, and a chunk length that does not divide the rollout or the minibatch
/// (the check is PPO's own, on the protagonists' settings).
fn recurrent_config(args: &TrainArgs) -> Result<Option<rl::RecurrentConfig>> {
    if !args.recurrent {
        return Ok(None);
    }
    if args.sa_ppo_kappa > 0.0 {
        usage!("--recurrent cannot be combined with --sa-ppo-kappa > 0: SA-PPO's regulariser is defined for a feed-forward actor only");
    }
    let r = rl::RecurrentConfig {
        hidden: args.recurrent_hidden,
        seq_len: args.recurrent_seq_len,
    };
    let ppo = rl::PpoConfig {
        n_steps: args.n_steps,
        recurrent: Some(r.clone()),
        ..rl::PpoConfig::default()
    };
    if let Err(e) = ppo.validate(args.n_envs) {
        usage!("--recurrent-hidden / --recurrent-seq-len: {e}");
    }
    Ok(Some(r))
}
