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

/// A Python value as a TOML value (dict → table, list/tuple → array, bool, int, float, str).
fn to_toml(key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(toml::Value::Table(dict_to_table(key, d)?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() || v.hasattr("tolist")? {
        // numpy arrays and scalars come in through tolist().
        let v = if v.hasattr("tolist")? {
            v.call_method0("tolist")?
        } else {
            v.clone()
        };
        if !(v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>()) {
            return to_toml(key, &v);
        }
        let items: PyResult<Vec<_>> = v.try_iter()?.map(|x| to_toml(key, &x?)).collect();
        return Ok(toml::Value::Array(items?));
    }
    Err(PyTypeError::new_err(format!(
        "configuration key `{key}`: cannot use a value of type {} (use numbers, strings, lists or dicts)",
        v.get_type().name()?
    )))
}

/// A dict as a TOML table; dotted keys (`"inflow.ws"`) open nested tables.
fn dict_to_table(prefix: &str, d: &Bound<'_, PyDict>) -> PyResult<toml::Table> {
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
        let value = to_toml(&full, &v)?;
        set_dotted(&mut t, &k, value);
    }
    Ok(t)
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

/// The environment configuration from `config` (None; a path to a TOML file; TOML text; a
/// dict) with `overrides` (keys as in the TOML, dotted or nested) applied on top. The
/// defaults are the paper's; unknown keys and bad values are a `ValueError` naming the key.
pub fn env_config(
    config: Option<&Bound<'_, PyAny>>,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<EnvConfig> {
    let mut table = match config {
        None => toml::Table::new(),
        Some(c) if c.is_none() => toml::Table::new(),
        Some(c) => {
            if let Ok(d) = c.cast::<PyDict>() {
                dict_to_table("", d)?
            } else if let Some(text) = config_text(c)? {
                text.parse::<toml::Table>()
                    .map_err(|e| value_error(format!("invalid configuration: {e}")))?
            } else {
                return Err(PyTypeError::new_err(
                    "config must be None, a dict, TOML text or the path of a TOML file",
                ));
            }
        }
    };
    if let Some(o) = overrides {
        for (k, v) in dict_to_table("", o)? {
            merge(&mut table, &k, v);
        }
    }
    let config: EnvConfig = toml::Value::Table(table)
        .try_into()
        .map_err(|e| value_error(format!("invalid configuration: {e}")))?;
    config.validate().map_err(value_error)?;
    Ok(config)
}

/// TOML text from a path (str ending in `.toml`, an existing file, or an os.PathLike) or the
/// text itself; `None` if `c` is neither.
fn config_text(c: &Bound<'_, PyAny>) -> PyResult<Option<String>> {
    let path: Option<PathBuf> = if let Ok(s) = c.extract::<String>() {
        let p = PathBuf::from(&s);
        (s.ends_with(".toml") || (!s.contains('\n') && p.is_file())).then_some(p)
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

/// The sensor-error model: `"clean"`, `"procedural"` (paper Table 1) or the path of a
/// trained adversary's checkpoint, which then moves the error state from the clean
/// observation of every step (bounds from `config.errors`).
pub fn error_model(
    noise: Option<&Bound<'_, PyAny>>,
    config: &EnvConfig,
    n_turbines: usize,
) -> PyResult<Box<dyn ErrorModel>> {
    let Some(noise) = noise.filter(|s| !s.is_none()) else {
        return Ok(Box::new(Clean::new()));
    };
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
    }
    let path = fspath(noise).map_err(|_| {
        PyTypeError::new_err("noise must be `clean`, `procedural` or an adversary checkpoint path")
    })?;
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
