//! One-way layering inside every crate of the workspace: the graph of
//! `crate::` paths between each crate's top-level modules (unit tests and
//! comments excepted; grouped imports `use crate::{a::X, b}` included) has
//! no cycle, of two modules or of more, and `auvtrack-sim`'s scenario stack
//! and `auvtrack-study`'s workflows are built in their layers. The crates
//! are found under `crates/`, so a new one is covered without a change
//! here; that no crate imports one above it is Cargo's own rule (a
//! dependency cycle does not build).
//!
//! The same scan checks the column vocabulary: outside tests and comments,
//! each recorded column's name is spelled once in the workspace's sources
//! and the Python package, in the column table `auvtrack_core::columns`.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// Module → the modules it names.
type Graph = BTreeMap<String, BTreeSet<String>>;

/// The top-level module a source file belongs to (`None` for the crate
/// root, `lib.rs` or `main.rs`).
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let first = rel.components().next()?.as_os_str().to_str()?;
    let name = first.trim_end_matches(".rs");
    (name != "lib" && name != "main").then(|| name.to_string())
}

/// `text` without its unit tests and its `//` comments.
fn code_of(text: &str) -> String {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    code.lines()
        .map(|line| line.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The leading identifier of `text` (after white space).
fn identifier(text: &str) -> String {
    text.trim_start()
        .chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect()
}

/// The first segment of each item of the brace group that `text` starts
/// with (`{a::X, b, c::{d, e}}` → a, b, c).
fn group_heads(text: &str) -> Vec<String> {
    let mut heads = Vec::new();
    let mut depth = 0;
    let mut item_start = true;
    for (i, c) in text.char_indices() {
        match c {
            '{' => {
                depth += 1;
                if depth == 1 {
                    item_start = true;
                    continue;
                }
            }
            '}' => {
                depth -= 1;
                if depth == 0 {
                    break;
                }
            }
            ',' if depth == 1 => {
                item_start = true;
                continue;
            }
            _ => {}
        }
        if depth == 1 && item_start && !c.is_whitespace() {
            heads.push(identifier(&text[i..]));
            item_start = false;
        }
    }
    heads
}

/// The `crate::x` names used by `text` outside comments and unit tests.
fn uses(text: &str) -> BTreeSet<String> {
    let code = code_of(text);
    let mut out = BTreeSet::new();
    for (i, _) in code.match_indices("crate::") {
        let rest = code[i + "crate::".len()..].trim_start();
        let names = if rest.starts_with('{') {
            group_heads(rest)
        } else {
            vec![identifier(rest)]
        };
        out.extend(
            names.into_iter().filter(|n| {
                n.chars().next().is_some_and(|c| c.is_ascii_lowercase()) && n != "self"
            }),
        );
    }
    out
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).expect("source folder") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The import graph of the crate whose sources are in `src`, between its
/// top-level modules (a `crate::item` re-exported by `lib.rs` is no module
/// and is left out).
fn graph(src: &Path) -> Graph {
    let mut all = Vec::new();
    files(src, &mut all);
    let modules: BTreeSet<String> = all.iter().filter_map(|f| module_of(src, f)).collect();
    let mut graph = Graph::new();
    for file in &all {
        let Some(from) = module_of(src, file) else {
            continue;
        };
        let text = fs::read_to_string(file).expect("readable source");
        let targets = graph.entry(from.clone()).or_default();
        for to in uses(&text) {
            if to != from && modules.contains(&to) {
                targets.insert(to);
            }
        }
    }
    graph
}

/// A cycle of `graph` as the list of its modules (first = last), if any.
fn cycle(graph: &Graph) -> Option<Vec<String>> {
    /// Depth-first search; `path` is the current chain, `done` the modules
    /// whose every descendant was searched.
    fn visit(
        node: &str,
        graph: &Graph,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(start) = path.iter().position(|n| n == node) {
            let mut found = path[start..].to_vec();
            found.push(node.to_string());
            return Some(found);
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            if let Some(found) = visit(next, graph, path, done) {
                return Some(found);
            }
        }
        path.pop();
        done.insert(node.to_string());
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|node| visit(node, graph, &mut Vec::new(), &mut done))
}

fn edge_count(graph: &Graph) -> usize {
    graph.values().map(BTreeSet::len).sum()
}

/// The source folders of the workspace's crates.
fn crates() -> Vec<(String, PathBuf)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut found: Vec<(String, PathBuf)> = fs::read_dir(&root)
        .expect("the crates folder")
        .filter_map(|e| {
            let dir = e.ok()?.path();
            let src = dir.join("src");
            let name = dir.file_name()?.to_string_lossy().into_owned();
            src.is_dir().then_some((name, src))
        })
        .collect();
    found.sort();
    found
}

#[test]
fn every_crates_modules_import_one_way() {
    let crates = crates();
    let names: Vec<&str> = crates.iter().map(|(n, _)| n.as_str()).collect();
    for expected in [
        "auvtrack",
        "auvtrack-core",
        "auvtrack-sim",
        "auvtrack-study",
        "auvtrack-py",
    ] {
        assert!(names.contains(&expected), "{names:?}");
    }
    for (name, src) in &crates {
        let graph = graph(src);
        assert_eq!(cycle(&graph), None, "import cycle in {name}: {graph:?}");
    }
    // The scan finds the imports of the two large crates.
    for name in ["auvtrack-core", "auvtrack-sim"] {
        assert!(edge_count(&graph_of(name)) > 10, "{name}");
    }
}

/// The import graph of the workspace crate `name`.
fn graph_of(name: &str) -> Graph {
    let (_, src) = crates().into_iter().find(|(n, _)| n == name).unwrap();
    graph(&src)
}

/// Check that no module of `layers` (lowest first) imports a module of its
/// own layer or of one above it.
fn assert_layers(graph: &Graph, layers: &[&[&str]]) {
    for (i, lower) in layers.iter().enumerate() {
        for module in *lower {
            for upper in layers[i..].iter().flat_map(|l| l.iter()) {
                assert!(
                    module == upper || !graph[*module].contains(*upper),
                    "{module} imports {upper}, a layer not below it"
                );
            }
        }
    }
}

#[test]
fn sim_modules_are_built_in_layers() {
    // The layers the scenario stack is built in: key paths → scenario →
    // validation → runner → Monte Carlo; none reaches one above it.
    let layers: [&[&str]; 5] = [
        &["keypath"],
        &["scenario"],
        &["validate"],
        &["runner"],
        &["montecarlo"],
    ];
    assert_layers(&graph_of("auvtrack-sim"), &layers);
}

#[test]
fn study_modules_are_built_in_layers() {
    let graph = graph_of("auvtrack-study");
    assert!(
        edge_count(&graph) >= 8,
        "the scan found the imports: {graph:?}"
    );
    // The report page, below the folders, below the figures, below the
    // workflows; no workflow imports another.
    let layers: [&[&str]; 4] = [
        &["report"],
        &["output"],
        &["figures"],
        &["study", "campaign", "tuning"],
    ];
    assert_layers(&graph, &layers);
}

#[test]
fn the_scan_sees_imports_outside_comments_and_tests() {
    let a = uses("use crate::model::State;\n// crate::ignored\n#[cfg(test)]\nuse crate::paper;");
    assert_eq!(a.into_iter().collect::<Vec<_>>(), vec!["model".to_string()]);
    let grouped = uses(
        "use crate::{\n    actuator::Fault, // crate::comment\n    scenario::{Scenario, VehicleKind},\n    Problem,\n    self,\n};",
    );
    assert_eq!(
        grouped.into_iter().collect::<Vec<_>>(),
        vec!["actuator".to_string(), "scenario".to_string()]
    );
}

#[test]
fn the_search_finds_long_cycles_and_passes_chains() {
    let edges = |pairs: &[(&str, &str)]| -> Graph {
        let mut g = Graph::new();
        for (a, b) in pairs {
            g.entry(a.to_string()).or_default().insert(b.to_string());
            g.entry(b.to_string()).or_default();
        }
        g
    };
    let chain = edges(&[("a", "b"), ("b", "c"), ("a", "c")]);
    assert_eq!(cycle(&chain), None);
    let three = edges(&[("a", "b"), ("b", "c"), ("c", "a"), ("c", "d")]);
    assert_eq!(
        cycle(&three),
        Some(["a", "b", "c", "a"].map(String::from).to_vec())
    );
}

/// Rust sources of every crate and the Python package's modules and stubs, as
/// (path, code without unit tests and comments).
fn all_code() -> Vec<(PathBuf, String)> {
    let mut paths = Vec::new();
    for (_, src) in crates() {
        files(&src, &mut paths);
    }
    let python = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../python/auvtrack");
    for entry in fs::read_dir(&python).expect("the Python package") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "py" || e == "pyi") {
            paths.push(path);
        }
    }
    paths
        .into_iter()
        .map(|p| {
            let text = fs::read_to_string(&p).expect("source");
            let code = if p.extension().is_some_and(|e| e == "py" || e == "pyi") {
                let lines = text.lines().map(|l| l.split('#').next().unwrap_or(""));
                lines.collect::<Vec<_>>().join("\n")
            } else {
                code_of(&text)
            };
            (p, code)
        })
        .collect()
}

/// Names spelled outside the table on purpose, with where and why.
const OTHER_QUANTITIES: [(&str, &str); 1] = [(
    "ud",
    // The observation component `ud` is the reference speed Ud = |ṗd|, not
    // the virtual surge control u_d of the column `ud`.
    "tracking_env.rs",
)];

#[test]
fn each_column_name_is_spelled_once_in_the_column_table() {
    let code = all_code();
    assert!(code.len() > 50, "the scan found {} files", code.len());
    // One-letter names (t, x, u, …) are also labels, keys and axis names.
    for column in auvtrack_core::columns::ALL
        .iter()
        .filter(|c| c.name.len() > 1)
    {
        let quoted = [format!("\"{}\"", column.name), format!("'{}'", column.name)];
        let places: Vec<String> = code
            .iter()
            .flat_map(|(path, text)| {
                let hits = quoted
                    .iter()
                    .map(|q| text.matches(q.as_str()).count())
                    .sum();
                std::iter::repeat_n(path.display().to_string(), hits)
            })
            .filter(|path| {
                !OTHER_QUANTITIES
                    .iter()
                    .any(|(name, file)| *name == column.name && path.ends_with(file))
            })
            .collect();
        assert!(
            places.len() == 1 && places[0].ends_with("columns.rs"),
            "column `{}` is spelled in {places:?}",
            column.name
        );
    }
}
