//! A tuning's output folder, in one call ([`write()`]): `scenario.toml`,
//! `best.toml`, `history.csv`, `summary.json`, `README.md`, then
//! `manifest.json` and the convergence figure.

use std::path::{Path, PathBuf};

use auvtrack_sim::folder::OutputDir;
use auvtrack_sim::tune::{TuneOutcome, Tuner, Validation};

use crate::figures;
use crate::output::{Sealed, TuningOutputs, TuningPart, WriteError};

/// What a tuning found, to write.
#[derive(Clone, Copy, Debug)]
pub struct Found<'a> {
    /// The tuner (settings, base scenario).
    pub tuner: &'a Tuner,
    /// Its search.
    pub outcome: &'a TuneOutcome,
    /// The validation on fresh draws, when it was made.
    pub validation: Option<&'a Validation>,
    /// The search or the validation was stopped.
    pub interrupted: bool,
}

/// `auvtrack tune`: write what a tuning `found` (the scenario given as
/// `source`) into `out`, prepared before the search, with the
/// convergence figure when `plots`; returns the committed folder
/// ([`Sealed::failure`]: whether the figure failed).
pub fn write(
    out: OutputDir,
    source: &str,
    found: Found<'_>,
    part: TuningPart,
    plots: bool,
) -> Result<Sealed, WriteError> {
    let Found {
        tuner,
        outcome,
        validation,
        interrupted,
    } = found;
    let outputs = TuningOutputs::write(out, source, tuner, outcome, validation)?;
    let mut folder = outputs.finish(tuner, part, interrupted)?;
    if plots {
        let draw = |pages: &Path| figures::into_pages(pages, |dir| figure(dir, tuner, outcome));
        folder.add_pages(draw, false)?;
    }
    Ok(folder)
}

/// The convergence figure: best objective so far and each key's best-so-far value.
fn figure(
    dir: &Path,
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
