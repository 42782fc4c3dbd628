//! The engines of `auvtrack.gym`: `_TrackingEnv` (one vehicle) and
//! `_TrackingVectorEnv` (many, stepped in one call with the GIL released,
//! over the cores) over `auvtrack_sim::tracking_env`, with the checks of
//! the actions a Gymnasium environment owes its caller. The Gymnasium
//! classes themselves are Python (`python/auvtrack/gym.py`).

use std::panic::{AssertUnwindSafe, catch_unwind};

use auvtrack_sim::metrics::METRIC_DOCS;
use auvtrack_sim::tracking_env::{
    EnvConfig, EnvError, OBSERVATION_BOUND, RewardWeights, TrackingEnv, TrackingEnvs, action_names,
    observation_components,
};
use auvtrack_sim::{ControllerKind, EndReason, MetricValue};
use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::guard::internal_error;
use crate::run::{kind_from_name, metric_to_py};
use crate::scenario::PyScenario;

/// The configuration from the keyword arguments; refused with the reason.
fn config(
    base: Option<&str>,
    residual_scale: Option<Vec<f64>>,
    [tracking, effort, terminal]: [f64; 3],
) -> PyResult<EnvConfig> {
    let weights = RewardWeights {
        tracking,
        effort,
        terminal,
    };
    let base = match base {
        None => None,
        Some(name) => match kind_from_name(name) {
            Some(k @ (ControllerKind::Adrc | ControllerKind::Smc)) => Some(k),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "base: `{name}` is not a built-in law (\"adrc\", \"smc\" or None for direct mode)"
                )));
            }
        },
    };
    let residual_scale = match residual_scale {
        None => None,
        Some(v) => Some(<[f64; 3]>::try_from(v.as_slice()).map_err(|_| {
            PyValueError::new_err(format!(
                "residual_scale: expected 3 numbers (one per action component), got {}",
                v.len()
            ))
        })?),
    };
    for (name, w) in [
        ("w_tracking", weights.tracking),
        ("w_effort", weights.effort),
        ("w_terminal", weights.terminal),
    ] {
        if !w.is_finite() {
            return Err(PyValueError::new_err(format!(
                "{name} = {w}: a reward weight must be finite"
            )));
        }
    }
    Ok(EnvConfig {
        base,
        residual_scale,
        weights,
    })
}

/// The Python exception of an environment error.
fn env_error(py: Python<'_>, e: EnvError) -> PyErr {
    match e {
        EnvError::ResetNeeded => match py
            .import("gymnasium.error")
            .and_then(|m| m.getattr("ResetNeeded"))
        {
            Ok(cls) => PyErr::from_value(
                cls.call1(("step(): the episode has ended: call reset() before stepping again",))
                    .unwrap_or_else(|e| e.into_value(py).into_bound(py).into_any()),
            ),
            Err(_) => PyRuntimeError::new_err(e.to_string()),
        },
        EnvError::Config(reason) => PyValueError::new_err(reason),
        e => PyValueError::new_err(e.to_string()),
    }
}

/// The action values of `value` read as float64, with its shape.
fn read_actions(value: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, Vec<usize>)> {
    if let Ok(a) = value.cast::<numpy::PyArrayDyn<f64>>() {
        let a = a.readonly();
        return Ok((a.as_array().iter().copied().collect(), a.shape().to_vec()));
    }
    if let Ok(a) = value.cast::<numpy::PyArrayDyn<f32>>() {
        let a = a.readonly();
        return Ok((
            a.as_array().iter().map(|x| f64::from(*x)).collect(),
            a.shape().to_vec(),
        ));
    }
    let np = value.py().import("numpy")?;
    let a = np
        .call_method1("asarray", (value, "float64"))
        .map_err(|_| {
            PyValueError::new_err(format!(
                "action: expected numbers in [-1, 1], not {}",
                value.repr().map_or("?".into(), |r| r.to_string())
            ))
        })?;
    let a = a.cast::<numpy::PyArrayDyn<f64>>()?.readonly();
    Ok((a.as_array().iter().copied().collect(), a.shape().to_vec()))
}

/// The actions of `value`, of shape `shape` with finite values in
/// \[−1, 1\] (clipped into it with `clip`); a `ValueError` naming what is wrong.
fn actions(value: &Bound<'_, PyAny>, shape: &[usize], clip: bool) -> PyResult<Vec<[f64; 3]>> {
    let (mut v, got) = read_actions(value)?;
    let show = |s: &[usize]| {
        let inner = s.iter().map(|n| n.to_string()).collect::<Vec<_>>();
        if inner.len() == 1 {
            format!("({},)", inner[0])
        } else {
            format!("({})", inner.join(", "))
        }
    };
    if got != shape {
        return Err(PyValueError::new_err(format!(
            "action: shape {} is not the action space's {}",
            show(&got),
            show(shape)
        )));
    }
    if let Some(i) = v.iter().position(|x| x.is_nan()) {
        return Err(PyValueError::new_err(format!(
            "action: component {i} is NaN"
        )));
    }
    if clip {
        v.iter_mut().for_each(|x| *x = x.clamp(-1.0, 1.0));
    } else if let Some(i) = v.iter().position(|x| !(-1.0..=1.0).contains(x)) {
        return Err(PyValueError::new_err(format!(
            "action: component {i} = {:?} is outside the action space [-1, 1] (clip_actions=True clips it)",
            v[i]
        )));
    }
    Ok(v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// A reset seed: a whole number from 0 to 2^64 − 1, or None.
fn seed(value: Option<Bound<'_, PyAny>>) -> PyResult<Option<u64>> {
    value
        .filter(|s| !s.is_none())
        .map(|s| crate::args::count_arg("reset(): seed", &s, 0))
        .transpose()
}

/// The episode's metrics as the dict of `metrics.json`'s names.
fn metrics_dict<'py>(py: Python<'py>, env: &TrackingEnv) -> PyResult<Option<Bound<'py, PyDict>>> {
    let Some(m) = env.metrics() else {
        return Ok(None);
    };
    let d = PyDict::new(py);
    for (name, value) in m.entries() {
        d.set_item(name, metric_to_py(py, value)?)?;
    }
    Ok(Some(d))
}

/// Values as a float32 or float64 array.
fn vector<'py>(py: Python<'py>, values: Vec<f64>, float64: bool) -> Bound<'py, PyAny> {
    if float64 {
        PyArray1::from_vec(py, values).into_any()
    } else {
        PyArray1::from_vec(py, values.iter().map(|x| *x as f32).collect()).into_any()
    }
}

/// Run `work` with the GIL released; a panic becomes a `RuntimeError`.
fn detached<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(work)))
        .map_err(|p| internal_error(p.as_ref()))
}

/// The static description of an environment: observation names, units,
/// scales, action names.
fn describe<'py>(py: Python<'py>, env: &TrackingEnv) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let components = observation_components(env.vehicle());
    let names: Vec<&str> = components.iter().map(|c| c.name).collect();
    let units: Vec<&str> = components.iter().map(|c| c.unit).collect();
    let scales: Vec<f64> = components.iter().map(|c| c.scale).collect();
    let docs: Vec<&str> = components.iter().map(|c| c.doc).collect();
    d.set_item("observation_names", names)?;
    d.set_item("observation_units", units)?;
    d.set_item("observation_scales", scales)?;
    d.set_item("observation_docs", docs)?;
    d.set_item("action_names", action_names(env.vehicle()).to_vec())?;
    d.set_item("observation_bound", OBSERVATION_BOUND)?;
    let metric_names: Vec<&str> = METRIC_DOCS.iter().map(|m| m.name).collect();
    d.set_item("metric_names", metric_names)?;
    d.set_item("vehicle", format!("{:?}", env.vehicle()).to_lowercase())?;
    Ok(d)
}

/// One vehicle's tracking environment (the engine of
/// `auvtrack.gym.TrackingEnv`).
#[pyclass(name = "_TrackingEnv", module = "auvtrack._core", unsendable)]
pub struct PyTrackingEnv {
    env: TrackingEnv,
    float64: bool,
    clip: bool,
    width: usize,
}

#[pymethods]
impl PyTrackingEnv {
    #[new]
    #[pyo3(signature = (scenario, *, base = None, residual_scale = None, w_tracking = 1.0, w_effort = 0.1, w_terminal = 100.0, float64 = false, clip_actions = false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenario: &Bound<'_, PyAny>,
        base: Option<&str>,
        residual_scale: Option<Vec<f64>>,
        w_tracking: f64,
        w_effort: f64,
        w_terminal: f64,
        float64: bool,
        clip_actions: bool,
    ) -> PyResult<Self> {
        let py = scenario.py();
        let scenario = PyScenario::from_arg(scenario)?;
        let weights = [w_tracking, w_effort, w_terminal];
        let config = config(base, residual_scale, weights)?;
        let env = TrackingEnv::new(&scenario.inner, &config).map_err(|e| env_error(py, e))?;
        let width = observation_components(env.vehicle()).len();
        Ok(Self {
            env,
            float64,
            clip: clip_actions,
            width,
        })
    }

    /// The names, units, scales and docs of the observation, the action's names.
    fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        describe(py, &self.env)
    }

    /// Start an episode (see `auvtrack.gym`); its first observation.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let seed = self::seed(seed)?;
        self.env.reset(seed).map_err(|e| env_error(py, e))?;
        Ok(self.observation(py))
    }

    /// One control period: (observation, reward, terminated, truncated).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, f64, bool, bool)> {
        let a = actions(action, &[3], self.clip)?;
        let t = self.env.step(&a[0]).map_err(|e| env_error(py, e))?;
        Ok((self.observation(py), t.reward, t.terminated, t.truncated))
    }

    /// The observation of the present sample.
    fn observation<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let mut out = vec![0.0; self.width];
        self.env.observe(&mut out);
        vector(py, out, self.float64)
    }

    /// The raw observation values (float64, unscaled, unclipped) and t [s].
    fn raw<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, f64) {
        let mut out = vec![0.0; self.width];
        self.env.raw(&mut out);
        let t = self.env.simulation().map_or(0.0, |s| s.time());
        (PyArray1::from_vec(py, out), t)
    }

    /// The episode's metrics once it has ended (`metrics.json`'s names), else None.
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        metrics_dict(py, &self.env)
    }

    /// How the episode ended ("finished", "barrier_lost" also when the
    /// true error reached kb first, "pitch_limit", "non_finite"), once it has.
    fn end(&self) -> Option<&'static str> {
        self.env.end().map(EndReason::as_str)
    }

    /// The true state of the present sample (the ten states x y z θ ψ u v w q r).
    fn state<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.env
            .simulation()
            .map(|s| PyArray1::from_slice(py, &s.state().to_array()))
    }
}

/// Many vehicles' tracking environments stepped together (the engine of
/// `auvtrack.gym.TrackingVectorEnv`).
#[pyclass(name = "_TrackingVectorEnv", module = "auvtrack._core", unsendable)]
pub struct PyTrackingVectorEnv {
    envs: TrackingEnvs,
    float64: bool,
    clip: bool,
    width: usize,
}

impl PyTrackingVectorEnv {
    fn batch<'py>(&self, py: Python<'py>, values: Vec<f64>) -> PyResult<Bound<'py, PyAny>> {
        let n = self.envs.envs().len();
        vector(py, values, self.float64).call_method1("reshape", ((n, self.width),))
    }

    /// Every environment's observation, one row each.
    fn observations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut obs = vec![0.0; self.envs.envs().len() * self.width];
        self.envs.observe(&mut obs);
        self.batch(py, obs)
    }
}

#[pymethods]
impl PyTrackingVectorEnv {
    #[new]
    #[pyo3(signature = (scenario, num_envs, *, base = None, residual_scale = None, w_tracking = 1.0, w_effort = 0.1, w_terminal = 100.0, float64 = false, clip_actions = false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenario: &Bound<'_, PyAny>,
        num_envs: i64,
        base: Option<&str>,
        residual_scale: Option<Vec<f64>>,
        w_tracking: f64,
        w_effort: f64,
        w_terminal: f64,
        float64: bool,
        clip_actions: bool,
    ) -> PyResult<Self> {
        let py = scenario.py();
        let scenario = PyScenario::from_arg(scenario)?;
        let weights = [w_tracking, w_effort, w_terminal];
        let config = config(base, residual_scale, weights)?;
        let n = usize::try_from(num_envs).map_err(|_| {
            PyValueError::new_err(format!(
                "num_envs = {num_envs}: there must be at least one environment"
            ))
        })?;
        let envs = TrackingEnvs::new(&scenario.inner, &config, n).map_err(|e| env_error(py, e))?;
        let width = observation_components(envs.envs()[0].vehicle()).len();
        Ok(Self {
            envs,
            float64,
            clip: clip_actions,
            width,
        })
    }

    /// As `_TrackingEnv.describe`.
    fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        describe(py, &self.envs.envs()[0])
    }

    /// Reset every environment (env i with seed + i); the observations.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let seed = self::seed(seed)?;
        let envs = &mut self.envs;
        detached(py, || envs.reset(seed))?.map_err(|e| env_error(py, e))?;
        self.observations(py)
    }

    /// Reset env i with `seeds[i]` (None: its next episode); the
    /// observations.
    fn reset_each<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<Option<Bound<'py, PyAny>>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let seeds = seeds
            .into_iter()
            .map(self::seed)
            .collect::<PyResult<Vec<_>>>()?;
        let envs = &mut self.envs;
        detached(py, || envs.reset_each(&seeds))?.map_err(|e| env_error(py, e))?;
        self.observations(py)
    }

    /// Step every environment (one that ended at the step before is reset
    /// instead): (observations, rewards, terminated, truncated, whether an
    /// episode ended).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        bool,
    )> {
        let n = self.envs.envs().len();
        let a = self::actions(actions, &[n, 3], self.clip)?;
        let mut obs = vec![0.0; n * self.width];
        let (mut rewards, mut term, mut trunc) = (vec![0.0; n], vec![false; n], vec![false; n]);
        let envs = &mut self.envs;
        detached(py, || {
            envs.step(&a, &mut obs, &mut rewards, &mut term, &mut trunc)
        })?
        .map_err(|e| env_error(py, e))?;
        let ended = term.iter().zip(&trunc).any(|(a, b)| *a || *b);
        Ok((
            self.batch(py, obs)?,
            PyArray1::from_vec(py, rewards),
            PyArray1::from_vec(py, term),
            PyArray1::from_vec(py, trunc),
            ended,
        ))
    }

    /// The raw observation values of every environment (float64, rows).
    fn raw<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let width = self.width;
        let mut out = vec![0.0; self.envs.envs().len() * width];
        for (env, row) in self.envs.envs().iter().zip(out.chunks_mut(width)) {
            env.raw(row);
        }
        PyArray1::from_vec(py, out)
            .into_any()
            .call_method1("reshape", ((self.envs.envs().len(), width),))
    }

    /// The ended episodes' metrics and ends: (table, flags, end, mask)
    /// with table[i, k] metric k (`describe()["metric_names"]`) of env i
    /// (float64: NaN where `metrics.json` writes null and for an env whose
    /// episode has not ended; flags as 0/1), flags the columns that are
    /// flags, end an object array of the end names (None elsewhere) and
    /// mask true for the envs whose episode has ended.
    #[allow(clippy::type_complexity)]
    fn ended<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        Vec<usize>,
        Bound<'py, PyAny>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let envs = self.envs.envs();
        let width = METRIC_DOCS.len();
        let mut table = vec![f64::NAN; envs.len() * width];
        let mut mask = vec![false; envs.len()];
        let mut flags = Vec::new();
        for ((env, row), ended) in envs.iter().zip(table.chunks_mut(width)).zip(&mut mask) {
            if let Some(m) = env.metrics() {
                let entries = m.entries();
                if flags.is_empty() {
                    flags = (0..width)
                        .filter(|&k| matches!(entries[k].1, MetricValue::Flag(_)))
                        .collect();
                }
                for (x, (_, v)) in row.iter_mut().zip(entries) {
                    *x = v.as_f64();
                }
                *ended = true;
            }
        }
        let table = PyArray1::from_vec(py, table)
            .into_any()
            .call_method1("reshape", ((envs.len(), width),))?;
        // An object array made in place (a list of 256 objects through
        // numpy.array cost more than the rest of this call).
        let end = PyArray1::from_iter(
            py,
            envs.iter().map(|e| match e.end() {
                Some(end) => PyString::intern(py, end.as_str()).into_any().unbind(),
                None => py.None(),
            }),
        )
        .into_any();
        Ok((table, flags, end, PyArray1::from_vec(py, mask)))
    }
}
