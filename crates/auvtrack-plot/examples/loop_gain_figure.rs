//! Draw the yaw loop gain G_ψ(t) = ∂r_d/∂r (`docs/model.md` §13.3) of
//! recorded runs into one PNG, with the runaway threshold G = 1 marked.
//!
//! `cargo run --release -p auvtrack-plot --example loop_gain_figure -- OUT.png SECONDS LABEL=RUN.csv...`
//!
//! Each RUN.csv is a trace written by `auvtrack run` (columns `t` and
//! `loop_gain_psi`); only t ≤ SECONDS is drawn.

use std::error::Error;
use std::fs;

use auvtrack_core::columns;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

const SIZE: (u32, u32) = (900, 420);

/// (t, G_ψ) of one CSV trace up to `until` seconds.
fn read(path: &str, until: f64) -> Result<Vec<(f64, f64)>, Box<dyn Error>> {
    let text = fs::read_to_string(path)?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or("empty CSV")?.split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| format!("{path}: no column `{name}`"))
    };
    let (t_col, g_col) = (col("t")?, col(columns::LOOP_GAIN_PSI.name)?);
    let mut out = Vec::new();
    for line in lines {
        let fields: Vec<&str> = line.split(',').collect();
        let t: f64 = fields[t_col].parse()?;
        if t <= until {
            out.push((t, fields[g_col].parse()?));
        }
    }
    Ok(out)
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [out, seconds, runs @ ..] = args.as_slice() else {
        return Err("usage: loop_gain_figure OUT.png SECONDS LABEL=RUN.csv...".into());
    };
    let until: f64 = seconds.parse()?;
    register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular()).map_err(|_| "font")?;
    let mut series = Vec::new();
    for run in runs {
        let (label, path) = run.split_once('=').ok_or("runs are LABEL=PATH")?;
        series.push((label.to_string(), read(path, until)?));
    }
    let finite = series
        .iter()
        .flat_map(|(_, s)| s.iter().map(|p| p.1))
        .filter(|g| g.is_finite());
    let (lo, hi) = finite.fold((0.0_f64, 1.2_f64), |(a, b), g| (a.min(g), b.max(g)));
    let mut rgb = vec![255u8; (SIZE.0 * SIZE.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, SIZE).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Yaw loop gain G_ψ = ∂r_d/∂r, paper-mc run 0 (ADRC)",
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..until, (lo - 0.05)..(hi + 0.05))?;
        chart
            .configure_mesh()
            .x_desc("time t [s]")
            .y_desc("G_ψ [-]")
            .label_style(("sans-serif", 14))
            .draw()?;
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, 1.0), (until, 1.0)],
                6,
                4,
                BLACK.stroke_width(1),
            ))?
            .label("G = 1 (runaway)")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK));
        let colors = [
            RGBColor(200, 30, 30),
            RGBColor(20, 90, 200),
            RGBColor(30, 150, 60),
        ];
        for ((label, points), color) in series.iter().zip(colors.iter().cycle()) {
            let color = *color;
            chart
                .draw_series(LineSeries::new(
                    points.iter().copied(),
                    color.stroke_width(2),
                ))?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
        root.present()?;
    }
    let file = fs::File::create(out)?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), SIZE.0, SIZE.1);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.write_header()?.write_image_data(&rgb)?;
    println!("{out}");
    Ok(())
}
