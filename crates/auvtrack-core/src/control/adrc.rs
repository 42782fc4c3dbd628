//! Backstepping active-disturbance-rejection controller with a time-varying
//! barrier Lyapunov function on the position error (spec H).

use super::{BacksteppingConfig, Controller, Design, InvalidParameter, SharedState, Telemetry};
use crate::model::{Command, State, VehicleParams};
use crate::reference::ReferencePoint;

/// Backstepping ADRC (spec H): kinematic steps 1–5 with the BLF weight W and
/// k̄, RLESO estimates D̂ compensated in step 6 and in the sway/heave
/// accelerations of steps 2–3.
#[derive(Clone, Copy, Debug)]
pub struct BacksteppingAdrc {
    shared: SharedState,
}

impl BacksteppingAdrc {
    /// A controller for the `nominal` model. Fails on an ill-posed configuration.
    pub fn new(
        nominal: VehicleParams,
        config: BacksteppingConfig,
    ) -> Result<Self, InvalidParameter> {
        Ok(Self {
            shared: SharedState::new(nominal, config)?,
        })
    }
}

impl Controller for BacksteppingAdrc {
    fn name(&self) -> &'static str {
        "adrc"
    }

    fn step(&mut self, t: f64, measured: &State, reference: &ReferencePoint) -> Command {
        self.shared
            .kinematic_step(t, measured, reference, Design::Adrc);
        let d = self.shared.telemetry.d_hat;
        self.shared.dynamic_law(measured, [d[0], d[3], d[4]])
    }

    fn observe(&mut self, applied: &Command) {
        self.shared.observe(applied);
    }

    fn telemetry(&self) -> &Telemetry {
        &self.shared.telemetry
    }
}
