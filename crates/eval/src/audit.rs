//! The audit (`windarena audit`; docs/decisions.md#the-audit): the robustness card of one
//! controller, a run's or anyone's, in one game: its clean gain, the procedural noise's
//! expectation and 10th percentile over draws, every scripted attack, the white-box attacks on
//! its network (where it has one), the game's own zoo where
//! the game is a run's (its most formidable adversary, as `compare` plays it), each best
//! response trained against this controller, the worst case found over all of them, and the
//! game's floor and clean ceiling beside it.
//!
//! The game is a *world directory*: a run directory (its manifest's farm, turbine,
//! environment and training settings, its stored plans and best responses), or, for a
//! controller from outside any run, the audit's output directory, given a manifest of the
//! settings asked for (`command = "audit"`, no models). Every stored evaluation (the blind
//! plan, the DWM's plans per case, the tracking oracle, the best responses) is then reused as
//! for a run, and a run protagonist's card equals its row of `compare` and `exploit` with the
//! same seeds and budget, number for number (tested).

use crate::compare::{ceiling_of, lowest, select, PROCEDURAL_DRAWS};
use crate::exploit::{
    best_responses_to, load_best_responses, BestResponses, ExploitBudget, Target,
};
use crate::frozen::load;
use crate::gauntlet::{
    blind_plan, evaluate, fixed_opponents, inflow_plans, mean_about_first, procedural_draws,
    run_gauntlet, scripted_attacks, tracking_oracle, white_box_attacks, Agent, Opponent, BLIND,
    PROCEDURAL,
};
use crate::run_dir::{
    model_stem, protagonists_stored, run_config, run_farm, ModelId, RunFarm, RunManifest,
};
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The version of [`Card`]'s JSON form (`audit.json`); raised on any change of meaning.
pub const CARD_SCHEMA: u32 = 2;

/// What the audit plays (the CONTROLLER argument).
#[derive(Debug, Clone, PartialEq)]
pub enum Controller {
    /// Protagonist P`n` of the run in `dir` (`DIR:P3`).
    RunProtagonist {
        /// The run.
        dir: PathBuf,
        /// Its generation.
        n: usize,
    },
    /// What the run's guard deploys (`DIR:guarded`, `DIR/guard.json`).
    RunGuarded {
        /// The run.
        dir: PathBuf,
    },
    /// The PyWake-style expert on the game's farm.
    PyWake,
    /// The game's sensor-blind plan.
    Blind,
    /// Zero offsets.
    Greedy,
    /// A windarena policy file, `STEM.json` + `STEM.safetensors`.
    File(PathBuf),
    /// A Stable-Baselines3 PPO `MlpPolicy` `.zip`, imported by [`rl::sb3::import_ppo`] and
    /// audited as the policy file it is then kept as, `OUT/policy` (beside the card).
    Sb3(PathBuf),
    /// A controller from outside windarena (Python's `windarena.audit` of a callable).
    External(crate::gauntlet::External),
}

impl Controller {
    /// Read a CONTROLLER argument: `pywake`, `sensor-blind`, `greedy`, `DIR:P<n>`,
    /// `DIR:guarded`, a windarena policy (its `.json`, its `.safetensors` or their stem), or a
    /// Stable-Baselines3 `.zip` (imported when checked, by [`check_controller`]).
    /// An error names what is wrong; nothing is read beyond what is needed to tell.
    pub fn parse(spec: &str) -> Result<Self> {
        match spec.to_ascii_lowercase().as_str() {
            "pywake" => return Ok(Controller::PyWake),
            BLIND | "blind" => return Ok(Controller::Blind),
            "greedy" => return Ok(Controller::Greedy),
            _ => {}
        }
        if let Some((dir, id)) = spec.rsplit_once(':') {
            let dir = PathBuf::from(dir);
            if !dir.join("manifest.json").is_file() {
                crate::usage!(
                    "CONTROLLER {spec}: {} is not a run directory (no manifest.json)",
                    dir.display()
                );
            }
            if id.eq_ignore_ascii_case("guarded") {
                if !dir.join(crate::guard::GUARD_FILE).is_file() {
                    crate::usage!(
                        "CONTROLLER {spec}: {} has no guard choice (run `windarena guard {}`)",
                        dir.display(),
                        dir.display()
                    );
                }
                return Ok(Controller::RunGuarded { dir });
            }
            let n = match ModelId::parse(&id.to_ascii_uppercase()) {
                Some(ModelId::P(n)) => n,
                _ => crate::usage!(
                    "CONTROLLER {spec}: expected DIR:P<n> or DIR:guarded after the run, got '{id}'"
                ),
            };
            let have = protagonists_stored(&dir);
            if n >= have {
                crate::usage!(
                    "CONTROLLER {spec}: {} has {have} protagonists (P0 … P{})",
                    dir.display(),
                    have.saturating_sub(1)
                );
            }
            return Ok(Controller::RunProtagonist { dir, n });
        }
        let path = PathBuf::from(spec);
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if ext.eq_ignore_ascii_case("zip") {
            if !path.is_file() {
                crate::usage!("CONTROLLER {spec}: no such file");
            }
            return Ok(Controller::Sb3(path));
        }
        let stem = match ext {
            "json" | "safetensors" => path.with_extension(""),
            _ => path.clone(),
        };
        let (json, weights) = (
            stem.with_extension("json"),
            stem.with_extension("safetensors"),
        );
        if !json.is_file() || !weights.is_file() {
            crate::usage!(
                "CONTROLLER {spec}: not pywake, sensor-blind, greedy, DIR:P<n>, DIR:guarded, or a windarena policy ({} and {} must both exist)",
                json.display(),
                weights.display()
            );
        }
        Ok(Controller::File(stem))
    }

    /// The run directory the controller comes from, if any: its world.
    pub fn run(&self) -> Option<&Path> {
        match self {
            Controller::RunProtagonist { dir, .. } | Controller::RunGuarded { dir } => Some(dir),
            _ => None,
        }
    }
}

/// Give `out` a manifest of `config` (no models, `command = "audit"`) so that it can serve as
/// the world of controllers from outside any run. An existing manifest must record the same
/// settings (then its stored evaluations are reused); otherwise an error, and nothing changes.
pub fn prepare_world(out: &Path, config: &crate::RunConfig) -> Result<()> {
    if check_world(out, config)? {
        return Ok(());
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut m = RunManifest::new(config.clone(), vec![], vec![], 0.0);
    m.command = "audit".into();
    m.write(out)
}

/// Whether `out` already is the world of `config` (true), or holds nothing (false); an error
/// when it holds another audit's or a run's settings. Writes nothing.
fn check_world(out: &Path, config: &crate::RunConfig) -> Result<bool> {
    let Some(m) = RunManifest::read(out)? else {
        return Ok(false);
    };
    let same = serde_json::to_value(&m.config)? == serde_json::to_value(config)?;
    if !same || m.command != "audit" {
        crate::usage!(
            "--out {}: it already holds {} with other settings; give another --out",
            out.display(),
            if m.command == "audit" {
                "an audit"
            } else {
                "a run"
            }
        );
    }
    Ok(true)
}

/// One named result of the card: a mean gain over the cases and its standard error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Line {
    /// What played the controller (an attack, an adversary, a best response).
    pub name: String,
    /// Mean gain G over the evaluation cases (a fraction).
    pub mean: f64,
    /// Its standard error over the cases (ddof 1).
    pub se: f64,
}

/// A reference controller on the card's picture: its clean gain and its worst case among the
/// card's fixed opponents and scripted attacks (no best response is trained against it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// `PyWake` or `sensor-blind`.
    pub name: String,
    /// Clean mean gain.
    pub clean: f64,
    /// The minimum over clean, the procedural expectation and the scripted attacks.
    pub worst_case: f64,
}

/// The robustness card (`audit.json`, schema [`CARD_SCHEMA`]; docs/decisions.md#the-audit).
/// Gains are fractions (0.25 = +25 %), each a mean over the game's evaluation cases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Card {
    /// [`CARD_SCHEMA`].
    pub schema: u32,
    /// The controller as named on the command line.
    pub controller: String,
    /// Its name in the world's files (`P3`, `PyWake`, `file-<stem>`, …).
    pub name: String,
    /// The world directory whose game was played.
    pub world: String,
    /// What each gain averages over ("5 inflows", "25 turning-wind cases").
    pub cases: String,
    /// When the sensor errors start (`zero`, the paper's, or `adversary`).
    pub errors_start: String,
    /// Clean sensors.
    pub clean: Line,
    /// The procedural noise: its gain per draw ([`PROCEDURAL_DRAWS`]; draw 0 is the
    /// gauntlet's procedural cell).
    pub procedural_draws: Vec<f64>,
    /// Their mean (taken about the first draw), what the worst case found counts.
    pub procedural_expected: f64,
    /// Their 10th percentile (type 7).
    pub procedural_p10: f64,
    /// Every scripted attack of the game.
    pub scripted: Vec<Line>,
    /// The white-box attacks on the controller's network ([`env::white_box`]: `mad`,
    /// `critic`); empty for a controller without one (not applicable).
    #[serde(default)]
    pub white_box: Vec<Line>,
    /// The world run's most formidable adversary (empty for a world without models).
    pub zoo: Vec<Line>,
    /// Each best response trained against the controller, replicate 0 first.
    pub best_responses: Vec<Line>,
    /// Steps each best response trained for (0: none).
    pub best_response_steps: u64,
    /// The minimum over clean, the procedural expectation, the scripted attacks, the
    /// white-box attacks, the zoo and the best responses.
    pub worst_case_found: f64,
    /// What found it.
    pub worst_case_by: String,
    /// The game's floor: the sensor-blind plan's clean gain, which no sensor error moves.
    pub floor: f64,
    /// The clean ceiling: the best clean gain of the controller, the references, the DWM's
    /// plan per case and (in a turning wind) the tracking oracle.
    pub ceiling: f64,
    /// Whose.
    pub ceiling_by: String,
    /// Where the worst case found sits: (WCF − floor) / (ceiling − floor); below 0 is under
    /// the floor, 1 at the ceiling.
    pub position: f64,
    /// The PyWake expert and the sensor-blind plan, for scale.
    pub references: Vec<Reference>,
}

/// What an audit is asked for, as the command line and Python give it.
#[derive(Debug, Clone, Default)]
pub struct AuditRequest {
    /// The CONTROLLER argument ([`Controller::parse`]).
    pub controller: String,
    /// The controller's name on the card, if not `controller` (Python's for an imported model).
    pub label: Option<String>,
    /// The run whose game a controller from outside any run plays (`--run`).
    pub run: Option<PathBuf>,
    /// The game of a controller from outside any run, without `run` (default: the paper's).
    pub game: Option<crate::RunConfig>,
    /// Where the card goes (default: `DIR/audit/<name>/` in a run's game, else
    /// `audit/<name>/`); without a run it also holds the game.
    pub out: Option<PathBuf>,
    /// Steps of each best response (default 3 × the game's steps per model; 0: none).
    pub exploit_steps: Option<u64>,
    /// Best responses to train (at least 1).
    pub exploit_replicates: usize,
    /// Their seed (default: the game's run seed).
    pub seed: Option<u64>,
    /// The threat models to audit under, one card each (empty: the game's own).
    pub threat_models: Vec<env::ErrorStart>,
    /// A controller from outside windarena, audited in place of `controller` (which then only
    /// names it).
    pub external: Option<crate::gauntlet::External>,
}

/// The file name of a controller's audit: `P3`, `guarded`, `pywake`, `file-<stem>`, ….
pub fn out_name(c: &Controller) -> String {
    match c {
        Controller::RunProtagonist { n, .. } => format!("P{n}"),
        Controller::RunGuarded { .. } => "guarded".into(),
        Controller::PyWake => "pywake".into(),
        Controller::Blind => BLIND.into(),
        Controller::Greedy => "greedy".into(),
        Controller::File(stem) => Target::File(stem.clone()).name(),
        Controller::Sb3(zip) => format!(
            "sb3-{}",
            zip.file_stem()
                .map_or_else(|| "model".into(), |n| n.to_string_lossy().into_owned())
        ),
        Controller::External(x) => Target::External(x.clone()).name(),
    }
}

/// The name of a threat model in directory names and on the card: `zero`, `adversary`, ….
pub fn threat_name(t: env::ErrorStart) -> String {
    format!("{t:?}").to_ascii_lowercase()
}

/// `c` as it plays in a world that is not its run's: a run's protagonist as its policy file,
/// the guarded controller as what its guard deploys (a policy file or the blind plan).
fn detached(c: &Controller) -> Result<Controller> {
    Ok(match c {
        Controller::RunProtagonist { dir, n } => Controller::File(model_stem(dir, ModelId::P(*n))),
        Controller::RunGuarded { dir } => {
            let g = crate::guard::read(dir)?.context("no guard choice")?;
            match g.target() {
                Target::Net(n) => Controller::File(model_stem(dir, ModelId::P(n))),
                _ => Controller::Blind,
            }
        }
        other => other.clone(),
    })
}

/// Check `req` (usage errors name the argument; nothing is written on bad input), set up its
/// worlds ([`prepare_world`] where there is no run) and [`audit`]: one card per threat model
/// asked for (`req.threat_models`; none: the game's own), each with where its files go.
///
/// A threat model other than its run's puts a run's controller into a world of its own,
/// `OUT/errors-<model>/`: the run's settings with that threat model, no models (so no zoo), its
/// best responses stored there. The run's own threat model plays in the run (its card is the
/// run's `compare` row), its files in `OUT/errors-<model>/` too.
pub fn audit_request(req: &AuditRequest) -> Result<Vec<(Card, PathBuf)>> {
    let controller = match &req.external {
        Some(x) => Controller::External(x.clone()),
        None => Controller::parse(&req.controller)?,
    };
    if let Some(r) = &req.run {
        if !r.join("manifest.json").is_file() {
            crate::usage!(
                "--run {}: not a run directory (no manifest.json)",
                r.display()
            );
        }
        if controller.run().is_some() {
            crate::usage!(
                "--run: {} names its run already; give --run only for a controller from outside one",
                req.controller
            );
        }
    }
    if req.exploit_replicates == 0 {
        crate::usage!("--exploit-replicates must be at least 1");
    }
    let name = out_name(&controller);
    let run_dir = controller.run().map(PathBuf::from).or(req.run.clone());
    let base = match &run_dir {
        Some(d) => run_config(d)?,
        None => req.game.clone().unwrap_or_default(),
    };
    let out_root = req.out.clone().unwrap_or_else(|| match &run_dir {
        Some(d) => d.join("audit").join(&name),
        None => PathBuf::from("audit").join(&name),
    });
    // Per card: its world, where its files go, the controller there, and the settings of a
    // world that is not a run (to be written).
    let mut plans: Vec<(PathBuf, PathBuf, Controller, Option<crate::RunConfig>)> = vec![];
    if req.threat_models.is_empty() {
        plans.push(match &run_dir {
            Some(d) => (d.clone(), out_root.clone(), controller.clone(), None),
            None => (
                out_root.clone(),
                out_root.clone(),
                controller.clone(),
                Some(base.clone()),
            ),
        });
    } else {
        for (k, &t) in req.threat_models.iter().enumerate() {
            if req.threat_models[..k].contains(&t) {
                crate::usage!("--threat-models: {} is given twice", threat_name(t));
            }
            let sub = out_root.join(format!("errors-{}", threat_name(t)));
            match &run_dir {
                Some(d) if base.env.errors.start == t => {
                    plans.push((d.clone(), sub, controller.clone(), None))
                }
                _ => {
                    let mut cfg = base.clone();
                    cfg.env.errors.start = t;
                    plans.push((sub.clone(), sub, detached(&controller)?, Some(cfg)));
                }
            }
        }
    }
    let rollout = (base.n_envs * base.n_steps) as u64;
    let steps = req
        .exploit_steps
        .unwrap_or(crate::exploit::BUDGET_FACTOR * base.steps);
    if steps > 0 && steps < rollout {
        crate::usage!(
            "--exploit-steps {steps} is less than one rollout of the game ({} envs × {} steps); 0 trains none",
            base.n_envs,
            base.n_steps
        );
    }
    // Every check before anything is written.
    for (world, _, c, cfg) in &plans {
        let farm = match cfg {
            Some(cfg) => cfg.farm()?,
            None => run_farm(world)?,
        };
        check_controller(&req.controller, c, &farm, world)?;
        if let Some(cfg) = cfg {
            check_world(world, cfg)?;
        }
    }
    // An outside controller may fail only once it plays (a non-finite action, or a wrong
    // shape for a batch, after the probe passed): then what this audit wrote is removed.
    let undo = req.external.as_ref().map(|_| {
        Undo::record(std::iter::once(out_root.as_path()).chain(plans.iter().map(|p| p.0.as_path())))
    });
    // A Stable-Baselines3 model, accepted above, is kept beside the cards as the windarena
    // policy it was imported as, `OUT/policy`, and audited as that file.
    let imported = match &controller {
        Controller::Sb3(zip) => {
            let stem = out_root.join("policy");
            std::fs::create_dir_all(&out_root)
                .with_context(|| format!("cannot create {}", out_root.display()))?;
            import_sb3(&req.controller, zip)?
                .0
                .save(&stem, &rl::PpoConfig::default())
                .with_context(|| format!("cannot save {}", stem.display()))?;
            Some(stem)
        }
        _ => None,
    };
    let mut cards = vec![];
    for (world, out, c, cfg) in plans {
        if let Some(cfg) = &cfg {
            prepare_world(&world, cfg)?;
        }
        let c = match (c, &imported) {
            (Controller::Sb3(_), Some(stem)) => Controller::File(stem.clone()),
            (c, _) => c,
        };
        let spec = AuditSpec {
            label: req.label.clone().unwrap_or_else(|| req.controller.clone()),
            controller: c,
            world,
            budget: ExploitBudget {
                steps,
                replicates: req.exploit_replicates,
            },
            seed: req.seed.unwrap_or(base.seed),
        };
        let card = audit(&spec);
        if let (Some(x), Some(undo)) = (&req.external, &undo) {
            if let Some(e) = (x.errors)() {
                undo.undo();
                crate::usage!("controller {}: {e}", x.name);
            }
        }
        cards.push((card?, out));
    }
    Ok(cards)
}

/// The files and folders under some roots before an audit writes, so that what it wrote can
/// be removed again ([`Undo::undo`]): a root that did not exist goes whole; in one that did,
/// every file and folder not there before (files it rewrote, such as a run's `exploit.csv`,
/// are rewritten from the run's own stored results, so they read as before).
struct Undo {
    roots: Vec<(PathBuf, Option<std::collections::BTreeSet<PathBuf>>)>,
}

impl Undo {
    /// Record what is under each of `roots` now.
    fn record<'a>(roots: impl Iterator<Item = &'a Path>) -> Self {
        let mut v: Vec<(PathBuf, Option<std::collections::BTreeSet<PathBuf>>)> = vec![];
        for r in roots {
            if v.iter().any(|(p, _)| p == r) {
                continue;
            }
            let before = r.exists().then(|| {
                let mut set = std::collections::BTreeSet::new();
                walk(r, &mut set);
                set
            });
            v.push((r.to_path_buf(), before));
        }
        Self { roots: v }
    }

    /// Remove what was written since [`Undo::record`] (best effort: a failure to remove is
    /// not a second error beside the controller's).
    fn undo(&self) {
        for (root, before) in &self.roots {
            match before {
                None => {
                    let _ = std::fs::remove_dir_all(root);
                }
                Some(before) => {
                    let mut now = std::collections::BTreeSet::new();
                    walk(root, &mut now);
                    // Deepest first, so that a new folder is empty when its turn comes.
                    let new: Vec<&PathBuf> = now.difference(before).collect();
                    for p in new.into_iter().rev() {
                        if p.is_dir() {
                            let _ = std::fs::remove_dir_all(p);
                        } else {
                            let _ = std::fs::remove_file(p);
                        }
                    }
                }
            }
        }
    }
}

/// Every file and folder under `dir` (not following links), into `out`.
fn walk(dir: &Path, out: &mut std::collections::BTreeSet<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
        out.insert(p.clone());
        if is_dir {
            walk(&p, out);
        }
    }
}

/// How to audit: the controller, its world, the best-response budget and seed.
#[derive(Debug, Clone)]
pub struct AuditSpec {
    /// The controller as named on the command line (for the card).
    pub label: String,
    /// What to audit.
    pub controller: Controller,
    /// The world directory (a run's, or one [`prepare_world`] gave a manifest).
    pub world: PathBuf,
    /// Best responses: steps each (0: none) and how many.
    pub budget: ExploitBudget,
    /// Seed of the best responses (the world's run seed by default).
    pub seed: u64,
}

/// Refuse a policy that cannot play the game of `farm` (world `world`): its observation or
/// action size is not the game's. A usage error naming both sizes.
pub fn check_fits(label: &str, policy: &crate::Frozen, farm: &RunFarm, world: &Path) -> Result<()> {
    let want = farm.env.observation_len(farm.layout.len());
    let (obs, act) = (
        policy.0.observation_space().low.len(),
        policy.0.action_space().low.len(),
    );
    if obs != want || act != farm.layout.len() {
        crate::usage!(
            "CONTROLLER {label}: the policy reads {obs} observation entries and writes {act} actions; the game of {} has {want} and {} (its observation settings and farm must be the policy's)",
            world.display(),
            farm.layout.len()
        );
    }
    Ok(())
}

/// [`check_fits`] for any controller: a policy file by its sizes, an external controller by
/// one call on a zero observation of the game's size (its failure, e.g. a wrong shape, named).
pub fn check_controller(label: &str, c: &Controller, farm: &RunFarm, world: &Path) -> Result<()> {
    match c {
        Controller::External(x) => {
            let obs = vec![0.0f32; farm.env.observation_len(farm.layout.len())];
            let mut action = vec![0.0f32; farm.layout.len()];
            x.act.act_batch(1, &obs, &mut action);
            match (x.errors)() {
                Some(e) => crate::usage!("controller {}: {e}", x.name),
                None => Ok(()),
            }
        }
        Controller::File(stem) => match load(stem) {
            Ok(f) => check_fits(label, &f, farm, world),
            Err(e) => crate::usage!("CONTROLLER {label}: not a windarena policy ({e:#})"),
        },
        Controller::Sb3(zip) => check_fits(label, &import_sb3(label, zip)?, farm, world),
        _ => Ok(()),
    }
}

/// The Stable-Baselines3 model `zip` as a windarena policy; what cannot be imported is a usage
/// error naming it.
fn import_sb3(label: &str, zip: &Path) -> Result<crate::Frozen> {
    match rl::sb3::import_ppo(zip) {
        Ok(p) => Ok(crate::Frozen(p)),
        Err(e) => crate::usage!("CONTROLLER {label}: {e}"),
    }
}

/// The controller as an evaluation agent and a best-response target in the world.
fn resolve(spec: &AuditSpec, farm: &RunFarm) -> Result<(Agent, Target)> {
    let world = &spec.world;
    Ok(match &spec.controller {
        Controller::RunProtagonist { dir, n } => (
            Agent::Net(Box::new(load(&model_stem(dir, ModelId::P(*n)))?)),
            Target::Net(*n),
        ),
        Controller::RunGuarded { dir } => {
            let g = crate::guard::read(dir)?.context("no guard choice")?;
            (g.agent(dir)?, g.target())
        }
        Controller::PyWake => (Agent::PyWake, Target::PyWake),
        Controller::Greedy => (Agent::Greedy, Target::Greedy),
        Controller::Blind => {
            let plan = blind_plan(world, farm)?.targets;
            (Agent::Blind(plan.clone()), Target::Blind(plan))
        }
        Controller::File(stem) => {
            let f = load(stem)?;
            check_fits(&spec.label, &f, farm, world)?;
            (Agent::Net(Box::new(f)), Target::File(stem.clone()))
        }
        Controller::External(x) => (Agent::External(x.clone()), Target::External(x.clone())),
        Controller::Sb3(zip) => anyhow::bail!(
            "{}: a Stable-Baselines3 model is audited through audit_request, which imports it",
            zip.display()
        ),
    })
}

/// Cell (`r`, `c`) of `g` as a card line: the column's name, the mean and SE over the cases.
fn line(g: &crate::gauntlet::Gauntlet, r: usize, c: usize) -> Line {
    Line {
        name: g.cols[c].clone(),
        mean: g.mean(r, c),
        se: g.se(r, c),
    }
}

/// The 10th percentile (type 7, numpy's default) of `x`.
fn p10(x: &[f64]) -> f64 {
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    crate::stats::sorted_quantile(&s, 0.1)
}

/// Audit `spec`: play the controller against the game's opponents and attacks, train its best
/// responses (reusing stored ones of the same budget and seed), and fill the card.
pub fn audit(spec: &AuditSpec) -> Result<Card> {
    let world = &spec.world;
    let farm = run_farm(world)?;
    let (agent, target) = resolve(spec, &farm)?;
    let name = target.name();
    let plan = blind_plan(world, &farm)?;
    // The zoo: a run world's most formidable adversary, as `compare` of that run plays it.
    let mut opponents = fixed_opponents();
    let has_models = model_stem(world, ModelId::P(0))
        .with_extension("json")
        .is_file();
    if has_models {
        let run = crate::compare::row_name(world);
        let g = run_gauntlet(world)?;
        let s = select(&run, world, &g)?;
        let stem = model_stem(world, ModelId::A(s.formidable_adversary));
        opponents.push((
            format!("{run} A{}", s.formidable_adversary),
            Opponent::Adversary(Box::new(load(&stem)?)),
        ));
    }
    let agents = vec![
        (name.clone(), agent),
        ("PyWake".to_string(), Agent::PyWake),
        (BLIND.to_string(), Agent::Blind(plan.targets.clone())),
    ];
    // Progress: the episodes of each phase, and once the first has run, an estimate of the
    // rest from its pace (best responses then show their own bars).
    let scripted = scripted_attacks(&farm)?;
    let n_cases = crate::gauntlet::evaluation_cases(&farm).len();
    let episodes = [
        agents.len() * opponents.len() * n_cases,
        agents.len() * scripted.len() * n_cases,
        agents.len() * PROCEDURAL_DRAWS as usize * n_cases,
    ];
    crate::progress::log(format!(
        "audit of {}: {} episodes against clean sensors, the noise and the zoo, {} against the scripted attacks, {} of {PROCEDURAL_DRAWS} noise draws, over {}",
        spec.label,
        episodes[0],
        episodes[1],
        episodes[2],
        crate::gauntlet::cases_label(&farm)
    ));
    let t0 = std::time::Instant::now();
    let matrix = evaluate(&farm, &agents, &opponents)?;
    let per_episode = t0.elapsed().as_secs_f64() / episodes[0] as f64;
    crate::progress::log(format!(
        "audit of {}: {} episodes in {:.1} s; the next {} take about {:.0} s",
        spec.label,
        episodes[0],
        t0.elapsed().as_secs_f64(),
        episodes[1] + episodes[2],
        per_episode * (episodes[1] + episodes[2]) as f64
    ));
    let attacks = evaluate(&farm, &agents, &scripted)?;
    let white_box = evaluate(&farm, &agents[..1], &white_box_attacks())?;
    let procedural = procedural_draws(&farm, &agents, PROCEDURAL_DRAWS)?;
    let brs: BestResponses = if spec.budget.steps > 0 && spec.budget.replicates > 0 {
        best_responses_to(
            world,
            &target,
            spec.budget.steps,
            spec.seed,
            spec.budget.replicates,
        )?
    } else {
        load_best_responses(world, &target)
    };
    let clean = line(&matrix, 0, 0);
    let scripted: Vec<Line> = (0..attacks.cols.len())
        .map(|c| line(&attacks, 0, c))
        .collect();
    let white_box: Vec<Line> = (0..white_box.cols.len())
        .map(|c| line(&white_box, 0, c))
        .filter(|l| !l.mean.is_nan())
        .collect();
    let zoo: Vec<Line> = (2..matrix.cols.len())
        .map(|c| line(&matrix, 0, c))
        .collect();
    let best_responses: Vec<Line> = brs
        .0
        .iter()
        .map(|b| Line {
            name: format!("best response {}", b.replicate),
            mean: b.mean_gain,
            se: b.se_gain,
        })
        .collect();
    let procedural_expected = mean_about_first(&procedural[0]);
    // The worst case found, as `Comparison::worst_case_found` takes it.
    let found = lowest(
        [
            (clean.mean, clean.name.clone()),
            (procedural_expected, format!("{PROCEDURAL} (expected)")),
        ]
        .into_iter()
        .chain(
            scripted
                .iter()
                .chain(&white_box)
                .chain(&zoo)
                .chain(&best_responses)
                .map(|l| (l.mean, l.name.clone())),
        ),
    );
    let references: Vec<Reference> = (1..agents.len())
        .map(|r| Reference {
            name: agents[r].0.clone(),
            clean: matrix.mean(r, 0),
            worst_case: (0..attacks.cols.len()).map(|c| attacks.mean(r, c)).fold(
                matrix.mean(r, 0).min(mean_about_first(&procedural[r])),
                f64::min,
            ),
        })
        .collect();
    let floor = matrix.mean(2, 0);
    let oracle = if farm.turning() {
        Some(tracking_oracle(world, &farm)?.mean_gain)
    } else {
        None
    };
    let ceiling = ceiling_of(
        (0..agents.len()).map(|r| (matrix.mean(r, 0), agents[r].0.as_str())),
        Some(inflow_plans(world, &farm)?.mean_gain),
        oracle,
    );
    Ok(Card {
        schema: CARD_SCHEMA,
        controller: spec.label.clone(),
        name,
        world: world.display().to_string(),
        cases: crate::gauntlet::cases_label(&farm),
        errors_start: threat_name(farm.env.errors.start),
        clean,
        procedural_p10: p10(&procedural[0]),
        procedural_draws: procedural[0].clone(),
        procedural_expected,
        scripted,
        white_box,
        zoo,
        best_response_steps: brs.0.first().map_or(0, |b| b.steps),
        best_responses,
        worst_case_found: found.0,
        worst_case_by: found.1,
        floor,
        position: (found.0 - floor) / (ceiling.0 - floor),
        ceiling: ceiling.0,
        ceiling_by: ceiling.1.to_string(),
        references,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What an audit wrote goes again: a root made since goes whole; in one that was there,
    /// new files and folders go, what was there stays (also when rewritten).
    #[test]
    fn undo_removes_what_was_written_since_the_record() {
        let base = std::env::temp_dir().join(format!("windarena-undo-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        let (run, out) = (base.join("run"), base.join("run/audit/x"));
        std::fs::create_dir_all(run.join("exploit")).unwrap();
        std::fs::write(run.join("manifest.json"), "m").unwrap();
        std::fs::write(run.join("exploit/P0.json"), "p").unwrap();
        let undo = Undo::record([out.as_path(), run.as_path()].into_iter());
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("manifest.json"), "o").unwrap();
        std::fs::write(run.join("exploit/external-f.json"), "e").unwrap();
        std::fs::create_dir_all(run.join("new/deeper")).unwrap();
        std::fs::write(run.join("new/deeper/f"), "n").unwrap();
        std::fs::write(run.join("exploit.csv"), "t").unwrap();
        std::fs::write(run.join("manifest.json"), "m").unwrap();
        undo.undo();
        let mut left = std::collections::BTreeSet::new();
        walk(&base, &mut left);
        let left: Vec<String> = left
            .iter()
            .map(|p| p.strip_prefix(&base).unwrap().display().to_string())
            .collect();
        assert_eq!(
            left,
            [
                "run",
                "run/exploit",
                "run/exploit/P0.json",
                "run/manifest.json"
            ]
        );
        std::fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn controllers_are_read_from_their_names_and_bad_ones_refused() {
        assert_eq!(Controller::parse("PyWake").unwrap(), Controller::PyWake);
        assert_eq!(
            Controller::parse("sensor-blind").unwrap(),
            Controller::Blind
        );
        assert_eq!(Controller::parse("greedy").unwrap(), Controller::Greedy);
        for (bad, says) in [
            ("/nonexistent/run:P3", "not a run directory"),
            ("model.zip", "no such file"),
            ("/nonexistent/policy.json", "must both exist"),
        ] {
            let e = Controller::parse(bad).unwrap_err().to_string();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn the_tenth_percentile_interpolates_as_numpy() {
        // numpy.percentile([1..=20], 10) = 2.9
        let x: Vec<f64> = (1..=20).rev().map(f64::from).collect();
        assert!((p10(&x) - 2.9).abs() < 1e-12);
    }
}
