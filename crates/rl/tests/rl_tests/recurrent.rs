//! The recurrent actor (`rl::recurrent`): the full loss's gradient against central differences
//! of an f64 reference, a memory task a feed-forward actor cannot solve, exact resume from a
//! checkpoint taken mid-episode, the frozen policy's state path, bad files, determinism.

use crate::common::{gru_ref, mlp_ref, rel_err};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rl::checkpoint::{GRU_ROLLOUT_HIDDEN, GRU_TENSORS};
use rl::{
    BoxSpace, Env, FrozenPolicy, Minibatch, PpoConfig, PpoLearner, PpoTrainer, RecurrentConfig,
    RlError, SelfPlayTrainer, SequenceMinibatch, Step,
};

// ---------------------------------------------------------------------------------------------
// The memory task
// ---------------------------------------------------------------------------------------------

/// Steps between the cue and the rewarded action.
const K: usize = 4;

/// Cue recall: the first observation of an episode shows a cue, ±1, and every later one
/// zero in its place (the other component is the step's phase `t / K`). The action at step
/// `K` (the episode's last) earns +1 if its sign matches the cue and −1 otherwise; every
/// other step earns 0. A feed-forward policy sees the same observation `[0, 1]` at step `K`
/// whatever the cue, so its expected return is 0 (chance); a policy that remembers the cue
/// for `K` steps earns 1.
#[derive(Clone, Debug)]
struct CueRecall {
    rng: ChaCha8Rng,
    t: usize,
    cue: f32,
}

impl CueRecall {
    fn new() -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(0),
            t: 0,
            cue: 1.0,
        }
    }

    fn write_obs(&self, obs: &mut [f32]) {
        obs[0] = if self.t == 0 { self.cue } else { 0.0 };
        obs[1] = self.t as f32 / K as f32;
    }
}

impl Env for CueRecall {
    type Error = std::convert::Infallible;
    fn observation_space(&self) -> BoxSpace {
        BoxSpace::uniform(2, -1.0, 1.0)
    }
    fn action_space(&self) -> BoxSpace {
        BoxSpace::uniform(1, -1.0, 1.0)
    }
    fn reset_into(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<(), Self::Error> {
        if let Some(s) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(s);
        }
        self.t = 0;
        self.cue = if self.rng.gen::<bool>() { 1.0 } else { -1.0 };
        self.write_obs(obs);
        Ok(())
    }
    fn step_into(&mut self, action: &[f32], obs: &mut [f32]) -> Result<Step, Self::Error> {
        let reward = if self.t == K {
            if action[0].clamp(-1.0, 1.0) * self.cue > 0.0 {
                1.0
            } else {
                -1.0
            }
        } else {
            0.0
        };
        self.t += 1;
        self.write_obs(obs);
        Ok(Step {
            reward,
            terminated: self.t > K,
            truncated: false,
        })
    }
    fn save_state(&self) -> Option<Vec<u8>> {
        let mut b = self.rng.get_seed().to_vec();
        b.extend(self.rng.get_stream().to_le_bytes());
        b.extend(self.rng.get_word_pos().to_le_bytes());
        b.extend((self.t as u64).to_le_bytes());
        b.extend(self.cue.to_le_bytes());
        Some(b)
    }
    fn load_state(&mut self, b: &[u8]) -> Result<(), String> {
        if b.len() != 32 + 8 + 16 + 8 + 4 {
            return Err(format!("CueRecall state of {} bytes", b.len()));
        }
        let mut rng = ChaCha8Rng::from_seed(b[..32].try_into().unwrap());
        rng.set_stream(u64::from_le_bytes(b[32..40].try_into().unwrap()));
        rng.set_word_pos(u128::from_le_bytes(b[40..56].try_into().unwrap()));
        self.rng = rng;
        self.t = u64::from_le_bytes(b[56..64].try_into().unwrap()) as usize;
        self.cue = f32::from_le_bytes(b[64..68].try_into().unwrap());
        Ok(())
    }
}

fn cue_envs(n: usize) -> Vec<CueRecall> {
    (0..n).map(|_| CueRecall::new()).collect()
}

/// The memory task's settings: 8 envs × 40 steps (episodes of 5 steps straddle the rollouts),
/// minibatches of 80 = 8 chunks of 10 steps (so chunks start mid-episode and hold episode
/// starts), 1×32 actor and critic, GRU of 16.
fn memory_config(seed: u64, recurrent: bool) -> PpoConfig {
    PpoConfig {
        n_steps: 40,
        batch_size: 80,
        n_epochs: 6,
        gamma: 0.9,
        gae_lambda: 0.95,
        learning_rate: 3e-3,
        actor_hidden: vec![32],
        critic_hidden: vec![32],
        ent_coef: 0.0,
        seed,
        recurrent: recurrent.then_some(RecurrentConfig {
            hidden: 16,
            seq_len: 10,
        }),
        ..Default::default()
    }
}

/// Mean return of `episodes` deterministic episodes of the memory task on fresh seeds, the
/// policy's state reset at each start.
fn evaluate(policy: &mut FrozenPolicy, episodes: u64) -> f64 {
    let mut total = 0.0;
    for k in 0..episodes {
        let mut env = CueRecall::new();
        let mut obs = [0.0f32; 2];
        env.reset_into(Some(50_000 + k), &mut obs).unwrap();
        policy.reset_state();
        let mut a = [0.0f32];
        loop {
            policy.act(&obs, &mut a);
            let s = env.step_into(&a, &mut obs).unwrap();
            total += s.reward;
            if s.terminated {
                break;
            }
        }
    }
    total / episodes as f64
}

/// Every parameter of a learner (GRU, actor, critic, log-std) as bits.
fn all_bits(l: &PpoLearner) -> Vec<u32> {
    l.gru()
        .map_or(&[][..], |g| g.params())
        .iter()
        .chain(l.actor().params())
        .chain(l.critic().params())
        .chain(l.log_std())
        .map(|x| x.to_bits())
        .collect()
}

/// Budget: 24 updates of 8 envs × 40 steps = 7,680 steps (1,536 episodes), the same for both
/// learners and seeds. The recurrent learner must reach a clearly better return than the
/// feed-forward one, which cannot beat chance (0) on this task, both in training (the last
/// 100 episodes, sampled actions) and in a 200-episode deterministic evaluation. Measured
/// over seeds 0–7: the recurrent learner's training return passes 0.9 after 6–9 updates and
/// ends at 0.98–1.0 (evaluation 1.0); the feed-forward one ends at −0.18…0.08 (evaluation 0).
#[test]
fn a_recurrent_actor_solves_the_memory_task_a_feed_forward_one_cannot() {
    let run = |recurrent: bool| {
        let mut t = PpoTrainer::new(memory_config(3, recurrent), cue_envs(8)).unwrap();
        let logs = t.train(24 * 8 * 40, |_| {}).unwrap();
        let train = logs.last().unwrap().mean_episode_return.unwrap();
        let eval = evaluate(&mut FrozenPolicy::from_learner(&t.learner), 200);
        (train, eval)
    };
    let (mlp_train, mlp_eval) = run(false);
    let (gru_train, gru_eval) = run(true);
    eprintln!(
        "memory task: feed-forward training {mlp_train:.3}, evaluation {mlp_eval:.3}; \
         recurrent training {gru_train:.3}, evaluation {gru_eval:.3}"
    );
    assert!(
        mlp_eval.abs() < 0.25,
        "a feed-forward actor is at chance: {mlp_eval}"
    );
    assert!(gru_eval > 0.8, "recurrent evaluation {gru_eval}");
    assert!(
        gru_train > mlp_train + 0.4,
        "training returns {gru_train} vs {mlp_train}"
    );
}

// ---------------------------------------------------------------------------------------------
// The gradient
// ---------------------------------------------------------------------------------------------

/// The full recurrent PPO loss (clipped surrogate on the GRU → actor head's means, value MSE,
/// entropy, advantage normalisation) on 3 sequences of 5 steps, with episode starts at the
/// first step of one sequence and inside another, from non-zero initial states: the
/// gradient of every block (GRU, actor, log-std, critic) against central differences of an
/// f64 reference (exact `tanh` and `σ`), relative error by norm.
#[test]
fn the_recurrent_loss_gradient_matches_finite_differences() {
    let (od, ad, nh, t, b) = (3usize, 2usize, 5usize, 5usize, 3usize);
    let rows = t * b;
    let clip = 0.2f32;
    let config = PpoConfig {
        n_steps: t,
        batch_size: t,
        normalize_advantage: true,
        ent_coef: 0.05,
        vf_coef: 0.7,
        clip_range: clip,
        max_grad_norm: None,
        actor_hidden: vec![6],
        critic_hidden: vec![4],
        recurrent: Some(RecurrentConfig {
            hidden: nh,
            seq_len: t,
        }),
        ..Default::default()
    };
    let mut l = PpoLearner::new(
        config,
        BoxSpace::uniform(od, -1.0, 1.0),
        BoxSpace::uniform(ad, -1.0, 1.0),
        1,
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for p in l.gru_mut().unwrap().params_mut() {
        *p = rng.gen_range(-0.7..0.7);
    }
    for p in l.actor_mut().params_mut() {
        *p = rng.gen_range(-0.8..0.8);
    }
    for p in l.critic_mut().params_mut() {
        *p = rng.gen_range(-0.8..0.8);
    }
    for p in l.log_std_mut() {
        *p = rng.gen_range(-0.5..0.5);
    }
    let uniform = |rng: &mut ChaCha8Rng, n: usize, a: f32| -> Vec<f32> {
        (0..n).map(|_| rng.gen_range(-a..a)).collect()
    };
    let obs = uniform(&mut rng, rows * od, 1.5);
    let actions = uniform(&mut rng, rows * ad, 1.5);
    let adv = uniform(&mut rng, rows, 2.0);
    let ret = uniform(&mut rng, rows, 1.0);
    let h0 = uniform(&mut rng, b * nh, 0.8);
    // Time-major [T, B]: sequence 0 starts an episode at its first step, sequence 1 at step 2.
    let mut starts = vec![false; rows];
    starts[0] = true;
    starts[2 * b + 1] = true;

    let gru_n = l.gru().unwrap().num_params();
    let (a_sizes, c_sizes) = (l.actor().sizes().to_vec(), l.critic().sizes().to_vec());
    let na = l.actor().num_params();
    let theta: Vec<f64> = l
        .gru()
        .unwrap()
        .params()
        .iter()
        .chain(l.actor().params())
        .chain(l.log_std())
        .chain(l.critic().params())
        .map(|&v| v as f64)
        .collect();
    let to64 = |v: &[f32]| v.iter().map(|&x| x as f64).collect::<Vec<f64>>();
    let (obs64, h064) = (to64(&obs), to64(&h0));
    let log_probs = |th: &[f64]| -> Vec<f64> {
        let states = gru_ref(od, nh, &th[..gru_n], &obs64, &h064, &starts, t, b);
        let mu = mlp_ref(&a_sizes, &th[gru_n..gru_n + na], &states, rows);
        let ls = &th[gru_n + na..gru_n + na + ad];
        (0..rows)
            .map(|i| {
                (0..ad)
                    .map(|j| {
                        let z = (actions[i * ad + j] as f64 - mu[i * ad + j]) / ls[j].exp();
                        -0.5 * z * z - ls[j] - 0.5 * (2.0 * std::f64::consts::PI).ln()
                    })
                    .sum()
            })
            .collect()
    };
    // Old log-probs: the current ones shifted, so ratios fall inside and outside [0.8, 1.2],
    // none on a kink of the clipped objective (finite differences are wrong there).
    let lp0 = log_probs(&theta);
    let old: Vec<f32> = lp0
        .iter()
        .map(|&x| {
            let mut o;
            loop {
                o = x + rng.gen_range(-0.4..0.4);
                let r = (x - o).exp();
                if (r - 1.2).abs() > 1e-2 && (r - 0.8).abs() > 1e-2 {
                    break;
                }
            }
            o as f32
        })
        .collect();
    let mean = adv.iter().map(|&a| a as f64).sum::<f64>() / rows as f64;
    let sd =
        (adv.iter().map(|&a| (a as f64 - mean).powi(2)).sum::<f64>() / (rows - 1) as f64).sqrt();
    let adv_n: Vec<f64> = adv
        .iter()
        .map(|&a| (a as f64 - mean) / (sd + 1e-8))
        .collect();
    let cfg = l.config().clone();
    let loss = |th: &[f64]| -> f64 {
        let lp = log_probs(th);
        let v = mlp_ref(&c_sizes, &th[gru_n + na + ad..], &obs64, rows);
        let (mut pg, mut vl) = (0.0, 0.0);
        for i in 0..rows {
            let r = (lp[i] - old[i] as f64).exp();
            let a = adv_n[i];
            pg += -(r * a).min(r.clamp(1.0 - clip as f64, 1.0 + clip as f64) * a);
            vl += (v[i] - ret[i] as f64).powi(2);
        }
        let ls = &th[gru_n + na..gru_n + na + ad];
        let h: f64 = ls
            .iter()
            .map(|l| 0.5 + 0.5 * (2.0 * std::f64::consts::PI).ln() + l)
            .sum();
        pg / rows as f64 + cfg.vf_coef as f64 * vl / rows as f64 - cfg.ent_coef as f64 * h
    };

    let mb = SequenceMinibatch {
        steps: Minibatch {
            obs: &obs,
            actions: &actions,
            old_log_probs: &old,
            advantages: &adv,
            returns: &ret,
        },
        episode_starts: &starts,
        initial_hidden: &h0,
        seq_len: t,
    };
    let stats = l.compute_sequence_gradients(mb);
    let want = loss(&theta);
    assert!(
        (stats.loss as f64 - want).abs() < 1e-5 * (1.0 + want.abs()),
        "loss {} vs reference {want}",
        stats.loss
    );
    assert!(stats.clip_fraction > 0.0 && stats.clip_fraction < 1.0);
    let (ga, gc, gl) = l.gradients();
    let analytic: Vec<f32> = l
        .gru_gradient()
        .unwrap()
        .iter()
        .chain(ga)
        .chain(gl)
        .chain(gc)
        .copied()
        .collect();
    let h = 1e-6;
    let mut w = theta.clone();
    let fd: Vec<f64> = (0..theta.len())
        .map(|k| {
            w[k] = theta[k] + h;
            let up = loss(&w);
            w[k] = theta[k] - h;
            let down = loss(&w);
            w[k] = theta[k];
            (up - down) / (2.0 * h)
        })
        .collect();
    let blocks = [
        ("GRU", 0..gru_n),
        ("actor", gru_n..gru_n + na),
        ("log_std", gru_n + na..gru_n + na + ad),
        ("critic", gru_n + na + ad..theta.len()),
    ];
    for (name, r) in blocks {
        let e = rel_err(&analytic[r.clone()], &fd[r]);
        eprintln!("recurrent loss gradient, {name}: relative error {e:.2e}");
        assert!(e <= 1e-3, "{name}: relative error {e}");
    }
    let e = rel_err(&analytic, &fd);
    eprintln!("recurrent loss gradient, all: relative error {e:.2e}");
    assert!(e <= 1e-3);
    // The initial states matter: the gradient reaches the GRU through them too.
    assert!(analytic[..gru_n].iter().any(|g| g.abs() > 1e-4));
}

// ---------------------------------------------------------------------------------------------
// Rollout and update bookkeeping
// ---------------------------------------------------------------------------------------------

/// The update replays each chunk from its stored state, so before the weights move its
/// log-probabilities are the rollout's: with a learning rate too small to move them, one
/// epoch's approximate KL is 0 to rounding and nothing is clipped.
#[test]
fn replayed_chunks_reproduce_the_rollouts_log_probabilities() {
    let config = PpoConfig {
        learning_rate: 1e-12,
        n_epochs: 1,
        ..memory_config(5, true)
    };
    let mut t = PpoTrainer::new(config, cue_envs(8)).unwrap();
    // A few real updates first, so the GRU's states are far from zero.
    t.train_one_update().unwrap();
    let log = t.train_one_update().unwrap();
    eprintln!(
        "replay: approx_kl {:.2e}, clip_fraction {}",
        log.stats.approx_kl, log.stats.clip_fraction
    );
    assert!(log.stats.approx_kl.abs() < 1e-9, "{}", log.stats.approx_kl);
    assert_eq!(log.stats.clip_fraction, 0.0);
    // The rollout states are live (the check above would pass trivially at zero).
    assert!(t
        .learner
        .rollout_hidden()
        .unwrap()
        .iter()
        .any(|h| h.abs() > 1e-3));
}

/// A rollout stores each step's entering state, zero at every episode start.
#[test]
fn the_buffer_stores_entering_states_reset_at_episode_starts() {
    let mut t = PpoTrainer::new(memory_config(2, true), cue_envs(8)).unwrap();
    t.train_one_update().unwrap();
    let l = &t.learner;
    let (n, h) = (8, 16);
    let buf = l.buffer();
    let mut live = 0;
    for k in 0..buf.n_steps * n {
        let s = &buf.hidden_states[k * h..(k + 1) * h];
        if buf.episode_starts[k] {
            assert!(s.iter().all(|&x| x == 0.0), "row {k}");
        } else {
            live += s.iter().any(|&x| x != 0.0) as usize;
        }
    }
    assert!(live > 0);
}

// ---------------------------------------------------------------------------------------------
// Determinism and checkpoints
// ---------------------------------------------------------------------------------------------

#[test]
fn the_same_config_and_seed_give_bit_identical_parameters() {
    let run = |seed: u64| {
        let mut t = PpoTrainer::new(memory_config(seed, true), cue_envs(4)).unwrap();
        let logs = t.train(3 * 4 * 40, |_| {}).unwrap();
        (
            all_bits(&t.learner),
            logs.iter()
                .map(|l| l.stats.loss.to_bits())
                .collect::<Vec<_>>(),
        )
    };
    let (a, la) = run(9);
    let (b, lb) = run(9);
    assert_eq!(la, lb);
    assert!(a == b, "parameters differ between two identical runs");
    assert_ne!(a, run(10).0, "a different seed gives different parameters");
}

/// Train 4 updates straight, or 2, save, resume and 2 more: every parameter, the rollout
/// states and the logs agree bit for bit. Episodes are 5 steps and rollouts 44, so at the
/// save every env is 3 steps into an episode whose cue was seen before the save, and the
/// resumed learner must carry it over.
#[test]
fn a_checkpoint_taken_mid_episode_resumes_bit_for_bit() {
    let dir = std::env::temp_dir().join(format!("rl-recurrent-resume-{}", std::process::id()));
    let path = dir.join("run");
    let config = PpoConfig {
        n_steps: 44,
        batch_size: 44,
        recurrent: Some(RecurrentConfig {
            hidden: 16,
            seq_len: 11,
        }),
        ..memory_config(4, true)
    };
    let mut a = PpoTrainer::new(config.clone(), cue_envs(3)).unwrap();
    let logs_a: Vec<_> = (0..4).map(|_| a.train_one_update().unwrap()).collect();
    let mut b = PpoTrainer::new(config, cue_envs(3)).unwrap();
    b.train_one_update().unwrap();
    b.train_one_update().unwrap();
    // 88 steps: each env is 3 steps into its 18th episode, its state non-zero.
    assert_eq!((2 * 44) % (K + 1), 3);
    let saved = b.learner.rollout_hidden().unwrap().to_vec();
    assert!(saved.iter().any(|h| h.abs() > 1e-3));
    b.save_checkpoint(&path).unwrap();
    drop(b);
    let mut c = PpoTrainer::resume(&path, cue_envs(3)).unwrap();
    assert_eq!(c.learner.rollout_hidden().unwrap(), &saved[..]);
    let logs_c: Vec<_> = (0..2).map(|_| c.train_one_update().unwrap()).collect();
    assert_eq!(all_bits(&a.learner), all_bits(&c.learner));
    assert_eq!(
        a.learner.rollout_hidden().unwrap(),
        c.learner.rollout_hidden().unwrap()
    );
    for (x, y) in logs_a[2..].iter().zip(&logs_c) {
        assert_eq!(x.stats, y.stats);
        assert_eq!(x.mean_episode_return, y.mean_episode_return);
    }
    // And the learner alone round-trips with its Adam state: one more update agrees too.
    a.learner.save(dir.join("learner")).unwrap();
    let back = PpoLearner::load(dir.join("learner")).unwrap();
    assert_eq!(all_bits(&back), all_bits(&a.learner));
    assert_eq!(back.rollout_hidden(), a.learner.rollout_hidden());
    std::fs::remove_dir_all(&dir).ok();
}

/// A feed-forward learner's file has no recurrent tensors or fields: it is the format as
/// before the recurrent actor existed.
#[test]
fn a_feed_forward_checkpoint_has_no_recurrent_parts() {
    let dir = std::env::temp_dir().join(format!("rl-recurrent-ff-{}", std::process::id()));
    let path = dir.join("ff");
    let mut t = PpoTrainer::new(memory_config(1, false), cue_envs(2)).unwrap();
    t.train_one_update().unwrap();
    t.learner.save(&path).unwrap();
    let json = std::fs::read_to_string(path.with_extension("json")).unwrap();
    assert!(!json.contains("recurrent") && !json.contains("\"gru\""));
    let st = std::fs::read(path.with_extension("safetensors")).unwrap();
    let names = safetensors::SafeTensors::deserialize(&st)
        .unwrap()
        .names()
        .iter()
        .map(|s| s.to_string())
        .collect::<Vec<_>>();
    assert!(names.iter().all(|n| !n.contains("gru")), "{names:?}");
    let f = FrozenPolicy::load(&path).unwrap();
    assert!(!f.is_recurrent() && f.hidden_state().is_empty());
    std::fs::remove_dir_all(&dir).ok();
}

// ---------------------------------------------------------------------------------------------
// The frozen policy
// ---------------------------------------------------------------------------------------------

/// One deterministic episode (seed `seed`) of `act`, its actions as bits.
fn episode(seed: u64, mut act: impl FnMut(&[f32], &mut [f32])) -> Vec<u32> {
    let mut env = CueRecall::new();
    let mut obs = [0.0f32; 2];
    env.reset_into(Some(seed), &mut obs).unwrap();
    let mut out = Vec::new();
    let mut a = [0.0f32];
    loop {
        act(&obs, &mut a);
        out.push(a[0].to_bits());
        if env.step_into(&a, &mut obs).unwrap().terminated {
            return out;
        }
    }
}

#[test]
fn a_saved_recurrent_policy_acts_as_the_learner_and_resets_per_episode() {
    let dir = std::env::temp_dir().join(format!("rl-recurrent-frozen-{}", std::process::id()));
    let path = dir.join("agent");
    let mut t = PpoTrainer::new(memory_config(6, true), cue_envs(4)).unwrap();
    for _ in 0..3 {
        t.train_one_update().unwrap();
    }
    t.learner.save(&path).unwrap();
    let mut frozen = FrozenPolicy::load(&path).unwrap();
    assert!(frozen.is_recurrent());
    assert_eq!(frozen.gru(), t.learner.gru());

    // The learner's predict and the loaded policy's act: the same actions and states.
    for seed in [1u64, 2] {
        t.learner.reset_eval_state();
        frozen.reset_state();
        let mut states = Vec::new();
        let l = &mut t.learner;
        let learner_actions = episode(seed, |o, a| {
            l.predict(o, a);
            states.push(l.eval_hidden().unwrap().to_vec());
        });
        let mut k = 0;
        let frozen_actions = episode(seed, |o, a| {
            frozen.act(o, a);
            assert_eq!(frozen.hidden_state(), &states[k][..], "state at step {k}");
            k += 1;
        });
        assert_eq!(learner_actions, frozen_actions);
    }

    // reset_state makes two episodes identical; without it the second starts from the
    // state the first left.
    frozen.reset_state();
    let first = episode(7, |o, a| frozen.act(o, a));
    frozen.reset_state();
    let again = episode(7, |o, a| frozen.act(o, a));
    assert_eq!(first, again);
    let carried = episode(7, |o, a| frozen.act(o, a));
    assert_ne!(first, carried, "the state carried over must matter");

    // mean_action reads the state without advancing it: the mean act then takes.
    frozen.reset_state();
    let obs = [0.5f32, 0.25];
    let (mut m1, mut m2, mut a) = ([0.0f32], [0.0f32], [0.0f32]);
    frozen.mean_action(&obs, &mut m1);
    frozen.mean_action(&obs, &mut m2);
    assert_eq!(m1, m2);
    frozen.act(&obs, &mut a);
    assert_eq!(a[0], m1[0].clamp(-1.0, 1.0));

    // FrozenPolicy::save writes the GRU too.
    frozen.save(dir.join("frozen"), t.learner.config()).unwrap();
    let mut again = FrozenPolicy::load(dir.join("frozen")).unwrap();
    frozen.reset_state();
    assert_eq!(
        episode(3, |o, a| frozen.act(o, a)),
        episode(3, |o, a| again.act(o, a))
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The observation gradient of a recurrent policy's mean, the state entering the step held
/// fixed, against central differences of `mean_action` (which does not advance the state).
#[test]
fn the_frozen_mean_input_gradient_holds_the_state_fixed() {
    let mut t = PpoTrainer::new(memory_config(8, true), cue_envs(2)).unwrap();
    t.train_one_update().unwrap();
    let mut p = FrozenPolicy::from_learner(&t.learner);
    let mut a = [0.0f32];
    p.act(&[1.0, 0.0], &mut a);
    p.act(&[0.0, 0.25], &mut a);
    let before = p.hidden_state().to_vec();
    let obs = [0.3f32, 0.5];
    let mut g = [0.0f32; 2];
    p.mean_input_gradient(&obs, &[1.0], &mut g);
    let h = 1e-2f32;
    let mut m = [0.0f32];
    for k in 0..2 {
        let (mut up, mut down) = (obs, obs);
        up[k] += h;
        down[k] -= h;
        p.mean_action(&up, &mut m);
        let mu = m[0] as f64;
        p.mean_action(&down, &mut m);
        let fd = (mu - m[0] as f64) / (2.0 * h as f64);
        assert!(
            (g[k] as f64 - fd).abs() <= 1e-3 * fd.abs().max(0.1),
            "component {k}: {} vs {fd}",
            g[k]
        );
    }
    assert_eq!(p.hidden_state(), &before[..], "the state was not advanced");
}

/// Rewrite the tensor file of checkpoint `path` through `edit`, and its sidecar's size and
/// checksum to match, so that only the edit is wrong.
fn rewrite_tensors(
    path: &std::path::Path,
    edit: impl FnOnce(&mut Vec<(String, safetensors::tensor::Dtype, Vec<usize>, Vec<u8>)>),
) {
    let st_path = path.with_extension("safetensors");
    let bytes = std::fs::read(&st_path).unwrap();
    let st = safetensors::SafeTensors::deserialize(&bytes).unwrap();
    let mut tensors: Vec<_> = st
        .tensors()
        .into_iter()
        .map(|(n, v)| (n, v.dtype(), v.shape().to_vec(), v.data().to_vec()))
        .collect();
    edit(&mut tensors);
    let views: Vec<_> = tensors
        .iter()
        .map(|(n, d, s, b)| {
            (
                n.clone(),
                safetensors::tensor::TensorView::new(*d, s.clone(), b).unwrap(),
            )
        })
        .collect();
    let out = safetensors::serialize(views, &None).unwrap();
    std::fs::write(&st_path, &out).unwrap();
    let js = path.with_extension("json");
    let mut meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&js).unwrap()).unwrap();
    meta["tensors_bytes"] = out.len().into();
    meta["tensors_fnv1a64"] = rl::files::content_hash([&out[..]]).into();
    std::fs::write(&js, serde_json::to_vec(&meta).unwrap()).unwrap();
}

#[test]
fn bad_recurrent_files_are_clear_errors() {
    let dir = std::env::temp_dir().join(format!("rl-recurrent-bad-{}", std::process::id()));
    let path = dir.join("agent");
    let l = PpoLearner::new(
        memory_config(1, true),
        BoxSpace::uniform(2, -1.0, 1.0),
        BoxSpace::uniform(1, -1.0, 1.0),
        3,
    )
    .unwrap();
    let fresh = || {
        l.save(&path).unwrap();
    };
    let expect_corrupt = |what: &str| {
        for e in [
            FrozenPolicy::load(&path).unwrap_err(),
            PpoLearner::load(&path).unwrap_err(),
        ] {
            assert!(
                matches!(e, RlError::CorruptCheckpoint { .. }) && e.to_string().contains(what),
                "expected an error naming {what:?}, got {e}"
            );
        }
    };
    // The names are the documented ones.
    fresh();
    let st = std::fs::read(path.with_extension("safetensors")).unwrap();
    let st = safetensors::SafeTensors::deserialize(&st).unwrap();
    for n in GRU_TENSORS {
        assert_eq!(st.tensor(n).unwrap().shape()[0], 3 * 16, "{n}");
        st.tensor(&format!("adam.exp_avg.{n}")).unwrap();
        st.tensor(&format!("adam.exp_avg_sq.{n}")).unwrap();
    }
    assert_eq!(
        st.tensor("actor_gru.weight_ih_l0").unwrap().shape(),
        [48, 2]
    );
    assert_eq!(st.tensor(GRU_ROLLOUT_HIDDEN).unwrap().shape(), [3, 16]);

    // A missing GRU tensor.
    rewrite_tensors(&path, |t| t.retain(|(n, ..)| n != "actor_gru.weight_hh_l0"));
    expect_corrupt("missing tensor \"actor_gru.weight_hh_l0\"");
    // A GRU tensor of the wrong shape (the transpose).
    fresh();
    rewrite_tensors(&path, |t| {
        let w = t
            .iter_mut()
            .find(|(n, ..)| n == "actor_gru.weight_ih_l0")
            .unwrap();
        w.2 = vec![2, 48];
    });
    expect_corrupt("\"actor_gru.weight_ih_l0\" is F32 [2, 48], expected F32 [48, 2]");
    // A missing rollout state.
    fresh();
    rewrite_tensors(&path, |t| t.retain(|(n, ..)| n != GRU_ROLLOUT_HIDDEN));
    expect_corrupt(GRU_ROLLOUT_HIDDEN);
    // A sidecar whose config is recurrent but whose architecture has no GRU.
    fresh();
    let js = path.with_extension("json");
    let mut meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&js).unwrap()).unwrap();
    meta["learners"][0]["architecture"]
        .as_object_mut()
        .unwrap()
        .remove("gru");
    std::fs::write(&js, serde_json::to_vec(&meta).unwrap()).unwrap();
    expect_corrupt("architecture in the sidecar is inconsistent");
    std::fs::remove_dir_all(&dir).ok();
}

// ---------------------------------------------------------------------------------------------
// Configuration and the other entry points
// ---------------------------------------------------------------------------------------------

#[test]
fn recurrent_config_errors_name_the_field() {
    let bad = |c: PpoConfig| match PpoTrainer::new(c, cue_envs(2)).err().unwrap() {
        RlError::Config { field, reason } => format!("{field}: {reason}"),
        e => panic!("expected a config error, got {e}"),
    };
    let with = |hidden, seq_len| PpoConfig {
        recurrent: Some(RecurrentConfig { hidden, seq_len }),
        ..memory_config(0, false)
    };
    assert!(bad(with(0, 10)).starts_with("recurrent.hidden"));
    assert!(bad(with(16, 0)).starts_with("recurrent.seq_len"));
    let e = bad(with(16, 16));
    assert!(
        e.starts_with("recurrent.seq_len") && e.contains("n_steps 40"),
        "{e}"
    );
    let e = bad(PpoConfig {
        batch_size: 50,
        ..with(16, 20)
    });
    assert!(
        e.starts_with("recurrent.seq_len") && e.contains("batch_size 50"),
        "{e}"
    );
    let e = bad(PpoConfig {
        sa_ppo: rl::SaPpoConfig {
            kappa: 0.1,
            eps: vec![0.1; 2],
            ..Default::default()
        },
        ..with(16, 10)
    });
    assert!(e.starts_with("recurrent:") && e.contains("SA-PPO"), "{e}");
}

/// A recurrent learner refuses feed-forward minibatches and vice versa (a clear panic, not a
/// wrong gradient).
#[test]
#[should_panic(expected = "on a recurrent learner")]
fn a_recurrent_learner_refuses_flat_minibatches() {
    let mut l = PpoLearner::new(
        memory_config(1, true),
        BoxSpace::uniform(2, -1.0, 1.0),
        BoxSpace::uniform(1, -1.0, 1.0),
        2,
    )
    .unwrap();
    l.compute_gradients(Minibatch {
        obs: &[0.0; 4],
        actions: &[0.0; 2],
        old_log_probs: &[0.0; 2],
        advantages: &[1.0, -1.0],
        returns: &[0.0; 2],
    });
}

/// Self-Play with recurrent players: a frozen one acts on its per-env rollout states (reset
/// at episode ends) and is not updated.
#[test]
fn self_play_runs_recurrent_players_training_and_frozen() {
    let c = PpoConfig {
        n_steps: 32,
        batch_size: 32,
        n_epochs: 2,
        actor_hidden: vec![8],
        critic_hidden: vec![8],
        recurrent: Some(RecurrentConfig {
            hidden: 4,
            seq_len: 8,
        }),
        seed: 1,
        ..Default::default()
    };
    let mut sp = SelfPlayTrainer::new(
        [c.clone(), c],
        (0..2).map(|_| rl::tasks::TrackingDuel::new()).collect(),
    )
    .unwrap();
    sp.train(1, |_| {}).unwrap();
    sp.set_training(1, false);
    let frozen = all_bits(&sp.learners[1]);
    let h = sp.learners[1].rollout_hidden().unwrap().to_vec();
    sp.train(1, |_| {}).unwrap();
    assert_eq!(all_bits(&sp.learners[1]), frozen);
    assert_ne!(sp.learners[1].rollout_hidden().unwrap(), &h[..]);
    assert!(sp.learners[0].num_updates() == 2 && sp.learners[1].num_updates() == 1);
}
