//! Backstepping active-disturbance-rejection controller with a time-varying
//! barrier Lyapunov function on the position error (docs/model.md §13).

use alloc::borrow::Cow;
use alloc::string::String;
use alloc::vec::Vec;

use super::{
    BacksteppingConfig, BacksteppingTelemetry, Controller, Design, InvalidParameter, SharedState,
    StopRequest, Telemetry,
};
use crate::errors::Tracking;
use crate::model::{Command, State, VehicleParams};

/// Backstepping ADRC (docs/model.md §13): kinematic steps 1–5 with the BLF weight W and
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
    fn name(&self) -> &str {
        "adrc"
    }

    fn step(&mut self, t: f64, measured: &State, _full: &[f64], tracking: &Tracking) -> Command {
        self.shared
            .kinematic_step(t, measured, tracking, Design::Adrc);
        let d = self.shared.telemetry.d_hat;
        self.shared.dynamic_law(measured, [d[0], d[3], d[4]])
    }

    fn observe(&mut self, applied: &Command) {
        self.shared.observe(applied);
    }

    fn channel_names(&self) -> Vec<String> {
        self.shared.channel_names()
    }

    fn channels(&self, out: &mut [f64]) {
        self.shared.channels(out);
    }

    /// The BLF is undefined once the measured position error reaches kb(t)
    /// (docs/model.md §12): the run cannot go on, unless the quadratic
    /// fallback steers on (§13.5).
    fn stop_request(&self) -> Option<StopRequest> {
        let tm = &self.shared.telemetry;
        let stop = self.shared.config.barrier.on_loss == crate::barrier::BarrierFallback::Stop;
        (stop && tm.barrier.lost).then(|| StopRequest {
            constraint: Cow::Owned(alloc::format!(
                "its barrier was lost: the measured position error |e| = {:.4} m reached kb = {:.4} m",
                crate::math::sqrt(tm.errors.norm_sq()),
                tm.barrier.kb
            )),
        })
    }
}

impl BacksteppingTelemetry for BacksteppingAdrc {
    fn telemetry(&self) -> &Telemetry {
        &self.shared.telemetry
    }
}
