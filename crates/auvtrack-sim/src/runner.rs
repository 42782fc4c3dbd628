//! A scenario's runs: the scenario-driven wrapper around the public loop
//! of [`crate::simulation`] for the built-in controllers (docs/model.md §15).
//!
//! [`ScenarioSimulation`] is a scenario's simulation on its vehicle (WL-II
//! or REMUS 100, chosen once here), run to its end or stepped one control
//! period at a time with the controller's command, the caller's, or an
//! offset added to the controller's (docs/model.md §15, §17);
//! [`scenario_simulation`] sets one up for a built-in controller or none,
//! [`run`] runs a built-in controller to the end.

use std::io;
use std::sync::atomic::AtomicBool;

use auvtrack_core::control::{BacksteppingAdrc, BacksteppingSmc};
use auvtrack_core::remus100::Remus100Plant;
use auvtrack_core::{
    BarrierTerms, BodyErrors, Command, Controller, DesiredMotion, InvalidParameter, Plant,
    PlantModel, ReferencePoint, Schedule, State, StopRequest, Tracking,
};
use serde::Serialize;

use crate::open_loop::OpenLoop;
use crate::scenario::{Scenario, TrajectorySpec, VehicleKind, controller_key};
pub use crate::simulation::EndReason;
use crate::simulation::{Outcome, Recorder, Simulation, StepError, StepInput};
use crate::user_plant::{UserPlant, UserState};

/// Which controller a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// Backstepping ADRC with the time-varying BLF (docs/model.md §13).
    Adrc,
    /// Backstepping sliding-mode comparator (docs/model.md §14).
    Smc,
    /// The scenario's open-loop schedule (`controller.kind = "open_loop"`).
    OpenLoop,
    /// REMUS 100's ALOS path following with its autopilots
    /// (`[controller.alos]`, docs/remus100.md §11).
    Alos,
}

impl ControllerKind {
    /// Both, in the order they are reported.
    pub const BOTH: [ControllerKind; 2] = [ControllerKind::Adrc, ControllerKind::Smc];

    /// Both trajectory trackers and the path follower, in the order they
    /// are reported.
    pub const WITH_PATH_FOLLOWING: [ControllerKind; 3] = [
        ControllerKind::Adrc,
        ControllerKind::Smc,
        ControllerKind::Alos,
    ];

    /// Every kind.
    pub const ALL: [ControllerKind; 4] = [
        ControllerKind::Adrc,
        ControllerKind::Smc,
        ControllerKind::OpenLoop,
        ControllerKind::Alos,
    ];

    /// The runs a scenario has: its open-loop schedule; the ADRC, the SMC
    /// and the ALOS when it has `[controller.alos]`; or the ADRC and the SMC.
    pub fn of(scenario: &Scenario) -> &'static [ControllerKind] {
        if scenario.is_open_loop() {
            &[ControllerKind::OpenLoop]
        } else if scenario.controller.alos.is_some() {
            &Self::WITH_PATH_FOLLOWING
        } else {
            &Self::BOTH
        }
    }

    /// File-name form: `adrc`, `smc`, `open_loop`, `alos`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Adrc => "adrc",
            Self::Smc => "smc",
            Self::OpenLoop => "open_loop",
            Self::Alos => "alos",
        }
    }

    /// True when the control law uses its observers' estimates D̂: the
    /// ADRC's only. The SMC runs the same RLESOs and logs D̂, but its law
    /// does not use them (docs/model.md §14); an open-loop run has none.
    pub fn uses_observers(self) -> bool {
        self == Self::Adrc
    }

    /// Display form: `ADRC`, `SMC`, `open loop`, `ALOS`.
    pub fn label(self) -> &'static str {
        match self {
            Self::Adrc => "ADRC",
            Self::Smc => "SMC",
            Self::OpenLoop => "open loop",
            Self::Alos => "ALOS",
        }
    }
}

/// The loop's controller of a path-following run: the REMUS plant's input
/// stage flies the vehicle ([`Remus100Plant::autopilot`]), so this commands
/// τ = 0, which the plant ignores, and has no observers.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathFollowing;

impl Controller for PathFollowing {
    fn name(&self) -> &str {
        "alos"
    }

    fn step(&mut self, _t: f64, _measured: &State, _full: &[f64], _tracking: &Tracking) -> Command {
        Command::default()
    }

    fn observe(&mut self, _applied: &Command) {}
}

/// The result of one run of a built-in controller: which one, and how
/// its run went (the fields of [`Outcome`] read through it).
#[derive(Clone, Debug, Serialize)]
pub struct RunOutcome {
    /// Which controller.
    pub controller: ControllerKind,
    /// How the run went.
    #[serde(flatten)]
    pub outcome: Outcome,
}

impl std::ops::Deref for RunOutcome {
    type Target = Outcome;

    fn deref(&self) -> &Outcome {
        &self.outcome
    }
}

/// A failure that is not the simulation's: a scenario the controllers
/// reject, or a recorder that cannot write.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The controller configuration is invalid (normally caught by validation).
    #[error("invalid controller parameter `{key}` = {value}: {reason}")]
    InvalidController {
        /// Scenario key path.
        key: String,
        /// Value.
        value: f64,
        /// Rule.
        reason: String,
    },
    /// The controller asked for is not one the scenario runs (an open-loop
    /// scenario runs only its schedule; a backstepping one only the ADRC/SMC).
    #[error("{0}")]
    WrongController(String),
    /// Writing an output failed.
    #[error("writing the outputs failed: {0}")]
    Io(#[from] std::io::Error),
}

/// The scenario's run of `controller` on the WL-II plant: its plant (true
/// model, external disturbance, current), reference, initial state, step,
/// duration, sub-steps, pitch limit, barrier bound, sensors and actuators.
/// Every controller gets the identical setting.
pub fn simulation_for<C: Controller>(
    scenario: &Scenario,
    controller: C,
) -> Simulation<Plant, C, TrajectorySpec> {
    simulation_on(
        scenario,
        scenario.plant(),
        scenario.initial.state(),
        controller,
    )
}

/// The scenario's run of `controller` on `plant` from `initial` (any
/// vehicle), with the nominal model [`Scenario::nominal_model`] for the
/// logged D (the paper's model if that is refused; validation refuses it first).
pub fn simulation_on<P: PlantModel, C: Controller>(
    scenario: &Scenario,
    plant: P,
    initial: P::State,
    controller: C,
) -> Simulation<P, C, TrajectorySpec> {
    let sim = &scenario.simulation;
    Simulation::new(
        plant,
        controller,
        scenario.trajectory.clone(),
        initial,
        sim.step,
        sim.duration,
    )
    .nominal(scenario.nominal_model().unwrap_or(scenario.model.nominal))
    .substeps(sim.substeps)
    .pitch_limit(sim.pitch_limit)
    .barrier(scenario.controller.barrier)
    .sensors(&scenario.sensors)
    .actuators(&scenario.actuators)
}

/// The controller of a [`ScenarioSimulation`]: a built-in one, none, or
/// any other (one type for every choice, so that one stepped simulation
/// type serves them all). It implements [`Controller`] by delegating.
pub enum LoopController {
    /// Backstepping ADRC (docs/model.md §13).
    Adrc(BacksteppingAdrc),
    /// Backstepping SMC (docs/model.md §14).
    Smc(BacksteppingSmc),
    /// The scenario's open-loop schedule.
    OpenLoop(OpenLoop),
    /// The ALOS autopilot in the REMUS plant's input stage.
    PathFollowing(PathFollowing),
    /// No controller: the caller commands every period (it commands zero
    /// τ and has no channels; see [`Simulation::caller_commands`]).
    External,
    /// Any other controller (a user's type, a Python object).
    Custom(Box<dyn Controller + Send>),
}

/// `$body` with `$c` bound to the controller inside a [`LoopController`]
/// (`External` answers `$external`).
macro_rules! each_controller {
    ($self:expr, $c:ident => $body:expr, $external:expr) => {
        match $self {
            LoopController::Adrc($c) => $body,
            LoopController::Smc($c) => $body,
            LoopController::OpenLoop($c) => $body,
            LoopController::PathFollowing($c) => $body,
            LoopController::Custom($c) => $body,
            LoopController::External => $external,
        }
    };
}

impl Controller for LoopController {
    fn name(&self) -> &str {
        each_controller!(self, c => c.name(), "external")
    }

    fn step(&mut self, t: f64, measured: &State, full: &[f64], tracking: &Tracking) -> Command {
        each_controller!(self, c => c.step(t, measured, full, tracking), Command::default())
    }

    fn observe(&mut self, applied: &Command) {
        each_controller!(self, c => c.observe(applied), ())
    }

    fn channel_names(&self) -> Vec<String> {
        each_controller!(self, c => c.channel_names(), Vec::new())
    }

    fn channels(&self, out: &mut [f64]) {
        each_controller!(self, c => c.channels(out), ())
    }

    fn stop_request(&self) -> Option<StopRequest> {
        each_controller!(self, c => c.stop_request(), None)
    }

    fn plant_inputs(&self) -> Option<[f64; 3]> {
        each_controller!(self, c => c.plant_inputs(), None)
    }
}

/// A scenario's simulation on its vehicle: [`Simulation`] over the
/// vehicle's plant, with every method of the stepped simulation
/// (docs/model.md §15). Build it with [`ScenarioSimulation::new`] (any
/// controller) or [`scenario_simulation`] (a built-in one or none).
pub enum ScenarioSimulation<C = LoopController> {
    /// The 5-DOF WL-II plant (docs/model.md §2–§7).
    Wl2(Box<Simulation<Plant, C, TrajectorySpec>>),
    /// The REMUS 100 6-DOF plant (docs/remus100.md), or another torpedo
    /// vehicle of `[vehicle.torpedo]`. (Both boxed: the two simulations
    /// differ in size by hundreds of bytes.)
    Remus100(Box<Simulation<Remus100Plant, C, TrajectorySpec>>),
    /// A vehicle model of the user's own ([`UserPlant`]) on a WL-II
    /// scenario: the controllers are designed from `model.nominal`.
    User(Box<Simulation<UserPlant, C, TrajectorySpec>>),
}

/// `$body` with `$s` bound to the [`Simulation`] inside a [`ScenarioSimulation`].
macro_rules! each_vehicle {
    ($self:expr, $s:ident => $body:expr) => {
        match $self {
            ScenarioSimulation::Wl2($s) => $body,
            ScenarioSimulation::Remus100($s) => $body,
            ScenarioSimulation::User($s) => $body,
        }
    };
}

impl<C: Controller> ScenarioSimulation<C> {
    /// The scenario's simulation of `controller` on the scenario's vehicle
    /// ([`simulation_on`] with its plant and initial state).
    pub fn new(scenario: &Scenario, controller: C) -> Self {
        match scenario.vehicle.kind {
            VehicleKind::Wl2 => Self::Wl2(Box::new(simulation_for(scenario, controller))),
            VehicleKind::Remus100 => {
                Self::on_remus100(scenario, scenario.remus100_plant(), controller)
            }
        }
    }

    /// The scenario's simulation of `controller` on a vehicle model of the
    /// user's own, from `initial`. Refused for a REMUS 100 scenario (the
    /// controllers of a model of one's own are designed from the 5-DOF
    /// `model.nominal`).
    pub fn with_plant(
        scenario: &Scenario,
        plant: UserPlant,
        initial: UserState,
        controller: C,
    ) -> Result<Self, RunError> {
        if scenario.vehicle.kind != VehicleKind::Wl2 {
            return Err(RunError::WrongController(format!(
                "scenario `{}` simulates REMUS 100: a vehicle model of your own takes a 5-DOF scenario (vehicle.kind = \"wl2\"), whose model.nominal the controllers are designed from",
                scenario.name
            )));
        }
        Ok(Self::User(Box::new(simulation_on(
            scenario, plant, initial, controller,
        ))))
    }

    /// The scenario's simulation of `controller` on `plant`.
    fn on_remus100(scenario: &Scenario, plant: Remus100Plant, controller: C) -> Self {
        Self::Remus100(Box::new(simulation_on(
            scenario,
            plant,
            scenario.initial.remus100(),
            controller,
        )))
    }

    /// The simulation of the built-in controller `kind` (built by
    /// [`builtin_controller`] as `controller`): a path-following run flies
    /// REMUS 100 with the scenario's ALOS autopilot in the plant's input
    /// stage, every other run is [`Self::new`].
    fn builtin(scenario: &Scenario, kind: ControllerKind, controller: C) -> Result<Self, RunError> {
        if kind != ControllerKind::Alos {
            return Ok(Self::new(scenario, controller));
        }
        let autopilot = scenario
            .path_autopilot()
            .ok_or_else(|| {
                RunError::WrongController(format!(
                    "scenario `{}` has no [controller.alos] on a REMUS 100 waypoint path: it does not run the ALOS",
                    scenario.name
                ))
            })?
            .map_err(invalid_controller)?;
        Ok(Self::on_remus100(
            scenario,
            scenario.remus100_plant().autopilot(autopilot),
            controller,
        ))
    }

    /// The same simulation commanded by the caller every period
    /// ([`Simulation::caller_commands`]).
    pub fn caller_commands(self) -> Self {
        match self {
            Self::Wl2(s) => Self::Wl2(Box::new(s.caller_commands())),
            Self::Remus100(s) => Self::Remus100(Box::new(s.caller_commands())),
            Self::User(s) => Self::User(Box::new(s.caller_commands())),
        }
    }

    /// The same simulation without an end at the duration
    /// ([`Simulation::open_ended`]).
    pub fn open_ended(self) -> Self {
        match self {
            Self::Wl2(s) => Self::Wl2(Box::new(s.open_ended())),
            Self::Remus100(s) => Self::Remus100(Box::new(s.open_ended())),
            Self::User(s) => Self::User(Box::new(s.open_ended())),
        }
    }

    /// The REMUS 100 plant, to command its actuators between two periods
    /// ([`Remus100Plant::hold`]); `None` for WL-II.
    pub fn remus100_plant_mut(&mut self) -> Option<&mut Remus100Plant> {
        match self {
            Self::Remus100(s) => Some(s.plant_mut()),
            Self::Wl2(_) | Self::User(_) => None,
        }
    }

    /// The user's vehicle model, to read its error after a run; `None` for
    /// the built-in plants.
    pub fn user_plant(&self) -> Option<&UserPlant> {
        match self {
            Self::User(s) => Some(s.plant()),
            Self::Wl2(_) | Self::Remus100(_) => None,
        }
    }

    /// [`Simulation::run`].
    pub fn run(
        &mut self,
        recorders: &mut [&mut dyn Recorder],
        interrupt: &AtomicBool,
    ) -> io::Result<Outcome> {
        each_vehicle!(self, s => s.run(recorders, interrupt))
    }

    /// [`Simulation::start`].
    pub fn start(&mut self, recorders: &mut [&mut dyn Recorder]) -> io::Result<()> {
        each_vehicle!(self, s => s.start(recorders))
    }

    /// [`Simulation::step`].
    pub fn step(
        &mut self,
        input: StepInput,
        recorders: &mut [&mut dyn Recorder],
    ) -> Result<(), StepError> {
        each_vehicle!(self, s => s.step(input, recorders))
    }

    /// [`Simulation::finish`].
    pub fn finish(&mut self, recorders: &mut [&mut dyn Recorder]) -> io::Result<Outcome> {
        each_vehicle!(self, s => s.finish(recorders))
    }

    /// Which vehicle the controllers see: WL-II's 5-DOF view for a model
    /// of the user's own too.
    pub fn vehicle(&self) -> VehicleKind {
        match self {
            Self::Wl2(_) | Self::User(_) => VehicleKind::Wl2,
            Self::Remus100(_) => VehicleKind::Remus100,
        }
    }

    /// [`Simulation::controller`].
    pub fn controller(&self) -> &C {
        each_vehicle!(self, s => s.controller())
    }

    /// [`Simulation::needs_commands`].
    pub fn needs_commands(&self) -> bool {
        each_vehicle!(self, s => s.needs_commands())
    }

    /// [`Simulation::time`] \[s\].
    pub fn time(&self) -> f64 {
        each_vehicle!(self, s => s.time())
    }

    /// [`Simulation::sample`].
    pub fn sample(&self) -> u64 {
        each_vehicle!(self, s => s.sample())
    }

    /// [`Simulation::h`] \[s\].
    pub fn h(&self) -> f64 {
        each_vehicle!(self, s => s.h())
    }

    /// [`Simulation::state`].
    pub fn state(&self) -> &State {
        each_vehicle!(self, s => s.state())
    }

    /// [`Simulation::full_state`] (WL-II: its ten states; REMUS 100: the
    /// twelve rigid-body states, then its actuator states).
    pub fn full_state(&self) -> &[f64] {
        each_vehicle!(self, s => s.full_state())
    }

    /// [`Simulation::measured`].
    pub fn measured(&self) -> &State {
        each_vehicle!(self, s => s.measured())
    }

    /// [`Simulation::reference`].
    pub fn reference(&self) -> &ReferencePoint {
        each_vehicle!(self, s => s.reference())
    }

    /// [`Simulation::desired`].
    pub fn desired(&self) -> &DesiredMotion {
        each_vehicle!(self, s => s.desired())
    }

    /// [`Simulation::errors`].
    pub fn errors(&self) -> &BodyErrors {
        each_vehicle!(self, s => s.errors())
    }

    /// [`Simulation::measured_errors`].
    pub fn measured_errors(&self) -> &BodyErrors {
        each_vehicle!(self, s => s.measured_errors())
    }

    /// [`Simulation::barrier_terms`].
    pub fn barrier_terms(&self) -> &BarrierTerms {
        each_vehicle!(self, s => s.barrier_terms())
    }

    /// [`Simulation::is_done`].
    pub fn is_done(&self) -> bool {
        each_vehicle!(self, s => s.is_done())
    }

    /// [`Simulation::end`].
    pub fn end(&self) -> Option<EndReason> {
        each_vehicle!(self, s => s.end())
    }

    /// [`Simulation::end_detail`].
    pub fn end_detail(&self) -> Option<&str> {
        each_vehicle!(self, s => s.end_detail())
    }

    /// [`Simulation::end_time`].
    pub fn end_time(&self) -> Option<f64> {
        each_vehicle!(self, s => s.end_time())
    }
}

/// The [`RunError`] of an invalid controller parameter, named by its scenario key.
fn invalid_controller(p: InvalidParameter) -> RunError {
    RunError::InvalidController {
        key: match p.key {
            "nominal_speed" => "vehicle.nominal_speed".to_string(),
            _ => controller_key(&p),
        },
        value: p.value,
        reason: p.rule.to_string(),
    }
}

/// Check that the scenario runs the controller `kind` (an open-loop
/// scenario only its schedule, a backstepping one the ADRC and SMC, and
/// the ALOS when it has `[controller.alos]`) and build it from the scenario.
pub fn builtin_controller(
    scenario: &Scenario,
    kind: ControllerKind,
) -> Result<LoopController, RunError> {
    let open = scenario.is_open_loop();
    if open != (kind == ControllerKind::OpenLoop) {
        return Err(RunError::WrongController(if open {
            format!(
                "scenario `{}` is open loop (controller.kind = \"open_loop\"): it runs its schedule, not the {}",
                scenario.name,
                kind.label()
            )
        } else {
            format!(
                "scenario `{}` has no open-loop schedule (controller.kind = \"backstepping\"): it runs the ADRC and the SMC",
                scenario.name
            )
        }));
    }
    let config = scenario.controller_config();
    let invalid = invalid_controller;
    let nominal = scenario.nominal_model().map_err(invalid)?;
    Ok(match kind {
        ControllerKind::Adrc => {
            LoopController::Adrc(BacksteppingAdrc::new(nominal, config).map_err(invalid)?)
        }
        ControllerKind::Smc => LoopController::Smc(
            BacksteppingSmc::new(nominal, config, scenario.controller.smc).map_err(invalid)?,
        ),
        ControllerKind::OpenLoop => {
            // REMUS 100 takes its schedule's actuator commands in the plant.
            let schedule = match scenario.vehicle.kind {
                VehicleKind::Wl2 => Schedule::new(
                    scenario
                        .controller
                        .schedule
                        .iter()
                        .map(|row| (row.t, row.command()))
                        .collect(),
                ),
                VehicleKind::Remus100 => Schedule::default(),
            };
            LoopController::OpenLoop(OpenLoop::new(schedule))
        }
        ControllerKind::Alos => {
            if !ControllerKind::of(scenario).contains(&kind) {
                return Err(RunError::WrongController(format!(
                    "scenario `{}` has no [controller.alos]: it runs the ADRC and the SMC",
                    scenario.name
                )));
            }
            LoopController::PathFollowing(PathFollowing)
        }
    })
}

/// The scenario's simulation of the built-in controller `kind`
/// ([`builtin_controller`]), or with `None` of no controller: the caller
/// commands every period. Not started: call [`ScenarioSimulation::start`]
/// with its recorders.
pub fn scenario_simulation(
    scenario: &Scenario,
    kind: Option<ControllerKind>,
) -> Result<ScenarioSimulation, RunError> {
    Ok(match kind {
        Some(kind) => {
            ScenarioSimulation::builtin(scenario, kind, builtin_controller(scenario, kind)?)?
        }
        None => ScenarioSimulation::new(scenario, LoopController::External).caller_commands(),
    })
}

/// Run the scenario's controller `kind`, feeding every sample to the
/// recorders. `interrupt`, when set by another thread, stops the run after
/// the current sample (recorded as the last one).
pub fn run(
    scenario: &Scenario,
    kind: ControllerKind,
    recorders: &mut [&mut dyn Recorder],
    interrupt: &AtomicBool,
) -> Result<RunOutcome, RunError> {
    // Each built-in controller's own loop (no dispatch per period); any
    // other controller through the enum.
    let outcome = match builtin_controller(scenario, kind)? {
        LoopController::Adrc(c) => ScenarioSimulation::new(scenario, c).run(recorders, interrupt),
        LoopController::Smc(c) => ScenarioSimulation::new(scenario, c).run(recorders, interrupt),
        LoopController::OpenLoop(c) => {
            ScenarioSimulation::new(scenario, c).run(recorders, interrupt)
        }
        other => ScenarioSimulation::builtin(scenario, kind, other)?.run(recorders, interrupt),
    }?;
    Ok(RunOutcome {
        controller: kind,
        outcome,
    })
}
