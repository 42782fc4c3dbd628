//! The output folders of `auvtrack run`, `mc`, `mc merge` and `tune`: the
//! one [`Manifest`] type with its [`Status`] and exit-code rule, the
//! single-run writer (`RunOutputs`: per-step CSVs, `metrics.json`,
//! `scenario.toml`, `README.md`, `manifest.json`), the campaign and tuning
//! writers, and the `README.md` that explains each folder's files, columns
//! and metrics. The Monte Carlo result files are
//! `auvtrack_sim::montecarlo`'s. The data are committed first; figures and
//! the report are added to the committed folder after ([`Sealed::add_pages`]).
//!
//! The formats are versioned: [`FORMAT_VERSION`] is written into every
//! manifest and `CHANGELOG.md` at the repository root says what each
//! version changed.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use serde::Serialize;

use auvtrack_plot::report::REPORT_FILE;
use auvtrack_sim::disk::TooLarge;
use auvtrack_sim::ending::EndDetail;
use auvtrack_sim::folder::{self, MANIFEST, OutputDir, OutputError, sha256_hex};
use auvtrack_sim::metrics::{METRIC_DOCS, Window};
use auvtrack_sim::montecarlo::{
    self, Campaign, CampaignError, CampaignId, ENVELOPE_CSV, Entrant, Envelope, MergeError,
    RATIO_TRACES_CSV, RUNS_CSV, RunRecord, SUMMARY_JSON, Summary, TRACES_DIR, trace_folder,
};
use auvtrack_sim::record::{ColumnRecorder, Columns, CsvRecorder, sample_columns};
use auvtrack_sim::scenario::MetricWindows;
use auvtrack_sim::tune::{self, TuneOutcome, Tuner, Validation};
use auvtrack_sim::{
    ControllerKind, EndReason, Metrics, MetricsRecorder, Outcome, RunError, Scenario,
};

/// Version of the output formats (columns, metrics, manifest and summary
/// fields). Version 1 is every output written before the manifest carried
/// a version; 2 records `psi_d` continuous, adds the metric
/// `max_measured_norm_over_kb` and writes `detail` as structured data; 3
/// adds the manifest's `scenario_origin` and the `sha256` of every file.
pub const FORMAT_VERSION: u32 = 4;

/// The explanation written into each output folder.
pub const README: &str = "README.md";

/// How a command's runs ended: the manifest's `status` and the exit code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Every run of every controller reached the duration.
    Finished,
    /// Some run ended early (non-finite state, pitch limit, barrier lost).
    EndedEarly,
    /// Stopped by Ctrl-C / SIGTERM.
    Interrupted,
}

impl Status {
    /// The status of runs that ended with `ends`; `interrupted` when the
    /// command was stopped (a campaign drops its interrupted runs).
    pub fn of(ends: impl IntoIterator<Item = EndReason>, interrupted: bool) -> Self {
        let mut status = if interrupted {
            Self::Interrupted
        } else {
            Self::Finished
        };
        for end in ends {
            status = match (status, end) {
                (_, EndReason::Interrupted) | (Self::Interrupted, _) => Self::Interrupted,
                (_, EndReason::Finished) => status,
                _ => Self::EndedEarly,
            };
        }
        status
    }

    /// The exit code: 0 finished, 1 ended early (everything computed is
    /// still written), 130 interrupted. (Bad input is 2, before any run.)
    pub fn exit_code(self) -> u8 {
        match self {
            Self::Finished => 0,
            Self::EndedEarly => 1,
            Self::Interrupted => 130,
        }
    }
}

/// One controller's run in a single-run manifest.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunEntry {
    /// How it ended.
    pub end: EndReason,
    /// Why and when it ended early; `null` when finished.
    pub detail: Option<EndDetail>,
    /// Time of the last recorded sample \[s\].
    pub end_time: f64,
    /// Samples recorded.
    pub samples: u64,
    /// Wall time of the loop \[s\].
    pub wall_seconds: f64,
    /// Samples per wall-clock second.
    pub steps_per_second: f64,
    /// The vehicle model of the user's own the run simulated instead of
    /// the scenario's plant (its name); absent for the scenario's plant.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plant: Option<String>,
}

impl RunEntry {
    /// The entry of `outcome`.
    pub fn of(outcome: &Outcome) -> Self {
        Self {
            end: outcome.end,
            detail: EndDetail::of(outcome),
            end_time: outcome.end_time,
            samples: outcome.samples,
            wall_seconds: outcome.wall_seconds,
            steps_per_second: outcome.samples as f64 / outcome.wall_seconds.max(1e-9),
            plant: None,
        }
    }
}

/// The campaign part of a Monte Carlo manifest.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CampaignPart {
    /// What identifies the results (scenario hash, seed, runs, shard).
    pub campaign: CampaignId,
    /// Runs of this shard planned.
    pub runs_planned: u64,
    /// Runs completed and written.
    pub runs_completed: usize,
    /// Runs that ended early, per controller.
    pub diverged: BTreeMap<String, usize>,
    /// Worker threads.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub jobs: Option<usize>,
    /// Wall time \[s\].
    pub wall_seconds: f64,
    /// Runs per wall-clock second.
    pub runs_per_second: f64,
    /// Samples per wall-clock second.
    pub steps_per_second: f64,
    /// The shard folders of `mc merge`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub merged_from: Vec<String>,
}

/// How an output folder is written (the CLI's flags).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    /// Draw the figures (`--no-plots` clears it).
    pub plots: bool,
    /// Write `report.html` (needs the figures; `--no-report` clears it).
    pub report: bool,
    /// Replace another command's or scenario's output folder.
    pub force: bool,
    /// Write outputs above the disk estimate's limit (where a workflow
    /// computes them: `auvtrack run` and `auvtrack mc`).
    pub allow_large: bool,
}

impl Options {
    /// The folder with its figures and report, or as `--no-plots` and
    /// `--no-report` leave it (no report without figures), replacing only
    /// auvtrack output of the same command and scenario unless `force`.
    pub fn saved(plots: bool, report: bool, force: bool) -> Self {
        Self {
            plots,
            report: plots && report,
            force,
            allow_large: false,
        }
    }
}

/// What drawing the figures gave (the caller draws them).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FigureReport {
    /// Files written, relative to the output folder.
    pub files: Vec<String>,
    /// Time taken, when they were written \[s\].
    pub seconds: Option<f64>,
    /// Why they were not written.
    pub error: Option<String>,
}

/// `manifest.json`: what made an output folder and how its runs ended.
/// The same type for `run`, `mc`, `mc merge` and `tune`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Manifest {
    /// Always `auvtrack`: marks the folder as an auvtrack output.
    pub tool: &'static str,
    /// [`FORMAT_VERSION`].
    pub format_version: u32,
    /// The program's version.
    pub version: &'static str,
    /// `run`, `mc`, `mc merge` or `tune`.
    pub command: &'static str,
    /// Scenario name.
    pub scenario: String,
    /// The scenario as given (file path or built-in name).
    pub scenario_source: String,
    /// What identifies the source when the folder is replaced: `file:` and
    /// the canonical path, or `builtin:` and the name ([`folder::scenario_origin`]).
    pub scenario_origin: String,
    /// SHA-256 of `scenario.toml`.
    pub scenario_sha256: String,
    /// The campaign (Monte Carlo only).
    #[serde(flatten)]
    pub campaign: Option<CampaignPart>,
    /// The tuning (`tune` only).
    #[serde(flatten)]
    pub tuning: Option<TuningPart>,
    /// How the runs ended.
    pub status: Status,
    /// Per controller (single runs only).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub runs: BTreeMap<String, RunEntry>,
    /// Every file of the folder, relative to it.
    pub files: Vec<String>,
    /// SHA-256 of every file but `manifest.json` (checked before the
    /// folder is replaced and when shards are merged).
    pub sha256: BTreeMap<String, String>,
    /// Time spent drawing the figures \[s\], `null` without figures.
    pub figures_seconds: Option<f64>,
    /// Why the figures were not written.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub figures_error: Option<String>,
    /// Why the last page (the report) was not written.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub report_error: Option<String>,
    /// What the runs did that the user should know of (single runs:
    /// [`auvtrack_sim::plausible::unbounded_inputs`]).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

impl Manifest {
    /// A manifest of `command` for `scenario` given as `source`, whose
    /// resolved text has the SHA-256 `scenario_sha256`.
    pub fn new(
        command: &'static str,
        scenario: &Scenario,
        source: &str,
        scenario_sha256: String,
    ) -> Self {
        Self {
            tool: "auvtrack",
            format_version: FORMAT_VERSION,
            version: env!("CARGO_PKG_VERSION"),
            command,
            scenario: scenario.name.clone(),
            scenario_source: source.to_string(),
            scenario_origin: folder::scenario_origin(source),
            scenario_sha256,
            campaign: None,
            tuning: None,
            status: Status::Finished,
            runs: BTreeMap::new(),
            files: Vec::new(),
            sha256: BTreeMap::new(),
            figures_seconds: None,
            figures_error: None,
            report_error: None,
            warnings: Vec::new(),
        }
    }

    /// Record the figures.
    pub fn with_figures(self, figures: &FigureReport) -> Self {
        let mut files = self.files;
        files.extend(figures.files.iter().cloned());
        Self {
            files,
            figures_seconds: figures.seconds,
            figures_error: figures.error.clone(),
            ..self
        }
    }

    /// Pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("the manifest serializes") + "\n"
    }
}

/// The tuning part of a `tune` manifest.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TuningPart {
    /// The tuning seed S (the validation used S + 1).
    pub seed: u64,
    /// Draws per candidate.
    pub runs: u64,
    /// Evaluations asked for.
    pub budget: usize,
    /// Evaluations made.
    pub evaluations: usize,
    /// Worker threads.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub jobs: Option<usize>,
    /// Wall time \[s\].
    pub wall_seconds: f64,
    /// Evaluations per wall-clock second of the search.
    pub evaluations_per_second: f64,
}

/// Writing an output folder failed (every variant is bad input or an
/// unwritable place: the CLI's exit code 2).
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The output folder may not be written (see `OutputDir::prepare`).
    #[error(transparent)]
    Folder(#[from] OutputError),
    /// The outputs would be larger than the disk estimate allows.
    #[error(transparent)]
    TooLarge(#[from] TooLarge),
    /// The campaign could not run (a draw failed, a recorder could not write).
    #[error(transparent)]
    Campaign(#[from] CampaignError),
    /// The shards do not merge.
    #[error(transparent)]
    Merge(#[from] MergeError),
    /// The request itself is refused (the sentence says why).
    #[error("{0}")]
    Refused(String),
    /// The tuned values make no valid scenario (cannot happen for values a
    /// tuning evaluated as valid).
    #[error("the best candidate is not a valid scenario: {0}")]
    Invalid(String),
    /// A run could not start or its recorders failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// A file could not be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The output folder.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// One controller's results of a single run.
#[derive(Clone, Debug)]
pub struct ControllerRun {
    /// Which controller: a built-in, or a user's under its label.
    pub controller: Entrant,
    /// How the run ended.
    pub outcome: Outcome,
    /// Its metrics.
    pub metrics: Metrics,
    /// The recorded columns (the CSV's), kept for figures (empty unless asked for).
    pub columns: Columns,
    /// The vehicle model of the user's own simulated instead of the
    /// scenario's plant (its name, for the manifest and the README);
    /// `None` for the scenario's plant.
    pub plant: Option<String>,
}

impl ControllerRun {
    /// The built-in controller that ran, `None` for a user's.
    pub fn kind(&self) -> Option<ControllerKind> {
        match self.controller {
            Entrant::Builtin(kind) => Some(kind),
            Entrant::User(_) => None,
        }
    }

    /// What the run did that the user should know of
    /// ([`auvtrack_sim::plausible::unbounded_inputs`]).
    pub fn warnings(&self, scenario: &Scenario) -> Vec<String> {
        auvtrack_sim::plausible::unbounded_inputs(scenario, self.controller.label(), &self.metrics)
    }
}

/// The per-step CSV of a run of `controller`: `<name>.csv`.
pub fn csv_name(controller: &Entrant) -> String {
    format!("{}.csv", controller.name())
}

/// The output folder of `auvtrack run` being written: `scenario.toml`
/// first, then the per-step CSVs, `metrics.json` and `README.md`
/// ([`RunOutputs::simulate`]), then
/// `manifest.json` and the commit, figures and the report added after ([`RunOutputs::finish`]).
#[derive(Debug)]
pub(crate) struct RunOutputs<'a> {
    out: OutputDir,
    scenario: &'a Scenario,
    source: &'a str,
    resolved: String,
    files: Vec<String>,
}

impl<'a> RunOutputs<'a> {
    /// Start writing the outputs of `scenario` (given as `source`) into
    /// `out`: writes `scenario.toml`, the resolved scenario.
    pub(crate) fn start(
        out: OutputDir,
        scenario: &'a Scenario,
        source: &'a str,
    ) -> Result<Self, WriteError> {
        let resolved = scenario.to_toml();
        let this = Self {
            out,
            scenario,
            source,
            resolved,
            files: vec!["scenario.toml".into()],
        };
        this.write("scenario.toml", &this.resolved)?;
        Ok(this)
    }

    fn io(&self) -> impl Fn(std::io::Error) -> WriteError + '_ {
        |source| WriteError::Io {
            path: self.out.target().to_path_buf(),
            source,
        }
    }

    fn write(&self, name: &str, text: &str) -> Result<(), WriteError> {
        self.out.write(name, text).map_err(self.io())
    }

    /// The scenario whose outputs these are.
    pub(crate) fn scenario(&self) -> &'a Scenario {
        self.scenario
    }

    /// Simulate `kinds` (in parallel, one thread each) writing
    /// `<kind>.csv`, then `metrics.json` and `README.md`; keep the
    /// decimated samples when `keep_traces` (for figures).
    pub(crate) fn simulate(
        &mut self,
        kinds: &[ControllerKind],
        keep_traces: bool,
        interrupt: &AtomicBool,
    ) -> Result<Vec<ControllerRun>, WriteError> {
        let scenario = self.scenario;
        let out = &self.out;
        let results: Vec<Result<ControllerRun, WriteError>> = std::thread::scope(|scope| {
            let handles: Vec<_> = kinds
                .iter()
                .map(|&kind| {
                    scope.spawn(move || simulate_one(scenario, kind, out, keep_traces, interrupt))
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("a simulation thread panicked"))
                .collect()
        });
        let runs = results.into_iter().collect::<Result<Vec<_>, _>>()?;
        self.write_tables(&runs)?;
        Ok(runs)
    }

    /// Write `<controller>.csv` of each of `runs`, finished elsewhere with
    /// their columns recorded as the CSV records them (a run of
    /// `auvtrack.run`), then `metrics.json` and `README.md`: the files
    /// [`Self::simulate`] writes for the same runs.
    pub(crate) fn record(&mut self, runs: &[ControllerRun]) -> Result<(), WriteError> {
        for r in runs {
            let path = self.out.file(&csv_name(&r.controller));
            std::fs::File::create(&path)
                .and_then(|file| r.columns.write_csv(file))
                .map_err(self.io())?;
        }
        self.write_tables(runs)
    }

    /// `metrics.json` and `README.md` of `runs`, whose CSVs are written.
    fn write_tables(&mut self, runs: &[ControllerRun]) -> Result<(), WriteError> {
        let mut metrics = serde_json::Map::new();
        for r in runs {
            metrics.insert(
                r.controller.name().into(),
                serde_json::to_value(r.metrics).expect("metrics serialize"),
            );
        }
        self.write(
            "metrics.json",
            &(serde_json::to_string_pretty(&metrics).expect("json") + "\n"),
        )?;
        let lineup: Vec<Entrant> = runs.iter().map(|r| r.controller.clone()).collect();
        let mut readme = run_readme(self.scenario, &lineup);
        for r in runs {
            if let Some(plant) = &r.plant {
                readme.push_str(&plant_note(r.controller.name(), plant));
            }
        }
        self.write(README, &readme)?;
        self.files.push("metrics.json".into());
        self.files.push(README.into());
        self.files
            .extend(runs.iter().map(|r| csv_name(&r.controller)));
        Ok(())
    }

    /// Write `manifest.json` and move the folder into place (figures and
    /// the report are added to it then: [`Sealed::add_pages`]); returns the
    /// folder and the status (whose [`Status::exit_code`] the command returns).
    pub(crate) fn finish(self, runs: &[ControllerRun]) -> Result<Sealed, WriteError> {
        let mut manifest = Manifest::new(
            "run",
            self.scenario,
            self.source,
            sha256_hex(&self.resolved),
        );
        manifest.status = Status::of(runs.iter().map(|r| r.outcome.end), false);
        manifest.runs = runs
            .iter()
            .map(|r| {
                let entry = RunEntry {
                    plant: r.plant.clone(),
                    ..RunEntry::of(&r.outcome)
                };
                (r.controller.name().to_string(), entry)
            })
            .collect();
        manifest.warnings = runs
            .iter()
            .flat_map(|r| r.warnings(self.scenario))
            .collect();
        manifest.files = self.files.clone();
        seal(self.out, manifest)
    }
}

/// How a campaign's results were made, for its manifest.
#[derive(Clone, Debug, PartialEq)]
pub struct CampaignRun {
    /// Runs of this shard planned.
    pub runs_planned: u64,
    /// Worker threads (none for a merge).
    pub jobs: Option<usize>,
    /// Wall time \[s\].
    pub wall_seconds: f64,
    /// Runs per wall-clock second.
    pub runs_per_second: f64,
    /// Samples per wall-clock second.
    pub steps_per_second: f64,
    /// The shard folders of `mc merge`.
    pub merged_from: Vec<String>,
}

/// The output folder of `auvtrack mc` or `auvtrack mc merge` being
/// written: `scenario.toml` first ([`CampaignOutputs::start`]), the kept
/// traces, then the result files and `README.md`
/// ([`CampaignOutputs::results`]), then
/// `manifest.json` and the commit, figures and the report added after ([`CampaignOutputs::finish`]).
#[derive(Debug)]
pub(crate) struct CampaignOutputs {
    out: OutputDir,
    command: &'static str,
    source: String,
    files: Vec<String>,
}

impl CampaignOutputs {
    /// Start writing the outputs of `command` (`mc`, `mc merge`) into
    /// `out`: writes `scenario.toml`, the resolved scenario text.
    pub(crate) fn start(
        out: OutputDir,
        command: &'static str,
        source: &str,
        scenario_toml: &str,
    ) -> Result<Self, WriteError> {
        let this = Self {
            out,
            command,
            source: source.to_string(),
            files: vec!["scenario.toml".into()],
        };
        this.out
            .write("scenario.toml", scenario_toml)
            .map_err(this.io())?;
        Ok(this)
    }

    fn io(&self) -> impl Fn(std::io::Error) -> WriteError + '_ {
        |source| WriteError::Io {
            path: self.out.target().to_path_buf(),
            source,
        }
    }

    /// Path of `name` in the staging folder (`traces/`, `figures/`).
    pub(crate) fn file(&self, name: &str) -> PathBuf {
        self.out.file(name)
    }

    /// Copy kept trace folders `(run, folder)` of shard outputs into
    /// `traces/run-<i>/` (for `mc merge`).
    pub(crate) fn copy_traces(&self, traces: &[(u64, PathBuf)]) -> Result<(), WriteError> {
        for (run, folder) in traces {
            let dest = self.file(TRACES_DIR).join(trace_folder(*run));
            std::fs::create_dir_all(&dest).map_err(self.io())?;
            for file in list_files(folder).map_err(self.io())? {
                if let Some(name) = file.file_name() {
                    std::fs::copy(&file, dest.join(name)).map_err(self.io())?;
                }
            }
        }
        Ok(())
    }

    /// Write `runs.csv`, `ratio_traces.csv`, `envelope.csv`,
    /// `summary.json` and `README.md` of `records`; returns the summary
    /// and the envelope for figures and printing.
    pub(crate) fn results(
        &mut self,
        campaign: &Campaign,
        id: &CampaignId,
        records: &[RunRecord],
    ) -> Result<(Summary, Envelope), WriteError> {
        let (summary, envelope) =
            montecarlo::write_results(&self.file(""), campaign, id, records).map_err(self.io())?;
        self.out
            .write(
                README,
                &campaign_readme(campaign.base(), &campaign.keys(), campaign.lineup()),
            )
            .map_err(self.io())?;
        self.files.extend(
            [
                README,
                RUNS_CSV,
                RATIO_TRACES_CSV,
                ENVELOPE_CSV,
                SUMMARY_JSON,
            ]
            .map(String::from),
        );
        Ok((summary, envelope))
    }

    /// Write `manifest.json` and move the folder into place; returns the
    /// folder and the status (whose [`Status::exit_code`] the command
    /// returns). `interrupted`: the campaign was stopped.
    pub(crate) fn finish(
        self,
        campaign: &Campaign,
        id: &CampaignId,
        records: &[RunRecord],
        summary: &Summary,
        run: CampaignRun,
        interrupted: bool,
    ) -> Result<Sealed, WriteError> {
        let staging = self.file("");
        let kept = self.file(TRACES_DIR);
        let traces: Vec<String> = if kept.is_dir() {
            list_files(&kept)
                .map_err(self.io())?
                .iter()
                .map(|p| p.strip_prefix(&staging).unwrap_or(p).display().to_string())
                .collect()
        } else {
            Vec::new()
        };
        let mut manifest = Manifest::new(
            self.command,
            campaign.base(),
            &self.source,
            id.scenario_sha256.clone(),
        );
        manifest.campaign = Some(CampaignPart {
            campaign: id.clone(),
            runs_planned: run.runs_planned,
            runs_completed: records.len(),
            diverged: summary
                .controllers
                .0
                .iter()
                .map(|(name, c)| (name.clone(), c.diverged))
                .collect(),
            jobs: run.jobs,
            wall_seconds: run.wall_seconds,
            runs_per_second: run.runs_per_second,
            steps_per_second: run.steps_per_second,
            merged_from: run.merged_from,
        });
        manifest.status = Status::of(
            records.iter().flat_map(|r| &r.controllers).map(|c| c.end),
            interrupted,
        );
        manifest.files = self.files.clone();
        manifest.files.extend(traces);
        seal(self.out, manifest)
    }
}

/// The output folder of `auvtrack tune` being written: `scenario.toml`
/// (the base scenario), `best.toml`, `history.csv`, `summary.json` and
/// `README.md` ([`TuningOutputs::write`]), then
/// `manifest.json` and the commit, figures and the report added after ([`TuningOutputs::finish`]).
#[derive(Debug)]
pub(crate) struct TuningOutputs {
    out: OutputDir,
    source: String,
    files: Vec<String>,
    sha256: String,
}

impl TuningOutputs {
    /// Write the results of `outcome` (and its `validation`, if it was
    /// made) of `tuner`, whose scenario was given as `source`, into `out`.
    pub(crate) fn write(
        out: OutputDir,
        source: &str,
        tuner: &Tuner,
        outcome: &TuneOutcome,
        validation: Option<&Validation>,
    ) -> Result<Self, WriteError> {
        let io = |source| WriteError::Io {
            path: out.target().to_path_buf(),
            source,
        };
        let base = tuner.base().to_toml();
        let best = tuner
            .tuned_scenario(tune::written_values(outcome, validation))
            .map_err(|problems| {
                let rules: Vec<String> = problems.iter().map(|p| p.to_string()).collect();
                WriteError::Invalid(rules.join("; "))
            })?;
        out.write("scenario.toml", &base).map_err(io)?;
        out.write(tune::BEST_TOML, &best.to_toml()).map_err(io)?;
        out.write(
            tune::HISTORY_CSV,
            &tune::history_csv(&tuner.settings().keys, &outcome.history),
        )
        .map_err(io)?;
        out.write(
            tune::SUMMARY_JSON,
            &tune::summary_json(tuner, outcome, validation),
        )
        .map_err(io)?;
        out.write(README, &tuning_readme(tuner)).map_err(io)?;
        let files = [
            "scenario.toml",
            tune::BEST_TOML,
            tune::HISTORY_CSV,
            tune::SUMMARY_JSON,
            README,
        ]
        .map(String::from)
        .to_vec();
        Ok(Self {
            out,
            source: source.to_string(),
            files,
            sha256: sha256_hex(&base),
        })
    }

    /// Write `manifest.json` and move the folder into place; returns the
    /// folder and the status (finished, or interrupted).
    pub(crate) fn finish(
        self,
        tuner: &Tuner,
        part: TuningPart,
        interrupted: bool,
    ) -> Result<Sealed, WriteError> {
        let mut manifest = Manifest::new("tune", tuner.base(), &self.source, self.sha256);
        manifest.tuning = Some(part);
        manifest.status = Status::of([], interrupted);
        manifest.files = self.files;
        seal(self.out, manifest)
    }
}

/// `README.md` of a tuning folder: the files and the columns of `history.csv`.
pub fn tuning_readme(tuner: &Tuner) -> String {
    let s = tuner.settings();
    let mut text = format!(
        "# auvtrack tune: {}\n\nThe {} tuned on runs 0 … {} of seed {} (objective `{}`). \
         See `summary.json` for the rule of the objective, the optimiser's settings and the \
         validation on seed {}.\n\n",
        tuner.base().name,
        s.controller.label(),
        tuner.runs() - 1,
        s.seed,
        s.objective.name(),
        s.seed.wrapping_add(1)
    );
    text.push_str(
        "| file | content |\n|---|---|\n\
         | `scenario.toml` | the scenario tuned, as resolved |\n\
         | `best.toml` | that scenario with the best values, named `<name>-tuned` (re-runnable) |\n\
         | `history.csv` | every evaluation, in order (below) |\n\
         | `summary.json` | settings, start and best values, validation |\n\
         | `figures/tune_convergence.{png,svg}` | best objective so far and each key's best-so-far value |\n\
         | `manifest.json` | version, scenario SHA-256, status, evaluations, wall time |\n\n",
    );
    text.push_str("Columns of `history.csv`:\n\n| column | unit | meaning |\n|---|---|---|\n");
    text.push_str("| `evaluation` | - | 1, 2, …; 1 is the starting values |\n");
    for k in &s.keys {
        text.push_str(&format!(
            "| `{}` | unit of the key | the candidate's value, in [{}, {}]{} |\n",
            k.key,
            k.lo,
            k.hi,
            if k.log {
                " (searched on a log scale)"
            } else {
                ""
            }
        ));
    }
    for (name, unit, meaning) in tune::HISTORY_DOCS {
        text.push_str(&format!("| `{name}` | {unit} | {meaning} |\n"));
    }
    text
}

/// A committed output folder.
#[derive(Clone, Debug, PartialEq)]
pub struct Sealed {
    /// Where it is (`DIR.interrupted` for an interrupted re-run, which
    /// keeps the earlier complete results in `DIR`).
    pub target: PathBuf,
    /// How its runs ended (the exit code: [`Status::exit_code`]).
    pub status: Status,
    /// Why its report was not written, if it was asked for and failed.
    pub page_error: Option<String>,
    /// What drawing its figures gave (nothing before [`Sealed::add_pages`]).
    pub figures: FigureReport,
    /// What the user should be told about the folder (where interrupted
    /// results went, leftovers of stopped processes), if anything.
    pub note: Option<String>,
    /// Its manifest as written.
    pub manifest: Manifest,
}

/// Add `manifest.json` to the file list, record the SHA-256 of every file,
/// write the manifest and swap the folder into place: the data of every
/// output folder are committed so, before any figure is drawn
/// ([`Sealed::add_pages`]).
pub(crate) fn seal(out: OutputDir, mut manifest: Manifest) -> Result<Sealed, WriteError> {
    let path = out.target().to_path_buf();
    let io = |source| WriteError::Io {
        path: path.clone(),
        source,
    };
    manifest.files.push(MANIFEST.into());
    manifest.sha256 = folder::hash_files(&out.file(""), &manifest.files).map_err(io)?;
    out.write(MANIFEST, &manifest.to_json()).map_err(io)?;
    let notes = out.notes().join("; ");
    let committed = out
        .commit(manifest.status == Status::Interrupted)
        .map_err(io)?;
    let note = [committed.note, (!notes.is_empty()).then_some(notes)]
        .into_iter()
        .flatten()
        .reduce(|a, b| format!("{a}; {b}"));
    Ok(Sealed {
        target: committed.path,
        status: manifest.status,
        page_error: None,
        figures: FigureReport::default(),
        note,
        manifest,
    })
}

impl Sealed {
    /// Add the figures and, when `report`, `report.html` to the committed
    /// folder: `draw` draws the figures into the folder it is given (under
    /// `figures/`) and says what it wrote; the report is written from the
    /// committed folder. Both go to a staging folder beside it first; then the
    /// manifest listing them (with their SHA-256) replaces the folder's,
    /// and they are moved in. A failure or a stop while drawing leaves the
    /// committed data as they are; [`Self::failure`] says what failed.
    pub fn add_pages(
        &mut self,
        draw: impl FnOnce(&Path) -> FigureReport,
        report: bool,
    ) -> Result<(), WriteError> {
        let path = self.target.clone();
        let io = |source| WriteError::Io {
            path: path.clone(),
            source,
        };
        let pages = OutputDir::beside(&self.target).map_err(io)?;
        let figures = draw(&pages.file(""));
        let mut manifest = self.manifest.clone();
        manifest.files.retain(|f| f != MANIFEST);
        let mut manifest = manifest.with_figures(&figures);
        let mut added: Vec<String> = figures.files.clone();
        let mut entries: Vec<&str> = Vec::new();
        if !figures.files.is_empty() {
            entries.push("figures");
        }
        if report {
            let page = REPORT_FILE;
            match crate::report::into_folder(&self.target, &pages.file("")) {
                Ok(()) => {
                    manifest.files.push(page.into());
                    added.push(page.into());
                    entries.push(page);
                }
                Err(error) => {
                    let _ = std::fs::remove_file(pages.file(page));
                    manifest.report_error = Some(error.clone());
                    self.page_error = Some(error);
                }
            }
        }
        manifest.files.push(MANIFEST.into());
        manifest
            .sha256
            .extend(folder::hash_files(&pages.file(""), &added).map_err(io)?);
        pages.write(MANIFEST, &manifest.to_json()).map_err(io)?;
        pages.add_to_target(&entries).map_err(io)?;
        self.manifest = manifest;
        self.figures = figures;
        Ok(())
    }

    /// What to tell once the data are committed, if the figures or the
    /// report failed: the figures' failure first (the command then fails
    /// with exit code 2; every other output is written).
    pub fn failure(&self) -> Option<String> {
        self.figures
            .error
            .as_ref()
            .map(|e| {
                format!(
                    "writing the figures failed: {e}; every other output was written to {}",
                    self.target.display()
                )
            })
            .or_else(|| self.page_error.clone())
    }
}

/// Every file below `dir`, sorted.
fn list_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d)? {
            let path = entry?.path();
            if path.is_dir() {
                stack.push(path);
            } else {
                files.push(path);
            }
        }
    }
    files.sort();
    Ok(files)
}

fn simulate_one(
    scenario: &Scenario,
    kind: ControllerKind,
    out: &OutputDir,
    keep_trace: bool,
    interrupt: &AtomicBool,
) -> Result<ControllerRun, WriteError> {
    let io = |source| WriteError::Io {
        path: out.target().to_path_buf(),
        source,
    };
    let controller = Entrant::Builtin(kind);
    let mut csv =
        CsvRecorder::for_scenario(&out.file(&csv_name(&controller)), scenario).map_err(io)?;
    let mut metrics = MetricsRecorder::for_run(scenario, kind);
    let mut trace = ColumnRecorder::for_figures(scenario);
    let outcome = if keep_trace {
        auvtrack_sim::run(
            scenario,
            kind,
            &mut [&mut csv, &mut metrics, &mut trace],
            interrupt,
        )
    } else {
        auvtrack_sim::run(scenario, kind, &mut [&mut csv, &mut metrics], interrupt)
    }?;
    Ok(ControllerRun {
        controller,
        outcome: outcome.outcome,
        metrics: metrics.metrics(),
        columns: trace.columns,
        plant: None,
    })
}

fn window_text(window: Window, w: &MetricWindows) -> String {
    match window {
        Window::WholeRun => "whole run".into(),
        Window::Steady => format!("t ≥ steady_after = {} s", w.steady_after),
        Window::Observer => format!("t ≥ observer_after = {} s", w.observer_after),
    }
}

/// A table cell: `|` escaped so it does not end the cell.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// The Markdown table of every metric with unit and window.
fn metrics_table(windows: &MetricWindows) -> String {
    let mut out = String::from("| metric | unit | window | meaning |\n|---|---|---|---|\n");
    for d in METRIC_DOCS {
        out.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            d.name,
            d.unit,
            window_text(d.window, windows),
            cell(d.meaning)
        ));
    }
    out
}

/// The section listing every per-step CSV column of `scenario`'s runs.
fn columns_section(scenario: &Scenario) -> String {
    let mut out = String::from(
        "## CSV columns\n\nNumbers are written in the shortest form that reads back to the same `f64`. \
         Frames: earth = North–East–Down (x north, y east, z down); body = x forward, y starboard, z down.\n\n\
         | column | unit | frame | source | meaning |\n|---|---|---|---|---|\n",
    );
    for c in sample_columns(!scenario.actuators.is_ideal()) {
        out.push_str(&format!(
            "| `{}` | {} | {} | {} | {} |\n",
            c.name,
            c.unit,
            c.axes.name(),
            c.origin.name(),
            cell(c.meaning)
        ));
    }
    out.push_str(&format!("\n{TRUE_VS_MEASURED}\n\n"));
    out
}

const DETAIL_TEXT: &str = "`detail` is `null` for a run that reached its duration; for one that ended early it is \
an object: `reason` (`non_finite`, `pitch_limit`, `barrier_lost` or `interrupted`), `time` [s] of the sample that \
ended it, `message` (a sentence), and `state`, the true state then as named numbers (`x`, `y`, `z` [m, earth NED], \
`theta`, `psi` [rad], `u`, `v`, `w` [m/s, body], `q`, `r` [rad/s, body]; `null` where not finite).";

const TRUE_VS_MEASURED: &str = "**True and measured.** Columns marked *true* are the simulated plant; *measured* \
ones are computed by the controller from what its sensors gave (identical to the truth unless the scenario's \
`[sensors]` add noise, bias or delay). So `xe, ye, ze` are the body-frame errors of the *true* state (computed by the loop for every \
controller), while the controller's intermediates (`Du_hat`, `ud`, `theta_star` …) come from what it measured. Metrics use the true error, except `max_measured_norm_over_kb`. \
The ADRC's barrier test, which ends a run with `barrier_lost`, uses the measured error.";

/// The `README.md` of a single-run folder of `scenario` with `lineup`.
pub fn run_readme(scenario: &Scenario, lineup: &[Entrant]) -> String {
    let sim = &scenario.simulation;
    let csvs: Vec<String> = lineup
        .iter()
        .map(|c| format!("`{}`", csv_name(c)))
        .collect();
    let mut out = format!(
        "# auvtrack run of scenario `{}`\n\n{}\n\n\
         Output format version {FORMAT_VERSION} (see CHANGELOG.md of auvtrack for what each version changed).\n\n\
         | file | content |\n|---|---|\n\
         | `scenario.toml` | the resolved scenario: every key, re-runnable with `auvtrack run scenario.toml` |\n\
         | {} | one row every {} samples (h = {} s) and the last sample; columns below |\n\
         | `metrics.json` | per controller, every metric below (`null`: no sample in its window) |\n\
         | `manifest.json` | version, scenario hash, `status`, per controller `end`, `detail`, `end_time`, `samples`; the file list |\n\
         | `figures/` | the figures (absent with `--no-plots`) |\n\
         | `report.html` | the interactive report, one file that opens offline in a browser (absent with `--no-report` or `--no-plots`) |\n\n",
        scenario.name,
        scenario.description,
        csvs.join(", "),
        sim.decimation.max(1),
        sim.step,
    );
    out.push_str(&columns_section(scenario));
    out.push_str("## Metrics (`metrics.json`)\n\n");
    out.push_str(&metrics_table(&scenario.metrics));
    out.push_str(
        "\n`max_abs_x` is the largest |x − xd| over the whole run, the initial transient included \
         (it is usually the initial offset); `max_abs_x_ss` is the same after the transient.\n\n",
    );
    out.push_str(&format!("## Manifest\n\n{DETAIL_TEXT}\n"));
    out
}

/// The README's word that the run of `controller` simulated the vehicle
/// model `plant` of the user's own.
fn plant_note(controller: &str, plant: &str) -> String {
    format!(
        "\n## Vehicle\n\nThe run of `{controller}` simulated a vehicle model of the user's own, \
         `{plant}`, not the scenario's plant: `scenario.toml`'s `[model]` true plant, \
         `[disturbance]` and `[current]` did not act on it (its manifest entry names it as `plant`).\n"
    )
}

/// The `README.md` of a Monte Carlo results folder of `scenario`, whose
/// drawn parameters are `keys` (draw order) and controllers `lineup`.
pub fn campaign_readme(scenario: &Scenario, keys: &[String], lineup: &[Entrant]) -> String {
    let listed: Vec<String> = keys.iter().map(|k| format!("`{k}`")).collect();
    let paired = match lineup {
        [a, b, ..] => format!(
            "paired {}-vs-{} win rates",
            a.name().to_uppercase(),
            b.name().to_uppercase()
        ),
        _ => "no paired comparison (one controller)".to_string(),
    };
    let mut out = format!(
        "# auvtrack Monte Carlo campaign of scenario `{}`\n\n\
         Output format version {FORMAT_VERSION} (see CHANGELOG.md of auvtrack for what each version changed).\n\n\
         | file | content |\n|---|---|\n\
         | `scenario.toml` | the resolved scenario with its `[montecarlo]` table |\n\
         | `runs.csv` | one row per run and controller: `run`, `controller`, the drawn values ({}), every metric below, `end`, `end_time` [s], `detail` |\n\
         | `ratio_traces.csv` | per run and controller: \\|e\\|/kb at t = 0, 1, 2 … s (columns named by t) of the *true* error (that of xe, ye, ze, also with sensor imperfections); empty after the run ended |\n\
         | `envelope.csv` | per time t [s]: per controller the runs still going (`_n`) and p5, median, p95 of the \\|e\\|/kb of `ratio_traces.csv` (true error) |\n\
         | `summary.json` | per controller: `runs`, `finished`, `diverged`, `ends`, `barrier_violation_rate`, statistics of each metric over the finished runs; {} |\n\
         | `traces/run-<i>/` | with `--keep-traces`: the drawn scenario and the CSVs of run i, as `auvtrack run` writes them (every `simulation.decimation`-th sample; columns below) |\n\
         | `manifest.json` | version, campaign (scenario hash, seed, runs, shard), `status`, timings, the file list |\n\
         | `figures/` | the figures (absent with `--no-plots`) |\n\
         | `report.html` | the interactive report, one file that opens offline in a browser (absent with `--no-report` or `--no-plots`) |\n\n",
        scenario.name,
        listed.join(", "),
        paired,
    );
    out.push_str("## Metrics (`runs.csv` columns)\n\n");
    out.push_str(&metrics_table(&scenario.metrics));
    out.push_str(&format!(
        "\n## `detail` in runs.csv\n\nEmpty for a finished run; otherwise one-line JSON. {DETAIL_TEXT}\n\n"
    ));
    out.push_str("Kept traces (`traces/run-<i>/*.csv`) have these columns:\n\n");
    out.push_str(&columns_section(scenario));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use EndReason::{BarrierLost, Finished, Interrupted, PitchLimit};

    #[test]
    fn one_exit_code_rule() {
        assert_eq!(Status::of([Finished, Finished], false).exit_code(), 0);
        assert_eq!(Status::of([Finished, PitchLimit], false).exit_code(), 1);
        assert_eq!(
            Status::of([BarrierLost, Interrupted], false).exit_code(),
            130
        );
        assert_eq!(
            Status::of([Interrupted, BarrierLost], false).exit_code(),
            130
        );
        assert_eq!(Status::of([], true).exit_code(), 130);
        assert_eq!(Status::of([], false), Status::Finished);
    }

    #[test]
    fn readme_lists_every_column_and_metric() {
        let mut s = Scenario::default();
        let both = ControllerKind::BOTH.map(Entrant::Builtin);
        let text = run_readme(&s, &both);
        for c in sample_columns(false) {
            assert!(text.contains(&format!("| `{}` |", c.name)), "{}", c.name);
        }
        assert!(!text.contains("tau_u_cmd"));
        for d in METRIC_DOCS {
            assert!(text.contains(&format!("| `{}` |", d.name)), "{}", d.name);
        }
        assert!(text.contains("t ≥ steady_after = 20 s"));
        s.actuators.tau_u.limit = Some(100.0);
        assert!(run_readme(&s, &both).contains("| `tau_u_cmd` |"));
    }

    #[test]
    fn manifest_carries_the_format_version_and_one_shape() {
        let s = Scenario::default();
        let m = Manifest::new("run", &s, "paper", sha256_hex("text"));
        let v: serde_json::Value = serde_json::from_str(&m.to_json()).unwrap();
        assert_eq!(v["format_version"], FORMAT_VERSION);
        assert_eq!(v["tool"], "auvtrack");
        assert_eq!(v["status"], "finished");
        assert!(v.get("runs").is_none() && v.get("campaign").is_none());
    }
}
