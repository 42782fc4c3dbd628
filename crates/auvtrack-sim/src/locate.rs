//! Errors inside the `[trajectory]` table, located again.
//!
//! The trajectory is an internally tagged table (`kind = "helix"`, `"line"`
//! or `"waypoints"`). Serde buffers such a table before it knows the variant,
//! so an error inside it reaches the scenario loader with the key
//! `trajectory` and the position of the table's header only. [`relocate`]
//! deserializes the table again from the spanned document as the variant its
//! `kind` names, which gives the full key path (`trajectory.center`,
//! `trajectory.waypoints[1].x`) and the position of the offending value; a
//! waypoint list the spline rejects is located at the waypoint (and field)
//! the rejection names.

use std::ops::Range;

use auvtrack_core::reference::WaypointSpec;
use auvtrack_core::{Helix, StraightLine, WaypointError, WaypointPath};
use serde::de::DeserializeOwned;
use toml::Spanned;
use toml::de::{DeTable, DeValue, ValueDeserializer};

use crate::error::{ScenarioError, TomlError, did_you_mean, humanize, line_column, snippet};

/// Key of the internally tagged trajectory table.
const TRAJECTORY: &str = "trajectory";

/// An error found inside the trajectory table: key path relative to the
/// table, span in the document, message.
struct Located {
    path: String,
    span: Range<usize>,
    message: String,
}

/// A scenario error of `text` with the key path and position inside the
/// trajectory table when it was reported at the table as a whole (each of
/// the errors of a TOML error, which are then put in file order); any
/// other error unchanged.
pub(crate) fn in_trajectory(text: &str, error: ScenarioError) -> ScenarioError {
    match error {
        ScenarioError::Syntax(mut e) => {
            // Each error located, then all in the order of the file.
            let also = std::mem::take(&mut e.also);
            let mut all: Vec<TomlError> = std::iter::once(*e)
                .chain(also)
                .map(|one| relocate(text, one))
                .collect();
            all.sort_by_key(|one| (one.line, one.column));
            let mut first = all.remove(0);
            first.also = all;
            ScenarioError::Syntax(Box::new(first))
        }
        other => other,
    }
}

fn relocate(text: &str, error: TomlError) -> TomlError {
    if error.key.as_deref() != Some(TRAJECTORY) {
        return error;
    }
    if error.message.contains("missing field `kind`") {
        return TomlError {
            hint: Some(
                "a [trajectory] table must say which reference it is: add `kind = \"helix\"`, \
                 `kind = \"line\"` or `kind = \"waypoints\"`"
                    .to_string(),
            ),
            ..error
        };
    }
    let Some(found) = locate(text) else {
        return error;
    };
    let (line, column) = line_column(text, found.span.start);
    let message = humanize(&found.message);
    TomlError {
        key: Some(if found.path.is_empty() || found.path == "." {
            TRAJECTORY.to_string()
        } else {
            format!("{TRAJECTORY}.{}", found.path)
        }),
        line,
        column,
        snippet: snippet(text, &found.span),
        hint: did_you_mean(&message),
        message,
        ..error
    }
}

/// The first error of the trajectory table deserialized as its `kind`.
fn locate(text: &str) -> Option<Located> {
    let root = DeTable::parse(text).ok()?;
    let table = root.get_ref().get(TRAJECTORY)?;
    let DeValue::Table(entries) = table.get_ref() else {
        return None;
    };
    let kind = entries.get("kind")?.get_ref().as_str()?;
    let body: DeTable<'_> = entries
        .iter()
        .filter(|(key, _)| key.get_ref().as_ref() != "kind")
        .map(|(key, value)| (key.clone(), value.clone()))
        .collect();
    let body = Spanned::new(table.span(), DeValue::Table(body));
    match kind {
        "helix" => deserialize::<Helix>(body).err(),
        "line" => deserialize::<StraightLine>(body).err(),
        "waypoints" => match deserialize::<WaypointSpec>(body) {
            Err(located) => Some(located),
            Ok(spec) => waypoint_rule(spec, entries),
        },
        _ => None,
    }
}

/// `value` deserialized as `T`, or the error with its path and span.
fn deserialize<T: DeserializeOwned>(value: Spanned<DeValue<'_>>) -> Result<T, Located> {
    let fallback = value.span();
    serde_path_to_error::deserialize::<_, T>(ValueDeserializer::from(value)).map_err(|err| {
        let path = err.path().to_string();
        let inner = err.into_inner();
        Located {
            path,
            span: inner.span().unwrap_or(fallback),
            message: inner.message().to_string(),
        }
    })
}

/// Why the path rejects a well-typed waypoint table (`entries`), located
/// at the key (the waypoint and field) the rejection names.
fn waypoint_rule(spec: WaypointSpec, entries: &toml::de::DeTable<'_>) -> Option<Located> {
    let err = WaypointPath::try_from(spec).err()?;
    let list = entries.get("waypoints")?;
    let key = |name: &str| {
        entries
            .get(name)
            .map(|v| (name.to_string(), v.span()))
            .unwrap_or_else(|| ("waypoints".into(), list.span()))
    };
    let at = |index: usize, field: &str| {
        waypoint_field(list, index, field).unwrap_or_else(|| ("waypoints".into(), list.span()))
    };
    let (path, span) = match err {
        WaypointError::TooFew { .. } => ("waypoints".to_string(), list.span()),
        WaypointError::NotFinite { index, field, .. } => at(index, field),
        WaypointError::TimeNotIncreasing { index, .. }
        | WaypointError::TimedWithSpeed { index } => at(index, "t"),
        WaypointError::Untimed { index } | WaypointError::Coincident { index } => at(index, "x"),
        WaypointError::SpeedNotPositive { .. } => key("speed"),
        WaypointError::CornerRadiusNegative { .. } | WaypointError::CornerRadiusWithoutSpeed => {
            key("corner_radius")
        }
    };
    Some(Located {
        path,
        span,
        message: err.to_string(),
    })
}

/// Key path and span of `waypoints[index].field`.
fn waypoint_field(
    list: &Spanned<DeValue<'_>>,
    index: usize,
    field: &str,
) -> Option<(String, Range<usize>)> {
    let value = list.get_ref().get(index)?.get_ref().get(field)?;
    Some((format!("waypoints[{index}].{field}"), value.span()))
}

#[cfg(test)]
mod tests {
    use crate::Scenario;
    use crate::error::ScenarioError;

    fn syntax_key(text: &str) -> String {
        match Scenario::from_toml(text, "t.toml") {
            Err(ScenarioError::Syntax(e)) => e.key.unwrap_or_default(),
            other => panic!("expected a TOML error, got {other:?}"),
        }
    }

    #[test]
    fn errors_inside_every_kind_of_trajectory_get_their_key() {
        for body in [
            "kind = \"helix\"",
            "kind = \"line\"",
            "kind = \"waypoints\"\nwaypoints = [{ t = 0.0, x = 0.0, y = 0.0, z = 0.0 }, \
             { t = 1.0, x = 1.0, y = 0.0, z = 0.0 }]",
        ] {
            let text = format!("[trajectory]\n{body}\nbogus = 1\n");
            assert_eq!(syntax_key(&text), "trajectory.bogus", "{body}");
        }
    }

    #[test]
    fn a_rejected_waypoint_list_is_located_at_the_waypoint() {
        let text = "[trajectory]\nkind = \"waypoints\"\nwaypoints = [\n\
                    { t = 0.0, x = 0.0, y = 0.0, z = 0.0 },\n\
                    { t = 1.0, x = inf, y = 0.0, z = 0.0 },\n]\n";
        let Err(ScenarioError::Syntax(e)) = Scenario::from_toml(text, "t.toml") else {
            panic!("a non-finite waypoint is rejected");
        };
        assert_eq!(e.key.as_deref(), Some("trajectory.waypoints[1].x"));
        assert_eq!((e.line, e.column), (5, 16));
    }
}
