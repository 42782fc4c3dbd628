//! `auvtrack run`: simulate the chosen controllers (in parallel, one thread
//! each), write CSV traces, metrics, figures, the resolved scenario and the
//! manifest into an output folder that is replaced as a whole.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use auvtrack_core::Sample;
use auvtrack_sim::record::{CsvRecorder, MANIFEST, OutputDir, TraceRecorder, sha256_hex};
use auvtrack_sim::scenario::TrajectorySpec;
use auvtrack_sim::{ControllerKind, EndReason, Metrics, MetricsRecorder, RunOutcome, Scenario};
use serde::Serialize;

use crate::Failure;
use crate::figures::Figures;
use crate::table::print_comparison;

/// What `auvtrack run` was asked to do.
pub struct Options {
    /// Controllers to simulate, in report order.
    pub kinds: Vec<ControllerKind>,
    /// Write figures.
    pub plots: bool,
    /// Replace a foreign output folder.
    pub force: bool,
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

/// One controller's results.
struct ControllerRun {
    outcome: RunOutcome,
    metrics: Metrics,
    trace: Vec<Sample>,
}

#[derive(Serialize)]
struct RunEntry<'a> {
    end: EndReason,
    detail: &'a str,
    end_time: f64,
    samples: u64,
    wall_seconds: f64,
    steps_per_second: f64,
}

#[derive(Serialize)]
struct Manifest<'a> {
    tool: &'static str,
    version: &'static str,
    scenario: &'a str,
    scenario_source: &'a str,
    scenario_sha256: String,
    status: &'static str,
    runs: serde_json::Map<String, serde_json::Value>,
    files: Vec<String>,
    figures_seconds: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    figures_error: Option<&'a str>,
}

fn simulate(
    scenario: &Scenario,
    kind: ControllerKind,
    out: &OutputDir,
    keep_trace: bool,
    interrupt: &AtomicBool,
) -> Result<ControllerRun, Failure> {
    let io = |e: std::io::Error| Failure {
        code: 2,
        message: format!("{}: {e}", out.target().display()),
    };
    let sim = &scenario.simulation;
    let mut csv = CsvRecorder::for_scenario(&out.file(&format!("{}.csv", kind.name())), scenario)
        .map_err(io)?;
    let mut metrics = MetricsRecorder::for_scenario(scenario);
    // Room for the trace up front, but bounded: a long run's trace grows as
    // it goes (and the run may be interrupted long before its end).
    let expected = if keep_trace {
        (sim.last_sample() / u64::from(sim.decimation.max(1)) + 2).min(1 << 16) as usize
    } else {
        0
    };
    let mut trace = TraceRecorder::new(sim.decimation, expected);
    let outcome = if keep_trace {
        auvtrack_sim::run(
            scenario,
            kind,
            &mut [&mut csv, &mut metrics, &mut trace],
            interrupt,
        )
    } else {
        auvtrack_sim::run(scenario, kind, &mut [&mut csv, &mut metrics], interrupt)
    }
    .map_err(|e| Failure {
        code: 2,
        message: e.to_string(),
    })?;
    Ok(ControllerRun {
        outcome,
        metrics: metrics.metrics(),
        trace: trace.samples,
    })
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
        .check(options.force)
        .map_err(Failure::input)?;
    let out =
        OutputDir::prepare_for(out_path, &scenario.name, options.force).map_err(Failure::input)?;
    let resolved = scenario.to_toml();
    let io = |e: std::io::Error| Failure {
        code: 2,
        message: format!("{}: {e}", out_path.display()),
    };
    out.write("scenario.toml", &resolved).map_err(io)?;

    let results: Vec<Result<ControllerRun, Failure>> = std::thread::scope(|scope| {
        let handles: Vec<_> = options
            .kinds
            .iter()
            .map(|&kind| {
                let out = &out;
                scope.spawn(move || simulate(scenario, kind, out, options.plots, interrupt))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a simulation thread panicked"))
            .collect()
    });
    let runs: Vec<(ControllerKind, ControllerRun)> = options
        .kinds
        .iter()
        .copied()
        .zip(results)
        .map(|(k, r)| r.map(|r| (k, r)))
        .collect::<Result<_, _>>()?;

    let mut metrics = serde_json::Map::new();
    let mut entries = serde_json::Map::new();
    for (kind, r) in &runs {
        metrics.insert(
            kind.name().into(),
            serde_json::to_value(r.metrics).expect("metrics serialize"),
        );
        let o = &r.outcome;
        let entry = RunEntry {
            end: o.end,
            detail: &o.detail,
            end_time: o.end_time,
            samples: o.samples,
            wall_seconds: o.wall_seconds,
            steps_per_second: o.samples as f64 / o.wall_seconds.max(1e-9),
        };
        entries.insert(
            kind.name().into(),
            serde_json::to_value(entry).expect("manifest serializes"),
        );
    }
    out.write(
        "metrics.json",
        &(serde_json::to_string_pretty(&metrics).expect("json") + "\n"),
    )
    .map_err(io)?;

    let mut files: Vec<String> = vec!["scenario.toml".into(), "metrics.json".into()];
    files.extend(runs.iter().map(|(k, _)| format!("{}.csv", k.name())));
    let figures = if options.plots {
        let series: Vec<auvtrack_plot::Series<'_>> = runs
            .iter()
            .map(|(k, r)| auvtrack_plot::Series {
                label: k.label(),
                samples: &r.trace,
            })
            .collect();
        let dir = out.file("figures");
        Figures::draw(&out.file(""), &dir, || {
            auvtrack_plot::write_figures_with(
                &dir,
                &series,
                &auvtrack_plot::FigureOptions {
                    events: scenario.actuators.events(),
                    commanded: !scenario.actuators.is_ideal(),
                },
            )
        })
    } else {
        Figures::none()
    };
    files.extend(figures.files.iter().cloned());

    let interrupted = runs
        .iter()
        .any(|(_, r)| r.outcome.end == EndReason::Interrupted);
    let early = runs.iter().any(|(_, r)| r.outcome.end.is_early());
    let status = if interrupted {
        "interrupted"
    } else if early {
        "ended_early"
    } else {
        "finished"
    };
    files.push(MANIFEST.into());
    let manifest = Manifest {
        tool: "auvtrack",
        version: env!("CARGO_PKG_VERSION"),
        scenario: &scenario.name,
        scenario_source: source,
        scenario_sha256: sha256_hex(&resolved),
        status,
        runs: entries,
        files,
        figures_seconds: figures.seconds,
        figures_error: figures.error.as_deref(),
    };
    out.write(
        MANIFEST,
        &(serde_json::to_string_pretty(&manifest).expect("json") + "\n"),
    )
    .map_err(io)?;
    let target = out.commit().map_err(io)?;

    for (kind, r) in &runs {
        if r.outcome.end.is_early() {
            eprintln!("{}: run ended early — {}", kind.label(), r.outcome.detail);
        }
    }
    if !options.quiet {
        let table: Vec<(&str, &Metrics)> =
            runs.iter().map(|(k, r)| (k.label(), &r.metrics)).collect();
        print_comparison(scenario, &table);
        println!("outputs written to {}", target.display());
    }
    if let Some(failure) = figures.failure(&target) {
        return Err(failure);
    }
    Ok(if interrupted {
        130
    } else if early {
        1
    } else {
        0
    })
}
