//! `auvtrack`: the command-line program.
//!
//! Exit codes: 0 all runs finished; 1 a run ended early (divergence, pitch
//! limit, barrier lost — everything computed is still written); 2 bad input
//! (scenario, flags, output folder); 130 interrupted by Ctrl-C / SIGTERM.

mod figures;
mod mc;
mod study;
mod table;
mod tune;

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use auvtrack_sim::ControllerKind;
use auvtrack_sim::scenario::{BUILTIN, Scenario};
use clap::{Args, Parser, Subcommand, ValueEnum};

/// Set by the Ctrl-C / SIGTERM handler; runs stop after their current sample.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

#[derive(Parser)]
#[command(
    name = "auvtrack",
    version,
    about = "3-D trajectory tracking of underactuated AUVs: backstepping ADRC with a time-varying barrier vs backstepping SMC"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a scenario with one or both controllers and write CSV traces, metrics, figures and a manifest.
    Run {
        /// Scenario file path or built-in name (see `auvtrack scenario list`).
        #[arg(default_value = "paper")]
        scenario: String,
        /// Output folder [default: runs/NAME, NAME = the scenario's name].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Which controller(s) to simulate.
        #[arg(long, value_enum, default_value_t = Which::Both)]
        controller: Which,
        #[command(flatten)]
        flags: OutputFlags,
    },
    /// Monte Carlo campaign over the draws of the scenario's montecarlo table, both controllers per run; `mc merge` combines shards.
    Mc(mc::McArgs),
    /// Tune numeric scenario keys (gains, guidance options) with CMA-ES to minimise a campaign objective on common random numbers; validates on fresh draws.
    Tune(Box<tune::TuneArgs>),
    /// Check a scenario file without running it.
    Validate {
        /// Scenario file path or built-in name.
        file: String,
    },
    /// List or print the built-in scenarios.
    Scenario {
        #[command(subcommand)]
        action: ScenarioAction,
    },
}

/// The flags of every command that writes an output folder.
#[derive(Args, Clone, Copy, Debug)]
struct OutputFlags {
    /// Skip the figures.
    #[arg(long)]
    no_plots: bool,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
    /// Replace the output folder even if it holds files that are not an auvtrack run, or a run of another scenario; write CSV traces estimated above 2 GB.
    #[arg(long)]
    force: bool,
}

#[derive(Subcommand)]
enum ScenarioAction {
    /// List the built-in scenarios.
    List,
    /// Print a built-in scenario as TOML (save it, edit it, run it).
    Show {
        /// Built-in name.
        name: String,
    },
}

/// `--controller` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Which {
    /// Backstepping ADRC with the time-varying BLF.
    Adrc,
    /// Backstepping sliding-mode comparator.
    Smc,
    /// Both, on the identical plant, disturbance and initial state.
    Both,
}

impl Which {
    fn kinds(self) -> Vec<ControllerKind> {
        match self {
            Which::Adrc => vec![ControllerKind::Adrc],
            Which::Smc => vec![ControllerKind::Smc],
            Which::Both => ControllerKind::BOTH.to_vec(),
        }
    }
}

/// A failure with its exit code.
struct Failure {
    code: u8,
    message: String,
}

impl Failure {
    fn input(e: impl std::fmt::Display) -> Self {
        Self {
            code: 2,
            message: e.to_string(),
        }
    }
}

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
        Ok(code) => ExitCode::from(code),
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

fn dispatch(command: Command) -> Result<u8, Failure> {
    match command {
        Command::Run {
            scenario,
            out,
            controller,
            flags,
        } => {
            let loaded = Scenario::load(&scenario).map_err(Failure::input)?;
            let out = out.unwrap_or_else(|| PathBuf::from("runs").join(&loaded.name));
            let options = study::Options {
                kinds: controller.kinds(),
                plots: !flags.no_plots,
                force: flags.force,
                quiet: flags.quiet,
            };
            study::run(&loaded, &scenario, &out, &options, &INTERRUPTED)
        }
        Command::Mc(args) => mc::dispatch(args, &INTERRUPTED),
        Command::Tune(args) => tune::dispatch(*args, &INTERRUPTED),
        Command::Validate { file } => {
            let s = Scenario::load(&file).map_err(Failure::input)?;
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
                    "note: `auvtrack run` refuses this scenario without --force: {}",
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
    }
}
