//! The charts of a report as plain data, serialised to the page's JSON and
//! drawn by `app.js` (uPlot for time series, sorted metrics and the
//! campaign scatter; a 2-D canvas of its own for the 3-D path and the plane
//! views).

use std::fmt::Write as _;

use serde::Serialize;

/// One line of a chart.
#[derive(Clone, Debug, Serialize)]
pub(crate) struct Series {
    /// Legend label (empty: not in the legend).
    pub label: String,
    /// Index of its column in the store.
    pub col: usize,
    /// Run (colour) index; `None` for a reference or bound (grey).
    pub run: Option<usize>,
    /// Dashed.
    pub dash: bool,
    /// Factor applied when drawing (−1 draws −kb from kb).
    pub scale: f64,
}

/// A horizontal guide line.
#[derive(Clone, Debug, Serialize)]
pub(crate) struct Guide {
    /// Its height.
    pub value: f64,
    /// What it marks.
    pub label: String,
}

/// A labelled vertical line on every time axis (a fault, an early end).
#[derive(Clone, Debug, Serialize)]
pub(crate) struct Marker {
    /// Time \[s\].
    pub t: f64,
    /// What happens there.
    pub label: String,
    /// `fault` or `end`.
    pub kind: &'static str,
}

/// A 3-D path: columns of x, y, z.
#[derive(Clone, Debug, Serialize)]
pub(crate) struct PathRef {
    /// Legend label.
    pub label: String,
    /// Run (colour) index; `None` for the reference.
    pub run: Option<usize>,
    /// Column of x.
    pub x: usize,
    /// Column of y.
    pub y: usize,
    /// Column of z.
    pub z: usize,
    /// Dashed (the reference).
    pub dash: bool,
}

/// One chart of the page.
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub(crate) enum Chart {
    /// A time series on a shared (linked) time axis.
    Time {
        /// Title.
        title: String,
        /// y-axis label.
        y: String,
        /// Column of its time axis.
        axis: usize,
        /// Lines.
        series: Vec<Series>,
        /// Horizontal guides.
        guides: Vec<Guide>,
        /// Logarithmic y axis.
        log: bool,
    },
    /// A line/point chart against a column that is not time (not linked).
    Xy {
        /// Title.
        title: String,
        /// x-axis label.
        x: String,
        /// y-axis label.
        y: String,
        /// Column of x.
        xcol: usize,
        /// Lines (drawn with points).
        series: Vec<Series>,
        /// Horizontal guides.
        guides: Vec<Guide>,
    },
    /// The rotatable 3-D path.
    Path3d {
        /// Paths.
        paths: Vec<PathRef>,
    },
    /// A plane view of the paths: coordinates `dims` (0 x, 1 y, 2 z).
    Plane {
        /// Title.
        title: String,
        /// Horizontal and vertical coordinate.
        dims: [usize; 2],
        /// Paths.
        paths: Vec<PathRef>,
    },
    /// A campaign's draws: a chosen parameter against a chosen outcome,
    /// coloured by how each run ended.
    Scatter {
        /// Title.
        title: String,
        /// (name, column) of the parameters drawn.
        params: Vec<(String, usize)>,
        /// (label, column) of the outcomes.
        outcomes: Vec<(String, usize)>,
        /// Controller of each row.
        controller: Vec<String>,
        /// End reason of each row.
        end: Vec<String>,
    },
}

/// Add `chart` to `charts` and its placeholder element (CSS `class`) to
/// `html`: `app.js` draws chart i into `#chart-i`.
pub(crate) fn place(html: &mut String, charts: &mut Vec<Chart>, class: &str, chart: Chart) {
    let _ = write!(
        html,
        "<div class=\"{class}\" id=\"chart-{}\"></div>",
        charts.len()
    );
    charts.push(chart);
}
