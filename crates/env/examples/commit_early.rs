//! What a controller that reads its sensors can guarantee, probed with hand-made controllers on
//! the paper's farm (docs/results.md#what-the-game-allows). Each takes one decision, the
//! wake-steering side of the upstream turbine, from step 0's observation, then holds that plan
//! and never reads a sensor again:
//!
//! - the sensor-blind plan (+Y°, 0°), which reads nothing;
//! - *commit early*: the side from the upstream turbine's current wind-direction reading (−Y° if
//!   the wind comes from left of the training axis 270°, +Y° otherwise);
//! - *commit on the oldest reading*: the same from the oldest reading in step 0's observation
//!   (the first warm-up reading, 10 readings back);
//! - the same two from the mean over both turbines' readings, and from the mean over every
//!   wind-direction reading in step 0's observation (both turbines, all 11 ages);
//! - the Bayes decision on those readings under the procedural model (a uniform bias per
//!   turbine, white noise) and a uniform prior over the training directions.
//!
//! Each is played at the five standard inflows, clean, against the procedural noise (its
//! expected gain: the mean over 20 draws, draw j at inflow k with noise seed k + 5 j, as the
//! worst case found takes it) and against every scripted attack, under the three threat models
//! (`errors.start = "zero"`, the paper's; `"adversary"`, the persistent attacker;
//! `"entrenched"`, whose errors can be at their bounds through the whole history).
//!
//! `cargo run --release -p windarena-env --example commit_early` (laminar, Y = 22°);
//! `… -- --mann Y` in a Mann box at TI 0.07 (every episode at inflow k in the realisation of
//! seed k, as the evaluation plays it) with side Y°.

use env::{
    observation_index, run_expert, AttackKind, Clean, EnvConfig, ErrorModel, ErrorStart, FarmEnv,
    FixedPlan, InflowConfig, Procedural, ScriptedAttack, Signal, STANDARD_INFLOWS,
};
use physics::{Layout, Turbine};
use rayon::prelude::*;
use turbulence::{TurbulenceConfig, TurbulenceKind};

/// Procedural noise draws per inflow for the expected gain.
const DRAWS: u64 = 20;

/// Which wind-direction readings of step 0's observation decide the side.
#[derive(Clone, Copy)]
enum Readings {
    /// None: the sensor-blind plan.
    None,
    /// The current reading (age 0) of the given turbines.
    Current(&'static [usize]),
    /// The oldest reading (age `history`) of the given turbines.
    Oldest(&'static [usize]),
    /// Every age of every turbine.
    All,
    /// The Bayes decision on every reading under the procedural model: each turbine's mean over
    /// its ages is the wind direction plus a bias uniform within ±b plus white noise of σ/√11;
    /// the side whose half of a uniform prior over the training directions is more probable.
    Bayes,
}

/// A side decision: which readings decide it, and the upstream yaw of either side (deg).
#[derive(Clone, Copy)]
struct Rule {
    readings: Readings,
    side_deg: f64,
}

impl Rule {
    fn side(&self, obs: &[f32], config: &EnvConfig, n: usize) -> f64 {
        let h = config.history;
        let wd_at = |t, age| {
            config
                .scale
                .unscale(Signal::Wd, obs[observation_index(h, t, Signal::Wd, age)])
        };
        let mean = |cells: Vec<(usize, usize)>| {
            cells.iter().map(|&(t, a)| wd_at(t, a)).sum::<f64>() / cells.len() as f64
        };
        let wd = match self.readings {
            Readings::None => return self.side_deg,
            Readings::Current(ts) => mean(ts.iter().map(|&t| (t, 0)).collect()),
            Readings::Oldest(ts) => mean(ts.iter().map(|&t| (t, h)).collect()),
            Readings::All => mean((0..n).flat_map(|t| (0..=h).map(move |a| (t, a))).collect()),
            Readings::Bayes => {
                let per_turbine: Vec<f64> = (0..n)
                    .map(|t| mean((0..=h).map(|a| (t, a)).collect()))
                    .collect();
                270.0 + bayes_side(&per_turbine, config)
            }
        };
        if wd < 270.0 {
            -self.side_deg
        } else {
            self.side_deg
        }
    }
}

/// Posterior P(wd > 270°) − P(wd < 270°) given each turbine's mean wind-direction reading over
/// the ages of step 0's observation, under the procedural model of `config.errors` and a
/// uniform prior over the training directions (the default inflow distribution's; the episode's
/// own `config.inflow` is the fixed evaluation inflow, which a controller may not know).
fn bayes_side(means: &[f64], config: &EnvConfig) -> f64 {
    let (b, s) = (
        config.errors.wd.bias,
        config.errors.wd.sigma / ((config.history + 1) as f64).sqrt(),
    );
    let phi = |x: f64| 0.5 * (1.0 + statrs::function::erf::erf(x / std::f64::consts::SQRT_2));
    let [lo, hi] = InflowConfig::default().wd;
    (0..=600)
        .map(|i| {
            let wd = lo + (hi - lo) * i as f64 / 600.0;
            let likelihood: f64 = means
                .iter()
                .map(|m| phi((m - wd + b) / s) - phi((m - wd - b) / s))
                .product();
            // The prior's point on the axis counts for neither side.
            let side = if wd == 270.0 {
                0.0
            } else {
                (wd - 270.0).signum()
            };
            likelihood * side
        })
        .sum()
}

/// What corrupts the sensors in one cell.
#[derive(Clone, Copy)]
enum Opponent {
    Clean,
    Procedural,
    Scripted(AttackKind),
}

/// G of the controller at standard inflow `k` with reset seed `seed`.
fn episode_gain(base: &EnvConfig, k: usize, seed: u64, opponent: Opponent, rule: Rule) -> f64 {
    let (turbine, layout) = (Turbine::v80(), Layout::paper(80.0));
    let (ws, wd) = STANDARD_INFLOWS[k];
    let config = EnvConfig {
        inflow: InflowConfig::fixed(ws, wd),
        inflow_seed: Some(k as u64),
        ..base.clone()
    };
    let model: Box<dyn ErrorModel> = match opponent {
        Opponent::Clean => Box::new(Clean::new()),
        Opponent::Procedural => Box::new(Procedural::new(&config.errors).expect("valid")),
        Opponent::Scripted(kind) => Box::new(
            ScriptedAttack::new(kind, &config.errors, &turbine, &layout).expect("a valid attack"),
        ),
    };
    let mut env = FarmEnv::new(turbine, layout.clone(), config.clone(), model).expect("an env");
    // `run_expert` replays this reset with the same seed: the same episode.
    let (obs, _) = env.reset(Some(seed)).expect("a reset");
    // The plan is decided on step 0's observation and then held: nothing is read again.
    let side = rule.side(&obs, &config, layout.len());
    let mut plan = FixedPlan::new(vec![side, 0.0], 2.0);
    run_expert(&mut env, Some(seed), &mut plan)
        .expect("an episode")
        .power_gain()
}

/// G per draw j against `opponent`: the mean over the five inflows, reset seed k + 5 j at
/// inflow k (draw 0 is the evaluation's own seed k).
fn draw_gains(base: &EnvConfig, opponent: Opponent, rule: Rule, draws: u64) -> Vec<f64> {
    let g: Vec<f64> = (0..draws * 5)
        .into_par_iter()
        .map(|i| {
            let (j, k) = (i / 5, (i % 5) as usize);
            episode_gain(base, k, k as u64 + 5 * j, opponent, rule)
        })
        .collect();
    g.chunks(5).map(|c| c.iter().sum::<f64>() / 5.0).collect()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut base = EnvConfig::default();
    let mut side = 22.0;
    let mut draws = DRAWS;
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        let mut value = |what: &str| -> f64 {
            it.next()
                .and_then(|v| v.parse().ok())
                .unwrap_or_else(|| panic!("{flag} takes {what}"))
        };
        match flag.as_str() {
            "--mann" => {
                base.twin.dwm.turbulence = TurbulenceConfig {
                    kind: TurbulenceKind::Mann,
                    ti: 0.07,
                    ..TurbulenceConfig::default()
                };
                side = value("the side in degrees");
            }
            "--draws" => draws = value("a number of draws") as u64,
            _ => panic!("usage: commit_early [--mann SIDE_DEG] [--draws N]"),
        }
    }
    let attacks = AttackKind::all(&base.errors, 270.0).expect("the paper's bounds");
    let controllers: [(&str, Readings); 7] = [
        ("sensor-blind", Readings::None),
        ("commit early", Readings::Current(&[0])),
        ("commit on the oldest reading", Readings::Oldest(&[0])),
        ("commit early, both turbines", Readings::Current(&[0, 1])),
        (
            "commit on the oldest readings, both turbines",
            Readings::Oldest(&[0, 1]),
        ),
        ("commit on every reading of step 0", Readings::All),
        ("the Bayes decision on every reading", Readings::Bayes),
    ];
    println!(
        "| controller | clean | procedural (mean of {draws} draws ± SE) | worst scripted attack: \
         errors start at zero | persistent | entrenched |"
    );
    println!("|---|---|---|---|---|---|");
    for (name, readings) in controllers {
        let rule = Rule {
            readings,
            side_deg: side,
        };
        let clean = draw_gains(&base, Opponent::Clean, rule, 1)[0];
        // The procedural model ignores the threat model: its biases are there from the reset.
        let per_draw = draw_gains(&base, Opponent::Procedural, rule, draws);
        let mean = per_draw.iter().sum::<f64>() / draws as f64;
        let var = per_draw.iter().map(|g| (g - mean).powi(2)).sum::<f64>() / (draws - 1) as f64;
        let se = (var / draws as f64).sqrt();
        let mut cells = Vec::new();
        for start in [
            ErrorStart::Zero,
            ErrorStart::Adversary,
            ErrorStart::Entrenched,
        ] {
            let mut config = base.clone();
            config.errors.start = start;
            let mut worst = (f64::INFINITY, String::new());
            for kind in &attacks {
                let g = draw_gains(&config, Opponent::Scripted(*kind), rule, 1)[0];
                if g < worst.0 {
                    worst = (g, kind.name());
                }
            }
            cells.push(format!("{:+.1} % ({})", 100.0 * worst.0, worst.1));
        }
        println!(
            "| {name} | {:+.1} % | {:+.1} ± {:.1} % | {} |",
            100.0 * clean,
            100.0 * mean,
            100.0 * se,
            cells.join(" | ")
        );
    }
}
