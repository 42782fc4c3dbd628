//! The 5-DOF underactuated vehicle (docs/model.md §3–4, §5).
//!
//! States η = (x, y, z, θ, ψ) in the North-East-Down earth frame and
//! ν = (u, v, w, q, r) in the body frame; roll is neglected. Only surge force
//! τu, pitch moment τq and yaw moment τr are actuated.

use crate::math::sin_cos;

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
/// parameters and the true-plant factors (docs/model.md §5) share one list.
macro_rules! coefficient_struct {
    ($(#[$meta:meta])* $name:ident { $($(#[$fmeta:meta])* $field:ident = $default:expr),* $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable))]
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
    /// Vehicle coefficients of docs/model.md §4; `Default` is the nominal table B
    /// (the Do–Pan-type benchmark set used as the project's "WL-II").
    VehicleParams {
        /// Surge inertia m − X_u̇ \[kg\] known to the controllers.
        m11 = 215.0,
        /// Sway inertia m − Y_v̇ \[kg\].
        m22 = 265.0,
        /// Heave inertia m − Z_ẇ \[kg\].
        m33 = 265.0,
        /// Pitch inertia I_y − M_q̇ \[kg·m²\].
        m55 = 80.0,
        /// Yaw inertia I_z − N_ṙ \[kg·m²\].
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
        /// ρ g ∇ GM_L, pitch restoring coefficient \[N·m\] (≥ 0).
        gm = 36.3,
    }
}

coefficient_struct! {
    /// Multiplicative factors turning the nominal model into the simulated
    /// "true" plant (docs/model.md §5): p_true = factor × p_nominal. `Default` is the
    /// paper scenario's uncertainty (inertia +10/15 %, linear damping −20 %,
    /// quadratic damping +20 %, restoring −15 %).
    TrueFactors {
        /// Factor on m11: the simulated plant's m11 = factor × nominal m11.
        m11 = 1.10,
        /// Factor on m22.
        m22 = 1.15,
        /// Factor on m33.
        m33 = 1.15,
        /// Factor on m55.
        m55 = 1.10,
        /// Factor on m66.
        m66 = 1.10,
        /// Factor on d11.
        d11 = 0.80,
        /// Factor on d22.
        d22 = 0.80,
        /// Factor on d33.
        d33 = 0.80,
        /// Factor on d55.
        d55 = 0.80,
        /// Factor on d66.
        d66 = 0.80,
        /// Factor on du2.
        du2 = 1.20,
        /// Factor on dv2.
        dv2 = 1.20,
        /// Factor on dw2.
        dw2 = 1.20,
        /// Factor on dq2.
        dq2 = 1.20,
        /// Factor on dr2.
        dr2 = 1.20,
        /// Factor on gm.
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
    /// The perturbed plant p_true = factor × p_nominal (docs/model.md §5).
    pub fn scaled(&self, factors: &TrueFactors) -> Self {
        let p = self.to_array();
        let f = factors.to_array();
        Self::from_array(core::array::from_fn(|i| p[i] * f[i]))
    }

    /// Diagonal inertia (m11, m22, m33, m55, m66) per channel.
    pub fn inertia(&self) -> [f64; 5] {
        [self.m11, self.m22, self.m33, self.m55, self.m66]
    }

    /// Input gain b = (1/m11, 0, 0, 1/m55, 1/m66) per channel (docs/model.md §4).
    pub fn input_gain(&self) -> [f64; 5] {
        [1.0 / self.m11, 0.0, 0.0, 1.0 / self.m55, 1.0 / self.m66]
    }

    /// The lumped disturbance (docs/model.md §7) with respect to this
    /// (nominal) model, given the true accelerations `actual` at (ν, θ):
    /// D_i = actual_i − f_i^n(ν, θ) − b_i^n τ_i(`assumed`).
    pub fn lumped_residual(
        &self,
        nu: &[f64; 5],
        sin_theta: f64,
        actual: &[f64; 5],
        assumed: &Command,
    ) -> [f64; 5] {
        let f = self.drift(nu, sin_theta);
        let b = self.input_gain();
        let tau = assumed.per_channel();
        core::array::from_fn(|i| actual[i] - f[i] - b[i] * tau[i])
    }

    /// Drift f_i(ν, θ) of every channel (docs/model.md §4): the acceleration
    /// without control and external disturbance. θ enters only through the
    /// restoring moment, so it is given as sin θ.
    #[inline]
    pub fn drift(&self, nu: &[f64; 5], sin_theta: f64) -> [f64; 5] {
        self.accelerations(nu, sin_theta, &[0.0; 5], &[0.0; 5])
    }

    /// Accelerations ν̇ = (m f(ν, θ) + τ + τd) / m per channel
    /// (docs/model.md §4), with `tau` the generalized control force per
    /// channel (zero in sway/heave) and θ given as sin θ.
    #[inline]
    pub fn accelerations(
        &self,
        nu: &[f64; 5],
        sin_theta: f64,
        tau: &[f64; 5],
        tau_d: &[f64; 5],
    ) -> [f64; 5] {
        let [u, v, w, q, r] = *nu;
        // m_i f_i: the Coriolis, damping and restoring forces and moments.
        let forces = [
            self.m22 * v * r - self.m33 * w * q - self.d11 * u - self.du2 * u.abs() * u,
            -self.m11 * u * r - self.d22 * v - self.dv2 * v.abs() * v,
            self.m11 * u * q - self.d33 * w - self.dw2 * w.abs() * w,
            (self.m33 - self.m11) * u * w
                - self.d55 * q
                - self.dq2 * q.abs() * q
                - self.gm * sin_theta,
            (self.m11 - self.m22) * u * v - self.d66 * r - self.dr2 * r.abs() * r,
        ];
        let m = self.inertia();
        core::array::from_fn(|i| (forces[i] + tau[i] + tau_d[i]) / m[i])
    }
}

/// Full vehicle state (docs/model.md §1): position and attitude η, body velocities ν.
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
    pub const FIELDS: [&'static str; 10] = crate::columns::names(crate::columns::STATE);

    /// The paper scenario's initial state (docs/model.md §15): offset 1 m on each axis,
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

    /// Earth-frame kinematics η̇ = (ẋ, ẏ, ż, θ̇, ψ̇) (docs/model.md §3).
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
        let (sin_theta, cos_theta) = sin_cos(theta);
        let (sin_psi, cos_psi) = sin_cos(psi);
        Self {
            sin_theta,
            cos_theta,
            sin_psi,
            cos_psi,
        }
    }

    /// tan θ.
    #[inline]
    pub fn tan_theta(&self) -> f64 {
        self.sin_theta / self.cos_theta
    }

    /// R(θ, ψ) a: body coordinates to earth (docs/model.md §3).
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

#[cfg(test)]
mod tests {
    use super::*;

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
