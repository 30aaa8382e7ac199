//! Checkpoints: weights, optimiser and RNG state as safetensors plus a JSON sidecar.
//!
//! A checkpoint at path stem `P` is two files:
//! - `P.safetensors`: every tensor, f32 weights in PyTorch's `[out, in]` layout under CleanRL's
//!   names (`actor_mean.0.weight`, …, `actor_mean.4.bias`, `actor_logstd` `[1, act]`,
//!   `critic.0.weight`, …), so the file loads into WindGym's Self-Play `Agent` state_dict; Adam's
//!   moments as `adam.exp_avg.<name>` / `adam.exp_avg_sq.<name>`; for trainer checkpoints also the
//!   vector-environment state (`vec_env.*`). Several learners are prefixed `player0.`, `player1.`.
//!   A recurrent actor ([`crate::recurrent`]) adds its GRU under PyTorch `nn.GRU`'s names in
//!   module `actor_gru` (`actor_gru.weight_ih_l0` `[3·hidden, obs]`, `actor_gru.weight_hh_l0`
//!   `[3·hidden, hidden]`, `actor_gru.bias_ih_l0`, `actor_gru.bias_hh_l0` `[3·hidden]`, gate
//!   blocks r, z, n as PyTorch's), their Adam moments likewise, and each env's rollout state
//!   `rollout.actor_gru_hidden` `[n_envs, hidden]`; its `actor_mean.0.weight` is then
//!   `[h1, hidden]`. A feed-forward learner's file has none of these and is unchanged.
//! - `P.json`: format and version, per learner the architecture, spaces, hyper-parameters, step
//!   and update counts, Adam step, RNG state (ChaCha8 seed, stream and word position), and the
//!   size and FNV-1a-64 checksum of the tensor file.
//!
//! Both files are written atomically (temporary file, fsync, rename), tensors first: a crash
//! leaves either the old pair or a pair whose checksum does not match, which loading rejects.
//! Loading checks everything before building anything: a truncated, corrupt or mismatched file
//! is an error, never a half-loaded learner.
//!
//! (About 800 lines, over the usual 600: the format is one contract — every tensor name, the
//! sidecar's fields and the checks that refuse a file before anything is built — and is easier
//! to keep consistent read in one place; the trainers' own parts are in `trainer.rs` and
//! `self_play.rs`.)

use crate::config::PpoConfig;
use crate::error::{Result, RlError};
use crate::frozen::FrozenPolicy;
use crate::gru::Gru;
use crate::mlp::Mlp;
use crate::ppo::PpoLearner;
use gym::{BoxSpace, RngState};
use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Value of the sidecar's `format` field.
pub const FORMAT: &str = "windarena-rl-checkpoint";
/// Current format version.
pub const VERSION: u32 = 1;

/// Network architecture as recorded in the sidecar.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Architecture {
    /// Actor layer sizes `[obs, hidden…, act]`.
    pub actor: Vec<usize>,
    /// Critic layer sizes `[obs, hidden…, 1]`.
    pub critic: Vec<usize>,
    /// Hidden activation (always "tanh").
    pub activation: String,
    /// Action distribution.
    pub distribution: String,
    /// A recurrent actor's GRU (absent for a feed-forward actor, and from older files).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gru: Option<GruArchitecture>,
}

/// The recurrent actor's GRU as recorded in the sidecar.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct GruArchitecture {
    /// Input width (the observation's).
    pub input: usize,
    /// State width (the actor MLP's input).
    pub hidden: usize,
}

impl Architecture {
    fn of(learner_actor: &Mlp, learner_critic: &Mlp, gru: Option<&Gru>) -> Self {
        Self {
            actor: learner_actor.sizes().to_vec(),
            critic: learner_critic.sizes().to_vec(),
            activation: "tanh".into(),
            distribution: "diag_gaussian_state_independent_log_std".into(),
            gru: gru.map(|g| GruArchitecture {
                input: g.input_dim(),
                hidden: g.hidden_dim(),
            }),
        }
    }
}

/// Everything about one learner that is not a tensor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearnerMeta {
    /// Tensor-name prefix ("" for a single learner, "player0." … for several).
    pub prefix: String,
    /// Layer sizes and activation.
    pub architecture: Architecture,
    /// Observation space.
    pub observation_space: BoxSpace,
    /// Action space.
    pub action_space: BoxSpace,
    /// Hyper-parameters.
    pub config: PpoConfig,
    /// Environments per rollout step.
    pub n_envs: usize,
    /// Environment steps collected.
    pub num_timesteps: u64,
    /// Updates done.
    pub num_updates: u64,
    /// Adam step count.
    pub adam_steps: u64,
    /// RNG state (action sampling and shuffling).
    pub rng: RngState,
    /// Whether each env's next observation starts an episode.
    pub last_episode_starts: Vec<bool>,
}

/// Trainer state besides its learners.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainerMeta {
    /// Whether every env's internal state was saved (exact resume) or envs restart on resume.
    pub env_states_saved: bool,
    /// Vectorised steps taken.
    pub vec_env_steps: u64,
    /// Number of environments.
    pub n_envs: usize,
    /// Per player, whether it was training (Self-Play checkpoints only).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub training: Vec<bool>,
}

/// The JSON sidecar.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckpointMeta {
    /// Always [`FORMAT`].
    pub format: String,
    /// Format version ([`VERSION`]).
    pub version: u32,
    /// "learner", "trainer" or "self_play_trainer".
    pub kind: String,
    /// One entry per learner.
    pub learners: Vec<LearnerMeta>,
    /// Present for trainer checkpoints.
    pub trainer: Option<TrainerMeta>,
    /// File name of the tensor file (next to the sidecar).
    pub tensors_file: String,
    /// Its size in bytes.
    pub tensors_bytes: u64,
    /// Its FNV-1a 64-bit hash, hex.
    pub tensors_fnv1a64: String,
}

/// `(json, safetensors)` paths of the checkpoint with stem `path` (any extension is replaced).
pub fn checkpoint_paths(path: &Path) -> (PathBuf, PathBuf) {
    (
        path.with_extension("json"),
        path.with_extension("safetensors"),
    )
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> RlError + '_ {
    move |source| RlError::Io {
        path: path.to_path_buf(),
        source,
    }
}

pub(crate) fn corrupt(path: &Path, reason: impl Into<String>) -> RlError {
    RlError::CorruptCheckpoint {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// [`crate::files::write_atomic`], its error naming `path`.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    crate::files::write_atomic(path, bytes).map_err(io_err(path))
}

/// A tensor to be written.
pub(crate) struct OwnedTensor {
    dtype: Dtype,
    shape: Vec<usize>,
    data: Vec<u8>,
}

pub(crate) fn f64_tensor(xs: Vec<f64>) -> OwnedTensor {
    OwnedTensor {
        dtype: Dtype::F64,
        shape: vec![xs.len()],
        data: xs.iter().flat_map(|x| x.to_le_bytes()).collect(),
    }
}

/// Each environment's opaque state as a byte tensor `vec_env.env.{i}.state`, and the episode
/// lengths so far, of a vectorised env's snapshot.
pub(crate) fn insert_env_states(set: &mut TensorSet, states: Vec<Vec<u8>>, ep_lens: &[u64]) {
    set.insert(
        "vec_env.ep_lens".into(),
        f64_tensor(ep_lens.iter().map(|&x| x as f64).collect()),
    );
    for (i, st) in states.into_iter().enumerate() {
        set.insert(
            format!("vec_env.env.{i}.state"),
            OwnedTensor {
                dtype: Dtype::U8,
                shape: vec![st.len()],
                data: st,
            },
        );
    }
}

pub(crate) fn f32_tensor(shape: Vec<usize>, xs: impl IntoIterator<Item = f32>) -> OwnedTensor {
    OwnedTensor {
        dtype: Dtype::F32,
        shape,
        data: xs.into_iter().flat_map(f32::to_le_bytes).collect(),
    }
}

/// Tensors collected for one file, then serialised.
#[derive(Default)]
pub(crate) struct TensorSet(BTreeMap<String, OwnedTensor>);

impl TensorSet {
    pub(crate) fn insert(&mut self, name: String, t: OwnedTensor) {
        self.0.insert(name, t);
    }
    fn serialize(&self) -> Vec<u8> {
        let views: Vec<(String, TensorView<'_>)> = self
            .0
            .iter()
            .map(|(k, t)| {
                (
                    k.clone(),
                    TensorView::new(t.dtype, t.shape.clone(), &t.data).expect("consistent tensor"),
                )
            })
            .collect();
        safetensors::serialize(views, &None).expect("serialising in-memory tensors cannot fail")
    }
}

/// The parameters of an MLP under CleanRL names (`{module}.{2l}.weight` `[out, in]`, `.bias`).
fn mlp_tensors(set: &mut TensorSet, prefix: &str, module: &str, mlp: &Mlp, flat: &[f32]) {
    for l in 0..mlp.num_layers() {
        let (i, o) = (mlp.sizes()[l], mlp.sizes()[l + 1]);
        let w = &flat[mlp.weight_range(l)];
        // [in, out] → PyTorch [out, in]
        let t = (0..o).flat_map(|r| (0..i).map(move |c| w[c * o + r]));
        set.insert(
            format!("{prefix}{module}.{}.weight", 2 * l),
            f32_tensor(vec![o, i], t),
        );
        set.insert(
            format!("{prefix}{module}.{}.bias", 2 * l),
            f32_tensor(vec![o], flat[mlp.bias_range(l)].iter().copied()),
        );
    }
}

/// The GRU's tensor names in a file (PyTorch `nn.GRU`'s, module `actor_gru`).
pub const GRU_TENSORS: [&str; 4] = [
    "actor_gru.weight_ih_l0",
    "actor_gru.weight_hh_l0",
    "actor_gru.bias_ih_l0",
    "actor_gru.bias_hh_l0",
];

/// Name of each env's rollout state of a recurrent learner, `[n_envs, hidden]`.
pub const GRU_ROLLOUT_HIDDEN: &str = "rollout.actor_gru_hidden";

/// `(range in the flat vector, rows, columns)` of each of [`GRU_TENSORS`] in this crate's
/// layout; the weights are stored `[in, 3·hidden]`, the transpose of the file's.
fn gru_parts(gru: &Gru) -> [(std::ops::Range<usize>, usize, usize); 4] {
    let (i, h) = (gru.input_dim(), gru.hidden_dim());
    [
        (gru.w_input_range(), i, 3 * h),
        (gru.w_hidden_range(), h, 3 * h),
        (gru.b_input_range(), 1, 3 * h),
        (gru.b_hidden_range(), 1, 3 * h),
    ]
}

/// A GRU's parameters (or a moment in their layout) under [`GRU_TENSORS`], prefixed.
fn gru_tensors(set: &mut TensorSet, prefix: &str, gru: &Gru, flat: &[f32]) {
    for (name, (range, rows, cols)) in GRU_TENSORS.iter().zip(gru_parts(gru)) {
        let p = &flat[range];
        let t = if rows == 1 {
            f32_tensor(vec![cols], p.iter().copied())
        } else {
            // [in, 3h] → PyTorch [3h, in]
            f32_tensor(
                vec![cols, rows],
                (0..cols).flat_map(|c| (0..rows).map(move |r| p[r * cols + c])),
            )
        };
        set.insert(format!("{prefix}{name}"), t);
    }
}

/// (name prefix, actor, critic, log-std) of one parameter-shaped group (weights or a moment).
type ParamGroup<'a> = (&'a str, &'a [f32], &'a [f32], &'a [f32]);

fn learner_tensors(set: &mut TensorSet, l: &PpoLearner, prefix: &str) {
    let ad = l.log_std.len();
    let groups: [ParamGroup<'_>; 3] = [
        ("", l.actor.params(), l.critic.params(), &l.log_std),
        (
            "adam.exp_avg.",
            &l.adam_actor.m,
            &l.adam_critic.m,
            &l.adam_log_std.m,
        ),
        (
            "adam.exp_avg_sq.",
            &l.adam_actor.v,
            &l.adam_critic.v,
            &l.adam_log_std.v,
        ),
    ];
    for (g, a, c, s) in groups {
        let p = format!("{prefix}{g}");
        mlp_tensors(set, &p, "actor_mean", &l.actor, a);
        mlp_tensors(set, &p, "critic", &l.critic, c);
        set.insert(
            format!("{p}actor_logstd"),
            f32_tensor(vec![1, ad], s.iter().copied()),
        );
    }
    if let Some(r) = &l.recurrent {
        for (g, flat) in [
            ("", r.gru.params()),
            ("adam.exp_avg.", &r.adam.m[..]),
            ("adam.exp_avg_sq.", &r.adam.v[..]),
        ] {
            gru_tensors(set, &format!("{prefix}{g}"), &r.gru, flat);
        }
        set.insert(
            format!("{prefix}{GRU_ROLLOUT_HIDDEN}"),
            f32_tensor(vec![l.n_envs, r.hidden_dim()], r.hidden.iter().copied()),
        );
    }
}

fn learner_meta(l: &PpoLearner, prefix: &str) -> LearnerMeta {
    LearnerMeta {
        prefix: prefix.into(),
        architecture: Architecture::of(&l.actor, &l.critic, l.gru()),
        observation_space: l.obs_space.clone(),
        action_space: l.action_space.clone(),
        config: l.config.clone(),
        n_envs: l.n_envs,
        num_timesteps: l.num_timesteps,
        num_updates: l.num_updates,
        adam_steps: l.adam_actor.t,
        rng: RngState::of(&l.rng),
        last_episode_starts: l.last_episode_starts.clone(),
    }
}

/// Write a checkpoint pair: tensors first, then the sidecar that vouches for them.
pub(crate) fn write_checkpoint(
    path: &Path,
    kind: &str,
    learners: &[(&PpoLearner, &str)],
    trainer: Option<(TrainerMeta, TensorSet)>,
) -> Result<()> {
    if !learners.iter().all(|(l, _)| l.buffer.is_empty()) {
        return Err(RlError::Space(
            "checkpoints are written between updates, not mid-rollout".into(),
        ));
    }
    let (json_path, st_path) = checkpoint_paths(path);
    let mut set = TensorSet::default();
    for (l, prefix) in learners {
        learner_tensors(&mut set, l, prefix);
    }
    let trainer_meta = trainer.map(|(m, extra)| {
        set.0.extend(extra.0);
        m
    });
    let bytes = set.serialize();
    let meta = CheckpointMeta {
        format: FORMAT.into(),
        version: VERSION,
        kind: kind.into(),
        learners: learners.iter().map(|(l, p)| learner_meta(l, p)).collect(),
        trainer: trainer_meta,
        tensors_file: st_path
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        tensors_bytes: bytes.len() as u64,
        tensors_fnv1a64: crate::files::content_hash([&bytes[..]]),
    };
    if let Some(dir) = json_path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    }
    write_atomic(&st_path, &bytes)?;
    let json = serde_json::to_vec_pretty(&meta).expect("metadata serialises");
    write_atomic(&json_path, &json)
}

/// A checkpoint read from disk and verified (format, version, size and checksum).
pub struct Checkpoint {
    /// The sidecar.
    pub meta: CheckpointMeta,
    pub(crate) path: PathBuf,
    bytes: Vec<u8>,
}

impl Checkpoint {
    /// Read and verify the pair at stem `path`.
    pub fn read(path: &Path) -> Result<Self> {
        let (json_path, st_path) = checkpoint_paths(path);
        let json = std::fs::read(&json_path).map_err(io_err(&json_path))?;
        let meta: CheckpointMeta = serde_json::from_slice(&json)
            .map_err(|e| corrupt(&json_path, format!("sidecar JSON: {e}")))?;
        if meta.format != FORMAT {
            return Err(corrupt(
                &json_path,
                format!("format is {:?}, expected {FORMAT:?}", meta.format),
            ));
        }
        if meta.version != VERSION {
            return Err(RlError::CheckpointMismatch {
                path: path.to_path_buf(),
                what: "format version",
                expected: VERSION.to_string(),
                found: meta.version.to_string(),
            });
        }
        let bytes = std::fs::read(&st_path).map_err(io_err(&st_path))?;
        if bytes.len() as u64 != meta.tensors_bytes {
            return Err(corrupt(
                &st_path,
                format!(
                    "{} bytes, sidecar says {} (truncated?)",
                    bytes.len(),
                    meta.tensors_bytes
                ),
            ));
        }
        let h = crate::files::content_hash([&bytes[..]]);
        if h != meta.tensors_fnv1a64 {
            return Err(corrupt(
                &st_path,
                format!(
                    "checksum {h} does not match sidecar {}",
                    meta.tensors_fnv1a64
                ),
            ));
        }
        SafeTensors::deserialize(&bytes)
            .map_err(|e| corrupt(&st_path, format!("safetensors: {e:?}")))?;
        Ok(Self {
            meta,
            path: path.to_path_buf(),
            bytes,
        })
    }

    pub(crate) fn tensors(&self) -> SafeTensors<'_> {
        SafeTensors::deserialize(&self.bytes).expect("verified in read")
    }

    pub(crate) fn st_path(&self) -> PathBuf {
        checkpoint_paths(&self.path).1
    }

    pub(crate) fn get(
        &self,
        st: &SafeTensors<'_>,
        name: &str,
        dtype: Dtype,
        shape: &[usize],
    ) -> Result<Vec<u8>> {
        let t = st
            .tensor(name)
            .map_err(|_| corrupt(&self.st_path(), format!("missing tensor {name:?}")))?;
        if t.dtype() != dtype || t.shape() != shape {
            return Err(corrupt(
                &self.st_path(),
                format!(
                    "tensor {name:?} is {:?} {:?}, expected {dtype:?} {shape:?}",
                    t.dtype(),
                    t.shape()
                ),
            ));
        }
        Ok(t.data().to_vec())
    }

    pub(crate) fn get_f32(
        &self,
        st: &SafeTensors<'_>,
        name: &str,
        shape: &[usize],
    ) -> Result<Vec<f32>> {
        let d = self.get(st, name, Dtype::F32, shape)?;
        Ok(d.chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes")))
            .collect())
    }

    pub(crate) fn get_f64(
        &self,
        st: &SafeTensors<'_>,
        name: &str,
        shape: &[usize],
    ) -> Result<Vec<f64>> {
        let d = self.get(st, name, Dtype::F64, shape)?;
        Ok(d.chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect())
    }

    /// Read a GRU's flat parameters (or a moment; this crate's layout) from [`GRU_TENSORS`].
    fn read_gru(&self, st: &SafeTensors<'_>, prefix: &str, shape_of: &Gru) -> Result<Vec<f32>> {
        let mut flat = vec![0.0f32; shape_of.num_params()];
        for (name, (range, rows, cols)) in GRU_TENSORS.iter().zip(gru_parts(shape_of)) {
            let name = format!("{prefix}{name}");
            if rows == 1 {
                flat[range].copy_from_slice(&self.get_f32(st, &name, &[cols])?);
                continue;
            }
            let w = self.get_f32(st, &name, &[cols, rows])?;
            let dst = &mut flat[range];
            for c in 0..cols {
                for r in 0..rows {
                    dst[r * cols + c] = w[c * rows + r];
                }
            }
        }
        Ok(flat)
    }

    /// Read an MLP's flat parameters (this crate's layout) from CleanRL-named tensors.
    fn read_mlp(
        &self,
        st: &SafeTensors<'_>,
        prefix: &str,
        module: &str,
        shape_of: &Mlp,
    ) -> Result<Vec<f32>> {
        let mut flat = vec![0.0f32; shape_of.num_params()];
        for l in 0..shape_of.num_layers() {
            let (i, o) = (shape_of.sizes()[l], shape_of.sizes()[l + 1]);
            let w = self.get_f32(st, &format!("{prefix}{module}.{}.weight", 2 * l), &[o, i])?;
            let wr = shape_of.weight_range(l);
            for r in 0..o {
                for c in 0..i {
                    flat[wr.start + c * o + r] = w[r * i + c];
                }
            }
            let b = self.get_f32(st, &format!("{prefix}{module}.{}.bias", 2 * l), &[o])?;
            flat[shape_of.bias_range(l)].copy_from_slice(&b);
        }
        Ok(flat)
    }

    pub(crate) fn learner_meta(&self, index: usize) -> Result<&LearnerMeta> {
        self.meta
            .learners
            .get(index)
            .ok_or_else(|| RlError::CheckpointMismatch {
                path: self.path.clone(),
                what: "number of learners",
                expected: format!("at least {}", index + 1),
                found: self.meta.learners.len().to_string(),
            })
    }

    fn check_arch(&self, m: &LearnerMeta) -> Result<()> {
        let od = m.observation_space.dim();
        let ad = m.action_space.dim();
        let a = &m.architecture;
        // A recurrent actor's MLP reads the GRU's state; the GRU, the observation.
        let actor_in = match (&a.gru, &m.config.recurrent) {
            (None, None) => Some(od),
            (Some(g), Some(r)) if g.input == od && g.hidden == r.hidden => Some(g.hidden),
            _ => None,
        };
        let ok = actor_in.is_some()
            && a.actor.first() == actor_in.as_ref()
            && a.actor.last() == Some(&ad)
            && a.critic.first() == Some(&od)
            && a.critic.last() == Some(&1)
            && a.actor[1..a.actor.len() - 1] == m.config.actor_hidden[..]
            && a.critic[1..a.critic.len() - 1] == m.config.critic_hidden[..]
            && a.activation == "tanh";
        if ok {
            Ok(())
        } else {
            Err(corrupt(
                &self.path,
                "architecture in the sidecar is inconsistent with its spaces and config",
            ))
        }
    }

    /// The full learner `index` (weights, Adam, RNG, counters), exactly as saved.
    pub fn learner(&self, index: usize) -> Result<PpoLearner> {
        let m = self.learner_meta(index)?;
        self.check_arch(m)?;
        let mut l = PpoLearner::new(
            m.config.clone(),
            m.observation_space.clone(),
            m.action_space.clone(),
            m.n_envs,
        )
        .map_err(|e| corrupt(&self.path, format!("learner {index}: {e}")))?;
        let st = self.tensors();
        let ad = m.action_space.dim();
        let p = &m.prefix;
        let read_group = |g: &str, l: &PpoLearner| -> Result<(Vec<f32>, Vec<f32>, Vec<f32>)> {
            let pre = format!("{p}{g}");
            Ok((
                self.read_mlp(&st, &pre, "actor_mean", &l.actor)?,
                self.read_mlp(&st, &pre, "critic", &l.critic)?,
                self.get_f32(&st, &format!("{pre}actor_logstd"), &[1, ad])?,
            ))
        };
        let (wa, wc, ls) = read_group("", &l)?;
        let (ma, mc, ms) = read_group("adam.exp_avg.", &l)?;
        let (va, vc, vs) = read_group("adam.exp_avg_sq.", &l)?;
        let gru = match &l.recurrent {
            None => None,
            Some(r) => Some([
                self.read_gru(&st, p, &r.gru)?,
                self.read_gru(&st, &format!("{p}adam.exp_avg."), &r.gru)?,
                self.read_gru(&st, &format!("{p}adam.exp_avg_sq."), &r.gru)?,
                self.get_f32(
                    &st,
                    &format!("{p}{GRU_ROLLOUT_HIDDEN}"),
                    &[m.n_envs, r.hidden_dim()],
                )?,
            ]),
        };
        let rng = m.rng.rng();
        if m.last_episode_starts.len() != m.n_envs {
            return Err(corrupt(
                &self.path,
                "last_episode_starts length differs from n_envs",
            ));
        }
        l.actor.params_mut().copy_from_slice(&wa);
        l.critic.params_mut().copy_from_slice(&wc);
        l.log_std.copy_from_slice(&ls);
        (l.adam_actor.m, l.adam_critic.m, l.adam_log_std.m) = (ma, mc, ms);
        (l.adam_actor.v, l.adam_critic.v, l.adam_log_std.v) = (va, vc, vs);
        l.adam_actor.t = m.adam_steps;
        l.adam_critic.t = m.adam_steps;
        l.adam_log_std.t = m.adam_steps;
        if let (Some(r), Some([w, mo, v, hidden])) = (&mut l.recurrent, gru) {
            r.gru.params_mut().copy_from_slice(&w);
            (r.adam.m, r.adam.v, r.adam.t) = (mo, v, m.adam_steps);
            r.hidden = hidden;
        }
        l.rng = rng;
        l.num_timesteps = m.num_timesteps;
        l.num_updates = m.num_updates;
        l.last_episode_starts = m.last_episode_starts.clone();
        Ok(l)
    }

    /// Learner `index` as a [`FrozenPolicy`] (weights only).
    pub fn frozen(&self, index: usize) -> Result<FrozenPolicy> {
        let l = self.learner(index)?;
        Ok(FrozenPolicy::from_learner(&l))
    }
}

pub(crate) fn mismatch(
    path: &Path,
    what: &'static str,
    expected: impl std::fmt::Debug,
    found: impl std::fmt::Debug,
) -> RlError {
    RlError::CheckpointMismatch {
        path: path.to_path_buf(),
        what,
        expected: format!("{expected:?}"),
        found: format!("{found:?}"),
    }
}

/// Error unless learner `m` of a checkpoint has these spaces.
pub(crate) fn check_spaces(
    path: &Path,
    m: &LearnerMeta,
    obs: &BoxSpace,
    act: &BoxSpace,
) -> Result<()> {
    if &m.observation_space != obs {
        return Err(mismatch(
            path,
            "observation space",
            obs,
            &m.observation_space,
        ));
    }
    if &m.action_space != act {
        return Err(mismatch(path, "action space", act, &m.action_space));
    }
    Ok(())
}

impl PpoLearner {
    /// Save this learner (weights, Adam state, RNG, counters, config) at stem `path`
    /// (`path.safetensors` + `path.json`). Only between updates (empty buffer).
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        write_checkpoint(path.as_ref(), "learner", &[(self, "")], None)
    }

    /// Load the complete learner saved at `path` (the first, if the file holds several).
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        Checkpoint::read(path.as_ref())?.learner(0)
    }

    /// Replace this learner's weights and log-std (and a recurrent actor's GRU) with learner
    /// `index` of the checkpoint at `path` (a warm start: Adam state, RNG, counters and the
    /// rollout states are kept). Errors if the architecture or spaces differ.
    pub fn load_weights(&mut self, path: impl AsRef<Path>, index: usize) -> Result<()> {
        let path = path.as_ref();
        let ck = Checkpoint::read(path)?;
        let m = ck.learner_meta(index)?;
        let arch = Architecture::of(&self.actor, &self.critic, self.gru());
        if m.architecture != arch {
            let a = &m.architecture;
            // Feed-forward on both sides: the message as before the recurrent actor.
            return Err(if arch.gru.is_none() && a.gru.is_none() {
                mismatch(
                    path,
                    "architecture",
                    (&arch.actor, &arch.critic),
                    (&a.actor, &a.critic),
                )
            } else {
                mismatch(
                    path,
                    "architecture",
                    (&arch.actor, &arch.critic, &arch.gru),
                    (&a.actor, &a.critic, &a.gru),
                )
            });
        }
        check_spaces(path, m, &self.obs_space, &self.action_space)?;
        let other = ck.learner(index)?;
        self.actor = other.actor;
        self.critic = other.critic;
        self.log_std = other.log_std;
        if let (Some(mine), Some(theirs)) = (&mut self.recurrent, other.recurrent) {
            mine.gru = theirs.gru;
        }
        Ok(())
    }
}

impl FrozenPolicy {
    /// Load the (first) policy of the checkpoint at stem `path` for inference.
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        Checkpoint::read(path.as_ref())?.frozen(0)
    }

    /// Load learner `index` (e.g. 1 for the second Self-Play agent) for inference.
    pub fn load_player(path: impl AsRef<Path>, index: usize) -> Result<Self> {
        Checkpoint::read(path.as_ref())?.frozen(index)
    }

    /// Save the policy's networks as a learner checkpoint (fresh Adam state, stream-0 RNG), so
    /// it can be loaded again with [`FrozenPolicy::load`] or warm-started. A recurrent
    /// policy's GRU is saved with it (under [`GRU_TENSORS`]; `config.recurrent` takes its
    /// width, and its `seq_len`, or the default, is kept); its state is not.
    pub fn save(&self, path: impl AsRef<Path>, config: &PpoConfig) -> Result<()> {
        let mut cfg = config.clone();
        cfg.actor_hidden = self.actor.sizes()[1..self.actor.num_layers()].to_vec();
        cfg.critic_hidden = self.critic.sizes()[1..self.critic.num_layers()].to_vec();
        cfg.n_steps = cfg.n_steps.max(cfg.batch_size);
        cfg.recurrent = self.gru().map(|g| crate::config::RecurrentConfig {
            hidden: g.hidden_dim(),
            ..cfg.recurrent.clone().unwrap_or_default()
        });
        let mut l = PpoLearner::new(cfg, self.obs_space.clone(), self.action_space.clone(), 1)?;
        l.actor = self.actor.clone();
        l.critic = self.critic.clone();
        l.log_std = self.log_std.clone();
        if let (Some(r), Some(g)) = (&mut l.recurrent, self.gru()) {
            r.gru = g.clone();
        }
        l.save(path)
    }
}

impl Checkpoint {
    /// The length of tensor `name` along its first axis.
    pub(crate) fn len_of(&self, st: &SafeTensors<'_>, name: &str) -> Result<usize> {
        st.tensor(name)
            .map(|x| x.shape().first().copied().unwrap_or(0))
            .map_err(|_| corrupt(&self.st_path(), format!("missing tensor {name:?}")))
    }
}
