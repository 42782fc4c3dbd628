//! Monte Carlo robustness campaigns: many runs of one scenario
//! whose `[montecarlo]` table declares distributions over any numeric
//! scenario value by its key path, each run simulated with both
//! controllers on the same draw.
//!
//! # The `[montecarlo]` table
//!
//! ```toml
//! [montecarlo]
//! "model.true_factors.m11" = { uniform = [0.88, 1.32] }
//! "disturbance.u.terms[0].phase" = { uniform = [0.0, 6.283185307179586] }
//! "initial.psi" = { normal = { mean = 0.0, sd = 0.1, min = -0.3, max = 0.3 } }
//! "controller.td.h0" = { choice = [0.01, 0.02] }
//! ```
//!
//! Keys are [`KeyPath`]s into the scenario as it serializes (the keys of
//! the book's key reference, with `[i]` replaced by an index). The forms
//! of [`Distribution`] are `uniform`, `normal` (optionally truncated by
//! `min`/`max`) and `choice`. [`Campaign::new`] checks, naming the key:
//! the distribution's own numbers; that the path exists and holds a number
//! (or is an optional key that setting and re-reading accepts); that an
//! integer key gets a `choice` of whole numbers; and that the scenario is
//! valid at each end of each parameter's support, the others at their
//! base values ([`Distribution::probes`]; an untruncated normal is probed
//! far out, so on a key with a range limit it is an error).
//!
//! # Draws
//!
//! Run `i` of a campaign with seed `S` draws from its own
//! `ChaCha8Rng::seed_from_u64(S)` with `set_stream(i)` ([`run_rng`]),
//! the parameters in the lexicographic (byte) order of their key paths,
//! which is the order of the `runs.csv` columns. A run's values thus depend
//! on (S, i) and the `[montecarlo]` table only, never on the thread count
//! or the shard split. The drawn values are written into the sections of
//! the base scenario's TOML tree they lie in, those sections read back
//! (the others stay the base's: the same scenario as reading the whole
//! tree back) and the scenario validated; an invalid draw is an
//! error naming the run, the drawn values and the broken rule. Every run
//! of the shard is drawn and checked before the first simulation starts.
//! Unless the table draws `sensors.seed`, run `i` measures with the sensor
//! seed [`sensor_seed`]`(sensors.seed, S, i)`, so its noise realisation
//! depends on both the campaign seed and the run. [`Scenario::draw`] gives
//! run `i`'s scenario alone.
//!
//! # Execution
//!
//! [`execute`] runs the shard's runs on a rayon pool of `jobs` threads, each
//! run both controllers one after the other on the same drawn scenario,
//! recording the metrics ([`MetricsRecorder`]) and |e|/kb(t) every
//! [`ENVELOPE_STEP`] seconds; the per-step CSV only for runs with index
//! below `keep_traces`. A run that diverges or ends early is a result like
//! any other (its end reason is recorded). When `interrupt` is set, runs
//! not started are skipped and runs in progress are dropped: the result
//! holds the runs completed by both controllers, in run order.
//!
//! Statistics, files and merging are in the submodules re-exported here.

mod files;
mod stats;

use std::fmt;
use std::path::Path;
use std::str::FromStr;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::simulation::Frame;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use auvtrack_core::Controller;

use crate::error::Problem;
use crate::metrics::{MetricValue, MetricsRecorder};
use crate::record::{CsvRecorder, Recorder};
use crate::runner::{ControllerKind, EndReason, LoopController, RunError, ScenarioSimulation};
use crate::scenario::Scenario;
use crate::validate;

pub use crate::distribution::{Distribution, MIN_TRUNCATED_MASS, NormalSpec, Written};
pub(crate) use crate::keypath::kind as value_kind;
pub use crate::keypath::{KeyPath, PathError, Segment};
pub use crate::scenario::MonteCarloSpec;
pub use crate::validate::Parameter;
pub use files::{
    ENVELOPE_CSV, MergeError, Merged, RATIO_TRACES_CSV, RUNS_CSV, SUMMARY_JSON, ShardResults,
    TRACES_DIR, merge, merge_results, read_shard, write_results,
};
pub use stats::{
    ControllerSummary, Envelope, EnvelopePoint, PATH_METRICS, PairedSummary, ParameterSummary,
    PathPair, Stats, Summary, quantile,
};

/// Spacing of the |e|/kb(t) samples kept per run for the envelope \[s\]
/// (rounded to a whole number of control periods).
pub const ENVELOPE_STEP: f64 = 1.0;

/// One controller of a campaign's lineup: a built-in law, or a user's
/// controller under its label (the `controller` column of `runs.csv`, the
/// key of `summary.json`'s `controllers`).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Entrant {
    /// A built-in controller.
    Builtin(ControllerKind),
    /// A user's controller, built per run by a [`ControllerFactory`].
    User(String),
}

impl Entrant {
    /// File-name form: the built-in's name or the user's label.
    pub fn name(&self) -> &str {
        match self {
            Self::Builtin(kind) => kind.name(),
            Self::User(label) => label,
        }
    }

    /// Display form: `ADRC`, `SMC`, … or the user's label.
    pub fn label(&self) -> &str {
        match self {
            Self::Builtin(kind) => kind.label(),
            Self::User(label) => label,
        }
    }

    /// The entrant a `runs.csv` row names: a built-in by its name, else a
    /// user's label ([`check_label`]).
    pub fn parse(name: &str) -> Result<Self, String> {
        match ControllerKind::ALL.into_iter().find(|k| k.name() == name) {
            Some(kind) => Ok(Self::Builtin(kind)),
            None => check_label(name).map(|()| Self::User(name.to_string())),
        }
    }

    /// True for the ALOS path follower (which has no |e|/kb envelope).
    pub fn is_path_follower(&self) -> bool {
        *self == Self::Builtin(ControllerKind::Alos)
    }
}

/// Check a user controller's label: it names files and columns, so it is
/// 1–64 ASCII letters, digits, `_` or `-`, and not a built-in's name.
pub fn check_label(label: &str) -> Result<(), String> {
    let plain = !label.is_empty()
        && label.len() <= 64
        && label
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
    if !plain {
        return Err(format!(
            "controller label `{label}`: use 1–64 ASCII letters, digits, `_` or `-` (it names files and columns)"
        ));
    }
    if ControllerKind::ALL.iter().any(|k| k.name() == label) {
        return Err(format!(
            "controller label `{label}` is a built-in controller's name: choose another"
        ));
    }
    Ok(())
}

/// Builds a fresh controller for each run of a campaign from its draw (a
/// user's controller in [`execute_with`]). Called from the worker threads.
pub trait ControllerFactory: Sync {
    /// The controller of run `draw.run`, built for `draw.scenario`.
    fn build(&self, draw: &Draw) -> Result<Box<dyn Controller + Send>, RunError>;
}

impl<F> ControllerFactory for F
where
    F: Fn(&Draw) -> Result<Box<dyn Controller + Send>, RunError> + Sync,
{
    fn build(&self, draw: &Draw) -> Result<Box<dyn Controller + Send>, RunError> {
        self(draw)
    }
}

/// A checked campaign: the base scenario and its parameters, ready to
/// draw, and the lineup of controllers each run simulates.
#[derive(Clone, Debug)]
pub struct Campaign {
    base: Scenario,
    tree: toml::Value,
    parameters: Vec<Parameter>,
    lineup: Vec<Entrant>,
}

impl Campaign {
    /// Check the scenario's `[montecarlo]` table against the scenario (see
    /// the module doc); every problem is collected, each naming its entry.
    /// An invalid base scenario gives its own problems.
    pub fn new(scenario: &Scenario) -> Result<Self, Vec<Problem>> {
        let checked = validate::campaign(scenario)?;
        let lineup = ControllerKind::of(&checked.base)
            .iter()
            .map(|&kind| Entrant::Builtin(kind))
            .collect();
        Ok(Self {
            base: checked.base,
            tree: checked.tree,
            parameters: checked.parameters,
            lineup,
        })
    }

    /// The same campaign with another lineup (e.g. a user's controller
    /// and the ADRC): each run simulates these, in this order; the first
    /// two are the pair of `summary.json`'s `paired`. Refused: an empty or
    /// repeated lineup, a built-in the scenario does not run, a bad label.
    pub fn with_lineup(self, lineup: Vec<Entrant>) -> Result<Self, String> {
        if lineup.is_empty() {
            return Err("a campaign needs at least one controller".into());
        }
        let runs = ControllerKind::of(&self.base);
        for (i, entrant) in lineup.iter().enumerate() {
            if lineup[..i].contains(entrant) {
                return Err(format!(
                    "controller `{}` appears twice in the campaign",
                    entrant.name()
                ));
            }
            match entrant {
                Entrant::Builtin(kind) if !runs.contains(kind) => {
                    return Err(format!(
                        "scenario `{}` does not run the built-in controller `{}` (it runs {})",
                        self.base.name,
                        kind.name(),
                        runs.iter().map(|k| k.name()).collect::<Vec<_>>().join(", ")
                    ));
                }
                Entrant::User(label) => check_label(label)?,
                Entrant::Builtin(_) => {}
            }
        }
        Ok(Self { lineup, ..self })
    }

    /// The controllers each run simulates, in order (the scenario's
    /// built-in ones unless [`Self::with_lineup`] set others).
    pub fn lineup(&self) -> &[Entrant] {
        &self.lineup
    }

    /// The base scenario with `values` written at their paths, read back
    /// and validated (without values: the validated base itself).
    fn scenario_with(&self, values: &[(&KeyPath, f64)]) -> Result<Scenario, Vec<Problem>> {
        if values.is_empty() {
            return Ok(self.base.clone());
        }
        validate::read_back(&self.base, &self.tree, values)
    }

    /// The base scenario (without the `[montecarlo]` table).
    pub fn base(&self) -> &Scenario {
        &self.base
    }

    /// The parameters in draw order.
    pub fn parameters(&self) -> &[Parameter] {
        &self.parameters
    }

    /// The parameters' key paths in draw order.
    pub fn keys(&self) -> Vec<String> {
        self.parameters.iter().map(|p| p.key.clone()).collect()
    }

    /// The values of run `run` of a campaign seeded `seed`, in draw order.
    pub fn values(&self, seed: u64, run: u64) -> Vec<f64> {
        let mut rng = run_rng(seed, run);
        self.parameters
            .iter()
            .map(|p| p.distribution.sample(&mut rng))
            .collect()
    }

    /// Draw run `run`: its values and the scenario they make.
    pub fn draw(&self, seed: u64, run: u64) -> Result<Draw, DrawError> {
        let values = self.values(seed, run);
        let assignments: Vec<(&KeyPath, f64)> = self
            .parameters
            .iter()
            .zip(&values)
            .map(|(p, v)| (&p.path, *v))
            .collect();
        match self.scenario_with(&assignments) {
            Ok(mut scenario) => {
                // Each run gets its own sensor-noise realisation unless the
                // campaign draws the seed itself ([`sensor_seed`]; the run's
                // scenario.toml records it, so a kept run re-runs exactly).
                if !self
                    .parameters
                    .iter()
                    .any(|p| p.path.to_string() == "sensors.seed")
                {
                    scenario.sensors.seed = sensor_seed(self.base.sensors.seed, seed, run);
                }
                Ok(Draw {
                    run,
                    values,
                    scenario,
                })
            }
            Err(problems) => Err(DrawError {
                run,
                drawn: self.keys().into_iter().zip(values).collect(),
                problems,
            }),
        }
    }

    /// The scenario whose outputs are at least as large as any run's, for
    /// the disk estimate ([`crate::disk::OutputEstimate`]): the base with
    /// each drawn key that sizes the traces set to the end of its support
    /// that writes the most (the longest `simulation.duration`, the
    /// shortest `simulation.step`, the smallest `simulation.decimation`;
    /// the ends are [`crate::distribution::Distribution::probes`], so a
    /// normal without bounds counts its far probe).
    pub fn largest_outputs(&self) -> Scenario {
        let mut largest = self.base.clone();
        let sim = &mut largest.simulation;
        for p in &self.parameters {
            let probes = p.distribution.probes();
            let low = probes.iter().copied().fold(f64::INFINITY, f64::min);
            let high = probes.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            match p.key.as_str() {
                "simulation.duration" => sim.duration = sim.duration.max(high),
                "simulation.step" => sim.step = sim.step.min(low),
                // A drawn decimation is a whole number ≥ 1 (checked with
                // the campaign); the conversion saturates.
                "simulation.decimation" => {
                    sim.decimation = sim.decimation.min(low.max(1.0) as u32);
                }
                _ => {}
            }
        }
        largest
    }

    /// Samples between two kept |e|/kb(t) values ([`ENVELOPE_STEP`] in
    /// control periods, at least 1).
    pub fn envelope_stride(&self) -> u64 {
        ((ENVELOPE_STEP / self.base.simulation.step).round() as u64).max(1)
    }

    /// Times of the kept |e|/kb(t) values: every stride from t = 0 to the
    /// duration.
    pub fn envelope_times(&self) -> Vec<f64> {
        let stride = self.envelope_stride();
        let h = self.base.simulation.step;
        (0..=self.base.simulation.last_sample() / stride)
            .map(|j| (j * stride) as f64 * h)
            .collect()
    }
}

/// `scenario` with each `(key path, value)` written, read back and
/// validated as a scenario file would be (its `[montecarlo]` table, if
/// any, included): the way to change numbers of a scenario by key path.
pub fn scenario_with_values(
    scenario: &Scenario,
    values: &[(&str, f64)],
) -> Result<Scenario, Vec<Problem>> {
    let tree = toml::Value::try_from(scenario).map_err(|e| {
        vec![Problem::new(
            "scenario",
            "?",
            format!("the scenario cannot be represented as TOML: {e}"),
        )]
    })?;
    let mut paths = Vec::with_capacity(values.len());
    for (key, value) in values {
        let path = KeyPath::parse(key)
            .map_err(|e| vec![Problem::new(*key, value, format!("the key {e}"))])?;
        paths.push((path, *value));
    }
    let assignments: Vec<(&KeyPath, f64)> = paths.iter().map(|(p, v)| (p, *v)).collect();
    validate::read_back_any(tree, &assignments)
}

/// The sensor-noise seed of run `run` of a campaign seeded `seed` whose
/// scenario has `sensors.seed = base` (and does not draw it): SplitMix64's
/// output function applied to `base`, then to its result XOR `seed`, then
/// to that result XOR `run`, halved so that it stays a TOML integer
/// (≤ 2⁶³ − 1). It depends on all three, so two runs, or one run of two
/// campaign seeds, never share a noise realisation by construction.
pub fn sensor_seed(base: u64, seed: u64, run: u64) -> u64 {
    splitmix64(splitmix64(splitmix64(base) ^ seed) ^ run) >> 1
}

/// The output function of SplitMix64 (Steele, Lea and Flood 2014): a
/// bijection of u64 that mixes every input bit into every output bit.
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Scenario {
    /// Run `run` of a campaign of this scenario seeded `seed`: every value
    /// its `[montecarlo]` table draws for that run and the run's sensor
    /// seed ([`sensor_seed`], unless the table draws `sensors.seed`), so
    /// that running the result alone gives row `run` of the campaign's
    /// `runs.csv`. A scenario without a `[montecarlo]` table gives itself
    /// with only the sensor seed of that run (another noise realisation
    /// per seed and run; nothing else is random). The result has no
    /// `[montecarlo]` table.
    pub fn draw(&self, seed: u64, run: u64) -> Result<Scenario, ScenarioDrawError> {
        let campaign = Campaign::new(self).map_err(ScenarioDrawError::Campaign)?;
        campaign
            .draw(seed, run)
            .map(|d| d.scenario)
            .map_err(|e| ScenarioDrawError::Draw(Box::new(e)))
    }
}

/// Why [`Scenario::draw`] has no scenario.
#[derive(Clone, Debug, thiserror::Error)]
pub enum ScenarioDrawError {
    /// The scenario's `[montecarlo]` table (or the scenario) is invalid.
    #[error(
        "the scenario cannot be drawn:\n{}",
        .0.iter().map(|p| format!("  - {p}")).collect::<Vec<_>>().join("\n")
    )]
    Campaign(Vec<Problem>),
    /// The values drawn for the run make an invalid scenario.
    #[error("{0}")]
    Draw(Box<DrawError>),
}

/// The random stream of run `run` of a campaign seeded `seed`.
pub fn run_rng(seed: u64, run: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(run);
    rng
}

/// One drawn run.
#[derive(Clone, Debug)]
pub struct Draw {
    /// Run index.
    pub run: u64,
    /// The drawn values in draw order.
    pub values: Vec<f64>,
    /// The base scenario with the drawn values.
    pub scenario: Scenario,
}

/// A draw that makes an invalid scenario.
#[derive(Clone, Debug, thiserror::Error)]
#[error(
    "run {run}: the drawn scenario is invalid (drawn: {}):\n{}",
    drawn.iter().map(|(k, v)| format!("{k} = {v}")).collect::<Vec<_>>().join(", "),
    problems.iter().map(|p| format!("  - {p}")).collect::<Vec<_>>().join("\n")
)]
pub struct DrawError {
    /// Run index.
    pub run: u64,
    /// The drawn (key, value) pairs.
    pub drawn: Vec<(String, f64)>,
    /// What the validation found.
    pub problems: Vec<Problem>,
}

/// The share `K/M` of a campaign's runs: run `i` belongs to shard
/// `(i mod M) + 1`, so shards are interleaved and balanced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    index: u64,
    count: u64,
}

impl Shard {
    /// Every run (`1/1`).
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Shard `index` of `count`, 1 ≤ index ≤ count.
    pub fn new(index: u64, count: u64) -> Result<Self, String> {
        if count == 0 || index == 0 || index > count {
            return Err(format!(
                "shard {index}/{count}: needs 1 ≤ K ≤ M in `--shard K/M`"
            ));
        }
        Ok(Self { index, count })
    }

    /// K.
    pub fn index(&self) -> u64 {
        self.index
    }

    /// M.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Whether run `run` belongs to this shard.
    pub fn contains(&self, run: u64) -> bool {
        run % self.count == self.index - 1
    }

    /// How many of the run indices `0..runs` belong to the shard (no
    /// allocation: checked against the limits before the indices are listed).
    pub fn run_count(&self, runs: u64) -> u64 {
        if runs < self.index {
            0
        } else {
            (runs - self.index) / self.count + 1
        }
    }

    /// Check that the shard holds at least one of the run indices
    /// `0..runs` (an empty shard has no statistics to report); the error
    /// is the rule broken.
    pub fn check_runs(&self, runs: u64) -> Result<(), String> {
        if self.run_count(runs) > 0 {
            return Ok(());
        }
        Err(format!(
            "shard {self} holds no run of a campaign of {runs} run(s) (run i belongs to shard (i mod {}) + 1): split {runs} run(s) into at most {runs} shards",
            self.count
        ))
    }

    /// The shard's run indices among `0..runs`, ascending.
    pub fn runs(&self, runs: u64) -> Vec<u64> {
        (self.index - 1..runs)
            .step_by(usize::try_from(self.count).unwrap_or(usize::MAX))
            .collect()
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (k, m) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}`: write the shard as K/M, e.g. 3/10"))?;
        let parse = |x: &str| {
            x.trim()
                .parse::<u64>()
                .map_err(|_| format!("`{s}`: K and M in K/M are whole numbers"))
        };
        Self::new(parse(k)?, parse(m)?)
    }
}

impl Serialize for Shard {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        ser.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for Shard {
    fn deserialize<D: serde::Deserializer<'de>>(de: D) -> Result<Self, D::Error> {
        String::deserialize(de)?
            .parse()
            .map_err(serde::de::Error::custom)
    }
}

/// What identifies a campaign's results: merging needs the same scenario,
/// seed and run count. Written into the manifest as `campaign`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CampaignId {
    /// SHA-256 of the resolved scenario TOML (with the `[montecarlo]` table).
    pub scenario_sha256: String,
    /// The campaign seed S.
    pub seed: u64,
    /// Runs of the whole campaign, N (indices 0 … N − 1).
    pub runs: u64,
    /// Which share of the runs these results hold.
    pub shard: Shard,
}

/// Most runs a campaign may have (`--runs`, `runs=`): its tables and the
/// list of its run indices are allocated from this count.
pub const MAX_RUNS: u64 = 10_000_000;

/// Most worker threads per core that `--jobs` / `jobs=` may ask for.
pub const MAX_JOBS_PER_CORE: usize = 4;

/// Check a count of runs against [`MAX_RUNS`]; the error is the rule broken.
pub fn check_runs(runs: u64) -> Result<(), String> {
    if runs == 0 || runs > MAX_RUNS {
        return Err(format!(
            "must be between 1 and {MAX_RUNS} (a campaign's tables grow with its runs; split a larger study into campaigns of other seeds)"
        ));
    }
    Ok(())
}

/// Check a number of worker threads against [`MAX_JOBS_PER_CORE`] × the
/// cores of this machine (0, one per core, is always accepted); the error
/// is the rule broken.
pub fn check_jobs(jobs: usize) -> Result<(), String> {
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
    let max = MAX_JOBS_PER_CORE * cores;
    if jobs > max {
        return Err(format!(
            "must be at most {max} worker threads ({MAX_JOBS_PER_CORE} per core, {cores} cores here; more only add switching)"
        ));
    }
    Ok(())
}

/// How to run a campaign.
#[derive(Clone, Copy, Debug)]
pub struct Plan {
    /// Campaign seed S.
    pub seed: u64,
    /// Runs of the whole campaign, N.
    pub runs: u64,
    /// The share to run.
    pub shard: Shard,
    /// Worker threads; 0 for one per core.
    pub jobs: usize,
    /// Write the per-step CSV of the runs with index below this.
    pub keep_traces: u64,
}

/// One controller's part of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerRecord {
    /// Which controller.
    pub controller: Entrant,
    /// How the run ended.
    pub end: EndReason,
    /// How it ended early, as the one-line JSON of [`crate::ending::EndDetail`]
    /// (empty when finished): kept as text so a merge copies it unchanged.
    pub detail: String,
    /// Time of the last sample \[s\].
    pub end_time: f64,
    /// Every metric, in the order of [`crate::Metrics::entries`].
    pub metrics: Vec<MetricValue>,
    /// |e|/kb(t) at [`Campaign::envelope_times`] up to the end of the run.
    pub ratio: Vec<f64>,
}

/// One run: its draw and both controllers' results.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRecord {
    /// Run index.
    pub run: u64,
    /// The drawn values in draw order.
    pub values: Vec<f64>,
    /// The controllers in the order of the campaign's
    /// [`Campaign::lineup`] (by default the ADRC and the SMC first).
    pub controllers: Vec<ControllerRecord>,
}

/// The results of [`execute`].
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The completed runs, by run index.
    pub records: Vec<RunRecord>,
    /// Runs the shard was to execute.
    pub planned: u64,
    /// True when `interrupt` stopped the campaign before every run completed.
    pub interrupted: bool,
    /// Control samples simulated (both controllers, completed runs).
    pub samples: u64,
}

/// Why a campaign could not be carried out.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    /// A draw made an invalid scenario.
    #[error("{0}")]
    Draw(Box<DrawError>),
    /// A run failed outside the simulation (controller rejected, output unwritable).
    #[error("run {run}: {source}")]
    Run {
        /// Run index.
        run: u64,
        /// The failure.
        source: RunError,
    },
    /// A count above its limit ([`MAX_RUNS`], [`MAX_JOBS_PER_CORE`]).
    #[error("{0}")]
    Limit(String),
    /// The factories given do not match the lineup's user controllers.
    #[error("{0}")]
    Lineup(String),
    /// The thread pool could not be built.
    #[error("cannot start {jobs} worker threads: {message}")]
    Threads {
        /// Threads asked for.
        jobs: usize,
        /// Why not.
        message: String,
    },
}

/// Keeps |e|/kb(t) every `stride` samples.
struct RatioRecorder {
    stride: u64,
    values: Vec<f64>,
}

impl Recorder for RatioRecorder {
    fn record(&mut self, frame: &Frame) -> std::io::Result<()> {
        if frame.k % self.stride == 0 {
            self.values.push(frame.barrier.ratio);
        }
        Ok(())
    }
}

/// Folder of the kept per-step traces of run `run`, inside [`TRACES_DIR`].
pub fn trace_folder(run: u64) -> String {
    format!("run-{run}")
}

/// Simulate the campaign's lineup on one draw; the i-th user controller
/// of the lineup is built by `factories[i]`. `None` when interrupted.
fn simulate(
    campaign: &Campaign,
    factories: &[&dyn ControllerFactory],
    draw: &Draw,
    trace_dir: Option<&Path>,
    interrupt: &AtomicBool,
) -> Result<Option<(RunRecord, u64)>, RunError> {
    let scenario = &draw.scenario;
    let sim = &scenario.simulation;
    let stride = campaign.envelope_stride();
    let mut controllers = Vec::with_capacity(campaign.lineup.len());
    let mut samples = 0;
    if let Some(dir) = trace_dir {
        std::fs::create_dir_all(dir)?;
        std::fs::write(dir.join("scenario.toml"), scenario.to_toml())?;
    }
    let mut users = factories.iter();
    for entrant in &campaign.lineup {
        let mut metrics = match entrant {
            Entrant::Builtin(kind) => MetricsRecorder::for_run(scenario, *kind),
            Entrant::User(_) => MetricsRecorder::for_scenario(scenario),
        };
        let mut ratio = RatioRecorder {
            stride,
            values: Vec::with_capacity((sim.last_sample() / stride + 1) as usize),
        };
        let mut csv = match trace_dir {
            Some(dir) => Some(CsvRecorder::for_scenario(
                &dir.join(format!("{}.csv", entrant.name())),
                scenario,
            )?),
            None => None,
        };
        let mut recorders: Vec<&mut dyn Recorder> = vec![&mut metrics, &mut ratio];
        if let Some(csv) = csv.as_mut() {
            recorders.push(csv);
        }
        let outcome = match entrant {
            Entrant::Builtin(kind) => {
                crate::run(scenario, *kind, &mut recorders, interrupt)?.outcome
            }
            Entrant::User(label) => {
                let factory = users.next().ok_or_else(|| {
                    RunError::WrongController(format!("no factory for controller `{label}`"))
                })?;
                let controller = factory.build(draw)?;
                ScenarioSimulation::new(scenario, LoopController::Custom(controller))
                    .run(&mut recorders, interrupt)?
            }
        };
        drop(recorders);
        if outcome.end == EndReason::Interrupted {
            if let Some(dir) = trace_dir {
                // A dropped run leaves no partial traces behind.
                std::fs::remove_dir_all(dir)?;
            }
            return Ok(None);
        }
        samples += outcome.samples;
        controllers.push(ControllerRecord {
            controller: entrant.clone(),
            end: outcome.end,
            detail: crate::ending::EndDetail::of(&outcome)
                .map_or_else(String::new, |d| d.to_json()),
            end_time: outcome.end_time,
            metrics: metrics
                .metrics()
                .entries()
                .iter()
                .map(|(_, v)| *v)
                .collect(),
            ratio: ratio.values,
        });
    }
    Ok(Some((
        RunRecord {
            run: draw.run,
            values: draw.values.clone(),
            controllers,
        },
        samples,
    )))
}

/// Run the shard of the campaign's built-in lineup (see the module doc):
/// [`execute_with`] without user controllers.
pub fn execute(
    campaign: &Campaign,
    plan: &Plan,
    trace_root: Option<&Path>,
    interrupt: &AtomicBool,
    progress: &(dyn Fn() + Sync),
) -> Result<Outcome, CampaignError> {
    execute_with(campaign, &[], plan, trace_root, interrupt, progress)
}

/// Run the shard of the campaign (see the module doc), the i-th user
/// controller of its lineup built per run by `factories[i]`. `trace_root`
/// is the folder that receives the kept per-step traces (`run-<i>/`, one
/// `<controller>.csv` each and the drawn `scenario.toml`); `progress` is
/// called once per completed run, from the worker threads.
pub fn execute_with(
    campaign: &Campaign,
    factories: &[&dyn ControllerFactory],
    plan: &Plan,
    trace_root: Option<&Path>,
    interrupt: &AtomicBool,
    progress: &(dyn Fn() + Sync),
) -> Result<Outcome, CampaignError> {
    check_runs(plan.runs)
        .map_err(|e| format!("runs {}: {e}", plan.runs))
        .and_then(|()| plan.shard.check_runs(plan.runs))
        .and_then(|()| check_jobs(plan.jobs).map_err(|e| format!("jobs {}: {e}", plan.jobs)))
        .map_err(CampaignError::Limit)?;
    let users = campaign
        .lineup
        .iter()
        .filter(|e| matches!(e, Entrant::User(_)))
        .count();
    if users != factories.len() {
        return Err(CampaignError::Lineup(format!(
            "the lineup has {users} user controller(s) but {} factories were given",
            factories.len()
        )));
    }
    let indices = plan.shard.runs(plan.runs);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(plan.jobs)
        .build()
        .map_err(|e| CampaignError::Threads {
            jobs: plan.jobs,
            message: e.to_string(),
        })?;
    pool.install(|| {
        if let Some(bad) = indices.par_iter().find_map_first(|&run| {
            if interrupt.load(Ordering::Relaxed) {
                return None;
            }
            campaign.draw(plan.seed, run).err()
        }) {
            return Err(CampaignError::Draw(Box::new(bad)));
        }
        let results: Vec<Result<Option<(RunRecord, u64)>, CampaignError>> = indices
            .par_iter()
            .map(|&run| {
                if interrupt.load(Ordering::Relaxed) {
                    return Ok(None);
                }
                let draw = campaign
                    .draw(plan.seed, run)
                    .map_err(|e| CampaignError::Draw(Box::new(e)))?;
                let dir = trace_root
                    .filter(|_| run < plan.keep_traces)
                    .map(|root| root.join(trace_folder(run)));
                let done = simulate(campaign, factories, &draw, dir.as_deref(), interrupt)
                    .map_err(|source| CampaignError::Run { run, source })?;
                if done.is_some() {
                    progress();
                }
                Ok(done)
            })
            .collect();
        let mut records = Vec::with_capacity(results.len());
        let mut samples = 0;
        for result in results {
            if let Some((record, n)) = result? {
                records.push(record);
                samples += n;
            }
        }
        Ok(Outcome {
            interrupted: records.len() < indices.len(),
            planned: indices.len() as u64,
            records,
            samples,
        })
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_campaign_without_parameters_draws_its_base_as_read_back() {
        let paper = Scenario::load("paper").unwrap();
        let campaign = Campaign::new(&paper).unwrap();
        assert!(campaign.parameters().is_empty());
        let read_back = validate::read_back_any(campaign.tree.clone(), &[]).unwrap();
        assert_eq!(campaign.scenario_with(&[]).unwrap(), read_back);
    }

    /// The disk estimate of a campaign counts the longest drawn duration,
    /// the shortest drawn step and the smallest drawn decimation.
    #[test]
    fn the_largest_outputs_take_each_sizing_key_at_its_largest_end() {
        let text = |table: &str| {
            format!(
                "[simulation]\nduration = 3.0\n[metrics]\nsteady_after = 1.0\nobserver_after = 1.0\n[montecarlo]\n{table}"
            )
        };
        let campaign = |table: &str| {
            let scenario = Scenario::from_toml(&text(table), "test.toml").unwrap();
            Campaign::new(&scenario).unwrap()
        };
        let c = campaign(
            "\"simulation.duration\" = { uniform = [5e5, 9e5] }\n\
             \"simulation.step\" = { choice = [0.02, 0.005, 0.01] }\n\
             \"simulation.decimation\" = { choice = [4, 2, 8] }\n\
             \"model.true_factors.m11\" = { uniform = [0.9, 1.1] }\n",
        );
        let sim = c.largest_outputs().simulation;
        assert_eq!((sim.duration, sim.step, sim.decimation), (9e5, 0.005, 2));
        let rows = crate::disk::OutputEstimate::of(&c.largest_outputs(), 2).rows;
        assert_eq!(rows, 9e5_f64.div_euclid(0.005) as u64 / 2 + 2);
        // A draw below the base's value does not lower the estimate.
        let c = campaign("\"simulation.duration\" = { uniform = [2.0, 2.5] }\n");
        assert_eq!(c.largest_outputs().simulation.duration, 3.0);
        // A normal without a maximum counts its far probe.
        let c = campaign(
            "\"simulation.duration\" = { normal = { mean = 3.0, sd = 1.0, min = 2.0 } }\n",
        );
        assert!(c.largest_outputs().simulation.duration >= 1e5);
    }

    /// A draw reads back only the sections it writes into: every section
    /// of every built-in scenario must read back into itself, so that the
    /// others may stay as they are.
    #[test]
    fn every_section_of_every_builtin_reads_back_into_itself() {
        for (name, _) in crate::scenario::BUILTIN {
            let scenario = Scenario {
                montecarlo: MonteCarloSpec::default(),
                ..Scenario::load(name).unwrap()
            };
            let toml::Value::Table(sections) = toml::Value::try_from(&scenario).unwrap() else {
                panic!("a scenario serializes to a table")
            };
            // The vehicle section is not written when it is the default.
            assert_eq!(
                sections.contains_key("vehicle"),
                !scenario.vehicle.is_default()
            );
            let mut rebuilt = Scenario::default();
            for (key, section) in sections {
                rebuilt.replace_section(&key, section).unwrap();
            }
            assert_eq!(rebuilt, scenario, "{name}");
        }
        let mut paper = Scenario::default();
        let refused = paper
            .replace_section("montecarlo", toml::Value::Table(toml::Table::new()))
            .unwrap_err();
        assert!(refused.contains("`montecarlo`"), "{refused}");
    }

    /// The draws of every built-in campaign equal reading the whole edited
    /// tree back (the rule before draws read back only their sections).
    #[test]
    fn draws_equal_reading_the_whole_edited_tree() {
        for (name, _) in crate::scenario::BUILTIN {
            let scenario = Scenario::load(name).unwrap();
            if scenario.montecarlo.is_empty() {
                continue;
            }
            let campaign = Campaign::new(&scenario).unwrap();
            for run in 0..8 {
                let values = campaign.values(3, run);
                let assignments: Vec<(&KeyPath, f64)> = campaign
                    .parameters
                    .iter()
                    .zip(&values)
                    .map(|(p, v)| (&p.path, *v))
                    .collect();
                let whole = validate::read_back_any(campaign.tree.clone(), &assignments);
                let drawn = campaign.scenario_with(&assignments);
                match (drawn, whole) {
                    (Ok(drawn), Ok(whole)) => assert_eq!(drawn, whole, "{name} run {run}"),
                    (Err(a), Err(b)) => assert_eq!(a, b, "{name} run {run}"),
                    (a, b) => panic!("{name} run {run}: {a:?} against {b:?}"),
                }
            }
        }
    }

    #[test]
    fn a_shards_run_count_is_the_length_of_its_run_list() {
        for count in 1..=5 {
            for index in 1..=count {
                let shard = Shard::new(index, count).unwrap();
                for runs in 0..12 {
                    assert_eq!(shard.run_count(runs), shard.runs(runs).len() as u64);
                }
            }
        }
        assert_eq!(Shard::WHOLE.run_count(u64::MAX), u64::MAX);
        let last = Shard::new(5, 5).unwrap();
        assert!(last.check_runs(5).is_ok());
        let err = last.check_runs(4).unwrap_err();
        assert!(
            err.contains("shard 5/5 holds no run of a campaign of 4"),
            "{err}"
        );
    }

    #[test]
    fn counts_above_their_limits_are_refused_before_anything_is_allocated() {
        assert!(check_runs(MAX_RUNS).is_ok() && check_runs(1).is_ok());
        assert!(check_runs(0).is_err() && check_runs(MAX_RUNS + 1).is_err());
        assert!(check_runs(u64::MAX).unwrap_err().contains("10000000"));
        assert!(check_jobs(0).is_ok() && check_jobs(1).is_ok());
        assert!(check_jobs(100_000).unwrap_err().contains("per core"));
    }

    use super::*;

    fn campaign(table: &str) -> Result<Campaign, Vec<Problem>> {
        let text = format!(
            "[simulation]\nduration = 2.0\n[metrics]\nsteady_after = 1.0\nobserver_after = 0.5\n[montecarlo]\n{table}"
        );
        let scenario: Scenario = crate::error::deserialize_toml(&text, "test").unwrap();
        Campaign::new(&scenario)
    }

    fn problem(table: &str) -> String {
        match campaign(table) {
            Ok(_) => panic!("accepted: {table}"),
            Err(problems) => problems
                .iter()
                .map(Problem::to_string)
                .collect::<Vec<_>>()
                .join("\n"),
        }
    }

    #[test]
    fn shards_partition_the_runs() {
        let shards: Vec<Shard> = (1..=3).map(|k| Shard::new(k, 3).unwrap()).collect();
        let mut all: Vec<u64> = shards.iter().flat_map(|s| s.runs(10)).collect();
        assert_eq!(shards[0].runs(10), vec![0, 3, 6, 9]);
        all.sort_unstable();
        assert_eq!(all, (0..10).collect::<Vec<_>>());
        assert!(shards[1].contains(4) && !shards[1].contains(5));
        assert_eq!("2/3".parse::<Shard>(), Ok(shards[1]));
        for bad in ["0/3", "4/3", "1/0", "3", "a/b"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        assert_eq!(Shard::WHOLE.runs(3), vec![0, 1, 2]);
        assert_eq!(Shard::new(5, 5).unwrap().runs(3), Vec::<u64>::new());
    }

    #[test]
    fn draws_depend_on_seed_and_run_only() {
        let c = campaign(
            "\"model.true_factors.m11\" = { uniform = [0.9, 1.3] }\n\
             \"initial.psi\" = { normal = { mean = 0.0, sd = 0.1, min = -0.3, max = 0.3 } }\n\
             \"simulation.substeps\" = { choice = [1, 2] }",
        )
        .unwrap();
        assert_eq!(
            c.keys(),
            [
                "initial.psi",
                "model.true_factors.m11",
                "simulation.substeps"
            ],
            "draw order is the key order"
        );
        let a = c.draw(11, 5).unwrap();
        assert_eq!(a.values, c.draw(11, 5).unwrap().values);
        assert_ne!(a.values, c.draw(11, 6).unwrap().values);
        assert_ne!(a.values, c.draw(12, 5).unwrap().values);
        assert_eq!(a.scenario.initial.psi, a.values[0]);
        assert_eq!(a.scenario.model.true_factors.m11, a.values[1]);
        assert_eq!(f64::from(a.scenario.simulation.substeps), a.values[2]);
        assert!(a.scenario.montecarlo.is_empty());
        // Everything not drawn is the base scenario's.
        assert_eq!(a.scenario.controller, c.base().controller);
        assert_eq!(c.envelope_times().len(), 3, "t = 0, 1, 2 s");
    }

    #[test]
    fn each_run_gets_its_own_sensor_noise_unless_the_seed_is_drawn() {
        let c = campaign("\"initial.psi\" = { uniform = [-0.1, 0.1] }").unwrap();
        let seeds: Vec<u64> = (0..3)
            .map(|i| c.draw(1, i).unwrap().scenario.sensors.seed)
            .collect();
        let base = c.base().sensors.seed;
        let expected: Vec<u64> = (0..3).map(|i| sensor_seed(base, 1, i)).collect();
        assert_eq!(seeds, expected);
        assert!(seeds[0] != seeds[1] && seeds[1] != seeds[2] && seeds[0] != seeds[2]);
        let other_seed = c.draw(2, 0).unwrap().scenario.sensors.seed;
        assert_ne!(
            other_seed, seeds[0],
            "the campaign seed changes the noise too"
        );
        assert!(
            seeds.iter().all(|s| i64::try_from(*s).is_ok()),
            "a TOML integer"
        );
        let drawn = campaign("\"sensors.seed\" = { choice = [7, 9] }").unwrap();
        for i in 0..5 {
            let d = drawn.draw(1, i).unwrap();
            assert_eq!(
                d.scenario.sensors.seed as f64, d.values[0],
                "a drawn seed is kept"
            );
        }
    }

    #[test]
    fn bad_entries_are_errors_naming_the_key() {
        let cases = [
            (
                "\"model.true_factors.m11\" = { uniform = [-0.2, 1.2] }",
                "`montecarlo.model.true_factors.m11` = uniform(-0.2, 1.2): the support includes invalid values: with `model.true_factors.m11` = -0.2",
            ),
            (
                "\"model.true_factors.m11\" = { normal = { mean = 1.0, sd = 0.05 } }",
                "untruncated normal",
            ),
            (
                "\"model.true_factors.m12\" = { uniform = [0.9, 1.1] }",
                "`model.true_factors.m12` does not exist: did you mean `m11`?",
            ),
            (
                "\"disturbance.u.terms[4].amplitude\" = { uniform = [0.9, 1.1] }",
                "index 4 is out of range",
            ),
            ("\"name\" = { uniform = [0.9, 1.1] }", "holds a string"),
            (
                "\"simulation.substeps\" = { uniform = [1, 3] }",
                "whole number",
            ),
            ("\"model..m11\" = { uniform = [0.9, 1.1] }", "empty key"),
            (
                "\"model.true_factors.m11\" = { uniform = [1.2, 0.9] }",
                "lo < hi",
            ),
            (
                "\"initial.x\" = { uniform = [-5.0, 0.0] }",
                "strictly inside the barrier",
            ),
        ];
        for (table, needle) in cases {
            let message = problem(table);
            assert!(message.contains(needle), "{table}\n→ {message}");
        }
        // Bounded where the key needs it (a factor only needs to be
        // positive, so an open upper end is fine): accepted.
        campaign(
            "\"model.true_factors.m11\" = { normal = { mean = 1.0, sd = 0.05, min = 0.5 } }\n\
             \"disturbance.u.offset\" = { normal = { mean = 0.0, sd = 0.1 } }\n\
             \"controller.td.h0\" = { choice = [0.01, 0.02] }",
        )
        .unwrap();
    }

    #[test]
    fn a_jointly_invalid_draw_names_the_run_and_the_rule() {
        // Each end alone is inside kb(0) = 2.5 m, two together are not.
        let c = campaign(
            "\"initial.x\" = { uniform = [-2.0, 2.0] }\n\"initial.y\" = { uniform = [-2.0, 2.0] }\n\
             \"initial.z\" = { uniform = [-2.0, 2.0] }",
        )
        .unwrap();
        let bad = (0..100)
            .find_map(|run| c.draw(1, run).err())
            .expect("some draw leaves kb(0)");
        let text = bad.to_string();
        assert!(
            text.starts_with(&format!("run {}: the drawn scenario is invalid", bad.run)),
            "{text}"
        );
        assert!(
            text.contains("initial.x = ") && text.contains("`initial`"),
            "{text}"
        );
    }
}
