//! A run directory: its recorded settings (`manifest.json`'s `config`), the farm and game they
//! describe, where its models live, and how its files are written.

use anyhow::{Context, Result};
use env::EnvConfig;
use physics::{Layout, Turbine};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Write `bytes` to `path` atomically ([`rl::files::write_atomic`]): a kill mid-write never
/// leaves a truncated file. The error names the file.
pub fn write_atomic(path: &Path, bytes: impl AsRef<[u8]>) -> Result<()> {
    rl::files::write_atomic(path, bytes.as_ref())
        .with_context(|| format!("cannot write {}", path.display()))
}

/// The co-training paradigm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// P_{n+1} against A_n only.
    ArmsRace,
    /// P_{n+1} against {procedural, A_0 … A_n}, one drawn per episode.
    Ssp,
    /// P_{n+1} against {procedural, A_0 … A_n}, one drawn per episode by the environments'
    /// Nash mixture of the zero-sum meta-game P_0 … P_n × {procedural, A_0 … A_n} (payoff:
    /// the gauntlet's mean power gain); a PSRO-style Nash-weighted zoo.
    Nash,
    /// Both learn concurrently on one env (2048-step rollouts); a snapshot of both every
    /// `steps` is one generation, warm-started across generations.
    SelfPlay,
}

impl Method {
    /// Every paradigm, in the order `paper` runs them (and the figures colour them).
    pub const ALL: [Method; 4] = [
        Method::ArmsRace,
        Method::Ssp,
        Method::SelfPlay,
        Method::Nash,
    ];

    /// Name as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::ArmsRace => "arms-race",
            Method::Ssp => "ssp",
            Method::Nash => "nash",
            Method::SelfPlay => "self-play",
        }
    }
}

/// The farm a run plays on: ground-frame turbine coordinates (m). The default is the paper's
/// two turbines 7 D apart; any layout works (observation and action sizes follow it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FarmLayout {
    /// Easting of each turbine (m).
    pub x_m: Vec<f64>,
    /// Northing of each turbine (m).
    pub y_m: Vec<f64>,
}

impl Default for FarmLayout {
    fn default() -> Self {
        Self::from_layout(&Layout::paper(Turbine::v80().diameter()))
    }
}

impl FarmLayout {
    /// The coordinates of `layout`.
    pub fn from_layout(layout: &Layout) -> Self {
        Self {
            x_m: layout.x().to_vec(),
            y_m: layout.y().to_vec(),
        }
    }
    /// The layout, checked (distinct, finite positions).
    pub fn layout(&self) -> Result<Layout> {
        Layout::new(self.x_m.clone(), self.y_m.clone())
            .map_err(|e| anyhow::anyhow!("the run's layout is invalid: {e}"))
    }
}

/// The game a run is played and evaluated in, as its manifest records it: its turbine and
/// layout, and its environment settings (sensor-error bounds and threat model, observation,
/// training inflow distribution).
#[derive(Debug, Clone, PartialEq)]
pub struct RunFarm {
    /// The turbine every position holds.
    pub turbine: Turbine,
    /// Ground-frame positions.
    pub layout: Layout,
    /// The run's environment settings; evaluations replace its inflow by the standard ones.
    pub env: EnvConfig,
}

impl Default for RunFarm {
    /// The paper's: two V80s 7 D apart, the paper's error bounds, errors starting at zero.
    fn default() -> Self {
        Self {
            turbine: Turbine::v80(),
            layout: Layout::paper(Turbine::v80().diameter()),
            env: EnvConfig::default(),
        }
    }
}

/// The training settings recorded in `dir/manifest.json`; `None` when the directory has no
/// manifest. A manifest that does not parse, or has no valid `config`, is an error naming the
/// file (and is never overwritten).
pub fn read_run_config(dir: &Path) -> Result<Option<RunConfig>> {
    let path = dir.join("manifest.json");
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
    };
    let m: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{} is not valid JSON", path.display()))?;
    let config = m
        .get("config")
        .with_context(|| format!("{}: no `config` in it", path.display()))?;
    serde_json::from_value(config.clone())
        .map(Some)
        .with_context(|| format!("{}: `config` is malformed", path.display()))
}

/// The training settings of the run in `dir`: an error naming the directory when it has no
/// manifest.
pub fn run_config(dir: &Path) -> Result<RunConfig> {
    read_run_config(dir)?.with_context(|| {
        format!(
            "{} is not a run directory (no manifest.json)",
            dir.display()
        )
    })
}

/// The farm of run `dir` as its manifest records it (the paper's two V80s for a directory
/// without a manifest; a manifest from before turbines were recorded means the V80).
pub fn run_farm(dir: &Path) -> Result<RunFarm> {
    match read_run_config(dir)? {
        None => Ok(RunFarm::default()),
        Some(cfg) => cfg.farm(),
    }
}

/// One training run's settings; the defaults are the paper's.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunConfig {
    /// Paradigm.
    pub method: Method,
    /// Generations (a protagonist and an adversary each).
    pub generations: usize,
    /// Environment steps per training run (paper: 250 000).
    pub steps: u64,
    /// Run seed; every model's seed derives from it.
    pub seed: u64,
    /// Parallel environments (paper: 6).
    pub n_envs: usize,
    /// Rollout length per environment (paper: 512).
    pub n_steps: usize,
    /// The game.
    pub env: EnvConfig,
    /// The farm (the paper's two turbines unless set).
    #[serde(default)]
    pub layout: FarmLayout,
    /// The turbine at every position (the Vestas V80 unless set); recorded as its table.
    #[serde(default = "Turbine::v80")]
    pub turbine: Turbine,
}

impl RunConfig {
    /// The run's turbine, checked layout and error model settings.
    pub fn farm(&self) -> Result<RunFarm> {
        Ok(RunFarm {
            turbine: self.turbine.clone(),
            layout: self.layout.layout()?,
            env: self.env.clone(),
        })
    }
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            method: Method::ArmsRace,
            generations: 10,
            steps: 250_000,
            seed: 0,
            n_envs: 6,
            n_steps: 512,
            env: EnvConfig::default(),
            layout: FarmLayout::default(),
            turbine: Turbine::v80(),
        }
    }
}

/// Stem of model `kind` (`P` or `A`) of generation `n`.
pub fn model_stem(dir: &Path, kind: char, n: usize) -> PathBuf {
    dir.join("models").join(format!("{kind}{n}"))
}

/// A seed for model `kind` of generation `n`, derived from the run seed (SplitMix64).
pub fn derive_seed(seed: u64, kind: char, n: usize) -> u64 {
    rl::seed::mix(seed ^ ((kind as u64) << 56) ^ (n as u64).wrapping_mul(rl::seed::GOLDEN))
}

/// Environment steps one model's training takes: `steps` rounded up to whole rollouts.
pub fn model_steps(cfg: &RunConfig) -> u64 {
    let rollout = (cfg.n_steps * cfg.n_envs).max(1) as u64;
    cfg.steps.div_ceil(rollout).max(1) * rollout
}
