//! `auvtrack scenario draw`: run I of a campaign as a plain scenario file,
//! which run alone gives row I of the campaign.

use std::fs;

mod support;

use support::{auvtrack, json};

#[test]
fn a_drawn_run_alone_gives_its_campaign_row() {
    let tmp = tempfile::tempdir().unwrap();
    fs::write(
        tmp.path().join("c.toml"),
        "name = \"c\"\n[simulation]\nduration = 3.0\n[metrics]\nsteady_after = 1.0\nobserver_after = 1.0\n\
         [sensors.x]\nsigma = 0.01\n\
         [montecarlo]\n\"model.true_factors.m11\" = { uniform = [0.8, 1.2] }\n\"initial.x\" = { uniform = [-1.5, -0.5] }\n",
    )
    .unwrap();
    let o = auvtrack(
        &[
            "mc",
            "c.toml",
            "--runs",
            "3",
            "--seed",
            "7",
            "--out",
            "camp",
            "--no-plots",
            "--quiet",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = auvtrack(
        &[
            "scenario",
            "draw",
            "c.toml",
            "--seed",
            "7",
            "--run",
            "2",
            "--out",
            "run2.toml",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = fs::read_to_string(tmp.path().join("run2.toml")).unwrap();
    assert!(!text.contains("[montecarlo]"), "a plain scenario");
    // Nothing is replaced.
    let again = auvtrack(
        &[
            "scenario",
            "draw",
            "c.toml",
            "--seed",
            "7",
            "--run",
            "2",
            "--out",
            "run2.toml",
        ],
        tmp.path(),
    );
    assert_eq!(again.status.code(), Some(2));
    let o = auvtrack(
        &["run", "run2.toml", "--out", "one", "--no-plots", "--quiet"],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let metrics = json(&tmp.path().join("one/metrics.json"));
    let runs = fs::read_to_string(tmp.path().join("camp/runs.csv")).unwrap();
    let mut lines = runs.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let mut seen = 0;
    for line in lines {
        let fields: Vec<&str> = line.split(',').collect();
        if fields[0] != "2" {
            continue;
        }
        let controller = fields[col("controller")];
        for metric in [
            "rmse_norm",
            "max_norm_over_kb",
            "iabs_tau_u",
            "max_measured_norm_over_kb",
        ] {
            let row: f64 = fields[col(metric)].parse().unwrap();
            let alone = metrics[controller][metric].as_f64().unwrap();
            assert_eq!(row.to_bits(), alone.to_bits(), "{controller} {metric}");
        }
        seen += 1;
    }
    assert_eq!(seen, 2, "both controllers' rows");
}
