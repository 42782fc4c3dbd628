//! Mutated scenarios never panic: the resolved TOML of the
//! built-in `paper`, `line` and `waypoints` scenarios, with keys dropped or
//! misspelt, values replaced by strings, booleans, arrays or tables, and
//! NaN, infinite, huge, tiny, negative, zero or scaled numbers injected at
//! random leaves, is either a valid scenario or a clean error:
//!
//! * loading returns `Ok` or `Err` (a panic fails the property);
//! * every error's message is non-empty and names a key in backticks;
//! * a non-finite number injected anywhere is always an error naming the
//!   exact key path;
//! * a single value of the wrong type, if rejected, is rejected at its own
//!   key (or at the key of the array holding it);
//! * a valid mutant, shortened to at most 2 s, runs with both controllers
//!   to its end or to a clean early [`EndReason`], and its metrics are
//!   computed.
//!
//! Case counts: `VALIDATION_CASES` for loading only, `RUN_CASES` for the
//! runs (override either with `PROPTEST_CASES`).

use std::sync::atomic::AtomicBool;

use auvtrack_sim::scenario::BUILTIN;
use auvtrack_sim::{ControllerKind, EndReason, MetricsRecorder, Scenario, ScenarioError, run};
use proptest::prelude::*;
use proptest::sample::Index;
use toml::Value;

const VALIDATION_CASES: u32 = 5000;
const RUN_CASES: u32 = 300;
/// Built-in scenarios mutated (each covers other keys: helix, line, waypoints).
const BASES: [&str; 3] = ["paper", "line", "waypoints"];
/// Longest simulated time of a mutant that is run \[s\].
const RUN_SECONDS: f64 = 2.0;
/// Most plant RK4 steps of a mutant that is run (per controller).
const RUN_STEPS: u64 = 40_000;

/// One step of a key path: a table key or an array index.
#[derive(Clone, Debug, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

/// `a.b[0].c`, the form the scenario errors use.
fn path_text(path: &[Seg]) -> String {
    let mut out = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) if out.is_empty() => out.push_str(k),
            Seg::Key(k) => {
                out.push('.');
                out.push_str(k);
            }
            Seg::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

/// Every node below the root (tables, arrays and leaves), depth first.
fn nodes(value: &Value, prefix: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    let children: Vec<(Seg, &Value)> = match value {
        Value::Table(t) => t.iter().map(|(k, v)| (Seg::Key(k.clone()), v)).collect(),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .map(|(i, v)| (Seg::Index(i), v))
            .collect(),
        _ => return,
    };
    for (seg, child) in children {
        prefix.push(seg);
        out.push(prefix.clone());
        nodes(child, prefix, out);
        prefix.pop();
    }
}

/// Key paths of the NaN and infinite floats below `value`.
fn non_finite_paths(value: &Value, prefix: &mut Vec<Seg>, out: &mut Vec<String>) {
    match value {
        Value::Float(x) if !x.is_finite() => out.push(path_text(prefix)),
        Value::Table(t) => {
            for (k, v) in t {
                prefix.push(Seg::Key(k.clone()));
                non_finite_paths(v, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                prefix.push(Seg::Index(i));
                non_finite_paths(v, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn get_mut<'a>(root: &'a mut Value, path: &[Seg]) -> Option<&'a mut Value> {
    path.iter().try_fold(root, |v, seg| match (seg, v) {
        (Seg::Key(k), Value::Table(t)) => t.get_mut(k),
        (Seg::Index(i), Value::Array(a)) => a.get_mut(*i),
        _ => None,
    })
}

/// The mutated scenarios' sources: the resolved TOML of each base.
fn bases() -> Vec<(String, Value)> {
    BASES
        .iter()
        .filter(|name| BUILTIN.iter().any(|(n, _)| n == *name))
        .map(|name| {
            let scenario = Scenario::load(name).expect("built-in scenarios are valid");
            let value: Value = toml::from_str(&scenario.to_toml()).expect("resolved TOML parses");
            ((*name).to_string(), value)
        })
        .collect()
}

/// What is done at one node.
#[derive(Clone, Debug)]
enum Mutation {
    /// Remove the key (or array element).
    Drop,
    /// Rename the key by appending a character (an unknown key).
    Misspell(char),
    /// Replace by a value of another type.
    Replace(Value),
    /// Replace a number by a special or extreme number.
    Number(f64),
    /// Replace a number by an integer.
    Integer(i64),
    /// Multiply a number by a factor.
    Scale(f64),
}

fn special_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(1e308),
        Just(-1e308),
        Just(1e-308),
        Just(1e12),
        Just(-1.0),
        -1e6..1e6,
    ]
}

fn other_type() -> impl Strategy<Value = Value> {
    prop_oneof![
        "[a-z]{0,6}".prop_map(Value::String),
        any::<bool>().prop_map(Value::Boolean),
        Just(Value::Array(vec![])),
        Just(Value::Array(vec![
            Value::Float(1.0),
            Value::String("x".into())
        ])),
        Just(Value::Table(toml::Table::new())),
        Just(Value::String("nan".into())),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        2 => Just(Mutation::Drop),
        1 => proptest::char::range('a', 'z').prop_map(Mutation::Misspell),
        3 => other_type().prop_map(Mutation::Replace),
        4 => special_number().prop_map(Mutation::Number),
        1 => prop_oneof![Just(0i64), Just(-1), Just(1), Just(i64::MAX), Just(i64::MIN), Just(4_294_967_296)]
            .prop_map(Mutation::Integer),
        3 => prop_oneof![Just(-1.0), Just(0.5), Just(2.0), Just(10.0), Just(0.01), 0.0..3.0]
            .prop_map(Mutation::Scale),
    ]
}

/// Apply `m` at `path`; false when it does not apply there (then nothing changed).
fn apply(root: &mut Value, path: &[Seg], m: &Mutation) -> bool {
    let Some((last, parent_path)) = path.split_last() else {
        return false;
    };
    match m {
        Mutation::Drop | Mutation::Misspell(_) => {
            let Some(parent) = get_mut(root, parent_path) else {
                return false;
            };
            match (parent, last) {
                (Value::Table(t), Seg::Key(k)) => match t.remove(k) {
                    Some(v) => {
                        if let Mutation::Misspell(c) = m {
                            t.insert(format!("{k}{c}"), v);
                        }
                        true
                    }
                    None => false,
                },
                (Value::Array(a), Seg::Index(i)) if matches!(m, Mutation::Drop) && *i < a.len() => {
                    a.remove(*i);
                    true
                }
                _ => false,
            }
        }
        Mutation::Replace(new) => get_mut(root, path).map(|v| *v = new.clone()).is_some(),
        Mutation::Number(x) => replace_number(root, path, |_| Value::Float(*x)),
        Mutation::Integer(i) => replace_number(root, path, |_| Value::Integer(*i)),
        Mutation::Scale(f) => replace_number(root, path, |old| match old {
            Value::Integer(i) => Value::Integer((*i as f64 * f).round() as i64),
            Value::Float(x) => Value::Float(x * f),
            other => other.clone(),
        }),
    }
}

fn replace_number(root: &mut Value, path: &[Seg], new: impl Fn(&Value) -> Value) -> bool {
    match get_mut(root, path) {
        Some(v @ (Value::Float(_) | Value::Integer(_))) => {
            *v = new(v);
            true
        }
        _ => false,
    }
}

/// A mutant: which base, the mutations applied (with their paths), and the
/// resulting file.
#[derive(Debug)]
struct Mutant {
    base: String,
    applied: Vec<(String, Mutation)>,
    /// Key paths of the NaN and infinite numbers the file holds.
    non_finite: Vec<String>,
    text: String,
}

/// Mutations that often keep a scenario valid, so that it is run: drops,
/// scaled numbers and moderate numbers.
fn gentle_mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        1 => Just(Mutation::Drop),
        3 => prop_oneof![Just(-1.0), Just(0.5), Just(2.0), Just(10.0), Just(100.0), 0.0..3.0]
            .prop_map(Mutation::Scale),
        1 => prop_oneof![Just(0.0), Just(1e3), Just(1e6), -10.0..10.0].prop_map(Mutation::Number),
    ]
}

fn mutant() -> impl Strategy<Value = Mutant> {
    mutant_with(mutation())
}

fn mutant_with(mutation: impl Strategy<Value = Mutation>) -> impl Strategy<Value = Mutant> {
    let bases = bases();
    let count = bases.len();
    (
        0..count,
        proptest::collection::vec((any::<Index>(), mutation), 1..=3),
    )
        .prop_map(move |(b, steps)| {
            let (base, mut value) = bases[b].clone();
            let mut applied = Vec::new();
            for (at, m) in steps {
                // Nodes are listed afresh: an earlier mutation may have moved them.
                let mut all = Vec::new();
                nodes(&value, &mut Vec::new(), &mut all);
                let path = &all[at.index(all.len())];
                if apply(&mut value, path, &m) {
                    applied.push((path_text(path), m));
                }
            }
            let text = toml::to_string(&value).expect("a TOML value serializes");
            let mut non_finite = Vec::new();
            non_finite_paths(&value, &mut Vec::new(), &mut non_finite);
            Mutant {
                base,
                applied,
                non_finite,
                text,
            }
        })
}

/// The checks on loading a mutant; returns the scenario when it is valid.
fn load_checked(m: &Mutant) -> Result<Option<Scenario>, TestCaseError> {
    let loaded = Scenario::from_toml(&m.text, "mutant.toml");
    let err = match loaded {
        Ok(s) => {
            prop_assert!(
                m.non_finite.is_empty(),
                "non-finite numbers at {:?} were accepted (base {}):\n{}",
                m.non_finite,
                m.base,
                m.text
            );
            return Ok(Some(s));
        }
        Err(e) => e,
    };
    let message = err.to_string();
    prop_assert!(!message.trim().is_empty(), "empty error message");
    prop_assert!(
        message.contains("mutant.toml"),
        "the error does not name the file: {message}"
    );
    prop_assert!(
        message.contains('`'),
        "the error names no key: {message}\n{}",
        m.text
    );
    // Once the file has parsed, every non-finite number is reported at its
    // exact key path.
    if matches!(err, ScenarioError::Invalid { .. }) {
        for path in &m.non_finite {
            prop_assert!(
                message.contains(&format!("`{path}`")),
                "non-finite `{path}` not named: {message}"
            );
        }
    }
    // A single value of the wrong type is rejected at its own key.
    if let ([(path, Mutation::Replace(_))], ScenarioError::Syntax(e)) = (m.applied.as_slice(), &err)
    {
        let key = e.key.clone().unwrap_or_default();
        prop_assert!(
            !key.is_empty() && (path.starts_with(&key) || key.starts_with(path.as_str())),
            "replacing `{path}` was reported at `{key}`: {message}"
        );
    }
    Ok(None)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: VALIDATION_CASES,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn mutated_scenarios_load_or_fail_cleanly(m in mutant()) {
        load_checked(&m)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: RUN_CASES,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn valid_mutants_run_to_a_clean_end(m in mutant_with(gentle_mutation())) {
        let Some(mut scenario) = load_checked(&m)? else {
            return Ok(());
        };
        // Shorten the run; keep the metric windows inside it.
        let sim = &mut scenario.simulation;
        sim.duration = sim.duration.min(RUN_SECONDS);
        let duration = sim.duration;
        for window in [&mut scenario.metrics.steady_after, &mut scenario.metrics.observer_after] {
            *window = window.min(duration / 2.0);
        }
        if scenario.validate().is_err() {
            // Shortening broke a rule that spans the run (e.g. step > duration).
            return Ok(());
        }
        let steps = scenario.simulation.last_sample() * u64::from(scenario.simulation.substeps);
        prop_assume!(steps <= RUN_STEPS);
        for kind in ControllerKind::BOTH {
            let mut metrics = MetricsRecorder::for_scenario(&scenario);
            let outcome = run(&scenario, kind, &mut [&mut metrics], &AtomicBool::new(false));
            let outcome = match outcome {
                Ok(o) => o,
                Err(e) => return Err(TestCaseError::fail(format!("{kind:?}: {e}\n{}", m.text))),
            };
            // Samples run k = 0 … round(T/h): up to half a step beyond T.
            let last = scenario.simulation.step * scenario.simulation.last_sample() as f64;
            prop_assert!(outcome.end_time <= last * (1.0 + 1e-12), "{} > {last}", outcome.end_time);
            prop_assert!(last <= duration + scenario.simulation.step / 2.0 + 1e-9);
            prop_assert!(outcome.end != EndReason::Interrupted);
            if outcome.end == EndReason::Finished {
                prop_assert_eq!(outcome.samples, scenario.simulation.last_sample() + 1);
            } else {
                prop_assert!(!outcome.detail.is_empty(), "{:?} without a detail", outcome.end);
                prop_assert!(outcome.detail.contains("t = "), "no time: {}", outcome.detail);
            }
            let _ = metrics.metrics();
        }
    }
}

#[test]
fn the_mutation_machinery_reaches_every_key() {
    // Each base yields nodes down to the leaves, and the paths print as the
    // scenario errors print them.
    let bases = bases();
    assert_eq!(
        bases.len(),
        BASES.len(),
        "every base is a built-in scenario"
    );
    let mut all = Vec::new();
    for (_, value) in &bases {
        nodes(value, &mut Vec::new(), &mut all);
    }
    let texts: Vec<String> = all.iter().map(|p| path_text(p)).collect();
    for key in [
        "controller.gains.k1",
        "disturbance.u.terms[0].omega",
        "trajectory.waypoints[1].x",
        "trajectory.center[2]",
        "trajectory.speed",
    ] {
        assert!(texts.iter().any(|t| t == key), "no node `{key}`");
    }
}
