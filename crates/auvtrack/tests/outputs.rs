//! Output folders that explain themselves: a `README.md` listing every CSV
//! column and metric, a versioned manifest with structured end details,
//! `psi_d` recorded continuous, and the measured-error barrier ratio beside
//! the true one.

mod support;

use std::path::Path;

use serde_json::Value;
use support::{auvtrack, json};

fn run(dir: &Path, scenario: &str, extra: &[&str]) -> (std::process::Output, std::path::PathBuf) {
    let out = dir.join("out");
    let mut args = vec![
        "run",
        scenario,
        "--no-plots",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    (auvtrack(&args, dir), out)
}

/// Column `name` of a per-step CSV.
fn column(csv: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(i).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn a_run_folder_explains_its_columns_and_metrics_and_is_versioned() {
    let tmp = tempfile::tempdir().unwrap();
    let (o, out) = run(tmp.path(), "paper", &["--controller", "adrc"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let readme = std::fs::read_to_string(out.join("README.md")).expect("README.md is written");
    let csv = std::fs::read_to_string(out.join("adrc.csv")).unwrap();
    for name in csv.lines().next().unwrap().split(',') {
        assert!(
            readme.contains(&format!("| `{name}` |")),
            "column {name} not explained"
        );
    }
    let metrics = json(&out.join("metrics.json"));
    let Value::Object(adrc) = &metrics["adrc"] else {
        panic!("{metrics}")
    };
    for name in adrc.keys() {
        assert!(
            readme.contains(&format!("| `{name}` |")),
            "metric {name} not explained"
        );
    }
    assert!(
        readme.contains("t ≥ steady_after = 20 s"),
        "windows are named"
    );
    assert!(readme.contains("max_abs_x"), "max_abs_x is explained");
    assert!(readme.contains("measured"), "true vs measured is explained");

    let manifest = json(&out.join("manifest.json"));
    assert_eq!(manifest["format_version"], 4, "{manifest}");
    assert_eq!(manifest["command"], "run");
    assert!(
        manifest["runs"]["adrc"]["detail"].is_null(),
        "finished: no detail"
    );
    let files: Vec<&str> = manifest["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    assert!(files.contains(&"README.md"), "{files:?}");

    // Ideal sensors: the measured-error ratio is the true one.
    assert_eq!(
        metrics["adrc"]["max_measured_norm_over_kb"],
        metrics["adrc"]["max_norm_over_kb"]
    );
}

#[test]
fn psi_d_is_recorded_continuous_like_psi() {
    let tmp = tempfile::tempdir().unwrap();
    let (o, out) = run(tmp.path(), "paper", &["--controller", "smc"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let csv = out.join("smc.csv");
    let (psi, psi_d) = (column(&csv, "psi"), column(&csv, "psi_d"));
    // The helix turns by 0.05 rad/s: 7.5 rad in 150 s, past π.
    assert!(psi_d.last().unwrap() > &6.0, "{:?}", psi_d.last());
    for k in 1..psi_d.len() {
        assert!(
            (psi_d[k] - psi_d[k - 1]).abs() < 0.1,
            "psi_d jumps at row {k}"
        );
        let e = psi[k] - psi_d[k];
        assert!(e.abs() < 1.0, "psi − psi_d = {e} at row {k}");
    }
    // The branch nearest ψ(0) = 0.
    assert!(psi_d[0].abs() < std::f64::consts::PI);
}

#[test]
fn with_sensor_noise_the_measured_and_true_errors_are_named_apart() {
    // Noisy position sensors and a tight barrier: the ADRC's own test, on
    // the measured error, ends the run.
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("noisy.toml"),
        "name = \"noisy\"\n[simulation]\nduration = 30.0\n[controller.barrier]\nkb0 = 2.0\nlambda = 0.5\n\
         [sensors.x]\nsigma = 0.05\n[sensors.y]\nsigma = 0.05\n",
    )
    .unwrap();
    let (o, out) = run(tmp.path(), "noisy.toml", &["--controller", "adrc"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("measured position error") && err.contains("true |e| ="),
        "{err}"
    );
    let manifest = json(&out.join("manifest.json"));
    let detail = &manifest["runs"]["adrc"]["detail"];
    assert_eq!(detail["reason"], "barrier_lost", "{manifest}");
    assert!(detail["message"].as_str().unwrap().contains("measured"));
    let m = json(&out.join("metrics.json"));
    let measured = m["adrc"]["max_measured_norm_over_kb"].as_f64().unwrap();
    let truth = m["adrc"]["max_norm_over_kb"].as_f64().unwrap();
    assert!(measured >= 1.0, "the measured error reached kb: {measured}");
    assert_ne!(measured, truth, "noise separates the two");
}

#[test]
fn a_campaign_folder_explains_itself_and_its_details_are_structured() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("tight-mc.toml"),
        "name = \"tight-mc\"\n[simulation]\nduration = 2.0\n[metrics]\nsteady_after = 1.0\n\
         observer_after = 0.5\n[controller.barrier]\nkb0 = 2.0\nlambda = 0.5\n\
         [montecarlo]\n\"controller.barrier.lambda\" = { uniform = [0.5, 40.0] }\n",
    )
    .unwrap();
    let out = tmp.path().join("mc");
    let o = auvtrack(
        &[
            "mc",
            "tight-mc.toml",
            "--runs",
            "4",
            "--seed",
            "1",
            "--no-plots",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let readme = std::fs::read_to_string(out.join("README.md")).expect("README.md is written");
    for name in [
        "runs.csv",
        "ratio_traces.csv",
        "envelope.csv",
        "summary.json",
        "max_measured_norm_over_kb",
        "controller.barrier.lambda",
    ] {
        assert!(readme.contains(name), "{name}");
    }
    let manifest = json(&out.join("manifest.json"));
    assert_eq!(manifest["format_version"], 4);
    assert_eq!(manifest["command"], "mc");
    assert!(manifest["campaign"]["seed"].is_number(), "{manifest}");
    let text = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let mut rows = csv_rows(&text);
    let header = rows.remove(0);
    let end = header.iter().position(|h| h == "end").unwrap();
    let detail = header.iter().position(|h| h == "detail").unwrap();
    let mut early = 0;
    for row in &rows {
        if row[end] == "finished" {
            assert_eq!(row[detail], "");
        } else {
            early += 1;
            let d: Value = serde_json::from_str(&row[detail]).expect("detail is JSON");
            assert_eq!(d["reason"], row[end].as_str());
            assert!(d["time"].is_number() && d["state"]["x"].is_number(), "{d}");
        }
    }
    assert!(early > 0, "a fast-shrinking barrier ends some run early");
}

/// A minimal CSV reader (quoted fields with doubled quotes).
fn csv_rows(text: &str) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let mut row = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            (true, '"') => quoted = false,
            (true, c) => field.push(c),
            (false, '"') => quoted = true,
            (false, ',') => row.push(std::mem::take(&mut field)),
            (false, '\n') => {
                row.push(std::mem::take(&mut field));
                rows.push(std::mem::take(&mut row));
            }
            (false, c) => field.push(c),
        }
    }
    rows
}

#[test]
fn the_printed_table_shows_the_measured_ratio_only_when_sensors_differ() {
    let tmp = tempfile::tempdir().unwrap();
    let row = "max |e|/kb, measured error";
    for (scenario, shown) in [("sensor-noise", true), ("paper", false)] {
        let out = tmp.path().join(scenario);
        let o = auvtrack(
            &[
                "run",
                scenario,
                "--controller",
                "adrc",
                "--no-plots",
                "--out",
                out.to_str().unwrap(),
            ],
            tmp.path(),
        );
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert_eq!(stdout.contains(row), shown, "{scenario}: {stdout}");
    }
}
