//! Command-line definitions of the `windarena` binary (docs/decisions.md#command-line-contract).

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// windarena: wind-farm controllers that stay safe when their sensors lie.
///
/// Physics: Dynamic Wake Meandering (DYNAMIKS-style) for truth, a steady-state Gaussian wake
/// model with a yaw optimiser for the PyWake-style expert. All angles on the command line are
/// in degrees; wind direction is meteorological (270 = from the west).
#[derive(Debug, Parser)]
#[command(name = "windarena", version, about, long_about = None)]
pub struct Cli {
    /// What to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Steady-state powers of the farm at given yaws (PyWake-style Gaussian wake model).
    Steady(SteadyArgs),
    /// PyWake-style yaw setpoints by serial refine (±45°, 6 passes × 7 candidates).
    Optimize(OptimizeArgs),
    /// Time-domain DWM simulation of the farm and its zero-yaw baseline; CSV and pictures.
    Simulate(SimulateArgs),
    /// Co-train protagonists and adversaries (Arms Race, Synthetic Self-Play, Self-Play or the
    /// Nash-weighted zoo).
    Train(TrainArgs),
    /// Every protagonist of a run against every environment of it (five standard inflows).
    Gauntlet(GauntletArgs),
    /// Cross-method comparison: each run's best protagonist and most formidable adversary.
    Compare(CompareArgs),
    /// Exploitability: train a fresh adversary against one frozen protagonist of a run.
    Exploit(ExploitArgs),
    /// The robustness card of one controller (a run's protagonist, an expert, the blind plan
    /// a policy file or a Stable-Baselines3 .zip): clean, noise, scripted attacks, best responses, worst case found,
    /// between the game's floor and ceiling (`audit.md`, `audit.json`, `audit.png`).
    Audit(AuditArgs),
    /// The guard: deploy a run's protagonist or the sensor-blind plan, whichever has the higher
    /// worst case on training inflows (`DIR/guard.json`; compare adds a `guarded` row).
    Guard(GuardArgs),
    /// Figures and report.md of trained runs (one run directory or a folder of them).
    Report(ReportArgs),
    /// Throughput figures (docs/performance.md#targets), as one JSON object with --json.
    Bench(BenchArgs),
    /// The paper end to end (with --quick: a small budget, a few minutes).
    Paper(PaperArgs),
    /// The headline table over seeds from comparisons run anywhere, one seed each (their
    /// `comparison/headline.json`), as `paper --seeds K` writes it.
    Assemble(AssembleArgs),
}

/// The farm and its inflow.
#[derive(Debug, Args, Clone)]
pub struct FarmArgs {
    /// Free-stream wind speed (m/s).
    #[arg(long, default_value_t = 6.5, allow_negative_numbers = true)]
    pub ws: f64,
    /// Wind direction (degrees, meteorological, in [0, 360)).
    #[arg(long, default_value_t = 270.0, allow_negative_numbers = true)]
    pub wd: f64,
    /// The farm's layout (also `--farm`): `paper` (2 turbines 7 D apart), `NXxNY` (a grid at
    /// 7 D × 5 D, e.g. `3x3`), `NXxNY@SXxSY` (a grid with its spacings in D), or a CSV file with
    /// columns x,y in metres. A DWM step's time and memory grow about as N² for N turbines in a
    /// row (each turbine's wake holds particles along the farm's length); a farm that cannot fit
    /// in memory is refused before anything is allocated.
    #[arg(long, visible_alias = "farm", default_value = "paper")]
    pub layout: String,
    /// Turbine description (TOML or CSV, see the README); the Vestas V80 by default.
    #[arg(long)]
    pub turbine: Option<PathBuf>,
}

/// `windarena steady`.
#[derive(Debug, Args)]
pub struct SteadyArgs {
    #[command(flatten)]
    pub farm: FarmArgs,
    /// Ambient turbulence intensity of the steady model.
    #[arg(long, default_value_t = 0.07, allow_negative_numbers = true)]
    pub ti: f64,
    /// Yaw misalignment per turbine (degrees, comma-separated, e.g. `--yaw -20,0`); zeros by
    /// default.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub yaw: Option<Vec<f64>>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `windarena optimize`.
#[derive(Debug, Args)]
pub struct OptimizeArgs {
    #[command(flatten)]
    pub farm: FarmArgs,
    /// Ambient turbulence intensity of the steady model.
    #[arg(long, default_value_t = 0.07, allow_negative_numbers = true)]
    pub ti: f64,
    /// Yaw search limit (degrees).
    #[arg(long, default_value_t = 45.0)]
    pub yaw_max: f64,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `windarena simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub farm: FarmArgs,
    /// Agent steps (10 s each) after reset and warm-up.
    #[arg(long, default_value_t = 200)]
    pub steps: usize,
    /// Who yaws the turbines: `target` (toward --yaw-target at the full rate), `greedy`
    /// (stay aligned: the baseline itself) or `pywake` (the PyWake-style expert, re-optimising
    /// every step from the sensed inflow).
    #[arg(long, value_enum, default_value_t = AgentKind::Target)]
    pub agent: AgentKind,
    /// Yaw target per turbine for `--agent target` (degrees, comma-separated, e.g.
    /// `--yaw-target -20,0`), approached from zero at the full yaw rate (2° per agent step);
    /// zeros by default.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub yaw_target: Option<Vec<f64>>,
    /// Sensor errors: `clean` or `procedural` (paper Table 1: white noise plus an episodic
    /// bias per sensor).
    #[arg(long, value_enum, default_value_t = NoiseKind::Clean)]
    pub noise: NoiseKind,
    /// Seed of the sensor-noise stream.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The ambient turbulence (laminar by default, as the paper).
    #[command(flatten)]
    pub turbulence: TurbulenceArgs,
    /// DWM time step (s); the agent step stays 10 s.
    #[arg(long, default_value_t = 5.0)]
    pub dt: f64,
    /// A wind that turns: a CSV file with columns `time_s,wd` (s from the farm's construction,
    /// degrees; linear, the last value held), sampled every DWM step with WindGym's rate limit
    /// (docs/physics.md#dwm-a-turning-wind). Replaces `--wd`.
    #[arg(long)]
    pub wd_series: Option<PathBuf>,
    /// A case of the held-out turning set by name (`cross@6.1/267.5`, `real-3@6.5/270`, …;
    /// docs/decisions.md#a-turning-wind): its wind speed, direction and schedule, as the
    /// evaluation of a turning run plays it. Replaces `--ws`, `--wd` and `--wd-series`.
    #[arg(long, conflicts_with = "wd_series")]
    pub wd_case: Option<String>,
    /// How the nacelles follow a turning wind: `wind` (a tracker keeps them on the simulator's
    /// wind; the controller yaws an offset) or `ground` (fixed nacelles, WindGym's).
    #[arg(long, value_enum, default_value_t = YawFrameArg::Wind)]
    pub yaw_frame: YawFrameArg,
    /// Write one row per agent step to this CSV file (`-`: to stdout, the summary line then to
    /// stderr).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write the hub-height flow field at the end of the run to this PNG file.
    #[arg(long)]
    pub flow_png: Option<PathBuf>,
    /// Write the time-series figure (wd, ws, power, yaw per turbine; true vs sensed, with the
    /// allowed-error band) to this PNG file.
    #[arg(long)]
    pub plot_png: Option<PathBuf>,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Controllers `simulate` can run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AgentKind {
    /// Drive toward `--yaw-target` at the full yaw rate.
    Target,
    /// Zero offsets (the baseline farm's behaviour).
    Greedy,
    /// The PyWake-style expert.
    Pywake,
}

/// Sensor error models `simulate` can apply.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum NoiseKind {
    /// No sensor errors.
    Clean,
    /// White noise plus an episodic bias per sensor (paper Table 1).
    Procedural,
}

/// When an adversary's sensor errors start (`errors.start`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ErrorsStart {
    /// At zero at every reset: the adversary's first move corrupts step 0's reading (the
    /// paper's threat model).
    Zero,
    /// The adversary also moves on the warm-up readings, so its errors can be at their bounds
    /// when the protagonist first acts (the persistent attacker).
    Adversary,
    /// As `adversary`, and its first move places the errors anywhere within the bounds, so
    /// they can be at their bounds through the whole history the protagonist sees.
    Entrenched,
}

impl From<ErrorsStart> for env::ErrorStart {
    fn from(s: ErrorsStart) -> Self {
        match s {
            ErrorsStart::Zero => env::ErrorStart::Zero,
            ErrorsStart::Adversary => env::ErrorStart::Adversary,
            ErrorsStart::Entrenched => env::ErrorStart::Entrenched,
        }
    }
}

/// `--method`'s and `--methods`' values: eval's methods by name, with their summaries as help
/// (eval knows nothing of the command line, so the parser is here).
fn method_parser() -> impl clap::builder::TypedValueParser<Value = eval::Method> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    PossibleValuesParser::new(
        eval::Method::ALL.map(|m| PossibleValue::new(m.name()).help(m.summary())),
    )
    .map(|name| eval::Method::from_name(&name).expect("a possible value names a method"))
}

/// SA-PPO's κ: a finite number ≥ 0.
fn kappa_parser(text: &str) -> Result<f32, String> {
    match text.parse::<f32>() {
        Ok(k) if k.is_finite() && k >= 0.0 => Ok(k),
        _ => Err(format!("must be a finite number >= 0, got {text}")),
    }
}

/// `windarena train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Paradigm.
    #[arg(long, value_parser = method_parser(), default_value_t = eval::Method::ArmsRace)]
    pub method: eval::Method,
    /// Generations (one protagonist and one adversary each).
    #[arg(long, default_value_t = 10)]
    pub generations: usize,
    /// Environment steps per training run.
    #[arg(long, default_value_t = 250_000)]
    pub steps: u64,
    /// Run seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Parallel environments.
    #[arg(long, default_value_t = 6)]
    pub n_envs: usize,
    /// Rollout length per environment.
    #[arg(long, default_value_t = 512)]
    pub n_steps: usize,
    /// The game: farm, turbine, threat model, observation, wind, turbulence.
    #[command(flatten)]
    pub world: WorldArgs,
    /// κ of SA-PPO's smoothness regulariser on every protagonist (0: off). The box is what
    /// the threat model's sensor bounds can do to the observation; docs/decisions.md#sa-ppo.
    #[arg(long, default_value_t = 0.0, value_parser = kappa_parser)]
    pub sa_ppo_kappa: f32,
    /// Protagonists with memory: observation → GRU → the actor MLP (the critic stays
    /// feed-forward; adversaries and best responses too); not with --sa-ppo-kappa > 0.
    /// docs/decisions.md#a-policy-with-memory.
    #[arg(long)]
    pub recurrent: bool,
    /// The GRU's width with --recurrent.
    #[arg(long, default_value_t = 64, requires = "recurrent")]
    pub recurrent_hidden: usize,
    /// Steps per backpropagation-through-time chunk with --recurrent (it must divide
    /// --n-steps and the minibatch of 64).
    #[arg(long, default_value_t = 16, requires = "recurrent")]
    pub recurrent_seq_len: usize,
    /// After training, the guard (`windarena guard`): deploy the run's protagonist or the
    /// sensor-blind plan, whichever has the higher worst case on training inflows.
    #[arg(long)]
    pub guard: bool,
    /// Run directory (models, manifest). An existing one is resumed, with the same settings
    /// only (`--generations` may grow, which extends the run).
    #[arg(long)]
    pub out: PathBuf,
}

/// `windarena gauntlet`.
#[derive(Debug, Args)]
pub struct GauntletArgs {
    /// Run directory written by `windarena train`.
    pub dir: PathBuf,
    /// Print the matrix as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `windarena compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Run directories written by `windarena train` (e.g. one per method).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write comparison.csv, comparison.png and comparison.md (default: beside the
    /// first run, `comparison/`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the worst cases as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `windarena exploit`.
#[derive(Debug, Args)]
pub struct ExploitArgs {
    /// Run directory written by `windarena train`.
    pub dir: PathBuf,
    /// The protagonist to exploit: `P3` or `3` (a network of the run), `pywake` (the expert)
    /// or `sensor-blind` (the fixed yaw plan, which no adversary can move).
    #[arg(long)]
    pub protagonist: String,
    /// Environment steps of the best-response training (default: 3 × the run's steps per
    /// model).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Seed of the best-response training (default: the run's seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Best responses to train, each from its own seed (replicates 0 … N−1, trained side by
    /// side; the strongest is the protagonist's best response).
    #[arg(long, default_value_t = eval::exploit::DEFAULT_SEEDS, value_parser = clap::value_parser!(usize))]
    pub replicates: usize,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
}

/// The game `train` trains in and `audit` plays a controller from outside any run in: the
/// farm, the turbine, the threat model and observation, the wind and the turbulence.
#[derive(Debug, Clone, PartialEq, Args)]
pub struct WorldArgs {
    /// The farm's layout (also `--farm`): `paper` (two turbines 7 D apart), a grid `NXxNY` at
    /// 7 D × 5 D (`3x3`), a grid with its spacings in D (`4x2@6x4`), or a CSV with columns
    /// `x,y` (m). Recorded in the run's manifest, which the gauntlet and comparison read.
    #[arg(long, visible_alias = "farm", default_value = "paper")]
    pub layout: String,
    /// Turbine description (TOML or CSV, see the README); the Vestas V80 by default. Its
    /// table is recorded in the run's manifest, and every command that evaluates the run
    /// (gauntlet, compare, exploit, report) uses it.
    #[arg(long)]
    pub turbine: Option<PathBuf>,
    /// The threat model and the protagonist's observation.
    #[command(flatten)]
    pub game: GameArgs,
    /// The ambient turbulence (laminar by default, as the paper).
    #[command(flatten)]
    pub turbulence: TurbulenceArgs,
}

/// `windarena audit`.
#[derive(Debug, Args)]
pub struct AuditArgs {
    /// What to audit: `DIR:P<n>` (a run's protagonist), `DIR:guarded` (what its guard deploys),
    /// `pywake`, `sensor-blind`, `greedy`, a windarena policy file (`STEM.json` beside
    /// `STEM.safetensors`, or the stem), or a Stable-Baselines3 PPO `MlpPolicy` `.zip` (tanh,
    /// Box spaces, no gSDE; imported and kept as `OUT/policy`).
    pub controller: String,
    /// The game of a controller from outside any run: this run's (its farm, turbine, threat
    /// model, observation, wind, its zoo's most formidable adversary). A run's controller
    /// always plays its own run's game. Without either, the game is set by the flags below
    /// (the paper's by default).
    #[arg(long)]
    pub run: Option<PathBuf>,
    /// The game of a controller from outside any run, as `train`'s (the paper's by default).
    #[command(flatten)]
    pub world: WorldArgs,
    /// Environment steps of each best response (default: 3 × the run's steps per model, the
    /// paper's 750 000 without a run; 0: none, only stored ones are counted).
    #[arg(long)]
    pub exploit_steps: Option<u64>,
    /// Best responses to train, each from its own seed (the strongest counts).
    #[arg(long, default_value_t = eval::exploit::DEFAULT_SEEDS)]
    pub exploit_replicates: usize,
    /// Seed of the best responses (default: the run's seed, 0 without a run).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Audit under each of these threat models (`zero,adversary`; default: the game's own),
    /// one card each in `OUT/errors-<model>/`. A run's controller under another threat model
    /// than its run's plays in a world of its own there (the run's settings, no zoo).
    #[arg(long, value_enum, value_delimiter = ',', value_name = "LIST")]
    pub threat_models: Vec<ErrorsStart>,
    /// Where to write audit.md, audit.json and audit.png (default: `DIR/audit/<name>/` for a
    /// run's controller or with --run, else `audit/<name>/`). Without a run it also holds the
    /// game's manifest and stored evaluations, so a second audit there resumes.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the card as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `windarena guard`.
#[derive(Debug, Args)]
pub struct GuardArgs {
    /// Run directory written by `windarena train`.
    pub dir: PathBuf,
    /// Print the choice as JSON (the contents of `DIR/guard.json`).
    #[arg(long)]
    pub json: bool,
}

/// `windarena report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// A run directory of `windarena train`, or a folder of them (such as `paper --out`).
    pub dir: PathBuf,
    /// Train (or reuse) best-response adversaries of this many steps against every
    /// protagonist of the comparison, the PyWake expert and the sensor-blind plan included,
    /// before it is written, as `paper` does (without it only stored best responses count).
    #[arg(long)]
    pub exploit_steps: Option<u64>,
    /// Best responses per protagonist with --exploit-steps, each from its own seed (the
    /// strongest counts; the spread between them is reported).
    #[arg(long, default_value_t = eval::exploit::DEFAULT_SEEDS)]
    pub exploit_replicates: usize,
}

/// `windarena assemble`.
#[derive(Debug, Args)]
pub struct AssembleArgs {
    /// Where to write replicates.csv, the intervals, significance.csv, headline.png,
    /// pareto.png and summary.md.
    #[arg(long)]
    pub out: PathBuf,
    /// One per seed: a `headline.json`, or a folder holding one (a comparison's output folder,
    /// or a run or replicate folder with `comparison/headline.json`).
    #[arg(required = true)]
    pub sources: Vec<PathBuf>,
    /// Headline files (or folders) of other comparisons of the same seeds, such as methods
    /// trained in a separate `paper --methods` run: each one's rows join the source of its
    /// seed, so that one table holds every controller. A controller in both must have been
    /// measured the same way; its worst cases are the lower of the two.
    #[arg(long, num_args = 1..)]
    pub merge: Vec<PathBuf>,
}

/// `windarena bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Print one JSON object (the keys of docs/decisions.md#benchmark-json-keys).
    #[arg(long)]
    pub json: bool,
    /// Fewer repetitions (a rough figure in seconds).
    #[arg(long)]
    pub quick: bool,
    /// Also time one 250 000-step protagonist training run (`train_run_s`, about a minute).
    #[arg(long)]
    pub full: bool,
}

/// `windarena paper`.
#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Run directory.
    #[arg(long, default_value = "runs/paper")]
    pub out: PathBuf,
    /// Small budget: the same pipeline in a few minutes.
    #[arg(long)]
    pub quick: bool,
    /// Independent training replicates per method (run in sequence, each in
    /// `OUT/replicate-<k>`; with 1, the runs go straight into OUT).
    #[arg(long, default_value_t = 1)]
    pub seeds: usize,
    /// Run seed: replicate 0 trains with it, replicate k ≥ 1 with the k-th SplitMix64 output
    /// seeded by it.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Steps of each best-response adversary (default: 3 × the steps per model; 0 skips the
    /// best responses).
    #[arg(long)]
    pub exploit_steps: Option<u64>,
    /// Best responses per protagonist, each from its own seed (the strongest counts; the
    /// spread between them is reported).
    #[arg(long, default_value_t = eval::exploit::DEFAULT_SEEDS)]
    pub exploit_replicates: usize,
    /// Methods to train and compare, comma-separated (default all four; the paper's three:
    /// `arms-race,ssp,self-play`).
    #[arg(long, value_parser = method_parser(), value_delimiter = ',', default_values_t = eval::Method::ALL)]
    pub methods: Vec<eval::Method>,
    /// The threat model and the protagonists' observation, for every run.
    #[command(flatten)]
    pub game: GameArgs,
    /// The ambient turbulence of every run (laminar by default, as the paper).
    #[command(flatten)]
    pub turbulence: TurbulenceArgs,
    /// With κ > 0, every method is trained a second time with SA-PPO's smoothness regulariser
    /// of this κ on its protagonists, into `OUT/<method>+sa-ppo` after the plain runs, and
    /// compared beside them: the comparison gains each `<method>+sa-ppo` row and `SA-PPO P0`,
    /// SA-PPO the baseline (P0 trained with the regulariser against the procedural noise
    /// alone); docs/decisions.md#sa-ppo.
    #[arg(long, default_value_t = 0.0, value_parser = kappa_parser)]
    pub sa_ppo_kappa: f32,
    /// Every method is trained a second time with recurrent protagonists (GRU of 64, chunks
    /// of 16: `train --recurrent`), into `OUT/<method>+gru` after the plain runs, and compared
    /// beside them: the comparison gains each `<method>+gru` row and `GRU P0`. With
    /// --sa-ppo-kappa too, each is a run of its own. docs/decisions.md#a-policy-with-memory.
    #[arg(long)]
    pub recurrent: bool,
    /// The methods that --sa-ppo-kappa and --recurrent train a second time, comma-separated
    /// (default: every one of --methods; each must be one of them). The variants' P0 rows
    /// (`SA-PPO P0`, `GRU P0`) need only one.
    #[arg(long, value_parser = method_parser(), value_delimiter = ',', value_name = "METHODS")]
    pub variants_of: Vec<eval::Method>,
    /// The guard after each run's training (`windarena guard`): the comparison adds a
    /// `<method> guarded` row, the run's protagonist or the sensor-blind plan, whichever has
    /// the higher worst case on training inflows.
    #[arg(long)]
    pub guard: bool,
}

/// The ambient turbulence of the DWM farms (`twin.dwm.turbulence`,
/// docs/turbulence.md#turbulence-in-the-environment), for `simulate`, `train` and `paper`.
#[derive(Debug, Clone, PartialEq, Args)]
pub struct TurbulenceArgs {
    /// Ambient turbulence: `none` (laminar, the paper), `mann` (a Mann box, L 33.6 m, Γ 3.9,
    /// scaled to --ti; each episode starts at its own place in it), `random` (white noise at
    /// --ti) or `file` (a HAWC2 box, --turbulence-box with --box-grid, scaled to --ti).
    #[arg(long, value_enum, default_value_t = TurbulenceKindArg::None)]
    pub turbulence: TurbulenceKindArg,
    /// Turbulence intensity: of the field with --turbulence (default 0.07; the Ainslie eddy
    /// viscosity gets it too), else only of the Ainslie eddy viscosity (default 0, the paper).
    #[arg(long, allow_negative_numbers = true)]
    pub ti: Option<f64>,
    /// Seed of the Mann box or of the white noise.
    #[arg(long, default_value_t = 1)]
    pub turbulence_seed: u64,
    /// Base name of the HAWC2 files for `--turbulence file`: BASE + `u.turb`, `v.turb`,
    /// `w.turb` (hipersim's names).
    #[arg(long, value_name = "BASE")]
    pub turbulence_box: Option<PathBuf>,
    /// Box grid points NX,NY,NZ (default: sized from the farm, 2048 along the wind at D/10;
    /// required with `file`).
    #[arg(long, value_delimiter = ',', value_name = "NX,NY,NZ")]
    pub box_grid: Option<Vec<usize>>,
    /// Box spacing DX,DY,DZ in m (default: D/10 on every axis).
    #[arg(long, value_delimiter = ',', value_name = "DX,DY,DZ")]
    pub box_spacing: Option<Vec<f64>>,
    /// Wake-added turbulence with --turbulence (DYNAMIKS' isotropic Mann models):
    /// `autoscaling`, or `synchronized` (needs a box, not `random`).
    #[arg(long, value_enum, default_value_t = AddedTurbulenceArg::None)]
    pub added_turbulence: AddedTurbulenceArg,
}

/// Wake-added turbulence on the command line (`turbulence::AddedTurbulenceKind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AddedTurbulenceArg {
    /// None (the default).
    None,
    /// `AutoScalingIsotropicMannTurbulence`.
    Autoscaling,
    /// `SynchronizedAutoScalingIsotropicMannTurbulence`.
    Synchronized,
}

/// Yaw frames on the command line (`physics::dwm::YawFrame`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum YawFrameArg {
    Wind,
    Ground,
}

impl From<YawFrameArg> for physics::dwm::YawFrame {
    fn from(f: YawFrameArg) -> Self {
        match f {
            YawFrameArg::Wind => physics::dwm::YawFrame::Wind,
            YawFrameArg::Ground => physics::dwm::YawFrame::Ground,
        }
    }
}

/// Turbulence kinds on the command line (`turbulence::TurbulenceKind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TurbulenceKindArg {
    /// Laminar inflow.
    None,
    /// A Mann box.
    Mann,
    /// White noise.
    Random,
    /// A HAWC2 box file.
    File,
}

/// The game's settings `train` and `paper` take beside the paper's: the threat model and what
/// the protagonist observes. All are recorded in the manifest, and the run's gauntlet,
/// comparison and best responses use them.
#[derive(Debug, Clone, PartialEq, Args)]
pub struct GameArgs {
    /// The threat model: when an adversary's errors start (`adversary`: the persistent
    /// attacker, already at its bounds when control starts).
    #[arg(long, value_enum, default_value_t = ErrorsStart::Zero)]
    pub errors_start: ErrorsStart,
    /// Proprioception: the observation also holds where each turbine's own actuator points
    /// (its yaw, which no sensor error touches; the paper's observation has none).
    #[arg(long)]
    pub proprioception: bool,
    /// Sense once: the protagonist sees only step 0's sensed readings for the whole episode
    /// (with --proprioception it still knows where it has turned).
    #[arg(long)]
    pub sense_once: bool,
    /// Sense the first reading: the protagonist sees only the episode's first (warm-up)
    /// reading, in every history slot, for the whole episode: sensing once on the reading the
    /// persistent attacker has moved least. With --robust-observation it takes the place of
    /// that observation's sensing once.
    #[arg(long, conflicts_with = "sense_once")]
    pub sense_first: bool,
    /// The anchored observation (docs/decisions.md#the-anchored-observation): the full sensed
    /// history, read at every step, then step 0's sensed reading of every turbine held for the
    /// whole episode, then own yaw (implies --proprioception). For a wind that turns. With
    /// --robust-observation it takes the place of that observation's sensing once, keeping
    /// its wind-direction range.
    #[arg(long, conflicts_with_all = ["sense_once", "sense_first"])]
    pub anchor: bool,
    /// A wind-direction estimate in the observation: each turbine's circular EWMA of its sensed
    /// wind direction with this time constant in seconds (WindGym's estimator), after the
    /// anchor. It reads every step, so not with sensing once (--sense-once, --sense-first, or
    /// --robust-observation without --anchor).
    #[arg(long, value_name = "SECONDS")]
    pub wd_ewma: Option<f64>,
    /// The wind direction's observation scaling range `LO,HI` in degrees (the paper's
    /// 0,360 by default). A range around the farm's axis, e.g. 255,285 for the paper's farm
    /// (the inflows ± the 10° error bound and a margin), lets the network see the few degrees
    /// that decide which side to steer the wake to; readings outside it are clipped.
    #[arg(long, value_delimiter = ',', value_name = "LO,HI")]
    pub wd_range: Option<Vec<f64>>,
    /// The robust observation (docs/results.md#what-the-game-allows): --proprioception and
    /// --sense-once, with the wind direction scaled over the training inflows' range widened
    /// by the wind-direction error bound and 2° on each side (255,285 for the paper's
    /// inflows), unless --wd-range gives one. For steady inflow: a controller that senses once
    /// cannot follow a wind that turns; with --anchor it reads every step beside step 0's
    /// reading instead.
    #[arg(long)]
    pub robust_observation: bool,
    /// The wind: `constant` (the paper: the mean wind never turns within an episode) or
    /// `turning`: training draws random ramps each episode (`inflow.wd_series` kind
    /// `random`, docs/decisions.md#a-turning-wind), and every evaluation of the run plays the
    /// held-out turning set (25 cases, none of which training draws).
    #[arg(long, value_enum, default_value_t = WindArg::Constant)]
    pub wind: WindArg,
    /// The yaw frame (docs/physics.md#dwm-a-turning-wind): `wind` (a lower-level tracker
    /// keeps each nacelle on the simulator's wind, the paper's assumption) or `ground`
    /// (WindGym's fixed nacelle: the controller must follow a turning wind itself).
    #[arg(long, value_enum, default_value_t = YawFrameArg::Wind)]
    pub yaw_frame: YawFrameArg,
}

/// The wind of a run on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum WindArg {
    /// The mean wind never turns within an episode.
    Constant,
    /// Random ramps in training, the held-out turning set in evaluation.
    Turning,
}

impl GameArgs {
    /// Set these in `env`; a setting the environment rejects is a usage error naming the flag,
    /// before anything is written.
    pub fn apply(&self, env: &mut env::EnvConfig) -> anyhow::Result<()> {
        env.errors.start = self.errors_start.into();
        env.proprioception = self.proprioception || self.robust_observation || self.anchor;
        env.sense_once =
            (self.sense_once || self.robust_observation) && !self.sense_first && !self.anchor;
        env.sense_first = self.sense_first;
        if self.wind == WindArg::Turning {
            env.inflow.wd_series = env::WdSchedule::random();
        }
        env.twin.yaw_frame = self.yaw_frame.into();
        env.anchor = self.anchor;
        env.wd_ewma_s = self.wd_ewma;
        if self.robust_observation {
            let margin = env.errors.wd.bias + 2.0;
            env.scale.wd_range = [env.inflow.wd[0] - margin, env.inflow.wd[1] + margin];
        }
        if let Some(r) = &self.wd_range {
            let &[lo, hi] = r.as_slice() else {
                eval::usage!("--wd-range takes two degrees LO,HI, got {} values", r.len());
            };
            env.scale.wd_range = [lo, hi];
        }
        if let Err(e) = env.validate() {
            let flag = match e.key.as_str() {
                k if k.starts_with("scale.wd") => "--wd-range",
                "anchor" => "--anchor",
                "wd_ewma_s" => "--wd-ewma",
                _ => "a game flag",
            };
            eval::usage!("{flag}: {e}");
        }
        Ok(())
    }
}
