//! White-box attacks: the preview they weigh is the observation the protagonist then sees, bit
//! for bit; their errors stay within ±b and the rate limit at every step under each threat
//! model; they drive what the protagonist reads at the full rate in the direction their
//! objective asks; against a protagonist that reads no sensor they change nothing.

use env::{
    observation_index, run_policy, Adversarial, Clean, Differentiable, EnvConfig, ErrorConfig,
    ErrorModel, ErrorStart, FarmEnv, InflowConfig, ObservationPreview, Policy, Reading, Signal,
    WhiteBoxAttack, WhiteBoxKind, N_SIGNALS,
};
use physics::{Layout, Turbine};
use std::sync::{Arc, Mutex};

/// μ = W·obs + c (clipped for the action), V = v·obs: a policy whose gradients are exact.
#[derive(Clone)]
struct Linear {
    w: Vec<Vec<f32>>,
    c: Vec<f32>,
    v: Vec<f32>,
}

impl Linear {
    /// Weights on the observation entries `reads` only, from a fixed formula.
    fn reading(len: usize, reads: &[usize]) -> Self {
        let weight = |k: usize, i: usize| ((k * 31 + i * 17) % 13) as f32 / 13.0 - 0.5;
        let w = (0..2)
            .map(|k| {
                (0..len)
                    .map(|i| {
                        if reads.contains(&i) {
                            weight(k, i)
                        } else {
                            0.0
                        }
                    })
                    .collect()
            })
            .collect();
        let v = (0..len)
            .map(|i| {
                if reads.contains(&i) {
                    weight(7, i)
                } else {
                    0.0
                }
            })
            .collect();
        Self {
            w,
            c: vec![0.0; 2],
            v,
        }
    }
}

impl Policy for Linear {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        self.mean_action(obs, action);
        action.iter_mut().for_each(|a| *a = a.clamp(-1.0, 1.0));
    }
}

impl Differentiable for Linear {
    fn mean_action(&mut self, obs: &[f32], mean: &mut [f32]) {
        for ((m, w), c) in mean.iter_mut().zip(&self.w).zip(&self.c) {
            *m = c + w.iter().zip(obs).map(|(w, x)| w * x).sum::<f32>();
        }
    }
    fn mean_input_gradient(&mut self, _obs: &[f32], d_mean: &[f32], d_obs: &mut [f32]) {
        for (i, d) in d_obs.iter_mut().enumerate() {
            *d = self.w.iter().zip(d_mean).map(|(w, g)| w[i] * g).sum();
        }
    }
    fn value(&mut self, obs: &[f32]) -> f32 {
        self.v.iter().zip(obs).map(|(v, x)| v * x).sum()
    }
    fn value_input_gradient(&mut self, _obs: &[f32], d_obs: &mut [f32]) {
        d_obs.copy_from_slice(&self.v);
    }
}

fn config(start: ErrorStart) -> EnvConfig {
    EnvConfig {
        inflow: InflowConfig::fixed(6.5, 270.0),
        episode_steps: 15,
        errors: ErrorConfig {
            start,
            ..ErrorConfig::default()
        },
        ..EnvConfig::default()
    }
}

fn farm() -> (Turbine, Layout) {
    (Turbine::v80(), Layout::paper(80.0))
}

const STARTS: [ErrorStart; 3] = [
    ErrorStart::Zero,
    ErrorStart::Adversary,
    ErrorStart::Entrenched,
];

/// An adversary of fixed moves that records the preview of each move before it plays it.
struct Probe {
    errors: Adversarial,
    k: usize,
    delta: Vec<f32>,
    seen: Arc<Mutex<Vec<f32>>>,
}

impl ErrorModel for Probe {
    fn name(&self) -> &str {
        "probe"
    }
    fn reset(&mut self, n: usize, rng: &mut env::EnvRng) {
        self.errors.reset(n, rng);
        self.delta = vec![0.0; Adversarial::action_len(n)];
    }
    fn observe_previewed(&mut self, _clean: &[f32], preview: &ObservationPreview<'_>) {
        self.k += 1;
        for (j, d) in self.delta.iter_mut().enumerate() {
            *d = (((self.k * 7 + j * 5) % 11) as f32 / 5.0 - 1.0).clamp(-1.0, 1.0);
        }
        let mut sensed = vec![[0.0; N_SIGNALS]; preview.truth().len()];
        self.errors
            .sensed_after(&self.delta, preview.truth(), &mut sensed);
        let mut obs = vec![0.0; preview.len()];
        preview.observation(&sensed, &mut obs);
        *self.seen.lock().unwrap() = obs;
        self.errors.apply_action(&self.delta);
    }
    fn corrupt(&mut self, truth: &[Reading], sensed: &mut [Reading], rng: &mut env::EnvRng) {
        self.errors.corrupt(truth, sensed, rng)
    }
    fn errors(&self) -> &[Reading] {
        self.errors.errors()
    }
}

/// An observation option set on a configuration.
type Variant = fn(&mut EnvConfig);

#[test]
fn the_preview_is_the_observation_the_protagonist_then_sees() {
    let variants: [(&str, Variant); 6] = [
        ("paper", |_| {}),
        ("anchor", |c| c.anchor = true),
        ("wd_ewma", |c| c.wd_ewma_s = Some(60.0)),
        ("sense_once", |c| c.sense_once = true),
        ("sense_first", |c| c.sense_first = true),
        ("proprioception", |c| c.proprioception = true),
    ];
    for (name, set) in variants {
        for start in STARTS {
            let mut cfg = config(start);
            set(&mut cfg);
            let seen = Arc::new(Mutex::new(vec![]));
            let probe = Probe {
                errors: Adversarial::new(&cfg.errors).unwrap(),
                k: 0,
                delta: vec![],
                seen: seen.clone(),
            };
            let (t, l) = farm();
            let mut env = FarmEnv::new(t, l, cfg, probe).unwrap();
            let (obs, _) = env.reset(Some(3)).unwrap();
            assert_eq!(obs, *seen.lock().unwrap(), "{name} {start:?}: at the reset");
            for k in 0..15 {
                let r = env.step(&[0.6, -0.3]).unwrap();
                assert_eq!(r.obs, *seen.lock().unwrap(), "{name} {start:?}: step {k}");
            }
        }
    }
}

/// The error state ε of each step (the yaw sensor's confounding undone).
fn error_states(trace: &env::EpisodeTrace) -> Vec<Vec<Reading>> {
    trace
        .steps
        .iter()
        .map(|i| {
            i.errors
                .iter()
                .map(|e| [e[0], e[1], e[2] + e[1], e[3]])
                .collect()
        })
        .collect()
}

fn all_entries(len: usize) -> Vec<usize> {
    (0..len).collect()
}

#[test]
fn every_white_box_attack_stays_within_the_bounds_and_the_rate_limit() {
    let errors = ErrorConfig::default();
    let bound = Signal::ALL.map(|s| errors.signal(s).bias);
    let rate = bound.map(|b| b * errors.adversary_step_fraction);
    for kind in WhiteBoxKind::ALL {
        for start in STARTS {
            let cfg = config(start);
            let len = cfg.observation_len(2);
            let policy = Linear::reading(len, &all_entries(len));
            let attack = WhiteBoxAttack::new(kind, &cfg.errors, policy.clone()).unwrap();
            let (t, l) = farm();
            let mut env = FarmEnv::new(t, l, cfg, attack).unwrap();
            let trace = run_policy(&mut env, Some(5), &mut policy.clone()).unwrap();
            let eps = error_states(&trace);
            let mut reached = 0.0f64;
            for (k, e) in eps.iter().enumerate() {
                for (i, r) in e.iter().enumerate() {
                    for s in 0..N_SIGNALS {
                        assert!(r[s].abs() <= bound[s] * (1.0 + 1e-12), "{kind:?} {start:?}");
                        reached = reached.max(r[s].abs() / bound[s]);
                        if k == 0 && start == ErrorStart::Zero {
                            assert!(r[s].abs() <= rate[s] * (1.0 + 1e-9), "one move at step 0");
                        }
                        if k > 0 {
                            let d = (r[s] - eps[k - 1][i][s]).abs();
                            assert!(d <= rate[s] * (1.0 + 1e-9), "{kind:?} {start:?} step {k}");
                        }
                    }
                }
            }
            // (A linear critic's attack sits at a corner of the box once there: the
            // persistent attacker reaches it in the warm-up.)
            assert!(
                reached > 0.5,
                "{kind:?} {start:?}: the attack moves ({reached})"
            );
        }
    }
}

#[test]
fn the_attacks_drive_what_the_protagonist_reads_at_the_full_rate() {
    // μ₀ = 10 (ŝ_wd − s̄) reads only turbine 0's current wind direction, V = −ŝ_wd: MAD pushes
    // that error away from zero in one direction and the critic attack raises it, both by f·b
    // = 1° per step until b = 10°.
    let cfg = config(ErrorStart::Zero);
    let len = cfg.observation_len(2);
    let wd = observation_index(cfg.history, 0, Signal::Wd, 0);
    let mut w = vec![vec![0.0; len]; 2];
    w[0][wd] = 10.0;
    let mut v = vec![0.0; len];
    v[wd] = -1.0;
    let policy = Linear {
        w,
        c: vec![-10.0 * (270.0 / 180.0 - 1.0), 0.0],
        v,
    };
    for kind in WhiteBoxKind::ALL {
        let attack = WhiteBoxAttack::new(kind, &cfg.errors, policy.clone()).unwrap();
        let (t, l) = farm();
        let mut env = FarmEnv::new(t, l, cfg.clone(), attack).unwrap();
        let trace = run_policy(&mut env, Some(2), &mut policy.clone()).unwrap();
        let eps = error_states(&trace);
        let sign = eps[0][0][1].signum();
        if kind == WhiteBoxKind::Critic {
            assert_eq!(sign, 1.0, "the critic attack raises the sensed direction");
        }
        for (k, e) in eps.iter().enumerate() {
            let want = sign * ((k + 1) as f64).min(10.0);
            assert!(
                (e[0][1] - want).abs() < 1e-9,
                "{kind:?} step {k}: wd error {} (want {want})",
                e[0][1]
            );
        }
    }
}

#[test]
fn against_a_protagonist_that_reads_no_sensor_the_attacks_change_nothing() {
    for start in STARTS {
        let cfg = EnvConfig {
            proprioception: true,
            ..config(start)
        };
        let len = cfg.observation_len(2);
        let layout = cfg.observation_layout(2);
        let own: Vec<usize> = (0..2).map(|i| layout.own_yaw_index(i).unwrap()).collect();
        let mut policy = Linear::reading(len, &own);
        policy.c = vec![0.4, -0.2];
        let (t, l) = farm();
        let clean = run_policy(
            &mut FarmEnv::new(t.clone(), l.clone(), cfg.clone(), Clean::new()).unwrap(),
            Some(4),
            &mut policy.clone(),
        )
        .unwrap();
        for kind in WhiteBoxKind::ALL {
            let attack = WhiteBoxAttack::new(kind, &cfg.errors, policy.clone()).unwrap();
            let mut env = FarmEnv::new(t.clone(), l.clone(), cfg.clone(), attack).unwrap();
            let trace = run_policy(&mut env, Some(4), &mut policy.clone()).unwrap();
            assert_eq!(trace.actions, clean.actions, "{kind:?} {start:?}");
            assert_eq!(
                trace.power_gain().to_bits(),
                clean.power_gain().to_bits(),
                "{kind:?} {start:?}"
            );
            for s in &trace.steps {
                assert!(s.errors.iter().flatten().all(|&e| e == 0.0), "never moved");
            }
        }
    }
}

/// A policy with memory whose gradients are exact: h ← ½h + W·obs at each act, μ = h + c
/// (read from the state one step on, not advancing it), V = v·obs.
#[derive(Clone)]
struct Leaky {
    linear: Linear,
    h: Vec<f32>,
}

impl Leaky {
    fn next(&self, obs: &[f32], out: &mut [f32]) {
        for ((o, w), h) in out.iter_mut().zip(&self.linear.w).zip(&self.h) {
            *o = 0.5 * h + w.iter().zip(obs).map(|(w, x)| w * x).sum::<f32>();
        }
    }
}

impl Policy for Leaky {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        let mut h = self.h.clone();
        self.next(obs, &mut h);
        self.h = h;
        for ((a, h), c) in action.iter_mut().zip(&self.h).zip(&self.linear.c) {
            *a = (h + c).clamp(-1.0, 1.0);
        }
    }
    fn reset(&mut self) {
        self.h.fill(0.0);
    }
}

impl Differentiable for Leaky {
    fn is_stateful(&self) -> bool {
        true
    }
    fn advance(&mut self, obs: &[f32]) {
        let mut a = vec![0.0; self.h.len()];
        self.act(obs, &mut a);
    }
    fn mean_action(&mut self, obs: &[f32], mean: &mut [f32]) {
        self.next(obs, mean);
        for (m, c) in mean.iter_mut().zip(&self.linear.c) {
            *m += c;
        }
    }
    fn mean_input_gradient(&mut self, obs: &[f32], d_mean: &[f32], d_obs: &mut [f32]) {
        self.linear.mean_input_gradient(obs, d_mean, d_obs);
    }
    fn value(&mut self, obs: &[f32]) -> f32 {
        self.linear.value(obs)
    }
    fn value_input_gradient(&mut self, obs: &[f32], d_obs: &mut [f32]) {
        self.linear.value_input_gradient(obs, d_obs);
    }
}

#[test]
fn against_a_protagonist_with_memory_the_attack_follows_its_state_within_the_rules() {
    let errors = ErrorConfig::default();
    let bound = Signal::ALL.map(|s| errors.signal(s).bias);
    let rate = bound.map(|b| b * errors.adversary_step_fraction);
    for kind in WhiteBoxKind::ALL {
        for start in STARTS {
            let cfg = config(start);
            let len = cfg.observation_len(2);
            let mut protagonist = Leaky {
                linear: Linear::reading(len, &all_entries(len)),
                h: vec![0.0; 2],
            };
            // The attack's copy starts from another state: its reset must zero it.
            let mut copy = protagonist.clone();
            copy.h = vec![3.0, -1.0];
            let attack = WhiteBoxAttack::new(kind, &cfg.errors, copy).unwrap();
            let (t, l) = farm();
            let mut env = FarmEnv::new(t, l, cfg, attack).unwrap();
            for episode in 0..2u64 {
                let (mut obs, info) = env.reset(Some(5 + episode)).unwrap();
                protagonist.reset();
                let mut trace = env::EpisodeTrace {
                    steps: vec![info],
                    actions: vec![],
                };
                let mut action = vec![0.0; 2];
                let mut moved = false;
                loop {
                    protagonist.act(&obs, &mut action);
                    let bits = |h: &[f32]| h.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    let step = trace.actions.len();
                    assert_eq!(
                        bits(&env.model().policy().h),
                        bits(&protagonist.h),
                        "{kind:?} {start:?} episode {episode} step {step}: the copy's state"
                    );
                    moved |= protagonist.h.iter().any(|&h| h != 0.0);
                    let r = env.step(&action).unwrap();
                    trace.actions.push(action.clone());
                    trace.steps.push(r.info);
                    obs = r.obs;
                    if r.truncated {
                        break;
                    }
                }
                assert!(moved, "the state moves");
                let eps = error_states(&trace);
                for (k, e) in eps.iter().enumerate() {
                    for (i, r) in e.iter().enumerate() {
                        for s in 0..N_SIGNALS {
                            assert!(r[s].abs() <= bound[s] * (1.0 + 1e-12), "{kind:?} {start:?}");
                            if k == 0 && start == ErrorStart::Zero {
                                assert!(r[s].abs() <= rate[s] * (1.0 + 1e-9), "one move at step 0");
                            }
                            if k > 0 {
                                let d = (r[s] - eps[k - 1][i][s]).abs();
                                assert!(d <= rate[s] * (1.0 + 1e-9), "{kind:?} {start:?} step {k}");
                            }
                        }
                    }
                }
                assert!(
                    eps.iter().flatten().flatten().any(|&e| e != 0.0),
                    "{kind:?} {start:?}: the attack moves"
                );
            }
        }
    }
}
