//! A study's folder written from runs finished elsewhere (`study::save`,
//! what `RunResult.save` calls) holds the files `study::run` (`auvtrack
//! run`) writes, byte for byte, but for the manifest's timings and the
//! folder's path in the report.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::AtomicBool;

use auvtrack_sim::montecarlo::Entrant;
use auvtrack_sim::record::ColumnRecorder;
use auvtrack_sim::{ControllerKind, MetricsRecorder, Scenario};
use auvtrack_study::study;
use auvtrack_study::{ControllerRun, Options};

const ALL: Options = Options {
    plots: true,
    report: true,
    force: false,
    allow_large: false,
};

/// The paper scenario cut to `duration` s (its metric windows inside).
fn paper(duration: f64) -> Scenario {
    let mut s = Scenario::load("paper").unwrap();
    s.simulation.duration = duration;
    s
}

/// `kind` on `scenario` with its CSV's columns kept in memory.
fn simulate(scenario: &Scenario, kind: ControllerKind) -> ControllerRun {
    let mut metrics = MetricsRecorder::for_run(scenario, kind);
    let mut columns = ColumnRecorder::for_scenario(scenario);
    let never = AtomicBool::new(false);
    let outcome =
        auvtrack_sim::run(scenario, kind, &mut [&mut metrics, &mut columns], &never).unwrap();
    ControllerRun {
        controller: Entrant::Builtin(kind),
        outcome: outcome.outcome,
        metrics: metrics.metrics(),
        columns: columns.columns,
        plant: None,
    }
}

/// Every file below `dir` by its path relative to `dir`, with its bytes;
/// the timings of `manifest.json` and the hash of `report.html` (which
/// shows the folder) taken out, the folder's path in `report.html` masked.
fn masked_files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let name = path.strip_prefix(dir).unwrap().display().to_string();
            let mut bytes = std::fs::read(&path).unwrap();
            if name == "manifest.json" {
                let mut m: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
                for run in m["runs"].as_object_mut().unwrap().values_mut() {
                    let run = run.as_object_mut().unwrap();
                    assert!(run.remove("wall_seconds").is_some());
                    assert!(run.remove("steps_per_second").is_some());
                }
                let m = m.as_object_mut().unwrap();
                assert!(m.remove("figures_seconds").is_some());
                let sha = m["sha256"].as_object_mut().unwrap();
                assert!(sha.remove("report.html").is_some());
                bytes = serde_json::to_vec(&m).unwrap();
            } else if name == "report.html" {
                let folder = format!("<td>{}</td>", dir.display());
                let text = String::from_utf8(bytes).unwrap();
                assert!(text.contains(&folder), "the report shows its folder");
                bytes = text.replace(&folder, "<td>FOLDER</td>").into_bytes();
            }
            out.insert(name, bytes);
        }
    }
    out
}

#[test]
fn a_saved_study_holds_the_files_of_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = paper(30.0);
    let never = AtomicBool::new(false);
    let kinds = ControllerKind::BOTH;
    let run_dir = tmp.path().join("run");
    let ran = study::run(&scenario, "paper", &run_dir, &kinds, ALL, &never).unwrap();
    assert_eq!(ran.folder.failure(), None);
    let runs = kinds.iter().map(|&k| simulate(&scenario, k)).collect();
    let saved_dir = tmp.path().join("saved");
    let saved = study::save(&scenario, "paper", &saved_dir, runs, ALL).unwrap();
    assert_eq!(saved.folder.failure(), None);
    let (ran, saved) = (masked_files(&run_dir), masked_files(&saved_dir));
    assert!(ran.contains_key("figures/trajectory_3d.png") && ran.contains_key("README.md"));
    assert_eq!(
        ran.keys().collect::<Vec<_>>(),
        saved.keys().collect::<Vec<_>>()
    );
    for (name, bytes) in &ran {
        assert!(bytes == &saved[name], "{name} differs");
    }
}

#[test]
fn a_user_controller_is_saved_under_its_label() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = paper(25.0);
    let mut run = simulate(&scenario, ControllerKind::Adrc);
    run.controller = Entrant::User("mine".into());
    let out = tmp.path().join("mine");
    let options = Options {
        plots: false,
        report: false,
        ..ALL
    };
    let done = study::save(&scenario, "paper", &out, vec![run], options).unwrap();
    let files = &done.folder.manifest.files;
    assert!(files.contains(&"mine.csv".to_string()), "{files:?}");
    assert!(done.folder.manifest.runs.contains_key("mine"));
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.contains("`mine.csv`"));
    assert!(!out.join("figures").exists() && !out.join("report.html").exists());
}

#[test]
fn figure_rows_of_the_csv_rows_are_the_rows_the_figures_keep() {
    // 45 002 CSV rows (h = 0.01 s, every sample, last sample 45 001): the
    // figures keep every third row and the last.
    let mut scenario = paper(450.01);
    scenario.simulation.decimation = 1;
    let mut csv = ColumnRecorder::for_scenario(&scenario);
    let mut figures = ColumnRecorder::for_figures(&scenario);
    let never = AtomicBool::new(false);
    auvtrack_sim::run(
        &scenario,
        ControllerKind::Smc,
        &mut [&mut csv, &mut figures],
        &never,
    )
    .unwrap();
    assert_eq!(csv.columns.rows(), 45_002);
    assert_eq!(figures.columns.rows(), 15_001 + 1);
    assert_eq!(csv.columns.figure_rows(&scenario), figures.columns);
}
