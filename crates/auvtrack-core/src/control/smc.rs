//! Backstepping sliding-mode comparator (docs/model.md §14): the same kinematic steps
//! with a quadratic Lyapunov function, no observer compensation, and a
//! boundary-layer switching term in step 6.

use alloc::string::String;
use alloc::vec::Vec;

use super::{
    BacksteppingConfig, BacksteppingTelemetry, Controller, Design, InvalidParameter, Rule,
    SharedState, Telemetry,
};
use crate::errors::Tracking;
use crate::math::sat;
use crate::model::{Command, State, VehicleParams};

/// Switching gains η and boundary-layer widths Φ of the sliding-mode terms
/// (docs/model.md §14). `Default` is the paper scenario's set.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct SmcGains {
    /// (SMC) switching gain η_u \[m/s²\], surge.
    pub eta_u: f64,
    /// (SMC) switching gain η_q \[rad/s²\], pitch.
    pub eta_q: f64,
    /// (SMC) switching gain η_r \[rad/s²\], yaw.
    pub eta_r: f64,
    /// (SMC) boundary-layer width Φ_u \[m/s\].
    pub phi_u: f64,
    /// (SMC) boundary-layer width Φ_q \[rad/s\].
    pub phi_q: f64,
    /// (SMC) boundary-layer width Φ_r \[rad/s\].
    pub phi_r: f64,
}

impl Default for SmcGains {
    fn default() -> Self {
        Self {
            eta_u: 0.10,
            eta_q: 0.15,
            eta_r: 0.20,
            phi_u: 0.05,
            phi_q: 0.05,
            phi_r: 0.05,
        }
    }
}

impl SmcGains {
    /// Every broken rule: η finite and ≥ 0, Φ finite and > 0.
    pub fn problems(&self) -> Vec<InvalidParameter> {
        let eta = [
            ("smc.eta_u", self.eta_u),
            ("smc.eta_q", self.eta_q),
            ("smc.eta_r", self.eta_r),
        ];
        let phi = [
            ("smc.phi_u", self.phi_u),
            ("smc.phi_q", self.phi_q),
            ("smc.phi_r", self.phi_r),
        ];
        let eta = eta
            .into_iter()
            .filter(|(_, v)| !(v.is_finite() && *v >= 0.0))
            .map(|(key, value)| InvalidParameter {
                key,
                value,
                rule: Rule::NonNegativeFinite,
            });
        let phi = phi
            .into_iter()
            .filter(|(_, v)| !(v.is_finite() && *v > 0.0))
            .map(|(key, value)| InvalidParameter {
                key,
                value,
                rule: Rule::PositiveFinite,
            });
        eta.chain(phi).collect()
    }
}

/// Backstepping SMC (docs/model.md §14). The RLESOs still run so that their accuracy
/// can be logged, but their outputs are not used.
#[derive(Clone, Copy, Debug)]
pub struct BacksteppingSmc {
    shared: SharedState,
    smc: SmcGains,
}

impl BacksteppingSmc {
    /// A controller for the `nominal` model. Fails on an ill-posed configuration.
    pub fn new(
        nominal: VehicleParams,
        config: BacksteppingConfig,
        smc: SmcGains,
    ) -> Result<Self, InvalidParameter> {
        if let Some(p) = smc.problems().into_iter().next() {
            return Err(p);
        }
        Ok(Self {
            shared: SharedState::new(nominal, config)?,
            smc,
        })
    }
}

impl Controller for BacksteppingSmc {
    fn name(&self) -> &str {
        "smc"
    }

    fn step(&mut self, t: f64, measured: &State, _full: &[f64], tracking: &Tracking) -> Command {
        self.shared
            .kinematic_step(t, measured, tracking, Design::Smc);
        let [su, sq, sr] = self.shared.velocity_errors(measured);
        let g = &self.smc;
        let switching = [
            g.eta_u * sat(su / g.phi_u),
            g.eta_q * sat(sq / g.phi_q),
            g.eta_r * sat(sr / g.phi_r),
        ];
        self.shared.dynamic_law(measured, switching)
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
}

impl BacksteppingTelemetry for BacksteppingSmc {
    fn telemetry(&self) -> &Telemetry {
        &self.shared.telemetry
    }
}
