//! `auvtrack mc SCENARIO --runs N --seed S`: a Monte Carlo robustness
//! campaign over the scenario's `[montecarlo]` table, and
//! `auvtrack mc merge --out DIR SHARD_DIR...`, which combines shard outputs
//! into the result of the unsharded run. The engine, statistics and file
//! formats are `auvtrack_sim::montecarlo`'s, the output folder and its
//! manifest `auvtrack_sim::output::CampaignOutputs`'; this module
//! dispatches, shows progress, draws the figures and prints the summary.
//!
//! Exit codes as `run` (`auvtrack_sim::output::Status::exit_code`): 0
//! every run of both controllers finished; 1 some run ended early
//! (diverged, pitch limit, barrier lost; everything is still written); 2
//! bad input; 130 interrupted (the finished runs are written and the
//! manifest says `interrupted`).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use auvtrack_sim::folder::{OutputDir, Owner, sha256_hex};
use auvtrack_sim::montecarlo::{
    self, Campaign, CampaignId, PATH_METRICS, Plan, RunRecord, Shard, Summary, TRACES_DIR,
};
use auvtrack_sim::output::{CampaignOutputs, CampaignRun, FigureReport, LastPage, Status};
use auvtrack_sim::{EndReason, Metrics, Scenario};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::cli::{McAction, McArgs, OutputFlags};
use crate::failure::Failure;
use crate::figures;
use crate::progress;
use crate::table::{label, significant};

/// Default output folder: `runs/<scenario name>` + this.
const DEFAULT_SUFFIX: &str = "-mc";

/// A metric drawn in `mc_metrics` and printed, with a dashed guide value.
type KeyMetric = (&'static str, Option<(&'static str, f64)>);

/// The metrics drawn in `mc_metrics` and printed: the tracking error, the
/// barrier ratio, the effort in pitch and yaw, and per input either its
/// peak or, where an actuator limit holds it (a peak there would only show
/// the limit), the time it spent at the limit.
fn key_metrics(scenario: &Scenario) -> Vec<KeyMetric> {
    let limits = scenario.actuators.limits();
    let mut metrics: Vec<KeyMetric> = vec![
        ("rmse_norm", None),
        ("max_norm_over_kb", Some(("bound |e| = kb", 1.0))),
        ("iabs_tau_q", None),
        ("iabs_tau_r", None),
    ];
    for (i, (peak, saturated)) in [
        ("max_abs_tau_q", "sat_time_tau_q"),
        ("max_abs_tau_r", "sat_time_tau_r"),
    ]
    .into_iter()
    .enumerate()
    {
        metrics.push((
            if limits[i + 1].is_some() {
                saturated
            } else {
                peak
            },
            None,
        ));
    }
    metrics
}

/// Run `auvtrack mc`.
pub fn dispatch(args: McArgs, interrupt: &AtomicBool) -> Result<u8, Failure> {
    if let Some(McAction::Merge { out, shards, flags }) = args.action {
        return merge(&out, &shards, flags);
    }
    let (Some(source), Some(runs), Some(seed)) = (args.scenario, args.runs, args.seed) else {
        return Err(Failure::input("mc needs SCENARIO, --runs and --seed"));
    };
    montecarlo::check_runs(runs).map_err(|e| Failure::input(format!("--runs {runs}: {e}")))?;
    if let Some(jobs) = args.jobs {
        montecarlo::check_jobs(jobs).map_err(|e| Failure::input(format!("--jobs {jobs}: {e}")))?;
    }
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
    let kept = shard.run_count(runs.min(args.keep_traces));
    auvtrack_sim::disk::OutputEstimate::of(&scenario, 2 * kept)
        .with_campaign_tables(&scenario, shard.run_count(runs), campaign.keys().len())
        .check(args.flags.allow_large)
        .map_err(Failure::input)?;
    let owner = Owner::new("mc", &scenario.name, &source);
    let out = OutputDir::prepare(&out_path, owner, args.flags.force).map_err(Failure::input)?;
    let resolved = scenario.to_toml();
    let outputs = CampaignOutputs::start(out, "mc", &source, &resolved).map_err(Failure::input)?;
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
    let planned = shard.run_count(runs);
    let bar = progress_bar(planned, args.flags.quiet);
    let started = Instant::now();
    let trace_root = outputs.file(TRACES_DIR);
    let outcome = montecarlo::execute(
        &campaign,
        &plan,
        (args.keep_traces > 0).then_some(trace_root.as_path()),
        interrupt,
        &|| {
            bar.inc(1);
            progress::test_progress();
        },
    );
    bar.finish_and_clear();
    // On an error nothing of the campaign is left behind (the staging
    // folder goes with `outputs`).
    let outcome = outcome.map_err(Failure::input)?;
    let wall = started.elapsed().as_secs_f64();
    let id = CampaignId {
        scenario_sha256: sha256_hex(&resolved),
        seed,
        runs,
        shard,
    };
    let run = CampaignRun {
        runs_planned: outcome.planned,
        jobs: Some(threads),
        wall_seconds: wall,
        runs_per_second: outcome.records.len() as f64 / wall.max(1e-9),
        steps_per_second: outcome.samples as f64 / wall.max(1e-9),
        merged_from: Vec::new(),
    };
    finish(
        outputs,
        &campaign,
        &id,
        &outcome.records,
        outcome.interrupted,
        run,
        args.flags,
    )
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

/// Write the results, draw the figures, write the manifest, commit the
/// folder and print the summary; returns the exit code.
fn finish(
    mut outputs: CampaignOutputs,
    campaign: &Campaign,
    id: &CampaignId,
    records: &[RunRecord],
    interrupted: bool,
    run: CampaignRun,
    flags: OutputFlags,
) -> Result<u8, Failure> {
    let (summary, envelope) = outputs
        .results(campaign, id, records)
        .map_err(Failure::input)?;
    let planned = run.runs_planned;
    let speed = (run.wall_seconds, run.runs_per_second);
    let mut sealed = outputs
        .finish(campaign, id, records, &summary, run, interrupted)
        .map_err(Failure::input)?;
    let write_report = |folder: &Path, pages: &Path| crate::report::into_folder(folder, pages);
    let page = LastPage {
        file: auvtrack_plot::report::REPORT_FILE,
        write: &write_report,
    };
    let report = !flags.no_plots && !flags.no_report;
    let drawn = if flags.no_plots {
        FigureReport::default()
    } else {
        let draw = |pages: &Path| {
            if records.is_empty() {
                return FigureReport::default();
            }
            let dir = pages.join("figures");
            figures::draw(pages, &dir, || figures(&dir, campaign, records, &envelope))
        };
        sealed
            .add_pages(draw, report.then_some(&page))
            .map_err(Failure::input)?
    };
    let (target, status) = (&sealed.target, sealed.status);
    if let Some(note) = &sealed.note {
        eprintln!("note: {note}");
    }
    if status == Status::Interrupted {
        eprintln!(
            "interrupted: {} of {planned} runs completed and written to {}",
            records.len(),
            target.display()
        );
    }
    if !flags.quiet {
        print_summary(campaign, id, &summary, speed);
        println!("outputs written to {}", target.display());
    }
    if let Some(failure) = figures::failure(&drawn, target) {
        return Err(failure);
    }
    if let Some(message) = sealed.page_error {
        return Err(Failure { code: 2, message });
    }
    Ok(status.exit_code())
}

fn figures(
    dir: &Path,
    campaign: &Campaign,
    records: &[RunRecord],
    envelope: &montecarlo::Envelope,
) -> Result<Vec<PathBuf>, auvtrack_plot::PlotError> {
    let key = key_metrics(campaign.base());
    let captions: Vec<String> = key
        .iter()
        .map(|(name, _)| format!("{} ({name})", label(name)))
        .collect();
    let panels: Vec<auvtrack_plot::MetricPanel<'_>> = key
        .iter()
        .zip(&captions)
        .map(|((name, guide), caption)| auvtrack_plot::MetricPanel {
            caption,
            axis: label(name),
            guide: *guide,
        })
        .collect();
    let series: Vec<auvtrack_plot::CampaignSeries<'_>> = campaign
        .lineup()
        .iter()
        .enumerate()
        .filter(|(_, entrant)| !entrant.is_path_follower())
        .map(|(c, entrant)| {
            let finished: Vec<_> = records
                .iter()
                .map(|r| &r.controllers[c])
                .filter(|p| p.end == EndReason::Finished)
                .collect();
            let metrics = key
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
                .find(|(k, _)| k == entrant)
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
                label: entrant.label(),
                metrics,
                ended_early: records.len() - finished.len(),
                envelope,
            }
        })
        .collect();
    let title = format!("{}, {} runs", campaign.base().name, records.len());
    auvtrack_plot::write_campaign_figures(dir, &title, &panels, &series)
}

fn print_summary(
    campaign: &Campaign,
    id: &CampaignId,
    summary: &Summary,
    (wall_seconds, runs_per_second): (f64, f64),
) {
    let sim = &campaign.base().simulation;
    let shard = if id.shard == Shard::WHOLE {
        String::new()
    } else {
        format!(", shard {}", id.shard)
    };
    let speed = if runs_per_second > 0.0 {
        format!("; {wall_seconds:.1} s wall, {runs_per_second:.1} runs/s")
    } else {
        String::new()
    };
    println!(
        "campaign `{}`: {} of {} runs{shard} (seed {}), {} parameters drawn, {}, {} s each at h = {} s{speed}",
        campaign.base().name,
        summary.completed,
        id.runs,
        id.seed,
        campaign.parameters().len(),
        match summary.controllers.0.len() {
            2 => "both controllers".to_string(),
            n => format!("{n} controllers"),
        },
        sim.duration,
        sim.step,
    );
    let key = key_metrics(campaign.base());
    let col = key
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
    // The finished share first: the statistics below describe only the
    // runs that finished.
    let mut line = pad("finished (share of runs)");
    for (_, c) in &summary.controllers.0 {
        line.push_str(&format!(
            "  {:>30}",
            format!(
                "{} of {} ({:.1} %)",
                c.finished,
                c.runs,
                100.0 * c.finished_share
            )
        ));
    }
    println!("{line}");
    let mut line = pad("ended early");
    for (_, c) in &summary.controllers.0 {
        let ends: Vec<String> = c
            .ends
            .iter()
            .filter(|(end, _)| end.as_str() != "finished")
            .map(|(end, n)| format!("{n} {}", end.replace('_', " ")))
            .collect();
        let cell = if ends.is_empty() {
            "none".to_string()
        } else {
            ends.join(", ")
        };
        line.push_str(&format!("  {cell:>30}"));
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
    let path_rows = if summary.path_following.is_empty() {
        &[][..]
    } else {
        &PATH_METRICS[..]
    };
    for name in key.iter().map(|(n, _)| *n).chain(path_rows.iter().copied()) {
        let mut line = pad(label(name));
        for (_, c) in &summary.controllers.0 {
            let cell = c.metrics.get(name).map_or("—".to_string(), |s| {
                format!("{} [{}, {}]", fmt(s.median), fmt(s.p5), fmt(s.p95))
            });
            line.push_str(&format!("  {cell:>30}"));
        }
        println!("{line}");
    }
    if let Some(p) = &summary.paired {
        let wins: Vec<String> = key
            .iter()
            .filter_map(|(name, _)| {
                p.win_rate
                    .get(name)
                    .filter(|w| w.is_finite())
                    .map(|w| format!("{name} {:.0} %", 100.0 * w))
            })
            .collect();
        let (a, b) = (p.first.to_uppercase(), p.second.to_uppercase());
        println!(
            "{a} better than {b} on the same draw ({} runs compared: {} both finished, {} only {a}, {} only {b}; a run a controller did not finish is lost by it, {} neither finished not counted): {}",
            p.compared,
            p.both_finished,
            p.only_first_finished,
            p.only_second_finished,
            p.neither_finished,
            wins.join(", ")
        );
    }
    for pair in &summary.path_following {
        let wins: Vec<String> = PATH_METRICS
            .iter()
            .filter_map(|name| {
                pair.follower_win_rate
                    .get(name)
                    .filter(|w| w.is_finite())
                    .map(|w| format!("{name} {:.0} %", 100.0 * w))
            })
            .collect();
        println!(
            "{} better than {} on the same draw ({} both finished): {}",
            pair.follower.to_uppercase(),
            pair.tracker.to_uppercase(),
            pair.both_finished,
            wins.join(", ")
        );
    }
}

fn fmt(x: f64) -> String {
    if x.is_finite() {
        significant(x)
    } else {
        "—".into()
    }
}

/// `mc merge --out` one of its input shards would replace what it reads.
fn refuse_output_among_inputs(out_path: &Path, shards: &[PathBuf]) -> Result<(), Failure> {
    let Ok(out) = out_path.canonicalize() else {
        return Ok(());
    };
    match shards
        .iter()
        .find(|s| s.canonicalize().is_ok_and(|s| s == out))
    {
        Some(shard) => Err(Failure::input(format!(
            "--out {}: is the input shard {}; merge into another folder",
            out_path.display(),
            shard.display()
        ))),
        None => Ok(()),
    }
}

/// Run `auvtrack mc merge`.
fn merge(out_path: &Path, shards: &[PathBuf], flags: OutputFlags) -> Result<u8, Failure> {
    let started = Instant::now();
    refuse_output_among_inputs(out_path, shards)?;
    let merged = montecarlo::merge(shards).map_err(Failure::input)?;
    let owner = Owner::new("mc merge", &merged.scenario.name, "mc merge");
    let out = OutputDir::prepare(out_path, owner, flags.force).map_err(Failure::input)?;
    let outputs = CampaignOutputs::start(out, "mc merge", "mc merge", &merged.scenario_toml)
        .map_err(Failure::input)?;
    outputs
        .copy_traces(&merged.traces)
        .map_err(Failure::input)?;
    let run = CampaignRun {
        runs_planned: merged.id.runs,
        jobs: None,
        wall_seconds: started.elapsed().as_secs_f64(),
        runs_per_second: 0.0,
        steps_per_second: 0.0,
        merged_from: shards.iter().map(|p| p.display().to_string()).collect(),
    };
    finish(
        outputs,
        &merged.campaign,
        &merged.id,
        &merged.records,
        false,
        run,
        flags,
    )
}
