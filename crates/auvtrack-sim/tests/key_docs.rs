//! The key reference (`auvtrack_sim::keys::KEYS`, rendered into the book)
//! and the doc comments of the serde fields the keys deserialize into say
//! the same: every documented key leads, through the scenario's types, to a
//! documented field, the field's doc states the key's unit, and the key's
//! meaning contains the field doc's words (it may add context the field's
//! type cannot know: which table or variant, which rule the value must keep).
//!
//! The field docs are read from the source files of `auvtrack-core` and
//! `auvtrack-sim`. A field doc's unit is the text in its `\[…\]` (several
//! units joined by "or"); a field without one takes its parent field's
//! (`current.speed` \[m/s\] for `current.speed.mean`). A key documented with
//! a bracketed unit must have exactly those units; for a key with `-` or a
//! unit in words ("unit of the state") the field's own doc must have no
//! bracketed unit, and the words must appear in it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use auvtrack_sim::keys::{KEYS, KeyDoc};

/// Field docs by (type name, field name).
type FieldDocs = BTreeMap<(String, String), String>;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The doc comment of every named field of every struct, struct-like enum
/// variant (filed under the enum) and `coefficient_struct!` invocation.
fn field_docs() -> FieldDocs {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = Vec::new();
    rust_files(&root.join("auvtrack-core/src"), &mut files);
    rust_files(&root.join("auvtrack-sim/src"), &mut files);
    let mut docs = FieldDocs::new();
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        let mut current: Option<String> = None;
        let mut in_enum = false;
        let mut doc: Vec<String> = Vec::new();
        let mut in_attribute = false;
        for line in text.lines() {
            let t = line.trim();
            if let Some(d) = t.strip_prefix("///") {
                doc.push(d.trim().to_string());
                continue;
            }
            if in_attribute {
                in_attribute = !t.ends_with(']');
                continue;
            }
            if t.starts_with("#[") {
                // An attribute rustfmt spread over several lines ends at `)]`.
                in_attribute = !t.ends_with(']');
                continue;
            }
            let words: Vec<&str> = t.split_whitespace().collect();
            let type_after = |kw: &str| {
                words
                    .iter()
                    .position(|w| *w == kw)
                    .and_then(|i| words.get(i + 1))
                    .map(|n| {
                        // The name without its generic parameters (`NormalSpec<N = f64>`).
                        let name = n.split('<').next().unwrap_or(n);
                        name.trim_end_matches(['{', '(', ';']).to_string()
                    })
            };
            if let Some(name) = type_after("struct") {
                current = Some(name);
                in_enum = false;
            } else if let Some(name) = type_after("enum") {
                current = Some(name);
                in_enum = true;
            } else if !in_enum
                && t.ends_with(" {")
                && words.len() == 2
                && words[0].chars().next().is_some_and(char::is_uppercase)
            {
                // A `coefficient_struct!` invocation: `VehicleParams {`.
                current = Some(words[0].to_string());
            } else if let (Some(ty), false) = (&current, doc.is_empty()) {
                let name = t.strip_prefix("pub ").unwrap_or(t);
                let field: String = name
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                let rest = name[field.len()..].trim_start();
                if !field.is_empty()
                    && field.chars().next().is_some_and(|c| c.is_ascii_lowercase())
                    && (rest.starts_with(':') || rest.starts_with('='))
                {
                    docs.entry((ty.clone(), field))
                        .or_insert_with(|| doc.join(" "));
                }
            }
            doc.clear();
        }
    }
    docs
}

/// The type a field of `parent` deserializes into, for the tables that
/// hold further keys.
fn child(parent: &str, field: &str, meaning: &str) -> Option<&'static str> {
    Some(match (parent, field) {
        ("Scenario", "simulation") => "SimulationSettings",
        ("Scenario", "model") => "ModelSection",
        ("Scenario", "disturbance") => "ExternalDisturbance",
        ("Scenario", "trajectory") if meaning.starts_with("(helix)") => "Helix",
        ("Scenario", "trajectory") if meaning.starts_with("(line)") => "StraightLine",
        ("Scenario", "trajectory") if meaning.starts_with("(waypoints") => "WaypointSpec",
        ("Scenario", "initial") => "InitialState",
        ("Scenario", "vehicle") => "VehicleSection",
        ("VehicleSection", "torpedo") => "TorpedoParams",
        ("ControllerSection", "schedule") => "ScheduleRow",
        ("Scenario", "controller") => "ControllerSection",
        ("Scenario", "metrics") => "MetricWindows",
        ("Scenario", "actuators") => "Actuators",
        ("Scenario", "sensors") => "Sensors",
        ("Scenario", "current") => "OceanCurrent",
        ("Scenario", "montecarlo") => "Distribution",
        ("ModelSection", "nominal") => "VehicleParams",
        ("ModelSection", "true_factors") => "TrueFactors",
        ("ExternalDisturbance", _) => "ChannelDisturbance",
        ("ChannelDisturbance", "terms") => "SinusoidTerm",
        ("WaypointSpec", "waypoints") => "WaypointEntry",
        ("ControllerSection", "alos") => "PathAutopilotConfig",
        ("SlowVariation", "change") => "FirstOrderChange",
        ("ControllerSection", "gains") => "BacksteppingGains",
        ("ControllerSection", "td") => "TdParams",
        ("ControllerSection", "observer") => "ObserverBandwidths",
        ("ControllerSection", "barrier") => "BarrierBound",
        ("ControllerSection", "smc") => "SmcGains",
        ("ControllerSection", "guidance") => "GuidanceOptions",
        ("Actuators", _) => "ActuatorSpec",
        ("ActuatorSpec", "faults") => "Fault",
        ("Sensors", _) => "SensorSpec",
        ("OceanCurrent", _) => "SlowVariation",
        ("Distribution", "normal") => "NormalSpec",
        _ => return None,
    })
}

/// The private type a table is read through, which holds its read-only
/// keys (`auvtrack_sim::keys::READ_ONLY`).
fn written_form(ty: &str) -> Option<&'static str> {
    (ty == "SimulationSettings").then_some("SimulationText")
}

/// A placeholder's first member (the members share one type).
fn member(component: &str) -> &str {
    match component {
        "<ch>" => "u",
        "<input>" => "tau_u",
        "<state>" => "x",
        "<key>" => "",
        c => c,
    }
}

/// Keys that are serde tags or enum variants, not fields.
const NOT_FIELDS: [&str; 4] = [
    "trajectory.kind",
    "actuators.<input>.faults[i].kind",
    "montecarlo.<key>.uniform",
    "montecarlo.<key>.choice",
];

/// The units in the `[…]` of a doc (escaped `\[…\]` in the source), split
/// at " or "; an interval such as `[0, 1]` is not a unit.
fn bracketed_units(text: &str) -> BTreeSet<String> {
    let text = text.replace("\\[", "[").replace("\\]", "]");
    let mut units = BTreeSet::new();
    let mut rest = text.as_str();
    while let Some(start) = rest.find('[') {
        let Some(len) = rest[start..].find(']') else {
            break;
        };
        let inner = &rest[start + 1..start + len];
        if !inner.contains(',') && !inner.is_empty() && !inner.contains('`') {
            units.extend(inner.split(" or ").map(|u| u.trim().to_string()));
        }
        rest = &rest[start + len + 1..];
    }
    units
}

/// A field doc as the key reference must contain it: without its unit
/// brackets and final full stop, whitespace collapsed, lower case.
fn meaning_core(doc: &str) -> String {
    let mut text = String::new();
    let mut rest = doc;
    while let Some(start) = rest.find("\\[") {
        let Some(len) = rest[start..].find("\\]") else {
            break;
        };
        let inner = &rest[start..start + len + 2];
        text.push_str(&rest[..start]);
        if !bracketed_units(inner).is_empty() {
            text = text.trim_end().to_string();
        } else {
            text.push_str(&inner.replace('\\', ""));
        }
        rest = &rest[start + len + 2..];
    }
    text.push_str(rest);
    normalized(text.trim().trim_end_matches('.'))
}

/// Whitespace collapsed to single spaces, lower case.
fn normalized(text: &str) -> String {
    text.split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .to_lowercase()
}

/// Where `keys` and the field docs `docs` disagree.
fn disagreements(keys: &[KeyDoc], docs: &FieldDocs) -> Vec<String> {
    let mut problems = Vec::new();
    for key in keys {
        if NOT_FIELDS.contains(&key.key) {
            continue;
        }
        let components: Vec<&str> = key.key.split('.').collect();
        let mut ty = "Scenario".to_string();
        let mut inherited: Option<String> = None;
        let mut leaf: Option<String> = None;
        for (i, component) in components.iter().enumerate() {
            let field = member(component.trim_end_matches("[i]"));
            if field.is_empty() {
                continue; // montecarlo.<key>: any key path
            }
            let doc = docs
                .get(&(ty.clone(), field.to_string()))
                .or_else(|| docs.get(&(written_form(&ty)?.to_string(), field.to_string())));
            if i + 1 == components.len() {
                leaf = doc.cloned();
                if leaf.is_none() {
                    problems.push(format!("`{}`: no documented field {ty}.{field}", key.key));
                }
                break;
            }
            if let Some(d) = doc.filter(|d| !bracketed_units(d).is_empty()) {
                inherited = Some(d.clone());
            }
            match child(&ty, field, key.meaning) {
                Some(next) => ty = next.to_string(),
                None => {
                    problems.push(format!("`{}`: {ty}.{field} holds no table", key.key));
                    break;
                }
            }
        }
        let Some(leaf) = leaf else { continue };
        let leaf_units = bracketed_units(&leaf);
        let field_units = if leaf_units.is_empty() {
            inherited
                .as_deref()
                .map(bracketed_units)
                .unwrap_or_default()
        } else {
            leaf_units
        };
        let key_units = bracketed_units(key.unit);
        let agree = if key_units.is_empty() {
            bracketed_units(&leaf).is_empty()
                && (key.unit == "-" || key.unit == "unit of the key" || leaf.contains(key.unit))
        } else {
            key_units == field_units
        };
        if !agree {
            problems.push(format!(
                "`{}`: the key reference says {:?}, the field doc says {leaf:?} (units {field_units:?})",
                key.key, key.unit
            ));
        }
        let core = meaning_core(&leaf);
        if !normalized(key.meaning).contains(&core) {
            problems.push(format!(
                "`{}`: the key reference's meaning {:?} does not say the field doc's {core:?}",
                key.key, key.meaning
            ));
        }
    }
    problems
}

#[test]
fn every_key_doc_states_the_unit_and_the_meaning_of_its_field() {
    let problems = disagreements(KEYS, &field_docs());
    assert!(
        problems.is_empty(),
        "{} key docs disagree with their fields:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

#[test]
fn a_wrong_unit_a_stale_key_or_another_meaning_is_caught() {
    let docs = field_docs();
    let key = |key, unit, meaning| KeyDoc { key, unit, meaning };
    let step = "Controller period h (also the TD and RLESO step)";
    let wrong = [
        key("simulation.step", "[m]", step),
        key("simulation.stepsize", "[s]", step),
        key(
            "current.speed.mean",
            "[rad]",
            "current speed: the constant part",
        ),
        key("sensors.<state>.delay", "[s]", "delay in control periods"),
        key("simulation.step", "[s]", "simulated time T"),
        key("simulation.step", "[s]", "controller period h"),
    ];
    let found = disagreements(&wrong, &docs);
    assert_eq!(found.len(), wrong.len(), "{found:#?}");
    let right = [
        key(
            "current.speed.mean",
            "[m/s]",
            "Current speed: the CONSTANT part",
        ),
        key(
            "simulation.step",
            "[s]",
            "period: controller  period h (also the TD and RLESO step), > 0",
        ),
    ];
    assert!(
        disagreements(&right, &docs).is_empty(),
        "the unit is inherited from current.speed; case, spacing and added context do not matter: {:?}",
        disagreements(&right, &docs)
    );
    assert_eq!(
        meaning_core("Duration T \\[s\\]; samples k = 0 … round(T/h)."),
        "duration t; samples k = 0 … round(t/h)"
    );
    assert_eq!(
        meaning_core("Remaining effectiveness in \\[0, 1\\]"),
        "remaining effectiveness in [0, 1]"
    );
}

#[test]
fn the_parser_reads_the_field_docs_it_checks() {
    let docs = field_docs();
    let get = |t: &str, f: &str| docs.get(&(t.to_string(), f.to_string())).cloned();
    assert_eq!(
        get("SimulationSettings", "step").map(|d| bracketed_units(&d)),
        Some(BTreeSet::from(["s".to_string()]))
    );
    assert!(get("VehicleParams", "m11").unwrap().contains("kg"));
    assert!(get("Fault", "factor").is_some());
    assert_eq!(
        bracketed_units("Amplitude \\[N or N·m\\]"),
        BTreeSet::from(["N".into(), "N·m".into()])
    );
    assert!(bracketed_units("Remaining effectiveness in \\[0, 1\\]").is_empty());
}
