//! A study run's output folder, in one call: simulate the built-in
//! controllers writing their CSVs ([`run`], `auvtrack run`), or record
//! runs finished elsewhere ([`save`], `RunResult.save` of the bindings),
//! then `metrics.json`, `README.md`, `manifest.json`, the figures and
//! `report.html`. The same runs give the same files either way.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use auvtrack_sim::folder::{OutputDir, Owner};
use auvtrack_sim::montecarlo::Entrant;
use auvtrack_sim::scenario::TrajectorySpec;
use auvtrack_sim::{ControllerKind, EndReason, Scenario};

use crate::figures;
use crate::output::{ControllerRun, FigureReport, Options, RunOutputs, Sealed, WriteError};

/// A written study: its runs and its committed folder.
#[derive(Debug)]
pub struct Study {
    /// Each controller's run, in the order asked for.
    pub runs: Vec<ControllerRun>,
    /// The committed folder, with its figures and report.
    pub folder: Sealed,
}

/// `auvtrack run`: simulate `kinds` on `scenario` (given as `source`)
/// into the folder `out` with `options`.
pub fn run(
    scenario: &Scenario,
    source: &str,
    out: &Path,
    kinds: &[ControllerKind],
    options: Options,
    interrupt: &AtomicBool,
) -> Result<Study, WriteError> {
    auvtrack_sim::disk::OutputEstimate::of(scenario, kinds.len() as u64)
        .check(options.allow_large)?;
    let mut outputs = start(scenario, source, out, options)?;
    let runs = outputs.simulate(kinds, options.plots, interrupt)?;
    finish(outputs, runs, options)
}

/// The folder of runs of `scenario` (given as `source`) finished
/// elsewhere, each with its CSV's columns: the files [`run`] writes for
/// the same runs (a user controller's under its label). The figures are
/// drawn from the rows [`run`] draws them from
/// ([`auvtrack_sim::record::Columns::figure_rows`]); the returned runs hold
/// those rows.
pub fn save(
    scenario: &Scenario,
    source: &str,
    out: &Path,
    mut runs: Vec<ControllerRun>,
    options: Options,
) -> Result<Study, WriteError> {
    let mut outputs = start(scenario, source, out, options)?;
    outputs.record(&runs)?;
    for r in &mut runs {
        r.columns = r.columns.figure_rows(scenario);
    }
    finish(outputs, runs, options)
}

fn start<'a>(
    scenario: &'a Scenario,
    source: &'a str,
    out: &Path,
    options: Options,
) -> Result<RunOutputs<'a>, WriteError> {
    let owner = Owner::new("run", &scenario.name, source);
    let out = OutputDir::prepare(out, owner, options.force)?;
    RunOutputs::start(out, scenario, source)
}

fn finish(
    outputs: RunOutputs<'_>,
    runs: Vec<ControllerRun>,
    options: Options,
) -> Result<Study, WriteError> {
    let scenario = outputs.scenario();
    let mut folder = outputs.finish(&runs)?;
    if options.plots {
        // A run that ended before its first sample has nothing to draw (its
        // end is in the manifest).
        let drawable: Vec<&ControllerRun> = runs.iter().filter(|r| r.outcome.samples > 0).collect();
        let draw = |pages: &Path| {
            if drawable.is_empty() {
                return FigureReport::default();
            }
            figures::into_pages(pages, |dir| draw_runs(dir, scenario, &drawable))
        };
        folder.add_pages(draw, options.report)?;
    }
    Ok(Study { runs, folder })
}

/// The CSV columns of the reference and of the errors from it. An open-loop
/// run records them against the scenario's trajectory (the default helix
/// unless set) but follows no reference: its figures leave them out, so
/// they show its path and inputs only.
const REFERENCE_COLUMNS: [&str; 9] = {
    use auvtrack_core::columns::*;
    names([XD, YD, ZD, THETA_D, PSI_D, XE, YE, ZE, KB])
};

/// The input limits of the scenario ([`auvtrack_sim::plausible::input_limits`]) for the figures.
fn input_limits(scenario: &Scenario) -> Vec<auvtrack_plot::InputLimit> {
    auvtrack_sim::plausible::input_limits(scenario)
        .into_iter()
        .map(|(column, lo, hi)| auvtrack_plot::InputLimit {
            column: column.to_string(),
            lo,
            hi,
        })
        .collect()
}

/// The recorded run as the figures' named columns (the CSV's; an open-loop
/// run's without [`REFERENCE_COLUMNS`]), marked with its early end.
fn plot_trace(run: &ControllerRun) -> Result<auvtrack_plot::Trace, auvtrack_plot::PlotError> {
    let open_loop = run.controller == Entrant::Builtin(ControllerKind::OpenLoop);
    let drawn = |name: &String| !open_loop || !REFERENCE_COLUMNS.contains(&name.as_str());
    let (names, values) = run
        .columns
        .names
        .iter()
        .zip(&run.columns.values)
        .filter(|(name, _)| drawn(name))
        .map(|(name, values)| (name.clone(), values.clone()))
        .unzip();
    let trace = auvtrack_plot::Trace::new(run.controller.label(), names, values)?;
    let o = &run.outcome;
    let reason = match o.end {
        EndReason::Finished => return Ok(trace),
        EndReason::NonFinite => "a state or control became non-finite",
        EndReason::PitchLimit => "|θ| reached the pitch limit",
        EndReason::BarrierLost => "barrier lost, |e| reached kb(t)",
        EndReason::Interrupted => "interrupted",
    };
    Ok(trace.ended_early(o.end_time, reason))
}

/// The figures of `runs` into `dir`.
fn draw_runs(
    dir: &Path,
    scenario: &Scenario,
    runs: &[&ControllerRun],
) -> Result<Vec<std::path::PathBuf>, auvtrack_plot::PlotError> {
    let waypoints: Vec<[f64; 3]> = match &scenario.trajectory {
        TrajectorySpec::Waypoints(w) => w.waypoints().iter().map(|p| [p.x, p.y, p.z]).collect(),
        _ => Vec::new(),
    };
    let traces = runs
        .iter()
        .map(|r| plot_trace(r))
        .collect::<Result<Vec<_>, _>>()?;
    auvtrack_plot::write_figures_with(
        dir,
        &traces,
        &auvtrack_plot::FigureOptions {
            events: scenario.actuators.events(),
            waypoints,
            steady_after: Some(scenario.metrics.steady_after),
            limits: input_limits(scenario),
        },
    )
}
