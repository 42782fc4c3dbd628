//! What a new user meets in a first afternoon: scenario files named after
//! themselves, output folders that are not silently taken over, angles in
//! radians, "did you mean" for names, guarded disk use.

mod support;

use std::path::Path;
use std::process::Output;

use support::{auvtrack, json};

/// A short run (1 s) so each test stays quick in a debug build.
const SHORT: &str =
    "[simulation]\nduration = 1.0\n[metrics]\nsteady_after = 0.5\nobserver_after = 0.5\n";

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Exit code 0; returns stdout.
fn succeeded(o: &Output) -> String {
    assert_eq!(o.status.code(), Some(0), "{}", stderr(o));
    stdout(o)
}

/// Exit code 2 (bad input); returns stderr.
fn refused(o: &Output) -> String {
    assert_eq!(o.status.code(), Some(2), "{}", stderr(o));
    stderr(o)
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn a_file_without_name_is_named_after_itself_and_runs_into_its_own_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let stiff = write(
        tmp.path(),
        "stiff.toml",
        &format!("[controller.observer]\nu = 20.0\n{SHORT}"),
    );
    let o = auvtrack(&["run", &stiff, "--no-plots", "--quiet"], tmp.path());
    succeeded(&o);
    assert!(tmp.path().join("runs/stiff/manifest.json").exists());
    assert!(
        !tmp.path().join("runs/paper").exists(),
        "runs/paper untouched"
    );
    let manifest = json(&tmp.path().join("runs/stiff/manifest.json"));
    assert_eq!(manifest["scenario"], "stiff");
    let resolved = std::fs::read_to_string(tmp.path().join("runs/stiff/scenario.toml")).unwrap();
    assert!(resolved.contains("name = \"stiff\""), "{resolved}");
    assert!(resolved.contains("`paper`"), "says it derives from paper");
}

#[test]
fn an_empty_file_validates_as_its_stem() {
    let tmp = tempfile::tempdir().unwrap();
    let empty = write(tmp.path(), "empty.toml", "");
    let out = succeeded(&auvtrack(&["validate", &empty], tmp.path()));
    assert!(out.contains("valid scenario `empty`"), "{out}");
}

#[test]
fn a_line_scenario_does_not_inherit_the_helix_description() {
    let tmp = tempfile::tempdir().unwrap();
    let line = write(
        tmp.path(),
        "myline.toml",
        &format!(
            "name = \"myline\"\n[trajectory]\nkind = \"line\"\nheading = 0.5\n\
             [initial]\nx = 0.0\ny = 0.0\nz = 0.0\n{SHORT}"
        ),
    );
    let o = auvtrack(&["run", &line, "--no-plots", "--quiet"], tmp.path());
    succeeded(&o);
    let resolved = std::fs::read_to_string(tmp.path().join("runs/myline/scenario.toml")).unwrap();
    let description = resolved
        .lines()
        .find(|l| l.starts_with("description"))
        .unwrap();
    assert!(!description.contains("helix"), "{description}");
    assert!(description.contains("myline.toml"), "{description}");
}

#[test]
fn a_folder_of_another_scenario_is_not_replaced_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    let first = write(tmp.path(), "first.toml", SHORT);
    let second = write(tmp.path(), "second.toml", SHORT);
    let run = |file: &str, force: bool| {
        let mut args = vec!["run", file, "--out", "study", "--no-plots", "--quiet"];
        if force {
            args.push("--force");
        }
        auvtrack(&args, tmp.path())
    };
    assert_eq!(run(&first, false).status.code(), Some(0));
    let o = run(&second, false);
    refused(&o);
    let message = stderr(&o);
    assert!(
        message.contains("scenario `first`") && message.contains("--force"),
        "{message}"
    );
    assert_eq!(
        json(&tmp.path().join("study/manifest.json"))["scenario"],
        "first",
        "the other study is untouched"
    );
    // The same scenario, edited, replaces its own folder.
    write(
        tmp.path(),
        "first.toml",
        &format!("[initial]\nz = 1.5\n{SHORT}"),
    );
    assert_eq!(run(&first, false).status.code(), Some(0));
    // --force replaces the other scenario's folder.
    let o = run(&second, true);
    succeeded(&o);
    assert_eq!(
        json(&tmp.path().join("study/manifest.json"))["scenario"],
        "second"
    );
}

#[test]
fn misspelt_scenario_names_get_a_suggestion() {
    let tmp = tempfile::tempdir().unwrap();
    for args in [&["run", "papr"][..], &["scenario", "show", "papr"]] {
        let o = auvtrack(args, tmp.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            stderr(&o).contains("did you mean `paper`?"),
            "{args:?}: {}",
            stderr(&o)
        );
    }
}

/// A 2-s campaign file with `entry` in its `[montecarlo]` table.
fn campaign(dir: &Path, file: &str, entry: &str) -> String {
    write(
        dir,
        file,
        &format!(
            "[simulation]\nduration = 2.0\n[metrics]\nsteady_after = 1.0\nobserver_after = 0.5\n\
             [montecarlo]\n{entry}\n"
        ),
    )
}

#[test]
fn an_unknown_campaign_key_is_said_once_with_a_suggestion() {
    let tmp = tempfile::tempdir().unwrap();
    let file = campaign(
        tmp.path(),
        "k9.toml",
        r#""controller.gains.k9" = { uniform = [0.2, 0.4] }"#,
    );
    let message = refused(&auvtrack(&["validate", &file], tmp.path()));
    assert!(
        message.contains("`controller.gains.k9` does not exist: did you mean `k"),
        "{message}"
    );
    assert_eq!(
        message.matches("controller.gains.k9").count(),
        2,
        "the entry and its reason, nothing repeated: {message}"
    );
    assert!(!message.contains("support includes"), "{message}");
}

#[test]
fn an_unquoted_dotted_campaign_key_is_told_to_be_quoted() {
    let tmp = tempfile::tempdir().unwrap();
    let file = campaign(
        tmp.path(),
        "dotted.toml",
        "controller.gains.k1 = { uniform = [0.2, 0.4] }",
    );
    let message = refused(&auvtrack(&["validate", &file], tmp.path()));
    assert!(
        message.contains("must be quoted")
            && message.contains(r#"`"controller.gains.k1" = { … }`"#),
        "{message}"
    );
}

#[test]
fn a_phase_drawn_over_a_full_turn_is_valid_but_degrees_are_not() {
    let tmp = tempfile::tempdir().unwrap();
    let ok = campaign(
        tmp.path(),
        "phase.toml",
        r#""disturbance.u.terms[0].phase" = { uniform = [0.0, 6.283185307179586] }"#,
    );
    succeeded(&auvtrack(&["validate", &ok], tmp.path()));
    let degrees = campaign(
        tmp.path(),
        "degrees.toml",
        r#""disturbance.u.terms[0].phase" = { uniform = [0.0, 360.0] }"#,
    );
    let message = refused(&auvtrack(&["validate", &degrees], tmp.path()));
    assert!(message.contains("radians"), "{message}");
}

#[test]
fn merging_a_folder_twice_lists_the_runs_shortened() {
    let tmp = tempfile::tempdir().unwrap();
    let file = campaign(
        tmp.path(),
        "twice.toml",
        r#""model.true_factors.m11" = { uniform = [0.9, 1.1] }"#,
    );
    let o = auvtrack(
        &[
            "mc",
            &file,
            "--runs",
            "12",
            "--seed",
            "1",
            "--out",
            "whole",
            "--no-plots",
            "--quiet",
        ],
        tmp.path(),
    );
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    let o = auvtrack(
        &["mc", "merge", "--out", "merged", "whole", "whole"],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    let message = stderr(&o);
    assert!(message.contains("(12 in all"), "{message}");
    assert!(
        message.matches("run ").count() <= 4,
        "shortened, not every run: {message}"
    );
}

#[test]
fn a_run_that_would_fill_the_disk_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let huge = write(tmp.path(), "huge.toml", "[simulation]\nduration = 1e7\n");
    let o = auvtrack(&["run", &huge, "--no-plots"], tmp.path());
    refused(&o);
    let message = stderr(&o);
    assert!(
        message.contains("about 184.0 GB")
            && message.contains("`simulation.decimation`")
            && message.contains("--allow-large"),
        "{message}"
    );
    assert!(!tmp.path().join("runs").exists(), "nothing written");
    // One controller writes half as much.
    let o = auvtrack(&["run", &huge, "--controller", "adrc"], tmp.path());
    assert!(stderr(&o).contains("about 92.0 GB"), "{}", stderr(&o));
    // `validate` accepts it but says so.
    let o = auvtrack(&["validate", &huge], tmp.path());
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).contains("refuses"), "{}", stdout(&o));
}

#[test]
fn kept_campaign_traces_that_would_fill_the_disk_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let file = write(
        tmp.path(),
        "long-mc.toml",
        "[simulation]\nduration = 1e6\n[montecarlo]\n\
         \"model.true_factors.m11\" = { uniform = [0.9, 1.1] }\n",
    );
    let run = |keep: &str| {
        auvtrack(
            &[
                "mc",
                &file,
                "--runs",
                "4",
                "--seed",
                "1",
                "--keep-traces",
                keep,
                "--out",
                "mc",
                "--no-plots",
                "--quiet",
            ],
            tmp.path(),
        )
    };
    let o = run("3");
    refused(&o);
    // 3 runs × 2 controllers × 10⁷ rows × 46 columns × 20 bytes, and
    // 4 × 2 rows of 10⁶ |e|/kb values.
    assert!(
        stderr(&o).contains("about 55.4 GB") && stderr(&o).contains("campaign tables: 0.2 GB"),
        "{}",
        stderr(&o)
    );
    assert!(!tmp.path().join("mc").exists(), "nothing written");
    // Without kept traces, many long runs fill the disk with their tables.
    let o = auvtrack(
        &[
            "mc", &file, "--runs", "20000", "--seed", "1", "--out", "mc", "--quiet",
        ],
        tmp.path(),
    );
    refused(&o);
    assert!(
        stderr(&o).contains("campaign tables: 800.0 GB"),
        "{}",
        stderr(&o)
    );
    assert!(!tmp.path().join("mc").exists(), "nothing written");
}

/// A campaign that draws its duration is estimated at its longest draw,
/// not at the base scenario's duration.
#[test]
fn drawn_durations_count_at_their_longest_in_the_disk_estimate() {
    let tmp = tempfile::tempdir().unwrap();
    let file = write(
        tmp.path(),
        "drawn-mc.toml",
        "[simulation]\nduration = 3.0\n[metrics]\nsteady_after = 1.0\nobserver_after = 1.0\n\
         [controller.barrier]\non_loss = \"quadratic\"\n[montecarlo]\n\
         \"simulation.duration\" = { uniform = [5e5, 9e5] }\n",
    );
    let o = auvtrack(
        &[
            "mc",
            &file,
            "--runs",
            "2",
            "--seed",
            "1",
            "--keep-traces",
            "2",
            "--out",
            "mc",
            "--no-plots",
            "--quiet",
        ],
        tmp.path(),
    );
    refused(&o);
    // 2 runs × 2 controllers × (9·10⁷ / 10 + 2) rows × 46 columns × 20
    // bytes (33.1 GB) and 2 × 2 rows of 9·10⁵ |e|/kb values (0.1 GB).
    assert!(
        stderr(&o).contains("about 33.2 GB") && stderr(&o).contains("9000002 rows"),
        "{}",
        stderr(&o)
    );
    assert!(!tmp.path().join("mc").exists(), "nothing written");
}

/// The square of 50-m legs, 50 s per leg, back to its start.
const BOX: &str = r#"
[simulation]
duration = 200.0
[trajectory]
kind = "waypoints"
waypoints = [
    { t = 0.0, x = 0.0, y = 0.0, z = 0.0 },
    { t = 50.0, x = 50.0, y = 0.0, z = 0.0 },
    { t = 100.0, x = 50.0, y = 50.0, z = 0.0 },
    { t = 150.0, x = 0.0, y = 50.0, z = 0.0 },
    { t = 200.0, x = 0.0, y = 0.0, z = 0.0 },
]
"#;

/// Smallest and largest of the recorded `xd` and `yd` of `csv`.
fn reference_range(csv: &Path) -> (f64, f64) {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (xd, yd) = (column("xd"), column("yd"));
    let mut range = (f64::INFINITY, f64::NEG_INFINITY);
    for line in lines {
        let fields: Vec<f64> = line.split(',').map(|f| f.parse().unwrap()).collect();
        for v in [fields[xd], fields[yd]] {
            range = (range.0.min(v), range.1.max(v));
        }
    }
    range
}

#[test]
fn a_box_path_stays_near_its_box_by_default() {
    let tmp = tempfile::tempdir().unwrap();
    let file = write(tmp.path(), "box.toml", BOX);
    let o = auvtrack(
        &[
            "run",
            &file,
            "--no-plots",
            "--quiet",
            "--controller",
            "adrc",
        ],
        tmp.path(),
    );
    succeeded(&o);
    let (lo, hi) = reference_range(&tmp.path().join("runs/box/adrc.csv"));
    // At most 10 % of the 50-m legs outside [0, 50] m.
    assert!(lo >= -5.0 && hi <= 55.0, "xd, yd in [{lo}, {hi}]");
    let resolved = std::fs::read_to_string(tmp.path().join("runs/box/scenario.toml")).unwrap();
    assert!(
        resolved.contains("interpolation = \"bounded_hermite\""),
        "{resolved}"
    );

    // The cubic spline of before is still there, and overshoots.
    let natural = write(
        tmp.path(),
        "box-natural.toml",
        &BOX.replace(
            "kind = \"waypoints\"",
            "kind = \"waypoints\"\ninterpolation = \"natural_spline\"",
        ),
    );
    let o = auvtrack(
        &[
            "run",
            &natural,
            "--no-plots",
            "--quiet",
            "--controller",
            "adrc",
        ],
        tmp.path(),
    );
    succeeded(&o);
    let (lo, hi) = reference_range(&tmp.path().join("runs/box-natural/adrc.csv"));
    assert!(lo < -6.0 && hi > 58.0, "xd, yd in [{lo}, {hi}]");
}

#[test]
fn the_readme_installs_the_program_and_the_book_names_the_shard_folders() {
    let page = |file: &str| {
        std::fs::read_to_string(format!("{}/../../{file}", env!("CARGO_MANIFEST_DIR")))
            .unwrap_or_else(|e| panic!("{file}: {e}"))
    };
    let readme = page("README.md");
    for needle in [
        "cargo install --path crates/auvtrack",
        "cargo run --release --",
    ] {
        assert!(readme.contains(needle), "README.md lacks `{needle}`");
    }
    let mc = page("docs/book/src/montecarlo.md");
    let needle = "runs/<name>-mc-shard-K-of-M";
    assert!(
        mc.contains(needle),
        "docs/book/src/montecarlo.md lacks `{needle}`"
    );
    // What `cargo install --path crates/auvtrack` puts on the PATH.
    assert!(env!("CARGO_BIN_EXE_auvtrack").ends_with("auvtrack"));
}
