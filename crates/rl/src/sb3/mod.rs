//! Import a Stable-Baselines3 PPO `MlpPolicy` from its `.zip`, without Python: the
//! actor-critic's weights into windarena's [`Mlp`]s, as a [`FrozenPolicy`] whose deterministic
//! action is SB3's `predict(deterministic=True)` (the Gaussian mean clipped to the action box).
//!
//! What can be imported is what windarena's network is: an `ActorCriticPolicy` with the flatten
//! features extractor, tanh activations, separate actor and critic layers (SB3's layout since
//! 1.8), a state-independent Gaussian (no gSDE, no squashing), 1-D Box observations and
//! actions. Everything else is refused by [`RlError::Import`] naming what cannot be imported.
//!
//! The `.zip` (SB3's `save_to_zip_file`) holds `data`, a JSON of the model's attributes (the
//! spaces and policy keywords readable, the rest pickled), and `policy.pth`, the policy's
//! `state_dict()` as `torch.save` writes it: a zip of a pickle (`pickle`) naming each tensor's
//! storage and the storages' raw little-endian bytes.

mod pickle;

use crate::{FrozenPolicy, Mlp, Result, RlError};
use gym::BoxSpace;
use serde_json::Value as Json;
use std::collections::BTreeMap;
use std::io::{Cursor, Read, Seek};
use std::path::Path;

/// Read the Stable-Baselines3 PPO model at `path` into a [`FrozenPolicy`].
pub fn import_ppo(path: &Path) -> Result<FrozenPolicy> {
    let err = |what: String| RlError::Import {
        path: path.to_path_buf(),
        what,
    };
    let file = std::fs::File::open(path).map_err(|source| RlError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| {
        err(format!(
            "not a Stable-Baselines3 model (not a zip archive: {e})"
        ))
    })?;
    let data =
        entry(&mut zip, "data").map_err(|e| err(format!("not a Stable-Baselines3 model ({e})")))?;
    let data: Json =
        serde_json::from_slice(&data).map_err(|e| err(format!("its `data` is not JSON ({e})")))?;
    let (obs_space, action_space) = check_data(&data).map_err(err)?;
    let pth = entry(&mut zip, "policy.pth").map_err(err)?;
    let tensors = state_dict(&pth).map_err(|e| err(format!("policy.pth: {e}")))?;
    build(tensors, obs_space, action_space).map_err(err)
}

/// The bytes of the archive's entry `name`.
fn entry<R: Read + Seek>(zip: &mut zip::ZipArchive<R>, name: &str) -> Result<Vec<u8>, String> {
    let mut f = zip
        .by_name(name)
        .map_err(|e| format!("no `{name}` in the archive: {e}"))?;
    let mut out = Vec::with_capacity(f.size() as usize);
    f.read_to_end(&mut out)
        .map_err(|e| format!("cannot read `{name}`: {e}"))?;
    Ok(out)
}

/// Check the model's attributes (policy class, gSDE, activation, extractor, spaces) and read
/// its observation and action boxes.
fn check_data(data: &Json) -> Result<(BoxSpace, BoxSpace), String> {
    let class = &data["policy_class"];
    let init = class["__init__"].as_str().unwrap_or("");
    if !init.starts_with("<function ActorCriticPolicy.__init__") {
        let name = init
            .strip_prefix("<function ")
            .and_then(|s| s.split('.').next())
            .unwrap_or("an unknown class");
        return Err(format!(
            "its policy is {name}, not an ActorCriticPolicy (MlpPolicy): windarena's network is an MLP on a flat observation"
        ));
    }
    if data["use_sde"].as_bool() == Some(true) {
        return Err(
            "it uses gSDE; windarena's policy is a plain Gaussian with a state-independent log-std"
                .into(),
        );
    }
    let kw = &data["policy_kwargs"];
    if let Some(a) = kw.get("activation_fn") {
        let a = a.as_str().unwrap_or("");
        if !a.contains(".Tanh'") {
            return Err(format!(
                "its activation is {a}; windarena's MLP is tanh only"
            ));
        }
    }
    if kw["squash_output"].as_bool() == Some(true) {
        return Err("its actions are squashed; windarena's policy is a plain Gaussian".into());
    }
    for key in ["features_extractor_class", "pi_features_extractor_class"] {
        if let Some(c) = kw.get(key) {
            let c = c.as_str().unwrap_or("");
            if !c.contains("FlattenExtractor") {
                return Err(format!(
                    "its features extractor is {c}; windarena's network is an MLP on a flat observation"
                ));
            }
        }
    }
    Ok((
        space(&data["observation_space"], "observation")?,
        space(&data["action_space"], "action")?,
    ))
}

/// A 1-D Box from SB3's readable form of it (`low` and `high` as NumPy prints them).
fn space(s: &Json, what: &str) -> Result<BoxSpace, String> {
    let ty = s[":type:"].as_str().unwrap_or("an unknown space");
    if !ty.ends_with("spaces.box.Box'>") {
        return Err(format!(
            "its {what} space is {ty}, not a Box (windarena's {what}s are real vectors)"
        ));
    }
    let shape: Vec<u64> = s["_shape"]
        .as_array()
        .map(|a| a.iter().filter_map(Json::as_u64).collect())
        .unwrap_or_default();
    if shape.len() != 1 {
        return Err(format!(
            "its {what} space has shape {shape:?}, not one dimension"
        ));
    }
    let n = shape[0] as usize;
    let bound = |key: &str| -> Result<Vec<f32>, String> {
        let text = s[key].as_str().unwrap_or("");
        if text.contains("...") {
            return Err(format!("its {what} space's `{key}` is stored abbreviated"));
        }
        let v = text
            .trim()
            .trim_start_matches('[')
            .trim_end_matches(']')
            .split_whitespace()
            .map(|t| t.parse::<f32>())
            .collect::<Result<Vec<f32>, _>>()
            .map_err(|_| format!("its {what} space's `{key}` is not a list of numbers"))?;
        if v.len() != n {
            return Err(format!(
                "its {what} space's `{key}` has {} entries for shape [{n}]",
                v.len()
            ));
        }
        Ok(v)
    };
    let (low, high) = (bound("low")?, bound("high")?);
    if low
        .iter()
        .zip(&high)
        .any(|(l, h)| l > h || l.is_nan() || h.is_nan())
    {
        return Err(format!("its {what} space has low > high"));
    }
    Ok(BoxSpace::new(low, high))
}

/// A tensor of the state dict: its shape and values (row-major).
struct Array {
    shape: Vec<usize>,
    values: Vec<f32>,
}

/// The tensors of a `torch.save`d state dict, by name.
fn state_dict(pth: &[u8]) -> Result<BTreeMap<String, Array>, String> {
    let mut zip = zip::ZipArchive::new(Cursor::new(pth))
        .map_err(|e| format!("not a torch archive ({e}); saved by a PyTorch older than 1.6?"))?;
    let pkl = zip
        .file_names()
        .find(|n| n.ends_with("/data.pkl"))
        .ok_or("no data.pkl")?
        .to_string();
    let prefix = pkl.trim_end_matches("data.pkl").to_string();
    if let Ok(order) = entry(&mut zip, &format!("{prefix}byteorder")) {
        if order != b"little" {
            return Err(format!(
                "tensors are stored {}-endian",
                String::from_utf8_lossy(&order)
            ));
        }
    }
    let root = pickle::load(&entry(&mut zip, &pkl)?).map_err(|e| format!("data.pkl: {e}"))?;
    let pickle::Value::Dict(items) = root else {
        return Err("data.pkl is not a state dict".into());
    };
    let mut out = BTreeMap::new();
    for (k, v) in items {
        let (pickle::Value::Str(name), pickle::Value::Tensor(t)) = (k, v) else {
            return Err("data.pkl holds something other than named tensors".into());
        };
        if t.dtype != "FloatStorage" {
            return Err(format!(
                "tensor {name} is a {}, not float32",
                t.dtype.trim_end_matches("Storage")
            ));
        }
        let n: usize = t.size.iter().product();
        // Row-major strides of the shape: anything else (a view, a transpose) is refused.
        let mut want = vec![1usize; t.size.len()];
        for d in (0..t.size.len().saturating_sub(1)).rev() {
            want[d] = want[d + 1] * t.size[d + 1];
        }
        if n > 1 && t.stride != want {
            return Err(format!("tensor {name} is not contiguous"));
        }
        let bytes = entry(&mut zip, &format!("{prefix}data/{}", t.storage))?;
        let (start, end) = (4 * t.offset, 4 * (t.offset + n));
        if end > bytes.len() {
            return Err(format!("tensor {name} runs past its storage"));
        }
        let values = bytes[start..end]
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
            .collect();
        out.insert(
            name,
            Array {
                shape: t.size,
                values,
            },
        );
    }
    Ok(out)
}

/// The policy from its tensors: `mlp_extractor.{policy,value}_net.<i>` then `action_net` and
/// `value_net`, and `log_std`; any other parameter has no place in windarena's network.
fn build(
    mut t: BTreeMap<String, Array>,
    obs_space: BoxSpace,
    action_space: BoxSpace,
) -> Result<FrozenPolicy, String> {
    if t.keys().any(|k| k.starts_with("mlp_extractor.shared_net")) {
        return Err(
            "its actor and critic share layers (SB3 before 1.8); windarena's are separate".into(),
        );
    }
    let mut take_net = |body: &str, head: &str, what: &str| -> Result<Mlp, String> {
        // Linear layers at the even indices of the Sequential, a tanh after each.
        let prefix = format!("mlp_extractor.{body}.");
        let mut idx: Vec<usize> = t
            .keys()
            .filter_map(|k| k.strip_prefix(&prefix))
            .filter_map(|k| k.split('.').next()?.parse().ok())
            .collect();
        idx.sort_unstable();
        idx.dedup();
        if idx.iter().enumerate().any(|(j, &i)| i != 2 * j) {
            return Err(format!(
                "{what}'s layers are at positions {idx:?} of its Sequential, not 0, 2, 4, … (one activation after each linear layer)"
            ));
        }
        let mut layers = vec![];
        for i in idx {
            layers.push(linear(&mut t, &format!("{prefix}{i}"), what)?);
        }
        layers.push(linear(&mut t, head, what)?);
        let mut sizes = vec![layers[0].0.shape[1]];
        for (l, (w, _)) in layers.iter().enumerate() {
            if w.shape[1] != sizes[l] {
                return Err(format!(
                    "{what} layer {l} takes {} inputs after a layer of {}",
                    w.shape[1], sizes[l]
                ));
            }
            sizes.push(w.shape[0]);
        }
        let mut m = Mlp::zeros(&sizes);
        for (l, (w, b)) in layers.iter().enumerate() {
            let (o, i) = (w.shape[0], w.shape[1]);
            // windarena stores W column by column of the output (in × out): W[c·o + r] = w[r][c].
            let dst = m.weight_mut(l);
            for r in 0..o {
                for c in 0..i {
                    dst[c * o + r] = w.values[r * i + c];
                }
            }
            m.bias_mut(l).copy_from_slice(&b.values);
        }
        Ok(m)
    };
    let actor = take_net("policy_net", "action_net", "the actor")?;
    let critic = take_net("value_net", "value_net", "the critic")?;
    let log_std = t
        .remove("log_std")
        .ok_or("no log_std (not a Gaussian policy)")?;
    if log_std.shape.len() != 1 {
        return Err(format!(
            "its log_std has shape {:?}, not one entry per action",
            log_std.shape
        ));
    }
    if let Some(k) = t.keys().next() {
        return Err(format!(
            "it has parameters windarena's network has no place for ({k}, …): a features extractor or another head"
        ));
    }
    if actor.input_dim() != obs_space.dim() {
        return Err(format!(
            "its actor reads {} entries, its observation space has {}",
            actor.input_dim(),
            obs_space.dim()
        ));
    }
    FrozenPolicy::new(actor, critic, log_std.values, obs_space, action_space)
        .map_err(|e| e.to_string())
}

/// `name.weight` (out × in) and `name.bias` (out), removed from `t`.
fn linear(
    t: &mut BTreeMap<String, Array>,
    name: &str,
    what: &str,
) -> Result<(Array, Array), String> {
    let w = t
        .remove(&format!("{name}.weight"))
        .ok_or_else(|| format!("{what} has no {name}.weight"))?;
    let b = t
        .remove(&format!("{name}.bias"))
        .ok_or_else(|| format!("{what} has no {name}.bias"))?;
    if w.shape.len() != 2 || b.shape != [w.shape[0]] {
        return Err(format!(
            "{name}: weight {:?} and bias {:?} are not a linear layer's",
            w.shape, b.shape
        ));
    }
    Ok((w, b))
}
