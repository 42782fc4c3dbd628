//! `auvtrack.run` and `auvtrack.RunResult`: one controller through a
//! scenario on the `auvtrack-sim` loop, its CSV columns kept in memory as
//! float64 arrays, its metrics, and the CLI's output folder on `save`.

use std::io;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::sync::Arc;

use auvtrack_core::State;
use auvtrack_sim::montecarlo::Entrant;
use auvtrack_sim::record::{ColumnRecorder, Columns};
use auvtrack_sim::{
    ControllerKind, EndReason, MetricValue, Metrics, MetricsRecorder, Outcome, Recorder, RunError,
    ScenarioSimulation,
};
use auvtrack_study::{ControllerRun, Options, Sealed, WriteError, study};
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::{PyIOError, PyKeyError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::controller::{PyController, VehicleInputs, user_label};
use crate::guard::{background, take_error};
use crate::plant::PlantObject;
use crate::scenario::{PyScenario, scenario_error};

/// The end reason called `name` (`ValueError` naming the known ones).
pub fn end_from_name(name: &str) -> PyResult<EndReason> {
    name.parse()
        .map_err(|e: auvtrack_sim::UnknownEndReason| PyValueError::new_err(e.to_string()))
}

/// The controller called `name` (`adrc`, `smc`, `open_loop`, `alos`).
pub fn kind_from_name(name: &str) -> Option<ControllerKind> {
    ControllerKind::ALL.into_iter().find(|k| k.name() == name)
}

/// A metric value as a Python object: float, bool, or float / None for a time.
pub fn metric_to_py<'py>(py: Python<'py>, value: MetricValue) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        MetricValue::Number(x) => x.into_pyobject(py)?.into_any(),
        MetricValue::Flag(b) => b.into_pyobject(py)?.into_any(),
        MetricValue::Time(t) => t.into_pyobject(py)?.into_any(),
    })
}

/// A metric value of the kind of `template` read back from Python.
pub fn metric_from_py(template: MetricValue, value: &Bound<'_, PyAny>) -> PyResult<MetricValue> {
    Ok(match template {
        MetricValue::Number(_) => MetricValue::Number(value.extract()?),
        MetricValue::Flag(_) => MetricValue::Flag(value.extract()?),
        MetricValue::Time(_) => MetricValue::Time(value.extract()?),
    })
}

/// The header and the column-major values of a run's CSV as
/// `auvtrack_sim::record::CsvRecorder` writes it (shortest round-trip
/// decimals, so the values read back are the recorded floats).
fn parse_table(text: &str) -> io::Result<(Vec<String>, Vec<Vec<f64>>)> {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let columns: Vec<String> = reader
        .headers()
        .map_err(io::Error::other)?
        .iter()
        .map(str::to_string)
        .collect();
    let mut data: Vec<Vec<f64>> = vec![Vec::new(); columns.len()];
    for record in reader.records() {
        let record = record.map_err(io::Error::other)?;
        for (col, field) in data.iter_mut().zip(record.iter()) {
            col.push(field.parse().map_err(|_| {
                io::Error::other(format!("the run's CSV holds `{field}`, not a number"))
            })?);
        }
    }
    Ok((columns, data))
}

/// The result of one controller's run: its recorded columns (one row per
/// `decimation` control periods, plus the last sample), metrics and end.
///
/// `r["x"]` and `r.t` are float64 NumPy arrays (SI units: m, rad, m/s,
/// rad/s, N, N m, s); `r.columns` lists the names in the CSV's order.
#[pyclass(name = "RunResult", module = "auvtrack._core", frozen)]
#[derive(Clone, Debug)]
pub struct RunResult {
    scenario: PyScenario,
    /// The controller: a built-in, or a user's under its label.
    controller: Entrant,
    outcome: Outcome,
    metrics: Metrics,
    columns: Columns,
    /// The vehicle model of the user's own it simulated (its name), if any.
    plant: Option<String>,
}

impl RunResult {
    /// The same result, of a run on the vehicle model `plant` of the
    /// user's own (named in the saved folder's manifest and README).
    pub fn on_plant(self, plant: Option<String>) -> Self {
        Self { plant, ..self }
    }

    /// The result of a run that went as `outcome`, with its metrics and
    /// recorded columns.
    pub fn new(
        scenario: &PyScenario,
        name: &str,
        outcome: &Outcome,
        metrics: &MetricsRecorder,
        columns: Columns,
    ) -> Self {
        Self {
            scenario: scenario.clone(),
            controller: entrant(name),
            outcome: outcome.clone(),
            metrics: metrics.metrics(),
            columns,
            plant: None,
        }
    }

    /// The run's CSV text, as `auvtrack run` writes it (the sim's
    /// shortest round-trip numbers).
    fn csv_text(&self) -> io::Result<String> {
        let mut bytes = Vec::new();
        self.columns.write_csv(&mut bytes)?;
        String::from_utf8(bytes).map_err(io::Error::other)
    }

    fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns.get(name)
    }

    /// Write the output folder `auvtrack run` writes for this run (with
    /// `plots` and `report` as its `--no-plots` and `--no-report` clear them).
    fn write_folder(&self, target: &std::path::Path, options: Options) -> PyResult<PathBuf> {
        let run = ControllerRun {
            controller: self.controller.clone(),
            outcome: self.outcome.clone(),
            metrics: self.metrics,
            columns: self.columns.clone(),
            plant: self.plant.clone(),
        };
        let sc = &self.scenario;
        saved(study::save(&sc.inner, &sc.source, target, vec![run], options).map(|s| s.folder))
    }
}

/// The path of a folder `save` wrote; `OSError` when it could not be
/// written, or when its figures or report failed (its data are written).
pub fn saved(written: Result<Sealed, WriteError>) -> PyResult<PathBuf> {
    let folder = written.map_err(|e| PyIOError::new_err(e.to_string()))?;
    match folder.failure() {
        Some(message) => Err(PyIOError::new_err(message)),
        None => Ok(folder.target),
    }
}

/// The controller a run's name stands for: a built-in by its name, else a
/// user's label.
fn entrant(name: &str) -> Entrant {
    kind_from_name(name).map_or_else(|| Entrant::User(name.to_string()), Entrant::Builtin)
}

/// Simulate `kind` on `scenario`, keeping its CSV columns in memory with
/// the sim's recorder (one row every `simulation.decimation` samples and
/// the last).
fn simulate(
    scenario: &PyScenario,
    kind: ControllerKind,
    plant: Option<PlantObject>,
    interrupt: &std::sync::atomic::AtomicBool,
) -> Result<RunResult, RunError> {
    let sc = &scenario.inner;
    let mut metrics = MetricsRecorder::for_run(sc, kind);
    let mut columns = ColumnRecorder::for_scenario(sc);
    let recorders: &mut [&mut dyn Recorder] = &mut [&mut metrics, &mut columns];
    let plant_name = plant.as_ref().map(|p| p.name.clone());
    let outcome = match plant {
        None => auvtrack_sim::run(sc, kind, recorders, interrupt)?.outcome,
        Some(p) => {
            let controller = auvtrack_sim::runner::builtin_controller(sc, kind)?;
            ScenarioSimulation::with_plant(sc, p.plant, p.initial, controller)?
                .run(recorders, interrupt)?
        }
    };
    Ok(
        RunResult::new(scenario, kind.name(), &outcome, &metrics, columns.columns)
            .on_plant(plant_name),
    )
}

/// Columns a run may record beyond the CSV's documented ones (a vehicle's
/// states and inputs, a controller's telemetry), counted in the memory check.
const EXTRA_COLUMNS: usize = 32;

/// `MemoryError` before a run whose columns (both controllers') would not
/// fit the in-memory limit, instead of an abort mid-run.
pub(crate) fn check_memory(scenario: &auvtrack_sim::Scenario) -> PyResult<()> {
    auvtrack_sim::disk::OutputEstimate::of(scenario, 2)
        .check_memory(EXTRA_COLUMNS)
        .map_err(pyo3::exceptions::PyMemoryError::new_err)
}

/// Run a scenario with a built-in controller, or one of your own, on the
/// Rust loop (plant, disturbances, current, actuators, sensors and metrics
/// all in Rust; the GIL is released while Rust works, Ctrl-C raises
/// `KeyboardInterrupt`).
///
/// scenario: a `Scenario`, a built-in name (`"paper"`) or a file path.
/// controller: `"adrc"` (backstepping ADRC with the time-varying barrier),
///   `"smc"` (backstepping sliding mode), `"both"` (a dict of the two,
///   run side by side on the identical plant and disturbance), or any
///   object with `step(t, measured, reference) -> (tau_u, tau_q, tau_r)`
///   [s, state array, `Reference` -> N, N m, N m], called once per
///   control period at t_k = k h, and optionally `observe(applied)` and
///   `telemetry() -> dict[str, float]` (see `Reference` and the book's Python chapter,
///   "Your own controller"; its result's `controller` is "python").
/// decimation: keep one row every `decimation` control periods (plus the
///   last); `None` takes the scenario's `simulation.decimation`.
///
/// Returns a `RunResult` (for `"both"`: `{"adrc": ..., "smc": ...}`).
/// Raises `ScenarioError` for a bad scenario, `TypeError` for wrong
/// argument types, `ValueError` for a bad controller name or decimation.
#[pyfunction]
#[pyo3(
    signature = (scenario, controller = None, decimation = None, *, plant = None),
    text_signature = "(scenario, controller='adrc', decimation=None, *, plant=None)"
)]
pub fn run<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    controller: Option<&Bound<'py, PyAny>>,
    decimation: Option<&Bound<'py, PyAny>>,
    plant: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let plant = plant.filter(|p| !p.is_none());
    let mut sc = PyScenario::from_arg(scenario)?;
    if let Some(d) = decimation.filter(|d| !d.is_none()) {
        if d.is_instance_of::<pyo3::types::PyBool>() {
            return Err(PyTypeError::new_err(
                "decimation: expected an int ≥ 1, not bool",
            ));
        }
        let d: i64 = d.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "decimation: expected an int ≥ 1, not {}",
                d.get_type().name().map_or("?".into(), |n| n.to_string())
            ))
        })?;
        let d = u32::try_from(d).ok().filter(|d| *d >= 1).ok_or_else(|| {
            PyValueError::new_err(format!("decimation = {d}: needs a whole number ≥ 1"))
        })?;
        sc.inner.simulation.decimation = d;
    }
    check_memory(&sc.inner)?;
    let which = match controller {
        None => "adrc".to_string(),
        Some(c) if c.is_instance_of::<PyString>() => c.extract::<String>()?,
        Some(c) if c.hasattr(pyo3::intern!(py, "step"))? || c.is_callable() => {
            let plant = plant
                .map(|p| PlantObject::new(py, p, &sc.inner))
                .transpose()?;
            return run_object(py, &sc, c, plant).map(Bound::into_any);
        }
        Some(c) => {
            return Err(PyTypeError::new_err(format!(
                "controller: expected \"adrc\", \"smc\", \"both\", an object with step(t, measured, reference) or a function f(t, measured, reference), not {}",
                c.get_type().name().map_or("?".into(), |n| n.to_string())
            )));
        }
    };
    let kinds: Vec<ControllerKind> = match which.as_str() {
        "both" => ControllerKind::BOTH.to_vec(),
        name => vec![kind_from_name(name).ok_or_else(|| {
            PyValueError::new_err(format!(
                "controller: `{name}` is not a controller (\"adrc\", \"smc\", \"both\", \"alos\" for a scenario with [controller.alos], or \"open_loop\" for an open-loop scenario)"
            ))
        })?],
    };
    let results = match plant {
        // A plant of one's own: one run after the other on this thread
        // (whose Python thread state makes the model's calls cheap), the
        // GIL released between them; the model looks for Ctrl-C.
        Some(plant) => {
            let mut results = Vec::with_capacity(kinds.len());
            for &kind in &kinds {
                let p = PlantObject::new(py, plant, &sc.inner)?;
                if p.plant.takes_own_inputs() {
                    return Err(own_inputs_refused(kind));
                }
                let error = Arc::clone(&p.error);
                let never = std::sync::atomic::AtomicBool::new(false);
                let result = py.detach(|| {
                    catch_unwind(AssertUnwindSafe(|| simulate(&sc, kind, Some(p), &never)))
                });
                if let Some(err) = take_error(&error) {
                    return Err(err);
                }
                results.push(result);
            }
            results
        }
        None => background(py, |interrupt| {
            std::thread::scope(|s| {
                let handles: Vec<_> = kinds
                    .iter()
                    .map(|&kind| {
                        let sc = &sc;
                        s.spawn(move || simulate(sc, kind, None, interrupt))
                    })
                    .collect();
                handles.into_iter().map(|h| h.join()).collect::<Vec<_>>()
            })
        })?,
    };
    let mut out = Vec::with_capacity(results.len());
    for r in results {
        match r {
            Ok(Ok(result)) => out.push(result),
            Ok(Err(e)) => return Err(run_error(e)),
            Err(payload) => return Err(crate::guard::internal_error(payload.as_ref())),
        }
    }
    if which == "both" {
        let d = PyDict::new(py);
        for r in out {
            d.set_item(r.controller.name().to_string(), Bound::new(py, r)?)?;
        }
        Ok(d.into_any())
    } else {
        let r = out
            .pop()
            .ok_or_else(|| PyRuntimeError::new_err("internal error: no run"))?;
        Ok(Bound::new(py, r)?.into_any())
    }
}

/// The Python exception for a run failure.
pub fn run_error(e: RunError) -> PyErr {
    match e {
        RunError::InvalidController { .. } => scenario_error(e),
        RunError::WrongController(_) => PyValueError::new_err(e.to_string()),
        RunError::Io(_) => PyIOError::new_err(e.to_string()),
    }
}

#[pymethods]
impl RunResult {
    /// The recorded column names, in the CSV's order (`t`, `x`, `y`, `z`,
    /// `theta`, `psi`, `u`, `v`, `w`, `q`, `r`, `xd`, …).
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.columns.names.clone()
    }

    /// The column `name` as a new float64 NumPy array. `KeyError` if the
    /// run has no such column.
    fn __getitem__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.column(name)
            .map(|c| c.to_vec().into_pyarray(py))
            .ok_or_else(|| {
                PyKeyError::new_err(format!(
                    "`{name}`: not a column of this run (see RunResult.columns)"
                ))
            })
    }

    fn __contains__(&self, name: &str) -> bool {
        self.column(name).is_some()
    }

    fn __len__(&self) -> usize {
        self.columns.rows()
    }

    /// Sample times t = k·h of the recorded rows [s] (float64 array).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.__getitem__(py, "t")
    }

    /// Every column as `{name: float64 array}`, in the CSV's order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, col) in self.columns.names.iter().zip(&self.columns.values) {
            d.set_item(name, col.clone().into_pyarray(py))?;
        }
        Ok(d)
    }

    /// The recorded columns as a pandas `DataFrame` (one row per recorded
    /// sample, columns in the CSV's order). Raises `ImportError` naming
    /// pandas when it is not installed.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = crate::guard::pandas(py)?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("columns", self.columns.names.clone())?;
        pd.call_method("DataFrame", (self.to_dict(py)?,), Some(&kwargs))
    }

    /// The metrics of `metrics.json` (RMSEs [m], maxima, control effort
    /// integrals, observer errors, barrier flags): name → float, bool, or
    /// float / None for `barrier_violation_time`. A metric whose window
    /// held no sample is NaN.
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, value) in self.metrics.entries() {
            d.set_item(name, metric_to_py(py, value)?)?;
        }
        Ok(d)
    }

    /// How the run ended: "finished", "non_finite", "pitch_limit",
    /// "barrier_lost" or "interrupted".
    #[getter]
    fn end(&self) -> &'static str {
        self.outcome.end.as_str()
    }

    /// What ended the run, in words (empty when finished).
    #[getter]
    fn detail(&self) -> &str {
        &self.outcome.detail
    }

    /// Time of the last recorded sample [s].
    #[getter]
    fn end_time(&self) -> f64 {
        self.outcome.end_time
    }

    /// Control periods simulated (samples k = 0 … samples − 1).
    #[getter]
    fn samples(&self) -> u64 {
        self.outcome.samples
    }

    /// Wall time of the simulation loop [s].
    #[getter]
    fn wall_seconds(&self) -> f64 {
        self.outcome.wall_seconds
    }

    /// Which controller ran: "adrc", "smc", "open_loop", or for a
    /// controller object of your own its `name` attribute ("python"
    /// without one).
    #[getter]
    fn controller(&self) -> &str {
        self.controller.name()
    }

    /// The scenario that was run (with the decimation used).
    #[getter]
    fn scenario(&self) -> PyScenario {
        self.scenario.clone()
    }

    /// Write the output folder `auvtrack run` writes for this run
    /// (`scenario.toml`, `<controller>.csv`, `metrics.json`, `README.md`,
    /// `manifest.json`, `figures/`, `report.html`): the same files with
    /// the same bytes, but for the manifest's timings and the folder's path
    /// in the report. `plots=False` and `report=False` are the CLI's
    /// `--no-plots` and `--no-report` (no report without figures). An
    /// earlier auvtrack run there is replaced; a folder with other files is
    /// refused unless `force`. Returns the path; raises `OSError` when the
    /// figures or the report fail (the data are written then).
    #[pyo3(signature = (dir, plots = true, report = true, force = false))]
    fn save(
        &self,
        py: Python<'_>,
        dir: PathBuf,
        plots: bool,
        report: bool,
        force: bool,
    ) -> PyResult<PathBuf> {
        let options = Options::saved(plots, report, force);
        let this = self.clone();
        py.detach(move || this.write_folder(&dir, options))
    }

    fn __repr__(&self) -> String {
        format!(
            "RunResult(scenario={:?}, controller={:?}, end={:?}, end_time={}, rows={})",
            self.scenario.inner.name,
            self.controller.name(),
            self.outcome.end.as_str(),
            self.outcome.end_time,
            self.__len__()
        )
    }

    /// Pickle support.
    fn _state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let metrics = self.metrics(py)?;
        let o = &self.outcome;
        let state = (
            self.scenario._state(),
            self.controller.name().to_string(),
            o.end.as_str(),
            o.detail.clone(),
            o.end_time,
            o.samples,
            o.wall_seconds,
            metrics,
            self.csv_text()
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))?,
            o.stop_time,
            o.last_state.to_array().to_vec(),
            self.plant.clone(),
        );
        Ok(state.into_pyobject(py)?.into_any())
    }

    /// Rebuild from `_state()`.
    #[staticmethod]
    fn _from_state(state: &Bound<'_, PyAny>) -> PyResult<Self> {
        #[allow(clippy::type_complexity)]
        let (
            scenario,
            kind,
            end,
            detail,
            end_time,
            samples,
            wall_seconds,
            metrics,
            csv,
            stop_time,
            last_state,
            plant,
        ): (
            Bound<'_, PyAny>,
            String,
            String,
            String,
            f64,
            u64,
            f64,
            Bound<'_, PyDict>,
            String,
            f64,
            Vec<f64>,
            Option<String>,
        ) = state.extract()?;
        let last_state: [f64; 10] = last_state
            .try_into()
            .map_err(|_| PyValueError::new_err("pickle: the last state has not 10 values"))?;
        let controller =
            Entrant::parse(&kind).map_err(|e| PyValueError::new_err(format!("pickle: {e}")))?;
        let mut values = Vec::new();
        for (name, template) in Metrics::default().entries() {
            let v = metrics
                .get_item(name)?
                .ok_or_else(|| PyValueError::new_err(format!("pickle: metric `{name}` missing")))?;
            values.push((name, metric_from_py(template, &v)?));
        }
        let metrics = Metrics::from_entries(&values)
            .map_err(|e| PyValueError::new_err(format!("pickle: {e}")))?;
        let (names, data) =
            parse_table(&csv).map_err(|e| PyValueError::new_err(format!("pickle: {e}")))?;
        Ok(Self {
            scenario: PyScenario::_from_state(&scenario)?,
            controller,
            outcome: Outcome {
                end: end_from_name(&end)?,
                detail,
                end_time,
                samples,
                last_state: State::from_array(last_state),
                stop_time,
                wall_seconds,
            },
            metrics,
            columns: Columns {
                names,
                values: data,
            },
            plant,
        })
    }
}

/// Run the Python controller `obj` through `scenario` (see `auvtrack.run`).
pub fn run_object<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    obj: &Bound<'py, PyAny>,
    plant: Option<PlantObject>,
) -> PyResult<Bound<'py, RunResult>> {
    let sc = &scenario.inner;
    let label = user_label(obj)?;
    let inputs = plant
        .as_ref()
        .map_or_else(|| VehicleInputs::of(sc), PlantObject::inputs);
    let (controller, error) = PyController::for_vehicle(py, sc, obj, inputs)?;
    let interrupt = controller.interrupt();
    let mut metrics = MetricsRecorder::for_scenario(sc);
    let mut columns = ColumnRecorder::for_scenario(sc);
    let plant_error = plant.as_ref().map(|p| Arc::clone(&p.error));
    let plant_name = plant.as_ref().map(|p| p.name.clone());
    let mut sim = match plant {
        None => ScenarioSimulation::new(sc, controller),
        Some(p) => {
            ScenarioSimulation::with_plant(sc, p.plant, p.initial, controller).map_err(run_error)?
        }
    };
    // The simulation (holding the Python objects) comes back to be
    // dropped with the GIL held.
    let (outcome, sim) = py.detach(|| {
        let outcome = catch_unwind(AssertUnwindSafe(|| -> io::Result<Outcome> {
            sim.run(&mut [&mut metrics, &mut columns], &interrupt)
        }));
        (outcome, sim)
    });
    drop(sim);
    if let Some(err) = take_error(&error) {
        return Err(err);
    }
    if let Some(err) = plant_error.as_ref().and_then(take_error) {
        return Err(err);
    }
    let outcome = match outcome {
        Ok(Ok(o)) => o,
        Ok(Err(e)) => return Err(pyo3::exceptions::PyIOError::new_err(e.to_string())),
        Err(payload) => return Err(crate::guard::internal_error(payload.as_ref())),
    };
    Bound::new(
        py,
        RunResult::new(scenario, &label, &outcome, &metrics, columns.columns).on_plant(plant_name),
    )
}

/// The error for a built-in controller on a vehicle model with inputs of its own.
pub fn own_inputs_refused(kind: ControllerKind) -> PyErr {
    PyValueError::new_err(format!(
        "controller `{}` commands tau, but the vehicle model takes inputs of its own (its input_names): run it with a controller that declares output = \"inputs\", or step it with Simulation.step(inputs=...)",
        kind.name()
    ))
}
