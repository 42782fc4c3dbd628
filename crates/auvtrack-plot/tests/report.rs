//! The HTML report built from hand-made output folders: panels follow the
//! recorded columns, early ends are shown, scenario text is inert, the
//! same folders give the same bytes, and a folder that is not an auvtrack
//! output is refused with a clear error.

use std::path::Path;

use auvtrack_core::closed_loop::Sample;
use auvtrack_plot::report::{Input, ReportError, render, write_report};

/// Write a run folder with one trace per controller, each with `columns`
/// and `rows` rows (values a smooth function of the row and column).
fn run_folder(dir: &Path, name: &str, controllers: &[(&str, &str)], columns: &[&str], rows: usize) {
    std::fs::create_dir_all(dir).unwrap();
    let mut files = vec!["scenario.toml".to_string(), "metrics.json".to_string()];
    let mut runs = serde_json::Map::new();
    let mut metrics = serde_json::Map::new();
    for (c, end) in controllers {
        let mut csv = columns.join(",") + "\n";
        for r in 0..rows {
            let row: Vec<String> = columns
                .iter()
                .enumerate()
                .map(|(k, col)| {
                    if *col == "t" {
                        format!("{}", r as f64 * 0.1)
                    } else if *col == "kb" {
                        "2.0".into()
                    } else {
                        format!("{}", ((r as f64) * 0.01 + k as f64).sin())
                    }
                })
                .collect();
            csv.push_str(&row.join(","));
            csv.push('\n');
        }
        std::fs::write(dir.join(format!("{c}.csv")), csv).unwrap();
        files.push(format!("{c}.csv"));
        let end_time = if *end == "finished" {
            (rows - 1) as f64 * 0.1
        } else {
            1.25
        };
        runs.insert(
            c.to_string(),
            serde_json::json!({"end": end, "end_time": end_time, "detail": "|θ| reached the limit", "samples": rows}),
        );
        metrics.insert(
            c.to_string(),
            serde_json::json!({"rmse_norm": 0.000382178, "max_norm_over_kb": 0.7957783, "barrier_violated": false, "barrier_violation_time": null}),
        );
    }
    files.push("manifest.json".into());
    let manifest = serde_json::json!({
        "tool": "auvtrack", "version": "0.1.0", "scenario": name, "scenario_source": "test",
        "scenario_sha256": "00", "status": "finished", "runs": runs, "files": files,
        "figures_seconds": null
    });
    std::fs::write(dir.join("manifest.json"), manifest.to_string()).unwrap();
    std::fs::write(
        dir.join("metrics.json"),
        serde_json::Value::Object(metrics).to_string(),
    )
    .unwrap();
    let scenario = format!(
        "name = {}\ndescription = {}\n[metrics]\nsteady_after = 20.0\nobserver_after = 5.0\n",
        toml_string(name),
        toml_string(
            "</script><script>window.__xss = 1</script> <img src=x onerror=alert(2)> [link](javascript:alert(3))"
        )
    );
    std::fs::write(dir.join("scenario.toml"), scenario).unwrap();
}

fn toml_string(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

/// The columns of an `auvtrack run` trace of the paper scenario.
const PAPER_COLUMNS: &[&str] = &Sample::COLUMNS;

/// The JSON data of a page.
fn data(page: &str) -> serde_json::Value {
    let start = page.find("id=\"report-data\">").unwrap() + "id=\"report-data\">".len();
    let end = start + page[start..].find("</script>").unwrap();
    serde_json::from_str(&page[start..end]).unwrap()
}

fn titles(page: &str) -> Vec<String> {
    data(page)["charts"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|c| c["title"].as_str().map(str::to_string))
        .collect()
}

#[test]
fn a_paper_shaped_run_gets_every_panel() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("paper");
    run_folder(
        &dir,
        "paper",
        &[("adrc", "finished"), ("smc", "finished")],
        PAPER_COLUMNS,
        300,
    );
    let page = render(&[Input::new(&dir)]).unwrap();
    let t = titles(&page);
    for expected in [
        "body-frame error xe with ±kb(t)",
        "barrier ratio |e|/kb(t)",
        "surge-speed error to the filtered virtual surge speed (u − u_d,TD)",
        "heading error to the virtual heading error (ψe − ψe*, wrapped)",
        "yaw moment τr: applied, commanded dashed",
        "pitch: D (solid) and RLESO D̂ (dashed)",
        "estimation error |D̂r − Dr| (log scale)",
        "TD v1 (dashed) against q_d",
        "TD v2 ≈ dr_d/dt",
    ] {
        assert!(t.iter().any(|x| x == expected), "missing {expected}: {t:?}");
    }
    assert!(!page.contains("id=\"roll\""), "no roll panel without phi");
    assert!(
        !page.contains("id=\"other\""),
        "every paper column has its panel"
    );
    let d = data(&page);
    let kinds: Vec<&str> = d["charts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["kind"].as_str().unwrap())
        .collect();
    assert!(kinds.contains(&"path3d") && kinds.contains(&"plane"));
    // Metrics at four significant digits, with the full value beside.
    assert!(page.contains(
        "data-run=\"1\" data-metric=\"rmse_norm\" data-value=\"0.000382178\">3.822e-4</td>"
    ));
    assert!(page.contains(">0.7958</td>"));
}

#[test]
fn a_run_without_barrier_observer_or_td_columns_gets_the_panels_it_can_fill() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("open");
    let columns = [
        "t", "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "xd", "yd", "zd",
        "theta_d", "psi_d", "delta_r", "delta_s", "n", "my_gain",
    ];
    run_folder(&dir, "open-loop", &[("mine", "finished")], &columns, 50);
    let page = render(&[Input::new(&dir)]).unwrap();
    let t = titles(&page);
    assert!(t.iter().any(|x| x == "x − xd (earth frame)"), "{t:?}");
    for absent in [
        "barrier ratio |e|/kb(t)",
        "estimation error |D̂u − Du| (log scale)",
        "TD v2 ≈ du_d/dt",
        "surge-speed error to the filtered virtual surge speed (u − u_d,TD)",
    ] {
        assert!(
            !t.iter().any(|x| x == absent),
            "{absent} without its columns: {t:?}"
        );
    }
    for present in [
        "roll angle φ",
        "roll rate p",
        "rudder angle δr (command dashed)",
        "propeller speed n (command dashed)",
        "my_gain",
    ] {
        assert!(t.iter().any(|x| x == present), "{present}: {t:?}");
    }
    assert!(page.contains("<th>mine</th>"));
}

#[test]
fn an_early_end_is_highlighted_with_time_and_reason() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("early");
    run_folder(
        &dir,
        "early",
        &[("adrc", "pitch_limit"), ("smc", "finished")],
        PAPER_COLUMNS,
        13,
    );
    let page = render(&[Input::new(&dir)]).unwrap();
    assert!(page.contains("<td class=\"early\" title=\"|θ| reached the limit\">ended early at t = 1.250 s: pitch_limit</td>"), "{}", &page[..2000]);
    let markers = &data(&page)["markers"];
    assert_eq!(markers[0]["t"], 1.25);
    assert_eq!(markers[0]["label"], "ADRC ended: pitch_limit");
}

#[test]
fn scenario_text_is_inert_and_data_cannot_close_its_element() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("xss");
    let hostile = "<img src=x onerror=window.__xss=4>";
    let mut columns = PAPER_COLUMNS.to_vec();
    let column = "</script><script>window.__xss=5</script>";
    columns.push(column);
    run_folder(&dir, hostile, &[("adrc", "finished")], &columns, 20);
    let page = render(&[Input::new(&dir)]).unwrap();
    let lower = page.to_ascii_lowercase();
    // The only <script> elements: the data block and the two embedded
    // scripts (uPlot, app.js), the only ones the policy lets run.
    assert_eq!(lower.matches("<script").count(), 3);
    assert_eq!(lower.matches("'sha256-").count(), 2);
    assert!(!lower.contains("<img"), "markup is escaped");
    assert!(page.contains("&lt;img src=x onerror=window.__xss=4&gt;"));
    assert!(page.contains("&lt;/script&gt;&lt;script&gt;window.__xss = 1"));
    // The hostile column is still shown (as text, through the JSON data).
    assert!(titles(&page).iter().any(|t| t == column));
    assert!(page.contains("Content-Security-Policy"));
}

#[test]
fn the_same_folders_give_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a");
    let b = tmp.path().join("b");
    run_folder(&a, "same", &[("adrc", "finished")], PAPER_COLUMNS, 40);
    run_folder(
        &b,
        "same",
        &[("adrc", "finished"), ("smc", "finished")],
        PAPER_COLUMNS,
        60,
    );
    let inputs = [Input::new(&a), Input::new(&b)];
    let out1 = tmp.path().join("one.html");
    let out2 = tmp.path().join("two.html");
    write_report(&inputs, &out1).unwrap();
    write_report(&inputs, &out2).unwrap();
    assert_eq!(std::fs::read(&out1).unwrap(), std::fs::read(&out2).unwrap());
    // Two folders of one scenario are told apart by folder name.
    let page = std::fs::read_to_string(&out1).unwrap();
    assert!(page.contains("a (same) · ADRC") && page.contains("b (same) · SMC"));
}

#[test]
fn long_runs_are_decimated_to_the_screen() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("long");
    run_folder(&dir, "long", &[("adrc", "finished")], PAPER_COLUMNS, 4_500);
    let page = render(&[Input::new(&dir)]).unwrap();
    let d = data(&page);
    let axis = d["charts"][3]["axis"].as_u64().unwrap() as usize;
    assert_eq!(d["columns"][axis].as_array().unwrap().len(), 4000);
}

#[test]
fn a_folder_that_is_not_an_output_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let e = render(&[Input::new(tmp.path())]).unwrap_err();
    assert!(matches!(e, ReportError::NotOutput { .. }));
    assert!(
        e.to_string().contains("is not an auvtrack output folder"),
        "{e}"
    );
    let missing = tmp.path().join("nothing-here");
    let e = render(&[Input::new(&missing)]).unwrap_err();
    assert!(e.to_string().contains("not a folder"), "{e}");
}
