//! `auvtrack mc SCENARIO --runs N --seed S`: a Monte Carlo robustness
//! campaign over the scenario's `[montecarlo]` table, and
//! `auvtrack mc merge --out DIR SHARD_DIR...`, which combines shard outputs
//! into the result of the unsharded run. The engine, statistics and file
//! formats are `auvtrack_sim::montecarlo`'s, the output folder, its
//! manifest and figures `auvtrack_study::campaign`'s; this module checks
//! the arguments, shows progress and prints the summary.
//!
//! Exit codes as `run` (`auvtrack_study::Status::exit_code`): 0
//! every run of both controllers finished; 1 some run ended early
//! (diverged, pitch limit, barrier lost; everything is still written); 2
//! bad input; 130 interrupted (the finished runs are written and the
//! manifest says `interrupted`).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use auvtrack_sim::montecarlo::{self, Campaign, CampaignId, PATH_METRICS, Plan, Shard, Summary};
use auvtrack_study::Status;
use auvtrack_study::campaign::{self as written, CampaignFolder, Progress, key_metrics};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::cli::{McAction, McArgs, OutputFlags};
use crate::failure::Failure;
use crate::progress;
use crate::table::{label, significant};

/// Default output folder: `runs/<scenario name>` + this.
const DEFAULT_SUFFIX: &str = "-mc";

/// How the campaign's folder is written, from the command's flags.
fn folder_options(flags: OutputFlags) -> auvtrack_study::Options {
    auvtrack_study::Options {
        plots: !flags.no_plots,
        report: !flags.no_plots && !flags.no_report,
        force: flags.force,
        allow_large: flags.allow_large,
    }
}

/// Run `auvtrack mc`.
pub fn dispatch(args: McArgs, interrupt: &AtomicBool) -> Result<u8, Failure> {
    if let Some(McAction::Merge { out, shards, flags }) = args.action {
        let done = written::merge(&out, &shards, folder_options(flags)).map_err(Failure::input)?;
        return report(&done, flags.quiet);
    }
    let (Some(source), Some(runs), Some(seed)) = (args.scenario, args.runs, args.seed) else {
        return Err(Failure::input("mc needs SCENARIO, --runs and --seed"));
    };
    montecarlo::check_runs(runs).map_err(|e| Failure::input(format!("--runs {runs}: {e}")))?;
    let shard = args.shard.unwrap_or(Shard::WHOLE);
    shard
        .check_runs(runs)
        .map_err(|e| Failure::input(format!("--shard {shard} with --runs {runs}: {e}")))?;
    if let Some(jobs) = args.jobs {
        montecarlo::check_jobs(jobs).map_err(|e| Failure::input(format!("--jobs {jobs}: {e}")))?;
    }
    let scenario = crate::load_scenario(&source)?;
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
    let out_path = args.out.unwrap_or_else(|| {
        let mut name = format!("{}{DEFAULT_SUFFIX}", scenario.name);
        if shard != Shard::WHOLE {
            name.push_str(&format!("-shard-{}-of-{}", shard.index(), shard.count()));
        }
        PathBuf::from("runs").join(name)
    });
    let plan = Plan {
        seed,
        runs,
        shard,
        jobs: args.jobs.unwrap_or(0),
        keep_traces: args.keep_traces,
    };
    let bar = progress_bar(shard.run_count(runs), args.flags.quiet);
    let progress = Progress {
        run: &|| {
            bar.inc(1);
            progress::test_progress();
        },
        done: &|| bar.finish_and_clear(),
    };
    let done = written::run(
        &scenario,
        &campaign,
        &source,
        &plan,
        &out_path,
        folder_options(args.flags),
        interrupt,
        &progress,
    );
    bar.finish_and_clear();
    report(&done.map_err(Failure::input)?, args.flags.quiet)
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

/// Print what the campaign did and wrote; returns the exit code.
fn report(done: &CampaignFolder, quiet: bool) -> Result<u8, Failure> {
    let (target, status) = (&done.folder.target, done.folder.status);
    if let Some(note) = &done.folder.note {
        eprintln!("note: {note}");
    }
    if status == Status::Interrupted {
        eprintln!(
            "interrupted: {} of {} runs completed and written to {}",
            done.completed,
            done.run.runs_planned,
            target.display()
        );
    }
    if !quiet {
        let speed = (done.run.wall_seconds, done.run.runs_per_second);
        print_summary(&done.campaign, &done.id, &done.summary, speed);
        println!("outputs written to {}", target.display());
    }
    if let Some(message) = done.folder.failure() {
        return Err(Failure { code: 2, message });
    }
    Ok(status.exit_code())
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
    let drawn = |key: &str| campaign.parameters().iter().any(|p| p.key == key);
    let duration = if drawn("simulation.duration") {
        "drawn durations".to_string()
    } else {
        format!("{} s each", sim.duration)
    };
    let step = if drawn("simulation.step") {
        "a drawn h".to_string()
    } else {
        format!("h = {} s", sim.step)
    };
    println!(
        "campaign `{}`: {} of {} runs{shard} (seed {}), {} parameters drawn, {}, {duration} at {step}{speed}",
        campaign.base().name,
        summary.completed,
        id.runs,
        id.seed,
        campaign.parameters().len(),
        match summary.controllers.0.len() {
            2 => "both controllers".to_string(),
            n => format!("{n} controllers"),
        },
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
