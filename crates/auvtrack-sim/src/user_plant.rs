//! A vehicle model of the user's own in the simulation loop: any state
//! vector whose names include the ten states the 5-DOF laws and the
//! metrics read (`x y z theta psi u v w q r`), driven by the body forces
//! τ = (τu, τq, τr) or by three inputs of its own ([`UserPlant::with_inputs`]:
//! an actuator-level controller's, [`auvtrack_core::Controller::plant_inputs`],
//! or the caller's, `StepInput::Inputs`), integrated with the loop's
//! classical RK4 (docs/model.md §15: the input held over the period,
//! `substeps` steps per period, the stage times t, t + h/2, t + h/2, t + h).
//!
//! The model itself is a [`VehicleDynamics`]: the right-hand side
//! ẋ = f(t, x, τ). Everything else of the scenario applies as to the
//! built-in plants: the reference, the sensors (on the ten-state
//! projection), the actuator models between the controller and τ, the
//! barrier, the metrics. The model's own disturbances and currents are its
//! business (the scenario's `[disturbance]` and `[current]` act on the
//! built-in plants only).

use auvtrack_core::integrate::rk4_step;
use auvtrack_core::{Actuation, Command, PlantInputs, PlantModel, PlantStep, State};

use crate::record::{PLAIN_COLUMN_NAME, plain_column_name, sample_columns};

/// Most states a user's model may have.
pub const MAX_STATES: usize = 64;

/// The right-hand side of a user's vehicle model.
pub trait VehicleDynamics: Send {
    /// ẋ = f(t, x, u): write the derivative of `state` at time `t` \[s\]
    /// under the held `inputs` (τu \[N\], τq, τr \[N·m\], or the model's own
    /// three) into `out` (as long as `state`). An error ends the run as
    /// non-finite; its text is the model's to keep.
    fn derivatives(
        &mut self,
        t: f64,
        state: &[f64],
        inputs: &[f64; 3],
        out: &mut [f64],
    ) -> Result<(), String>;
}

/// A state vector of a [`UserPlant`]: its first `len` entries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UserState {
    len: usize,
    values: [f64; MAX_STATES],
}

impl UserState {
    /// The state's values.
    pub fn values(&self) -> &[f64] {
        &self.values[..self.len]
    }
}

/// Why a user's model cannot be simulated.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum UserPlantError {
    /// More states than [`MAX_STATES`], or none.
    #[error("a vehicle model has 1 to {MAX_STATES} states: this one names {0}")]
    StateCount(usize),
    /// A state name given twice.
    #[error("the state `{0}` is named twice in state_names")]
    Repeated(String),
    /// One of the ten states the laws and metrics read is missing.
    #[error(
        "state_names must contain the ten states x y z theta psi u v w q r (the controllers, the sensors and the metrics read them): `{0}` is missing"
    )]
    Missing(&'static str),
    /// The initial state has the wrong length or a non-finite value.
    #[error("the initial state {0}")]
    Initial(String),
    /// A state name that cannot head a CSV column as written.
    #[error("the state `{0}` of state_names: {PLAIN_COLUMN_NAME}")]
    StateName(String),
    /// A state or input name is a column the loop records itself.
    #[error("`{0}` is a column the loop records itself (choose another name)")]
    LoopColumn(String),
    /// Not three input names, or a name given twice or also a state's.
    #[error("a model's own inputs are three distinct names, none a state's: {0}")]
    Inputs(String),
}

/// A [`PlantModel`] over a user's [`VehicleDynamics`].
pub struct UserPlant {
    dynamics: Box<dyn VehicleDynamics>,
    names: Vec<String>,
    /// Where each of the ten projected states is in the state vector, in
    /// the order of [`State::FIELDS`].
    ten: [usize; 10],
    /// Where u, v, w, q, r are (their derivatives are the accelerations).
    nu: [usize; 5],
    h: f64,
    substeps: u32,
    /// The names of the model's own inputs, when it takes them instead of τ.
    inputs: Option<[String; 3]>,
    /// Own inputs held for the next period, and those of the last one.
    held: Option<[f64; 3]>,
    last: [f64; 3],
    /// The first error of the model, with the time it was asked at.
    error: Option<(f64, String)>,
}

impl UserPlant {
    /// The plant of `dynamics` over the states `names` (each once; the ten
    /// of [`State::FIELDS`] among them).
    pub fn new(
        dynamics: Box<dyn VehicleDynamics>,
        names: Vec<String>,
    ) -> Result<Self, UserPlantError> {
        if names.is_empty() || names.len() > MAX_STATES {
            return Err(UserPlantError::StateCount(names.len()));
        }
        for (i, name) in names.iter().enumerate() {
            if !plain_column_name(name) {
                return Err(UserPlantError::StateName(name.clone()));
            }
            if names[..i].contains(name) {
                return Err(UserPlantError::Repeated(name.clone()));
            }
        }
        let mut ten = [0; 10];
        for (slot, field) in ten.iter_mut().zip(State::FIELDS) {
            *slot = names
                .iter()
                .position(|n| n == field)
                .ok_or(UserPlantError::Missing(field))?;
        }
        if let Some(name) = names.iter().find(|n| is_loop_column(n)) {
            return Err(UserPlantError::LoopColumn(name.clone()));
        }
        let nu = [ten[5], ten[6], ten[7], ten[8], ten[9]];
        Ok(Self {
            dynamics,
            names,
            ten,
            nu,
            h: 0.0,
            substeps: 1,
            inputs: None,
            held: None,
            last: [0.0; 3],
            error: None,
        })
    }

    /// The same model driven by three inputs of its own, named `names` (its
    /// recorded input columns), instead of τ: every period needs them, from
    /// an actuator-level controller or the caller ([`PlantModel::hold_inputs`]);
    /// the body forces it produces are not known to the loop (its τ columns
    /// and the observers' input are zero).
    pub fn with_inputs(self, names: Vec<String>) -> Result<Self, UserPlantError> {
        let three: [String; 3] = names
            .clone()
            .try_into()
            .map_err(|_| UserPlantError::Inputs(format!("{} names given", names.len())))?;
        for (i, name) in three.iter().enumerate() {
            if !plain_column_name(name) {
                return Err(UserPlantError::Inputs(format!(
                    "`{name}`: {PLAIN_COLUMN_NAME}"
                )));
            }
            if three[..i].contains(name) || self.names.contains(name) {
                return Err(UserPlantError::Inputs(format!(
                    "`{name}` is given twice or is a state's name"
                )));
            }
            if is_loop_column(name) {
                return Err(UserPlantError::LoopColumn(name.clone()));
            }
        }
        Ok(Self {
            inputs: Some(three),
            ..self
        })
    }

    /// Whether the model takes inputs of its own instead of τ.
    pub fn takes_own_inputs(&self) -> bool {
        self.inputs.is_some()
    }

    /// The state vector `values` (one per state name, finite).
    pub fn state(&self, values: &[f64]) -> Result<UserState, UserPlantError> {
        if values.len() != self.names.len() {
            return Err(UserPlantError::Initial(format!(
                "has {} values for {} states",
                values.len(),
                self.names.len()
            )));
        }
        if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(UserPlantError::Initial(format!(
                "holds {v} for `{}`: every value must be finite",
                self.names[i]
            )));
        }
        let mut state = UserState {
            len: values.len(),
            values: [0.0; MAX_STATES],
        };
        state.values[..values.len()].copy_from_slice(values);
        Ok(state)
    }

    /// The state vector with the ten projected states of `ten` and zero
    /// elsewhere (a scenario's `[initial]` table for a model of one's own).
    pub fn state_from(&self, ten: &State) -> UserState {
        let mut state = UserState {
            len: self.names.len(),
            values: [0.0; MAX_STATES],
        };
        for (&i, value) in self.ten.iter().zip(ten.to_array()) {
            state.values[i] = value;
        }
        state
    }

    /// The model's first error and the time it was asked at, if it failed.
    pub fn error(&self) -> Option<&(f64, String)> {
        self.error.as_ref()
    }

    /// f(t, x, u) on the full-size vector: NaN everywhere once the model
    /// failed (the loop then ends the run as non-finite).
    fn derivative(
        &mut self,
        t: f64,
        x: &[f64; MAX_STATES],
        inputs: &[f64; 3],
    ) -> [f64; MAX_STATES] {
        let n = self.names.len();
        let mut out = [0.0; MAX_STATES];
        if self.error.is_none() {
            if let Err(e) = self.dynamics.derivatives(t, &x[..n], inputs, &mut out[..n]) {
                self.error = Some((t, e));
            }
        }
        if self.error.is_some() {
            out[..n].fill(f64::NAN);
        }
        out
    }
}

impl PlantModel for UserPlant {
    type State = UserState;

    fn state_names(&self) -> Vec<String> {
        self.names.clone()
    }

    fn write_state(&self, state: &UserState, out: &mut [f64]) {
        out.copy_from_slice(state.values());
    }

    fn project(&self, state: &UserState) -> State {
        State::from_array(self.ten.map(|i| state.values[i]))
    }

    fn start(&mut self, h: f64, substeps: u32) {
        self.h = h;
        self.substeps = substeps.max(1);
        self.error = None;
    }

    fn step(&mut self, k: u64, state: &UserState, command: &Command) -> PlantStep<UserState> {
        let dt = self.h / f64::from(self.substeps);
        let t0 = k as f64 * self.h;
        let inputs = match (&self.inputs, self.held.take()) {
            (None, _) => command.to_array(),
            (Some(_), Some(held)) => held,
            (Some(names), None) => {
                if self.error.is_none() {
                    self.error = Some((
                        t0,
                        format!(
                            "no inputs ({}) were given for the period: a model with inputs of its own needs them every period, from an actuator-level controller or the caller",
                            names.join(", ")
                        ),
                    ));
                }
                [f64::NAN; 3]
            }
        };
        let start = self.derivative(t0, &state.values, &inputs);
        let accelerations = self.nu.map(|i| start[i]);
        let mut x = state.values;
        for j in 0..self.substeps {
            let t = t0 + f64::from(j) * dt;
            x = rk4_step(|t, x| self.derivative(t, x, &inputs), t, &x, dt);
        }
        PlantStep {
            next: UserState {
                len: state.len,
                values: x,
            },
            accelerations,
        }
    }

    /// A model with inputs of its own has its own input stage: the loop's
    /// τ does not reach it, and the forces it produces are not known.
    fn actuate(
        &mut self,
        _k: u64,
        _state: &UserState,
        _measured: &State,
        _command: &Command,
    ) -> Option<Actuation> {
        self.inputs.as_ref()?;
        // Recorded as this period's inputs (the loop writes them before
        // the step that uses them).
        self.last = self.held.unwrap_or([f64::NAN; 3]);
        Some(Actuation {
            limited: Command::default(),
            lagged: Command::default(),
            applied: Command::default(),
        })
    }

    fn input_names(&self) -> Vec<String> {
        self.inputs.as_ref().map_or_else(Vec::new, |n| n.to_vec())
    }

    fn write_input(&self, out: &mut [f64]) {
        if self.inputs.is_some() {
            out.copy_from_slice(&self.last);
        }
    }

    /// Takes the caller's or an actuator-level controller's inputs for the
    /// next period when the model has its own (not an offset: there is no
    /// allocation to add it to).
    fn hold_inputs(&mut self, inputs: PlantInputs) -> bool {
        match (&self.inputs, inputs) {
            (Some(_), PlantInputs::Replace(values)) => {
                self.held = Some(values);
                true
            }
            _ => false,
        }
    }
}

/// Whether `name` is a column the loop records itself.
fn is_loop_column(name: &str) -> bool {
    !State::FIELDS.contains(&name) && sample_columns(true).iter().any(|c| c.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ẋ = u, u̇ = τu / m: a point mass along x; the other states at rest.
    struct Mass(f64);

    impl VehicleDynamics for Mass {
        fn derivatives(
            &mut self,
            _t: f64,
            state: &[f64],
            inputs: &[f64; 3],
            out: &mut [f64],
        ) -> Result<(), String> {
            out.fill(0.0);
            out[0] = state[5];
            out[5] = inputs[0] / self.0;
            Ok(())
        }
    }

    fn names(extra: &[&str]) -> Vec<String> {
        State::FIELDS
            .iter()
            .chain(extra)
            .map(|s| s.to_string())
            .collect()
    }

    #[test]
    fn a_constant_force_moves_a_point_mass_as_x_equals_a_t_squared_over_two() {
        let mut plant = UserPlant::new(Box::new(Mass(2.0)), names(&["battery"])).unwrap();
        plant.start(0.1, 3);
        let tau = Command {
            tau_u: 4.0,
            tau_q: 0.0,
            tau_r: 0.0,
        };
        let mut state = plant.state(&[0.0; 11]).unwrap();
        for k in 0..10 {
            let step = plant.step(k, &state, &tau);
            assert_eq!(step.accelerations, [2.0, 0.0, 0.0, 0.0, 0.0]);
            state = step.next;
        }
        // RK4 is exact on a quadratic: x(1 s) = a t²/2 = 1 m, u = a t = 2 m/s.
        let s = plant.project(&state);
        assert!(
            (s.x - 1.0).abs() < 1e-12 && (s.u - 2.0).abs() < 1e-12,
            "{s:?}"
        );
        assert_eq!(state.values()[10], 0.0);
    }

    #[test]
    fn the_ten_states_are_found_by_name_in_any_order() {
        let mut shuffled = names(&["rpm"]);
        shuffled.reverse();
        let plant = UserPlant::new(Box::new(Mass(1.0)), shuffled).unwrap();
        let ten = State::from_array(core::array::from_fn(|i| i as f64 + 1.0));
        assert_eq!(plant.project(&plant.state_from(&ten)), ten);
    }

    #[test]
    fn bad_state_lists_and_initial_states_are_refused_by_name() {
        let missing: Vec<String> = names(&[]).into_iter().filter(|n| n != "q").collect();
        assert_eq!(
            UserPlant::new(Box::new(Mass(1.0)), missing).err(),
            Some(UserPlantError::Missing("q"))
        );
        assert_eq!(
            UserPlant::new(Box::new(Mass(1.0)), names(&["u"])).err(),
            Some(UserPlantError::Repeated("u".into()))
        );
        for bad in ["a,b", "", "a b", "a\"b"] {
            let err = UserPlant::new(Box::new(Mass(1.0)), names(&[bad])).err();
            assert_eq!(err, Some(UserPlantError::StateName(bad.into())));
            assert!(err.unwrap().to_string().contains("state_names"));
        }
        let many = names(&[])
            .into_iter()
            .chain((0..60).map(|i| format!("s{i}")))
            .collect();
        assert_eq!(
            UserPlant::new(Box::new(Mass(1.0)), many).err(),
            Some(UserPlantError::StateCount(70))
        );
        let plant = UserPlant::new(Box::new(Mass(1.0)), names(&[])).unwrap();
        assert!(plant.state(&[0.0; 9]).is_err());
        let mut nan = [0.0; 10];
        nan[4] = f64::NAN;
        let e = plant.state(&nan).unwrap_err().to_string();
        assert!(e.contains("`psi`"), "{e}");
    }

    #[test]
    fn a_model_with_its_own_inputs_integrates_the_held_ones_and_needs_them_every_period() {
        let own = || vec!["thrust".to_string(), "fin".into(), "rudder".into()];
        let mut plant = UserPlant::new(Box::new(Mass(2.0)), names(&[]))
            .unwrap()
            .with_inputs(own())
            .unwrap();
        assert_eq!(plant.input_names(), own());
        plant.start(0.1, 1);
        let state = plant.state(&[0.0; 10]).unwrap();
        let ignored = Command {
            tau_u: 1e6,
            ..Command::default()
        };
        assert!(!plant.hold_inputs(PlantInputs::Offset([1.0; 3])));
        assert!(plant.hold_inputs(PlantInputs::Replace([4.0, 0.0, 0.0])));
        let forces = plant
            .actuate(0, &state, &State::default(), &ignored)
            .unwrap();
        assert_eq!(forces.applied, Command::default());
        let mut recorded = [0.0; 3];
        plant.write_input(&mut recorded);
        assert_eq!(recorded, [4.0, 0.0, 0.0]);
        // τ does not reach the model: u̇ = 4 / 2 from the held thrust.
        let step = plant.step(0, &state, &ignored);
        assert_eq!(step.accelerations[0], 2.0);
        // A period without inputs ends the run, saying why.
        let next = plant.step(1, &step.next, &ignored);
        assert!(next.next.values().iter().all(|v| v.is_nan()));
        let (t, why) = plant.error().unwrap();
        assert!(*t == 0.1 && why.contains("thrust, fin, rudder"), "{why}");
    }

    #[test]
    fn input_and_state_names_may_not_clash_with_each_other_or_the_loops_columns() {
        let plant = || UserPlant::new(Box::new(Mass(1.0)), names(&["battery"])).unwrap();
        let three = |a: &str| vec![a.to_string(), "b".into(), "c".into()];
        assert!(matches!(
            plant().with_inputs(three("b")),
            Err(UserPlantError::Inputs(_))
        ));
        assert!(matches!(
            plant().with_inputs(three("battery")),
            Err(UserPlantError::Inputs(_))
        ));
        assert!(matches!(
            plant().with_inputs(vec!["a".into()]),
            Err(UserPlantError::Inputs(_))
        ));
        assert_eq!(
            plant().with_inputs(three("tau_u")).err(),
            Some(UserPlantError::LoopColumn("tau_u".into()))
        );
        assert_eq!(
            UserPlant::new(Box::new(Mass(1.0)), names(&["kb"])).err(),
            Some(UserPlantError::LoopColumn("kb".into()))
        );
    }

    #[test]
    fn a_failing_model_gives_non_finite_states_and_keeps_its_first_error() {
        struct Fails;
        impl VehicleDynamics for Fails {
            fn derivatives(
                &mut self,
                t: f64,
                _: &[f64],
                _: &[f64; 3],
                _: &mut [f64],
            ) -> Result<(), String> {
                Err(format!("no model at t = {t}"))
            }
        }
        let mut plant = UserPlant::new(Box::new(Fails), names(&[])).unwrap();
        plant.start(0.5, 1);
        let state = plant.state(&[0.0; 10]).unwrap();
        let step = plant.step(2, &state, &Command::default());
        assert!(step.next.values().iter().all(|v| v.is_nan()));
        assert_eq!(plant.error(), Some(&(1.0, "no model at t = 1".to_string())));
    }
}
