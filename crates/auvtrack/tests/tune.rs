//! `auvtrack tune` as a user runs it: the outputs are complete and
//! re-runnable, the same seed and budget give identical files with any
//! `--jobs`, bad requests are input errors naming the key, and Ctrl-C keeps
//! the history and the best so far. A 3-s campaign keeps the tests fast in
//! debug builds.

#[path = "support/campaign.rs"]
mod campaign;
mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use support::{auvtrack, json};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn scenario(dir: &Path) -> PathBuf {
    campaign::short_campaign(dir)
}

fn tune(dir: &Path, out: &str, extra: &[&str]) -> Output {
    let file = scenario(dir);
    let mut args = vec![
        "tune",
        file.to_str().unwrap(),
        "--param",
        "controller.gains.k1=0.1..1.0",
        "--param",
        "controller.gains.k6=0.5..4",
        "--log-scale",
        "controller.gains.k6",
        "--runs",
        "3",
        "--seed",
        "5",
        "--budget",
        "9",
        "--out",
        out,
        "--quiet",
    ];
    args.extend_from_slice(extra);
    auvtrack(&args, dir)
}

#[test]
fn a_tuning_writes_complete_rerunnable_outputs() {
    let tmp = tempfile::tempdir().unwrap();
    let o = tune(tmp.path(), "t", &["--jobs", "1"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = tmp.path().join("t");
    for file in [
        "best.toml",
        "history.csv",
        "summary.json",
        "manifest.json",
        "figures/tune_convergence.png",
        "figures/tune_convergence.svg",
    ] {
        assert!(out.join(file).is_file(), "{file} missing");
    }
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let mut lines = history.lines();
    assert_eq!(
        lines.next().unwrap(),
        "evaluation,controller.gains.k1,controller.gains.k6,objective,failures,finished,runs,p90_rmse,mean_rmse,effort,saturation,invalid"
    );
    assert_eq!(lines.count(), 9, "the whole budget is used");
    let summary = json(&out.join("summary.json"));
    assert_eq!(summary["evaluations"], 9);
    assert_eq!(
        summary["keys"][0]["start"], 0.3,
        "starts at the scenario's k1"
    );
    assert_eq!(summary["keys"][1]["log"], true);
    assert_eq!(summary["validation"]["seed"], 6);
    let best = summary["best"]["objective"].as_f64().unwrap();
    let start = summary["start"]["objective"].as_f64().unwrap();
    assert!(best <= start, "best {best} vs start {start}");
    // best.toml holds the written values (the chosen ones, or the start
    // when no candidate beat it on the validation draws), keeps the
    // campaign and re-runs.
    let text = std::fs::read_to_string(out.join("best.toml")).unwrap();
    assert!(text.contains("name = \"short-mc-tuned\""), "{text}");
    assert!(text.contains("[montecarlo"), "{text}");
    let written = &summary["validation"]["written"];
    assert!(written == "chosen" || written == "start", "{written}");
    let k1 = summary["keys"][0]["written"].as_f64().unwrap();
    assert!(
        text.contains(&format!("k1 = {k1:?}")),
        "k1 = {k1} not in best.toml"
    );
    let best_file = out.join("best.toml");
    let run = auvtrack(
        &[
            "run",
            best_file.to_str().unwrap(),
            "--no-plots",
            "--quiet",
            "--out",
            "r",
        ],
        tmp.path(),
    );
    assert!(matches!(run.status.code(), Some(0 | 1)), "{}", stderr(&run));
    let manifest = json(&out.join("manifest.json"));
    assert_eq!(manifest["command"], "tune");
    assert_eq!(manifest["status"], "finished");
}

#[test]
fn same_seed_and_budget_give_identical_files_on_any_jobs() {
    let tmp = tempfile::tempdir().unwrap();
    for (out, jobs) in [("one", "1"), ("two", "2")] {
        let o = tune(tmp.path(), out, &["--jobs", jobs, "--no-plots"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    for file in ["best.toml", "history.csv", "summary.json"] {
        let a = std::fs::read(tmp.path().join("one").join(file)).unwrap();
        let b = std::fs::read(tmp.path().join("two").join(file)).unwrap();
        assert!(a == b, "{file} differs between --jobs 1 and 2");
    }
}

#[test]
fn bad_requests_are_input_errors_naming_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario(tmp.path());
    let cases: [(&[&str], &str); 8] = [
        (
            &["--param", "controller.gains.k9=0.1..1"],
            "controller.gains.k9",
        ),
        (
            &["--param", "controller.gains.kk1=0.1..1"],
            "did you mean `k1`?",
        ),
        (&["--param", "controller.gains.k1=1..0.5"], "LO < HI"),
        (&["--param", "controller.gains.k1=-1..1"], "invalid values"),
        (&["--param", "initial.psi=-0.2..0.2"], "[montecarlo]"),
        (
            &["--param", "initial.x=-0.5..0.5", "--log-scale", "initial.x"],
            "logarithmic",
        ),
        (
            &[
                "--param",
                "controller.gains.k1=0.1..1",
                "--log-scale",
                "controller.gains.k2",
            ],
            "--log-scale controller.gains.k2",
        ),
        (
            &[
                "--param",
                "controller.gains.k1=0.1..1",
                "--saturation-weight",
                "-1",
            ],
            "--saturation-weight",
        ),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["tune", file.to_str().unwrap(), "--runs", "2", "--seed", "1"];
        args.extend_from_slice(extra);
        let o = auvtrack(&args, tmp.path());
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{extra:?}: {}", stderr(&o));
    }
    // The validation draws seed S + 1 and the re-evaluation S + 2: a seed
    // that would wrap them to 0 and 1 is refused, the largest that does
    // not is taken (here only the weight is refused).
    for (seed, refused) in [
        ("18446744073709551615", true),
        ("18446744073709551614", true),
        ("18446744073709551613", false),
    ] {
        let args = [
            "tune",
            file.to_str().unwrap(),
            "--runs",
            "2",
            "--seed",
            seed,
            "--param",
            "controller.gains.k1=0.1..1",
            "--saturation-weight",
            "-1",
        ];
        let o = auvtrack(&args, tmp.path());
        assert_eq!(o.status.code(), Some(2), "{seed}: {}", stderr(&o));
        let err = stderr(&o);
        assert_eq!(err.contains("--seed"), refused, "{seed}: {err}");
        if refused {
            assert!(
                err.contains(&format!("`--seed` = {seed}")) && err.contains("18446744073709551613"),
                "{seed}: {err}"
            );
        }
        assert!(err.contains("--saturation-weight"), "{seed}: {err}");
    }
}

#[cfg(unix)]
#[test]
fn an_interrupted_tuning_keeps_its_history_and_best() {
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario(tmp.path());
    let out = tmp.path().join("stopped");
    let progress = tmp.path().join("progress");
    let child = Command::new(env!("CARGO_BIN_EXE_auvtrack"))
        .env("AUVTRACK_TEST_PROGRESS", &progress)
        .args(["tune", file.to_str().unwrap(), "--runs", "3", "--seed", "1"])
        .args([
            "--param",
            "controller.gains.k1=0.1..1",
            "--budget",
            "100000",
        ])
        .args(["--no-plots", "--out", out.to_str().unwrap()])
        .current_dir(tmp.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    // Press Ctrl-C once the first evaluation is made.
    support::wait_for_progress(&progress, 1);
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    assert!(started.elapsed() < Duration::from_secs(60));
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let manifest = json(&out.join("manifest.json"));
    assert_eq!(manifest["status"], "interrupted");
    let summary = json(&out.join("summary.json"));
    assert_eq!(summary["interrupted"], true);
    let n = summary["evaluations"].as_u64().unwrap();
    assert!((1..100000).contains(&n), "{n} evaluations");
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    assert_eq!(history.lines().count() as u64, n + 1);
    assert!(out.join("best.toml").is_file());
}

#[cfg(unix)]
#[test]
fn a_tuning_interrupted_before_its_first_evaluation_exits_130_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    // Minutes per run in a debug build: no evaluation ends before the signal.
    std::fs::write(
        tmp.path().join("long.toml"),
        "name = \"long\"\n[simulation]\nduration = 1e5\n",
    )
    .unwrap();
    let out = tmp.path().join("stopped");
    let child = Command::new(env!("CARGO_BIN_EXE_auvtrack"))
        .args(["tune", "long.toml", "--runs", "1", "--seed", "1"])
        .args([
            "--param",
            "controller.gains.k1=0.1..1",
            "--no-plots",
            "--out",
            "stopped",
        ])
        .current_dir(tmp.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The staging folder exists once the tuning has started.
    let staging = tmp.path().join(format!(".stopped.partial-{}", child.id()));
    let started = Instant::now();
    while !staging.exists() {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the tuning did not start"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("before the starting values were evaluated"),
        "{}",
        stderr(&o)
    );
    assert!(
        !out.exists() && !staging.exists(),
        "nothing written, nothing left"
    );
}
