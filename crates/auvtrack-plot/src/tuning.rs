//! The convergence figure of `auvtrack tune`, drawn by the same renderer
//! as the other figures:
//!
//! | file (`.png` and `.svg`) | what it shows |
//! |---|---|
//! | `tune_convergence` | the best objective so far against the evaluations, as steps (logarithmic when it spans decades); the failed runs it is made of (its whole part); and each tuned key's value in the best candidate so far, as a fraction of its range |

use std::path::{Path, PathBuf};

use crate::PlotError;
use crate::figure::{LINE_WIDTH, Line, Plot, Scale};
use crate::figures::{figure, palette};

/// The base name of the figure [`write_tuning_figure`] writes.
pub const TUNE_FIGURE_NAME: &str = "tune_convergence";

/// One tuned key's path over the evaluations.
#[derive(Clone, Debug)]
pub struct TunedPath<'a> {
    /// The key path, the legend entry.
    pub key: &'a str,
    /// Per evaluation, the best-so-far candidate's value as a fraction of
    /// the key's range (0 at LO, 1 at HI; on a log scale, of the log range).
    pub fraction: Vec<f64>,
}

/// Write [`TUNE_FIGURE_NAME`] into `dir` (created if missing): `best` is the
/// best objective after each evaluation, `paths` the tuned keys; `title`
/// names the study. Returns the paths written, PNG before SVG.
pub fn write_tuning_figure(
    dir: &Path,
    title: &str,
    best: &[f64],
    paths: &[TunedPath<'_>],
) -> Result<Vec<PathBuf>, PlotError> {
    if best.is_empty() {
        return Err(PlotError::NoRuns {
            dir: dir.to_path_buf(),
        });
    }
    crate::render::prepare_dir(dir)?;
    let mut objective = Plot::time_series(
        "Best objective so far (failures + C/(1 + C))".to_string(),
        "objective J [-]".to_string(),
    );
    objective.x_label = "evaluations".to_string();
    let positive = best.iter().all(|&j| j > 0.0);
    let (lo, hi) = best.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &j| {
        (lo.min(j), hi.max(j))
    });
    if positive && hi / lo > 30.0 {
        objective.scale = Scale::Log;
    }
    objective.lines.push(Line {
        label: "best so far".to_string(),
        color: palette(0).0,
        dashed: false,
        width: LINE_WIDTH,
        below: false,
        points: steps(best),
    });
    // J = failures + C/(1 + C) with C/(1 + C) < 1: its whole part counts
    // the best candidate's failed runs.
    let mut failures = Plot::time_series(
        "Failed runs of the best candidate so far (the whole part of J)".to_string(),
        "failed runs [-]".to_string(),
    );
    failures.x_label = "evaluations".to_string();
    let failed: Vec<f64> = best.iter().map(|j| j.floor()).collect();
    failures.lines.push(Line {
        label: "failed runs".to_string(),
        color: palette(1).0,
        dashed: false,
        width: LINE_WIDTH,
        below: false,
        points: steps(&failed),
    });
    let mut keys = Plot::time_series(
        "Tuned values of the best candidate so far".to_string(),
        "position in the range (0 = LO, 1 = HI) [-]".to_string(),
    );
    keys.x_label = "evaluations".to_string();
    for (k, path) in paths.iter().enumerate() {
        keys.lines.push(Line {
            label: path.key.to_string(),
            color: key_color(k),
            dashed: k >= 8,
            width: LINE_WIDTH,
            below: false,
            points: steps(&path.fraction),
        });
    }
    let figures = [figure(
        TUNE_FIGURE_NAME,
        format!("Tuning convergence — {title}"),
        (1600, 1400),
        vec![vec![objective], vec![failures], vec![keys]],
    )];
    crate::render::write_all(dir, &figures)
}

/// A best-so-far series drawn as steps over evaluations 1, 2, …: each value
/// holds until the evaluation that changes it.
fn steps(values: &[f64]) -> Vec<(f64, f64)> {
    let mut points = Vec::with_capacity(2 * values.len());
    for (i, &v) in values.iter().enumerate() {
        let x = (i + 1) as f64;
        if let Some(&(_, previous)) = points.last() {
            points.push((x, previous));
        }
        points.push((x, v));
    }
    points
}

/// Distinct colours for up to eight keys (then repeated, dashed).
fn key_color(k: usize) -> plotters::style::RGBColor {
    use plotters::style::RGBColor;
    const COLORS: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(23, 190, 207),
    ];
    COLORS[k % COLORS.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn best_so_far_is_drawn_as_steps() {
        assert_eq!(
            steps(&[3.0, 1.0, 1.0]),
            vec![(1.0, 3.0), (2.0, 3.0), (2.0, 1.0), (3.0, 1.0), (3.0, 1.0)]
        );
        assert!(steps(&[]).is_empty());
    }

    #[test]
    fn writes_png_and_svg_with_every_key() {
        let dir = std::env::temp_dir().join(format!("auvtrack-tune-fig-{}", std::process::id()));
        let best = [3.0, 1.2, 0.004, 0.003];
        let paths = [
            TunedPath {
                key: "controller.gains.k1",
                fraction: vec![0.5, 0.4, 0.3, 0.3],
            },
            TunedPath {
                key: "controller.gains.k6",
                fraction: vec![0.5, 0.6, 0.9, 0.9],
            },
        ];
        let written = write_tuning_figure(&dir, "test", &best, &paths).unwrap();
        assert_eq!(written.len(), 2);
        let svg = std::fs::read_to_string(dir.join("tune_convergence.svg")).unwrap();
        assert!(svg.contains("controller.gains.k1") && svg.contains("controller.gains.k6"));
        assert!(write_tuning_figure(&dir, "test", &[], &paths).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
