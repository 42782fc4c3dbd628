//! `auvtrack run`: the study's folder is written by
//! `auvtrack_study::study`; this module prints its ends, warnings and
//! the comparison.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use auvtrack_sim::scenario::TrajectorySpec;
use auvtrack_sim::{ControllerKind, Metrics, Scenario};
use auvtrack_study::study;

use crate::failure::Failure;
use crate::table::print_comparison;

/// What `auvtrack run` was asked to do.
pub struct Options {
    /// Controllers to simulate, in report order.
    pub kinds: Vec<ControllerKind>,
    /// How the folder is written.
    pub folder: auvtrack_study::Options,
    /// Print nothing but errors.
    pub quiet: bool,
}

/// The `kind` name of the scenario's trajectory.
pub fn trajectory_kind(s: &Scenario) -> &'static str {
    match s.trajectory {
        TrajectorySpec::Helix(_) => "helix",
        TrajectorySpec::Line(_) => "line",
        TrajectorySpec::Waypoints(_) => "waypoints",
    }
}

/// Run the study and write every output; returns the exit code.
pub fn run(
    scenario: &Scenario,
    source: &str,
    out_path: &Path,
    options: &Options,
    interrupt: &AtomicBool,
) -> Result<u8, Failure> {
    let done = study::run(
        scenario,
        source,
        out_path,
        &options.kinds,
        options.folder,
        interrupt,
    )
    .map_err(Failure::input)?;
    if let Some(note) = &done.folder.note {
        eprintln!("note: {note}");
    }
    for r in &done.runs {
        if r.outcome.end.is_early() {
            eprintln!(
                "{}: run ended early — {}",
                r.controller.label(),
                r.outcome.detail
            );
        }
        for warning in r.warnings(scenario) {
            eprintln!("warning: {warning}");
        }
    }
    if !options.quiet {
        let table: Vec<(ControllerKind, &Metrics)> = done
            .runs
            .iter()
            .filter_map(|r| r.kind().map(|kind| (kind, &r.metrics)))
            .collect();
        print_comparison(scenario, &table);
        println!("outputs written to {}", done.folder.target.display());
    }
    if let Some(message) = done.folder.failure() {
        return Err(Failure { code: 2, message });
    }
    Ok(done.folder.status.exit_code())
}
