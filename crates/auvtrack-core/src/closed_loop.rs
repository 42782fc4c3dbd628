//! One control period of the closed loop (docs/model.md §15), generic over
//! the plant, the controller and the reference: measure, control, observe,
//! integrate the plant with the input held. The simulation layer
//! (`auvtrack-sim`) wraps it with sensors, actuators, stop rules and
//! recorders; [`ClosedLoop::step`] is the ideal sample of the paper's
//! backstepping controllers, for tests and the reference comparison.

use alloc::vec;
use alloc::vec::Vec;

use crate::control::{BacksteppingTelemetry, Controller, Telemetry};
use crate::errors::Tracking;
use crate::model::{Attitude, Command, State, VehicleParams};
use crate::plant::PlantModel;
use crate::reference::{ReferencePoint, Trajectory};

/// Everything known about sample k of a backstepping run, in typed form:
/// the record the paper's figures and reference comparisons read.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Sample index k.
    pub k: u64,
    /// t = k h \[s\].
    pub t: f64,
    /// True state at t.
    pub state: State,
    /// Reference at t.
    pub reference: ReferencePoint,
    /// Input applied over \[t, t + h).
    pub applied: Command,
    /// Actual lumped disturbance D\[k\] (docs/model.md §7) under the applied input.
    pub lumped: [f64; 5],
    /// Controller intermediates of this sample.
    pub telemetry: Telemetry,
}

impl Sample {
    /// Column names of a recorded row, exactly as the reference CSVs list them.
    pub const COLUMNS: [&'static str; 46] = crate::columns::names(crate::columns::SAMPLE);

    /// The values of [`Sample::COLUMNS`], in that order.
    pub fn row(&self) -> [f64; 46] {
        let s = &self.state;
        let tm = &self.telemetry;
        let v = &tm.virtuals;
        let p = &self.reference.p;
        let [dh0, dh1, dh2, dh3, dh4] = tm.d_hat;
        let [d0, d1, d2, d3, d4] = self.lumped;
        [
            self.t,
            s.x,
            s.y,
            s.z,
            s.theta,
            s.psi,
            s.u,
            s.v,
            s.w,
            s.q,
            s.r,
            p[0],
            p[1],
            p[2],
            tm.desired.theta_d,
            tm.desired.psi_d,
            self.applied.tau_u,
            self.applied.tau_q,
            self.applied.tau_r,
            dh0,
            dh1,
            dh2,
            dh3,
            dh4,
            d0,
            d1,
            d2,
            d3,
            d4,
            tm.errors.e[0],
            tm.errors.e[1],
            tm.errors.e[2],
            tm.barrier.kb,
            v.ud,
            v.qd,
            v.rd,
            tm.filtered[0],
            tm.filtered[1],
            tm.filtered[2],
            tm.filtered_rates[0],
            tm.filtered_rates[1],
            tm.filtered_rates[2],
            v.theta_star,
            v.psie_star,
            v.dtheta_star,
            v.dpsie_star,
        ]
    }
}

/// The sampled-data loop of docs/model.md §15 for one plant, controller and
/// reference, at sample k.
#[derive(Clone, Debug)]
pub struct ClosedLoop<P: PlantModel, C, T> {
    /// The simulated vehicle.
    pub plant: P,
    /// The model the controller was designed with (the logged D is relative to it).
    nominal: VehicleParams,
    /// The controller.
    pub controller: C,
    /// The reference trajectory.
    pub trajectory: T,
    h: f64,
    substeps: u32,
    k: u64,
    /// t = k h, computed once per sample (the reference, the controller
    /// and the record read it).
    t: f64,
    state: P::State,
    /// The sines and cosines of the true projection's θ and ψ at sample k,
    /// computed once for the tracking, the plant step and the logged D.
    attitude: Attitude,
    /// The full state vector of `state`, given to [`Controller::step`].
    full: Vec<f64>,
}

impl<P: PlantModel, C: Controller, T: Trajectory> ClosedLoop<P, C, T> {
    /// A loop at sample 0 with the given initial state, control period `h`
    /// and one plant integration step per period.
    pub fn new(
        plant: P,
        nominal: VehicleParams,
        controller: C,
        trajectory: T,
        h: f64,
        initial: P::State,
    ) -> Self {
        let mut full = vec![0.0; plant.state_names().len()];
        plant.write_state(&initial, &mut full);
        let truth = plant.project(&initial);
        let mut lp = Self {
            plant,
            nominal,
            controller,
            trajectory,
            h,
            substeps: 1,
            k: 0,
            t: 0.0,
            state: initial,
            attitude: Attitude::of(truth.theta, truth.psi),
            full,
        };
        lp.plant.start(h, 1);
        lp
    }

    /// The same loop integrating the plant with `n` steps per control
    /// period (0 is taken as 1).
    pub fn with_substeps(mut self, n: u32) -> Self {
        self.substeps = n.max(1);
        self.plant.start(self.h, self.substeps);
        self
    }

    /// The model the controller was designed with.
    pub fn nominal(&self) -> &VehicleParams {
        &self.nominal
    }

    /// Control period h \[s\].
    pub fn h(&self) -> f64 {
        self.h
    }

    /// Plant integration steps per control period (≥ 1).
    pub fn substeps(&self) -> u32 {
        self.substeps
    }

    /// Current sample index.
    pub fn k(&self) -> u64 {
        self.k
    }

    /// Current time t = k h (computed, not accumulated, so it does not drift).
    #[inline]
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Current true state of the vehicle.
    pub fn state(&self) -> &P::State {
        &self.state
    }

    /// The ten-state projection of the true state.
    pub fn truth(&self) -> State {
        self.plant.project(&self.state)
    }

    /// The full true state vector, in the order of [`PlantModel::state_names`].
    pub fn full_state(&self) -> &[f64] {
        &self.full
    }

    /// The sines and cosines of the true projection's θ and ψ
    /// ([`Attitude::of`] of [`Self::truth`]), computed once per sample.
    pub fn attitude(&self) -> &Attitude {
        &self.attitude
    }

    /// The tracking of the measurement `measured` against the current
    /// sample's reference (docs/model.md §10, §11).
    pub fn tracking(&self, measured: &State) -> Tracking {
        self.tracking_with(measured, &Attitude::of(measured.theta, measured.psi))
    }

    /// [`Self::tracking`] given the sines and cosines of the measurement's
    /// θ and ψ: [`Self::attitude`] when the measurement is the true
    /// projection (ideal sensors), so they are not computed again.
    #[inline]
    pub fn tracking_with(&self, measured: &State, attitude: &Attitude) -> Tracking {
        Tracking::with_attitude(measured, attitude, self.trajectory.sample(self.time()))
    }

    /// The controller's command for the current sample, from the
    /// measurement `measured` and its `tracking` ([`Self::tracking`]).
    pub fn command(&mut self, measured: &State, tracking: &Tracking) -> Command {
        self.controller
            .step(self.time(), measured, &self.full, tracking)
    }

    /// Apply `applied` over one control period: advance the controller's
    /// observers with `observed` (what they assume was applied; the
    /// applied input when actuators are ideal), integrate the plant and
    /// move to sample k + 1. Returns the lumped disturbance D\[k\]
    /// (docs/model.md §7) of the sample left, relative to `observed`.
    pub fn advance(&mut self, applied: &Command, observed: &Command) -> [f64; 5] {
        self.controller.observe(observed);
        let truth = self.plant.project(&self.state);
        let step = self
            .plant
            .step_with(self.k, &self.state, &self.attitude, applied);
        let lumped = self.nominal.lumped_residual(
            &truth.nu(),
            self.attitude.sin_theta,
            &step.accelerations,
            observed,
        );
        self.state = step.next;
        self.plant.write_state(&self.state, &mut self.full);
        let next = self.plant.project(&self.state);
        self.attitude = Attitude::of(next.theta, next.psi);
        self.k += 1;
        self.t = self.k as f64 * self.h;
        lumped
    }
}

impl<P, C, T> ClosedLoop<P, C, T>
where
    P: PlantModel,
    C: Controller + BacksteppingTelemetry,
    T: Trajectory,
{
    /// One ideal sample of a backstepping controller: perfect measurement,
    /// command applied as computed; the record of sample k.
    pub fn step(&mut self) -> Sample {
        let (k, t, state) = (self.k, self.time(), self.truth());
        let tracking = self.tracking_with(&state, &self.attitude);
        let command = self.command(&state, &tracking);
        let lumped = self.advance(&command, &command);
        // The telemetry is read into the record in place (observing does
        // not change the last step's intermediates): one copy, not two.
        Sample {
            k,
            t,
            state,
            reference: tracking.reference,
            applied: command,
            lumped,
            telemetry: *self.controller.telemetry(),
        }
    }
}
