//! A scenario's runs: the scenario-driven wrapper around the public loop
//! of [`crate::simulation`] for the built-in controllers (docs/model.md §15).

use std::sync::atomic::AtomicBool;

use auvtrack_core::control::{BacksteppingAdrc, BacksteppingSmc};
use auvtrack_core::{Controller, InvalidParameter, Plant};
use serde::Serialize;

use crate::scenario::{Scenario, TrajectorySpec, controller_key};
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
}

impl ControllerKind {
    /// Both, in the order they are reported.
    pub const BOTH: [ControllerKind; 2] = [ControllerKind::Adrc, ControllerKind::Smc];

    /// File-name form: `adrc`, `smc`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Adrc => "adrc",
            Self::Smc => "smc",
        }
    }

    /// Display form: `ADRC`, `SMC`.
    pub fn label(self) -> &'static str {
        match self {
            Self::Adrc => "ADRC",
            Self::Smc => "SMC",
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
    /// Writing an output failed.
    #[error("writing the outputs failed: {0}")]
    Io(#[from] std::io::Error),
}

/// The scenario's run of `controller`: its plant (true model, external
/// disturbance, current), reference, initial state, step, duration,
/// sub-steps, pitch limit, barrier bound, sensors and actuators. Every
/// controller gets the identical setting.
pub fn simulation_for<C: Controller>(
    scenario: &Scenario,
    controller: C,
) -> Simulation<Plant, C, TrajectorySpec> {
    let sim = &scenario.simulation;
    Simulation::new(
        scenario.plant(),
        controller,
        scenario.trajectory.clone(),
        scenario.initial,
        sim.step,
        sim.duration,
    )
    .nominal(scenario.model.nominal)
    .substeps(sim.substeps)
    .pitch_limit_deg(sim.pitch_limit_deg)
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
    let config = scenario.controller_config();
    let nominal = scenario.model.nominal;
    let invalid = |p: InvalidParameter| RunError::InvalidController {
        key: controller_key(&p),
        value: p.value,
        reason: p.rule.to_string(),
    };
    let outcome = match kind {
        ControllerKind::Adrc => {
            let controller = BacksteppingAdrc::new(nominal, config).map_err(invalid)?;
            simulation_for(scenario, controller).run(recorders, interrupt)?
        }
        ControllerKind::Smc => {
            let controller =
                BacksteppingSmc::new(nominal, config, scenario.controller.smc).map_err(invalid)?;
            simulation_for(scenario, controller).run(recorders, interrupt)?
        }
    };
    Ok(RunOutcome {
        controller: kind,
        outcome,
    })
}
