//! The guidance options and the barrier fallback (docs/model.md §13.1–13.5)
//! in whole runs: the robust preset keeps the paper run's acceptance checks,
//! cures a run the paper's law loses, and the fallback keeps steering while
//! still reporting the crossing.

use std::sync::atomic::AtomicBool;

use auvtrack_core::control::AngleDerivative;
use auvtrack_core::{BarrierFallback, TrueFactors};
use auvtrack_sim::{
    ControllerKind, EndReason, Metrics, MetricsRecorder, RunOutcome, Scenario, run,
};

fn simulate(scenario: &Scenario, kind: ControllerKind) -> (RunOutcome, Metrics) {
    let mut metrics = MetricsRecorder::for_scenario(scenario);
    let outcome = run(scenario, kind, &mut [&mut metrics], &AtomicBool::new(false))
        .expect("the scenario is valid");
    (outcome, metrics.metrics())
}

/// `paper-robust` holds every acceptance check of the paper run: steady
/// max |e_i| < 2 mm, |e| < kb throughout, RMSE ≤ 1 mm per axis; and its
/// loop gains never exceed the relaxed limit.
#[test]
fn paper_robust_keeps_the_paper_checks() {
    let scenario = Scenario::load("paper-robust").unwrap();
    assert_eq!(
        scenario.controller.guidance.derivative,
        AngleDerivative::Limited
    );
    let (outcome, m) = simulate(&scenario, ControllerKind::Adrc);
    assert_eq!(outcome.end, EndReason::Finished, "{}", outcome.detail);
    for (name, value) in [
        ("max_abs_x_ss", m.max_abs_x_ss),
        ("max_abs_y_ss", m.max_abs_y_ss),
        ("max_abs_z_ss", m.max_abs_z_ss),
    ] {
        assert!(value < 2e-3, "{name} = {value}");
    }
    for (name, value) in [
        ("rmse_x", m.rmse_x),
        ("rmse_y", m.rmse_y),
        ("rmse_z", m.rmse_z),
    ] {
        assert!(value <= 1e-3, "{name} = {value}");
    }
    assert!(m.max_norm_over_kb < 1.0 && m.barrier_violated == Some(false));
    let relaxed = scenario.controller.guidance.relaxed_loop_gain;
    assert!(m.max_loop_gain_psi.unwrap() <= relaxed);
    assert!(m.max_loop_gain_theta.unwrap() <= relaxed);
    assert_eq!(m.barrier_fallback_time, 0.0);
}

/// The paper's law with the limiter present but never engaged (limits of
/// 100): the law is the paper's, and the guidance channels are reported.
fn paper_law_reporting_gains(mut scenario: Scenario) -> Scenario {
    scenario.controller.guidance.derivative = AngleDerivative::Limited;
    scenario.controller.guidance.max_loop_gain = 100.0;
    scenario.controller.guidance.relaxed_loop_gain = 100.0;
    scenario
}

/// The run of docs/model.md §13.3 on the nominal plant: the paper's law
/// crosses G_ψ = 1 and reaches the pitch limit within a second; the
/// robust options finish it.
#[test]
fn robust_options_cure_a_loop_gain_runaway() {
    let mut paper = Scenario::load("paper").unwrap();
    paper.simulation.duration = 20.0;
    paper.model.true_factors = TrueFactors::exact();
    paper.initial.x = 0.82;
    paper.initial.y = 0.89;
    paper.initial.z = -0.73;
    paper.initial.psi = 0.2;
    let (plain, _) = simulate(&paper, ControllerKind::Adrc);
    let (outcome, m) = simulate(
        &paper_law_reporting_gains(paper.clone()),
        ControllerKind::Adrc,
    );
    assert_eq!(outcome.end, EndReason::PitchLimit, "{}", outcome.detail);
    assert_eq!(
        (outcome.end, outcome.end_time),
        (plain.end, plain.end_time),
        "a limit that never engages changed the law"
    );
    assert!(outcome.end_time < 1.0, "ended at {}", outcome.end_time);
    let peak = m.max_loop_gain_psi.unwrap();
    assert!(peak > 1.0, "G_ψ peaked at {peak}");

    let robust = Scenario::load("paper-robust").unwrap();
    let mut cured = paper.clone();
    cured.controller.guidance = robust.controller.guidance;
    cured.controller.barrier.on_loss = robust.controller.barrier.on_loss;
    let (outcome, m) = simulate(&cured, ControllerKind::Adrc);
    assert_eq!(outcome.end, EndReason::Finished, "{}", outcome.detail);
    assert!(m.max_loop_gain_psi.unwrap() <= robust.controller.guidance.relaxed_loop_gain);
}

/// With a bound tighter than the steady error, `on_loss = "stop"` ends the
/// ADRC run; `"quadratic"` keeps it running, spends time in the fallback,
/// and still reports the crossing.
#[test]
fn fallback_keeps_steering_and_still_counts_the_crossing() {
    let mut tight = Scenario::load("paper").unwrap();
    tight.simulation.duration = 30.0;
    // The bound shrinks to kb_inf within about a second, faster than the
    // initial error of √3 m can decay.
    tight.controller.barrier.lambda = 3.0;
    let (outcome, m) = simulate(&tight, ControllerKind::Adrc);
    assert_eq!(outcome.end, EndReason::BarrierLost, "{}", outcome.detail);
    assert_eq!(m.barrier_violated, Some(true));
    assert_eq!(m.barrier_fallback_time, 0.0);

    tight.controller.barrier.on_loss = BarrierFallback::Quadratic;
    let (outcome, m) = simulate(&tight, ControllerKind::Adrc);
    assert_eq!(outcome.end, EndReason::Finished, "{}", outcome.detail);
    assert!(m.barrier_violated == Some(true) && m.barrier_violation_time.is_some());
    assert!(m.barrier_fallback_time > 0.0);
    assert!(m.barrier_fallback_time <= tight.simulation.duration);
}

/// With guidance options set, the loop gains are reported for both laws
/// (the ADRC's below 1 in the paper run, the SMC's peak just above 1 in
/// its transient); with the paper's options they are not (null).
#[test]
fn loop_gains_reported_with_guidance_options() {
    let mut paper = Scenario::load("paper").unwrap();
    paper.simulation.duration = 30.0;
    let (_, m) = simulate(&paper, ControllerKind::Adrc);
    assert_eq!((m.max_loop_gain_psi, m.max_loop_gain_theta), (None, None));
    let paper = paper_law_reporting_gains(paper);
    for kind in ControllerKind::BOTH {
        let (outcome, m) = simulate(&paper, kind);
        assert_eq!(outcome.end, EndReason::Finished, "{}", outcome.detail);
        // At steady state G_ψ ≈ m11ⁿ/m22ⁿ, so the maximum is at least that.
        let ratio = paper.model.nominal.m11 / paper.model.nominal.m22;
        let limit = if kind == ControllerKind::Adrc {
            1.0
        } else {
            1.1
        };
        let peak = m.max_loop_gain_psi.unwrap();
        assert!(
            peak > 0.95 * ratio && peak < limit,
            "{kind:?}: max G_ψ {peak}"
        );
        assert!(m.max_loop_gain_theta.unwrap().is_finite());
        assert_eq!(m.barrier_fallback_time, 0.0);
    }
}

/// The guidance channels (loop gains, fallback flag) are recorded after
/// docs/model.md §21's columns when guidance options are set, and absent with the
/// paper's law (whose CSV stays exactly docs/model.md §21's).
#[test]
fn guidance_columns_only_with_guidance_options() {
    use auvtrack_core::Sample;
    use auvtrack_core::control::Telemetry;
    use auvtrack_sim::record::CsvRecorder;
    let dir = std::env::temp_dir().join(format!("auvtrack-robust-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for name in ["paper", "paper-robust"] {
        let mut scenario = Scenario::load(name).unwrap();
        scenario.simulation.duration = 1.0;
        let path = dir.join(format!("{name}.csv"));
        let mut csv = CsvRecorder::for_scenario(&path, &scenario).unwrap();
        run(
            &scenario,
            ControllerKind::Adrc,
            &mut [&mut csv],
            &AtomicBool::new(false),
        )
        .unwrap();
        drop(csv);
        let text = std::fs::read_to_string(&path).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let (base, extra) = header.split_at(Sample::COLUMNS.len());
        assert_eq!(base, Sample::COLUMNS);
        if name == "paper" {
            assert!(extra.is_empty(), "{extra:?}");
        } else {
            assert_eq!(extra, Telemetry::GUIDANCE_CHANNELS);
            let row: Vec<f64> = text
                .lines()
                .nth(1)
                .unwrap()
                .split(',')
                .map(|v| v.parse().unwrap())
                .collect();
            assert_eq!(row.len(), header.len());
            assert!(row[row.len() - 3..].iter().all(|g| g.is_finite()));
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
