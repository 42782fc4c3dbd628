//! `auvtrack.Simulation`: a scenario's simulation stepped one control
//! period at a time from Python (docs/model.md §15), with a built-in
//! controller, a Python controller object, or none (the caller commands
//! every period); `auvtrack_sim::ScenarioSimulation` underneath, with the
//! recorders of `auvtrack.run`, so that its `result()` is the run's.

use std::sync::Arc;

use auvtrack_core::{BodyErrors, Command, PlantInputs, Trajectory};
use auvtrack_sim::record::ColumnRecorder;
use auvtrack_sim::runner::{LoopController, builtin_controller, scenario_simulation};
use auvtrack_sim::{
    ControllerKind, EndReason, MetricsRecorder, ScenarioSimulation, StepError, StepInput,
};
use numpy::PyArray1;
use pyo3::exceptions::{PyIOError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};

use crate::args::count_arg;
use crate::controller::{MeasuredVector, PYTHON, PyController, PyReference, user_label};
use crate::guard::{ErrorSlot, take_error};
use crate::plant::PlantObject;
use crate::run::{RunResult, kind_from_name, own_inputs_refused, run_error};
use crate::scenario::{PyScenario, draw_error};

/// Which controller a `Simulation` runs, kept to build it again on `reset`.
enum Choice {
    /// None: the caller commands every period.
    External,
    /// A built-in controller.
    Builtin(ControllerKind),
    /// A Python controller object (the same object after a reset).
    Object(Py<PyAny>),
}

/// One run being stepped, with its recorders.
struct Stepped {
    /// The scenario simulated (nominal or drawn).
    scenario: PyScenario,
    sim: ScenarioSimulation,
    metrics: MetricsRecorder,
    columns: ColumnRecorder,
    measured: MeasuredVector,
    /// Where a Python controller's and a Python plant's first exceptions go.
    errors: Vec<ErrorSlot>,
    /// Every step needs `inputs=` (a vehicle model with inputs of its own
    /// and no controller).
    needs_inputs: bool,
    /// The name of the vehicle model of the caller's own, if any.
    plant: Option<String>,
    /// The result, once finished.
    result: Option<Py<RunResult>>,
}

impl Stepped {
    fn start(
        py: Python<'_>,
        scenario: PyScenario,
        choice: &Choice,
        plant: Option<&Py<PyAny>>,
    ) -> PyResult<Self> {
        let sc = &scenario.inner;
        crate::run::check_memory(sc)?;
        let mut errors = Vec::new();
        let mut needs_inputs = false;
        let mut plant_name = None;
        let (sim, error) = match (choice, plant) {
            (Choice::External, None) => (scenario_simulation(sc, None).map_err(run_error)?, None),
            (Choice::Builtin(kind), None) => (
                scenario_simulation(sc, Some(*kind)).map_err(run_error)?,
                None,
            ),
            (Choice::Object(obj), None) => {
                let (controller, error) = PyController::new(py, sc, obj.bind(py))?;
                (
                    ScenarioSimulation::new(sc, LoopController::Custom(Box::new(controller))),
                    Some(error),
                )
            }
            (choice, Some(plant)) => {
                let p = PlantObject::new(py, plant.bind(py), sc)?;
                errors.push(Arc::clone(&p.error));
                needs_inputs = p.plant.takes_own_inputs() && matches!(choice, Choice::External);
                plant_name = Some(p.name.clone());
                let (controller, error) = match choice {
                    Choice::External => (LoopController::External, None),
                    Choice::Builtin(kind) if p.plant.takes_own_inputs() => {
                        return Err(own_inputs_refused(*kind));
                    }
                    Choice::Builtin(kind) => {
                        (builtin_controller(sc, *kind).map_err(run_error)?, None)
                    }
                    Choice::Object(obj) => {
                        let (c, error) =
                            PyController::for_vehicle(py, sc, obj.bind(py), p.inputs())?;
                        (LoopController::Custom(Box::new(c)), Some(error))
                    }
                };
                let external = matches!(controller, LoopController::External);
                let sim = ScenarioSimulation::with_plant(sc, p.plant, p.initial, controller)
                    .map_err(run_error)?;
                (if external { sim.caller_commands() } else { sim }, error)
            }
        };
        errors.extend(error);
        let mut run = Self {
            measured: MeasuredVector::of(sim.vehicle()),
            metrics: MetricsRecorder::for_scenario(sc),
            columns: ColumnRecorder::for_scenario(sc),
            sim,
            errors,
            needs_inputs,
            plant: plant_name,
            result: None,
            scenario,
        };
        run.sim
            .start(&mut [&mut run.metrics, &mut run.columns])
            .map_err(|e| PyIOError::new_err(e.to_string()))?;
        Ok(run)
    }
}

/// A scenario's simulation stepped one control period at a time: the
/// plant, disturbances, current, actuators, sensors and metrics of
/// `auvtrack.run`, with the command of each period from its controller,
/// from the caller, or the controller's plus an offset.
///
/// `Simulation(scenario, controller=None)`: `scenario` a `Scenario`, a
/// built-in name or a file path; `controller` `None` (the caller gives
/// every command), `"adrc"`, `"smc"`, `"open_loop"` (an open-loop
/// scenario's schedule) or an object as `auvtrack.run` takes. Ready at
/// construction, at t = 0. After the n-th `step()`, `t == n * h` and
/// `state` is the true state at t_n (the CSV row at t_n). `result()` gives
/// the `RunResult` of what was stepped. A simulation is used from the
/// thread that made it.
#[pyclass(name = "Simulation", module = "auvtrack._core", unsendable)]
pub struct PySimulation {
    /// The scenario as given (the nominal one).
    scenario: PyScenario,
    choice: Choice,
    /// A vehicle model of the caller's own (the same object after a reset).
    plant: Option<Py<PyAny>>,
    run: Stepped,
}

/// The command or offset `value` as (tau_u, tau_q, tau_r).
fn three(value: &Bound<'_, PyAny>, what: &str) -> PyResult<Command> {
    let [tau_u, tau_q, tau_r] = numbers(value, what, "(tau_u, tau_q, tau_r) [N, N m, N m]")?;
    Ok(Command {
        tau_u,
        tau_q,
        tau_r,
    })
}

/// The argument `what` as 3 numbers, named `meaning` in the error.
fn numbers(value: &Bound<'_, PyAny>, what: &str, meaning: &str) -> PyResult<[f64; 3]> {
    let wrong = || {
        PyValueError::new_err(format!(
            "step(): {what} must be 3 numbers {meaning}, not {}",
            value.repr().map_or("?".into(), |r| r.to_string())
        ))
    };
    let (a, b, c) = match value.cast::<PyTuple>() {
        Ok(t) => t.extract::<(f64, f64, f64)>().map_err(|_| wrong())?,
        Err(_) => {
            if value.is_instance_of::<PyString>() {
                return Err(wrong());
            }
            let v: Vec<f64> = value.extract().map_err(|_| wrong())?;
            match v[..] {
                [a, b, c] => (a, b, c),
                _ => return Err(wrong()),
            }
        }
    };
    Ok([a, b, c])
}

/// What REMUS 100's actuator-level inputs are, for the errors.
const INPUTS: &str = "(delta_r, delta_s, n) [rad, rad, rpm]";

/// `reset()`'s `seed`: None or a whole number from 0 to 2^64 − 1.
fn reset_seed(seed: &Bound<'_, PyAny>) -> PyResult<Option<u64>> {
    if seed.is_none() {
        return Ok(None);
    }
    count_arg("reset(): seed", seed, 0).map(Some)
}

/// `reset()`'s `run`: a whole number from 0 to 2^64 − 1.
fn reset_run(run: &Bound<'_, PyAny>) -> PyResult<u64> {
    count_arg("reset(): run", run, 0)
}

fn errors_array<'py>(py: Python<'py>, e: &BodyErrors) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, &e.e)
}

#[pymethods]
impl PySimulation {
    #[new]
    #[pyo3(signature = (scenario, controller = None, *, plant = None))]
    fn new(
        py: Python<'_>,
        scenario: &Bound<'_, PyAny>,
        controller: Option<&Bound<'_, PyAny>>,
        plant: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let plant = plant.filter(|p| !p.is_none()).map(|p| p.clone().unbind());
        let scenario = PyScenario::from_arg(scenario)?;
        let choice = match controller {
            None => Choice::External,
            Some(c) if c.is_none() => Choice::External,
            Some(c) if c.is_instance_of::<PyString>() => {
                let name: String = c.extract()?;
                Choice::Builtin(kind_from_name(&name).ok_or_else(|| {
                    PyValueError::new_err(format!(
                        "controller: `{name}` is not a controller (None, \"adrc\", \"smc\", \"open_loop\" or an object with step(t, measured, reference))"
                    ))
                })?)
            }
            Some(c) if c.hasattr(pyo3::intern!(py, "step"))? || c.is_callable() => {
                Choice::Object(c.clone().unbind())
            }
            Some(c) => {
                return Err(PyTypeError::new_err(format!(
                    "controller: expected None, \"adrc\", \"smc\", \"open_loop\" or an object with step(t, measured, reference), not {}",
                    c.get_type().name().map_or("?".into(), |n| n.to_string())
                )));
            }
        };
        let run = Stepped::start(py, scenario.clone(), &choice, plant.as_ref())?;
        Ok(Self {
            scenario,
            choice,
            plant,
            run,
        })
    }

    /// Start again at t = 0: with `seed`, simulating `Scenario.draw(seed,
    /// run)` (run `run` of a campaign with that seed: its drawn values and
    /// sensor-noise seed); without, the scenario as given. A Python
    /// controller object is the same object (reset it yourself). Raises
    /// `ValueError` for a negative seed or run, or a run without a seed.
    #[pyo3(signature = (seed = None, run = 0))]
    fn reset(
        &mut self,
        py: Python<'_>,
        #[pyo3(from_py_with = reset_seed)] seed: Option<u64>,
        #[pyo3(from_py_with = reset_run)] run: u64,
    ) -> PyResult<()> {
        let scenario = match seed {
            Some(seed) => PyScenario {
                inner: self
                    .scenario
                    .inner
                    .draw(seed, run)
                    .map_err(|e| draw_error(&self.scenario, e))?,
                source: self.scenario.source.clone(),
                drawn: Some((seed, run)),
            },
            None if run != 0 => {
                return Err(PyValueError::new_err(format!(
                    "reset(): run = {run} needs a seed (reset(seed=..., run={run}))"
                )));
            }
            None => self.scenario.clone(),
        };
        self.run = Stepped::start(py, scenario, &self.choice, self.plant.as_ref())?;
        Ok(())
    }

    /// Advance one control period: apply the controller's command, or
    /// `command` = (tau_u, tau_q, tau_r) [N, N m, N m] instead of it (a
    /// controller still runs: its telemetry is recorded, its observers see
    /// the applied input, it may end the run), or the controller's plus
    /// `offset`; for REMUS 100, `inputs` = (delta_r, delta_s, n) [rad,
    /// rad, rpm] are its actuator-level commands for the period (the
    /// allocation bypassed; through its actuator lags and limits) and
    /// `input_offset` is added to the allocated ones; record the present
    /// sample; move to the next one. At most one of the four. Raises
    /// `ValueError` without a command on a simulation without controller,
    /// for a value that is not 3 finite numbers, an offset without
    /// controller, inputs for a vehicle that takes none (WL-II);
    /// `RuntimeError` after the end (see `done`, `end`); a Python
    /// controller's exception as it is.
    #[pyo3(signature = (command = None, offset = None, *, inputs = None, input_offset = None))]
    fn step(
        &mut self,
        command: Option<&Bound<'_, PyAny>>,
        offset: Option<&Bound<'_, PyAny>>,
        inputs: Option<&Bound<'_, PyAny>>,
        input_offset: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let given = |v: Option<&Bound<'_, PyAny>>| v.is_some_and(|v| !v.is_none());
        let count = [command, offset, inputs, input_offset]
            .into_iter()
            .filter(|v| given(*v))
            .count();
        if count > 1 {
            return Err(PyValueError::new_err(
                "step(): give at most one of command, offset, inputs and input_offset (not both of any two)",
            ));
        }
        let input = if let Some(c) = command.filter(|v| !v.is_none()) {
            StepInput::Command(three(c, "command")?)
        } else if let Some(o) = offset.filter(|v| !v.is_none()) {
            StepInput::Offset(three(o, "offset")?)
        } else if let Some(u) = inputs.filter(|v| !v.is_none()) {
            StepInput::Inputs(PlantInputs::Replace(numbers(u, "inputs", INPUTS)?))
        } else if let Some(d) = input_offset.filter(|v| !v.is_none()) {
            StepInput::Inputs(PlantInputs::Offset(numbers(d, "input_offset", INPUTS)?))
        } else {
            StepInput::Controller
        };
        let run = &mut self.run;
        if run.needs_inputs && !matches!(input, StepInput::Inputs(PlantInputs::Replace(_))) {
            return Err(PyValueError::new_err(
                "step(): the vehicle model takes inputs of its own (its input_names) and the simulation has no controller: give inputs=(...) every period",
            ));
        }
        let stepped = run
            .sim
            .step(input, &mut [&mut run.metrics, &mut run.columns]);
        if let Some(err) = run.errors.iter().find_map(take_error) {
            return Err(err);
        }
        stepped.map_err(|e| match e {
            StepError::Ended { end } => PyRuntimeError::new_err(format!(
                "step(): the simulation has ended (end = \"{}\" at t = {} s, its last sample); reset() starts it again",
                end.as_str(),
                run.sim.end_time().unwrap_or_else(|| run.sim.time())
            )),
            StepError::NoController => PyValueError::new_err(
                "step(): the simulation has no controller: give command=(tau_u, tau_q, tau_r) (REMUS 100: or inputs=(delta_r, delta_s, n))",
            ),
            StepError::Io(e) => PyIOError::new_err(e.to_string()),
            e => PyValueError::new_err(format!("step(): {e}")),
        })
    }

    /// Time of the present sample, t = k h [s].
    #[getter]
    fn t(&self) -> f64 {
        self.run.sim.time()
    }

    /// Control period h [s].
    #[getter]
    fn h(&self) -> f64 {
        self.run.sim.h()
    }

    /// The true state at t, float64 array in the CSV's order (x y z theta
    /// psi u v w q r; REMUS 100: x y z phi theta psi u v w p q r) [m, rad,
    /// m/s, rad/s].
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.run.sim.full_state()[..self.run.measured.len()])
    }

    /// What the controller measures at t (after the scenario's sensors),
    /// in the order of `state`.
    #[getter]
    fn measured<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let sim = &self.run.sim;
        let mut out = vec![0.0; self.run.measured.len()];
        self.run
            .measured
            .fill(&mut out, sim.measured(), sim.full_state());
        PyArray1::from_vec(py, out)
    }

    /// The reference at t (a new `Reference`; kb(t) of the scenario).
    #[getter]
    fn reference(&self) -> PyReference {
        let sim = &self.run.sim;
        let scenario = &self.run.scenario.inner;
        PyReference::of(
            sim.time(),
            sim.reference(),
            &scenario.trajectory.jerk(sim.time()),
            &scenario.controller.barrier,
        )
    }

    /// The body-frame tracking errors of the true state at t (the CSV's
    /// `xe, ye, ze`) [m].
    #[getter]
    fn errors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        errors_array(py, self.run.sim.errors())
    }

    /// The body-frame tracking errors of the measured state at t (what
    /// the controller is given) [m].
    #[getter]
    fn measured_errors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        errors_array(py, self.run.sim.measured_errors())
    }

    /// The barrier bound kb(t) [m].
    #[getter]
    fn kb(&self) -> f64 {
        self.run.sim.barrier_terms().kb
    }

    /// Whether the run has ended (`step()` raises `RuntimeError`).
    #[getter]
    fn done(&self) -> bool {
        self.run.sim.is_done()
    }

    /// How the run ended ("finished", "non_finite", "pitch_limit",
    /// "barrier_lost", "interrupted"), or `None` while it runs.
    #[getter]
    fn end(&self) -> Option<&'static str> {
        self.run.sim.end().map(EndReason::as_str)
    }

    /// The scenario being simulated (the drawn one after `reset(seed=...)`).
    #[getter]
    fn scenario(&self) -> PyScenario {
        self.run.scenario.clone()
    }

    /// The `RunResult` of the run: its recorded columns, metrics and end,
    /// as `auvtrack.run` gives them. Ends a run still going (its end is
    /// then "interrupted"; the last sample recorded is the one before t);
    /// the same object on every call until `reset()`.
    fn result(&mut self, py: Python<'_>) -> PyResult<Py<RunResult>> {
        let run = &mut self.run;
        if let Some(r) = &run.result {
            return Ok(r.clone_ref(py));
        }
        let outcome = run
            .sim
            .finish(&mut [&mut run.metrics, &mut run.columns])
            .map_err(|e| PyIOError::new_err(e.to_string()))?;
        let name = match &self.choice {
            Choice::Builtin(kind) => kind.name().to_string(),
            Choice::External => PYTHON.to_string(),
            Choice::Object(obj) => user_label(obj.bind(py))?,
        };
        let result = Py::new(
            py,
            RunResult::new(
                &run.scenario,
                &name,
                &outcome,
                &run.metrics,
                std::mem::take(&mut run.columns.columns),
            )
            .on_plant(run.plant.clone()),
        )?;
        run.result = Some(result.clone_ref(py));
        Ok(result)
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation(scenario={:?}, t={}, end={:?})",
            self.run.scenario.inner.name,
            self.run.sim.time(),
            self.run.sim.end().map(EndReason::as_str)
        )
    }
}
