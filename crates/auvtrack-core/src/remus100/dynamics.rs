//! The REMUS 100 right-hand side f (`docs/remus100.md` §4) and its RK4 step
//! (§5).

use super::constants::{DerivedConstants, N_MAX, N_STRIP, RHO, TorpedoParams};
use crate::integrate::rk4_step;
use crate::invalid::InvalidParameter;
use crate::math::{atan2, exp, sin_cos, sqrt};
use crate::model::State;
use core::f64::consts::PI;

/// The ocean current at one instant (`docs/remus100.md` §4.1): horizontal
/// speed V_c \[m/s\] towards the direction β_c \[rad\] (from north,
/// positive towards east), the vertical current w_c \[m/s\] (positive
/// down, MSS's `w_c`, added to the body heave velocity), and the rates
/// V̇_c, β̇_c, ẇ_c of a current that changes in time (zero for a constant one).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WaterCurrent {
    /// Speed V_c \[m/s\].
    pub speed: f64,
    /// Direction β_c \[rad\].
    pub direction: f64,
    /// Vertical current w_c \[m/s\].
    pub vertical: f64,
    /// V̇_c \[m/s²\].
    pub speed_rate: f64,
    /// β̇_c \[rad/s\].
    pub direction_rate: f64,
    /// ẇ_c \[m/s²\].
    pub vertical_rate: f64,
}

impl WaterCurrent {
    /// The constant horizontal current of speed `speed` towards `direction`.
    pub const fn constant(speed: f64, direction: f64) -> Self {
        Self {
            speed,
            direction,
            vertical: 0.0,
            speed_rate: 0.0,
            direction_rate: 0.0,
            vertical_rate: 0.0,
        }
    }
}

/// The derivatives f returns: (η̇, ν̇, u̇_actual) in the layouts of
/// [`Remus100State`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Derivatives {
    /// η̇ = (ẋ, ẏ, ż, φ̇, θ̇, ψ̇).
    pub eta_dot: [f64; 6],
    /// ν̇ = (u̇, v̇, ẇ, ṗ, q̇, ṙ).
    pub nu_dot: [f64; 6],
    /// (δ̇_r, δ̇_s, ṅ) \[rad/s, rad/s, rpm/s\].
    pub u_actual_dot: [f64; 3],
}

impl Derivatives {
    /// The fifteen derivatives in the order of [`Remus100State::to_array`].
    pub fn to_array(&self) -> [f64; 15] {
        let mut x = [0.0; 15];
        x[..6].copy_from_slice(&self.eta_dot);
        x[6..12].copy_from_slice(&self.nu_dot);
        x[12..].copy_from_slice(&self.u_actual_dot);
        x
    }

    /// The accelerations of the five channels of the 5-DOF controllers,
    /// (u̇, v̇, ẇ, q̇, ṙ) (`docs/remus100.md` §10): ν̇ without ṗ, for the
    /// lumped disturbance D_i = ν̇_i − f_i^n − b_i^n τ_i.
    pub fn five_dof_nu_dot(&self) -> [f64; 5] {
        let [du, dv, dw, _, dq, dr] = self.nu_dot;
        [du, dv, dw, dq, dr]
    }
}

/// The REMUS 100 state (`docs/remus100.md` §1): η = (x, y, z, φ, θ, ψ) in
/// NED with zyx Euler angles (ψ unwrapped), ν = (u, v, w, p, q, r) in the
/// body frame (ground velocity), and the actuator states
/// (δ_r, δ_s, n) \[rad, rad, rpm\]. `Default` is at rest at the origin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Remus100State {
    /// η = (x, y, z, φ, θ, ψ) \[m, rad\].
    pub eta: [f64; 6],
    /// ν = (u, v, w, p, q, r) \[m/s, rad/s\].
    pub nu: [f64; 6],
    /// Actuator states (δ_r, δ_s, n) \[rad, rad, rpm\].
    pub u_actual: [f64; 3],
}

impl Remus100State {
    /// Names of the fifteen states in the order of [`Self::to_array`].
    pub const FIELDS: [&'static str; 15] = crate::columns::names(crate::columns::REMUS100_STATE);

    /// (η, ν, u_actual) as one array.
    pub fn to_array(&self) -> [f64; 15] {
        Derivatives {
            eta_dot: self.eta,
            nu_dot: self.nu,
            u_actual_dot: self.u_actual,
        }
        .to_array()
    }

    /// Build from an array in the order of [`Self::to_array`].
    pub fn from_array(x: &[f64; 15]) -> Self {
        let mut s = Self::default();
        s.eta.copy_from_slice(&x[..6]);
        s.nu.copy_from_slice(&x[6..12]);
        s.u_actual.copy_from_slice(&x[12..]);
        s
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }

    /// The ten states the 5-DOF controllers see (`docs/remus100.md` §10):
    /// (x, y, z, θ, ψ, u, v, w, q, r); roll φ, roll rate p and the actuator
    /// states are dropped.
    pub fn five_dof(&self) -> State {
        let [x, y, z, _, theta, psi] = self.eta;
        let [u, v, w, _, q, r] = self.nu;
        State {
            x,
            y,
            z,
            theta,
            psi,
            u,
            v,
            w,
            q,
            r,
        }
    }
}

/// Speeds that the force laws depend on (`docs/remus100.md` §4.2): the
/// ground speed U (propeller advance speed only) and the squared
/// horizontal- and vertical-plane flow speeds U_rh², U_rv² (fins).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlowSpeeds {
    /// U = |(u, v, w)| over ground \[m/s\].
    pub ground: f64,
    /// U_rh² = u_r² + v_r² \[m²/s²\].
    pub horizontal_sq: f64,
    /// U_rv² = u_r² + w_r² \[m²/s²\].
    pub vertical_sq: f64,
}

impl FlowSpeeds {
    /// The speeds of one linear velocity (u, v, w) taken as both ground and
    /// relative velocity: what a controller that measures the ground
    /// velocity and does not know the current uses (`docs/remus100.md` §6).
    pub fn from_velocity(u: f64, v: f64, w: f64) -> Self {
        Self {
            ground: sqrt(u * u + v * v + w * w),
            horizontal_sq: u * u + v * v,
            vertical_sq: u * u + w * w,
        }
    }
}

/// The actuator forces of `docs/remus100.md` §4.4 and §4.10 for saturated
/// actuator values.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ActuatorForces {
    /// Open-water propeller thrust X_prop \[N\] (enters surge as (1 − t) X_prop).
    pub thrust: f64,
    /// Propeller torque K_prop \[N·m\] (enters roll as K_prop/10).
    pub torque: f64,
    /// Rudder "drag" X_r \[N\].
    pub x_r: f64,
    /// Stern-plane "drag" X_s \[N\].
    pub x_s: f64,
    /// Rudder side force Y_r \[N\].
    pub y_r: f64,
    /// Stern-plane vertical force Z_s \[N\].
    pub z_s: f64,
}

/// The REMUS 100 vehicle of `docs/remus100.md`: its derived constants,
/// the right-hand side f and the RK4 step. Built once ([`Remus100::new`]),
/// then read only; no evaluation allocates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Remus100 {
    c: DerivedConstants,
}

/// Clip `x` to [−`limit`, `limit`] (NaN stays NaN).
#[inline]
fn clip(x: f64, limit: f64) -> f64 {
    x.clamp(-limit, limit)
}

impl Remus100 {
    /// The vehicle with the constants of `docs/remus100.md` §2–§3.
    pub fn new() -> Self {
        Self {
            c: DerivedConstants::new(),
        }
    }

    /// A torpedo AUV of the physical parameters `params`
    /// (`docs/remus100.md` §2.1), refused with the key named when they
    /// break a rule of [`TorpedoParams::validate`].
    pub fn with_params(params: &TorpedoParams) -> Result<Self, InvalidParameter> {
        params.validate()?;
        Ok(Self::of(params))
    }

    /// The vehicle of `params` without checking them (for parameters
    /// validated already; invalid ones give non-finite constants).
    pub fn of(params: &TorpedoParams) -> Self {
        Self {
            c: DerivedConstants::of(params),
        }
    }

    /// Its physical parameters.
    pub fn params(&self) -> &TorpedoParams {
        &self.c.params
    }

    /// Its derived constants.
    pub fn constants(&self) -> &DerivedConstants {
        &self.c
    }

    /// Amplitude saturation of the actuator states (`docs/remus100.md`
    /// §4.3): each clipped to its box, ±`fin_limit` for the fins and
    /// ±`rpm_limit` for the propeller (REMUS 100: ±15°, ±1525 rpm).
    #[inline]
    pub fn saturate(&self, u_actual: &[f64; 3]) -> [f64; 3] {
        let p = &self.c.params;
        [
            clip(u_actual[0], p.fin_limit),
            clip(u_actual[1], p.fin_limit),
            clip(u_actual[2], p.rpm_limit),
        ]
    }

    /// Propeller thrust X_prop and torque K_prop at `n` rpm (already
    /// saturated) and ground speed `ground_speed` (`docs/remus100.md` §4.4).
    #[inline]
    pub fn propeller(&self, n: f64, ground_speed: f64) -> (f64, f64) {
        let p = &self.c.params;
        let d_prop = p.prop_diameter;
        let n_s = n / 60.0;
        let rho_d4 = RHO * d_prop * d_prop * d_prop * d_prop;
        let rho_d5 = rho_d4 * d_prop;
        if n_s > 0.0 {
            let v_a = p.wake_factor * ground_speed;
            let advance = v_a / d_prop * n_s.abs();
            (
                rho_d4 * (p.kt_0 * n_s.abs() * n_s + (p.kt_max - p.kt_0) / p.ja_max * advance),
                rho_d5 * (p.kq_0 * n_s.abs() * n_s + (p.kq_max - p.kq_0) / p.ja_max * advance),
            )
        } else {
            // Reverse branch, n = 0 included: no advance-speed term.
            (
                rho_d4 * p.kt_0 * n_s.abs() * n_s,
                rho_d5 * p.kq_0 * n_s.abs() * n_s,
            )
        }
    }

    /// The forces of the saturated actuator values `sat` = (δ_r, δ_s, n) at
    /// `speeds` (`docs/remus100.md` §4.4, §4.10).
    #[inline]
    pub fn actuator_forces(&self, sat: &[f64; 3], speeds: &FlowSpeeds) -> ActuatorForces {
        let [delta_r, delta_s, n] = *sat;
        let (thrust, torque) = self.propeller(n, speeds.ground);
        let rudder = self.c.k_r * speeds.horizontal_sq;
        let stern = self.c.k_s * speeds.vertical_sq;
        ActuatorForces {
            thrust,
            torque,
            x_r: -rudder * delta_r * delta_r,
            x_s: -stern * delta_s * delta_s,
            y_r: -rudder * delta_r,
            z_s: -stern * delta_s,
        }
    }

    /// The control vector τ = (X, Y, Z, K, M, N) of these actuator forces
    /// (`docs/remus100.md` §4.10).
    #[inline]
    pub fn control_vector(&self, f: &ActuatorForces) -> [f64; 6] {
        [
            (1.0 - self.c.params.thrust_deduction) * f.thrust + f.x_r + f.x_s,
            f.y_r,
            f.z_s,
            f.torque / 10.0,
            -self.c.x_fin * f.z_s,
            self.c.x_fin * f.y_r,
        ]
    }

    /// (C_RB(ν_r) + C_A(ν_r)) ν_r with the eight zeroed C_A entries
    /// (`docs/remus100.md` §4.5).
    #[inline]
    fn coriolis(&self, nu_r: &[f64; 6]) -> [f64; 6] {
        let c = &self.c;
        let [u, v, w, p, q, r] = *nu_r;
        let (m, zg) = (c.m, c.params.z_g);
        let mzg = m * zg;
        // C_RB ν = [ω × p1; v × p1 + ω × p2] with [p1; p2] = M_RB ν.
        let p1 = [m * (u + zg * q), m * (v - zg * p), m * w];
        let p2 = [
            (c.i_x + mzg * zg) * p - mzg * v,
            (c.i_y + mzg * zg) * q + mzg * u,
            c.i_y * r,
        ];
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let top = cross([p, q, r], p1);
        let b1 = cross([u, v, w], p1);
        let b2 = cross([p, q, r], p2);
        // The A11 terms are among the zeroed entries.
        let [_, a22, a33, a44, a55, a66] = c.added_mass;
        [
            top[0],
            top[1] - a33 * w * p,
            top[2] + a22 * v * p,
            b1[0] + b2[0] + (a33 - a22) * v * w + (a66 - a55) * q * r,
            b1[1] + b2[1] + (a44 - a66) * p * r,
            b1[2] + b2[2] + (a55 - a44) * p * q,
        ]
    }

    /// D(U_r) ν_r (`docs/remus100.md` §4.6): the exp(−3 U_r) fade on surge
    /// and sway only.
    #[inline]
    fn damping(&self, nu_r: &[f64; 6], u_rel: f64) -> [f64; 6] {
        let c = &self.c;
        let fade = exp(-3.0 * u_rel);
        [
            c.d11_0 * fade * nu_r[0],
            c.d22_0 * fade * nu_r[1],
            c.d33 * nu_r[2],
            c.d44 * nu_r[3],
            c.d55 * nu_r[4],
            c.d66 * nu_r[5],
        ]
    }

    /// Hull lift and drag (X, Z) at angle of attack `alpha` and flow speed
    /// `u_rel` (`docs/remus100.md` §4.7).
    #[inline]
    fn hull_lift_drag(&self, alpha: f64, u_rel: f64) -> (f64, f64) {
        let c = &self.c;
        let cl = c.cl_alpha * alpha;
        let cd = c.cd_0 + cl * cl / c.induced_drag_denominator;
        let pressure = 0.5 * RHO * u_rel * u_rel * c.s;
        let (f_d, f_l) = (pressure * cd, pressure * cl);
        let (sa, ca) = sin_cos(alpha);
        (-ca * f_d + sa * f_l, -sa * f_d - ca * f_l)
    }

    /// Cross-flow drag (Y, N) from the 21-point strip rule
    /// (`docs/remus100.md` §4.8).
    #[inline]
    pub fn cross_flow(&self, v_r: f64, r: f64) -> (f64, f64) {
        let c = &self.c;
        let (mut y, mut n) = (0.0, 0.0);
        let mut x = -c.params.length / 2.0;
        for _ in 0..=N_STRIP {
            let flow = v_r + x * r;
            let u_cf = flow.abs() * flow;
            y -= c.crossflow_factor * u_cf;
            n -= c.crossflow_factor * x * u_cf;
            x += c.dx;
        }
        (y, n)
    }

    /// The right-hand side f of `docs/remus100.md` §4 in the constant
    /// horizontal current of speed `v_c` toward direction `beta_c`
    /// ([`Self::derivatives_in`] with [`WaterCurrent::constant`]).
    pub fn derivatives(
        &self,
        eta: &[f64; 6],
        nu: &[f64; 6],
        u_actual: &[f64; 3],
        u_command: &[f64; 3],
        v_c: f64,
        beta_c: f64,
    ) -> Derivatives {
        self.derivatives_in(
            eta,
            nu,
            u_actual,
            u_command,
            &WaterCurrent::constant(v_c, beta_c),
        )
    }

    /// The right-hand side f of `docs/remus100.md` §4, evaluated in the
    /// order of §4: `eta` = (x, y, z, φ, θ, ψ), `nu` = (u, v, w, p, q, r),
    /// `u_actual` = (δ_r, δ_s, n) the actuator states, `u_command` the
    /// commands in the same layout, in the `current` of this instant.
    pub fn derivatives_in(
        &self,
        eta: &[f64; 6],
        nu: &[f64; 6],
        u_actual: &[f64; 3],
        u_command: &[f64; 3],
        current: &WaterCurrent,
    ) -> Derivatives {
        let c = &self.c;
        let [_, _, _, phi, theta, psi] = *eta;
        let [u, v, w, p, q, r] = *nu;

        // 1. Current in the body frame, horizontal part by yaw only, w_c
        // on heave (§4.1); its derivative with r for ψ̇ and the current's
        // own rates.
        let v_c = current.speed;
        let (s_rel, c_rel) = sin_cos(current.direction - psi);
        let (u_c, v_cb) = (v_c * c_rel, v_c * s_rel);
        let nu_r = [u - u_c, v - v_cb, w - current.vertical, p, q, r];
        let (dv, db) = (current.speed_rate, current.direction_rate);
        let dnu_c = [
            r * v_cb + (dv * c_rel - v_cb * db),
            -r * u_c + (dv * s_rel + u_c * db),
            current.vertical_rate,
        ];

        // 2. Speeds and angle of attack (§4.2).
        let [u_r, v_r, w_r, ..] = nu_r;
        let alpha = atan2(w_r, u_r);
        let speeds = FlowSpeeds {
            ground: sqrt(u * u + v * v + w * w),
            horizontal_sq: u_r * u_r + v_r * v_r,
            vertical_sq: u_r * u_r + w_r * w_r,
        };
        let u_rel = sqrt(u_r * u_r + v_r * v_r + w_r * w_r);

        // 3. Saturated actuator states (§4.3), used from here on.
        let sat = self.saturate(u_actual);

        // 4–10. Forces (§4.4–§4.10).
        let tau = self.control_vector(&self.actuator_forces(&sat, &speeds));
        let cor = self.coriolis(&nu_r);
        let damp = self.damping(&nu_r, u_rel);
        let (x_ld, z_ld) = self.hull_lift_drag(alpha, u_rel);
        let (y_cf, n_cf) = self.cross_flow(v_r, r);
        let (sphi, cphi) = sin_cos(phi);
        let (sth, cth) = sin_cos(theta);
        let g = [0.0, 0.0, 0.0, c.z_g_w * cth * sphi, c.z_g_w * sth, 0.0];
        let hydro = [x_ld, y_cf, z_ld, 0.0, 0.0, n_cf];

        // 11. ν̇ = Dν_c + M⁻¹ (τ + τ_LD + τ_CF − (C + D) ν_r − g) (§4.11).
        let rhs: [f64; 6] = core::array::from_fn(|i| tau[i] + hydro[i] - (cor[i] + damp[i]) - g[i]);
        let mi = &c.mass_inv;
        let nu_dot = [
            dnu_c[0] + mi[0][0] * rhs[0] + mi[0][4] * rhs[4],
            dnu_c[1] + mi[1][1] * rhs[1] + mi[1][3] * rhs[3],
            dnu_c[2] + mi[2][2] * rhs[2],
            mi[3][1] * rhs[1] + mi[3][3] * rhs[3],
            mi[4][0] * rhs[0] + mi[4][4] * rhs[4],
            mi[5][5] * rhs[5],
        ];

        // 12. Actuator lags, driven by the saturated states (§4.12).
        let u_actual_dot = [
            (u_command[0] - sat[0]) / c.params.fin_time_constant,
            (u_command[1] - sat[1]) / c.params.fin_time_constant,
            (u_command[2] - sat[2]) / c.params.rpm_time_constant,
        ];

        // 13. Kinematics with the ground velocity ν (§4.13).
        let (spsi, cpsi) = sin_cos(psi);
        let eta_dot = [
            cpsi * cth * u
                + (-spsi * cphi + cpsi * sth * sphi) * v
                + (spsi * sphi + cpsi * cphi * sth) * w,
            spsi * cth * u
                + (cpsi * cphi + sphi * sth * spsi) * v
                + (-cpsi * sphi + sth * spsi * cphi) * w,
            -sth * u + cth * sphi * v + cth * cphi * w,
            p + sphi * sth / cth * q + cphi * sth / cth * r,
            cphi * q - sphi * r,
            sphi / cth * q + cphi / cth * r,
        ];
        Derivatives {
            eta_dot,
            nu_dot,
            u_actual_dot,
        }
    }

    /// f on a [`Remus100State`] with the command held.
    #[inline]
    pub fn state_derivative(
        &self,
        state: &Remus100State,
        u_command: &[f64; 3],
        current: &WaterCurrent,
    ) -> Derivatives {
        self.derivatives_in(&state.eta, &state.nu, &state.u_actual, u_command, current)
    }

    /// One RK4 step of length `h` with `u_command` held over the step, the
    /// actuator states clipped to their box first (`docs/remus100.md` §5).
    /// The returned actuator states are clipped to the box too, so they are
    /// those of the real actuator (a fin or a propeller cannot pass its
    /// stop): the step's end value lies beyond the limit only inside the
    /// step (by up to about h·|command − limit|/T), and since the next step
    /// clipped it anyway the trajectory is the same as without the final
    /// clip.
    pub fn rk4_step(
        &self,
        state: &Remus100State,
        u_command: &[f64; 3],
        current: &WaterCurrent,
        h: f64,
    ) -> Remus100State {
        self.rk4_step_at(state, u_command, |_| *current, 0.0, h)
    }

    /// [`Self::rk4_step`] from time `t` in a current that changes in time:
    /// `current_at(τ)` is evaluated at each RK4 stage time τ.
    pub fn rk4_step_at(
        &self,
        state: &Remus100State,
        u_command: &[f64; 3],
        current_at: impl Fn(f64) -> WaterCurrent,
        t: f64,
        h: f64,
    ) -> Remus100State {
        let start = Remus100State {
            u_actual: self.saturate(&state.u_actual),
            ..*state
        };
        let x = rk4_step(
            |tau, x: &[f64; 15]| {
                self.state_derivative(&Remus100State::from_array(x), u_command, &current_at(tau))
                    .to_array()
            },
            t,
            &start.to_array(),
            h,
        );
        let mut next = Remus100State::from_array(&x);
        next.u_actual = self.saturate(&next.u_actual);
        next
    }
}

/// The open-loop test command of `docs/remus100.md` §5: rudder 5°, stern
/// plane −5°, 1525 rpm; the stern command becomes 0 for t > 50 s and the
/// rudder command for t > 100 s (strict inequalities at the sample times).
pub fn step_input(t: f64) -> [f64; 3] {
    let deg = PI / 180.0;
    let delta_r = if t > 100.0 { 0.0 } else { 5.0 * deg };
    let delta_s = if t > 50.0 { 0.0 } else { -5.0 * deg };
    [delta_r, delta_s, N_MAX]
}
