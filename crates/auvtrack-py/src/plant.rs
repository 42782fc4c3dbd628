//! A vehicle model written in Python (`run(..., plant=obj)`,
//! `Simulation(..., plant=obj)`): [`PyDynamics`] implements
//! `auvtrack_sim::user_plant::VehicleDynamics` by calling the object's
//! `derivatives(t, state, inputs)` at every RK4 stage, with the GIL held
//! only for that call.
//!
//! The object: `state_names` (a sequence of names holding at least the ten
//! states `x y z theta psi u v w q r`), optionally `input_names` (the body
//! forces τ (`tau_u`, `tau_q`, `tau_r`), the default, or three names of
//! its own inputs, which an actuator-level controller or the caller gives
//! every period) and `initial_state` (one value per state; without it the
//! scenario's `[initial]` ten states and zero elsewhere), and
//! `derivatives(t, state, inputs) -> dstate` (t \[s\], the state as a
//! float64 array updated in place at every call, the inputs as a tuple of
//! three; one finite number per state back).

use std::sync::Arc;

use auvtrack_sim::Scenario;
use auvtrack_sim::user_plant::{UserPlant, UserState, VehicleDynamics};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

use crate::controller::VehicleInputs;
use crate::guard::{ErrorSlot, keep_noted};

use auvtrack_core::linear::TAU_NAMES;

/// Calls of `derivatives` between two looks for a pending signal (Ctrl-C).
const SIGNAL_EVERY: u64 = 1024;

/// A Python object's `derivatives` as the right-hand side of the loop's RK4.
struct PyDynamics {
    obj: Py<PyAny>,
    /// The state handed to `derivatives`, updated in place.
    state: Py<PyArray1<f64>>,
    error: ErrorSlot,
    calls: u64,
}

impl PyDynamics {
    fn call(
        &mut self,
        py: Python<'_>,
        t: f64,
        state: &[f64],
        inputs: &[f64; 3],
        out: &mut [f64],
    ) -> PyResult<()> {
        self.calls += 1;
        if self.calls % SIGNAL_EVERY == 0 {
            py.check_signals()?;
        }
        let array = self.state.bind(py);
        {
            // Safety: the array is ours (made for this plant); no Rust view
            // of it is alive and no Python code runs during this write.
            unsafe { array.as_slice_mut() }?.copy_from_slice(state);
        }
        let inputs = (inputs[0], inputs[1], inputs[2]);
        let back = self
            .obj
            .bind(py)
            .call_method1(pyo3::intern!(py, "derivatives"), (t, array, inputs))?;
        let values: Vec<f64> = back.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "derivatives() returned {}, not a sequence of {} numbers",
                back.get_type().name().map_or("?".into(), |n| n.to_string()),
                out.len()
            ))
        })?;
        if values.len() != out.len() {
            return Err(PyValueError::new_err(format!(
                "derivatives() returned {} values for {} states",
                values.len(),
                out.len()
            )));
        }
        out.copy_from_slice(&values);
        Ok(())
    }
}

impl VehicleDynamics for PyDynamics {
    fn derivatives(
        &mut self,
        t: f64,
        state: &[f64],
        inputs: &[f64; 3],
        out: &mut [f64],
    ) -> Result<(), String> {
        Python::attach(|py| {
            self.call(py, t, state, inputs, out).map_err(|err| {
                // (Ctrl-C too: the run ends and the KeyboardInterrupt is raised.)
                let text = err.to_string();
                let note = format!("in the plant's derivatives() at t = {t} s");
                keep_noted(py, &self.error, err, note);
                text
            })
        })
    }
}

/// A Python vehicle model made ready for a run of `scenario`.
pub struct PlantObject {
    /// The model's name (its class's), for the saved folder.
    pub name: String,
    /// The plant.
    pub plant: UserPlant,
    /// Its state at t = 0.
    pub initial: UserState,
    /// Where its first exception is kept.
    pub error: ErrorSlot,
}

impl PlantObject {
    /// Read `obj`'s `state_names`, `input_names` and `initial_state` for a
    /// run of `scenario`; `TypeError`/`ValueError` naming what is wrong.
    pub fn new(py: Python<'_>, obj: &Bound<'_, PyAny>, scenario: &Scenario) -> PyResult<Self> {
        if !obj.hasattr("derivatives")? {
            return Err(PyTypeError::new_err(
                "plant: expected an object with state_names and derivatives(t, state, inputs)",
            ));
        }
        let names: Vec<String> = obj
            .getattr("state_names")
            .and_then(|n| n.extract())
            .map_err(|_| PyTypeError::new_err("plant.state_names: expected a sequence of str"))?;
        let own_inputs = match obj.getattr("input_names") {
            Ok(inputs) => {
                let inputs: Vec<String> = inputs.extract().map_err(|_| {
                    PyTypeError::new_err("plant.input_names: expected a sequence of str")
                })?;
                (inputs != TAU_NAMES).then_some(inputs)
            }
            Err(_) => None,
        };
        let error = ErrorSlot::default();
        let n = names.len();
        let dynamics = PyDynamics {
            obj: obj.clone().unbind(),
            state: PyArray1::zeros(py, n, false).unbind(),
            error: Arc::clone(&error),
            calls: 0,
        };
        let refused = |e: auvtrack_sim::user_plant::UserPlantError| {
            PyValueError::new_err(format!("plant: {e}"))
        };
        let mut plant = UserPlant::new(Box::new(dynamics), names).map_err(refused)?;
        if let Some(inputs) = own_inputs {
            plant = plant.with_inputs(inputs).map_err(|e| {
                PyValueError::new_err(format!(
                    "plant.input_names: {e} (or {TAU_NAMES:?}, the body forces)"
                ))
            })?;
        }
        let initial = match obj.getattr("initial_state") {
            Ok(values) if !values.is_none() => {
                let values: Vec<f64> = values.extract().map_err(|_| {
                    PyTypeError::new_err("plant.initial_state: expected a sequence of numbers")
                })?;
                plant
                    .state(&values)
                    .map_err(|e| PyValueError::new_err(format!("plant.initial_state: {e}")))?
            }
            _ => plant.state_from(&scenario.initial.state()),
        };
        let name = obj
            .get_type()
            .name()
            .map_or_else(|_| "python".to_string(), |n| n.to_string());
        Ok(Self {
            name,
            plant,
            initial,
            error,
        })
    }

    /// What the model takes from a controller.
    pub fn inputs(&self) -> VehicleInputs {
        if self.plant.takes_own_inputs() {
            VehicleInputs::Own
        } else {
            VehicleInputs::Tau
        }
    }
}
