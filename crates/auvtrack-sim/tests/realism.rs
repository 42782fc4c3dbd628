//! Actuator limits and faults, sensor imperfections, sampled-data
//! timing and ocean current — each off by default, each in the simulation
//! layer, each checked against a property that can be derived by hand.

use std::sync::atomic::AtomicBool;

use auvtrack_core::Sample;
use auvtrack_core::paper;
use auvtrack_sim::record::TraceRecorder;
use auvtrack_sim::{ControllerKind, EndReason, Metrics, MetricsRecorder, Scenario, run};

/// Every sample of a run, and its metrics.
fn simulate(scenario: &Scenario, kind: ControllerKind) -> (Vec<Sample>, Metrics) {
    let mut trace = TraceRecorder::new(1, 15_002);
    let mut metrics = MetricsRecorder::for_scenario(scenario);
    let outcome = run(
        scenario,
        kind,
        &mut [&mut trace, &mut metrics],
        &AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(
        outcome.end,
        EndReason::Finished,
        "{}: {}",
        scenario.name,
        outcome.detail
    );
    (trace.samples, metrics.metrics())
}

fn window(samples: &[Sample], from: f64, to: f64) -> impl Iterator<Item = &Sample> {
    samples.iter().filter(move |s| s.t >= from && s.t < to)
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    sum / n as f64
}

fn max_error(samples: &[Sample], from: f64, to: f64) -> f64 {
    window(samples, from, to)
        .map(|s| {
            let p = s.state.position();
            (0..3)
                .map(|i| (p[i] - s.reference.p[i]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .fold(0.0, f64::max)
}

#[test]
fn with_every_effect_off_the_runner_reproduces_the_core_loop_bit_for_bit() {
    let scenario = Scenario::default();
    assert!(
        scenario.actuators.is_ideal() && scenario.sensors.is_ideal() && scenario.current.is_zero()
    );
    for kind in ControllerKind::BOTH {
        let (samples, _) = simulate(&scenario, kind);
        let mut core_adrc = paper::adrc_loop();
        let mut core_smc = paper::smc_loop();
        for s in &samples {
            let reference = match kind {
                ControllerKind::Adrc => core_adrc.step(),
                ControllerKind::Smc | ControllerKind::OpenLoop | ControllerKind::Alos => {
                    core_smc.step()
                }
            };
            assert_eq!(s.row(), reference.row(), "{} at t = {}", kind.name(), s.t);
        }
    }
}

#[test]
fn applied_inputs_never_exceed_the_magnitude_and_rate_limits() {
    let scenario = Scenario::load("saturation").unwrap();
    let h = scenario.simulation.step;
    for kind in ControllerKind::BOTH {
        let (samples, metrics) = simulate(&scenario, kind);
        for (i, (_, spec)) in scenario.actuators.inputs().into_iter().enumerate() {
            let limit = spec.limit.unwrap();
            let rate = spec.rate_limit.unwrap();
            for pair in samples.windows(2) {
                let (a, b) = (pair[0].applied.to_array()[i], pair[1].applied.to_array()[i]);
                assert!(
                    b.abs() <= limit,
                    "{} input {i} = {b} beyond {limit} at t = {}",
                    kind.name(),
                    pair[1].t
                );
                assert!(
                    (b - a).abs() <= rate * h * (1.0 + 1e-12),
                    "{} input {i} moved {} in one period",
                    kind.name(),
                    b - a
                );
            }
        }
        // The unconstrained surge thrust peaks near 680 N: with a 400 N limit it saturates at the start.
        assert!(
            metrics.sat_time_tau_u > 0.1,
            "{}: sat_time_tau_u = {}",
            kind.name(),
            metrics.sat_time_tau_u
        );
        assert!(metrics.rate_rms_tau_u <= 800.0 && metrics.rate_rms_tau_u > 0.0);
    }
    // Once the approach is over the ADRC is back to millimetre tracking (the
    // SMC, whose switching term fights the rate limits, is not: see the
    // scenario's figures).
    let (adrc, _) = simulate(&scenario, ControllerKind::Adrc);
    assert!(
        max_error(&adrc, 40.0, 150.0) < 2e-3,
        "ADRC converges under saturation: {}",
        max_error(&adrc, 40.0, 150.0)
    );
}

#[test]
fn a_loss_of_effectiveness_shows_up_in_the_surge_estimate_and_the_adrc_recovers() {
    let scenario = Scenario::load("thruster-fault").unwrap();
    let (samples, _) = simulate(&scenario, ControllerKind::Adrc);
    let m11 = scenario.model.nominal.m11;
    // The observer assumes the full thrust τu, the plant receives τu/2: against
    // the same run without faults, D̂u is lower by 0.5 τu / m11 (docs/model.md §7).
    let (healthy, _) = simulate(&Scenario::default(), ControllerKind::Adrc);
    let missing =
        mean(window(&samples, 70.0, 100.0).map(|s| 0.5 * s.telemetry.command.tau_u / m11));
    let shift = mean(
        window(&healthy, 70.0, 100.0)
            .zip(window(&samples, 70.0, 100.0))
            .map(|(h, f)| h.telemetry.d_hat[0] - f.telemetry.d_hat[0]),
    );
    assert!(missing > 0.3, "the thruster carries ≈ 170 N: {missing}");
    assert!(
        (shift - missing).abs() < 0.02 * missing,
        "D̂u shift {shift} vs missing thrust {missing}"
    );
    // D̂ follows the (fault-including) total disturbance it is meant to estimate.
    let est_err = window(&samples, 65.0, 100.0)
        .map(|s| (s.telemetry.d_hat[0] - s.lumped[0]).abs())
        .fold(0.0, f64::max);
    assert!(est_err < 0.01, "RLESO error during the fault: {est_err}");
    // The controller doubles its command and keeps tracking: a short error
    // transient at the onset, then back to millimetres.
    assert!(
        max_error(&samples, 65.0, 100.0) < 2e-3,
        "after the onset: {}",
        max_error(&samples, 65.0, 100.0)
    );
    assert!(
        max_error(&samples, 115.0, 150.0) < 2e-3,
        "after the yaw bias: {}",
        max_error(&samples, 115.0, 150.0)
    );
    // With a +8 N·m bias the ADRC commands 8 N·m less for the same true
    // moment; the observer, fed the command, attributes the difference to the
    // disturbance: D̂r is higher by 8 / m66ⁿ than without the bias.
    let bias_seen = mean(
        window(&samples, 120.0, 150.0)
            .zip(window(&healthy, 120.0, 150.0))
            .map(|(f, h)| f.telemetry.d_hat[4] - h.telemetry.d_hat[4]),
    );
    let expect = 8.0 / scenario.model.nominal.m66;
    assert!(
        (bias_seen - expect).abs() < 0.02 * expect,
        "D̂r absorbs the +8 N·m bias: {bias_seen} vs {expect}"
    );
}

#[test]
fn sensor_noise_is_reproducible_by_seed_and_metrics_use_the_true_state() {
    let scenario = Scenario::load("sensor-noise").unwrap();
    let (a, ma) = simulate(&scenario, ControllerKind::Adrc);
    let (b, mb) = simulate(&scenario, ControllerKind::Adrc);
    assert!(
        a.iter().zip(&b).all(|(x, y)| x.row() == y.row()),
        "same seed, bit-identical run"
    );
    assert_eq!(ma, mb);
    let mut other = scenario.clone();
    other.sensors.seed += 1;
    let (c, _) = simulate(&other, ControllerKind::Adrc);
    assert!(
        a.iter().zip(&c).any(|(x, y)| x.row() != y.row()),
        "another seed, another run"
    );
    // The controller saw the noisy body errors; the metrics use the truth.
    let seen = mean(window(&a, 20.0, 150.0).map(|s| s.telemetry.errors.e[0].powi(2))).sqrt();
    assert!(
        seen > ma.rmse_xe,
        "measured xe RMS {seen} vs true {}",
        ma.rmse_xe
    );
    assert!(
        ma.rmse_norm < 0.05,
        "still tracks within centimetres: {}",
        ma.rmse_norm
    );
}

#[test]
fn sub_stepping_converges_at_fourth_order() {
    // Same control period, the plant integrated with n = 1, 2, 4 RK4 steps
    // per period against n = 16: the differences shrink like h_p^4.
    // A coarse control period makes the integration error visible above
    // round-off (at h = 0.01 s it is ~1e-13 m already with n = 1).
    let mut scenario = Scenario::default();
    scenario.simulation.duration = 20.0;
    scenario.simulation.step = 0.1;
    let final_state = |n: u32| {
        let mut s = scenario.clone();
        s.simulation.substeps = n;
        let (samples, _) = simulate(&s, ControllerKind::Adrc);
        samples.last().unwrap().state.to_array()
    };
    let exact = final_state(16);
    let diff = |n| {
        let x = final_state(n);
        (0..10)
            .map(|i| (x[i] - exact[i]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let (d1, d2, d4) = (diff(1), diff(2), diff(4));
    assert!(d1 > 0.0 && d2 > 0.0 && d4 > 0.0);
    for (coarse, fine) in [(d1, d2), (d2, d4)] {
        let ratio = coarse / fine;
        assert!(
            (10.0..24.0).contains(&ratio),
            "halving h_p divided the difference by {ratio} (expected ≈ 16): {d1:e} {d2:e} {d4:e}"
        );
    }
}

#[test]
fn in_a_current_the_adrc_still_tracks_and_the_observers_see_the_current() {
    let scenario = Scenario::load("current").unwrap();
    let (samples, metrics) = simulate(&scenario, ControllerKind::Adrc);
    assert!(metrics.max_norm_over_kb < 1.0);
    assert!(
        max_error(&samples, 30.0, 150.0) < 5e-3,
        "{}",
        max_error(&samples, 30.0, 150.0)
    );
    // Without the current the same scenario has a smaller total sway disturbance.
    let (calm, _) = simulate(&Scenario::default(), ControllerKind::Adrc);
    let rms = |s: &[Sample]| mean(window(s, 20.0, 150.0).map(|x| x.lumped[1].powi(2))).sqrt();
    assert!(
        rms(&samples) > 1.5 * rms(&calm),
        "sway D with current {} vs without {}",
        rms(&samples),
        rms(&calm)
    );
}
