//! A scenario file that writes one key of a table keeps the defaults of
//! the table's other keys: writing any single key of the paper scenario at
//! its default value gives back the paper scenario exactly.

use auvtrack_sim::Scenario;

/// Every leaf of `value` (tables walked, arrays taken whole) with its path.
fn leaves(value: &toml::Value, path: &mut Vec<String>, out: &mut Vec<(Vec<String>, toml::Value)>) {
    match value {
        toml::Value::Table(table) => {
            for (name, child) in table {
                path.push(name.clone());
                leaves(child, path, out);
                path.pop();
            }
        }
        leaf => out.push((path.clone(), leaf.clone())),
    }
}

/// A document holding only `path = value` (and, inside `[trajectory]`,
/// the `kind` it must always name).
fn document(path: &[String], value: &toml::Value) -> String {
    let mut doc = value.clone();
    for (depth, name) in path.iter().enumerate().rev() {
        let mut table = toml::Table::new();
        table.insert(name.clone(), doc);
        if depth == 1 && path[0] == "trajectory" {
            table.insert("kind".into(), "helix".into());
        }
        doc = toml::Value::Table(table);
    }
    toml::to_string(&doc).expect("serializes")
}

#[test]
fn one_key_written_at_its_default_changes_nothing() {
    let paper = Scenario::default();
    let tree = toml::Value::try_from(&paper).expect("serializes");
    let mut all = Vec::new();
    leaves(&tree, &mut Vec::new(), &mut all);
    assert!(all.len() > 50, "only {} leaves", all.len());
    let mut wrong = Vec::new();
    for (path, value) in &all {
        let text = document(path, value);
        match Scenario::from_toml(&text, "test") {
            Ok(s) if s == paper => {}
            Ok(_) => wrong.push(format!("{}: other values changed", path.join("."))),
            Err(e) => wrong.push(format!("{}: {e}", path.join("."))),
        }
    }
    assert!(
        wrong.is_empty(),
        "{} keys:\n{}",
        wrong.len(),
        wrong.join("\n")
    );
}

#[test]
fn a_changed_key_changes_only_itself() {
    let paper = Scenario::default();
    let s = Scenario::from_toml("[initial]\nz = 2.0\n", "test").unwrap();
    let mut want = paper.clone();
    want.initial.z = 2.0;
    assert_eq!(s, want, "u keeps the paper's 0.3 m/s");

    let s = Scenario::from_toml("[disturbance.u]\noffset = 0.0\n", "test").unwrap();
    let mut want = paper.clone();
    want.disturbance.u.offset = 0.0;
    assert_eq!(s, want, "the surge sinusoid stays");

    let s = Scenario::from_toml("[disturbance.q]\nterms = []\n", "test").unwrap();
    let mut want = paper;
    want.disturbance.q.terms.clear();
    assert_eq!(s, want, "a list replaces the list");
}
