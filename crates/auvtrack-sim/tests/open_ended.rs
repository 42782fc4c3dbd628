//! A stepped simulation made open-ended goes past its duration, its
//! samples up to the duration those of the run; a REMUS 100 plant held at
//! a run's actuator commands period by period reproduces that run.

use std::io;
use std::sync::atomic::AtomicBool;

use auvtrack_core::{Command, State};
use auvtrack_sim::montecarlo::scenario_with_values;
use auvtrack_sim::runner::scenario_simulation;
use auvtrack_sim::{ControllerKind, Frame, Recorder, Scenario, StepInput};

/// Keeps every sample's true state and the plant's inputs.
#[derive(Default)]
struct Keep(Vec<(State, Vec<f64>)>);

impl Recorder for Keep {
    fn record(&mut self, frame: &Frame) -> io::Result<()> {
        self.0.push((frame.state, frame.inputs.clone()));
        Ok(())
    }
}

fn short(name: &str, duration: f64) -> Scenario {
    let s = Scenario::load(name).expect("built in");
    scenario_with_values(
        &s,
        &[
            ("simulation.duration", duration),
            ("metrics.steady_after", duration / 2.0),
            ("metrics.observer_after", 0.0),
        ],
    )
    .expect("valid")
}

#[test]
fn an_open_ended_simulation_goes_past_the_duration() {
    let s = short("paper", 2.0);
    let mut run = Keep::default();
    let outcome = auvtrack_sim::run(
        &s,
        ControllerKind::Adrc,
        &mut [&mut run],
        &AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(outcome.samples, 201);
    let mut sim = scenario_simulation(&s, Some(ControllerKind::Adrc))
        .unwrap()
        .open_ended();
    let mut stepped = Keep::default();
    for _ in 0..300 {
        sim.step(StepInput::Controller, &mut [&mut stepped])
            .unwrap();
    }
    assert!(!sim.is_done());
    assert_eq!(sim.sample(), 300);
    assert_eq!(stepped.0[..201], run.0[..]);
}

#[test]
fn a_held_remus_plant_reproduces_the_run_of_its_commands() {
    let s = short("remus100-helix", 5.0);
    let mut run = Keep::default();
    auvtrack_sim::run(
        &s,
        ControllerKind::Adrc,
        &mut [&mut run],
        &AtomicBool::new(false),
    )
    .unwrap();
    let mut plant = scenario_simulation(&s, None).unwrap().open_ended();
    let mut held = Keep::default();
    for (_, inputs) in &run.0 {
        let u = [inputs[0], inputs[1], inputs[2]];
        plant.remus100_plant_mut().expect("REMUS 100").hold(u);
        plant
            .step(StepInput::Command(Command::default()), &mut [&mut held])
            .unwrap();
    }
    assert_eq!(held.0, run.0);
}
