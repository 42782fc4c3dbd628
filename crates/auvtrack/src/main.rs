//! `auvtrack`: the command-line program. It parses the command line
//! ([`cli`]), calls the workflows of `auvtrack_study`, which write the
//! output folders, and prints what they did.
//!
//! Exit codes ([`auvtrack_study::Status::exit_code`]): 0 all runs
//! finished; 1 a run ended early (divergence, pitch limit, barrier lost —
//! everything computed is still written); 2 bad input (scenario, flags,
//! output folder); 130 interrupted by Ctrl-C / SIGTERM.

mod cli;
mod failure;
mod fmu;
mod mc;
mod out_file;
mod progress;
mod report;
mod study;
mod table;
mod tune;

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use auvtrack_sim::scenario::{BUILTIN, Scenario};
use clap::Parser;

use crate::cli::{Cli, Command, FmuPart, Law, ScenarioAction};
use crate::failure::Failure;

/// Set by the Ctrl-C / SIGTERM handler; runs stop after their current sample.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Best effort: without a handler Ctrl-C simply kills the process. The
    // first Ctrl-C / SIGTERM stops the runs after their current sample and
    // writes what was computed; a second one stops at once, writing nothing.
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::Relaxed) {
            eprintln!("interrupted again: stopping at once, outputs not written");
            std::process::exit(130);
        }
        eprintln!("interrupted: writing what was computed (interrupt again to stop at once)");
    });
    match dispatch(cli.command) {
        // A signal that came after the runs ended, while the outputs were
        // written: they are complete, and the exit code says it was sent.
        Ok(code) if code != 130 && INTERRUPTED.load(Ordering::Relaxed) => {
            eprintln!("interrupted while the outputs were written; they are complete");
            ExitCode::from(130)
        }
        Ok(code) => ExitCode::from(code),
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

/// Load the scenario `source` (a built-in name or a file path) for a
/// command, warning on stderr when a built-in name also names a file or
/// folder here: the built-in is used, and the warning says how to read
/// the file instead.
pub(crate) fn load_scenario(source: &str) -> Result<Scenario, Failure> {
    if BUILTIN.iter().any(|(name, _)| *name == source) && std::fs::symlink_metadata(source).is_ok()
    {
        eprintln!(
            "warning: `{source}` is the built-in scenario; a file ./{source} exists: write ./{source} to read it"
        );
    }
    Scenario::load(source).map_err(Failure::input)
}

fn dispatch(command: Command) -> Result<u8, Failure> {
    match command {
        Command::Run {
            scenario,
            out,
            controller,
            flags,
        } => {
            let loaded = load_scenario(&scenario)?;
            let out = out.unwrap_or_else(|| PathBuf::from("runs").join(&loaded.name));
            let options = study::Options {
                kinds: controller.kinds(&loaded).map_err(Failure::input)?,
                folder: auvtrack_study::Options {
                    plots: !flags.no_plots,
                    report: !flags.no_plots && !flags.no_report,
                    force: flags.force,
                    allow_large: flags.allow_large,
                },
                quiet: flags.quiet,
            };
            study::run(&loaded, &scenario, &out, &options, &INTERRUPTED)
        }
        Command::Mc(args) => mc::dispatch(args, &INTERRUPTED),
        Command::Report {
            dirs,
            out,
            quiet,
            force,
        } => report::command(&dirs, &out, quiet, force),
        Command::Tune(args) => tune::dispatch(*args, &INTERRUPTED),
        Command::Fmu {
            scenario,
            part,
            controller,
            out,
            quiet,
        } => {
            let controller = match (part, controller) {
                (FmuPart::Plant, Some(law)) => {
                    return Err(Failure::input(format!(
                        "--controller {}: the plant FMU has no controller (its inputs are the command of one, e.g. a controller FMU); omit --controller, or use --part closed-loop or --part controller",
                        law.kind().name()
                    )));
                }
                (_, law) => law.unwrap_or(Law::Adrc).kind(),
            };
            fmu::command(&scenario, part.part(), controller, &out, quiet)
        }
        Command::Validate { file } => {
            let s = load_scenario(&file)?;
            println!(
                "{file}: valid scenario `{}` ({} s at h = {} s, {} samples, trajectory {})",
                s.name,
                s.simulation.duration,
                s.simulation.step,
                s.simulation.last_sample() + 1,
                study::trajectory_kind(&s)
            );
            let estimate = auvtrack_sim::disk::OutputEstimate::of(&s, 2);
            if estimate.too_large() {
                println!(
                    "note: `auvtrack run` refuses this scenario without --allow-large: {}",
                    auvtrack_sim::disk::TooLarge(estimate)
                );
            }
            Ok(0)
        }
        Command::Scenario {
            action: ScenarioAction::List,
        } => {
            for (name, text) in BUILTIN {
                let s = Scenario::from_toml(text, name).map_err(Failure::input)?;
                println!("{name:<16} {}", s.description);
            }
            Ok(0)
        }
        Command::Scenario {
            action: ScenarioAction::Show { name },
        } => {
            print!("{}", Scenario::builtin_text(&name).map_err(Failure::input)?);
            Ok(0)
        }
        Command::Scenario {
            action:
                ScenarioAction::Draw {
                    scenario,
                    seed,
                    run,
                    out,
                },
        } => draw(&scenario, seed, run, out.as_deref()),
    }
}

/// `auvtrack scenario draw`: run `run` of the campaign of `source` seeded
/// `seed`, as a plain scenario file (printed, or written to `out`, which
/// must not exist: nothing is replaced).
fn draw(source: &str, seed: u64, run: u64, out: Option<&std::path::Path>) -> Result<u8, Failure> {
    let scenario = load_scenario(source)?;
    let drawn = scenario.draw(seed, run).map_err(Failure::input)?;
    let text = format!(
        "# Run {run} of the campaign of `{}` seeded {seed} (auvtrack scenario draw).\n{}",
        scenario.name,
        drawn.to_toml()
    );
    match out {
        None => print!("{text}"),
        Some(path) => {
            use std::io::Write;
            let mut file = std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(path)
                .map_err(|e| Failure::input(format!("--out {}: {e}", path.display())))?;
            file.write_all(text.as_bytes())
                .map_err(|e| Failure::input(format!("--out {}: {e}", path.display())))?;
        }
    }
    Ok(0)
}
