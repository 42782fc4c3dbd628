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

use std::io;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use auvtrack_core::{
    BarrierBound, BarrierTerms, BodyErrors, ClosedLoop, Command, Controller, DesiredMotion,
    PlantModel, ReferencePoint, State, Tracking, Trajectory, VehicleParams,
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

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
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
    /// Stopped by the user (Ctrl-C / SIGTERM).
    Interrupted,
}

impl EndReason {
    /// True unless the run reached its duration.
    pub fn is_early(self) -> bool {
        self != Self::Finished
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

/// A closed-loop run being set up: plant, controller, reference and
/// initial state, with the paper's defaults for everything else
/// (ideal sensors and actuators, one plant step per period, the paper's
/// nominal model for the logged D, kb(t) and pitch limit 85°).
pub struct Simulation<P: PlantModel, C, T> {
    closed_loop: ClosedLoop<P, C, T>,
    barrier: BarrierBound,
    last_sample: u64,
    pitch_limit: f64,
    sensors: Option<SensorModel>,
    actuators: ActuatorChain,
    observer_input: ObserverInput,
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

    /// The controller (after a run: in its final state).
    pub fn controller(&self) -> &C {
        &self.closed_loop.controller
    }

    /// Run to the end, feeding every sample to the `recorders`.
    /// `interrupt`, when set by another thread, stops the run after the
    /// current sample (recorded as the last one). Errors are the recorders'.
    pub fn run(
        &mut self,
        recorders: &mut [&mut dyn Recorder],
        interrupt: &AtomicBool,
    ) -> io::Result<Outcome> {
        let lp = &mut self.closed_loop;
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
        let start = Instant::now();
        let mut end = (EndReason::Finished, String::new());
        // Two frames, written alternately: the last recorded one stays in
        // place for `finish` without copying each sample.
        let blank = Frame {
            full: vec![0.0; state_names.len()],
            channels: vec![0.0; channel_names.len()],
            inputs: vec![0.0; input_names.len()],
            ..Frame::default()
        };
        let mut frames = [blank.clone(), blank];
        let mut current = 0;
        let mut recorded: Option<usize> = None;
        let mut last_state;
        let mut stop_time;
        loop {
            let frame = &mut frames[current];
            let (k, t) = (lp.k(), lp.time());
            let truth = lp.truth();
            let measured = self.sensors.as_mut().map_or(truth, |m| m.measure(&truth));
            let (tracking, commanded) = lp.control(&measured);
            lp.controller.channels(&mut frame.channels);
            let stop_request = lp.controller.stop_request();
            let out = self.actuators.step(t, &commanded);
            // A plant with its own input stage (allocation, actuator
            // models) says what was limited and applied, at the measured
            // state (docs/model.md §17).
            let state = *lp.state();
            let (applied, observed) = match lp.plant.actuate(k, &state, &measured, &out.applied) {
                None => (out.applied, out.observed(&commanded, self.observer_input)),
                Some(a) => (
                    a.applied,
                    match self.observer_input {
                        ObserverInput::Commanded => commanded,
                        ObserverInput::Limited => a.limited,
                        ObserverInput::Applied => a.applied,
                    },
                ),
            };
            lp.plant.write_input(&mut frame.inputs);
            frame.full.copy_from_slice(lp.full_state());
            frame.lumped = lp.advance(&out.applied, &observed);
            // The loop's errors are the true state's: those the controller
            // was given unless the sensors changed the state it measured.
            let Tracking {
                reference, desired, ..
            } = tracking;
            let errors = if same_bits(&measured, &truth) {
                tracking.errors
            } else {
                BodyErrors::new(&truth, &reference, &desired)
            };
            frame.measured_errors = tracking.errors;
            frame.k = k;
            frame.t = t;
            frame.state = truth;
            frame.measured = measured;
            frame.reference = reference;
            frame.desired = desired;
            frame.errors = errors;
            frame.barrier = BarrierTerms::quadratic(&self.barrier, t, errors.norm_sq());
            frame.commanded = commanded;
            frame.applied = applied;
            last_state = truth;
            stop_time = t;
            let finite = truth.is_finite()
                && applied.is_finite()
                && frame.channels.iter().all(|x| x.is_finite());
            if !finite {
                // A non-finite row is not written: the series ends with the previous sample.
                end = (
                    EndReason::NonFinite,
                    format!(
                        "non-finite state or control at t = {t:.2} s: {}; applied {}",
                        describe_state(&truth),
                        describe_command(&applied)
                    ),
                );
                break;
            }
            let frame = &frames[current];
            for r in recorders.iter_mut() {
                r.record(frame)?;
            }
            recorded = Some(current);
            if truth.theta.abs() >= self.pitch_limit {
                end = (
                    EndReason::PitchLimit,
                    format!(
                        "|θ| = {:.1}° reached the pitch limit {:.1}° at t = {t:.2} s: {}",
                        truth.theta.abs().to_degrees(),
                        self.pitch_limit.to_degrees(),
                        describe_state(&truth)
                    ),
                );
                break;
            }
            if let Some(request) = stop_request {
                let true_norm = frame.errors.norm_sq().sqrt();
                end = (
                    EndReason::BarrierLost,
                    format!(
                        "the controller stopped the run at t = {t:.2} s: {} (true |e| = {true_norm:.4} m, kb = {:.4} m){}: {}",
                        request.constraint,
                        frame.barrier.kb,
                        measurement_only(frame),
                        describe_state(&truth)
                    ),
                );
                break;
            }
            if interrupt.load(Ordering::Relaxed) {
                end = (
                    EndReason::Interrupted,
                    format!("interrupted at t = {t:.2} s"),
                );
                break;
            }
            if k == self.last_sample {
                break;
            }
            current = 1 - current;
        }
        let final_frame = recorded.map(|i| &frames[i]);
        for r in recorders.iter_mut() {
            r.finish(final_frame)?;
        }
        Ok(Outcome {
            end: end.0,
            detail: end.1,
            end_time: final_frame.map_or(0.0, |f| f.t),
            samples: final_frame.map_or(0, |f| f.k + 1),
            last_state,
            stop_time,
            wall_seconds: start.elapsed().as_secs_f64(),
        })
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
        fn step(&mut self, t: f64, _: &State, _: &ReferencePoint) -> Command {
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
