//! # auvtrack-plot
//!
//! The paper's figure set (`docs/model.md` §20) drawn from recorded runs
//! given as named columns ([`Trace`]: the CSV column names of §21, e.g. `t`,
//! `x`, `xe`, `kb`, `Du_hat`), as PNG and SVG files with an embedded DejaVu
//! Sans font, so no system fonts or font libraries are needed. A figure or
//! panel whose columns a run lacks (an open-loop run has no `kb`, D̂ or TD
//! columns) leaves that run out; a figure no run can fill is not written.
//! Extra columns are ignored unless a figure knows them.
//!
//! | file (`.png` and `.svg`) | what it shows | columns |
//! |---|---|---|
//! | `trajectory_3d` | reference and each controller's path in 3-D, depth drawn downwards, waypoints, where a run ended early (1) | `x y z`, `xd yd zd` |
//! | `trajectory_xy` | the same seen from above as a chart: north (x) up, east (y) right (1) | as above |
//! | `trajectory_xz` | the same seen from the side (x–depth) (1) | as above |
//! | `position_errors` | body-frame xe, ye, ze with the ±kb(t) band, and \|e\|/kb(t) (2) | `xe ye ze kb` |
//! | `position_errors_steady` | the same for t ≥ 20 s, linear and logarithmic (2) | as above |
//! | `velocity_errors` | ũ, q̃, r̃, the virtual errors θ̃, ψ̃ and the attitude errors θ − θd, ψ − ψd; each with a 0–10 s transient panel (3) | `u q r ud_td qd_td rd_td theta psi theta_d psi_d theta_star psie_star` |
//! | `controls` | τu, τq, τr applied, and commanded (dashed) when recorded; a 0–10 s transient panel (5) | `tau_u tau_q tau_r`, `tau_u_cmd …` |
//! | `disturbances` | the five total disturbances D, their RLESO estimates D̂ and the estimation error \|D̂ − D\| (6) | `Du … Dr`, `Du_hat … Dr_hat` |
//! | `td_outputs` | TD v1 against u_d, q_d, r_d and the v2 derivative outputs, each with a transient panel (7) | `ud qd rd ud_td … drd_td` |
//! | `roll_actuators` | roll, roll rate and the fin and propeller states of a 6-DOF vehicle | `phi p delta_r delta_s n`, commands `*_cmd` |
//!
//! In every time-series panel the first run is drawn over the later ones
//! (the ADRC over the SMC's chattering). Every time axis marks the
//! [`FigureOptions::events`] (tagged E1, E2, …
//! above the plot, explained under the figure title) and the time and
//! reason of each run's early end ([`Trace::ended_early`]).
//!
//! [`write_campaign_figures`] draws a Monte Carlo campaign's figures
//! (`mc_metrics`, `mc_envelope`; see [`MC_FIGURE_NAMES`]).
//!
//! [`report`] builds the interactive `report.html` of finished output
//! folders (one, or several compared).
//!
//! [`write_figures`] takes one or more labelled runs (typically "ADRC" and
//! "SMC") and writes the set. The figures are first described as plain
//! data (panels of lines, see `figure`), then drawn by one renderer for
//! both back ends, so every panel of every figure is drawn by the same code.

#![warn(missing_docs)]

mod error;
mod figure;
mod figures;
mod font;
mod montecarlo;
mod render;
pub mod report;
mod trace;
mod tuning;

use std::path::{Path, PathBuf};

pub use error::PlotError;
pub use montecarlo::{
    CampaignSeries, EnvelopeSample, LOG_SPAN, MC_FIGURE_NAMES, MetricPanel, write_campaign_figures,
};
pub use trace::{RunEnd, Trace};
pub use tuning::{TUNE_FIGURE_NAME, TunedPath, write_tuning_figure};

/// The base names of the figures [`write_figures`] can write, in order;
/// each is written as `NAME.png` and `NAME.svg` when the runs have its
/// columns (the first nine for every closed-loop run of auvtrack's
/// controllers, `roll_actuators` only for a vehicle that records roll and
/// actuator states).
pub const FIGURE_NAMES: [&str; 10] = [
    "trajectory_3d",
    "trajectory_xy",
    "trajectory_xz",
    "position_errors",
    "position_errors_steady",
    "velocity_errors",
    "controls",
    "disturbances",
    "td_outputs",
    "roll_actuators",
];

/// Write the figure set ([`FIGURE_NAMES`], those the runs have columns
/// for) for `runs` into `dir` (created if missing) and return the paths
/// written, PNG before SVG per figure, in the order of [`FIGURE_NAMES`].
///
/// Every figure works with one run as well as with several. Runs with
/// non-finite values (a diverged simulation) are drawn up to where they are
/// finite. Errors: no runs, a run without samples, a directory or file that
/// cannot be written.
pub fn write_figures(dir: &Path, runs: &[Trace]) -> Result<Vec<PathBuf>, PlotError> {
    write_figures_with(dir, runs, &FigureOptions::default())
}

/// What the figure set shows beyond the recorded columns.
#[derive(Clone, Debug, Default)]
pub struct FigureOptions {
    /// Events (time \[s\], label) marked on every time axis by a dashed
    /// vertical line tagged E1, E2, … (in this order) above the plot; the
    /// labels are listed under the figure title. E.g. actuator fault onsets.
    pub events: Vec<(f64, String)>,
    /// Waypoints (world x, y, z \[m\], z down) drawn on the trajectory views.
    pub waypoints: Vec<[f64; 3]>,
    /// Start of the steady-state window of `position_errors_steady` \[s\]:
    /// the scenario's `metrics.steady_after`; `None` is the paper's 20 s.
    pub steady_after: Option<f64>,
    /// Limits of the inputs, drawn as dashed lines on their panels of
    /// `controls` and `roll_actuators` (whose axes then reach them).
    pub limits: Vec<InputLimit>,
}

/// The range an input is held in by its actuator: `[lo, hi]` in the unit
/// of its CSV column (N, N·m, rad, rpm).
#[derive(Clone, Debug, PartialEq)]
pub struct InputLimit {
    /// The CSV column of the applied input (`tau_u`, `delta_s`, `n`, …).
    pub column: String,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// [`write_figures`] with [`FigureOptions`].
pub fn write_figures_with(
    dir: &Path,
    runs: &[Trace],
    options: &FigureOptions,
) -> Result<Vec<PathBuf>, PlotError> {
    if runs.is_empty() {
        return Err(PlotError::NoRuns {
            dir: dir.to_path_buf(),
        });
    }
    if let Some(run) = runs.iter().find(|run| run.is_empty()) {
        return Err(PlotError::EmptyRun {
            label: run.label().to_string(),
            dir: dir.to_path_buf(),
        });
    }
    crate::render::prepare_dir(dir)?;
    let figures = figures::all(runs, options);
    debug_assert!(
        figures
            .iter()
            .map(|f| FIGURE_NAMES.iter().position(|n| *n == f.name))
            .is_sorted(),
        "figures in the order of FIGURE_NAMES"
    );
    render::write_all(dir, &figures)
}
