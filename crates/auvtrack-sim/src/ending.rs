//! How a run ended, as written to the outputs: a structured record of the
//! time, the reason, a sentence, and the state as named numbers — never
//! Rust `Debug` text.

use auvtrack_core::State;
use serde::Serialize;

use crate::runner::EndReason;
use crate::simulation::Outcome;

/// The state at the end of a run under its names (`x`, `y`, `z`, `theta`,
/// `psi`, `u`, `v`, `w`, `q`, `r`; SI units, angles in rad, velocities in
/// the body frame, `docs/model.md` §2). A non-finite value is `null`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NamedState(pub State);

impl Serialize for NamedState {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = ser.serialize_map(Some(State::FIELDS.len()))?;
        for (name, value) in State::FIELDS.into_iter().zip(self.0.to_array()) {
            map.serialize_entry(name, &value.is_finite().then_some(value))?;
        }
        map.end()
    }
}

/// Why and when a run ended before its duration: the `detail` of the
/// manifest's runs and of `runs.csv`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EndDetail {
    /// How the run ended.
    pub reason: EndReason,
    /// Time of the sample that ended it \[s\] (for a non-finite end, the
    /// offending sample, which is not recorded).
    pub time: f64,
    /// What happened, in words with units.
    pub message: String,
    /// The true state at `time`.
    pub state: NamedState,
}

impl EndDetail {
    /// The detail of `outcome`, `None` if it reached its duration.
    pub fn of(outcome: &Outcome) -> Option<Self> {
        outcome.end.is_early().then(|| Self {
            reason: outcome.end,
            time: outcome.stop_time,
            message: outcome.detail.clone(),
            state: NamedState(outcome.last_state),
        })
    }

    /// One-line JSON, the form held in a `runs.csv` field.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("an end detail serializes")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome(end: EndReason, state: State) -> Outcome {
        Outcome {
            end,
            detail: "|θ| = 85.0° reached the pitch limit 85.0° at t = 0.50 s".into(),
            end_time: 0.5,
            samples: 51,
            last_state: state,
            stop_time: 0.5,
            wall_seconds: 0.0,
        }
    }

    #[test]
    fn the_detail_is_named_numbers_not_debug_text() {
        let state = State {
            theta: 1.5,
            u: f64::NAN,
            ..State::default()
        };
        let d = EndDetail::of(&outcome(EndReason::PitchLimit, state)).unwrap();
        let v: serde_json::Value = serde_json::from_str(&d.to_json()).unwrap();
        assert_eq!(v["reason"], "pitch_limit");
        assert_eq!(v["time"], 0.5);
        assert_eq!(v["state"]["theta"], 1.5);
        assert!(v["state"]["u"].is_null(), "NaN is null");
        let keys: Vec<&str> = v["state"]
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        let mut expected = State::FIELDS.to_vec();
        expected.sort_unstable();
        let mut keys = keys;
        keys.sort_unstable();
        assert_eq!(keys, expected);
        assert!(!d.to_json().contains("State {"), "{}", d.to_json());
        assert!(EndDetail::of(&outcome(EndReason::Finished, state)).is_none());
    }
}
