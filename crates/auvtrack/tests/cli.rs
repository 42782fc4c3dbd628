//! The `auvtrack` program as a user runs it: the paper study and the
//! acceptance checks of docs/model.md §20 (1–6), the output interface, exit
//! codes, and bad input.

mod support;

use std::path::{Path, PathBuf};

use serde_json::Value;
use support::{auvtrack, json};

fn metric(m: &Value, controller: &str, name: &str) -> f64 {
    m[controller][name]
        .as_f64()
        .unwrap_or_else(|| panic!("{controller}.{name} missing in metrics.json"))
}

const SPEC_O_HEADER: &str = "t,x,y,z,theta,psi,u,v,w,q,r,xd,yd,zd,theta_d,psi_d,tau_u,tau_q,tau_r,Du_hat,Dv_hat,Dw_hat,Dq_hat,Dr_hat,Du,Dv,Dw,Dq,Dr,xe,ye,ze,kb,ud,qd,rd,ud_td,qd_td,rd_td,dud_td,dqd_td,drd_td,theta_star,psie_star,dtheta_star,dpsie_star";

fn paper_run(dir: &Path) -> PathBuf {
    let out = dir.join("paper");
    let o = auvtrack(
        &[
            "run",
            "--out",
            out.to_str().unwrap(),
            "--no-plots",
            "--quiet",
        ],
        dir,
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.stdout.is_empty(), "--quiet prints nothing");
    out
}

#[test]
fn paper_study_passes_the_acceptance_checks() {
    let tmp = tempfile::tempdir().unwrap();
    let out = paper_run(tmp.path());
    let m = json(&out.join("metrics.json"));
    let manifest = json(&out.join("manifest.json"));

    // M.3-1 stability: both runs reach 150 s and every recorded value is finite.
    assert_eq!(manifest["status"], "finished");
    for c in ["adrc", "smc"] {
        assert_eq!(manifest["runs"][c]["end"], "finished");
        assert_eq!(manifest["runs"][c]["samples"], 15001);
        let text = std::fs::read_to_string(out.join(format!("{c}.csv"))).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next(),
            Some(SPEC_O_HEADER),
            "{c}.csv header is exactly docs/model.md §21"
        );
        let rows: Vec<&str> = lines.collect();
        assert_eq!(rows.len(), 1501, "one row every 10 samples, t = 0 … 150 s");
        for row in &rows {
            for field in row.split(',') {
                let x: f64 = field.parse().unwrap();
                assert!(x.is_finite(), "{c}.csv holds {field}");
            }
        }
        let t_last: f64 = rows
            .last()
            .unwrap()
            .split(',')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(t_last, 150.0, "the last row is t = 150 s");
    }

    // M.3-2 constraint: the ADRC keeps |e| inside kb(t) with margin.
    let ratio = metric(&m, "adrc", "max_norm_over_kb");
    assert!(ratio < 0.9, "ADRC max |e|/kb = {ratio}");
    assert_eq!(m["adrc"]["barrier_violated"], false);
    assert!(m["adrc"]["barrier_violation_time"].is_null());

    // M.3-3 convergence.
    for axis in ["x", "y", "z"] {
        let rmse = metric(&m, "adrc", &format!("rmse_{axis}"));
        let max_ss = metric(&m, "adrc", &format!("max_abs_{axis}_ss"));
        assert!(rmse < 1e-3, "ADRC rmse_{axis} = {rmse}");
        assert!(max_ss < 2e-3, "ADRC max_abs_{axis}_ss = {max_ss}");
    }

    // M.3-4 observer: RLESO error below 5 % of the disturbance's RMS.
    for ch in ["Du", "Dv", "Dw", "Dq", "Dr"] {
        let err = metric(&m, "adrc", &format!("eso_rmse_{ch}"));
        let rms = metric(&m, "adrc", &format!("{ch}_rms"));
        assert!(err < 0.05 * rms, "{ch}: RLESO RMSE {err} vs RMS {rms}");
    }

    // M.3-5 comparison: ADRC at least 10× better per axis, less pitch/yaw effort.
    for axis in ["x", "y", "z"] {
        let name = format!("rmse_{axis}");
        let (a, s) = (metric(&m, "adrc", &name), metric(&m, "smc", &name));
        assert!(10.0 * a < s, "{name}: ADRC {a} vs SMC {s}");
    }
    for name in ["iabs_tau_q", "iabs_tau_r"] {
        assert!(metric(&m, "adrc", name) < metric(&m, "smc", name), "{name}");
    }

    // M.3-6 (informative in the spec; pinned here because the run is
    // deterministic): without the BLF the SMC crosses kb(t).
    assert!(metric(&m, "smc", "max_norm_over_kb") > 1.0);
    assert_eq!(m["smc"]["barrier_violated"], true);

    // The resolved scenario re-runs to the same numbers.
    let again = tmp.path().join("again");
    let o = auvtrack(
        &[
            "run",
            out.join("scenario.toml").to_str().unwrap(),
            "--out",
            again.to_str().unwrap(),
            "--no-plots",
            "--quiet",
        ],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(
        std::fs::read(out.join("adrc.csv")).unwrap(),
        std::fs::read(again.join("adrc.csv")).unwrap()
    );
    assert_eq!(json(&again.join("metrics.json")), m);
}

#[test]
fn default_run_prints_the_table_and_replaces_its_own_folder() {
    let tmp = tempfile::tempdir().unwrap();
    for _ in 0..2 {
        let o = auvtrack(&["run", "--no-plots", "--controller", "adrc"], tmp.path());
        assert_eq!(
            o.status.code(),
            Some(0),
            "stderr: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            stdout.contains("ADRC") && stdout.contains("max |e|/kb"),
            "{stdout}"
        );
    }
    let out = tmp.path().join("runs/paper");
    assert!(out.join("adrc.csv").exists() && !out.join("smc.csv").exists());
    let m = json(&out.join("metrics.json"));
    assert!(m.get("smc").is_none() && m.get("adrc").is_some());
}

#[test]
fn foreign_output_folder_is_refused_even_with_force() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("mine");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "keep me").unwrap();
    for force in [false, true] {
        let mut args = vec!["run", "--out", "mine", "--no-plots", "--quiet"];
        if force {
            args.push("--force");
        }
        let o = auvtrack(&args, tmp.path());
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains("notes.txt"));
        assert!(out.join("notes.txt").exists());
    }
}

#[test]
fn a_run_that_loses_the_barrier_ends_early_with_everything_written() {
    // Spec N.4: kb0 = 2.0 m with λ = 0.5 1/s shrinks faster than the vehicle can follow.
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("tight.toml");
    std::fs::write(
        &file,
        "name = \"tight\"\n[controller.barrier]\nkb0 = 2.0\nlambda = 0.5\n",
    )
    .unwrap();
    let o = auvtrack(
        &[
            "run",
            "tight.toml",
            "--no-plots",
            "--quiet",
            "--controller",
            "adrc",
        ],
        tmp.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(1),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("barrier") && stderr.contains("t = "),
        "{stderr}"
    );
    let out = tmp.path().join("runs/tight");
    let manifest = json(&out.join("manifest.json"));
    assert_eq!(manifest["status"], "ended_early");
    assert_eq!(manifest["runs"]["adrc"]["end"], "barrier_lost");
    let end_time = manifest["runs"]["adrc"]["end_time"].as_f64().unwrap();
    assert!(end_time > 0.0 && end_time < 1.0, "lost at {end_time} s");
    let csv = std::fs::read_to_string(out.join("adrc.csv")).unwrap();
    let last = csv.lines().last().unwrap();
    let t_last: f64 = last.split(',').next().unwrap().parse().unwrap();
    assert!(
        (t_last - end_time).abs() < 1e-12,
        "the CSV ends with the last sample"
    );
    assert!(
        json(&out.join("metrics.json"))["adrc"]["max_norm_over_kb"]
            .as_f64()
            .unwrap()
            >= 1.0
    );
}

#[test]
fn bad_scenario_is_exit_code_2_with_the_place_named() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("bad.toml"),
        "[controller.gains]\nk1 = -0.3\n",
    )
    .unwrap();
    let o = auvtrack(&["run", "bad.toml", "--no-plots"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("bad.toml")
            && stderr.contains("controller.gains.k1")
            && stderr.contains("-0.3"),
        "{stderr}"
    );
    assert!(
        !tmp.path().join("runs").exists(),
        "nothing is written for bad input"
    );

    std::fs::write(
        tmp.path().join("typo.toml"),
        "[controller.barrier]\nkb_infty = 0.1\n",
    )
    .unwrap();
    let o = auvtrack(&["validate", "typo.toml"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("typo.toml:2:1") && stderr.contains("did you mean `kb_inf`"),
        "{stderr}"
    );

    let o = auvtrack(&["run", "no-such-scenario"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("built-in: paper"));
}

#[test]
fn builtin_scenarios_are_listed_shown_and_valid() {
    let tmp = tempfile::tempdir().unwrap();
    let o = auvtrack(&["scenario", "list"], tmp.path());
    assert_eq!(o.status.code(), Some(0));
    let list = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(list.lines().next().unwrap().starts_with("paper"));
    for line in list.lines() {
        let name = line.split_whitespace().next().unwrap();
        let shown = auvtrack(&["scenario", "show", name], tmp.path());
        assert_eq!(shown.status.code(), Some(0));
        let file = tmp.path().join(format!("{name}.toml"));
        std::fs::write(&file, &shown.stdout).unwrap();
        let v = auvtrack(&["validate", file.to_str().unwrap()], tmp.path());
        assert_eq!(
            v.status.code(),
            Some(0),
            "{name}: {}",
            String::from_utf8_lossy(&v.stderr)
        );
    }
}

#[test]
fn figures_mark_the_early_end_and_draw_the_waypoints() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("tight-path.toml"),
        r#"name = "tight-path"
[simulation]
duration = 20.0
[metrics]
steady_after = 10.0
[controller.barrier]
kb0 = 2.0
lambda = 0.5
[trajectory]
kind = "waypoints"
waypoints = [
    { t = 0.0, x = 0.0, y = 0.0, z = 0.0 },
    { t = 10.0, x = 10.0, y = 2.0, z = 1.0 },
    { t = 20.0, x = 18.0, y = 8.0, z = 2.0 },
]
"#,
    )
    .unwrap();
    let o = auvtrack(&["run", "tight-path.toml", "--quiet"], tmp.path());
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let out = tmp.path().join("runs/tight-path");
    let manifest = json(&out.join("manifest.json"));
    assert_eq!(manifest["runs"]["adrc"]["end"], "barrier_lost");
    let end_time = manifest["runs"]["adrc"]["end_time"].as_f64().unwrap();
    let when = format!("{end_time:.2}");
    let when = when.trim_end_matches('0').trim_end_matches('.');
    let note = format!("ADRC ended early at t = {when} s: barrier lost");
    for figure in ["position_errors", "controls", "velocity_errors"] {
        let svg = std::fs::read_to_string(out.join(format!("figures/{figure}.svg"))).unwrap();
        assert!(svg.contains(&note), "{figure} lacks `{note}`");
    }
    let xy = std::fs::read_to_string(out.join("figures/trajectory_xy.svg")).unwrap();
    assert!(xy.contains("waypoints"), "no waypoints on the top view");
    assert_eq!(
        xy.matches("<circle").count(),
        3 + 1,
        "3 waypoints and the legend symbol"
    );
}

#[test]
fn a_file_named_like_a_built_in_scenario_is_named_in_a_warning() {
    let tmp = tempfile::tempdir().unwrap();
    for name in ["paper", "paper-mc"] {
        std::fs::write(tmp.path().join(name), "name = \"mine\"\n").unwrap();
    }
    let warning = |name: &str| {
        format!(
            "warning: `{name}` is the built-in scenario; a file ./{name} exists: write ./{name} to read it"
        )
    };
    let err = |o: &std::process::Output| String::from_utf8_lossy(&o.stderr).into_owned();
    let o = auvtrack(&["validate", "paper"], tmp.path());
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert!(err(&o).contains(&warning("paper")), "{}", err(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("valid scenario `paper`"));
    // The file, named as a path: no warning.
    let o = auvtrack(&["validate", "./paper"], tmp.path());
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert!(!err(&o).contains("warning"), "{}", err(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("valid scenario `mine`"));
    // Every command that takes a scenario warns (these then stop early).
    for args in [
        &["run", "paper", "--controller", "alos"][..],
        &["scenario", "draw", "paper-mc", "--seed", "1", "--run", "0"],
        &["fmu", "paper", "--part", "plant", "--out", "x.fmu"],
        &["mc", "paper", "--runs", "2", "--seed", "1"],
        &[
            "tune",
            "paper",
            "--param",
            "controller.gains.k1=0.1..1.0",
            "--runs",
            "1",
            "--seed",
            "1",
            "--log-scale",
            "k9",
        ],
    ] {
        let o = auvtrack(args, tmp.path());
        let name = args[if args[0] == "scenario" { 2 } else { 1 }];
        assert!(err(&o).contains(&warning(name)), "{args:?}: {}", err(&o));
    }
    // The folder records the built-in as its source, the scenario that ran:
    // once the file is gone, the same command replaces it without --force.
    let run = [
        "run",
        "paper",
        "--controller",
        "adrc",
        "--no-plots",
        "--no-report",
        "--out",
        "out",
    ];
    let o = auvtrack(&run, tmp.path());
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    std::fs::remove_file(tmp.path().join("paper")).unwrap();
    let o = auvtrack(&run, tmp.path());
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
}
