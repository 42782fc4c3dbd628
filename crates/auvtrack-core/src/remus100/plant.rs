//! REMUS 100 as a simulated vehicle of the loop (`docs/remus100.md` §10):
//! [`Remus100Plant`] implements [`PlantModel`] with the RK4 step of §5 and
//! the control allocation of §6 as the plant's own input stage.

use alloc::boxed::Box;
use alloc::string::{String, ToString};
use alloc::vec::Vec;

use super::allocation::ActuatorLagModel;
use super::autopilot::PathAutopilot;
use super::dynamics::{FlowSpeeds, Remus100, Remus100State, WaterCurrent};
use crate::current::OceanCurrent;
use crate::model::{Command, State};
use crate::plant::{Actuation, PlantInputs, PlantModel, PlantStep};
use crate::schedule::Schedule;

/// Names of [`Remus100Plant`]'s input vector, the commands (δ_r, δ_s, n)
/// held over a period \[rad, rad, rpm\].
pub const INPUT_NAMES: [&str; 3] = crate::columns::names(crate::columns::REMUS100_COMMANDED);

/// Where the plant's actuator commands come from.
#[derive(Clone, Debug, Default, PartialEq)]
enum InputSource {
    /// The 5-DOF command, allocated (§6).
    #[default]
    Allocation,
    /// An open-loop schedule.
    Schedule(Schedule<[f64; 3]>),
    /// The path-following autopilot (§11).
    Autopilot(Box<PathAutopilot>),
}

/// The REMUS 100 vehicle in an ocean current, integrated by
/// [`Remus100::rk4_step_at`] (command held, actuator states clipped at
/// each step start, the current evaluated at each RK4 stage time,
/// `docs/remus100.md` §5).
///
/// Its input stage ([`PlantModel::actuate`]) allocates the 5-DOF laws'
/// (τu, τq, τr) to (δ_r, δ_s, n) at the **measured** velocity the loop
/// hands it (`FlowSpeeds::from_velocity(u, v, w)` of the measurement, §6),
/// or, for an open-loop run ([`Self::open_loop`]), takes the commands from
/// a schedule, or, for a path-following run ([`Self::autopilot`]), from
/// the ALOS autopilot fed the measurement; the last two ignore the 5-DOF
/// command. The generalized forces it reports are those of the commands
/// (`limited`), of the commands through its model of the actuator lags
/// (`lagged`, §6.4) and of the actuator states at the period's start
/// (`applied`), all at the measured speed (§6.3). A caller may hold its own commands for a period instead,
/// or add an offset to the ones of its input stage ([`PlantModel::hold_inputs`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Remus100Plant {
    vehicle: Remus100,
    current: Box<OceanCurrent>,
    /// The current when it does not change in time.
    steady: Option<WaterCurrent>,
    h: f64,
    substeps: u32,
    input: InputSource,
    /// The caller's inputs for the next [`PlantModel::actuate`].
    held: Option<PlantInputs>,
    /// The commands of the last [`PlantModel::actuate`] and its sample.
    command: [f64; 3],
    prepared: Option<u64>,
    /// The model of the actuator lags fed the commands (§6.4), from the
    /// first [`PlantModel::actuate`] of a run.
    lag: Option<ActuatorLagModel>,
}

impl Remus100Plant {
    /// The vehicle in `current` (its horizontal speed and direction and its
    /// vertical part, each possibly varying in time), its inputs allocated
    /// from the 5-DOF command.
    pub fn new(current: OceanCurrent) -> Self {
        let steady = [&current.speed, &current.direction, &current.vertical]
            .iter()
            .all(|v| v.is_constant())
            .then(|| sample(&current, 0.0));
        Self {
            vehicle: Remus100::new(),
            current: Box::new(current),
            steady,
            substeps: 1,
            ..Self::default()
        }
    }

    /// Another torpedo vehicle (e.g. [`Remus100::with_params`]) in place
    /// of REMUS 100.
    pub fn with_vehicle(self, vehicle: Remus100) -> Self {
        Self { vehicle, ..self }
    }

    /// The same vehicle driven open loop: the commands (δ_r, δ_s, n) of
    /// `schedule` at each sample time k h (zero before its first row); the
    /// 5-DOF command is ignored.
    pub fn open_loop(self, schedule: Schedule<[f64; 3]>) -> Self {
        Self {
            input: InputSource::Schedule(schedule),
            ..self
        }
    }

    /// The same vehicle flown by the path-following `autopilot` (§11): its
    /// commands for the measured state each sample; the 5-DOF command is
    /// ignored.
    pub fn autopilot(self, autopilot: PathAutopilot) -> Self {
        Self {
            input: InputSource::Autopilot(Box::new(autopilot)),
            ..self
        }
    }

    /// Drive the vehicle open loop from now on with the commands
    /// (δ_r, δ_s, n) held until the next call: the schedule of
    /// [`Self::open_loop`] becomes this one row (a caller commanding the
    /// actuators period by period, e.g. a co-simulation master).
    pub fn hold(&mut self, commands: [f64; 3]) {
        self.input = InputSource::Schedule(Schedule::new(alloc::vec![(0.0, commands)]));
    }

    /// The vehicle model.
    pub fn vehicle(&self) -> &Remus100 {
        &self.vehicle
    }

    /// The current.
    pub fn current(&self) -> &OceanCurrent {
        &self.current
    }

    /// The current at time `t`.
    pub fn current_at(&self, t: f64) -> WaterCurrent {
        self.steady.unwrap_or_else(|| sample(&self.current, t))
    }

    /// The commands for sample `k` from `command` at the `measured` state,
    /// or the caller's held inputs.
    fn commands(&mut self, k: u64, measured: &State, command: &Command) -> ([f64; 3], FlowSpeeds) {
        let speeds = FlowSpeeds::from_velocity(measured.u, measured.v, measured.w);
        let (h, vehicle, input) = (self.h, &self.vehicle, &mut self.input);
        let mut own = || match input {
            InputSource::Schedule(s) => s.at(k as f64 * h).unwrap_or([0.0; 3]),
            InputSource::Allocation => vehicle.allocate(command, &speeds),
            InputSource::Autopilot(a) => a.step(measured, h),
        };
        let u = match self.held {
            None => own(),
            Some(PlantInputs::Replace(u)) => u,
            Some(PlantInputs::Offset(d)) => {
                let a = own();
                [a[0] + d[0], a[1] + d[1], a[2] + d[2]]
            }
        };
        (u, speeds)
    }
}

/// The current's speed, direction and vertical part and their rates at `t`.
fn sample(current: &OceanCurrent, t: f64) -> WaterCurrent {
    let (speed, speed_rate) = current.speed.evaluate(t);
    let (direction, direction_rate) = current.direction.evaluate(t);
    let (vertical, vertical_rate) = current.vertical.evaluate(t);
    WaterCurrent {
        speed,
        direction,
        vertical,
        speed_rate,
        direction_rate,
        vertical_rate,
    }
}

impl PlantModel for Remus100Plant {
    type State = Remus100State;

    fn state_names(&self) -> Vec<String> {
        Remus100State::FIELDS
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    fn write_state(&self, state: &Remus100State, out: &mut [f64]) {
        out.copy_from_slice(&state.to_array());
    }

    fn project(&self, state: &Remus100State) -> State {
        state.five_dof()
    }

    fn start(&mut self, h: f64, substeps: u32) {
        self.h = h;
        self.substeps = substeps.max(1);
        self.prepared = None;
        self.lag = None;
    }

    fn actuate(
        &mut self,
        k: u64,
        state: &Remus100State,
        measured: &State,
        command: &Command,
    ) -> Option<Actuation> {
        let (u, speeds) = self.commands(k, measured, command);
        self.held = None;
        self.command = u;
        self.prepared = Some(k);
        let h = self.h;
        let lag = self
            .lag
            .get_or_insert_with(|| ActuatorLagModel::new(&self.vehicle, h, &state.u_actual));
        let lagged = self.vehicle.generalized_forces(&lag.state(), &speeds);
        lag.advance(&self.vehicle, &u);
        Some(Actuation {
            limited: self.vehicle.generalized_forces(&u, &speeds),
            lagged,
            applied: self.vehicle.generalized_forces(&state.u_actual, &speeds),
        })
    }

    fn input_names(&self) -> Vec<String> {
        INPUT_NAMES.iter().map(|s| s.to_string()).collect()
    }

    fn write_input(&self, out: &mut [f64]) {
        out.copy_from_slice(&self.command);
    }

    fn hold_inputs(&mut self, inputs: PlantInputs) -> bool {
        self.held = Some(inputs);
        true
    }

    /// `substeps` RK4 steps over the period with the commands of this
    /// sample's [`PlantModel::actuate`] held; without one (a caller that
    /// skips the input stage) the commands are allocated at the true
    /// velocity. The accelerations are the five channels of ν̇ at the
    /// period's start.
    fn step(
        &mut self,
        k: u64,
        state: &Remus100State,
        command: &Command,
    ) -> PlantStep<Remus100State> {
        let u = if self.prepared == Some(k) {
            self.command
        } else {
            let (u, _) = self.commands(k, &state.five_dof(), command);
            self.command = u;
            u
        };
        self.held = None;
        self.prepared = None;
        let t = k as f64 * self.h;
        let accelerations = self
            .vehicle
            .state_derivative(state, &u, &self.current_at(t))
            .five_dof_nu_dot();
        let hp = self.h / f64::from(self.substeps);
        let mut x = *state;
        for i in 0..self.substeps {
            let ti = t + f64::from(i) * hp;
            x = self
                .vehicle
                .rk4_step_at(&x, &u, |tau| self.current_at(tau), ti, hp);
        }
        PlantStep {
            next: x,
            accelerations,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::remus100::step_input;
    use alloc::vec;

    #[test]
    fn an_open_loop_schedule_is_the_rk4_run_of_its_commands() {
        // The step input of docs/remus100.md §5 as schedule rows: the plant
        // run equals the direct RK4 run bit for bit.
        let deg = core::f64::consts::PI / 180.0;
        let rows = vec![
            (0.0, [5.0 * deg, -5.0 * deg, 1525.0]),
            (50.005, [5.0 * deg, 0.0, 1525.0]),
            (100.005, [0.0, 0.0, 1525.0]),
        ];
        let mut plant = Remus100Plant::new(OceanCurrent::default()).open_loop(Schedule::new(rows));
        plant.start(0.01, 1);
        let vehicle = Remus100::new();
        let (mut a, mut b) = (Remus100State::default(), Remus100State::default());
        for k in 0..12_000u64 {
            let t = k as f64 * 0.01;
            let measured = plant.project(&a);
            plant.actuate(k, &a, &measured, &Command::default());
            a = plant.step(k, &a, &Command::default()).next;
            b = vehicle.rk4_step(&b, &step_input(t), &WaterCurrent::default(), 0.01);
            assert_eq!(a, b, "k = {k}");
        }
    }

    /// Driven by commands inside the box, the lag model's actuator values
    /// follow the plant's RK4-integrated ones (the exact response e^(−h/T)
    /// against RK4's fourth-order series of it: 1e-7 relative per fin
    /// step, about 1e-6 of a fin's travel), so `lagged` and `applied` agree;
    /// at the first sample both are the initial actuator state's forces
    /// exactly.
    #[test]
    fn the_lagged_forces_follow_the_actuator_states() {
        let deg = core::f64::consts::PI / 180.0;
        let rows = vec![
            (0.0, [5.0 * deg, -10.0 * deg, 1200.0]),
            (2.0, [-12.0 * deg, 4.0 * deg, 800.0]),
        ];
        let mut plant = Remus100Plant::new(OceanCurrent::default()).open_loop(Schedule::new(rows));
        plant.start(0.01, 1);
        let mut x = Remus100State {
            nu: [1.5, 0.0, 0.0, 0.0, 0.0, 0.0],
            u_actual: [1.0 * deg, 0.0, 300.0],
            ..Remus100State::default()
        };
        for k in 0..600u64 {
            let measured = plant.project(&x);
            let a = plant
                .actuate(k, &x, &measured, &Command::default())
                .unwrap();
            if k == 0 {
                assert_eq!(a.lagged, a.applied);
            }
            for (lagged, applied) in [
                (a.lagged.tau_u, a.applied.tau_u),
                (a.lagged.tau_q, a.applied.tau_q),
                (a.lagged.tau_r, a.applied.tau_r),
            ] {
                // Relative, or absolute in N·m near a fin's zero crossing.
                assert!(
                    (lagged - applied).abs() <= 1e-5 * applied.abs().max(1.0),
                    "k = {k}: {lagged} vs {applied}"
                );
            }
            x = plant.step(k, &x, &Command::default()).next;
        }
    }

    #[test]
    fn the_input_stage_allocates_at_the_measured_speed() {
        let mut plant = Remus100Plant::new(OceanCurrent::default());
        plant.start(0.01, 1);
        let state = Remus100State {
            nu: [1.5, 0.0, 0.0, 0.0, 0.0, 0.0],
            u_actual: [0.05, 0.0, 1000.0],
            ..Remus100State::default()
        };
        let measured = State {
            u: 1.2,
            ..State::default()
        };
        let tau = Command {
            tau_u: 5.0,
            tau_q: 0.5,
            tau_r: -0.3,
        };
        let act = plant.actuate(0, &state, &measured, &tau).unwrap();
        let speeds = FlowSpeeds::from_velocity(1.2, 0.0, 0.0);
        let v = Remus100::new();
        let u = v.allocate(&tau, &speeds);
        let mut out = [0.0; 3];
        plant.write_input(&mut out);
        assert_eq!(out, u);
        // Inside the limits the allocated commands give the demand back.
        for (got, want) in [
            (act.limited.tau_u, tau.tau_u),
            (act.limited.tau_q, tau.tau_q),
            (act.limited.tau_r, tau.tau_r),
        ] {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        assert_eq!(act.applied, v.generalized_forces(&state.u_actual, &speeds));
        // The held command is the allocated one.
        let stepped = plant.step(0, &state, &tau).next;
        assert_eq!(
            stepped,
            v.rk4_step(&state, &u, &WaterCurrent::default(), 0.01)
        );
    }
}
