//! The paper scenario (docs/model.md §5, §6, §10, §15) assembled from the `Default`s of
//! every part: nominal model, perturbed plant with the C.2 disturbance, the
//! helix, the gains and h = 0.01 s. Used by tests and benchmarks; the
//! simulation layer builds the same thing from `scenarios/paper.toml`.

use crate::closed_loop::ClosedLoop;
use crate::control::{BacksteppingAdrc, BacksteppingConfig, BacksteppingSmc, Controller, SmcGains};
use crate::disturbance::ExternalDisturbance;
use crate::model::{State, TrueFactors, VehicleParams};
use crate::plant::Plant;
use crate::reference::Helix;

/// Controller and integration step h \[s\].
pub const STEP: f64 = 0.01;
/// Duration T \[s\]; samples k = 0 … T/h.
pub const DURATION: f64 = 150.0;

/// The true plant: nominal × factors of docs/model.md §5, disturbance of docs/model.md §6.
pub fn plant() -> Plant {
    Plant::new(
        VehicleParams::default().scaled(&TrueFactors::default()),
        ExternalDisturbance::default(),
    )
}

/// The paper's ADRC closed loop at sample 0.
pub fn adrc_loop() -> ClosedLoop<Plant, BacksteppingAdrc, Helix> {
    let controller =
        BacksteppingAdrc::new(VehicleParams::default(), BacksteppingConfig::paper(STEP));
    closed_loop(controller.expect("the paper configuration is valid"))
}

/// The paper's SMC closed loop at sample 0.
pub fn smc_loop() -> ClosedLoop<Plant, BacksteppingSmc, Helix> {
    let controller = BacksteppingSmc::new(
        VehicleParams::default(),
        BacksteppingConfig::paper(STEP),
        SmcGains::default(),
    );
    closed_loop(controller.expect("the paper configuration is valid"))
}

/// `controller` in the paper's plant, on the helix, from the paper's initial state.
fn closed_loop<C: Controller>(controller: C) -> ClosedLoop<Plant, C, Helix> {
    ClosedLoop::new(
        plant(),
        VehicleParams::default(),
        controller,
        Helix::default(),
        STEP,
        State::paper_initial(),
    )
}
