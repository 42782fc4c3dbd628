//! REMUS 100's ALOS path following (docs/remus100.md §11–§13): the mission
//! runs the ALOS beside the ADRC and the SMC, the path metrics, the
//! speed-timed path, the current model on REMUS and the new keys' rules.

use std::sync::atomic::AtomicBool;

use auvtrack_sim::{ControllerKind, EndReason, MetricsRecorder, Scenario, ScenarioError, run};

fn mission() -> Scenario {
    Scenario::load("remus100-mission").unwrap()
}

fn metrics_of(s: &Scenario, kind: ControllerKind) -> (EndReason, auvtrack_sim::Metrics) {
    let mut m = MetricsRecorder::for_run(s, kind);
    let o = run(s, kind, &mut [&mut m], &AtomicBool::new(false)).unwrap();
    (o.end, m.metrics())
}

#[test]
fn the_mission_runs_the_path_follower_and_both_trackers() {
    let s = mission();
    assert_eq!(
        ControllerKind::of(&s),
        &[
            ControllerKind::Adrc,
            ControllerKind::Smc,
            ControllerKind::Alos
        ]
    );
    let (end, alos) = metrics_of(&s, ControllerKind::Alos);
    assert_eq!(end, EndReason::Finished);
    // No p_d(t): the tracking metrics are null; the path metrics are not.
    assert!(alos.rmse_norm.is_nan() && alos.max_norm_over_kb.is_nan());
    assert!(alos.barrier_violated.is_none() && alos.barrier_violation_time.is_none());
    let path = |x: Option<f64>| x.expect("a waypoint path has path metrics");
    assert!(path(alos.path_cross_rms) < 0.5, "{:?}", alos.path_cross_rms);
    assert!(
        path(alos.path_vertical_rms) < 0.2,
        "{:?}",
        alos.path_vertical_rms
    );
    assert!(path(alos.path_max) < 3.0, "{:?}", alos.path_max);
    for kind in [ControllerKind::Adrc, ControllerKind::Smc] {
        let (end, m) = metrics_of(&s, kind);
        assert_eq!(end, EndReason::Finished, "{}", kind.name());
        assert!(m.rmse_norm.is_finite() && path(m.path_cross_rms).is_finite());
    }
    // A scenario without a waypoint path has no path metrics, and no ALOS run.
    let paper = Scenario::default();
    let mut m = MetricsRecorder::for_scenario(&paper);
    let s = Scenario {
        simulation: auvtrack_sim::scenario::SimulationSettings {
            duration: 1.0,
            ..paper.simulation
        },
        ..paper
    };
    run(
        &s,
        ControllerKind::Adrc,
        &mut [&mut m],
        &AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(
        (m.metrics().path_cross_rms, m.metrics().path_max),
        (None, None)
    );
    assert!(run(&s, ControllerKind::Alos, &mut [], &AtomicBool::new(false)).is_err());
}

#[test]
fn the_speed_timed_reference_moves_at_the_speed_on_the_legs() {
    use auvtrack_core::Trajectory;
    let s = mission();
    let rp = s.trajectory.sample(50.0);
    let v = rp.dp.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!((v - 2.17).abs() < 1e-12, "{v}");
    // The resolved scenario writes the speed and no waypoint times.
    let text = s.to_toml();
    assert!(text.contains("speed = 2.17") && text.contains("corner_radius = 30.0"));
    assert!(
        !text.lines().any(|l| l.trim_start().starts_with("t = ")),
        "{text}"
    );
    assert_eq!(Scenario::from_toml(&text, "again.toml").unwrap(), s);
}

/// The problems of `toml` as (key, reason) pairs.
fn problems(toml: &str) -> Vec<(String, String)> {
    match Scenario::from_toml(toml, "test.toml") {
        Ok(_) => Vec::new(),
        Err(ScenarioError::Invalid { problems, .. }) => problems
            .into_iter()
            .map(|p| (p.key.clone(), format!("{} {}", p.value, p.reason)))
            .collect(),
        Err(e) => vec![(
            match &e {
                ScenarioError::Syntax(t) => t.key.clone().unwrap_or_default(),
                _ => String::new(),
            },
            e.to_string(),
        )],
    }
}

fn mission_with(from: &str, to: &str) -> String {
    let text = Scenario::builtin_text("remus100-mission").unwrap();
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, 1)
}

#[test]
fn bad_alos_and_timing_keys_are_refused_by_name() {
    for (from, to, key) in [
        (
            "look_ahead_h = 20.0",
            "look_ahead_h = 0.0",
            "controller.alos.look_ahead_h",
        ),
        (
            "switching_radius = 5.0",
            "switching_radius = -1.0",
            "controller.alos.switching_radius",
        ),
        ("rpm = 1300.0", "rpm = 2000.0", "controller.alos.rpm"),
        ("speed = 2.17 ", "speed = 0.0 ", "trajectory.speed"),
        (
            "corner_radius = 30.0",
            "corner_radius = -3.0",
            "trajectory.corner_radius",
        ),
        (
            "{ x = -20.0, y = 200.0",
            "{ t = 5.0, x = -20.0, y = 200.0",
            "trajectory.waypoints[1].t",
        ),
        (
            "time_constant = 20.0",
            "time_constant = 0.0",
            "current.speed.change.time_constant",
        ),
    ] {
        let p = problems(&mission_with(from, to));
        assert!(p.iter().any(|(k, _)| k == key), "{key}: {p:?}");
    }
    // One waypoint is too few for ALOS and for the path.
    let text = Scenario::builtin_text("remus100-mission").unwrap();
    let start = text.find("waypoints = [").unwrap();
    let end = start + text[start..].find(']').unwrap() + 1;
    let one = format!(
        "{}waypoints = [{{ x = 0.0, y = 0.0, z = 0.0 }}]{}",
        &text[..start],
        &text[end..]
    );
    let p = problems(&one);
    assert!(
        p.iter().any(|(k, _)| k.starts_with("trajectory.waypoints")),
        "{p:?}"
    );
    // [controller.alos] needs REMUS 100 on a waypoint path.
    let p = problems("[controller.alos]\nlook_ahead_h = 20.0\n");
    assert!(
        p.iter()
            .any(|(k, r)| k == "controller.alos" && r.contains("remus100")),
        "{p:?}"
    );
    assert!(
        p.iter()
            .any(|(k, r)| k == "controller.alos" && r.contains("waypoints")),
        "{p:?}"
    );
}
