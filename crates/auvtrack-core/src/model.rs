//! The 5-DOF underactuated vehicle (spec A, B, C.1).
//!
//! States η = (x, y, z, θ, ψ) in the North-East-Down earth frame and
//! ν = (u, v, w, q, r) in the body frame; roll is neglected. Only surge force
//! τu, pitch moment τq and yaw moment τr are actuated.

use crate::current::OceanCurrent;
use crate::disturbance::{CompiledDisturbance, ExternalDisturbance};
use crate::math::{cos, sin, small_angle_sin_cos};

/// The five dynamic (velocity) channels, in the order used by every
/// per-channel array of this crate: surge u, sway v, heave w, pitch rate q,
/// yaw rate r.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    /// Surge velocity u (actuated by τu).
    Surge,
    /// Sway velocity v (unactuated).
    Sway,
    /// Heave velocity w (unactuated).
    Heave,
    /// Pitch rate q (actuated by τq).
    Pitch,
    /// Yaw rate r (actuated by τr).
    Yaw,
}

impl Channel {
    /// All channels in array order.
    pub const ALL: [Channel; 5] = [
        Channel::Surge,
        Channel::Sway,
        Channel::Heave,
        Channel::Pitch,
        Channel::Yaw,
    ];

    /// Short name of the velocity state of this channel (`u`, `v`, `w`, `q`, `r`).
    pub const fn symbol(self) -> &'static str {
        match self {
            Channel::Surge => "u",
            Channel::Sway => "v",
            Channel::Heave => "w",
            Channel::Pitch => "q",
            Channel::Yaw => "r",
        }
    }
}

/// Declares a struct with one `f64` field per model coefficient, plus the
/// field names in order and conversion to/from an array, so that the nominal
/// parameters and the true-plant factors (spec B, C.1) share one list.
macro_rules! coefficient_struct {
    ($(#[$meta:meta])* $name:ident { $($(#[$fmeta:meta])* $field:ident = $default:expr),* $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
        #[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
        pub struct $name {
            $($(#[$fmeta])* pub $field: f64,)*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $($field: $default,)* }
            }
        }

        impl $name {
            /// Field names, in declaration order (also the scenario keys).
            pub const FIELDS: &'static [&'static str] = &[$(stringify!($field)),*];

            /// The coefficients as an array, in the order of [`Self::FIELDS`].
            pub fn to_array(&self) -> [f64; Self::FIELDS.len()] {
                [$(self.$field),*]
            }

            /// Build from an array in the order of [`Self::FIELDS`].
            pub fn from_array(a: [f64; Self::FIELDS.len()]) -> Self {
                let [$($field),*] = a;
                Self { $($field),* }
            }
        }
    };
}

coefficient_struct! {
    /// Vehicle coefficients of spec A.2; `Default` is the nominal table B
    /// (the Do–Pan-type benchmark set used as the project's "WL-II").
    VehicleParams {
        /// m − X_u̇ \[kg\]
        m11 = 215.0,
        /// m − Y_v̇ \[kg\]
        m22 = 265.0,
        /// m − Z_ẇ \[kg\]
        m33 = 265.0,
        /// I_y − M_q̇ \[kg·m²\]
        m55 = 80.0,
        /// I_z − N_ṙ \[kg·m²\]
        m66 = 80.0,
        /// −X_u, linear surge damping \[kg/s\]
        d11 = 70.0,
        /// −Y_v, linear sway damping \[kg/s\]
        d22 = 100.0,
        /// −Z_w, linear heave damping \[kg/s\]
        d33 = 100.0,
        /// −M_q, linear pitch damping \[kg·m²/s\]
        d55 = 50.0,
        /// −N_r, linear yaw damping \[kg·m²/s\]
        d66 = 50.0,
        /// −X_u|u|, quadratic surge damping \[kg/m\]
        du2 = 100.0,
        /// −Y_v|v|, quadratic sway damping \[kg/m\]
        dv2 = 200.0,
        /// −Z_w|w|, quadratic heave damping \[kg/m\]
        dw2 = 200.0,
        /// −M_q|q|, quadratic pitch damping \[kg·m²\]
        dq2 = 100.0,
        /// −N_r|r|, quadratic yaw damping \[kg·m²\]
        dr2 = 100.0,
        /// ρ g ∇ GM_L, pitch restoring coefficient \[N·m\]
        gm = 36.3,
    }
}

coefficient_struct! {
    /// Multiplicative factors turning the nominal model into the simulated
    /// "true" plant (spec C.1): p_true = factor × p_nominal. `Default` is the
    /// paper scenario's uncertainty (inertia +10/15 %, linear damping −20 %,
    /// quadratic damping +20 %, restoring −15 %).
    TrueFactors {
        /// factor on m11
        m11 = 1.10,
        /// factor on m22
        m22 = 1.15,
        /// factor on m33
        m33 = 1.15,
        /// factor on m55
        m55 = 1.10,
        /// factor on m66
        m66 = 1.10,
        /// factor on d11
        d11 = 0.80,
        /// factor on d22
        d22 = 0.80,
        /// factor on d33
        d33 = 0.80,
        /// factor on d55
        d55 = 0.80,
        /// factor on d66
        d66 = 0.80,
        /// factor on du2
        du2 = 1.20,
        /// factor on dv2
        dv2 = 1.20,
        /// factor on dw2
        dw2 = 1.20,
        /// factor on dq2
        dq2 = 1.20,
        /// factor on dr2
        dr2 = 1.20,
        /// factor on gm
        gm = 0.85,
    }
}

impl TrueFactors {
    /// All factors 1: the plant equals the nominal model.
    pub fn exact() -> Self {
        Self::from_array([1.0; Self::FIELDS.len()])
    }
}

impl VehicleParams {
    /// The perturbed plant p_true = factor × p_nominal (spec C.1).
    pub fn scaled(&self, factors: &TrueFactors) -> Self {
        let p = self.to_array();
        let f = factors.to_array();
        Self::from_array(core::array::from_fn(|i| p[i] * f[i]))
    }

    /// Diagonal inertia (m11, m22, m33, m55, m66) per channel.
    pub fn inertia(&self) -> [f64; 5] {
        [self.m11, self.m22, self.m33, self.m55, self.m66]
    }

    /// The reciprocal inertias, for the `_with` evaluations below.
    pub fn inverse_inertia(&self) -> InverseInertia {
        InverseInertia(self.inertia().map(|m| 1.0 / m))
    }

    /// Input gain b = (1/m11, 0, 0, 1/m55, 1/m66) per channel (spec A.2).
    pub fn input_gain(&self) -> [f64; 5] {
        self.inverse_inertia().input_gain()
    }

    /// The lumped disturbance (spec A.3) with respect to this (nominal)
    /// model, given the true accelerations `actual` at (ν, θ):
    /// D_i = actual_i − f_i^n(ν, θ) − b_i^n τ_i(`assumed`).
    pub fn lumped_residual(
        &self,
        nu: &[f64; 5],
        sin_theta: f64,
        actual: &[f64; 5],
        assumed: &Command,
    ) -> [f64; 5] {
        self.lumped_residual_with(nu, sin_theta, actual, assumed, &self.inverse_inertia())
    }

    /// [`Self::lumped_residual`] with this model's reciprocal inertias.
    pub fn lumped_residual_with(
        &self,
        nu: &[f64; 5],
        sin_theta: f64,
        actual: &[f64; 5],
        assumed: &Command,
        inverse: &InverseInertia,
    ) -> [f64; 5] {
        let f = self.drift_with(nu, sin_theta, inverse);
        let b = inverse.input_gain();
        let tau = assumed.per_channel();
        core::array::from_fn(|i| actual[i] - f[i] - b[i] * tau[i])
    }

    /// Drift f_i(ν, θ) of every channel (spec A.2): the acceleration without
    /// control and external disturbance.
    pub fn drift(&self, nu: &[f64; 5], theta: f64) -> [f64; 5] {
        self.drift_with(nu, sin(theta), &self.inverse_inertia())
    }

    /// [`Self::drift`] with sin θ (θ enters only through the restoring
    /// moment) and this model's reciprocal inertias already known.
    #[inline]
    pub fn drift_with(&self, nu: &[f64; 5], sin_theta: f64, inverse: &InverseInertia) -> [f64; 5] {
        let forces = self.drift_forces(nu, sin_theta);
        core::array::from_fn(|i| forces[i] * inverse.0[i])
    }

    /// m_i f_i(ν, θ): the Coriolis, damping and restoring forces and
    /// moments whose quotients by the inertias are the drift.
    #[inline]
    fn drift_forces(&self, nu: &[f64; 5], sin_theta: f64) -> [f64; 5] {
        let [u, v, w, q, r] = *nu;
        [
            self.m22 * v * r - self.m33 * w * q - self.d11 * u - self.du2 * u.abs() * u,
            -self.m11 * u * r - self.d22 * v - self.dv2 * v.abs() * v,
            self.m11 * u * q - self.d33 * w - self.dw2 * w.abs() * w,
            (self.m33 - self.m11) * u * w
                - self.d55 * q
                - self.dq2 * q.abs() * q
                - self.gm * sin_theta,
            (self.m11 - self.m22) * u * v - self.d66 * r - self.dr2 * r.abs() * r,
        ]
    }

    /// Accelerations ν̇ = f(ν, θ) + (τ + τd)/m per channel (spec A.2), with
    /// `tau` the generalized control force per channel (zero in sway/heave).
    pub fn accelerations(
        &self,
        nu: &[f64; 5],
        theta: f64,
        tau: &[f64; 5],
        tau_d: &[f64; 5],
    ) -> [f64; 5] {
        self.accelerations_with(nu, sin(theta), tau, tau_d, &self.inverse_inertia())
    }

    /// [`Self::accelerations`] with sin θ and this model's reciprocal
    /// inertias already known: (m f + τ + τd) · (1/m) per channel.
    #[inline]
    pub fn accelerations_with(
        &self,
        nu: &[f64; 5],
        sin_theta: f64,
        tau: &[f64; 5],
        tau_d: &[f64; 5],
        inverse: &InverseInertia,
    ) -> [f64; 5] {
        let forces = self.drift_forces(nu, sin_theta);
        core::array::from_fn(|i| (forces[i] + tau[i] + tau_d[i]) * inverse.0[i])
    }
}

/// The reciprocal inertias 1/m_i of a model, computed once
/// ([`VehicleParams::inverse_inertia`]) so that the accelerations, drift and
/// input gain evaluated every RK4 stage and every control step multiply
/// instead of divide: a division takes several times as long as a
/// multiplication, and the results agree to within an ulp.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InverseInertia([f64; 5]);

impl InverseInertia {
    /// Input gain b = (1/m11, 0, 0, 1/m55, 1/m66) per channel (spec A.2).
    #[inline]
    pub fn input_gain(&self) -> [f64; 5] {
        let m = &self.0;
        [m[0], 0.0, 0.0, m[3], m[4]]
    }
}

/// Full vehicle state (spec 1): position and attitude η, body velocities ν.
/// ψ is the continuous (unwrapped) yaw angle.
///
/// Deserialized (a scenario's `[initial]` table), the fields not given take
/// the values of [`State::paper_initial`], so writing one of them changes
/// only that one; `Default` is the zero state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(default = "State::paper_initial", deny_unknown_fields)
)]
pub struct State {
    /// North position \[m\]
    pub x: f64,
    /// East position \[m\]
    pub y: f64,
    /// Depth, positive down \[m\]
    pub z: f64,
    /// Pitch angle, positive nose up \[rad\]
    pub theta: f64,
    /// Yaw angle, unwrapped \[rad\]
    pub psi: f64,
    /// Surge velocity \[m/s\]
    pub u: f64,
    /// Sway velocity \[m/s\]
    pub v: f64,
    /// Heave velocity \[m/s\]
    pub w: f64,
    /// Pitch rate \[rad/s\]
    pub q: f64,
    /// Yaw rate \[rad/s\]
    pub r: f64,
}

impl State {
    /// Names of the ten states in array order.
    pub const FIELDS: [&'static str; 10] = ["x", "y", "z", "theta", "psi", "u", "v", "w", "q", "r"];

    /// The paper scenario's initial state (spec K): offset 1 m on each axis,
    /// level, heading north, 0.3 m/s surge.
    pub fn paper_initial() -> Self {
        Self {
            x: -1.0,
            y: 1.0,
            z: 1.0,
            u: 0.3,
            ..Self::default()
        }
    }

    /// Position p = (x, y, z).
    pub fn position(&self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }

    /// Body velocities ν = (u, v, w, q, r).
    pub fn nu(&self) -> [f64; 5] {
        [self.u, self.v, self.w, self.q, self.r]
    }

    /// The state as an array in the order of [`State::FIELDS`].
    pub fn to_array(&self) -> [f64; 10] {
        [
            self.x, self.y, self.z, self.theta, self.psi, self.u, self.v, self.w, self.q, self.r,
        ]
    }

    /// Build from an array in the order of [`State::FIELDS`].
    pub fn from_array(a: [f64; 10]) -> Self {
        let [x, y, z, theta, psi, u, v, w, q, r] = a;
        Self {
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

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|c| c.is_finite())
    }

    /// Earth-frame kinematics η̇ = (ẋ, ẏ, ż, θ̇, ψ̇) (spec A.1).
    pub fn kinematics(&self) -> [f64; 5] {
        self.kinematics_with(&Attitude::of(self.theta, self.psi))
    }

    /// [`Self::kinematics`] with the attitude's sines and cosines known.
    pub fn kinematics_with(&self, att: &Attitude) -> [f64; 5] {
        let [dx, dy, dz] = att.body_to_earth(&[self.u, self.v, self.w]);
        [dx, dy, dz, self.q, self.r / att.cos_theta]
    }
}

/// Sines and cosines of pitch and yaw (roll neglected), computed once and
/// shared by the kinematics, the rotations and the body-frame errors.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Attitude {
    /// sin θ
    pub sin_theta: f64,
    /// cos θ
    pub cos_theta: f64,
    /// sin ψ
    pub sin_psi: f64,
    /// cos ψ
    pub cos_psi: f64,
}

impl Attitude {
    /// The attitude (θ, ψ).
    #[inline]
    pub fn of(theta: f64, psi: f64) -> Self {
        Self {
            sin_theta: sin(theta),
            cos_theta: cos(theta),
            sin_psi: sin(psi),
            cos_psi: cos(psi),
        }
    }

    /// The attitude (θ, ψ), given this one is that of the nearby angles
    /// (θ₀, ψ₀) = `from`: by angle addition with the small-increment series
    /// of [`crate::math::small_angle_sin_cos`] when both increments are
    /// within [`crate::math::SMALL_ANGLE`] (the RK4 stages of one step),
    /// else as [`Self::of`]. The two agree to within an ulp or two.
    #[inline]
    pub fn near(&self, from: (f64, f64), theta: f64, psi: f64) -> Self {
        let (Some((sdt, cdt)), Some((sdp, cdp))) = (
            small_angle_sin_cos(theta - from.0),
            small_angle_sin_cos(psi - from.1),
        ) else {
            return Self::of(theta, psi);
        };
        Self {
            sin_theta: self.sin_theta * cdt + self.cos_theta * sdt,
            cos_theta: self.cos_theta * cdt - self.sin_theta * sdt,
            sin_psi: self.sin_psi * cdp + self.cos_psi * sdp,
            cos_psi: self.cos_psi * cdp - self.sin_psi * sdp,
        }
    }

    /// tan θ.
    #[inline]
    pub fn tan_theta(&self) -> f64 {
        self.sin_theta / self.cos_theta
    }

    /// R(θ, ψ) a: body coordinates to earth (spec A.1).
    #[inline]
    pub fn body_to_earth(&self, a: &[f64; 3]) -> [f64; 3] {
        let (st, ct, sp, cp) = (self.sin_theta, self.cos_theta, self.sin_psi, self.cos_psi);
        [
            cp * ct * a[0] - sp * a[1] + cp * st * a[2],
            sp * ct * a[0] + cp * a[1] + sp * st * a[2],
            -st * a[0] + ct * a[2],
        ]
    }

    /// Rᵀ(θ, ψ) a: earth coordinates to body.
    #[inline]
    pub fn earth_to_body(&self, a: &[f64; 3]) -> [f64; 3] {
        let (st, ct, sp, cp) = (self.sin_theta, self.cos_theta, self.sin_psi, self.cos_psi);
        [
            cp * ct * a[0] + sp * ct * a[1] - st * a[2],
            -sp * a[0] + cp * a[1],
            cp * st * a[0] + sp * st * a[1] + ct * a[2],
        ]
    }
}

/// Updates between exact evaluations of an [`AttitudeTrack`], which bounds
/// the rounding that chained angle additions accumulate (≈ 1e-14).
const TRACK_RESYNC: u64 = 64;

/// The attitude of a sequence of nearby angles (θ, ψ) — one vehicle's,
/// sample after sample — each from the previous by [`Attitude::near`] and
/// every 64th exactly by [`Attitude::of`]. Why: the plant and the
/// controller both need sin and cos of θ and ψ every step, and the angles
/// move by milliradians per step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeTrack {
    angles: (f64, f64),
    attitude: Attitude,
    updates: u64,
}

impl AttitudeTrack {
    /// Start at (θ, ψ), exactly.
    pub fn new(theta: f64, psi: f64) -> Self {
        Self {
            angles: (theta, psi),
            attitude: Attitude::of(theta, psi),
            updates: 0,
        }
    }

    /// The attitude of the current angles.
    pub fn attitude(&self) -> &Attitude {
        &self.attitude
    }

    /// Move to (θ, ψ) and return its attitude.
    #[inline]
    pub fn move_to(&mut self, theta: f64, psi: f64) -> Attitude {
        self.updates += 1;
        self.attitude = if self.updates % TRACK_RESYNC == 0 {
            Attitude::of(theta, psi)
        } else {
            self.attitude.near(self.angles, theta, psi)
        };
        self.angles = (theta, psi);
        self.attitude
    }
}

/// Control inputs: surge force τu \[N\], pitch moment τq and yaw moment τr \[N·m\].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command {
    /// Surge force τu \[N\]
    pub tau_u: f64,
    /// Pitch moment τq \[N·m\]
    pub tau_q: f64,
    /// Yaw moment τr \[N·m\]
    pub tau_r: f64,
}

impl Command {
    /// Generalized force per channel (τu, 0, 0, τq, τr): sway and heave are unactuated.
    pub fn per_channel(&self) -> [f64; 5] {
        [self.tau_u, 0.0, 0.0, self.tau_q, self.tau_r]
    }

    /// The three inputs as an array (τu, τq, τr).
    pub fn to_array(&self) -> [f64; 3] {
        [self.tau_u, self.tau_q, self.tau_r]
    }

    /// True when all three inputs are finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|c| c.is_finite())
    }
}

/// The simulated ("true") vehicle: its coefficients, the external
/// disturbance and the ocean current acting on it. Built once, then read
/// only (the disturbance is held in compiled form for speed).
#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    params: VehicleParams,
    disturbance: CompiledDisturbance,
    current: OceanCurrent,
    /// `current.is_zero()`, decided once (it is asked at every RK4 stage).
    still_water: bool,
    /// The true model's reciprocal inertias.
    inverse: InverseInertia,
}

impl Plant {
    /// A plant with these true coefficients and external disturbance, without ocean current.
    pub fn new(params: VehicleParams, disturbance: ExternalDisturbance) -> Self {
        Self {
            params,
            disturbance: CompiledDisturbance::new(&disturbance),
            current: OceanCurrent::default(),
            still_water: true,
            inverse: params.inverse_inertia(),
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

    /// External disturbance τd(t) (spec C.2).
    pub fn disturbance(&self) -> &ExternalDisturbance {
        self.disturbance.source()
    }

    /// The external disturbance in the compiled form the plant evaluates.
    pub fn compiled_disturbance(&self) -> &CompiledDisturbance {
        &self.disturbance
    }

    /// Ocean current.
    pub fn current(&self) -> &OceanCurrent {
        &self.current
    }

    /// τd(t) per channel.
    #[inline]
    pub fn external_disturbance(&self, t: f64) -> [f64; 5] {
        self.disturbance.evaluate(t)
    }

    /// True body accelerations ν̇ at time `t` with the input `command`
    /// (spec A.2; with a current, the relative-velocity form documented in
    /// [`crate::current`]).
    pub fn accelerations(&self, t: f64, state: &State, command: &Command) -> [f64; 5] {
        let att = Attitude::of(state.theta, state.psi);
        self.accelerations_with(t, state, &att, command, &self.external_disturbance(t))
    }

    /// [`Self::accelerations`] with the attitude and the external
    /// disturbance τd(t) already evaluated.
    pub fn accelerations_with(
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
            return self
                .params
                .accelerations_with(&nu, att.sin_theta, &tau, tau_d, &self.inverse);
        }
        let (vc, dvc) = self.current.earth_velocity(t);
        let nuc = att.earth_to_body(&vc);
        let relative = [nu[0] - nuc[0], nu[1] - nuc[1], nu[2] - nuc[2], nu[3], nu[4]];
        let rel_dot =
            self.params
                .accelerations_with(&relative, att.sin_theta, &tau, tau_d, &self.inverse);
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

    /// State derivative at time `t` with the control `command` held (spec A).
    pub fn derivatives(&self, t: f64, state: &State, command: &Command) -> [f64; 10] {
        let att = Attitude::of(state.theta, state.psi);
        self.derivatives_with(t, state, &att, command, &self.external_disturbance(t))
    }

    /// [`Self::derivatives`] with the attitude of `state` and τd(t) already
    /// evaluated (the integrator evaluates τd once per distinct stage time
    /// and the stage attitudes by [`Attitude::near`]).
    pub fn derivatives_with(
        &self,
        t: f64,
        state: &State,
        att: &Attitude,
        command: &Command,
        tau_d: &[f64; 5],
    ) -> [f64; 10] {
        let [a, b, c, d, e] = state.kinematics_with(att);
        let [f, g, h, i, j] = self.accelerations_with(t, state, att, command, tau_d);
        [a, b, c, d, e, f, g, h, i, j]
    }

    /// The lumped ("total") disturbance of spec A.3 with respect to the
    /// `nominal` model: D_i = ν̇_i(true) − f_i^n − b_i^n τ_i, evaluated at the
    /// given time, state and control.
    pub fn lumped_disturbance(
        &self,
        nominal: &VehicleParams,
        t: f64,
        state: &State,
        command: &Command,
    ) -> [f64; 5] {
        self.lumped_disturbance_assuming(nominal, t, state, command, command)
    }

    /// The lumped disturbance when the plant receives `applied` but the
    /// controller's model assumes `assumed` (actuator limits, lags and
    /// faults it does not know about then become part of D):
    /// D_i = ν̇_i(true, applied) − f_i^n − b_i^n τ_i(assumed).
    pub fn lumped_disturbance_assuming(
        &self,
        nominal: &VehicleParams,
        t: f64,
        state: &State,
        applied: &Command,
        assumed: &Command,
    ) -> [f64; 5] {
        self.lumped_disturbance_with(
            nominal,
            t,
            state,
            applied,
            assumed,
            &self.external_disturbance(t),
        )
    }

    /// [`Self::lumped_disturbance_assuming`] with τd(t) already evaluated.
    pub fn lumped_disturbance_with(
        &self,
        nominal: &VehicleParams,
        t: f64,
        state: &State,
        applied: &Command,
        assumed: &Command,
        tau_d: &[f64; 5],
    ) -> [f64; 5] {
        let att = Attitude::of(state.theta, state.psi);
        let actual = self.accelerations_with(t, state, &att, applied, tau_d);
        nominal.lumped_residual(&state.nu(), att.sin_theta, &actual, assumed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::rk4_step;

    fn calm_plant(params: VehicleParams) -> Plant {
        Plant::new(params, ExternalDisturbance::none())
    }

    #[test]
    fn attitude_track_stays_within_rounding_of_direct_evaluation() {
        let angles = |k: u32| {
            let t = f64::from(k) * 0.01;
            // Slow motion, with a jump (a large increment) at k = 500.
            let jump = if k >= 500 { 1.0 } else { 0.0 };
            (
                0.4 * (0.3 * t).sin() + jump,
                0.05 * t - 2.0 * (0.1 * t).cos(),
            )
        };
        let (t0, p0) = angles(0);
        let mut track = AttitudeTrack::new(t0, p0);
        let mut worst: f64 = 0.0;
        for k in 1..20_000 {
            let (theta, psi) = angles(k);
            let got = track.move_to(theta, psi);
            let want = Attitude::of(theta, psi);
            for (g, w) in [
                (got.sin_theta, want.sin_theta),
                (got.cos_theta, want.cos_theta),
                (got.sin_psi, want.sin_psi),
                (got.cos_psi, want.cos_psi),
            ] {
                worst = worst.max((g - w).abs());
            }
            assert_eq!(*track.attitude(), got);
        }
        assert!(worst < 1e-14, "worst deviation {worst:e}");
        assert!(worst > 0.0, "the angle-addition path was not exercised");
    }

    #[test]
    fn attitude_near_agrees_with_direct_evaluation() {
        let (theta0, psi0) = (0.3, -2.9);
        let base = Attitude::of(theta0, psi0);
        let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON;
        for i in -20..=20 {
            let d = 0.06 * f64::from(i) / 20.0;
            let (theta, psi) = (theta0 + d, psi0 - 0.7 * d);
            let (got, want) = (
                base.near((theta0, psi0), theta, psi),
                Attitude::of(theta, psi),
            );
            assert!(close(got.sin_theta, want.sin_theta), "sin θ at δ = {d}");
            assert!(close(got.cos_theta, want.cos_theta), "cos θ at δ = {d}");
            assert!(close(got.sin_psi, want.sin_psi), "sin ψ at δ = {d}");
            assert!(close(got.cos_psi, want.cos_psi), "cos ψ at δ = {d}");
        }
        // A large increment (or a NaN angle) is evaluated directly.
        assert_eq!(
            base.near((theta0, psi0), 1.2, psi0),
            Attitude::of(1.2, psi0)
        );
        assert!(base.near((theta0, psi0), f64::NAN, psi0).sin_theta.is_nan());
    }

    fn simulate(plant: &Plant, mut s: State, cmd: Command, seconds: f64) -> State {
        let h = 0.01;
        let n = (seconds / h).round() as usize;
        for k in 0..n {
            let t = k as f64 * h;
            let x = rk4_step(
                |t, x| plant.derivatives(t, &State::from_array(*x), &cmd),
                t,
                &s.to_array(),
                h,
            );
            s = State::from_array(x);
        }
        s
    }

    #[test]
    fn true_values_match_spec_c1() {
        let t = VehicleParams::default().scaled(&TrueFactors::default());
        let expect = [
            236.5, 304.75, 304.75, 88.0, 88.0, 56.0, 80.0, 80.0, 40.0, 40.0, 120.0, 240.0, 240.0,
            120.0, 120.0, 30.855,
        ];
        for (a, b) in t.to_array().iter().zip(expect) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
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
        let d = plant.lumped_disturbance(
            &p,
            3.0,
            &s,
            &Command {
                tau_u: 100.0,
                tau_q: 5.0,
                tau_r: -4.0,
            },
        );
        assert!(d.iter().all(|x| x.abs() < 1e-15), "{d:?}");
    }

    #[test]
    fn lumped_disturbance_closes_the_nominal_model() {
        // ν̇_true = f^n + b^n τ + D exactly (spec A.3).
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
        let d = plant.lumped_disturbance(&nominal, t, &s, &c);
        let acc = plant.params().accelerations(
            &s.nu(),
            s.theta,
            &c.per_channel(),
            &plant.external_disturbance(t),
        );
        let f = nominal.drift(&s.nu(), s.theta);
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
        let acc = plant.accelerations(0.0, &State::default(), &Command::default());
        let expect = -(p.d11 * 0.5 + p.du2 * 0.25) / p.m11;
        assert!((acc[0] - expect).abs() < 1e-12, "{} vs {expect}", acc[0]);
        assert!(acc[1].abs() < 1e-12 && acc[2].abs() < 1e-12);
    }

    #[test]
    fn kinematics_rotate_body_velocity() {
        // Heading 90°, level: surge moves east; pitch up 30° with surge: climbs (ż < 0).
        let s = State {
            psi: core::f64::consts::FRAC_PI_2,
            u: 2.0,
            ..State::default()
        };
        let k = s.kinematics();
        assert!(k[0].abs() < 1e-15 && (k[1] - 2.0).abs() < 1e-15 && k[2].abs() < 1e-15);
        let s = State {
            theta: 0.5,
            u: 1.0,
            ..State::default()
        };
        assert!((s.kinematics()[2] + 0.5f64.sin()).abs() < 1e-15);
    }
}
