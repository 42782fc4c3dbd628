//! The compact comparison table printed by `auvtrack run`.

use auvtrack_sim::{Metrics, Scenario};

/// The key metrics, with a readable label and unit.
pub(crate) const ROWS: &[(&str, &str)] = &[
    ("rmse_x", "RMSE x − xd [m]"),
    ("rmse_y", "RMSE y − yd [m]"),
    ("rmse_z", "RMSE z − zd [m]"),
    ("rmse_norm", "RMSE |e| [m]"),
    ("max_abs_x_ss", "max |x − xd| after transient [m]"),
    ("max_abs_y_ss", "max |y − yd| after transient [m]"),
    ("max_abs_z_ss", "max |z − zd| after transient [m]"),
    ("max_norm_over_kb", "max |e|/kb"),
    ("max_axis_over_kb", "max |e_i|/kb"),
    (MEASURED_RATIO, "max |e|/kb, measured error"),
    ("iabs_tau_u", "∫|τu| dt [N·s]"),
    ("iabs_tau_q", "∫|τq| dt [N·m·s]"),
    ("iabs_tau_r", "∫|τr| dt [N·m·s]"),
    ("max_abs_tau_u", "peak |τu| [N]"),
    ("max_abs_tau_q", "peak |τq| [N·m]"),
    ("max_abs_tau_r", "peak |τr| [N·m]"),
    ("eso_rmse_Du", "RLESO RMSE D̂u − Du [m/s²]"),
    ("eso_rmse_Dq", "RLESO RMSE D̂q − Dq [rad/s²]"),
    ("eso_rmse_Dr", "RLESO RMSE D̂r − Dr [rad/s²]"),
    ("barrier_violated", "barrier crossed (|e| ≥ kb)"),
];

/// Shown only when sensors make the measured error differ from the true one.
const MEASURED_RATIO: &str = "max_measured_norm_over_kb";

fn format_value(name: &str, m: &Metrics) -> String {
    match m.get(name) {
        Some(auvtrack_sim::MetricValue::Flag(b)) => {
            if b {
                "yes".into()
            } else {
                "no".into()
            }
        }
        Some(v) if v.as_f64().is_finite() => significant(v.as_f64()),
        _ => "—".into(),
    }
}

/// Four significant digits: plain between 0.01 and 1e5, scientific outside.
pub(crate) fn significant(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-2..1e5).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

/// Display width: combining marks (as in D̂) take no column.
fn width(s: &str) -> usize {
    s.chars()
        .filter(|c| !('\u{300}'..='\u{36f}').contains(c))
        .count()
}

fn pad(s: &str, to: usize) -> String {
    format!("{s}{}", " ".repeat(to.saturating_sub(width(s))))
}

/// Print one column per controller.
pub fn print_comparison(scenario: &Scenario, runs: &[(&str, &Metrics)]) {
    let steady = scenario.metrics.steady_after;
    println!(
        "scenario `{}`: {} s at h = {} s; RMSE and \"after transient\" over t ≥ {steady} s, RLESO over t ≥ {} s",
        scenario.name,
        scenario.simulation.duration,
        scenario.simulation.step,
        scenario.metrics.observer_after
    );
    let col = ROWS.iter().map(|(_, l)| width(l)).max().unwrap_or(0);
    let mut header = pad("metric", col);
    for (label, _) in runs {
        header.push_str(&format!("  {label:>12}"));
    }
    println!("{header}");
    for (name, label) in ROWS {
        if *name == MEASURED_RATIO && scenario.sensors.is_ideal() {
            continue;
        }
        let mut line = pad(label, col);
        for (_, m) in runs {
            line.push_str(&format!("  {:>12}", format_value(name, m)));
        }
        println!("{line}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_significant_digits() {
        assert_eq!(significant(0.7957781), "0.7958");
        assert_eq!(significant(25934.04), "25934");
        assert_eq!(significant(682.521), "682.5");
        assert_eq!(significant(0.000240235), "2.402e-4");
        assert_eq!(significant(-1.04), "-1.040");
        assert_eq!(width("D̂u"), 2);
    }
}
