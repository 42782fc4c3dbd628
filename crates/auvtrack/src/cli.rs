//! The command line: every clap type of `auvtrack`, and nothing else.

use std::path::PathBuf;

use auvtrack_sim::montecarlo::Shard;
use auvtrack_sim::tune::{Objective, TunedKey};
use auvtrack_sim::{ControllerKind, Scenario};
use clap::{Args, Parser, Subcommand, ValueEnum};

/// `auvtrack`.
#[derive(Parser)]
#[command(
    name = "auvtrack",
    version,
    about = "3-D trajectory tracking of underactuated AUVs: backstepping ADRC with a time-varying barrier vs backstepping SMC"
)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand)]
pub(crate) enum Command {
    /// Simulate a scenario with one or both controllers and write CSV traces, metrics, figures and a manifest.
    Run {
        /// Scenario file path or built-in name (see `auvtrack scenario list`).
        #[arg(default_value = "paper")]
        scenario: String,
        /// Output folder [default: runs/NAME, NAME = the scenario's name].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Which controller(s) to simulate.
        #[arg(long, value_enum, default_value_t = Which::All)]
        controller: Which,
        #[command(flatten)]
        flags: OutputFlags,
    },
    /// Monte Carlo campaign over the draws of the scenario's montecarlo table, both controllers per run; `mc merge` combines shards.
    Mc(McArgs),
    /// Build one self-contained HTML report of one or more output folders (runs compared side by side).
    Report {
        /// Output folders of `auvtrack run` or `auvtrack mc`.
        #[arg(required = true, value_name = "DIR")]
        dirs: Vec<PathBuf>,
        /// The HTML file to write (never inside an auvtrack output folder).
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
        /// Replace an existing FILE that is not an auvtrack report (never a file of an output folder).
        #[arg(long)]
        force: bool,
    },
    /// Tune numeric scenario keys (gains, guidance options) with CMA-ES to minimise a campaign objective on common random numbers; validates on fresh draws.
    Tune(Box<TuneArgs>),
    /// Write an FMI 2.0 co-simulation FMU of a scenario: its closed loop, its controller or its plant (docs/fmu.md).
    Fmu {
        /// Scenario file path or built-in name (see `auvtrack scenario list`).
        #[arg(default_value = "paper")]
        scenario: String,
        /// Which part of the closed loop the FMU is.
        #[arg(long, value_enum)]
        part: FmuPart,
        /// The controller of the closed-loop and controller parts [default: adrc]; refused with `--part plant`, which has no controller.
        #[arg(long, value_enum)]
        controller: Option<Law>,
        /// The .fmu file to write (never inside an auvtrack output folder); an existing FILE is replaced only when it is an FMU auvtrack wrote (never another file or a symbolic link).
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
    },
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
pub(crate) struct OutputFlags {
    /// Skip the figures and the report.
    #[arg(long)]
    pub no_plots: bool,
    /// Skip report.html.
    #[arg(long)]
    pub no_report: bool,
    /// Print nothing on stdout and no progress bar; stderr still gets errors, warnings, notes (where the outputs went, leftovers kept) and why a run ended early or was interrupted.
    #[arg(long)]
    pub quiet: bool,
    /// Replace an output folder that holds another command's or scenario's results, or auvtrack files changed since (never files auvtrack did not write).
    #[arg(long)]
    pub force: bool,
    /// Write outputs estimated above the 2 GB limit.
    #[arg(long)]
    pub allow_large: bool,
}

/// `auvtrack scenario …`.
#[derive(Subcommand)]
pub(crate) enum ScenarioAction {
    /// List the built-in scenarios.
    List,
    /// Print a built-in scenario as TOML (save it, edit it, run it).
    Show {
        /// Built-in name.
        name: String,
    },
    /// Write run I of the campaign seeded S (every drawn value and the run's sensor seed) as a plain scenario file: running it alone gives row I of that campaign.
    Draw {
        /// Scenario file path or built-in name (with a `[montecarlo]` table; without one, only the sensor seed is the run's).
        scenario: String,
        /// Campaign seed S.
        #[arg(long)]
        seed: u64,
        /// Run index I.
        #[arg(long)]
        run: u64,
        /// Write the scenario to FILE (refused if FILE exists) [default: print it].
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
    },
}

/// `auvtrack fmu --part` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum FmuPart {
    /// The whole simulation: no inputs; outputs the true state, reference, errors, kb, applied inputs, end_code.
    ClosedLoop,
    /// The built-in controller: inputs the measured state, outputs its command.
    Controller,
    /// The vehicle with disturbances, current and actuators: inputs the command, outputs the true state.
    Plant,
}

impl FmuPart {
    /// The part.
    pub fn part(self) -> auvtrack_fmu::Part {
        match self {
            Self::ClosedLoop => auvtrack_fmu::Part::ClosedLoop,
            Self::Controller => auvtrack_fmu::Part::Controller,
            Self::Plant => auvtrack_fmu::Part::Plant,
        }
    }
}

/// `auvtrack fmu --controller` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum Law {
    /// Backstepping ADRC with the time-varying BLF.
    Adrc,
    /// Backstepping sliding-mode comparator.
    Smc,
}

impl Law {
    /// The controller.
    pub fn kind(self) -> ControllerKind {
        match self {
            Self::Adrc => ControllerKind::Adrc,
            Self::Smc => ControllerKind::Smc,
        }
    }
}

/// `--controller` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum Which {
    /// Backstepping ADRC with the time-varying BLF.
    Adrc,
    /// Backstepping sliding-mode comparator.
    Smc,
    /// Both, on the identical plant, disturbance and initial state.
    Both,
    /// REMUS 100's ALOS path following (scenarios with `[controller.alos]`).
    Alos,
    /// Every controller the scenario runs (ALOS, ADRC and SMC with
    /// `[controller.alos]`, else ADRC and SMC, or the open-loop schedule).
    All,
}

impl Which {
    /// The runs of `scenario` this choice asks for, in report order: an
    /// open-loop scenario runs its schedule only (`all`, the default, and
    /// `both` mean that) and refuses the others; `alos` needs
    /// `[controller.alos]`; the error is the message.
    pub fn kinds(self, scenario: &Scenario) -> Result<Vec<ControllerKind>, String> {
        let name = self.to_possible_value().map(|v| v.get_name().to_string());
        let name = name.unwrap_or_default();
        if scenario.is_open_loop() {
            return match self {
                Which::Both | Which::All => Ok(ControllerKind::of(scenario).to_vec()),
                Which::Adrc | Which::Smc | Which::Alos => Err(format!(
                    "--controller {name}: scenario `{}` is open loop (controller.kind = \"open_loop\") and runs its schedule only; omit --controller",
                    scenario.name
                )),
            };
        }
        Ok(match self {
            Which::Adrc => vec![ControllerKind::Adrc],
            Which::Smc => vec![ControllerKind::Smc],
            Which::Both => ControllerKind::BOTH.to_vec(),
            Which::All => ControllerKind::of(scenario).to_vec(),
            Which::Alos => {
                if !ControllerKind::of(scenario).contains(&ControllerKind::Alos) {
                    return Err(format!(
                        "--controller alos: scenario `{}` has no [controller.alos] (REMUS 100 on a waypoint path); use adrc, smc, both or all",
                        scenario.name
                    ));
                }
                vec![ControllerKind::Alos]
            }
        })
    }
}

/// Arguments of `auvtrack mc`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub(crate) struct McArgs {
    #[command(subcommand)]
    pub action: Option<McAction>,
    /// Scenario file path or built-in name with a `[montecarlo]` table (e.g. `paper-mc`).
    #[arg(required = true)]
    pub scenario: Option<String>,
    /// Runs N of the whole campaign (run indices 0 … N − 1).
    #[arg(long, required = true, value_parser = clap::value_parser!(u64).range(1..))]
    pub runs: Option<u64>,
    /// Campaign seed S: run i draws from the ChaCha8 stream (S, i).
    #[arg(long, required = true)]
    pub seed: Option<u64>,
    /// Worker threads [default: one per core].
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub jobs: Option<usize>,
    /// Run only share K of M of the run indices (run i belongs to (i mod M) + 1; a share without runs, K > N, is refused); combine with `mc merge`.
    #[arg(long, value_name = "K/M")]
    pub shard: Option<Shard>,
    /// Output folder [default: runs/NAME-mc, with a shard runs/NAME-mc-shard-K-of-M].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the CSV traces (every `simulation.decimation`-th sample, as
    /// `run` writes them) of the runs with index below K.
    #[arg(long, value_name = "K", default_value_t = 0)]
    pub keep_traces: u64,
    #[command(flatten)]
    pub flags: OutputFlags,
}

/// `auvtrack mc merge`.
#[derive(Subcommand)]
pub(crate) enum McAction {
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

/// Arguments of `auvtrack tune`.
#[derive(Args)]
pub(crate) struct TuneArgs {
    /// Scenario file path or built-in name; its `[montecarlo]` table supplies the draws (none: one nominal run).
    pub scenario: String,
    /// A key to tune and its range, KEY=LO..HI (key paths as in `[montecarlo]`, e.g. controller.gains.k1=0.1..1.0); repeat for more keys.
    #[arg(long = "param", value_name = "KEY=LO..HI", required = true)]
    pub params: Vec<TunedKey>,
    /// Search these keys (given with --param) on a logarithmic scale.
    #[arg(long = "log-scale", value_name = "KEY", num_args = 1..)]
    pub log_scale: Vec<String>,
    /// Draws N per candidate: every candidate is simulated on runs 0 … N − 1 of the campaign seed S.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub runs: u64,
    /// Seed S of the tuning draws and of CMA-ES; the validation uses S + 1, the re-evaluation of the best candidates S + 2 (so S ≤ 2^64 − 3).
    #[arg(long)]
    pub seed: u64,
    /// Evaluations in all (the starting values' included); the tuner uses all of them.
    #[arg(long, default_value_t = 300, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub budget: usize,
    /// The controller tuned (only it is simulated).
    #[arg(long, value_enum, default_value_t = Tuned::Adrc)]
    pub controller: Tuned,
    /// `robust-rmse` (p90 over runs of RMSE |e|) or `mean-rmse`; every failure outweighs any finished cost.
    #[arg(long, default_value = "robust-rmse")]
    pub objective: Objective,
    /// Add W × mean ∫(|τu| + |τq| + |τr|) dt of the runs that did not fail to the cost.
    #[arg(long, value_name = "W", default_value_t = 0.0)]
    pub effort_weight: f64,
    /// Add W × mean time at an actuator limit per run (seconds: the sat_time_* metrics, REMUS 100's fin stops included) of the runs that did not fail to the cost; < 0 is refused.
    #[arg(
        long,
        value_name = "W",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub saturation_weight: f64,
    /// Worker threads [default: one per core].
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub jobs: Option<usize>,
    /// Simulated time of the tuning runs, in seconds [default: the scenario's]; the validation runs the full duration.
    #[arg(long, value_name = "SECONDS")]
    pub duration: Option<f64>,
    /// Output folder [default: runs/NAME-tune].
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub flags: OutputFlags,
}

/// `--controller` values of `tune`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum Tuned {
    /// Backstepping ADRC.
    Adrc,
    /// Backstepping SMC.
    Smc,
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::Cli;

    /// The Markdown pages whose ```sh blocks hold `auvtrack` commands:
    /// README.md and every page of the book (`docs/book/src`).
    fn documentation() -> Vec<(std::path::PathBuf, String)> {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let mut pages = vec![root.join("README.md")];
        let mut folders = vec![root.join("docs/book/src")];
        while let Some(folder) = folders.pop() {
            for entry in std::fs::read_dir(&folder).unwrap() {
                let path = entry.unwrap().path();
                if path.is_dir() {
                    folders.push(path);
                } else if path.extension().is_some_and(|e| e == "md") {
                    pages.push(path);
                }
            }
        }
        pages.sort();
        pages
            .into_iter()
            .map(|p| {
                let text = std::fs::read_to_string(&p).unwrap();
                (p, text)
            })
            .collect()
    }

    /// The `auvtrack` command lines of a page's ```sh blocks that are
    /// not marked `<!-- not run… -->` on the line before the fence (an
    /// install, a cluster job, a synopsis); `cargo run --release --` is
    /// `auvtrack`, continuation lines are joined, comments dropped.
    fn page_commands(readme: &str) -> Vec<String> {
        let mut commands = Vec::new();
        let mut previous = "";
        let mut lines = readme.lines();
        while let Some(line) = lines.next() {
            let marked = previous.trim_start().starts_with("<!-- not run");
            previous = line;
            if line.trim() != "```sh" {
                continue;
            }
            let mut block = String::new();
            for body in lines.by_ref() {
                if body.trim() == "```" {
                    break;
                }
                let code = body.split(" #").next().unwrap_or("").trim_end();
                match code.strip_suffix('\\') {
                    Some(cont) => block.push_str(cont),
                    None => {
                        block.push_str(code);
                        block.push('\n');
                    }
                }
            }
            if marked {
                continue;
            }
            for command in block.lines() {
                let command = command.trim();
                if let Some(args) = command.strip_prefix("cargo run --release --") {
                    commands.push(format!("auvtrack {}", args.trim()));
                } else if command.starts_with("auvtrack ") {
                    commands.push(command.to_string());
                }
            }
        }
        commands
    }

    #[test]
    fn the_readmes_and_the_books_commands_parse() {
        let mut total = 0;
        for (page, text) in documentation() {
            let commands = page_commands(&text);
            if page.ends_with("README.md") {
                assert!(
                    commands.contains(&"auvtrack run".to_string()),
                    "README.md lost `cargo run --release -- run`: {commands:?}"
                );
            }
            total += commands.len();
            for command in &commands {
                if let Err(e) = Cli::try_parse_from(command.split_whitespace()) {
                    panic!("{}: `{command}` does not parse: {e}", page.display());
                }
            }
        }
        assert!(
            total >= 6,
            "only {total} commands found: the scan is broken"
        );
    }
}
