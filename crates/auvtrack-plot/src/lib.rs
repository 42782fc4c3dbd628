//! # auvtrack-plot
//!
//! The paper's figure set (spec M.1) drawn from recorded closed-loop samples
//! ([`auvtrack_core::Sample`], one per recorded control step), as
//! PNG and SVG files with an embedded DejaVu Sans font, so no system fonts or
//! font libraries are needed.
//!
//! | file (`.png` and `.svg`) | what it shows (spec M.1 item) |
//! |---|---|
//! | `trajectory_3d` | reference helix and each controller's path in 3-D, depth drawn downwards (1) |
//! | `trajectory_xy` | the same seen from above (x–y) (1) |
//! | `trajectory_xz` | the same seen from the side (x–depth) (1) |
//! | `position_errors` | body-frame xe, ye, ze with the ±kb(t) band, and \|e\|/kb(t) (2) |
//! | `position_errors_steady` | the same for t ≥ 20 s, linear and logarithmic (2) |
//! | `velocity_errors` | ũ, q̃, r̃, the virtual errors θ̃, ψ̃ and the attitude errors θ − θd, ψ − ψd (3) |
//! | `controls` | τu, τq, τr applied, and commanded (dashed) when actuators are modelled (5) |
//! | `disturbances` | the five total disturbances D and their RLESO estimates D̂ (6) |
//! | `td_outputs` | TD v1 against u_d, q_d, r_d and the v2 derivative outputs (7) |
//!
//! [`write_campaign_figures`] draws a Monte Carlo campaign's figures
//! (`mc_metrics`, `mc_envelope`; see [`MC_FIGURE_NAMES`]).
//!
//! [`write_figures`] takes one or more labelled runs (typically "ADRC" and
//! "SMC") and writes the whole set. The figures are first described as plain
//! data (panels of lines, see `figure`), then drawn by one renderer for
//! both back ends, so every panel of every figure is drawn by the same code.

#![warn(missing_docs)]

mod error;
mod figure;
mod figures;
mod font;
mod montecarlo;
mod render;
mod tuning;

use std::path::{Path, PathBuf};

use auvtrack_core::Sample;

pub use error::PlotError;
pub use montecarlo::{
    CampaignSeries, EnvelopeSample, LOG_SPAN, MC_FIGURE_NAMES, MetricPanel, write_campaign_figures,
};
pub use tuning::{TUNE_FIGURE_NAME, TunedPath, write_tuning_figure};

/// One labelled closed-loop run to plot.
#[derive(Clone, Copy, Debug)]
pub struct Series<'a> {
    /// Legend label of the run, e.g. `"ADRC"` or `"SMC"`.
    pub label: &'a str,
    /// The recorded samples in time order (typically one every 0.1 s).
    pub samples: &'a [Sample],
}

/// The base names of the figures [`write_figures`] writes, in order; each is
/// written as `NAME.png` and `NAME.svg`.
pub const FIGURE_NAMES: [&str; 9] = [
    "trajectory_3d",
    "trajectory_xy",
    "trajectory_xz",
    "position_errors",
    "position_errors_steady",
    "velocity_errors",
    "controls",
    "disturbances",
    "td_outputs",
];

/// Write the figure set ([`FIGURE_NAMES`]) for `runs` into `dir` (created
/// if missing) and return the paths written, PNG before SVG per figure.
///
/// Every figure works with one run as well as with several. Runs with
/// non-finite values (a diverged simulation) are drawn up to where they are
/// finite. Errors: no runs, a run without samples, a directory or file that
/// cannot be written.
pub fn write_figures(dir: &Path, runs: &[Series<'_>]) -> Result<Vec<PathBuf>, PlotError> {
    write_figures_with(dir, runs, &FigureOptions::default())
}

/// What the figure set shows beyond the paper's figures (issue 4).
#[derive(Clone, Debug, Default)]
pub struct FigureOptions {
    /// Events (time \[s\], label) marked with a labelled vertical line on
    /// every time axis, e.g. actuator fault onsets.
    pub events: Vec<(f64, String)>,
    /// Draw the controller's commanded inputs (dashed) beside the applied
    /// ones in `controls` (when actuators limit or alter the command).
    pub commanded: bool,
}

/// [`write_figures`] with [`FigureOptions`].
pub fn write_figures_with(
    dir: &Path,
    runs: &[Series<'_>],
    options: &FigureOptions,
) -> Result<Vec<PathBuf>, PlotError> {
    if runs.is_empty() {
        return Err(PlotError::NoRuns {
            dir: dir.to_path_buf(),
        });
    }
    if let Some(run) = runs.iter().find(|run| run.samples.is_empty()) {
        return Err(PlotError::EmptyRun {
            label: run.label.to_string(),
            dir: dir.to_path_buf(),
        });
    }
    font::register(dir)?;
    std::fs::create_dir_all(dir).map_err(|source| PlotError::CreateDir {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut figures = figures::all(runs, options.commanded);
    for figure in &mut figures {
        for panel in figure.rows.iter_mut().flatten() {
            if let figure::Panel::Plane(plot) = panel {
                if plot.is_time_series() {
                    plot.markers.clone_from(&options.events);
                }
            }
        }
    }
    debug_assert_eq!(
        figures.iter().map(|f| f.name).collect::<Vec<_>>(),
        FIGURE_NAMES
    );
    render::write_all(dir, &figures)
}
