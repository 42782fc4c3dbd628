//! One-way layering of the crate's top-level modules: no two of them name
//! each other through `crate::` paths (unit tests and comments excepted).

use std::collections::BTreeSet;
use std::fs;
use std::path::Path;

/// The top-level module a source file belongs to (`None` for `lib.rs`).
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let first = rel.components().next()?.as_os_str().to_str()?;
    let name = first.trim_end_matches(".rs");
    (name != "lib").then(|| name.to_string())
}

/// The `crate::x` module names used by `text` outside comments and unit tests.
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

fn files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in fs::read_dir(dir).expect("source folder") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn no_two_top_level_modules_reach_each_other() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut all = Vec::new();
    files(&src, &mut all);
    let mut edges = BTreeSet::new();
    for file in &all {
        let Some(from) = module_of(&src, file) else {
            continue;
        };
        let text = fs::read_to_string(file).expect("readable source");
        for to in uses(&text) {
            if to != from {
                edges.insert((from.clone(), to));
            }
        }
    }
    assert!(edges.len() > 10, "the scan found the imports: {edges:?}");
    let both: Vec<_> = edges
        .iter()
        .filter(|(a, b)| a < b && edges.contains(&(b.clone(), a.clone())))
        .collect();
    assert!(
        both.is_empty(),
        "modules reaching each other both ways: {both:?}"
    );
}

#[test]
fn the_scan_sees_a_circle() {
    let a = uses("use crate::model::State;\n// crate::ignored\n#[cfg(test)]\nuse crate::paper;");
    assert_eq!(a.into_iter().collect::<Vec<_>>(), vec!["model".to_string()]);
}
