//! The repository's own files: the licence texts the manifests promise, the
//! citation file, and README claims that the tests and files back.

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

/// The README's claim about the golden test is the tolerance the test uses,
/// and it names no document the repository does not hold.
#[test]
fn the_readme_states_what_the_golden_test_checks() {
    let readme = read("README.md");
    let golden = read("crates/auvtrack-core/tests/golden.rs");
    assert!(golden.contains("1e-9 * reference.abs() + 1e-11"));
    assert!(
        readme.contains("within 1e-9 × |value| + 1e-11"),
        "README states another golden tolerance"
    );
    for data in ["adrc_ref.csv", "smc_ref.csv", "metrics.txt"] {
        assert!(
            root()
                .join("crates/auvtrack-core/tests/data")
                .join(data)
                .exists(),
            "{data}"
        );
        assert!(readme.contains(data), "README does not name {data}");
    }
    for absent in ["spec M.", "~1e-9"] {
        assert!(!readme.contains(absent), "README cites {absent:?}");
    }
}

/// Every repository file the README names in backticks exists.
#[test]
fn every_file_the_readme_names_exists() {
    let readme = read("README.md");
    let mut named = 0;
    for span in readme.split('`').skip(1).step_by(2) {
        let looks_like_file = [
            "crates/",
            "docs/",
            "scripts/",
            "python/",
            "tests/",
            "scenarios/",
        ]
        .iter()
        .any(|p| span.starts_with(p))
            && !span.contains(' ')
            && !span.contains('*')
            && !span.contains('<');
        if looks_like_file {
            named += 1;
            let path = span.trim_end_matches('/');
            assert!(root().join(path).exists(), "README names `{span}`, absent");
        }
    }
    assert!(named > 10, "only {named} files found: the scan is broken");
}
