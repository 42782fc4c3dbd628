//! `auvtrack tune SCENARIO --param KEY=LO..HI … --runs N --seed S`: gains
//! tuned for robustness over a campaign (the search, objective and files
//! are `auvtrack_sim::tune`'s; this module parses the command line, shows
//! progress, validates on fresh draws, draws the figure, writes the
//! manifest and prints the table).
//!
//! Exit codes: 0 done; 2 bad input; 130 interrupted (the history, the best
//! candidate so far and the summary are written; no validation).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use auvtrack_sim::record::{MANIFEST, OutputDir, sha256_hex};
use auvtrack_sim::tune::{
    BEST_TOML, Evaluation, HISTORY_CSV, Objective, SUMMARY_JSON, TuneError, TuneOutcome,
    TuneSettings, TunedKey, Tuner, Validation, history_csv, summary_json,
};
use auvtrack_sim::{ControllerKind, Scenario};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;

use crate::figures::Figures;
use crate::table::significant;
use crate::{Failure, OutputFlags};

/// Arguments of `auvtrack tune`.
#[derive(Args)]
pub struct TuneArgs {
    /// Scenario file path or built-in name; its `[montecarlo]` table supplies the draws (none: one nominal run).
    scenario: String,
    /// A key to tune and its range, KEY=LO..HI (key paths as in `[montecarlo]`, e.g. controller.gains.k1=0.1..1.0); repeat for more keys.
    #[arg(long = "param", value_name = "KEY=LO..HI", required = true)]
    params: Vec<TunedKey>,
    /// Search these keys (given with --param) on a logarithmic scale.
    #[arg(long = "log-scale", value_name = "KEY", num_args = 1..)]
    log_scale: Vec<String>,
    /// Draws N per candidate: every candidate is simulated on runs 0 … N − 1 of the campaign seed S.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    runs: u64,
    /// Seed S of the tuning draws and of CMA-ES; the validation uses S + 1.
    #[arg(long)]
    seed: u64,
    /// Evaluations in all (the starting values' included); the tuner uses all of them.
    #[arg(long, default_value_t = 300, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    budget: usize,
    /// The controller tuned (only it is simulated).
    #[arg(long, value_enum, default_value_t = Tuned::Adrc)]
    controller: Tuned,
    /// `robust-rmse` (p90 over runs of RMSE |e|) or `mean-rmse`; every failure outweighs any finished cost.
    #[arg(long, default_value = "robust-rmse")]
    objective: Objective,
    /// Add W × mean ∫(|τu| + |τq| + |τr|) dt of the runs that did not fail to the cost.
    #[arg(long, value_name = "W", default_value_t = 0.0)]
    effort_weight: f64,
    /// Worker threads [default: one per core].
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    jobs: Option<usize>,
    /// Simulated time of the tuning runs [s] [default: the scenario's]; the validation runs the full duration.
    #[arg(long, value_name = "SECONDS")]
    duration: Option<f64>,
    /// Output folder [default: runs/NAME-tune].
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    flags: OutputFlags,
}

/// `--controller` values of `tune`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Tuned {
    /// Backstepping ADRC.
    Adrc,
    /// Backstepping SMC.
    Smc,
}

#[derive(Serialize)]
#[serde(rename_all = "snake_case")]
enum Status {
    Finished,
    Interrupted,
}

#[derive(Serialize)]
struct Manifest<'a> {
    tool: &'static str,
    version: &'static str,
    command: &'static str,
    scenario: &'a str,
    scenario_source: &'a str,
    scenario_sha256: String,
    status: Status,
    seed: u64,
    runs: u64,
    budget: usize,
    evaluations: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    jobs: Option<usize>,
    wall_seconds: f64,
    evaluations_per_second: f64,
    files: Vec<String>,
    figures_seconds: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    figures_error: Option<&'a str>,
}

/// Run `auvtrack tune`.
pub fn dispatch(args: TuneArgs, interrupt: &AtomicBool) -> Result<u8, Failure> {
    let scenario = Scenario::load(&args.scenario).map_err(Failure::input)?;
    let mut keys = args.params;
    for key in &args.log_scale {
        match keys.iter_mut().find(|k| &k.key == key) {
            Some(k) => k.log = true,
            None => {
                return Err(Failure::input(format!(
                    "--log-scale {key}: not a key given with --param"
                )));
            }
        }
    }
    let settings = TuneSettings {
        keys,
        runs: args.runs,
        seed: args.seed,
        budget: args.budget,
        controller: match args.controller {
            Tuned::Adrc => ControllerKind::Adrc,
            Tuned::Smc => ControllerKind::Smc,
        },
        objective: args.objective,
        effort_weight: args.effort_weight,
        jobs: args.jobs.unwrap_or(0),
        duration: args.duration,
    };
    let tuner = Tuner::new(&scenario, settings).map_err(|e| match e {
        TuneError::Invalid(_) => Failure::input(format!(
            "{}: cannot tune:\n{}",
            args.scenario,
            e.to_string()
                .lines()
                .map(|l| format!("  - {l}"))
                .collect::<Vec<_>>()
                .join("\n")
        )),
        other => Failure::input(other),
    })?;
    let out_path = args
        .out
        .unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-tune", scenario.name)));
    let out = OutputDir::prepare_for(&out_path, &scenario.name, args.flags.force)
        .map_err(Failure::input)?;
    let bar = progress_bar(args.budget as u64, args.flags.quiet);
    let started = Instant::now();
    let outcome = tuner
        .run(interrupt, &mut |_, best| {
            bar.inc(1);
            bar.set_message(format!(
                "best J = {} ({} failed, p90 RMSE |e| {} m)",
                significant(best.objective),
                best.failures,
                significant(best.p90_rmse)
            ));
        })
        .map_err(Failure::input)?;
    let tuning_seconds = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let validation = if outcome.interrupted {
        None
    } else {
        tuner
            .validate(&outcome, interrupt)
            .map_err(Failure::input)?
    };
    let interrupted = outcome.interrupted || validation.is_none();
    let target = out.target().to_path_buf();
    let io = |e: std::io::Error| Failure {
        code: 2,
        message: format!("{}: {e}", target.display()),
    };
    let best = tuner
        .tuned_scenario(&outcome.best().values)
        .map_err(|problems| {
            Failure::input(auvtrack_sim::ScenarioError::Invalid {
                origin: "the best candidate".into(),
                problems,
            })
        })?;
    out.write(BEST_TOML, &best.to_toml()).map_err(io)?;
    out.write(
        HISTORY_CSV,
        &history_csv(&tuner.settings().keys, &outcome.history),
    )
    .map_err(io)?;
    out.write(
        SUMMARY_JSON,
        &summary_json(&tuner, &outcome, validation.as_ref()),
    )
    .map_err(io)?;
    let mut files: Vec<String> = [BEST_TOML, HISTORY_CSV, SUMMARY_JSON]
        .map(String::from)
        .to_vec();
    let staging = out.file("");
    let drawn = if args.flags.no_plots {
        Figures::none()
    } else {
        let dir = out.file("figures");
        Figures::draw(&staging, &dir, || figure(&dir, &tuner, &outcome))
    };
    files.extend(drawn.files.iter().cloned());
    files.push(MANIFEST.into());
    let evaluations = outcome.history.len();
    let manifest = Manifest {
        tool: "auvtrack",
        version: env!("CARGO_PKG_VERSION"),
        command: "tune",
        scenario: &scenario.name,
        scenario_source: &args.scenario,
        scenario_sha256: sha256_hex(&scenario.to_toml()),
        status: if interrupted {
            Status::Interrupted
        } else {
            Status::Finished
        },
        seed: args.seed,
        runs: tuner.runs(),
        budget: args.budget,
        evaluations,
        jobs: args.jobs,
        wall_seconds: started.elapsed().as_secs_f64(),
        evaluations_per_second: evaluations as f64 / tuning_seconds.max(1e-9),
        files,
        figures_seconds: drawn.seconds,
        figures_error: drawn.error.as_deref(),
    };
    out.write(
        MANIFEST,
        &(serde_json::to_string_pretty(&manifest).expect("the manifest serializes") + "\n"),
    )
    .map_err(io)?;
    let target = out.commit().map_err(io)?;
    if interrupted {
        eprintln!(
            "interrupted after {evaluations} of {} evaluations: the history and the best so far are written to {}",
            args.budget,
            target.display()
        );
    }
    if !args.flags.quiet {
        print_table(&tuner, &outcome, validation.as_ref(), tuning_seconds);
        println!("outputs written to {}", target.display());
    }
    if let Some(failure) = drawn.failure(&target) {
        return Err(failure);
    }
    Ok(if interrupted { 130 } else { 0 })
}

/// A progress bar with the best so far on a terminal; nothing otherwise.
fn progress_bar(len: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(
        "{elapsed_precise} [{bar:30}] {pos}/{len} evaluations  ETA {eta}  {msg}",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.enable_steady_tick(Duration::from_millis(250));
    bar
}

/// The convergence figure: best objective so far and each key's best-so-far value.
fn figure(
    dir: &std::path::Path,
    tuner: &Tuner,
    outcome: &TuneOutcome,
) -> Result<Vec<PathBuf>, auvtrack_plot::PlotError> {
    let mut best = Vec::with_capacity(outcome.history.len());
    let mut best_values: Vec<&[f64]> = Vec::with_capacity(outcome.history.len());
    let mut incumbent = &outcome.history[0];
    for e in &outcome.history {
        if e.objective < incumbent.objective {
            incumbent = e;
        }
        best.push(incumbent.objective);
        best_values.push(&incumbent.values);
    }
    let keys = &tuner.settings().keys;
    let paths: Vec<auvtrack_plot::TunedPath<'_>> = keys
        .iter()
        .enumerate()
        .map(|(i, k)| auvtrack_plot::TunedPath {
            key: &k.key,
            fraction: best_values.iter().map(|v| k.coordinate(v[i])).collect(),
        })
        .collect();
    let title = format!(
        "{}, {}, {} evaluations × {} runs",
        tuner.settings().controller.label(),
        tuner.settings().objective.name(),
        outcome.history.len(),
        tuner.runs()
    );
    auvtrack_plot::write_tuning_figure(dir, &title, &best, &paths)
}

fn print_table(
    tuner: &Tuner,
    outcome: &TuneOutcome,
    validation: Option<&Validation>,
    seconds: f64,
) {
    let s = tuner.settings();
    let n = outcome.history.len();
    println!(
        "tuned {} on {} draws × {n} evaluations ({}, seed {}): best at evaluation {}, {:.1} evaluations/s",
        s.controller.label(),
        tuner.runs(),
        s.objective.name(),
        s.seed,
        outcome.best + 1,
        n as f64 / seconds.max(1e-9),
    );
    println!("{:<36} {:>12} {:>12}   range", "key", "start", "best");
    for (i, k) in s.keys.iter().enumerate() {
        println!(
            "{:<36} {:>12} {:>12}   {}..{}{}",
            k.key,
            significant(outcome.start().values[i]),
            significant(outcome.best().values[i]),
            k.lo,
            k.hi,
            if k.log { " (log)" } else { "" }
        );
    }
    let mut columns: Vec<(String, &Evaluation)> = vec![
        (format!("start, seed {}", s.seed), outcome.start()),
        (format!("best, seed {}", s.seed), outcome.best()),
    ];
    if let Some(v) = validation {
        columns.push((format!("start, seed {}", v.seed), &v.start));
        columns.push((format!("best, seed {}", v.seed), &v.best));
    }
    print!("{:<24}", "");
    for (title, _) in &columns {
        print!(" {title:>16}");
    }
    println!();
    type Row = (&'static str, fn(&Evaluation) -> String);
    let rows: [Row; 5] = [
        ("finished", |e| format!("{}/{}", e.finished, e.runs)),
        ("failed (early or |e|≥kb)", |e| e.failures.to_string()),
        ("p90 RMSE |e| [m]", |e| significant(e.p90_rmse)),
        ("mean RMSE |e| [m]", |e| significant(e.mean_rmse)),
        ("objective J", |e| significant(e.objective)),
    ];
    for (label, value) in rows {
        print!("{label:<24}");
        for (_, e) in &columns {
            print!(" {:>16}", value(e));
        }
        println!();
    }
    if let Some(v) = validation {
        println!(
            "validation: runs 0 … {} of seed {} at the full {} s, not seen while tuning",
            v.runs - 1,
            v.seed,
            v.duration
        );
        if v.best.finished < v.start.finished {
            println!(
                "warning: on the validation draws the tuned values finish fewer runs ({}) than the starting values ({}): over-fitted to the tuning draws; try more --runs",
                v.best.finished, v.start.finished
            );
        }
    }
}
