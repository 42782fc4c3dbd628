//! Runs that go wrong end cleanly and nothing is lost:
//! bad output folders are refused before any simulation, diverging runs
//! stop with everything computed on disk, interrupted runs flush what they
//! computed, and the same scenario gives byte-identical outputs.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

mod support;

use support::{auvtrack, auvtrack_with_env, entries, json};

/// Fields of a CSV row without actuator columns (docs/model.md §21).
const COLUMNS: usize = 46;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A scenario that would take minutes to simulate in a debug build.
fn long_scenario(dir: &Path) -> PathBuf {
    let path = dir.join("long.toml");
    std::fs::write(&path, "name = \"long\"\n[simulation]\nduration = 1e5\n").unwrap();
    path
}

/// Every row of `csv` (after the header) has `COLUMNS` finite fields; returns
/// the rows' times.
fn complete_rows(csv: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(csv).unwrap();
    assert!(
        text.ends_with('\n'),
        "{}: the last row is cut",
        csv.display()
    );
    let mut lines = text.lines();
    let header = lines.next().expect("a header");
    assert_eq!(
        header.split(',').count(),
        COLUMNS,
        "{}: header",
        csv.display()
    );
    lines
        .enumerate()
        .map(|(i, line)| {
            let fields: Vec<&str> = line.split(',').collect();
            assert_eq!(fields.len(), COLUMNS, "{} row {i}: {line}", csv.display());
            for f in &fields {
                let x: f64 = f.parse().unwrap_or_else(|_| panic!("row {i}: {f}"));
                assert!(x.is_finite(), "{} row {i}: {f}", csv.display());
            }
            fields[0].parse().unwrap()
        })
        .collect()
}

/// Equal up to serde_json's float parsing, which (without its
/// `float_roundtrip` feature) may miss the written value by an ulp.
fn same_time(csv: f64, manifest: f64) -> bool {
    (csv - manifest).abs() <= 1e-12 * manifest.abs().max(1.0)
}

// ---- output folders: refused before any simulation -------------------------

/// `run long.toml --out OUT` fails with exit code 2 and `message`, quickly
/// (the long scenario would take minutes), leaving `dir` as it was.
fn refused_out(dir: &Path, out: &str, extra: &[&str], message: &str) {
    let before = entries(dir);
    let started = Instant::now();
    let mut args = vec!["run", "long.toml", "--no-plots", "--out", out];
    args.extend_from_slice(extra);
    let o = auvtrack(&args, dir);
    let elapsed = started.elapsed();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "--out {out:?}: {err}");
    assert!(err.contains(message), "--out {out:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(o.stdout.is_empty(), "--out {out:?}");
    assert!(
        elapsed < Duration::from_secs(20),
        "--out {out:?}: refused only after {elapsed:?}: did it simulate first?"
    );
    assert_eq!(
        entries(dir),
        before,
        "--out {out:?}: no staging folder left"
    );
}

#[test]
fn an_unwritable_output_folder_is_refused_before_any_simulation() {
    // Tests run as root, whom permission bits do not stop: use places where
    // no one can create a folder.
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    long_scenario(dir);
    std::fs::write(dir.join("somefile"), "a file").unwrap();
    refused_out(dir, "somefile/sub", &[], "somefile is a file, not a folder");
    refused_out(
        dir,
        "somefile/a/b",
        &["--force"],
        "somefile is a file, not a folder",
    );
    refused_out(dir, "somefile", &["--force"], "exists and is not a folder");
    refused_out(
        dir,
        "/proc/auvtrack-out",
        &[],
        "cannot write the output folder",
    );
    refused_out(
        dir,
        "/dev/null/out",
        &[],
        "/dev/null is a file, not a folder",
    );
}

#[test]
fn an_output_path_that_names_no_folder_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    long_scenario(dir);
    for out in [".", "..", "/", "runs/.."] {
        refused_out(dir, out, &["--force"], "not the name of a folder");
    }
    // clap refuses an empty value.
    let o = auvtrack(&["run", "long.toml", "--out", ""], dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn force_never_deletes_the_current_directory() {
    // Regression: `--out . --force` (or a parent of the working directory)
    // used to remove the working directory's files before failing.
    let tmp = tempfile::tempdir().unwrap();
    let work = tmp.path().join("work");
    std::fs::create_dir(&work).unwrap();
    long_scenario(&work);
    std::fs::write(work.join("thesis.tex"), "precious").unwrap();
    refused_out(
        &work,
        "../work",
        &["--force"],
        "holds the current directory",
    );
    refused_out(&work, "..", &["--force"], "not the name of a folder");
    let parent = tmp.path().to_str().unwrap().to_string();
    refused_out(&work, &parent, &["--force"], "holds the current directory");
    assert_eq!(
        std::fs::read_to_string(work.join("thesis.tex")).unwrap(),
        "precious"
    );
}

#[test]
fn a_scenario_name_cannot_move_the_default_output_folder() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("escape.toml"), "name = \"../../outside\"\n").unwrap();
    let o = auvtrack(&["run", "escape.toml", "--no-plots"], tmp.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("`name` = \"../../outside\""),
        "{}",
        stderr(&o)
    );
    assert_eq!(entries(tmp.path()), vec!["escape.toml".to_string()]);
}

// ---- runs that go wrong -------------------------------------------------------

/// Runs `body` (a scenario with a 20-s run and early metric windows) with
/// the SMC; returns the output folder and the program's output.
fn failing_run(dir: &Path, name: &str, body: &str) -> (PathBuf, Output) {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(
        &file,
        format!(
            "name = \"{name}\"\n[simulation]\nduration = 20.0\ndecimation = 1\n\
             [metrics]\nsteady_after = 1.0\nobserver_after = 1.0\n{body}"
        ),
    )
    .unwrap();
    let out = dir.join(name);
    let o = auvtrack(
        &[
            "run",
            file.to_str().unwrap(),
            "--controller",
            "smc",
            "--no-plots",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
        dir,
    );
    (out, o)
}

/// The common checks of a run that ended early with `reason`: exit code 1,
/// the message on stderr, the manifest's end, the CSV complete up to the
/// end time and the metrics over what was simulated. Returns the end time.
fn ended_early(out: &Path, o: &Output, reason: &str, words: &[&str]) -> f64 {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for w in ["SMC: run ended early", "t = ", "x = ", " m, θ = "]
        .iter()
        .chain(words)
    {
        assert!(err.contains(w), "stderr lacks {w:?}: {err}");
    }
    assert!(!err.contains("State {"), "no Rust Debug text: {err}");
    let manifest = json(&out.join("manifest.json"));
    assert_eq!(manifest["status"], "ended_early");
    let run = &manifest["runs"]["smc"];
    assert_eq!(run["end"], reason, "{manifest}");
    let end_time = run["end_time"].as_f64().unwrap();
    // The detail is structured: reason, time, a sentence and the state as
    // named numbers, never Rust `Debug` text.
    let detail = &run["detail"];
    assert_eq!(detail["reason"], reason, "{detail}");
    let time = detail["time"].as_f64().unwrap();
    assert!(time >= end_time && time <= end_time + 0.0100001, "{detail}");
    let message = detail["message"].as_str().unwrap();
    for w in words {
        assert!(message.contains(w), "{message}");
    }
    assert!(!detail.to_string().contains("State {"), "{detail}");
    for name in ["x", "y", "z", "theta", "psi", "u", "v", "w", "q", "r"] {
        let value = &detail["state"][name];
        assert!(value.is_number() || value.is_null(), "{name}: {detail}");
    }
    let times = complete_rows(&out.join("smc.csv"));
    assert_eq!(times.len() as u64, run["samples"].as_u64().unwrap());
    assert!(
        same_time(*times.last().unwrap(), end_time),
        "the CSV ends at the end time"
    );
    let metrics = json(&out.join("metrics.json"));
    assert!(
        metrics["smc"]["max_abs_tau_u"].as_f64().is_some(),
        "{metrics}"
    );
    end_time
}

#[test]
fn a_diverging_run_stops_with_everything_up_to_the_last_finite_sample() {
    // A thousandfold sway damping makes the plant too stiff for RK4 at
    // h = 0.01 s: the state grows without bound and overflows at t ≈ 0.22 s.
    let tmp = tempfile::tempdir().unwrap();
    let (out, o) = failing_run(tmp.path(), "stiff", "[model.true_factors]\nd22 = 1000.0\n");
    let end_time = ended_early(&out, &o, "non_finite", &["non-finite state or control"]);
    assert!(end_time > 0.1 && end_time < 1.0, "diverged at {end_time} s");
}

#[test]
fn a_run_at_the_pitch_limit_stops_with_everything_written() {
    // A 5 kN·m pitching moment turns the vehicle over in a fraction of a second.
    let tmp = tempfile::tempdir().unwrap();
    let (out, o) = failing_run(tmp.path(), "flip", "[disturbance.q]\noffset = 5000.0\n");
    let end_time = ended_early(&out, &o, "pitch_limit", &["reached the pitch limit 85.0°"]);
    assert!(
        end_time > 0.1 && end_time < 1.0,
        "pitch limit at {end_time} s"
    );
}

#[test]
fn quiet_keeps_the_lines_that_explain_the_exit_code_and_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let (_, o) = failing_run(tmp.path(), "flip", "[disturbance.q]\noffset = 5000.0\n");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        o.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(
        stderr(&o).contains("SMC: run ended early"),
        "{}",
        stderr(&o)
    );
    let help = auvtrack(&["run", "--help"], tmp.path());
    let help = String::from_utf8_lossy(&help.stdout)
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    assert!(
        help.contains("--quiet Print nothing on stdout and no progress bar; stderr still gets errors, warnings, notes")
            && help.contains("why a run ended early or was interrupted"),
        "{help}"
    );
}

// ---- interruption -------------------------------------------------------------

/// Starts `run long.toml`, waits until both runs are simulating, lets them
/// go on for half a second and sends `signal`.
fn interrupt_run(dir: &Path, signal: &str) -> (PathBuf, Output) {
    long_scenario(dir);
    let out = dir.join("stopped");
    let child: Child = Command::new(env!("CARGO_BIN_EXE_auvtrack"))
        .args(["run", "long.toml", "--no-plots", "--quiet", "--out"])
        .arg(&out)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let staging = dir.join(format!(".stopped.partial-{}", child.id()));
    let started = Instant::now();
    while !(staging.join("adrc.csv").exists() && staging.join("smc.csv").exists()) {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the runs did not start"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(500));
    let sent = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    (out, child.wait_with_output().unwrap())
}

fn check_interrupted(out: &Path, o: &Output) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    let manifest = json(&out.join("manifest.json"));
    assert_eq!(manifest["status"], "interrupted");
    let metrics = json(&out.join("metrics.json"));
    for c in ["adrc", "smc"] {
        let run = &manifest["runs"][c];
        assert_eq!(run["end"], "interrupted", "{manifest}");
        let end_time = run["end_time"].as_f64().unwrap();
        assert!(
            end_time > 0.0 && end_time < 1e5,
            "{c} ended at {end_time} s"
        );
        let times = complete_rows(&out.join(format!("{c}.csv")));
        assert!(
            same_time(*times.last().unwrap(), end_time),
            "{c}.csv ends at the end time"
        );
        assert!(metrics[c].is_object(), "{c} metrics: {metrics}");
        assert!(metrics[c]["max_norm_over_kb"].as_f64().is_some());
    }
    let parent = out.parent().unwrap();
    assert!(
        !entries(parent).iter().any(|n| n.contains(".partial-")),
        "no staging folder left: {:?}",
        entries(parent)
    );
}

#[cfg(unix)]
#[test]
fn sigterm_stops_the_runs_and_keeps_what_was_computed() {
    let tmp = tempfile::tempdir().unwrap();
    let (out, o) = interrupt_run(tmp.path(), "-TERM");
    check_interrupted(&out, &o);
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_the_runs_and_keeps_what_was_computed() {
    let tmp = tempfile::tempdir().unwrap();
    let (out, o) = interrupt_run(tmp.path(), "-INT");
    check_interrupted(&out, &o);
}

// ---- determinism ----------------------------------------------------------------

#[test]
fn the_same_scenario_twice_gives_byte_identical_outputs() {
    // `manifest.json` holds wall times and steps per second, so it differs
    // between runs by design; every other output must be identical. The
    // seeded `sensor-noise` scenario (when built in) checks that the same
    // seed gives the same noise.
    let tmp = tempfile::tempdir().unwrap();
    let list = auvtrack(&["scenario", "list"], tmp.path());
    let builtins = String::from_utf8_lossy(&list.stdout).into_owned();
    let listed = |name: &str| {
        builtins
            .lines()
            .any(|l| l.split_whitespace().next() == Some(name))
    };
    assert!(listed("paper"), "{builtins}");
    for scenario in ["paper", "sensor-noise"].into_iter().filter(|s| listed(s)) {
        let outs = [format!("{scenario}-1"), format!("{scenario}-2")];
        for out in &outs {
            let o = auvtrack(
                &["run", scenario, "--no-plots", "--quiet", "--out", out],
                tmp.path(),
            );
            assert_eq!(o.status.code(), Some(0), "{scenario}: {}", stderr(&o));
        }
        for file in ["adrc.csv", "smc.csv", "metrics.json", "scenario.toml"] {
            let a = std::fs::read(tmp.path().join(&outs[0]).join(file)).unwrap();
            let b = std::fs::read(tmp.path().join(&outs[1]).join(file)).unwrap();
            assert!(a == b, "{scenario}: {file} differs between two runs");
        }
        let a = json(&tmp.path().join(&outs[0]).join("manifest.json"));
        let b = json(&tmp.path().join(&outs[1]).join("manifest.json"));
        assert_eq!(a["scenario_sha256"], b["scenario_sha256"]);
        assert_eq!(a["runs"]["adrc"]["samples"], b["runs"]["adrc"]["samples"]);
    }
}

/// Run `args --out OUT --quiet` with the figures made to fail; it must
/// exit with 2 naming the folder, keep the computed `files`, leave no
/// (partial) figures, and give the reason in the manifest.
fn figures_fail_but_outputs_are_kept(dir: &Path, args: &[&str], files: &[&str]) {
    let out = dir.join("out");
    let mut full = args.to_vec();
    full.extend(["--out", out.to_str().unwrap(), "--quiet"]);
    let o = auvtrack_with_env(&full, dir, &[("AUVTRACK_TEST_FAIL_FIGURES", "1")]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert!(err.contains("writing the figures failed"), "stderr: {err}");
    assert!(
        err.contains(&out.display().to_string()),
        "names the folder: {err}"
    );
    for f in files {
        let path = out.join(f);
        assert!(
            path.metadata().is_ok_and(|m| m.len() > 0),
            "{} kept",
            path.display()
        );
    }
    assert!(!out.join("figures").exists(), "no partial figures folder");
    let manifest = json(&out.join("manifest.json"));
    assert!(
        manifest["figures_error"]
            .as_str()
            .is_some_and(|e| !e.is_empty()),
        "{manifest}"
    );
    let listed = manifest["files"].as_array().unwrap();
    assert!(
        listed
            .iter()
            .all(|f| !f.as_str().unwrap().starts_with("figures")),
        "{listed:?}"
    );
}

#[test]
fn a_run_whose_figures_fail_keeps_its_computed_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("short.toml");
    std::fs::write(
        &scenario,
        "name = \"short\"\n[simulation]\nduration = 25.0\n",
    )
    .unwrap();
    figures_fail_but_outputs_are_kept(
        dir.path(),
        &["run", scenario.to_str().unwrap()],
        &["adrc.csv", "smc.csv", "metrics.json", "scenario.toml"],
    );
}

#[test]
fn a_campaign_whose_figures_fail_keeps_its_computed_outputs() {
    let dir = tempfile::tempdir().unwrap();
    figures_fail_but_outputs_are_kept(
        dir.path(),
        &["mc", "paper-mc", "--runs", "2", "--seed", "1"],
        &["runs.csv", "summary.json", "envelope.csv", "scenario.toml"],
    );
}
