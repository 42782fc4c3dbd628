//! Figures of a Monte Carlo campaign, drawn by the same renderer
//! as the paper's figure set:
//!
//! | file (`.png` and `.svg`) | what it shows |
//! |---|---|
//! | `mc_metrics` | per key metric, each controller's values over all runs sorted from smallest to largest (the empirical quantile function: the value at 0.9 is exceeded by 10 % of the runs); runs that ended early rank last and are drawn as triangles on the top edge, with their count in the legend; a logarithmic axis when the values span more than [`LOG_SPAN`]× |
//! | `mc_envelope` | \|e\|/kb(t) over the runs: per controller the median and the p5–p95 band, with the bound \|e\| = kb, on a linear and a logarithmic axis |

use std::path::{Path, PathBuf};

use crate::PlotError;
use crate::figure::{Band, LINE_WIDTH, Line, Plot, Scale};
use crate::figures::{figure, guide, palette};

/// The base names of the figures [`write_campaign_figures`] writes.
pub const MC_FIGURE_NAMES: [&str; 2] = ["mc_metrics", "mc_envelope"];

/// Ratio of the largest to the smallest positive value above which a
/// metric panel uses a logarithmic axis.
pub const LOG_SPAN: f64 = 30.0;

/// One panel of `mc_metrics`.
#[derive(Clone, Copy, Debug)]
pub struct MetricPanel<'a> {
    /// Caption above the panel.
    pub caption: &'a str,
    /// Value axis description with unit.
    pub axis: &'a str,
    /// A dashed reference line (label, value), e.g. the bound 1 of |e|/kb.
    pub guide: Option<(&'a str, f64)>,
}

/// |e|/kb at one time over the runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvelopeSample {
    /// Time \[s\].
    pub t: f64,
    /// Runs that reached this time (runs that ended early drop out).
    pub n: usize,
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
}

/// One controller's campaign results.
#[derive(Clone, Debug)]
pub struct CampaignSeries<'a> {
    /// Legend label, e.g. `"ADRC"`.
    pub label: &'a str,
    /// Per panel of `mc_metrics` (same order), the values over the runs
    /// that finished.
    pub metrics: Vec<Vec<f64>>,
    /// Runs that ended early (no comparable value): they rank after every
    /// finished run in `mc_metrics` and are drawn past the top.
    pub ended_early: usize,
    /// The |e|/kb envelope in time order.
    pub envelope: Vec<EnvelopeSample>,
}

/// The empirical quantile function of the finite `values` among `total`
/// runs: (i + ½)/total against the i-th smallest; the runs without a finite
/// value rank last, at the positions returned second.
fn quantile_curve(values: &[f64], total: usize) -> (Vec<(f64, f64)>, Vec<f64>) {
    let mut sorted: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    sorted.sort_by(f64::total_cmp);
    let n = total.max(sorted.len()) as f64;
    let position = |i: usize| (i as f64 + 0.5) / n;
    let missing = (sorted.len()..n as usize).map(position).collect();
    let curve = sorted
        .into_iter()
        .enumerate()
        .map(|(i, v)| (position(i), v))
        .collect();
    (curve, missing)
}

/// Logarithmic when every value is positive and they span more than [`LOG_SPAN`]×.
fn scale_for(lines: &[Line<(f64, f64)>]) -> Scale {
    let values = lines.iter().flat_map(|l| l.points.iter().map(|p| p.1));
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if lo > 0.0 && hi / lo > LOG_SPAN {
        Scale::Log
    } else {
        Scale::Linear
    }
}

fn metric_plot(panel: &MetricPanel<'_>, index: usize, series: &[CampaignSeries<'_>]) -> Plot {
    let mut past_top = Vec::new();
    let lines: Vec<Line<(f64, f64)>> = series
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let values = s.metrics.get(index).map_or(&[][..], Vec::as_slice);
            let finished = values.iter().filter(|v| v.is_finite()).count();
            let (points, missing) = quantile_curve(values, finished + s.ended_early);
            let color = palette(i).0;
            let label = if missing.is_empty() {
                format!("{} ({finished} runs, all finished)", s.label)
            } else {
                format!(
                    "{} ({finished} finished, ▲ {} ended early)",
                    s.label,
                    missing.len()
                )
            };
            if !missing.is_empty() {
                past_top.push((color, missing));
            }
            Line {
                label,
                color,
                dashed: false,
                width: LINE_WIDTH,
                below: false,
                points,
            }
        })
        .collect();
    let mut plot = Plot::time_series(panel.caption.to_string(), panel.axis.to_string());
    plot.x_label =
        "fraction of all runs with a smaller value (ended early: ranked last, ▲ on the top edge)"
            .to_string();
    plot.tight_x = false;
    plot.scale = scale_for(&lines);
    plot.lines = lines;
    plot.past_top = past_top;
    if let Some((label, value)) = panel.guide {
        let line = guide(&plot, label, value);
        plot.lines.push(line);
    }
    plot
}

fn envelope_plot(series: &[CampaignSeries<'_>], scale: Scale) -> Plot {
    let what = match scale {
        Scale::Linear => "",
        Scale::Log => " (log scale)",
    };
    let mut plot = Plot::time_series(
        format!(
            "|e|/kb(t): median (line) and p5–p95 (band) over the runs still running at t{what}"
        ),
        "|e| / kb [-]".to_string(),
    );
    plot.scale = scale;
    for (i, s) in series.iter().enumerate() {
        let color = palette(i).0;
        let runs = |e: Option<&EnvelopeSample>| e.map_or(0, |e| e.n);
        let (first, last) = (runs(s.envelope.first()), runs(s.envelope.last()));
        let count = if first == last {
            format!("{first} runs")
        } else {
            format!("{first} runs at the start, {last} at the end")
        };
        plot.bands.push(Band {
            label: format!("{} p5–p95 ({count})", s.label),
            color,
            points: s.envelope.iter().map(|e| (e.t, e.p5, e.p95)).collect(),
        });
        plot.lines.push(Line {
            label: format!("{} median", s.label),
            color,
            dashed: false,
            width: LINE_WIDTH,
            below: false,
            points: s.envelope.iter().map(|e| (e.t, e.median)).collect(),
        });
    }
    let bound = guide(&plot, "bound |e| = kb", 1.0);
    plot.lines.push(bound);
    plot
}

/// Write the campaign figures ([`MC_FIGURE_NAMES`]) into `dir` (created if
/// missing): `panels` of `mc_metrics` (two per row) with each series'
/// values per panel, and the envelope. `title` names the campaign (e.g.
/// "paper-mc, 1000 runs"). Returns the paths written, PNG before SVG.
pub fn write_campaign_figures(
    dir: &Path,
    title: &str,
    panels: &[MetricPanel<'_>],
    series: &[CampaignSeries<'_>],
) -> Result<Vec<PathBuf>, PlotError> {
    if series.is_empty() {
        return Err(PlotError::NoRuns {
            dir: dir.to_path_buf(),
        });
    }
    crate::render::prepare_dir(dir)?;
    let names: Vec<&str> = series.iter().map(|s| s.label).collect();
    let rows: Vec<Vec<Plot>> = panels
        .chunks(2)
        .enumerate()
        .map(|(r, pair)| {
            pair.iter()
                .enumerate()
                .map(|(c, panel)| metric_plot(panel, 2 * r + c, series))
                .collect()
        })
        .collect();
    let height = 80 + 420 * rows.len() as u32;
    let figures = [
        figure(
            MC_FIGURE_NAMES[0],
            format!(
                "Key metrics over all runs, sorted; runs that ended early rank last (▲): {} — {title}",
                names.join(" vs ")
            ),
            (1800, height),
            rows,
        ),
        figure(
            MC_FIGURE_NAMES[1],
            format!(
                "Constraint ratio |e|/kb(t) over the runs: {} — {title}",
                names.join(" vs ")
            ),
            (1600, 1100),
            vec![
                vec![envelope_plot(series, Scale::Linear)],
                vec![envelope_plot(series, Scale::Log)],
            ],
        ),
    ];
    crate::render::write_all(dir, &figures)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantile_curve_sorts_and_spreads_over_the_unit_interval() {
        let (curve, missing) = quantile_curve(&[3.0, f64::NAN, 1.0, 2.0, 4.0], 4);
        assert_eq!(
            curve,
            vec![(0.125, 1.0), (0.375, 2.0), (0.625, 3.0), (0.875, 4.0)]
        );
        assert!(missing.is_empty());
        assert!(quantile_curve(&[], 0).0.is_empty());
    }

    #[test]
    fn runs_that_ended_early_rank_last_and_are_counted_in_the_legend() {
        // 2 finished of 4: the finished runs fill the lower half of the
        // axis, the two early ends sit past the top at 5/8 and 7/8.
        let (curve, missing) = quantile_curve(&[2.0, 1.0], 4);
        assert_eq!(curve, vec![(0.125, 1.0), (0.375, 2.0)]);
        assert_eq!(missing, vec![0.625, 0.875]);
        let series = [
            CampaignSeries {
                label: "ADRC",
                metrics: vec![vec![2.0, 1.0]],
                ended_early: 2,
                envelope: Vec::new(),
            },
            CampaignSeries {
                label: "SMC",
                metrics: vec![vec![3.0, 1.0, 2.0, 4.0]],
                ended_early: 0,
                envelope: Vec::new(),
            },
        ];
        let panel = MetricPanel {
            caption: "c",
            axis: "a",
            guide: None,
        };
        let plot = metric_plot(&panel, 0, &series);
        assert_eq!(plot.past_top, vec![(palette(0).0, vec![0.625, 0.875])]);
        assert!(plot.lines[0].label.contains("2 finished, ▲ 2 ended early"));
        assert!(plot.lines[1].label.contains("4 runs, all finished"));
    }

    #[test]
    fn wide_positive_ranges_get_a_log_axis() {
        let line = |points: Vec<(f64, f64)>| Line {
            label: String::new(),
            color: palette(0).0,
            dashed: false,
            width: LINE_WIDTH,
            below: false,
            points,
        };
        assert_eq!(
            scale_for(&[line(vec![(0.0, 1e-4), (1.0, 0.03)])]),
            Scale::Log
        );
        assert_eq!(
            scale_for(&[line(vec![(0.0, 0.8), (1.0, 1.04)])]),
            Scale::Linear
        );
        assert_eq!(
            scale_for(&[line(vec![(0.0, 0.0), (1.0, 1.0)])]),
            Scale::Linear
        );
    }

    #[test]
    fn both_figures_are_written() {
        let dir = std::env::temp_dir().join(format!("auvtrack-mc-figures-{}", std::process::id()));
        let envelope: Vec<EnvelopeSample> = (0..=20)
            .map(|i| {
                let t = f64::from(i);
                let m = 0.8 * (-0.2 * t).exp() + 0.01;
                EnvelopeSample {
                    t,
                    n: 3,
                    p5: 0.5 * m,
                    median: m,
                    p95: 1.5 * m,
                }
            })
            .collect();
        let series = [
            CampaignSeries {
                label: "ADRC",
                metrics: vec![vec![1e-4, 3e-4, 2e-4], vec![0.7, 0.8]],
                ended_early: 1,
                envelope: envelope.clone(),
            },
            CampaignSeries {
                label: "SMC",
                metrics: vec![vec![0.02, 0.03], vec![1.0, 1.1]],
                ended_early: 0,
                envelope,
            },
        ];
        let panels = [
            MetricPanel {
                caption: "RMSE |e|",
                axis: "RMSE |e| [m]",
                guide: None,
            },
            MetricPanel {
                caption: "max |e|/kb",
                axis: "|e|/kb [-]",
                guide: Some(("bound", 1.0)),
            },
            MetricPanel {
                caption: "no data",
                axis: "-",
                guide: None,
            },
        ];
        let written = write_campaign_figures(&dir, "test", &panels, &series).unwrap();
        assert_eq!(written.len(), 4);
        for path in &written {
            assert!(
                std::fs::metadata(path).unwrap().len() > 10_000,
                "{}",
                path.display()
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
