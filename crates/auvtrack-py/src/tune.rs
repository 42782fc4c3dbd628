//! `auvtrack.tune`: the CLI tuner (`auvtrack_sim::tune::Tuner`: CMA-ES on
//! common random numbers, the objective, the re-evaluation, validation and
//! selection, the files of `auvtrack tune`) over the parameters of a
//! controller factory of one's own, `factory(draw, **params)`.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use auvtrack_sim::ControllerKind;
use auvtrack_sim::folder::{OutputDir, Owner};
use auvtrack_sim::montecarlo::check_label;
use auvtrack_sim::tune::{
    Objective, SettingNames, TuneError, TuneSettings, TunedKey, Tuner, summary_json, written_values,
};
use auvtrack_study::output::TuningPart;
use auvtrack_study::tuning::{self, Found};
use pyo3::exceptions::{PyIOError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::args::count_arg;
use crate::controller::PYTHON;
use crate::guard::background_with;
use crate::mc::PyFactory;
use crate::scenario::{PyScenario, scenario_error};

/// The ranges of `params`: `{name: (lo, hi)}` or `(lo, hi, "log")`.
fn ranges(params: &Bound<'_, PyDict>) -> PyResult<Vec<TunedKey>> {
    let mut keys = Vec::with_capacity(params.len());
    for (name, range) in params.iter() {
        let name: String = name.extract().map_err(|_| {
            PyTypeError::new_err("params: the names are str (the factory's keyword arguments)")
        })?;
        let bad = || {
            PyTypeError::new_err(format!(
                "params[{name:?}]: expected (lo, hi) or (lo, hi, \"log\") of floats"
            ))
        };
        let (lo, hi, log) = match range.extract::<(f64, f64)>() {
            Ok((lo, hi)) => (lo, hi, false),
            Err(_) => {
                let (lo, hi, scale): (f64, f64, String) = range.extract().map_err(|_| bad())?;
                if scale != "log" {
                    return Err(bad());
                }
                (lo, hi, true)
            }
        };
        keys.push(TunedKey {
            key: name,
            lo,
            hi,
            log,
        });
    }
    Ok(keys)
}

/// Tune the parameters of a controller of your own with the CLI tuner's
/// rules (see the book's tuning chapter and `auvtrack tune --help`).
///
/// scenario: a `Scenario`, built-in name or file path; its `[montecarlo]`
///   table supplies the draws (runs 0 … N − 1 of `seed` for every
///   candidate: common random numbers).
/// factory: `factory(draw, **params) -> controller`, called once per run
///   with the drawn `Scenario` (`draw.seed`, `draw.run`) and the
///   candidate's values as keyword arguments.
/// params: `{name: (lo, hi)}` (or `(lo, hi, "log")`), the ranges searched;
///   the search starts in their middle.
/// runs, seed, budget: draws per candidate N, tuning seed S (the
///   validation draws seed S + 1, the re-evaluation S + 2), evaluations.
/// objective, effort_weight, saturation_weight, duration: as
///   `auvtrack tune`'s `--objective`, `--effort-weight`,
///   `--saturation-weight`, `--duration`.
/// label: the controller's name in `summary.json` ("python" by default).
/// out: a folder to write `auvtrack tune`'s files into (`force` to replace one).
///
/// Returns a dict: `values` ({name: value} chosen, as `summary.json`'s
/// `written`), `start` ({name: value}), `summary` (`summary.json`),
/// `folder` (the path written, or None). The controller runs in this
/// process (it holds the GIL); Ctrl-C raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (scenario, factory, params, runs, seed, budget, objective = "robust-rmse", effort_weight = 0.0, saturation_weight = 0.0, duration = None, label = None, out = None, force = false))]
#[allow(clippy::too_many_arguments)]
pub fn tune<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    factory: &Bound<'py, PyAny>,
    params: &Bound<'py, PyDict>,
    runs: &Bound<'py, PyAny>,
    seed: &Bound<'py, PyAny>,
    budget: &Bound<'py, PyAny>,
    objective: &str,
    effort_weight: f64,
    saturation_weight: f64,
    duration: Option<f64>,
    label: Option<String>,
    out: Option<PathBuf>,
    force: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let sc = PyScenario::from_arg(scenario)?;
    // Whole numbers here; their ranges are the tuner's rules, named below.
    let runs = count_arg("runs", runs, 0)?;
    let seed = count_arg("seed", seed, 0)?;
    let budget = usize::try_from(count_arg("budget", budget, 0)?).unwrap_or(usize::MAX);
    if !factory.is_callable() || factory.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(
            "factory: a function factory(draw, **params) -> controller",
        ));
    }
    let label = label.unwrap_or_else(|| PYTHON.to_string());
    check_label(&label).map_err(PyValueError::new_err)?;
    let keys = ranges(params)?;
    let names: Vec<String> = keys.iter().map(|k| k.key.clone()).collect();
    let settings = TuneSettings {
        keys,
        runs,
        seed,
        budget,
        // Not simulated: the factory's controller is.
        controller: ControllerKind::Adrc,
        objective: objective
            .parse::<Objective>()
            .map_err(PyValueError::new_err)?,
        effort_weight,
        saturation_weight,
        jobs: 1,
        duration,
    };
    let candidates = Arc::new(PyFactory::new(
        factory.clone().unbind(),
        names.clone(),
        &sc.source,
        seed,
    ));
    let tuner = Tuner::with_factory(
        &sc.inner,
        settings,
        &label,
        candidates.clone(),
        &SettingNames::KEYWORDS,
    )
    .map_err(|e| match e {
        TuneError::Invalid(_) => scenario_error(format!("cannot tune:\n{e}")),
        other => PyValueError::new_err(other.to_string()),
    })?;
    let target = match &out {
        Some(dir) => Some(
            OutputDir::prepare(dir, Owner::new("tune", &sc.inner.name, &sc.source), force)
                .map_err(|e| PyIOError::new_err(e.to_string()))?,
        ),
        None => None,
    };
    let started = std::time::Instant::now();
    let result = background_with(py, candidates.stop(), |stop: &AtomicBool| {
        let outcome = tuner.run(stop, &mut |_, _| {})?;
        let validation = if outcome.interrupted {
            None
        } else {
            tuner.validate(&outcome, stop)?
        };
        Ok::<_, TuneError>((outcome, validation))
    })?;
    if let Some(err) = candidates.take_error() {
        return Err(err);
    }
    let (outcome, validation) = result.map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    if outcome.interrupted || validation.is_none() {
        return Err(pyo3::exceptions::PyKeyboardInterrupt::new_err(
            "tuning interrupted",
        ));
    }
    let summary = summary_json(&tuner, &outcome, validation.as_ref());
    let folder = match target {
        Some(dir) => {
            let evaluations = outcome.history.len();
            let wall = started.elapsed().as_secs_f64();
            let part = TuningPart {
                seed,
                runs: tuner.runs(),
                budget,
                evaluations,
                jobs: Some(1),
                wall_seconds: wall,
                evaluations_per_second: evaluations as f64 / wall.max(1e-9),
            };
            let found = Found {
                tuner: &tuner,
                outcome: &outcome,
                validation: validation.as_ref(),
                interrupted: false,
            };
            let done = tuning::write(dir, &sc.source, found, part, false)
                .map_err(|e| PyIOError::new_err(e.to_string()))?;
            Some(done.target)
        }
        None => None,
    };
    let d = PyDict::new(py);
    let named = |values: &[f64]| -> PyResult<Bound<'py, PyDict>> {
        let v = PyDict::new(py);
        for (name, x) in names.iter().zip(values) {
            v.set_item(name, x)?;
        }
        Ok(v)
    };
    d.set_item(
        "values",
        named(written_values(&outcome, validation.as_ref()))?,
    )?;
    d.set_item("start", named(&outcome.start().values)?)?;
    d.set_item(
        "summary",
        py.import("json")?.call_method1("loads", (summary,))?,
    )?;
    d.set_item("folder", folder)?;
    Ok(d)
}
