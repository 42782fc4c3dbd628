//! Bad input is a clear error: the catalogue of
//! malformed scenarios in `tests/malformed/`, bad scenario sources, and bad
//! command-line flags.
//!
//! Every file of the catalogue states what it checks in its first line and
//! its expected error as one `# expect: TEXT` line per substring that stderr
//! must contain (the location `FILE:LINE:COLUMN:` and the snippet for TOML
//! errors; the key path, the value and the rule otherwise). For each file,
//! `auvtrack validate FILE` and `auvtrack run FILE` must exit with code 2,
//! print nothing on stdout, name the file and print every expected
//! substring on stderr, and neither panic nor write an output folder.
//!
//! To add a case, drop a `.toml` file with its `# expect:` lines into the
//! folder; the line numbers in expectations count the header lines too.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const CATALOGUE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/malformed");
/// Fewest cases the catalogue must hold.
const MIN_CASES: usize = 30;
const EXPECT: &str = "# expect: ";

fn auvtrack(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_auvtrack"))
        .args(args)
        .current_dir(cwd)
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("the binary runs")
}

/// Exit code 2, nothing on stdout, no panic; returns stderr.
fn bad_input(o: &Output, what: &str) -> String {
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{what}: exit code; stderr:\n{stderr}"
    );
    assert!(
        o.stdout.is_empty(),
        "{what}: stdout must be empty, got {:?}",
        String::from_utf8_lossy(&o.stdout)
    );
    for sign in ["panicked", "RUST_BACKTRACE", "stack backtrace"] {
        assert!(!stderr.contains(sign), "{what}: a panic:\n{stderr}");
    }
    assert!(!stderr.trim().is_empty(), "{what}: says nothing");
    stderr
}

/// (path, expected substrings) of every catalogue file, sorted by name.
fn catalogue() -> Vec<(PathBuf, Vec<String>)> {
    let mut cases: Vec<(PathBuf, Vec<String>)> = std::fs::read_dir(CATALOGUE)
        .expect("the catalogue folder exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|path| {
            let text = std::fs::read_to_string(&path).expect("readable case");
            let expected: Vec<String> = text
                .lines()
                .filter_map(|l| l.strip_prefix(EXPECT))
                .map(str::to_string)
                .collect();
            (path, expected)
        })
        .collect();
    cases.sort();
    cases
}

#[test]
fn every_malformed_scenario_fails_with_its_exact_error() {
    let cases = catalogue();
    assert!(
        cases.len() >= MIN_CASES,
        "the catalogue holds {} cases, at least {MIN_CASES} are required",
        cases.len()
    );
    let tmp = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for (path, expected) in &cases {
        let name = path.file_name().unwrap().to_str().unwrap();
        assert!(!expected.is_empty(), "{name} has no `{EXPECT}` line");
        let file = path.to_str().unwrap();
        let validate = auvtrack(&["validate", file], tmp.path());
        let run = auvtrack(&["run", file, "--no-plots"], tmp.path());
        for (command, o) in [("validate", &validate), ("run", &run)] {
            let stderr = bad_input(o, &format!("{command} {name}"));
            let missing: Vec<&str> = std::iter::once(name)
                .chain(expected.iter().map(String::as_str))
                .filter(|want| !stderr.contains(want))
                .collect();
            if !missing.is_empty() {
                failures.push(format!(
                    "{command} {name}: stderr lacks {missing:?}\n--- stderr:\n{stderr}"
                ));
            }
        }
        assert!(
            !tmp.path().join("runs").exists(),
            "run {name}: an output folder was written for bad input"
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_scenario_that_cannot_be_read_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::write(dir.join("latin1.toml"), b"name = \"caf\xe9\"\n").unwrap();
    std::fs::create_dir(dir.join("folder.toml")).unwrap();
    for (file, words) in [
        (
            "no-such-scenario",
            &["no-such-scenario", "built-in: paper"][..],
        ),
        (
            "missing/paper.toml",
            &["missing/paper.toml", "no scenario file"][..],
        ),
        ("latin1.toml", &["latin1.toml", "cannot read", "UTF-8"][..]),
        ("folder.toml", &["folder.toml", "cannot read"][..]),
    ] {
        for command in ["validate", "run"] {
            let stderr = bad_input(
                &auvtrack(&[command, file], dir),
                &format!("{command} {file}"),
            );
            for w in words {
                assert!(
                    stderr.contains(w),
                    "{command} {file}: lacks {w:?}: {stderr}"
                );
            }
        }
    }
    assert!(!dir.join("runs").exists());
}

#[test]
fn bad_flags_are_exit_code_2() {
    let tmp = tempfile::tempdir().unwrap();
    for (args, words) in [
        (
            &["run", "--controller", "pid"][..],
            &["invalid value 'pid'", "adrc, smc, both"][..],
        ),
        (
            &["run", "--frobnicate"][..],
            &["unexpected argument '--frobnicate'"][..],
        ),
        (
            &["run", "--out"][..],
            &["a value is required for '--out"][..],
        ),
        (
            &["run", "paper", "extra"][..],
            &["unexpected argument 'extra'"][..],
        ),
        (&["validate"][..], &["<FILE>"][..]),
        (
            &["simulate"][..],
            &["unrecognized subcommand 'simulate'"][..],
        ),
        (
            &["scenario", "show", "nope"][..],
            &["no built-in scenario `nope`", "paper"][..],
        ),
        (&[][..], &["Usage"][..]),
    ] {
        let what = format!("auvtrack {}", args.join(" "));
        let stderr = bad_input(&auvtrack(args, tmp.path()), &what);
        for w in words {
            assert!(stderr.contains(w), "{what}: lacks {w:?}: {stderr}");
        }
    }
    assert!(!tmp.path().join("runs").exists());
}
