//! The simulated vehicle behind one trait: [`PlantModel`] is what a
//! simulation loop integrates, and [`Plant`] is the paper's 5-DOF vehicle
//! (docs/model.md §2–§7) with its disturbance and ocean current.
//!
//! A plant owns its integration over one control period (docs/model.md §15):
//! the loop hands it the input held over the period and receives the state
//! at the period's end, so a vehicle with other states (actuator lags,
//! roll), its own actuator models and a control-allocation stage between
//! the 5-DOF laws' [`Command`] and its real inputs fits without touching the
//! loop. The 5-DOF laws see the ten-state projection
//! ([`PlantModel::project`]); the vehicle's full state vector
//! ([`PlantModel::write_state`]) can be recorded and given to a user law.

use alloc::string::{String, ToString};
use alloc::vec::Vec;

use crate::current::OceanCurrent;
use crate::disturbance::{DisturbanceClock, ExternalDisturbance};
use crate::integrate::{Stage, rk4_stages};
use crate::math::small_angle_sin_cos;
use crate::model::{Attitude, Command, State, VehicleParams};

/// What one control period of a plant yields.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantStep<S> {
    /// The state at the end of the period.
    pub next: S,
    /// The true body accelerations (u̇, v̇, ẇ, q̇, ṙ) at the period's start
    /// under the held input: the loop logs the lumped disturbance
    /// (docs/model.md §7) from them.
    pub accelerations: [f64; 5],
}

/// A simulated vehicle: its state, how it is seen by the 5-DOF laws, and
/// its motion over one control period with an input held.
///
/// # Example
///
/// A point mass that moves in surge only, pushed by τu, as a plant:
///
/// ```
/// use auvtrack_core::{Command, PlantModel, PlantStep, State};
///
/// struct SurgeOnly {
///     mass: f64,
///     h: f64,
/// }
///
/// impl PlantModel for SurgeOnly {
///     type State = [f64; 2]; // x, u
///     fn state_names(&self) -> Vec<String> {
///         vec!["x".into(), "u".into()]
///     }
///     fn write_state(&self, s: &[f64; 2], out: &mut [f64]) {
///         out.copy_from_slice(s);
///     }
///     fn project(&self, s: &[f64; 2]) -> State {
///         State { x: s[0], u: s[1], ..State::default() }
///     }
///     fn start(&mut self, h: f64, _substeps: u32) {
///         self.h = h;
///     }
///     fn step(&mut self, _k: u64, s: &[f64; 2], c: &Command) -> PlantStep<[f64; 2]> {
///         let a = c.tau_u / self.mass;
///         let next = [s[0] + self.h * s[1] + 0.5 * a * self.h * self.h, s[1] + a * self.h];
///         PlantStep { next, accelerations: [a, 0.0, 0.0, 0.0, 0.0] }
///     }
/// }
///
/// let mut plant = SurgeOnly { mass: 2.0, h: 0.0 };
/// plant.start(0.5, 1);
/// let push = Command { tau_u: 4.0, ..Command::default() };
/// let step = plant.step(0, &[0.0, 0.0], &push);
/// assert_eq!(step.next, [0.25, 1.0]); // x = a h²/2, u = a h with a = 2 m/s²
/// assert_eq!(plant.project(&step.next).u, 1.0);
/// ```
pub trait PlantModel {
    /// The vehicle's full state.
    type State: Copy + core::fmt::Debug;

    /// Names of the full state vector's components, in the order of
    /// [`Self::write_state`] (asked once, when a run starts).
    fn state_names(&self) -> Vec<String>;

    /// Write the full state vector (as many values as [`Self::state_names`]).
    fn write_state(&self, state: &Self::State, out: &mut [f64]);

    /// The ten-state projection (x y z θ ψ u v w q r) the 5-DOF laws see.
    fn project(&self, state: &Self::State) -> State;

    /// Prepare a run with control period `h` \[s\] and `substeps`
    /// integration steps per period (≥ 1; how a plant uses it is its own).
    fn start(&mut self, h: f64, substeps: u32);

    /// Move from sample `k` (time k h) to k + 1 with `command` held over
    /// the period.
    fn step(&mut self, k: u64, state: &Self::State, command: &Command) -> PlantStep<Self::State>;

    /// [`Self::step`] given also the sines and cosines of the projection's
    /// θ and ψ at sample `k` (`attitude`, as [`Attitude::of`] makes them),
    /// which the loop has already computed: a plant that needs them starts
    /// from these instead of computing them again. The default ignores them.
    fn step_with(
        &mut self,
        k: u64,
        state: &Self::State,
        _attitude: &Attitude,
        command: &Command,
    ) -> PlantStep<Self::State> {
        self.step(k, state, command)
    }

    /// The plant's own input stage for sample `k` (docs/model.md §15), run
    /// by the loop just before [`Self::step`] of the same sample: a plant
    /// whose real inputs are not the 5-DOF (τu, τq, τr) — a propeller and
    /// fins behind a control allocation — turns the law's `command` into
    /// them here, at the `measured` state (what the controller knows), and
    /// says which generalized forces they produce ([`Actuation`]).
    ///
    /// `None` (the default) means the plant takes `command` as its input;
    /// the loop's own actuator models then say what was limited and applied.
    fn actuate(
        &mut self,
        _k: u64,
        _state: &Self::State,
        _measured: &State,
        _command: &Command,
    ) -> Option<Actuation> {
        None
    }

    /// Names of the plant's own input vector (e.g. the allocated actuator
    /// commands), in the order of [`Self::write_input`]; asked once when a
    /// run starts. The default is none.
    fn input_names(&self) -> Vec<String> {
        Vec::new()
    }

    /// Write the input vector of the last [`Self::actuate`] (as many values
    /// as [`Self::input_names`]).
    fn write_input(&self, _out: &mut [f64]) {}

    /// Hold the caller's `inputs` (the plant's own input vector, in the
    /// order of [`Self::input_names`]) over the next period instead of what
    /// its input stage makes of the 5-DOF command ([`PlantInputs`]): asked
    /// just before [`Self::actuate`] of that sample. Returns whether the
    /// plant takes them; the default, for a plant without an input vector
    /// of three entries (the WL-II plant), takes none.
    fn hold_inputs(&mut self, _inputs: PlantInputs) -> bool {
        false
    }
}

/// The caller's inputs of a plant with its own input stage for one period
/// ([`PlantModel::hold_inputs`]), in the order of
/// [`PlantModel::input_names`] (REMUS 100: δ_r, δ_s \[rad\], n \[rpm\]).
/// They pass the plant's own limits as its allocated commands would.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlantInputs {
    /// These inputs instead of the allocated ones (actuator-level commands:
    /// the allocation is bypassed).
    Replace([f64; 3]),
    /// This offset added to the allocated inputs (residual control at the
    /// actuator level: after the allocation, before the limits).
    Offset([f64; 3]),
}

impl PlantInputs {
    /// The three values given.
    pub fn values(&self) -> &[f64; 3] {
        match self {
            Self::Replace(v) | Self::Offset(v) => v,
        }
    }
}

/// What a plant's own input stage ([`PlantModel::actuate`]) made of a
/// 5-DOF command, as generalized forces at the measured state: the meanings
/// `limited`, `lagged` and `applied` of the observer input (docs/model.md §17).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Actuation {
    /// The forces the plant's commands (after its limits) produce.
    pub limited: Command,
    /// The forces of the commands passed through the controller's model of
    /// the actuator lags (no actuator state read, `docs/remus100.md` §6.4).
    pub lagged: Command,
    /// The forces the plant's actuator states (after their lags) produce.
    pub applied: Command,
}

/// The simulated ("true") 5-DOF vehicle: its coefficients, the external
/// disturbance and the ocean current acting on it (docs/model.md §4–§6).
#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    params: VehicleParams,
    disturbance: ExternalDisturbance,
    current: OceanCurrent,
    /// `current.is_zero()`, known when the plant is made (the
    /// accelerations then skip the current at every stage).
    still_water: bool,
    /// Control period h \[s\] and RK4 steps per period, from [`PlantModel::start`].
    h: f64,
    substeps: u32,
    /// τd on the grid of RK4 stage times (half sub-steps), at the next
    /// period's start; made by [`PlantModel::start`].
    clock: Option<DisturbanceClock>,
}

impl Plant {
    /// A plant with these true coefficients and external disturbance, without ocean current.
    pub fn new(params: VehicleParams, disturbance: ExternalDisturbance) -> Self {
        Self {
            params,
            disturbance,
            current: OceanCurrent::default(),
            still_water: OceanCurrent::default().is_zero(),
            h: 0.0,
            substeps: 1,
            clock: None,
        }
    }

    /// The same plant in the ocean current `current`.
    pub fn with_current(self, current: OceanCurrent) -> Self {
        Self {
            still_water: current.is_zero(),
            current,
            ..self
        }
    }

    /// True coefficients.
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }

    /// External disturbance τd(t) (docs/model.md §6).
    pub fn disturbance(&self) -> &ExternalDisturbance {
        &self.disturbance
    }

    /// Ocean current.
    pub fn current(&self) -> &OceanCurrent {
        &self.current
    }

    /// τd(t) per channel.
    pub fn external_disturbance(&self, t: f64) -> [f64; 5] {
        self.disturbance.evaluate(t)
    }

    /// True body accelerations ν̇ at time `t` in attitude `att` (that of
    /// `state`) with the input `command` and the external disturbance
    /// `tau_d` = τd(t) (docs/model.md §4; with a current, the
    /// relative-velocity form documented in [`crate::current`]).
    #[inline]
    pub fn accelerations(
        &self,
        t: f64,
        state: &State,
        att: &Attitude,
        command: &Command,
        tau_d: &[f64; 5],
    ) -> [f64; 5] {
        let tau = command.per_channel();
        let nu = state.nu();
        if self.still_water {
            return self.params.accelerations(&nu, att.sin_theta, &tau, tau_d);
        }
        let (vc, dvc) = self.current.earth_velocity(t);
        let nuc = att.earth_to_body(&vc);
        let relative = [nu[0] - nuc[0], nu[1] - nuc[1], nu[2] - nuc[2], nu[3], nu[4]];
        let rel_dot = self
            .params
            .accelerations(&relative, att.sin_theta, &tau, tau_d);
        // ν̇_c = −ω × ν_c + Rᵀ v̇_c with ω = (−r tan θ, q, r).
        let omega = [-state.r * att.tan_theta(), state.q, state.r];
        let cross = [
            omega[1] * nuc[2] - omega[2] * nuc[1],
            omega[2] * nuc[0] - omega[0] * nuc[2],
            omega[0] * nuc[1] - omega[1] * nuc[0],
        ];
        let drift = att.earth_to_body(&dvc);
        [
            rel_dot[0] - cross[0] + drift[0],
            rel_dot[1] - cross[1] + drift[1],
            rel_dot[2] - cross[2] + drift[2],
            rel_dot[3],
            rel_dot[4],
        ]
    }

    /// State derivative (η̇, ν̇) at time `t` (docs/model.md §3, §4), with the
    /// attitude `att` of `state`, the input `command` and τd(t) = `tau_d`.
    #[inline]
    pub fn derivatives(
        &self,
        t: f64,
        state: &State,
        att: &Attitude,
        command: &Command,
        tau_d: &[f64; 5],
    ) -> [f64; 10] {
        let [a, b, c, d, e] = state.kinematics_with(att);
        let [f, g, h, i, j] = self.accelerations(t, state, att, command, tau_d);
        [a, b, c, d, e, f, g, h, i, j]
    }

    /// The lumped ("total") disturbance of docs/model.md §7 with respect to
    /// the `nominal` model when the plant receives `applied` and the
    /// controller's model assumes `assumed` (actuator limits, lags and
    /// faults it does not know about then become part of D):
    /// D_i = ν̇_i(true, applied) − f_i^n − b_i^n τ_i(assumed).
    pub fn lumped_disturbance(
        &self,
        nominal: &VehicleParams,
        t: f64,
        state: &State,
        applied: &Command,
        assumed: &Command,
    ) -> [f64; 5] {
        let att = Attitude::of(state.theta, state.psi);
        let actual = self.accelerations(t, state, &att, applied, &self.external_disturbance(t));
        nominal.lumped_residual(&state.nu(), att.sin_theta, &actual, assumed)
    }

    /// The disturbance clock at grid point `j` (time j h / (2 substeps)):
    /// re-made exactly when the loop did not ask for the period that
    /// follows the last one (or the plant was just started).
    fn clock_at(&mut self, j: u64) -> &mut DisturbanceClock {
        let delta = 0.5 * self.h / f64::from(self.substeps);
        if self.clock.as_ref().is_none_or(|c| c.index() != j) {
            self.clock = Some(DisturbanceClock::new(&self.disturbance, delta, j));
        }
        self.clock
            .get_or_insert_with(|| DisturbanceClock::new(&self.disturbance, delta, j))
    }
}

/// The attitude (θ, ψ) of an RK4 stage from that of the sub-step's start
/// `base` at the angles `from`, by angle addition with the small-increment
/// series of [`crate::math::small_angle_sin_cos`] when both increments are
/// within [`crate::math::SMALL_ANGLE`], else [`Attitude::of`]. Why: the
/// three later stages of a step move the angles by milliradians, and the
/// series costs a dozen multiplications instead of two libm calls per
/// angle. The two agree to within an ulp or two (tested below).
#[inline]
fn stage_attitude(base: &Attitude, from: (f64, f64), theta: f64, psi: f64) -> Attitude {
    let (Some((sdt, cdt)), Some((sdp, cdp))) = (
        small_angle_sin_cos(theta - from.0),
        small_angle_sin_cos(psi - from.1),
    ) else {
        return Attitude::of(theta, psi);
    };
    Attitude {
        sin_theta: base.sin_theta * cdt + base.cos_theta * sdt,
        cos_theta: base.cos_theta * cdt - base.sin_theta * sdt,
        sin_psi: base.sin_psi * cdp + base.cos_psi * sdp,
        cos_psi: base.cos_psi * cdp - base.sin_psi * sdp,
    }
}

impl PlantModel for Plant {
    type State = State;

    fn state_names(&self) -> Vec<String> {
        State::FIELDS.iter().map(|s| s.to_string()).collect()
    }

    fn write_state(&self, state: &State, out: &mut [f64]) {
        out.copy_from_slice(&state.to_array());
    }

    fn project(&self, state: &State) -> State {
        *state
    }

    fn start(&mut self, h: f64, substeps: u32) {
        self.h = h;
        self.substeps = substeps.max(1);
        self.clock = None;
    }

    /// `substeps` RK4 steps over \[k h, (k + 1) h) with the input held and
    /// τd at the stage times (docs/model.md §15). The first stage of each
    /// sub-step uses the exact attitude, the later ones `stage_attitude` (docs/model.md §16).
    fn step(&mut self, k: u64, state: &State, command: &Command) -> PlantStep<State> {
        self.step_with(k, state, &Attitude::of(state.theta, state.psi), command)
    }

    /// [`PlantModel::step`] from the attitude of `state` the loop gives: the
    /// first stage's, when the period is one sub-step.
    fn step_with(
        &mut self,
        k: u64,
        state: &State,
        attitude: &Attitude,
        command: &Command,
    ) -> PlantStep<State> {
        let n = self.substeps;
        let hp = self.h / f64::from(n);
        let t = k as f64 * self.h;
        let mut x = *state;
        let mut first = [0.0; 5];
        for i in 0..n {
            let t0 = t + f64::from(i) * hp;
            // τd at t0, t0 + hp/2 and t0 + hp: consecutive grid points.
            let clock = self.clock_at(2 * (u64::from(n) * k + u64::from(i)));
            let d0 = *clock.value();
            clock.tick();
            let dm = *clock.value();
            clock.tick();
            let d1 = *clock.value();
            let from = (x.theta, x.psi);
            let base = if i == 0 {
                *attitude
            } else {
                Attitude::of(x.theta, x.psi)
            };
            let plant = &*self;
            let next = rk4_stages(
                |stage, xx| {
                    let s = State::from_array(*xx);
                    let (tt, td, att) = match stage {
                        Stage::Start => (t0, &d0, base),
                        Stage::Middle => (
                            stage.time(t0, hp),
                            &dm,
                            stage_attitude(&base, from, s.theta, s.psi),
                        ),
                        Stage::End => (
                            stage.time(t0, hp),
                            &d1,
                            stage_attitude(&base, from, s.theta, s.psi),
                        ),
                    };
                    let d = plant.derivatives(tt, &s, &att, command, td);
                    if i == 0 && stage == Stage::Start {
                        first = [d[5], d[6], d[7], d[8], d[9]];
                    }
                    d
                },
                &x.to_array(),
                hp,
            );
            x = State::from_array(next);
        }
        PlantStep {
            next: x,
            accelerations: first,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::TrueFactors;

    fn calm_plant(params: VehicleParams) -> Plant {
        Plant::new(params, ExternalDisturbance::none())
    }

    fn simulate(plant: &Plant, mut s: State, cmd: Command, seconds: f64) -> State {
        let h = 0.01;
        let n = (seconds / h).round() as usize;
        for k in 0..n {
            let t = k as f64 * h;
            let x = crate::integrate::rk4_step(
                |tt, x| {
                    let s = State::from_array(*x);
                    let att = Attitude::of(s.theta, s.psi);
                    plant.derivatives(tt, &s, &att, &cmd, &plant.external_disturbance(tt))
                },
                t,
                &s.to_array(),
                h,
            );
            s = State::from_array(x);
        }
        s
    }

    #[test]
    fn surge_settles_where_thrust_equals_drag() {
        // d11 u + du2 u|u| = τu with τu = 170 N: 100 u² + 70 u − 170 = 0 → u = 1.0 m/s.
        let p = VehicleParams::default();
        let plant = calm_plant(p);
        let s = simulate(
            &plant,
            State::default(),
            Command {
                tau_u: 170.0,
                ..Command::default()
            },
            60.0,
        );
        assert!((s.u - 1.0).abs() < 1e-9, "u = {}", s.u);
        assert!(s.v.abs() < 1e-12 && s.w.abs() < 1e-12 && s.theta.abs() < 1e-12);
        // Straight ahead at heading 0: x grows, y and z stay.
        assert!(s.y.abs() < 1e-12 && s.z.abs() < 1e-12 && s.x > 50.0);
    }

    #[test]
    fn pitch_equilibrium_balances_restoring_moment() {
        // At rest, constant τq: G_M sin θ = τq → θ = asin(τq / G_M).
        let p = VehicleParams::default();
        let plant = calm_plant(p);
        let tau_q = 10.0;
        let s = simulate(
            &plant,
            State::default(),
            Command {
                tau_q,
                ..Command::default()
            },
            120.0,
        );
        let expect = (tau_q / p.gm).asin();
        assert!(
            (s.theta - expect).abs() < 1e-8,
            "θ = {} expected {}",
            s.theta,
            expect
        );
        assert!(s.q.abs() < 1e-9);
    }

    #[test]
    fn constant_yaw_moment_gives_steady_turn_rate() {
        // Pure yaw with no surge: d66 r + dr2 r|r| = τr; τr = 150 → 100 r² + 50 r − 150 = 0 → r = 1.
        let plant = calm_plant(VehicleParams::default());
        let s = simulate(
            &plant,
            State::default(),
            Command {
                tau_r: 150.0,
                ..Command::default()
            },
            30.0,
        );
        assert!((s.r - 1.0).abs() < 1e-9, "r = {}", s.r);
        assert!(s.x.abs() < 1e-12 && s.y.abs() < 1e-12);
    }

    #[test]
    fn lumped_disturbance_vanishes_for_exact_model() {
        let p = VehicleParams::default();
        let plant = calm_plant(p);
        let s = State {
            u: 1.2,
            v: -0.1,
            w: 0.05,
            q: 0.02,
            r: -0.3,
            theta: 0.2,
            ..State::default()
        };
        let c = Command {
            tau_u: 100.0,
            tau_q: 5.0,
            tau_r: -4.0,
        };
        let d = plant.lumped_disturbance(&p, 3.0, &s, &c, &c);
        assert!(d.iter().all(|x| x.abs() < 1e-15), "{d:?}");
    }

    #[test]
    fn lumped_disturbance_closes_the_nominal_model() {
        // ν̇_true = f^n + b^n τ + D exactly (docs/model.md §7).
        let nominal = VehicleParams::default();
        let plant = Plant::new(
            nominal.scaled(&TrueFactors::default()),
            ExternalDisturbance::default(),
        );
        let s = State {
            u: 0.9,
            v: 0.1,
            w: -0.05,
            q: 0.1,
            r: 0.2,
            theta: -0.1,
            ..State::default()
        };
        let c = Command {
            tau_u: 300.0,
            tau_q: -20.0,
            tau_r: 40.0,
        };
        let t = 7.5;
        let d = plant.lumped_disturbance(&nominal, t, &s, &c, &c);
        let acc = plant.params().accelerations(
            &s.nu(),
            s.theta.sin(),
            &c.per_channel(),
            &plant.external_disturbance(t),
        );
        let f = nominal.drift(&s.nu(), s.theta.sin());
        let b = nominal.input_gain();
        let tau = c.per_channel();
        for i in 0..5 {
            assert!((f[i] + b[i] * tau[i] + d[i] - acc[i]).abs() < 1e-14);
        }
    }

    /// The nominal vehicle without disturbance in a constant horizontal
    /// current of `speed` flowing towards `direction`.
    fn in_current(speed: f64, direction: f64) -> Plant {
        calm_plant(VehicleParams::default()).with_current(OceanCurrent {
            speed: crate::current::SlowVariation::constant(speed),
            direction: crate::current::SlowVariation::constant(direction),
            ..OceanCurrent::default()
        })
    }

    #[test]
    fn an_unpowered_vehicle_drifts_with_a_constant_current() {
        // Heading north, water flowing east at 0.3 m/s, no thrust: the
        // relative velocity decays, so the ground velocity tends to the
        // current (sway v → 0.3 m/s, y grows at 0.3 m/s, x stays).
        let plant = in_current(0.3, core::f64::consts::FRAC_PI_2);
        let s = simulate(&plant, State::default(), Command::default(), 120.0);
        assert!(
            (s.v - 0.3).abs() < 1e-6 && s.u.abs() < 1e-9,
            "ν = {:?}",
            s.nu()
        );
        assert!(
            s.x.abs() < 1e-9 && s.y > 0.3 * 120.0 - 5.0,
            "p = {:?}",
            s.position()
        );
        assert!(
            s.psi.abs() < 1e-9 && s.theta.abs() < 1e-9,
            "no turning moment once ν_r = 0"
        );
    }

    #[test]
    fn a_vehicle_holding_station_in_a_current_sees_it_as_relative_flow() {
        // Ground velocity zero in a 0.5 m/s head current (flowing south):
        // ν_r = (0.5, 0, 0), so drag d11·0.5 + du2·0.25 pushes it back: u̇ < 0.
        let plant = in_current(0.5, core::f64::consts::PI);
        let p = *plant.params();
        let s = State::default();
        let acc = plant.accelerations(
            0.0,
            &s,
            &Attitude::of(0.0, 0.0),
            &Command::default(),
            &[0.0; 5],
        );
        let expect = -(p.d11 * 0.5 + p.du2 * 0.25) / p.m11;
        assert!((acc[0] - expect).abs() < 1e-12, "{} vs {expect}", acc[0]);
        assert!(acc[1].abs() < 1e-12 && acc[2].abs() < 1e-12);
    }

    #[test]
    fn stage_attitude_agrees_with_direct_evaluation() {
        let (theta0, psi0) = (0.3, -2.9);
        let base = Attitude::of(theta0, psi0);
        let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON;
        for i in -20..=20 {
            let d = 0.06 * f64::from(i) / 20.0;
            let (theta, psi) = (theta0 + d, psi0 - 0.7 * d);
            let (got, want) = (
                stage_attitude(&base, (theta0, psi0), theta, psi),
                Attitude::of(theta, psi),
            );
            assert!(close(got.sin_theta, want.sin_theta), "sin θ at δ = {d}");
            assert!(close(got.cos_theta, want.cos_theta), "cos θ at δ = {d}");
            assert!(close(got.sin_psi, want.sin_psi), "sin ψ at δ = {d}");
            assert!(close(got.cos_psi, want.cos_psi), "cos ψ at δ = {d}");
        }
        // A large increment (or a NaN angle) is evaluated directly.
        assert_eq!(
            stage_attitude(&base, (theta0, psi0), 1.2, psi0),
            Attitude::of(1.2, psi0)
        );
        assert!(
            stage_attitude(&base, (theta0, psi0), f64::NAN, psi0)
                .sin_theta
                .is_nan()
        );
    }

    /// The plain form of one period: RK4 with every stage's attitude and
    /// τd evaluated directly.
    fn plain_step(plant: &Plant, k: u64, h: f64, n: u32, s: &State, c: &Command) -> State {
        let hp = h / f64::from(n);
        let mut x = *s;
        for i in 0..n {
            let t0 = k as f64 * h + f64::from(i) * hp;
            let next = crate::integrate::rk4_step(
                |tt, xx| {
                    let s = State::from_array(*xx);
                    let att = Attitude::of(s.theta, s.psi);
                    plant.derivatives(tt, &s, &att, c, &plant.external_disturbance(tt))
                },
                t0,
                &x.to_array(),
                hp,
            );
            x = State::from_array(next);
        }
        x
    }

    #[test]
    fn a_period_agrees_with_the_plain_form() {
        let nominal = VehicleParams::default();
        let mut plant = Plant::new(nominal, ExternalDisturbance::default());
        let c = Command {
            tau_u: 120.0,
            tau_q: 3.0,
            tau_r: -2.0,
        };
        for n in [1, 3] {
            plant.start(0.01, n);
            let mut fast = State::paper_initial();
            let mut plain = fast;
            let mut worst: f64 = 0.0;
            for k in 0..3000 {
                let step = plant.step(k, &fast, &c);
                let want = plain_step(&plant, k, 0.01, n, &plain, &c);
                let acc = plant.accelerations(
                    k as f64 * 0.01,
                    &fast,
                    &Attitude::of(fast.theta, fast.psi),
                    &c,
                    &plant.external_disturbance(k as f64 * 0.01),
                );
                for i in 0..5 {
                    assert!((step.accelerations[i] - acc[i]).abs() < 1e-12);
                }
                fast = step.next;
                plain = want;
                for (a, b) in fast.to_array().into_iter().zip(plain.to_array()) {
                    worst = worst.max((a - b).abs());
                }
            }
            assert!(worst < 1e-11, "n = {n}: worst |fast − plain| = {worst:e}");
        }
    }

    #[test]
    fn a_skipped_period_re_makes_the_disturbance_clock() {
        let mut plant = Plant::new(VehicleParams::default(), ExternalDisturbance::default());
        plant.start(0.01, 1);
        let s = State::paper_initial();
        let c = Command::default();
        let direct = plant.clone().step(500, &s, &c);
        let _ = plant.step(0, &s, &c);
        assert_eq!(plant.step(500, &s, &c), direct);
    }
}
