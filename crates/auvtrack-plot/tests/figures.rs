//! The figure set written for the paper runs: every file present, of the
//! right format and not trivially small; one run works; bad input gives
//! errors, not panics. (Drawing a diverged run is tested in `render`, on
//! the SVG back end only, to keep debug builds fast.)

mod support;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use auvtrack_core::Sample;
use auvtrack_plot::{FIGURE_NAMES, PlotError, write_figures};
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

/// Every figure exists as PNG and SVG, in that order, with the right
/// signature and more than `min_bytes`.
fn assert_complete_set(dir: &Path, written: &[PathBuf]) {
    let expected: Vec<PathBuf> = FIGURE_NAMES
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
    let runs = [labelled("ADRC", adrc), labelled("SMC", &[])];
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
