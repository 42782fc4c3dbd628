//! Trajectory-tracking controllers (docs/model.md §13, §14).
//!
//! Both controllers share the kinematic backstepping steps 1–5
//! ([`backstepping`]) and the tracking differentiators; they differ in the
//! Lyapunov function of the position error (time-varying BLF vs quadratic),
//! in whether the RLESO estimates are used, and in the robust term of the
//! dynamic step 6.

mod adrc;
pub mod alos;
pub mod backstepping;
pub mod guidance;
mod smc;

pub use adrc::BacksteppingAdrc;
pub use backstepping::{
    KinematicInputs, VirtualControls, guided_virtual_controls, virtual_controls,
};
pub use guidance::{AngleDerivative, AsinSaturation, GuidanceOptions};
pub use smc::{BacksteppingSmc, SmcGains};

use alloc::borrow::Cow;
use alloc::string::{String, ToString};
use alloc::vec::Vec;

use crate::barrier::{BarrierBound, BarrierTerms};
use crate::errors::{BodyErrors, Tracking};
pub use crate::invalid::{InvalidParameter, Rule};
use crate::model::{Command, State};
use crate::reference::DesiredMotion;

/// A request from a controller to end the run: a constraint it relies on
/// was lost (the ADRC's barrier, docs/model.md §12).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StopRequest {
    /// The constraint, in words (e.g. the ADRC's `"its barrier was lost: the measured position error |e| = 0.0803 m reached kb = 0.0688 m"`).
    pub constraint: Cow<'static, str>,
}

/// A sampled-data tracking controller (docs/model.md §15).
///
/// Per control period the loop calls [`Controller::step`] with the
/// measurement of sample k, applies the command (possibly altered by
/// actuators), then calls [`Controller::observe`] with what was applied so
/// the observers advance with the input the plant really received.
///
/// Besides the command a controller reports named *channels* (its
/// intermediates, recorded as extra columns) whose names it gives once when
/// a run starts, and may ask the loop to stop ([`Controller::stop_request`]).
///
/// # Example
///
/// A proportional surge-speed law with one recorded channel:
///
/// ```
/// use auvtrack_core::{Command, Controller, ReferencePoint, State, Tracking};
///
/// struct SpeedHold {
///     gain: f64,
///     target: f64,
///     error: f64,
/// }
///
/// impl Controller for SpeedHold {
///     fn name(&self) -> &str {
///         "speed-hold"
///     }
///     fn step(&mut self, _t: f64, measured: &State, _full: &[f64], _tracking: &Tracking) -> Command {
///         self.error = self.target - measured.u;
///         Command { tau_u: self.gain * self.error, ..Command::default() }
///     }
///     fn observe(&mut self, _applied: &Command) {}
///     fn channel_names(&self) -> Vec<String> {
///         vec!["u_error".into()]
///     }
///     fn channels(&self, out: &mut [f64]) {
///         out[0] = self.error;
///     }
/// }
///
/// let mut law = SpeedHold { gain: 100.0, target: 1.0, error: 0.0 };
/// let slow = State { u: 0.5, ..State::default() };
/// let tracking = Tracking::new(&slow, ReferencePoint::default());
/// let command = law.step(0.0, &slow, &slow.to_array(), &tracking);
/// assert_eq!(command.tau_u, 50.0);
/// let mut recorded = [0.0];
/// law.channels(&mut recorded);
/// assert_eq!(recorded, [0.5]);
/// assert!(law.stop_request().is_none());
/// ```
pub trait Controller {
    /// Short name (`"adrc"`, `"smc"`).
    fn name(&self) -> &str;
    /// Compute τ\[k\] at time `t` = k h from the measured state, the
    /// vehicle's full state vector `full` (in the order of
    /// [`crate::PlantModel::state_names`]; the sensor models act on the
    /// ten-state projection only, the other components are the true ones)
    /// and the [`Tracking`] of the measurement against the reference
    /// (`tracking.reference` is the reference point, `tracking.desired` the
    /// desired attitude and speed, `tracking.errors` the body-frame errors:
    /// docs/model.md §10, §11). Called once per control period, in order;
    /// [`Tracking::new`] makes the last argument from a reference point.
    fn step(&mut self, t: f64, measured: &State, full: &[f64], tracking: &Tracking) -> Command;
    /// Advance the observers from sample k to k+1 with the applied input τ\[k\].
    fn observe(&mut self, applied: &Command);
    /// Names of the channels [`Self::channels`] writes, asked once when a
    /// run starts. The default is none.
    fn channel_names(&self) -> Vec<String> {
        Vec::new()
    }
    /// Write the values of the last [`Self::step`]'s channels, one per name
    /// of [`Self::channel_names`].
    fn channels(&self, _out: &mut [f64]) {}
    /// Whether the last [`Self::step`] asks the run to stop. The default never does.
    fn stop_request(&self) -> Option<StopRequest> {
        None
    }
    /// The vehicle's own inputs the last [`Self::step`] commands, for a
    /// controller that commands at the actuator level (REMUS 100:
    /// (δ_r, δ_s) \[rad\] and n \[rpm\], through the vehicle's lags and
    /// limits, the control allocation bypassed: the plant's
    /// [`crate::PlantModel::hold_inputs`]); its τ from `step` is then only
    /// recorded. The default, `None`, commands τ.
    fn plant_inputs(&self) -> Option<[f64; 3]> {
        None
    }
}

/// A backstepping controller's intermediates of its last step, in their
/// typed form (the paper's figures read them).
pub trait BacksteppingTelemetry {
    /// Intermediates of the last [`Controller::step`] (unchanged by
    /// [`Controller::observe`]: [`crate::ClosedLoop::step`] reads them after it).
    fn telemetry(&self) -> &Telemetry;
}

/// Backstepping gains (docs/model.md §13, §15). `Default` is the paper scenario's set.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct BacksteppingGains {
    /// x-channel (surge virtual control) gain \[1/s\].
    pub k1: f64,
    /// y-channel (desired yaw error) gain \[1/s\].
    pub k2: f64,
    /// z-channel (desired pitch) gain \[1/s\].
    pub k3: f64,
    /// Pitch virtual-error gain \[1/s\].
    pub k4: f64,
    /// Yaw virtual-error gain \[1/s\].
    pub k5: f64,
    /// Surge velocity-error gain \[1/s\].
    pub k6: f64,
    /// Pitch-rate error gain \[1/s\].
    pub k7: f64,
    /// Yaw-rate error gain \[1/s\].
    pub k8: f64,
    /// β in k̄ = sqrt((k̇b/kb)² + β) \[1/s²\].
    pub beta: f64,
    /// Clip on the two asin arguments, in (0, 1)
    pub sigma_max: f64,
}

impl Default for BacksteppingGains {
    fn default() -> Self {
        Self {
            k1: 0.3,
            k2: 0.3,
            k3: 0.3,
            k4: 1.0,
            k5: 1.0,
            k6: 2.0,
            k7: 3.0,
            k8: 3.0,
            beta: 0.01,
            sigma_max: 0.9,
        }
    }
}

/// Tracking-differentiator parameters (docs/model.md §9): acceleration factors R1
/// (u_d), R2 (q_d), R3 (r_d) and the filter factor h0.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct TdParams {
    /// TD acceleration factor: R1 for u_d \[m/s³\] (surge).
    pub r1: f64,
    /// TD acceleration factor: R2 for q_d \[rad/s³\] (pitch rate).
    pub r2: f64,
    /// TD acceleration factor: R3 for r_d \[rad/s³\] (yaw rate).
    pub r3: f64,
    /// TD filter factor h0 \[s\], ≥ h; left out (`None`): h0 = h, the controller step
    /// (`simulation.step`).
    pub h0: Option<f64>,
}

impl Default for TdParams {
    fn default() -> Self {
        Self {
            r1: 100.0,
            r2: 100.0,
            r3: 100.0,
            h0: None,
        }
    }
}

/// RLESO bandwidths per channel (docs/model.md §8). `Default`: 10 rad/s each.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ObserverBandwidths {
    /// RLESO bandwidth of the surge channel, ω_u \[rad/s\] (ω·h < 2).
    pub u: f64,
    /// RLESO bandwidth of the sway channel, ω_v \[rad/s\].
    pub v: f64,
    /// RLESO bandwidth of the heave channel, ω_w \[rad/s\].
    pub w: f64,
    /// RLESO bandwidth of the pitch-rate channel, ω_q \[rad/s\].
    pub q: f64,
    /// RLESO bandwidth of the yaw-rate channel, ω_r \[rad/s\].
    pub r: f64,
}

impl Default for ObserverBandwidths {
    fn default() -> Self {
        Self {
            u: 10.0,
            v: 10.0,
            w: 10.0,
            q: 10.0,
            r: 10.0,
        }
    }
}

impl ObserverBandwidths {
    /// Bandwidths in channel order.
    pub fn to_array(&self) -> [f64; 5] {
        [self.u, self.v, self.w, self.q, self.r]
    }
}

/// Everything a backstepping controller is configured with, apart from the
/// nominal model.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BacksteppingConfig {
    /// Controller (and TD, RLESO) step h \[s\].
    pub h: f64,
    /// Backstepping gains.
    pub gains: BacksteppingGains,
    /// Tracking differentiators.
    pub td: TdParams,
    /// RLESO bandwidths.
    pub observer: ObserverBandwidths,
    /// Time-varying bound (used by the ADRC; reported by both).
    pub barrier: BarrierBound,
    /// Options of the kinematic steps (`docs/model.md` §13.1–13.4).
    pub guidance: GuidanceOptions,
}

impl BacksteppingConfig {
    /// The paper scenario's configuration at step `h`.
    pub fn paper(h: f64) -> Self {
        Self {
            h,
            ..Self::default()
        }
    }

    /// Effective TD filter factor h0 (defaults to h).
    pub fn td_h0(&self) -> f64 {
        self.td.h0.unwrap_or(self.h)
    }

    /// Check the rules that make the laws well defined and the discrete
    /// parts stable; the first broken rule of [`Self::problems`].
    pub fn validate(&self) -> Result<(), InvalidParameter> {
        self.problems().into_iter().next().map_or(Ok(()), Err)
    }

    /// Every broken rule: finite, positive gains, step, TD factors and
    /// bandwidths; h0 ≥ h (docs/model.md §16); ω h < 2 (forward-Euler RLESO); σmax in
    /// (0, 1); 0 < kb∞ < kb0; λ ≥ 0; β > 0.
    pub fn problems(&self) -> Vec<InvalidParameter> {
        let g = &self.gains;
        let w = &self.observer;
        let mut out = Vec::new();
        let mut check = |key, value, ok, rule| check_rule(&mut out, key, value, ok, rule);
        let positive = [
            ("h", self.h),
            ("gains.k1", g.k1),
            ("gains.k2", g.k2),
            ("gains.k3", g.k3),
            ("gains.k4", g.k4),
            ("gains.k5", g.k5),
            ("gains.k6", g.k6),
            ("gains.k7", g.k7),
            ("gains.k8", g.k8),
            ("gains.beta", g.beta),
            ("td.r1", self.td.r1),
            ("td.r2", self.td.r2),
            ("td.r3", self.td.r3),
            ("td.h0", self.td_h0()),
            ("barrier.kb_inf", self.barrier.kb_inf),
        ];
        for (key, value) in positive {
            check(key, value, value > 0.0, Rule::Positive);
        }
        let observer = [
            ("observer.u", w.u),
            ("observer.v", w.v),
            ("observer.w", w.w),
            ("observer.q", w.q),
            ("observer.r", w.r),
        ];
        for (key, omega) in observer {
            check(key, omega, omega > 0.0, Rule::Positive);
            check(
                key,
                omega,
                omega <= 0.0 || !self.h.is_finite() || omega * self.h < 2.0,
                Rule::ObserverStable { h: self.h },
            );
        }
        check(
            "barrier.lambda",
            self.barrier.lambda,
            self.barrier.lambda >= 0.0,
            Rule::NotGrowing,
        );
        check(
            "barrier.kb0",
            self.barrier.kb0,
            self.barrier.kb0 > self.barrier.kb_inf,
            Rule::LargerThan {
                other: "barrier.kb_inf",
                bound: self.barrier.kb_inf,
            },
        );
        check(
            "gains.sigma_max",
            g.sigma_max,
            g.sigma_max > 0.0 && g.sigma_max < 1.0,
            Rule::OpenUnitInterval,
        );
        let h0 = self.td_h0();
        check(
            "td.h0",
            h0,
            !(h0 > 0.0 && self.h > 0.0) || h0 >= self.h,
            Rule::AtLeastStep { h: self.h },
        );
        out.extend(self.guidance.problems(g.sigma_max));
        // A non-finite value is reported once, under its first rule.
        out.dedup_by(|a, b| a.key == b.key && a.rule == b.rule);
        out
    }
}

/// Record a broken rule: `value` not finite, or `ok` false with `rule`.
pub(crate) fn check_rule(
    out: &mut Vec<InvalidParameter>,
    key: &'static str,
    value: f64,
    ok: bool,
    rule: Rule,
) {
    if !value.is_finite() {
        out.push(InvalidParameter {
            key,
            value,
            rule: Rule::Finite,
        });
    } else if !ok {
        out.push(InvalidParameter { key, value, rule });
    }
}

/// Intermediates of one controller step, for recording and plotting.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Telemetry {
    /// τ\[k\] as computed.
    pub command: Command,
    /// Desired attitude and speed (docs/model.md §10).
    pub desired: DesiredMotion,
    /// Body-frame errors (docs/model.md §11).
    pub errors: BodyErrors,
    /// Barrier terms (docs/model.md §12); for the SMC the quadratic-Lyapunov values.
    pub barrier: BarrierTerms,
    /// RLESO estimates D̂\[k\] (computed by both controllers, used by the ADRC only).
    pub d_hat: [f64; 5],
    /// Virtual controls and desired attitude of steps 1–5.
    pub virtuals: VirtualControls,
    /// TD outputs v1 for (u_d, q_d, r_d).
    pub filtered: [f64; 3],
    /// TD outputs v2 (derivatives) for (u_d, q_d, r_d).
    pub filtered_rates: [f64; 3],
    /// The ADRC's kinematic steps used the quadratic fallback terms
    /// (`docs/model.md` §13.5); always false for the SMC.
    pub barrier_fallback: bool,
}

impl Telemetry {
    /// The channels a backstepping controller reports, in the order of
    /// [`Self::write_channels`]; the names are the columns of the recorded
    /// CSV (docs/model.md §15).
    pub const CHANNELS: [&'static str; 20] = crate::columns::names(crate::columns::TELEMETRY);

    /// [`Self::CHANNELS`] as owned names.
    pub fn channel_names() -> Vec<String> {
        Self::CHANNELS.iter().map(|c| c.to_string()).collect()
    }

    /// The channels of the guidance options (docs/model.md §13.3, §13.5),
    /// after [`Self::CHANNELS`], in the order of [`Self::write_guidance_channels`].
    pub const GUIDANCE_CHANNELS: [&'static str; 3] =
        crate::columns::names(crate::columns::GUIDANCE);

    /// The values of [`Self::GUIDANCE_CHANNELS`] (the fallback flag as 0 or 1).
    pub fn write_guidance_channels(&self, out: &mut [f64]) {
        let v = &self.virtuals;
        out[..3].copy_from_slice(&[
            v.loop_gain_psi,
            v.loop_gain_theta,
            f64::from(u8::from(self.barrier_fallback)),
        ]);
    }

    /// The values of [`Self::CHANNELS`]; `out` holds at least 20 values.
    pub fn write_channels(&self, out: &mut [f64]) {
        let v = &self.virtuals;
        let d = self.d_hat;
        let values = [
            self.desired.theta_d,
            self.desired.psi_d,
            d[0],
            d[1],
            d[2],
            d[3],
            d[4],
            v.ud,
            v.qd,
            v.rd,
            self.filtered[0],
            self.filtered[1],
            self.filtered[2],
            self.filtered_rates[0],
            self.filtered_rates[1],
            self.filtered_rates[2],
            v.theta_star,
            v.psie_star,
            v.dtheta_star,
            v.dpsie_star,
        ];
        out[..values.len()].copy_from_slice(&values);
    }

    /// The telemetry whose channels are `channels` (the values of
    /// [`Self::CHANNELS`]), with the command, the desired motion (whose θd,
    /// ψd are the first two channels), the body errors and the barrier terms
    /// given, and the attitude errors θ̃ = θ − θ*, ψ̃ = wrap(ψe − ψe*)
    /// (docs/model.md §13) of `state`.
    pub fn from_channels(
        channels: &[f64; 20],
        state: &State,
        command: Command,
        desired: DesiredMotion,
        errors: BodyErrors,
        barrier: BarrierTerms,
    ) -> Self {
        let c = channels;
        Self {
            command,
            desired,
            errors,
            barrier,
            d_hat: [c[2], c[3], c[4], c[5], c[6]],
            virtuals: VirtualControls {
                ud: c[7],
                qd: c[8],
                rd: c[9],
                theta_star: c[16],
                psie_star: c[17],
                dtheta_star: c[18],
                dpsie_star: c[19],
                theta_tilde: state.theta - c[16],
                psi_tilde: crate::math::wrap(errors.psi_e - c[17]),
                loop_gain_psi: f64::NAN,
                loop_gain_theta: f64::NAN,
            },
            filtered: [c[10], c[11], c[12]],
            filtered_rates: [c[13], c[14], c[15]],
            barrier_fallback: false,
        }
    }
}

/// The controller state shared by both designs: nominal model,
/// configuration, TDs and observers, and the telemetry of the last step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SharedState {
    pub nominal: crate::model::VehicleParams,
    pub config: BacksteppingConfig,
    pub tds: [crate::td::TrackingDifferentiator; 3],
    pub observers: Option<crate::observer::RlesoBank>,
    pub last_nu: [f64; 5],
    pub last_drift: [f64; 5],
    /// TDs on ψe*, θ* (`guidance.derivative = "td"`, `docs/model.md` §13.3).
    pub angle_tds: [crate::td::TrackingDifferentiator; 2],
    /// The barrier fallback was engaged at the last step (§13.5).
    pub fallback: bool,
    /// [`Self::reports_guidance`], decided once from the configuration.
    guidance_channels: bool,
    pub telemetry: Telemetry,
}

/// Which Lyapunov design the kinematic steps follow.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Design {
    /// Time-varying BLF, D̂_v and D̂_w in the sway/heave accelerations (docs/model.md §13).
    Adrc,
    /// Quadratic Lyapunov function, nominal sway/heave accelerations (docs/model.md §14).
    Smc,
}

impl SharedState {
    pub fn new(
        nominal: crate::model::VehicleParams,
        config: BacksteppingConfig,
    ) -> Result<Self, InvalidParameter> {
        config.validate()?;
        let h0 = config.td_h0();
        let td = |r| crate::td::TrackingDifferentiator::new(r, config.h, h0);
        Ok(Self {
            nominal,
            config,
            tds: [td(config.td.r1), td(config.td.r2), td(config.td.r3)],
            observers: None,
            last_nu: [0.0; 5],
            last_drift: [0.0; 5],
            angle_tds: [td(config.guidance.angle_td_r); 2],
            fallback: false,
            guidance_channels: config.guidance != GuidanceOptions::default()
                || config.barrier.on_loss != crate::barrier::BarrierFallback::Stop,
            telemetry: Telemetry::default(),
        })
    }

    /// Steps 1–5 and the TD updates for sample k (docs/model.md §15 order): RLESO
    /// output, E, F, G quantities, virtual controls, TDs. Leaves the
    /// telemetry filled except for the command.
    /// `tracking` is that of `s` (docs/model.md §10–11).
    pub fn kinematic_step(&mut self, t: f64, s: &State, tracking: &Tracking, design: Design) {
        let nu = s.nu();
        let bandwidths = self.config.observer.to_array();
        let d_hat = self
            .observers
            .get_or_insert_with(|| crate::observer::RlesoBank::new(bandwidths, &nu))
            .estimate(&nu);
        let Tracking {
            desired, errors, ..
        } = tracking;
        // The body errors already hold sin θ: the drift reuses it.
        let drift = self.nominal.drift(&nu, errors.attitude.sin_theta);
        let (barrier, dv_hat, dw_hat) = match design {
            Design::Adrc => {
                let blf = BarrierTerms::blf(
                    &self.config.barrier,
                    t,
                    errors.norm_sq(),
                    self.config.gains.beta,
                );
                // §13.5: quadratic terms near the bound, with hysteresis.
                self.fallback = self
                    .config
                    .barrier
                    .on_loss
                    .engaged(self.fallback, blf.ratio);
                (
                    if self.fallback {
                        BarrierTerms::quadratic(&self.config.barrier, t, errors.norm_sq())
                    } else {
                        blf
                    },
                    drift[1] + d_hat[1],
                    drift[2] + d_hat[2],
                )
            }
            Design::Smc => (
                BarrierTerms::quadratic(&self.config.barrier, t, errors.norm_sq()),
                drift[1],
                drift[2],
            ),
        };
        // §13.3: the Coriolis couplings of v̇̂, ŵ̇ to r, q.
        let coupling = self.nominal.m11 * nu[0];
        let virtuals = guided_virtual_controls(
            &self.config.gains,
            &self.config.guidance,
            &KinematicInputs {
                state: s,
                desired,
                errors,
                barrier: &barrier,
                dv_hat,
                dw_hat,
                dv_hat_dr: -coupling / self.nominal.m22,
                dw_hat_dq: coupling / self.nominal.m33,
            },
            Some(&mut self.angle_tds),
        );
        let targets = [virtuals.ud, virtuals.qd, virtuals.rd];
        let mut filtered = [0.0; 3];
        let mut filtered_rates = [0.0; 3];
        for i in 0..3 {
            (filtered[i], filtered_rates[i]) = self.tds[i].update(targets[i]);
        }
        self.last_nu = nu;
        self.last_drift = drift;
        self.telemetry = Telemetry {
            command: Command::default(),
            desired: *desired,
            errors: *errors,
            barrier,
            d_hat,
            virtuals,
            filtered,
            filtered_rates,
            barrier_fallback: self.fallback,
        };
    }

    /// Step 6 (docs/model.md §13, §14): τ = m^n (v̇_dc − f^n − compensation − k ṽ − coupling)
    /// for surge, pitch and yaw, where `compensation` is D̂ (ADRC) or the
    /// sliding-mode term (SMC), and the coupling terms W xe, θ̃, ψ̃/cθ cancel
    /// the cross products of the Lyapunov derivative.
    pub fn dynamic_law(&mut self, s: &State, compensation: [f64; 3]) -> Command {
        let tm = &self.telemetry;
        let g = &self.config.gains;
        let p = &self.nominal;
        let f = &self.last_drift;
        let vel_err = self.velocity_errors(s);
        let command = Command {
            tau_u: p.m11
                * (tm.filtered_rates[0]
                    - f[0]
                    - compensation[0]
                    - g.k6 * vel_err[0]
                    - tm.barrier.weight * tm.errors.e[0]),
            tau_q: p.m55
                * (tm.filtered_rates[1]
                    - f[3]
                    - compensation[1]
                    - g.k7 * vel_err[1]
                    - tm.virtuals.theta_tilde),
            tau_r: p.m66
                * (tm.filtered_rates[2]
                    - f[4]
                    - compensation[2]
                    - g.k8 * vel_err[2]
                    - tm.virtuals.psi_tilde / tm.errors.attitude.cos_theta),
        };
        self.telemetry.command = command;
        command
    }

    /// Whether the guidance channels are reported: only with options other
    /// than the paper's, so a default run records exactly the paper's columns.
    pub fn reports_guidance(&self) -> bool {
        self.guidance_channels
    }

    /// [`Controller::channel_names`] of both designs.
    pub fn channel_names(&self) -> Vec<String> {
        let mut names = Telemetry::channel_names();
        if self.reports_guidance() {
            names.extend(Telemetry::GUIDANCE_CHANNELS.iter().map(|c| c.to_string()));
        }
        names
    }

    /// [`Controller::channels`] of both designs.
    pub fn channels(&self, out: &mut [f64]) {
        self.telemetry.write_channels(out);
        if self.reports_guidance() {
            let n = Telemetry::CHANNELS.len();
            self.telemetry.write_guidance_channels(&mut out[n..]);
        }
    }

    /// Velocity errors (ũ, q̃, r̃) of the last step: the sliding variables of the SMC.
    pub fn velocity_errors(&self, s: &State) -> [f64; 3] {
        let tm = &self.telemetry;
        [
            s.u - tm.filtered[0],
            s.q - tm.filtered[1],
            s.r - tm.filtered[2],
        ]
    }

    /// Advance the RLESO bank with the applied input (docs/model.md §8, §15).
    pub fn observe(&mut self, applied: &Command) {
        if let Some(bank) = self.observers.as_mut() {
            let b = self.nominal.input_gain();
            let tau = applied.per_channel();
            let input = core::array::from_fn(|i| b[i] * tau[i]);
            bank.update(self.config.h, &self.last_nu, &self.last_drift, &input);
        }
    }
}
