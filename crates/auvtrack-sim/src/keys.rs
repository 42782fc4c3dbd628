//! The reference of every scenario key: [`KEYS`] documents each leaf key
//! (unit and meaning), [`leaf_keys`] lists the leaf keys a scenario really
//! serializes to, and [`reference_markdown`] renders the key table of the book
//! with the defaults read from the serialized defaults.
//!
//! The keys and their docs are written once, as the scenario's types and
//! their fields' doc comments: `#[derive(KeyTable)]`
//! ([`auvtrack_core::key_table`]) turns them into the keys this module
//! collects. A key's unit is the `\[…\]` of its field's doc (units joined by
//! " or "); a key whose doc has none takes the unit of the nearest table
//! that has one, its meaning then prefixed by that table's (`current.speed`
//! \[m/s\] for `current.speed.mean`), or else is dimensionless (`-`). The
//! keys of a tagged table's variants say which variants they belong to
//! (`(line, waypoints) …`), and a value of a few words lists them.
//!
//! Keys that repeat are written as patterns: `disturbance.<ch>.…` stands for
//! the five channels `u`, `v`, `w`, `q`, `r`, and `[i]` for any index of a
//! list of tables (`terms[i]`, `waypoints[i]`). The test `tests/keys.rs`
//! checks that [`KEYS`] and the serialized scenarios name the same keys and
//! that the book (`docs/book/src/reference/scenario-keys.md`) holds the current table.

use std::sync::LazyLock;

use auvtrack_core::StraightLine;
use auvtrack_core::key_table::{Key, KeyTable, KeyVisitor};

use crate::keypath::{KeyPath, Segment};
use crate::scenario::{KEY_PATH, Scenario, TrajectorySpec};

/// Documentation of one leaf key (or key pattern) of a scenario file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KeyDoc {
    /// Dotted key path, possibly a pattern with `<ch>` and `[i]`.
    pub key: String,
    /// SI unit in brackets, `-` for dimensionless numbers, counts and text.
    pub unit: String,
    /// What the value means.
    pub meaning: String,
}

/// Every leaf key of a scenario file, in file order, from the scenario's
/// types and their field docs.
pub static KEYS: LazyLock<Vec<KeyDoc>> = LazyLock::new(|| {
    let mut collector = Collector::default();
    Scenario::visit_keys(&mut collector);
    collector
        .keys
        .into_iter()
        .map(Collected::into_doc)
        .collect()
});

/// A leaf key as collected: per group of variants (none outside a tagged
/// table) that share a meaning, that meaning.
struct Collected {
    key: String,
    unit: String,
    meanings: Vec<(Vec<&'static str>, String)>,
    variants: &'static [&'static str],
}

impl Collected {
    fn into_doc(self) -> KeyDoc {
        let every_variant = |names: &[&str]| {
            !self.variants.is_empty() && self.variants.iter().all(|v| names.contains(v))
        };
        let meaning = self
            .meanings
            .iter()
            .map(|(names, meaning)| {
                if names.is_empty() || every_variant(names) {
                    meaning.clone()
                } else {
                    format!("({}) {meaning}", names.join(", "))
                }
            })
            .collect::<Vec<_>>()
            .join("; ");
        KeyDoc {
            key: self.key,
            unit: self.unit,
            meaning,
        }
    }
}

/// Walks the scenario's key tables into [`Collected`] leaves.
#[derive(Default)]
struct Collector {
    /// The key path of the table being visited.
    path: String,
    /// The nearest enclosing key with a unit: (unit, meaning).
    context: Option<(String, String)>,
    /// The variant being visited and all of its table's.
    variant: Option<(&'static str, &'static [&'static str])>,
    /// Keys visited so far (a key with none under it is a leaf).
    visited: usize,
    keys: Vec<Collected>,
}

impl KeyVisitor for Collector {
    fn key(&mut self, key: &Key) {
        self.visited += 1;
        let (name, member) = match repeated(&self.path) {
            Some((placeholder, members)) if members.contains(&key.name) => {
                if members.first() != Some(&key.name) {
                    return; // the first member documents the pattern
                }
                (placeholder, true)
            }
            _ => (key.name, false),
        };
        let path = if self.path.is_empty() {
            name.to_string()
        } else {
            format!("{}.{name}", self.path)
        };
        let (unit, meaning) = unit_and_meaning(key.doc);
        let outer_path = std::mem::replace(&mut self.path, path.clone());
        let outer_context = self.context.clone();
        // A pattern's keys do not take the unit of its first member.
        match &unit {
            _ if member => self.context = None,
            Some(unit) => self.context = Some((unit.clone(), meaning.clone())),
            None => {}
        }
        let before = self.visited;
        (key.keys)(self);
        self.path = outer_path;
        self.context = outer_context;
        if self.visited == before {
            let (unit, meaning) = match (unit, &self.context) {
                (Some(unit), _) => (unit, meaning),
                (None, Some((unit, table))) if key.values.is_empty() => {
                    (unit.clone(), format!("{table}: {}", lower_first(&meaning)))
                }
                (None, _) => ("-".to_string(), meaning),
            };
            self.leaf(path, unit, with_values(meaning, key.values));
        }
    }

    fn items(&mut self, keys: fn(&mut dyn KeyVisitor)) {
        let len = self.path.len();
        self.path.push_str("[i]");
        keys(self);
        self.path.truncate(len);
    }

    fn variant(
        &mut self,
        name: &'static str,
        all: &'static [&'static str],
        keys: fn(&mut dyn KeyVisitor),
    ) {
        let outer = self.variant.replace((name, all));
        keys(self);
        self.variant = outer;
    }
}

impl Collector {
    /// Record the leaf `key`; a key met again in another variant adds that
    /// variant to the meaning it shares, or its own meaning.
    fn leaf(&mut self, key: String, unit: String, meaning: String) {
        let (names, all) = match self.variant {
            Some((name, all)) => (vec![name], all),
            None => (Vec::new(), &[][..]),
        };
        if let Some(known) = self.keys.iter_mut().find(|k| k.key == key) {
            for part in unit.split(" or ") {
                if !known.unit.split(" or ").any(|u| u == part) {
                    known.unit = format!("{} or {part}", known.unit);
                }
            }
            match known.meanings.iter_mut().find(|(_, m)| *m == meaning) {
                Some((shared, _)) => shared.extend(names),
                None => known.meanings.push((names, meaning)),
            }
            return;
        }
        self.keys.push(Collected {
            key,
            unit,
            meanings: vec![(names, meaning)],
            variants: all,
        });
    }
}

/// A field doc's unit (its `\[…\]` groups, joined by " or "; an interval
/// such as `\[0, 1\]` or a code span is not a unit) and its meaning: the doc
/// without the unit groups and its final full stop, whitespace collapsed.
fn unit_and_meaning(doc: &str) -> (Option<String>, String) {
    let mut units: Vec<String> = Vec::new();
    let mut meaning = String::new();
    let mut rest = doc;
    while let Some(start) = rest.find("\\[") {
        let Some(len) = rest[start..].find("\\]") else {
            break;
        };
        let inner = &rest[start + 2..start + len];
        meaning.push_str(&rest[..start]);
        if inner.is_empty() || inner.contains(',') || inner.contains('`') {
            meaning.push('[');
            meaning.push_str(inner);
            meaning.push(']');
        } else {
            meaning.truncate(meaning.trim_end().len());
            units.extend(inner.split(" or ").map(|u| format!("[{}]", u.trim())));
        }
        rest = &rest[start + len + 2..];
    }
    meaning.push_str(rest);
    let meaning = meaning.split_whitespace().collect::<Vec<_>>().join(" ");
    let meaning = meaning.trim_end_matches('.').to_string();
    let unit = (!units.is_empty()).then(|| units.join(" or "));
    (unit, meaning)
}

/// `text` with its first letter in lower case, unless it starts an
/// abbreviation (`RLESO`) or a symbol.
fn lower_first(text: &str) -> String {
    let mut chars = text.chars();
    match (chars.next(), chars.next()) {
        (Some(first), Some(second)) if first.is_ascii_uppercase() && second.is_lowercase() => {
            first.to_ascii_lowercase().to_string() + &text[1..]
        }
        _ => text.to_string(),
    }
}

/// `meaning`, followed by the spellings `values` when it does not already
/// name each of them in a code span.
fn with_values(meaning: String, values: &[&str]) -> String {
    let named =
        |v: &&str| meaning.contains(&format!("`{v}`")) || meaning.contains(&format!("`\"{v}\"`"));
    if values.is_empty() || values.iter().all(named) {
        return meaning;
    }
    let spelled: Vec<String> = values.iter().map(|v| format!("`\"{v}\"`")).collect();
    let (last, first) = spelled.split_last().expect("values is not empty");
    let list = if first.is_empty() {
        last.clone()
    } else {
        format!("{} or {last}", first.join(", "))
    };
    format!("{meaning}: {list}")
}

/// The unit of angle keys: every key in [`KEYS`] with it also accepts a
/// string with its unit (`"30 deg"`, `"30°"`, `"0.5 rad"`).
pub const ANGLE_UNIT: &str = "[rad]";

/// The entry of [`KEYS`] that documents the concrete key path `path`
/// (`disturbance.u.terms[0].phase` → `disturbance.<ch>.terms[i].phase`),
/// if any.
pub fn doc_of(path: &str) -> Option<&'static KeyDoc> {
    let path = KeyPath::parse(path).ok()?;
    let mut pattern = String::new();
    let mut parent: Option<&str> = None;
    for segment in path.segments() {
        match segment {
            Segment::Key(k) => {
                let shown = parent
                    .and_then(repeated)
                    .filter(|(_, members)| members.contains(&k.as_str()))
                    .map_or(k.as_str(), |(ph, _)| ph);
                if !pattern.is_empty() {
                    pattern.push('.');
                }
                pattern.push_str(shown);
                parent = if parent.is_none() { Some(k) } else { Some("") };
            }
            Segment::Index(_) => pattern.push_str("[i]"),
        }
    }
    KEYS.iter().find(|doc| doc.key == pattern)
}

/// True when `path` is an angle key (unit [`ANGLE_UNIT`]).
pub fn is_angle(path: &str) -> bool {
    doc_of(path).is_some_and(|doc| doc.unit == ANGLE_UNIT)
}

/// The number `text` gives for the key `path`, as a command line or a
/// Python call writes it: a plain number in the key's unit, or for an angle
/// key also a string with its unit (radians).
pub fn number_text(path: &str, text: &str) -> Result<f64, String> {
    if let Ok(x) = text.trim().parse::<f64>() {
        return Ok(x);
    }
    if is_angle(path) {
        auvtrack_core::angle::parse(text).map_err(|e| format!("`{text}` is not an angle: {e}"))
    } else {
        Err(format!(
            "`{text}` is not a number (a unit string is accepted for the angle keys, unit {ANGLE_UNIT}, only)"
        ))
    }
}

/// Keys a file may give that a scenario never serializes: each is read
/// into another key (`simulation.pitch_limit_deg` into `pitch_limit`).
pub const READ_ONLY: &[&str] = &["simulation.pitch_limit_deg"];

/// Tables whose members share one layout, written with a placeholder in
/// [`KEYS`]: (parent key, placeholder, member names in display order).
const REPEATED: &[(&str, &str, &[&str])] = &[
    ("disturbance", "<ch>", &["u", "v", "w", "q", "r"]),
    ("actuators", "<input>", &auvtrack_core::linear::TAU_NAMES),
    ("sensors", "<state>", &auvtrack_core::State::FIELDS),
];

/// The placeholder and member list of `parent`, if its members repeat.
fn repeated(parent: &str) -> Option<(&'static str, &'static [&'static str])> {
    REPEATED
        .iter()
        .find(|(p, _, _)| *p == parent)
        .map(|(_, ph, members)| (*ph, *members))
}

/// One serialized leaf: its pattern key, the channel it belongs to (for
/// `disturbance.<ch>.…`) and its value as TOML text.
struct Leaf {
    key: String,
    channel: Option<String>,
    value: String,
}

/// Every leaf of `scenario` as serialized: (pattern key, value as TOML text),
/// in the order of the serialized tables (list elements in list order), one
/// entry per leaf, so a pattern key appears once per channel or element.
///
/// Tables are descended; a list of tables is descended element by element
/// with the index written `[i]` (an empty list of tables has no leaves); any
/// other list, such as `trajectory.center`, is one leaf. The channel tables
/// `disturbance.u` … `disturbance.r` are written `disturbance.<ch>`. Keys
/// whose value is absent (`controller.td.h0` by default) do not appear.
pub fn leaf_keys(scenario: &Scenario) -> Vec<(String, String)> {
    leaves(scenario)
        .into_iter()
        .map(|leaf| (leaf.key, leaf.value))
        .collect()
}

fn leaves(scenario: &Scenario) -> Vec<Leaf> {
    let value = toml::Value::try_from(scenario).expect("a scenario always serializes to TOML");
    let mut out = Vec::new();
    collect(&value, "", None, &mut out);
    out
}

fn collect(value: &toml::Value, key: &str, channel: Option<&str>, out: &mut Vec<Leaf>) {
    match value {
        toml::Value::Table(table) => {
            for (name, child) in table {
                let placeholder = repeated(key)
                    .filter(|(_, members)| members.contains(&name.as_str()))
                    .map(|(ph, _)| ph)
                    .or((key == "montecarlo").then_some(KEY_PATH));
                let (child_key, child_channel) = match (key, placeholder) {
                    (_, Some(ph)) => (format!("{key}.{ph}"), Some(name.as_str())),
                    ("", None) => (name.clone(), channel),
                    (_, None) => (format!("{key}.{name}"), channel),
                };
                collect(child, &child_key, child_channel, out);
            }
        }
        toml::Value::Array(items) if items.iter().all(toml::Value::is_table) => {
            for item in items {
                collect(item, &format!("{key}[i]"), channel, out);
            }
        }
        leaf => out.push(Leaf {
            key: key.to_string(),
            channel: channel.map(str::to_string),
            value: leaf.to_string(),
        }),
    }
}

/// Default text of keys that have no serialized default.
fn unserialized_default(key: &str) -> Option<&'static str> {
    match key {
        "controller.td.h0" => Some("= `simulation.step`"),
        "vehicle.kind" => Some("`\"wl2\"`"),
        "vehicle.nominal_speed" => Some("`1.5`"),
        k if k.starts_with("vehicle.torpedo.") => Some("REMUS 100's (docs/remus100.md §2.1)"),
        "initial.phi" | "initial.p" | "initial.delta_r" | "initial.delta_s" | "initial.n" => {
            Some("`0.0`")
        }
        "controller.kind" => Some("`\"backstepping\"`"),
        k if READ_ONLY.contains(&k) => Some("none (read only)"),
        k if k.starts_with("controller.schedule[i].") => Some("no schedule"),
        "actuators.<input>.limit"
        | "actuators.<input>.rate_limit"
        | "actuators.<input>.time_constant" => Some("none"),
        k if k.starts_with("actuators.<input>.faults[i].") => Some("no faults"),
        k if k.starts_with("trajectory.waypoints[i].") => Some("required"),
        "trajectory.corner_radius" => Some("none (timed by `t`)"),
        k if k.starts_with("current.") && k.contains(".change.") => Some("no change"),
        "trajectory.interpolation" => Some("`\"bounded_hermite\"`"),
        k if k.starts_with("montecarlo.") => Some("no campaign"),
        _ => None,
    }
}

/// The default shown for `key`: the serialized default of the first source
/// that has it (per channel for `disturbance.<ch>` keys).
fn default_text(key: &str, sources: &[Vec<Leaf>]) -> String {
    if key.contains(".terms[i].") {
        return "see `auvtrack scenario show paper`".to_string();
    }
    for leaves in sources {
        let found: Vec<&Leaf> = leaves.iter().filter(|leaf| leaf.key == key).collect();
        match found.as_slice() {
            [] => continue,
            [leaf] if leaf.channel.is_none() => return format!("`{}`", leaf.value),
            per_channel => {
                let mut per_channel = per_channel.to_vec();
                if per_channel
                    .iter()
                    .all(|leaf| leaf.value == per_channel[0].value)
                {
                    return format!("`{}` for each", per_channel[0].value);
                }
                per_channel.sort_by_key(|leaf| member_index(key, leaf.channel.as_deref()));
                let parts: Vec<String> = per_channel
                    .iter()
                    .map(|leaf| {
                        format!("{}: {}", leaf.channel.as_deref().unwrap_or("?"), leaf.value)
                    })
                    .collect();
                return format!("`{}`", parts.join(", "));
            }
        }
    }
    unserialized_default(key)
        .unwrap_or_else(|| panic!("scenario key `{key}` has no serialized or stated default"))
        .to_string()
}

/// Position of a repeated table's member (a channel, input or state) in
/// its display order.
fn member_index(key: &str, member: Option<&str>) -> Option<usize> {
    let parent = key.split('.').next()?;
    let (_, members) = repeated(parent)?;
    members.iter().position(|m| Some(*m) == member)
}

/// A table cell: `|` escaped so it does not end the cell, and `<` outside
/// code spans written `&lt;`, so a placeholder such as `<state>` is text,
/// not an HTML tag.
fn cell(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for (i, part) in text.replace('|', "\\|").split('`').enumerate() {
        if i > 0 {
            out.push('`');
        }
        if i % 2 == 0 {
            out.push_str(&part.replace('<', "&lt;"));
        } else {
            out.push_str(part);
        }
    }
    out
}

/// The Markdown table `| key | unit | default | meaning |` of every entry of
/// [`KEYS`], as held in the book's key reference between `<!-- keys:begin -->` and
/// `<!-- keys:end -->`.
///
/// Defaults are read from the serialized [`Scenario::default()`], and for the
/// keys of the `line` trajectory from a scenario with the line's default;
/// the waypoint list has no default ("required") and an omitted `h0` is the
/// step.
///
/// # Panics
///
/// If an entry of [`KEYS`] has no default in any of these sources and no
/// stated one (a stale or misspelled entry).
pub fn reference_markdown() -> String {
    let line = Scenario {
        trajectory: TrajectorySpec::Line(StraightLine::default()),
        ..Scenario::default()
    };
    let alos = Scenario {
        controller: crate::scenario::ControllerSection {
            alos: Some(Default::default()),
            ..Default::default()
        },
        ..Scenario::default()
    };
    let sources = [leaves(&Scenario::default()), leaves(&line), leaves(&alos)];
    let mut out = String::from("| key | unit | default | meaning |\n|---|---|---|---|\n");
    for entry in KEYS.iter() {
        out.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            entry.key,
            cell(&entry.unit),
            cell(&default_text(&entry.key, &sources)),
            cell(&entry.meaning),
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn concrete_paths_find_their_entry_and_angles_take_units() {
        assert_eq!(
            doc_of("disturbance.q.terms[1].phase").map(|d| d.key.as_str()),
            Some("disturbance.<ch>.terms[i].phase")
        );
        assert_eq!(
            doc_of("sensors.psi.sigma").map(|d| d.key.as_str()),
            Some("sensors.<state>.sigma")
        );
        assert!(doc_of("initial.nope").is_none());
        for angle in [
            "initial.psi",
            "trajectory.heading",
            "current.direction.mean",
            "controller.schedule[0].delta_r",
            "simulation.pitch_limit",
        ] {
            assert!(is_angle(angle), "{angle}");
        }
        for other in [
            "initial.x",
            "current.speed.mean",
            "simulation.pitch_limit_deg",
        ] {
            assert!(!is_angle(other), "{other}");
        }
        assert_eq!(number_text("initial.psi", "0.25"), Ok(0.25));
        assert_eq!(number_text("initial.psi", "90 deg"), Ok(90f64.to_radians()));
        let bad = number_text("initial.psi", "90 degs").unwrap_err();
        assert!(bad.contains("\"30 deg\", \"30°\" or \"0.5 rad\""), "{bad}");
        let not_angle = number_text("initial.x", "3 deg").unwrap_err();
        assert!(not_angle.contains("angle keys"), "{not_angle}");
    }

    #[test]
    fn a_doc_gives_its_bracketed_units_and_the_rest_as_the_meaning() {
        let split = |doc: &str| unit_and_meaning(doc);
        assert_eq!(
            split("Radius R \\[m\\] > 0."),
            (Some("[m]".to_string()), "Radius R > 0".to_string())
        );
        assert_eq!(
            split("Remaining effectiveness in \\[0, 1\\]."),
            (None, "Remaining effectiveness in [0, 1]".to_string())
        );
        assert_eq!(
            split("Stuck output \\[N or N·m\\]"),
            (Some("[N] or [N·m]".to_string()), "Stuck output".to_string())
        );
        assert_eq!(split("Counts"), (None, "Counts".to_string()));
        assert_eq!(
            with_values("Which input".to_string(), &["a", "b", "c"]),
            "Which input: `\"a\"`, `\"b\"` or `\"c\"`"
        );
        assert_eq!(
            with_values("`a` (default) or `b`".to_string(), &["a", "b"]),
            "`a` (default) or `b`"
        );
    }

    /// A small scenario-like tree exercising each rule of the collector.
    mod tree {
        use auvtrack_core::key_table::KeyTable;

        #[derive(serde::Deserialize, KeyTable)]
        #[allow(dead_code)]
        pub struct Root {
            /// Speed of the thing \[m/s\].
            pub speed: Varying,
            /// Per channel (the pattern `<ch>`).
            pub disturbance: Channels,
            /// Rows of a table.
            pub rows: Vec<Row>,
            /// Plain numbers \[s\].
            pub times: Vec<f64>,
            /// The shape.
            pub shape: Shape,
            /// How it ends.
            pub ending: Ending,
            /// Read under another name \[m\].
            #[serde(rename = "other")]
            pub renamed: f64,
            /// A newtype: its value's keys.
            pub wrapped: Wrapped,
            #[serde(skip)]
            pub internal: f64,
        }

        #[derive(serde::Deserialize, KeyTable)]
        #[allow(dead_code)]
        pub struct Wrapped(pub Varying);

        #[derive(serde::Deserialize, KeyTable)]
        #[allow(dead_code)]
        pub struct Varying {
            /// Constant part.
            pub mean: f64,
            /// Angular frequency \[rad/s\].
            pub omega: f64,
        }

        #[derive(serde::Deserialize, KeyTable)]
        #[allow(dead_code)]
        pub struct Channels {
            /// Surge \[N\].
            pub u: Row,
            /// Sway \[N\].
            pub v: Row,
        }

        #[derive(serde::Deserialize, KeyTable)]
        #[allow(dead_code)]
        pub struct Row {
            /// Amount.
            pub amount: f64,
        }

        /// The shape, chosen by `kind`.
        #[derive(serde::Deserialize, KeyTable)]
        #[serde(tag = "kind", rename_all = "snake_case")]
        #[allow(dead_code)]
        pub enum Shape {
            /// A circle.
            Circle(Circle),
            /// A square.
            BigSquare {
                /// Side \[m\].
                side: f64,
                /// Centre \[m\].
                center: f64,
            },
        }

        #[derive(serde::Deserialize, KeyTable)]
        #[allow(dead_code)]
        pub struct Circle {
            /// Centre \[m\].
            pub center: f64,
            /// Radius \[m\].
            pub radius: f64,
        }

        #[derive(serde::Deserialize, KeyTable)]
        #[serde(rename_all = "lowercase")]
        #[allow(dead_code)]
        pub enum Ending {
            /// Stop.
            Stop,
            /// Go on.
            GoOn,
        }
    }

    #[test]
    fn the_collector_names_patterns_lists_variants_and_inherited_units() {
        let mut collector = Collector::default();
        tree::Root::visit_keys(&mut collector);
        let docs: Vec<KeyDoc> = collector
            .keys
            .into_iter()
            .map(Collected::into_doc)
            .collect();
        let row = |key: &str, unit: &str, meaning: &str| KeyDoc {
            key: key.to_string(),
            unit: unit.to_string(),
            meaning: meaning.to_string(),
        };
        assert_eq!(
            docs,
            [
                row("speed.mean", "[m/s]", "Speed of the thing: constant part"),
                row("speed.omega", "[rad/s]", "Angular frequency"),
                row("disturbance.<ch>.amount", "-", "Amount"),
                row("rows[i].amount", "-", "Amount"),
                row("times", "[s]", "Plain numbers"),
                row(
                    "shape.kind",
                    "-",
                    "The shape, chosen by `kind`: `\"circle\"` or `\"big_square\"`"
                ),
                row("shape.center", "[m]", "Centre"),
                row("shape.radius", "[m]", "(circle) Radius"),
                row("shape.side", "[m]", "(big_square) Side"),
                row("ending", "-", "How it ends: `\"stop\"` or `\"goon\"`"),
                row("other", "[m]", "Read under another name"),
                row("wrapped.mean", "-", "Constant part"),
                row("wrapped.omega", "[rad/s]", "Angular frequency"),
            ]
        );
    }
}
