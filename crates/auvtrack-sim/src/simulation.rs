//! The public simulation loop (docs/model.md §15, §17): any plant
//! ([`PlantModel`]), any controller ([`Controller`]) and any reference
//! ([`Trajectory`]), with sensors, actuators and sub-stepping around the
//! core's closed-loop period, stop rules, and recorders as observers.
//!
//! Per sample k: the sensors measure the true state's ten-state projection,
//! the controller computes its command (and reports its channels and
//! whether it asks to stop), the actuators turn the command into the
//! applied input, the plant integrates one period with it held, and the
//! loop hands every recorder a [`Frame`]: the true state, reference,
//! commanded and applied inputs, lumped disturbance, the loop's own
//! tracking errors and barrier terms (from the true state and the given
//! kb(t), for every controller) and the controller's channels.
//!
//! A run stops at its last sample, when a state, input or channel is no
//! longer finite (that sample is not recorded), when |θ| reaches the pitch
//! limit, when the controller asks to, or when `interrupt` is set; what was
//! computed until then is kept and [`Outcome`] says when and why.
//!
//! A run is either run to its end ([`Simulation::run`]) or stepped one
//! control period at a time by the caller ([`Simulation::step`]): with the
//! controller's command, with the caller's (an external controller: a
//! script, an RL agent, a co-simulation master) or with an offset added to
//! the controller's (residual control), reading the true state, the
//! measurement, the reference, the errors and kb(t) between two periods
//! (docs/model.md §11, §12, §17). A plant with its own input stage (REMUS
//! 100's allocation) also takes the caller's actuator-level inputs for a
//! period, in place of or added to the allocated ones ([`PlantInputs`]).
//! `run` is that loop with the controller's command, so both give the same
//! samples bit for bit.

use std::fmt;
use std::io;
use std::str::FromStr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use auvtrack_core::{
    Attitude, BarrierBound, BarrierTerms, BodyErrors, ClosedLoop, Command, Controller,
    DesiredMotion, PlantInputs, PlantModel, ReferencePoint, State, Tracking, Trajectory,
    VehicleParams,
};
use serde::{Deserialize, Serialize};

use crate::actuator::{ActuatorChain, Actuators, ObserverInput};
use crate::sensor::{SensorModel, Sensors};

/// The names of a run's recorded values, known when it starts: the
/// vehicle's full state vector and the controller's channels.
#[derive(Clone, Copy, Debug)]
pub struct Layout<'a> {
    /// [`PlantModel::state_names`], the order of [`Frame::full`].
    pub state: &'a [String],
    /// [`Controller::channel_names`], the order of [`Frame::channels`].
    pub channels: &'a [String],
    /// [`PlantModel::input_names`], the order of [`Frame::inputs`] (empty
    /// for a plant that takes the 5-DOF input as it is).
    pub inputs: &'a [String],
}

/// Everything known about sample k of a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    /// Sample index k.
    pub k: u64,
    /// t = k h \[s\].
    pub t: f64,
    /// True state (ten-state projection) at t.
    pub state: State,
    /// What the controller measured of it (the same as `state` with ideal
    /// sensors, docs/model.md §17).
    pub measured: State,
    /// The vehicle's full true state vector (names in [`Layout::state`]).
    pub full: Vec<f64>,
    /// Reference at t.
    pub reference: ReferencePoint,
    /// Desired attitude and speed of the reference (docs/model.md §10).
    pub desired: DesiredMotion,
    /// Body-frame errors of the true state (docs/model.md §11).
    pub errors: BodyErrors,
    /// Body-frame errors of the measured state, as the controller was given
    /// them (the same as `errors` with ideal sensors).
    pub measured_errors: BodyErrors,
    /// kb(t) and |e|/kb of the true error (docs/model.md §12; the
    /// quadratic-Lyapunov form, so the terms do not depend on the controller).
    pub barrier: BarrierTerms,
    /// The controller's command.
    pub commanded: Command,
    /// Input applied over \[t, t + h) (after the actuators). For a plant
    /// with its own input stage ([`PlantModel::actuate`]): the generalized
    /// forces its actuator states produce at the sample.
    pub applied: Command,
    /// Actual lumped disturbance D\[k\] (docs/model.md §7) relative to the
    /// input the controller's observers assume.
    pub lumped: [f64; 5],
    /// The controller's channels (names in [`Layout::channels`]).
    pub channels: Vec<f64>,
    /// The plant's own input vector held over \[t, t + h) (names in
    /// [`Layout::inputs`]; [`PlantModel::write_input`]).
    pub inputs: Vec<f64>,
}

impl Frame {
    /// The value of the controller channel `name` of `layout`, if it has one.
    pub fn channel(&self, layout: &Layout<'_>, name: &str) -> Option<f64> {
        let i = layout.channels.iter().position(|c| c == name)?;
        self.channels.get(i).copied()
    }
}

/// An observer of every sample of a run (it never steers it).
pub trait Recorder {
    /// Called once before the first sample with the run's names.
    fn start(&mut self, _layout: &Layout<'_>) -> io::Result<()> {
        Ok(())
    }

    /// Called for every sample k of the run, in order.
    fn record(&mut self, frame: &Frame) -> io::Result<()>;

    /// Called once when the run ends (finished or stopped early) with its
    /// last recorded sample, if any: flush, and complete decimated series.
    fn finish(&mut self, _last: Option<&Frame>) -> io::Result<()> {
        Ok(())
    }
}

/// How a run ended. Its name in every file, column, message and Python
/// value is [`Self::as_str`] (serde writes and reads that name too);
/// [`str::parse`] reads it back.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(into = "&'static str", try_from = "String")]
pub enum EndReason {
    /// Reached the duration.
    Finished,
    /// A state, input or controller channel became NaN or infinite.
    NonFinite,
    /// |θ| reached the pitch limit (the kinematics are singular at 90°).
    PitchLimit,
    /// The controller asked to stop: a constraint it relies on was lost
    /// (the ADRC's: the position error reached the barrier kb(t)).
    BarrierLost,
    /// Stopped by the user (Ctrl-C / SIGTERM), or a stepped run finished
    /// by its caller before its end ([`Simulation::finish`]).
    Interrupted,
}

impl EndReason {
    /// Every end reason, in declaration order.
    pub const ALL: [Self; 5] = [
        Self::Finished,
        Self::NonFinite,
        Self::PitchLimit,
        Self::BarrierLost,
        Self::Interrupted,
    ];

    /// True unless the run reached its duration.
    pub fn is_early(self) -> bool {
        self != Self::Finished
    }

    /// The end reason's name: `finished`, `non_finite`, `pitch_limit`,
    /// `barrier_lost` or `interrupted` (`metrics.json`'s `end`, the `end`
    /// column of `runs.csv`, the Python `end` values).
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Finished => "finished",
            Self::NonFinite => "non_finite",
            Self::PitchLimit => "pitch_limit",
            Self::BarrierLost => "barrier_lost",
            Self::Interrupted => "interrupted",
        }
    }
}

impl fmt::Display for EndReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl From<EndReason> for &'static str {
    fn from(end: EndReason) -> Self {
        end.as_str()
    }
}

/// A name that is no [`EndReason`]'s.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownEndReason(pub String);

impl fmt::Display for UnknownEndReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown end reason `{}` (one of ", self.0)?;
        for (i, end) in EndReason::ALL.into_iter().enumerate() {
            let sep = if i == 0 { "" } else { ", " };
            write!(f, "{sep}{end}")?;
        }
        f.write_str(")")
    }
}

impl std::error::Error for UnknownEndReason {}

impl FromStr for EndReason {
    type Err = UnknownEndReason;

    fn from_str(name: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|end| end.as_str() == name)
            .ok_or_else(|| UnknownEndReason(name.to_string()))
    }
}

impl TryFrom<String> for EndReason {
    type Error = UnknownEndReason;

    fn try_from(name: String) -> Result<Self, Self::Error> {
        name.parse()
    }
}

/// How a run of [`Simulation::run`] went.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Outcome {
    /// How it ended.
    pub end: EndReason,
    /// What happened, in words (empty when finished).
    pub detail: String,
    /// Time of the last sample recorded \[s\].
    pub end_time: f64,
    /// Samples recorded (k = 0 … samples − 1).
    pub samples: u64,
    /// The true state at the end (for a non-finite end: the offending state).
    pub last_state: State,
    /// Time of `last_state` \[s\]: `end_time`, or for a non-finite end the
    /// time of the offending sample (not recorded).
    pub stop_time: f64,
    /// Wall time of the loop \[s\].
    pub wall_seconds: f64,
}

/// What drives one control period of a stepped simulation
/// ([`Simulation::step`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepInput {
    /// The controller's own command.
    Controller,
    /// This command instead of the controller's (an external controller).
    /// The controller still runs: its channels are recorded, its observers
    /// see what was applied and it may still stop the run.
    Command(Command),
    /// This offset added to the controller's command (residual control).
    Offset(Command),
    /// The plant's own inputs for the period (actuator-level commands, or
    /// an offset to the allocated ones: [`PlantModel::hold_inputs`]); the
    /// controller's command is computed and recorded as with
    /// [`StepInput::Controller`], and it still may stop the run. Only for a
    /// plant that takes them (REMUS 100: δ_r, δ_s \[rad\], n \[rpm\]).
    Inputs(PlantInputs),
}

/// Why a period could not be stepped. The simulation is left as it was.
#[derive(Debug, thiserror::Error)]
pub enum StepError {
    /// The run has already ended.
    #[error("the simulation has ended: it steps no further")]
    Ended {
        /// How it ended.
        end: EndReason,
    },
    /// The simulation has no controller of its own
    /// ([`Simulation::caller_commands`]): every period needs a
    /// [`StepInput::Command`].
    #[error("the simulation has no controller: give the command of every period")]
    NoController,
    /// A command or offset given for the period is not finite.
    #[error("{what} ({}) is not finite", describe_command(value))]
    NonFinite {
        /// `"command"` or `"offset"`.
        what: &'static str,
        /// The value given.
        value: Command,
    },
    /// Plant inputs given to a plant that takes none ([`StepInput::Inputs`]).
    #[error("the vehicle takes no actuator-level inputs: command it with (τu, τq, τr)")]
    NoPlantInputs,
    /// Plant inputs given for the period are not finite.
    #[error("the plant inputs {value:?} are not finite")]
    NonFiniteInputs {
        /// The values given.
        value: [f64; 3],
    },
    /// A recorder failed.
    #[error("writing the outputs failed: {0}")]
    Io(#[from] io::Error),
}

/// Never set: the interrupt of a period stepped by [`Simulation::step`]
/// (the caller owns that loop and stops it itself).
static NEVER: AtomicBool = AtomicBool::new(false);

/// A closed-loop run: plant, controller, reference and initial state,
/// with the paper's defaults for everything else (ideal sensors and
/// actuators, one plant step per period, the paper's nominal model for
/// the logged D, kb(t) and pitch limit 85°), set up with the builder
/// methods, then either [run](Self::run) to its end or stepped one control
/// period at a time: [`start`](Self::start), [`step`](Self::step) until
/// [`is_done`](Self::is_done), [`finish`](Self::finish).
///
/// The stepped simulation is at a *present* sample k: its true state,
/// measurement, reference and errors at t = k h are known
/// ([`state`](Self::state), [`measured`](Self::measured), …), its command
/// is not yet. [`step`](Self::step) computes the command of sample k,
/// applies it over \[t, t + h), records sample k and moves to sample k + 1
/// (also when the run ends there, so after n steps the present sample is
/// n). The recorders are the caller's, given to every call: give the same
/// ones, in the same order, from `start` to `finish`.
pub struct Simulation<P: PlantModel, C, T> {
    closed_loop: ClosedLoop<P, C, T>,
    barrier: BarrierBound,
    last_sample: u64,
    pitch_limit: f64,
    sensors: Option<SensorModel>,
    actuators: ActuatorChain,
    observer_input: ObserverInput,
    /// Whether every period needs the caller's command.
    external: bool,
    /// Two frames, written alternately: `frames[current]` is the present
    /// sample's, the other one the last recorded, kept in place for
    /// `finish` without copying each sample.
    frames: [Frame; 2],
    current: usize,
    recorded: Option<usize>,
    /// The tracking of the present sample's measurement (its reference,
    /// desired motion and measured errors: in the frame once stepped).
    tracking: Tracking,
    started: Option<Instant>,
    /// How the run ended, with the true state and time of the sample that
    /// ended it.
    end: Option<Ending>,
    outcome: Option<Outcome>,
}

/// How a stepped run ended.
struct Ending {
    reason: EndReason,
    detail: String,
    state: State,
    time: f64,
}

impl<P: PlantModel, C: Controller, T: Trajectory> Simulation<P, C, T> {
    /// A run of `duration` seconds at control period `h` from `initial`.
    pub fn new(
        plant: P,
        controller: C,
        trajectory: T,
        initial: P::State,
        h: f64,
        duration: f64,
    ) -> Self {
        let nominal = VehicleParams::default();
        Self {
            closed_loop: ClosedLoop::new(plant, nominal, controller, trajectory, h, initial),
            barrier: BarrierBound::default(),
            last_sample: (duration / h).round() as u64,
            pitch_limit: 85f64.to_radians(),
            sensors: None,
            actuators: ActuatorChain::new(&Actuators::default(), h),
            observer_input: ObserverInput::default(),
            external: false,
            frames: [Frame::default(), Frame::default()],
            current: 0,
            recorded: None,
            tracking: Tracking::default(),
            started: None,
            end: None,
            outcome: None,
        }
    }

    /// The model the logged lumped disturbance D is relative to (normally
    /// the controller's nominal model).
    pub fn nominal(mut self, nominal: VehicleParams) -> Self {
        let lp = self.closed_loop;
        let (h, substeps) = (lp.h(), lp.substeps());
        let initial = *lp.state();
        self.closed_loop =
            ClosedLoop::new(lp.plant, nominal, lp.controller, lp.trajectory, h, initial)
                .with_substeps(substeps);
        self
    }

    /// The bound kb(t) of the recorded barrier terms.
    pub fn barrier(self, barrier: BarrierBound) -> Self {
        Self { barrier, ..self }
    }

    /// Plant integration steps per control period (0 is taken as 1).
    pub fn substeps(mut self, n: u32) -> Self {
        self.closed_loop = self.closed_loop.with_substeps(n);
        self
    }

    /// Stop when |θ| reaches `radians` (85° unless set).
    pub fn pitch_limit(self, radians: f64) -> Self {
        Self {
            pitch_limit: radians,
            ..self
        }
    }

    /// Measure through `sensors` (ideal sensors are skipped).
    pub fn sensors(self, sensors: &Sensors) -> Self {
        Self {
            sensors: (!sensors.is_ideal()).then(|| SensorModel::new(sensors)),
            ..self
        }
    }

    /// Apply the command through `actuators`.
    pub fn actuators(self, actuators: &Actuators) -> Self {
        let h = self.closed_loop.h();
        Self {
            actuators: ActuatorChain::new(actuators, h),
            observer_input: actuators.observer_input,
            ..self
        }
    }

    /// Never end at the duration: the run goes on past its last sample
    /// until a stop rule ends it or the caller finishes it (a co-simulation
    /// master stepping past the scenario's duration). [`Self::run`] of an
    /// open-ended simulation needs an `interrupt` to end.
    pub fn open_ended(self) -> Self {
        Self {
            last_sample: u64::MAX,
            ..self
        }
    }

    /// The controller's command is never applied: [`Self::step`] needs a
    /// [`StepInput::Command`] for every period (a simulation driven by an
    /// external controller; the controller only supplies its channels).
    pub fn caller_commands(self) -> Self {
        Self {
            external: true,
            ..self
        }
    }

    /// The controller (after a run: in its final state).
    pub fn controller(&self) -> &C {
        &self.closed_loop.controller
    }

    /// The plant.
    pub fn plant(&self) -> &P {
        &self.closed_loop.plant
    }

    /// The plant, to change its inputs between two periods (e.g.
    /// [`auvtrack_core::remus100::Remus100Plant::hold`]).
    pub fn plant_mut(&mut self) -> &mut P {
        &mut self.closed_loop.plant
    }

    /// Whether every period needs the caller's command ([`Self::caller_commands`]).
    pub fn needs_commands(&self) -> bool {
        self.external
    }

    /// Run to the end, feeding every sample to the `recorders`.
    /// `interrupt`, when set by another thread, stops the run after the
    /// current sample (recorded as the last one). Errors are the recorders'.
    ///
    /// The same as [`Self::start`], [`Self::step`] with the controller's
    /// command until the end, and [`Self::finish`] (also for a simulation
    /// that [`Self::caller_commands`]: `run` applies its controller's
    /// command all the same).
    pub fn run(
        &mut self,
        recorders: &mut [&mut dyn Recorder],
        interrupt: &AtomicBool,
    ) -> io::Result<Outcome> {
        self.start(recorders)?;
        while self.end.is_none() {
            self.period(StepInput::Controller, recorders, interrupt)?;
        }
        self.finish(recorders)
    }

    /// Start the run: hand the recorders the run's names ([`Layout`]) and
    /// measure sample 0, the present sample. Does nothing once started.
    pub fn start(&mut self, recorders: &mut [&mut dyn Recorder]) -> io::Result<()> {
        if self.started.is_some() {
            return Ok(());
        }
        let lp = &self.closed_loop;
        let state_names = lp.plant.state_names();
        let channel_names = lp.controller.channel_names();
        let input_names = lp.plant.input_names();
        let layout = Layout {
            state: &state_names,
            channels: &channel_names,
            inputs: &input_names,
        };
        for r in recorders.iter_mut() {
            r.start(&layout)?;
        }
        let blank = Frame {
            full: vec![0.0; state_names.len()],
            channels: vec![0.0; channel_names.len()],
            inputs: vec![0.0; input_names.len()],
            ..Frame::default()
        };
        self.frames = [blank.clone(), blank];
        self.started = Some(Instant::now());
        self.enter();
        Ok(())
    }

    /// Advance one control period with `input` (see [`StepInput`];
    /// starts the run first if [`Self::start`] was not called): the
    /// present sample k is recorded and sample k + 1 becomes the present
    /// one. Whether the run ended there: [`Self::end`].
    ///
    /// Refused, the simulation unchanged: after the end
    /// ([`StepError::Ended`]); the controller's command of a simulation
    /// without one ([`StepError::NoController`]); a command or offset
    /// that is not finite ([`StepError::NonFinite`]); plant inputs that
    /// are not finite ([`StepError::NonFiniteInputs`]), or for a plant
    /// that takes none ([`StepError::NoPlantInputs`]); an input offset
    /// without a controller ([`StepError::NoController`]).
    pub fn step(
        &mut self,
        input: StepInput,
        recorders: &mut [&mut dyn Recorder],
    ) -> Result<(), StepError> {
        if let Some(e) = &self.end {
            return Err(StepError::Ended { end: e.reason });
        }
        match input {
            StepInput::Command(value) if !value.is_finite() => {
                return Err(StepError::NonFinite {
                    what: "command",
                    value,
                });
            }
            StepInput::Offset(value) if !value.is_finite() => {
                return Err(StepError::NonFinite {
                    what: "offset",
                    value,
                });
            }
            StepInput::Inputs(inputs) if !inputs.values().iter().all(|x| x.is_finite()) => {
                return Err(StepError::NonFiniteInputs {
                    value: *inputs.values(),
                });
            }
            StepInput::Controller
            | StepInput::Offset(_)
            | StepInput::Inputs(PlantInputs::Offset(_))
                if self.external =>
            {
                return Err(StepError::NoController);
            }
            _ => {}
        }
        self.start(recorders)?;
        if let StepInput::Inputs(inputs) = input {
            if !self.closed_loop.plant.hold_inputs(inputs) {
                return Err(StepError::NoPlantInputs);
            }
        }
        self.period(input, recorders, &NEVER)?;
        Ok(())
    }

    /// End the run: a run still going ends here as
    /// [`EndReason::Interrupted`] (its last recorded sample the one before
    /// the present one); the recorders' `finish` is called with the last
    /// recorded sample. The outcome of the run; calling it again returns
    /// the same outcome without calling the recorders again.
    pub fn finish(&mut self, recorders: &mut [&mut dyn Recorder]) -> io::Result<Outcome> {
        if let Some(outcome) = &self.outcome {
            return Ok(outcome.clone());
        }
        self.start(recorders)?;
        let final_frame = self.recorded.map(|i| &self.frames[i]);
        let ending = match self.end.take() {
            Some(e) => e,
            None => {
                let present = &self.frames[self.current];
                let (state, time) =
                    final_frame.map_or((present.state, present.t), |f| (f.state, f.t));
                Ending {
                    reason: EndReason::Interrupted,
                    detail: format!("stopped by the caller at t = {:.2} s", present.t),
                    state,
                    time,
                }
            }
        };
        for r in recorders.iter_mut() {
            r.finish(final_frame)?;
        }
        let outcome = Outcome {
            end: ending.reason,
            detail: ending.detail.clone(),
            end_time: final_frame.map_or(0.0, |f| f.t),
            samples: final_frame.map_or(0, |f| f.k + 1),
            last_state: ending.state,
            stop_time: ending.time,
            wall_seconds: self.started.map_or(0.0, |s| s.elapsed().as_secs_f64()),
        };
        self.end = Some(ending);
        self.outcome = Some(outcome.clone());
        Ok(outcome)
    }

    /// Make the closed loop's current sample the present one: measure it,
    /// track the reference, write what is known of it into the present
    /// frame (the tracking goes into the frame when the sample is stepped).
    #[inline(always)]
    fn enter(&mut self) {
        let lp = &mut self.closed_loop;
        let frame = &mut self.frames[self.current];
        let truth = lp.truth();
        let measured = self.sensors.as_mut().map_or(truth, |m| m.measure(&truth));
        // The loop's errors are the true state's: those the controller
        // is given unless the sensors changed the state it measured. The
        // true attitude is the loop's, computed once per sample.
        let same = same_bits(&measured, &truth);
        let attitude = if same {
            *lp.attitude()
        } else {
            Attitude::of(measured.theta, measured.psi)
        };
        self.tracking = lp.tracking_with(&measured, &attitude);
        let tracking = &self.tracking;
        let errors = if same {
            tracking.errors
        } else {
            BodyErrors::with_attitude(
                &truth,
                lp.attitude(),
                &tracking.reference,
                &tracking.desired,
            )
        };
        let t = lp.time();
        frame.k = lp.k();
        frame.t = t;
        frame.state = truth;
        frame.measured = measured;
        frame.full.copy_from_slice(lp.full_state());
        frame.errors = errors;
        frame.barrier = BarrierTerms::quadratic(&self.barrier, t, errors.norm_sq());
    }

    /// One control period of a started run that has not ended (see
    /// [`Self::step`]); `interrupt` ends it after the present sample.
    #[inline(always)]
    fn period(
        &mut self,
        input: StepInput,
        recorders: &mut [&mut dyn Recorder],
        interrupt: &AtomicBool,
    ) -> io::Result<()> {
        let lp = &mut self.closed_loop;
        let current = self.current;
        let frame = &mut self.frames[current];
        let (k, t) = (frame.k, frame.t);
        let own = lp.command(&frame.measured, &self.tracking);
        // A controller commanding the plant's own inputs (the caller's,
        // when given, come first).
        if let (Some(inputs), false) = (
            lp.controller.plant_inputs(),
            matches!(input, StepInput::Inputs(_)),
        ) {
            lp.plant.hold_inputs(PlantInputs::Replace(inputs));
        }
        let commanded = match input {
            StepInput::Controller | StepInput::Inputs(_) => own,
            StepInput::Command(c) => c,
            StepInput::Offset(d) => Command {
                tau_u: own.tau_u + d.tau_u,
                tau_q: own.tau_q + d.tau_q,
                tau_r: own.tau_r + d.tau_r,
            },
        };
        lp.controller.channels(&mut frame.channels);
        let stop_request = lp.controller.stop_request();
        let out = self.actuators.step(t, &commanded);
        // A plant with its own input stage (allocation, actuator
        // models) says what was limited and applied, at the measured
        // state (docs/model.md §17).
        let state = *lp.state();
        let (applied, observed) = match lp.plant.actuate(k, &state, &frame.measured, &out.applied) {
            None => (out.applied, out.observed(&commanded, self.observer_input)),
            Some(a) => (
                a.applied,
                match self.observer_input {
                    ObserverInput::Commanded => commanded,
                    ObserverInput::Limited => a.limited,
                    ObserverInput::Lagged => a.lagged,
                    ObserverInput::Applied => a.applied,
                },
            ),
        };
        lp.plant.write_input(&mut frame.inputs);
        frame.lumped = lp.advance(&out.applied, &observed);
        frame.reference = self.tracking.reference;
        frame.desired = self.tracking.desired;
        frame.measured_errors = self.tracking.errors;
        frame.commanded = commanded;
        frame.applied = applied;
        // A non-finite command ends the run whatever the actuators make of
        // it (a limit would clip an infinite command to a finite one).
        let finite = frame.state.is_finite()
            && commanded.is_finite()
            && applied.is_finite()
            && frame.channels.iter().all(|x| x.is_finite());
        let end = if !finite {
            // A non-finite row is not written: the series ends with the previous sample.
            // The controller's channels that are not finite, by name.
            let names = lp.controller.channel_names();
            let channels: Vec<String> = frame
                .channels
                .iter()
                .zip(&names)
                .filter(|(x, _)| !x.is_finite())
                .map(|(x, name)| format!("the controller's channel `{name}` = {x}"))
                .collect();
            let what = if frame.state.is_finite() && commanded.is_finite() && applied.is_finite() {
                format!(
                    "non-finite controller channel at t = {t:.2} s: {}",
                    channels.join(", ")
                )
            } else {
                let mut what = format!("non-finite state or control at t = {t:.2} s");
                if !channels.is_empty() {
                    what = format!("{what} (and {})", channels.join(", "));
                }
                what
            };
            Some((
                EndReason::NonFinite,
                format!(
                    "{what}: {}; commanded {}; applied {}",
                    describe_state(&frame.state),
                    describe_command(&commanded),
                    describe_command(&applied)
                ),
            ))
        } else {
            let frame = &self.frames[current];
            for r in recorders.iter_mut() {
                r.record(frame)?;
            }
            self.recorded = Some(current);
            self.current = 1 - current;
            let truth = &frame.state;
            if truth.theta.abs() >= self.pitch_limit {
                Some((
                    EndReason::PitchLimit,
                    format!(
                        "|θ| = {:.1}° reached the pitch limit {:.1}° at t = {t:.2} s: {}",
                        truth.theta.abs().to_degrees(),
                        self.pitch_limit.to_degrees(),
                        describe_state(truth)
                    ),
                ))
            } else if let Some(request) = stop_request {
                let true_norm = frame.errors.norm_sq().sqrt();
                Some((
                    EndReason::BarrierLost,
                    format!(
                        "the controller stopped the run at t = {t:.2} s: {} (true |e| = {true_norm:.4} m, kb = {:.4} m){}: {}",
                        request.constraint,
                        frame.barrier.kb,
                        measurement_only(frame),
                        describe_state(truth)
                    ),
                ))
            } else if interrupt.load(Ordering::Relaxed) {
                Some((
                    EndReason::Interrupted,
                    format!("interrupted at t = {t:.2} s"),
                ))
            } else if k == self.last_sample {
                Some((EndReason::Finished, String::new()))
            } else {
                None
            }
        };
        if let Some((reason, detail)) = end {
            self.end = Some(Ending {
                reason,
                detail,
                state: self.frames[current].state,
                time: t,
            });
        }
        self.enter();
        Ok(())
    }

    /// Time of the present sample, t = k h \[s\].
    pub fn time(&self) -> f64 {
        self.present().t
    }

    /// Index k of the present sample.
    pub fn sample(&self) -> u64 {
        self.present().k
    }

    /// Control period h \[s\].
    pub fn h(&self) -> f64 {
        self.closed_loop.h()
    }

    /// Index of the run's last sample (duration / h; `u64::MAX` when
    /// [`Self::open_ended`]).
    pub fn last_sample(&self) -> u64 {
        self.last_sample
    }

    /// True state (ten-state projection) of the present sample.
    pub fn state(&self) -> &State {
        &self.present().state
    }

    /// The vehicle's full true state vector of the present sample (names
    /// [`PlantModel::state_names`]).
    pub fn full_state(&self) -> &[f64] {
        &self.present().full
    }

    /// What the sensors measured of the present sample's state
    /// (docs/model.md §17; the true state with ideal sensors).
    pub fn measured(&self) -> &State {
        &self.present().measured
    }

    /// Reference of the present sample.
    pub fn reference(&self) -> &ReferencePoint {
        &self.tracking.reference
    }

    /// Desired attitude and speed of the present reference (docs/model.md §10).
    pub fn desired(&self) -> &DesiredMotion {
        &self.tracking.desired
    }

    /// Body-frame errors of the true state (docs/model.md §11): the
    /// recorded `xe, ye, ze`.
    pub fn errors(&self) -> &BodyErrors {
        &self.present().errors
    }

    /// Body-frame errors of the measured state, as the controller is given them.
    pub fn measured_errors(&self) -> &BodyErrors {
        &self.tracking.errors
    }

    /// kb(t) and |e|/kb of the true error at the present sample
    /// (docs/model.md §12).
    pub fn barrier_terms(&self) -> &BarrierTerms {
        &self.present().barrier
    }

    /// Whether the run has ended (no more [`Self::step`]).
    pub fn is_done(&self) -> bool {
        self.end.is_some()
    }

    /// How the run ended, once it has.
    pub fn end(&self) -> Option<EndReason> {
        self.end.as_ref().map(|e| e.reason)
    }

    /// What ended the run, in words (empty when it finished; `None` while it runs).
    pub fn end_detail(&self) -> Option<&str> {
        self.end.as_ref().map(|e| e.detail.as_str())
    }

    /// Time of the sample that ended the run \[s\]: the last recorded one,
    /// or for a non-finite end the offending one (not recorded); one
    /// period before the present sample ([`Self::time`]), as a step moves
    /// on also when the run ends there. `None` while it runs.
    pub fn end_time(&self) -> Option<f64> {
        self.end.as_ref().map(|e| e.time)
    }

    fn present(&self) -> &Frame {
        &self.frames[self.current]
    }
}

/// Whether two states hold the same numbers bit for bit (so that anything
/// computed from one holds for the other; `==` would equate −0 and +0).
fn same_bits(a: &State, b: &State) -> bool {
    a.to_array()
        .iter()
        .zip(b.to_array())
        .all(|(x, y)| x.to_bits() == y.to_bits())
}

/// `x` with `decimals` decimals, or in exponent form when it is too large
/// for that to read well.
fn number(x: f64, decimals: usize) -> String {
    if x.is_finite() && x.abs() >= 1e6 {
        format!("{x:.3e}")
    } else {
        format!("{x:.decimals$}")
    }
}

/// The true |e| below this share of kb(t) is "well inside" the barrier.
const WELL_INSIDE: f64 = 0.5;

/// For a run stopped at the barrier: when the measured error reached kb(t)
/// while the true one is well inside it ([`WELL_INSIDE`]), the sentence
/// that says so and names the remedies; otherwise nothing.
fn measurement_only(frame: &Frame) -> String {
    let kb = frame.barrier.kb;
    let measured = frame.measured_errors.norm_sq().sqrt();
    let truth = frame.errors.norm_sq().sqrt();
    if measured >= kb && truth < WELL_INSIDE * kb {
        format!(
            "; the true error is well inside the barrier ({:.0} % of kb): the measurement crossed it, not the vehicle. \
             Remedies: `[controller.barrier] on_loss = \"quadratic\"` (steer on with the quadratic Lyapunov function instead of stopping), \
             a wider `controller.barrier.kb_inf`, or less sensor noise (`sensors.<state>.sigma`)",
            100.0 * truth / kb
        )
    } else {
        String::new()
    }
}

/// The state in words with units, e.g. `x = 0.940 m, …, θ = 85.8°, …`.
pub fn describe_state(s: &State) -> String {
    let m = |x: f64| number(x, 3);
    let deg = |x: f64| number(x.to_degrees(), 1);
    format!(
        "x = {} m, y = {} m, z = {} m, θ = {}°, ψ = {}°, u = {} m/s, v = {} m/s, w = {} m/s, q = {}°/s, r = {}°/s",
        m(s.x),
        m(s.y),
        m(s.z),
        deg(s.theta),
        deg(s.psi),
        m(s.u),
        m(s.v),
        m(s.w),
        deg(s.q),
        deg(s.r)
    )
}

/// The input in words with units, e.g. `τu = 120.0 N, τq = 3.2 N·m, τr = −1.0 N·m`.
pub fn describe_command(c: &Command) -> String {
    let n = |x: f64| number(x, 1);
    format!(
        "τu = {} N, τq = {} N·m, τr = {} N·m",
        n(c.tau_u),
        n(c.tau_q),
        n(c.tau_r)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_end_reason_reads_back_from_its_name_in_serde_and_by_parse() {
        let names: Vec<&str> = EndReason::ALL.iter().map(|e| e.as_str()).collect();
        assert_eq!(
            names,
            [
                "finished",
                "non_finite",
                "pitch_limit",
                "barrier_lost",
                "interrupted"
            ]
        );
        for end in EndReason::ALL {
            let json = serde_json::to_value(end).unwrap();
            assert_eq!(json, serde_json::Value::String(end.as_str().into()));
            assert_eq!(serde_json::from_value::<EndReason>(json).unwrap(), end);
            assert_eq!(end.as_str().parse::<EndReason>(), Ok(end));
            assert_eq!(end.to_string(), end.as_str());
        }
        let unknown = "barrier".parse::<EndReason>().unwrap_err();
        assert_eq!(
            unknown.to_string(),
            "unknown end reason `barrier` (one of finished, non_finite, pitch_limit, barrier_lost, interrupted)"
        );
        assert!(serde_json::from_str::<EndReason>("\"Finished\"").is_err());
    }

    #[test]
    fn same_bits_tells_signed_zeros_and_nans_apart() {
        let a = State::default();
        let neg = State { x: -0.0, ..a };
        assert!(same_bits(&a, &a));
        assert!(a == neg && !same_bits(&a, &neg), "== equates the zeros");
        let nan = State { u: f64::NAN, ..a };
        assert!(same_bits(&nan, &nan) && nan != nan);
        assert!(!same_bits(&a, &State { z: 1e-300, ..a }));
    }
    use auvtrack_core::{Helix, StopRequest, paper};

    /// Holds 100 N of thrust, reports the time as a channel and asks to
    /// stop from `stop_at` on.
    struct Thrust {
        t: f64,
        stop_at: f64,
    }

    impl Controller for Thrust {
        fn name(&self) -> &str {
            "thrust"
        }
        fn step(&mut self, t: f64, _: &State, _: &[f64], _: &Tracking) -> Command {
            self.t = t;
            Command {
                tau_u: 100.0,
                ..Command::default()
            }
        }
        fn observe(&mut self, _: &Command) {}
        fn channel_names(&self) -> Vec<String> {
            vec!["clock".into()]
        }
        fn channels(&self, out: &mut [f64]) {
            out[0] = self.t;
        }
        fn stop_request(&self) -> Option<StopRequest> {
            (self.t >= self.stop_at).then(|| StopRequest {
                constraint: "the test's clock".into(),
            })
        }
    }

    /// Keeps the layout and every frame.
    #[derive(Default)]
    struct Keep {
        names: Vec<String>,
        frames: Vec<Frame>,
        last: Option<u64>,
    }

    impl Recorder for Keep {
        fn start(&mut self, layout: &Layout<'_>) -> io::Result<()> {
            self.names = layout
                .state
                .iter()
                .chain(layout.channels)
                .cloned()
                .collect();
            Ok(())
        }
        fn record(&mut self, frame: &Frame) -> io::Result<()> {
            self.frames.push(frame.clone());
            Ok(())
        }
        fn finish(&mut self, last: Option<&Frame>) -> io::Result<()> {
            self.last = last.map(|f| f.k);
            Ok(())
        }
    }

    fn run(stop_at: f64, recorder: &mut Keep) -> Outcome {
        let controller = Thrust { t: 0.0, stop_at };
        Simulation::new(
            paper::plant(),
            controller,
            Helix::default(),
            State::paper_initial(),
            0.01,
            1.0,
        )
        .run(&mut [recorder], &AtomicBool::new(false))
        .expect("no recorder fails")
    }

    #[test]
    fn a_user_controller_runs_with_its_channels_and_stops_on_request() {
        let mut keep = Keep::default();
        let outcome = run(0.5, &mut keep);
        assert_eq!(outcome.end, EndReason::BarrierLost);
        assert!(
            outcome.detail.contains("the test's clock"),
            "{}",
            outcome.detail
        );
        assert_eq!(
            outcome.samples, 51,
            "samples 0 … 50, the stopping one recorded"
        );
        assert_eq!(keep.last, Some(50));
        assert_eq!(keep.names.len(), 11);
        assert_eq!(keep.names[10], "clock");
        for (k, f) in keep.frames.iter().enumerate() {
            assert_eq!(f.k, k as u64);
            assert_eq!(f.channels, vec![f.t]);
            assert_eq!(f.full, f.state.to_array().to_vec());
            assert_eq!(f.applied.tau_u, 100.0);
            // The loop's barrier terms: the paper's kb(t), the true |e|.
            let (kb, _, _) = BarrierBound::default().evaluate(f.t);
            assert_eq!(f.barrier.kb, kb);
            assert!((f.barrier.ratio - f.errors.norm_sq().sqrt() / kb).abs() < 1e-15);
        }
        // Thrust only: the vehicle speeds up in surge.
        assert!(keep.frames[50].state.u > keep.frames[0].state.u);
    }

    #[test]
    fn a_run_without_a_stop_request_finishes() {
        let mut keep = Keep::default();
        let outcome = run(f64::INFINITY, &mut keep);
        assert_eq!(outcome.end, EndReason::Finished);
        assert_eq!(outcome.samples, 101);
        assert_eq!(outcome.last_state, keep.frames[100].state);
    }

    #[test]
    fn messages_name_the_quantities_with_units() {
        let s = State {
            x: 0.94,
            theta: 85.8f64.to_radians(),
            ..State::default()
        };
        let text = describe_state(&s);
        assert!(text.starts_with("x = 0.940 m, y = 0.000 m"), "{text}");
        assert!(text.contains("θ = 85.8°"), "{text}");
        assert!(!text.contains("State"), "{text}");
        let huge = describe_state(&State {
            y: 1.3e200,
            u: f64::NEG_INFINITY,
            ..State::default()
        });
        assert!(
            huge.contains("y = 1.300e200 m") && huge.contains("u = -inf m/s"),
            "{huge}"
        );
        let c = Command {
            tau_u: f64::NAN,
            tau_q: 2.0,
            tau_r: -1.0,
        };
        assert_eq!(
            describe_command(&c),
            "τu = NaN N, τq = 2.0 N·m, τr = -1.0 N·m"
        );
    }
}
