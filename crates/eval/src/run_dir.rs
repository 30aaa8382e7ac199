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

/// A stored record at `path` if the file exists and parses as a `T` (`None` otherwise: a stored
/// result that cannot be read is computed again, never an error).
pub fn read_stored<T: serde::de::DeserializeOwned>(path: &Path) -> Option<T> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

/// FNV-1a 64 of a file's bytes, as 16 hex digits: how a stored result names the weights it was
/// computed from.
pub fn file_hash(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(rl::files::content_hash([bytes.as_slice()]))
}

/// The hash a stored evaluation of a run is reused by: its scheme's `version`, the run's farm
/// and game (`farm`, by its exact `Debug` form), the sensor-blind `plan`, every model's (name,
/// weights hash) and what else the evaluation depends on (`extra`).
pub fn inputs_hash(
    version: &str,
    farm: &RunFarm,
    plan: &[f64],
    models: &[(String, String)],
    extra: &str,
) -> String {
    let text = format!("{version}|{farm:?}|{plan:?}|{models:?}|{extra}");
    rl::files::content_hash([text.as_bytes()])
}

/// The co-training paradigm (each one's rule: [`Method::summary`]). Named by [`Method::name`]
/// in manifests, on the command line and in Python.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Arms Race.
    ArmsRace,
    /// Synthetic Self-Play.
    Ssp,
    /// The Nash-weighted zoo.
    Nash,
    /// Self-Play.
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

    /// The method named `name` ([`Method::name`]), if any.
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }

    /// What the method trains against, in a sentence (the command line's help shows it).
    pub fn summary(self) -> &'static str {
        match self {
            Method::ArmsRace => "P_{n+1} against A_n only",
            Method::Ssp => "P_{n+1} against {procedural, A_0 … A_n}, one drawn per episode",
            Method::Nash => "P_{n+1} against {procedural, A_0 … A_n}, one drawn per episode by the environments' Nash mixture of the zero-sum meta-game P_0 … P_n × {procedural, A_0 … A_n} (payoff: the gauntlet's mean power gain); a PSRO-style Nash-weighted zoo",
            Method::SelfPlay => "Both learn concurrently on one env (2048-step rollouts); a snapshot of both every `steps` is one generation, warm-started across generations",
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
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
    /// The run's environment settings; evaluations replace its inflow by their cases'.
    pub env: EnvConfig,
}

impl RunFarm {
    /// Whether the run trains in a turning wind (its `inflow.wd_series` is not constant), so
    /// that its evaluations play the held-out turning set (`gauntlet::evaluation_cases`).
    pub fn turning(&self) -> bool {
        !self.env.inflow.wd_series.is_constant()
    }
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

/// What `DIR/manifest.json` of a training run records.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunManifest {
    /// Always `train`.
    pub command: String,
    /// The windarena version that wrote it.
    pub version: String,
    /// The run's settings.
    pub config: RunConfig,
    /// The finished protagonists, P0 first.
    pub protagonists: Vec<ModelId>,
    /// The finished adversaries, A0 first.
    pub adversaries: Vec<ModelId>,
    /// Wall time of the invocation that wrote it (s).
    pub wall_s_this_invocation: f64,
}

impl RunManifest {
    /// The manifest of run `config` with these finished models.
    pub fn new(
        config: RunConfig,
        protagonists: Vec<ModelId>,
        adversaries: Vec<ModelId>,
        wall_s: f64,
    ) -> Self {
        Self {
            command: "train".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            config,
            protagonists,
            adversaries,
            wall_s_this_invocation: wall_s,
        }
    }

    /// The manifest of `dir`; `None` when the directory has none. A manifest that does not
    /// parse, or has no valid `config`, is an error naming the file (and is never overwritten);
    /// the other fields read as empty when missing.
    pub fn read(dir: &Path) -> Result<Option<Self>> {
        let path = dir.join("manifest.json");
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
        };
        let m: serde_json::Value = serde_json::from_str(&text)
            .with_context(|| format!("{} is not valid JSON", path.display()))?;
        if m.get("command").and_then(|c| c.as_str()) == Some("paper") {
            let methods: Vec<&str> = m
                .get("methods")
                .and_then(|v| v.as_array())
                .map(|a| a.iter().filter_map(|x| x.as_str()).collect())
                .unwrap_or_default();
            crate::usage!(
                "{} is a `paper` output, not one training run: its comparison is in {}, \
                 and its runs are {}",
                dir.display(),
                dir.join("comparison").display(),
                methods
                    .iter()
                    .map(|k| dir.join(k).display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        let config = m
            .get("config")
            .with_context(|| format!("{}: no `config` in it", path.display()))?;
        let config: RunConfig = serde_json::from_value(config.clone())
            .with_context(|| format!("{}: `config` is malformed", path.display()))?;
        let field = |k: &str| m.get(k).cloned().unwrap_or(serde_json::Value::Null);
        let models = |k: &str| -> Result<Vec<ModelId>> {
            Ok(serde_json::from_value::<Option<Vec<ModelId>>>(field(k))
                .with_context(|| format!("{}: `{k}` is malformed", path.display()))?
                .unwrap_or_default())
        };
        Ok(Some(Self {
            command: field("command").as_str().unwrap_or("train").into(),
            version: field("version").as_str().unwrap_or_default().into(),
            protagonists: models("protagonists")?,
            adversaries: models("adversaries")?,
            wall_s_this_invocation: field("wall_s_this_invocation").as_f64().unwrap_or(0.0),
            config,
        }))
    }

    /// Write it to `dir/manifest.json` atomically (keys sorted, at every level).
    pub fn write(&self, dir: &Path) -> Result<()> {
        let value = serde_json::to_value(self)?;
        write_atomic(
            &dir.join("manifest.json"),
            serde_json::to_string_pretty(&value)?,
        )
    }
}

/// The training settings recorded in `dir/manifest.json` ([`RunManifest::read`]); `None` when
/// the directory has no manifest.
pub fn read_run_config(dir: &Path) -> Result<Option<RunConfig>> {
    Ok(RunManifest::read(dir)?.map(|m| m.config))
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
    /// κ of SA-PPO's smoothness regulariser on every protagonist (0, the paper's: off;
    /// `crate::learn::protagonist_sa_ppo`, docs/decisions.md#sa-ppo).
    #[serde(default)]
    pub sa_ppo_kappa: f32,
    /// A recurrent actor (GRU, `rl::recurrent`) for every protagonist; `None`, the paper's:
    /// feed-forward. Adversaries and best responses stay feed-forward. Not written when `None`,
    /// so that the manifests (and hashes) of every feed-forward run are what they were.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recurrent: Option<rl::RecurrentConfig>,
}

/// What [`RunConfig::run_name`] appends for a run whose protagonists carry SA-PPO's regulariser.
pub const SA_PPO_SUFFIX: &str = "+sa-ppo";
/// What [`RunConfig::run_name`] appends for a run whose protagonists are recurrent.
pub const GRU_SUFFIX: &str = "+gru";

impl RunConfig {
    /// The run's directory name where several runs sit side by side (`paper`,
    /// `train::train_concurrently`): its method, followed by [`SA_PPO_SUFFIX`] when κ > 0
    /// (`arms-race+sa-ppo`) and by [`GRU_SUFFIX`] when its protagonists are recurrent
    /// (`arms-race+gru`). The comparison's rows are named by their run's directory.
    pub fn run_name(&self) -> String {
        let mut name = self.method.name().to_string();
        if self.sa_ppo_kappa > 0.0 {
            name.push_str(SA_PPO_SUFFIX);
        }
        if self.recurrent.is_some() {
            name.push_str(GRU_SUFFIX);
        }
        name
    }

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
            sa_ppo_kappa: 0.0,
            recurrent: None,
        }
    }
}

/// A trained model of a run: protagonist `P(n)` or adversary `A(n)` of generation n, written
/// `P3`, `A0` in file names, manifests and gauntlet tables.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum ModelId {
    /// Protagonist of generation n.
    P(usize),
    /// Adversary of generation n.
    A(usize),
}

impl ModelId {
    /// `'P'` or `'A'`.
    pub fn kind(self) -> char {
        match self {
            ModelId::P(_) => 'P',
            ModelId::A(_) => 'A',
        }
    }
    /// The generation.
    pub fn generation(self) -> usize {
        match self {
            ModelId::P(n) | ModelId::A(n) => n,
        }
    }
    /// The model of `name` if it is one (`P<digits>` or `A<digits>`; the experts, `clean` and
    /// `procedural` are not).
    pub fn parse(name: &str) -> Option<Self> {
        let digits = name
            .get(1..)
            .filter(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))?;
        let n = digits.parse().ok()?;
        match name.as_bytes()[0] {
            b'P' => Some(ModelId::P(n)),
            b'A' => Some(ModelId::A(n)),
            _ => None,
        }
    }
    /// Whether `name` is a protagonist model.
    pub fn is_protagonist(name: &str) -> bool {
        matches!(Self::parse(name), Some(ModelId::P(_)))
    }
    /// Whether `name` is an adversary model.
    pub fn is_adversary(name: &str) -> bool {
        matches!(Self::parse(name), Some(ModelId::A(_)))
    }
}

impl std::fmt::Display for ModelId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}{}", self.kind(), self.generation())
    }
}

impl From<ModelId> for String {
    fn from(m: ModelId) -> Self {
        m.to_string()
    }
}

impl TryFrom<String> for ModelId {
    type Error = String;
    fn try_from(s: String) -> std::result::Result<Self, String> {
        Self::parse(&s).ok_or_else(|| format!("{s:?} is not a model name (P<n> or A<n>)"))
    }
}

/// Stem of model `id` in run `dir`: `dir/models/P3` (its `.json` and `.safetensors` beside).
pub fn model_stem(dir: &Path, id: ModelId) -> PathBuf {
    dir.join("models").join(id.to_string())
}

/// How many protagonists run `dir` holds: P0 … P(n−1), up to the first whose `.json` is missing.
pub fn protagonists_stored(dir: &Path) -> usize {
    (0..)
        .take_while(|&k| {
            model_stem(dir, ModelId::P(k))
                .with_extension("json")
                .is_file()
        })
        .count()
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A method's name is the one its manifests record, and names it back.
    #[test]
    fn method_names_are_the_manifests_and_parse_back() {
        for m in Method::ALL {
            assert_eq!(serde_json::to_value(m).unwrap(), m.name());
            assert_eq!(Method::from_name(m.name()), Some(m));
            assert_eq!(m.to_string(), m.name());
        }
        assert_eq!(Method::from_name("arms_race"), None);
    }

    /// A run is named by its method and what its protagonists carry; a feed-forward run's
    /// config writes no `recurrent`, so its manifest (and hash) is what it was.
    #[test]
    fn run_names_and_manifests_of_recurrent_runs() {
        let plain = RunConfig::default();
        assert_eq!(plain.run_name(), "arms-race");
        assert!(serde_json::to_value(&plain)
            .unwrap()
            .get("recurrent")
            .is_none());
        let gru = RunConfig {
            method: Method::Ssp,
            recurrent: Some(rl::RecurrentConfig::default()),
            ..RunConfig::default()
        };
        assert_eq!(gru.run_name(), "ssp+gru");
        let back: RunConfig = serde_json::from_value(serde_json::to_value(&gru).unwrap()).unwrap();
        assert_eq!(back.recurrent, gru.recurrent);
        let both = RunConfig {
            sa_ppo_kappa: 0.5,
            ..gru
        };
        assert_eq!(both.run_name(), "ssp+sa-ppo+gru");
    }

    #[test]
    fn model_ids_parse_only_trained_model_names() {
        assert_eq!(ModelId::parse("P0"), Some(ModelId::P(0)));
        assert_eq!(ModelId::parse("A12"), Some(ModelId::A(12)));
        for name in [
            "P",
            "A",
            "Px",
            "PyWake",
            "A-1",
            "P1a",
            "clean",
            "procedural",
            "",
            "p3",
        ] {
            assert_eq!(ModelId::parse(name), None, "{name}");
        }
        for id in [ModelId::P(3), ModelId::A(0)] {
            assert_eq!(ModelId::parse(&id.to_string()), Some(id));
            let json = serde_json::to_string(&id).unwrap();
            assert_eq!(json, format!("\"{id}\""));
            assert_eq!(serde_json::from_str::<ModelId>(&json).unwrap(), id);
        }
        assert!(serde_json::from_str::<ModelId>("\"PyWake\"").is_err());
        assert!(ModelId::is_protagonist("P4") && !ModelId::is_protagonist("A4"));
        assert!(ModelId::is_adversary("A4") && !ModelId::is_adversary("sensor-blind"));
        assert_eq!(
            model_stem(Path::new("run"), ModelId::A(2)),
            Path::new("run/models/A2")
        );
    }

    #[test]
    fn a_paper_output_is_refused_as_a_run_with_where_to_look() {
        let dir = std::env::temp_dir().join(format!("eval-paper-manifest-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let manifest = r#"{"command": "paper", "methods": ["arms-race", "ssp"]}"#;
        std::fs::write(dir.join("manifest.json"), manifest).unwrap();
        let e = RunManifest::read(&dir).unwrap_err();
        assert!(e.downcast_ref::<crate::error::UsageError>().is_some());
        let msg = e.to_string();
        assert!(msg.contains("is a `paper` output"), "{msg}");
        assert!(msg.contains(&dir.join("comparison").display().to_string()));
        assert!(msg.contains(&dir.join("ssp").display().to_string()));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_manifest_reads_back_as_written_with_its_keys_sorted() {
        let dir = std::env::temp_dir().join(format!("eval-manifest-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let m = RunManifest::new(
            RunConfig::default(),
            vec![ModelId::P(0), ModelId::P(1)],
            vec![ModelId::A(0)],
            1.5,
        );
        m.write(&dir).unwrap();
        let back = RunManifest::read(&dir).unwrap().unwrap();
        assert_eq!(back.protagonists, m.protagonists);
        assert_eq!(back.adversaries, m.adversaries);
        assert_eq!(back.wall_s_this_invocation, 1.5);
        assert_eq!(
            serde_json::to_value(&back.config).unwrap(),
            serde_json::to_value(&m.config).unwrap()
        );
        let text = std::fs::read_to_string(dir.join("manifest.json")).unwrap();
        let keys: Vec<usize> = [
            "adversaries",
            "command",
            "config",
            "protagonists",
            "version",
        ]
        .iter()
        .map(|k| text.find(&format!("\"{k}\"")).unwrap())
        .collect();
        assert!(
            keys.windows(2).all(|w| w[0] < w[1]),
            "keys not sorted: {text}"
        );
        // A manifest naming something that is not a model is refused, naming the file.
        std::fs::write(
            dir.join("manifest.json"),
            text.replace("\"A0\"", "\"PyWake\""),
        )
        .unwrap();
        let err = format!("{:#}", RunManifest::read(&dir).unwrap_err());
        assert!(
            err.contains("manifest.json") && err.contains("adversaries"),
            "{err}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
