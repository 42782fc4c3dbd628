//! Fixed-step integration and the closed-loop sample step (spec K).

use crate::control::{Controller, Telemetry};
use crate::model::{Command, Plant, State, VehicleParams};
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
    let axpy = |a: f64, d: &[f64; N]| -> [f64; N] { core::array::from_fn(|i| x[i] + a * d[i]) };
    let k1 = f(t, x);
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
    /// The simulated vehicle.
    pub plant: Plant,
    /// The model the controller was designed with (for logging D).
    pub nominal: VehicleParams,
    /// The controller.
    pub controller: C,
    /// The reference trajectory.
    pub trajectory: T,
    /// Control period h \[s\].
    pub h: f64,
    /// Plant RK4 steps per control period (≥ 1).
    pub substeps: u32,
    k: u64,
    state: State,
    /// τd at the current sample time, once computed (sample index, value).
    tau_d_now: Option<(u64, [f64; 5])>,
}

impl<C: Controller, T: Trajectory> ClosedLoop<C, T> {
    /// A loop at sample 0 with the given initial state.
    pub fn new(
        plant: Plant,
        nominal: VehicleParams,
        controller: C,
        trajectory: T,
        h: f64,
        initial: State,
    ) -> Self {
        Self {
            plant,
            nominal,
            controller,
            trajectory,
            h,
            substeps: 1,
            k: 0,
            state: initial,
            tau_d_now: None,
        }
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
        self.tau_d_now = Some((self.k, self.tau_d_at_sample()));
        let reference = self.trajectory.sample(t);
        (reference, self.controller.step(t, measured, &reference))
    }

    /// The record of the current sample with `applied` as the input held
    /// over the coming period (the telemetry is the controller's last step).
    pub fn sample(&self, reference: ReferencePoint, applied: Command) -> Sample {
        self.sample_assuming(reference, applied, applied)
    }

    /// As [`Self::sample`], with the lumped disturbance D taken relative to
    /// the input the controller's observers assume (`assumed`), which can
    /// differ from the `applied` one when actuators are modelled.
    pub fn sample_assuming(
        &self,
        reference: ReferencePoint,
        applied: Command,
        assumed: Command,
    ) -> Sample {
        let t = self.time();
        Sample {
            k: self.k,
            t,
            state: self.state,
            reference,
            applied,
            lumped: self.plant.lumped_disturbance_with(
                &self.nominal,
                t,
                &self.state,
                &applied,
                &assumed,
                &self.tau_d_at_sample(),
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

    /// τd at the current sample time (cached by [`Self::control`]).
    fn tau_d_at_sample(&self) -> [f64; 5] {
        match self.tau_d_now {
            Some((k, td)) if k == self.k => td,
            _ => self.plant.external_disturbance(self.time()),
        }
    }

    /// As [`Self::advance`], feeding the observers `observed` instead of the
    /// input the plant receives.
    ///
    /// The external disturbance is evaluated once per distinct RK4 stage
    /// time (t, t + h/2, t + h of each sub-step), which gives the same
    /// numbers as evaluating it in every stage; the value at the last stage
    /// time t_k + h is kept as τd of sample k + 1, whose time (k + 1) h it
    /// equals up to one rounding of t.
    pub fn advance_observing(&mut self, applied: Command, observed: Command) {
        let t = self.time();
        self.controller.observe(&observed);
        let n = self.substeps.max(1);
        let hp = self.h / f64::from(n);
        let plant = &self.plant;
        let mut x = self.state.to_array();
        let mut start = (t, self.tau_d_at_sample());
        for i in 0..n {
            // The stage times exactly as `rk4_step` computes them.
            let t0 = t + f64::from(i) * hp;
            let (tm, t1) = (t0 + 0.5 * hp, t0 + hp);
            let d0 = if start.0 == t0 {
                start.1
            } else {
                plant.external_disturbance(t0)
            };
            let dm = plant.external_disturbance(tm);
            let d1 = plant.external_disturbance(t1);
            x = rk4_step(
                |tt, xx| {
                    let td = if tt == t0 {
                        &d0
                    } else if tt == tm {
                        &dm
                    } else {
                        &d1
                    };
                    plant.derivatives_with(tt, &State::from_array(*xx), &applied, td)
                },
                t0,
                &x,
                hp,
            );
            start = (t1, d1);
        }
        self.state = State::from_array(x);
        self.k += 1;
        self.tau_d_now = Some((self.k, start.1));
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
