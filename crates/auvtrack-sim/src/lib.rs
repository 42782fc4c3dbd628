//! # auvtrack-sim
//!
//! Running auvtrack studies: the scenario layer (TOML ⇄ typed, validated
//! [`Scenario`]), the sampled-data [`runner`], the metrics of spec L and
//! the recorders (CSV, in-memory traces) with an atomic output folder.
//! The mathematics lives in `auvtrack-core`; nothing here recomputes physics.
#![warn(missing_docs)]

pub mod error;
pub mod keys;
pub mod metrics;
pub mod record;
pub mod runner;
pub mod scenario;
mod validate;

pub use error::{Problem, ScenarioError};
pub use metrics::{MetricValue, Metrics, MetricsRecorder};
pub use runner::{ControllerKind, EndReason, RunError, RunOutcome, run};
pub use scenario::Scenario;
