//! Fixed-step integration and the closed-loop sample step (spec K).

use crate::control::{Controller, Telemetry};
use crate::disturbance::DisturbanceClock;
use crate::model::{Attitude, AttitudeTrack, Command, InverseInertia, Plant, State, VehicleParams};
use crate::reference::{ReferencePoint, Trajectory};

/// One classical fourth-order Runge–Kutta step of ẋ = f(t, x) from `t` over
/// `h`. The stage times are `t`, `t + 0.5 * h` (twice) and `t + h`, computed
/// with exactly these expressions (callers may rely on it to cache
/// time-only terms).
#[inline]
pub fn rk4_step<const N: usize>(
    f: impl Fn(f64, &[f64; N]) -> [f64; N],
    t: f64,
    x: &[f64; N],
    h: f64,
) -> [f64; N] {
    rk4_step_from(f(t, x), f, t, x, h)
}

/// [`rk4_step`] with the first stage k1 = f(t, x) already evaluated (the
/// closed loop computes it with the sample's record); `f` is then called
/// for stages 2–4 only.
#[inline]
pub fn rk4_step_from<const N: usize>(
    k1: [f64; N],
    f: impl Fn(f64, &[f64; N]) -> [f64; N],
    t: f64,
    x: &[f64; N],
    h: f64,
) -> [f64; N] {
    let axpy = |a: f64, d: &[f64; N]| -> [f64; N] { core::array::from_fn(|i| x[i] + a * d[i]) };
    let k2 = f(t + 0.5 * h, &axpy(0.5 * h, &k1));
    let k3 = f(t + 0.5 * h, &axpy(0.5 * h, &k2));
    let k4 = f(t + h, &axpy(h, &k3));
    core::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// Everything known about sample k of a closed-loop run (spec O row content).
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
    /// Actual lumped disturbance D\[k\] (spec A.3) under the applied input.
    pub lumped: [f64; 5],
    /// Controller intermediates of this sample.
    pub telemetry: Telemetry,
}

impl Sample {
    /// Column names of a recorded row, exactly as spec O (and the reference CSVs) lists them.
    pub const COLUMNS: [&'static str; 46] = [
        "t",
        "x",
        "y",
        "z",
        "theta",
        "psi",
        "u",
        "v",
        "w",
        "q",
        "r",
        "xd",
        "yd",
        "zd",
        "theta_d",
        "psi_d",
        "tau_u",
        "tau_q",
        "tau_r",
        "Du_hat",
        "Dv_hat",
        "Dw_hat",
        "Dq_hat",
        "Dr_hat",
        "Du",
        "Dv",
        "Dw",
        "Dq",
        "Dr",
        "xe",
        "ye",
        "ze",
        "kb",
        "ud",
        "qd",
        "rd",
        "ud_td",
        "qd_td",
        "rd_td",
        "dud_td",
        "dqd_td",
        "drd_td",
        "theta_star",
        "psie_star",
        "dtheta_star",
        "dpsie_star",
    ];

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

/// The sampled-data loop of spec K for one controller: measure, control,
/// observe, integrate the true plant with the input held.
#[derive(Clone, Debug)]
pub struct ClosedLoop<C, T> {
    plant: Plant,
    /// The model the controller was designed with (for logging D).
    nominal: VehicleParams,
    nominal_inverse: InverseInertia,
    /// The controller.
    pub controller: C,
    /// The reference trajectory.
    pub trajectory: T,
    h: f64,
    substeps: u32,
    k: u64,
    state: State,
    /// τd on the grid of RK4 stage times (half sub-steps), at sample k.
    clock: DisturbanceClock,
    /// The first RK4 stage of the coming period, once computed.
    first_stage: Option<FirstStage>,
    /// The attitude of `state`, carried from step to step.
    attitude: AttitudeTrack,
}

/// The plant's derivative at sample k under `applied`: it is both the
/// first RK4 stage of the coming period and, through its accelerations,
/// the logged lumped disturbance D\[k\], so it is computed once for both.
#[derive(Clone, Copy, Debug)]
struct FirstStage {
    k: u64,
    applied: Command,
    attitude: Attitude,
    derivative: [f64; 10],
}

impl<C: Controller, T: Trajectory> ClosedLoop<C, T> {
    /// A loop at sample 0 with the given initial state, control period `h`
    /// and one plant RK4 step per period.
    pub fn new(
        plant: Plant,
        nominal: VehicleParams,
        controller: C,
        trajectory: T,
        h: f64,
        initial: State,
    ) -> Self {
        let clock = plant.compiled_disturbance().clock(0.5 * h, 0);
        Self {
            plant,
            nominal,
            nominal_inverse: nominal.inverse_inertia(),
            controller,
            trajectory,
            h,
            substeps: 1,
            k: 0,
            state: initial,
            clock,
            first_stage: None,
            attitude: AttitudeTrack::new(initial.theta, initial.psi),
        }
    }

    /// The same loop integrating the plant with `n` RK4 steps per control
    /// period (0 is taken as 1).
    pub fn with_substeps(mut self, n: u32) -> Self {
        self.substeps = n.max(1);
        let n = u64::from(self.substeps);
        self.clock = self
            .plant
            .compiled_disturbance()
            .clock(0.5 * self.h / n as f64, 2 * n * self.k);
        self.first_stage = None;
        self
    }

    /// The simulated vehicle.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The model the controller was designed with (the logged D is
    /// relative to it).
    pub fn nominal(&self) -> &VehicleParams {
        &self.nominal
    }

    /// Control period h \[s\].
    pub fn h(&self) -> f64 {
        self.h
    }

    /// Plant RK4 steps per control period (≥ 1).
    pub fn substeps(&self) -> u32 {
        self.substeps
    }

    /// Current sample index.
    pub fn k(&self) -> u64 {
        self.k
    }

    /// Current time t = k h (computed, not accumulated, so it does not drift).
    pub fn time(&self) -> f64 {
        self.k as f64 * self.h
    }

    /// Current true state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Controller output for the current sample from the measurement
    /// `measured` (the true state when sensors are ideal).
    pub fn control(&mut self, measured: &State) -> (ReferencePoint, Command) {
        let t = self.time();
        let reference = self.trajectory.sample(t);
        (reference, self.controller.step(t, measured, &reference))
    }

    /// The record of the current sample with `applied` as the input held
    /// over the coming period (the telemetry is the controller's last step).
    pub fn sample(&mut self, reference: ReferencePoint, applied: Command) -> Sample {
        self.sample_assuming(reference, applied, applied)
    }

    /// As [`Self::sample`], with the lumped disturbance D taken relative to
    /// the input the controller's observers assume (`assumed`), which can
    /// differ from the `applied` one when actuators are modelled.
    pub fn sample_assuming(
        &mut self,
        reference: ReferencePoint,
        applied: Command,
        assumed: Command,
    ) -> Sample {
        let stage = self.first_stage(applied);
        let d = &stage.derivative;
        let actual = [d[5], d[6], d[7], d[8], d[9]];
        Sample {
            k: self.k,
            t: self.time(),
            state: self.state,
            reference,
            applied,
            lumped: self.nominal.lumped_residual_with(
                &self.state.nu(),
                stage.attitude.sin_theta,
                &actual,
                &assumed,
                &self.nominal_inverse,
            ),
            telemetry: *self.controller.telemetry(),
        }
    }

    /// Apply `applied` over one control period: advance the observers with
    /// it, integrate the plant (`substeps` RK4 steps, input held,
    /// disturbances at the stage times) and move to sample k + 1.
    pub fn advance(&mut self, applied: Command) {
        self.advance_observing(applied, applied);
    }

    /// The plant derivative at the current sample under `applied`
    /// (computed once, whether the record or the integration asks first).
    fn first_stage(&mut self, applied: Command) -> FirstStage {
        if let Some(stage) = self
            .first_stage
            .filter(|s| s.k == self.k && s.applied == applied)
        {
            return stage;
        }
        let attitude = *self.attitude.attitude();
        let stage = FirstStage {
            k: self.k,
            applied,
            attitude,
            derivative: self.plant.derivatives_with(
                self.time(),
                &self.state,
                &attitude,
                &applied,
                self.clock.value(),
            ),
        };
        self.first_stage = Some(stage);
        stage
    }

    /// As [`Self::advance`], feeding the observers `observed` instead of the
    /// input the plant receives.
    ///
    /// Two things are evaluated once and shared, for speed (the numbers
    /// agree with evaluating everything in every stage to a few ulps):
    /// τd comes from the [`DisturbanceClock`] at the stage times
    /// t, t + h/2, t + h of each sub-step, and the attitudes of the stages
    /// and of the new state follow from the sub-step's start by
    /// [`Attitude::near`] (the new state's through an [`AttitudeTrack`]).
    pub fn advance_observing(&mut self, applied: Command, observed: Command) {
        self.controller.observe(&observed);
        let first = self.first_stage(applied);
        let t = self.time();
        let hp = self.h / f64::from(self.substeps);
        let plant = &self.plant;
        let disturbance = plant.compiled_disturbance();
        let mut x = self.state;
        let mut base = first.attitude;
        for i in 0..self.substeps {
            // The stage times exactly as `rk4_step_from` computes them.
            let t0 = t + f64::from(i) * hp;
            let t1 = t0 + hp;
            let k1 = if i == 0 {
                first.derivative
            } else {
                plant.derivatives_with(t0, &x, &base, &applied, self.clock.value())
            };
            self.clock.tick(disturbance);
            let dm = *self.clock.value();
            self.clock.tick(disturbance);
            let d1 = *self.clock.value();
            let from = (x.theta, x.psi);
            let next = rk4_step_from(
                k1,
                |tt, xx| {
                    let s = State::from_array(*xx);
                    let td = if tt == t1 { &d1 } else { &dm };
                    let att = base.near(from, s.theta, s.psi);
                    plant.derivatives_with(tt, &s, &att, &applied, td)
                },
                t0,
                &x.to_array(),
                hp,
            );
            x = State::from_array(next);
            if i + 1 < self.substeps {
                base = base.near(from, x.theta, x.psi);
            }
        }
        self.state = x;
        self.attitude.move_to(x.theta, x.psi);
        self.k += 1;
        self.first_stage = None;
    }

    /// One ideal sample: perfect measurement, command applied as computed.
    pub fn step(&mut self) -> Sample {
        let measured = self.state;
        let (reference, command) = self.control(&measured);
        let sample = self.sample(reference, command);
        self.advance(command);
        sample
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_is_fourth_order_on_exponential_decay() {
        let f = |_: f64, x: &[f64; 1]| [-x[0]];
        let err = |h: f64| {
            let n = (1.0 / h).round() as usize;
            let mut x = [1.0];
            for k in 0..n {
                x = rk4_step(f, k as f64 * h, &x, h);
            }
            (x[0] - (-1.0f64).exp()).abs()
        };
        let ratio = err(0.1) / err(0.05);
        assert!((ratio - 16.0).abs() < 1.0, "error ratio {ratio}");
    }

    #[test]
    fn rk4_evaluates_time_varying_input_at_stage_times() {
        // ẋ = cos t integrates exactly enough to sin t.
        let f = |t: f64, _: &[f64; 1]| [t.cos()];
        let mut x = [0.0];
        let h = 0.01;
        for k in 0..300 {
            x = rk4_step(f, k as f64 * h, &x, h);
        }
        assert!((x[0] - 3.0f64.sin()).abs() < 1e-10);
    }
}
