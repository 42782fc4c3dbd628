//! `report.html` in the output folders of `run` and `mc`, `--no-report`,
//! and `auvtrack report DIR… --out FILE` (bad folders, early ends,
//! determinism).

mod support;

use std::path::Path;

use support::{auvtrack, json};

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A short paper-like scenario named `name`, written to `dir/name.toml`.
fn short(dir: &Path, name: &str, extra: &str) -> String {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(
        &path,
        format!("name = \"{name}\"\n[simulation]\nduration = 25.0\n{extra}"),
    )
    .unwrap();
    path.to_str().unwrap().to_string()
}

fn run(dir: &Path, scenario: &str, out: &str, extra: &[&str]) -> i32 {
    let mut args = vec!["run", scenario, "--out", out, "--quiet"];
    args.extend_from_slice(extra);
    let o = auvtrack(&args, dir);
    let code = o.status.code().unwrap_or(-1);
    assert!(code == 0 || code == 1, "exit {code}: {}", stderr(&o));
    code
}

#[test]
fn run_writes_a_deterministic_report_listed_in_the_manifest() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let s = short(dir, "short", "");
    run(dir, &s, "one", &[]);
    run(dir, &s, "two", &[]);
    let one = std::fs::read_to_string(dir.join("one/report.html")).unwrap();
    let two = std::fs::read_to_string(dir.join("two/report.html")).unwrap();
    // The page names its folder; apart from that the bytes are the same.
    assert_eq!(
        one.replace("<td>one</td>", ""),
        two.replace("<td>two</td>", "")
    );
    assert!(
        one.contains("<td>one</td>"),
        "the committed folder, not the staging one"
    );
    assert!(!one.contains(".partial-"));
    let files = json(&dir.join("one/manifest.json"))["files"].clone();
    assert!(
        files.as_array().unwrap().iter().any(|f| f == "report.html"),
        "{files}"
    );
}

#[test]
fn every_metric_of_metrics_json_has_a_label_and_a_window_in_the_report() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // Guidance options on, so that the loop-gain metrics have values.
    let s = short(
        dir,
        "labels",
        "[controller.guidance]\nderivative = \"limited\"\n",
    );
    run(dir, &s, "out", &["--controller", "adrc"]);
    let page = std::fs::read_to_string(dir.join("out/report.html")).unwrap();
    let metrics = json(&dir.join("out/metrics.json"));
    let adrc = metrics["adrc"].as_object().expect("metrics of the ADRC");
    assert!(adrc.len() > 30, "{metrics}");
    for (name, value) in adrc {
        if value.is_null() {
            continue; // a metric no run has a value of is left out of the table
        }
        let row = format!("<tr><th title=\"{name}\">");
        let at = page
            .find(&row)
            .unwrap_or_else(|| panic!("no table row for {name}"));
        let rest = &page[at + row.len()..];
        let label = &rest[..rest.find("</th>").unwrap()];
        assert_ne!(label, name, "{name} is shown by its bare name");
        let window = &rest[rest.find("<td class=\"window\">").unwrap() + 19..];
        assert!(
            !window.starts_with('<'),
            "{name} has no window: {}",
            &window[..40]
        );
    }
}

#[test]
fn no_report_and_no_plots_turn_the_report_off() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let s = short(dir, "short", "");
    run(dir, &s, "a", &["--no-report"]);
    assert!(!dir.join("a/report.html").exists());
    assert!(dir.join("a/figures").is_dir(), "figures still drawn");
    run(dir, &s, "b", &["--no-plots"]);
    assert!(!dir.join("b/report.html").exists());
    assert!(!dir.join("b/figures").exists());
    let files = json(&dir.join("b/manifest.json"))["files"].clone();
    assert!(!files.as_array().unwrap().iter().any(|f| f == "report.html"));
}

#[test]
fn report_compares_folders_and_refuses_other_folders() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let a = short(dir, "alpha", "");
    let b = short(dir, "beta", "[controller.barrier]\nkb0 = 3.0\n");
    run(dir, &a, "alpha", &["--no-plots"]);
    run(dir, &b, "beta", &["--no-plots"]);
    let o = auvtrack(
        &["report", "alpha", "beta", "--out", "both.html", "--quiet"],
        dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let page = std::fs::read_to_string(dir.join("both.html")).unwrap();
    for label in ["alpha · ADRC", "alpha · SMC", "beta · ADRC", "beta · SMC"] {
        assert!(page.contains(label), "{label}");
    }

    std::fs::create_dir(dir.join("photos")).unwrap();
    std::fs::write(dir.join("photos/cat.jpg"), "not a run").unwrap();
    let o = auvtrack(&["report", "alpha", "photos", "--out", "x.html"], dir);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("photos is not an auvtrack output folder: it has no manifest.json"),
        "{err}"
    );
    assert!(!dir.join("x.html").exists(), "nothing written");

    // A file changed after auvtrack wrote it is refused, naming it.
    std::fs::write(dir.join("beta/adrc.csv"), "t,x\n1,2\n").unwrap();
    let o = auvtrack(&["report", "alpha", "beta", "--out", "y.html"], dir);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("`adrc.csv` changed since auvtrack wrote it"),
        "{err}"
    );
    assert!(!dir.join("y.html").exists(), "nothing written");
}

#[test]
fn a_run_that_ends_early_gets_a_report_showing_the_end() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let s = short(dir, "steep", "pitch_limit_deg = 5.0\n");
    assert_eq!(run(dir, &s, "steep", &["--no-plots"]), 1);
    let o = auvtrack(&["report", "steep", "--out", "steep.html", "--quiet"], dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let page = std::fs::read_to_string(dir.join("steep.html")).unwrap();
    assert!(
        page.contains("ended early at t = "),
        "early end in the metrics table"
    );
    assert!(page.contains("pitch_limit"));
    assert!(
        page.contains("\"kind\":\"end\""),
        "an end marker on the time axes"
    );
}

#[test]
fn mc_writes_a_campaign_report() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let s = short(
        dir,
        "draws",
        "[montecarlo]\n\"initial.x\" = { uniform = [-1.5, -0.5] }\n",
    );
    let o = auvtrack(
        &[
            "mc",
            &s,
            "--runs",
            "4",
            "--seed",
            "3",
            "--out",
            "mc",
            "--quiet",
            "--no-plots",
        ],
        dir,
    );
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    assert!(
        !dir.join("mc/report.html").exists(),
        "--no-plots: no report"
    );
    let o = auvtrack(
        &[
            "mc", &s, "--runs", "4", "--seed", "3", "--out", "mc", "--quiet",
        ],
        dir,
    );
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    let page = std::fs::read_to_string(dir.join("mc/report.html")).unwrap();
    assert!(page.contains("Monte Carlo campaign: draws (4 runs)"));
    assert!(page.contains("How the runs ended"));
    assert!(page.contains("initial.x"));
    // A run compared with a campaign: the run's curves name their folder
    // too (they were labelled by controller alone).
    let one = short(dir, "single", "");
    run(dir, &one, "single", &["--no-plots"]);
    let o = auvtrack(&["report", "single", "mc", "--out", "both.html"], dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let page = std::fs::read_to_string(dir.join("both.html")).unwrap();
    for label in ["single · ADRC", "single · SMC"] {
        assert!(page.contains(label), "{label}");
    }
}
