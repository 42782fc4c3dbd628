//! Reference trajectories and the desired attitude and speed derived from
//! them (docs/model.md §10).

use crate::math::{atan2, sin_cos, sqrt, wrap};

mod line;
mod waypoints;

pub use line::StraightLine;
pub use waypoints::{
    ConstantSpeed, Interpolation, MAX_OVERSHOOT, Waypoint, WaypointError, WaypointPath,
};
#[cfg(feature = "serde")]
pub use waypoints::{WaypointEntry, WaypointSpec};

/// Reference position, velocity and acceleration in the earth frame at one time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReferencePoint {
    /// Position p_d = (x_d, y_d, z_d) \[m\]
    pub p: [f64; 3],
    /// Velocity ṗ_d \[m/s\]
    pub dp: [f64; 3],
    /// Acceleration p̈_d \[m/s²\]
    pub ddp: [f64; 3],
}

impl ReferencePoint {
    /// Horizontal speed ρd = sqrt(ẋd² + ẏd²); the desired yaw is undefined where it vanishes.
    pub fn horizontal_speed(&self) -> f64 {
        sqrt(self.dp[0] * self.dp[0] + self.dp[1] * self.dp[1])
    }
}

/// A reference trajectory with analytic first, second and third
/// derivatives (docs/model.md §10).
///
/// # Example
///
/// A constant-depth circle of radius 10 m at 0.1 rad/s:
///
/// ```
/// use auvtrack_core::{ReferencePoint, Trajectory};
///
/// struct Circle;
///
/// impl Trajectory for Circle {
///     fn sample(&self, t: f64) -> ReferencePoint {
///         let (s, c) = (0.1 * t).sin_cos();
///         ReferencePoint {
///             p: [10.0 * c, 10.0 * s, 5.0],
///             dp: [-s, c, 0.0],
///             ddp: [-0.1 * c, -0.1 * s, 0.0],
///         }
///     }
///     fn jerk(&self, t: f64) -> [f64; 3] {
///         let (s, c) = (0.1 * t).sin_cos();
///         [0.01 * s, -0.01 * c, 0.0]
///     }
/// }
///
/// let rp = Circle.sample(0.0);
/// assert_eq!(rp.p, [10.0, 0.0, 5.0]);
/// assert_eq!(rp.horizontal_speed(), 1.0); // R ω
/// ```
pub trait Trajectory {
    /// Position, velocity and acceleration at time `t`.
    fn sample(&self, t: f64) -> ReferencePoint;

    /// The third derivative d³p_d/dt³ at time `t` \[m/s³\]: what the
    /// second derivatives of the desired attitude need
    /// ([`DesiredMotion::second_derivatives`]).
    fn jerk(&self, t: f64) -> [f64; 3];
}

/// Descending helix (docs/model.md §10):
/// x_d = c_x + R sin(ω t), y_d = c_y − R cos(ω t), z_d = c_z + ż t.
/// `Default` is the paper's helix (R = 20 m, ω = 0.05 rad/s, 0.2 m/s down,
/// centre (0, 20, 0) so that it starts at the origin).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Helix {
    /// Radius R \[m\] > 0.
    pub radius: f64,
    /// Angular rate ω \[rad/s\] (positive: clockwise seen from above, i.e. turning from north to east)
    pub omega: f64,
    /// Descent rate ż \[m/s\] (positive: downwards)
    pub descent_rate: f64,
    /// Centre (c_x, c_y, c_z) \[m\]; c_z is the depth at t = 0, written [c_x, c_y, c_z].
    pub center: [f64; 3],
}

impl Default for Helix {
    fn default() -> Self {
        Self {
            radius: 20.0,
            omega: 0.05,
            descent_rate: 0.2,
            center: [0.0, 20.0, 0.0],
        }
    }
}

impl Trajectory for Helix {
    fn sample(&self, t: f64) -> ReferencePoint {
        let (s, c) = sin_cos(self.omega * t);
        let (r, w) = (self.radius, self.omega);
        ReferencePoint {
            p: [
                self.center[0] + r * s,
                self.center[1] - r * c,
                self.center[2] + self.descent_rate * t,
            ],
            dp: [r * w * c, r * w * s, self.descent_rate],
            ddp: [-r * w * w * s, r * w * w * c, 0.0],
        }
    }

    fn jerk(&self, t: f64) -> [f64; 3] {
        let (s, c) = sin_cos(self.omega * t);
        let w3 = self.radius * self.omega * self.omega * self.omega;
        [-w3 * c, -w3 * s, 0.0]
    }
}

/// Desired yaw, pitch and speed from the reference tangent, with their time
/// derivatives (docs/model.md §10).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DesiredMotion {
    /// ψd = atan2(ẏd, ẋd), wrapped \[rad\]
    pub psi_d: f64,
    /// θd = atan2(−żd, ρd) \[rad\]
    pub theta_d: f64,
    /// Ud = |ṗd| \[m/s\]
    pub ud: f64,
    /// ψ̇d \[rad/s\]
    pub dpsi_d: f64,
    /// θ̇d \[rad/s\]
    pub dtheta_d: f64,
    /// U̇d \[m/s²\]
    pub dud: f64,
    /// sin ψd = ẏd/ρd
    pub sin_psi_d: f64,
    /// cos ψd = ẋd/ρd
    pub cos_psi_d: f64,
    /// sin θd = −żd/Ud
    pub sin_theta_d: f64,
    /// cos θd = ρd/Ud
    pub cos_theta_d: f64,
}

impl DesiredMotion {
    /// General formulas of docs/model.md §10; the sines and cosines of ψd and θd come
    /// from the tangent directly (no trigonometric calls). Requires ρd > 0 (checked by scenario
    /// validation; here a vanishing ρd yields non-finite rates, which the
    /// runner reports as divergence).
    pub fn from_reference(rp: &ReferencePoint) -> Self {
        let [dx, dy, dz] = rp.dp;
        let rate = TangentRates::of(rp.dp, rp.ddp);
        Self {
            psi_d: wrap(atan2(dy, dx)),
            theta_d: atan2(-dz, rate.rho),
            ud: rate.ud,
            dpsi_d: rate.dpsi_d,
            dtheta_d: rate.dtheta_d,
            dud: rate.dud,
            sin_psi_d: dy / rate.rho,
            cos_psi_d: dx / rate.rho,
            sin_theta_d: -dz / rate.ud,
            cos_theta_d: rate.rho / rate.ud,
        }
    }

    /// (θ̈d, ψ̈d) \[rad/s²\] at the reference sample `rp` with the
    /// trajectory's third derivative `jerk` ([`Trajectory::jerk`]): the
    /// time derivatives of the very expressions that give θ̇d and ψ̇d in
    /// [`Self::from_reference`], taken by forward-mode differentiation
    /// (dual numbers carrying (ṗd, p̈d) → (p̈d, p⃛d)), so there is no second
    /// hand-written form of the §10 equations.
    pub fn second_derivatives(rp: &ReferencePoint, jerk: &[f64; 3]) -> (f64, f64) {
        let dual = |v: [f64; 3], d: [f64; 3]| core::array::from_fn(|i| Dual { v: v[i], d: d[i] });
        let rate = TangentRates::of(dual(rp.dp, rp.ddp), dual(rp.ddp, *jerk));
        (rate.dtheta_d.d, rate.dpsi_d.d)
    }
}

/// The arithmetic the rate expressions of docs/model.md §10 use, for
/// `f64` and for [`Dual`].
trait Scalar:
    Copy
    + core::ops::Add<Output = Self>
    + core::ops::Sub<Output = Self>
    + core::ops::Mul<Output = Self>
    + core::ops::Div<Output = Self>
{
    fn root(self) -> Self;
}

impl Scalar for f64 {
    #[inline]
    fn root(self) -> Self {
        sqrt(self)
    }
}

/// A dual number v + d ε (ε² = 0): the value and its time derivative.
#[derive(Clone, Copy, Debug)]
struct Dual {
    v: f64,
    d: f64,
}

impl core::ops::Add for Dual {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            v: self.v + o.v,
            d: self.d + o.d,
        }
    }
}

impl core::ops::Sub for Dual {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self {
            v: self.v - o.v,
            d: self.d - o.d,
        }
    }
}

impl core::ops::Mul for Dual {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
        }
    }
}

impl core::ops::Div for Dual {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        Self {
            v: self.v / o.v,
            d: (self.d * o.v - self.v * o.d) / (o.v * o.v),
        }
    }
}

impl Scalar for Dual {
    fn root(self) -> Self {
        let v = sqrt(self.v);
        Self {
            v,
            d: self.d / (2.0 * v),
        }
    }
}

/// ρd, Ud and the rates ψ̇d, θ̇d, U̇d of docs/model.md §10 from the tangent
/// ṗd and its derivative p̈d: written once, evaluated on `f64` for the
/// rates and on [`Dual`] for their derivatives.
struct TangentRates<N> {
    rho: N,
    ud: N,
    dpsi_d: N,
    dtheta_d: N,
    dud: N,
}

impl<N: Scalar> TangentRates<N> {
    #[inline]
    fn of(dp: [N; 3], ddp: [N; 3]) -> Self {
        let [dx, dy, dz] = dp;
        let [ddx, ddy, ddz] = ddp;
        let rho2 = dx * dx + dy * dy;
        let rho = rho2.root();
        let ud2 = rho2 + dz * dz;
        let ud = ud2.root();
        let horizontal_dot = dx * ddx + dy * ddy;
        Self {
            rho,
            ud,
            dpsi_d: (dx * ddy - dy * ddx) / rho2,
            dtheta_d: (dz * horizontal_dot / rho - ddz * rho) / ud2,
            dud: (horizontal_dot + dz * ddz) / ud,
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A generic smooth trajectory (not a helix) to check the general formulas.
    pub(crate) struct Wavy;

    impl Trajectory for Wavy {
        fn sample(&self, t: f64) -> ReferencePoint {
            ReferencePoint {
                p: [
                    t + 0.3 * (0.4 * t).sin(),
                    0.5 * t + 2.0 * (0.2 * t).cos(),
                    0.1 * t * t - (0.3 * t).sin(),
                ],
                dp: [
                    1.0 + 0.12 * (0.4 * t).cos(),
                    0.5 - 0.4 * (0.2 * t).sin(),
                    0.2 * t - 0.3 * (0.3 * t).cos(),
                ],
                ddp: [
                    -0.048 * (0.4 * t).sin(),
                    -0.08 * (0.2 * t).cos(),
                    0.2 + 0.09 * (0.3 * t).sin(),
                ],
            }
        }
        fn jerk(&self, t: f64) -> [f64; 3] {
            [
                -0.0192 * (0.4 * t).cos(),
                0.016 * (0.2 * t).sin(),
                0.027 * (0.3 * t).cos(),
            ]
        }
    }

    fn central<F: Fn(f64) -> f64>(f: F, t: f64) -> f64 {
        let h = 1e-5;
        (f(t + h) - f(t - h)) / (2.0 * h)
    }

    #[test]
    fn paper_helix_values() {
        let h = Helix::default();
        let rp = h.sample(0.0);
        assert_eq!(rp.p, [0.0, 0.0, 0.0]);
        let dm = DesiredMotion::from_reference(&rp);
        assert!((dm.ud - 1.019804).abs() < 1e-6);
        assert!((dm.theta_d + 0.1973956).abs() < 1e-7);
        assert!((dm.dpsi_d - 0.05).abs() < 1e-15);
        assert!(dm.dtheta_d.abs() < 1e-15 && dm.dud.abs() < 1e-15);
        let later = DesiredMotion::from_reference(&h.sample(10.0));
        assert!((later.psi_d - 0.5).abs() < 1e-12);
    }

    #[test]
    fn trajectory_derivatives_are_consistent() {
        for traj in [&Helix::default() as &dyn Trajectory, &Wavy] {
            for t in [0.5, 3.0, 17.0] {
                let rp = traj.sample(t);
                for i in 0..3 {
                    assert!((central(|s| traj.sample(s).p[i], t) - rp.dp[i]).abs() < 1e-8);
                    assert!((central(|s| traj.sample(s).dp[i], t) - rp.ddp[i]).abs() < 1e-8);
                    assert!((central(|s| traj.sample(s).ddp[i], t) - traj.jerk(t)[i]).abs() < 1e-8);
                }
            }
        }
    }

    #[test]
    fn desired_rates_match_finite_differences() {
        for t in [0.3, 2.0, 5.5, 11.0] {
            let dm = DesiredMotion::from_reference(&Wavy.sample(t));
            let at = |s: f64| DesiredMotion::from_reference(&Wavy.sample(s));
            assert!((central(|s| at(s).theta_d, t) - dm.dtheta_d).abs() < 1e-7);
            assert!((central(|s| at(s).ud, t) - dm.dud).abs() < 1e-7);
            // ψd is wrapped: differentiate its unwrapped difference.
            let dpsi = (crate::math::wrap(at(t + 1e-5).psi_d - at(t - 1e-5).psi_d)) / 2e-5;
            assert!((dpsi - dm.dpsi_d).abs() < 1e-7);
        }
    }

    #[test]
    fn desired_second_derivatives_match_finite_differences() {
        let rates = |s: f64| DesiredMotion::from_reference(&Wavy.sample(s));
        for t in [0.3, 2.0, 5.5, 11.0] {
            let (ddtheta, ddpsi) =
                DesiredMotion::second_derivatives(&Wavy.sample(t), &Wavy.jerk(t));
            let (fd_theta, fd_psi) = (
                central(|s| rates(s).dtheta_d, t),
                central(|s| rates(s).dpsi_d, t),
            );
            assert!(
                (ddtheta - fd_theta).abs() < 1e-8,
                "θ̈d {ddtheta} vs {fd_theta}"
            );
            assert!((ddpsi - fd_psi).abs() < 1e-8, "ψ̈d {ddpsi} vs {fd_psi}");
            assert!(
                ddtheta.abs() > 1e-4 && ddpsi.abs() > 1e-4,
                "a case that can fail"
            );
        }
    }

    #[test]
    fn the_paper_helix_has_constant_desired_rates() {
        // Constant turn rate ω and descent rate: θd and ψ̇d = ω are constant,
        // so both second derivatives vanish (hand result).
        let h = Helix::default();
        for t in [0.0, 7.0, 40.0] {
            let (ddtheta, ddpsi) = DesiredMotion::second_derivatives(&h.sample(t), &h.jerk(t));
            assert!(
                ddtheta.abs() < 1e-15 && ddpsi.abs() < 1e-15,
                "{ddtheta} {ddpsi}"
            );
        }
    }
}
