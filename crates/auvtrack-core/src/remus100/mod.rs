//! The REMUS 100 6-DOF vehicle (`docs/remus100.md`): a second plant for the
//! 5-DOF controllers, with roll free and unactuated, a propeller in rpm, a
//! tail rudder and stern planes in rad, each saturated and lagged.
//!
//! | item | `docs/remus100.md` | what |
//! |---|---|---|
//! | [`constants`] | §2–§3 | primary literals, derived constants, M and M⁻¹ |
//! | [`Remus100::derivatives`] | §4 | f(η, ν, u_actual, u_command, V_c, β_c) → (η̇, ν̇, u̇_actual) |
//! | [`Remus100::rk4_step`], [`step_input`] | §5 | RK4 with the command held and the actuator state clipped at each step start; the open-loop test command |
//! | [`Remus100::allocate`], [`Remus100::generalized_forces`] | §6 | (τu, τq, τr) → (δ_r, δ_s, n) at the measured speed, and back |
//! | [`Remus100::nominal_params`] | §7 | the controllers' nominal 5-DOF [`crate::VehicleParams`] |
//! | [`Remus100Plant`] | §10 | the vehicle as a [`crate::PlantModel`], allocation as its input stage |
//! | [`PathAutopilot`] | §11 | 3-D ALOS guidance with the PID pitch, integral-SMC heading and propeller-ramp autopilots |
//!
//! Conventions (§1): η = (x, y, z, φ, θ, ψ) NED with zyx Euler angles,
//! ν = (u, v, w, p, q, r) body frame, actuators (δ_r, δ_s, n) in
//! (rad, rad, rpm). Positive δ_r turns to starboard (r > 0); positive δ_s
//! pitches nose down and dives. Every evaluation works on plain `Copy`
//! arrays and never allocates.

mod allocation;
mod autopilot;
pub mod constants;
mod dynamics;
mod nominal;
mod plant;

pub use allocation::{ALLOCATED_RPM, ActuatorLagModel};
pub use autopilot::{PathAutopilot, PathAutopilotConfig, PitchGains};
pub use nominal::NOMINAL_CRUISE_SPEED;
pub use plant::{INPUT_NAMES, Remus100Plant};

pub use dynamics::{
    ActuatorForces, Derivatives, FlowSpeeds, Remus100, Remus100State, WaterCurrent, step_input,
};

#[cfg(test)]
// The test vectors are the specification's 17-digit values, kept verbatim.
#[allow(clippy::excessive_precision)]
mod tests;
