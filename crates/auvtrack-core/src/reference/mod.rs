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

/// A reference trajectory with analytic first and second derivatives
/// (docs/model.md §10).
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
/// }
///
/// let rp = Circle.sample(0.0);
/// assert_eq!(rp.p, [10.0, 0.0, 5.0]);
/// assert_eq!(rp.horizontal_speed(), 1.0); // R ω
/// ```
pub trait Trajectory {
    /// Position, velocity and acceleration at time `t`.
    fn sample(&self, t: f64) -> ReferencePoint;
}

/// Descending helix (docs/model.md §10):
/// x_d = c_x + R sin(ω t), y_d = c_y − R cos(ω t), z_d = c_z + ż t.
/// `Default` is the paper's helix (R = 20 m, ω = 0.05 rad/s, 0.2 m/s down,
/// centre (0, 20, 0) so that it starts at the origin).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Helix {
    /// Radius R \[m\]
    pub radius: f64,
    /// Angular rate ω \[rad/s\] (positive: clockwise seen from above, i.e. turning from north to east)
    pub omega: f64,
    /// Descent rate ż \[m/s\] (positive: downwards)
    pub descent_rate: f64,
    /// Centre (c_x, c_y, c_z) \[m\]; c_z is the depth at t = 0.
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
        let [ddx, ddy, ddz] = rp.ddp;
        let rho2 = dx * dx + dy * dy;
        let rho = sqrt(rho2);
        let ud2 = rho2 + dz * dz;
        let ud = sqrt(ud2);
        let horizontal_dot = dx * ddx + dy * ddy;
        Self {
            psi_d: wrap(atan2(dy, dx)),
            theta_d: atan2(-dz, rho),
            ud,
            dpsi_d: (dx * ddy - dy * ddx) / rho2,
            dtheta_d: (dz * horizontal_dot / rho - ddz * rho) / ud2,
            dud: (horizontal_dot + dz * ddz) / ud,
            sin_psi_d: dy / rho,
            cos_psi_d: dx / rho,
            sin_theta_d: -dz / ud,
            cos_theta_d: rho / ud,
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
}
