//! The observation radii (SA-PPO's box) are what the threat model's sensor errors can do to
//! the protagonist's observation: errors placed at their extremes move each component the
//! current reading writes by exactly its radius, and nothing by more.

use env::{
    observation_radii, Adversarial, EnvConfig, ErrorConfig, ErrorModel, ErrorStart, FarmEnv,
    InflowConfig, ObservationPreview, Reading, N_SIGNALS,
};
use physics::{Layout, Turbine};
use std::sync::{Arc, Mutex};

/// At each previewed step: the largest |change| per component over two extreme error patterns
/// (every error at +b with wd at −b, so the yaw sensor reads b_γ + b_θ off, and its negative),
/// against the true readings; the errors do not move.
struct Extremes {
    errors: Adversarial,
    moves: Arc<Mutex<Vec<Vec<f32>>>>,
}

impl ErrorModel for Extremes {
    fn name(&self) -> &str {
        "extremes"
    }
    fn reset(&mut self, n: usize, rng: &mut env::EnvRng) {
        self.errors.reset(n, rng);
    }
    fn observe_previewed(&mut self, _clean: &[f32], preview: &ObservationPreview<'_>) {
        let n = preview.truth().len();
        let (mut at_truth, mut obs) = (vec![0.0; preview.len()], vec![0.0; preview.len()]);
        preview.observation(preview.truth(), &mut at_truth);
        let mut largest = vec![0.0f32; preview.len()];
        for sign in [1.0f32, -1.0] {
            let delta: Vec<f32> = (0..n).flat_map(|_| [sign, -sign, sign, sign]).collect();
            let mut sensed: Vec<Reading> = vec![[0.0; N_SIGNALS]; n];
            self.errors
                .sensed_after(&delta, preview.truth(), &mut sensed);
            preview.observation(&sensed, &mut obs);
            for ((l, o), t) in largest.iter_mut().zip(&obs).zip(&at_truth) {
                *l = l.max((o - t).abs());
            }
        }
        self.moves.lock().unwrap().push(largest);
    }
    fn corrupt(&mut self, truth: &[Reading], sensed: &mut [Reading], rng: &mut env::EnvRng) {
        self.errors.corrupt(truth, sensed, rng)
    }
    fn errors(&self) -> &[Reading] {
        self.errors.errors()
    }
}

#[test]
fn extreme_errors_move_each_component_by_its_radius() {
    for (name, anchor, ewma, own_yaw) in [
        ("paper", false, false, false),
        ("anchor, estimate, own yaw", true, true, true),
    ] {
        let cfg = EnvConfig {
            inflow: InflowConfig::fixed(6.5, 270.0),
            episode_steps: 3,
            anchor,
            wd_ewma_s: ewma.then_some(60.0),
            proprioception: own_yaw,
            // The entrenched attacker's first move may place its errors anywhere within ±b.
            errors: ErrorConfig {
                start: ErrorStart::Entrenched,
                ..ErrorConfig::default()
            },
            ..EnvConfig::default()
        };
        let radii = observation_radii(&cfg, 2).unwrap();
        let layout = cfg.observation_layout(2);
        assert_eq!(radii.len(), layout.total_len(), "{name}");
        let moves = Arc::new(Mutex::new(vec![]));
        let model = Extremes {
            errors: Adversarial::new(&cfg.errors).unwrap(),
            moves: moves.clone(),
        };
        let mut env =
            FarmEnv::new(Turbine::v80(), Layout::paper(80.0), cfg.clone(), model).unwrap();
        env.reset(Some(1)).unwrap();
        let first = moves.lock().unwrap()[0].clone();
        // What this reading writes: the newest history slot, the anchor, the estimate.
        let written: Vec<usize> = (0..2)
            .flat_map(|i| {
                env::Signal::ALL.into_iter().flat_map(move |s| {
                    [
                        Some(layout.history_index(i, s, 0)),
                        layout.anchor_index(i, s),
                    ]
                })
            })
            .chain((0..2).map(|i| layout.wd_estimate_index(i)))
            .flatten()
            .collect();
        for (k, (&m, &r)) in first.iter().zip(&radii).enumerate() {
            assert!(
                m <= r * (1.0 + 1e-5) + 1e-7,
                "{name}: component {k} moved {m} > {r}"
            );
            if written.contains(&k) {
                assert!(
                    (m - r).abs() <= 1e-5 * r,
                    "{name}: component {k} moved {m}, radius {r}"
                );
                assert!(r > 0.0, "{name}: component {k}");
            } else {
                assert_eq!(m, 0.0, "{name}: component {k} not written by this reading");
            }
        }
        // Own yaw: no sensor, no radius.
        for i in 0..2 {
            if let Some(k) = layout.own_yaw_index(i) {
                assert_eq!(radii[k], 0.0);
            }
        }
        // And with the adversary confined to wind speed, only wind-speed entries have a radius.
        let ws_only = EnvConfig {
            errors: ErrorConfig {
                adversary_signals: vec!["ws".into()],
                ..cfg.errors.clone()
            },
            ..cfg.clone()
        };
        let r = observation_radii(&ws_only, 2).unwrap();
        for i in 0..2 {
            for s in env::Signal::ALL {
                let k = layout.history_index(i, s, 1);
                assert_eq!(r[k] > 0.0, s == env::Signal::Ws, "{name}: {s:?}");
            }
        }
    }
}
