//! A non-finite command ends a run `non_finite` whatever the actuator
//! model makes of it: a limit would otherwise clip an infinite command to
//! a finite one and the run would pass as finished.

use std::sync::atomic::AtomicBool;

use auvtrack_core::{Command, Controller, State, Tracking};
use auvtrack_sim::montecarlo::scenario_with_values;
use auvtrack_sim::runner::LoopController;
use auvtrack_sim::{EndReason, Scenario, ScenarioSimulation};

/// Full thrust, infinite from t = 0.5 s on.
struct Runaway;

impl Controller for Runaway {
    fn name(&self) -> &str {
        "runaway"
    }
    fn step(&mut self, t: f64, _: &State, _: &[f64], _: &Tracking) -> Command {
        Command {
            tau_u: if t >= 0.5 { f64::INFINITY } else { 100.0 },
            ..Command::default()
        }
    }
    fn observe(&mut self, _: &Command) {}
}

#[test]
fn an_infinite_command_clipped_by_a_limit_ends_the_run() {
    let base = Scenario::load("paper").unwrap();
    let s = scenario_with_values(
        &base,
        &[
            ("simulation.duration", 2.0),
            ("metrics.steady_after", 1.0),
            ("metrics.observer_after", 0.0),
            ("actuators.tau_u.limit", 500.0),
        ],
    )
    .unwrap();
    let mut sim = ScenarioSimulation::new(&s, LoopController::Custom(Box::new(Runaway)));
    let outcome = sim.run(&mut [], &AtomicBool::new(false)).unwrap();
    assert_eq!(outcome.end, EndReason::NonFinite, "{}", outcome.detail);
    assert!(
        outcome.detail.contains("commanded τu = inf N"),
        "{}",
        outcome.detail
    );
    assert!(
        (outcome.stop_time - 0.5).abs() < 1e-9,
        "{}",
        outcome.stop_time
    );
}
