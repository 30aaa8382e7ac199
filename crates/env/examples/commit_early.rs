//! What a controller that reads its sensors can guarantee, probed with two hand-made
//! controllers on the paper's farm (docs/results.md#what-the-game-allows):
//!
//! - the sensor-blind plan (+22°, 0°), which reads nothing;
//! - *commit early*: it reads the upstream turbine's sensed wind direction once, at step 0,
//!   picks the wake-steering side from it (−22° if the wind comes from left of the training
//!   axis 270°, +22° otherwise), then holds that plan and never reads a sensor again.
//!
//! - *commit on the oldest reading*: the same side decision taken on the oldest wind direction
//!   in step 0's observation (the first warm-up reading, 10 readings back), then held.
//!
//! Each is played at the five standard inflows, clean and against every scripted attack, under
//! the three threat models (`errors.start = "zero"`, the paper's; `"adversary"`, the persistent
//! attacker; `"entrenched"`, whose errors can be at their bounds through the whole history). Run with `cargo run --release -p windarena-env --example commit_early`.

use env::{
    observation_index, run_expert, AttackKind, Clean, EnvConfig, ErrorModel, ErrorStart, Expert,
    FarmEnv, FixedPlan, InflowConfig, ScriptedAttack, Signal, StepInfo, STANDARD_INFLOWS,
};
use physics::{Layout, Turbine};

/// Reads the sensed wind direction at step 0, then holds the plan on that side.
struct CommitEarly {
    axis: f64,
    plan: Option<FixedPlan>,
}

impl Expert for CommitEarly {
    fn name(&self) -> &str {
        "commit-early"
    }
    fn act(&mut self, info: &StepInfo, action: &mut [f32]) {
        if info.step == 0 || self.plan.is_none() {
            let wd = info.sensed[0][Signal::Wd as usize];
            let side = if wd < self.axis { -22.0 } else { 22.0 };
            self.plan = Some(FixedPlan::new(vec![side, 0.0], 2.0));
        }
        self.plan.as_mut().expect("chosen").act(info, action);
    }
}

/// Makes a fresh controller for each episode from step 0's observation and the game's config.
type MakeExpertFn = dyn Fn(&[f32], &EnvConfig) -> Box<dyn Expert>;
/// A boxed [`MakeExpertFn`].
type MakeExpert = Box<MakeExpertFn>;

/// A boxed expert as an expert.
struct Boxed(Box<dyn Expert>);

impl Expert for Boxed {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn act(&mut self, info: &StepInfo, action: &mut [f32]) {
        self.0.act(info, action)
    }
}

/// Mean G over the standard inflows of `make_expert` against `model` under `start`.
fn mean_gain(
    start: ErrorStart,
    model: &dyn Fn(&env::ErrorConfig) -> Box<dyn ErrorModel>,
    make_expert: &MakeExpertFn,
) -> f64 {
    let (turbine, layout) = (Turbine::v80(), Layout::paper(80.0));
    let mut total = 0.0;
    for (k, &(ws, wd)) in STANDARD_INFLOWS.iter().enumerate() {
        let mut config = EnvConfig {
            inflow: InflowConfig::fixed(ws, wd),
            ..EnvConfig::default()
        };
        config.errors.start = start;
        let mut env = FarmEnv::new(
            turbine.clone(),
            layout.clone(),
            config.clone(),
            model(&config.errors),
        )
        .expect("a valid env");
        // The reset is replayed by `run_expert` with the same seed: the same episode.
        let (obs, _) = env.reset(Some(k as u64)).expect("a reset");
        let mut expert = Boxed(make_expert(&obs, &config));
        let trace = run_expert(&mut env, Some(k as u64), &mut expert).expect("an episode");
        total += trace.power_gain();
    }
    total / STANDARD_INFLOWS.len() as f64
}

fn main() {
    let (turbine, layout) = (Turbine::v80(), Layout::paper(80.0));
    let errors = EnvConfig::default().errors;
    let attacks = AttackKind::all(&errors, 270.0).expect("the paper's bounds");
    let experts: [(&str, MakeExpert); 3] = [
        (
            "sensor-blind",
            Box::new(|_, _| Box::new(FixedPlan::new(vec![22.0, 0.0], 2.0))),
        ),
        (
            "commit-early",
            Box::new(|_, _| {
                Box::new(CommitEarly {
                    axis: 270.0,
                    plan: None,
                })
            }),
        ),
        (
            "commit on the oldest reading",
            Box::new(|obs, config| {
                let h = config.history;
                let wd = config
                    .scale
                    .unscale(Signal::Wd, obs[observation_index(h, 0, Signal::Wd, h)]);
                let side = if wd < 270.0 { -22.0 } else { 22.0 };
                Box::new(FixedPlan::new(vec![side, 0.0], 2.0))
            }),
        ),
    ];
    println!("| controller | threat model | clean | worst scripted attack (which) |");
    println!("|---|---|---|---|");
    for (name, make) in &experts {
        for start in [
            ErrorStart::Zero,
            ErrorStart::Adversary,
            ErrorStart::Entrenched,
        ] {
            let clean = mean_gain(start, &|_| Box::new(Clean::new()), make.as_ref());
            let mut worst = (f64::INFINITY, String::new());
            for kind in &attacks {
                let g = mean_gain(
                    start,
                    &|errors| {
                        Box::new(
                            ScriptedAttack::new(*kind, errors, &turbine, &layout)
                                .expect("a valid attack"),
                        )
                    },
                    make.as_ref(),
                );
                if g < worst.0 {
                    worst = (g, kind.name());
                }
            }
            println!(
                "| {name} | {start:?} | {:+.1} % | {:+.1} % ({}) |",
                100.0 * clean,
                100.0 * worst.0,
                worst.1
            );
        }
    }
}
