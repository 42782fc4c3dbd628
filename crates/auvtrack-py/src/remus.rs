//! `auvtrack.Remus100`: the REMUS 100 vehicle model of docs/remus100.md
//! §4 (rigid body, hydrodynamics, fins, propeller, actuator dynamics),
//! a thin wrapper of `auvtrack_core::remus100::Remus100::derivatives`.

use auvtrack_core::remus100::Remus100;
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// Three float64 arrays (eta_dot, nu_dot, u_actual_dot).
type Rates<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

/// `value` as `N` floats, or an error naming `name`.
fn vector<const N: usize>(name: &str, value: &Bound<'_, PyAny>) -> PyResult<[f64; N]> {
    let v: Vec<f64> = value
        .extract()
        .map_err(|_| PyTypeError::new_err(format!("{name}: expected a sequence of {N} floats")))?;
    v.try_into().map_err(|v: Vec<f64>| {
        PyValueError::new_err(format!("{name}: expected {N} values, got {}", v.len()))
    })
}

/// The REMUS 100 AUV's equations of motion (docs/remus100.md §4): the
/// time derivatives of its pose, velocities and actuator states.
///
/// `derivatives(eta, nu, u_actual, u_command, V_c=0.0, beta_c=0.0)`:
/// eta = (x, y, z, phi, theta, psi) [m, rad] (NED, z down),
/// nu = (u, v, w, p, q, r) [m/s, rad/s] (body frame),
/// u_actual = (delta_r, delta_s, n) the rudder and stern-plane angles
/// [rad] and propeller speed [rpm] as they are, u_command the same
/// commanded, and a constant current of speed V_c [m/s] toward the
/// direction beta_c [rad]. Returns (eta_dot, nu_dot, u_actual_dot) as
/// float64 arrays [m/s, rad/s; m/s², rad/s²; rad/s, rad/s, rpm/s].
#[pyclass(name = "Remus100", module = "auvtrack._core", frozen)]
#[derive(Clone, Debug, Default)]
pub struct PyRemus100 {
    pub(crate) inner: Remus100,
}

#[pymethods]
impl PyRemus100 {
    #[new]
    fn new() -> Self {
        Self {
            inner: Remus100::new(),
        }
    }

    /// (eta_dot, nu_dot, u_actual_dot) at the given state, commands and
    /// current (see the class docstring for the layout and units).
    #[pyo3(signature = (eta, nu, u_actual, u_command, V_c = 0.0, beta_c = 0.0))]
    // The signature is the Python interface (`V_c`, `beta_c` as the specification names them).
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn derivatives<'py>(
        &self,
        py: Python<'py>,
        eta: &Bound<'py, PyAny>,
        nu: &Bound<'py, PyAny>,
        u_actual: &Bound<'py, PyAny>,
        u_command: &Bound<'py, PyAny>,
        V_c: f64,
        beta_c: f64,
    ) -> PyResult<Rates<'py>> {
        let d = self.inner.derivatives(
            &vector::<6>("eta", eta)?,
            &vector::<6>("nu", nu)?,
            &vector::<3>("u_actual", u_actual)?,
            &vector::<3>("u_command", u_command)?,
            V_c,
            beta_c,
        );
        Ok((
            d.eta_dot.to_vec().into_pyarray(py),
            d.nu_dot.to_vec().into_pyarray(py),
            d.u_actual_dot.to_vec().into_pyarray(py),
        ))
    }

    fn __repr__(&self) -> &'static str {
        "Remus100()"
    }
}
