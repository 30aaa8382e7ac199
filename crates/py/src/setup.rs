//! From Python arguments to the environment's inputs: the TOML configuration (a file, TOML
//! text or a dict, plus keyword overrides), the layout, the turbine and the sensor-error
//! model. Every error is a `ValueError` (or `FileNotFoundError`) with the Rust message.

use env::{Adversarial, Clean, EnvConfig, ErrorModel, PolicyAdversary, Procedural};
use physics::{Layout, Turbine};
use pyo3::exceptions::{PyFileNotFoundError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use rl::{BoxSpace, FrozenPolicy};
use std::path::{Path, PathBuf};

/// A `ValueError` carrying `e`'s message.
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A `ValueError` carrying `e`'s message with its causes (`{:#}`: an `anyhow` error's chain,
/// which names the file or directory at fault).
pub fn chain_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{e:#}"))
}

/// A configuration as it is read from Python: the TOML table of its keys, and the dotted keys
/// it sets to None (`null` in the JSON the project writes, for an unset optional key such as
/// `twin.dwm.particles_per_turbine`), which TOML cannot hold.
#[derive(Default)]
struct ConfigTree {
    table: toml::Table,
    nulls: Vec<String>,
}

impl ConfigTree {
    /// Lay `other` over this tree: its values replace and its tables merge key by key; its
    /// nulls remove what they name and stay nulls.
    fn overlay(&mut self, other: ConfigTree) {
        let mut set = vec![];
        leaf_keys("", &other.table, &mut set);
        self.nulls
            .retain(|n| !set.iter().any(|k| covers(k, n) || covers(n, k)));
        for (k, v) in other.table {
            merge(&mut self.table, &k, v);
        }
        for n in other.nulls {
            remove_dotted(&mut self.table, &n);
            self.nulls.retain(|m| !covers(&n, m));
            self.nulls.push(n);
        }
    }
}

/// The dotted keys of the values (not tables) in `t`, under `prefix`.
fn leaf_keys(prefix: &str, t: &toml::Table, out: &mut Vec<String>) {
    for (k, v) in t {
        let full = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(sub) => leaf_keys(&full, sub, out),
            _ => out.push(full),
        }
    }
}

/// Whether setting `key` also sets dotted key `other` (it is `key` or lies under it).
fn covers(key: &str, other: &str) -> bool {
    other == key || other.starts_with(&format!("{key}."))
}

/// A Python value as a TOML value (dict → table, list/tuple → array, bool, int, float, str);
/// `None` for Python's None (recorded in `nulls` by the caller).
fn to_toml(
    key: &str,
    v: &Bound<'_, PyAny>,
    nulls: &mut Vec<String>,
) -> PyResult<Option<toml::Value>> {
    if v.is_none() {
        nulls.push(key.to_string());
        return Ok(None);
    }
    if v.is_instance_of::<PyBool>() {
        return Ok(Some(toml::Value::Boolean(v.extract()?)));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(Some(toml::Value::Integer(v.extract()?)));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(Some(toml::Value::Float(v.extract()?)));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(Some(toml::Value::String(v.extract()?)));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(Some(toml::Value::Table(dict_to_tree(key, d, nulls)?)));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() || v.hasattr("tolist")? {
        // numpy arrays and scalars come in through tolist().
        let v = if v.hasattr("tolist")? {
            v.call_method0("tolist")?
        } else {
            v.clone()
        };
        if !(v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>()) {
            return to_toml(key, &v, nulls);
        }
        let mut items = vec![];
        for x in v.try_iter()? {
            let item = to_toml(key, &x?, &mut vec![])?.ok_or_else(|| {
                PyTypeError::new_err(format!(
                    "configuration key `{key}`: a list cannot hold None"
                ))
            })?;
            items.push(item);
        }
        return Ok(Some(toml::Value::Array(items)));
    }
    Err(PyTypeError::new_err(format!(
        "configuration key `{key}`: cannot use a value of type {} (use numbers, strings, lists or dicts)",
        v.get_type().name()?
    )))
}

/// A dict as a TOML table, its None values recorded in `nulls` by their full dotted key;
/// dotted keys (`"inflow.ws"`) open nested tables.
fn dict_to_tree(
    prefix: &str,
    d: &Bound<'_, PyDict>,
    nulls: &mut Vec<String>,
) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let k: String = k
            .extract()
            .map_err(|_| PyTypeError::new_err("configuration keys must be strings"))?;
        let full = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        if let Some(value) = to_toml(&full, &v, nulls)? {
            set_dotted(&mut t, &k, value);
        }
    }
    Ok(t)
}

/// A dict as a [`ConfigTree`].
fn dict_tree(d: &Bound<'_, PyDict>) -> PyResult<ConfigTree> {
    let mut nulls = vec![];
    let table = dict_to_tree("", d, &mut nulls)?;
    Ok(ConfigTree { table, nulls })
}

/// Set `key` (dotted for nested tables) in `t`, merging tables into tables.
fn set_dotted(t: &mut toml::Table, key: &str, value: toml::Value) {
    let mut parts = key.split('.').peekable();
    let mut cur = t;
    while let Some(p) = parts.next() {
        if parts.peek().is_none() {
            merge(cur, p, value);
            return;
        }
        let entry = cur
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if !entry.is_table() {
            *entry = toml::Value::Table(toml::Table::new());
        }
        cur = entry.as_table_mut().expect("a table");
    }
}

/// Remove dotted `key` from `t` if it is there.
fn remove_dotted(t: &mut toml::Table, key: &str) {
    match key.split_once('.') {
        None => {
            t.remove(key);
        }
        Some((head, rest)) => {
            if let Some(toml::Value::Table(sub)) = t.get_mut(head) {
                remove_dotted(sub, rest);
            }
        }
    }
}

/// Put `value` at `key` of `t`; a table merges key by key into an existing table.
fn merge(t: &mut toml::Table, key: &str, value: toml::Value) {
    match (t.get_mut(key), value) {
        (Some(toml::Value::Table(old)), toml::Value::Table(new)) => {
            for (k, v) in new {
                merge(old, &k, v);
            }
        }
        (_, v) => {
            t.insert(key.to_string(), v);
        }
    }
}

/// The environment configuration from `config` (None; a path to a TOML or JSON file; TOML or
/// JSON text; a dict) with `overrides` (keys as in the TOML, dotted or nested) applied on top.
/// The defaults are the paper's; unknown keys and bad values are a `ValueError` naming the
/// key. None (JSON's `null`) is an unset optional key, so any configuration the project writes
/// reads back as it is: a manifest's `config.env`, `FarmEnv.config_toml`.
pub fn env_config(
    py: Python<'_>,
    config: Option<&Bound<'_, PyAny>>,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<EnvConfig> {
    let base = match config {
        None => ConfigTree::default(),
        Some(c) if c.is_none() => ConfigTree::default(),
        Some(c) => config_tree(py, c)?,
    };
    resolve(base, overrides)
}

/// `base` (a run's recorded settings) with `overrides` applied on top, checked as
/// [`env_config`] checks a configuration.
pub fn env_config_over(
    base: &EnvConfig,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<EnvConfig> {
    let toml::Value::Table(table) = toml::Value::try_from(base)
        .map_err(|e| value_error(format!("the run's configuration: {e}")))?
    else {
        unreachable!("a configuration serialises as a table")
    };
    resolve(
        ConfigTree {
            table,
            nulls: vec![],
        },
        overrides,
    )
}

/// The configuration `config` as a tree: a dict, or the TOML or JSON text of a file or string.
fn config_tree(py: Python<'_>, c: &Bound<'_, PyAny>) -> PyResult<ConfigTree> {
    if let Ok(d) = c.cast::<PyDict>() {
        return dict_tree(d);
    }
    let Some(text) = config_text(c)? else {
        return Err(PyTypeError::new_err(
            "config must be None, a dict, TOML or JSON text, or the path of a TOML or JSON file",
        ));
    };
    if text.trim_start().starts_with('{') {
        // JSON (no TOML document starts with a brace): read by Python's json, then as a dict.
        let parsed = py
            .import("json")?
            .call_method1("loads", (text,))
            .map_err(|e| value_error(format!("invalid configuration: not valid JSON: {e}")))?;
        let d = parsed
            .cast::<PyDict>()
            .map_err(|_| value_error("invalid configuration: the JSON is not an object"))?;
        return dict_tree(d);
    }
    let table = text
        .parse::<toml::Table>()
        .map_err(|e| value_error(format!("invalid configuration: {e}")))?;
    Ok(ConfigTree {
        table,
        nulls: vec![],
    })
}

/// `base` with `overrides` laid over it, as a checked configuration. The TOML keys are read
/// by the TOML deserializer, whose errors name the key; then each null is set in the JSON
/// form of the result and read by serde's JSON rules (null is `None` for an optional key,
/// an error naming the key for any other or for an unknown one).
fn resolve(mut tree: ConfigTree, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<EnvConfig> {
    if let Some(o) = overrides {
        tree.overlay(dict_tree(o)?);
    }
    let mut config: EnvConfig = toml::Value::Table(tree.table)
        .try_into()
        .map_err(|e| value_error(format!("invalid configuration: {e}")))?;
    if !tree.nulls.is_empty() {
        let mut json = serde_json::to_value(&config).map_err(value_error)?;
        for key in &tree.nulls {
            let bad = |e: &dyn std::fmt::Display| {
                value_error(format!(
                    "invalid configuration: {e}\nin `{key}` (set to None)"
                ))
            };
            set_json_null(&mut json, key).map_err(|e| bad(&e))?;
            config = serde_json::from_value(json.clone()).map_err(|e| bad(&e))?;
        }
    }
    config.validate().map_err(value_error)?;
    Ok(config)
}

/// Set dotted `key` of JSON object `v` to null, opening the objects on its way.
fn set_json_null(v: &mut serde_json::Value, key: &str) -> Result<(), String> {
    let mut cur = v;
    let mut parts = key.split('.').peekable();
    while let Some(p) = parts.next() {
        let obj = cur
            .as_object_mut()
            .ok_or_else(|| format!("`{p}` lies under a key that is not a table"))?;
        if parts.peek().is_none() {
            obj.insert(p.to_string(), serde_json::Value::Null);
            return Ok(());
        }
        cur = obj
            .entry(p.to_string())
            .or_insert_with(|| serde_json::Value::Object(Default::default()));
    }
    Ok(())
}

/// TOML or JSON text from a path (str ending in `.toml` or `.json`, an existing file, or an
/// os.PathLike) or the text itself; `None` if `c` is neither.
fn config_text(c: &Bound<'_, PyAny>) -> PyResult<Option<String>> {
    let path: Option<PathBuf> = if let Ok(s) = c.extract::<String>() {
        let p = PathBuf::from(&s);
        (s.ends_with(".toml") || s.ends_with(".json") || (!s.contains('\n') && p.is_file()))
            .then_some(p)
    } else if c.hasattr("__fspath__")? {
        Some(c.call_method0("__fspath__")?.extract::<String>()?.into())
    } else {
        return Ok(None);
    };
    match path {
        Some(p) => std::fs::read_to_string(&p).map(Some).map_err(|e| {
            PyFileNotFoundError::new_err(format!(
                "cannot read the configuration file {}: {e}",
                p.display()
            ))
        }),
        None => Ok(Some(c.extract()?)),
    }
}

/// The turbine: None for the Vestas V80, or a TOML/CSV file (see the README).
pub fn turbine(spec: Option<&Bound<'_, PyAny>>) -> PyResult<Turbine> {
    match spec {
        None => Ok(Turbine::v80()),
        Some(s) if s.is_none() => Ok(Turbine::v80()),
        Some(s) => {
            let p = fspath(s)?;
            Turbine::load(&p).map_err(|e| value_error(format!("turbine: {e}")))
        }
    }
}

/// A str or os.PathLike as a path.
pub fn fspath(s: &Bound<'_, PyAny>) -> PyResult<PathBuf> {
    if let Ok(s) = s.extract::<String>() {
        return Ok(s.into());
    }
    if s.hasattr("__fspath__")? {
        return Ok(s.call_method0("__fspath__")?.extract::<String>()?.into());
    }
    Err(PyTypeError::new_err("expected a path (str or os.PathLike)"))
}

/// The layout: None or `"paper"` (two turbines 7 D apart), `"NXxNY"` (a 7 D × 5 D grid),
/// `"NXxNY@SXxSY"` (spacings in D), a CSV file with columns `x,y` (m), or a sequence of (x, y)
/// positions in metres.
pub fn layout(spec: Option<&Bound<'_, PyAny>>, d: f64) -> PyResult<Layout> {
    let Some(spec) = spec.filter(|s| !s.is_none()) else {
        return Ok(Layout::paper(d));
    };
    if let Ok(s) = spec.extract::<String>() {
        return Layout::from_spec(&s, d).map_err(|e| value_error(format!("layout {s}: {e}")));
    }
    if spec.hasattr("__fspath__")? {
        let p = fspath(spec)?;
        return Layout::load_csv(&p).map_err(|e| value_error(format!("layout: {e}")));
    }
    let points: Vec<(f64, f64)> = spec.extract().map_err(|_| {
        PyTypeError::new_err("layout must be `paper`, `NXxNY`, a CSV path or a list of (x, y) in m")
    })?;
    let (x, y) = points.into_iter().unzip();
    Layout::new(x, y).map_err(|e| value_error(format!("layout: {e}")))
}

/// A frozen policy from a checkpoint stem (`DIR/models/A0`, with or without extension).
pub fn load_policy(path: &Path) -> PyResult<FrozenPolicy> {
    if !path.with_extension("json").is_file() {
        return Err(PyFileNotFoundError::new_err(format!(
            "no checkpoint at {} (expected {} and its .safetensors)",
            path.display(),
            path.with_extension("json").display()
        )));
    }
    FrozenPolicy::load(path)
        .map_err(|e| value_error(format!("cannot load model {}: {e}", path.display())))
}

/// The farm of run `dir` as its manifest records it (turbine, layout, environment settings):
/// a `ValueError` naming the directory or file when it is not a run.
pub fn run_farm(dir: &Path) -> PyResult<eval::RunFarm> {
    eval::run_config(dir)
        .and_then(|c| c.farm())
        .map_err(chain_error)
}

/// The sensor-error model: `"clean"`, `"procedural"` (paper Table 1) or the path of a
/// trained adversary's checkpoint, which then moves the error state from the clean
/// observation of every step (bounds from `config.errors`); with `run`, also the name of one
/// of its models (`"A0"`, for `run/models/A0`).
pub fn error_model(
    noise: Option<&Bound<'_, PyAny>>,
    config: &EnvConfig,
    n_turbines: usize,
    run: Option<&Path>,
) -> PyResult<Box<dyn ErrorModel>> {
    let Some(noise) = noise.filter(|s| !s.is_none()) else {
        return Ok(Box::new(Clean::new()));
    };
    let mut model_of_run = None;
    if let Ok(s) = noise.extract::<String>() {
        match s.as_str() {
            "clean" => return Ok(Box::new(Clean::new())),
            "procedural" => {
                return Ok(Box::new(
                    Procedural::new(&config.errors).map_err(value_error)?,
                ))
            }
            _ => {}
        }
        if let (Some(dir), Some(id)) = (run, eval::ModelId::parse(&s)) {
            model_of_run = Some(eval::run_dir::model_stem(dir, id));
        }
    }
    let path = match model_of_run {
        Some(p) => p,
        None => fspath(noise).map_err(|_| {
            PyTypeError::new_err(
                "noise must be `clean`, `procedural` or an adversary checkpoint path",
            )
        })?,
    };
    let policy = load_policy(&path)?;
    let obs = BoxSpace::uniform(config.observation_len(n_turbines), -1.0, 1.0);
    let act = BoxSpace::uniform(Adversarial::action_len(n_turbines), -1.0, 1.0);
    policy.expect_spaces(&obs, &act).map_err(|e| {
        value_error(format!(
            "noise: {} is not an adversary for this farm: {e}",
            path.display()
        ))
    })?;
    let errors = Adversarial::new(&config.errors).map_err(value_error)?;
    Ok(Box::new(PolicyAdversary::new(
        errors,
        eval::Frozen(policy),
        "adversary",
    )))
}
