//! # auvtrack-study
//!
//! The application layer of auvtrack: every output folder and the
//! workflows that fill them, for the command line and the Python bindings
//! alike. Writing a study run's folder ([`study`]), a campaign's or a
//! merge's ([`campaign`]) and a tuning's ([`tuning`]) — data, `README.md`,
//! figures and `report.html` — is one call each. The engine (scenarios,
//! the loop, recorders, metrics, the campaign and tuning engines, the
//! folder safety rules) is `auvtrack-sim`'s; the drawing `auvtrack-plot`'s.
//!
//! Layers, one way: [`report`] ← [`output`] ← [`figures`] ← [`study`],
//! [`campaign`], [`tuning`].
#![warn(missing_docs)]

pub mod campaign;
pub mod figures;
pub mod output;
pub mod report;
pub mod study;
pub mod tuning;

pub use output::{ControllerRun, FigureReport, Manifest, Options, Sealed, Status, WriteError};
