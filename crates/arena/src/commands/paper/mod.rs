//! `windarena paper`: the paper end to end.
//!
//! Stages: physics (the paper's Figure 2, the yaw sweeps of both wake models, the expert's
//! setpoints); `--seeds K` replicates in sequence (`replicates`), each co-training Arms Race,
//! Synthetic Self-Play, Self-Play and the Nash zoo side by side and then reported: the
//! gauntlets (Figure 3), Figure 4, best-response adversaries against each method's selected
//! protagonist and P0, trained concurrently (`eval::exploit`), and the comparison (Figure 5,
//! Figure 6). Rerun on the same `--out`, finished models and best responses are reused, so
//! an interrupted paper run resumes. Then the headline numbers over
//! the seeds with 95 % intervals and the significance of the ranking (`summary.md`,
//! `replicates*.csv`, `significance.csv`, `headline.png`).

mod timing;

use crate::cli::PaperArgs;
use crate::usage;
use anyhow::{Context, Result};
use eval::csv_table::CsvTable;
use eval::exploit::{self, BUDGET_FACTOR};
use eval::{Method, RunConfig};
use figures::flow::draw_flow_field;
use figures::sweep::{draw_yaw_sweep, Curve};
use physics::dwm::{DwmConfig, DwmFarm, FlowField};
use physics::steady::{Inflow, SerialRefine, SteadyWakeModel};
use physics::{Layout, Turbine};
use plotters::style::RGBColor;
use report::headline::HeadlineFile;
use report::replicates::Replicates;
use serde_json::json;
use std::fmt::Write as _;
use train::replicates::{replicate_dir, replicate_seed, train_replicate};

use std::time::Instant;

/// The physics stage's results that the summary reports.
struct Physics {
    /// Farm power against upstream yaw, DWM and the steady model: (yaw °, W).
    dwm_curve: Vec<(f64, f64)>,
    steady_curve: Vec<(f64, f64)>,
    /// The best (yaw, power) of each.
    dwm_best: (f64, f64),
    steady_best: (f64, f64),
}

/// The paper's case: two V80s 7 D apart at 6.5 m/s, 270°.
const CASE: (f64, f64) = (6.5, 270.0);

/// The training budget of a paper run.
struct Budget {
    generations: usize,
    steps: u64,
    exploit_steps: u64,
}

/// What the replicates produced, and the wall time they took.
struct Replicated {
    reports: Vec<report::runs::Report>,
    timings: Vec<timing::ReplicateTiming>,
    seeds: Vec<u64>,
    reps: Replicates,
    train_wall: f64,
    report_wall: f64,
}

/// Run the command: check the arguments, the physics stage, the replicates (co-training, then
/// gauntlets, best responses and comparison), the summary and the manifest.
pub fn run(args: &PaperArgs) -> Result<()> {
    check(args)?;
    let t_start = Instant::now();
    let out = &args.out;
    std::fs::create_dir_all(out)
        .with_context(|| format!("--out: cannot create {}", out.display()))?;
    let physics = physics_stage(out, args.quick)?;
    let budget = Budget::of(args);
    let methods = dedup_methods(&args.methods);
    let variants_of = variant_methods(args, &methods);
    let replicated = replicates(args, &budget, &methods, &variants_of, out)?;
    write_summary(
        args,
        &budget,
        &methods,
        &variants_of,
        &physics,
        &replicated,
        out,
    )?;
    write_manifest(
        args,
        &budget,
        &methods,
        &variants_of,
        &replicated,
        t_start,
        out,
    )?;
    eprintln!(
        "done in {:.1} s: {}",
        t_start.elapsed().as_secs_f64(),
        out.join("summary.md").display()
    );
    Ok(())
}

/// Refuse arguments that cannot make a paper run, naming the flag.
fn check(args: &PaperArgs) -> Result<()> {
    if args.seeds == 0 {
        usage!("--seeds must be at least 1");
    }
    // The game flags are checked before anything is written (they are applied for real when
    // the replicates are set up).
    let mut cfg = RunConfig::default();
    args.game.apply(&mut cfg.env)?;
    apply_turbulence(args, &mut cfg)?;
    let rollout = (RunConfig::default().n_envs * RunConfig::default().n_steps) as u64;
    if let Some(n) = args.exploit_steps.filter(|&n| n > 0 && n < rollout) {
        usage!("--exploit-steps {n} is less than one rollout ({rollout} steps); 0 skips the best responses");
    }
    if !args.variants_of.is_empty() {
        if args.sa_ppo_kappa == 0.0 && !args.recurrent {
            usage!("--variants-of names the methods that --sa-ppo-kappa and --recurrent train again; give one of them");
        }
        if let Some(m) = args.variants_of.iter().find(|m| !args.methods.contains(m)) {
            usage!(
                "--variants-of: {} is not one of --methods ({})",
                m.name(),
                args.methods
                    .iter()
                    .map(|m| m.name())
                    .collect::<Vec<_>>()
                    .join(",")
            );
        }
    }
    Ok(())
}

/// The methods the SA-PPO and recurrent variants train: `--variants-of`, or every method.
fn variant_methods(args: &PaperArgs, methods: &[Method]) -> Vec<Method> {
    if args.variants_of.is_empty() {
        methods.to_vec()
    } else {
        dedup_methods(&args.variants_of)
    }
}

/// `--turbulence` and its flags in every run's environment, checked on the run's farm.
fn apply_turbulence(args: &PaperArgs, cfg: &mut RunConfig) -> Result<()> {
    let layout = cfg.layout.layout()?;
    let ws = cfg.env.inflow.ws[0];
    super::farm_args::apply_turbulence(
        &args.turbulence,
        &mut cfg.env.twin.dwm,
        &cfg.turbine,
        &layout,
        ws,
    )
}

/// What the summary says of `--turbulence`: the runs are in it, the physics stage is not.
fn turbulence_note(t: &crate::cli::TurbulenceArgs) -> Option<String> {
    use crate::cli::TurbulenceKindArg as K;
    // The flags set only the kind, TI, seed and box; L and Γ are the configuration's defaults.
    let d = turbulence::TurbulenceConfig::default();
    let ti = t.ti.unwrap_or(d.ti);
    let what = match t.turbulence {
        K::None => return None,
        K::Mann => format!(
            "a Mann box (seed {}, L {} m, Γ {})",
            t.turbulence_seed, d.length_scale, d.gamma
        ),
        K::Random => format!("white noise (seed {})", t.turbulence_seed),
        K::File => format!(
            "the HAWC2 box {}",
            t.turbulence_box
                .as_deref()
                .map_or("?".into(), |p| p.display().to_string())
        ),
    };
    let added = match t.added_turbulence {
        crate::cli::AddedTurbulenceArg::None => "",
        crate::cli::AddedTurbulenceArg::Autoscaling => ", with auto-scaling wake-added turbulence",
        crate::cli::AddedTurbulenceArg::Synchronized => ", with synchronised wake-added turbulence",
    };
    Some(format!(
        "**In turbulence:** every training run, gauntlet, best response and comparison below is in {what} at TI {ti}{added} (docs/turbulence.md#turbulence-in-the-environment); the physics stage is the paper's laminar Figure 2."
    ))
}

/// Figure 2, the yaw sweeps of both wake models and the expert's setpoints (stages 1–3).
fn physics_stage(out: &std::path::Path, quick: bool) -> Result<Physics> {
    let turbine = Turbine::v80();
    let layout = Layout::paper(turbine.diameter());
    let (ws, wd) = CASE;
    let step = if quick { 2 } else { 1 };
    eprintln!("[1/5] DWM and steady-state yaw sweeps at ws {ws} m/s, wd {wd}°");
    let model = SteadyWakeModel::pywake_default(turbine.clone());
    let mut steady = model.farm(layout.clone());
    let inflow = Inflow::new(ws, wd);
    let mut sweep_csv = CsvTable::new();
    sweep_csv
        .fields([
            "yaw_upstream_deg",
            "dwm_power_0",
            "dwm_power_1",
            "dwm_farm_power",
            "steady_power_0",
            "steady_power_1",
            "steady_farm_power",
        ])
        .end_row();
    let (mut dwm_curve, mut steady_curve) = (vec![], vec![]);
    for yaw in (-30..=30).step_by(step) {
        let y = yaw as f64;
        let mut f = DwmFarm::new(
            turbine.clone(),
            layout.clone(),
            ws,
            wd,
            DwmConfig::default(),
        )?;
        f.set_yaw_deg(&[y, 0.0]);
        f.run(400.0);
        let sp = steady.evaluate(&inflow, &[y, 0.0])?;
        sweep_csv
            .field(y)
            .fields([f.power(0), f.power(1), f.farm_power()])
            .fields([steady.power()[0], steady.power()[1], sp])
            .end_row();
        dwm_curve.push((y, f.farm_power()));
        steady_curve.push((y, sp));
    }
    std::fs::write(out.join("yaw_sweep.csv"), sweep_csv.into_string())?;
    let best = |c: &[(f64, f64)]| {
        c.iter()
            .cloned()
            .fold((0.0, f64::MIN), |a, b| if b.1 >= a.1 { b } else { a })
    };
    let (dwm_best, steady_best) = (best(&dwm_curve), best(&steady_curve));
    draw_yaw_sweep(
        &[
            Curve {
                label: "DWM (truth)".into(),
                points: dwm_curve.clone(),
                color: RGBColor(200, 30, 30),
            },
            Curve {
                label: "steady Gaussian (expert's model)".into(),
                points: steady_curve.clone(),
                color: RGBColor(30, 80, 200),
            },
        ],
        &format!("Farm power vs upstream yaw, 2 × V80 at 7 D, ws {ws} m/s, wd {wd}°"),
        &out.join("yaw_sweep.png"),
    )?;

    eprintln!("[2/5] PyWake-style expert setpoints");
    let mut setpoints = CsvTable::new();
    setpoints
        .fields([
            "wd",
            "ws",
            "setpoint_yaw_0",
            "setpoint_yaw_1",
            "power_opt_w",
            "power_zero_yaw_w",
            "gain",
        ])
        .end_row();
    let opt = SerialRefine::default();
    for wd_k in [267.0, 270.0, 273.0] {
        for ws_k in [6.0, 6.5, 7.0] {
            let r = opt.optimize(&mut steady, &Inflow::new(ws_k, wd_k))?;
            setpoints
                .fields([wd_k, ws_k, r.yaw_deg[0], r.yaw_deg[1]])
                .fields([r.power, r.power_zero_yaw, r.gain()])
                .end_row();
        }
    }
    std::fs::write(out.join("expert_setpoints.csv"), setpoints.into_string())?;

    eprintln!("[3/5] Figure 2: DWM flow field behind the yawed upstream turbine");
    let cfg = DwmConfig {
        all_wakes: true,
        ..DwmConfig::default()
    };
    let mut f = DwmFarm::new(turbine.clone(), layout.clone(), ws, wd, cfg)?;
    f.set_yaw_deg(&[dwm_best.0, 0.0]);
    f.run(500.0);
    let d = turbine.diameter();
    let field = FlowField::sample(&f, (-2.0 * d, 13.0 * d), (-2.5 * d, 2.5 * d), 300, 100);
    draw_flow_field(
        &field,
        &format!(
            "DWM hub-height flow, ws {ws} m/s, wd {wd}°, upstream yaw {}°",
            dwm_best.0
        ),
        &out.join("flow_field.png"),
    )?;

    Ok(Physics {
        dwm_curve,
        steady_curve,
        dwm_best,
        steady_best,
    })
}

impl Budget {
    /// (generations, steps per model, steps per best response).
    fn parts(&self) -> (usize, u64, u64) {
        (self.generations, self.steps, self.exploit_steps)
    }

    fn of(args: &PaperArgs) -> Self {
        // Co-training and gauntlets. --quick: 3 generations of 4 rollouts (6 × 512) per model.
        let paper = RunConfig::default();
        let (generations, steps) = if args.quick {
            (3, 12_288)
        } else {
            (paper.generations, paper.steps)
        };
        // Best responses: 3 × a model's budget (--quick: 2 ×, to keep the end-to-end test
        // short), counted as trained, in whole rollouts.
        let exploit_steps = exploit::trained_steps(
            &paper,
            args.exploit_steps.unwrap_or(if args.quick {
                2 * steps
            } else {
                BUDGET_FACTOR * steps
            }),
        );
        Self {
            generations,
            steps,
            exploit_steps,
        }
    }
}

/// Train and report the `--seeds` replicates one after another (stages 4–5) and gather their
/// headline rows.
fn replicates(
    args: &PaperArgs,
    budget: &Budget,
    methods: &[Method],
    variants_of: &[Method],
    out: &std::path::Path,
) -> Result<Replicated> {
    let (generations, steps, exploit_steps) = budget.parts();
    let k_seeds = args.seeds;
    let mut base = RunConfig {
        generations,
        steps,
        seed: args.seed,
        ..RunConfig::default()
    };
    args.game.apply(&mut base.env)?;
    apply_turbulence(args, &mut base)?;
    let plan = plan(
        variants(&base, args.sa_ppo_kappa, args.recurrent),
        methods,
        variants_of,
    );
    let run_names = run_names(&plan);
    let names = run_names.join(", ");
    eprintln!(
        "[4/5] co-training: {k_seeds} replicate(s) in sequence, each {names} ({} at a time), {generations} generations × {steps} steps per model, then its gauntlets, best responses and comparison ([5/5])",
        methods.len()
    );
    // Each replicate is trained and then reported (gauntlets, best responses, comparison)
    // before the next starts, so that finished replicates are complete on disk and each
    // replicate's wall time is that of a one-seed paper run.
    let mut reports = vec![];
    let mut timings = vec![];
    let (mut train_wall, mut report_wall) = (0.0, 0.0);
    for k in 0..k_seeds {
        let dir = replicate_dir(out, k, k_seeds);
        let clock = timing::Clock::start(
            &dir,
            &run_names.iter().map(String::as_str).collect::<Vec<_>>(),
        );
        let mut runs = vec![];
        for (b, ms) in &plan {
            runs.extend(train_replicate(b, ms, k, k_seeds, out)?);
        }
        clock.reporting();
        if args.guard {
            for (run, _) in &runs {
                eval::guard::choose(run)?;
            }
        }
        eprintln!(
            "[5/5] replicate {}/{k_seeds}: gauntlets, best responses ({exploit_steps} steps each) and comparison in {}",
            k + 1,
            dir.display()
        );
        let budget = eval::exploit::ExploitBudget {
            steps: exploit_steps,
            replicates: args.exploit_replicates,
        };
        let r = report::runs::report_runs(&dir, &runs, Some(budget))?;
        if k_seeds > 1 {
            std::fs::write(
                dir.join("report.md"),
                format!(
                    "# windarena paper, replicate {k} (seed {})\n\n{}",
                    replicate_seed(args.seed, k),
                    r.markdown
                ),
            )?;
        }
        let t = clock.finish()?;
        // This invocation's session is the last one the clock appended.
        if let Some(now) = t.sessions.last() {
            train_wall += now.train_wall_s;
            report_wall += now.report_wall_s;
        }
        timings.push(t);
        reports.push(r);
    }
    let seeds: Vec<u64> = (0..k_seeds).map(|k| replicate_seed(args.seed, k)).collect();
    let reps = Replicates::from_files(
        reports
            .iter()
            .zip(&seeds)
            .map(|(r, &seed)| HeadlineFile::of(&r.comparison, seed))
            .collect(),
    );
    reps.write(out)?;
    if k_seeds > 1 {
        report::runs::write_summary_over_seeds(&reports, out)?;
    }

    Ok(Replicated {
        reports,
        timings,
        seeds,
        reps,
        train_wall,
        report_wall,
    })
}

/// `summary.md`: the physics stage, the budget and wall times, the replicates' reports and the
/// headline over the seeds.
fn write_summary(
    args: &PaperArgs,
    budget: &Budget,
    methods: &[Method],
    variants_of: &[Method],
    physics: &Physics,
    replicated: &Replicated,
    out: &std::path::Path,
) -> Result<()> {
    let (generations, steps, exploit_steps) = budget.parts();
    let Physics {
        dwm_curve,
        steady_curve,
        dwm_best,
        steady_best,
    } = physics;
    let (dwm_best, steady_best) = (*dwm_best, *steady_best);
    let r = replicated;
    let (train_wall, report_wall) = (r.train_wall, r.report_wall);
    let (ws, wd) = CASE;
    let k_seeds = args.seeds;
    let names = methods
        .iter()
        .map(|m| m.name())
        .collect::<Vec<_>>()
        .join(", ");
    let again = if variants_of == methods {
        "the same methods".to_string()
    } else {
        let v: Vec<&str> = variants_of.iter().map(|m| m.name()).collect();
        v.join(", ")
    };
    let zero = |c: &[(f64, f64)]| c.iter().find(|p| p.0 == 0.0).map_or(f64::NAN, |p| p.1);
    let mut md = String::new();
    writeln!(
        md,
        "# windarena paper run{}\n",
        if args.quick { " (--quick)" } else { "" }
    )?;
    writeln!(
        md,
        "2 × Vestas V80 at 7 D, ws {ws} m/s, wd {wd}° (the paper's case).\n"
    )?;
    if let Some(t) = turbulence_note(&args.turbulence) {
        writeln!(md, "{t}\n")?;
    }
    writeln!(md, "## Physics stage\n")?;
    writeln!(
        md,
        "| model | farm power at yaw 0 (kW) | best upstream yaw | farm power there (kW) | gain |"
    )?;
    writeln!(md, "|---|---|---|---|---|")?;
    for (name, c, b) in [
        ("DWM (truth)", &dwm_curve, dwm_best),
        ("steady Gaussian", &steady_curve, steady_best),
    ] {
        let z = zero(c);
        writeln!(
            md,
            "| {name} | {:.1} | {:+}° | {:.1} | {:+.1} % |",
            z / 1e3,
            b.0,
            b.1 / 1e3,
            100.0 * (b.1 / z - 1.0)
        )?;
    }
    writeln!(md, "\nFiles: `yaw_sweep.csv`, `yaw_sweep.png`, `expert_setpoints.csv`, `flow_field.png` (Figure 2).\n")?;
    writeln!(md, "{generations} generations, {steps} environment steps per model (the paper: 10 × 250 000); {}. Within a replicate the methods ({names}) trained concurrently, sharing the cores, replicates one after another: {train_wall:.0} s of wall time for the training (each run's own time below overlaps the others') and {report_wall:.0} s for the gauntlets, best responses and comparisons. Arms Race, SSP and the Nash zoo share generation 0 (the same seeds and procedural environment make it identical), trained once by the first of them and copied.\n", if exploit_steps > 0 { format!("best-response adversaries {exploit_steps} steps each") } else { "no best responses (`--exploit-steps 0`)".into() })?;
    if args.sa_ppo_kappa > 0.0 {
        writeln!(md, "Then {again} again with SA-PPO's smoothness regulariser on their protagonists (κ {}, docs/decisions.md#sa-ppo), into `<method>+sa-ppo`, after the plain runs; their P0, trained with it against the procedural noise alone, is the `SA-PPO P0` row, SA-PPO the baseline.\n", args.sa_ppo_kappa)?;
    }
    if args.recurrent {
        writeln!(md, "Then {again} again with recurrent protagonists (GRU of 64 before the actor MLP, chunks of 16; docs/decisions.md#a-policy-with-memory), into `<method>+gru`, after the plain runs; their P0, trained against the procedural noise alone, is the `GRU P0` row.\n")?;
    }
    writeln!(md, "Wall time per replicate, summed over the invocations that trained it (`timing.json` in each replicate's directory; a rerun that only re-reports is not counted):\n")?;
    writeln!(md, "| replicate | seed | co-training (s) | gauntlets, best responses, comparison (s) | in one uninterrupted run |")?;
    writeln!(md, "|---|---|---|---|---|")?;
    for (k, (t, seed)) in r.timings.iter().zip(&r.seeds).enumerate() {
        writeln!(
            md,
            "| {k} | {seed} | {:.0} | {:.0} | {} |",
            t.train_wall_s(),
            t.report_wall_s(),
            if t.uninterrupted() { "yes" } else { "no" }
        )?;
    }
    md.push('\n');
    if k_seeds == 1 {
        md.push_str(&r.reports[0].markdown);
        md.push_str("\n\n");
    } else {
        writeln!(md, "{k_seeds} replicates, trained one after another (each training uses both cores), each in its own directory with its gauntlets, Figure 4 and comparison: {}. Figure 4 over the seeds (`summary.png`, data in `summary.csv`): mean and 95 % t-interval per generation.\n", (0..k_seeds).map(|k| format!("`replicate-{k}/report.md`")).collect::<Vec<_>>().join(", "))?;
    }
    md.push_str(&r.reps.markdown());
    std::fs::write(out.join("summary.md"), &md)?;
    Ok(())
}

/// `manifest.json` of the paper run: its settings, seeds, budget and wall times.
fn write_manifest(
    args: &PaperArgs,
    budget: &Budget,
    methods: &[Method],
    variants_of: &[Method],
    replicated: &Replicated,
    t_start: Instant,
    out: &std::path::Path,
) -> Result<()> {
    let r = replicated;
    let (ws, wd) = CASE;
    let layout = Layout::paper(Turbine::v80().diameter());
    let method_names: Vec<&str> = methods.iter().map(|m| m.name()).collect();
    let replicate_timings: Vec<_> = r
        .timings
        .iter()
        .zip(&r.seeds)
        .enumerate()
        .map(|(k, (t, seed))| {
            json!({
                "replicate": k, "seed": seed, "train_wall_s": t.train_wall_s(),
                "report_wall_s": t.report_wall_s(), "uninterrupted": t.uninterrupted(),
                "sessions": t.sessions,
            })
        })
        .collect();
    let manifest = json!({
        "command": "paper", "quick": args.quick, "seeds": args.seeds, "seed": args.seed,
        "replicate_seeds": r.seeds, "exploit_steps": budget.exploit_steps, "guard": args.guard,
        "version": env!("CARGO_PKG_VERSION"),
        "inflow": { "ws": ws, "wd": wd }, "layout": { "x": layout.x(), "y": layout.y() },
        "methods": method_names, "sa_ppo_kappa": args.sa_ppo_kappa,
        "stages": ["physics", "co-training", "gauntlet", "best-response", "comparison"], "generations": budget.generations, "steps_per_model": budget.steps, "train_wall_s": r.train_wall, "report_wall_s": r.report_wall, "replicates": replicate_timings, "wall_s": t_start.elapsed().as_secs_f64(),
    });
    let mut manifest = manifest;
    if args.recurrent {
        // Recorded only when set, so that a feed-forward paper run's manifest is unchanged.
        manifest["recurrent"] = serde_json::to_value(rl::RecurrentConfig::default())?;
    }
    if args.recurrent || args.sa_ppo_kappa > 0.0 {
        let names: Vec<&str> = variants_of.iter().map(|m| m.name()).collect();
        manifest["variants_of"] = json!(names);
    }
    std::fs::write(
        out.join("manifest.json"),
        serde_json::to_string_pretty(&manifest)?,
    )?;
    Ok(())
}

/// The run settings of a replicate, in training order: `base` (the plain runs), then with
/// `sa_ppo_kappa` > 0 the same with SA-PPO's regulariser, then with `recurrent` the same with
/// recurrent protagonists. Each variant is a run of its own, so SA-PPO (defined for a
/// feed-forward actor) and memory never meet in one run and both flags may be given.
fn variants(base: &RunConfig, sa_ppo_kappa: f32, recurrent: bool) -> Vec<RunConfig> {
    let mut v = vec![base.clone()];
    if sa_ppo_kappa > 0.0 {
        v.push(RunConfig {
            sa_ppo_kappa,
            ..base.clone()
        });
    }
    if recurrent {
        v.push(RunConfig {
            recurrent: Some(rl::RecurrentConfig::default()),
            ..base.clone()
        });
    }
    v
}

/// Each run setting of `variants` with the methods it trains: the plain runs (the first)
/// every one of `methods`, the SA-PPO and recurrent variants those of `variants_of`.
fn plan(
    variants: Vec<RunConfig>,
    methods: &[Method],
    variants_of: &[Method],
) -> Vec<(RunConfig, Vec<Method>)> {
    variants
        .into_iter()
        .enumerate()
        .map(|(i, b)| (b, if i == 0 { methods } else { variants_of }.to_vec()))
        .collect()
}

/// The runs' directory names in a replicate, in training order: each run setting of `plan`
/// with each of its methods.
fn run_names(plan: &[(RunConfig, Vec<Method>)]) -> Vec<String> {
    plan.iter()
        .flat_map(|(b, methods)| {
            methods.iter().map(|&method| {
                RunConfig {
                    method,
                    ..b.clone()
                }
                .run_name()
            })
        })
        .collect()
}

/// `methods` without repeats, in the order given.
fn dedup_methods(methods: &[Method]) -> Vec<Method> {
    let mut v: Vec<Method> = vec![];
    for &m in methods {
        if !v.contains(&m) {
            v.push(m);
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With both flags a replicate holds the plain runs, the SA-PPO ones and the recurrent
    /// ones, each of its own: no run carries both SA-PPO and memory.
    #[test]
    fn sa_ppo_and_memory_are_runs_of_their_own() {
        let base = RunConfig::default();
        let v = variants(&base, 0.3, true);
        let methods = [Method::ArmsRace, Method::Ssp];
        assert_eq!(
            run_names(&plan(v.clone(), &methods, &methods)),
            [
                "arms-race",
                "ssp",
                "arms-race+sa-ppo",
                "ssp+sa-ppo",
                "arms-race+gru",
                "ssp+gru"
            ]
        );
        for c in &v {
            assert!(!(c.sa_ppo_kappa > 0.0 && c.recurrent.is_some()), "{c:?}");
        }
        let same = |a: &RunConfig, b: &RunConfig| format!("{a:?}") == format!("{b:?}");
        assert!(same(&v[0], &base));
        let plain = variants(&base, 0.0, false);
        assert!(plain.len() == 1 && same(&plain[0], &base));
    }

    /// `--variants-of` trains the variants for its methods only; the plain runs keep all.
    #[test]
    fn variants_of_a_subset() {
        let v = variants(&RunConfig::default(), 0.3, true);
        let all = Method::ALL;
        assert_eq!(
            run_names(&plan(v, &all, &[Method::ArmsRace])),
            [
                "arms-race",
                "ssp",
                "self-play",
                "nash",
                "arms-race+sa-ppo",
                "arms-race+gru"
            ]
        );
    }
}
