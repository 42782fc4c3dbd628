//! Constant-velocity straight line with constant depth rate: the simplest
//! reference beside the helix of docs/model.md §10 (ψd, θd constant, ψ̇d = θ̇d = U̇d = 0).

use super::{ReferencePoint, Trajectory};
use crate::invalid::{InvalidParameter, Rule};
use crate::math::{cos, sin};

/// Straight line (NED earth frame, z = depth positive down):
/// x_d = x0 + V cos χ · t, y_d = y0 + V sin χ · t, z_d = z0 + ż · t,
/// with ṗd constant and p̈d = 0.
///
/// The desired yaw is ψd = χ and the desired pitch θd = −atan(ż / V); the
/// horizontal speed ρd = V must be positive for ψd to exist (see
/// [`StraightLine::validate`]). `Default`: from the origin due north at
/// 1 m/s, descending at 0.1 m/s.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct StraightLine {
    /// Position (x0, y0, z0) at t = 0 \[m\], written [x0, y0, z0].
    pub start: [f64; 3],
    /// Horizontal course χ \[rad\], measured from north towards east; radians, |value| ≤ 2π
    /// (more is refused as likely degrees).
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::angle::deserialize")
    )]
    pub heading: f64,
    /// Horizontal speed V = ρd \[m/s\], must be positive
    pub speed: f64,
    /// Depth rate ż \[m/s\] (positive: downwards)
    pub depth_rate: f64,
}

impl Default for StraightLine {
    fn default() -> Self {
        Self {
            start: [0.0; 3],
            heading: 0.0,
            speed: 1.0,
            depth_rate: 0.1,
        }
    }
}

impl StraightLine {
    /// Checks that every field is finite and the horizontal speed positive
    /// (ρd > 0, docs/model.md §10). Keys are relative: `start`, `heading`, `speed`,
    /// `depth_rate`.
    pub fn validate(&self) -> Result<(), InvalidParameter> {
        if let Some(&value) = self.start.iter().find(|v| !v.is_finite()) {
            return Err(InvalidParameter {
                key: "start",
                value,
                rule: Rule::Finite,
            });
        }
        for (key, value) in [("heading", self.heading), ("depth_rate", self.depth_rate)] {
            if !value.is_finite() {
                return Err(InvalidParameter {
                    key,
                    value,
                    rule: Rule::Finite,
                });
            }
        }
        if !(self.speed.is_finite() && self.speed > 0.0) {
            return Err(InvalidParameter {
                key: "speed",
                value: self.speed,
                rule: Rule::HorizontalMotion,
            });
        }
        Ok(())
    }

    /// The constant velocity ṗd = (V cos χ, V sin χ, ż) \[m/s\].
    pub fn velocity(&self) -> [f64; 3] {
        [
            self.speed * cos(self.heading),
            self.speed * sin(self.heading),
            self.depth_rate,
        ]
    }
}

impl Trajectory for StraightLine {
    fn sample(&self, t: f64) -> ReferencePoint {
        let v = self.velocity();
        ReferencePoint {
            p: [
                self.start[0] + v[0] * t,
                self.start[1] + v[1] * t,
                self.start[2] + v[2] * t,
            ],
            dp: v,
            ddp: [0.0; 3],
        }
    }

    fn jerk(&self, _t: f64) -> [f64; 3] {
        [0.0; 3]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{atan2, sqrt};
    use crate::reference::DesiredMotion;
    use core::f64::consts::FRAC_PI_4;

    fn central<F: Fn(f64) -> f64>(f: F, t: f64) -> f64 {
        let h = 1e-5;
        (f(t + h) - f(t - h)) / (2.0 * h)
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let line = StraightLine {
            start: [3.0, -2.0, 5.0],
            heading: 2.3,
            speed: 1.4,
            depth_rate: -0.25,
        };
        for t in [-4.0, 0.0, 1.5, 40.0] {
            let rp = line.sample(t);
            for i in 0..3 {
                assert!((central(|s| line.sample(s).p[i], t) - rp.dp[i]).abs() < 1e-8);
                assert!((central(|s| line.sample(s).dp[i], t) - rp.ddp[i]).abs() < 1e-8);
                assert_eq!(line.jerk(t)[i], 0.0);
            }
        }
    }

    #[test]
    fn default_starts_at_origin_heading_north() {
        let line = StraightLine::default();
        assert_eq!(line.sample(0.0).p, [0.0; 3]);
        let rp = line.sample(10.0);
        assert!((rp.p[0] - 10.0).abs() < 1e-12 && rp.p[1].abs() < 1e-12);
        assert!((rp.p[2] - 1.0).abs() < 1e-12);
        assert!(line.validate().is_ok());
    }

    #[test]
    fn desired_motion_is_constant() {
        let line = StraightLine {
            heading: FRAC_PI_4,
            speed: 2.0,
            depth_rate: 0.5,
            ..StraightLine::default()
        };
        let dm = DesiredMotion::from_reference(&line.sample(7.0));
        assert!((dm.psi_d - FRAC_PI_4).abs() < 1e-15);
        assert!((dm.theta_d + atan2(0.5, 2.0)).abs() < 1e-15);
        assert!((dm.ud - sqrt(4.25)).abs() < 1e-15);
        assert_eq!([dm.dpsi_d, dm.dtheta_d, dm.dud], [0.0; 3]);
    }

    #[test]
    fn validate_rejects_bad_fields() {
        let bad = |line: StraightLine| line.validate().map_err(|e| e.key);
        let d = StraightLine::default();
        assert_eq!(bad(StraightLine { speed: 0.0, ..d }), Err("speed"));
        assert_eq!(bad(StraightLine { speed: -1.0, ..d }), Err("speed"));
        assert_eq!(
            bad(StraightLine {
                speed: f64::INFINITY,
                ..d
            }),
            Err("speed")
        );
        assert_eq!(
            bad(StraightLine {
                start: [0.0, f64::NAN, 0.0],
                ..d
            }),
            Err("start")
        );
        assert_eq!(
            bad(StraightLine {
                heading: f64::NAN,
                ..d
            }),
            Err("heading")
        );
        assert_eq!(
            bad(StraightLine {
                depth_rate: f64::INFINITY,
                ..d
            }),
            Err("depth_rate")
        );
    }
}
