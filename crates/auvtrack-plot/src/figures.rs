//! The figure set of `docs/model.md` §20 built from recorded runs looked up
//! by CSV column name (§21): which column goes into which panel. Every
//! time-series panel is made by [`comparison`] (one line per run and
//! trace); the figures differ only in their tables of quantities. A run
//! without a panel's columns is left out of that panel, a panel no run can
//! fill is left out of its figure, and a figure without panels is not
//! written.

use auvtrack_core::columns;
use core::f64::consts::PI;

use auvtrack_core::math::wrap;
use plotters::style::RGBColor;

use crate::figure::{
    Band, Figure, LINE_WIDTH, Line, Marker, Panel, Plot, Points, Scale, Shape, SpacePlot,
};
use crate::trace::Trace as Run;
use crate::{FigureOptions, InputLimit};

/// Start of the steady-state window \[s\] without a scenario's
/// `metrics.steady_after` (the paper's 20 s, docs/model.md §19).
const STEADY_FROM: f64 = 20.0;
/// Length of the transient window drawn beside the whole run \[s\].
pub(crate) const TRANSIENT: f64 = 10.0;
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
/// Colour of the reference path and the waypoints.
const REFERENCE: RGBColor = RGBColor(0, 0, 0);
/// Colour of the barrier bound kb(t) and of constant guide lines.
pub(crate) const BOUND: RGBColor = RGBColor(80, 80, 80);
/// Colour of event markers (fault onsets and the like).
pub(crate) const EVENT: RGBColor = RGBColor(150, 75, 0);

/// Body-frame position error columns, per axis.
const AXES: [&str; 3] = [columns::XE.name, columns::YE.name, columns::ZE.name];

/// The whole set, in the order of [`crate::FIGURE_NAMES`], without the
/// figures none of `runs` has columns for. `runs` is not empty.
pub(crate) fn all(runs: &[Run], options: &FigureOptions) -> Vec<Figure> {
    let mut figures: Vec<Figure> = [
        Some(trajectory_3d(runs, options)),
        Some(trajectory_plane(runs, View::Top, options)),
        Some(trajectory_plane(runs, View::Side, options)),
        position_errors(runs),
        position_errors_steady(runs, options.steady_after.unwrap_or(STEADY_FROM)),
        velocity_errors(runs),
        controls(runs, &options.limits),
        disturbances(runs),
        td_outputs(runs),
        roll_actuators(runs, &options.limits),
    ]
    .into_iter()
    .flatten()
    .filter(|f| !f.rows.is_empty())
    .collect();
    let (markers, notes) = markers(runs, options);
    for figure in &mut figures {
        let mut timed = false;
        for panel in figure.rows.iter_mut().flatten() {
            if let Panel::Plane(plot) = panel {
                if plot.is_time_series() {
                    plot.markers.clone_from(&markers);
                    timed = true;
                }
            }
        }
        if timed {
            figure.notes.extend(notes.iter().cloned());
        }
    }
    figures
}

/// The markers of every time axis, and the notes explaining their tags:
/// the `options`' events (tagged E1, E2, …) and each run's early end.
fn markers(runs: &[Run], options: &FigureOptions) -> (Vec<Marker>, Vec<(String, RGBColor)>) {
    let mut markers = Vec::new();
    let mut notes = Vec::new();
    for (i, (t, label)) in options.events.iter().enumerate() {
        let tag = format!("E{}", i + 1);
        notes.push((format!("{tag} at t = {} s: {label}", short(*t)), EVENT));
        markers.push(Marker {
            x: *t,
            tag,
            color: EVENT,
        });
    }
    for (i, run) in runs.iter().enumerate() {
        if let Some(end) = run.end() {
            let color = palette(i).0;
            notes.push((
                format!(
                    "{} ended early at t = {} s: {}",
                    run.label(),
                    short(end.t),
                    end.reason
                ),
                color,
            ));
            markers.push(Marker {
                x: end.t,
                tag: format!("{} end", run.label()),
                color,
            });
        }
    }
    (markers, notes)
}

/// A time for a note: up to two decimals, no trailing zeros.
fn short(t: f64) -> String {
    let s = format!("{t:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// How a trace is drawn with the colours of its run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    /// Solid, in the run's main colour (the quantity itself).
    Main,
    /// Dashed, in the run's companion colour (its estimate or filtered copy).
    Companion,
}

/// How a quantity's value follows from its columns' values.
type Formula = Box<dyn Fn(&[f64]) -> f64>;

/// A quantity computed from the named columns of one sample.
struct Quantity {
    /// The columns it reads, in the order `f` receives them.
    needs: Vec<&'static str>,
    /// The value from the columns' values.
    f: Formula,
}

/// A column as it is.
fn col(name: &'static str) -> Quantity {
    Quantity {
        needs: vec![name],
        f: Box::new(|v| v[0]),
    }
}

/// A quantity computed from `needs` by `f`.
fn derived(needs: &[&'static str], f: impl Fn(&[f64]) -> f64 + 'static) -> Quantity {
    Quantity {
        needs: needs.to_vec(),
        f: Box::new(f),
    }
}

/// A quantity of one panel: legend symbol (after the run label), reader,
/// drawing role.
struct Trace {
    symbol: String,
    quantity: Quantity,
    role: Role,
}

impl Trace {
    fn main(symbol: &str, quantity: Quantity) -> Self {
        Self {
            symbol: symbol.to_string(),
            quantity,
            role: Role::Main,
        }
    }

    fn companion(symbol: &str, quantity: Quantity) -> Self {
        Self {
            symbol: symbol.to_string(),
            quantity,
            role: Role::Companion,
        }
    }
}

/// The samples a panel shows: those with `from` ≤ t ≤ `to`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Window {
    from: f64,
    to: f64,
}

impl Window {
    /// The whole run.
    const ALL: Self = Self {
        from: f64::NEG_INFINITY,
        to: f64::INFINITY,
    };

    /// t ≥ `steady_after` (the metrics' window), or the second half of the
    /// shortest run when a run ends before it.
    fn steady(runs: &[Run], steady_after: f64) -> Self {
        let (start, end) = span(runs);
        let from = if end > steady_after {
            steady_after
        } else {
            0.5 * (start + end)
        };
        Self {
            from,
            to: f64::INFINITY,
        }
    }

    /// The first [`TRANSIENT`] seconds, when the runs last more than
    /// 1.5 times that (a shorter run shows its transient in full anyway).
    fn transient(runs: &[Run]) -> Option<Self> {
        let (start, _) = span(runs);
        let longest = runs
            .iter()
            .filter_map(|r| r.t().last().copied())
            .fold(f64::NEG_INFINITY, f64::max);
        (longest - start > 1.5 * TRANSIENT).then_some(Self {
            from: start,
            to: start + TRANSIENT,
        })
    }

    /// Indices of the samples of `t` (ascending) in the window, thinned to
    /// at most [`MAX_POINTS`].
    fn indices(&self, t: &[f64]) -> impl Iterator<Item = usize> + use<> {
        let start = t.partition_point(|&s| s < self.from);
        let end = t.partition_point(|&s| s <= self.to).max(start);
        (start..end).step_by((end - start).div_ceil(MAX_POINTS).max(1))
    }

    /// (t, quantity) over the window, if `run` has the quantity's columns.
    fn over_time(&self, run: &Run, quantity: &Quantity) -> Option<Vec<(f64, f64)>> {
        let columns: Vec<&[f64]> = quantity
            .needs
            .iter()
            .map(|n| run.column(n))
            .collect::<Option<_>>()?;
        let t = run.t();
        let mut values = vec![0.0; columns.len()];
        Some(
            self.indices(t)
                .map(|i| {
                    for (v, c) in values.iter_mut().zip(&columns) {
                        *v = c[i];
                    }
                    (t[i], (quantity.f)(&values))
                })
                .collect(),
        )
    }

    /// Caption suffix naming the window.
    fn caption(&self) -> String {
        match (self.from.is_finite(), self.to.is_finite()) {
            (_, true) => format!(" — transient, t ≤ {} s", short(self.to)),
            (true, false) => format!(", t ≥ {} s", short(self.from)),
            _ => String::new(),
        }
    }
}

/// (earliest first time, earliest last time) of the runs.
fn span(runs: &[Run]) -> (f64, f64) {
    let first = |r: &Run| r.t().first().copied().unwrap_or(0.0);
    let last = |r: &Run| r.t().last().copied().unwrap_or(0.0);
    let start = runs.iter().map(first).fold(f64::INFINITY, f64::min);
    let end = runs.iter().map(last).fold(f64::INFINITY, f64::min);
    (start, end)
}

/// "ADRC vs SMC".
fn run_names(runs: &[Run]) -> String {
    runs.iter().map(Run::label).collect::<Vec<_>>().join(" vs ")
}

pub(crate) fn palette(run: usize) -> (RGBColor, RGBColor) {
    PALETTE[run % PALETTE.len()]
}

/// The shared time-series panel: every trace of every run that has its
/// columns, coloured by run; `None` when no run has any. The runs after
/// the first are drawn below it, so the first run (the ADRC) stays visible
/// where they overlap (the SMC's chattering would hide it otherwise).
fn comparison(
    runs: &[Run],
    window: Window,
    title: &str,
    y_label: &str,
    traces: &[Trace],
) -> Option<Plot> {
    let mut plot = Plot::time_series(format!("{title}{}", window.caption()), y_label.to_string());
    for (i, run) in runs.iter().enumerate() {
        let (main, companion) = palette(i);
        for trace in traces {
            let Some(points) = window.over_time(run, &trace.quantity) else {
                continue;
            };
            let (color, dashed) = match trace.role {
                Role::Main => (main, false),
                Role::Companion => (companion, true),
            };
            plot.lines.push(Line {
                label: format!("{} {}", run.label(), trace.symbol),
                color,
                dashed,
                width: LINE_WIDTH,
                below: i > 0,
                points,
            });
        }
    }
    (!plot.lines.is_empty()).then_some(plot)
}

/// A [`comparison`] of a single quantity.
fn single(
    runs: &[Run],
    window: Window,
    (title, y_label, symbol): (&str, &str, &str),
    quantity: Quantity,
) -> Option<Plot> {
    comparison(
        runs,
        window,
        title,
        y_label,
        &[Trace::main(symbol, quantity)],
    )
}

/// The panel `make` draws for the transient window (a third of the row,
/// when the runs are long enough to need one) and for the whole run.
fn with_transient(runs: &[Run], make: impl Fn(Window) -> Option<Plot>) -> Vec<Plot> {
    let Some(whole) = make(Window::ALL) else {
        return Vec::new();
    };
    let mut row = Vec::new();
    if let Some(window) = Window::transient(runs) {
        if let Some(mut transient) = make(window) {
            // The whole-run panel beside it names the quantity.
            transient.title = window.caption().trim_start_matches(" — ").to_string();
            transient.weight = 1.0;
            row.push(transient);
        }
    }
    let mut whole = whole;
    whole.weight = 2.0;
    row.push(whole);
    row
}

/// A figure of 2-D panels; empty rows are left out.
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
        notes: Vec::new(),
        rows: rows
            .into_iter()
            .filter(|row| !row.is_empty())
            .map(|row| row.into_iter().map(Panel::Plane).collect())
            .collect(),
    }
}

/// A figure's height for `rows` rows of `per_row` pixels (plus title),
/// shrunk with the rows actually drawn.
fn height(rows: &[Vec<Plot>], per_row: u32) -> u32 {
    let drawn = rows.iter().filter(|r| !r.is_empty()).count() as u32;
    120 + per_row * drawn.max(1)
}

/// The runs from the longest (latest last time) to the shortest, first
/// runs first among equals: where one run's copy of a quantity common to
/// all (the reference, kb(t)) is drawn, it is the one that lasts longest.
fn longest_first(runs: &[Run]) -> Vec<&Run> {
    let end = |r: &Run| r.t().last().copied().unwrap_or(f64::NEG_INFINITY);
    let mut order: Vec<&Run> = runs.iter().collect();
    order.sort_by(|a, b| end(b).total_cmp(&end(a)));
    order
}

/// The time-varying bound kb(t) of the longest run with a `kb` column (it
/// is the same bound for every run of a scenario).
fn kb(runs: &[Run], window: Window) -> Option<Vec<(f64, f64)>> {
    longest_first(runs)
        .into_iter()
        .find_map(|r| window.over_time(r, &col(columns::KB.name)))
}

/// The band ±kb(t).
fn bound_band(runs: &[Run], window: Window) -> Option<Band> {
    Some(Band {
        label: "±kb(t)".to_string(),
        color: BOUND,
        points: kb(runs, window)?
            .into_iter()
            .map(|(t, k)| (t, -k, k))
            .collect(),
    })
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
        width: LINE_WIDTH,
        below: false,
        points: vec![(t0, value), (t1, value)],
    }
}

/// World (x, y, z) of `run` from the columns `names`, over the whole run.
fn path(run: &Run, names: [&'static str; 3]) -> Option<Vec<[f64; 3]>> {
    let [x, y, z] = names.map(|n| run.column(n));
    let (x, y, z) = (x?, y?, z?);
    Some(
        Window::ALL
            .indices(run.t())
            .map(|i| [x[i], y[i], z[i]])
            .collect(),
    )
}

/// Each run's path and the reference path (from the longest run that has
/// it; an open-loop run has none), world (x, y, z) points; the reference is
/// last so it is drawn on top.
struct Paths {
    lines: Vec<Line<[f64; 3]>>,
    with_reference: bool,
}

impl Paths {
    /// What the lines are, for a panel's subtitle.
    fn what(&self) -> &'static str {
        if self.with_reference {
            "reference (dashed) and vehicle paths"
        } else {
            "vehicle paths"
        }
    }
}

fn paths(runs: &[Run]) -> Paths {
    let mut lines: Vec<Line<[f64; 3]>> = runs
        .iter()
        .enumerate()
        .filter_map(|(i, run)| {
            Some(Line {
                label: run.label().to_string(),
                color: palette(i).0,
                dashed: false,
                width: LINE_WIDTH,
                below: false,
                points: path(run, [columns::X.name, columns::Y.name, columns::Z.name])?,
            })
        })
        .collect();
    let reference = longest_first(runs)
        .into_iter()
        .find_map(|r| path(r, [columns::XD.name, columns::YD.name, columns::ZD.name]));
    let with_reference = reference.is_some();
    if let Some(points) = reference {
        lines.push(Line {
            label: "reference p_d".to_string(),
            color: REFERENCE,
            dashed: true,
            width: LINE_WIDTH,
            below: false,
            points,
        });
    }
    Paths {
        lines,
        with_reference,
    }
}

/// The waypoints, and where each run that ended early ended.
fn path_points(runs: &[Run], options: &FigureOptions) -> Vec<Points<[f64; 3]>> {
    let mut points = Vec::new();
    if !options.waypoints.is_empty() {
        points.push(Points {
            label: "waypoints".to_string(),
            color: REFERENCE,
            shape: Shape::Circle,
            points: options.waypoints.clone(),
        });
    }
    for (i, run) in runs.iter().enumerate() {
        let last = path(run, [columns::X.name, columns::Y.name, columns::Z.name])
            .and_then(|p| p.last().copied());
        if let (Some(end), Some(last)) = (run.end(), last) {
            points.push(Points {
                label: format!("{} ended at t = {} s", run.label(), short(end.t)),
                color: palette(i).0,
                shape: Shape::Cross,
                points: vec![last],
            });
        }
    }
    points
}

fn trajectory_3d(runs: &[Run], options: &FigureOptions) -> Figure {
    let paths = paths(runs);
    let what = if paths.with_reference {
        "3-D trajectory tracking"
    } else {
        "3-D trajectory"
    };
    let space = SpacePlot {
        title: format!("{} (depth z positive down)", paths.what()),
        lines: paths.lines,
        points: path_points(runs, options),
    };
    Figure {
        name: "trajectory_3d",
        title: format!("{what}: {}", run_names(runs)),
        size: (1600, 1200),
        notes: Vec::new(),
        rows: if space.lines.is_empty() {
            Vec::new()
        } else {
            vec![vec![Panel::Space(space)]]
        },
    }
}

/// A plane view of the paths.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum View {
    /// From above, as a chart: north (x) up, east (y) right.
    Top,
    /// From the side: north (x) right, depth down.
    Side,
}

impl View {
    /// The drawn (horizontal, vertical) of a world point.
    fn project(self, [x, y, z]: [f64; 3]) -> (f64, f64) {
        match self {
            Self::Top => (y, x),
            Self::Side => (x, -z),
        }
    }
}

fn trajectory_plane(runs: &[Run], view: View, options: &FigureOptions) -> Figure {
    let (name, what, x_label, y_label) = match view {
        View::Top => (
            "trajectory_xy",
            "seen from above (north up, east right)",
            "y (east) [m]",
            "x (north) [m]",
        ),
        View::Side => (
            "trajectory_xz",
            "x–z view (from the side)",
            "x (north) [m]",
            "depth z [m]",
        ),
    };
    let paths = paths(runs);
    let subtitle = format!("{}, equal scales on both axes", paths.what());
    let lines: Vec<Line<(f64, f64)>> = paths
        .lines
        .into_iter()
        .map(|line| Line {
            label: line.label,
            color: line.color,
            dashed: line.dashed,
            width: line.width,
            below: line.below,
            points: line.points.iter().map(|&p| view.project(p)).collect(),
        })
        .collect();
    let points = path_points(runs, options)
        .into_iter()
        .map(|set| Points {
            label: set.label,
            color: set.color,
            shape: set.shape,
            points: set.points.iter().map(|&p| view.project(p)).collect(),
        })
        .collect();
    let mut plot = Plot::time_series(subtitle, y_label.to_string());
    plot.x_label = x_label.to_string();
    plot.tight_x = false;
    plot.equal_aspect = true;
    plot.depth_axis = view == View::Side;
    plot.points = points;
    let rows = if lines.is_empty() {
        Vec::new()
    } else {
        plot.lines = lines;
        vec![vec![plot]]
    };
    figure(
        name,
        format!("Trajectory, {what}: {}", run_names(runs)),
        (1600, 1000),
        rows,
    )
}

/// Signed body-frame error of `axis` with the ±kb(t) band.
fn error_panel(runs: &[Run], window: Window, axis: usize) -> Option<Plot> {
    let name = AXES[axis];
    let mut plot = single(
        runs,
        window,
        (
            &format!("{name} (body frame)"),
            &format!("{name} [m]"),
            name,
        ),
        col(name),
    )?;
    plot.bands.extend(bound_band(runs, window));
    Some(plot)
}

/// |error| of `axis` on a log axis, with kb(t).
fn magnitude_panel(runs: &[Run], window: Window, axis: usize) -> Option<Plot> {
    let name = AXES[axis];
    let mut plot = single(
        runs,
        window,
        (
            &format!("|{name}| (log scale)"),
            &format!("|{name}| [m]"),
            &format!("|{name}|"),
        ),
        derived(&[name], |v| v[0].abs()),
    )?;
    plot.scale = Scale::Log;
    if let Some(points) = kb(runs, window) {
        plot.lines.push(Line {
            label: "kb(t)".to_string(),
            color: BOUND,
            dashed: true,
            width: LINE_WIDTH,
            below: false,
            points,
        });
    }
    Some(plot)
}

fn position_errors(runs: &[Run]) -> Option<Figure> {
    let window = Window::ALL;
    let ratio = derived(
        &[
            columns::XE.name,
            columns::YE.name,
            columns::ZE.name,
            columns::KB.name,
        ],
        |v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() / v[3],
    );
    let constraint = single(
        runs,
        window,
        ("constraint ratio |e|/kb(t)", "|e| / kb [-]", "|e|/kb"),
        ratio,
    )
    .map(|mut plot| {
        let bound = guide(&plot, "bound |e| = kb", 1.0);
        plot.lines.push(bound);
        plot
    });
    let [xe, ye, ze] = core::array::from_fn(|axis| error_panel(runs, window, axis));
    let rows: Vec<Vec<Plot>> = vec![
        [xe, ye].into_iter().flatten().collect(),
        [ze, constraint].into_iter().flatten().collect(),
    ];
    Some(figure(
        "position_errors",
        format!(
            "Body-frame position errors and the bound kb(t): {}",
            run_names(runs)
        ),
        (1600, 1050),
        rows,
    ))
}

fn position_errors_steady(runs: &[Run], steady_after: f64) -> Option<Figure> {
    let window = Window::steady(runs, steady_after);
    let rows: Vec<Vec<Plot>> = (0..3)
        .map(|axis| {
            [
                error_panel(runs, window, axis),
                magnitude_panel(runs, window, axis),
            ]
            .into_iter()
            .flatten()
            .collect()
        })
        .collect();
    Some(figure(
        "position_errors_steady",
        format!(
            "Position errors after the transient (t ≥ {} s): {}",
            short(window.from),
            run_names(runs)
        ),
        (1800, 1400),
        rows,
    ))
}

fn velocity_errors(runs: &[Run]) -> Option<Figure> {
    let difference = |a: &'static str, b: &'static str| move || derived(&[a, b], |v| v[0] - v[1]);
    let in_degrees =
        |a: &'static str, b: &'static str| move || derived(&[a, b], |v| DEG * (v[0] - v[1]));
    // ψe = ψ − ψd wrapped (docs/model.md §1, §11), then ψe − ψe* wrapped.
    let psi_tilde = || {
        derived(
            &[
                columns::PSI.name,
                columns::PSI_D.name,
                columns::PSIE_STAR.name,
            ],
            |v| DEG * wrap(wrap(v[0] - v[1]) - v[2]),
        )
    };
    let psi_e = || {
        derived(&[columns::PSI.name, columns::PSI_D.name], |v| {
            DEG * wrap(v[0] - v[1])
        })
    };
    type Make = Box<dyn Fn() -> Quantity>;
    let table: [(&str, &str, &str, Make); 7] = [
        (
            "surge-speed error to the filtered virtual surge speed (u − u_d,TD)",
            "u − u_d,TD [m/s]",
            "u − u_d,TD",
            Box::new(difference(columns::U.name, columns::UD_TD.name)),
        ),
        (
            "pitch-rate error to the filtered virtual pitch rate (q − q_d,TD)",
            "q − q_d,TD [rad/s]",
            "q − q_d,TD",
            Box::new(difference(columns::Q.name, columns::QD_TD.name)),
        ),
        (
            "yaw-rate error to the filtered virtual yaw rate (r − r_d,TD)",
            "r − r_d,TD [rad/s]",
            "r − r_d,TD",
            Box::new(difference(columns::R.name, columns::RD_TD.name)),
        ),
        (
            "pitch error to the virtual pitch angle (θ − θ*)",
            "θ − θ* [deg]",
            "θ − θ*",
            Box::new(in_degrees(columns::THETA.name, columns::THETA_STAR.name)),
        ),
        (
            "heading error to the virtual heading error (ψe − ψe*, wrapped)",
            "ψe − ψe* [deg]",
            "ψe − ψe*",
            Box::new(psi_tilde),
        ),
        (
            "pitch error θ − θd",
            "θ − θd [deg]",
            "θ − θd",
            Box::new(in_degrees(columns::THETA.name, columns::THETA_D.name)),
        ),
        (
            "yaw error ψ − ψd (wrapped)",
            "ψ − ψd [deg]",
            "ψ − ψd",
            Box::new(psi_e),
        ),
    ];
    let rows: Vec<Vec<Plot>> = table
        .iter()
        .map(|(title, y_label, symbol, make)| {
            with_transient(runs, |w| single(runs, w, (title, y_label, symbol), make()))
        })
        .collect();
    Some(figure(
        "velocity_errors",
        format!(
            "Velocity errors to the virtual controls as the tracking differentiators filter them, and attitude errors to the virtual angles: {}",
            run_names(runs)
        ),
        (1800, height(&rows, 330)),
        rows,
    ))
}

/// Where `column` has limits: draw them (scaled by `scale` into the
/// panel's unit) as dashed lines across the plot's time range, and every
/// run after the first thicker below it, so a trace held at a limit under
/// another stays visible.
fn limit_and_outline(plot: &mut Plot, limits: &[InputLimit], column: &str, scale: f64) {
    let Some(limit) = limits.iter().find(|l| l.column == column) else {
        return;
    };
    for line in plot.lines.iter_mut().filter(|l| l.below) {
        line.width = LINE_WIDTH + 3;
    }
    let (t0, t1) = plot
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.0))
        .filter(|t| t.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
            (a.min(t), b.max(t))
        });
    if t0 > t1 {
        return;
    }
    for (i, value) in [limit.lo, limit.hi].into_iter().enumerate() {
        plot.lines.push(Line {
            label: if i == 0 {
                format!(
                    "limits {} … {}",
                    short(scale * limit.lo),
                    short(scale * limit.hi)
                )
            } else {
                String::new()
            },
            color: REFERENCE,
            dashed: true,
            width: 1,
            below: true,
            points: vec![(t0, scale * value), (t1, scale * value)],
        });
    }
}

fn controls(runs: &[Run], limits: &[InputLimit]) -> Option<Figure> {
    const INPUTS: [(&str, &str, &str, &str, &str); 3] = [
        (
            "surge force τu",
            "τu [N]",
            "τu",
            columns::TAU_U.name,
            columns::TAU_U_CMD.name,
        ),
        (
            "pitch moment τq",
            "τq [N·m]",
            "τq",
            columns::TAU_Q.name,
            columns::TAU_Q_CMD.name,
        ),
        (
            "yaw moment τr",
            "τr [N·m]",
            "τr",
            columns::TAU_R.name,
            columns::TAU_R_CMD.name,
        ),
    ];
    let commanded = runs
        .iter()
        .any(|r| r.column(columns::TAU_U_CMD.name).is_some());
    let rows: Vec<Vec<Plot>> = INPUTS
        .iter()
        .map(|&(title, y_label, symbol, applied, ordered)| {
            with_transient(runs, |window| {
                let mut traces = vec![Trace::main(symbol, col(applied))];
                let title = if commanded {
                    traces.push(Trace::companion(&format!("{symbol} cmd"), col(ordered)));
                    format!("{title}: applied and commanded (dashed)")
                } else {
                    title.to_string()
                };
                comparison(runs, window, &title, y_label, &traces).map(|mut plot| {
                    limit_and_outline(&mut plot, limits, applied, 1.0);
                    plot
                })
            })
        })
        .collect();
    Some(figure(
        "controls",
        format!(
            "Control inputs: {} (the first run drawn on top)",
            run_names(runs)
        ),
        (1800, height(&rows, 360)),
        rows,
    ))
}

fn disturbances(runs: &[Run]) -> Option<Figure> {
    const CHANNELS: [(&str, &str, &str, &str, &str); 5] = [
        ("u", "surge", "m/s²", columns::DU.name, columns::DU_HAT.name),
        ("v", "sway", "m/s²", columns::DV.name, columns::DV_HAT.name),
        ("w", "heave", "m/s²", columns::DW.name, columns::DW_HAT.name),
        (
            "q",
            "pitch",
            "rad/s²",
            columns::DQ.name,
            columns::DQ_HAT.name,
        ),
        ("r", "yaw", "rad/s²", columns::DR.name, columns::DR_HAT.name),
    ];
    let rows: Vec<Vec<Plot>> = CHANNELS
        .iter()
        .map(|&(index, name, unit, actual, estimate)| {
            let values = comparison(
                runs,
                Window::ALL,
                &format!("{name}: total disturbance D_{index} and its RLESO estimate"),
                &format!("D_{index} [{unit}]"),
                &[
                    Trace::main(&format!("D_{index}"), col(actual)),
                    Trace::companion(&format!("est. D_{index}"), col(estimate)),
                ],
            );
            let error = single(
                runs,
                Window::ALL,
                (
                    &format!("{name}: estimation error |est. D_{index} − D_{index}| (log scale)"),
                    &format!("|est. D_{index} − D_{index}| [{unit}]"),
                    &format!("|est. D_{index} − D_{index}|"),
                ),
                derived(&[estimate, actual], |v| (v[0] - v[1]).abs()),
            )
            .map(|mut plot| {
                plot.scale = Scale::Log;
                plot
            });
            [values, error].into_iter().flatten().collect()
        })
        .collect();
    Some(figure(
        "disturbances",
        format!(
            "Total disturbances D (solid), RLESO estimates (dashed) and their errors: {}",
            run_names(runs)
        ),
        (1800, height(&rows, 330)),
        rows,
    ))
}

fn td_outputs(runs: &[Run]) -> Option<Figure> {
    const CHANNELS: [(&str, &str, &str, &str, &str, &str); 3] = [
        (
            "u_d",
            "m/s",
            "m/s²",
            columns::UD.name,
            columns::UD_TD.name,
            columns::DUD_TD.name,
        ),
        (
            "q_d",
            "rad/s",
            "rad/s²",
            columns::QD.name,
            columns::QD_TD.name,
            columns::DQD_TD.name,
        ),
        (
            "r_d",
            "rad/s",
            "rad/s²",
            columns::RD.name,
            columns::RD_TD.name,
            columns::DRD_TD.name,
        ),
    ];
    let rows: Vec<Vec<Plot>> = CHANNELS
        .iter()
        .map(|&(name, unit, rate_unit, virtual_control, v1, v2)| {
            let mut row = with_transient(runs, |window| {
                comparison(
                    runs,
                    window,
                    &format!("virtual control {name} and TD v1"),
                    &format!("{name} [{unit}]"),
                    &[
                        Trace::main(name, col(virtual_control)),
                        Trace::companion("v1", col(v1)),
                    ],
                )
            });
            row.extend(with_transient(runs, |window| {
                single(
                    runs,
                    window,
                    (
                        &format!("TD v2 ≈ d{name}/dt"),
                        &format!("d{name}/dt [{rate_unit}]"),
                        "v2",
                    ),
                    col(v2),
                )
            }));
            row
        })
        .collect();
    Some(figure(
        "td_outputs",
        format!("Tracking differentiators: {}", run_names(runs)),
        (2200, height(&rows, 400)),
        rows,
    ))
}

/// Roll and the fin and propeller states of a vehicle that records them
/// (`phi`, `p`, `delta_r`, `delta_s`, `n`, with commands `*_cmd` dashed).
fn roll_actuators(runs: &[Run], limits: &[InputLimit]) -> Option<Figure> {
    const PANELS: [(&str, &str, &str, &str, f64); 5] = [
        ("roll angle φ", "φ [deg]", columns::PHI.name, "", DEG),
        ("roll rate p", "p [deg/s]", columns::P.name, "", DEG),
        (
            "rudder angle δr",
            "δr [deg]",
            columns::DELTA_R.name,
            columns::DELTA_R_CMD.name,
            DEG,
        ),
        (
            "stern-plane angle δs",
            "δs [deg]",
            columns::DELTA_S.name,
            columns::DELTA_S_CMD.name,
            DEG,
        ),
        (
            "propeller speed n",
            "n [rpm]",
            columns::N.name,
            columns::N_CMD.name,
            1.0,
        ),
    ];
    let panels: Vec<Plot> = PANELS
        .iter()
        .filter_map(|&(title, y_label, name, command, scale)| {
            let mut traces = vec![Trace::main(name, derived(&[name], move |v| scale * v[0]))];
            if !command.is_empty() && runs.iter().any(|r| r.column(command).is_some()) {
                traces.push(Trace::companion(
                    &format!("{name} cmd"),
                    derived(&[command], move |v| scale * v[0]),
                ));
            }
            comparison(runs, Window::ALL, title, y_label, &traces).map(|mut plot| {
                limit_and_outline(&mut plot, limits, name, scale);
                plot
            })
        })
        .collect();
    let mut rows = Vec::new();
    let mut panels = panels.into_iter();
    while let Some(first) = panels.next() {
        rows.push([Some(first), panels.next()].into_iter().flatten().collect());
    }
    Some(figure(
        "roll_actuators",
        format!("Roll and actuator states: {}", run_names(runs)),
        (1800, height(&rows, 380)),
        rows,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(label: &str, names: &[&str], rows: &[Vec<f64>]) -> Run {
        Run::from_rows(label, names, rows).unwrap()
    }

    #[test]
    fn the_transient_window_exists_only_for_long_runs() {
        let rows: Vec<Vec<f64>> = (0..=300).map(|k| vec![0.1 * f64::from(k)]).collect();
        let long = run("A", &["t"], &rows);
        let w = Window::transient(std::slice::from_ref(&long)).unwrap();
        assert_eq!((w.from, w.to), (0.0, TRANSIENT));
        assert_eq!(w.indices(long.t()).count(), 101);
        let short_run = run("A", &["t"], &rows[..120]);
        assert!(Window::transient(&[short_run]).is_none());
    }

    #[test]
    fn the_top_view_puts_north_up_and_east_right() {
        assert_eq!(View::Top.project([3.0, 5.0, 7.0]), (5.0, 3.0));
        assert_eq!(View::Side.project([3.0, 5.0, 7.0]), (3.0, -7.0));
    }

    #[test]
    fn the_reference_and_the_bound_come_from_the_longest_run() {
        let names = ["t", "xd", "yd", "zd", "kb"];
        let rows: Vec<Vec<f64>> = (0..10)
            .map(|k| vec![f64::from(k), f64::from(k), 0.0, 0.0, 1.0])
            .collect();
        let short_run = run("A", &names, &rows[..4]);
        let long = run("B", &names, &rows);
        let runs = [short_run, long];
        assert_eq!(kb(&runs, Window::ALL).map(|k| k.len()), Some(10));
        let paths = paths(&runs);
        assert!(paths.with_reference);
        let reference = paths.lines.last().expect("reference");
        assert!(reference.dashed);
        assert_eq!(reference.points.len(), 10);
    }

    #[test]
    fn panels_without_their_columns_are_left_out_not_errors() {
        let names = ["t", "x", "y", "z", "u", "tau_u", "tau_q", "tau_r"];
        let rows: Vec<Vec<f64>> = (0..300)
            .map(|k| {
                let t = 0.1 * f64::from(k);
                vec![t, t, 0.0, 1.0, 1.0, 10.0, 0.0, 0.0]
            })
            .collect();
        let open_loop = run("open loop", &names, &rows);
        let figures = all(&[open_loop], &FigureOptions::default());
        let written: Vec<&str> = figures.iter().map(|f| f.name).collect();
        assert_eq!(
            written,
            [
                "trajectory_3d",
                "trajectory_xy",
                "trajectory_xz",
                "controls"
            ]
        );
        // A run without a reference is not called a tracking run, and its
        // path panels do not announce a reference line.
        for f in &figures[..3] {
            let panel = match &f.rows[0][0] {
                Panel::Plane(p) => &p.title,
                Panel::Space(s) => &s.title,
            };
            assert!(!f.title.contains("tracking"), "{}", f.title);
            assert!(panel.starts_with("vehicle paths"), "{panel}");
        }
    }
}
