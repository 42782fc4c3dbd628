//! REMUS 100 through the command line (docs/remus100.md §10): the
//! open-loop step run's files and the refusals with exit code 2.

mod support;

use support::{auvtrack, json};

#[test]
fn the_step_run_writes_open_loop_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("step");
    let o = auvtrack(
        &[
            "run",
            "remus100-step",
            "--out",
            out.to_str().unwrap(),
            "--no-plots",
            "--quiet",
        ],
        dir.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = std::fs::read_to_string(out.join("open_loop.csv")).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.ends_with(",kb,phi,p,delta_r,delta_s,n,delta_r_cmd,delta_s_cmd,n_cmd"),
        "{header}"
    );
    assert!(
        !header.contains("tau_u_cmd"),
        "an open-loop run has no law's command"
    );
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    // t, x, y, z at 200 s: the reference figures (docs/remus100.md §5).
    assert_eq!(last[0], 200.0);
    assert!((last[1] - 257.66).abs() < 0.005 && (last[2] - 17.64).abs() < 0.005);
    assert!((last[3] + 39.55).abs() < 0.005);
    let m = json(&out.join("metrics.json"));
    // It tracks no reference: no tracking metrics, its inputs' metrics.
    assert!(m["open_loop"]["rmse_norm"].is_null(), "{m}");
    assert!(m["open_loop"]["iabs_tau_u"].is_f64(), "{m}");
    assert!(m.get("adrc").is_none());
    let manifest = json(&out.join("manifest.json"));
    assert_eq!(manifest["runs"]["open_loop"]["end"], "finished");
}

#[test]
fn refusals_exit_with_2() {
    let dir = tempfile::tempdir().unwrap();
    for controller in ["adrc", "smc"] {
        let o = auvtrack(
            &[
                "run",
                "remus100-step",
                "--controller",
                controller,
                "--no-plots",
            ],
            dir.path(),
        );
        assert_eq!(o.status.code(), Some(2));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("open loop") && err.contains(controller),
            "{err}"
        );
    }
    let file = dir.path().join("bad.toml");
    std::fs::write(
        &file,
        "[vehicle]\nkind = \"remus100\"\n[actuators.tau_u]\nlimit = 10.0\n[current.speed]\namplitude = 0.1\n",
    )
    .unwrap();
    let o = auvtrack(&["run", file.to_str().unwrap(), "--no-plots"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("`actuators.tau_u`") && err.contains("refused"),
        "{err}"
    );
    // REMUS 100 takes the whole current model: a time-varying current is not refused.
    assert!(!err.contains("current.speed.amplitude"), "{err}");
    let o = auvtrack(
        &["mc", "remus100-step", "--runs", "2", "--seed", "1"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
}
