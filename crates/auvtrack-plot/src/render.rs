//! Drawing [`Figure`]s with plotters: one generic renderer for the bitmap
//! (PNG) and SVG back ends, one panel function per panel kind, one line
//! function for every line of every panel.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::PlotError;
use crate::figure::{
    Corner, Figure, Layout, Line, Marker, PAST_TOP_ROW, Panel, Plot, Points, Scale, Shape,
    SpacePlot, tick,
};
use crate::font::FAMILY;

/// Figure title size \[px\].
const TITLE_SIZE: f64 = 30.0;
/// Panel caption size \[px\].
const CAPTION_SIZE: f64 = 22.0;
/// Axis description size \[px\].
const AXIS_SIZE: f64 = 18.0;
/// Tick label size \[px\].
const TICK_SIZE: f64 = 15.0;
/// Legend text size \[px\].
const LEGEND_SIZE: f64 = 15.0;
/// Width of the line sample in front of a legend entry \[px\].
const LEGEND_SYMBOL: u32 = 30;
/// Padding inside the legend box \[px\].
const LEGEND_MARGIN: u32 = 8;
/// Space around each panel \[px\].
const PANEL_MARGIN: u32 = 14;
/// Height of the x tick labels plus description \[px\].
const X_LABEL_AREA: u32 = 50;
/// Width of the y tick labels plus description \[px\].
const Y_LABEL_AREA: u32 = 88;
/// Size of the point symbols (waypoints, early ends) \[px\].
const POINT_SIZE: i32 = 7;
/// Height of one row of event tags above a plotting area \[px\].
const TAG_ROW: f64 = TICK_SIZE + 5.0;
/// Size of a note line under the figure title \[px\].
const NOTE_SIZE: f64 = 16.0;
/// Dash and gap length of dashed lines \[px\].
const DASH: (u32, u32) = (9, 5);

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Get `dir` ready for figures: the embedded font registered, the folder
/// created if missing.
pub(crate) fn prepare_dir(dir: &Path) -> Result<(), PlotError> {
    crate::font::register(dir)?;
    std::fs::create_dir_all(dir).map_err(|source| PlotError::CreateDir {
        path: dir.to_path_buf(),
        source,
    })
}

/// Write every figure as PNG and SVG into `dir`; the paths in figure order,
/// PNG before SVG. Figures are drawn concurrently, one thread each.
pub(crate) fn write_all(dir: &Path, figures: &[Figure]) -> Result<Vec<PathBuf>, PlotError> {
    let written: Vec<Result<[PathBuf; 2], PlotError>> = std::thread::scope(|scope| {
        let handles: Vec<_> = figures
            .iter()
            .map(|figure| scope.spawn(move || write(dir, figure)))
            .collect();
        handles
            .into_iter()
            .zip(figures)
            .map(|(handle, figure)| {
                handle.join().unwrap_or_else(|_| {
                    Err(PlotError::Draw {
                        path: dir.join(figure.name),
                        message: "the drawing thread panicked".to_string(),
                    })
                })
            })
            .collect()
    });
    let mut paths = Vec::with_capacity(2 * figures.len());
    for pair in written {
        paths.extend(pair?);
    }
    Ok(paths)
}

/// Draw `figure` on both back ends and save `NAME.png` and `NAME.svg`.
fn write(dir: &Path, figure: &Figure) -> Result<[PathBuf; 2], PlotError> {
    let png = dir.join(format!("{}.png", figure.name));
    let (width, height) = figure.size;
    let mut rgb = vec![0u8; 3 * width as usize * height as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, figure.size).into_drawing_area();
        draw_figure(&root, figure)
            .and_then(|()| root.present())
            .map_err(|e| draw_error(&png, e))?;
    }
    let encoded = encode_png(figure.size, &rgb).map_err(|e| PlotError::Draw {
        path: png.clone(),
        message: format!("PNG encoding failed: {e}"),
    })?;
    std::fs::write(&png, encoded).map_err(|e| PlotError::Draw {
        path: png.clone(),
        message: e.to_string(),
    })?;
    let svg = dir.join(format!("{}.svg", figure.name));
    {
        let root = SVGBackend::new(&svg, figure.size).into_drawing_area();
        draw_figure(&root, figure)
            .and_then(|()| root.present())
            .map_err(|e| draw_error(&svg, e))?;
    }
    Ok([png, svg])
}

/// PNG file contents of an 8-bit RGB image: default deflate with the fixed
/// "up" filter. Measured on the paper figures against what plotters' own
/// file output does (the `image` crate: fast deflate, adaptive filter): a
/// third of the file size (about 100 kB per figure) and about twice as fast
/// in debug builds, where the adaptive filter dominated; in release builds
/// a figure set takes about 0.3 s instead of 0.13 s.
fn encode_png((width, height): (u32, u32), rgb: &[u8]) -> Result<Vec<u8>, png::EncodingError> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Default);
    encoder.set_filter(png::FilterType::Up);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::NonAdaptive);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(bytes)
}

fn draw_error<E: std::error::Error + Send + Sync>(
    path: &Path,
    error: DrawingAreaErrorKind<E>,
) -> PlotError {
    PlotError::Draw {
        path: path.to_path_buf(),
        message: error.to_string(),
    }
}

/// The embedded font at `size` pixels.
fn font(size: f64) -> TextStyle<'static> {
    (FontFamily::Name(FAMILY), size).into_font().color(&BLACK)
}

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &Figure,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let root = root.margin(TITLE_SIZE as u32 / 3, 0, 0, 0);
    let title = FontDesc::new(FontFamily::Name(FAMILY), TITLE_SIZE, FontStyle::Bold).color(&BLACK);
    let body = root.titled(&figure.title, title)?;
    let (width, _) = body.dim_in_pixel();
    let lines = note_lines(
        &figure.notes,
        f64::from(width) - 2.0 * f64::from(PANEL_MARGIN),
    );
    let note_height = (lines.len() as f64 * (NOTE_SIZE + 4.0)).ceil() as i32;
    for (row, (text, color)) in lines.iter().enumerate() {
        let y = row as i32 * (NOTE_SIZE as i32 + 4);
        body.draw(&Text::new(
            text.as_str(),
            (PANEL_MARGIN as i32, y),
            font(NOTE_SIZE).color(color),
        ))?;
    }
    let body = body.margin(note_height.max(0) as u32, 0, 0, 0);
    let (width, height) = body.dim_in_pixel();
    let row_height = f64::from(height) / figure.rows.len().max(1) as f64;
    let breaks: Vec<i32> = (1..figure.rows.len())
        .map(|r| (r as f64 * row_height).round() as i32)
        .collect();
    let rows = body.split_by_breakpoints([] as [i32; 0], breaks);
    for (row_area, row) in rows.iter().zip(&figure.rows) {
        let total: f64 = row
            .iter()
            .map(Panel::weight)
            .sum::<f64>()
            .max(f64::MIN_POSITIVE);
        let mut acc = 0.0;
        let breaks: Vec<i32> = row[..row.len().saturating_sub(1)]
            .iter()
            .map(|panel| {
                acc += panel.weight();
                (acc / total * f64::from(width)).round() as i32
            })
            .collect();
        let cells = row_area.split_by_breakpoints(breaks, [] as [i32; 0]);
        for (cell, panel) in cells.iter().zip(row) {
            match panel {
                Panel::Plane(plot) => draw_plot(cell, plot)?,
                Panel::Space(plot) => draw_space(cell, plot)?,
            }
        }
    }
    Ok(())
}

/// Estimated width of `text` at `size` pixels.
fn text_width(text: &str, size: f64) -> f64 {
    0.6 * size * text.chars().count() as f64
}

/// The notes joined with " · " into lines that fit `width` pixels; a note
/// that does not fit on a line of its own is broken at spaces.
fn note_lines(notes: &[(String, RGBColor)], width: f64) -> Vec<(String, RGBColor)> {
    let mut lines: Vec<(String, RGBColor)> = Vec::new();
    for (note, color) in notes {
        let mut current = String::new();
        for word in note.split(' ') {
            let candidate = if current.is_empty() {
                word.to_string()
            } else {
                format!("{current} {word}")
            };
            if text_width(&candidate, NOTE_SIZE) > width && !current.is_empty() {
                lines.push((current, *color));
                current = format!("    {word}");
            } else {
                current = candidate;
            }
        }
        lines.push((current, *color));
    }
    lines
}

/// Horizontal placement of event tags: for each marker at pixel `x`
/// (ascending or not) the row (0 = just above the plot) and the left edge
/// of its tag, such that tags in one row do not overlap, every tag lies
/// within `0..width`, and the row is the lowest free one.
fn place_tags(tags: &[(f64, f64)], width: f64) -> Vec<(usize, f64)> {
    let mut order: Vec<usize> = (0..tags.len()).collect();
    order.sort_by(|&a, &b| tags[a].0.total_cmp(&tags[b].0));
    let mut row_ends: Vec<f64> = Vec::new();
    let mut placed = vec![(0, 0.0); tags.len()];
    for i in order {
        let (x, w) = tags[i];
        let left = (x + 3.0).min(width - w).max(0.0);
        let row = row_ends
            .iter()
            .position(|&end| end <= left)
            .unwrap_or(row_ends.len());
        if row == row_ends.len() {
            row_ends.push(0.0);
        }
        row_ends[row] = left + w + 6.0;
        placed[i] = (row, left);
    }
    placed
}

/// The 2-D panel: mesh with axis descriptions, bands, event markers, lines, legend.
fn draw_plot<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, plot: &Plot) -> DrawResult<DB> {
    let (w, h) = area.dim_in_pixel();
    let plotting_width = f64::from(w) - f64::from(2 * PANEL_MARGIN + Y_LABEL_AREA);
    // Event tags go in rows above the plotting area, laid out before the
    // chart is built so that the top margin can make room for them.
    let x_range = plot.ranges((plotting_width, f64::from(h).max(1.0))).0;
    let visible: Vec<&Marker> = plot
        .markers
        .iter()
        .filter(|m| (x_range.0..=x_range.1).contains(&m.x))
        .collect();
    let tags: Vec<(f64, f64)> = visible
        .iter()
        .map(|m| {
            let fx = (m.x - x_range.0) / (x_range.1 - x_range.0);
            (fx * plotting_width, text_width(&m.tag, TICK_SIZE))
        })
        .collect();
    let placed = place_tags(&tags, plotting_width);
    let tag_rows = placed.iter().map(|p| p.0 + 1).max().unwrap_or(0);
    let tag_space = (tag_rows as f64 * TAG_ROW).ceil() as u32;
    // The caption on top, shrunk to fit the panel's width; then the tag
    // rows; then the chart.
    let room = f64::from(w) - f64::from(2 * PANEL_MARGIN);
    let caption_size = CAPTION_SIZE
        .min(room / text_width(&plot.title, 1.0).max(1.0))
        .max(10.0);
    let inner = area.margin(PANEL_MARGIN, 0, 0, 0);
    let body = inner.titled(&plot.title, font(caption_size))?;
    let (_, body_h) = body.dim_in_pixel();
    let plotting_pixels = (
        plotting_width,
        f64::from(body_h) - f64::from(PANEL_MARGIN + X_LABEL_AREA + tag_space + 6),
    );
    let layout = plot.layout(plotting_pixels, legend_size(plot));
    let (x, y) = (layout.x, layout.y);
    let mut builder = ChartBuilder::on(&body);
    builder
        .margin(PANEL_MARGIN)
        .margin_top(tag_space + 6)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA);
    let tags = Tags {
        markers: visible,
        placed,
        rows: tag_rows,
    };
    match plot.scale {
        Scale::Linear => {
            let chart = builder.build_cartesian_2d(x.0..x.1, y.0..y.1)?;
            fill_plot(&body, chart, plot, &layout, &tags)
        }
        Scale::Log => {
            let chart = builder.build_cartesian_2d(x.0..x.1, (y.0..y.1).log_scale())?;
            fill_plot(&body, chart, plot, &layout, &tags)
        }
    }
}

/// The event markers of a plot visible in its x range, with their tags'
/// (row, left edge in pixels from the plotting area's left) and row count.
struct Tags<'p> {
    markers: Vec<&'p Marker>,
    placed: Vec<(usize, f64)>,
    rows: usize,
}

/// The legend box of `plot` in pixels (width, height), estimated from the
/// longest label and the number of entries as [`draw_legend`] draws it.
fn legend_size(plot: &Plot) -> (f64, f64) {
    let labels = plot
        .lines
        .iter()
        .map(|l| &l.label)
        .chain(plot.points.iter().map(|p| &p.label))
        .chain(plot.bands.iter().map(|b| &b.label));
    let longest = labels.map(|l| l.chars().count()).max().unwrap_or(0);
    let entries = plot.legend_entries() as f64;
    (
        0.6 * LEGEND_SIZE * longest as f64 + f64::from(LEGEND_SYMBOL + 3 * LEGEND_MARGIN),
        entries * (LEGEND_SIZE + 4.0) + f64::from(3 * LEGEND_MARGIN),
    )
}

/// Draw the contents of `plot` into a built 2-D chart of vertical axis `Y`
/// laid out by `layout`, on the panel `area`.
fn fill_plot<'a, DB, Y>(
    area: &DrawingArea<DB, Shift>,
    mut chart: ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    plot: &Plot,
    layout: &Layout,
    tags: &Tags<'_>,
) -> DrawResult<DB>
where
    DB: DrawingBackend + 'a,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let ((x0, x1), (y0, y1)) = (layout.x, layout.y);
    let x_ticks = |v: &f64| tick(*v, x1 - x0);
    let y_ticks = |v: &f64| tick(if plot.depth_axis { -*v } else { *v }, y1 - y0);
    chart
        .configure_mesh()
        .x_desc(plot.x_label.as_str())
        .y_desc(plot.y_label.as_str())
        .axis_desc_style(font(AXIS_SIZE))
        .label_style(font(TICK_SIZE))
        .x_label_formatter(&x_ticks)
        .y_label_formatter(&y_ticks)
        .x_labels(10)
        .y_labels(8)
        .light_line_style(BLACK.mix(0.04))
        .bold_line_style(BLACK.mix(0.12))
        .draw()?;
    for band in &plot.bands {
        let finite =
            |&&(x, lo, hi): &&(f64, f64, f64)| x.is_finite() && lo.is_finite() && hi.is_finite();
        let upper = band.points.iter().filter(finite).map(|&(x, _, hi)| (x, hi));
        let lower = band
            .points
            .iter()
            .rev()
            .filter(finite)
            .map(|&(x, lo, _)| (x, lo));
        let outline: Vec<(f64, f64)> = upper.chain(lower).collect();
        let color = band.color;
        chart
            .draw_series(std::iter::once(Polygon::new(
                outline,
                color.mix(0.14).filled(),
            )))?
            .label(band.label.as_str())
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 7), (x + 24, y + 7)], color.mix(0.3).filled())
            });
    }
    // The tags sit above the plotting area, row 0 lowest, so they can
    // neither be clipped by it nor hide the legend inside it.
    let (left, top) = chart.backend_coord(&(x0, y1));
    let (base_x, base_y) = area.get_base_pixel();
    for (marker, &(row, offset)) in tags.markers.iter().zip(&tags.placed) {
        let style = marker.color.stroke_width(1);
        chart.draw_series(std::iter::once(DashedPathElement::new(
            vec![(marker.x, y0), (marker.x, y1)],
            6,
            4,
            style,
        )))?;
        let (px, _) = chart.backend_coord(&(marker.x, y1));
        let tag_y = top - base_y - ((row + 1) as f64 * TAG_ROW) as i32;
        let tag_x = left - base_x + offset as i32;
        area.draw(&PathElement::new(
            vec![
                (px - base_x, top - base_y),
                (px - base_x, tag_y + TAG_ROW as i32 - 2),
            ],
            style,
        ))?;
        area.draw(&Text::new(
            marker.tag.as_str(),
            (tag_x, tag_y),
            font(TICK_SIZE).color(&marker.color),
        ))?;
    }
    debug_assert!(tags.placed.iter().all(|p| p.0 < tags.rows.max(1)));
    let floor = y0;
    let log = plot.scale == Scale::Log;
    // The lines marked `below` first, the legend in the given order afterwards.
    let mut order: Vec<&Line<(f64, f64)>> = plot.lines.iter().collect();
    order.sort_by_key(|l| !l.below);
    for line in order {
        let points = line.points.iter().map(|&(x, y)| {
            let y = if log { y.max(floor) } else { y };
            (x.is_finite() && y.is_finite()).then_some((x, y))
        });
        draw_line(&mut chart, line, points)?;
    }
    for line in &plot.lines {
        legend_entry(&mut chart, line)?;
    }
    // One row of triangles per series, hanging from the top edge.
    for (row, (color, xs)) in plot.past_top.iter().enumerate() {
        let (color, r) = (*color, POINT_SIZE);
        let dy = 1 + (PAST_TOP_ROW as i32) * row as i32;
        chart.draw_series(xs.iter().map(|&x| {
            EmptyElement::at((x, y1))
                + Polygon::new(
                    vec![(0, dy), (-r, dy + 2 * r), (r, dy + 2 * r)],
                    color.filled(),
                )
        }))?;
    }
    let ((x0, x1), (y0, y1)) = (layout.x, layout.y);
    for set in &plot.points {
        // Only the points inside the ranges (which follow the lines' data).
        let points = set
            .points
            .iter()
            .filter(|&&(x, y)| (x0..=x1).contains(&x) && (y0..=y1).contains(&y))
            .copied();
        draw_points(&mut chart, set, points)?;
    }
    draw_legend(&mut chart, layout.legend)
}

/// Draw a set of point symbols on any chart, with its legend entry.
fn draw_points<'a, DB, CT, P>(
    chart: &mut ChartContext<'a, DB, CT>,
    set: &Points<impl Sized>,
    points: impl Iterator<Item = P>,
) -> DrawResult<DB>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate<From = P>,
    P: Clone + 'static,
{
    let (color, r) = (set.color, POINT_SIZE);
    let ring = color.stroke_width(2);
    let bar = color.stroke_width(3);
    let anno = match set.shape {
        Shape::Circle => {
            chart.draw_series(points.map(|p| EmptyElement::at(p) + Circle::new((0, 0), r, ring)))?
        }
        Shape::Cross => chart.draw_series(points.map(|p| {
            EmptyElement::at(p)
                + PathElement::new(vec![(-r, -r), (r, r)], bar)
                + PathElement::new(vec![(-r, r), (r, -r)], bar)
        }))?,
    };
    if !set.label.is_empty() {
        let shape = set.shape;
        anno.label(set.label.as_str()).legend(move |(x, y)| {
            let x = x + 12;
            match shape {
                Shape::Circle => Circle::new((x, y), r, ring).into_dyn(),
                // One polyline through both strokes of the cross.
                Shape::Cross => PathElement::new(
                    vec![
                        (x - r, y - r),
                        (x + r, y + r),
                        (x, y),
                        (x + r, y - r),
                        (x - r, y + r),
                    ],
                    bar,
                )
                .into_dyn(),
            }
        });
    }
    Ok(())
}

/// The 3-D panel: world x and y horizontal, depth z drawn downwards.
fn draw_space<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &SpacePlot,
) -> DrawResult<DB> {
    let [x, y, z] = plot.ranges();
    // plotters' vertical axis is its second one: it holds −z.
    let mut chart = ChartBuilder::on(area)
        .margin(PANEL_MARGIN)
        .caption(&plot.title, font(CAPTION_SIZE))
        .build_cartesian_3d(x.0..x.1, -z.1..-z.0, y.0..y.1)?;
    chart.with_projection(|mut projection| {
        projection.yaw = 0.62;
        projection.pitch = 0.32;
        projection.scale = 0.85;
        projection.into_matrix()
    });
    let along_x = |v: &f64| tick(*v, x.1 - x.0);
    let along_y = |v: &f64| tick(*v, y.1 - y.0);
    let depth = |v: &f64| tick(-*v, z.1 - z.0);
    chart
        .configure_axes()
        .label_style(font(TICK_SIZE))
        .x_formatter(&along_x)
        .y_formatter(&depth)
        .z_formatter(&along_y)
        .light_grid_style(BLACK.mix(0.06))
        .bold_grid_style(BLACK.mix(0.15))
        .max_light_lines(2)
        .draw()?;
    // Axis names just outside the edges plotters puts the tick labels on
    // with this projection: x along the front-bottom edge (at y max), y
    // along the right-bottom edge (at x max), depth up the left edge.
    let names = [
        ("x [m]", (0.5 * (x.0 + x.1), -z.1, y.1 + 0.2 * (y.1 - y.0))),
        ("y [m]", (x.1 + 0.2 * (x.1 - x.0), -z.1, 0.5 * (y.0 + y.1))),
        ("depth z [m] ↓", (x.0, -z.0 + 0.08 * (z.1 - z.0), y.1)),
    ];
    for (name, at) in names {
        let style = font(AXIS_SIZE).pos(Pos::new(HPos::Center, VPos::Center));
        chart.plotting_area().draw(&Text::new(name, at, style))?;
    }
    for line in &plot.lines {
        let points = line.points.iter().map(|&[px, py, pz]| {
            [px, py, pz]
                .iter()
                .all(|v| v.is_finite())
                .then_some((px, -pz, py))
        });
        draw_line(&mut chart, line, points)?;
    }
    for line in &plot.lines {
        legend_entry(&mut chart, line)?;
    }
    let inside = |p: &[f64; 3]| {
        p.iter()
            .zip([x, y, z])
            .all(|(v, (lo, hi))| (lo..=hi).contains(v))
    };
    for set in &plot.points {
        // Only the points inside the ranges (which follow the paths' data).
        let points = set
            .points
            .iter()
            .filter(|p| inside(p))
            .map(|&[px, py, pz]| (px, -pz, py));
        draw_points(&mut chart, set, points)?;
    }
    draw_legend(&mut chart, Corner::UpperLeft)
}

/// Draw one line on any chart, broken where `points` has `None`; without a
/// legend entry (see [`legend_entry`]), so that the draw order need not be
/// the legend order.
fn draw_line<'a, DB, CT, P>(
    chart: &mut ChartContext<'a, DB, CT>,
    line: &Line<impl Sized>,
    points: impl Iterator<Item = Option<P>>,
) -> DrawResult<DB>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate<From = P>,
    P: Clone + 'static,
{
    let style = line.color.stroke_width(line.width);
    let mut pieces: Vec<Vec<P>> = vec![Vec::new()];
    for point in points {
        match (point, pieces.last_mut()) {
            (Some(p), Some(piece)) => piece.push(p),
            (None, Some(piece)) if !piece.is_empty() => pieces.push(Vec::new()),
            _ => {}
        }
    }
    let pixel = |p: &P| {
        let (x, y) = chart.as_coord_spec().translate(p);
        (f64::from(x), f64::from(y))
    };
    let pieces: Vec<Vec<P>> = pieces
        .into_iter()
        .flat_map(|piece| split_at_reversals(piece, pixel))
        .collect();
    for piece in pieces.into_iter().filter(|piece| piece.len() > 1) {
        if line.dashed {
            chart.draw_series(std::iter::once(DashedPathElement::new(
                piece, DASH.0, DASH.1, style,
            )))?;
        } else {
            chart.draw_series(std::iter::once(PathElement::new(piece, style)))?;
        }
    }
    Ok(())
}

/// `piece` split at every vertex where the drawn line turns back by more
/// than 120° (in pixels, `pixel` maps a point): the bitmap back end joins
/// wide segments with unlimited miters, which at such a vertex stick out
/// as long spikes; two pieces meeting there have no join.
fn split_at_reversals<P: Clone>(piece: Vec<P>, pixel: impl Fn(&P) -> (f64, f64)) -> Vec<Vec<P>> {
    let px: Vec<(f64, f64)> = piece.iter().map(&pixel).collect();
    let mut pieces = vec![Vec::new()];
    for (i, point) in piece.iter().enumerate() {
        if let Some(current) = pieces.last_mut() {
            current.push(point.clone());
        }
        if i == 0 || i + 1 == piece.len() {
            continue;
        }
        let (a, b, c) = (px[i - 1], px[i], px[i + 1]);
        let (u, v) = ((b.0 - a.0, b.1 - a.1), (c.0 - b.0, c.1 - b.1));
        let (nu, nv) = (u.0.hypot(u.1), v.0.hypot(v.1));
        if nu > 0.0 && nv > 0.0 && (u.0 * v.0 + u.1 * v.1) < -0.5 * nu * nv {
            pieces.push(vec![point.clone()]);
        }
    }
    pieces
}

/// The legend entry of `line` (none for an empty label).
fn legend_entry<'a, DB, CT, P>(
    chart: &mut ChartContext<'a, DB, CT>,
    line: &Line<impl Sized>,
) -> DrawResult<DB>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate<From = P>,
    P: Clone + 'static,
{
    if line.label.is_empty() {
        return Ok(());
    }
    let style = line.color.stroke_width(line.width);
    let dashed = line.dashed;
    chart
        .draw_series(std::iter::empty::<PathElement<P>>())?
        .label(line.label.as_str())
        .legend(move |(x, y)| {
            let ends = vec![(x, y), (x + 24, y)];
            if dashed {
                DashedPathElement::new(ends, 8, 4, style).into_dyn()
            } else {
                PathElement::new(ends, style).into_dyn()
            }
        });
    Ok(())
}

/// The legend box in `corner`, if any series has a label.
fn draw_legend<'a, DB, CT>(chart: &mut ChartContext<'a, DB, CT>, corner: Corner) -> DrawResult<DB>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    let position = match corner {
        Corner::UpperRight => SeriesLabelPosition::UpperRight,
        Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
        Corner::LowerRight => SeriesLabelPosition::LowerRight,
        Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
    };
    chart
        .configure_series_labels()
        .position(position)
        .legend_area_size(LEGEND_SYMBOL)
        .margin(LEGEND_MARGIN)
        .label_font(font(LEGEND_SIZE))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.35))
        .draw()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{FigureOptions, Trace};
    use auvtrack_core::Sample;

    /// Every figure of `runs` drawn into memory as SVG.
    fn draw_all_svg(runs: &[Trace]) -> Vec<String> {
        crate::font::register(Path::new("memory")).expect("font");
        crate::figures::all(runs, &FigureOptions::default())
            .iter()
            .map(|figure| {
                let mut svg = String::new();
                {
                    let root = SVGBackend::with_string(&mut svg, figure.size).into_drawing_area();
                    draw_figure(&root, figure).expect("drawn");
                    root.present().expect("presented");
                }
                svg
            })
            .collect()
    }

    fn trace(label: &str, samples: &[Sample]) -> Trace {
        Trace::from_rows(label, &Sample::COLUMNS, samples.iter().map(Sample::row)).expect("trace")
    }

    #[test]
    fn a_short_diverging_run_is_drawn_where_it_is_finite() {
        let mut closed_loop = auvtrack_core::paper::smc_loop();
        let mut samples: Vec<Sample> = (0..1200).map(|_| closed_loop.step()).step_by(10).collect();
        for sample in &mut samples[100..] {
            sample.state.x = f64::NAN;
            sample.telemetry.errors.e = [f64::INFINITY; 3];
            sample.applied.tau_u = f64::NAN;
            sample.lumped = [f64::NEG_INFINITY; 5];
        }
        let runs = [trace("SMC", &samples).ended_early(9.9, "non-finite state")];
        let svgs = draw_all_svg(&runs);
        assert_eq!(svgs.len(), crate::FIGURE_NAMES.len() - 1);
        assert!(svgs.iter().all(|svg| svg.contains("<polyline")));
        assert!(
            svgs.iter()
                .all(|svg| !svg.contains("NaN") && !svg.contains("inf"))
        );
    }

    #[test]
    fn a_single_sample_gives_figures_without_lines_but_no_panic() {
        let sample = auvtrack_core::paper::adrc_loop().step();
        let runs = [trace("ADRC", &[sample])];
        assert_eq!(draw_all_svg(&runs).len(), crate::FIGURE_NAMES.len() - 1);
    }

    #[test]
    fn event_tags_never_overlap_and_stay_inside_the_panel() {
        let width = 600.0;
        // Close events and one at the right edge, with long tags.
        let tags = [
            (100.0, 80.0),
            (110.0, 80.0),
            (120.0, 80.0),
            (595.0, 80.0),
            (300.0, 40.0),
        ];
        let placed = place_tags(&tags, width);
        for (i, &(row, left)) in placed.iter().enumerate() {
            let w = tags[i].1;
            assert!(left >= 0.0 && left + w <= width, "tag {i} at {left}");
            for (j, &(other_row, other_left)) in placed.iter().enumerate().skip(i + 1) {
                let overlap = left < other_left + tags[j].1 && other_left < left + w;
                assert!(row != other_row || !overlap, "tags {i} and {j} overlap");
            }
        }
        assert_eq!(placed[0].0, 0);
        assert_eq!(placed[4].0, 0, "a free spot in the lowest row is used");
    }

    #[test]
    fn lines_are_split_where_they_turn_back() {
        let id = |p: &(f64, f64)| *p;
        // Up, a spike back down, then on: split at the spike's tip only.
        let piece = vec![(0.0, 0.0), (1.0, 0.0), (1.1, -50.0), (1.2, 0.0), (2.0, 0.0)];
        let pieces = split_at_reversals(piece, id);
        assert_eq!(
            pieces,
            vec![
                vec![(0.0, 0.0), (1.0, 0.0), (1.1, -50.0)],
                vec![(1.1, -50.0), (1.2, 0.0), (2.0, 0.0)]
            ]
        );
        let gentle = vec![(0.0, 0.0), (1.0, 1.0), (2.0, 0.0)];
        assert_eq!(split_at_reversals(gentle.clone(), id), vec![gentle]);
    }

    #[test]
    fn long_notes_are_broken_to_fit() {
        let note = ("word ".repeat(60), RGBColor(0, 0, 0));
        let lines = note_lines(&[note], 400.0);
        assert!(lines.len() > 1);
        assert!(lines.iter().all(|(l, _)| text_width(l, NOTE_SIZE) <= 400.0));
    }
}
