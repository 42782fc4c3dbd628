//! `auvtrack.Scenario`: a validated scenario (the TOML file format of
//! `auvtrack-sim`), read by key path as the `[montecarlo]` table writes
//! them, and edited by key path with the same validation as a file.

use std::path::PathBuf;

use auvtrack_sim::Problem;
use auvtrack_sim::montecarlo::{KeyPath, ScenarioDrawError};
use auvtrack_sim::scenario::{BUILTIN, Scenario};
use pyo3::exceptions::{PyKeyError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString};
use serde::Deserialize;

use crate::guard::ScenarioError;

/// Origin named in the errors of `Scenario.from_toml`.
const TEXT_ORIGIN: &str = "<toml text>";
/// Name of a `from_toml` scenario whose text has no `name`.
const UNNAMED: &str = "scenario";

/// The Python exception for a scenario error (the CLI's message).
pub fn scenario_error(e: impl std::fmt::Display) -> PyErr {
    ScenarioError::new_err(e.to_string())
}

/// The Python exception for a scenario that cannot be drawn.
pub fn draw_error(scenario: &PyScenario, e: ScenarioDrawError) -> PyErr {
    match e {
        ScenarioDrawError::Campaign(problems) => {
            scenario_error(auvtrack_sim::ScenarioError::Invalid {
                origin: scenario.source.clone(),
                problems,
            })
        }
        ScenarioDrawError::Draw(e) => scenario_error(e),
    }
}

/// A scenario's pickled state: (source, resolved TOML, `(seed, run)` of a
/// drawn one).
pub type ScenarioState = (String, String, Option<(u64, u64)>);

/// A validated scenario: every number of one study (vehicle model, plant
/// factors, disturbances, trajectory, initial state, controller gains,
/// actuators, sensors, current, metric windows, optional Monte Carlo table).
///
/// Make one with `Scenario.builtin(name)`, `Scenario.from_file(path)` or
/// `Scenario.from_toml(text)`; each validates at once and raises
/// `ScenarioError` (a `ValueError`) with the command line's message.
/// Read values with `sc["controller.gains.k1"]` (key paths as in a
/// `[montecarlo]` table), change them with `sc.with_values({...})`.
#[pyclass(name = "Scenario", module = "auvtrack._core", frozen)]
#[derive(Clone, Debug, PartialEq)]
pub struct PyScenario {
    /// The scenario.
    pub inner: Scenario,
    /// Where it came from (built-in name, file path, `<toml text>`), as the
    /// manifests' `scenario_source`.
    pub source: String,
    /// `(seed, run)` of a scenario made by `draw`.
    pub drawn: Option<(u64, u64)>,
}

impl PyScenario {
    /// Parse and validate TOML text; an unnamed text gets [`UNNAMED`].
    pub fn parse(text: &str, origin: &str, source: String) -> PyResult<Self> {
        let mut inner = Scenario::from_toml(text, origin).map_err(scenario_error)?;
        let named = text
            .parse::<toml::Table>()
            .map_or(true, |t| t.contains_key("name"));
        if !named {
            inner.name = UNNAMED.to_string();
        }
        Ok(Self {
            inner,
            source,
            drawn: None,
        })
    }

    /// A scenario argument: a `Scenario`, a built-in name or a file path
    /// (`str` or `os.PathLike`).
    pub fn from_arg(arg: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(s) = arg.cast::<PyScenario>() {
            return Ok(s.get().clone());
        }
        let name = if let Ok(s) = arg.cast::<PyString>() {
            s.extract::<String>()?
        } else if arg.hasattr("__fspath__")? {
            let path: PathBuf = arg.extract()?;
            path.display().to_string()
        } else {
            return Err(PyTypeError::new_err(format!(
                "scenario: expected a Scenario, a built-in scenario name or a file path, not {}",
                arg.get_type().name()?
            )));
        };
        let inner = Scenario::load(&name).map_err(scenario_error)?;
        Ok(Self {
            inner,
            source: name,
            drawn: None,
        })
    }

    /// The scenario of the resolved TOML `text` from `source`, drawn as
    /// `drawn` says (`_state()`'s parts).
    pub fn from_parts(source: String, text: &str, drawn: Option<(u64, u64)>) -> PyResult<Self> {
        let inner = Scenario::from_toml(text, "pickle").map_err(scenario_error)?;
        Ok(Self {
            inner,
            source,
            drawn,
        })
    }

    fn tree(&self) -> PyResult<toml::Value> {
        toml::Value::try_from(&self.inner).map_err(|e| {
            pyo3::exceptions::PyRuntimeError::new_err(format!(
                "internal error: the scenario cannot be represented as TOML: {e}"
            ))
        })
    }
}

/// A TOML value as a Python object.
pub fn toml_to_py<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        toml::Value::String(s) => PyString::new(py, s).into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(x) => PyFloat::new(py, *x).into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        toml::Value::Array(a) => {
            let items = a
                .iter()
                .map(|v| toml_to_py(py, v))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, v) in t {
                d.set_item(k, toml_to_py(py, v)?)?;
            }
            d.into_any()
        }
    })
}

#[pymethods]
impl PyScenario {
    /// The built-in scenario `name` (see `builtin_scenarios()`).
    ///
    /// Raises `ScenarioError` for an unknown name.
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        let Some((n, text)) = BUILTIN.iter().find(|(n, _)| *n == name) else {
            let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
            return Err(ScenarioError::new_err(format!(
                "no built-in scenario `{name}` (built-in: {})",
                names.join(", ")
            )));
        };
        Self::parse(text, &format!("builtin:{n}"), (*n).to_string())
    }

    /// Read and validate the scenario file at `path` (`str` or
    /// `os.PathLike`), as the command line does: a file without `name` is
    /// named after its file stem and, without `description`, described as
    /// derived from `paper`. Raises `ScenarioError` naming the file, line,
    /// key, value and rule.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        let origin = path.display().to_string();
        let text = auvtrack_sim::read_scenario_file(&path).map_err(|source| {
            scenario_error(auvtrack_sim::ScenarioError::Io {
                origin: origin.clone(),
                source,
            })
        })?;
        let inner = Scenario::from_file_text(&text, &origin).map_err(scenario_error)?;
        Ok(Self {
            inner,
            source: origin,
            drawn: None,
        })
    }

    /// Run `run` of a campaign of this scenario seeded `seed` (as
    /// `mc(scenario, seed=seed)` draws it): every value its `[montecarlo]`
    /// table draws and the run's sensor-noise seed, which depends on both
    /// `seed` and `run`; running it alone gives that run's row of the
    /// campaign. A scenario without a `[montecarlo]` table gives itself with
    /// that run's sensor seed only. Raises `ValueError` for a negative seed
    /// or run, `ScenarioError` for a table or a draw that is invalid.
    fn draw(&self, seed: &Bound<'_, PyAny>, run: &Bound<'_, PyAny>) -> PyResult<Self> {
        let seed = crate::args::count_arg("draw(): seed", seed, 0)?;
        let run = crate::args::count_arg("draw(): run", run, 0)?;
        let inner = self
            .inner
            .draw(seed, run)
            .map_err(|e| draw_error(self, e))?;
        Ok(Self {
            inner,
            source: self.source.clone(),
            drawn: Some((seed, run)),
        })
    }

    /// The campaign seed of a scenario made by `draw(seed, run)` (or
    /// handed to a campaign's controller factory); `None` otherwise.
    #[getter]
    fn seed(&self) -> Option<u64> {
        self.drawn.map(|(seed, _)| seed)
    }

    /// The run index of a scenario made by `draw(seed, run)`; `None`
    /// otherwise.
    #[getter]
    fn run(&self) -> Option<u64> {
        self.drawn.map(|(_, run)| run)
    }

    /// Parse and validate scenario TOML text (every key optional: an
    /// omitted key takes the `paper` scenario's value). A text without
    /// `name` is named "scenario". Raises `ScenarioError`.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Self::parse(text, TEXT_ORIGIN, TEXT_ORIGIN.to_string())
    }

    /// The scenario's name (the CLI's default output folder `runs/<name>`).
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// The one-line description.
    #[getter]
    fn description(&self) -> &str {
        &self.inner.description
    }

    /// The fully resolved scenario as TOML (every key written; `from_toml`
    /// of it gives this scenario back).
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// The fully resolved scenario as nested dicts and lists (TOML tables
    /// and arrays; numbers in SI units as in the file).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        toml_to_py(py, &self.tree()?)
    }

    /// The value at a key path such as `"controller.gains.k1"` or
    /// `"disturbance.u.terms[0].amplitude"`. Raises `KeyError` for a path
    /// the scenario does not hold.
    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        let path = KeyPath::parse(key).map_err(|e| PyKeyError::new_err(format!("`{key}` {e}")))?;
        let tree = self.tree()?;
        match path.get(&tree) {
            Ok(Some(v)) => toml_to_py(py, v),
            Ok(None) => Err(PyKeyError::new_err(format!(
                "`{key}`: the scenario has no such key"
            ))),
            Err(e) => Err(PyKeyError::new_err(format!("`{key}`: {e}"))),
        }
    }

    /// A copy with the numbers `values` (key path → int or float; for an
    /// angle key also a string with its unit, "30 deg", "30°", "0.5 rad")
    /// written at their key paths, read back and validated like a file.
    /// Raises `ScenarioError` naming the key, the value and the rule;
    /// `TypeError` for a value that is neither a number nor a string.
    fn with_values(&self, values: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut tree = self.tree()?;
        let mut problems = Vec::new();
        let mut written = Vec::new();
        // The values given as text with a unit, by key.
        let mut texts: Vec<(String, String)> = Vec::new();
        for (k, v) in values.iter() {
            let key: String = k.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "with_values: keys are key paths (str), not {}",
                    k.get_type().name().map_or("?".into(), |n| n.to_string())
                ))
            })?;
            let value: f64 = if v.is_instance_of::<PyString>() {
                let text: String = v.extract()?;
                match auvtrack_sim::keys::number_text(&key, &text) {
                    Ok(x) => {
                        texts.push((key.clone(), text));
                        x
                    }
                    Err(e) => {
                        problems.push(Problem::new(&key, &text, e));
                        continue;
                    }
                }
            } else if v.is_instance_of::<PyBool>()
                || !(v.is_instance_of::<PyInt>() || v.is_instance_of::<PyFloat>())
            {
                return Err(PyTypeError::new_err(format!(
                    "with_values: `{key}` = {}: values are numbers (int or float), or for an angle key a string with its unit (\"30 deg\"), not {}",
                    v.repr()?,
                    v.get_type().name()?
                )));
            } else {
                v.extract()?
            };
            let path = match KeyPath::parse(&key) {
                Ok(p) => p,
                Err(e) => {
                    problems.push(Problem::new(&key, value, format!("the key {e}")));
                    continue;
                }
            };
            if let Ok(Some(toml::Value::Integer(_))) = path.get(&tree) {
                if value.fract() != 0.0 || !value.is_finite() {
                    problems.push(Problem::new(&key, value, "is a whole number"));
                    continue;
                }
                // A Python int beyond TOML's 64-bit integers would be saturated.
                if v.is_instance_of::<PyInt>() && v.extract::<i64>().is_err() {
                    problems.push(Problem::new(
                        &key,
                        v.str()?.to_string(),
                        "is a whole number from -9223372036854775808 to 9223372036854775807 (a scenario file's integers)",
                    ));
                    continue;
                }
            }
            if let Err(e) = path.set(&mut tree, value) {
                problems.push(Problem::new(&key, value, e.to_string()));
                continue;
            }
            written.push((key, value));
        }
        let origin = "with_values".to_string();
        if !problems.is_empty() {
            return Err(scenario_error(auvtrack_sim::ScenarioError::Invalid {
                origin,
                problems,
            }));
        }
        let inner = Scenario::deserialize(tree).map_err(|e| {
            let (key, value) = match written.as_slice() {
                [(k, v)] => (k.clone(), v.to_string()),
                _ => (
                    "with_values".to_string(),
                    written
                        .iter()
                        .map(|(k, v)| format!("{k} = {v}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                ),
            };
            scenario_error(auvtrack_sim::ScenarioError::Invalid {
                origin: origin.clone(),
                problems: vec![Problem::new(key, value, {
                    let message = e.message().trim_end();
                    match auvtrack_sim::error::did_you_mean(message) {
                        Some(hint) => format!("is not a scenario key: {message}; {hint}"),
                        None => format!("is not a scenario key: {message}"),
                    }
                })],
            })
        })?;
        inner.validate().map_err(|mut problems| {
            // An angle given with a unit is named as written, as in a file.
            let text_of = |k: &str| {
                texts
                    .iter()
                    .find(|(key, _)| key == k)
                    .map(|(_, t)| t.clone())
            };
            auvtrack_sim::angles_as_given(&inner, text_of, &mut problems);
            scenario_error(auvtrack_sim::ScenarioError::Invalid {
                origin: origin.clone(),
                problems,
            })
        })?;
        Ok(Self {
            inner,
            source: self.source.clone(),
            drawn: None,
        })
    }

    /// Equal when every value is equal (wherever the scenarios came from).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyScenario>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?})", self.inner.name)
    }

    /// Pickle support: (source, resolved TOML, `(seed, run)` of a drawn
    /// scenario or `None`).
    pub fn _state(&self) -> ScenarioState {
        (self.source.clone(), self.inner.to_toml(), self.drawn)
    }

    /// Rebuild from `_state()` (also the `(source, TOML)` of a pickle
    /// written before the draw was kept).
    #[staticmethod]
    pub fn _from_state(state: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (source, text, drawn) = match state.extract::<ScenarioState>() {
            Ok(state) => state,
            Err(_) => {
                let (source, text): (String, String) = state.extract()?;
                (source, text, None)
            }
        };
        Self::from_parts(source, &text, drawn)
    }
}
