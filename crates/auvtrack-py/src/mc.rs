//! `auvtrack.mc`, `auvtrack.McResult` and `auvtrack.merge_mc`: Monte Carlo
//! campaigns on `auvtrack_sim::montecarlo` (draws, parallel runs,
//! statistics, files and the merge of shards are all its own).

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use auvtrack_sim::folder::{OutputDir, Owner, sha256_hex};
use auvtrack_sim::montecarlo::{
    self, Campaign, CampaignError, CampaignId, ControllerRecord, Envelope, Plan, RunRecord, Shard,
    Summary,
};
use auvtrack_sim::output::{CampaignPart, Manifest, Status, seal};
use auvtrack_sim::{ControllerKind, Metrics, Scenario};
use numpy::IntoPyArray;
use pyo3::exceptions::{PyIOError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};

use crate::guard::{ScenarioError, background};
use crate::run::{end_from_name, end_name, kind_from_name, metric_from_py, metric_to_py};
use crate::scenario::{PyScenario, scenario_error};

/// The results of a campaign (or of one shard of it): per run and
/// controller the drawn values, every metric and how the run ended; the
/// statistics of `summary.json`; the |e|/kb(t) envelope.
#[pyclass(name = "McResult", module = "auvtrack._core", frozen)]
#[derive(Clone, Debug)]
pub struct McResult {
    campaign: Campaign,
    id: CampaignId,
    /// The resolved scenario TOML with its `[montecarlo]` table.
    resolved: String,
    source: String,
    records: Vec<RunRecord>,
    planned: u64,
    jobs: Option<usize>,
    wall_seconds: f64,
    samples: u64,
    merged_from: Vec<String>,
}

fn internal(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(format!("internal error: {e}"))
}

impl McResult {
    fn compute_summary(&self) -> Summary {
        Summary::compute(&self.campaign, &self.id, &self.records)
    }

    fn summary_text(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.compute_summary())
            .map(|s| s + "\n")
            .map_err(internal)
    }

    /// Write the output folder of `auvtrack mc --no-plots`.
    fn write_folder(&self, target: &Path, force: bool) -> PyResult<PathBuf> {
        let merged = !self.merged_from.is_empty();
        let command = if merged { "mc merge" } else { "mc" };
        let owner = Owner::new(command, &self.campaign.base().name, &self.source);
        let out = OutputDir::prepare(target, owner, force)
            .map_err(|e| PyIOError::new_err(e.to_string()))?;
        let io_err = |e: std::io::Error| PyIOError::new_err(format!("{}: {e}", target.display()));
        out.write("scenario.toml", &self.resolved).map_err(io_err)?;
        let (summary, _) =
            montecarlo::write_results(&out.file(""), &self.campaign, &self.id, &self.records)
                .map_err(io_err)?;
        let diverged = summary
            .controllers
            .0
            .iter()
            .map(|(name, c)| (name.clone(), c.diverged))
            .collect();
        let files = [
            "scenario.toml",
            montecarlo::RUNS_CSV,
            montecarlo::RATIO_TRACES_CSV,
            montecarlo::ENVELOPE_CSV,
            montecarlo::SUMMARY_JSON,
        ]
        .map(String::from)
        .to_vec();
        let wall = self.wall_seconds.max(1e-9);
        let mut manifest = Manifest::new(
            command,
            self.campaign.base(),
            &self.source,
            self.id.scenario_sha256.clone(),
        );
        manifest.campaign = Some(CampaignPart {
            campaign: self.id.clone(),
            runs_planned: self.planned,
            runs_completed: self.records.len(),
            diverged,
            jobs: self.jobs,
            wall_seconds: self.wall_seconds,
            runs_per_second: if merged {
                0.0
            } else {
                self.records.len() as f64 / wall
            },
            steps_per_second: if merged {
                0.0
            } else {
                self.samples as f64 / wall
            },
            merged_from: self.merged_from.clone(),
        });
        manifest.status = Status::of(
            self.records
                .iter()
                .flat_map(|r| r.controllers.iter().map(|c| c.end)),
            self.interrupted(),
        );
        manifest.files = files;
        seal(out, manifest)
            .map(|sealed| sealed.target)
            .map_err(|e| PyIOError::new_err(e.to_string()))
    }

    fn interrupted(&self) -> bool {
        (self.records.len() as u64) < self.planned
    }
}

/// A column of strings as a NumPy array (dtype `str`).
fn str_array<'py>(py: Python<'py>, values: Vec<String>) -> PyResult<Bound<'py, PyAny>> {
    py.import("numpy")?
        .call_method1("array", (PyList::new(py, values)?, "U"))
}

/// Parse the `shard=` argument: `(k, m)` or `"k/m"`.
fn shard_arg(arg: Option<&Bound<'_, PyAny>>) -> PyResult<Shard> {
    let Some(a) = arg.filter(|a| !a.is_none()) else {
        return Ok(Shard::WHOLE);
    };
    if let Ok(s) = a.cast::<PyString>() {
        return s
            .extract::<String>()?
            .parse::<Shard>()
            .map_err(PyValueError::new_err);
    }
    let (k, m): (i64, i64) = a.extract().map_err(|_| {
        PyTypeError::new_err("shard: expected a tuple (k, m) of ints with 1 ≤ k ≤ m, or \"k/m\"")
    })?;
    let k = u64::try_from(k).unwrap_or(0);
    let m = u64::try_from(m).unwrap_or(0);
    Shard::new(k, m).map_err(PyValueError::new_err)
}

/// A whole-number argument ≥ `min`: TypeError for another type, ValueError
/// below `min`.
fn count_arg(name: &str, arg: &Bound<'_, PyAny>, min: u64) -> PyResult<u64> {
    if arg.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected an int, not bool"
        )));
    }
    let v: i128 = arg.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "{name}: expected an int, not {}",
            arg.get_type().name().map_or("?".into(), |n| n.to_string())
        ))
    })?;
    u64::try_from(v)
        .ok()
        .filter(|v| *v >= min)
        .ok_or_else(|| PyValueError::new_err(format!("{name} = {v}: needs a whole number ≥ {min}")))
}

/// Run a Monte Carlo campaign over the draws of the scenario's
/// `[montecarlo]` table: run i draws from the ChaCha8 stream (seed, i) and
/// simulates both controllers on the same draw — the same numbers as
/// `auvtrack mc SCENARIO --runs N --seed S`. The GIL is released while it
/// runs; Ctrl-C raises `KeyboardInterrupt`.
///
/// scenario: a `Scenario`, a built-in name (`"paper-mc"`) or a file path,
///   with a `[montecarlo]` table.
/// runs: N, the runs of the whole campaign (indices 0 … N − 1).
/// seed: the campaign seed S (a whole number ≥ 0).
/// jobs: worker threads (`None`: one per core); the results do not depend
///   on it.
/// shard: `(k, m)` runs only the indices i with i mod m = k − 1; combine the
///   shards with `merge_mc`.
///
/// Returns an `McResult`. Raises `ScenarioError` for a scenario without a
/// `[montecarlo]` table or with an invalid one, `TypeError` / `ValueError`
/// for bad arguments.
#[pyfunction]
#[pyo3(signature = (scenario, runs, seed, jobs = None, shard = None))]
pub fn mc(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    runs: &Bound<'_, PyAny>,
    seed: &Bound<'_, PyAny>,
    jobs: Option<&Bound<'_, PyAny>>,
    shard: Option<&Bound<'_, PyAny>>,
) -> PyResult<McResult> {
    let sc = PyScenario::from_arg(scenario)?;
    let runs = count_arg("runs", runs, 1)?;
    let seed = count_arg("seed", seed, 0)?;
    let jobs = match jobs.filter(|j| !j.is_none()) {
        None => None,
        Some(j) => Some(usize::try_from(count_arg("jobs", j, 1)?).map_err(PyValueError::new_err)?),
    };
    let shard = shard_arg(shard)?;
    montecarlo::check_runs(runs)
        .map_err(|e| PyValueError::new_err(format!("runs = {runs}: {e}")))?;
    if let Some(j) = jobs {
        montecarlo::check_jobs(j).map_err(|e| PyValueError::new_err(format!("jobs = {j}: {e}")))?;
    }
    let scenario: &Scenario = &sc.inner;
    if scenario.montecarlo.is_empty() {
        return Err(ScenarioError::new_err(format!(
            "scenario `{}` has no [montecarlo] table: nothing to vary (see `auvtrack scenario show paper-mc`)",
            scenario.name
        )));
    }
    let campaign = Campaign::new(scenario).map_err(|problems| {
        scenario_error(auvtrack_sim::ScenarioError::Invalid {
            origin: sc.source.clone(),
            problems,
        })
    })?;
    let resolved = scenario.to_toml();
    let plan = Plan {
        seed,
        runs,
        shard,
        jobs: jobs.unwrap_or(0),
        keep_traces: 0,
    };
    let threads = jobs.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    let started = std::time::Instant::now();
    let outcome = background(py, |interrupt: &AtomicBool| {
        montecarlo::execute(&campaign, &plan, None, interrupt, &|| {})
    })?;
    let outcome = outcome.map_err(|e| match e {
        CampaignError::Draw(_) => scenario_error(e),
        other => PyRuntimeError::new_err(other.to_string()),
    })?;
    Ok(McResult {
        id: CampaignId {
            scenario_sha256: sha256_hex(&resolved),
            seed,
            runs,
            shard,
        },
        campaign,
        resolved,
        source: sc.source.clone(),
        records: outcome.records,
        planned: outcome.planned,
        jobs: Some(threads),
        wall_seconds: started.elapsed().as_secs_f64(),
        samples: outcome.samples,
        merged_from: Vec::new(),
    })
}

/// Combine the shards of one campaign exactly as `auvtrack mc merge` does
/// (same checks: one scenario, seed and run count, every run index once;
/// byte-identical `summary_json`). Each item is an `McResult` or the path of
/// a folder written by `McResult.save` or `auvtrack mc --shard`.
#[pyfunction]
pub fn merge_mc(py: Python<'_>, shards: &Bound<'_, PyAny>) -> PyResult<McResult> {
    if shards.is_instance_of::<PyString>() || shards.hasattr("__fspath__")? {
        return Err(PyTypeError::new_err(
            "merge_mc: expected a list of McResult or folder paths, not one path (a str is not a list of folders)",
        ));
    }
    let items: Vec<Bound<'_, PyAny>> = shards
        .try_iter()
        .map_err(|_| PyTypeError::new_err("merge_mc: expected a list of McResult or folder paths"))?
        .collect::<PyResult<_>>()?;
    let staging = tempfile::tempdir().map_err(|e| PyIOError::new_err(e.to_string()))?;
    let mut dirs = Vec::with_capacity(items.len());
    let mut names = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        if let Ok(r) = item.cast::<McResult>() {
            let dir = staging.path().join(format!("shard-{i}"));
            r.get().write_folder(&dir, false)?;
            names.push(format!("{}", r.get().id.shard));
            dirs.push(dir);
        } else if item.is_instance_of::<PyString>() || item.hasattr("__fspath__")? {
            let p: PathBuf = item.extract()?;
            names.push(p.display().to_string());
            dirs.push(p);
        } else {
            return Err(PyTypeError::new_err(format!(
                "merge_mc: item {i} is a {}, not an McResult or a folder path",
                item.get_type().name()?
            )));
        }
    }
    let started = std::time::Instant::now();
    let merged = py.detach(|| montecarlo::merge(&dirs)).map_err(|e| {
        // An in-memory shard is named as the caller knows it, not by the
        // temporary folder it was written to.
        let mut message = e.to_string();
        for (i, item) in items.iter().enumerate() {
            if item.cast::<McResult>().is_ok() {
                let dir = staging.path().join(format!("shard-{i}"));
                message = message.replace(
                    &dir.display().to_string(),
                    &format!("item {i} (McResult of shard {})", names[i]),
                );
            }
        }
        PyValueError::new_err(message)
    })?;
    Ok(McResult {
        planned: merged.id.runs,
        resolved: merged.scenario_toml,
        id: merged.id,
        campaign: merged.campaign,
        source: "mc merge".into(),
        records: merged.records,
        jobs: None,
        wall_seconds: started.elapsed().as_secs_f64(),
        samples: 0,
        merged_from: names,
    })
}

#[pymethods]
impl McResult {
    /// The `runs.csv` columns as `{name: NumPy array}`, one entry per run
    /// and controller in run order: `run` (int64), `controller` (str), the
    /// drawn values (float64, one per key path), every metric (float64;
    /// `barrier_violated` bool; a missing time NaN), `end` (str),
    /// `end_time` [s] (float64), `detail` (str).
    #[getter]
    fn runs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let rows: Vec<(&RunRecord, &ControllerRecord)> = self
            .records
            .iter()
            .flat_map(|r| r.controllers.iter().map(move |c| (r, c)))
            .collect();
        let run: Vec<i64> = rows.iter().map(|(r, _)| r.run as i64).collect();
        d.set_item("run", run.into_pyarray(py))?;
        d.set_item(
            "controller",
            str_array(
                py,
                rows.iter()
                    .map(|(_, c)| c.kind.name().to_string())
                    .collect(),
            )?,
        )?;
        for (j, key) in self.campaign.keys().iter().enumerate() {
            let v: Vec<f64> = rows.iter().map(|(r, _)| r.values[j]).collect();
            d.set_item(key, v.into_pyarray(py))?;
        }
        for (m, (name, template)) in Metrics::default().entries().iter().enumerate() {
            if let auvtrack_sim::MetricValue::Flag(_) = template {
                let v: Vec<bool> = rows
                    .iter()
                    .map(|(_, c)| c.metrics[m].as_f64() == 1.0)
                    .collect();
                d.set_item(*name, v.into_pyarray(py))?;
            } else {
                let v: Vec<f64> = rows.iter().map(|(_, c)| c.metrics[m].as_f64()).collect();
                d.set_item(*name, v.into_pyarray(py))?;
            }
        }
        d.set_item(
            "end",
            str_array(py, rows.iter().map(|(_, c)| end_name(c.end)).collect())?,
        )?;
        let t: Vec<f64> = rows.iter().map(|(_, c)| c.end_time).collect();
        d.set_item("end_time", t.into_pyarray(py))?;
        d.set_item(
            "detail",
            str_array(py, rows.iter().map(|(_, c)| c.detail.clone()).collect())?,
        )?;
        Ok(d)
    }

    /// `runs.csv` as a pandas `DataFrame` (one row per run and controller).
    /// Raises `ImportError` naming pandas when it is not installed.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = crate::guard::pandas(py)?;
        let runs = self.runs(py)?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("columns", runs.keys())?;
        pd.call_method("DataFrame", (runs,), Some(&kwargs))
    }

    /// `summary.json` of the CLI, exactly (str).
    #[getter]
    fn summary_json(&self) -> PyResult<String> {
        self.summary_text()
    }

    /// `summary.json` as a dict: per controller finished / diverged counts,
    /// barrier-violation rate and statistics of every metric; the paired
    /// ADRC-vs-SMC win rates; the drawn parameters' statistics.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?
            .call_method1("loads", (self.summary_text()?,))
    }

    /// `envelope.csv` as `{name: NumPy array}`: `t` [s], and per controller
    /// `<c>_n` (runs that reached t, int64), `<c>_p5`, `<c>_median`,
    /// `<c>_p95` of |e|/kb(t) (float64).
    #[getter]
    fn envelope<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let env = Envelope::compute(self.campaign.envelope_times(), &self.records);
        let d = PyDict::new(py);
        d.set_item("t", env.t.clone().into_pyarray(py))?;
        for (kind, points) in &env.controllers {
            let k = kind.name();
            let n: Vec<i64> = points.iter().map(|p| p.n as i64).collect();
            d.set_item(format!("{k}_n"), n.into_pyarray(py))?;
            let col = |f: fn(&montecarlo::EnvelopePoint) -> f64| -> Vec<f64> {
                points.iter().map(f).collect()
            };
            d.set_item(format!("{k}_p5"), col(|p| p.p5).into_pyarray(py))?;
            d.set_item(format!("{k}_median"), col(|p| p.median).into_pyarray(py))?;
            d.set_item(format!("{k}_p95"), col(|p| p.p95).into_pyarray(py))?;
        }
        Ok(d)
    }

    /// The campaign's scenario (with its `[montecarlo]` table).
    #[getter]
    fn scenario(&self) -> PyResult<PyScenario> {
        PyScenario::_from_state((self.source.clone(), self.resolved.clone()))
    }

    /// The campaign seed S.
    #[getter]
    fn seed(&self) -> u64 {
        self.id.seed
    }

    /// The shard `(k, m)` these results hold (`(1, 1)`: the whole campaign).
    #[getter]
    fn shard(&self) -> (u64, u64) {
        (self.id.shard.index(), self.id.shard.count())
    }

    /// The runs completed (each with both controllers).
    #[getter]
    fn runs_completed(&self) -> usize {
        self.records.len()
    }

    /// Wall time of the campaign [s].
    #[getter]
    fn wall_seconds(&self) -> f64 {
        self.wall_seconds
    }

    /// Control periods simulated (both controllers, all runs).
    #[getter]
    fn samples(&self) -> u64 {
        self.samples
    }

    /// Write the output folder `auvtrack mc --no-plots` writes
    /// (`scenario.toml`, `runs.csv`, `ratio_traces.csv`, `envelope.csv`,
    /// `summary.json`, `manifest.json`); a shard's folder merges with
    /// `auvtrack mc merge`. Returns the path.
    #[pyo3(signature = (dir, force = false))]
    fn save(&self, py: Python<'_>, dir: PathBuf, force: bool) -> PyResult<PathBuf> {
        let this = self.clone();
        py.detach(move || this.write_folder(&dir, force))
    }

    fn __repr__(&self) -> String {
        format!(
            "McResult(scenario={:?}, seed={}, runs={}, shard={}, completed={})",
            self.campaign.base().name,
            self.id.seed,
            self.id.runs,
            self.id.shard,
            self.records.len()
        )
    }

    /// Pickle support.
    fn _state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let records = PyList::empty(py);
        for r in &self.records {
            let controllers = PyList::empty(py);
            for c in &r.controllers {
                let metrics = PyList::empty(py);
                for m in &c.metrics {
                    metrics.append(metric_to_py(py, *m)?)?;
                }
                controllers.append((
                    c.kind.name(),
                    end_name(c.end),
                    c.detail.clone(),
                    c.end_time,
                    metrics,
                    c.ratio.clone(),
                ))?;
            }
            records.append((r.run, r.values.clone(), controllers))?;
        }
        let id = serde_json::to_string(&self.id).map_err(internal)?;
        (
            self.resolved.clone(),
            self.source.clone(),
            id,
            records,
            self.planned,
            self.jobs,
            self.wall_seconds,
            self.samples,
            self.merged_from.clone(),
        )
            .into_pyobject(py)
    }

    /// Rebuild from `_state()`.
    #[staticmethod]
    fn _from_state(state: &Bound<'_, PyAny>) -> PyResult<Self> {
        #[allow(clippy::type_complexity)]
        let (resolved, source, id, records, planned, jobs, wall_seconds, samples, merged_from): (
            String,
            String,
            String,
            Vec<(u64, Vec<f64>, Vec<Bound<'_, PyAny>>)>,
            u64,
            Option<usize>,
            f64,
            u64,
            Vec<String>,
        ) = state.extract()?;
        let scenario = Scenario::from_toml(&resolved, "pickle").map_err(scenario_error)?;
        let campaign = Campaign::new(&scenario).map_err(|problems| {
            scenario_error(auvtrack_sim::ScenarioError::Invalid {
                origin: "pickle".into(),
                problems,
            })
        })?;
        let id: CampaignId = serde_json::from_str(&id).map_err(internal)?;
        let templates = Metrics::default().entries();
        let mut out = Vec::with_capacity(records.len());
        for (run, values, controllers) in records {
            let mut cs = Vec::with_capacity(controllers.len());
            for c in controllers {
                let (kind, end, detail, end_time, metrics, ratio): (
                    String,
                    String,
                    String,
                    f64,
                    Vec<Bound<'_, PyAny>>,
                    Vec<f64>,
                ) = c.extract()?;
                let kind: ControllerKind = kind_from_name(&kind)
                    .ok_or_else(|| PyValueError::new_err(format!("unknown controller `{kind}`")))?;
                if metrics.len() != templates.len() {
                    return Err(PyValueError::new_err("pickle: wrong number of metrics"));
                }
                let metrics = templates
                    .iter()
                    .zip(&metrics)
                    .map(|((_, t), v)| metric_from_py(*t, v))
                    .collect::<PyResult<Vec<_>>>()?;
                cs.push(ControllerRecord {
                    kind,
                    end: end_from_name(&end)?,
                    detail,
                    end_time,
                    metrics,
                    ratio,
                });
            }
            out.push(RunRecord {
                run,
                values,
                controllers: cs,
            });
        }
        Ok(Self {
            campaign,
            id,
            resolved,
            source,
            records: out,
            planned,
            jobs,
            wall_seconds,
            samples,
            merged_from,
        })
    }
}
