//! `auvtrack mc` as a user runs it: the same seed gives the same
//! files whatever `--jobs`, shards merged equal the unsharded run, bad
//! campaigns and bad merges are input errors naming the problem, and an
//! interrupted campaign keeps its finished runs. The campaign is a 3-s
//! variant of the paper scenario so the tests stay fast in debug builds.

#[path = "support/campaign.rs"]
mod campaign;
mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use support::{auvtrack, json};

/// The files that must not depend on threads or shards.
const DETERMINISTIC: [&str; 4] = [
    "runs.csv",
    "summary.json",
    "envelope.csv",
    "ratio_traces.csv",
];

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Write the campaign file into `dir`.
fn campaign(dir: &Path) -> PathBuf {
    campaign::short_campaign(dir)
}

/// `auvtrack mc` of 10 runs seeded `seed` with `extra` arguments into
/// `out`; asserts it succeeded (exit 0, or 1 when a run ended early) and
/// returns the exit code.
fn mc(dir: &Path, out: &str, seed: &str, extra: &[&str]) -> i32 {
    let scenario = campaign(dir);
    let mut args = vec![
        "mc",
        scenario.to_str().unwrap(),
        "--runs",
        "10",
        "--seed",
        seed,
        "--quiet",
        "--out",
        out,
    ];
    args.extend_from_slice(extra);
    let o = auvtrack(&args, dir);
    let code = o.status.code().unwrap_or(-1);
    assert!(code == 0 || code == 1, "exit {code}: {}", stderr(&o));
    assert!(o.stdout.is_empty(), "--quiet prints nothing");
    code
}

fn assert_same_files(a: &Path, b: &Path) {
    for file in DETERMINISTIC {
        assert!(
            read(&a.join(file)) == read(&b.join(file)),
            "{file} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

#[test]
fn same_seed_gives_identical_files_with_one_or_two_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let one = mc(tmp.path(), "one", "42", &["--jobs", "1", "--no-plots"]);
    let two = mc(tmp.path(), "two", "42", &["--jobs", "2"]);
    assert_eq!(one, two);
    assert_same_files(&tmp.path().join("one"), &tmp.path().join("two"));

    let out = tmp.path().join("two");
    let runs = read(&out.join("runs.csv"));
    let mut lines = runs.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[..8],
        [
            "run",
            "controller",
            "controller.observer.u",
            "disturbance.u.terms[0].amplitude",
            "disturbance.u.terms[0].phase",
            "initial.psi",
            "model.true_factors.d55",
            "model.true_factors.m11"
        ],
        "the drawn values in key order"
    );
    assert_eq!(header[8], "rmse_x");
    assert_eq!(header[header.len() - 3..], ["end", "end_time", "detail"]);
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 20, "one row per run and controller");
    for (i, pair) in rows.chunks(2).enumerate() {
        assert_eq!((pair[0][0], pair[0][1]), (i.to_string().as_str(), "adrc"));
        assert_eq!((pair[1][0], pair[1][1]), (i.to_string().as_str(), "smc"));
        assert_eq!(
            pair[0][2..8],
            pair[1][2..8],
            "paired: both see the same draw"
        );
        let m11: f64 = pair[0][7].parse().unwrap();
        assert!((0.88..=1.32).contains(&m11), "m11 = {m11}");
        assert!(
            ["8", "10", "12"].contains(&pair[0][2]),
            "choice {}",
            pair[0][2]
        );
    }
    let distinct: std::collections::BTreeSet<&str> = rows.iter().map(|r| r[7]).collect();
    assert_eq!(distinct.len(), 10, "every run draws its own values");

    let summary = json(&out.join("summary.json"));
    assert_eq!(summary["runs"], 10);
    assert_eq!(summary["seed"], 42);
    for c in ["adrc", "smc"] {
        let s = &summary["controllers"][c];
        assert_eq!(s["runs"], 10);
        let stats = &s["metrics"]["rmse_norm"];
        for q in ["mean", "sd", "median", "p5", "p95", "max"] {
            assert!(stats[q].is_number(), "{c} rmse_norm {q}: {stats}");
        }
        assert!(s["barrier_violation_rate"].is_number());
        assert!(s["diverged"].is_number());
    }
    assert!(summary["paired"]["adrc_win_rate"]["rmse_norm"].is_number());

    let manifest = json(&out.join("manifest.json"));
    assert_eq!(manifest["tool"], "auvtrack");
    assert_eq!(manifest["campaign"]["seed"], 42);
    assert_eq!(manifest["campaign"]["shard"], "1/1");
    assert_eq!(manifest["jobs"], 2);
    let resolved = read(&out.join("scenario.toml"));
    assert!(
        resolved.contains("model.true_factors.m11"),
        "the resolved scenario keeps its campaign"
    );
    for figure in [
        "mc_metrics.png",
        "mc_envelope.png",
        "mc_metrics.svg",
        "mc_envelope.svg",
    ] {
        assert!(out.join("figures").join(figure).exists(), "{figure}");
    }

    // Another seed, other values.
    mc(tmp.path(), "other", "43", &["--no-plots"]);
    assert_ne!(read(&tmp.path().join("other/runs.csv")), runs);
}

#[test]
fn shards_merged_equal_the_unsharded_run() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let code = mc(dir, "whole", "42", &["--no-plots", "--keep-traces", "2"]);
    let mut shard_codes = Vec::new();
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let out = format!("shard{k}");
        shard_codes.push(mc(
            dir,
            &out,
            "42",
            &["--no-plots", "--shard", &shard, "--keep-traces", "2"],
        ));
    }
    let shard1 = read(&dir.join("shard1/runs.csv"));
    let indices: Vec<&str> = shard1
        .lines()
        .skip(1)
        .step_by(2)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(
        indices,
        ["0", "3", "6", "9"],
        "run i belongs to shard (i mod M) + 1"
    );
    assert!(shard_codes.contains(&code));

    // In another order than the shard numbers: the merge sorts by run index.
    let o = auvtrack(
        &[
            "mc",
            "merge",
            "--out",
            "merged",
            "--quiet",
            "--no-plots",
            "shard3",
            "shard1",
            "shard2",
        ],
        dir,
    );
    assert_eq!(o.status.code(), Some(code), "{}", stderr(&o));
    assert_same_files(&dir.join("whole"), &dir.join("merged"));
    for run in ["run-0", "run-1"] {
        for file in ["adrc.csv", "smc.csv", "scenario.toml"] {
            let whole = dir.join("whole/traces").join(run).join(file);
            let merged = dir.join("merged/traces").join(run).join(file);
            assert!(read(&whole) == read(&merged), "kept trace {run}/{file}");
        }
    }
    assert!(
        !dir.join("merged/traces/run-2").exists(),
        "--keep-traces 2 keeps runs 0 and 1"
    );
    let manifest = json(&dir.join("merged/manifest.json"));
    assert_eq!(manifest["command"], "mc merge");
    assert_eq!(manifest["campaign"]["shard"], "1/1");
    assert_eq!(manifest["merged_from"].as_array().unwrap().len(), 3);

    // A missing shard, a duplicated shard, and shards of another campaign are refused.
    let o = auvtrack(&["mc", "merge", "--out", "bad", "shard1", "shard2"], dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("missing") && stderr(&o).contains("2, 5, 8"),
        "{}",
        stderr(&o)
    );
    let o = auvtrack(
        &[
            "mc", "merge", "--out", "bad", "shard1", "shard2", "shard3", "shard1",
        ],
        dir,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("more than one shard"), "{}", stderr(&o));
    mc(dir, "seed7", "7", &["--no-plots", "--shard", "3/3"]);
    let o = auvtrack(
        &["mc", "merge", "--out", "bad", "shard1", "shard2", "seed7"],
        dir,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("seed 7 vs 42"), "{}", stderr(&o));
    assert!(
        !dir.join("bad").exists(),
        "nothing is written on a refused merge"
    );
}

#[test]
fn a_shard_without_runs_is_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = campaign(tmp.path());
    for shard in ["5/5", "9/12"] {
        let o = auvtrack(
            &[
                "mc",
                scenario.to_str().unwrap(),
                "--runs",
                "4",
                "--seed",
                "1",
                "--shard",
                shard,
                "--out",
                "empty",
            ],
            tmp.path(),
        );
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains(&format!(
                "--shard {shard} with --runs 4: shard {shard} holds no run of a campaign of 4 run(s)"
            )) && !err.contains("NaN"),
            "{err}"
        );
        assert!(
            o.stdout.is_empty(),
            "{}",
            String::from_utf8_lossy(&o.stdout)
        );
    }
    assert_eq!(
        support::entries(tmp.path()),
        [scenario.file_name().unwrap().to_str().unwrap()]
    );
}

#[test]
fn invalid_campaigns_are_input_errors_naming_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = [
        (
            r#""model.true_factors.m11" = { uniform = [-0.2, 1.2] }"#,
            "`montecarlo.model.true_factors.m11` = uniform(-0.2, 1.2): the support includes invalid values",
        ),
        (
            r#""model.true_factors.m22" = { normal = { mean = 1.0, sd = 0.1 } }"#,
            "untruncated normal",
        ),
        (
            r#""model.true_factors.mm22" = { uniform = [0.9, 1.1] }"#,
            "`model.true_factors.mm22` does not exist",
        ),
        (
            r#""disturbance.u.terms[0].amplitude" = { uniform = [5.0] }"#,
            "montecarlo.disturbance.u.terms[0].amplitude",
        ),
    ];
    for (i, (entry, needle)) in cases.iter().enumerate() {
        let path = tmp.path().join(format!("bad{i}.toml"));
        std::fs::write(&path, format!("[montecarlo]\n{entry}\n")).unwrap();
        let file = path.to_str().unwrap();
        for args in [
            vec!["mc", file, "--runs", "2", "--seed", "1", "--out", "never"],
            vec!["validate", file],
        ] {
            let o = auvtrack(&args, tmp.path());
            assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
            assert!(stderr(&o).contains(needle), "{args:?}:\n{}", stderr(&o));
        }
    }
    // Each end of each range is valid alone, but some draws put the start outside kb(0).
    let joint = tmp.path().join("joint.toml");
    std::fs::write(
        &joint,
        "[montecarlo]\n\"initial.x\" = { uniform = [-2.0, 2.0] }\n\
         \"initial.y\" = { uniform = [-2.0, 2.0] }\n\"initial.z\" = { uniform = [-2.0, 2.0] }\n",
    )
    .unwrap();
    let o = auvtrack(
        &[
            "mc",
            joint.to_str().unwrap(),
            "--runs",
            "50",
            "--seed",
            "1",
            "--out",
            "never",
        ],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let text = stderr(&o);
    assert!(
        text.contains("the drawn scenario is invalid") && text.contains("`initial`"),
        "{text}"
    );
    assert!(text.contains("error: run "), "names the run: {text}");
    let leftovers: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.') || n == "never")
        .collect();
    assert!(
        leftovers.is_empty(),
        "nothing is left behind: {leftovers:?}"
    );
    let o = auvtrack(&["mc", "paper", "--runs", "2", "--seed", "1"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("no [montecarlo] table"),
        "{}",
        stderr(&o)
    );
    for bad in ["0/3", "4/3", "x"] {
        let o = auvtrack(
            &[
                "mc", "paper-mc", "--runs", "2", "--seed", "1", "--shard", bad,
            ],
            tmp.path(),
        );
        assert_eq!(o.status.code(), Some(2), "--shard {bad}");
    }
    let o = auvtrack(&["validate", "paper-mc"], tmp.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[cfg(unix)]
#[test]
fn an_interrupted_campaign_keeps_its_finished_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = campaign(tmp.path());
    let out = tmp.path().join("stopped");
    let progress = tmp.path().join("progress");
    let child = Command::new(env!("CARGO_BIN_EXE_auvtrack"))
        .args([
            "mc",
            scenario.to_str().unwrap(),
            "--runs",
            "4000",
            "--seed",
            "1",
        ])
        .args([
            "--keep-traces",
            "4000",
            "--no-plots",
            "--out",
            out.to_str().unwrap(),
        ])
        .env("AUVTRACK_TEST_PROGRESS", &progress)
        .current_dir(tmp.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Press Ctrl-C once the first run has completed.
    support::wait_for_progress(&progress, 1);
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted"), "{}", stderr(&o));
    let manifest = json(&out.join("manifest.json"));
    assert_eq!(manifest["status"], "interrupted");
    let completed = manifest["runs_completed"].as_u64().unwrap();
    assert!(
        completed > 0 && completed < 4000,
        "{completed} runs completed"
    );
    let runs = read(&out.join("runs.csv"));
    assert_eq!(runs.lines().count() as u64 - 1, 2 * completed);
    let summary = json(&out.join("summary.json"));
    assert_eq!(summary["completed"].as_u64(), Some(completed));
    // Exactly the completed runs keep their traces.
    let kept = std::fs::read_dir(out.join("traces")).unwrap().count() as u64;
    assert_eq!(kept, completed);
}

/// The short campaign's settings with a `[montecarlo]` table in which the
/// ADRC loses its barrier in some runs (a fast-shrinking, tiny kb(t)) while
/// the SMC, which has no barrier to lose, finishes every run.
fn early_ends_campaign() -> String {
    let base = campaign::SHORT_CAMPAIGN
        .split("[montecarlo]")
        .next()
        .unwrap_or_default();
    base.replace("short-mc", "early-mc")
        + "[montecarlo]\n\
           \"controller.barrier.lambda\" = { choice = [0.3, 3.0] }\n\
           \"controller.barrier.kb_inf\" = { choice = [0.05, 0.001] }\n"
}

#[test]
fn early_ends_count_as_losses_are_shown_and_the_finished_share_comes_first() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = tmp.path().join("early-mc.toml");
    std::fs::write(&scenario, early_ends_campaign()).unwrap();
    let args = [
        "mc",
        scenario.to_str().unwrap(),
        "--runs",
        "12",
        "--seed",
        "3",
        "--out",
        "out",
    ];
    let o = auvtrack(&args, tmp.path());
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let out = tmp.path().join("out");

    // Per run and controller from runs.csv: finished?, rmse_norm.
    let runs = read(&out.join("runs.csv"));
    let mut lines = runs.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (controller, end, rmse) = (column("controller"), column("end"), column("rmse_norm"));
    let mut by_run: Vec<[(bool, f64); 2]> = Vec::new();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let part = (
            f[end] == "finished",
            f[rmse].parse::<f64>().unwrap_or(f64::NAN),
        );
        if f[controller] == "adrc" {
            by_run.push([part, (false, f64::NAN)]);
        } else {
            by_run.last_mut().unwrap()[1] = part;
        }
    }
    let finished = |c: usize| by_run.iter().filter(|r| r[c].0).count();
    assert!(
        finished(0) < 12 && finished(0) > 0,
        "some ADRC runs end early"
    );
    assert_eq!(finished(1), 12);

    // A run a controller did not finish is lost by it; the partial
    // metrics of the unfinished run do not count.
    let (mut score, mut compared) = (0.0, 0);
    for [(a_done, a), (s_done, s)] in &by_run {
        let won = match (a_done, s_done) {
            (false, false) => continue,
            (true, false) => 1.0,
            (false, true) => 0.0,
            (true, true) if a < s => 1.0,
            (true, true) if a == s => 0.5,
            (true, true) => 0.0,
        };
        score += won;
        compared += 1;
    }
    let summary = json(&out.join("summary.json"));
    let paired = &summary["paired"];
    let rate = paired["adrc_win_rate"]["rmse_norm"].as_f64().unwrap();
    assert!((rate - score / f64::from(compared)).abs() < 1e-12, "{rate}");
    assert_eq!(paired["compared"], compared);
    assert_eq!(paired["only_smc_finished"], 12 - finished(0));
    assert!(paired["adrc_win_rate_both_finished"]["rmse_norm"].is_number());
    let adrc = &summary["controllers"]["adrc"];
    assert_eq!(adrc["finished"], finished(0));
    let share = adrc["finished_share"].as_f64().unwrap();
    assert!((share - finished(0) as f64 / 12.0).abs() < 1e-12);
    for kept in [
        "runs",
        "diverged",
        "ends",
        "barrier_violation_rate",
        "metrics",
    ] {
        assert!(!adrc[kept].is_null(), "summary field {kept} kept");
    }

    // The printed summary opens with the finished share.
    let stdout = String::from_utf8_lossy(&o.stdout);
    let first_row = stdout.lines().nth(2).unwrap_or("");
    assert!(
        first_row.starts_with("finished (share of runs)"),
        "{stdout}"
    );
    let expected = format!(
        "{} of 12 ({:.1} %)",
        finished(0),
        100.0 * finished(0) as f64 / 12.0
    );
    assert!(first_row.contains(&expected), "{first_row}");

    // mc_metrics counts the early ends in its legend.
    let figure = read(&out.join("figures/mc_metrics.svg"));
    let legend = format!(
        "ADRC ({} finished, ▲ {} ended early)",
        finished(0),
        12 - finished(0)
    );
    assert!(figure.contains(&legend), "no `{legend}` in mc_metrics");
}
