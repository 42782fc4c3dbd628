//! Errors a user can cause with a scenario, each naming the place: the
//! source, the key path, the offending value and the rule it breaks, with
//! line, column and a snippet for TOML errors.

use std::fmt;

use toml::Spanned;
use toml::de::{DeTable, DeValue, ValueDeserializer};

/// One broken rule of a parsed scenario.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// Key path, e.g. `controller.gains.k1` or `disturbance.u.terms[0].omega`.
    pub key: String,
    /// The offending value as written.
    pub value: String,
    /// Why it is wrong.
    pub reason: String,
}

impl Problem {
    /// A problem with a numeric value.
    pub fn new(
        key: impl Into<String>,
        value: impl fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        Self {
            key: key.into(),
            value: capped(&shortest(value.to_string()), MAX_ECHO),
            reason: reason.into(),
        }
    }
}

/// A number that `Display` wrote as a long plain decimal (1e300 is 301
/// digits, 1e-300 has 300 zeros) in its shortest exponent form; any other
/// text as it is.
fn shortest(text: String) -> String {
    match text.parse::<f64>() {
        Ok(x) if text.len() > 24 => format!("{x:e}"),
        _ => text,
    }
}

/// Most characters of a value echoed in a message.
const MAX_ECHO: usize = 80;

/// `text`, or its first `max` characters with `…` and its length when longer.
pub(crate) fn capped(text: &str, max: usize) -> String {
    match text.char_indices().nth(max) {
        None => text.to_string(),
        Some((end, _)) => format!("{}… ({} bytes in all)", &text[..end], text.len()),
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}` = {}: {}", self.key, self.value, self.reason)
    }
}

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{origin}: cannot read the scenario file: {source}")]
    Io {
        /// File path.
        origin: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Neither a file nor a built-in scenario.
    #[error("no scenario file or built-in scenario named `{name}`{} (built-in: {})", suggestion(name, builtins), builtins.join(", "))]
    NotFound {
        /// What was asked for.
        name: String,
        /// Built-in names.
        builtins: Vec<String>,
    },
    /// No built-in scenario of this name (`auvtrack scenario show`).
    #[error("no built-in scenario `{name}`{} (built-in: {})", suggestion(name, builtins), builtins.join(", "))]
    NoBuiltin {
        /// What was asked for.
        name: String,
        /// Built-in names.
        builtins: Vec<String>,
    },
    /// TOML syntax error, wrong type or unknown key.
    #[error("{0}")]
    Syntax(Box<TomlError>),
    /// Parsed, but physically or numerically invalid.
    #[error("{origin}: invalid scenario:\n{}", problems.iter().map(|p| format!("  - {p}")).collect::<Vec<_>>().join("\n"))]
    Invalid {
        /// File path or `builtin:NAME`.
        origin: String,
        /// Every broken rule.
        problems: Vec<Problem>,
    },
}

/// A TOML error located in its source.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TomlError {
    /// File path or `builtin:NAME`.
    pub origin: String,
    /// Key path where the error was found, if known.
    pub key: Option<String>,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// The parser's message.
    pub message: String,
    /// The offending line with a caret marker.
    pub snippet: String,
    /// A suggestion ("did you mean …").
    pub hint: Option<String>,
    /// The further type and unknown-key errors of the file, found by
    /// reading it again without the keys of the earlier ones.
    pub also: Vec<TomlError>,
}

impl fmt::Display for TomlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}: ", self.origin, self.line, self.column)?;
        if let Some(key) = &self.key {
            write!(f, "key `{key}`: ")?;
        }
        write!(f, "{}", self.message.trim_end())?;
        if !self.snippet.is_empty() {
            write!(f, "\n{}", self.snippet)?;
        }
        if let Some(hint) = &self.hint {
            write!(f, "\n  help: {hint}")?;
        }
        for more in &self.also {
            write!(f, "\n{more}")?;
        }
        Ok(())
    }
}

/// 1-based (line, column) of a byte offset.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Characters of a long source line shown on each side of an error's column.
const SNIPPET_CONTEXT: usize = 60;

/// The line holding `span` with a caret underline, `rustc`-style (a long
/// line cut to [`SNIPPET_CONTEXT`] characters around the column).
pub(crate) fn snippet(text: &str, span: &std::ops::Range<usize>) -> String {
    let (line, column) = line_column(text, span.start);
    let Some(source) = text.lines().nth(line - 1) else {
        return String::new();
    };
    let width = text[span.start.min(text.len())..span.end.min(text.len())]
        .chars()
        .take_while(|c| *c != '\n')
        .count()
        .max(1);
    // A long line is shown around the column, with a bounded caret.
    let skip = column.saturating_sub(1 + SNIPPET_CONTEXT);
    let shown: String = source
        .chars()
        .skip(skip)
        .take(2 * SNIPPET_CONTEXT)
        .collect();
    let more = source.chars().count() > skip + 2 * SNIPPET_CONTEXT;
    let gutter = line.to_string().len();
    format!(
        "{:gutter$} |\n{line} | {}{shown}{}\n{:gutter$} | {}{}",
        "",
        if skip > 0 { "…" } else { "" },
        if more { "…" } else { "" },
        "",
        " ".repeat(column - 1 - skip + usize::from(skip > 0)),
        "^".repeat(width.min(SNIPPET_CONTEXT))
    )
}

/// The candidate closest to `word` (Jaro–Winkler similarity above 0.75, or
/// one edit away), if any.
/// Short names (`k9` for `k1`…`k8`) also match at one edit.
pub(crate) fn closest<'a, S: AsRef<str>>(word: &str, candidates: &'a [S]) -> Option<&'a str> {
    candidates
        .iter()
        .map(|cand| {
            let cand = cand.as_ref();
            let one_edit = strsim::levenshtein(word, cand) <= 1;
            (one_edit, strsim::jaro_winkler(word, cand), cand)
        })
        .filter(|(one_edit, score, _)| *one_edit || *score > 0.75)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(_, _, cand)| cand)
}

/// `": did you mean `x`?"` for the built-in name closest to `name`, or nothing.
fn suggestion(name: &str, builtins: &[String]) -> String {
    closest(name, builtins).map_or_else(String::new, |c| format!(": did you mean `{c}`?"))
}

/// For serde's "unknown field `x`, expected one of `a`, `b`" message: the
/// closest expected name; likewise for "unknown variant `x`, expected …"
/// (a misspelt `kind`).
pub fn did_you_mean(message: &str) -> Option<String> {
    let (rest, what) = if let Some(rest) = message.strip_prefix("unknown field `") {
        (rest, "valid keys here")
    } else {
        (message.strip_prefix("unknown variant `")?, "valid values")
    };
    let (unknown, rest) = rest.split_once('`')?;
    let expected: Vec<&str> = rest.split('`').skip(1).step_by(2).collect();
    closest(unknown, &expected)
        .map(|cand| format!("did you mean `{cand}`? ({what}: {})", expected.join(", ")))
        .or_else(|| (!expected.is_empty()).then(|| format!("{what}: {}", expected.join(", "))))
}

/// For a parse error at a bare word (`step = fast`): text must be quoted.
fn unquoted_text(text: &str, span: &std::ops::Range<usize>) -> Option<String> {
    let word = text.get(span.clone())?.trim();
    let bare = word.starts_with(|c: char| c.is_alphabetic())
        && word
            .chars()
            .all(|c| c.is_alphanumeric() || c == '_' || c == '-')
        && !matches!(word, "true" | "false" | "nan" | "inf");
    bare.then(|| format!("text values are quoted (`\"{word}\"`); numbers are written like `0.01`, `1e-3`, `nan` or `inf`"))
}

/// The kinds of a `[montecarlo]` distribution, as a file writes them.
macro_rules! distribution_forms {
    () => {
        "`uniform = [lo, hi]`, `normal = { mean = …, sd = … }` or `choice = [a, b, …]`"
    };
}

/// Serde's message in the words of a scenario file: TOML types instead of
/// Rust ones (`expected f64` → `expected a number`, `expected struct
/// SimulationSettings` → `expected a table`, …).
pub(crate) fn humanize(message: &str) -> String {
    const WORDS: [(&str, &str); 11] = [
        // An externally tagged enum written as a table: the only one is a
        // `[montecarlo]` distribution.
        (
            "wanted exactly 1 element, more than 1 element",
            concat!(
                "give exactly one kind of distribution (",
                distribution_forms!(),
                "), not several"
            ),
        ),
        (
            "wanted exactly 1 element, found 0 elements",
            concat!(
                "give one kind of distribution (",
                distribution_forms!(),
                ")"
            ),
        ),
        ("expected f64", "expected a number"),
        (
            "expected u32",
            "expected a whole number from 0 to 4294967295",
        ),
        (
            "expected u64",
            "expected a whole number from 0 to 18446744073709551615",
        ),
        ("expected a sequence", "expected an array"),
        ("expected variant identifier", "expected a string"),
        ("wanted string or table", "invalid type, expected a string"),
        ("expected a boolean", "expected true or false"),
        ("expected internally tagged enum ", "expected a table "),
        ("expected struct ", "expected a table "),
    ];
    let mut out = message.trim_end().to_string();
    for (rust, toml) in WORDS {
        let Some(at) = out.find(rust) else { continue };
        let end = at + rust.len();
        // `struct Name` / `enum Name`: drop the Rust type name as well.
        let name_end = if toml.ends_with(' ') {
            out[end..]
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .map_or(out.len(), |i| end + i)
        } else {
            end
        };
        out.replace_range(at..name_end, toml.trim_end());
    }
    out
}

/// For a `[montecarlo]` entry written with an unquoted dotted key
/// (`controller.gains.k1 = { … }`, which TOML reads as nested tables, so
/// that `gains` reaches serde as a distribution kind): tell the user to
/// quote the key path.
fn unquoted_key_path(text: &str, key: &str, message: &str) -> Option<String> {
    const KINDS: [&str; 3] = ["uniform", "normal", "choice"];
    let first = key.strip_prefix("montecarlo.")?;
    if first.contains('.')
        || !(message.starts_with("unknown variant") || message.contains("expected"))
    {
        return None;
    }
    let root: toml::Table = toml::from_str(text).ok()?;
    let mut node = root.get("montecarlo")?.get(first)?;
    let mut path = vec![first.to_string()];
    while let toml::Value::Table(table) = node {
        if KINDS.iter().any(|k| table.contains_key(*k)) {
            break;
        }
        let (next, child) = table.iter().next()?;
        path.push(next.clone());
        node = child;
    }
    (path.len() > 1).then(|| {
        format!(
            "a key path in [montecarlo] holds dots and must be quoted, or TOML reads it as nested tables: write `\"{}\" = {{ … }}`",
            path.join(".")
        )
    })
}

/// The accepted range of a whole-number key whose smallest value is not 0
/// (the type's range, which serde's message gives, would mislead).
fn whole_number_range(key: &str) -> Option<&'static str> {
    match key {
        "simulation.decimation" => Some("from 1 to 4294967295"),
        "simulation.substeps" => Some("from 1 to 1000"),
        _ => None,
    }
}

/// Deserialize TOML with the key path of any error and its position.
pub(crate) fn deserialize_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    origin: &str,
) -> Result<T, ScenarioError> {
    let syntax = |err: &toml::de::Error, key: Option<String>| {
        let span = err.span().unwrap_or(0..0);
        let (line, column) = line_column(text, span.start);
        let mut message = humanize(err.message());
        // Two messages that do not say what was written: name it.
        if let Some(written) = text.get(span.clone()).filter(|n| !n.contains('\n')) {
            if message == "duplicate key" {
                message = format!("duplicate key `{}`", written.trim());
            } else if message == "invalid type, expected a string" {
                // A `[montecarlo]` entry that is not a table: its enum wants a table.
                let expected = if key.as_deref().is_some_and(|k| k.starts_with("montecarlo.")) {
                    concat!(
                        "a distribution table `{ … }` holding one of ",
                        distribution_forms!()
                    )
                } else {
                    "a string"
                };
                message = format!("invalid type: `{}`, expected {expected}", written.trim());
            }
        }
        if let Some(range) = key.as_deref().and_then(whole_number_range) {
            message = message.replace("from 0 to 4294967295", range);
        }
        let hint = key
            .as_deref()
            .and_then(|k| unquoted_key_path(text, k, &message))
            .or_else(|| did_you_mean(&message))
            .or_else(|| unquoted_text(text, &span));
        TomlError {
            origin: origin.to_string(),
            key: key.filter(|k| !k.is_empty() && k != "."),
            line,
            column,
            message,
            snippet: snippet(text, &span),
            hint,
            also: Vec::new(),
        }
    };
    let de = toml::Deserializer::parse(text)
        .map_err(|e| ScenarioError::Syntax(Box::new(syntax(&e, None))))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        // The path ends with the offending key (also for an unknown key).
        let mut first = syntax(e.inner(), Some(e.path().to_string()));
        first.also = further_errors::<T>(text, e.path())
            .into_iter()
            .map(|(err, key)| syntax(&err, Some(key)))
            .collect();
        ScenarioError::Syntax(Box::new(first))
    })
}

/// Most type and unknown-key errors reported for one file.
const MAX_ERRORS: usize = 20;

/// The type and unknown-key errors after the first one (at `first`): the
/// text is deserialized again without the key of each error found so far
/// (its value then being the default), until it reads, a key cannot be
/// taken out, or [`MAX_ERRORS`] are found. A key that cannot be taken out
/// alone (an element of an array) goes with its top-level table, and so does
/// a required key that is then missing (not reported: it was only taken
/// out), so errors inside that table after it are not listed.
fn further_errors<T: serde::de::DeserializeOwned>(
    text: &str,
    first: &serde_path_to_error::Path,
) -> Vec<(toml::de::Error, String)> {
    let Ok(root) = DeTable::parse(text) else {
        return Vec::new();
    };
    let span = root.span();
    let mut table = root.into_inner();
    let mut found = Vec::new();
    let mut path: Vec<PathStep> = steps(first);
    while found.len() + 1 < MAX_ERRORS {
        // The key itself, or else its whole top-level table.
        let taken =
            remove_at(&mut table, &path) || remove_at(&mut table, &path[..path.len().min(1)]);
        if !taken {
            break;
        }
        let value = Spanned::new(span.clone(), DeValue::Table(table.clone()));
        match serde_path_to_error::deserialize::<_, T>(ValueDeserializer::from(value)) {
            Ok(_) => break,
            Err(e) => {
                path = steps(e.path());
                if e.inner().message().starts_with("missing field") {
                    // Left by a key taken out: drop its top-level table.
                    path.truncate(1);
                    continue;
                }
                found.push((e.inner().clone(), e.path().to_string()));
            }
        }
    }
    found
}

/// One step of an error's key path.
enum PathStep {
    Key(String),
    Index(usize),
}

fn steps(path: &serde_path_to_error::Path) -> Vec<PathStep> {
    use serde_path_to_error::Segment;
    path.iter()
        .filter_map(|segment| match segment {
            Segment::Map { key } => Some(PathStep::Key(key.clone())),
            Segment::Seq { index } => Some(PathStep::Index(*index)),
            _ => None,
        })
        .collect()
}

/// Take the value at `path` out of `table`; false when there is none.
fn remove_at(table: &mut DeTable<'_>, path: &[PathStep]) -> bool {
    let Some((PathStep::Key(first), rest)) = path.split_first() else {
        return false;
    };
    if rest.is_empty() {
        return table.remove(first.as_str()).is_some();
    }
    let Some(child) = table.get_mut(first.as_str()) else {
        return false;
    };
    let mut node = child.get_mut();
    let mut rest = rest;
    while let Some((step, tail)) = rest.split_first() {
        match (step, node) {
            (PathStep::Key(k), DeValue::Table(t)) => {
                if tail.is_empty() {
                    return t.remove(k.as_str()).is_some();
                }
                let Some(next) = t.get_mut(k.as_str()) else {
                    return false;
                };
                node = next.get_mut();
            }
            // An element itself cannot be taken out of the parsed array.
            (PathStep::Index(i), DeValue::Array(items)) if !tail.is_empty() => {
                let Some(item) = items.get_mut(*i) else {
                    return false;
                };
                node = item.get_mut();
            }
            _ => return false,
        }
        rest = tail;
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_huge_or_tiny_number_is_echoed_in_exponent_form() {
        let echo = |x: f64| Problem::new("k", x, "r").value;
        assert_eq!(echo(1e300), "1e300");
        assert_eq!(echo(-2.5e-300), "-2.5e-300");
        assert_eq!(echo(0.5), "0.5");
        assert_eq!(echo(1e6), "1000000");
        assert_eq!(echo(f64::MAX), "1.7976931348623157e308");
        // Text that is not a number is left as it is (and capped).
        assert_eq!(Problem::new("k", "30 deg", "r").value, "30 deg");
    }

    #[test]
    fn messages_speak_toml_not_rust() {
        for (serde, ours) in [
            (
                "invalid type: string \"fast\", expected f64",
                "invalid type: string \"fast\", expected a number",
            ),
            (
                "invalid type: integer `5`, expected struct SimulationSettings",
                "invalid type: integer `5`, expected a table",
            ),
            (
                "invalid value: integer `-1`, expected u32",
                "invalid value: integer `-1`, expected a whole number from 0 to 4294967295",
            ),
            (
                "invalid type: integer `5`, expected internally tagged enum TrajectorySpec",
                "invalid type: integer `5`, expected a table",
            ),
        ] {
            assert_eq!(humanize(serde), ours);
        }
    }

    #[test]
    fn suggestion_for_a_misspelt_kind() {
        let hint =
            did_you_mean("unknown variant `helx`, expected one of `helix`, `line`, `waypoints`")
                .unwrap();
        assert!(hint.starts_with("did you mean `helix`?"), "{hint}");
    }

    #[test]
    fn short_names_match_at_one_edit_and_others_by_similarity() {
        let gains = ["k1", "k2", "beta"];
        assert!(matches!(closest("k9", &gains), Some("k1" | "k2")));
        assert_eq!(closest("bta", &gains), Some("beta"));
        assert_eq!(closest("papr", &["paper", "line"]), Some("paper"));
        assert_eq!(closest("xyzzy", &["paper", "line"]), None);
    }

    /// The TOML error of reading `text` as a scenario.
    fn toml_error(text: &str) -> TomlError {
        match deserialize_toml::<crate::Scenario>(text, "t.toml") {
            Err(ScenarioError::Syntax(e)) => *e,
            other => panic!("expected a TOML error, got {other:?}"),
        }
    }

    #[test]
    fn whole_number_messages_give_the_real_minimum() {
        let e = toml_error("[simulation]\ndecimation = 2.5\n");
        assert!(
            e.message
                .ends_with("expected a whole number from 1 to 4294967295"),
            "{}",
            e.message
        );
    }

    #[test]
    fn every_type_and_key_error_is_listed() {
        let e = toml_error("[simulation]\nstep = \"fast\"\nbogus = 1\n[initial]\nx = true\n");
        let mut keys: Vec<String> = std::iter::once(&e)
            .chain(&e.also)
            .filter_map(|one| one.key.clone())
            .collect();
        keys.sort();
        assert_eq!(keys, ["initial.x", "simulation.bogus", "simulation.step"]);
    }

    #[test]
    fn positions_are_one_based() {
        let text = "a = 1\nbb = 2\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 6), (2, 1));
        assert_eq!(line_column(text, 11), (2, 6));
    }

    #[test]
    fn suggestion_for_a_misspelt_key() {
        let hint =
            did_you_mean("unknown field `kb_infty`, expected one of `kb0`, `kb_inf`, `lambda`")
                .unwrap();
        assert!(hint.starts_with("did you mean `kb_inf`?"), "{hint}");
    }
}
