//! `auvtrack.trim` and `auvtrack.linearize` (docs/model.md §22): the
//! bindings of `auvtrack_core::linear` for a scenario's vehicle or a
//! `Remus100` object. The named tuples `Trim` and `Linearization` are
//! made in `python/auvtrack/linear.py` from the plain tuples returned here.

use auvtrack_core::linear::{
    LinearModel, LinearizeError, TrimCondition, Vertical, linearize, trim,
};
use auvtrack_core::remus100::NOMINAL_CRUISE_SPEED;
use auvtrack_sim::scenario::VehicleKind;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

use crate::remus::PyRemus100;
use crate::scenario::{PyScenario, scenario_error};

/// The model a `scenario_or_vehicle` and `model` name.
fn model_of(arg: &Bound<'_, PyAny>, model: &str) -> PyResult<Box<dyn LinearModel>> {
    let nominal = match model {
        "true" => false,
        "nominal" => true,
        other => {
            return Err(PyValueError::new_err(format!(
                "model: expected \"true\" or \"nominal\", not {other:?}"
            )));
        }
    };
    if let Ok(remus) = arg.cast::<PyRemus100>() {
        let vehicle = remus.get().inner;
        return Ok(if nominal {
            Box::new(
                vehicle
                    .nominal_params(NOMINAL_CRUISE_SPEED)
                    .map_err(scenario_error)?,
            )
        } else {
            Box::new(vehicle)
        });
    }
    let scenario = PyScenario::from_arg(arg).map_err(|e| {
        if e.is_instance_of::<PyTypeError>(arg.py()) {
            PyTypeError::new_err(format!(
                "scenario_or_vehicle: expected a Scenario, a built-in scenario name, a file path or a Remus100, not {}",
                arg.get_type().name().map_or("?".into(), |n| n.to_string())
            ))
        } else {
            e
        }
    })?;
    let s = &scenario.inner;
    Ok(match (s.vehicle.kind, nominal) {
        (_, true) => Box::new(s.nominal_model().map_err(scenario_error)?),
        (VehicleKind::Wl2, false) => Box::new(s.model.nominal.scaled(&s.model.true_factors)),
        (VehicleKind::Remus100, false) => Box::new(s.remus100()),
    })
}

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// (state, inputs, state_names, input_names) of a trim.
type TrimTuple<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Vec<String>,
    Vec<String>,
);

/// The equilibrium of a steady run (see `auvtrack.trim`).
#[pyfunction]
#[pyo3(signature = (scenario_or_vehicle, speed, pitch = None, depth_rate = None, turn_rate = 0.0, model = "true"))]
pub fn _trim<'py>(
    py: Python<'py>,
    scenario_or_vehicle: &Bound<'py, PyAny>,
    speed: f64,
    pitch: Option<f64>,
    depth_rate: Option<f64>,
    turn_rate: f64,
    model: &str,
) -> PyResult<TrimTuple<'py>> {
    let vertical = match (pitch, depth_rate) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err(
                "trim: give pitch or depth_rate, not both (one fixes the other)",
            ));
        }
        (Some(p), None) => Vertical::Pitch(p),
        (None, d) => Vertical::DepthRate(d.unwrap_or(0.0)),
    };
    let m = model_of(scenario_or_vehicle, model)?;
    let lm = &*m;
    let condition = TrimCondition {
        speed,
        vertical,
        turn_rate,
    };
    let point = trim(lm, &condition).map_err(|e| PyValueError::new_err(format!("trim: {e}")))?;
    Ok((
        point.state.into_pyarray(py),
        point.inputs.into_pyarray(py),
        names(lm.state_names()),
        names(lm.input_names()),
    ))
}

/// (A, B, C, D, state_names, input_names, output_names).
type LinearTuple<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Vec<String>,
    Vec<String>,
    Vec<String>,
);

/// The Jacobians at a state and input (see `auvtrack.linearize`).
#[pyfunction]
#[pyo3(signature = (scenario_or_vehicle, state, inputs, model = "true"))]
pub fn _linearize<'py>(
    py: Python<'py>,
    scenario_or_vehicle: &Bound<'py, PyAny>,
    state: Vec<f64>,
    inputs: Vec<f64>,
    model: &str,
) -> PyResult<LinearTuple<'py>> {
    let m = model_of(scenario_or_vehicle, model)?;
    let lm = &*m;
    let (sn, inn) = (lm.state_names(), lm.input_names());
    let lin = linearize(lm, &state, &inputs).map_err(|e| match e {
        LinearizeError::Length { .. } => PyValueError::new_err(format!(
            "linearize: this model has {} states ({}) and {} inputs ({}); got {} and {}",
            sn.len(),
            sn.join(", "),
            inn.len(),
            inn.join(", "),
            state.len(),
            inputs.len()
        )),
        invalid => PyValueError::new_err(format!("linearize: {invalid}")),
    })?;
    let (n, mm, p) = lin.dims;
    let matrix = |v: Vec<f64>, rows: usize, cols: usize| -> PyResult<Bound<'py, PyArray2<f64>>> {
        v.into_pyarray(py).reshape([rows, cols])
    };
    Ok((
        matrix(lin.a, n, n)?,
        matrix(lin.b, n, mm)?,
        matrix(lin.c, p, n)?,
        matrix(lin.d, p, mm)?,
        names(sn),
        names(inn),
        names(&sn[..p]),
    ))
}
