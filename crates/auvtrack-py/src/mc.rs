//! `auvtrack.mc`, `auvtrack.McResult` and `auvtrack.merge_mc`: Monte Carlo
//! campaigns on `auvtrack_sim::montecarlo` (draws, parallel runs,
//! statistics, files and the merge of shards are all its own).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use auvtrack_sim::folder::sha256_hex;
use auvtrack_sim::montecarlo::{
    self, Campaign, CampaignError, CampaignId, ControllerFactory, ControllerRecord, Draw, Entrant,
    Envelope, Plan, RunRecord, Shard, ShardResults, Summary,
};
use auvtrack_sim::tune::CandidateFactory;
use auvtrack_sim::{Metrics, RunError, Scenario};
use auvtrack_study::Options;
use auvtrack_study::campaign::{self as written, Results};
use auvtrack_study::output::CampaignRun;
use numpy::IntoPyArray;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};

use crate::args::count_arg;
use crate::controller::PYTHON;
use crate::controller::PyController;
use crate::guard::{ErrorSlot, keep_noted, take_error};
use crate::guard::{ScenarioError, background, background_with};
use crate::run::{end_from_name, kind_from_name, metric_from_py, metric_to_py, saved};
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

    /// Write the output folder of `auvtrack mc` (`auvtrack_study::campaign`:
    /// the same files, README, manifest, figures and report).
    fn write_folder(&self, target: &Path, options: Options) -> PyResult<PathBuf> {
        let merged = !self.merged_from.is_empty();
        let command = if merged { "mc merge" } else { "mc" };
        let wall = self.wall_seconds.max(1e-9);
        let rate = |n: f64| if merged { 0.0 } else { n / wall };
        let run = CampaignRun {
            runs_planned: self.planned,
            jobs: self.jobs,
            wall_seconds: self.wall_seconds,
            runs_per_second: rate(self.records.len() as f64),
            steps_per_second: rate(self.samples as f64),
            merged_from: self.merged_from.clone(),
        };
        let results = Results {
            campaign: &self.campaign,
            id: &self.id,
            records: &self.records,
            interrupted: self.interrupted(),
        };
        let written = written::save(
            target,
            command,
            &self.source,
            &self.resolved,
            results,
            run,
            options,
        );
        saved(written.map(|c| c.folder))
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

/// Parse the `shard=` argument: `(k, m)` or `"k/m"`; errors name `shard`
/// and the value as given.
fn shard_arg(arg: Option<&Bound<'_, PyAny>>) -> PyResult<Shard> {
    let Some(a) = arg.filter(|a| !a.is_none()) else {
        return Ok(Shard::WHOLE);
    };
    let given = a.repr().map_or_else(|_| "?".to_string(), |r| r.to_string());
    let rule = "must be (k, m) or \"k/m\" with whole numbers 1 ≤ k ≤ m";
    let pair = if let Ok(s) = a.cast::<PyString>() {
        let text = s.extract::<String>()?;
        text.split_once('/')
            .and_then(|(k, m)| Some((k.trim().parse::<u64>().ok()?, m.trim().parse::<u64>().ok()?)))
    } else {
        match a.extract::<(Bound<'_, PyAny>, Bound<'_, PyAny>)>() {
            Ok((k, m))
                if !k.is_instance_of::<pyo3::types::PyBool>()
                    && !m.is_instance_of::<pyo3::types::PyBool>() =>
            {
                match (k.extract::<i128>(), m.extract::<i128>()) {
                    (Ok(k), Ok(m)) => {
                        Some((u64::try_from(k).unwrap_or(0), u64::try_from(m).unwrap_or(0)))
                    }
                    _ => return Err(PyTypeError::new_err(format!("shard = {given}: {rule}"))),
                }
            }
            _ => return Err(PyTypeError::new_err(format!("shard = {given}: {rule}"))),
        }
    };
    pair.and_then(|(k, m)| Shard::new(k, m).ok())
        .ok_or_else(|| PyValueError::new_err(format!("shard = {given}: {rule}")))
}

/// The `runs` and `shard` arguments of a campaign, checked together: a
/// shard that holds none of the runs is refused, naming `shard` as given.
fn runs_and_shard(
    runs: &Bound<'_, PyAny>,
    shard: Option<&Bound<'_, PyAny>>,
) -> PyResult<(u64, Shard)> {
    let runs = count_arg("runs", runs, 1)?;
    montecarlo::check_runs(runs)
        .map_err(|e| PyValueError::new_err(format!("runs = {runs}: {e}")))?;
    let parsed = shard_arg(shard)?;
    parsed.check_runs(runs).map_err(|e| {
        let given = shard
            .and_then(|a| a.repr().ok())
            .map_or_else(|| parsed.to_string(), |r| r.to_string());
        PyValueError::new_err(format!("shard = {given}: {e}"))
    })?;
    Ok((runs, parsed))
}

/// The shard `(k, m)` of a campaign of `runs` runs that `shard` names,
/// checked as `mc` checks it (private: `auvtrack.mc` splits it among its
/// worker processes).
#[pyfunction]
#[pyo3(signature = (shard, runs))]
pub fn _shard(shard: Option<&Bound<'_, PyAny>>, runs: &Bound<'_, PyAny>) -> PyResult<(u64, u64)> {
    let (_, shard) = runs_and_shard(runs, shard)?;
    Ok((shard.index(), shard.count()))
}

/// A Python controller factory as a campaign's [`ControllerFactory`]
/// (`factory(draw)` per run) and as the tuner's [`CandidateFactory`]
/// (`factory(draw, **params)` with a candidate's values named `names`):
/// the drawn `Scenario` carries its `seed` and `run`; its controller runs
/// as `auvtrack.run` runs one. The runs share one stop flag and one slot
/// for the first exception, so a factory or controller that raises ends
/// the campaign or the tuning with it.
pub struct PyFactory {
    factory: Py<PyAny>,
    names: Vec<String>,
    source: String,
    seed: u64,
    stop: Arc<AtomicBool>,
    error: ErrorSlot,
}

impl PyFactory {
    /// The factory `factory` of a campaign of `source` seeded `seed`
    /// (of a tuning: whose parameters are `names`).
    pub fn new(factory: Py<PyAny>, names: Vec<String>, source: &str, seed: u64) -> Self {
        Self {
            factory,
            names,
            source: source.to_string(),
            seed,
            stop: Arc::default(),
            error: ErrorSlot::default(),
        }
    }

    /// The flag a failing controller sets (hand it to the campaign as its
    /// interrupt).
    pub fn stop(&self) -> &AtomicBool {
        &self.stop
    }

    /// The first exception raised by the factory or a controller it built.
    pub fn take_error(&self) -> Option<PyErr> {
        take_error(&self.error)
    }

    fn call(
        &self,
        py: Python<'_>,
        values: &[f64],
        seed: u64,
        draw: &Draw,
    ) -> PyResult<PyController> {
        let scenario = PyScenario {
            inner: draw.scenario.clone(),
            source: self.source.clone(),
            drawn: Some((seed, draw.run)),
        };
        let kwargs = PyDict::new(py);
        for (name, value) in self.names.iter().zip(values) {
            kwargs.set_item(name, value)?;
        }
        let obj = self.factory.bind(py).call((scenario,), Some(&kwargs))?;
        PyController::sharing(
            py,
            &draw.scenario,
            &obj,
            Arc::clone(&self.stop),
            Arc::clone(&self.error),
        )
    }

    /// The controller of run `draw.run` of seed `seed` with parameters
    /// `values`; an exception is kept and stops the work.
    fn controller(
        &self,
        values: &[f64],
        seed: u64,
        draw: &Draw,
    ) -> Result<Box<dyn auvtrack_core::Controller + Send>, RunError> {
        Python::attach(|py| match self.call(py, values, seed, draw) {
            Ok(c) => Ok(Box::new(c) as Box<dyn auvtrack_core::Controller + Send>),
            Err(e) => {
                let note = format!("in the controller factory, building run {}", draw.run);
                keep_noted(py, &self.error, e, note);
                self.stop.store(true, Ordering::Relaxed);
                Err(RunError::WrongController(
                    "the controller factory raised".into(),
                ))
            }
        })
    }
}

impl ControllerFactory for PyFactory {
    fn build(&self, draw: &Draw) -> Result<Box<dyn auvtrack_core::Controller + Send>, RunError> {
        self.controller(&[], self.seed, draw)
    }
}

impl CandidateFactory for PyFactory {
    fn build(
        &self,
        values: &[f64],
        seed: u64,
        draw: &Draw,
    ) -> Result<Box<dyn auvtrack_core::Controller + Send>, RunError> {
        self.controller(values, seed, draw)
    }
}

/// The lineup of `at.mc`: the user's controller under `label` (if a
/// factory is given), then the built-ins of `compare`; without either the
/// scenario's built-in lineup.
fn lineup_arg(
    campaign: Campaign,
    user: bool,
    compare: Option<&Bound<'_, PyAny>>,
    label: Option<String>,
) -> PyResult<Campaign> {
    let compare: Option<Vec<String>> = match compare.filter(|c| !c.is_none()) {
        None => None,
        Some(c) if c.is_instance_of::<PyString>() => {
            return Err(PyTypeError::new_err(
                "compare: expected a list of built-in controller names, e.g. [\"adrc\"], not one str",
            ));
        }
        Some(c) => Some(c.extract().map_err(|_| {
            PyTypeError::new_err(
                "compare: expected a list of built-in controller names, e.g. [\"adrc\"]",
            )
        })?),
    };
    if !user && label.is_some() {
        return Err(PyValueError::new_err(
            "label: names the controller of a factory (controller=); none was given",
        ));
    }
    if !user && compare.is_none() {
        return Ok(campaign);
    }
    let mut lineup = Vec::new();
    if user {
        lineup.push(Entrant::User(label.unwrap_or_else(|| PYTHON.to_string())));
    }
    for name in compare.unwrap_or_default() {
        let kind = kind_from_name(&name).ok_or_else(|| {
            PyValueError::new_err(format!(
                "compare: `{name}` is not a built-in controller (\"adrc\", \"smc\", \"alos\")"
            ))
        })?;
        lineup.push(Entrant::Builtin(kind));
    }
    campaign
        .with_lineup(lineup)
        .map_err(|e| PyValueError::new_err(format!("controller/compare: {e}")))
}

/// Run a Monte Carlo campaign over the draws of the scenario's
/// `[montecarlo]` table: run i draws from the ChaCha8 stream (seed, i) and
/// simulates every controller of the campaign on the same draw — the same
/// numbers as `auvtrack mc SCENARIO --runs N --seed S`. The GIL is
/// released while it runs; Ctrl-C raises `KeyboardInterrupt`.
///
/// This is the in-process engine behind `auvtrack.mc` (which adds worker
/// processes for `jobs > 1` with a controller factory); see its help.
#[pyfunction]
#[pyo3(signature = (scenario, runs, seed, jobs = None, shard = None, controller = None, compare = None, label = None))]
#[allow(clippy::too_many_arguments)]
pub fn mc(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    runs: &Bound<'_, PyAny>,
    seed: &Bound<'_, PyAny>,
    jobs: Option<&Bound<'_, PyAny>>,
    shard: Option<&Bound<'_, PyAny>>,
    controller: Option<&Bound<'_, PyAny>>,
    compare: Option<&Bound<'_, PyAny>>,
    label: Option<String>,
) -> PyResult<McResult> {
    let sc = PyScenario::from_arg(scenario)?;
    let (runs, shard) = runs_and_shard(runs, shard)?;
    let seed = count_arg("seed", seed, 0)?;
    let jobs = match jobs.filter(|j| !j.is_none()) {
        None => None,
        Some(j) => Some(usize::try_from(count_arg("jobs", j, 1)?).map_err(PyValueError::new_err)?),
    };
    if let Some(j) = jobs {
        montecarlo::check_jobs(j).map_err(|e| PyValueError::new_err(format!("jobs = {j}: {e}")))?;
    }
    let controller = controller.filter(|c| !c.is_none());
    if let Some(c) = controller {
        if !c.is_callable() {
            return Err(PyTypeError::new_err(format!(
                "controller: in a campaign, a factory f(draw) -> controller (called once per run with the drawn Scenario), not {}",
                c.get_type().name().map_or("?".into(), |n| n.to_string())
            )));
        }
        if jobs.is_some_and(|j| j > 1) {
            return Err(PyValueError::new_err(
                "jobs > 1 with a controller factory runs worker processes: call auvtrack.mc, not auvtrack._core.mc",
            ));
        }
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
    let campaign = lineup_arg(campaign, controller.is_some(), compare, label)?;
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
    let factory =
        controller.map(|c| PyFactory::new(c.clone().unbind(), Vec::new(), &sc.source, seed));
    let started = std::time::Instant::now();
    let outcome = match &factory {
        None => background(py, |interrupt: &AtomicBool| {
            montecarlo::execute(&campaign, &plan, None, interrupt, &|| {})
        })?,
        Some(f) => {
            // Python controllers hold the GIL while they step: one thread.
            let plan = Plan { jobs: 1, ..plan };
            let outcome = background_with(py, f.stop(), |stop: &AtomicBool| {
                montecarlo::execute_with(
                    &campaign,
                    &[f as &dyn ControllerFactory],
                    &plan,
                    None,
                    stop,
                    &|| {},
                )
            })?;
            if let Some(err) = f.take_error() {
                return Err(err);
            }
            outcome
        }
    };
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
        jobs: Some(if factory.is_some() { 1 } else { threads }),
        wall_seconds: started.elapsed().as_secs_f64(),
        samples: outcome.samples,
        merged_from: Vec::new(),
    })
}

/// One item given to `merge_mc`, in the caller's order.
enum MergeItem {
    /// The results an `McResult` holds, named as the caller knows it.
    Held(ShardResults),
    /// A folder to read and check as `auvtrack mc merge` does.
    Folder(PathBuf),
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
    // An in-memory shard is named as the caller knows it; a folder is read
    // (and its files checked) as `auvtrack mc merge` reads it.
    let mut shards: Vec<MergeItem> = Vec::with_capacity(items.len());
    let mut names = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        if let Ok(r) = item.cast::<McResult>() {
            let r = r.get();
            names.push(format!("{}", r.id.shard));
            shards.push(MergeItem::Held(ShardResults {
                origin: PathBuf::from(format!("item {i} (McResult of shard {})", r.id.shard)),
                id: r.id.clone(),
                scenario_toml: r.resolved.clone(),
                records: r.records.clone(),
                traces: Vec::new(),
            }));
        } else if item.is_instance_of::<PyString>() || item.hasattr("__fspath__")? {
            let p: PathBuf = item.extract()?;
            names.push(p.display().to_string());
            shards.push(MergeItem::Folder(p));
        } else {
            return Err(PyTypeError::new_err(format!(
                "merge_mc: item {i} is a {}, not an McResult or a folder path",
                item.get_type().name()?
            )));
        }
    }
    let started = std::time::Instant::now();
    let merged = py
        .detach(|| {
            let shards = shards
                .into_iter()
                .map(|item| match item {
                    MergeItem::Held(results) => Ok(results),
                    MergeItem::Folder(dir) => montecarlo::read_shard(&dir),
                })
                .collect::<Result<_, _>>()?;
            montecarlo::merge_results(shards)
        })
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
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

/// The shards `parts` of one campaign run by `auvtrack.mc`'s worker
/// processes, as the result of shard `whole` run in one process: the
/// same records in run order, so the same summary and files bit for bit.
#[pyfunction]
pub fn _join_shards(
    parts: Vec<Bound<'_, PyAny>>,
    whole: (u64, u64),
    jobs: usize,
    wall_seconds: f64,
) -> PyResult<McResult> {
    let parts: Vec<McResult> = parts
        .iter()
        .map(|p| p.cast::<McResult>().map(|r| r.get().clone()))
        .collect::<Result<_, _>>()
        .map_err(|_| PyTypeError::new_err("_join_shards: expected McResult shards"))?;
    let shard = Shard::new(whole.0, whole.1).map_err(PyValueError::new_err)?;
    let Some(first) = parts.first() else {
        return Err(PyValueError::new_err("_join_shards: no shards"));
    };
    let same = |p: &McResult| {
        p.id.scenario_sha256 == first.id.scenario_sha256
            && p.id.seed == first.id.seed
            && p.id.runs == first.id.runs
            && p.campaign.lineup() == first.campaign.lineup()
    };
    if !parts.iter().all(same) {
        return Err(PyValueError::new_err(
            "_join_shards: the shards come from different campaigns",
        ));
    }
    let mut records: Vec<RunRecord> = parts.iter().flat_map(|p| p.records.clone()).collect();
    records.sort_by_key(|r| r.run);
    let expected = shard.runs(first.id.runs);
    let held: Vec<u64> = records.iter().map(|r| r.run).collect();
    let planned: u64 = parts.iter().map(|p| p.planned).sum();
    if planned != expected.len() as u64 || held.iter().any(|r| !shard.contains(*r)) {
        return Err(PyValueError::new_err(format!(
            "_join_shards: the shards do not partition shard {shard}"
        )));
    }
    Ok(McResult {
        campaign: first.campaign.clone(),
        id: CampaignId {
            shard,
            ..first.id.clone()
        },
        resolved: first.resolved.clone(),
        source: first.source.clone(),
        records,
        planned,
        jobs: Some(jobs),
        wall_seconds,
        samples: parts.iter().map(|p| p.samples).sum(),
        merged_from: Vec::new(),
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
                    .map(|(_, c)| c.controller.name().to_string())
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
            str_array(
                py,
                rows.iter()
                    .map(|(_, c)| c.end.as_str().to_string())
                    .collect(),
            )?,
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
        let env = Envelope::compute(
            self.campaign.envelope_times(),
            self.campaign.lineup(),
            &self.records,
        );
        let d = PyDict::new(py);
        d.set_item("t", env.t.clone().into_pyarray(py))?;
        for (entrant, points) in &env.controllers {
            let k = entrant.name();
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
        PyScenario::from_parts(self.source.clone(), &self.resolved, None)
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

    /// Write the output folder `auvtrack mc` writes (`scenario.toml`,
    /// `runs.csv`, `ratio_traces.csv`, `envelope.csv`, `summary.json`,
    /// `README.md`, `manifest.json`, `figures/`, `report.html`): the same
    /// files with the same bytes, but for the manifest's timings and the
    /// folder's path in the report. `plots=False` and `report=False` are
    /// the CLI's `--no-plots` and `--no-report` (no report without
    /// figures). A shard's folder merges with `auvtrack mc merge`. An
    /// earlier auvtrack campaign there is replaced; a folder with other
    /// files is refused unless `force`. Returns the path; raises `OSError`
    /// when the figures or the report fail (the data are written then).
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
                    c.controller.name(),
                    c.end.as_str(),
                    c.detail.clone(),
                    c.end_time,
                    metrics,
                    c.ratio.clone(),
                ))?;
            }
            records.append((r.run, r.values.clone(), controllers))?;
        }
        let id = serde_json::to_string(&self.id).map_err(internal)?;
        let lineup: Vec<&str> = self.campaign.lineup().iter().map(Entrant::name).collect();
        (
            lineup,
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
        let (
            lineup,
            resolved,
            source,
            id,
            records,
            planned,
            jobs,
            wall_seconds,
            samples,
            merged_from,
        ): (
            Vec<String>,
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
        let lineup = lineup
            .iter()
            .map(|name| Entrant::parse(name))
            .collect::<Result<Vec<_>, _>>()
            .map_err(PyValueError::new_err)?;
        let campaign = Campaign::new(&scenario)
            .map_err(|problems| {
                scenario_error(auvtrack_sim::ScenarioError::Invalid {
                    origin: "pickle".into(),
                    problems,
                })
            })?
            .with_lineup(lineup)
            .map_err(PyValueError::new_err)?;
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
                let controller = Entrant::parse(&kind).map_err(PyValueError::new_err)?;
                if metrics.len() != templates.len() {
                    return Err(PyValueError::new_err("pickle: wrong number of metrics"));
                }
                let metrics = templates
                    .iter()
                    .zip(&metrics)
                    .map(|((_, t), v)| metric_from_py(*t, v))
                    .collect::<PyResult<Vec<_>>>()?;
                cs.push(ControllerRecord {
                    controller,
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
