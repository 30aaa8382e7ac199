//! The gauntlet from Python: the whole matrix of a run directory as `windarena gauntlet`
//! computes it, and its pieces (the plan of rows and columns, one episode's gain) so that the
//! episodes can be spread over processes or machines (`windarena.distributed`, Ray).

use crate::setup::{load_policy, value_error};
use env::STANDARD_INFLOWS;
use eval::gauntlet::Gauntlet;
use eval::gauntlet::{
    blind_plan, case_columns, episode_gain as arena_episode_gain, evaluation_cases, run_gauntlet,
    run_models, Agent, Opponent, BLIND,
};
use eval::{run_farm, Frozen, RunFarm};
use pyo3::prelude::*;
use std::path::{Path, PathBuf};

/// Rows, columns, the per-case gains of every cell and the cases' CSV columns.
type Matrix = (Vec<String>, Vec<String>, Vec<Vec<Vec<f64>>>, Vec<String>);

/// `windarena gauntlet DIR` without its CSV and figure (its stored `gauntlet.json` is read and
/// written as by the CLI): `(rows, cols, gains, case_columns)` with `gains[r][c]` the power
/// gains at the run's evaluation cases (the five standard inflows, or the 25 turning-wind
/// cases of a run that trains in a turning wind; mean and SE follow from them).
#[pyfunction]
pub fn gauntlet(py: Python<'_>, run_dir: PathBuf) -> PyResult<Matrix> {
    let g = py.detach(|| run_gauntlet(&run_dir)).map_err(value_error)?;
    Ok((g.rows, g.cols, g.gains, g.case_columns))
}

/// The gain columns of run `run_dir`'s evaluation cases, in order (`gain_ws6.1_wd267.5`, …
/// or `gain_cross@6.1/267.5`, …): how many episodes one gauntlet cell plays.
#[pyfunction]
pub fn run_case_columns(run_dir: PathBuf) -> PyResult<Vec<String>> {
    Ok(case_columns(&run_farm(&run_dir).map_err(value_error)?))
}

/// The players of a run's gauntlet, in the order of `windarena gauntlet`: rows
/// `[(name, spec)]` (P0 …, PyWake, sensor-blind, Greedy) and columns (clean, procedural,
/// A0 …). A spec is `pywake`, `greedy`, `blind:<deg>,<deg>,…` (the sensor-blind plan's
/// targets), `clean`, `procedural` or a model's checkpoint stem.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn gauntlet_plan(run_dir: PathBuf) -> PyResult<(Vec<(String, String)>, Vec<(String, String)>)> {
    let stem = |(name, p): (String, PathBuf)| (name, p.to_string_lossy().into_owned());
    let (protagonists, adversaries) = run_models(&run_dir).map_err(value_error)?;
    let mut rows: Vec<_> = protagonists.into_iter().map(stem).collect();
    rows.push(("PyWake".into(), "pywake".into()));
    let farm = run_farm(&run_dir).map_err(value_error)?;
    let plan = blind_plan(&run_dir, &farm).map_err(value_error)?;
    let targets: Vec<String> = plan.targets.iter().map(|t| format!("{t:?}")).collect();
    rows.push((BLIND.into(), format!("blind:{}", targets.join(","))));
    rows.push(("Greedy".into(), "greedy".into()));
    let mut cols = vec![
        ("clean".to_string(), "clean".to_string()),
        ("procedural".to_string(), "procedural".to_string()),
    ];
    cols.extend(adversaries.into_iter().map(stem));
    Ok((rows, cols))
}

fn frozen(spec: &str) -> PyResult<Box<Frozen>> {
    Ok(Box::new(Frozen(load_policy(Path::new(spec))?)))
}

/// The farm of run `run_dir` as its manifest records it: `[(x, y)]` in metres.
#[pyfunction]
pub fn run_layout(run_dir: PathBuf) -> PyResult<Vec<(f64, f64)>> {
    let l = run_farm(&run_dir).map_err(value_error)?.layout;
    Ok(l.x().iter().copied().zip(l.y().iter().copied()).collect())
}

/// The turbine of run `run_dir` as its manifest records it, as the TOML text of a turbine
/// file (what [`episode_gain`] takes).
#[pyfunction]
pub fn run_turbine(run_dir: PathBuf) -> PyResult<String> {
    Ok(run_farm(&run_dir)
        .map_err(value_error)?
        .turbine
        .to_toml_string())
}

/// The environment settings of run `run_dir` (error bounds and threat model, observation) as
/// JSON, what [`episode_gain`] takes.
#[pyfunction]
pub fn run_env(run_dir: PathBuf) -> PyResult<String> {
    let e = run_farm(&run_dir).map_err(value_error)?.env;
    serde_json::to_string(&e).map_err(value_error)
}

/// The power gain G of protagonist `agent` against `opponent` (specs as in
/// [`gauntlet_plan`]) at evaluation case `k` (0–4, or 0–24 for an `env` that turns) on the farm of `layout` (`[(x, y)]` in m,
/// as [`run_layout`] gives), `turbine` (TOML text, as [`run_turbine`] gives) and `env` (the
/// run's environment settings as JSON, as [`run_env`] gives: error bounds, threat model,
/// observation), exactly as one gauntlet episode; the paper's when they are omitted.
#[pyfunction]
#[pyo3(signature = (agent, opponent, k, layout = None, turbine = None, env = None))]
pub fn episode_gain(
    py: Python<'_>,
    agent: &str,
    opponent: &str,
    k: usize,
    layout: Option<Vec<(f64, f64)>>,
    turbine: Option<String>,
    env: Option<String>,
) -> PyResult<f64> {
    let turbine = match turbine {
        None => physics::Turbine::v80(),
        Some(t) => {
            physics::Turbine::from_toml_str(&t).map_err(|e| value_error(format!("turbine: {e}")))?
        }
    };
    let layout = match layout {
        None => physics::Layout::paper(turbine.diameter()),
        Some(pts) => {
            let (x, y) = pts.into_iter().unzip();
            physics::Layout::new(x, y).map_err(|e| value_error(format!("layout: {e}")))?
        }
    };
    let env = match env {
        None => env::EnvConfig::default(),
        Some(e) => serde_json::from_str(&e).map_err(|e| value_error(format!("env: {e}")))?,
    };
    let farm = RunFarm {
        turbine,
        layout,
        env,
    };
    let n = evaluation_cases(&farm).len();
    if k >= n {
        return Err(value_error(format!(
            "inflow index {k}: there are {n} evaluation cases"
        )));
    }
    let a = match agent {
        "pywake" => Agent::PyWake,
        "greedy" => Agent::Greedy,
        s if s.starts_with("blind:") => Agent::Blind(
            s["blind:".len()..]
                .split(',')
                .map(|t| t.trim().parse::<f64>())
                .collect::<Result<Vec<f64>, _>>()
                .map_err(|e| value_error(format!("agent `{s}`: {e}")))?,
        ),
        s => Agent::Net(frozen(s)?),
    };
    let o = match opponent {
        "clean" => Opponent::Clean,
        "procedural" => Opponent::Procedural,
        s => Opponent::Adversary(frozen(s)?),
    };
    py.detach(|| arena_episode_gain(&farm, &a, &o, k))
        .map_err(value_error)
}

/// The gauntlet CSV of `windarena gauntlet` (`DIR/gauntlet.csv`) for a matrix; its gain
/// columns `case_columns` (the five standard inflows' when omitted).
#[pyfunction]
#[pyo3(signature = (rows, cols, gains, case_columns = None))]
pub fn gauntlet_csv(
    rows: Vec<String>,
    cols: Vec<String>,
    gains: Vec<Vec<Vec<f64>>>,
    case_columns: Option<Vec<String>>,
) -> PyResult<String> {
    let case_columns =
        case_columns.unwrap_or_else(|| eval::gauntlet::case_columns(&RunFarm::default()));
    if let Some(bad) = gains
        .iter()
        .flatten()
        .find(|g| g.len() != case_columns.len())
    {
        return Err(value_error(format!(
            "gains: a cell has {} values for {} case columns",
            bad.len(),
            case_columns.len()
        )));
    }
    Ok(Gauntlet {
        rows,
        cols,
        gains,
        case_columns,
    }
    .to_csv())
}

/// The five standard evaluation inflows `(ws m/s, wd deg)`.
#[pyfunction]
pub fn standard_inflows() -> Vec<(f64, f64)> {
    STANDARD_INFLOWS.to_vec()
}
