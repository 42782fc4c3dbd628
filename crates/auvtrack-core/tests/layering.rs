//! One-way layering of the top-level modules of `auvtrack-core`,
//! `auvtrack-sim` and `auvtrack-study`: the graph of `crate::` paths between them (unit tests
//! and comments excepted) has no cycle, of two modules or of more. Both
//! crates are scanned here, from their source folders, so the rule and its
//! scanner exist once.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// Module → the modules it names.
type Graph = BTreeMap<String, BTreeSet<String>>;

/// The top-level module a source file belongs to (`None` for `lib.rs`).
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let first = rel.components().next()?.as_os_str().to_str()?;
    let name = first.trim_end_matches(".rs");
    (name != "lib").then(|| name.to_string())
}

/// The `crate::x` names used by `text` outside comments and unit tests.
fn uses(text: &str) -> BTreeSet<String> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    let mut out = BTreeSet::new();
    for line in code.lines() {
        let line = line.split("//").next().unwrap_or("");
        for (i, _) in line.match_indices("crate::") {
            let rest = &line[i + "crate::".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_lowercase() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.insert(name);
            }
        }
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

fn crate_src(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(name)
        .join("src")
}

/// The import graph of crate `name`, checked to be found and acyclic.
fn acyclic_graph(name: &str) -> Graph {
    let graph = graph(&crate_src(name));
    assert!(
        edge_count(&graph) > 10,
        "the scan found the imports: {graph:?}"
    );
    assert_eq!(cycle(&graph), None, "import cycle in {name}");
    graph
}

#[test]
fn core_modules_import_one_way() {
    acyclic_graph("auvtrack-core");
}

#[test]
fn sim_modules_import_one_way() {
    let graph = acyclic_graph("auvtrack-sim");
    // The layers the scenario stack is built in: key paths → scenario →
    // validation → runner → Monte Carlo; none reaches one above it.
    let order = ["keypath", "scenario", "validate", "runner", "montecarlo"];
    for (i, lower) in order.iter().enumerate() {
        for upper in &order[i + 1..] {
            assert!(
                !graph[*lower].contains(*upper),
                "{lower} imports {upper}, a layer above it"
            );
        }
    }
}

#[test]
fn study_modules_import_one_way() {
    let graph = graph(&crate_src("auvtrack-study"));
    assert!(
        edge_count(&graph) >= 8,
        "the scan found the imports: {graph:?}"
    );
    assert_eq!(cycle(&graph), None, "import cycle in auvtrack-study");
    // The report page, below the folders, below the figures, below the
    // workflows; no workflow imports another.
    let layers: [&[&str]; 4] = [
        &["report"],
        &["output"],
        &["figures"],
        &["study", "campaign", "tuning"],
    ];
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
fn the_scan_sees_imports_outside_comments_and_tests() {
    let a = uses("use crate::model::State;\n// crate::ignored\n#[cfg(test)]\nuse crate::paper;");
    assert_eq!(a.into_iter().collect::<Vec<_>>(), vec!["model".to_string()]);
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
