//! What `auvtrack run` says about a run that went wrong for a reason the
//! user can act on: the barrier crossed by noise rather than by the vehicle,
//! commands no real vehicle could follow, an open-loop run reported as a
//! tracking run.

mod support;

use std::path::Path;
use std::process::Output;

use support::{auvtrack, json};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// The ADRC's run stopped by noise: σ = 2 cm on each position against
/// kb∞ = 5 cm (the measured |e| reaches kb(t) at t ≈ 16 s, the true |e| is
/// about 2 % of it).
const NOISY: &str = "[simulation]\nduration = 20.0\n[metrics]\nsteady_after = 10.0\n\
    [sensors.x]\nsigma = 0.02\n[sensors.y]\nsigma = 0.02\n[sensors.z]\nsigma = 0.02\n\
    [controller.barrier]\nkb_inf = 0.05\n";

#[test]
fn a_barrier_crossed_by_the_measurement_only_says_so_and_names_the_remedies() {
    let tmp = tempfile::tempdir().unwrap();
    let noisy = write(tmp.path(), "noisy.toml", NOISY);
    let o = auvtrack(&["run", &noisy, "--no-plots", "--quiet"], tmp.path());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    let manifest = json(&tmp.path().join("runs/noisy/manifest.json"));
    assert_eq!(
        manifest["runs"]["adrc"]["end"], "barrier_lost",
        "{manifest}"
    );
    let message = manifest["runs"]["adrc"]["detail"]["message"]
        .as_str()
        .unwrap()
        .to_string();
    for words in [
        "the true error is well inside the barrier",
        "the measurement crossed it, not the vehicle",
        "`[controller.barrier] on_loss = \"quadratic\"`",
        "a wider `controller.barrier.kb_inf`",
        "`sensors.<state>.sigma`",
    ] {
        assert!(message.contains(words), "detail lacks {words:?}: {message}");
        assert!(err.contains(words), "stderr lacks {words:?}: {err}");
    }
}

#[test]
fn a_barrier_crossed_by_the_vehicle_names_no_sensor_remedy() {
    let tmp = tempfile::tempdir().unwrap();
    // Without sensors the measured error is the true one.
    let tight = write(
        tmp.path(),
        "tight.toml",
        "[simulation]\nduration = 5.0\n[metrics]\nsteady_after = 1.0\nobserver_after = 1.0\n\
         [controller.barrier]\nkb0 = 1.75\nkb_inf = 0.001\nlambda = 5.0\n",
    );
    let o = auvtrack(&["run", &tight, "--no-plots", "--quiet"], tmp.path());
    let err = stderr(&o);
    assert!(err.contains("its barrier was lost"), "{err}");
    assert!(!err.contains("well inside"), "{err}");
}

/// 30 m behind the helix start (kb0 widened to allow it), without actuator
/// limits: the controllers command tens of kilonewtons.
const FAR: &str = "[simulation]\nduration = 2.0\n[metrics]\nsteady_after = 1.0\nobserver_after = 1.0\n\
    [initial]\nx = -30.0\n[controller.barrier]\nkb0 = 40.0\n";

#[test]
fn an_unbounded_command_past_the_vehicles_range_is_a_warning_naming_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    let far = write(tmp.path(), "far.toml", FAR);
    let o = auvtrack(&["run", &far, "--no-plots", "--quiet"], tmp.path());
    let err = stderr(&o);
    let manifest = json(&tmp.path().join("runs/far/manifest.json"));
    let warnings: Vec<&str> = manifest["warnings"]
        .as_array()
        .unwrap_or_else(|| panic!("no warnings in {manifest}"))
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    let adrc = warnings
        .iter()
        .find(|w| w.starts_with("ADRC: peak |τu| = "))
        .unwrap_or_else(|| panic!("{warnings:?}"));
    assert!(adrc.contains("beyond the 2000 N"), "{adrc}");
    assert!(adrc.contains("`actuators.tau_u.limit`"), "{adrc}");
    let peak = adrc_peak_tau_u(&tmp.path().join("runs/far/metrics.json"));
    assert!(adrc.contains(&format!("{peak:.3e} N")), "{adrc} vs {peak}");
    for w in &warnings {
        assert!(err.contains(&format!("warning: {w}")), "{err}");
    }
    // With the surge input limited, its warning goes (the others stay).
    let limited = write(
        tmp.path(),
        "limited.toml",
        &format!("{FAR}[actuators.tau_u]\nlimit = 1500.0\n"),
    );
    let o = auvtrack(&["run", &limited, "--no-plots", "--quiet"], tmp.path());
    assert!(!stderr(&o).contains("τu|"), "{}", stderr(&o));
    // The paper run has none.
    let o = auvtrack(&["run", "--no-plots", "--quiet"], tmp.path());
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    let paper = json(&tmp.path().join("runs/paper/manifest.json"));
    assert!(paper.get("warnings").is_none(), "{paper}");
}

/// The ADRC's peak |τu| in `metrics.json`.
fn adrc_peak_tau_u(metrics: &Path) -> f64 {
    json(metrics)["adrc"]["max_abs_tau_u"].as_f64().unwrap()
}

#[test]
fn an_open_loop_run_is_not_reported_as_a_tracking_run() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("step");
    let o = auvtrack(
        &[
            "run",
            "remus100-step",
            "--out",
            out.to_str().unwrap(),
            "--no-report",
        ],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout);
    for absent in ["RMSE", "kb", "barrier", "after transient [m]", "RLESO RMSE"] {
        assert!(
            !table.lines().skip(2).any(|l| l.contains(absent)),
            "row {absent:?} printed: {table}"
        );
    }
    assert!(table.contains("peak |τu| [N]"), "{table}");
    let metrics = &json(&out.join("metrics.json"))["open_loop"];
    for name in [
        "rmse_x",
        "rmse_norm",
        "max_abs_x",
        "max_abs_z_ss",
        "max_norm_over_kb",
        "max_axis_over_kb",
        "max_measured_norm_over_kb",
        "barrier_violated",
        "barrier_violation_time",
    ] {
        assert!(metrics[name].is_null(), "{name} = {}", metrics[name]);
    }
    assert!(metrics["max_abs_tau_u"].as_f64().unwrap() > 0.0);
    assert_eq!(json(&out.join("manifest.json"))["format_version"], 4);
    let figures = out.join("figures");
    let path = std::fs::read_to_string(figures.join("trajectory_3d.svg")).unwrap();
    assert!(path.contains("open loop"), "the run's path is drawn");
    assert!(!path.contains("reference p_d"), "no reference is drawn");
    assert!(!figures.join("position_errors.svg").exists());
}
