//! `auvtrack tune SCENARIO --param KEY=LO..HI … --runs N --seed S`: gains
//! tuned for robustness over a campaign (the search, objective and files
//! are `auvtrack_sim::tune`'s, the folder `auvtrack_study::tuning`'s; this
//! module parses the command line, shows progress, validates on fresh
//! draws and prints the table).
//!
//! Exit codes: 0 done; 2 bad input; 130 interrupted (the history, the best
//! candidate so far and the summary are written; no validation).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use auvtrack_sim::ControllerKind;
use auvtrack_sim::folder::{OutputDir, Owner};
use auvtrack_sim::tune::{
    Evaluation, TuneError, TuneOutcome, TuneSettings, Tuner, Validation, Written,
};
use auvtrack_study::output::TuningPart;
use auvtrack_study::tuning::{self, Found};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::cli::{TuneArgs, Tuned};
use crate::failure::Failure;
use crate::progress;
use crate::table::significant;

/// Run `auvtrack tune`.
pub fn dispatch(args: TuneArgs, interrupt: &AtomicBool) -> Result<u8, Failure> {
    let scenario = crate::load_scenario(&args.scenario)?;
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
        saturation_weight: args.saturation_weight,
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
    let owner = Owner::new("tune", &scenario.name, &args.scenario);
    let out = OutputDir::prepare(&out_path, owner, args.flags.force).map_err(Failure::input)?;
    let bar = progress_bar(args.budget as u64, args.flags.quiet);
    let started = Instant::now();
    let outcome = tuner
        .run(interrupt, &mut |_, best| {
            bar.inc(1);
            progress::test_progress();
            bar.set_message(format!(
                "best J = {} ({} failed, p90 RMSE |e| {} m)",
                significant(best.objective),
                best.failures,
                significant(best.p90_rmse)
            ));
        })
        .map_err(|e| match e {
            TuneError::Interrupted => Failure {
                code: 130,
                message: e.to_string(),
            },
            other => Failure::input(other),
        })?;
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
    let evaluations = outcome.history.len();
    let part = TuningPart {
        seed: args.seed,
        runs: tuner.runs(),
        budget: args.budget,
        evaluations,
        jobs: args.jobs,
        wall_seconds: started.elapsed().as_secs_f64(),
        evaluations_per_second: evaluations as f64 / tuning_seconds.max(1e-9),
    };
    let found = Found {
        tuner: &tuner,
        outcome: &outcome,
        validation: validation.as_ref(),
        interrupted,
    };
    let done = tuning::write(out, &args.scenario, found, part, !args.flags.no_plots)
        .map_err(Failure::input)?;
    let (target, status) = (&done.target, done.status);
    if let Some(note) = &done.note {
        eprintln!("note: {note}");
    }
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
    if let Some(message) = done.failure() {
        return Err(Failure { code: 2, message });
    }
    Ok(status.exit_code())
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
    let chosen = validation.map_or(&outcome.history[outcome.best], |v| {
        &outcome.history[v.chosen_evaluation - 1]
    });
    println!("{:<36} {:>12} {:>12}   range", "key", "start", "chosen");
    for (i, k) in s.keys.iter().enumerate() {
        println!(
            "{:<36} {:>12} {:>12}   {}..{}{}",
            k.key,
            significant(outcome.start().values[i]),
            significant(chosen.values[i]),
            k.lo,
            k.hi,
            if k.log { " (log)" } else { "" }
        );
    }
    let mut columns: Vec<(String, &Evaluation)> = vec![
        (format!("start, seed {}", s.seed), outcome.start()),
        (format!("chosen, seed {}", s.seed), chosen),
    ];
    if let Some(v) = validation {
        if let Some(r) = v
            .reevaluated
            .iter()
            .find(|r| r.evaluation == v.chosen_evaluation)
        {
            columns.push((format!("chosen, seed {}", v.reevaluation_seed), &r.fresh));
        }
        columns.push((format!("start, seed {}", v.seed), &v.start));
        columns.push((format!("chosen, seed {}", v.seed), &v.best));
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
            "chosen: evaluation {} of the {} best re-run on runs 0 … {} of seed {} (smallest sum of the two J); validation: runs 0 … {} of seed {} at the full {} s, not seen while tuning",
            v.chosen_evaluation,
            v.reevaluated.len(),
            tuner.runs() - 1,
            v.reevaluation_seed,
            v.runs - 1,
            v.seed,
            v.duration
        );
        match v.written {
            Written::Chosen => println!("best.toml holds the chosen values"),
            Written::Start => println!(
                "no candidate beat the starting values on the validation draws (chosen: {}/{} finished, J = {}; start: {}/{}, J = {}): best.toml holds the starting values",
                v.best.finished,
                v.best.runs,
                significant(v.best.objective),
                v.start.finished,
                v.start.runs,
                significant(v.start.objective)
            ),
        }
    }
}
