//! The sampled-data simulation loop (spec K): it owns time, detects
//! divergence and feeds the recorders.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use auvtrack_core::control::{BacksteppingAdrc, BacksteppingSmc, Telemetry};
use auvtrack_core::integrate::Sample;
use auvtrack_core::{BarrierFallback, ClosedLoop, Command, Controller, ReferencePoint, State};
use serde::Serialize;

use crate::actuator::ActuatorChain;
use crate::record::Recorder;
use crate::scenario::{Scenario, TrajectorySpec, controller_key};
use crate::sensor::SensorModel;

/// Which controller a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// Backstepping ADRC with the time-varying BLF (spec H).
    Adrc,
    /// Backstepping sliding-mode comparator (spec J).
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

/// Either controller behind one type, so the loop is monomorphic.
#[derive(Clone, Copy, Debug)]
pub enum AnyController {
    /// ADRC.
    Adrc(BacksteppingAdrc),
    /// SMC.
    Smc(BacksteppingSmc),
}

impl Controller for AnyController {
    fn name(&self) -> &'static str {
        match self {
            Self::Adrc(c) => c.name(),
            Self::Smc(c) => c.name(),
        }
    }
    fn step(&mut self, t: f64, measured: &State, reference: &ReferencePoint) -> Command {
        match self {
            Self::Adrc(c) => c.step(t, measured, reference),
            Self::Smc(c) => c.step(t, measured, reference),
        }
    }
    fn observe(&mut self, applied: &Command) {
        match self {
            Self::Adrc(c) => c.observe(applied),
            Self::Smc(c) => c.observe(applied),
        }
    }
    fn telemetry(&self) -> &Telemetry {
        match self {
            Self::Adrc(c) => c.telemetry(),
            Self::Smc(c) => c.telemetry(),
        }
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// Reached the duration.
    Finished,
    /// A state or control became NaN or infinite.
    NonFinite,
    /// |θ| reached the pitch limit (the kinematics are singular at 90°).
    PitchLimit,
    /// The ADRC's position error reached the barrier kb(t).
    BarrierLost,
    /// Stopped by the user (Ctrl-C / SIGTERM).
    Interrupted,
}

impl EndReason {
    /// True unless the run reached its duration.
    pub fn is_early(self) -> bool {
        self != Self::Finished
    }
}

/// The result of one run.
#[derive(Clone, Debug, Serialize)]
pub struct RunOutcome {
    /// Which controller.
    pub controller: ControllerKind,
    /// How it ended.
    pub end: EndReason,
    /// What happened, in words (empty when finished).
    pub detail: String,
    /// Time of the last sample recorded \[s\].
    pub end_time: f64,
    /// Samples recorded (k = 0 … samples − 1).
    pub samples: u64,
    /// The state at the end (for a non-finite end: the offending state).
    pub last_state: State,
    /// Wall time of the loop \[s\].
    pub wall_seconds: f64,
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
        reason: &'static str,
    },
    /// Writing an output failed.
    #[error("writing the outputs failed: {0}")]
    Io(#[from] std::io::Error),
}

/// Build the closed loop of `kind` for the scenario. Both controllers get
/// the identical plant, disturbance, reference and initial state.
pub fn closed_loop(
    scenario: &Scenario,
    kind: ControllerKind,
) -> Result<ClosedLoop<AnyController, TrajectorySpec>, RunError> {
    let config = scenario.controller_config();
    let nominal = scenario.model.nominal;
    let invalid = |p: auvtrack_core::InvalidParameter| RunError::InvalidController {
        key: controller_key(&p),
        value: p.value,
        reason: p.reason,
    };
    let controller = match kind {
        ControllerKind::Adrc => {
            AnyController::Adrc(BacksteppingAdrc::new(nominal, config).map_err(invalid)?)
        }
        ControllerKind::Smc => AnyController::Smc(
            BacksteppingSmc::new(nominal, config, scenario.controller.smc).map_err(invalid)?,
        ),
    };
    Ok(ClosedLoop::new(
        scenario.plant(),
        nominal,
        controller,
        scenario.trajectory.clone(),
        scenario.simulation.step,
        scenario.initial,
    )
    .with_substeps(scenario.simulation.substeps))
}

/// Why sample `s` ends the run, if it does.
/// `stop_on_loss`: a barrier loss ends an ADRC run (`on_loss = "stop"`).
fn stop_reason(
    s: &Sample,
    kind: ControllerKind,
    pitch_limit: f64,
    stop_on_loss: bool,
) -> Option<(EndReason, String)> {
    let finite = s.state.is_finite()
        && s.applied.is_finite()
        && s.telemetry.d_hat.iter().all(|x| x.is_finite());
    if !finite {
        return Some((
            EndReason::NonFinite,
            format!(
                "non-finite state or control at t = {:.2} s: state {:?}, control {:?}",
                s.t, s.state, s.applied
            ),
        ));
    }
    if s.state.theta.abs() >= pitch_limit {
        return Some((
            EndReason::PitchLimit,
            format!(
                "|θ| = {:.1}° reached the pitch limit {:.1}° at t = {:.2} s: state {:?}",
                s.state.theta.abs().to_degrees(),
                pitch_limit.to_degrees(),
                s.t,
                s.state
            ),
        ));
    }
    if stop_on_loss && kind == ControllerKind::Adrc && s.telemetry.barrier.lost {
        return Some((
            EndReason::BarrierLost,
            format!(
                "the position error |e| = {:.4} m reached the barrier kb = {:.4} m at t = {:.2} s: state {:?}",
                s.telemetry.errors.norm_sq().sqrt(),
                s.telemetry.barrier.kb,
                s.t,
                s.state
            ),
        ));
    }
    None
}

/// Run one controller through the scenario, feeding every sample to the
/// recorders. `interrupt`, when set by another thread, stops the run after
/// the current sample (recorded as the last one).
pub fn run(
    scenario: &Scenario,
    kind: ControllerKind,
    recorders: &mut [&mut dyn Recorder],
    interrupt: &AtomicBool,
) -> Result<RunOutcome, RunError> {
    let mut lp = closed_loop(scenario, kind)?;
    let last = scenario.simulation.last_sample();
    let pitch_limit = scenario.simulation.pitch_limit_deg.to_radians();
    let stop_on_loss = scenario.controller.barrier.on_loss == BarrierFallback::Stop;
    let start = Instant::now();
    let mut end = (EndReason::Finished, String::new());
    // Two slots, written alternately: the last recorded sample stays in
    // place for `finish` without copying each sample (≈ 0.7 kB) per step.
    let mut slots = [Sample::default(); 2];
    let mut current = 0;
    let mut recorded: Option<usize> = None;
    let mut last_state;
    // Sensors and actuators live here, outside the controller (issue 4).
    let mut sensors = (!scenario.sensors.is_ideal()).then(|| SensorModel::new(&scenario.sensors));
    let mut actuators = ActuatorChain::new(&scenario.actuators, scenario.simulation.step);
    let observer_input = scenario.actuators.observer_input;
    loop {
        let truth = *lp.state();
        let measured = sensors.as_mut().map_or(truth, |m| m.measure(&truth));
        let (reference, command) = lp.control(&measured);
        let out = actuators.step(lp.time(), &command);
        let observed = out.observed(&command, observer_input);
        slots[current] = lp.sample_assuming(reference, out.applied, observed);
        let sample = &slots[current];
        last_state = sample.state;
        let stop = stop_reason(sample, kind, pitch_limit, stop_on_loss);
        if let Some(reason) = stop.clone().filter(|(r, _)| *r == EndReason::NonFinite) {
            // A non-finite row is not written: the series ends with the previous sample.
            end = reason;
            break;
        }
        for r in recorders.iter_mut() {
            r.record(sample)?;
        }
        recorded = Some(current);
        if let Some(reason) = stop {
            end = reason;
            break;
        }
        if interrupt.load(Ordering::Relaxed) {
            end = (
                EndReason::Interrupted,
                format!("interrupted at t = {:.2} s", sample.t),
            );
            break;
        }
        if sample.k == last {
            break;
        }
        lp.advance_observing(out.applied, observed);
        current = 1 - current;
    }
    let final_sample = recorded.map(|i| &slots[i]);
    for r in recorders.iter_mut() {
        r.finish(final_sample)?;
    }
    Ok(RunOutcome {
        controller: kind,
        end: end.0,
        detail: end.1,
        end_time: final_sample.map_or(0.0, |s| s.t),
        samples: final_sample.map_or(0, |s| s.k + 1),
        last_state,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}
