//! `BuiltinController`: the built-in laws (ADRC, SMC) as Python controller
//! objects with `step`, `observe` and `telemetry`, to wrap, modify or run
//! beside a controller of one's own. The law is the Rust one the CLI runs
//! (`auvtrack_sim::runner::builtin_controller`); this type only converts.

use auvtrack_core::{Command, Controller, ReferencePoint, Tracking};
use auvtrack_sim::runner::{LoopController, builtin_controller};
use auvtrack_sim::scenario::VehicleKind;
use numpy::PyReadonlyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use auvtrack_sim::record::loop_writes;

use crate::controller::{MeasuredVector, PyReference};
use crate::scenario::PyScenario;

/// A built-in control law of a scenario as a Python controller:
/// `BuiltinController("adrc" | "smc", scenario)`.
///
/// `step(t, measured, reference) -> (tau_u, tau_q, tau_r)` [N, N m, N m]
/// takes what `auvtrack.run` gives a controller of your own (the measured
/// state array in the CSV's state order — ten states for WL-II, twelve for
/// REMUS 100 — and a `Reference`); `observe(applied)` advances its
/// observers with the applied (τu, τq, τr); `telemetry()` returns its
/// channels (`Du_hat` …, `ud` …, `theta_star` …) by name. Run through
/// `auvtrack.run(scenario, controller=BuiltinController("adrc", scenario))`
/// it computes the built-in run's commands; unlike the built-in run it
/// cannot stop the run when the barrier is lost (a Python controller has
/// no stop request), so a run that loses it goes on to its end.
#[pyclass(name = "BuiltinController", module = "auvtrack._core", unsendable)]
pub struct PyBuiltinController {
    law: LoopController,
    vehicle: VehicleKind,
    measured: MeasuredVector,
    names: Vec<String>,
    channels: Vec<f64>,
    /// The channels `telemetry` returns: those the loop does not record
    /// itself (`theta_d`, `psi_d` are its reference columns).
    shown: Vec<usize>,
}

#[pymethods]
impl PyBuiltinController {
    #[new]
    fn new(kind: &Bound<'_, PyAny>, scenario: &Bound<'_, PyAny>) -> PyResult<Self> {
        let kind: String = kind
            .cast::<PyString>()
            .map_err(|_| PyTypeError::new_err("BuiltinController: the law is \"adrc\" or \"smc\""))?
            .extract()?;
        let kind = match kind.as_str() {
            "adrc" => auvtrack_sim::ControllerKind::Adrc,
            "smc" => auvtrack_sim::ControllerKind::Smc,
            other => {
                return Err(PyValueError::new_err(format!(
                    "BuiltinController: unknown law {other:?}: \"adrc\" or \"smc\""
                )));
            }
        };
        let sc = PyScenario::from_arg(scenario)?;
        let law = builtin_controller(&sc.inner, kind)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let names = law.channel_names();
        let shown = (0..names.len())
            .filter(|&i| !loop_writes(&names[i]))
            .collect();
        Ok(Self {
            shown,
            channels: vec![0.0; names.len()],
            names,
            vehicle: sc.inner.vehicle.kind,
            measured: MeasuredVector::of(sc.inner.vehicle.kind),
            law,
        })
    }

    /// The command of the control period at `t` [s] for the `measured`
    /// state (float64 array in the CSV's state order) and the `reference`
    /// (a `Reference`): `(tau_u, tau_q, tau_r)` [N, N m, N m].
    fn step(
        &mut self,
        t: f64,
        measured: PyReadonlyArray1<'_, f64>,
        reference: PyRef<'_, PyReference>,
    ) -> PyResult<(f64, f64, f64)> {
        let values = measured.as_slice()?;
        if values.len() != self.measured.len() {
            return Err(PyValueError::new_err(format!(
                "step: measured has {} values; this scenario's vehicle has {} ({})",
                values.len(),
                self.measured.len(),
                MeasuredVector::names(self.vehicle).join(", ")
            )));
        }
        let state = self.measured.project(values);
        let r = &*reference;
        let point = ReferencePoint {
            p: [r.xd, r.yd, r.zd],
            dp: [r.dxd, r.dyd, r.dzd],
            ddp: [r.ddxd, r.ddyd, r.ddzd],
        };
        let c = self
            .law
            .step(t, &state, values, &Tracking::new(&state, point));
        self.law.channels(&mut self.channels);
        Ok((c.tau_u, c.tau_q, c.tau_r))
    }

    /// Advance the observers with the applied input `(tau_u, tau_q, tau_r)`
    /// [N, N m, N m] of the period just stepped.
    fn observe(&mut self, applied: (f64, f64, f64)) {
        self.law.observe(&Command {
            tau_u: applied.0,
            tau_q: applied.1,
            tau_r: applied.2,
        });
    }

    /// The law's channels of its last step by name (`Du_hat` … [m/s²,
    /// rad/s²], `ud`, `qd`, `rd` …, `theta_star` … [rad]), but for those
    /// the loop records itself for any controller (`theta_d`, `psi_d`).
    fn telemetry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for &i in &self.shown {
            d.set_item(&self.names[i], self.channels[i])?;
        }
        Ok(d)
    }
}
