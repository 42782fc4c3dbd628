//! The figure set of spec M.1 built from the recorded runs: which recorded
//! quantity goes into which panel. Every time-series panel is made by
//! [`comparison`] (one line per run and trace); the figures differ only in
//! their tables of quantities.

use core::f64::consts::PI;

use auvtrack_core::Sample;
use plotters::style::RGBColor;

use crate::Series;
use crate::figure::{Band, Figure, Line, Panel, Plot, Scale, SpacePlot};

/// Start of the steady-state window \[s\] (spec L: metrics over t ≥ 20 s).
const STEADY_FROM: f64 = 20.0;
/// Most points drawn per line; longer recordings are thinned by a stride.
const MAX_POINTS: usize = 4000;
/// Radians to degrees.
const DEG: f64 = 180.0 / PI;

/// Colours of run i (modulo the length): (main trace, companion trace).
const PALETTE: [(RGBColor, RGBColor); 4] = [
    (RGBColor(31, 119, 180), RGBColor(23, 190, 207)),
    (RGBColor(214, 39, 40), RGBColor(255, 127, 14)),
    (RGBColor(44, 160, 44), RGBColor(188, 189, 34)),
    (RGBColor(148, 103, 189), RGBColor(227, 119, 194)),
];
/// Colour of the reference path.
const REFERENCE: RGBColor = RGBColor(0, 0, 0);
/// Colour of the barrier bound kb(t) and of constant guide lines.
pub(crate) const BOUND: RGBColor = RGBColor(80, 80, 80);

/// Body-frame position error names, per axis.
const AXES: [&str; 3] = ["xe", "ye", "ze"];

/// The whole set, in the order of [`crate::FIGURE_NAMES`]. `runs` is not empty
/// and no run is empty.
pub(crate) fn all(runs: &[Series<'_>], commanded: bool) -> Vec<Figure> {
    vec![
        trajectory_3d(runs),
        trajectory_plane(runs, View::Top),
        trajectory_plane(runs, View::Side),
        position_errors(runs),
        position_errors_steady(runs),
        velocity_errors(runs),
        controls(runs, commanded),
        disturbances(runs),
        td_outputs(runs),
    ]
}

/// How a trace is drawn with the colours of its run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    /// Solid, in the run's main colour (the quantity itself).
    Main,
    /// Dashed, in the run's companion colour (its estimate or filtered copy).
    Companion,
}

/// A recorded quantity drawn over time.
struct Trace<'f> {
    /// Legend symbol, after the run label.
    symbol: &'f str,
    /// How to read it from a sample.
    read: &'f dyn Fn(&Sample) -> f64,
    /// How to draw it.
    role: Role,
}

/// A panel of one quantity: (caption, axis description, legend symbol, reader).
type Quantity<'f> = (&'f str, &'f str, &'f str, &'f dyn Fn(&Sample) -> f64);

/// The samples a figure shows: those with t ≥ `from`.
#[derive(Clone, Copy, Debug)]
struct Window {
    from: f64,
}

impl Window {
    /// The whole run.
    const ALL: Self = Self {
        from: f64::NEG_INFINITY,
    };

    /// t ≥ 20 s, or the second half of the shortest run when a run ends
    /// before 20 s.
    fn steady(runs: &[Series<'_>]) -> Self {
        let first = |r: &Series<'_>| r.samples.first().map_or(0.0, |s| s.t);
        let last = |r: &Series<'_>| r.samples.last().map_or(0.0, |s| s.t);
        let start = runs.iter().map(first).fold(f64::INFINITY, f64::min);
        let end = runs.iter().map(last).fold(f64::INFINITY, f64::min);
        let from = if end > STEADY_FROM {
            STEADY_FROM
        } else {
            0.5 * (start + end)
        };
        Self { from }
    }

    /// The samples of `run` in the window (the samples are in time order),
    /// thinned to at most [`MAX_POINTS`].
    fn samples<'a>(&self, run: &Series<'a>) -> impl Iterator<Item = &'a Sample> + use<'a> {
        let start = run.samples.partition_point(|s| s.t < self.from);
        let shown = &run.samples[start..];
        shown
            .iter()
            .step_by(shown.len().div_ceil(MAX_POINTS).max(1))
    }

    /// (t, read(sample)) over the window.
    fn over_time(&self, run: &Series<'_>, read: &dyn Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
        self.samples(run).map(|s| (s.t, read(s))).collect()
    }

    /// Caption suffix naming the window.
    fn caption(&self) -> String {
        if self.from.is_finite() {
            format!(", t ≥ {} s", self.from)
        } else {
            String::new()
        }
    }
}

/// "ADRC vs SMC".
fn run_names(runs: &[Series<'_>]) -> String {
    runs.iter()
        .map(|r| r.label)
        .collect::<Vec<_>>()
        .join(" vs ")
}

pub(crate) fn palette(run: usize) -> (RGBColor, RGBColor) {
    PALETTE[run % PALETTE.len()]
}

/// The shared time-series panel: every trace of every run, coloured by run.
fn comparison(
    runs: &[Series<'_>],
    window: Window,
    title: String,
    y_label: &str,
    traces: &[Trace<'_>],
) -> Plot {
    let mut plot = Plot::time_series(title, y_label.to_string());
    for (i, run) in runs.iter().enumerate() {
        let (main, companion) = palette(i);
        for trace in traces {
            let (color, dashed) = match trace.role {
                Role::Main => (main, false),
                Role::Companion => (companion, true),
            };
            plot.lines.push(Line {
                label: format!("{} {}", run.label, trace.symbol),
                color,
                dashed,
                points: window.over_time(run, trace.read),
            });
        }
    }
    plot
}

/// A [`comparison`] of a single quantity.
fn single(runs: &[Series<'_>], window: Window, quantity: Quantity<'_>) -> Plot {
    let (title, y_label, symbol, read) = quantity;
    let trace = Trace {
        symbol,
        read,
        role: Role::Main,
    };
    comparison(
        runs,
        window,
        format!("{title}{}", window.caption()),
        y_label,
        &[trace],
    )
}

/// A [`comparison`] over the whole run of a quantity (solid) and its
/// estimate or filtered copy (dashed), each given as (legend symbol, reader).
fn paired(
    runs: &[Series<'_>],
    title: String,
    y_label: &str,
    (symbol, read): (&str, &dyn Fn(&Sample) -> f64),
    (companion_symbol, companion_read): (&str, &dyn Fn(&Sample) -> f64),
) -> Plot {
    let traces = [
        Trace {
            symbol,
            read,
            role: Role::Main,
        },
        Trace {
            symbol: companion_symbol,
            read: companion_read,
            role: Role::Companion,
        },
    ];
    comparison(runs, Window::ALL, title, y_label, &traces)
}

/// Rows of [`single`] panels.
fn single_rows(runs: &[Series<'_>], window: Window, rows: &[&[Quantity<'_>]]) -> Vec<Vec<Plot>> {
    rows.iter()
        .map(|row| row.iter().map(|&q| single(runs, window, q)).collect())
        .collect()
}

/// A figure of 2-D panels.
pub(crate) fn figure(
    name: &'static str,
    title: String,
    size: (u32, u32),
    rows: Vec<Vec<Plot>>,
) -> Figure {
    Figure {
        name,
        title,
        size,
        rows: rows
            .into_iter()
            .map(|row| row.into_iter().map(Panel::Plane).collect())
            .collect(),
    }
}

/// The time-varying bound kb(t) of the first run (it is the same bound for
/// every run of a scenario).
fn kb(runs: &[Series<'_>], window: Window) -> Vec<(f64, f64)> {
    window.over_time(&runs[0], &|s| s.telemetry.barrier.kb)
}

/// The band ±kb(t).
fn bound_band(runs: &[Series<'_>], window: Window) -> Band {
    Band {
        label: "±kb(t)".to_string(),
        color: BOUND,
        points: kb(runs, window)
            .into_iter()
            .map(|(t, k)| (t, -k, k))
            .collect(),
    }
}

/// A dashed horizontal guide line at `value` over the time span of `plot`.
pub(crate) fn guide(plot: &Plot, label: &str, value: f64) -> Line<(f64, f64)> {
    let times = plot.lines.iter().flat_map(|l| l.points.iter().map(|p| p.0));
    let (t0, t1) = times.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
        (a.min(t), b.max(t))
    });
    Line {
        label: label.to_string(),
        color: BOUND,
        dashed: true,
        points: vec![(t0, value), (t1, value)],
    }
}

/// The reference path (from the first run) and each run's path, world
/// (x, y, z) points; the reference is last so it is drawn on top.
fn paths(runs: &[Series<'_>]) -> Vec<Line<[f64; 3]>> {
    let window = Window::ALL;
    let mut lines: Vec<Line<[f64; 3]>> = runs
        .iter()
        .enumerate()
        .map(|(i, run)| Line {
            label: run.label.to_string(),
            color: palette(i).0,
            dashed: false,
            points: window.samples(run).map(|s| s.state.position()).collect(),
        })
        .collect();
    lines.push(Line {
        label: "reference p_d".to_string(),
        color: REFERENCE,
        dashed: true,
        points: window.samples(&runs[0]).map(|s| s.reference.p).collect(),
    });
    lines
}

fn trajectory_3d(runs: &[Series<'_>]) -> Figure {
    Figure {
        name: "trajectory_3d",
        title: format!("3-D trajectory tracking: {}", run_names(runs)),
        size: (1600, 1200),
        rows: vec![vec![Panel::Space(SpacePlot {
            title: "reference helix and vehicle paths (depth z positive down)".to_string(),
            lines: paths(runs),
        })]],
    }
}

/// A plane view of the paths.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum View {
    /// From above: x–y.
    Top,
    /// From the side: x–depth.
    Side,
}

fn trajectory_plane(runs: &[Series<'_>], view: View) -> Figure {
    let (name, what, y_label) = match view {
        View::Top => ("trajectory_xy", "x–y view (from above)", "y (east) [m]"),
        View::Side => ("trajectory_xz", "x–z view (from the side)", "depth z [m]"),
    };
    let lines = paths(runs)
        .into_iter()
        .map(|line| Line {
            label: line.label,
            color: line.color,
            dashed: line.dashed,
            points: line
                .points
                .iter()
                .map(|&[x, y, z]| match view {
                    View::Top => (x, y),
                    View::Side => (x, -z),
                })
                .collect(),
        })
        .collect();
    let plot = Plot {
        title: "reference (dashed) and vehicle paths, equal scales on both axes".to_string(),
        x_label: "x (north) [m]".to_string(),
        y_label: y_label.to_string(),
        scale: Scale::Linear,
        bands: Vec::new(),
        lines,
        tight_x: false,
        equal_aspect: true,
        depth_axis: view == View::Side,
        markers: Vec::new(),
    };
    figure(
        name,
        format!("Trajectory, {what}: {}", run_names(runs)),
        (1600, 1000),
        vec![vec![plot]],
    )
}

/// Signed body-frame error of `axis` with the ±kb(t) band.
fn error_panel(runs: &[Series<'_>], window: Window, axis: usize) -> Plot {
    let name = AXES[axis];
    let read = move |s: &Sample| s.telemetry.errors.e[axis];
    let mut plot = single(
        runs,
        window,
        (
            &format!("{name} (body frame)"),
            &format!("{name} [m]"),
            name,
            &read,
        ),
    );
    plot.bands.push(bound_band(runs, window));
    plot
}

/// |error| of `axis` on a log axis, with kb(t).
fn magnitude_panel(runs: &[Series<'_>], window: Window, axis: usize) -> Plot {
    let name = AXES[axis];
    let read = move |s: &Sample| s.telemetry.errors.e[axis].abs();
    let mut plot = single(
        runs,
        window,
        (
            &format!("|{name}| (log scale)"),
            &format!("|{name}| [m]"),
            &format!("|{name}|"),
            &read,
        ),
    );
    plot.scale = Scale::Log;
    plot.lines.push(Line {
        label: "kb(t)".to_string(),
        color: BOUND,
        dashed: true,
        points: kb(runs, window),
    });
    plot
}

fn position_errors(runs: &[Series<'_>]) -> Figure {
    let window = Window::ALL;
    let ratio = |s: &Sample| s.telemetry.barrier.ratio;
    let mut constraint = single(
        runs,
        window,
        (
            "constraint ratio |e|/kb(t)",
            "|e| / kb [-]",
            "|e|/kb",
            &ratio,
        ),
    );
    constraint
        .lines
        .push(guide(&constraint, "bound |e| = kb", 1.0));
    let [xe, ye, ze] = core::array::from_fn(|axis| error_panel(runs, window, axis));
    figure(
        "position_errors",
        format!(
            "Body-frame position errors and the bound kb(t): {}",
            run_names(runs)
        ),
        (1600, 1000),
        vec![vec![xe, ye], vec![ze, constraint]],
    )
}

fn position_errors_steady(runs: &[Series<'_>]) -> Figure {
    let window = Window::steady(runs);
    let rows = (0..3)
        .map(|axis| {
            vec![
                error_panel(runs, window, axis),
                magnitude_panel(runs, window, axis),
            ]
        })
        .collect();
    figure(
        "position_errors_steady",
        format!(
            "Position errors after the transient (t ≥ {} s): {}",
            window.from,
            run_names(runs)
        ),
        (1800, 1350),
        rows,
    )
}

fn velocity_errors(runs: &[Series<'_>]) -> Figure {
    let u = |s: &Sample| s.state.u - s.telemetry.filtered[0];
    let q = |s: &Sample| s.state.q - s.telemetry.filtered[1];
    let r = |s: &Sample| s.state.r - s.telemetry.filtered[2];
    let theta_tilde = |s: &Sample| DEG * s.telemetry.virtuals.theta_tilde;
    let psi_tilde = |s: &Sample| DEG * s.telemetry.virtuals.psi_tilde;
    let theta_e = |s: &Sample| DEG * s.telemetry.errors.theta_e;
    let psi_e = |s: &Sample| DEG * s.telemetry.errors.psi_e;
    let rows: [&[Quantity<'_>]; 3] = [
        &[
            (
                "surge error u − u_d,TD",
                "u − u_d,TD [m/s]",
                "u − u_d,TD",
                &u,
            ),
            (
                "pitch-rate error q − q_d,TD",
                "q − q_d,TD [rad/s]",
                "q − q_d,TD",
                &q,
            ),
            (
                "yaw-rate error r − r_d,TD",
                "r − r_d,TD [rad/s]",
                "r − r_d,TD",
                &r,
            ),
        ],
        &[
            (
                "virtual pitch error θ − θ*",
                "θ − θ* [deg]",
                "θ − θ*",
                &theta_tilde,
            ),
            (
                "virtual yaw error ψe − ψe* (wrapped)",
                "ψe − ψe* [deg]",
                "ψe − ψe*",
                &psi_tilde,
            ),
        ],
        &[
            ("pitch error θ − θd", "θ − θd [deg]", "θ − θd", &theta_e),
            (
                "yaw error ψ − ψd (wrapped)",
                "ψ − ψd [deg]",
                "ψ − ψd",
                &psi_e,
            ),
        ],
    ];
    figure(
        "velocity_errors",
        format!(
            "Velocity errors (x_d,TD: TD output v1 of x_d), virtual-control and attitude errors: {}",
            run_names(runs)
        ),
        (1800, 1300),
        single_rows(runs, Window::ALL, &rows),
    )
}

fn controls(runs: &[Series<'_>], commanded: bool) -> Figure {
    const INPUTS: [(&str, &str, &str); 3] = [
        ("surge force τu", "τu [N]", "τu"),
        ("pitch moment τq", "τq [N·m]", "τq"),
        ("yaw moment τr", "τr [N·m]", "τr"),
    ];
    let panel = |i: usize| {
        let (title, y_label, symbol) = INPUTS[i];
        let applied = move |s: &Sample| s.applied.to_array()[i];
        let ordered = move |s: &Sample| s.telemetry.command.to_array()[i];
        if commanded {
            paired(
                runs,
                format!("{title}: applied and commanded (dashed)"),
                y_label,
                (symbol, &applied),
                (&format!("{symbol} cmd"), &ordered),
            )
        } else {
            single(runs, Window::ALL, (title, y_label, symbol, &applied))
        }
    };
    figure(
        "controls",
        format!("Control inputs: {}", run_names(runs)),
        (1600, 1100),
        (0..3).map(|i| vec![panel(i)]).collect(),
    )
}

fn disturbances(runs: &[Series<'_>]) -> Figure {
    const CHANNELS: [(&str, &str, &str); 5] = [
        ("u", "surge", "m/s²"),
        ("v", "sway", "m/s²"),
        ("w", "heave", "m/s²"),
        ("q", "pitch", "rad/s²"),
        ("r", "yaw", "rad/s²"),
    ];
    let panel = |channel: usize| {
        let (index, name, unit) = CHANNELS[channel];
        let actual = move |s: &Sample| s.lumped[channel];
        let estimate = move |s: &Sample| s.telemetry.d_hat[channel];
        paired(
            runs,
            format!("{name}: total disturbance D_{index} and its RLESO estimate"),
            &format!("D_{index} [{unit}]"),
            (&format!("D_{index}"), &actual),
            (&format!("est. D_{index}"), &estimate),
        )
    };
    figure(
        "disturbances",
        format!(
            "Total disturbances D (solid) and RLESO estimates (dashed): {}",
            run_names(runs)
        ),
        (1800, 1300),
        vec![
            vec![panel(0)],
            vec![panel(1), panel(2)],
            vec![panel(3), panel(4)],
        ],
    )
}

fn td_outputs(runs: &[Series<'_>]) -> Figure {
    const CHANNELS: [(&str, &str, &str); 3] = [
        ("u_d", "m/s", "m/s²"),
        ("q_d", "rad/s", "rad/s²"),
        ("r_d", "rad/s", "rad/s²"),
    ];
    let row = |channel: usize| {
        let (name, unit, rate_unit) = CHANNELS[channel];
        let virtual_control = move |s: &Sample| {
            let v = &s.telemetry.virtuals;
            [v.ud, v.qd, v.rd][channel]
        };
        let v1 = move |s: &Sample| s.telemetry.filtered[channel];
        let v2 = move |s: &Sample| s.telemetry.filtered_rates[channel];
        let tracking = paired(
            runs,
            format!("virtual control {name} and TD v1"),
            &format!("{name} [{unit}]"),
            (name, &virtual_control),
            ("v1", &v1),
        );
        let rate_label = format!("d{name}/dt [{rate_unit}]");
        let rate = single(
            runs,
            Window::ALL,
            (&format!("TD v2 ≈ d{name}/dt"), &rate_label, "v2", &v2),
        );
        vec![tracking, rate]
    };
    figure(
        "td_outputs",
        format!("Tracking differentiators: {}", run_names(runs)),
        (1800, 1300),
        (0..3).map(row).collect(),
    )
}
