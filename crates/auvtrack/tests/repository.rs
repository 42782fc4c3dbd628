//! The repository's own files: the licence texts the manifests promise, the
//! citation file, and README and book claims that the tests and files back.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn read(file: &str) -> String {
    std::fs::read_to_string(root().join(file)).unwrap_or_else(|e| panic!("{file}: {e}"))
}

#[test]
fn the_licence_texts_of_the_manifests_are_in_the_repository() {
    assert!(read("Cargo.toml").contains("license = \"MIT OR Apache-2.0\""));
    let mit = read("LICENSE-MIT");
    assert!(mit.starts_with("MIT License"), "{mit}");
    assert!(mit.contains("Copyright (c) the auvtrack developers"));
    assert!(mit.contains("THE SOFTWARE IS PROVIDED \"AS IS\""));
    let apache = read("LICENSE-APACHE");
    assert!(apache.contains("Apache License"));
    assert!(apache.contains("Version 2.0, January 2004"));
    assert!(apache.contains("END OF TERMS AND CONDITIONS"));
}

#[test]
fn the_citation_file_names_the_paper_the_remus_sources_and_auvtrack() {
    let cff = read("CITATION.cff");
    for needed in [
        "cff-version: 1.2.0",
        "title: \"auvtrack",
        "10.1177/1729881420909633",
        "Three-dimensional trajectory tracking control of an underactuated autonomous underwater vehicle",
        "International Journal of Advanced Robotic Systems",
        "Python Vehicle Simulator",
        "Fossen",
        "Prestero",
        "license: \"MIT OR Apache-2.0\"",
    ] {
        assert!(cff.contains(needed), "CITATION.cff lacks {needed:?}");
    }
}

/// The README's and the book's claim about the golden test is the tolerance
/// the test uses, and they name no document the repository does not hold.
#[test]
fn the_readme_and_the_book_state_what_the_golden_test_checks() {
    let golden = read("crates/auvtrack-core/tests/golden.rs");
    assert!(golden.contains("1e-9 * reference.abs() + 1e-11"));
    // The one column compared otherwise, which the pages must name.
    assert!(golden.contains("if name == \"psi_d\""));
    for page in ["README.md", "docs/book/src/introduction.md"] {
        let text = read(page);
        assert!(
            text.contains("within 1e-9 × |value| + 1e-11"),
            "{page} states another golden tolerance"
        );
        assert!(
            text.contains("`psi_d` is\n> compared modulo 2π"),
            "{page} does not say psi_d is compared modulo 2π"
        );
        for data in ["adrc_ref.csv", "smc_ref.csv", "metrics.txt"] {
            assert!(
                root()
                    .join("crates/auvtrack-core/tests/data")
                    .join(data)
                    .exists(),
                "{data}"
            );
            assert!(text.contains(data), "{page} does not name {data}");
        }
        for absent in ["spec M.", "~1e-9"] {
            assert!(!text.contains(absent), "{page} cites {absent:?}");
        }
        assert!(
            text.contains("*not available*"),
            "{page} lost the note that the paper's numbers were not available"
        );
    }
}

/// README.md and every page of the book (`docs/book/src`).
fn documentation() -> Vec<(String, String)> {
    let mut pages = vec!["README.md".to_string()];
    let mut folders = vec!["docs/book/src".to_string()];
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(root().join(&folder)).unwrap() {
            let entry = entry.unwrap();
            let name = format!("{folder}/{}", entry.file_name().to_string_lossy());
            if entry.path().is_dir() {
                folders.push(name);
            } else if name.ends_with(".md") {
                pages.push(name);
            }
        }
    }
    pages.sort();
    pages
        .into_iter()
        .map(|p| {
            let text = read(&p);
            (p, text)
        })
        .collect()
}

/// Every repository file the README and the book name in backticks exists.
#[test]
fn every_file_the_readme_and_the_book_name_exists() {
    let mut named = 0;
    for (page, text) in documentation() {
        for span in text.split('`').skip(1).step_by(2) {
            let looks_like_file = [
                "crates/",
                "docs/",
                "scripts/",
                "python/",
                "tests/",
                "scenarios/",
                "examples/",
            ]
            .iter()
            .any(|p| span.starts_with(p))
                && !span.contains(' ')
                && !span.contains('*')
                && !span.contains('<')
                // The built book is made by `mdbook build`, not kept.
                && !span.starts_with("docs/book/book/");
            if looks_like_file {
                named += 1;
                let path = span.trim_end_matches('/');
                assert!(root().join(path).exists(), "{page} names `{span}`, absent");
            }
        }
    }
    assert!(named > 10, "only {named} files found: the scan is broken");
}

/// The CLI page lists every built-in scenario `auvtrack scenario list` has.
#[test]
fn the_cli_page_names_every_builtin_scenario() {
    let page = read("docs/book/src/cli.md");
    let listed: Vec<&str> = page.split('`').skip(1).step_by(2).collect();
    let missing: Vec<&str> = auvtrack_sim::scenario::BUILTIN
        .iter()
        .map(|(name, _)| *name)
        .filter(|name| !listed.contains(name))
        .collect();
    assert!(
        missing.is_empty(),
        "docs/book/src/cli.md does not name the built-in scenarios {missing:?}"
    );
}
