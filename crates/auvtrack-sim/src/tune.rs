//! Gain tuning over a campaign: a CMA-ES search over numeric scenario keys
//! that minimises a campaign objective on common random numbers.
//!
//! # What is searched
//! Each tuned key (a key path as in `[montecarlo]`) has a range
//! `LO..HI`, optionally on a logarithmic scale. The optimiser works in the
//! unit cube: coordinate z ∈ [0, 1] maps to `LO + z·(HI − LO)`, or to
//! `LO·(HI/LO)^z` on a log scale. A coordinate the search distribution
//! puts outside [0, 1] is mirrored back into it (z ↦ −z, z ↦ 2 − z, …)
//! before the candidate is evaluated, so every evaluated candidate lies in
//! its ranges and no penalty distorts the objective.
//!
//! # How a candidate is evaluated
//! The base scenario with the candidate's values written at their key
//! paths is validated like a file (a candidate that breaks a joint rule
//! counts as failing every run). The scenario's `[montecarlo]` table then
//! supplies N draws, always runs 0 … N − 1 of the tuning seed S: **every
//! candidate is simulated on the same N draws** (common random numbers),
//! so two candidates differ only by their values. Without a `[montecarlo]`
//! table a candidate is one nominal run. Only the tuned controller is
//! simulated.
//!
//! A run **fails** when it ends early (pitch limit, barrier lost,
//! non-finite) or when its true position error reached kb(t)
//! (`barrier_violated`), even where a fallback kept it running. The
//! objective of a candidate with F failures out of N is
//!
//! J = F + C / (1 + C),
//!
//! where C ≥ 0 is the cost of the runs that did not fail: with
//! [`Objective::RobustRmse`] the p90 over those runs of RMSE |e| (m), with
//! [`Objective::MeanRmse`] their mean; plus W times their mean ∫(|τu| + |τq| + |τr|) dt
//! (`--effort-weight W`, the sum of the three `iabs_tau_*` metrics), plus
//! W_s times their mean time at an actuator limit (`--saturation-weight
//! W_s`, the sum of the `sat_time_*` metrics: the generic actuators' limits
//! and REMUS 100's fin stops, in seconds per run). The
//! fraction C/(1 + C) lies in [0, 1), so one more failure always weighs
//! more than any finished cost; a candidate none of whose runs finished has
//! C = ∞ and J = F + 1.
//!
//! # The optimiser
//! CMA-ES (`cmaes` crate) in the unit cube: initial mean at the starting
//! values (the base scenario's values, clamped into their ranges), initial
//! step size σ0 = 0.3, the crate's default population 4 + ⌊3 ln d⌋ and
//! weights, seeded with S. The starting values are evaluated first; the
//! budget counts every evaluation, that one included. When CMA-ES stops on
//! its own criteria before the budget is spent, it restarts from the best
//! candidate with σ0 and twice the population (IPOP), seeded S + restart
//! number, until the budget is used. Evaluations are deterministic and
//! each candidate's runs are combined in run order, so the same scenario,
//! seed and budget give the same result with any number of threads.
//!
//! # Choosing and checking the answer
//! The search's best value of J is optimistic: it was picked among many
//! candidates on the same N draws. So the [`SELECTED`] candidates with the
//! smallest J (distinct values, valid) are simulated again on N fresh draws
//! (seed S + 2), and the one with the smallest sum of its two objectives is
//! chosen. The chosen and the starting values are then validated on
//! max(200, N) draws of seed S + 1 at the full duration (1 nominal run
//! without `[montecarlo]`); `best.toml` holds the chosen values only if
//! they do at least as well there — J no larger and no fewer runs finished —
//! else it holds the starting values, and the summary and the table say that
//! no candidate beat them.

use std::fmt;
use std::str::FromStr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use auvtrack_core::Controller;

use cmaes::{CMAESOptions, DVector};
use rayon::prelude::*;
use serde::Serialize;

use crate::error::Problem;
use crate::metrics::{MetricValue, MetricsRecorder};
use crate::montecarlo::{Campaign, Draw, KeyPath, quantile, scenario_with_values};
use crate::runner::{ControllerKind, EndReason, LoopController, RunError, ScenarioSimulation};
use crate::scenario::Scenario;

/// Initial CMA-ES step size in the unit cube.
pub const SIGMA0: f64 = 0.3;

/// Most evaluations a tuning may ask for (`--budget`): its history is
/// allocated from this count.
pub const MAX_BUDGET: usize = 1_000_000;

/// Candidates re-evaluated on fresh draws before one is chosen.
pub const SELECTED: usize = 4;

/// Fewest validation draws (campaign scenarios).
pub const VALIDATION_RUNS: u64 = 200;

/// One tuned key and its range.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TunedKey {
    /// Key path, e.g. `controller.gains.k1`.
    pub key: String,
    /// Lower end of the range.
    pub lo: f64,
    /// Upper end of the range.
    pub hi: f64,
    /// Searched on a logarithmic scale.
    pub log: bool,
}

impl FromStr for TunedKey {
    type Err = String;

    /// `KEY=LO..HI`, e.g. `controller.gains.k1=0.1..1.0`; the bounds of an
    /// angle key may carry their unit (`initial.psi=-10 deg..10 deg`).
    fn from_str(text: &str) -> Result<Self, String> {
        let (key, range) = text.split_once('=').ok_or_else(|| {
            format!("`{text}`: expected KEY=LO..HI, e.g. controller.gains.k1=0.1..1.0")
        })?;
        let (lo, hi) = range
            .split_once("..")
            .ok_or_else(|| format!("`{text}`: the range `{range}` is not LO..HI"))?;
        let key = key.trim();
        let number = |s: &str| match crate::keys::number_text(key, s) {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(_) => Err(format!("`{text}`: `{s}` is not a finite number")),
            Err(e) => Err(format!("`{text}`: {e}")),
        };
        Ok(Self {
            key: key.to_string(),
            lo: number(lo)?,
            hi: number(hi)?,
            log: false,
        })
    }
}

impl TunedKey {
    /// The value at unit-cube coordinate `z` ∈ [0, 1].
    pub fn value(&self, z: f64) -> f64 {
        if self.log {
            (self.lo.ln() + z * (self.hi.ln() - self.lo.ln())).exp()
        } else {
            self.lo + z * (self.hi - self.lo)
        }
    }

    /// The unit-cube coordinate of `value` (inverse of [`Self::value`]).
    pub fn coordinate(&self, value: f64) -> f64 {
        if self.log {
            (value.ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln())
        } else {
            (value - self.lo) / (self.hi - self.lo)
        }
    }
}

/// Mirror a coordinate into [0, 1] (reflection at both ends).
pub fn mirror(z: f64) -> f64 {
    if !z.is_finite() {
        return 0.5;
    }
    let period = z.rem_euclid(2.0);
    if period <= 1.0 { period } else { 2.0 - period }
}

/// What the tuner minimises over the runs that did not fail.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// p90 of RMSE |e| (the default).
    RobustRmse,
    /// Mean of RMSE |e|.
    MeanRmse,
}

impl Objective {
    /// The name used on the command line and in `summary.json`.
    pub fn name(self) -> &'static str {
        match self {
            Self::RobustRmse => "robust-rmse",
            Self::MeanRmse => "mean-rmse",
        }
    }
}

impl FromStr for Objective {
    type Err = String;
    fn from_str(text: &str) -> Result<Self, String> {
        match text {
            "robust-rmse" => Ok(Self::RobustRmse),
            "mean-rmse" => Ok(Self::MeanRmse),
            other => Err(format!(
                "unknown objective `{other}` (choose robust-rmse or mean-rmse)"
            )),
        }
    }
}

/// How to tune.
#[derive(Clone, Debug)]
pub struct TuneSettings {
    /// The keys and their ranges, in the order given.
    pub keys: Vec<TunedKey>,
    /// Draws per candidate, N (1 when the scenario has no `[montecarlo]` table).
    pub runs: u64,
    /// Tuning seed S; the validation uses S + 1, the re-evaluation S + 2.
    pub seed: u64,
    /// Evaluations in all, the starting values' included.
    pub budget: usize,
    /// The controller simulated.
    pub controller: ControllerKind,
    /// The objective.
    pub objective: Objective,
    /// Weight W of the mean control effort.
    pub effort_weight: f64,
    /// Weight W_s of the mean time at an actuator limit per run \[1/s\].
    pub saturation_weight: f64,
    /// Worker threads; 0 for one per core.
    pub jobs: usize,
    /// Simulated time of the tuning runs \[s\] (`None`: the scenario's);
    /// the validation always runs the scenario's full duration.
    pub duration: Option<f64>,
}

/// What the settings of a tuning are called where they were given, for
/// its errors: the command line's flags ([`SettingNames::FLAGS`]) or the
/// keyword arguments of the Python `auvtrack.tune` ([`SettingNames::KEYWORDS`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SettingNames {
    /// [`TuneSettings::budget`].
    pub budget: &'static str,
    /// [`TuneSettings::runs`].
    pub runs: &'static str,
    /// [`TuneSettings::seed`].
    pub seed: &'static str,
    /// [`TuneSettings::jobs`].
    pub jobs: &'static str,
    /// [`TuneSettings::effort_weight`].
    pub effort_weight: &'static str,
    /// [`TuneSettings::saturation_weight`].
    pub saturation_weight: &'static str,
    /// [`TuneSettings::duration`].
    pub duration: &'static str,
}

impl SettingNames {
    /// `auvtrack tune`'s flags.
    pub const FLAGS: SettingNames = SettingNames {
        budget: "--budget",
        runs: "--runs",
        seed: "--seed",
        jobs: "--jobs",
        effort_weight: "--effort-weight",
        saturation_weight: "--saturation-weight",
        duration: "--duration",
    };
    /// The keyword arguments of the Python `auvtrack.tune`.
    pub const KEYWORDS: SettingNames = SettingNames {
        budget: "budget",
        runs: "runs",
        seed: "seed",
        jobs: "jobs",
        effort_weight: "effort_weight",
        saturation_weight: "saturation_weight",
        duration: "duration",
    };
}

/// The result of simulating one candidate on the campaign's draws.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    /// The candidate's values, in key order.
    pub values: Vec<f64>,
    /// J = failures + C/(1 + C).
    pub objective: f64,
    /// Runs that failed (early end or |e| reached kb).
    pub failures: u64,
    /// Runs that reached their duration.
    pub finished: u64,
    /// Runs simulated.
    pub runs: u64,
    /// p90 of RMSE |e| over the runs that did not fail \[m\] (NaN if none).
    pub p90_rmse: f64,
    /// Mean of RMSE |e| over the runs that did not fail \[m\].
    pub mean_rmse: f64,
    /// Mean ∫(|τu| + |τq| + |τr|) dt over the runs that did not fail.
    pub effort: f64,
    /// Mean time at an actuator limit (the `sat_time_*` metrics summed) over
    /// the runs that did not fail \[s\].
    pub saturation: f64,
    /// Why the candidate could not be simulated (it then fails every run).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub invalid: Option<String>,
}

/// Why tuning could not start or go on.
#[derive(Debug, thiserror::Error)]
pub enum TuneError {
    /// The request does not fit the scenario.
    #[error("{}", .0.iter().map(Problem::to_string).collect::<Vec<_>>().join("\n"))]
    Invalid(Vec<Problem>),
    /// A run failed outside the simulation.
    #[error("{0}")]
    Run(#[from] RunError),
    /// The thread pool or the optimiser could not be set up.
    #[error("{0}")]
    Setup(String),
    /// Interrupted before the starting values were evaluated: nothing to write.
    #[error("interrupted before the starting values were evaluated: nothing was written")]
    Interrupted,
}

/// Everything a finished (or interrupted) tuning produced.
#[derive(Clone, Debug)]
pub struct TuneOutcome {
    /// Every evaluation in order; the first is the starting values.
    pub history: Vec<Evaluation>,
    /// Index into `history` of the best evaluation (smallest objective, first on ties).
    pub best: usize,
    /// CMA-ES restarts made.
    pub restarts: usize,
    /// Stopped by an interrupt before the budget was used.
    pub interrupted: bool,
}

impl TuneOutcome {
    /// The best evaluation.
    pub fn best(&self) -> &Evaluation {
        &self.history[self.best]
    }

    /// The starting values' evaluation.
    pub fn start(&self) -> &Evaluation {
        &self.history[0]
    }
}

/// Builds the controller of a tuning candidate for one run: a user's
/// controller whose parameters (the tuned keys, named as the factory
/// takes them) have `values`, for run `draw.run` of campaign seed `seed`.
pub trait CandidateFactory: Send + Sync {
    /// The candidate's controller for the drawn scenario.
    fn build(
        &self,
        values: &[f64],
        seed: u64,
        draw: &Draw,
    ) -> Result<Box<dyn Controller + Send>, RunError>;
}

/// A user's controller being tuned: its label and its factory.
struct UserController {
    label: String,
    factory: Arc<dyn CandidateFactory>,
}

/// A checked tuning problem: the base scenario, the keys and the settings.
pub struct Tuner {
    base: Scenario,
    settings: TuneSettings,
    start: Vec<f64>,
    runs: u64,
    pool: rayon::ThreadPool,
    /// Tuning the parameters of a user's controller instead of scenario keys.
    user: Option<UserController>,
}

impl fmt::Debug for Tuner {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Tuner")
            .field("scenario", &self.base.name)
            .field("settings", &self.settings)
            .field("start", &self.start)
            .finish_non_exhaustive()
    }
}

/// The starting values of tuned scenario keys (the base scenario's,
/// clamped into their ranges), every problem with a key pushed to `problems`.
fn scenario_starts(
    base: &Scenario,
    settings: &TuneSettings,
    problems: &mut Vec<Problem>,
) -> Result<Vec<f64>, TuneError> {
    let tree = toml::Value::try_from(base).map_err(|e| TuneError::Setup(e.to_string()))?;
    let mut start = Vec::with_capacity(settings.keys.len());
    if settings.keys.is_empty() {
        problems.push(Problem::new(
            "--param",
            "none",
            "give at least one key to tune: --param KEY=LO..HI",
        ));
    }
    for (i, key) in settings.keys.iter().enumerate() {
        let at = format!("--param {}", key.key);
        let range = format!("{}..{}", key.lo, key.hi);
        if settings.keys[..i].iter().any(|k| k.key == key.key) {
            problems.push(Problem::new(at, range, "is given twice"));
            start.push(f64::NAN);
            continue;
        }
        if base.montecarlo.parameters.contains_key(&key.key) {
            problems.push(Problem::new(
                at,
                range,
                "is drawn by the scenario's [montecarlo] table: tune it or draw it, not both",
            ));
            start.push(f64::NAN);
            continue;
        }
        let value = KeyPath::parse(&key.key)
            .map_err(|e| format!("the key {e}"))
            .and_then(|path| match path.get(&tree) {
                Ok(Some(toml::Value::Float(x))) => Ok(*x),
                Ok(Some(toml::Value::Integer(_))) => {
                    Err("is a whole number: only real-valued keys can be tuned".to_string())
                }
                Ok(Some(other)) => Err(format!(
                    "holds {}, not a number",
                    crate::montecarlo::value_kind(other)
                )),
                Ok(None) => Err(match crate::validate::unknown_key(&tree, &path) {
                    Some(hint) => format!("is not a scenario key: {hint}"),
                    None => "is not a scenario key (or has no value to start from)".into(),
                }),
                Err(e) => Err(e.to_string()),
            });
        let value = match value {
            Ok(v) => v,
            Err(reason) => {
                problems.push(Problem::new(at, range, reason));
                start.push(f64::NAN);
                continue;
            }
        };
        if key.lo >= key.hi {
            problems.push(Problem::new(at, range, "needs LO < HI"));
        } else if key.log && key.lo <= 0.0 {
            problems.push(Problem::new(
                at,
                range,
                "a logarithmic scale needs LO > 0 (the range includes 0 or negative values)",
            ));
        } else {
            for end in [key.lo, key.hi] {
                if let Err(broken) = scenario_with_values(base, &[(key.key.as_str(), end)]) {
                    let rules: Vec<String> = broken.iter().map(Problem::to_string).collect();
                    problems.push(Problem::new(
                        at.clone(),
                        range.clone(),
                        format!(
                            "the range includes invalid values: with `{}` = {end}, {}",
                            key.key,
                            rules.join("; ")
                        ),
                    ));
                    break;
                }
            }
        }
        start.push(if key.lo < key.hi {
            value.clamp(key.lo, key.hi)
        } else {
            value
        });
    }
    Ok(start)
}

impl Tuner {
    /// Check the request against the scenario: every key exists and holds
    /// a real number, is not drawn by the `[montecarlo]` table, LO < HI,
    /// a log scale has LO > 0, and the scenario is valid with each key at
    /// either end of its range (the others at their base values), as
    /// campaigns check their distributions. Every problem is reported.
    pub fn new(base: &Scenario, settings: TuneSettings) -> Result<Self, TuneError> {
        let mut problems = Vec::new();
        let start = scenario_starts(base, &settings, &mut problems)?;
        Self::checked(base, settings, start, problems, None, &SettingNames::FLAGS)
    }

    /// Tune the parameters of a user's controller, labelled `label`: each
    /// candidate's runs are simulated with the controllers `factory` builds
    /// from the candidate's values (the keys name its parameters, not
    /// scenario keys: the scenario is the base one for every candidate).
    /// The search starts in the middle of each range (the geometric middle
    /// on a log scale); the rules are [`Self::new`]'s otherwise, and its
    /// errors call the settings `names`.
    pub fn with_factory(
        base: &Scenario,
        settings: TuneSettings,
        label: &str,
        factory: Arc<dyn CandidateFactory>,
        names: &SettingNames,
    ) -> Result<Self, TuneError> {
        let mut problems = Vec::new();
        if settings.keys.is_empty() {
            problems.push(Problem::new(
                "params",
                "none",
                "give at least one parameter to tune: params={\"name\": (lo, hi)}",
            ));
        }
        for (i, key) in settings.keys.iter().enumerate() {
            let range = format!("{}..{}", key.lo, key.hi);
            let at = format!("params.{}", key.key);
            if settings.keys[..i].iter().any(|k| k.key == key.key) {
                problems.push(Problem::new(at, range, "is given twice"));
            } else if !(key.lo.is_finite() && key.hi.is_finite()) || key.lo >= key.hi {
                problems.push(Problem::new(at, range, "needs finite LO < HI"));
            } else if key.log && key.lo <= 0.0 {
                problems.push(Problem::new(at, range, "a logarithmic scale needs LO > 0"));
            }
        }
        let start = settings.keys.iter().map(|k| k.value(0.5)).collect();
        let user = UserController {
            label: label.to_string(),
            factory,
        };
        Self::checked(base, settings, start, problems, Some(user), names)
    }

    /// The checks common to both kinds of tuning, then the tuner.
    fn checked(
        base: &Scenario,
        settings: TuneSettings,
        start: Vec<f64>,
        mut problems: Vec<Problem>,
        user: Option<UserController>,
        names: &SettingNames,
    ) -> Result<Self, TuneError> {
        if settings.budget == 0 || settings.budget > MAX_BUDGET {
            problems.push(Problem::new(
                names.budget,
                settings.budget,
                format!("must be between 1 and {MAX_BUDGET} evaluations"),
            ));
        }
        if let Err(e) = crate::montecarlo::check_runs(settings.runs) {
            problems.push(Problem::new(names.runs, settings.runs, e));
        }
        if settings.seed > u64::MAX - 2 {
            problems.push(Problem::new(
                names.seed,
                settings.seed,
                format!(
                    "must be at most {} = 2^64 − 3: the re-evaluation draws seed S + 2 and the \
                     validation seed S + 1, which must not wrap around to 0 and 1",
                    u64::MAX - 2
                ),
            ));
        }
        if let Err(e) = crate::montecarlo::check_jobs(settings.jobs) {
            problems.push(Problem::new(names.jobs, settings.jobs, e));
        }
        for (flag, weight) in [
            (names.effort_weight, settings.effort_weight),
            (names.saturation_weight, settings.saturation_weight),
        ] {
            if !(weight.is_finite() && weight >= 0.0) {
                problems.push(Problem::new(flag, weight, "must be a finite number ≥ 0"));
            }
        }
        if let Some(d) = settings.duration {
            if let Err(broken) = scenario_with_values(base, &[("simulation.duration", d)]) {
                let rules: Vec<String> = broken.iter().map(Problem::to_string).collect();
                problems.push(Problem::new(
                    names.duration,
                    d,
                    format!(
                        "makes the scenario invalid: {} (the tuning runs keep the scenario's \
                         metric windows: {} must exceed metrics.steady_after = {} s)",
                        rules.join("; "),
                        names.duration,
                        base.metrics.steady_after
                    ),
                ));
            }
        }
        if !problems.is_empty() {
            return Err(TuneError::Invalid(problems));
        }
        let runs = if base.montecarlo.is_empty() {
            1
        } else {
            settings.runs
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(settings.jobs)
            .build()
            .map_err(|e| TuneError::Setup(format!("cannot start worker threads: {e}")))?;
        Ok(Self {
            base: base.clone(),
            settings,
            start,
            runs,
            pool,
            user,
        })
    }

    /// The scenario tuned.
    pub fn base(&self) -> &Scenario {
        &self.base
    }

    /// The settings.
    pub fn settings(&self) -> &TuneSettings {
        &self.settings
    }

    /// The name of the controller tuned: the built-in's, or the user's label.
    pub fn controller_name(&self) -> &str {
        self.user
            .as_ref()
            .map_or(self.settings.controller.name(), |u| u.label.as_str())
    }

    /// Draws per candidate (1 without a `[montecarlo]` table).
    pub fn runs(&self) -> u64 {
        self.runs
    }

    /// The starting values (the base scenario's, clamped into the ranges).
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// The base scenario with `values` at the tuned keys (and the tuning
    /// duration when `tuning`), validated.
    /// (A user's controller's parameters are not scenario keys: its
    /// candidates are the base scenario.)
    pub fn candidate(&self, values: &[f64], tuning: bool) -> Result<Scenario, Vec<Problem>> {
        let keys = if self.user.is_some() {
            &[][..]
        } else {
            &self.settings.keys[..]
        };
        let mut assignments: Vec<(&str, f64)> = keys
            .iter()
            .map(|k| k.key.as_str())
            .zip(values.iter().copied())
            .collect();
        if let Some(d) = self.settings.duration.filter(|_| tuning) {
            assignments.push(("simulation.duration", d));
        }
        scenario_with_values(&self.base, &assignments)
    }

    /// The best values as a scenario to keep: the full base scenario with
    /// the tuned values (its own duration and `[montecarlo]` table), named
    /// `<name>-tuned`.
    pub fn tuned_scenario(&self, values: &[f64]) -> Result<Scenario, Vec<Problem>> {
        let mut scenario = self.candidate(values, false)?;
        scenario.name = format!("{}-tuned", self.base.name);
        Ok(scenario)
    }

    /// Simulate `values` on runs 0 … N − 1 of campaign seed `seed`
    /// (`tuning`: with the tuning duration). `None` when interrupted.
    pub fn evaluate(
        &self,
        values: &[f64],
        seed: u64,
        tuning: bool,
        interrupt: &AtomicBool,
    ) -> Result<Option<Evaluation>, TuneError> {
        self.evaluate_on(values, seed, self.runs, tuning, interrupt)
    }

    /// `values` on runs 0 … `runs` − 1 of seed `seed` at the scenario's
    /// full duration (a check on draws of one's choosing). `None` when
    /// interrupted.
    pub fn evaluate_runs(
        &self,
        values: &[f64],
        seed: u64,
        runs: u64,
        interrupt: &AtomicBool,
    ) -> Result<Option<Evaluation>, TuneError> {
        self.evaluate_on(values, seed, runs, false, interrupt)
    }

    /// [`Self::evaluate`] on runs 0 … `runs` − 1.
    fn evaluate_on(
        &self,
        values: &[f64],
        seed: u64,
        runs: u64,
        tuning: bool,
        interrupt: &AtomicBool,
    ) -> Result<Option<Evaluation>, TuneError> {
        let scenario = match self.candidate(values, tuning) {
            Ok(s) => s,
            Err(problems) => {
                let why: Vec<String> = problems.iter().map(Problem::to_string).collect();
                return Ok(Some(self.invalid(values, runs, why.join("; "))));
            }
        };
        let campaign = match Campaign::new(&scenario) {
            Ok(c) => c,
            Err(problems) => {
                let why: Vec<String> = problems.iter().map(Problem::to_string).collect();
                return Ok(Some(self.invalid(values, runs, why.join("; "))));
            }
        };
        let kind = self.settings.controller;
        let results: Vec<Result<Option<RunResult>, TuneError>> = self.pool.install(|| {
            (0..runs)
                .into_par_iter()
                .map(|run| {
                    if interrupt.load(Ordering::Relaxed) {
                        return Ok(None);
                    }
                    let draw = match campaign.draw(seed, run) {
                        Ok(d) => d,
                        // A jointly invalid draw: this candidate cannot fly it.
                        Err(_) => return Ok(Some(RunResult::FAILED)),
                    };
                    let mut metrics = MetricsRecorder::for_scenario(&draw.scenario);
                    let outcome = match &self.user {
                        None => {
                            crate::run(&draw.scenario, kind, &mut [&mut metrics], interrupt)?
                                .outcome
                        }
                        Some(user) => {
                            let controller = user.factory.build(values, seed, &draw)?;
                            ScenarioSimulation::new(
                                &draw.scenario,
                                LoopController::Custom(controller),
                            )
                            .run(&mut [&mut metrics], interrupt)
                            .map_err(RunError::Io)?
                        }
                    };
                    if outcome.end == EndReason::Interrupted {
                        return Ok(None);
                    }
                    let m = metrics.metrics();
                    let number = |name| m.get(name).map_or(f64::NAN, |v: MetricValue| v.as_f64());
                    let crossed = matches!(
                        m.get("barrier_violated"),
                        Some(MetricValue::Flag(Some(true)))
                    );
                    Ok(Some(RunResult {
                        finished: outcome.end == EndReason::Finished,
                        failed: outcome.end.is_early() || crossed,
                        rmse: number("rmse_norm"),
                        effort: number("iabs_tau_u") + number("iabs_tau_q") + number("iabs_tau_r"),
                        saturation: SATURATION_METRICS.iter().map(|n| number(n)).sum(),
                    }))
                })
                .collect()
        });
        let mut runs = Vec::with_capacity(results.len());
        for result in results {
            match result? {
                Some(r) => runs.push(r),
                None => return Ok(None),
            }
        }
        Ok(Some(self.combine(values, &runs)))
    }

    /// A candidate that cannot be simulated: it fails every run.
    fn invalid(&self, values: &[f64], runs: u64, why: String) -> Evaluation {
        let mut e = self.combine(values, &vec![RunResult::FAILED; runs as usize]);
        e.invalid = Some(why);
        e
    }

    /// The objective of a candidate from its runs (see the module doc).
    fn combine(&self, values: &[f64], runs: &[RunResult]) -> Evaluation {
        let kept: Vec<&RunResult> = runs.iter().filter(|r| !r.failed).collect();
        let failures = (runs.len() - kept.len()) as u64;
        let mut rmse: Vec<f64> = kept.iter().map(|r| r.rmse).collect();
        rmse.sort_by(f64::total_cmp);
        let n = kept.len() as f64;
        let mean_rmse = rmse.iter().sum::<f64>() / n;
        let effort = kept.iter().map(|r| r.effort).sum::<f64>() / n;
        let saturation = kept.iter().map(|r| r.saturation).sum::<f64>() / n;
        let p90_rmse = quantile(&rmse, 0.9);
        let tracking = match self.settings.objective {
            Objective::RobustRmse => p90_rmse,
            Objective::MeanRmse => mean_rmse,
        };
        let cost = if kept.is_empty() {
            f64::INFINITY
        } else {
            let weighted = tracking
                + self.settings.effort_weight * effort
                + self.settings.saturation_weight * saturation;
            // A finished run with a non-finite metric counts as the worst cost.
            if weighted.is_nan() {
                f64::INFINITY
            } else {
                weighted
            }
        };
        let fraction = if cost.is_finite() {
            cost / (1.0 + cost)
        } else {
            1.0
        };
        Evaluation {
            values: values.to_vec(),
            objective: failures as f64 + fraction,
            failures,
            finished: runs.iter().filter(|r| r.finished).count() as u64,
            runs: runs.len() as u64,
            p90_rmse,
            mean_rmse,
            effort,
            saturation,
            invalid: None,
        }
    }

    /// Run the search (see the module doc). `progress` is called after
    /// every evaluation with it and the best so far. An interrupt stops
    /// the search after the evaluation in progress is dropped; what was
    /// evaluated by then is returned.
    pub fn run(
        &self,
        interrupt: &AtomicBool,
        progress: &mut dyn FnMut(&Evaluation, &Evaluation),
    ) -> Result<TuneOutcome, TuneError> {
        let keys = &self.settings.keys;
        let seed = self.settings.seed;
        let budget = self.settings.budget;
        let mut history: Vec<Evaluation> = Vec::with_capacity(budget);
        let mut best = 0;
        let mut interrupted = false;
        let mut failure: Option<TuneError> = None;
        let mut record = |e: Evaluation, history: &mut Vec<Evaluation>, best: &mut usize| {
            history.push(e);
            let last = history.len() - 1;
            if history[last].objective < history[*best].objective {
                *best = last;
            }
            progress(&history[last], &history[*best]);
        };
        match self.evaluate(&self.start, seed, true, interrupt)? {
            Some(e) => record(e, &mut history, &mut best),
            None => return Err(TuneError::Interrupted),
        }
        let dimension = keys.len();
        let mut population = 4 + (3.0 * (dimension as f64).ln()).floor() as usize;
        let mut restarts = 0;
        let mut mean: Vec<f64> = keys
            .iter()
            .zip(&self.start)
            .map(|(k, v)| k.coordinate(*v))
            .collect();
        while history.len() < budget && !interrupted && failure.is_none() {
            let remaining = budget - history.len();
            let mut objective = |z: &DVector<f64>| -> f64 {
                if interrupted || failure.is_some() || history.len() >= budget {
                    return f64::MAX;
                }
                let values: Vec<f64> = keys
                    .iter()
                    .zip(z.iter())
                    .map(|(k, zi)| k.value(mirror(*zi)))
                    .collect();
                match self.evaluate(&values, seed, true, interrupt) {
                    Ok(Some(e)) => {
                        let j = e.objective;
                        record(e, &mut history, &mut best);
                        j
                    }
                    Ok(None) => {
                        interrupted = true;
                        f64::MAX
                    }
                    Err(e) => {
                        failure = Some(e);
                        f64::MAX
                    }
                }
            };
            let mut state = CMAESOptions::new(mean.clone(), SIGMA0)
                .population_size(population)
                .seed(seed.wrapping_add(restarts as u64))
                .max_function_evals(remaining)
                .build(&mut objective)
                .map_err(|e| TuneError::Setup(format!("CMA-ES: {e:?}")))?;
            while state.next().is_none() {}
            drop(state);
            if history.len() < budget && !interrupted && failure.is_none() {
                // CMA-ES converged before the budget: restart from the best
                // candidate with a larger population (IPOP).
                restarts += 1;
                population *= 2;
                mean = keys
                    .iter()
                    .zip(&history[best].values)
                    .map(|(k, v)| k.coordinate(*v))
                    .collect();
            }
        }
        if let Some(e) = failure {
            return Err(e);
        }
        interrupted |= interrupt.load(Ordering::Relaxed) && history.len() < budget;
        Ok(TuneOutcome {
            history,
            best,
            restarts,
            interrupted,
        })
    }
}

/// Every evaluation, one row each (see [`history_csv`]).
pub const HISTORY_CSV: &str = "history.csv";
/// The tuning's settings, best and starting values and validation.
pub const SUMMARY_JSON: &str = "summary.json";
/// The full scenario with the best values, named `<name>-tuned`.
pub const BEST_TOML: &str = "best.toml";

/// One of the best candidates simulated again on fresh draws.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Reevaluation {
    /// Its evaluation number in the history (1 is the starting values).
    pub evaluation: usize,
    /// Its objective on the tuning draws.
    pub tuning_objective: f64,
    /// Its result on the fresh draws.
    pub fresh: Evaluation,
}

/// Which values `best.toml` holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Written {
    /// The chosen candidate: it did at least as well as the start on the
    /// validation draws.
    Chosen,
    /// The starting values: no candidate beat them on the validation draws.
    Start,
}

/// The choice among the best candidates and its check on unseen draws.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Validation {
    /// Seed of the re-evaluation draws, S + 2.
    pub reevaluation_seed: u64,
    /// The best candidates on the tuning draws, simulated again on runs
    /// 0 … N − 1 of the re-evaluation seed.
    pub reevaluated: Vec<Reevaluation>,
    /// Evaluation number of the chosen candidate: the smallest sum of its
    /// tuning and re-evaluation objectives.
    pub chosen_evaluation: usize,
    /// The validation seed, S + 1.
    pub seed: u64,
    /// Validation runs: max(200, N) for a campaign, 1 without one.
    pub runs: u64,
    /// Simulated time of each run \[s\] (the scenario's full duration).
    pub duration: f64,
    /// The starting values on the validation draws.
    pub start: Evaluation,
    /// The chosen values on the validation draws.
    pub best: Evaluation,
    /// What `best.toml` holds.
    pub written: Written,
}

impl Validation {
    /// The values `best.toml` holds.
    pub fn written_values(&self) -> &[f64] {
        match self.written {
            Written::Chosen => &self.best.values,
            Written::Start => &self.start.values,
        }
    }
}

impl Tuner {
    /// Choose among the [`SELECTED`] best candidates of `outcome` by
    /// re-evaluating them on fresh draws (seed S + 2), then validate the
    /// chosen and the starting values on max(200, N) draws of seed S + 1
    /// at the scenario's full duration (see the module doc). `None` when
    /// interrupted.
    pub fn validate(
        &self,
        outcome: &TuneOutcome,
        interrupt: &AtomicBool,
    ) -> Result<Option<Validation>, TuneError> {
        let reevaluation_seed = self.settings.seed.wrapping_add(2);
        let mut order: Vec<usize> = (0..outcome.history.len())
            .filter(|&i| outcome.history[i].invalid.is_none())
            .collect();
        order.sort_by(|&a, &b| {
            outcome.history[a]
                .objective
                .total_cmp(&outcome.history[b].objective)
                .then(a.cmp(&b))
        });
        let mut picked: Vec<usize> = Vec::with_capacity(SELECTED);
        for i in order {
            if picked.len() == SELECTED {
                break;
            }
            if !picked
                .iter()
                .any(|&j| outcome.history[j].values == outcome.history[i].values)
            {
                picked.push(i);
            }
        }
        let mut reevaluated = Vec::with_capacity(picked.len());
        for &i in &picked {
            let e = &outcome.history[i];
            let Some(fresh) = self.evaluate(&e.values, reevaluation_seed, true, interrupt)? else {
                return Ok(None);
            };
            reevaluated.push(Reevaluation {
                evaluation: i + 1,
                tuning_objective: e.objective,
                fresh,
            });
        }
        let chosen = reevaluated
            .iter()
            .min_by(|a, b| {
                (a.tuning_objective + a.fresh.objective)
                    .total_cmp(&(b.tuning_objective + b.fresh.objective))
                    .then(a.evaluation.cmp(&b.evaluation))
            })
            .map_or(1, |r| r.evaluation);
        let seed = self.settings.seed.wrapping_add(1);
        let runs = if self.base.montecarlo.is_empty() {
            1
        } else {
            self.runs.max(VALIDATION_RUNS)
        };
        let values = |evaluation: usize| &outcome.history[evaluation - 1].values;
        let Some(start) = self.evaluate_on(values(1), seed, runs, false, interrupt)? else {
            return Ok(None);
        };
        let Some(best) = self.evaluate_on(values(chosen), seed, runs, false, interrupt)? else {
            return Ok(None);
        };
        let written = if best.objective <= start.objective && best.finished >= start.finished {
            Written::Chosen
        } else {
            Written::Start
        };
        Ok(Some(Validation {
            reevaluation_seed,
            reevaluated,
            chosen_evaluation: chosen,
            seed,
            runs,
            duration: self.base.simulation.duration,
            start,
            best,
            written,
        }))
    }
}

/// Columns of [`HISTORY_CSV`] after `evaluation` and the tuned keys:
/// name, unit, meaning.
pub const HISTORY_DOCS: [(&str, &str, &str); 9] = [
    (
        "objective",
        "-",
        "J = failures + C/(1 + C) (see `objective_rule` in summary.json)",
    ),
    (
        "failures",
        "-",
        "runs that ended early or whose true |e| reached kb(t)",
    ),
    ("finished", "-", "runs that reached their duration"),
    ("runs", "-", "runs simulated"),
    (
        "p90_rmse",
        "m",
        "p90 of RMSE |e| over the runs that did not fail (t ≥ steady_after)",
    ),
    (
        "mean_rmse",
        "m",
        "mean of RMSE |e| over the runs that did not fail",
    ),
    (
        "effort",
        "N·s + N·m·s",
        "mean of iabs_tau_u + iabs_tau_q + iabs_tau_r over the runs that did not fail",
    ),
    (
        "saturation",
        "s",
        "mean time at an actuator limit (sat_time_* summed) over the runs that did not fail",
    ),
    (
        "invalid",
        "-",
        "why the candidate made no valid scenario (it then fails every run); empty otherwise",
    ),
];

/// `history.csv`: `evaluation` (1, 2, …; 1 is the starting values), one
/// column per tuned key, then the columns of [`HISTORY_DOCS`]. Numbers in the shortest
/// form that reads back to the same value, NaN as an empty field.
pub fn history_csv(keys: &[TunedKey], history: &[Evaluation]) -> String {
    let number = |x: f64| {
        if x.is_nan() {
            String::new()
        } else {
            x.to_string()
        }
    };
    let mut out = csv::Writer::from_writer(Vec::new());
    let header: Vec<&str> = std::iter::once("evaluation")
        .chain(keys.iter().map(|k| k.key.as_str()))
        .chain(HISTORY_DOCS.iter().map(|(name, _, _)| *name))
        .collect();
    // Writing to memory cannot fail.
    let _ = out.write_record(&header);
    for (i, e) in history.iter().enumerate() {
        let mut row: Vec<String> = vec![(i + 1).to_string()];
        row.extend(e.values.iter().map(|v| number(*v)));
        row.extend([
            number(e.objective),
            e.failures.to_string(),
            e.finished.to_string(),
            e.runs.to_string(),
            number(e.p90_rmse),
            number(e.mean_rmse),
            number(e.effort),
            number(e.saturation),
            e.invalid.clone().unwrap_or_default(),
        ]);
        let _ = out.write_record(&row);
    }
    String::from_utf8(out.into_inner().unwrap_or_default()).unwrap_or_default()
}

#[derive(Serialize)]
struct SummaryFile<'a> {
    scenario: &'a str,
    controller: &'a str,
    objective: &'static str,
    objective_rule: &'static str,
    effort_weight: f64,
    saturation_weight: f64,
    seed: u64,
    runs: u64,
    budget: usize,
    evaluations: usize,
    interrupted: bool,
    tuning_duration: f64,
    optimiser: Optimiser,
    keys: Vec<KeySummary<'a>>,
    start: &'a Evaluation,
    best: &'a Evaluation,
    best_evaluation: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    validation: Option<&'a Validation>,
    /// What `best.toml` holds, in words.
    best_toml: &'static str,
}

#[derive(Serialize)]
struct Optimiser {
    method: &'static str,
    crate_version: &'static str,
    space: &'static str,
    sigma0: f64,
    initial_population: usize,
    restarts: usize,
}

#[derive(Serialize)]
struct KeySummary<'a> {
    key: &'a str,
    lo: f64,
    hi: f64,
    log: bool,
    start: f64,
    best: f64,
    /// The value `best.toml` holds.
    written: f64,
}

/// What [`Objective`] J means, written into `summary.json`.
const OBJECTIVE_RULE: &str = "J = failures + C/(1 + C); a run fails when it ends early or its \
    true |e| reached kb; C = p90 (robust-rmse) or mean (mean-rmse) of RMSE |e| [m] over the runs \
    that did not fail, plus effort_weight times their mean of iabs_tau_u + iabs_tau_q + iabs_tau_r, \
    plus saturation_weight times their mean time at an actuator limit [s]; \
    C = infinity (J = failures + 1) when every run failed";

/// The values `best.toml` holds: the validation's choice, or without a
/// validation (an interrupted tuning) the best so far.
pub fn written_values<'a>(
    outcome: &'a TuneOutcome,
    validation: Option<&'a Validation>,
) -> &'a [f64] {
    validation.map_or(&outcome.best().values, Validation::written_values)
}

/// `summary.json` of a tuning (pretty-printed, stable key order).
pub fn summary_json(
    tuner: &Tuner,
    outcome: &TuneOutcome,
    validation: Option<&Validation>,
) -> String {
    let keys = &tuner.settings.keys;
    let dimension = keys.len() as f64;
    let summary = SummaryFile {
        scenario: &tuner.base.name,
        controller: tuner.controller_name(),
        objective: tuner.settings.objective.name(),
        objective_rule: OBJECTIVE_RULE,
        effort_weight: tuner.settings.effort_weight,
        saturation_weight: tuner.settings.saturation_weight,
        seed: tuner.settings.seed,
        runs: tuner.runs,
        budget: tuner.settings.budget,
        evaluations: outcome.history.len(),
        interrupted: outcome.interrupted,
        tuning_duration: tuner
            .settings
            .duration
            .unwrap_or(tuner.base.simulation.duration),
        optimiser: Optimiser {
            method: "CMA-ES in the unit cube of the ranges, mirrored at the bounds, IPOP restarts",
            crate_version: "cmaes 0.2",
            space: "linear or logarithmic per key",
            sigma0: SIGMA0,
            initial_population: 4 + (3.0 * dimension.ln()).floor() as usize,
            restarts: outcome.restarts,
        },
        keys: keys
            .iter()
            .enumerate()
            .map(|(i, k)| KeySummary {
                key: &k.key,
                lo: k.lo,
                hi: k.hi,
                log: k.log,
                start: outcome.start().values[i],
                best: outcome.best().values[i],
                written: written_values(outcome, validation)[i],
            })
            .collect(),
        start: outcome.start(),
        best: outcome.best(),
        best_evaluation: outcome.best + 1,
        validation,
        best_toml: match validation.map(|v| v.written) {
            Some(Written::Chosen) => {
                "the chosen candidate: at least as good as the starting values on the validation draws"
            }
            Some(Written::Start) => {
                "the starting values: no candidate beat them on the validation draws"
            }
            None => "the best candidate so far (not validated: the tuning was interrupted)",
        },
    };
    let mut text = serde_json::to_string_pretty(&summary).unwrap_or_default();
    text.push('\n');
    text
}

/// One run's part of an evaluation.
#[derive(Clone, Copy, Debug)]
struct RunResult {
    finished: bool,
    failed: bool,
    rmse: f64,
    effort: f64,
    saturation: f64,
}

impl RunResult {
    const FAILED: Self = Self {
        finished: false,
        failed: true,
        rmse: f64::NAN,
        effort: f64::NAN,
        saturation: f64::NAN,
    };
}

/// The metrics whose sum is a run's time at an actuator limit \[s\].
const SATURATION_METRICS: [&str; 5] = [
    "sat_time_tau_u",
    "sat_time_tau_q",
    "sat_time_tau_r",
    "sat_time_delta_r",
    "sat_time_delta_s",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_ranges_parse_and_map_both_ways() {
        let k: TunedKey = "controller.gains.k1=0.1..1.0".parse().unwrap();
        assert_eq!(
            (k.key.as_str(), k.lo, k.hi, k.log),
            ("controller.gains.k1", 0.1, 1.0, false)
        );
        assert_eq!(k.value(0.0), 0.1);
        assert_eq!(k.value(1.0), 1.0);
        assert!((k.coordinate(0.55) - 0.5).abs() < 1e-15);
        let log = TunedKey { log: true, ..k };
        // Geometric midpoint of [0.1, 1]: sqrt(0.1).
        assert!((log.value(0.5) - 0.1f64.sqrt()).abs() < 1e-15);
        assert!((log.coordinate(log.value(0.3)) - 0.3).abs() < 1e-14);
        for bad in ["k1", "k1=0.1", "k1=a..1", "k1=0..inf"] {
            assert!(bad.parse::<TunedKey>().is_err(), "{bad}");
        }
    }

    #[test]
    fn angle_ranges_may_carry_their_unit() {
        let k: TunedKey = "initial.psi=-10 deg..0.2 rad".parse().unwrap();
        assert_eq!((k.lo, k.hi), (-10f64.to_radians(), 0.2));
        let bad = "initial.psi=-10 degs..10 deg"
            .parse::<TunedKey>()
            .unwrap_err();
        assert!(bad.contains("\"30 deg\", \"30°\" or \"0.5 rad\""), "{bad}");
        let not_angle = "initial.x=1 deg..2 deg".parse::<TunedKey>().unwrap_err();
        assert!(not_angle.contains("angle keys"), "{not_angle}");
    }

    #[test]
    fn mirror_folds_into_the_unit_interval() {
        assert_eq!(mirror(0.25), 0.25);
        assert_eq!(mirror(-0.25), 0.25);
        assert_eq!(mirror(1.25), 0.75);
        assert_eq!(mirror(2.25), 0.25);
        assert_eq!(mirror(-1.25), 0.75);
        assert_eq!(mirror(f64::NAN), 0.5);
    }

    fn tuner(keys: &str, table: &str) -> Result<Tuner, TuneError> {
        let text = format!(
            "[simulation]\nduration = 2.0\n[metrics]\nsteady_after = 1.0\nobserver_after = 0.5\n{table}"
        );
        let scenario: Scenario = crate::error::deserialize_toml(&text, "test").unwrap();
        let keys = keys
            .split_whitespace()
            .map(|k| k.parse::<TunedKey>().unwrap())
            .collect();
        Tuner::new(
            &scenario,
            TuneSettings {
                keys,
                runs: 4,
                seed: 3,
                budget: 12,
                controller: ControllerKind::Adrc,
                objective: Objective::RobustRmse,
                effort_weight: 0.0,
                saturation_weight: 0.0,
                jobs: 1,
                duration: None,
            },
        )
    }

    fn problems(keys: &str, table: &str) -> String {
        match tuner(keys, table) {
            Ok(_) => panic!("accepted {keys}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn bad_requests_name_the_key() {
        let table = "[montecarlo]\n\"initial.psi\" = { uniform = [-0.1, 0.1] }";
        let cases = [
            ("controller.gains.k9=0.1..1", "is not a scenario key"),
            ("controller.gains.k1=1..0.5", "needs LO < HI"),
            (
                "controller.gains.k1=-1..1",
                "the range includes invalid values",
            ),
            (
                "initial.psi=-0.2..0.2",
                "drawn by the scenario's [montecarlo] table",
            ),
            ("simulation.substeps=1..3", "whole number"),
            ("name=1..3", "not a number"),
        ];
        for (keys, needle) in cases {
            let text = problems(keys, table);
            assert!(text.contains(needle), "{keys}: {text}");
            let key = keys.split('=').next().unwrap();
            assert!(text.contains(key), "{keys}: {text}");
        }
        let mut log: Vec<TunedKey> = vec!["initial.x=-0.5..0.5".parse().unwrap()];
        log[0].log = true;
        let scenario = Scenario::default();
        let err = Tuner::new(
            &scenario,
            TuneSettings {
                keys: log,
                runs: 1,
                seed: 1,
                budget: 1,
                controller: ControllerKind::Adrc,
                objective: Objective::RobustRmse,
                effort_weight: 0.0,
                saturation_weight: 0.0,
                jobs: 1,
                duration: None,
            },
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("logarithmic") && err.contains("initial.x"),
            "{err}"
        );
        let err = Tuner::new(
            &scenario,
            TuneSettings {
                keys: vec!["controller.gains.k1=0.1..1".parse().unwrap()],
                runs: 1,
                seed: 1,
                budget: 1,
                controller: ControllerKind::Adrc,
                objective: Objective::RobustRmse,
                effort_weight: 0.0,
                saturation_weight: -1.0,
                jobs: 1,
                duration: None,
            },
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("--saturation-weight") && err.contains("≥ 0"),
            "{err}"
        );
    }

    #[test]
    fn a_failure_outweighs_any_finished_cost() {
        let t = tuner(
            "controller.gains.k1=0.1..1",
            "[montecarlo]\n\"initial.psi\" = { uniform = [-0.1, 0.1] }",
        )
        .unwrap();
        let ok = |rmse| RunResult {
            finished: true,
            failed: false,
            rmse,
            effort: 1.0,
            saturation: 0.0,
        };
        let good = t.combine(&[0.3], &[ok(0.001), ok(0.002), ok(0.003), ok(1e6)]);
        let one_failed = t.combine(&[0.3], &[ok(1e-9), ok(1e-9), ok(1e-9), RunResult::FAILED]);
        assert_eq!(good.failures, 0);
        assert_eq!(one_failed.failures, 1);
        assert!(good.objective < 1.0 && one_failed.objective >= 1.0);
        // p90 of four values by linear interpolation at 0.9·3 = 2.7.
        let expected = 0.003 + 0.7 * (1e6 - 0.003);
        assert!((good.p90_rmse - expected).abs() < 1e-6);
        let none = t.combine(&[0.3], &[RunResult::FAILED; 4]);
        assert_eq!(none.objective, 5.0);
    }

    #[test]
    fn time_at_a_limit_is_a_cost_with_its_weight() {
        let mut t = tuner(
            "controller.gains.k1=0.1..1",
            "[montecarlo]\n\"initial.psi\" = { uniform = [-0.1, 0.1] }",
        )
        .unwrap();
        let run = |saturation| RunResult {
            finished: true,
            failed: false,
            rmse: 0.5,
            effort: 0.0,
            saturation,
        };
        t.settings.saturation_weight = 0.1;
        let e = t.combine(&[0.3], &[run(2.0), run(4.0)]);
        // C = p90 RMSE 0.5 + 0.1 × mean 3 s = 0.8, J = 0.8/1.8.
        assert_eq!(e.saturation, 3.0);
        assert!((e.objective - 0.8 / 1.8).abs() < 1e-15, "{}", e.objective);
    }

    #[test]
    fn same_seed_same_result_on_any_thread_count() {
        let table = "[montecarlo]\n\"initial.psi\" = { uniform = [-0.1, 0.1] }\n\
                     \"model.true_factors.m11\" = { uniform = [0.9, 1.1] }";
        let a = tuner(
            "controller.gains.k1=0.1..1 controller.gains.k6=0.5..4",
            table,
        )
        .unwrap();
        let mut b_settings = a.settings().clone();
        b_settings.jobs = 2;
        let b = Tuner::new(&a.base, b_settings).unwrap();
        let never = AtomicBool::new(false);
        let ra = a.run(&never, &mut |_, _| {}).unwrap();
        let rb = b.run(&never, &mut |_, _| {}).unwrap();
        assert_eq!(ra.history, rb.history);
        assert_eq!(ra.history.len(), 12, "the whole budget is used");
        assert_eq!(
            ra.start().values,
            vec![0.3, 2.0],
            "starts at the scenario's values"
        );
        assert!(ra.best().objective <= ra.start().objective);
        for e in &ra.history {
            assert!(e.values[0] >= 0.1 && e.values[0] <= 1.0);
            assert!(e.values[1] >= 0.5 && e.values[1] <= 4.0);
        }
    }

    #[test]
    fn an_interrupt_keeps_what_was_evaluated() {
        let t = tuner(
            "controller.gains.k1=0.1..1",
            "[montecarlo]\n\"initial.psi\" = { uniform = [-0.1, 0.1] }",
        )
        .unwrap();
        let stop = AtomicBool::new(false);
        let mut seen = 0;
        let out = t
            .run(&stop, &mut |_, _| {
                seen += 1;
                if seen == 3 {
                    stop.store(true, Ordering::Relaxed);
                }
            })
            .unwrap();
        assert!(out.interrupted);
        assert_eq!(out.history.len(), 3);
    }
}
