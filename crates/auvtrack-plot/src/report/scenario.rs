//! The facts a report takes from a folder's resolved `scenario.toml`:
//! description, metric windows, actuator limits and fault times
//! (docs/model.md §17), and the sensor seed.

use auvtrack_core::columns;
use toml::{Table, Value};

/// What the report shows of one scenario.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Facts {
    /// `description`.
    pub description: String,
    /// `metrics.steady_after` \[s\].
    pub steady_after: f64,
    /// `metrics.observer_after` \[s\].
    pub observer_after: f64,
    /// `actuators.tau_u|tau_q|tau_r.limit`.
    pub limits: [Option<f64>; 3],
    /// Fault onsets and ends (time, label), in time order.
    pub events: Vec<(f64, String)>,
    /// `sensors.seed`.
    pub seed: Option<i64>,
}

impl Default for Facts {
    fn default() -> Self {
        Self {
            description: String::new(),
            steady_after: 20.0,
            observer_after: 5.0,
            limits: [None; 3],
            events: Vec::new(),
            seed: None,
        }
    }
}

fn number(v: Option<&Value>) -> Option<f64> {
    match v? {
        Value::Float(x) => Some(*x),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn get<'a>(t: &'a Table, path: &[&str]) -> Option<&'a Value> {
    let (last, head) = path.split_last()?;
    let mut table = t;
    for key in head {
        table = table.get(*key)?.as_table()?;
    }
    table.get(*last)
}

impl Facts {
    /// Read the facts of a resolved scenario (missing keys keep defaults).
    pub fn of(s: &Table) -> Self {
        let d = Self::default();
        let inputs = [
            columns::TAU_U.name,
            columns::TAU_Q.name,
            columns::TAU_R.name,
        ];
        let mut events = Vec::new();
        for name in inputs {
            let faults = get(s, &["actuators", name, "faults"]).and_then(Value::as_array);
            for fault in faults.into_iter().flatten().filter_map(Value::as_table) {
                let kind = fault
                    .get("kind")
                    .and_then(Value::as_str)
                    .unwrap_or("fault")
                    .replace('_', " ");
                if let Some(start) = number(fault.get("start")) {
                    events.push((start, format!("{name}: {kind}")));
                }
                if let Some(end) = number(fault.get("end")) {
                    events.push((end, format!("{name}: fault cleared")));
                }
            }
        }
        events.sort_by(|a, b| a.0.total_cmp(&b.0));
        Self {
            description: s
                .get("description")
                .and_then(Value::as_str)
                .unwrap_or_default()
                .to_string(),
            steady_after: number(get(s, &["metrics", "steady_after"])).unwrap_or(d.steady_after),
            observer_after: number(get(s, &["metrics", "observer_after"]))
                .unwrap_or(d.observer_after),
            limits: inputs.map(|n| number(get(s, &["actuators", n, "limit"]))),
            events,
            seed: get(s, &["sensors", "seed"]).and_then(Value::as_integer),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faults_limits_and_windows_are_read() {
        let s: Table = r#"
description = "d"
[metrics]
steady_after = 30
[actuators.tau_u]
limit = 800.0
[[actuators.tau_u.faults]]
kind = "loss_of_effectiveness"
start = 60.0
end = 100.0
[[actuators.tau_r.faults]]
kind = "bias"
start = 10.0
[sensors]
seed = 7
"#
        .parse()
        .unwrap();
        let f = Facts::of(&s);
        assert_eq!(f.description, "d");
        assert_eq!(f.steady_after, 30.0);
        assert_eq!(f.observer_after, 5.0);
        assert_eq!(f.limits, [Some(800.0), None, None]);
        assert_eq!(
            f.events,
            vec![
                (10.0, "tau_r: bias".to_string()),
                (60.0, "tau_u: loss of effectiveness".to_string()),
                (100.0, "tau_u: fault cleared".to_string()),
            ]
        );
        assert_eq!(f.seed, Some(7));
    }
}
