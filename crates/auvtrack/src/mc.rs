//! `auvtrack mc SCENARIO --runs N --seed S`: a Monte Carlo robustness
//! campaign over the scenario's `[montecarlo]` table (issue 5), and
//! `auvtrack mc merge --out DIR SHARD_DIR...`, which combines shard outputs
//! into the result of the unsharded run. The engine, statistics and file
//! formats are `auvtrack_sim::montecarlo`'s; this module parses the
//! command line, shows progress, draws the figures and writes the manifest.
//!
//! Exit codes as `run`: 0 every run of both controllers finished; 1 some
//! run ended early (diverged, pitch limit, barrier lost; everything is
//! still written); 2 bad input; 130 interrupted (the finished runs are
//! written and the manifest says `interrupted`).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use auvtrack_sim::montecarlo::{
    self, Campaign, CampaignId, ENVELOPE_CSV, Plan, RATIO_TRACES_CSV, RUNS_CSV, RunRecord,
    SUMMARY_JSON, Shard, Summary, TRACES_DIR,
};
use auvtrack_sim::record::{MANIFEST, OutputDir, sha256_hex};
use auvtrack_sim::{ControllerKind, EndReason, Metrics, Scenario};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;

use crate::figures::Figures;
use crate::table::{ROWS, significant};
use crate::{Failure, OutputFlags};

/// Arguments of `auvtrack mc`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct McArgs {
    #[command(subcommand)]
    action: Option<McAction>,
    /// Scenario file path or built-in name with a `[montecarlo]` table (e.g. `paper-mc`).
    #[arg(required = true)]
    scenario: Option<String>,
    /// Runs N of the whole campaign (run indices 0 … N − 1).
    #[arg(long, required = true, value_parser = clap::value_parser!(u64).range(1..))]
    runs: Option<u64>,
    /// Campaign seed S: run i draws from the ChaCha8 stream (S, i).
    #[arg(long, required = true)]
    seed: Option<u64>,
    /// Worker threads [default: one per core].
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    jobs: Option<usize>,
    /// Run only share K of M of the run indices (run i belongs to (i mod M) + 1); combine with `mc merge`.
    #[arg(long, value_name = "K/M")]
    shard: Option<Shard>,
    /// Output folder [default: runs/NAME-mc, with a shard runs/NAME-mc-shard-K-of-M].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write the per-step CSV traces of the runs with index below K.
    #[arg(long, value_name = "K", default_value_t = 0)]
    keep_traces: u64,
    #[command(flatten)]
    flags: OutputFlags,
}

#[derive(Subcommand)]
enum McAction {
    /// Combine the outputs of the shards of one campaign into the result of the unsharded run.
    Merge {
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// The shards' output folders (every run index exactly once).
        #[arg(required = true, value_name = "SHARD_DIR")]
        shards: Vec<PathBuf>,
        #[command(flatten)]
        flags: OutputFlags,
    },
}

/// Default output folder: `runs/<scenario name>` + this.
const DEFAULT_SUFFIX: &str = "-mc";

/// The metrics drawn in `mc_metrics` and printed, with a dashed guide value.
const KEY_METRICS: [(&str, Option<(&str, f64)>); 6] = [
    ("rmse_norm", None),
    ("max_norm_over_kb", Some(("bound |e| = kb", 1.0))),
    ("iabs_tau_q", None),
    ("iabs_tau_r", None),
    ("max_abs_tau_q", None),
    ("max_abs_tau_r", None),
];

/// Run `auvtrack mc`.
pub fn dispatch(args: McArgs, interrupt: &AtomicBool) -> Result<u8, Failure> {
    if let Some(McAction::Merge { out, shards, flags }) = args.action {
        return merge(&out, &shards, flags);
    }
    let (Some(source), Some(runs), Some(seed)) = (args.scenario, args.runs, args.seed) else {
        return Err(Failure::input("mc needs SCENARIO, --runs and --seed"));
    };
    let scenario = Scenario::load(&source).map_err(Failure::input)?;
    if scenario.montecarlo.is_empty() {
        return Err(Failure::input(format!(
            "scenario `{}` has no [montecarlo] table: nothing to vary (see `auvtrack scenario show paper-mc`)",
            scenario.name
        )));
    }
    let campaign = Campaign::new(&scenario).map_err(|problems| {
        Failure::input(auvtrack_sim::ScenarioError::Invalid {
            origin: source.clone(),
            problems,
        })
    })?;
    let shard = args.shard.unwrap_or(Shard::WHOLE);
    let out_path = args.out.unwrap_or_else(|| {
        let mut name = format!("{}{DEFAULT_SUFFIX}", scenario.name);
        if shard != Shard::WHOLE {
            name.push_str(&format!("-shard-{}-of-{}", shard.index(), shard.count()));
        }
        PathBuf::from("runs").join(name)
    });
    let kept = shard
        .runs(runs)
        .iter()
        .filter(|&&i| i < args.keep_traces)
        .count() as u64;
    auvtrack_sim::disk::OutputEstimate::of(&scenario, 2 * kept)
        .with_campaign_tables(
            &scenario,
            shard.runs(runs).len() as u64,
            campaign.keys().len(),
        )
        .check(args.flags.force)
        .map_err(Failure::input)?;
    let out = OutputDir::prepare_for(&out_path, &scenario.name, args.flags.force)
        .map_err(Failure::input)?;
    let resolved = scenario.to_toml();
    out.write("scenario.toml", &resolved)
        .map_err(io(&out_path))?;
    let plan = Plan {
        seed,
        runs,
        shard,
        jobs: args.jobs.unwrap_or(0),
        keep_traces: args.keep_traces,
    };
    let threads = args.jobs.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    let planned = shard.runs(runs).len() as u64;
    let bar = progress_bar(planned, args.flags.quiet);
    let started = Instant::now();
    let trace_root = out.file(TRACES_DIR);
    let outcome = montecarlo::execute(
        &campaign,
        &plan,
        (args.keep_traces > 0).then_some(trace_root.as_path()),
        interrupt,
        &|| bar.inc(1),
    );
    bar.finish_and_clear();
    let outcome = outcome.map_err(|e| {
        // Nothing of a campaign that could not run is left behind.
        let _ = std::fs::remove_dir_all(out.file(""));
        Failure::input(e)
    })?;
    let wall = started.elapsed().as_secs_f64();
    let id = CampaignId {
        scenario_sha256: sha256_hex(&resolved),
        seed,
        runs,
        shard,
    };
    let status = if outcome.interrupted {
        Status::Interrupted
    } else {
        Status::of(&outcome.records)
    };
    let run = RunInfo {
        command: "mc",
        source: &source,
        runs_planned: outcome.planned,
        jobs: Some(threads),
        wall_seconds: wall,
        runs_per_second: outcome.records.len() as f64 / wall.max(1e-9),
        steps_per_second: outcome.samples as f64 / wall.max(1e-9),
        merged_from: Vec::new(),
    };
    finish(
        out,
        &campaign,
        &id,
        &outcome.records,
        status,
        &run,
        args.flags,
    )
}

/// How the campaign ended, for the manifest and the exit code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
enum Status {
    /// Every run of both controllers reached the duration.
    Finished,
    /// Some run ended early.
    EndedEarly,
    /// Stopped by Ctrl-C / SIGTERM.
    Interrupted,
}

impl Status {
    fn of(records: &[RunRecord]) -> Self {
        let early = records
            .iter()
            .flat_map(|r| &r.controllers)
            .any(|c| c.end != EndReason::Finished);
        if early {
            Self::EndedEarly
        } else {
            Self::Finished
        }
    }

    fn exit_code(self) -> u8 {
        match self {
            Self::Finished => 0,
            Self::EndedEarly => 1,
            Self::Interrupted => 130,
        }
    }
}

/// What the manifest says about how the results were made.
struct RunInfo<'a> {
    command: &'static str,
    source: &'a str,
    runs_planned: u64,
    jobs: Option<usize>,
    wall_seconds: f64,
    runs_per_second: f64,
    steps_per_second: f64,
    merged_from: Vec<String>,
}

#[derive(Serialize)]
struct Manifest<'a> {
    tool: &'static str,
    version: &'static str,
    command: &'static str,
    scenario: &'a str,
    scenario_source: &'a str,
    scenario_sha256: &'a str,
    campaign: &'a CampaignId,
    status: Status,
    runs_planned: u64,
    runs_completed: usize,
    diverged: serde_json::Map<String, serde_json::Value>,
    #[serde(skip_serializing_if = "Option::is_none")]
    jobs: Option<usize>,
    wall_seconds: f64,
    runs_per_second: f64,
    steps_per_second: f64,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    merged_from: Vec<String>,
    files: Vec<String>,
    figures_seconds: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    figures_error: Option<&'a str>,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> Failure + '_ {
    move |e| Failure {
        code: 2,
        message: format!("{}: {e}", path.display()),
    }
}

/// A progress bar with rate and ETA on a terminal; nothing otherwise.
fn progress_bar(len: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(
        "{elapsed_precise} [{wide_bar}] {pos}/{len} runs  {rate}  ETA {eta}",
    ) {
        let rate = |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
            let _ = write!(w, "{:.1} runs/s", state.per_sec());
        };
        bar.set_style(style.with_key("rate", rate).progress_chars("=> "));
    }
    bar.enable_steady_tick(Duration::from_millis(250));
    bar
}

/// Index of a metric in [`Metrics::entries`].
fn metric_index(name: &str) -> Option<usize> {
    Metrics::default()
        .entries()
        .iter()
        .position(|(n, _)| *n == name)
}

/// The readable label of a metric (the `run` table's), or its name.
fn label(name: &str) -> &str {
    ROWS.iter()
        .find(|(n, _)| *n == name)
        .map_or(name, |(_, l)| l)
}

/// Write every output, the manifest, commit the folder and print the summary.
#[allow(clippy::too_many_arguments)]
fn finish(
    out: OutputDir,
    campaign: &Campaign,
    id: &CampaignId,
    records: &[RunRecord],
    status: Status,
    info: &RunInfo<'_>,
    flags: OutputFlags,
) -> Result<u8, Failure> {
    let target = out.target().to_path_buf();
    let staging = out.file("");
    let (summary, envelope) =
        montecarlo::write_results(&staging, campaign, id, records).map_err(io(&target))?;
    let mut files: Vec<String> = [
        "scenario.toml",
        RUNS_CSV,
        RATIO_TRACES_CSV,
        ENVELOPE_CSV,
        SUMMARY_JSON,
    ]
    .map(String::from)
    .to_vec();
    let drawn = if !flags.no_plots && !records.is_empty() {
        let dir = out.file("figures");
        Figures::draw(&staging, &dir, || {
            figures(&dir, campaign, records, &envelope)
        })
    } else {
        Figures::none()
    };
    files.extend(drawn.files.iter().cloned());
    let kept = out.file(TRACES_DIR);
    if kept.is_dir() {
        files.extend(
            list_files(&kept)
                .map_err(io(&target))?
                .iter()
                .map(|p| relative(p, &staging)),
        );
    }
    files.push(MANIFEST.into());
    let mut diverged = serde_json::Map::new();
    for (name, c) in &summary.controllers.0 {
        diverged.insert(name.clone(), c.diverged.into());
    }
    let manifest = Manifest {
        tool: "auvtrack",
        version: env!("CARGO_PKG_VERSION"),
        command: info.command,
        scenario: &campaign.base().name,
        scenario_source: info.source,
        scenario_sha256: &id.scenario_sha256,
        campaign: id,
        status,
        runs_planned: info.runs_planned,
        runs_completed: records.len(),
        diverged,
        jobs: info.jobs,
        wall_seconds: info.wall_seconds,
        runs_per_second: info.runs_per_second,
        steps_per_second: info.steps_per_second,
        merged_from: info.merged_from.clone(),
        files,
        figures_seconds: drawn.seconds,
        figures_error: drawn.error.as_deref(),
    };
    out.write(
        MANIFEST,
        &(serde_json::to_string_pretty(&manifest).expect("the manifest serializes") + "\n"),
    )
    .map_err(io(&target))?;
    let target = out.commit().map_err(io(&target))?;
    if status == Status::Interrupted {
        eprintln!(
            "interrupted: {} of {} runs completed and written to {}",
            records.len(),
            info.runs_planned,
            target.display()
        );
    }
    if !flags.quiet {
        print_summary(campaign, id, &summary, info);
        println!("outputs written to {}", target.display());
    }
    if let Some(failure) = drawn.failure(&target) {
        return Err(failure);
    }
    Ok(status.exit_code())
}

fn relative(path: &Path, base: &Path) -> String {
    path.strip_prefix(base)
        .unwrap_or(path)
        .display()
        .to_string()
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

fn figures(
    dir: &Path,
    campaign: &Campaign,
    records: &[RunRecord],
    envelope: &montecarlo::Envelope,
) -> Result<Vec<PathBuf>, auvtrack_plot::PlotError> {
    let captions: Vec<String> = KEY_METRICS
        .iter()
        .map(|(name, _)| format!("{} ({name})", label(name)))
        .collect();
    let panels: Vec<auvtrack_plot::MetricPanel<'_>> = KEY_METRICS
        .iter()
        .zip(&captions)
        .map(|((name, guide), caption)| auvtrack_plot::MetricPanel {
            caption,
            axis: label(name),
            guide: *guide,
        })
        .collect();
    let series: Vec<auvtrack_plot::CampaignSeries<'_>> = ControllerKind::BOTH
        .iter()
        .enumerate()
        .map(|(c, kind)| {
            let finished: Vec<_> = records
                .iter()
                .map(|r| &r.controllers[c])
                .filter(|p| p.end == EndReason::Finished)
                .collect();
            let metrics = KEY_METRICS
                .iter()
                .map(|(name, _)| {
                    metric_index(name).map_or_else(Vec::new, |m| {
                        finished.iter().map(|p| p.metrics[m].as_f64()).collect()
                    })
                })
                .collect();
            let points = envelope
                .controllers
                .iter()
                .find(|(k, _)| k == kind)
                .map_or(&[][..], |(_, p)| p.as_slice());
            let envelope = envelope
                .t
                .iter()
                .zip(points)
                .filter(|(_, p)| p.n > 0)
                .map(|(t, p)| auvtrack_plot::EnvelopeSample {
                    t: *t,
                    n: p.n,
                    p5: p.p5,
                    median: p.median,
                    p95: p.p95,
                })
                .collect();
            auvtrack_plot::CampaignSeries {
                label: kind.label(),
                metrics,
                envelope,
            }
        })
        .collect();
    let title = format!("{}, {} runs", campaign.base().name, records.len());
    auvtrack_plot::write_campaign_figures(dir, &title, &panels, &series)
}

fn print_summary(campaign: &Campaign, id: &CampaignId, summary: &Summary, info: &RunInfo<'_>) {
    let sim = &campaign.base().simulation;
    let shard = if id.shard == Shard::WHOLE {
        String::new()
    } else {
        format!(", shard {}", id.shard)
    };
    let speed = if info.runs_per_second > 0.0 {
        format!(
            "; {:.1} s wall, {:.1} runs/s",
            info.wall_seconds, info.runs_per_second
        )
    } else {
        String::new()
    };
    println!(
        "campaign `{}`: {} of {} runs{shard} (seed {}), {} parameters drawn, both controllers, {} s each at h = {} s{speed}",
        campaign.base().name,
        summary.completed,
        id.runs,
        id.seed,
        campaign.parameters().len(),
        sim.duration,
        sim.step,
    );
    let col = KEY_METRICS
        .iter()
        .map(|(n, _)| label(n).chars().count())
        .max()
        .unwrap_or(0)
        .max(26);
    let pad = |s: &str| format!("{s}{}", " ".repeat(col.saturating_sub(s.chars().count())));
    let mut header = pad("");
    for (name, _) in &summary.controllers.0 {
        header.push_str(&format!("  {:>30}", name.to_uppercase()));
    }
    println!("{header}");
    let mut line = pad("finished / diverged");
    for (_, c) in &summary.controllers.0 {
        line.push_str(&format!(
            "  {:>30}",
            format!("{} / {}", c.finished, c.diverged)
        ));
    }
    println!("{line}");
    let mut line = pad("barrier crossed (share)");
    for (_, c) in &summary.controllers.0 {
        line.push_str(&format!(
            "  {:>30}",
            format!("{:.1} %", 100.0 * c.barrier_violation_rate)
        ));
    }
    println!("{line}");
    println!("median [p5, p95] over the finished runs:");
    for (name, _) in KEY_METRICS {
        let mut line = pad(label(name));
        for (_, c) in &summary.controllers.0 {
            let cell = c.metrics.get(name).map_or("—".to_string(), |s| {
                format!("{} [{}, {}]", fmt(s.median), fmt(s.p5), fmt(s.p95))
            });
            line.push_str(&format!("  {cell:>30}"));
        }
        println!("{line}");
    }
    let wins: Vec<String> = KEY_METRICS
        .iter()
        .filter_map(|(name, _)| {
            summary
                .paired
                .adrc_win_rate
                .get(name)
                .filter(|w| w.is_finite())
                .map(|w| format!("{name} {:.0} %", 100.0 * w))
        })
        .collect();
    println!(
        "ADRC better than SMC on the same draw ({} runs both finished): {}",
        summary.paired.both_finished,
        wins.join(", ")
    );
}

fn fmt(x: f64) -> String {
    if x.is_finite() {
        significant(x)
    } else {
        "—".into()
    }
}

/// Run `auvtrack mc merge`.
fn merge(out_path: &Path, shards: &[PathBuf], flags: OutputFlags) -> Result<u8, Failure> {
    let started = Instant::now();
    let merged = montecarlo::merge(shards).map_err(Failure::input)?;
    let out = OutputDir::prepare_for(out_path, &merged.scenario.name, flags.force)
        .map_err(Failure::input)?;
    out.write("scenario.toml", &merged.scenario_toml)
        .map_err(io(out_path))?;
    for (run, folder) in &merged.traces {
        let dest = out.file(TRACES_DIR).join(montecarlo::trace_folder(*run));
        std::fs::create_dir_all(&dest).map_err(io(out_path))?;
        for file in list_files(folder).map_err(io(folder))? {
            if let Some(name) = file.file_name() {
                std::fs::copy(&file, dest.join(name)).map_err(io(&file))?;
            }
        }
    }
    let status = Status::of(&merged.records);
    let wall = started.elapsed().as_secs_f64();
    let info = RunInfo {
        command: "mc merge",
        source: "mc merge",
        runs_planned: merged.id.runs,
        jobs: None,
        wall_seconds: wall,
        runs_per_second: 0.0,
        steps_per_second: 0.0,
        merged_from: shards.iter().map(|p| p.display().to_string()).collect(),
    };
    finish(
        out,
        &merged.campaign,
        &merged.id,
        &merged.records,
        status,
        &info,
        flags,
    )
}
