//! Nothing a user keeps is ever lost, and no input exhausts the machine:
//! output folders are replaced only when they hold exactly what auvtrack
//! wrote, interrupted re-runs keep the earlier results, merges verify the
//! shards, and every count and file is bounded before it is used.

use std::fs;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod support;

use support::{auvtrack, entries, json};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn refused(o: &Output) -> String {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// A 2-second paper scenario named `name` in `dir`.
fn short(dir: &Path, file: &str, name: &str) -> String {
    let path = dir.join(file);
    fs::write(
        &path,
        format!("name = \"{name}\"\n[simulation]\nduration = 2.0\n[metrics]\nsteady_after = 1.0\nobserver_after = 1.0\n"),
    )
    .unwrap();
    path.display().to_string()
}

fn run(args: &[&str], cwd: &Path) -> Output {
    let mut all = vec!["run"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--no-plots", "--quiet"]);
    auvtrack(&all, cwd)
}

#[test]
fn force_never_deletes_a_users_files() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = short(tmp.path(), "s.toml", "s");
    fs::create_dir(tmp.path().join("thesis")).unwrap();
    fs::write(tmp.path().join("thesis/thesis.tex"), "precious").unwrap();
    let err = refused(&run(&[&scenario, "--out", "thesis", "--force"], tmp.path()));
    assert!(
        err.contains("thesis.tex") && err.contains("never deletes"),
        "{err}"
    );
    assert_eq!(
        fs::read_to_string(tmp.path().join("thesis/thesis.tex")).unwrap(),
        "precious"
    );
}

#[test]
fn a_rerun_keeps_a_users_note_and_another_commands_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = short(tmp.path(), "s.toml", "s");
    let o = run(&[&scenario, "--out", "out"], tmp.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let manifest = json(&tmp.path().join("out/manifest.json"));
    assert_eq!(manifest["format_version"], 4);
    for file in manifest["files"].as_array().unwrap() {
        let file = file.as_str().unwrap();
        if file != "manifest.json" {
            assert!(manifest["sha256"][file].is_string(), "{file} has its hash");
        }
    }
    // Re-running the same scenario replaces the folder.
    let o = run(&[&scenario, "--out", "out"], tmp.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // A note of the user's makes it untouchable, with or without --force.
    fs::write(tmp.path().join("out/notes.txt"), "mine").unwrap();
    for force in [false, true] {
        let mut args = vec![scenario.as_str(), "--out", "out"];
        if force {
            args.push("--force");
        }
        let err = refused(&run(&args, tmp.path()));
        assert!(err.contains("notes.txt"), "{err}");
    }
    assert!(tmp.path().join("out/notes.txt").exists());
    assert!(tmp.path().join("out/adrc.csv").exists());
    fs::remove_file(tmp.path().join("out/notes.txt")).unwrap();

    // A campaign folder is not replaced by a run of the same name.
    let mc = tmp.path().join("mc.toml");
    fs::write(
        &mc,
        "name = \"s\"\n[simulation]\nduration = 2.0\n[metrics]\nsteady_after = 1.0\nobserver_after = 1.0\n\
         [montecarlo]\n\"model.true_factors.m11\" = { uniform = [0.9, 1.1] }\n",
    )
    .unwrap();
    let mc = mc.display().to_string();
    let o = auvtrack(
        &[
            "mc",
            &mc,
            "--runs",
            "2",
            "--seed",
            "1",
            "--out",
            "camp",
            "--no-plots",
            "--quiet",
        ],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = refused(&run(&[&mc, "--out", "camp"], tmp.path()));
    assert!(err.contains("`auvtrack mc`"), "{err}");
    assert!(tmp.path().join("camp/runs.csv").exists());
}

#[test]
fn a_same_stem_scenario_from_another_file_does_not_replace_silently() {
    let tmp = tempfile::tempdir().unwrap();
    fs::create_dir(tmp.path().join("other")).unwrap();
    let mine = short(tmp.path(), "survey.toml", "survey");
    let other = tmp.path().join("other/survey.toml");
    fs::write(
        &other,
        "name = \"survey\"\n[simulation]\nduration = 2.0\n[metrics]\nsteady_after = 1.0\nobserver_after = 1.0\n[controller.barrier]\nkb_inf = 0.06\n",
    )
    .unwrap();
    let o = run(&[&mine], tmp.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = refused(&run(&[other.to_str().unwrap()], tmp.path()));
    assert!(
        err.contains("other/survey.toml") && err.contains("--force"),
        "{err}"
    );
    // Editing the same file and re-running stays easy.
    let o = run(&[&mine], tmp.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = run(&[other.to_str().unwrap(), "--force"], tmp.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn report_never_overwrites_a_run_file_or_a_foreign_file() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = short(tmp.path(), "s.toml", "s");
    let o = run(&[&scenario, "--out", "out"], tmp.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = fs::read(tmp.path().join("out/adrc.csv")).unwrap();
    for force in [false, true] {
        let mut args = vec!["report", "out", "--out", "out/adrc.csv", "--quiet"];
        if force {
            args.push("--force");
        }
        let err = refused(&auvtrack(&args, tmp.path()));
        assert!(
            err.contains("is a file of the auvtrack output folder"),
            "{err}"
        );
    }
    assert_eq!(fs::read(tmp.path().join("out/adrc.csv")).unwrap(), csv);
    fs::write(tmp.path().join("notes.html"), "mine").unwrap();
    let err = refused(&auvtrack(
        &["report", "out", "--out", "notes.html"],
        tmp.path(),
    ));
    assert!(err.contains("not an auvtrack report"), "{err}");
    assert_eq!(
        fs::read_to_string(tmp.path().join("notes.html")).unwrap(),
        "mine"
    );
    // A report is replaced by a report; a foreign file only with --force.
    let ok = |args: &[&str]| {
        let o = auvtrack(args, tmp.path());
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    };
    ok(&["report", "out", "--out", "cmp.html", "--quiet"]);
    ok(&["report", "out", "--out", "cmp.html", "--quiet"]);
    ok(&["report", "out", "--out", "notes.html", "--quiet", "--force"]);
}

#[test]
fn report_never_adds_a_file_to_an_output_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = short(tmp.path(), "s.toml", "s");
    let o = run(&[&scenario, "--out", "runs/s1"], tmp.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let mc = tmp.path().join("mc.toml");
    fs::write(
        &mc,
        "name = \"m\"\n[simulation]\nduration = 1.0\n[metrics]\nsteady_after = 0.5\nobserver_after = 0.5\n\
         [montecarlo]\n\"model.true_factors.m11\" = { uniform = [0.9, 1.1] }\n",
    )
    .unwrap();
    let mc = mc.display().to_string();
    let o = auvtrack(
        &[
            "mc",
            &mc,
            "--runs",
            "1",
            "--seed",
            "1",
            "--keep-traces",
            "1",
            "--out",
            "runs/full",
            "--no-plots",
            "--quiet",
        ],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for (dir, out, folder) in [
        ("runs/s1", "runs/s1/report.html", "runs/s1"),
        ("runs/full", "runs/full/x.html", "runs/full"),
        ("runs/full", "runs/full/traces/x.html", "runs/full"),
    ] {
        for force in [false, true] {
            let mut args = vec!["report", dir, "--out", out, "--quiet"];
            if force {
                args.push("--force");
            }
            let err = refused(&auvtrack(&args, tmp.path()));
            assert!(
                err.contains(&format!(
                    "--out {out}: is inside the auvtrack output folder"
                )) && err.contains(folder),
                "{err}"
            );
            assert!(!tmp.path().join(out).exists());
        }
    }
    // The folders stay re-runnable.
    let o = run(&[&scenario, "--out", "runs/s1", "--force"], tmp.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// Run `long.toml` to completion into `dir/out`, call `before` (to put
/// something beside it), re-run it made long and interrupt the re-run once
/// it simulates. Returns the complete `adrc.csv` and the re-run's output.
#[cfg(unix)]
fn interrupted_rerun(dir: &Path, before: impl FnOnce()) -> (Vec<u8>, Output) {
    let path = dir.join("long.toml");
    let windows = "[metrics]\nsteady_after = 1.0\nobserver_after = 1.0\n";
    fs::write(
        &path,
        format!("name = \"long\"\n{windows}[simulation]\nduration = 2.0\n"),
    )
    .unwrap();
    let o = run(&["long.toml", "--out", "out"], dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let complete = fs::read(dir.join("out/adrc.csv")).unwrap();
    before();
    // The same scenario, made long, re-run and interrupted once simulating.
    fs::write(
        &path,
        format!("name = \"long\"\n{windows}[simulation]\nduration = 1e5\n"),
    )
    .unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_auvtrack"))
        .args(["run", "long.toml", "--no-plots", "--quiet", "--out", "out"])
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let staging = dir.join(format!(".out.partial-{}", child.id()));
    let started = Instant::now();
    while !staging.join("adrc.csv").exists() {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the run did not start"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    (complete, child.wait_with_output().unwrap())
}

#[cfg(unix)]
#[test]
fn an_interrupted_rerun_keeps_the_complete_results() {
    let tmp = tempfile::tempdir().unwrap();
    let (complete, o) = interrupted_rerun(tmp.path(), || ());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(
        err.contains("out.interrupted") && err.contains("keeps the earlier complete results"),
        "{err}"
    );
    assert_eq!(fs::read(tmp.path().join("out/adrc.csv")).unwrap(), complete);
    let partial = json(&tmp.path().join("out.interrupted/manifest.json"));
    assert_eq!(partial["status"], "interrupted");
}

#[cfg(unix)]
#[test]
fn an_interrupted_rerun_beside_a_users_interrupted_folder_keeps_both() {
    let tmp = tempfile::tempdir().unwrap();
    let mine = tmp.path().join("out.interrupted");
    let (complete, o) = interrupted_rerun(tmp.path(), || {
        fs::create_dir(&mine).unwrap();
        fs::write(mine.join("notes.txt"), "mine").unwrap();
    });
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(
        err.contains("the partial results are in out.interrupted-2")
            && err.contains("notes.txt")
            && err.contains("keeps the earlier complete results"),
        "{err}"
    );
    assert_eq!(fs::read(tmp.path().join("out/adrc.csv")).unwrap(), complete);
    assert_eq!(fs::read_to_string(mine.join("notes.txt")).unwrap(), "mine");
    assert_eq!(entries(&mine), ["notes.txt"]);
    let partial = json(&tmp.path().join("out.interrupted-2/manifest.json"));
    assert_eq!(partial["status"], "interrupted");
    let left: Vec<String> = entries(tmp.path())
        .into_iter()
        .filter(|n| n.contains(".partial-"))
        .collect();
    assert!(left.is_empty(), "no staging folder left: {left:?}");
}

/// Two shards of a small campaign in `dir`: `a` and `b`.
fn shards(dir: &Path) -> String {
    let mc = dir.join("mc.toml");
    fs::write(
        &mc,
        "name = \"m\"\n[simulation]\nduration = 2.0\n[metrics]\nsteady_after = 1.0\nobserver_after = 1.0\n\
         [montecarlo]\n\"model.true_factors.m11\" = { uniform = [0.9, 1.1] }\n",
    )
    .unwrap();
    for (shard, out) in [("1/2", "a"), ("2/2", "b")] {
        let o = auvtrack(
            &[
                "mc",
                "mc.toml",
                "--runs",
                "4",
                "--seed",
                "1",
                "--shard",
                shard,
                "--out",
                out,
                "--no-plots",
                "--quiet",
            ],
            dir,
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    mc.display().to_string()
}

#[test]
fn a_tampered_shard_is_refused_by_merge() {
    let tmp = tempfile::tempdir().unwrap();
    shards(tmp.path());
    let merge = |out: &str| {
        auvtrack(
            &[
                "mc",
                "merge",
                "--out",
                out,
                "a",
                "b",
                "--no-plots",
                "--quiet",
            ],
            tmp.path(),
        )
    };
    let o = merge("merged");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // Merging into one of its inputs is refused.
    let err = refused(&merge("a"));
    assert!(err.contains("input shard"), "{err}");
    // A changed metric, a changed end reason.
    let runs = tmp.path().join("b/runs.csv");
    let text = fs::read_to_string(&runs).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut fields: Vec<String> = lines[1].split(',').map(String::from).collect();
    let metric = fields.len() - 10;
    fields[metric] = "0.036".into();
    lines[1] = fields.join(",");
    fs::write(&runs, lines.join("\n") + "\n").unwrap();
    let err = refused(&merge("merged2"));
    assert!(err.contains("runs.csv") && err.contains("SHA-256"), "{err}");
    assert!(!tmp.path().join("merged2").exists());
}

#[test]
fn counts_and_threads_are_bounded_before_anything_is_allocated() {
    let tmp = tempfile::tempdir().unwrap();
    for runs in ["18446744073709551615", "10000000000", "1000000000"] {
        let err = refused(&auvtrack(
            &[
                "mc",
                "paper-mc",
                "--runs",
                runs,
                "--seed",
                "1",
                "--no-plots",
            ],
            tmp.path(),
        ));
        assert!(err.contains("--runs"), "{err}");
    }
    let err = refused(&auvtrack(
        &[
            "mc",
            "paper-mc",
            "--runs",
            "2",
            "--seed",
            "1",
            "--jobs",
            "100000",
            "--no-plots",
        ],
        tmp.path(),
    ));
    assert!(err.contains("per core"), "{err}");
    let err = refused(&auvtrack(
        &[
            "tune",
            "paper-mc",
            "--param",
            "controller.gains.k1=0.1..1",
            "--runs",
            "2",
            "--seed",
            "1",
            "--budget",
            "1000000000",
        ],
        tmp.path(),
    ));
    assert!(err.contains("--budget"), "{err}");
    assert!(!tmp.path().join("runs").exists(), "nothing written");
}

#[cfg(unix)]
#[test]
fn scenario_files_are_read_only_when_regular_and_small() {
    let tmp = tempfile::tempdir().unwrap();
    let started = Instant::now();
    let err = refused(&auvtrack(&["validate", "/dev/zero"], tmp.path()));
    assert!(err.contains("not a regular file"), "{err}");
    let fifo = tmp.path().join("fifo");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let err = refused(&auvtrack(&["validate", fifo.to_str().unwrap()], tmp.path()));
    assert!(err.contains("not a regular file"), "{err}");
    assert!(
        started.elapsed() < Duration::from_secs(30),
        "no read blocks or grows"
    );
    let big = tmp.path().join("big.toml");
    fs::write(&big, vec![b'#'; (16 << 20) + 1]).unwrap();
    let err = refused(&auvtrack(&["validate", big.to_str().unwrap()], tmp.path()));
    assert!(err.contains("16 MiB"), "{err}");
    let bad = tmp.path().join("bad.toml");
    fs::write(&bad, b"name = \"x\"\n# caf\xe9\n").unwrap();
    let err = refused(&auvtrack(&["validate", bad.to_str().unwrap()], tmp.path()));
    assert!(
        err.contains("byte offset 16") && err.contains("line 2"),
        "{err}"
    );
}

#[test]
fn long_lists_huge_numbers_and_unwritable_names_are_refused_by_validate() {
    let tmp = tempfile::tempdir().unwrap();
    let mut text = String::from("[trajectory]\nkind = \"waypoints\"\n");
    for i in 0..10_001 {
        text.push_str(&format!(
            "[[trajectory.waypoints]]\nt = {i}.0\nx = {i}.0\ny = 0.0\nz = 0.0\n"
        ));
    }
    let many = tmp.path().join("many.toml");
    fs::write(&many, text).unwrap();
    let err = refused(&auvtrack(&["validate", many.to_str().unwrap()], tmp.path()));
    assert!(
        err.contains("trajectory.waypoints") && err.contains("at most 10000"),
        "{err}"
    );

    let huge = tmp.path().join("huge.toml");
    fs::write(&huge, "[controller.gains]\nk1 = 1e308\n").unwrap();
    let err = refused(&auvtrack(&["validate", huge.to_str().unwrap()], tmp.path()));
    assert!(
        err.contains("controller.gains.k1") && err.contains("at most 1e6"),
        "{err}"
    );

    let long = tmp.path().join("long.toml");
    fs::write(&long, format!("name = \"{}\"\n", "n".repeat(245))).unwrap();
    let err = refused(&auvtrack(&["validate", long.to_str().unwrap()], tmp.path()));
    assert!(err.contains("`name`") || err.contains("name"), "{err}");
    assert!(err.contains("bytes"), "{err}");
}

#[test]
fn a_non_finite_metric_in_a_finished_row_is_refused_even_with_consistent_hashes() {
    let tmp = tempfile::tempdir().unwrap();
    shards(tmp.path());
    let runs = tmp.path().join("b/runs.csv");
    let text = fs::read_to_string(&runs).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let header: Vec<String> = lines[0].split(',').map(String::from).collect();
    let rmse = header.iter().position(|h| h == "rmse_norm").unwrap();
    let mut fields: Vec<String> = lines[1].split(',').map(String::from).collect();
    assert!(lines[1].contains(",finished,"), "{}", lines[1]);
    fields[rmse] = "inf".into();
    lines[1] = fields.join(",");
    fs::write(&runs, lines.join("\n") + "\n").unwrap();
    // Someone who also rewrites the recorded hash.
    let sum = Command::new("sha256sum").arg(&runs).output().unwrap();
    let sum = String::from_utf8_lossy(&sum.stdout)
        .split_whitespace()
        .next()
        .unwrap()
        .to_string();
    let manifest_path = tmp.path().join("b/manifest.json");
    let mut manifest = json(&manifest_path);
    manifest["sha256"]["runs.csv"] = serde_json::Value::String(sum);
    fs::write(&manifest_path, manifest.to_string()).unwrap();
    let o = auvtrack(
        &[
            "mc",
            "merge",
            "--out",
            "m",
            "a",
            "b",
            "--no-plots",
            "--quiet",
        ],
        tmp.path(),
    );
    let err = refused(&o);
    assert!(
        err.contains("rmse_norm") && err.contains("not finite in a finished run"),
        "{err}"
    );
}

#[test]
fn an_early_end_at_t_0_exits_1_and_names_no_staging_folder() {
    let tmp = tempfile::tempdir().unwrap();
    fs::write(
        tmp.path().join("t0.toml"),
        "name = \"t0\"\n[simulation]\npitch_limit_deg = 10.0\n[initial]\ntheta = 0.5\n",
    )
    .unwrap();
    let o = auvtrack(&["run", "t0.toml", "--quiet"], tmp.path());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("t = 0.00 s") && !err.contains(".partial-"),
        "{err}"
    );
    assert!(tmp.path().join("runs/t0/manifest.json").exists());
}

#[test]
fn a_process_that_dies_while_drawing_keeps_its_committed_data() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = short(tmp.path(), "s.toml", "s");
    let o = Command::new(env!("CARGO_BIN_EXE_auvtrack"))
        .args(["run", &scenario, "--out", "out", "--quiet"])
        .env("AUVTRACK_TEST_ABORT_FIGURES", "1")
        .current_dir(tmp.path())
        .output()
        .unwrap();
    assert!(!o.status.success(), "the process was aborted");
    let out = tmp.path().join("out");
    let manifest = json(&out.join("manifest.json"));
    assert_eq!(manifest["status"], "finished");
    assert!(out.join("adrc.csv").exists() && out.join("metrics.json").exists());
    assert!(!out.join("figures").exists() && !out.join("report.html").exists());
    // The folder is a valid output: the next run replaces it, with figures.
    let o = auvtrack(&["run", &scenario, "--out", "out", "--quiet"], tmp.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(out.join("figures/controls.png").exists() && out.join("report.html").exists());
    let manifest = json(&out.join("manifest.json"));
    assert!(
        manifest["sha256"]["report.html"].is_string()
            && manifest["sha256"]["figures/controls.png"].is_string()
    );
}

#[cfg(unix)]
#[test]
fn a_signal_while_the_outputs_are_written_is_reported_as_an_interruption() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = short(tmp.path(), "s.toml", "s");
    let go = tmp.path().join("go");
    let child = Command::new(env!("CARGO_BIN_EXE_auvtrack"))
        .args(["run", &scenario, "--out", "out", "--quiet", "--no-report"])
        .env("AUVTRACK_TEST_PAUSE_FIGURES", &go)
        .current_dir(tmp.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Signal once the process is drawing (its runs have ended).
    let drawing = go.with_extension("drawing");
    let started = Instant::now();
    while !drawing.exists() {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "drawing did not start"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(
        Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap()
            .success()
    );
    // The handler only sets a flag (on its own thread): give it a moment
    // before the drawing goes on (not a timing assertion).
    std::thread::sleep(Duration::from_millis(500));
    fs::write(&go, "").unwrap();
    let o = child.wait_with_output().unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupted while the outputs were written; they are complete"),
        "{err}"
    );
    assert_eq!(
        json(&tmp.path().join("out/manifest.json"))["status"],
        "finished"
    );
}
