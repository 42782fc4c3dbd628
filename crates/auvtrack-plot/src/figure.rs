//! A back-end independent description of a figure: a title and rows of
//! panels, each panel a set of labelled lines (and shaded bands), plus the
//! axis-range rules every panel follows. [`crate::render`] draws it.

use plotters::style::RGBColor;

/// Horizontal axis description of time-series plots.
pub(crate) const TIME_LABEL: &str = "time t [s]";

/// One output figure, written as `name.png` and `name.svg`.
pub(crate) struct Figure {
    /// File base name (an interface: see [`crate::FIGURE_NAMES`]).
    pub name: &'static str,
    /// Title drawn above all panels.
    pub title: String,
    /// Canvas size in pixels (width, height).
    pub size: (u32, u32),
    /// Lines of text under the title (what the event tags mean), each in
    /// its colour.
    pub notes: Vec<(String, RGBColor)>,
    /// Panels row by row; each row is split among its panels in
    /// proportion to their [`Panel::weight`].
    pub rows: Vec<Vec<Panel>>,
}

/// One drawing area of a figure.
pub(crate) enum Panel {
    /// A 2-D plot (time series or a plane projection of the path).
    Plane(Plot),
    /// A 3-D view of paths.
    Space(SpacePlot),
}

impl Panel {
    /// Relative width of the panel in its row.
    pub fn weight(&self) -> f64 {
        match self {
            Self::Plane(plot) => plot.weight,
            Self::Space(_) => 1.0,
        }
    }
}

/// How a [`Points`] set is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Shape {
    /// A hollow circle (waypoints).
    Circle,
    /// A cross (where a run ended early).
    Cross,
}

/// Labelled single points, e.g. waypoints or the place a run ended.
#[derive(Clone, Debug)]
pub(crate) struct Points<P> {
    /// Legend entry; empty for no entry.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// Symbol.
    pub shape: Shape,
    /// Points in data coordinates.
    pub points: Vec<P>,
}

/// An event on a time axis: a dashed vertical line with a short tag above
/// the plotting area (explained in the figure's notes).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Marker {
    /// Time \[s\].
    pub x: f64,
    /// Short tag, e.g. "E1" or "SMC end".
    pub tag: String,
    /// Colour of line and tag.
    pub color: RGBColor,
}

/// How the vertical axis of a [`Plot`] maps values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Scale {
    /// Linear axis; the range covers all finite values plus a margin.
    Linear,
    /// Base-10 logarithmic axis for magnitudes; values below the lower
    /// limit (zero crossings) are drawn at the limit.
    Log,
}

/// A labelled polyline. Points with a non-finite coordinate break the line.
#[derive(Clone, Debug)]
pub(crate) struct Line<P> {
    /// Legend entry; empty for no entry.
    pub label: String,
    /// Stroke colour.
    pub color: RGBColor,
    /// Dashed instead of solid.
    pub dashed: bool,
    /// Stroke width \[px\].
    pub width: u32,
    /// Drawn before (below) the other lines.
    pub below: bool,
    /// Points in data coordinates.
    pub points: Vec<P>,
}

/// Stroke width of data lines \[px\].
pub(crate) const LINE_WIDTH: u32 = 2;

/// A shaded region between a lower and an upper curve, e.g. ±kb(t).
#[derive(Clone, Debug)]
pub(crate) struct Band {
    /// Legend entry.
    pub label: String,
    /// Fill colour (drawn translucent) and edge colour.
    pub color: RGBColor,
    /// (x, lower, upper) triples in x order.
    pub points: Vec<(f64, f64, f64)>,
}

/// A 2-D plot.
pub(crate) struct Plot {
    /// Caption above the plot.
    pub title: String,
    /// Horizontal axis description with unit.
    pub x_label: String,
    /// Vertical axis description with unit.
    pub y_label: String,
    /// Vertical axis mapping.
    pub scale: Scale,
    /// Shaded bands, drawn below the lines.
    pub bands: Vec<Band>,
    /// The lines.
    pub lines: Vec<Line<(f64, f64)>>,
    /// Single points drawn on top of the lines.
    pub points: Vec<Points<(f64, f64)>>,
    /// Values past the top of the axis (e.g. runs that ended early), as
    /// (colour, x positions): drawn as triangles on the upper edge.
    pub past_top: Vec<(RGBColor, Vec<f64>)>,
    /// The horizontal range is exactly the data's (time axes) instead of
    /// data plus margin.
    pub tight_x: bool,
    /// Data units per pixel equal on both axes (plane views of the path).
    pub equal_aspect: bool,
    /// The vertical values are −z: tick labels show z, so depth reads
    /// downwards.
    pub depth_axis: bool,
    /// Events marked as tagged vertical lines (fault times, early ends).
    pub markers: Vec<Marker>,
    /// Relative width of the panel in its row.
    pub weight: f64,
}

impl Plot {
    /// An empty time-series plot over t.
    pub fn time_series(title: String, y_label: String) -> Self {
        Self {
            title,
            x_label: TIME_LABEL.to_string(),
            y_label,
            scale: Scale::Linear,
            bands: Vec::new(),
            lines: Vec::new(),
            points: Vec::new(),
            past_top: Vec::new(),
            tight_x: true,
            equal_aspect: false,
            depth_axis: false,
            markers: Vec::new(),
            weight: 1.0,
        }
    }

    /// True for plots over time (the ones that get event markers).
    pub fn is_time_series(&self) -> bool {
        self.x_label == TIME_LABEL
    }

    /// Every finite (x, y) that sets the ranges: the lines and bands, the
    /// single points only when there is no line data (the axes follow the
    /// simulated data; a waypoint far beyond it is not drawn).
    fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
        let has_lines = self.lines.iter().any(|l| l.points.iter().any(finite));
        let lines = self.lines.iter().flat_map(|l| l.points.iter().copied());
        let singles = self
            .points
            .iter()
            .filter(move |_| !has_lines)
            .flat_map(|p| p.points.iter().copied());
        let lines = lines.chain(singles);
        let bands = self
            .bands
            .iter()
            .flat_map(|b| b.points.iter().flat_map(|&(x, lo, hi)| [(x, lo), (x, hi)]));
        lines
            .chain(bands)
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    }

    /// The (x, y) ranges to draw: from the data with a margin (see
    /// [`Scale`]); `pixels` is the size of the plotting area, used for
    /// [`Plot::equal_aspect`].
    pub fn ranges(&self, pixels: (f64, f64)) -> ((f64, f64), (f64, f64)) {
        let x = if self.tight_x {
            padded(self.points().map(|p| p.0), 0.0)
        } else {
            padded(self.points().map(|p| p.0), MARGIN)
        };
        let y = match self.scale {
            Scale::Linear => padded(self.points().map(|p| p.1), MARGIN),
            Scale::Log => decades(self.points().map(|p| p.1)),
        };
        if self.equal_aspect && self.scale == Scale::Linear {
            equalised(x, y, pixels)
        } else {
            (x, y)
        }
    }
}

/// Where a [`Plot`] is drawn: axis ranges and the legend corner.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Layout {
    /// Horizontal range.
    pub x: (f64, f64),
    /// Vertical range.
    pub y: (f64, f64),
    /// Legend corner.
    pub legend: Corner,
}

/// A corner of a plotting area, for the legend box; in order of preference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Corner {
    /// Top right.
    UpperRight,
    /// Top left.
    UpperLeft,
    /// Bottom right.
    LowerRight,
    /// Bottom left.
    LowerLeft,
}

/// Height of one row of values drawn past the top \[px\] (see
/// [`Plot::past_top`]).
pub(crate) const PAST_TOP_ROW: f64 = 16.0;

/// Cells per side of the coarse raster [`Plot::legend_corner`] draws the
/// lines into.
const COVERAGE_GRID: usize = 60;

impl Plot {
    /// Number of legend entries (labelled lines and bands).
    pub fn legend_entries(&self) -> usize {
        let lines = self.lines.iter().filter(|l| !l.label.is_empty()).count();
        let points = self.points.iter().filter(|p| !p.label.is_empty()).count();
        lines + points + self.bands.iter().filter(|b| !b.label.is_empty()).count()
    }

    /// Axis ranges and legend corner for a plotting area of `pixels` and a
    /// legend box of `legend` pixels (width, height). The legend goes to the
    /// corner where it hides the least ([`Plot::legend_corner`]); when it
    /// would hide data in every corner, the vertical range is extended
    /// upwards until the legend fits above the data, top right (top left
    /// when more values past the top are drawn on the right).
    pub fn layout(&self, pixels: (f64, f64), legend: (f64, f64)) -> Layout {
        let (x, y) = self.ranges(pixels);
        let (w, h) = (pixels.0.max(1.0), pixels.1.max(1.0));
        // Headroom for the rows of values past the top, so that they hang
        // above the data.
        let headroom = (PAST_TOP_ROW * self.past_top.len() as f64 / h).min(0.5);
        let y = if headroom > 0.0 {
            let top = self.points().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
            match self.scale {
                Scale::Linear => (y.0, y.1.max(y.0 + (top - y.0) / (1.0 - headroom))),
                Scale::Log => {
                    let (lo, top) = (y.0.log10(), top.max(y.0).log10());
                    (y.0, y.1.max(10f64.powf(lo + (top - lo) / (1.0 - headroom))))
                }
            }
        } else {
            y
        };
        let legend_box = ((legend.0 / w).min(1.0), (legend.1 / h).min(0.5));
        let (corner, hidden) = self.legend_corner((x, y), legend_box);
        if self.legend_entries() == 0 || hidden == 0 || self.equal_aspect {
            return Layout {
                x,
                y,
                legend: corner,
            };
        }
        // On the axis' own scale (log10 for a log axis): the data top must
        // stay below the legend box.
        let axis = |v: f64| match self.scale {
            Scale::Linear => v,
            Scale::Log => v.max(y.0).log10(),
        };
        let top = self
            .points()
            .map(|p| axis(p.1))
            .fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = (axis(y.0), axis(y.1));
        let needed = lo + (top - lo) / (1.0 - legend_box.1);
        let hi = hi.max(needed);
        let y = match self.scale {
            Scale::Linear => (y.0, hi),
            Scale::Log => (y.0, 10f64.powf(hi)),
        };
        // Above the data, on the side with fewer values past the top.
        let in_box = |right: bool| {
            self.past_top
                .iter()
                .flat_map(|(_, xs)| xs)
                .filter(|&&v| {
                    let f = (v - x.0) / (x.1 - x.0);
                    if right {
                        f >= 1.0 - legend_box.0
                    } else {
                        f <= legend_box.0
                    }
                })
                .count()
        };
        let legend = if in_box(true) > in_box(false) {
            Corner::UpperLeft
        } else {
            Corner::UpperRight
        };
        Layout { x, y, legend }
    }

    /// The corner where a legend box of `legend_box` (fractions of the
    /// plotting area) hides the least of the lines and band edges, and how
    /// much it hides there: the lines are traced into a coarse raster of
    /// the plotting area (for the axis `ranges` the plot is drawn with) and
    /// the covered cells under the box counted; ties go to the first corner
    /// of [`Corner`].
    pub fn legend_corner(
        &self,
        ranges: ((f64, f64), (f64, f64)),
        legend_box: (f64, f64),
    ) -> (Corner, usize) {
        let ((x0, x1), (y0, y1)) = ranges;
        let fraction = |v: f64, lo: f64, hi: f64| (v - lo) / (hi - lo);
        let to_unit = |(x, y): (f64, f64)| {
            let fy = match self.scale {
                Scale::Linear => fraction(y, y0, y1),
                Scale::Log => fraction(y.max(y0).log10(), y0.log10(), y1.log10()),
            };
            (fraction(x, x0, x1), fy)
        };
        let n = COVERAGE_GRID;
        let mut covered = vec![false; n * n];
        let mut mark = |(fx, fy): (f64, f64)| {
            if (0.0..=1.0).contains(&fx) && (0.0..=1.0).contains(&fy) {
                let cell = |f: f64| ((f * n as f64) as usize).min(n - 1);
                covered[cell(fy) * n + cell(fx)] = true;
            }
        };
        let band_edges = self.bands.iter().flat_map(|b| {
            let lower = b
                .points
                .iter()
                .map(|&(x, lo, _)| (x, lo))
                .collect::<Vec<_>>();
            let upper = b
                .points
                .iter()
                .map(|&(x, _, hi)| (x, hi))
                .collect::<Vec<_>>();
            [lower, upper]
        });
        let singles = self
            .points
            .iter()
            .flat_map(|p| p.points.iter().map(|&q| vec![q]));
        let polylines = self
            .lines
            .iter()
            .map(|l| l.points.clone())
            .chain(band_edges)
            .chain(singles);
        for points in polylines {
            let unit: Vec<(f64, f64)> = points
                .into_iter()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(to_unit)
                .collect();
            for pair in unit.windows(2) {
                let ((ax, ay), (bx, by)) = (pair[0], pair[1]);
                let steps = ((bx - ax).abs().max((by - ay).abs()) * 2.0 * n as f64)
                    .ceil()
                    .clamp(1.0, 4.0 * n as f64) as usize;
                for k in 0..=steps {
                    let s = k as f64 / steps as f64;
                    mark((ax + s * (bx - ax), ay + s * (by - ay)));
                }
            }
            if let [single] = unit[..] {
                mark(single);
            }
        }
        // Values past the top hang from the top edge, a row per series
        // (about four cells each).
        let rows = 4 * self.past_top.len();
        for (_, xs) in &self.past_top {
            for &x in xs {
                for k in 0..=rows {
                    mark((fraction(x, x0, x1), 1.0 - k as f64 / n as f64));
                }
            }
        }
        let cells = |fraction: f64| ((fraction * n as f64).ceil() as usize).clamp(1, n);
        let (bw, bh) = (cells(legend_box.0), cells(legend_box.1));
        let count = |right: bool, top: bool| {
            let cols = if right { n - bw..n } else { 0..bw };
            let rows = if top { n - bh..n } else { 0..bh };
            rows.flat_map(|r| cols.clone().map(move |c| r * n + c))
                .filter(|&i| covered[i])
                .count()
        };
        [
            (Corner::UpperRight, count(true, true)),
            (Corner::UpperLeft, count(false, true)),
            (Corner::LowerRight, count(true, false)),
            (Corner::LowerLeft, count(false, false)),
        ]
        .into_iter()
        .min_by_key(|&(_, hidden)| hidden)
        .unwrap_or((Corner::UpperRight, 0))
    }
}

/// A 3-D view: world x, y horizontal and depth z drawn downwards.
pub(crate) struct SpacePlot {
    /// Caption above the view.
    pub title: String,
    /// Paths as world (x, y, z) points.
    pub lines: Vec<Line<[f64; 3]>>,
    /// Single points (waypoints, early ends) as world (x, y, z).
    pub points: Vec<Points<[f64; 3]>>,
}

impl SpacePlot {
    /// The padded world ranges of x, y and z: of the paths (the simulated
    /// data), of the single points only when there is no path.
    pub fn ranges(&self) -> [(f64, f64); 3] {
        let finite = |p: &[f64; 3]| p.iter().all(|v| v.is_finite());
        let has_lines = self.lines.iter().any(|l| l.points.iter().any(finite));
        core::array::from_fn(|axis| {
            let values = self
                .lines
                .iter()
                .flat_map(|l| l.points.iter().map(|p| p[axis]))
                .chain(
                    self.points
                        .iter()
                        .filter(|_| !has_lines)
                        .flat_map(|s| s.points.iter().map(|p| p[axis])),
                );
            padded(values.filter(|v| v.is_finite()), MARGIN)
        })
    }
}

/// Relative margin added on each side of a data range.
const MARGIN: f64 = 0.05;

/// Fraction of the smallest magnitudes of a log axis left below its lower
/// limit, so that the dips of |e| at zero crossings do not set the range.
const LOG_FLOOR_QUANTILE: f64 = 0.01;

/// Range of the finite `values` widened by `margin` of its span on each
/// side; a single value or no value gives a unit-size range.
pub(crate) fn padded(values: impl Iterator<Item = f64>, margin: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= f64::EPSILON * hi.abs().max(lo.abs()).max(f64::MIN_POSITIVE) {
        let half = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - half, hi + half);
    }
    (lo - margin * span, hi + margin * span)
}

/// Whole decades around the positive finite `values`, the lowest
/// [`LOG_FLOOR_QUANTILE`] of them left out.
fn decades(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let mut positive: Vec<f64> = values.filter(|v| v.is_finite() && *v > 0.0).collect();
    if positive.is_empty() {
        return (1e-3, 1.0);
    }
    positive.sort_by(f64::total_cmp);
    let floor_index = (positive.len() as f64 * LOG_FLOOR_QUANTILE) as usize;
    let lo = positive[floor_index.min(positive.len() - 1)];
    let hi = positive[positive.len() - 1];
    // Nudged outwards so that rounding in powf cannot drop the end decades'
    // tick labels.
    let lo = 10f64.powf(lo.log10().floor()) * (1.0 - 1e-6);
    let hi = 10f64.powf(hi.log10().ceil()).max(lo * 10.0) * (1.0 + 1e-6);
    (lo, hi)
}

/// Widen the shorter of the ranges `x`, `y` so that one data unit has the
/// same length in pixels on both axes of a `pixels` = (w, h) plotting area.
fn equalised(x: (f64, f64), y: (f64, f64), pixels: (f64, f64)) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (pixels.0.max(1.0), pixels.1.max(1.0));
    let (sx, sy) = ((x.1 - x.0) / w, (y.1 - y.0) / h);
    let widen = |r: (f64, f64), factor: f64| {
        let (mid, half) = (0.5 * (r.0 + r.1), 0.5 * (r.1 - r.0) * factor);
        (mid - half, mid + half)
    };
    if sx > sy {
        (x, widen(y, sx / sy))
    } else {
        (widen(x, sy / sx), y)
    }
}

/// Tick label on an axis spanning `span`: up to three decimals without
/// trailing zeros, scientific notation for very small or large magnitudes;
/// rounding noise around zero (below 1e-9 of the span) shows as 0.
pub(crate) fn tick(value: f64, span: f64) -> String {
    let value = if value.abs() < 1e-9 * span.abs() {
        0.0
    } else {
        value
    };
    let a = value.abs();
    if a == 0.0 || !a.is_finite() {
        return if a == 0.0 {
            "0".into()
        } else {
            value.to_string()
        };
    }
    if !(1e-2..1e4).contains(&a) {
        let s = format!("{value:.1e}");
        return s.replace(".0e", "e");
    }
    let s = format!("{value:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padded_range_has_margin_and_survives_degenerate_input() {
        let (lo, hi) = padded([0.0, 10.0].into_iter(), 0.05);
        assert!((lo + 0.5).abs() < 1e-12 && (hi - 10.5).abs() < 1e-12);
        assert_eq!(padded([f64::NAN].into_iter(), 0.05), (-1.0, 1.0));
        let (lo, hi) = padded([2.0, 2.0].into_iter(), 0.05);
        assert!(lo < 2.0 && hi > 2.0);
        let (lo, hi) = padded([0.0].into_iter(), 0.05);
        assert!(lo < 0.0 && hi > 0.0);
    }

    #[test]
    fn log_range_ignores_zero_crossing_dips() {
        let mut v: Vec<f64> = (0..1000)
            .map(|i| 1e-4 * (1.0 + f64::from(i) / 1000.0))
            .collect();
        v.push(1e-12);
        v.push(0.0);
        v.push(0.04);
        let (lo, hi) = decades(v.into_iter());
        assert!((lo / 1e-4 - 1.0).abs() < 1e-5 && lo <= 1e-4, "{lo}");
        assert!((hi / 0.1 - 1.0).abs() < 1e-5 && hi >= 0.1, "{hi}");
    }

    #[test]
    fn equal_aspect_widens_the_shorter_axis() {
        let (x, y) = equalised((0.0, 10.0), (0.0, 10.0), (200.0, 100.0));
        assert_eq!(y, (0.0, 10.0));
        assert!(((x.1 - x.0) - 20.0).abs() < 1e-12);
    }

    #[test]
    fn legend_avoids_the_drawn_corner_or_makes_room_above() {
        let mut plot = Plot::time_series(String::new(), String::new());
        plot.lines.push(Line {
            label: "decay".into(),
            color: RGBColor(0, 0, 0),
            dashed: false,
            width: LINE_WIDTH,
            below: false,
            points: vec![(0.0, 1.0), (0.5, 0.0), (10.0, 0.0)],
        });
        let ranges = ((0.0, 10.0), (0.0, 1.0));
        let legend_box = (0.3, 0.2);
        assert_eq!(
            plot.legend_corner(ranges, legend_box),
            (Corner::UpperRight, 0)
        );
        plot.lines[0].points = vec![(0.0, 0.0), (9.5, 0.0), (10.0, 1.0)];
        assert_eq!(
            plot.legend_corner(ranges, legend_box),
            (Corner::UpperLeft, 0)
        );
        // A line through all four corners: the range grows upwards instead.
        plot.lines[0].points = vec![(0.0, 0.0), (0.0, 1.0), (10.0, 1.0), (10.0, 0.0)];
        let pixels = (1000.0, 500.0);
        let plain = plot.ranges(pixels).1;
        let layout = plot.layout(pixels, (300.0, 100.0));
        assert_eq!(layout.legend, Corner::UpperRight);
        assert_eq!(layout.y.0, plain.0);
        let data_top = (1.0 - plain.0) / (layout.y.1 - layout.y.0);
        assert!(layout.y.1 > plain.1);
        assert!(
            data_top <= 0.8 + 1e-12,
            "data reaches {data_top} of the height"
        );
    }

    #[test]
    fn values_past_the_top_get_headroom_above_the_data() {
        let mut plot = Plot::time_series(String::new(), String::new());
        plot.lines.push(Line {
            label: String::new(),
            color: RGBColor(0, 0, 0),
            dashed: false,
            width: LINE_WIDTH,
            below: false,
            points: vec![(0.0, 0.0), (1.0, 1.0)],
        });
        plot.past_top = vec![
            (RGBColor(0, 0, 0), vec![0.9]),
            (RGBColor(1, 1, 1), vec![0.95]),
        ];
        let pixels = (400.0, 320.0);
        let layout = plot.layout(pixels, (0.0, 0.0));
        let data_top = (1.0 - layout.y.0) / (layout.y.1 - layout.y.0);
        let rows = 2.0 * PAST_TOP_ROW / pixels.1;
        assert!(data_top <= 1.0 - rows + 1e-12, "data reaches {data_top}");
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(0.5, 1.0), "0.5");
        assert_eq!(tick(-2.0, 1.0), "-2");
        assert_eq!(tick(0.0, 1.0), "0");
        assert_eq!(tick(-5.6e-17, 0.5), "0");
        assert_eq!(tick(1e-4, 1e-3), "1e-4");
        assert_eq!(tick(2.5e-3, 1e-2), "2.5e-3");
        assert_eq!(tick(150.0, 700.0), "150");
    }
}
