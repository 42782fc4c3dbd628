//! The 5-DOF underactuated vehicle (spec A, B, C.1).
//!
//! States η = (x, y, z, θ, ψ) in the North-East-Down earth frame and
//! ν = (u, v, w, q, r) in the body frame; roll is neglected. Only surge force
//! τu, pitch moment τq and yaw moment τr are actuated.

use crate::disturbance::ExternalDisturbance;
use crate::math::{cos, sin, tan};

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

    /// Input gain b = (1/m11, 0, 0, 1/m55, 1/m66) per channel (spec A.2).
    pub fn input_gain(&self) -> [f64; 5] {
        [1.0 / self.m11, 0.0, 0.0, 1.0 / self.m55, 1.0 / self.m66]
    }

    /// Drift f_i(ν, θ) of every channel (spec A.2): the acceleration without
    /// control and external disturbance.
    pub fn drift(&self, nu: &[f64; 5], theta: f64) -> [f64; 5] {
        let [u, v, w, q, r] = *nu;
        [
            (self.m22 * v * r - self.m33 * w * q - self.d11 * u - self.du2 * u.abs() * u)
                / self.m11,
            (-self.m11 * u * r - self.d22 * v - self.dv2 * v.abs() * v) / self.m22,
            (self.m11 * u * q - self.d33 * w - self.dw2 * w.abs() * w) / self.m33,
            ((self.m33 - self.m11) * u * w
                - self.d55 * q
                - self.dq2 * q.abs() * q
                - self.gm * sin(theta))
                / self.m55,
            ((self.m11 - self.m22) * u * v - self.d66 * r - self.dr2 * r.abs() * r) / self.m66,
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
        let f = self.drift(nu, theta);
        let m = self.inertia();
        core::array::from_fn(|i| f[i] + (tau[i] + tau_d[i]) / m[i])
    }
}

/// Full vehicle state (spec 1): position and attitude η, body velocities ν.
/// ψ is the continuous (unwrapped) yaw angle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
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
        let (st, ct) = (sin(self.theta), cos(self.theta));
        let (sp, cp) = (sin(self.psi), cos(self.psi));
        let (u, v, w) = (self.u, self.v, self.w);
        [
            u * cp * ct - v * sp + w * cp * st,
            u * sp * ct + v * cp + w * sp * st,
            -u * st + w * ct,
            self.q,
            self.r / ct,
        ]
    }

    /// Tangent of θ; used by the yaw kinematics and the body-error rates.
    pub fn tan_theta(&self) -> f64 {
        tan(self.theta)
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

/// The simulated ("true") vehicle: its coefficients and the external
/// disturbance acting on it.
#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    /// True coefficients (nominal × factors in the paper scenario).
    pub params: VehicleParams,
    /// External forces/moments τd(t) (spec C.2).
    pub disturbance: ExternalDisturbance,
}

impl Plant {
    /// State derivative at time `t` with the control `command` held (spec A).
    pub fn derivatives(&self, t: f64, state: &State, command: &Command) -> [f64; 10] {
        let eta_dot = state.kinematics();
        let nu_dot = self.params.accelerations(
            &state.nu(),
            state.theta,
            &command.per_channel(),
            &self.disturbance.evaluate(t),
        );
        let [a, b, c, d, e] = eta_dot;
        let [f, g, h, i, j] = nu_dot;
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
        let nu = state.nu();
        let tau = command.per_channel();
        let actual =
            self.params
                .accelerations(&nu, state.theta, &tau, &self.disturbance.evaluate(t));
        let f = nominal.drift(&nu, state.theta);
        let b = nominal.input_gain();
        core::array::from_fn(|i| actual[i] - f[i] - b[i] * tau[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::rk4_step;

    fn calm_plant(params: VehicleParams) -> Plant {
        Plant {
            params,
            disturbance: ExternalDisturbance::none(),
        }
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
        let plant = Plant {
            params: nominal.scaled(&TrueFactors::default()),
            disturbance: ExternalDisturbance::default(),
        };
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
        let acc = plant.params.accelerations(
            &s.nu(),
            s.theta,
            &c.per_channel(),
            &plant.disturbance.evaluate(t),
        );
        let f = nominal.drift(&s.nu(), s.theta);
        let b = nominal.input_gain();
        let tau = c.per_channel();
        for i in 0..5 {
            assert!((f[i] + b[i] * tau[i] + d[i] - acc[i]).abs() < 1e-14);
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
