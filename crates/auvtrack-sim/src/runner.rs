//! A scenario's runs: the scenario-driven wrapper around the public loop
//! of [`crate::simulation`] for the built-in controllers (docs/model.md §15).

use std::sync::atomic::AtomicBool;

use auvtrack_core::control::{BacksteppingAdrc, BacksteppingSmc};
use auvtrack_core::{Controller, InvalidParameter, Plant, PlantModel, Schedule};
use serde::Serialize;

use crate::open_loop::OpenLoop;
use crate::scenario::{Scenario, TrajectorySpec, VehicleKind, controller_key};
pub use crate::simulation::EndReason;
use crate::simulation::{Outcome, Recorder, Simulation};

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
}

impl ControllerKind {
    /// Both, in the order they are reported.
    pub const BOTH: [ControllerKind; 2] = [ControllerKind::Adrc, ControllerKind::Smc];

    /// The runs a scenario has: its open-loop schedule, or the ADRC and the SMC.
    pub fn of(scenario: &Scenario) -> &'static [ControllerKind] {
        if scenario.is_open_loop() {
            &[ControllerKind::OpenLoop]
        } else {
            &Self::BOTH
        }
    }

    /// File-name form: `adrc`, `smc`, `open_loop`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Adrc => "adrc",
            Self::Smc => "smc",
            Self::OpenLoop => "open_loop",
        }
    }

    /// True when the control law uses its observers' estimates D̂: the
    /// ADRC's only. The SMC runs the same RLESOs and logs D̂, but its law
    /// does not use them (docs/model.md §14); an open-loop run has none.
    pub fn uses_observers(self) -> bool {
        self == Self::Adrc
    }

    /// Display form: `ADRC`, `SMC`, `open loop`.
    pub fn label(self) -> &'static str {
        match self {
            Self::Adrc => "ADRC",
            Self::Smc => "SMC",
            Self::OpenLoop => "open loop",
        }
    }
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

/// Run the scenario's controller `kind`, feeding every sample to the
/// recorders. `interrupt`, when set by another thread, stops the run after
/// the current sample (recorded as the last one).
pub fn run(
    scenario: &Scenario,
    kind: ControllerKind,
    recorders: &mut [&mut dyn Recorder],
    interrupt: &AtomicBool,
) -> Result<RunOutcome, RunError> {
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
    let outcome = match scenario.vehicle.kind {
        VehicleKind::Wl2 => run_on(
            scenario,
            scenario.plant(),
            scenario.initial.state(),
            kind,
            recorders,
            interrupt,
        )?,
        VehicleKind::Remus100 => run_on(
            scenario,
            scenario.remus100_plant(),
            scenario.initial.remus100(),
            kind,
            recorders,
            interrupt,
        )?,
    };
    Ok(RunOutcome {
        controller: kind,
        outcome,
    })
}

/// [`run`] on one plant.
fn run_on<P: PlantModel>(
    scenario: &Scenario,
    plant: P,
    initial: P::State,
    kind: ControllerKind,
    recorders: &mut [&mut dyn Recorder],
    interrupt: &AtomicBool,
) -> Result<Outcome, RunError> {
    let config = scenario.controller_config();
    let invalid = |p: InvalidParameter| RunError::InvalidController {
        key: match p.key {
            "nominal_speed" => "vehicle.nominal_speed".to_string(),
            _ => controller_key(&p),
        },
        value: p.value,
        reason: p.rule.to_string(),
    };
    let nominal = scenario.nominal_model().map_err(invalid)?;
    Ok(match kind {
        ControllerKind::Adrc => {
            let controller = BacksteppingAdrc::new(nominal, config).map_err(invalid)?;
            simulation_on(scenario, plant, initial, controller).run(recorders, interrupt)?
        }
        ControllerKind::Smc => {
            let controller =
                BacksteppingSmc::new(nominal, config, scenario.controller.smc).map_err(invalid)?;
            simulation_on(scenario, plant, initial, controller).run(recorders, interrupt)?
        }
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
            simulation_on(scenario, plant, initial, OpenLoop::new(schedule))
                .run(recorders, interrupt)?
        }
    })
}
