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
    assert!(m.max_norm_over_kb < 1.0 && !m.barrier_violated);
    let relaxed = scenario.controller.guidance.relaxed_loop_gain;
    assert!(m.max_loop_gain_psi <= relaxed && m.max_loop_gain_theta <= relaxed);
    assert_eq!(m.barrier_fallback_time, 0.0);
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
    let (outcome, m) = simulate(&paper, ControllerKind::Adrc);
    assert_eq!(outcome.end, EndReason::PitchLimit, "{}", outcome.detail);
    assert!(outcome.end_time < 1.0, "ended at {}", outcome.end_time);
    assert!(
        m.max_loop_gain_psi > 1.0,
        "G_ψ peaked at {}",
        m.max_loop_gain_psi
    );

    let robust = Scenario::load("paper-robust").unwrap();
    let mut cured = paper.clone();
    cured.controller.guidance = robust.controller.guidance;
    cured.controller.barrier.on_loss = robust.controller.barrier.on_loss;
    let (outcome, m) = simulate(&cured, ControllerKind::Adrc);
    assert_eq!(outcome.end, EndReason::Finished, "{}", outcome.detail);
    assert!(m.max_loop_gain_psi <= robust.controller.guidance.relaxed_loop_gain);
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
    assert!(m.barrier_violated);
    assert_eq!(m.barrier_fallback_time, 0.0);

    tight.controller.barrier.on_loss = BarrierFallback::Quadratic;
    let (outcome, m) = simulate(&tight, ControllerKind::Adrc);
    assert_eq!(outcome.end, EndReason::Finished, "{}", outcome.detail);
    assert!(m.barrier_violated && m.barrier_violation_time.is_some());
    assert!(m.barrier_fallback_time > 0.0);
    assert!(m.barrier_fallback_time <= tight.simulation.duration);
}

/// The default options are the paper's law: the loop gains are recorded
/// for both laws (the ADRC's below 1 in the paper run, the SMC's peak just
/// above 1 in its transient) and no fallback time.
#[test]
fn default_options_report_the_loop_gains() {
    let mut paper = Scenario::load("paper").unwrap();
    paper.simulation.duration = 30.0;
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
        assert!(
            m.max_loop_gain_psi > 0.95 * ratio && m.max_loop_gain_psi < limit,
            "{kind:?}: max G_ψ {}",
            m.max_loop_gain_psi
        );
        assert!(m.max_loop_gain_theta.is_finite());
        assert_eq!(m.barrier_fallback_time, 0.0);
    }
}

/// The loop-gain columns are appended when guidance options are set and
/// absent with the paper's law (whose CSV stays exactly spec O's).
#[test]
fn loop_gain_columns_only_with_guidance_options() {
    use auvtrack_core::Sample;
    use auvtrack_sim::record::{CsvRecorder, LOOP_GAIN_COLUMNS};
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
            assert_eq!(extra, LOOP_GAIN_COLUMNS);
            let row: Vec<f64> = text
                .lines()
                .nth(1)
                .unwrap()
                .split(',')
                .map(|v| v.parse().unwrap())
                .collect();
            assert_eq!(row.len(), header.len());
            assert!(row[row.len() - 2..].iter().all(|g| g.is_finite()));
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
