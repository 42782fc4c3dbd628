//! Building blocks for controllers written in Python: the tracking
//! differentiator (docs/model.md, tracking differentiator section) and
//! the reduced-order extended state observer (docs/model.md, RLESO
//! section), thin wrappers of `auvtrack_core::TrackingDifferentiator` and
//! `auvtrack_core::Rleso`, the types the built-in ADRC uses.

use auvtrack_core::{Rleso, TrackingDifferentiator};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Two float64 arrays (v1, v2).
type Pair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

fn positive(name: &str, value: f64) -> PyResult<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "{name} = {value}: must be a positive finite number"
        )))
    }
}

/// Han's discrete tracking differentiator: `v1` tracks the input signal,
/// `v2` is its derivative, with the acceleration bound `r` [unit/s²],
/// the step `h` [s] (one call per step) and the filter factor `h0` [s]
/// (`h0 ≥ h`; `None` means `h0 = h`). The first input starts it on the
/// signal with zero slope. The built-in ADRC filters u_d, q_d and r_d
/// with this type (`controller.td` in a scenario).
#[pyclass(name = "TrackingDifferentiator", module = "auvtrack._core")]
#[derive(Clone, Debug)]
pub struct PyTrackingDifferentiator {
    inner: TrackingDifferentiator,
}

#[pymethods]
impl PyTrackingDifferentiator {
    #[new]
    #[pyo3(signature = (r, h, h0 = None))]
    fn new(r: f64, h: f64, h0: Option<f64>) -> PyResult<Self> {
        let h0 = h0.unwrap_or(h);
        positive("r", r)?;
        positive("h", h)?;
        positive("h0", h0)?;
        if h0 < h {
            return Err(PyValueError::new_err(format!(
                "h0 = {h0}: must be at least h = {h}"
            )));
        }
        Ok(Self {
            inner: TrackingDifferentiator::new(r, h, h0),
        })
    }

    /// Feed one input sample `v`; returns the updated `(v1, v2)`.
    fn update(&mut self, v: f64) -> (f64, f64) {
        self.inner.update(v)
    }

    /// Feed a whole sequence (one sample per step); returns the arrays
    /// `(v1, v2)` after each sample.
    fn update_many<'py>(
        &mut self,
        py: Python<'py>,
        v: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Pair<'py>> {
        let v = v.as_slice()?;
        let mut v1 = Vec::with_capacity(v.len());
        let mut v2 = Vec::with_capacity(v.len());
        for &x in v {
            let (a, b) = self.inner.update(x);
            v1.push(a);
            v2.push(b);
        }
        Ok((v1.into_pyarray(py), v2.into_pyarray(py)))
    }

    /// The current `(v1, v2)` without feeding a sample.
    fn output(&self) -> (f64, f64) {
        self.inner.output()
    }

    /// Acceleration bound R [unit/s²].
    #[getter]
    fn r(&self) -> f64 {
        self.inner.r
    }

    /// Step h [s].
    #[getter]
    fn h(&self) -> f64 {
        self.inner.h
    }

    /// Filter factor h0 [s].
    #[getter]
    fn h0(&self) -> f64 {
        self.inner.h0
    }

    fn __repr__(&self) -> String {
        format!(
            "TrackingDifferentiator(r={}, h={}, h0={})",
            self.inner.r, self.inner.h, self.inner.h0
        )
    }
}

/// A reduced-order linear extended state observer for one measured
/// velocity ν with ν̇ = known + D: it estimates the total disturbance D
/// with bandwidth `omega` [rad/s], discretised with forward Euler
/// (`omega · h < 2`). Started at the velocity `nu0` with D̂ = 0. The
/// built-in ADRC runs one per channel (`controller.observer`).
#[pyclass(name = "Rleso", module = "auvtrack._core")]
#[derive(Clone, Debug)]
pub struct PyRleso {
    inner: Rleso,
}

#[pymethods]
impl PyRleso {
    #[new]
    #[pyo3(signature = (omega, nu0 = 0.0))]
    fn new(omega: f64, nu0: f64) -> PyResult<Self> {
        positive("omega", omega)?;
        if !nu0.is_finite() {
            return Err(PyValueError::new_err(format!(
                "nu0 = {nu0}: must be finite"
            )));
        }
        Ok(Self {
            inner: Rleso::new(omega, nu0),
        })
    }

    /// D̂, the disturbance estimate for the measured velocity `nu`.
    fn estimate(&self, nu: f64) -> f64 {
        self.inner.estimate(nu)
    }

    /// One observer step of `h` [s] with the step's measured velocity `nu`
    /// and the model-explained acceleration `known` (f + b τ with the
    /// applied input).
    fn update(&mut self, h: f64, nu: f64, known: f64) {
        self.inner.update(h, nu, known);
    }

    /// Bandwidth ω [rad/s].
    #[getter]
    fn omega(&self) -> f64 {
        self.inner.omega
    }

    fn __repr__(&self) -> String {
        format!("Rleso(omega={})", self.inner.omega)
    }
}
