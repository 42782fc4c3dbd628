//! The content of an `mc` folder: the finished-share table, the metric
//! statistics, the envelope of |e|/kb(t) (docs/model.md §12), the sorted
//! metrics with the early ends, and the parameter-vs-outcome scatter.

use std::fmt::Write as _;

use serde_json::Value;

use super::data::Store;
use super::format::{html, significant};
use super::model::{Chart, Guide, Series, place};
use super::read::Campaign;
use auvtrack_sim::metrics::METRIC_DOCS;

use super::runs::{controller_label, metric_label};

/// The metrics drawn sorted (with a guide value).
const SORTED: [(&str, Option<f64>); 6] = [
    ("rmse_norm", None),
    ("max_norm_over_kb", Some(1.0)),
    ("iabs_tau_q", None),
    ("iabs_tau_r", None),
    ("max_abs_tau_q", None),
    ("max_abs_tau_r", None),
];

fn num(v: Option<&Value>) -> f64 {
    v.and_then(Value::as_f64).unwrap_or(f64::NAN)
}

/// The controllers of the campaign, in `summary.json` order.
fn controllers(summary: &Value) -> Vec<(String, &serde_json::Map<String, Value>)> {
    summary
        .get("controllers")
        .and_then(Value::as_object)
        .map(|m| {
            m.iter()
                .filter_map(|(k, v)| v.as_object().map(|o| (k.clone(), o)))
                .collect()
        })
        .unwrap_or_default()
}

/// The campaign section of folder `label` (`id` unique in the page).
pub(crate) fn content(
    id: &str,
    label: &str,
    c: &Campaign,
    charts: &mut Vec<Chart>,
    store: &mut Store,
) -> String {
    let mut out = String::new();
    let ctrls = controllers(&c.summary);
    let _ = writeln!(
        out,
        "<section id=\"{id}\"><h2>Monte Carlo campaign: {} ({} runs)</h2>",
        html(label),
        num(c.summary.get("runs"))
    );

    // How the runs ended.
    let mut reasons: Vec<String> = Vec::new();
    for (_, s) in &ctrls {
        for k in s
            .get("ends")
            .and_then(Value::as_object)
            .into_iter()
            .flatten()
            .map(|(k, _)| k)
        {
            if !reasons.contains(k) {
                reasons.push(k.clone());
            }
        }
    }
    reasons.sort_by_key(|r| (r != "finished", r.clone()));
    out.push_str("<h3>How the runs ended</h3>\n<table class=\"shares\"><thead><tr><th>controller</th><th>runs</th><th>finished share</th>");
    for r in &reasons {
        let _ = write!(out, "<th>{}</th>", html(r));
    }
    out.push_str("<th>barrier crossed (share of runs)</th></tr></thead><tbody>\n");
    for (name, s) in &ctrls {
        let runs = num(s.get("runs"));
        let finished = num(s.get("finished"));
        let _ = write!(
            out,
            "<tr><th>{}</th><td>{runs}</td><td data-controller=\"{}\" data-share=\"finished\">{} %</td>",
            html(&controller_label(name)),
            html(name),
            significant(100.0 * finished / runs)
        );
        for r in &reasons {
            let n = s
                .get("ends")
                .and_then(|e| e.get(r))
                .and_then(Value::as_u64)
                .unwrap_or(0);
            let class = if r != "finished" && n > 0 {
                " class=\"early\""
            } else {
                ""
            };
            let _ = write!(out, "<td{class}>{n}</td>");
        }
        let _ = writeln!(
            out,
            "<td>{} %</td></tr>",
            significant(100.0 * num(s.get("barrier_violation_rate")))
        );
    }
    out.push_str("</tbody></table>\n");

    // Metric statistics.
    out.push_str("<h3>Metrics over the finished runs: median [p5, p95] (n)</h3>\n<table class=\"metrics mc\"><thead><tr><th>metric</th>");
    for (name, _) in &ctrls {
        let _ = write!(out, "<th>{}</th>", html(&controller_label(name)));
    }
    out.push_str("</tr></thead><tbody>\n");
    let names: Vec<String> = ctrls
        .first()
        .and_then(|(_, s)| s.get("metrics"))
        .and_then(Value::as_object)
        .map(|m| m.keys().cloned().collect())
        .unwrap_or_default();
    let order = |n: &String| {
        METRIC_DOCS
            .iter()
            .position(|d| d.name == n)
            .unwrap_or(usize::MAX)
    };
    let mut names = names;
    names.sort_by_key(|n| (order(n), n.clone()));
    for metric in &names {
        let _ = write!(
            out,
            "<tr><th title=\"{}\">{}</th>",
            html(metric),
            html(metric_label(metric))
        );
        for (name, s) in &ctrls {
            let st = s.get("metrics").and_then(|m| m.get(metric));
            let (median, p5, p95, n) = (
                num(st.and_then(|s| s.get("median"))),
                num(st.and_then(|s| s.get("p5"))),
                num(st.and_then(|s| s.get("p95"))),
                num(st.and_then(|s| s.get("n"))),
            );
            let _ = write!(
                out,
                "<td data-controller=\"{}\" data-metric=\"{}\" data-value=\"{}\">{} [{}, {}] ({n})</td>",
                html(name),
                html(metric),
                st.and_then(|s| s.get("median"))
                    .map_or("null".to_string(), Value::to_string),
                significant(median),
                significant(p5),
                significant(p95),
            );
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody></table>\n<div class=\"grid\">");

    // Envelope.
    if let Some(t) = c.envelope.index("t") {
        let axis = store.push(&c.envelope.numbers(t));
        let mut series = Vec::new();
        for (k, (name, _)) in ctrls.iter().enumerate() {
            for (stat, dash) in [("median", false), ("p5", true), ("p95", true)] {
                if let Some(col) = c.envelope.index(&format!("{name}_{stat}")) {
                    series.push(Series {
                        label: format!("{} {stat}", controller_label(name)),
                        col: store.push(&c.envelope.numbers(col)),
                        run: Some(k),
                        dash,
                        scale: 1.0,
                    });
                }
            }
        }
        for log in [false, true] {
            place(
                &mut out,
                charts,
                "chart",
                Chart::Time {
                    title: format!(
                        "envelope of |e|/kb(t) over the runs still running: median, p5 and p95 (dashed){}",
                        if log { ", logarithmic" } else { "" }
                    ),
                    y: "|e|/kb".into(),
                    axis,
                    series: series.clone(),
                    guides: vec![Guide {
                        value: 1.0,
                        label: "|e| = kb".into(),
                    }],
                    log,
                },
            );
        }
    }

    // Sorted metrics, early ends after the finished runs.
    let (ctrl_col, end_col) = (c.runs.index("controller"), c.runs.index("end"));
    let rows_of = |name: &str| -> Vec<usize> {
        (0..c.runs.rows.len())
            .filter(|&r| {
                ctrl_col
                    .and_then(|i| c.runs.rows[r].get(i))
                    .map(String::as_str)
                    == Some(name)
            })
            .collect()
    };
    let ended = |r: usize| -> String {
        end_col
            .and_then(|i| c.runs.rows[r].get(i))
            .cloned()
            .unwrap_or_default()
    };
    let total = ctrls
        .iter()
        .map(|(n, _)| rows_of(n).len())
        .max()
        .unwrap_or(0);
    let rank = store.push(&(1..=total).map(|i| i as f64).collect::<Vec<_>>());
    for (metric, guide) in SORTED {
        let Some(m) = c.runs.index(metric) else {
            continue;
        };
        let values = c.runs.numbers(m);
        let mut series = Vec::new();
        let mut early_total = 0;
        for (k, (name, _)) in ctrls.iter().enumerate() {
            let rows = rows_of(name);
            let mut finished: Vec<f64> = rows
                .iter()
                .filter(|&&r| ended(r) == "finished")
                .map(|&r| values[r])
                .filter(|v| v.is_finite())
                .collect();
            let mut early: Vec<f64> = rows
                .iter()
                .filter(|&&r| ended(r) != "finished")
                .map(|&r| values[r])
                .filter(|v| v.is_finite())
                .collect();
            early_total += rows.iter().filter(|&&r| ended(r) != "finished").count();
            finished.sort_by(f64::total_cmp);
            early.sort_by(f64::total_cmp);
            let mut line = vec![f64::NAN; total];
            line[..finished.len()].copy_from_slice(&finished);
            let mut dots = vec![f64::NAN; total];
            dots[finished.len()..finished.len() + early.len()].copy_from_slice(&early);
            series.push(Series {
                label: format!("{} finished", controller_label(name)),
                col: store.push(&line),
                run: Some(k),
                dash: false,
                scale: 1.0,
            });
            if !early.is_empty() {
                series.push(Series {
                    label: format!("{} ended early (partial run)", controller_label(name)),
                    col: store.push(&dots),
                    run: Some(k),
                    dash: true,
                    scale: 1.0,
                });
            }
        }
        place(
            &mut out,
            charts,
            "chart",
            Chart::Xy {
                title: format!(
                    "{} sorted; {early_total} early ends after the finished runs (where defined)",
                    metric_label(metric)
                ),
                x: "rank".into(),
                y: metric_label(metric).into(),
                xcol: rank,
                series,
                guides: guide
                    .map(|v| Guide {
                        value: v,
                        label: "bound".into(),
                    })
                    .into_iter()
                    .collect(),
            },
        );
    }
    out.push_str("</div>\n");

    // Which draws fail.
    let params: Vec<(String, usize)> = c
        .summary
        .get("parameters")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .filter_map(|p| p.get("key").and_then(Value::as_str))
        .filter_map(|k| {
            c.runs
                .index(k)
                .map(|i| (k.to_string(), store.push(&c.runs.numbers(i))))
        })
        .collect();
    if !params.is_empty() {
        let mut outcomes = Vec::new();
        for name in std::iter::once("end_time").chain(SORTED.iter().map(|(m, _)| *m)) {
            if let Some(i) = c.runs.index(name) {
                let label = if name == "end_time" {
                    "end time [s]"
                } else {
                    metric_label(name)
                };
                outcomes.push((label.to_string(), store.push(&c.runs.numbers(i))));
            }
        }
        let column = |i: Option<usize>| -> Vec<String> {
            c.runs
                .rows
                .iter()
                .map(|r| i.and_then(|i| r.get(i)).cloned().unwrap_or_default())
                .collect()
        };
        out.push_str("<h3>Which draws fail</h3>\n<p class=\"note\">Each point is one run of one controller (○ or ●, as the legend says), coloured by how it ended. Choose the parameter and the outcome.</p>\n");
        place(
            &mut out,
            charts,
            "chart wide",
            Chart::Scatter {
                title: "drawn parameter against outcome".into(),
                params,
                outcomes,
                controller: column(ctrl_col)
                    .iter()
                    .map(|c| controller_label(c))
                    .collect(),
                end: column(end_col),
            },
        );
    }
    out.push_str("</section>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sorted_panels_draw_metrics() {
        for (name, _) in SORTED {
            assert!(
                METRIC_DOCS.iter().any(|d| d.name == name),
                "`{name}` is no metric"
            );
        }
    }
}
