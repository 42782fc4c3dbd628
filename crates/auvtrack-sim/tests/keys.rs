//! The scenario-key reference cannot drift from the code:
//!
//! * every leaf key that a scenario serializes to (the paper scenario, a
//!   straight-line and a waypoint scenario) has an entry in
//!   `auvtrack_sim::keys::KEYS` (collected from the scenario's types by
//!   `#[derive(KeyTable)]`, which refuses an undocumented field), and every
//!   entry is such a key, so a serde shape the derive misreads (a rename, a
//!   skipped field, a variant) fails;
//! * the book's key table (`docs/book/src/reference/scenario-keys.md`, the
//!   lines between `<!-- keys:begin -->` and
//!   `<!-- keys:end -->`) is exactly `auvtrack_sim::keys::reference_markdown()`.
//!
//! After changing a key, its unit, meaning (its field's doc comment) or
//! default, regenerate the book's
//! table with
//!
//! ```sh
//! AUVTRACK_BLESS=1 cargo test -p auvtrack-sim --test keys
//! ```
//!
//! which rewrites only the text between the two markers (and then passes).

use std::collections::BTreeSet;

use auvtrack_core::remus100::constants::TorpedoParams;
use auvtrack_core::{StraightLine, Waypoint, WaypointPath};
use auvtrack_sim::Scenario;
use auvtrack_sim::actuator::{ActuatorSpec, Fault};
use auvtrack_sim::keys::{KEYS, READ_ONLY, leaf_keys, reference_markdown};
use auvtrack_sim::montecarlo::{Distribution, NormalSpec};
use auvtrack_sim::scenario::{
    ControllerMode, ScheduleRow, TrajectorySpec, VehicleKind, VehicleSection,
};

const PAGE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../docs/book/src/reference/scenario-keys.md"
);
const BEGIN: &str = "<!-- keys:begin -->\n";
const END: &str = "<!-- keys:end -->";
const BLESS: &str = "AUVTRACK_BLESS";

/// The paper scenario, one with the default straight line, one with a
/// waypoint path and an explicit `h0`, and one with every actuator option
/// and fault kind: between them every key occurs.
fn samples() -> Vec<(&'static str, Scenario)> {
    let line = Scenario {
        trajectory: TrajectorySpec::Line(StraightLine::default()),
        ..Scenario::default()
    };
    let mut waypoints = Scenario {
        trajectory: TrajectorySpec::Waypoints(
            WaypointPath::new(vec![
                Waypoint::new(0.0, 0.0, 0.0, 0.0),
                Waypoint::new(30.0, 30.0, 4.0, 3.0),
                Waypoint::new(60.0, 52.0, 22.0, 6.0),
            ])
            .unwrap(),
        ),
        ..Scenario::default()
    };
    waypoints.controller.td.h0 = Some(0.02);
    let mut actuators = Scenario::default();
    actuators.actuators.tau_u = ActuatorSpec {
        limit: Some(500.0),
        rate_limit: Some(1000.0),
        time_constant: Some(0.1),
        faults: vec![
            Fault::LossOfEffectiveness {
                start: 10.0,
                end: Some(20.0),
                factor: 0.5,
            },
            Fault::Stuck {
                start: 30.0,
                end: None,
                value: 1.0,
            },
            Fault::Bias {
                start: 40.0,
                end: None,
                value: 2.0,
            },
        ],
    };
    let mut montecarlo = Scenario::default();
    for (key, distribution) in [
        ("model.true_factors.m11", Distribution::Uniform([0.9, 1.3])),
        (
            "initial.psi",
            Distribution::Normal(NormalSpec {
                mean: 0.0,
                sd: 0.1,
                min: Some(-0.3),
                max: Some(0.3),
            }),
        ),
        ("simulation.substeps", Distribution::Choice(vec![1.0, 2.0])),
    ] {
        montecarlo
            .montecarlo
            .parameters
            .insert(key.to_string(), distribution);
    }
    let mut remus = Scenario {
        vehicle: VehicleSection {
            kind: VehicleKind::Remus100,
            nominal_speed: 1.2,
            torpedo: TorpedoParams {
                length: 2.0,
                ..TorpedoParams::default()
            },
        },
        ..Scenario::default()
    };
    remus.initial.phi = 0.1;
    remus.initial.p = 0.1;
    remus.initial.delta_r = 0.1;
    remus.initial.delta_s = 0.1;
    remus.initial.n = 100.0;
    remus.controller.kind = ControllerMode::OpenLoop;
    remus.controller.schedule = vec![ScheduleRow {
        t: 0.0,
        tau_u: Some(1.0),
        tau_q: Some(1.0),
        tau_r: Some(1.0),
        delta_r: Some(0.1),
        delta_s: Some(0.1),
        n: Some(1000.0),
    }];
    let mut mission = Scenario::load("remus100-mission").unwrap();
    mission.current.vertical.change = mission.current.speed.change;
    vec![
        ("paper", Scenario::default()),
        (
            "remus100-mission (ALOS, speed-timed path, current changes)",
            mission,
        ),
        ("remus100 open loop (every REMUS and schedule key)", remus),
        ("line", line),
        ("waypoints", waypoints),
        ("montecarlo", montecarlo),
        ("actuators", actuators),
    ]
}

#[test]
fn every_serialized_key_is_documented_and_every_entry_is_used() {
    let documented: BTreeSet<&str> = KEYS.iter().map(|k| k.key.as_str()).collect();
    assert_eq!(documented.len(), KEYS.len(), "KEYS lists a key twice");
    let mut used = BTreeSet::new();
    for (name, scenario) in samples() {
        for (key, value) in leaf_keys(&scenario) {
            assert!(
                documented.contains(key.as_str()),
                "scenario `{name}` serializes `{key}` = {value}, which has no entry in \
                 auvtrack_sim::keys::KEYS: does its type derive `KeyTable`?"
            );
            used.insert(key);
        }
    }
    let stale: Vec<&str> = documented
        .iter()
        .copied()
        .filter(|key| !used.contains(*key) && !READ_ONLY.contains(key))
        .collect();
    assert!(
        stale.is_empty(),
        "KEYS documents keys that no sample scenario serializes (stale, misspelled, \
         or add a sample that sets them): {stale:?}"
    );
}

#[test]
fn every_entry_has_a_unit_and_a_meaning() {
    for entry in KEYS.iter() {
        assert!(!entry.unit.is_empty(), "`{}` has no unit", entry.key);
        assert!(!entry.meaning.is_empty(), "`{}` has no meaning", entry.key);
    }
}

#[test]
fn leaves_are_normalized_patterns_with_toml_values() {
    let leaves = leaf_keys(&Scenario::default());
    let has = |key: &str, value: &str| leaves.iter().any(|(k, v)| k == key && v == value);
    assert!(has("name", "\"paper\""));
    assert!(has("simulation.step", "0.01"));
    assert!(has("trajectory.kind", "\"helix\""));
    assert!(has("trajectory.center", "[0.0, 20.0, 0.0]"));
    assert!(has("disturbance.<ch>.offset", "4.0"));
    assert!(has("disturbance.<ch>.terms[i].kind", "\"cos\""));
    let offsets = leaves
        .iter()
        .filter(|(k, _)| k == "disturbance.<ch>.offset")
        .count();
    assert_eq!(offsets, 5, "one offset per channel");
    assert!(
        leaves.iter().all(|(k, _)| !k.contains("h0")),
        "an omitted h0 is not serialized"
    );
}

#[test]
fn markdown_defaults_come_from_the_serialized_defaults() {
    let table = reference_markdown();
    let row = |key: &str| {
        table
            .lines()
            .find(|line| line.starts_with(&format!("| `{key}` |")))
            .unwrap_or_else(|| panic!("no row for `{key}`"))
            .to_string()
    };
    assert!(row("simulation.step").contains("| `0.01` |"));
    assert!(row("trajectory.kind").contains("| `\"helix\"` |"));
    assert!(row("trajectory.speed").contains("| `1.0` |"));
    assert!(row("trajectory.waypoints[i].t").contains("| required |"));
    assert!(row("controller.td.h0").contains("| = `simulation.step` |"));
    assert!(row("disturbance.<ch>.offset").contains("`u: 10.0, v: 0.0, w: 4.0, q: 0.0, r: 0.0`"));
    assert_eq!(table.lines().count(), KEYS.len() + 2);
}

/// The page's generated section: (text before it, the section, text after it).
fn split_page(page: &str) -> (&str, &str, &str) {
    let start = page
        .find(BEGIN)
        .unwrap_or_else(|| panic!("{PAGE} has no line `{}`", BEGIN.trim_end()))
        + BEGIN.len();
    let len = page[start..]
        .find(END)
        .unwrap_or_else(|| panic!("{PAGE} has no `{END}` after `{}`", BEGIN.trim_end()));
    (
        &page[..start],
        &page[start..start + len],
        &page[start + len..],
    )
}

#[test]
fn book_key_table_is_current() {
    let expected = reference_markdown();
    let page = std::fs::read_to_string(PAGE).unwrap();
    let (before, section, after) = split_page(&page);
    if std::env::var_os(BLESS).is_some_and(|v| v == "1") {
        if section != expected {
            std::fs::write(PAGE, format!("{before}{expected}{after}")).unwrap();
        }
        return;
    }
    if section != expected {
        let first_difference = section
            .lines()
            .zip(expected.lines())
            .position(|(have, want)| have != want)
            .unwrap_or(section.lines().count().min(expected.lines().count()));
        panic!(
            "the key table in docs/book/src/reference/scenario-keys.md (between `<!-- keys:begin -->` and `<!-- keys:end -->`) \
             is out of date; regenerate it with\n\n    \
             {BLESS}=1 cargo test -p auvtrack-sim --test keys\n\n\
             first difference, table line {}:\n  book:      {}\n  generated: {}",
            first_difference + 1,
            section
                .lines()
                .nth(first_difference)
                .unwrap_or("(end of section)"),
            expected
                .lines()
                .nth(first_difference)
                .unwrap_or("(end of table)"),
        );
    }
}
