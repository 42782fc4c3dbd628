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
use crate::figure::{Corner, Figure, Layout, Line, Panel, Plot, Scale, SpacePlot, tick};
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
/// Stroke width of data lines \[px\].
const LINE_WIDTH: u32 = 2;
/// Dash and gap length of dashed lines \[px\].
const DASH: (u32, u32) = (9, 5);

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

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
    let rows = body.split_evenly((figure.rows.len().max(1), 1));
    for (row_area, row) in rows.iter().zip(&figure.rows) {
        let cells = row_area.split_evenly((1, row.len().max(1)));
        for (cell, panel) in cells.iter().zip(row) {
            match panel {
                Panel::Plane(plot) => draw_plot(cell, plot)?,
                Panel::Space(plot) => draw_space(cell, plot)?,
            }
        }
    }
    Ok(())
}

/// Colour of event markers (fault onsets and the like).
const MARKER_COLOR: RGBColor = RGBColor(150, 75, 0);

/// The 2-D panel: mesh with axis descriptions, bands, event markers, lines, legend.
fn draw_plot<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, plot: &Plot) -> DrawResult<DB> {
    let (w, h) = area.dim_in_pixel();
    let plotting_pixels = (
        f64::from(w) - f64::from(2 * PANEL_MARGIN + Y_LABEL_AREA),
        f64::from(h) - f64::from(2 * PANEL_MARGIN + X_LABEL_AREA) - 1.5 * CAPTION_SIZE,
    );
    let layout = plot.layout(plotting_pixels, legend_size(plot));
    let (x, y) = (layout.x, layout.y);
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(PANEL_MARGIN)
        .caption(&plot.title, font(CAPTION_SIZE))
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA);
    match plot.scale {
        Scale::Linear => {
            let chart = builder.build_cartesian_2d(x.0..x.1, y.0..y.1)?;
            fill_plot(chart, plot, &layout)
        }
        Scale::Log => {
            let chart = builder.build_cartesian_2d(x.0..x.1, (y.0..y.1).log_scale())?;
            fill_plot(chart, plot, &layout)
        }
    }
}

/// The legend box of `plot` in pixels (width, height), estimated from the
/// longest label and the number of entries as [`draw_legend`] draws it.
fn legend_size(plot: &Plot) -> (f64, f64) {
    let labels = plot
        .lines
        .iter()
        .map(|l| &l.label)
        .chain(plot.bands.iter().map(|b| &b.label));
    let longest = labels.map(|l| l.chars().count()).max().unwrap_or(0);
    let entries = plot.legend_entries() as f64;
    (
        0.6 * LEGEND_SIZE * longest as f64 + f64::from(LEGEND_SYMBOL + 3 * LEGEND_MARGIN),
        entries * (LEGEND_SIZE + 4.0) + f64::from(3 * LEGEND_MARGIN),
    )
}

/// Draw the contents of `plot` into a built 2-D chart of vertical axis `Y`
/// laid out by `layout`.
fn fill_plot<'a, DB, Y>(
    mut chart: ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    plot: &Plot,
    layout: &Layout,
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
    let visible = plot.markers.iter().filter(|(x, _)| (x0..=x1).contains(x));
    for (row, (x, label)) in visible.enumerate() {
        // Labels of nearby events are staggered over three rows.
        let drop = 0.06 * (row % 3) as f64;
        let label_y = match plot.scale {
            Scale::Linear => y1 - drop * (y1 - y0),
            Scale::Log => y1 * (y0 / y1).powf(drop),
        };
        let style = MARKER_COLOR.stroke_width(1);
        chart.draw_series(std::iter::once(DashedPathElement::new(
            vec![(*x, y0), (*x, y1)],
            6,
            4,
            style,
        )))?;
        chart.draw_series(std::iter::once(Text::new(
            format!(" {label}"),
            (*x, label_y),
            font(TICK_SIZE).color(&MARKER_COLOR),
        )))?;
    }
    let floor = y0;
    let log = plot.scale == Scale::Log;
    for line in &plot.lines {
        let points = line.points.iter().map(|&(x, y)| {
            let y = if log { y.max(floor) } else { y };
            (x.is_finite() && y.is_finite()).then_some((x, y))
        });
        draw_line(&mut chart, line, points)?;
    }
    draw_legend(&mut chart, layout.legend)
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
    draw_legend(&mut chart, Corner::UpperLeft)
}

/// Draw one line on any chart, broken where `points` has `None`; the first
/// piece carries the legend entry.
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
    let style = line.color.stroke_width(LINE_WIDTH);
    let mut labelled = line.label.is_empty();
    let mut pieces: Vec<Vec<P>> = vec![Vec::new()];
    for point in points {
        match (point, pieces.last_mut()) {
            (Some(p), Some(piece)) => piece.push(p),
            (None, Some(piece)) if !piece.is_empty() => pieces.push(Vec::new()),
            _ => {}
        }
    }
    for piece in pieces.into_iter().filter(|piece| piece.len() > 1) {
        let anno = if line.dashed {
            chart.draw_series(std::iter::once(DashedPathElement::new(
                piece, DASH.0, DASH.1, style,
            )))?
        } else {
            chart.draw_series(std::iter::once(PathElement::new(piece, style)))?
        };
        if !labelled {
            labelled = true;
            let dashed = line.dashed;
            anno.label(line.label.as_str()).legend(move |(x, y)| {
                let ends = vec![(x, y), (x + 24, y)];
                if dashed {
                    DashedPathElement::new(ends, 8, 4, style).into_dyn()
                } else {
                    PathElement::new(ends, style).into_dyn()
                }
            });
        }
    }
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
    use crate::Series;
    use auvtrack_core::Sample;

    /// Every figure of `runs` drawn into memory as SVG.
    fn draw_all_svg(runs: &[Series<'_>]) -> Vec<String> {
        crate::font::register(Path::new("memory")).expect("font");
        crate::figures::all(runs, false)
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
        let runs = [Series {
            label: "SMC",
            samples: &samples,
        }];
        let svgs = draw_all_svg(&runs);
        assert_eq!(svgs.len(), crate::FIGURE_NAMES.len());
        assert!(svgs.iter().all(|svg| svg.contains("<polyline")));
        assert!(
            svgs.iter()
                .all(|svg| !svg.contains("NaN") && !svg.contains("inf"))
        );
    }

    #[test]
    fn a_single_sample_gives_figures_without_lines_but_no_panic() {
        let sample = auvtrack_core::paper::adrc_loop().step();
        let runs = [Series {
            label: "ADRC",
            samples: &[sample],
        }];
        assert_eq!(draw_all_svg(&runs).len(), crate::FIGURE_NAMES.len());
    }
}
