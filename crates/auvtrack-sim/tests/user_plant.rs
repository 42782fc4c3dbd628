//! A vehicle model of one's own in the loop: the 5-DOF model of
//! docs/model.md §3–§6 written as a [`VehicleDynamics`] (its right-hand
//! side evaluated at every RK4 stage, as a user's model is) reproduces the
//! built-in plant's ADRC run of the paper scenario.

use std::sync::atomic::AtomicBool;

use auvtrack_core::{Attitude, Command, Plant, State};
use auvtrack_sim::runner::builtin_controller;
use auvtrack_sim::user_plant::{UserPlant, VehicleDynamics};
use auvtrack_sim::{
    ControllerKind, EndReason, Frame, Layout, Recorder, Scenario, ScenarioSimulation,
};

/// The paper's 5-DOF plant, τd(t) included, evaluated term by term.
struct FiveDof(Plant);

impl VehicleDynamics for FiveDof {
    fn derivatives(
        &mut self,
        t: f64,
        state: &[f64],
        inputs: &[f64; 3],
        out: &mut [f64],
    ) -> Result<(), String> {
        let s = State::from_array(state.try_into().map_err(|_| "ten states")?);
        let att = Attitude::of(s.theta, s.psi);
        let tau_d = self.0.external_disturbance(t);
        let [tau_u, tau_q, tau_r] = *inputs;
        let tau = Command {
            tau_u,
            tau_q,
            tau_r,
        };
        out.copy_from_slice(&self.0.derivatives(t, &s, &att, &tau, &tau_d));
        Ok(())
    }
}

/// The true ten states of every sample.
#[derive(Default)]
struct States(Vec<[f64; 10]>);

impl Recorder for States {
    fn start(&mut self, _layout: &Layout<'_>) -> std::io::Result<()> {
        Ok(())
    }
    fn record(&mut self, frame: &Frame) -> std::io::Result<()> {
        self.0.push(frame.state.to_array());
        Ok(())
    }
}

fn adrc(scenario: &Scenario) -> auvtrack_sim::LoopController {
    builtin_controller(scenario, ControllerKind::Adrc).unwrap()
}

#[test]
fn the_five_dof_model_as_a_users_model_reproduces_the_built_in_adrc_run() {
    let scenario = Scenario::load("paper").unwrap();
    let stop = AtomicBool::new(false);
    let mut builtin = States::default();
    let ours = ScenarioSimulation::new(&scenario, adrc(&scenario))
        .run(&mut [&mut builtin], &stop)
        .unwrap();
    let names = State::FIELDS.iter().map(|s| s.to_string()).collect();
    let plant = UserPlant::new(Box::new(FiveDof(scenario.plant())), names).unwrap();
    let initial = plant.state_from(&scenario.initial.state());
    let mut user = States::default();
    let theirs = ScenarioSimulation::with_plant(&scenario, plant, initial, adrc(&scenario))
        .unwrap()
        .run(&mut [&mut user], &stop)
        .unwrap();
    assert_eq!(
        (ours.end, theirs.end),
        (EndReason::Finished, EndReason::Finished)
    );
    assert_eq!(builtin.0.len(), user.0.len());
    // The built-in plant rotates the disturbance's phasors instead of
    // calling sin per stage (docs/model.md §6): equal to about 1e-14.
    let worst = builtin
        .0
        .iter()
        .zip(&user.0)
        .flat_map(|(a, b)| {
            a.iter()
                .zip(b)
                .map(|(a, b)| (a - b).abs() / a.abs().max(1.0))
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "largest relative difference {worst:e}");
}

#[test]
fn a_users_model_is_refused_on_a_remus_scenario() {
    let scenario = Scenario::load("remus100-helix").unwrap();
    let names = State::FIELDS.iter().map(|s| s.to_string()).collect();
    let plant = UserPlant::new(Box::new(FiveDof(Scenario::default().plant())), names).unwrap();
    let initial = plant.state_from(&State::default());
    let refused =
        ScenarioSimulation::with_plant(&scenario, plant, initial, adrc(&Scenario::default()))
            .err()
            .unwrap()
            .to_string();
    assert!(refused.contains("vehicle.kind = \"wl2\""), "{refused}");
}
