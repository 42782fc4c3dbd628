//! The time-series, trajectory and metrics content of `run` folders: which
//! panels a set of traces supports (a panel appears when at least one run
//! recorded what it needs), the quantities derived from the recorded
//! columns (body-frame errors docs/model.md §11, barrier ratio §12, RLESO
//! errors §8, TD outputs §9), and the metrics table.

use std::fmt::Write as _;

use auvtrack_core::closed_loop::Sample;
use auvtrack_core::columns;
use auvtrack_core::math::wrap;
use auvtrack_sim::ControllerKind;
use auvtrack_sim::metrics::{METRIC_DOCS, MetricDoc, Window};
use serde_json::Value;

use super::data::{Axis, Decimation, Store};
use super::format::{html, significant};
use super::model::{Chart, Guide, Marker, PathRef, Series, place};
use super::read::{Folder, Trace};
use super::scenario::Facts;

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// One controller's run in one folder.
pub(crate) struct Run<'a> {
    /// Index of its folder.
    pub folder: usize,
    /// The trace.
    pub trace: &'a Trace,
    /// Its metrics (`metrics.json` entry).
    pub metrics: Option<&'a serde_json::Map<String, Value>>,
    /// Legend label.
    pub label: String,
    /// How it ended, from the manifest: (reason, end time, detail).
    pub end: Option<(String, f64, String)>,
}

impl Run<'_> {
    /// Whether the run stopped before its duration.
    pub fn ended_early(&self) -> bool {
        self.end
            .as_ref()
            .is_some_and(|(reason, _, _)| reason != "finished")
    }
}

/// The controller's display name.
pub(crate) fn controller_label(name: &str) -> String {
    [
        ControllerKind::Adrc,
        ControllerKind::Smc,
        ControllerKind::OpenLoop,
    ]
    .into_iter()
    .find(|k| k.name() == name)
    .map_or_else(|| name.to_string(), |k| k.label().to_string())
}

/// A quantity computed from a trace's columns.
type Derive = fn(&Trace) -> Option<Vec<f64>>;

fn map2(tr: &Trace, a: &str, b: &str, f: impl Fn(f64, f64) -> f64) -> Option<Vec<f64>> {
    let (a, b) = (tr.column(a)?, tr.column(b)?);
    Some(a.iter().zip(b).map(|(x, y)| f(*x, *y)).collect())
}

fn scaled(tr: &Trace, a: &str, k: f64) -> Option<Vec<f64>> {
    Some(tr.column(a)?.iter().map(|x| k * x).collect())
}

fn norm_over_kb(tr: &Trace) -> Option<Vec<f64>> {
    let (x, y, z, kb) = (
        tr.column(columns::XE.name)?,
        tr.column(columns::YE.name)?,
        tr.column(columns::ZE.name)?,
        tr.column(columns::KB.name)?,
    );
    Some(
        (0..x.len())
            .map(|i| (x[i] * x[i] + y[i] * y[i] + z[i] * z[i]).sqrt() / kb[i])
            .collect(),
    )
}

fn psi_tilde(tr: &Trace) -> Option<Vec<f64>> {
    let (psi, psi_d, star) = (
        tr.column(columns::PSI.name)?,
        tr.column(columns::PSI_D.name)?,
        tr.column(columns::PSIE_STAR.name)?,
    );
    Some(
        (0..psi.len())
            .map(|i| DEG * wrap(wrap(psi[i] - psi_d[i]) - star[i]))
            .collect(),
    )
}

/// A panel: title, y-axis label, and its traces per run: (legend suffix,
/// quantity, dashed).
struct Panel {
    title: String,
    y: String,
    traces: Vec<(String, Derive, bool)>,
    guides: Vec<Guide>,
    /// Draw ±kb(t) of each folder.
    band: bool,
    /// Logarithmic y axis.
    log: bool,
}

impl Panel {
    fn new(title: &str, y: &str, traces: Vec<(&str, Derive, bool)>) -> Self {
        Self {
            title: title.into(),
            y: y.into(),
            traces: traces
                .into_iter()
                .map(|(s, f, d)| (s.to_string(), f, d))
                .collect(),
            guides: Vec::new(),
            band: false,
            log: false,
        }
    }

    /// A panel on a logarithmic y axis (magnitudes spanning decades).
    fn log(title: &str, y: &str, traces: Vec<(&str, Derive, bool)>) -> Self {
        Self {
            log: true,
            ..Self::new(title, y, traces)
        }
    }
}

/// The columns some panel reads beyond the recorded row of
/// [`Sample::COLUMNS`] (commanded inputs, 6-DOF states, actuator states);
/// any other column is shown under "other recorded channels".
const EXTRA_KNOWN: &[&str] = &[
    columns::TAU_U_CMD.name,
    columns::TAU_Q_CMD.name,
    columns::TAU_R_CMD.name,
    columns::PHI.name,
    columns::P.name,
    columns::DELTA_R.name,
    columns::DELTA_S.name,
    columns::N.name,
    columns::DELTA_R_CMD.name,
    columns::DELTA_S_CMD.name,
    columns::N_CMD.name,
];

fn known(column: &str) -> bool {
    Sample::COLUMNS.contains(&column) || EXTRA_KNOWN.contains(&column)
}

macro_rules! col {
    ($name:expr) => {
        (|tr: &Trace| tr.column($name).map(<[f64]>::to_vec)) as Derive
    };
}

macro_rules! diff {
    ($a:expr, $b:expr) => {
        (|tr: &Trace| map2(tr, $a, $b, |x, y| x - y)) as Derive
    };
}

macro_rules! abs_diff {
    ($a:expr, $b:expr) => {
        (|tr: &Trace| map2(tr, $a, $b, |x, y| (x - y).abs())) as Derive
    };
}

macro_rules! deg {
    ($a:expr) => {
        (|tr: &Trace| scaled(tr, $a, DEG)) as Derive
    };
}

/// The sections of time-series panels, in page order: (id, title, panels).
fn sections(
    limits: [Option<f64>; 3],
    earth_frame: bool,
) -> Vec<(&'static str, &'static str, Vec<Panel>)> {
    let mut position = if earth_frame {
        vec![
            Panel::new(
                "x − xd (earth frame)",
                "x − xd [m]",
                vec![("", diff!(columns::X.name, columns::XD.name), false)],
            ),
            Panel::new(
                "y − yd (earth frame)",
                "y − yd [m]",
                vec![("", diff!(columns::Y.name, columns::YD.name), false)],
            ),
            Panel::new(
                "z − zd (earth frame)",
                "z − zd [m]",
                vec![("", diff!(columns::Z.name, columns::ZD.name), false)],
            ),
        ]
    } else {
        let mut p = vec![
            Panel::new(
                "body-frame error xe with ±kb(t)",
                "xe [m]",
                vec![("", col!(columns::XE.name), false)],
            ),
            Panel::new(
                "body-frame error ye with ±kb(t)",
                "ye [m]",
                vec![("", col!(columns::YE.name), false)],
            ),
            Panel::new(
                "body-frame error ze with ±kb(t)",
                "ze [m]",
                vec![("", col!(columns::ZE.name), false)],
            ),
        ];
        for panel in &mut p {
            panel.band = true;
        }
        p
    };
    let mut ratio = Panel::new(
        "barrier ratio |e|/kb(t)",
        "|e|/kb",
        vec![("", norm_over_kb, false)],
    );
    ratio.guides.push(Guide {
        value: 1.0,
        label: "|e| = kb".into(),
    });
    position.push(ratio);

    let velocity = vec![
        Panel::new(
            "surge-speed error to the filtered virtual surge speed (u − u_d,TD)",
            "u − u_d,TD [m/s]",
            vec![("", diff!(columns::U.name, columns::UD_TD.name), false)],
        ),
        Panel::new(
            "pitch-rate error to the filtered virtual pitch rate (q − q_d,TD)",
            "q − q_d,TD [rad/s]",
            vec![("", diff!(columns::Q.name, columns::QD_TD.name), false)],
        ),
        Panel::new(
            "yaw-rate error to the filtered virtual yaw rate (r − r_d,TD)",
            "r − r_d,TD [rad/s]",
            vec![("", diff!(columns::R.name, columns::RD_TD.name), false)],
        ),
        Panel::new(
            "pitch error to the virtual pitch angle (θ − θ*)",
            "θ − θ* [deg]",
            vec![(
                "",
                |tr| {
                    map2(tr, columns::THETA.name, columns::THETA_STAR.name, |a, b| {
                        DEG * (a - b)
                    })
                },
                false,
            )],
        ),
        Panel::new(
            "heading error to the virtual heading error (ψe − ψe*, wrapped)",
            "ψe − ψe* [deg]",
            vec![("", psi_tilde, false)],
        ),
        Panel::new(
            "pitch error θ − θd",
            "θ − θd [deg]",
            vec![(
                "",
                |tr| {
                    map2(tr, columns::THETA.name, columns::THETA_D.name, |a, b| {
                        DEG * (a - b)
                    })
                },
                false,
            )],
        ),
        Panel::new(
            "yaw error ψ − ψd (wrapped)",
            "ψ − ψd [deg]",
            vec![(
                "",
                |tr| {
                    map2(tr, columns::PSI.name, columns::PSI_D.name, |a, b| {
                        DEG * wrap(a - b)
                    })
                },
                false,
            )],
        ),
    ];

    let mut controls = vec![
        Panel::new(
            "surge force τu: applied, commanded dashed",
            "τu [N]",
            vec![
                ("", col!(columns::TAU_U.name), false),
                (" commanded", col!(columns::TAU_U_CMD.name), true),
            ],
        ),
        Panel::new(
            "pitch moment τq: applied, commanded dashed",
            "τq [N·m]",
            vec![
                ("", col!(columns::TAU_Q.name), false),
                (" commanded", col!(columns::TAU_Q_CMD.name), true),
            ],
        ),
        Panel::new(
            "yaw moment τr: applied, commanded dashed",
            "τr [N·m]",
            vec![
                ("", col!(columns::TAU_R.name), false),
                (" commanded", col!(columns::TAU_R_CMD.name), true),
            ],
        ),
    ];
    for (panel, limit) in controls.iter_mut().zip(limits) {
        if let Some(l) = limit {
            panel.guides.push(Guide {
                value: l,
                label: "+limit".into(),
            });
            panel.guides.push(Guide {
                value: -l,
                label: "−limit".into(),
            });
        }
    }

    let disturbances = vec![
        Panel::new(
            "surge: D (solid) and RLESO D̂ (dashed)",
            "Du [m/s²]",
            vec![
                (" D", col!(columns::DU.name), false),
                (" D̂", col!(columns::DU_HAT.name), true),
            ],
        ),
        Panel::new(
            "sway: D (solid) and RLESO D̂ (dashed)",
            "Dv [m/s²]",
            vec![
                (" D", col!(columns::DV.name), false),
                (" D̂", col!(columns::DV_HAT.name), true),
            ],
        ),
        Panel::new(
            "heave: D (solid) and RLESO D̂ (dashed)",
            "Dw [m/s²]",
            vec![
                (" D", col!(columns::DW.name), false),
                (" D̂", col!(columns::DW_HAT.name), true),
            ],
        ),
        Panel::new(
            "pitch: D (solid) and RLESO D̂ (dashed)",
            "Dq [rad/s²]",
            vec![
                (" D", col!(columns::DQ.name), false),
                (" D̂", col!(columns::DQ_HAT.name), true),
            ],
        ),
        Panel::new(
            "yaw: D (solid) and RLESO D̂ (dashed)",
            "Dr [rad/s²]",
            vec![
                (" D", col!(columns::DR.name), false),
                (" D̂", col!(columns::DR_HAT.name), true),
            ],
        ),
        Panel::log(
            "estimation error |D̂u − Du| (log scale)",
            "|D̂u − Du| [m/s²]",
            vec![("", abs_diff!(columns::DU_HAT.name, columns::DU.name), false)],
        ),
        Panel::log(
            "estimation error |D̂v − Dv| (log scale)",
            "|D̂v − Dv| [m/s²]",
            vec![("", abs_diff!(columns::DV_HAT.name, columns::DV.name), false)],
        ),
        Panel::log(
            "estimation error |D̂w − Dw| (log scale)",
            "|D̂w − Dw| [m/s²]",
            vec![("", abs_diff!(columns::DW_HAT.name, columns::DW.name), false)],
        ),
        Panel::log(
            "estimation error |D̂q − Dq| (log scale)",
            "|D̂q − Dq| [rad/s²]",
            vec![("", abs_diff!(columns::DQ_HAT.name, columns::DQ.name), false)],
        ),
        Panel::log(
            "estimation error |D̂r − Dr| (log scale)",
            "|D̂r − Dr| [rad/s²]",
            vec![("", abs_diff!(columns::DR_HAT.name, columns::DR.name), false)],
        ),
    ];

    let td = vec![
        Panel::new(
            "TD v1 (dashed) against u_d",
            "u_d [m/s]",
            vec![
                (" u_d", col!(columns::UD.name), false),
                (" v1", col!(columns::UD_TD.name), true),
            ],
        ),
        Panel::new(
            "TD v1 (dashed) against q_d",
            "q_d [rad/s]",
            vec![
                (" q_d", col!(columns::QD.name), false),
                (" v1", col!(columns::QD_TD.name), true),
            ],
        ),
        Panel::new(
            "TD v1 (dashed) against r_d",
            "r_d [rad/s]",
            vec![
                (" r_d", col!(columns::RD.name), false),
                (" v1", col!(columns::RD_TD.name), true),
            ],
        ),
        Panel::new(
            "TD v2 ≈ du_d/dt",
            "du_d/dt [m/s²]",
            vec![(" v2", col!(columns::DUD_TD.name), false)],
        ),
        Panel::new(
            "TD v2 ≈ dq_d/dt",
            "dq_d/dt [rad/s²]",
            vec![(" v2", col!(columns::DQD_TD.name), false)],
        ),
        Panel::new(
            "TD v2 ≈ dr_d/dt",
            "dr_d/dt [rad/s²]",
            vec![(" v2", col!(columns::DRD_TD.name), false)],
        ),
    ];

    let roll = vec![
        Panel::new(
            "roll angle φ",
            "φ [deg]",
            vec![("", deg!(columns::PHI.name), false)],
        ),
        Panel::new(
            "roll rate p",
            "p [rad/s]",
            vec![("", col!(columns::P.name), false)],
        ),
    ];

    let actuators = vec![
        Panel::new(
            "rudder angle δr (command dashed)",
            "δr [deg]",
            vec![
                ("", deg!(columns::DELTA_R.name), false),
                (" command", deg!(columns::DELTA_R_CMD.name), true),
            ],
        ),
        Panel::new(
            "stern-plane angle δs (command dashed)",
            "δs [deg]",
            vec![
                ("", deg!(columns::DELTA_S.name), false),
                (" command", deg!(columns::DELTA_S_CMD.name), true),
            ],
        ),
        Panel::new(
            "propeller speed n (command dashed)",
            "n [rpm]",
            vec![
                ("", col!(columns::N.name), false),
                (" command", col!(columns::N_CMD.name), true),
            ],
        ),
    ];

    vec![
        ("position", "Position errors and the barrier", position),
        (
            "velocity",
            "Velocity, virtual-control and attitude errors",
            velocity,
        ),
        ("controls", "Control inputs", controls),
        (
            "disturbances",
            "Total disturbances D and RLESO estimates D̂",
            disturbances,
        ),
        ("td", "Tracking-differentiator outputs", td),
        ("roll", "Roll (6-DOF vehicles)", roll),
        ("actuators", "Actuator states", actuators),
    ]
}

/// What the run folders contribute to the page.
pub(crate) struct RunContent {
    /// HTML of the sections (chart placeholders refer to `charts`).
    pub html: String,
    /// Markers on every time axis.
    pub markers: Vec<Marker>,
}

/// Build the run sections: charts go into `charts`, columns into `store`,
/// the shared time axis into `axes`.
pub(crate) fn content(
    runs: &[Run<'_>],
    folders: &[Folder],
    facts: &[Facts],
    folder_labels: &[String],
    charts: &mut Vec<Chart>,
    store: &mut Store,
    axes: &mut Vec<usize>,
) -> RunContent {
    let mut out = String::new();
    let mut markers = Vec::new();
    if runs.is_empty() {
        return RunContent { html: out, markers };
    }
    let decimations: Vec<Decimation> = runs
        .iter()
        .map(|r| Decimation::for_rows(r.trace.rows()))
        .collect();
    let times: Vec<Vec<f64>> = runs
        .iter()
        .zip(&decimations)
        .map(|(r, d)| d.times(r.trace.column(columns::T.name).unwrap_or(&[])))
        .collect();
    let axis = Axis::union(&times);
    let axis_index = axes.len();
    axes.push(store.push(&axis.t));
    let mut column = |run: usize, values: &[f64]| -> usize {
        let shown = decimations[run].values(values);
        store.push(&axis.align(&times[run], &shown))
    };

    // Markers: faults of each folder's scenario, early ends of each run.
    let many = folders.len() > 1;
    for (f, fact) in facts.iter().enumerate() {
        for (t, label) in &fact.events {
            markers.push(Marker {
                t: *t,
                label: if many {
                    format!("{}: {label}", folder_labels[f])
                } else {
                    label.clone()
                },
                kind: "fault",
            });
        }
    }
    for r in runs.iter().filter(|r| r.ended_early()) {
        if let Some((reason, t, _)) = &r.end {
            markers.push(Marker {
                t: *t,
                label: format!("{} ended: {reason}", r.label),
                kind: "end",
            });
        }
    }

    // Trajectories.
    let mut paths = Vec::new();
    // References last, so their dashes show on top of the paths that follow them.
    let mut references = Vec::new();
    let mut referenced = vec![false; folders.len()];
    for (i, r) in runs.iter().enumerate() {
        let tr = r.trace;
        if let (Some(x), Some(y), Some(z)) = (
            tr.column(columns::X.name),
            tr.column(columns::Y.name),
            tr.column(columns::Z.name),
        ) {
            paths.push(PathRef {
                label: r.label.clone(),
                run: Some(i),
                x: column(i, x),
                y: column(i, y),
                z: column(i, z),
                dash: false,
            });
        }
        if let (false, Some(x), Some(y), Some(z)) = (
            referenced[r.folder],
            tr.column(columns::XD.name),
            tr.column(columns::YD.name),
            tr.column(columns::ZD.name),
        ) {
            referenced[r.folder] = true;
            references.push(PathRef {
                label: if many {
                    format!("{} reference p_d", folder_labels[r.folder])
                } else {
                    "reference p_d".into()
                },
                run: None,
                x: column(i, x),
                y: column(i, y),
                z: column(i, z),
                dash: true,
            });
        }
    }
    paths.extend(references);
    if !paths.is_empty() {
        out.push_str("<section id=\"trajectories\"><h2>Trajectories</h2>\n<p class=\"note\">Depth z is positive down. Drag to rotate the 3-D view and scroll to zoom; drag a plane view to pan and scroll to zoom; double-click a view to reset it. Point at a path to read its coordinates.</p>\n<div class=\"grid3\">");
        for chart in [
            Chart::Path3d {
                paths: paths.clone(),
            },
            Chart::Plane {
                title: "seen from above (north up, east right)".into(),
                dims: [1, 0],
                paths: paths.clone(),
            },
            Chart::Plane {
                title: "seen from the side (x–z)".into(),
                dims: [0, 2],
                paths,
            },
        ] {
            place(&mut out, charts, "chart path", chart);
        }
        out.push_str("</div></section>\n");
    }

    // Time series.
    let earth_frame = !runs
        .iter()
        .any(|r| r.trace.column(columns::XE.name).is_some());
    let limits = common_limits(facts);
    for (id, title, panels) in sections(limits, earth_frame) {
        let mut body = String::new();
        for panel in panels {
            let mut series = Vec::new();
            // The first run drawn last, on top (as in the figures).
            for (i, r) in runs.iter().enumerate().rev() {
                for (suffix, derive, dash) in &panel.traces {
                    if let Some(values) = derive(r.trace) {
                        series.push(Series {
                            label: format!("{}{suffix}", r.label),
                            col: column(i, &values),
                            run: Some(i),
                            dash: *dash,
                            scale: 1.0,
                        });
                    }
                }
            }
            if series.is_empty() {
                continue;
            }
            if panel.band {
                let mut seen = vec![false; folders.len()];
                for (i, r) in runs.iter().enumerate() {
                    if seen[r.folder] {
                        continue;
                    }
                    if let Some(kb) = r.trace.column(columns::KB.name) {
                        seen[r.folder] = true;
                        let c = column(i, kb);
                        let name = if many {
                            format!("{} ±kb(t)", folder_labels[r.folder])
                        } else {
                            "±kb(t)".into()
                        };
                        for (scale, label) in [(1.0, name.clone()), (-1.0, String::new())] {
                            series.push(Series {
                                label,
                                col: c,
                                run: None,
                                dash: true,
                                scale,
                            });
                        }
                    }
                }
            }
            place(
                &mut body,
                charts,
                "chart",
                Chart::Time {
                    title: panel.title,
                    y: panel.y,
                    axis: axis_index,
                    series,
                    guides: panel.guides,
                    log: panel.log,
                },
            );
        }
        if !body.is_empty() {
            let _ = write!(
                out,
                "<section id=\"{id}\"><h2>{}</h2>\n<div class=\"grid\">{body}</div></section>\n",
                html(title)
            );
        }
    }

    // Columns no panel reads (a user controller's extra channels, …).
    let mut extra: Vec<&str> = Vec::new();
    for r in runs {
        for c in &r.trace.columns {
            if !known(c) && !extra.contains(&c.as_str()) {
                extra.push(c);
            }
        }
    }
    if !extra.is_empty() {
        let mut body = String::new();
        for name in extra {
            let series: Vec<Series> = runs
                .iter()
                .enumerate()
                .filter_map(|(i, r)| {
                    r.trace.column(name).map(|v| Series {
                        label: r.label.clone(),
                        col: column(i, v),
                        run: Some(i),
                        dash: false,
                        scale: 1.0,
                    })
                })
                .collect();
            place(
                &mut body,
                charts,
                "chart",
                Chart::Time {
                    title: name.to_string(),
                    y: name.to_string(),
                    axis: axis_index,
                    series,
                    guides: Vec::new(),
                    log: false,
                },
            );
        }
        let _ = write!(
            out,
            "<section id=\"other\"><h2>Other recorded channels</h2>\n<div class=\"grid\">{body}</div></section>\n"
        );
    }
    RunContent { html: out, markers }
}

/// The actuator limits shown as guides: those all folders share.
fn common_limits(facts: &[Facts]) -> [Option<f64>; 3] {
    let mut limits = facts.first().map_or([None; 3], |f| f.limits);
    for f in facts {
        for (l, o) in limits.iter_mut().zip(f.limits) {
            if *l != o {
                *l = None;
            }
        }
    }
    limits
}

/// The label of a metric (the metric catalogue's, docs/model.md §19), or its name.
pub(crate) fn metric_label(name: &str) -> &str {
    MetricDoc::of(name).map_or(name, |d| d.label)
}

/// The samples a metric is computed over, in words (empty for a metric
/// the catalogue does not know).
fn window_text(name: &str, fact: &Facts) -> String {
    match MetricDoc::of(name).map(|d| d.window) {
        Some(Window::Steady) => format!("t ≥ {} s", fact.steady_after),
        Some(Window::Observer) => format!("t ≥ {} s", fact.observer_after),
        Some(Window::WholeRun) => "whole run".into(),
        None => String::new(),
    }
}

/// A metric value as a table cell (4 significant digits; the full value in
/// `data-value`).
fn cell(v: Option<&Value>, run: usize, name: &str) -> String {
    let attrs = format!("data-run=\"{run}\" data-metric=\"{}\"", html(name));
    match v {
        Some(Value::Bool(b)) => format!(
            "<td {attrs} data-value=\"{b}\">{}</td>",
            if *b { "yes" } else { "no" }
        ),
        Some(Value::Number(n)) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            format!("<td {attrs} data-value=\"{n}\">{}</td>", significant(x))
        }
        Some(Value::Null) => format!("<td {attrs} data-value=\"null\">—</td>"),
        Some(other) => format!("<td {attrs}>{}</td>", html(&other.to_string())),
        None => "<td class=\"absent\">·</td>".into(),
    }
}

/// The metrics table of every run: one column per run, early ends
/// highlighted with time and reason.
pub(crate) fn metrics_table(runs: &[Run<'_>], facts: &[Facts]) -> String {
    let mut out = String::from(
        "<section id=\"metrics\"><h2>Metrics</h2>\n<table class=\"metrics\"><thead><tr><th>metric</th><th>window</th>",
    );
    for r in runs {
        let class = if r.ended_early() {
            " class=\"early\""
        } else {
            ""
        };
        let _ = write!(out, "<th{class}>{}</th>", html(&r.label));
    }
    out.push_str("</tr><tr><th>how the run ended</th><th></th>");
    for r in runs {
        match &r.end {
            Some((reason, t, detail)) if reason != "finished" => {
                let _ = write!(
                    out,
                    "<td class=\"early\" title=\"{}\">ended early at t = {} s: {}</td>",
                    html(detail),
                    significant(*t),
                    html(reason)
                );
            }
            Some((_, t, _)) => {
                let _ = write!(out, "<td>finished at t = {} s</td>", significant(*t));
            }
            None => out.push_str("<td>—</td>"),
        }
    }
    out.push_str("</tr></thead><tbody>\n");
    let mut names: Vec<&str> = METRIC_DOCS.iter().map(|d| d.name).collect();
    let mut extra: Vec<&str> = runs
        .iter()
        .filter_map(|r| r.metrics)
        .flat_map(|m| m.keys().map(String::as_str))
        .filter(|k| !names.contains(k))
        .collect();
    extra.sort_unstable();
    extra.dedup();
    names.extend(extra);
    let first = facts.first().cloned().unwrap_or_default();
    for name in names {
        // A metric no run has a value of (e.g. the tracking metrics of an
        // open-loop run, which has no reference) is left out.
        if !runs.iter().any(|r| {
            r.metrics
                .and_then(|m| m.get(name))
                .is_some_and(|v| !v.is_null())
        }) {
            continue;
        }
        let _ = write!(
            out,
            "<tr><th title=\"{}\">{}</th><td class=\"window\">{}</td>",
            html(name),
            html(metric_label(name)),
            html(&window_text(name, &first))
        );
        for (i, r) in runs.iter().enumerate() {
            out.push_str(&cell(r.metrics.and_then(|m| m.get(name)), i, name));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody></table>\n");
    if facts
        .iter()
        .any(|f| f.steady_after != first.steady_after || f.observer_after != first.observer_after)
    {
        out.push_str("<p class=\"note\">The folders use different metric windows; the window column gives the first folder's (each folder's are in its scenario below).</p>\n");
    }
    out.push_str("</section>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(columns: &[&str], rows: usize) -> Trace {
        Trace {
            controller: "mine".into(),
            columns: columns.iter().map(|c| c.to_string()).collect(),
            data: columns
                .iter()
                .enumerate()
                .map(|(c, _)| (0..rows).map(|r| (r * 10 + c) as f64 * 0.01).collect())
                .collect(),
        }
    }

    #[test]
    fn controllers_are_labelled_as_the_cli_labels_them() {
        assert_eq!(controller_label("adrc"), "ADRC");
        assert_eq!(controller_label("open_loop"), "open loop");
        assert_eq!(controller_label("lqi"), "lqi");
    }

    #[test]
    fn barrier_ratio_is_the_error_norm_over_kb() {
        let mut tr = trace(&["t", "xe", "ye", "ze", "kb"], 1);
        tr.data = vec![vec![0.0], vec![3.0], vec![0.0], vec![4.0], vec![10.0]];
        assert_eq!(norm_over_kb(&tr), Some(vec![0.5]));
        let tr = trace(&["t", "xe", "ye", "ze"], 3);
        assert_eq!(norm_over_kb(&tr), None, "no kb: no ratio");
    }

    #[test]
    fn virtual_yaw_error_wraps_twice() {
        let pi = std::f64::consts::PI;
        let mut tr = trace(&["t", "psi", "psi_d", "psie_star"], 1);
        // ψ − ψd = 2π − 0.1 → −0.1; minus ψe* = −0.2 → +0.1 rad.
        tr.data = vec![vec![0.0], vec![2.0 * pi], vec![0.1], vec![-0.2]];
        let v = psi_tilde(&tr).unwrap();
        assert!((v[0] - 0.1 * DEG).abs() < 1e-9, "{v:?}");
    }

    /// A trace of every column of the table, each the constant `value`.
    fn every_column(value: f64) -> Trace {
        Trace {
            controller: "adrc".into(),
            columns: columns::ALL.iter().map(|c| c.name.to_string()).collect(),
            data: columns::ALL.iter().map(|_| vec![value; 3]).collect(),
        }
    }

    #[test]
    fn every_panel_trace_reads_columns_of_the_table() {
        // The earth-frame and body-frame sections, with and without limits:
        // every trace of every panel finds its columns in a run that has
        // every column of the table (a misspelt name would find none).
        let tr = every_column(0.5);
        for earth in [false, true] {
            for (id, _, panels) in sections([Some(1.0); 3], earth) {
                for panel in panels {
                    for (label, derive, _) in &panel.traces {
                        assert!(
                            derive(&tr).is_some(),
                            "{id}: `{}`{label} reads a column the table does not have",
                            panel.title
                        );
                    }
                }
            }
        }
    }
}
