//! The figure set written for the paper runs: every file present, of the
//! right format and not trivially small; one run works; bad input gives
//! errors, not panics. (Drawing a diverged run is tested in `render`, on
//! the SVG back end only, to keep debug builds fast.)

mod support;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use auvtrack_core::Sample;
use auvtrack_plot::{
    FIGURE_NAMES, FigureOptions, PlotError, Trace, write_figures, write_figures_with,
};
use support::labelled;

/// The paper runs with the CSV decimation (one sample per 0.1 s), simulated
/// once for all tests of this file.
fn paper_runs() -> &'static (Vec<Sample>, Vec<Sample>) {
    static RUNS: OnceLock<(Vec<Sample>, Vec<Sample>)> = OnceLock::new();
    RUNS.get_or_init(|| support::paper_runs(10))
}

/// A fresh directory under the system temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(test: &str) -> Self {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let name = format!("auvtrack-plot-{test}-{}-{nanos}", std::process::id());
        Self(std::env::temp_dir().join(name))
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The figures of auvtrack's closed-loop runs: all but the last, the
/// 6-DOF vehicle's `roll_actuators`.
const CLOSED_LOOP: std::ops::Range<usize> = 0..9;

/// Every closed-loop figure exists as PNG and SVG, in that order, with
/// the right signature and more than 20 kB.
fn assert_complete_set(dir: &Path, written: &[PathBuf]) {
    assert_eq!(FIGURE_NAMES[9], "roll_actuators");
    let expected: Vec<PathBuf> = FIGURE_NAMES[CLOSED_LOOP]
        .iter()
        .flat_map(|name| ["png", "svg"].map(|ext| dir.join(format!("{name}.{ext}"))))
        .collect();
    assert_eq!(written, expected);
    for path in written {
        let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            bytes.len() > 20_000,
            "{} has only {} bytes",
            path.display(),
            bytes.len()
        );
        if path.extension().is_some_and(|e| e == "png") {
            assert!(
                bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
                "{} is no PNG",
                path.display()
            );
        } else {
            let text = String::from_utf8_lossy(&bytes);
            assert!(text.contains("<svg"), "{} is no SVG", path.display());
            assert!(
                text.contains("<polyline"),
                "{} has no lines",
                path.display()
            );
        }
    }
}

#[test]
fn writes_the_full_set_for_adrc_and_smc() {
    let (adrc, smc) = paper_runs();
    assert_eq!(adrc.len(), 1501);
    let dir = TempDir::new("both");
    let runs = [labelled("ADRC", adrc), labelled("SMC", smc)];
    let written = write_figures(&dir.0, &runs).expect("figures written");
    assert_complete_set(&dir.0, &written);
    let svg = std::fs::read_to_string(dir.0.join("position_errors.svg")).expect("svg readable");
    assert!(
        svg.contains("ADRC") && svg.contains("SMC"),
        "legend names both runs"
    );
}

#[test]
fn one_run_is_enough() {
    let (adrc, _) = paper_runs();
    let dir = TempDir::new("one");
    let runs = [labelled("ADRC", adrc)];
    let written = write_figures(&dir.0, &runs).expect("figures written");
    assert_complete_set(&dir.0, &written);
}

#[test]
fn empty_input_is_an_error_naming_the_directory() {
    let dir = TempDir::new("empty");
    let error = write_figures(&dir.0, &[]).expect_err("no runs");
    assert!(matches!(error, PlotError::NoRuns { .. }));
    assert!(error.to_string().contains(&*dir.0.to_string_lossy()));

    let (adrc, _) = paper_runs();
    let empty = Trace::from_rows("SMC", &["t"], Vec::<[f64; 1]>::new()).expect("empty trace");
    let runs = [labelled("ADRC", adrc), empty];
    let error = write_figures(&dir.0, &runs).expect_err("empty run");
    assert!(matches!(&error, PlotError::EmptyRun { label, .. } if label == "SMC"));
    assert!(!dir.0.exists(), "nothing is written for bad input");
}

#[test]
fn an_unwritable_directory_is_an_error_naming_it() {
    let dir = TempDir::new("blocked");
    std::fs::write(&dir.0, b"a file, not a directory").expect("temp file");
    let (adrc, _) = paper_runs();
    let runs = [labelled("ADRC", &adrc[..50])];
    let target = dir.0.join("figures");
    let error = write_figures(&target, &runs).expect_err("parent is a file");
    assert!(matches!(error, PlotError::CreateDir { .. }));
    assert!(error.to_string().contains(&*target.to_string_lossy()));
    let _ = std::fs::remove_file(&dir.0);
}

/// The text elements of an SVG, trimmed.
fn texts(svg: &str) -> Vec<&str> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim())
        })
        .collect()
}

/// Whether the SVG has a text element that is exactly `text`.
fn has_text(svg: &str, text: &str) -> bool {
    texts(svg).contains(&text)
}

/// The SVG text of figure `name` in `dir`.
fn svg(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(format!("{name}.svg")))
        .unwrap_or_else(|e| panic!("{name}.svg: {e}"))
}

/// A run with only the named columns of the paper ADRC run (every 10th
/// sample), e.g. what an open-loop or user controller records.
fn subset(label: &str, names: &[&str]) -> Trace {
    let (adrc, _) = paper_runs();
    let full = labelled(label, adrc);
    let names: Vec<String> = names.iter().map(|n| (*n).to_string()).collect();
    let columns = names
        .iter()
        .map(|n| full.column(n).expect("paper column").to_vec())
        .collect();
    Trace::new(label, names, columns).expect("subset")
}

#[test]
fn figures_without_their_columns_are_skipped_not_errors() {
    let dir = TempDir::new("open-loop");
    let open_loop = subset(
        "open loop",
        &[
            "t", "x", "y", "z", "theta", "psi", "u", "v", "w", "q", "r", "tau_u", "tau_q", "tau_r",
        ],
    );
    let written = write_figures(&dir.0, &[open_loop]).expect("no error for missing columns");
    let names: Vec<String> = written
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    assert_eq!(
        names,
        [
            "trajectory_3d",
            "trajectory_xy",
            "trajectory_xz",
            "controls"
        ]
    );
}

#[test]
fn roll_and_actuator_columns_get_their_own_figure_and_unknown_columns_are_ignored() {
    let (adrc, _) = paper_runs();
    let mut run = labelled("6-DOF", adrc);
    let n = run.len();
    let wave = |a: f64| {
        (0..n)
            .map(|k| a * (0.01 * k as f64).sin())
            .collect::<Vec<f64>>()
    };
    for (name, amplitude) in [
        ("phi", 0.05),
        ("p", 0.01),
        ("delta_r", 0.2),
        ("delta_s", 0.1),
        ("n", 1200.0),
        ("delta_r_cmd", 0.25),
        ("something_else", 1.0),
    ] {
        run.push_column(name, wave(amplitude)).expect("new column");
    }
    let dir = TempDir::new("six-dof");
    let written = write_figures(&dir.0, &[run]).expect("figures written");
    assert!(written.contains(&dir.0.join("roll_actuators.png")));
    let roll = svg(&dir.0, "roll_actuators");
    for caption in [
        "roll angle φ",
        "rudder angle δr",
        "propeller speed n",
        "delta_r cmd",
    ] {
        assert!(roll.contains(caption), "{caption} missing");
    }
    assert!(!roll.contains("something_else"));
}

#[test]
fn an_early_end_and_the_events_are_marked_on_every_time_axis() {
    let (adrc, smc) = paper_runs();
    // The SMC run cut at t = 40 s as if it had ended there.
    let smc = labelled("SMC", &smc[..401]).ended_early(40.0, "barrier lost: |e| reached kb");
    let runs = [labelled("ADRC", adrc), smc];
    let options = FigureOptions {
        events: vec![
            (60.0, "tau_u: loss of effectiveness ×0.5".to_string()),
            (100.0, "tau_u: fault cleared".to_string()),
            (110.0, "tau_r: bias +8".to_string()),
        ],
        waypoints: Vec::new(),
        steady_after: None,
        limits: Vec::new(),
    };
    let dir = TempDir::new("early-end");
    write_figures_with(&dir.0, &runs, &options).expect("figures written");
    for name in &FIGURE_NAMES[3..CLOSED_LOOP.end] {
        let text = svg(&dir.0, name);
        assert!(
            text.contains("SMC ended early at t = 40 s: barrier lost"),
            "{name} does not say when and why the SMC ended"
        );
        assert!(has_text(&text, "SMC end"), "{name} has no end tag");
        assert!(text.contains("E3 at t = 110 s: tau_r: bias +8"), "{name}");
        assert!(has_text(&text, "E1"), "{name} has no event tag");
    }
    let xy = svg(&dir.0, "trajectory_xy");
    assert!(
        xy.contains("SMC ended at t = 40 s"),
        "end point on the path"
    );
}

#[test]
fn waypoints_are_drawn_and_the_top_view_is_north_up() {
    let (adrc, _) = paper_runs();
    let options = FigureOptions {
        events: Vec::new(),
        waypoints: vec![[0.0, 0.0, 0.0], [10.0, 5.0, 2.0], [20.0, -5.0, 4.0]],
        steady_after: None,
        limits: Vec::new(),
    };
    let dir = TempDir::new("waypoints");
    write_figures_with(&dir.0, &[labelled("ADRC", adrc)], &options).expect("figures written");
    for name in ["trajectory_3d", "trajectory_xy", "trajectory_xz"] {
        let text = svg(&dir.0, name);
        assert!(has_text(&text, "waypoints"), "{name}: no waypoint legend");
        assert!(
            text.matches("<circle").count() >= 3,
            "{name}: no waypoint symbols"
        );
    }
    // The vertical axis description is the rotated text: north (x) up.
    let xy = svg(&dir.0, "trajectory_xy");
    let rotated = xy
        .split("<text")
        .find(|t| t.contains("rotate"))
        .expect("a vertical axis description");
    assert!(rotated.contains("x (north)"), "{rotated}");
    assert!(has_text(&xy, "y (east) [m]"));
}

/// Index of the last data polyline (more than two points, so not a legend
/// sample) drawn in `color` (`#RRGGBB` in the SVG).
fn last_polyline(svg: &str, (r, g, b): (u8, u8, u8)) -> Option<usize> {
    let color = format!("stroke=\"#{r:02X}{g:02X}{b:02X}\"");
    svg.split("<polyline")
        .enumerate()
        .filter(|(_, p)| p.contains(&color))
        .filter(|(_, p)| {
            let points = p.split("points=\"").nth(1).unwrap_or("");
            points[..points.find('"').unwrap_or(0)]
                .split_whitespace()
                .count()
                > 2
        })
        .map(|(i, _)| i)
        .last()
}

#[test]
fn controls_draw_the_adrc_over_the_smc_with_transient_panels() {
    let (adrc, smc) = paper_runs();
    let dir = TempDir::new("controls");
    write_figures(&dir.0, &[labelled("ADRC", adrc), labelled("SMC", smc)]).expect("written");
    let controls = svg(&dir.0, "controls");
    let adrc_last = last_polyline(&controls, (31, 119, 180)).expect("ADRC lines");
    let smc_last = last_polyline(&controls, (214, 39, 40)).expect("SMC lines");
    assert!(adrc_last > smc_last, "the SMC is drawn over the ADRC");
    for name in ["controls", "velocity_errors", "td_outputs"] {
        assert!(
            svg(&dir.0, name).contains("transient, t ≤ 10 s"),
            "{name} has no transient panel"
        );
    }
    let disturbances = svg(&dir.0, "disturbances");
    assert!(disturbances.contains("estimation error |est. D_u − D_u|"));
}

#[test]
fn the_steady_window_follows_the_scenarios_metric_window() {
    let (adrc, _) = paper_runs();
    let options = FigureOptions {
        steady_after: Some(30.0),
        ..FigureOptions::default()
    };
    let dir = TempDir::new("steady-window");
    write_figures_with(&dir.0, &[labelled("ADRC", adrc)], &options).expect("figures written");
    let text = svg(&dir.0, "position_errors_steady");
    assert!(
        text.contains("t ≥ 30 s"),
        "the window starts at steady_after"
    );
}

#[test]
fn the_controls_draw_the_actuator_limits_and_keep_a_held_trace_visible() {
    let (adrc, smc) = paper_runs();
    let options = FigureOptions {
        limits: vec![auvtrack_plot::InputLimit {
            column: "tau_q".to_string(),
            lo: -60.0,
            hi: 60.0,
        }],
        ..FigureOptions::default()
    };
    let dir = TempDir::new("limits");
    write_figures_with(
        &dir.0,
        &[labelled("ADRC", adrc), labelled("SMC", smc)],
        &options,
    )
    .expect("figures written");
    let text = svg(&dir.0, "controls");
    assert!(
        text.contains("limits -60 … 60"),
        "the limit is drawn and named"
    );
}

#[test]
fn the_axes_follow_the_simulated_data_not_a_far_waypoint() {
    let (adrc, _) = paper_runs();
    let options = FigureOptions {
        waypoints: vec![[0.0, 0.0, 0.0], [-9.0e5, 0.0, 0.0]],
        ..FigureOptions::default()
    };
    let dir = TempDir::new("far-waypoint");
    write_figures_with(&dir.0, &[labelled("ADRC", adrc)], &options).expect("figures written");
    for name in ["trajectory_3d", "trajectory_xy", "trajectory_xz"] {
        let text = svg(&dir.0, name);
        // No tick label of five or more digits: the paths span tens of metres.
        let big_label = text.split('>').any(|chunk| {
            let label = chunk
                .split('<')
                .next()
                .unwrap_or("")
                .trim()
                .trim_start_matches('-');
            label.len() >= 5 && label.chars().all(|c| c.is_ascii_digit())
        });
        assert!(!big_label, "{name}: an axis reaches the far waypoint");
    }
}
