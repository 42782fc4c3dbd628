//! The built-in paper scenario: its file is the spec's defaults, and a run
//! of it reproduces every metric of the reference run (`metrics.txt`).

use std::collections::HashMap;
use std::sync::atomic::AtomicBool;

use auvtrack_sim::{ControllerKind, EndReason, MetricsRecorder, Scenario, run};

#[test]
fn builtin_paper_file_equals_the_defaults() {
    let from_file = Scenario::load("paper").expect("the built-in scenario is valid");
    assert_eq!(from_file, Scenario::default());
}

#[test]
fn resolved_scenario_round_trips_through_toml() {
    let s = Scenario::default();
    let again = Scenario::from_toml(&s.to_toml(), "round-trip").unwrap();
    assert_eq!(again, s);
}

#[test]
fn empty_file_is_the_paper_scenario() {
    assert_eq!(
        Scenario::from_toml("", "empty").unwrap(),
        Scenario::default()
    );
}

/// Run `kind` through `scenario` recording only the metrics.
fn run_metrics(
    scenario: &Scenario,
    kind: ControllerKind,
) -> (auvtrack_sim::RunOutcome, auvtrack_sim::Metrics) {
    let mut metrics = MetricsRecorder::for_scenario(scenario);
    let outcome = run(scenario, kind, &mut [&mut metrics], &AtomicBool::new(false)).unwrap();
    (outcome, metrics.metrics())
}

fn reference_metrics() -> HashMap<String, [f64; 2]> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../auvtrack-core/tests/data/metrics.txt"
    );
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .map(|line| {
            let f: Vec<&str> = line.split_whitespace().collect();
            (
                f[0].to_string(),
                [f[1].parse().unwrap(), f[2].parse().unwrap()],
            )
        })
        .collect()
}

#[test]
fn paper_run_reproduces_the_reference_metrics() {
    let scenario = Scenario::default();
    let reference = reference_metrics();
    assert_eq!(reference.len(), 31);
    for (col, kind) in ControllerKind::BOTH.into_iter().enumerate() {
        let (outcome, m) = run_metrics(&scenario, kind);
        assert_eq!(outcome.end, EndReason::Finished);
        assert_eq!(outcome.samples, 15001);
        for (name, expect) in &reference {
            let got = m
                .get(name)
                .unwrap_or_else(|| panic!("metric {name} missing"))
                .as_f64();
            let expect = expect[col];
            // metrics.txt prints 6 significant digits.
            assert!(
                (got - expect).abs() <= 1e-5 * expect.abs(),
                "{} {name}: ours {got}, reference {expect}",
                kind.name()
            );
        }
        assert_eq!(
            m.barrier_violated,
            Some(kind == ControllerKind::Smc),
            "only the SMC crosses kb(t)"
        );
    }
}

#[test]
fn every_builtin_scenario_is_valid_and_finishes() {
    let names: Vec<&str> = auvtrack_sim::scenario::BUILTIN
        .iter()
        .map(|(n, _)| *n)
        .collect();
    for expected in [
        "paper",
        "line",
        "waypoints",
        "saturation",
        "thruster-fault",
        "sensor-noise",
        "current",
    ] {
        assert!(
            names.contains(&expected),
            "built-in `{expected}` is missing from {names:?}"
        );
    }
    assert_eq!(names[0], "paper", "the paper scenario comes first");
    for (name, _) in auvtrack_sim::scenario::BUILTIN {
        let scenario = Scenario::load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(&scenario.name, name);
        for &kind in ControllerKind::of(&scenario) {
            let (outcome, m) = run_metrics(&scenario, kind);
            assert_eq!(
                outcome.end,
                EndReason::Finished,
                "{name}/{}: {}",
                kind.name(),
                outcome.detail
            );
            if kind == ControllerKind::Adrc {
                assert!(
                    m.max_norm_over_kb < 1.0,
                    "{name}: ADRC keeps the bound ({})",
                    m.max_norm_over_kb
                );
                // Centimetre-level sensor noise limits the sensor-noise scenario to ~6 mm.
                // The path-following mission is a comparison, not a showcase:
                // at MSS's 0.05 s step in its unknown 0.5-0.65 m/s current the
                // ADRC stays metres off (docs/remus100.md §13); it must finish
                // inside its (loose) bound only.
                let comparison = ControllerKind::of(&scenario).contains(&ControllerKind::Alos);
                assert!(
                    comparison || m.rmse_norm < 1e-2,
                    "{name}: ADRC converges (RMSE |e| = {})",
                    m.rmse_norm
                );
            }
        }
    }
}
