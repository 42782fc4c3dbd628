//! `auvtrack run`: dispatch to the single-run writer of
//! `auvtrack_sim::output`, draw the figures, print the comparison.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use auvtrack_sim::folder::{OutputDir, Owner};
use auvtrack_sim::output::{ControllerRun, FigureReport, LastPage, RunOutputs, WriteError};
use auvtrack_sim::scenario::TrajectorySpec;
use auvtrack_sim::{ControllerKind, EndReason, Metrics, Scenario};

use crate::failure::Failure;
use crate::figures;
use crate::table::print_comparison;

/// What `auvtrack run` was asked to do.
pub struct Options {
    /// Controllers to simulate, in report order.
    pub kinds: Vec<ControllerKind>,
    /// Write figures.
    pub plots: bool,
    /// Write report.html.
    pub report: bool,
    /// Replace another command's or scenario's output folder.
    pub force: bool,
    /// Write outputs above the disk estimate's limit.
    pub allow_large: bool,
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

fn failed(e: WriteError) -> Failure {
    Failure::input(e)
}

/// The CSV columns of the reference and of the errors from it. An open-loop
/// run records them against the scenario's trajectory (the default helix
/// unless set) but follows no reference: its figures leave them out, so
/// they show its path and inputs only.
const REFERENCE_COLUMNS: [&str; 9] = ["xd", "yd", "zd", "theta_d", "psi_d", "xe", "ye", "ze", "kb"];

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
    let drawn = |name: &String| {
        run.kind != ControllerKind::OpenLoop || !REFERENCE_COLUMNS.contains(&name.as_str())
    };
    let (names, values) = run
        .columns
        .names
        .iter()
        .zip(&run.columns.values)
        .filter(|(name, _)| drawn(name))
        .map(|(name, values)| (name.clone(), values.clone()))
        .unzip();
    let trace = auvtrack_plot::Trace::new(run.kind.label(), names, values)?;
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

/// Run the study and write every output; returns the exit code.
pub fn run(
    scenario: &Scenario,
    source: &str,
    out_path: &Path,
    options: &Options,
    interrupt: &AtomicBool,
) -> Result<u8, Failure> {
    auvtrack_sim::disk::OutputEstimate::of(scenario, options.kinds.len() as u64)
        .check(options.allow_large)
        .map_err(Failure::input)?;
    let owner = Owner::new("run", &scenario.name, source);
    let out = OutputDir::prepare(out_path, owner, options.force).map_err(Failure::input)?;
    let mut outputs = RunOutputs::start(out, scenario, source).map_err(failed)?;
    let runs = outputs
        .simulate(&options.kinds, options.plots, interrupt)
        .map_err(failed)?;
    let mut sealed = outputs.finish(&runs).map_err(failed)?;
    // A run that ended before its first sample has nothing to draw (its
    // end is printed and in the manifest).
    let drawable: Vec<&ControllerRun> = runs.iter().filter(|r| r.outcome.samples > 0).collect();
    let write_report = |folder: &Path, pages: &Path| crate::report::into_folder(folder, pages);
    let page = LastPage {
        file: auvtrack_plot::report::REPORT_FILE,
        write: &write_report,
    };
    let drawn = if options.plots {
        let waypoints: Vec<[f64; 3]> = match &scenario.trajectory {
            TrajectorySpec::Waypoints(w) => w.waypoints().iter().map(|p| [p.x, p.y, p.z]).collect(),
            _ => Vec::new(),
        };
        let draw = |pages: &Path| {
            if drawable.is_empty() {
                return FigureReport::default();
            }
            let dir = pages.join("figures");
            figures::draw(pages, &dir, || {
                let traces = drawable
                    .iter()
                    .map(|r| plot_trace(r))
                    .collect::<Result<Vec<_>, _>>()?;
                auvtrack_plot::write_figures_with(
                    &dir,
                    &traces,
                    &auvtrack_plot::FigureOptions {
                        events: scenario.actuators.events(),
                        waypoints: waypoints.clone(),
                        steady_after: Some(scenario.metrics.steady_after),
                        limits: input_limits(scenario),
                    },
                )
            })
        };
        sealed
            .add_pages(draw, options.report.then_some(&page))
            .map_err(failed)?
    } else {
        FigureReport::default()
    };
    let target = &sealed.target;

    if let Some(note) = &sealed.note {
        eprintln!("note: {note}");
    }
    for r in &runs {
        if r.outcome.end.is_early() {
            eprintln!("{}: run ended early — {}", r.kind.label(), r.outcome.detail);
        }
        for warning in auvtrack_sim::plausible::unbounded_inputs(scenario, r.kind, &r.metrics) {
            eprintln!("warning: {warning}");
        }
    }
    if !options.quiet {
        let table: Vec<(ControllerKind, &Metrics)> =
            runs.iter().map(|r| (r.kind, &r.metrics)).collect();
        print_comparison(scenario, &table);
        println!("outputs written to {}", target.display());
    }
    if let Some(failure) = figures::failure(&drawn, target) {
        return Err(failure);
    }
    if let Some(message) = sealed.page_error {
        return Err(Failure { code: 2, message });
    }
    Ok(sealed.status.exit_code())
}
