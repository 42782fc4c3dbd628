//! A campaign's output folder, in one call: run a Monte Carlo campaign
//! into it ([`run`], `auvtrack mc`), merge shard folders into it
//! ([`merge`], `auvtrack mc merge`), or write results computed elsewhere
//! ([`save`], `McResult.save` of the bindings); each writes the result
//! files and `README.md`, then `manifest.json`, the figures and
//! `report.html`.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use auvtrack_sim::folder::{OutputDir, Owner, sha256_hex};
use auvtrack_sim::metrics::MetricDoc;
use auvtrack_sim::montecarlo::{self, Campaign, CampaignId, Plan, RunRecord, Summary, TRACES_DIR};
use auvtrack_sim::{EndReason, Metrics, Scenario};

use crate::figures;
use crate::output::{CampaignOutputs, CampaignRun, FigureReport, Options, Sealed, WriteError};

/// A written campaign: what it computed and its committed folder.
#[derive(Debug)]
pub struct CampaignFolder {
    /// The campaign (for a merge: the shards').
    pub campaign: Campaign,
    /// What identifies its results.
    pub id: CampaignId,
    /// `summary.json`.
    pub summary: Summary,
    /// Runs completed and written.
    pub completed: usize,
    /// How the results were made (the manifest's timings).
    pub run: CampaignRun,
    /// The committed folder, with its figures and report.
    pub folder: Sealed,
}

/// Results of a campaign to write.
#[derive(Clone, Copy, Debug)]
pub struct Results<'a> {
    /// The campaign.
    pub campaign: &'a Campaign,
    /// What identifies the results.
    pub id: &'a CampaignId,
    /// The completed runs, by run index.
    pub records: &'a [RunRecord],
    /// The campaign was stopped before every run completed.
    pub interrupted: bool,
}

/// What tells a caller how a campaign goes: `run` after each completed run
/// (from the worker threads), `done` once when the runs are over, before
/// the folder is written.
pub struct Progress<'a> {
    /// One run completed.
    pub run: &'a (dyn Fn() + Sync),
    /// The runs are over.
    pub done: &'a dyn Fn(),
}

/// `auvtrack mc`: run the shard `plan` of `campaign`, the campaign of
/// `scenario` (with its `[montecarlo]` table, given as `source`), into the
/// folder `out`. The kept traces are written into the folder as the runs
/// go; on an error nothing of the campaign is left behind.
#[allow(clippy::too_many_arguments)]
pub fn run(
    scenario: &Scenario,
    campaign: &Campaign,
    source: &str,
    plan: &Plan,
    out: &Path,
    options: Options,
    interrupt: &AtomicBool,
    progress: &Progress<'_>,
) -> Result<CampaignFolder, WriteError> {
    let kept = plan.shard.run_count(plan.runs.min(plan.keep_traces));
    // Drawn durations, steps and decimations count at their largest.
    let largest = campaign.largest_outputs();
    auvtrack_sim::disk::OutputEstimate::of(&largest, 2 * kept)
        .with_campaign_tables(
            &largest,
            plan.shard.run_count(plan.runs),
            campaign.keys().len(),
        )
        .check(options.allow_large)?;
    let owner = Owner::new("mc", &scenario.name, source);
    let out = OutputDir::prepare(out, owner, options.force)?;
    let resolved = scenario.to_toml();
    let outputs = CampaignOutputs::start(out, "mc", source, &resolved)?;
    let threads = match plan.jobs {
        0 => std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get),
        jobs => jobs,
    };
    let started = Instant::now();
    let trace_root = outputs.file(TRACES_DIR);
    let outcome = montecarlo::execute(
        campaign,
        plan,
        (plan.keep_traces > 0).then_some(trace_root.as_path()),
        interrupt,
        progress.run,
    );
    (progress.done)();
    let outcome = outcome?;
    let wall = started.elapsed().as_secs_f64();
    let id = CampaignId {
        scenario_sha256: sha256_hex(&resolved),
        seed: plan.seed,
        runs: plan.runs,
        shard: plan.shard,
    };
    let run = CampaignRun {
        runs_planned: outcome.planned,
        jobs: Some(threads),
        wall_seconds: wall,
        runs_per_second: outcome.records.len() as f64 / wall.max(1e-9),
        steps_per_second: outcome.samples as f64 / wall.max(1e-9),
        merged_from: Vec::new(),
    };
    let results = Results {
        campaign,
        id: &id,
        records: &outcome.records,
        interrupted: outcome.interrupted,
    };
    finish(outputs, results, run, options)
}

/// `auvtrack mc merge`: combine the shard folders `shards` into the
/// result of the unsharded campaign, written into `out`.
pub fn merge(
    out: &Path,
    shards: &[PathBuf],
    options: Options,
) -> Result<CampaignFolder, WriteError> {
    let started = Instant::now();
    refuse_output_among_inputs(out, shards)?;
    let merged = montecarlo::merge(shards)?;
    let owner = Owner::new("mc merge", &merged.scenario.name, "mc merge");
    let out = OutputDir::prepare(out, owner, options.force)?;
    let outputs = CampaignOutputs::start(out, "mc merge", "mc merge", &merged.scenario_toml)?;
    outputs.copy_traces(&merged.traces)?;
    let run = CampaignRun {
        runs_planned: merged.id.runs,
        jobs: None,
        wall_seconds: started.elapsed().as_secs_f64(),
        runs_per_second: 0.0,
        steps_per_second: 0.0,
        merged_from: shards.iter().map(|p| p.display().to_string()).collect(),
    };
    let results = Results {
        campaign: &merged.campaign,
        id: &merged.id,
        records: &merged.records,
        interrupted: false,
    };
    finish(outputs, results, run, options)
}

/// The folder of results computed elsewhere (`McResult.save`): `command`
/// is `mc` or `mc merge`, `source` the scenario as given and
/// `scenario_toml` its resolved text; the files [`run`] and [`merge`]
/// write for the same results.
pub fn save(
    out: &Path,
    command: &'static str,
    source: &str,
    scenario_toml: &str,
    results: Results<'_>,
    run: CampaignRun,
    options: Options,
) -> Result<CampaignFolder, WriteError> {
    let owner = Owner::new(command, &results.campaign.base().name, source);
    let out = OutputDir::prepare(out, owner, options.force)?;
    let outputs = CampaignOutputs::start(out, command, source, scenario_toml)?;
    finish(outputs, results, run, options)
}

/// `mc merge --out` one of its input shards would replace what it reads.
fn refuse_output_among_inputs(out_path: &Path, shards: &[PathBuf]) -> Result<(), WriteError> {
    let Ok(out) = out_path.canonicalize() else {
        return Ok(());
    };
    match shards
        .iter()
        .find(|s| s.canonicalize().is_ok_and(|s| s == out))
    {
        Some(shard) => Err(WriteError::Refused(format!(
            "--out {}: is the input shard {}; merge into another folder",
            out_path.display(),
            shard.display()
        ))),
        None => Ok(()),
    }
}

/// Write the results, the manifest and commit the folder, then draw the
/// figures and write the report.
fn finish(
    mut outputs: CampaignOutputs,
    results: Results<'_>,
    run: CampaignRun,
    options: Options,
) -> Result<CampaignFolder, WriteError> {
    let Results {
        campaign,
        id,
        records,
        interrupted,
    } = results;
    let (summary, envelope) = outputs.results(campaign, id, records)?;
    let mut folder = outputs.finish(campaign, id, records, &summary, run.clone(), interrupted)?;
    if options.plots {
        let draw = |pages: &Path| {
            if records.is_empty() {
                return FigureReport::default();
            }
            figures::into_pages(pages, |dir| figures(dir, campaign, records, &envelope))
        };
        folder.add_pages(draw, options.report)?;
    }
    Ok(CampaignFolder {
        campaign: campaign.clone(),
        id: id.clone(),
        summary,
        completed: records.len(),
        run,
        folder,
    })
}

/// A metric drawn in `mc_metrics` and printed, with a dashed guide value.
pub type KeyMetric = (&'static str, Option<(&'static str, f64)>);

/// The metrics drawn in `mc_metrics` and printed: the tracking error, the
/// barrier ratio, the effort in pitch and yaw, and per input either its
/// peak or, where an actuator limit holds it (a peak there would only show
/// the limit), the time it spent at the limit.
pub fn key_metrics(scenario: &Scenario) -> Vec<KeyMetric> {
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

/// Index of a metric in [`Metrics::entries`].
fn metric_index(name: &str) -> Option<usize> {
    Metrics::default()
        .entries()
        .iter()
        .position(|(n, _)| *n == name)
}

/// The readable label of a metric (with its unit), or its name.
fn label(name: &str) -> &str {
    MetricDoc::of(name).map_or(name, |d| d.label)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_key_metrics_are_metrics_with_and_without_limits() {
        let mut limited = Scenario::default();
        limited.actuators.tau_q.limit = Some(100.0);
        for scenario in [Scenario::default(), limited] {
            for (name, _) in key_metrics(&scenario) {
                assert!(
                    auvtrack_sim::metrics::MetricDoc::of(name).is_some(),
                    "`{name}` is no metric"
                );
            }
        }
    }
}
