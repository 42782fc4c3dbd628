//! The running parts of an FMU, each stepped one control period at a time:
//! the closed loop and the plant on the scenario's stepped simulation
//! ([`ScenarioSimulation`], open-ended, so a master may step past the
//! duration), the controller as the built-in law with the loop's own
//! tracking, actuator chain and (REMUS 100) allocation at the measured speed.

use std::io;

use auvtrack_core::remus100::{ActuatorLagModel, FlowSpeeds, Remus100};
use auvtrack_core::{
    BodyErrors, Command, Controller, DesiredMotion, ReferencePoint, State, Tracking, Trajectory,
};
use auvtrack_sim::actuator::{ActuatorChain, ObserverInput};
use auvtrack_sim::runner::builtin_controller;
use auvtrack_sim::scenario::{TrajectorySpec, VehicleKind};
use auvtrack_sim::{
    ControllerKind, Frame, Layout, LoopController, Recorder, ScenarioSimulation, StepInput,
    scenario_simulation,
};

use crate::variables::{Fmu, Output, Part};

/// A running part: inputs in, periods stepped, outputs read.
pub trait Running {
    /// Set input `i` (finite; checked by the caller).
    fn set_input(&mut self, i: usize, value: f64);

    /// The value of `output` at the present communication point.
    fn output(&mut self, output: Output) -> f64;

    /// Step `periods` control periods with the inputs held. Returns an
    /// event to log, if one happened in these periods: the end of the run
    /// (closed loop, plant), the controller's first request to stop
    /// (controller).
    fn step(&mut self, periods: u64) -> Result<Option<String>, String>;
}

/// The running part of `fmu`.
pub fn start(fmu: &Fmu) -> Result<Box<dyn Running>, String> {
    let scenario = &fmu.scenario;
    match fmu.part {
        Part::ClosedLoop => match builtin_controller(scenario, fmu.controller)
            .map_err(|e| e.to_string())?
        {
            LoopController::Adrc(c) => Stepped::boxed(ScenarioSimulation::new(scenario, c), false),
            LoopController::Smc(c) => Stepped::boxed(ScenarioSimulation::new(scenario, c), false),
            other => Stepped::boxed(ScenarioSimulation::new(scenario, other), false),
        },
        Part::Plant => Stepped::boxed(
            scenario_simulation(scenario, None).map_err(|e| e.to_string())?,
            true,
        ),
        Part::Controller => {
            fn law<C: Controller + Clone + 'static>(c: C, fmu: &Fmu) -> Box<dyn Running> {
                let scenario = &fmu.scenario;
                Box::new(ControlLaw {
                    committed: c,
                    chain: ActuatorChain::new(&scenario.actuators, scenario.simulation.step),
                    pending: None,
                    trajectory: scenario.trajectory.clone(),
                    h: scenario.simulation.step,
                    k: 0,
                    measured: scenario.initial.state().to_array(),
                    observer_input: scenario.actuators.observer_input,
                    remus: (scenario.vehicle.kind == VehicleKind::Remus100)
                        .then(|| scenario.remus100()),
                    lag: (scenario.vehicle.kind == VehicleKind::Remus100).then(|| {
                        ActuatorLagModel::new(
                            &scenario.remus100(),
                            scenario.simulation.step,
                            &scenario.initial.remus100().u_actual,
                        )
                    }),
                    stop_told: false,
                })
            }
            match builtin_controller(scenario, fmu.controller).map_err(|e| e.to_string())? {
                LoopController::Adrc(c) => Ok(law(c, fmu)),
                LoopController::Smc(c) => Ok(law(c, fmu)),
                _ => Err(format!(
                    "the controller FMU runs the ADRC or the SMC, not {}",
                    ControllerKind::OpenLoop.label()
                )),
            }
        }
    }
}

/// The last recorded sample of a stepped part: what its outputs hold once
/// the run has ended, and the inputs applied over the last period.
#[derive(Default)]
struct Last {
    full: Vec<f64>,
    reference: ReferencePoint,
    desired: DesiredMotion,
    errors: BodyErrors,
    kb: f64,
    applied: Command,
    inputs: Vec<f64>,
}

impl Recorder for Last {
    fn start(&mut self, layout: &Layout<'_>) -> io::Result<()> {
        self.full = vec![0.0; layout.state.len()];
        self.inputs = vec![0.0; layout.inputs.len()];
        Ok(())
    }

    fn record(&mut self, frame: &Frame) -> io::Result<()> {
        self.full.copy_from_slice(&frame.full);
        self.inputs.copy_from_slice(&frame.inputs);
        self.reference = frame.reference;
        self.desired = frame.desired;
        self.errors = frame.errors;
        self.kb = frame.barrier.kb;
        self.applied = frame.applied;
        Ok(())
    }
}

/// The closed loop (controller `C`) or the plant (no controller: the
/// inputs command every period) on the scenario's stepped simulation.
struct Stepped<C: Controller> {
    sim: ScenarioSimulation<C>,
    last: Last,
    /// The plant's command inputs (`None` for the closed loop).
    command: Option<[f64; 3]>,
}

impl<C: Controller + 'static> Stepped<C> {
    fn boxed(sim: ScenarioSimulation<C>, commanded: bool) -> Result<Box<dyn Running>, String> {
        let mut part = Self {
            sim: sim.open_ended(),
            last: Last::default(),
            command: commanded.then_some([0.0; 3]),
        };
        part.sim
            .start(&mut [&mut part.last])
            .map_err(|e| e.to_string())?;
        Ok(Box::new(part))
    }
}

impl<C: Controller> Running for Stepped<C> {
    fn set_input(&mut self, i: usize, value: f64) {
        if let Some(command) = &mut self.command {
            command[i] = value;
        }
    }

    fn output(&mut self, output: Output) -> f64 {
        // Once ended, the outputs hold the last recorded sample.
        let held = self.sim.is_done();
        let last = &self.last;
        let (full, reference, desired, errors, kb) = if held {
            (
                &last.full[..],
                &last.reference,
                &last.desired,
                &last.errors,
                last.kb,
            )
        } else {
            let s = &self.sim;
            (
                s.full_state(),
                s.reference(),
                s.desired(),
                s.errors(),
                s.barrier_terms().kb,
            )
        };
        match output {
            Output::Full(i) => full[i],
            Output::Reference(i) => reference.p[i],
            Output::DesiredPitch => desired.theta_d,
            Output::DesiredYaw => desired.psi_d,
            Output::Error(i) => errors.e[i],
            Output::Kb => kb,
            Output::Applied(i) => last.applied.to_array()[i],
            Output::Input(i) => last.inputs[i],
            Output::EndCode => f64::from(crate::variables::end_code(self.sim.end())),
            Output::Command(_) => f64::NAN,
        }
    }

    fn step(&mut self, periods: u64) -> Result<Option<String>, String> {
        let input = match self.command {
            None => StepInput::Controller,
            Some(u) => match self.sim.remus100_plant_mut() {
                Some(plant) => {
                    plant.hold(u);
                    StepInput::Command(Command::default())
                }
                None => StepInput::Command(Command {
                    tau_u: u[0],
                    tau_q: u[1],
                    tau_r: u[2],
                }),
            },
        };
        for _ in 0..periods {
            if self.sim.is_done() {
                break;
            }
            self.sim
                .step(input, &mut [&mut self.last])
                .map_err(|e| e.to_string())?;
            if let Some(end) = self.sim.end() {
                let detail = self.sim.end_detail().unwrap_or_default();
                return Ok(Some(format!("the run ended ({end}): {detail}")));
            }
        }
        Ok(None)
    }
}

/// The controller part: per period, the loop's controller stage of
/// `Simulation` (track the reference at t = k h, compute the command,
/// pass it through the actuator chain, allocate it for REMUS 100 at the
/// measured speed, feed the observers the commanded or limited input).
struct ControlLaw<C> {
    /// The law as of the present communication point (before its command;
    /// copied to compute it, since the master may still change the inputs).
    committed: C,
    chain: ActuatorChain,
    /// The law, chain, outputs and observer input of the present sample's
    /// command, once computed for the present inputs.
    pending: Option<(C, ActuatorChain, [f64; 3], Command)>,
    trajectory: TrajectorySpec,
    h: f64,
    k: u64,
    measured: [f64; 10],
    observer_input: ObserverInput,
    remus: Option<Remus100>,
    /// REMUS 100: the model of its actuator lags fed the commands
    /// (`observer_input = "lagged"`, `docs/remus100.md` §6.4).
    lag: Option<ActuatorLagModel>,
    stop_told: bool,
}

impl<C: Controller + Clone> ControlLaw<C> {
    /// The present sample's command for the present inputs.
    fn evaluate(&mut self) -> &(C, ActuatorChain, [f64; 3], Command) {
        self.pending.get_or_insert_with(|| {
            let t = self.k as f64 * self.h;
            let measured = State::from_array(self.measured);
            let tracking = Tracking::new(&measured, self.trajectory.sample(t));
            let mut law = self.committed.clone();
            let mut chain = self.chain.clone();
            let commanded = law.step(t, &measured, &[], &tracking);
            let out = chain.step(t, &commanded);
            match &self.remus {
                None => (
                    law,
                    chain,
                    commanded.to_array(),
                    out.observed(&commanded, self.observer_input),
                ),
                Some(vehicle) => {
                    let speeds = FlowSpeeds::from_velocity(measured.u, measured.v, measured.w);
                    let u = vehicle.allocate(&out.applied, &speeds);
                    let observed = match (self.observer_input, &self.lag) {
                        (ObserverInput::Commanded, _) => commanded,
                        (ObserverInput::Lagged, Some(lag)) => {
                            vehicle.generalized_forces(&lag.state(), &speeds)
                        }
                        // `Applied` is refused for the split parts ([`Fmu::new`]).
                        _ => vehicle.generalized_forces(&u, &speeds),
                    };
                    (law, chain, u, observed)
                }
            }
        })
    }
}

impl<C: Controller + Clone> Running for ControlLaw<C> {
    fn set_input(&mut self, i: usize, value: f64) {
        self.measured[i] = value;
        self.pending = None;
    }

    fn output(&mut self, output: Output) -> f64 {
        match output {
            Output::Command(i) => self.evaluate().2[i],
            _ => f64::NAN,
        }
    }

    fn step(&mut self, periods: u64) -> Result<Option<String>, String> {
        let mut told = None;
        for _ in 0..periods {
            self.evaluate();
            let Some((mut law, chain, commands, observed)) = self.pending.take() else {
                continue;
            };
            law.observe(&observed);
            if let (Some(lag), Some(vehicle)) = (self.lag.as_mut(), &self.remus) {
                lag.advance(vehicle, &commands);
            }
            if let (Some(request), false) = (law.stop_request(), self.stop_told) {
                self.stop_told = true;
                told = Some(format!(
                    "the controller asks to stop at t = {:.2} s ({}); it goes on commanding",
                    self.k as f64 * self.h,
                    request.constraint
                ));
            }
            self.committed = law;
            self.chain = chain;
            self.k += 1;
        }
        Ok(told)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicBool;

    use auvtrack_sim::Scenario;

    /// The measured states and the plant's commands of each sample.
    #[derive(Default)]
    struct Samples(Vec<([f64; 10], Vec<f64>)>);

    impl Recorder for Samples {
        fn start(&mut self, _layout: &Layout<'_>) -> io::Result<()> {
            Ok(())
        }
        fn record(&mut self, frame: &Frame) -> io::Result<()> {
            self.0
                .push((frame.measured.to_array(), frame.inputs.clone()));
            Ok(())
        }
    }

    /// Fed the closed loop's measurements, the controller part of a REMUS
    /// scenario whose observers take the lagged commands
    /// (`remus100-helix`) commands what the closed loop commanded, bit for
    /// bit: its own lag model advances as the plant's does.
    #[test]
    fn the_controller_part_runs_the_lag_model_of_the_loop() {
        let mut scenario = Scenario::load("remus100-helix").unwrap();
        assert_eq!(scenario.actuators.observer_input, ObserverInput::Lagged);
        scenario.simulation.duration = 5.0;
        let mut samples = Samples::default();
        auvtrack_sim::run(
            &scenario,
            ControllerKind::Adrc,
            &mut [&mut samples],
            &AtomicBool::new(false),
        )
        .unwrap();
        let fmu = Fmu::new(scenario, Part::Controller, ControllerKind::Adrc).unwrap();
        let mut part = start(&fmu).unwrap();
        assert!(samples.0.len() > 400);
        for (k, (measured, commands)) in samples.0.iter().enumerate() {
            for (i, &x) in measured.iter().enumerate() {
                part.set_input(i, x);
            }
            for (j, &want) in commands.iter().enumerate() {
                assert_eq!(
                    part.output(Output::Command(j)),
                    want,
                    "k = {k}, command {j}"
                );
            }
            part.step(1).unwrap();
        }
    }
}
