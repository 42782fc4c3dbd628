//! The compact comparison table printed by `auvtrack run`.

use auvtrack_sim::metrics::MetricDoc;
use auvtrack_sim::{ControllerKind, Metrics, Scenario};

/// The key metrics the table shows, by name (labels: [`label`]).
pub(crate) const ROWS: &[&str] = &[
    "rmse_x",
    "rmse_y",
    "rmse_z",
    "rmse_norm",
    "max_abs_x_ss",
    "max_abs_y_ss",
    "max_abs_z_ss",
    "max_norm_over_kb",
    "max_axis_over_kb",
    MEASURED_RATIO,
    "iabs_tau_u",
    "iabs_tau_q",
    "iabs_tau_r",
    "max_abs_tau_u",
    "max_abs_tau_q",
    "max_abs_tau_r",
    "eso_rmse_Du",
    "eso_rmse_Dq",
    "eso_rmse_Dr",
    "barrier_violated",
];

/// Shown only when sensors make the measured error differ from the true one.
const MEASURED_RATIO: &str = "max_measured_norm_over_kb";

/// The cell of a metric without a value (NaN, `null`).
const NONE: &str = "—";

/// The rows of the observers' estimation errors.
const OBSERVER_ROW: &str = "eso_rmse_";

/// Marks an observer row's value of a controller whose law does not use the
/// estimates; the note under the table says so.
const UNUSED: &str = "*";

/// The readable label of a metric (with its unit), or its name.
pub(crate) fn label(name: &str) -> &str {
    MetricDoc::of(name).map_or(name, |d| d.label)
}

fn format_value(name: &str, m: &Metrics) -> String {
    match m.get(name) {
        Some(auvtrack_sim::MetricValue::Flag(Some(b))) => {
            if b {
                "yes".into()
            } else {
                "no".into()
            }
        }
        Some(v) if v.as_f64().is_finite() => significant(v.as_f64()),
        _ => NONE.into(),
    }
}

/// Four significant digits (the report's tables use the same rule).
pub(crate) use auvtrack_plot::report::significant;

/// Display width: combining marks (as in D̂) take no column.
fn width(s: &str) -> usize {
    s.chars()
        .filter(|c| !('\u{300}'..='\u{36f}').contains(c))
        .count()
}

fn pad(s: &str, to: usize) -> String {
    format!("{s}{}", " ".repeat(to.saturating_sub(width(s))))
}

/// Print one column per controller. The observer rows of a controller that
/// runs the RLESOs without using them (the SMC) are marked [`UNUSED`] and
/// explained under the table; a row without a value in any column (the
/// tracking and observer rows of an open-loop run) is left out.
pub fn print_comparison(scenario: &Scenario, runs: &[(ControllerKind, &Metrics)]) {
    print!("{}", comparison(scenario, runs));
}

/// The text [`print_comparison`] prints.
fn comparison(scenario: &Scenario, runs: &[(ControllerKind, &Metrics)]) -> String {
    let steady = scenario.metrics.steady_after;
    let mut out = format!(
        "scenario `{}`: {} s at h = {} s; RMSE and \"after transient\" over t ≥ {steady} s, RLESO over t ≥ {} s\n",
        scenario.name,
        scenario.simulation.duration,
        scenario.simulation.step,
        scenario.metrics.observer_after
    );
    let col = ROWS.iter().map(|n| width(label(n))).max().unwrap_or(0);
    let mut header = pad("metric", col);
    for (kind, _) in runs {
        header.push_str(&format!("  {:>12}", kind.label()));
    }
    out.push_str(&header);
    out.push('\n');
    let mut unused = Vec::new();
    for name in ROWS {
        if *name == MEASURED_RATIO && scenario.sensors.is_ideal() {
            continue;
        }
        if runs.iter().all(|(_, m)| format_value(name, m) == NONE) {
            continue;
        }
        let mut line = pad(label(name), col);
        for (kind, m) in runs {
            let mut value = format_value(name, m);
            if name.starts_with(OBSERVER_ROW) && !kind.uses_observers() && value != NONE {
                value.push_str(UNUSED);
                if !unused.contains(&kind.label()) {
                    unused.push(kind.label());
                }
            }
            line.push_str(&format!("  {value:>12}"));
        }
        out.push_str(&line);
        out.push('\n');
    }
    if !unused.is_empty() {
        out.push_str(&format!(
            "{UNUSED} {}: the RLESOs run beside the law and are logged, but the law does not use their estimates D̂ (docs/model.md §14)\n",
            unused.join(", ")
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_row_is_a_metric() {
        for name in ROWS {
            assert!(MetricDoc::of(name).is_some(), "`{name}` is no metric");
        }
    }

    #[test]
    fn combining_marks_take_no_column() {
        assert_eq!(width("D̂u"), 2);
    }

    #[test]
    fn the_smcs_observer_rows_say_it_does_not_use_them() {
        let m = Metrics {
            eso_rmse_du: 3.048e-4,
            ..Metrics::default()
        };
        let text = comparison(
            &Scenario::default(),
            &[(ControllerKind::Adrc, &m), (ControllerKind::Smc, &m)],
        );
        let row = text
            .lines()
            .find(|l| l.starts_with(label("eso_rmse_Du")))
            .unwrap();
        assert!(row.ends_with("3.048e-4     3.048e-4*"), "{row}");
        assert!(
            text.contains("* SMC: the RLESOs run beside the law and are logged, but the law does not use their estimates"),
            "{text}"
        );
    }
}
