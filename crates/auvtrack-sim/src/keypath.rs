//! Key paths into a scenario's TOML tree: `a.b.c`, `a.b[2].c`, the same
//! notation the validation messages and the key reference use. A path is
//! read and written on the [`toml::Value`] a [`crate::Scenario`] serializes
//! to; turning the edited tree back into a scenario (with its
//! `deny_unknown_fields` checks and [`crate::Scenario::validate`]) is the
//! caller's business.

use std::fmt;

/// Largest magnitude of a real-valued key that is not a time: gains,
/// masses, coefficients, biases, amplitudes, positions, limits, rates. Far
/// above any vehicle's values, and far below where products of two such
/// numbers overflow.
pub const MAX_MAGNITUDE: f64 = 1e6;
/// Largest magnitude of a time key \[s\] (`simulation.duration` is bounded
/// by the number of control periods instead).
pub const MAX_TIME: f64 = 1e9;

/// Most entries of any list or table of a scenario (waypoints, schedule
/// rows, faults, disturbance terms, `[montecarlo]` keys, choices), so that
/// validating and drawing stay fast.
pub const MAX_LIST_LEN: usize = 10_000;

/// The magnitude limit of the real-valued key at `path`.
pub(crate) fn magnitude_limit(path: &[Segment]) -> Option<f64> {
    let last = path.iter().rev().find_map(|s| match s {
        Segment::Key(k) => Some(k.as_str()),
        Segment::Index(_) => None,
    })?;
    match last {
        "duration" => None,
        "t" | "step" | "h0" | "steady_after" | "observer_after" | "time_constant" | "start"
        | "end" => Some(MAX_TIME),
        _ => Some(MAX_MAGNITUDE),
    }
}

/// One step of a [`KeyPath`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Segment {
    /// A table key.
    Key(String),
    /// An index into an array.
    Index(usize),
}

/// `a.b[0].c`: the text of a list of steps, as key paths are written.
pub(crate) fn path_text(segments: &[Segment]) -> String {
    let mut out = String::new();
    for segment in segments {
        match segment {
            Segment::Key(k) if out.is_empty() => out.push_str(k),
            Segment::Key(k) => {
                out.push('.');
                out.push_str(k);
            }
            Segment::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

/// A parsed key path such as `disturbance.u.terms[0].amplitude`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KeyPath {
    text: String,
    segments: Vec<Segment>,
}

/// Why a key path cannot be parsed, read or written.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PathError {
    /// Not of the form `a.b[2].c`.
    #[error("is not a key path like `a.b.c` or `a.b[2].c`: {0}")]
    Syntax(&'static str),
    /// A step leads into a value that is not a table or not an array.
    #[error("`{at}` is {found}, not {wanted}")]
    WrongKind {
        /// The path up to the offending step.
        at: String,
        /// What was found there.
        found: &'static str,
        /// A table or an array.
        wanted: &'static str,
    },
    /// An array index past the end.
    #[error("`{at}` has {len} element(s): index {index} is out of range")]
    OutOfRange {
        /// The array's path.
        at: String,
        /// Its length.
        len: usize,
        /// The index asked for.
        index: usize,
    },
    /// The value at the path is not a number.
    #[error("holds {found}, not a number")]
    NotANumber {
        /// What it holds.
        found: &'static str,
    },
    /// A fractional or non-finite value for an integer key.
    #[error("is a whole number")]
    NotWhole,
}

/// What a TOML value is, in words.
pub(crate) fn kind(value: &toml::Value) -> &'static str {
    match value {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

fn is_bare_key_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_' || c == '-'
}

impl KeyPath {
    /// Parse `text`: keys of letters, digits, `_` and `-` separated by
    /// dots, each optionally followed by array indices `[n]`.
    pub fn parse(text: &str) -> Result<Self, PathError> {
        let mut segments = Vec::new();
        for part in text.split('.') {
            let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
            if name.is_empty() {
                return Err(PathError::Syntax(if part.is_empty() {
                    "an empty key (two dots, or a dot at an end)"
                } else {
                    "an index `[n]` must follow a key"
                }));
            }
            if !name.chars().all(is_bare_key_char) {
                return Err(PathError::Syntax(
                    "keys are made of letters, digits, `_` and `-`",
                ));
            }
            segments.push(Segment::Key(name.to_string()));
            while !rest.is_empty() {
                let close = rest
                    .find(']')
                    .filter(|_| rest.starts_with('['))
                    .ok_or(PathError::Syntax("an index is written `[n]`"))?;
                let index = rest[1..close]
                    .parse::<usize>()
                    .map_err(|_| PathError::Syntax("an index is a whole number `[n]`"))?;
                segments.push(Segment::Index(index));
                rest = &rest[close + 1..];
            }
        }
        Ok(Self {
            text: text.to_string(),
            segments,
        })
    }

    /// The path as written.
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// The steps.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The path text of the first `n` steps.
    fn prefix(&self, n: usize) -> String {
        path_text(&self.segments[..n])
    }

    /// The value at the path, `None` when its last key (or a table on the
    /// way) is absent. An index past the end of an array, or a step into a
    /// value that is neither table nor array, is an error.
    pub fn get<'v>(&self, root: &'v toml::Value) -> Result<Option<&'v toml::Value>, PathError> {
        let mut node = root;
        for (n, segment) in self.segments.iter().enumerate() {
            match (segment, node) {
                (Segment::Key(k), toml::Value::Table(t)) => match t.get(k) {
                    Some(child) => node = child,
                    None => return Ok(None),
                },
                (Segment::Index(i), toml::Value::Array(a)) => {
                    node = a.get(*i).ok_or_else(|| PathError::OutOfRange {
                        at: self.prefix(n),
                        len: a.len(),
                        index: *i,
                    })?;
                }
                (segment, other) => return Err(self.wrong_kind(n, segment, other)),
            }
        }
        Ok(Some(node))
    }

    /// The number at the path: `Ok(None)` when absent, an error when it
    /// holds something else than an integer or a float.
    pub fn get_number(&self, root: &toml::Value) -> Result<Option<f64>, PathError> {
        match self.get(root)? {
            None => Ok(None),
            Some(toml::Value::Float(x)) => Ok(Some(*x)),
            Some(toml::Value::Integer(i)) => Ok(Some(*i as f64)),
            Some(other) => Err(PathError::NotANumber { found: kind(other) }),
        }
    }

    /// Write `value` at the path, creating absent tables on the way and
    /// the last key if absent. A present value must be a number; an
    /// integer stays an integer (the caller passes a whole number).
    pub fn set(&self, root: &mut toml::Value, value: f64) -> Result<(), PathError> {
        let last = self.segments.len() - 1;
        let mut node = root;
        for (n, segment) in self.segments.iter().enumerate() {
            let at_end = n == last;
            node = match (segment, node) {
                (Segment::Key(k), toml::Value::Table(t)) => {
                    // An existing key is looked up without allocating its
                    // name (a campaign writes every parameter of every draw).
                    let present = t.contains_key(k);
                    if at_end {
                        let slot = if present {
                            t.get_mut(k).expect("the key is present")
                        } else {
                            t.entry(k.clone()).or_insert(toml::Value::Float(value))
                        };
                        return write_number(slot, value);
                    }
                    let next_is_index = matches!(self.segments[n + 1], Segment::Index(_));
                    if next_is_index && !present {
                        return Err(PathError::OutOfRange {
                            at: self.prefix(n + 1),
                            len: 0,
                            index: match self.segments[n + 1] {
                                Segment::Index(i) => i,
                                Segment::Key(_) => 0,
                            },
                        });
                    }
                    if present {
                        t.get_mut(k).expect("the key is present")
                    } else {
                        t.entry(k.clone())
                            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    }
                }
                (Segment::Index(i), toml::Value::Array(a)) => {
                    let len = a.len();
                    let slot = a.get_mut(*i).ok_or_else(|| PathError::OutOfRange {
                        at: self.prefix(n),
                        len,
                        index: *i,
                    })?;
                    if at_end {
                        return write_number(slot, value);
                    }
                    slot
                }
                (segment, other) => return Err(self.wrong_kind(n, segment, other)),
            };
        }
        unreachable!("a key path has at least one segment and returns at its last")
    }

    fn wrong_kind(&self, n: usize, segment: &Segment, found: &toml::Value) -> PathError {
        PathError::WrongKind {
            at: self.prefix(n),
            found: kind(found),
            wanted: match segment {
                Segment::Key(_) => "a table",
                Segment::Index(_) => "an array",
            },
        }
    }
}

fn write_number(slot: &mut toml::Value, value: f64) -> Result<(), PathError> {
    match slot {
        toml::Value::Float(x) => *x = value,
        toml::Value::Integer(_) if value.fract() != 0.0 || !value.is_finite() => {
            return Err(PathError::NotWhole);
        }
        toml::Value::Integer(i) => *i = value as i64,
        other => return Err(PathError::NotANumber { found: kind(other) }),
    }
    Ok(())
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree() -> toml::Value {
        toml::from_str(
            r#"
            [model.true_factors]
            m11 = 1.1
            [simulation]
            substeps = 1
            [[disturbance.u.terms]]
            amplitude = 10.0
            kind = "sin"
            [trajectory]
            center = [0.0, 20.0, 0.0]
            "#,
        )
        .unwrap()
    }

    fn path(text: &str) -> KeyPath {
        KeyPath::parse(text).unwrap()
    }

    #[test]
    fn parses_keys_and_indices() {
        let p = path("disturbance.u.terms[0].amplitude");
        assert_eq!(
            p.segments(),
            &[
                Segment::Key("disturbance".into()),
                Segment::Key("u".into()),
                Segment::Key("terms".into()),
                Segment::Index(0),
                Segment::Key("amplitude".into()),
            ]
        );
        assert_eq!(path("a[1][2]").segments().len(), 3);
        for bad in [
            "", "a..b", ".a", "a.", "a[x]", "a[1", "[0]", "a b", "a[0]b", "a.[0]",
        ] {
            assert!(
                matches!(KeyPath::parse(bad), Err(PathError::Syntax(_))),
                "`{bad}` parsed"
            );
        }
    }

    #[test]
    fn gets_numbers_and_reports_what_is_there() {
        let t = tree();
        assert_eq!(path("model.true_factors.m11").get_number(&t), Ok(Some(1.1)));
        assert_eq!(path("simulation.substeps").get_number(&t), Ok(Some(1.0)));
        assert_eq!(path("trajectory.center[1]").get_number(&t), Ok(Some(20.0)));
        assert_eq!(
            path("disturbance.u.terms[0].amplitude").get_number(&t),
            Ok(Some(10.0))
        );
        assert_eq!(path("controller.td.h0").get_number(&t), Ok(None));
        assert_eq!(
            path("disturbance.u.terms[0].kind").get_number(&t),
            Err(PathError::NotANumber { found: "a string" })
        );
        assert_eq!(
            path("disturbance.u.terms[3].amplitude").get_number(&t),
            Err(PathError::OutOfRange {
                at: "disturbance.u.terms".into(),
                len: 1,
                index: 3
            })
        );
        assert!(matches!(
            path("model.true_factors.m11.x").get_number(&t),
            Err(PathError::WrongKind { .. })
        ));
        assert!(matches!(
            path("model[0]").get_number(&t),
            Err(PathError::WrongKind {
                wanted: "an array",
                ..
            })
        ));
    }

    #[test]
    fn sets_in_place_keeping_integers_and_creating_absent_keys() {
        let mut t = tree();
        path("model.true_factors.m11").set(&mut t, 0.9).unwrap();
        path("simulation.substeps").set(&mut t, 4.0).unwrap();
        path("disturbance.u.terms[0].amplitude")
            .set(&mut t, 7.5)
            .unwrap();
        path("controller.td.h0").set(&mut t, 0.02).unwrap();
        assert_eq!(t["model"]["true_factors"]["m11"].as_float(), Some(0.9));
        assert_eq!(t["simulation"]["substeps"].as_integer(), Some(4));
        assert_eq!(
            t["disturbance"]["u"]["terms"][0]["amplitude"].as_float(),
            Some(7.5)
        );
        assert_eq!(t["controller"]["td"]["h0"].as_float(), Some(0.02));
        assert!(matches!(
            path("disturbance.u.terms[1].amplitude").set(&mut t, 1.0),
            Err(PathError::OutOfRange { len: 1, .. })
        ));
        assert!(matches!(
            path("disturbance.v.terms[0].amplitude").set(&mut t, 1.0),
            Err(PathError::OutOfRange { len: 0, .. })
        ));
        assert_eq!(
            path("disturbance.u.terms[0].kind").set(&mut t, 1.0),
            Err(PathError::NotANumber { found: "a string" })
        );
        // An integer key takes whole numbers only, never truncated.
        for bad in [4.5, f64::NAN, f64::INFINITY] {
            assert_eq!(
                path("simulation.substeps").set(&mut t, bad),
                Err(PathError::NotWhole)
            );
        }
        assert_eq!(t["simulation"]["substeps"].as_integer(), Some(4));
    }
}
