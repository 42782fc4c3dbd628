//! # auvtrack-sim
//!
//! Running auvtrack studies: the scenario layer (TOML ⇄ typed, validated
//! [`Scenario`]), the sampled-data [`runner`], the metrics of docs/model.md §19 and
//! the recorders (CSV, in-memory traces) with an atomic output folder, and
//! Monte Carlo campaigns ([`montecarlo`]: distributions over scenario keys,
//! per-run ChaCha8 streams, parallel runs, statistics, shards and merge).
//! The mathematics lives in `auvtrack-core`; nothing here recomputes physics.
#![warn(missing_docs)]

pub mod actuator;
pub mod disk;
mod distribution;
pub mod ending;
pub mod error;
pub mod folder;
mod keypath;
pub mod keys;
mod load;
mod locate;
pub mod metrics;
pub mod montecarlo;
pub mod open_loop;
pub mod plausible;
pub mod record;
pub mod runner;
pub mod scenario;
pub mod sensor;
pub mod simulation;
pub mod tracking_env;
pub mod tune;
pub mod user_plant;
mod validate;

pub use error::{Problem, ScenarioError};
pub use load::{MAX_FILE_BYTES, read_scenario_file};
pub use metrics::{MetricValue, Metrics, MetricsRecorder};
pub use runner::{
    ControllerKind, EndReason, LoopController, RunError, RunOutcome, ScenarioSimulation, run,
    scenario_simulation, simulation_for, simulation_on,
};
pub use scenario::Scenario;
pub use simulation::{
    Frame, Layout, Outcome, Recorder, Simulation, StepError, StepInput, UnknownEndReason,
};
pub use validate::angles_as_given;
