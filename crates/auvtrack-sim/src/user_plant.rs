//! A vehicle model of the user's own in the simulation loop: any state
//! vector whose names include the ten states the 5-DOF laws and the
//! metrics read (`x y z theta psi u v w q r`), driven by the body forces
//! τ = (τu, τq, τr) and integrated with the loop's classical RK4
//! (docs/model.md §15: the input held over the period, `substeps` steps
//! per period, the stage times t, t + h/2, t + h/2, t + h).
//!
//! The model itself is a [`VehicleDynamics`]: the right-hand side
//! ẋ = f(t, x, τ). Everything else of the scenario applies as to the
//! built-in plants: the reference, the sensors (on the ten-state
//! projection), the actuator models between the controller and τ, the
//! barrier, the metrics. The model's own disturbances and currents are its
//! business (the scenario's `[disturbance]` and `[current]` act on the
//! built-in plants only).

use auvtrack_core::integrate::rk4_step;
use auvtrack_core::{Command, PlantModel, PlantStep, State};

/// Most states a user's model may have.
pub const MAX_STATES: usize = 64;

/// The right-hand side of a user's vehicle model.
pub trait VehicleDynamics: Send {
    /// ẋ = f(t, x, τ): write the derivative of `state` at time `t` \[s\]
    /// under the body forces `tau` into `out` (as long as `state`). An
    /// error ends the run as non-finite; its text is the model's to keep.
    fn derivatives(
        &mut self,
        t: f64,
        state: &[f64],
        tau: &Command,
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
        let nu = [ten[5], ten[6], ten[7], ten[8], ten[9]];
        Ok(Self {
            dynamics,
            names,
            ten,
            nu,
            h: 0.0,
            substeps: 1,
            error: None,
        })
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

    /// f(t, x, τ) on the full-size vector: NaN everywhere once the model
    /// failed (the loop then ends the run as non-finite).
    fn derivative(&mut self, t: f64, x: &[f64; MAX_STATES], tau: &Command) -> [f64; MAX_STATES] {
        let n = self.names.len();
        let mut out = [0.0; MAX_STATES];
        if self.error.is_none() {
            if let Err(e) = self.dynamics.derivatives(t, &x[..n], tau, &mut out[..n]) {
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
        let start = self.derivative(t0, &state.values, command);
        let accelerations = self.nu.map(|i| start[i]);
        let mut x = state.values;
        for j in 0..self.substeps {
            let t = t0 + f64::from(j) * dt;
            x = rk4_step(|t, x| self.derivative(t, x, command), t, &x, dt);
        }
        PlantStep {
            next: UserState {
                len: state.len,
                values: x,
            },
            accelerations,
        }
    }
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
            tau: &Command,
            out: &mut [f64],
        ) -> Result<(), String> {
            out.fill(0.0);
            out[0] = state[5];
            out[5] = tau.tau_u / self.0;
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
    fn a_failing_model_gives_non_finite_states_and_keeps_its_first_error() {
        struct Fails;
        impl VehicleDynamics for Fails {
            fn derivatives(
                &mut self,
                t: f64,
                _: &[f64],
                _: &Command,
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
