//! A controller written in Python on the `auvtrack-sim` loop
//! (docs/model.md §15): [`PyController`] implements
//! `auvtrack_core::Controller` by calling the object's `step`, `observe`
//! and `telemetry` methods; `crate::run::run_object` runs it through the
//! scenario's plant, disturbances, current, actuators, sensors and metrics
//! (`auvtrack.Simulation` steps it).
//!
//! The GIL is held only while Python runs (one `step`, `observe` and
//! `telemetry` call per control period); the Rust loop runs without it.
//! Pending signals are checked every [`SIGNAL_EVERY`] periods, so Ctrl-C
//! ends the run with `KeyboardInterrupt`.

use std::mem::ManuallyDrop;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use auvtrack_core::Trajectory;
use auvtrack_core::remus100::Remus100State;
use auvtrack_core::{
    BarrierBound, Command, Controller, DesiredMotion, ReferencePoint, State, Tracking,
};
use auvtrack_sim::record::{PLAIN_COLUMN_NAME, loop_writes, plain_column_name};
use auvtrack_sim::scenario::{TrajectorySpec, VehicleKind};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};

use crate::guard::{ErrorSlot, keep_noted};

/// The controller name of a run of a Python controller object.
pub const PYTHON: &str = "python";

/// Control periods between two looks for a pending signal (Ctrl-C).
const SIGNAL_EVERY: u64 = 256;

/// The reference a Python controller gets at each control period: the
/// trajectory's position, velocity and acceleration, the desired attitude
/// and speed derived from its tangent (docs/model.md §10) and the barrier
/// bound kb(t) (docs/model.md §12). SI units. One object is updated in
/// place every period: copy what you keep.
#[pyclass(name = "Reference", module = "auvtrack._core", get_all)]
#[derive(Clone, Copy, Debug, Default)]
pub struct PyReference {
    /// Sample time t_k = k h \[s\].
    pub t: f64,
    /// Desired position x_d \[m\] (earth frame, x north).
    pub xd: f64,
    /// Desired position y_d \[m\].
    pub yd: f64,
    /// Desired depth z_d \[m\] (positive down).
    pub zd: f64,
    /// ẋ_d \[m/s\].
    pub dxd: f64,
    /// ẏ_d \[m/s\].
    pub dyd: f64,
    /// ż_d \[m/s\].
    pub dzd: f64,
    /// ẍ_d \[m/s²\].
    pub ddxd: f64,
    /// ÿ_d \[m/s²\].
    pub ddyd: f64,
    /// z̈_d \[m/s²\].
    pub ddzd: f64,
    /// Desired pitch θ_d = atan2(−ż_d, ρ_d) \[rad\].
    pub theta_d: f64,
    /// Desired yaw ψ_d = atan2(ẏ_d, ẋ_d), wrapped to \[−π, π) \[rad\]
    /// (the recorded `psi_d` column is its continuous branch).
    pub psi_d: f64,
    /// Desired speed U_d = |ṗ_d| \[m/s\] (the reference's speed; the
    /// `ud` column of the built-in runs is their virtual surge control).
    pub ud: f64,
    /// θ̇_d \[rad/s\].
    pub dtheta_d: f64,
    /// ψ̇_d \[rad/s\].
    pub dpsi_d: f64,
    /// U̇_d \[m/s²\].
    pub dud: f64,
    /// θ̈_d \[rad/s²\] (`DesiredMotion::second_derivatives`).
    pub ddtheta_d: f64,
    /// ψ̈_d \[rad/s²\].
    pub ddpsi_d: f64,
    /// Horizontal speed ρ_d = sqrt(ẋ_d² + ẏ_d²) \[m/s\].
    pub rho_d: f64,
    /// The scenario's barrier bound kb(t) \[m\].
    pub kb: f64,
    /// k̇b(t) \[m/s\].
    pub dkb: f64,
}

impl PyReference {
    /// The reference of time `t`: the trajectory's sample `rp`, its third
    /// derivative `jerk` and the bound kb(t).
    pub fn of(t: f64, rp: &ReferencePoint, jerk: &[f64; 3], barrier: &BarrierBound) -> Self {
        let d = DesiredMotion::from_reference(rp);
        let (ddtheta_d, ddpsi_d) = DesiredMotion::second_derivatives(rp, jerk);
        let (kb, dkb, _) = barrier.evaluate(t);
        Self {
            t,
            xd: rp.p[0],
            yd: rp.p[1],
            zd: rp.p[2],
            dxd: rp.dp[0],
            dyd: rp.dp[1],
            dzd: rp.dp[2],
            ddxd: rp.ddp[0],
            ddyd: rp.ddp[1],
            ddzd: rp.ddp[2],
            theta_d: d.theta_d,
            psi_d: d.psi_d,
            ud: d.ud,
            dtheta_d: d.dtheta_d,
            dpsi_d: d.dpsi_d,
            dud: d.dud,
            ddtheta_d,
            ddpsi_d,
            rho_d: rp.horizontal_speed(),
            kb,
            dkb,
        }
    }
}

#[pymethods]
impl PyReference {
    fn __repr__(&self) -> String {
        format!(
            "Reference(t={}, xd={}, yd={}, zd={}, theta_d={}, psi_d={}, ud={})",
            self.t, self.xd, self.yd, self.zd, self.theta_d, self.psi_d, self.ud
        )
    }
}

/// The Python objects of one run (dropped with the GIL held: the run's
/// simulation is handed back from the GIL-free loop).
struct Handles {
    step: Py<PyAny>,
    observe: Option<Py<PyAny>>,
    telemetry: Option<Py<PyAny>>,
    measured: Py<PyArray1<f64>>,
    reference: Py<PyReference>,
    /// Telemetry keys, as Python strings.
    keys: Vec<Py<PyString>>,
}

/// The state vector a Python controller measures and `Simulation` shows:
/// the 5-DOF states, or REMUS 100's rigid-body twelve (its actuator states
/// are not measured), in the CSV's order.
#[derive(Clone, Debug)]
pub struct MeasuredVector {
    /// For each entry, the index in `State` of the sensed value, or `None`
    /// for a state taken from the true full state.
    map: Vec<Option<usize>>,
}

impl MeasuredVector {
    /// The names of the vector of a `vehicle`.
    pub fn names(vehicle: VehicleKind) -> &'static [&'static str] {
        match vehicle {
            VehicleKind::Wl2 => &State::FIELDS,
            VehicleKind::Remus100 => &Remus100State::FIELDS[..12],
        }
    }

    /// The vector of a `vehicle`.
    pub fn of(vehicle: VehicleKind) -> Self {
        Self {
            map: Self::names(vehicle)
                .iter()
                .map(|n| State::FIELDS.iter().position(|f| f == n))
                .collect(),
        }
    }

    /// Its length.
    pub fn len(&self) -> usize {
        self.map.len()
    }

    /// The ten-state projection of a vector of this vehicle (the inverse
    /// of [`Self::fill`] on the measured states).
    pub fn project(&self, values: &[f64]) -> State {
        let mut state = [0.0; 10];
        for (value, m) in values.iter().zip(&self.map) {
            if let Some(i) = m {
                state[*i] = *value;
            }
        }
        State::from_array(state)
    }

    /// Write into `out` the measurement `measured` (of the ten-state
    /// projection), the other entries from the true `full` state.
    pub fn fill(&self, out: &mut [f64], measured: &State, full: &[f64]) {
        let sensed = measured.to_array();
        for ((o, m), f) in out.iter_mut().zip(&self.map).zip(full) {
            *o = m.map_or(*f, |i| sensed[i]);
        }
    }
}

/// A Python object as an `auvtrack_core::Controller`.
pub struct PyController {
    /// Dropped with the GIL held, on the dropping thread (see `Drop`).
    handles: ManuallyDrop<Handles>,
    measured: MeasuredVector,
    barrier: BarrierBound,
    /// The scenario's trajectory, for the reference's third derivative.
    trajectory: TrajectorySpec,
    channel_names: Vec<String>,
    channels: Vec<f64>,
    /// Control periods stepped.
    steps: u64,
    /// Whether `step` returns the vehicle's own inputs (its `output =
    /// "inputs"`), and those of the last step.
    commands_inputs: bool,
    inputs: Option<[f64; 3]>,
    /// Set to end the run (an exception, Ctrl-C).
    interrupt: Arc<AtomicBool>,
    /// The first Python exception of the run.
    error: Arc<Mutex<Option<PyErr>>>,
}

impl PyController {
    /// The flag that ends the controller's run (an exception, Ctrl-C).
    pub fn interrupt(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.interrupt)
    }

    fn failed(&self) -> bool {
        self.interrupt.load(Ordering::Relaxed)
    }

    /// Keep `err` (the first one) with the time of sample `t` noted, and
    /// end the run.
    fn fail(&self, py: Python<'_>, err: PyErr, method: &str, t: f64) {
        let note = format!(
            "in the controller's {method}() at t = {t} s (control period k = {})",
            self.steps.saturating_sub(1)
        );
        keep_noted(py, &self.error, err, note);
        self.interrupt.store(true, Ordering::Relaxed);
    }

    /// Call `step` and, if there is one, `telemetry`; the command, or the
    /// error with the name of the method that raised it.
    fn call(
        &mut self,
        py: Python<'_>,
        t: f64,
        measured: &State,
        full: &[f64],
        reference: &ReferencePoint,
    ) -> Result<Command, (PyErr, &'static str)> {
        let command = self
            .call_step(py, t, measured, full, reference)
            .map_err(|e| (e, "step"))?;
        self.call_telemetry(py).map_err(|e| (e, "telemetry"))?;
        if self.steps % SIGNAL_EVERY == 0 {
            py.check_signals().map_err(|e| (e, "step"))?;
        }
        Ok(command)
    }

    /// Call `step`; the command.
    fn call_step(
        &mut self,
        py: Python<'_>,
        t: f64,
        measured: &State,
        full: &[f64],
        reference: &ReferencePoint,
    ) -> PyResult<Command> {
        let h = &self.handles;
        let array = h.measured.bind(py);
        {
            // Safety: the array is ours (made for this run); no Rust view
            // of it is alive, Python code does not run during this write.
            let out = unsafe { array.as_slice_mut() }.map_err(PyErr::from)?;
            self.measured.fill(out, measured, full);
        }
        *h.reference.bind(py).borrow_mut() =
            PyReference::of(t, reference, &self.trajectory.jerk(t), &self.barrier);
        let ret = h.step.bind(py).call1((t, array, h.reference.bind(py)))?;
        let values = three_numbers(&ret).map_err(|e| {
            let what = if self.commands_inputs {
                "the vehicle's 3 inputs as floats (its output is \"inputs\")"
            } else {
                "(tau_u, tau_q, tau_r) as 3 floats [N, N m, N m]"
            };
            let err = PyTypeError::new_err(format!(
                "step() must return {what}, not {}",
                ret.repr().map_or("?".into(), |r| r.to_string())
            ));
            err.set_cause(py, Some(e));
            err
        })?;
        // An actuator-level controller's τ is zero (recorded as such).
        let command = if self.commands_inputs {
            self.inputs = Some(values);
            Command::default()
        } else {
            let [tau_u, tau_q, tau_r] = values;
            Command {
                tau_u,
                tau_q,
                tau_r,
            }
        };
        Ok(command)
    }

    /// Call `telemetry`, if there is one, into the channels.
    fn call_telemetry(&mut self, py: Python<'_>) -> PyResult<()> {
        let h = &self.handles;
        if let Some(tel) = &h.telemetry {
            let d = tel.bind(py).call0()?;
            let d = d
                .cast::<PyDict>()
                .map_err(|_| PyTypeError::new_err("telemetry() must return a dict[str, float]"))?;
            if d.len() != h.keys.len() {
                // A key the first call did not have would be dropped.
                let first: Vec<String> = self.channel_names.clone();
                let extra = d
                    .keys()
                    .iter()
                    .map(|k| k.str().map(|s| s.to_string()).unwrap_or_default())
                    .find(|k| !first.contains(k))
                    .unwrap_or_default();
                return Err(PyValueError::new_err(format!(
                    "telemetry() returned the key `{extra}`, which its first call did not have (the keys of the first call name the columns; return the same keys every time)"
                )));
            }
            for ((key, name), v) in h
                .keys
                .iter()
                .zip(&self.channel_names)
                .zip(&mut self.channels)
            {
                *v = match d.get_item(key.bind(py))? {
                    Some(x) => x.extract()?,
                    None => {
                        return Err(PyValueError::new_err(format!(
                            "telemetry() has no key `{name}` (the keys of its first call name the columns)"
                        )));
                    }
                };
            }
        }
        Ok(())
    }

    /// The Python controller's command, or NaN (which stops the run) once
    /// it has failed.
    fn command(
        &mut self,
        t: f64,
        measured: &State,
        full: &[f64],
        reference: &ReferencePoint,
    ) -> Command {
        const STOP: Command = Command {
            tau_u: f64::NAN,
            tau_q: f64::NAN,
            tau_r: f64::NAN,
        };
        if self.failed() {
            self.inputs = self.commands_inputs.then_some([f64::NAN; 3]);
            return STOP;
        }
        self.steps += 1;
        Python::attach(|py| match self.call(py, t, measured, full, reference) {
            Ok(c) => c,
            Err((e, method)) => {
                self.fail(py, e, method, t);
                self.inputs = self.commands_inputs.then_some([f64::NAN; 3]);
                STOP
            }
        })
    }
}

/// The three numbers `step` returned: a tuple, or any sequence of three.
fn three_numbers(ret: &Bound<'_, PyAny>) -> PyResult<[f64; 3]> {
    // Text and bytes are sequences too, but never a command.
    if ret.is_instance_of::<pyo3::types::PyBytes>()
        || ret.is_instance_of::<pyo3::types::PyByteArray>()
        || ret.is_instance_of::<pyo3::types::PyString>()
    {
        return Err(PyTypeError::new_err("bytes or text, not numbers"));
    }
    let (a, b, c) = match ret.cast::<PyTuple>() {
        Ok(t) => t.extract::<(f64, f64, f64)>()?,
        Err(_) => {
            let v: Vec<f64> = ret.extract()?;
            match v[..] {
                [a, b, c] => (a, b, c),
                _ => return Err(PyValueError::new_err(format!("{} values, not 3", v.len()))),
            }
        }
    };
    Ok([a, b, c])
}

impl Controller for PyController {
    fn name(&self) -> &str {
        PYTHON
    }

    fn step(&mut self, t: f64, measured: &State, full: &[f64], tracking: &Tracking) -> Command {
        self.command(t, measured, full, &tracking.reference)
    }

    fn observe(&mut self, applied: &Command) {
        let Some(observe) = &self.handles.observe else {
            return;
        };
        if self.failed() || !applied.is_finite() {
            return;
        }
        Python::attach(|py| {
            if let Err(e) = observe
                .bind(py)
                .call1(((applied.tau_u, applied.tau_q, applied.tau_r),))
            {
                let t = self.handles.reference.bind(py).borrow().t;
                self.fail(py, e, "observe", t);
            }
        });
    }

    fn channel_names(&self) -> Vec<String> {
        self.channel_names.clone()
    }

    fn channels(&self, out: &mut [f64]) {
        out.copy_from_slice(&self.channels);
    }

    fn plant_inputs(&self) -> Option<[f64; 3]> {
        self.inputs
    }
}

/// Whether the controller object `obj` declares `output = "inputs"` (its
/// `step` returns the vehicle's own inputs) rather than `"tau"` (the
/// default: the body forces); other values are refused.
fn declares_inputs(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    let output: String = match obj.getattr("output") {
        Ok(v) => v.extract().map_err(|_| {
            PyTypeError::new_err("controller.output: expected \"tau\" or \"inputs\"")
        })?,
        Err(e) if e.is_instance_of::<pyo3::exceptions::PyAttributeError>(obj.py()) => {
            return Ok(false);
        }
        Err(e) => return Err(e),
    };
    match output.as_str() {
        "tau" => Ok(false),
        "inputs" => Ok(true),
        other => Err(PyValueError::new_err(format!(
            "controller.output = {other:?}: expected \"tau\" (step returns tau_u, tau_q, tau_r) or \"inputs\" (the vehicle's own: REMUS 100's delta_r, delta_s, n, or a vehicle model's input_names)"
        ))),
    }
}

/// What a run's vehicle takes from a controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VehicleInputs {
    /// τ only (the 5-DOF vehicle, a model of one's own driven by τ).
    Tau,
    /// τ (allocated) or its own inputs (REMUS 100).
    Either,
    /// Its own inputs only (a model of one's own with `input_names`).
    Own,
}

impl VehicleInputs {
    /// What the scenario's own vehicle takes.
    pub fn of(scenario: &auvtrack_sim::Scenario) -> Self {
        match scenario.vehicle.kind {
            VehicleKind::Wl2 => Self::Tau,
            VehicleKind::Remus100 => Self::Either,
        }
    }

    /// `declared` (a controller's `output = "inputs"`) checked against the vehicle.
    fn check(self, declared: bool) -> PyResult<()> {
        match (self, declared) {
            (Self::Tau, true) => Err(PyValueError::new_err(
                "controller.output = \"inputs\": this vehicle takes tau only (REMUS 100 and a vehicle model with input_names of its own have inputs of their own)",
            )),
            (Self::Own, false) => Err(PyValueError::new_err(
                "the vehicle model takes inputs of its own (its input_names): its controller declares output = \"inputs\" and returns them from step",
            )),
            _ => Ok(()),
        }
    }
}

impl Drop for PyController {
    /// Release the Python objects now, with the GIL, on this thread: a
    /// campaign drops its controllers on the worker thread that built
    /// them, and an object that must stay on its thread (e.g. a
    /// `BuiltinController`) is then freed where it was made.
    fn drop(&mut self) {
        Python::attach(|_| {
            // Safety: dropped exactly once, here; never used after.
            unsafe { ManuallyDrop::drop(&mut self.handles) }
        });
    }
}

/// An optional method of `obj`: `None` when it has no attribute `name`.
fn method(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Option<Py<PyAny>>> {
    match obj.getattr(name) {
        Ok(m) if m.is_callable() => Ok(Some(m.unbind())),
        Ok(_) => Err(PyTypeError::new_err(format!(
            "controller.{name} is not a method"
        ))),
        Err(e) if e.is_instance_of::<pyo3::exceptions::PyAttributeError>(obj.py()) => Ok(None),
        Err(e) => Err(e),
    }
}

/// The telemetry keys of the first `telemetry()` call (made before the
/// run starts; its values are not recorded).
fn telemetry_keys(
    py: Python<'_>,
    telemetry: &Py<PyAny>,
    vehicle_columns: &[&str],
) -> PyResult<Vec<String>> {
    let d = telemetry.bind(py).call0()?;
    let d = d
        .cast::<PyDict>()
        .map_err(|_| PyTypeError::new_err("telemetry() must return a dict[str, float]"))?;
    let mut keys = Vec::with_capacity(d.len());
    for key in d.keys() {
        let key: String = key
            .extract()
            .map_err(|_| PyTypeError::new_err("telemetry() keys must be str"))?;
        if !plain_column_name(&key) {
            return Err(PyValueError::new_err(format!(
                "telemetry() key `{key}`: {PLAIN_COLUMN_NAME}"
            )));
        }
        if loop_writes(&key) || vehicle_columns.contains(&key.as_str()) {
            return Err(PyValueError::new_err(format!(
                "telemetry() key `{key}`: the loop records a column of that name; choose another"
            )));
        }
        keys.push(key);
    }
    Ok(keys)
}

impl PyController {
    /// The controller of the Python object `obj` for a run of `scenario`
    /// (its first `telemetry()` call names the channels), and the slot
    /// that will hold the first exception it raises.
    pub fn new(
        py: Python<'_>,
        scenario: &auvtrack_sim::Scenario,
        obj: &Bound<'_, PyAny>,
    ) -> PyResult<(Self, ErrorSlot)> {
        Self::for_vehicle(py, scenario, obj, VehicleInputs::of(scenario))
    }

    /// [`Self::new`] for a vehicle that takes `inputs` (a model of one's own).
    pub fn for_vehicle(
        py: Python<'_>,
        scenario: &auvtrack_sim::Scenario,
        obj: &Bound<'_, PyAny>,
        inputs: VehicleInputs,
    ) -> PyResult<(Self, ErrorSlot)> {
        let error = ErrorSlot::default();
        let controller = Self::build(
            py,
            scenario,
            obj,
            Arc::default(),
            Arc::clone(&error),
            inputs,
        )?;
        Ok((controller, error))
    }

    /// [`Self::new`] with the flag that ends the run and the slot for the
    /// first exception given (a campaign shares one of each among its
    /// runs, so that a failing controller stops the whole campaign).
    pub fn sharing(
        py: Python<'_>,
        scenario: &auvtrack_sim::Scenario,
        obj: &Bound<'_, PyAny>,
        interrupt: Arc<AtomicBool>,
        error: ErrorSlot,
    ) -> PyResult<Self> {
        Self::build(
            py,
            scenario,
            obj,
            interrupt,
            error,
            VehicleInputs::of(scenario),
        )
    }

    fn build(
        py: Python<'_>,
        scenario: &auvtrack_sim::Scenario,
        obj: &Bound<'_, PyAny>,
        interrupt: Arc<AtomicBool>,
        error: ErrorSlot,
        inputs: VehicleInputs,
    ) -> PyResult<Self> {
        if scenario.is_open_loop() {
            return Err(PyValueError::new_err(format!(
                "scenario `{}` is open loop (controller.kind = \"open_loop\"): it runs its schedule, not a controller of yours (as `auvtrack run` refuses --controller for it)",
                scenario.name
            )));
        }
        // An object with step(); else a plain function, called as step().
        let (step, observe, telemetry) = match method(obj, "step")? {
            Some(step) => (step, method(obj, "observe")?, method(obj, "telemetry")?),
            None if obj.is_callable() => (obj.clone().unbind(), None, None),
            None => {
                return Err(PyTypeError::new_err(
                    "controller: the object has no step() method and is not a function f(t, measured, reference)",
                ));
            }
        };
        let vehicle = scenario.vehicle.kind;
        let commands_inputs = declares_inputs(obj)?;
        inputs.check(commands_inputs)?;
        let vehicle_columns: Vec<&str> = match vehicle {
            VehicleKind::Wl2 => Vec::new(),
            VehicleKind::Remus100 => Remus100State::FIELDS
                .iter()
                .chain(&auvtrack_core::remus100::INPUT_NAMES)
                .copied()
                .collect(),
        };
        let channel_names = match &telemetry {
            Some(t) => telemetry_keys(py, t, &vehicle_columns)?,
            None => Vec::new(),
        };
        let measured = MeasuredVector::of(vehicle);
        let handles = Handles {
            step,
            observe,
            telemetry,
            measured: PyArray1::<f64>::zeros(py, measured.len(), false).unbind(),
            reference: Py::new(py, PyReference::default())?,
            keys: channel_names
                .iter()
                .map(|k| PyString::intern(py, k).unbind())
                .collect(),
        };
        Ok(Self {
            handles: ManuallyDrop::new(handles),
            measured,
            barrier: scenario.controller.barrier,
            trajectory: scenario.trajectory.clone(),
            channels: vec![0.0; channel_names.len()],
            channel_names,
            steps: 0,
            commands_inputs,
            inputs: None,
            interrupt,
            error,
        })
    }
}

/// The label of a run of the controller object `obj` (it names the CSV
/// and the report's column): its `name` attribute (1–64 ASCII letters,
/// digits, `_` or `-`, not a built-in's name; anything else is refused),
/// else its class name (a plain function: its `__name__`) sanitised into a
/// file stem ([`file_stem`]), else `python`.
pub fn user_label(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    let py = obj.py();
    if !obj.hasattr(pyo3::intern!(py, "name"))? {
        let class = if obj.is_instance_of::<pyo3::types::PyFunction>() {
            obj.getattr(pyo3::intern!(py, "__name__"))
                .and_then(|n| n.extract::<String>())
                .unwrap_or_default()
        } else {
            obj.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        };
        let stem = file_stem(&class);
        return Ok(match auvtrack_sim::montecarlo::check_label(&stem) {
            Ok(()) => stem,
            Err(_) => PYTHON.to_string(),
        });
    }
    let name = obj.getattr(pyo3::intern!(py, "name"))?;
    let label: String = name.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "controller.name: expected a str, the run's label, not {}",
            name.get_type().name().map_or("?".into(), |n| n.to_string())
        ))
    })?;
    auvtrack_sim::montecarlo::check_label(&label)
        .map_err(|e| PyValueError::new_err(format!("controller.name: {e}")))?;
    Ok(label)
}

/// `name` as a label: every character but ASCII letters, digits, `_` and
/// `-` becomes `_`, runs of `_` are one, none at either end, at most 64
/// bytes (`<lambda>` → `lambda`, `Pid Depth` → `Pid_Depth`).
fn file_stem(name: &str) -> String {
    let mut out = String::new();
    for c in name.chars() {
        let c = if c.is_ascii_alphanumeric() || c == '-' {
            c
        } else {
            '_'
        };
        if !(c == '_' && out.ends_with('_')) {
            out.push(c);
        }
    }
    let trimmed = out.trim_matches('_');
    trimmed[..trimmed.len().min(64)].to_string()
}
