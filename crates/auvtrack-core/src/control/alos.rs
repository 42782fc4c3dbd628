//! 3-D adaptive line-of-sight (ALOS) path following over straight segments
//! between waypoints (`docs/remus100.md` §11; Fossen & Aguiar, *A uniform
//! semiglobal exponential stable adaptive line-of-sight (ALOS) guidance law
//! for 3-D path following*, Automatica 163, 2024, 111556, as Fossen's MSS
//! `GNC/ALOS3D.m` and `GNC/LOSobserver.m` implement it).
//!
//! * [`SegmentPath`]: the active segment of a waypoint list, its azimuth π_h
//!   and elevation π_v, and the vehicle's along-, cross- and vertical-track
//!   errors (x_e, y_e, z_e) = R_y(π_v)ᵀ R_z(π_h)ᵀ (p − p_k); the next
//!   waypoint becomes active inside a switching sphere. Also what the path
//!   metrics of `docs/model.md` §19 measure.
//! * [`Alos3d`]: the guidance law θ_ref = π_v + α̂ + atan(z_e/Δ_v),
//!   ψ_ref = π_h − β̂ − atan(y_e/Δ_h) with the crab-angle estimates α̂, β̂
//!   adapted by projection.
//! * [`LosObserver`]: the second-order filter that turns the stepwise
//!   ψ_ref, θ_ref into a smooth desired angle and rate.
//!
//! Nothing here allocates after construction.

use alloc::vec::Vec;

use crate::invalid::{InvalidParameter, Rule};
use crate::math::{atan, atan2, exp, sin_cos, sqrt, wrap};

/// Distance to the point that continues the last segment (`ALOS3D.m`'s
/// 1e10 m): after the last waypoint the path runs on along the last
/// bearing at the last depth.
const BEYOND_LAST: f64 = 1e10;

/// The track frame of the active segment and the vehicle's errors in it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackErrors {
    /// Azimuth π_h of the segment \[rad\] (from north towards east).
    pub azimuth: f64,
    /// Elevation π_v of the segment \[rad\], positive when it climbs.
    pub elevation: f64,
    /// Along-track error x_e \[m\].
    pub along: f64,
    /// Cross-track error y_e \[m\], positive to the right of the path.
    pub cross: f64,
    /// Vertical-track error z_e \[m\], positive below the path.
    pub vertical: f64,
    /// Index of the segment's first waypoint.
    pub segment: usize,
}

/// Straight segments through waypoints (NED, z down) with the active
/// segment switched as `ALOS3D.m` switches it: from waypoint k towards
/// k + 1, and to k + 1 once the vehicle is within the switching radius of
/// it; from the last waypoint on, along the last horizontal bearing at the
/// last depth.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentPath {
    points: Vec<[f64; 3]>,
    switching_radius: f64,
    active: usize,
    /// Also switch once the along-track error passes the segment's end.
    past_the_end: bool,
}

impl SegmentPath {
    /// The path through `points` (at least two) switching within
    /// `switching_radius` \[m\] (> 0) of the next waypoint; the first
    /// waypoint is active.
    pub fn new(points: Vec<[f64; 3]>, switching_radius: f64) -> Result<Self, InvalidParameter> {
        if points.len() < 2 {
            return Err(InvalidParameter {
                key: "waypoints",
                value: points.len() as f64,
                rule: Rule::AtLeast {
                    other: "two waypoints",
                    bound: 2.0,
                },
            });
        }
        if !(switching_radius > 0.0 && switching_radius.is_finite()) {
            return Err(InvalidParameter {
                key: "switching_radius",
                value: switching_radius,
                rule: Rule::PositiveFinite,
            });
        }
        Ok(Self {
            points,
            switching_radius,
            active: 0,
            past_the_end: false,
        })
    }

    /// The same path that also makes the next waypoint active once the
    /// along-track error passes the end of the segment, so that a vehicle
    /// that misses the switching sphere (a trajectory tracker cutting a
    /// corner) is still measured against the segment it is on. `ALOS3D.m`
    /// switches inside the sphere only.
    pub fn switching_past_the_end(self) -> Self {
        Self {
            past_the_end: true,
            ..self
        }
    }

    /// The segment's far end for active waypoint `k`: waypoint k + 1, or
    /// past the last waypoint the continuation of the last bearing.
    fn next_point(&self, k: usize) -> [f64; 3] {
        let n = self.points.len();
        if k + 1 < n {
            return self.points[k + 1];
        }
        let (a, b) = (self.points[n - 2], self.points[n - 1]);
        let (s, c) = sin_cos(atan2(b[1] - a[1], b[0] - a[0]));
        [b[0] + BEYOND_LAST * c, b[1] + BEYOND_LAST * s, b[2]]
    }

    /// The errors of position `p` to the active segment, then the switch
    /// to the next waypoint if `p` is inside its sphere (the errors
    /// returned are those to the segment active on entry, as `ALOS3D.m`
    /// reports them).
    pub fn update(&mut self, p: [f64; 3]) -> TrackErrors {
        let k = self.active;
        let from = self.points[k];
        let to = self.next_point(k);
        let errors = track_errors(from, to, p, k);
        let inside = distance(p, to) < self.switching_radius;
        let passed = self.past_the_end && errors.along >= distance(from, to);
        if k + 1 < self.points.len() && (inside || passed) {
            self.active = k + 1;
        }
        errors
    }
}

/// Euclidean distance of two points.
fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
}

/// (π_h, π_v) of the segment `from` → `to` and the errors
/// R_y(π_v)ᵀ R_z(π_h)ᵀ (p − from) of `p`.
pub fn track_errors(from: [f64; 3], to: [f64; 3], p: [f64; 3], segment: usize) -> TrackErrors {
    let (dx, dy, dz) = (to[0] - from[0], to[1] - from[1], to[2] - from[2]);
    let azimuth = atan2(dy, dx);
    let elevation = atan2(-dz, sqrt(dx * dx + dy * dy));
    let (sh, ch) = sin_cos(azimuth);
    let (sv, cv) = sin_cos(elevation);
    let (ex, ey, ez) = (p[0] - from[0], p[1] - from[1], p[2] - from[2]);
    // R_z(π_h)ᵀ, then R_y(π_v)ᵀ.
    let a = ch * ex + sh * ey;
    let cross = -sh * ex + ch * ey;
    TrackErrors {
        azimuth,
        elevation,
        along: cv * a - sv * ez,
        cross,
        vertical: sv * a + cv * ez,
        segment,
    }
}

/// The gains of [`Alos3d`] and its switching radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlosGains {
    /// Horizontal look-ahead distance Δ_h \[m\] (> 0).
    pub look_ahead_h: f64,
    /// Vertical look-ahead distance Δ_v \[m\] (> 0).
    pub look_ahead_v: f64,
    /// Adaptation gain γ_h of β̂ (≥ 0).
    pub gamma_h: f64,
    /// Adaptation gain γ_v of α̂ (≥ 0).
    pub gamma_v: f64,
    /// Bound M_θ \[rad\] beyond which the estimates stop growing (> 0).
    pub crab_limit: f64,
}

/// The output of one [`Alos3d::step`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AlosOutput {
    /// LOS heading ψ_ref \[rad\] (not wrapped).
    pub psi_ref: f64,
    /// LOS pitch θ_ref \[rad\].
    pub theta_ref: f64,
    /// The errors to the segment active on entry.
    pub errors: TrackErrors,
    /// Estimate α̂ of the vertical crab angle used in this step \[rad\].
    pub alpha_hat: f64,
    /// Estimate β̂ of the horizontal crab angle used in this step \[rad\].
    pub beta_hat: f64,
}

/// The 3-D ALOS guidance law over a [`SegmentPath`]:
///
/// ```text
/// θ_ref = π_v + α̂ + atan(z_e / Δ_v)      ψ_ref = π_h − β̂ − atan(y_e / Δ_h)
/// α̂⁺ = α̂ + h γ_v Δ_v / sqrt(Δ_v² + z_e²) · Proj(α̂, z_e)
/// β̂⁺ = β̂ + h γ_h Δ_h / sqrt(Δ_h² + y_e²) · Proj(β̂, y_e)
/// ```
///
/// with Proj(θ̂, τ) = 0 when |θ̂| > M_θ and θ̂ τ > 0, τ otherwise (the
/// projection of `ALOS3D.m` as it evaluates: its factor c is always 1).
#[derive(Clone, Debug, PartialEq)]
pub struct Alos3d {
    path: SegmentPath,
    gains: AlosGains,
    alpha_hat: f64,
    beta_hat: f64,
}

impl Alos3d {
    /// The guidance over `path`; the gains must satisfy the rules of
    /// [`AlosGains`] (keys `look_ahead_h`, `look_ahead_v`, `gamma_h`,
    /// `gamma_v`, `crab_limit`).
    pub fn new(path: SegmentPath, gains: AlosGains) -> Result<Self, InvalidParameter> {
        let check = |key: &'static str, value: f64, rule: Rule, ok: bool| {
            if ok {
                Ok(())
            } else {
                Err(InvalidParameter { key, value, rule })
            }
        };
        let positive = |v: f64| v > 0.0 && v.is_finite();
        check(
            "look_ahead_h",
            gains.look_ahead_h,
            Rule::PositiveFinite,
            positive(gains.look_ahead_h),
        )?;
        check(
            "look_ahead_v",
            gains.look_ahead_v,
            Rule::PositiveFinite,
            positive(gains.look_ahead_v),
        )?;
        for (key, value) in [("gamma_h", gains.gamma_h), ("gamma_v", gains.gamma_v)] {
            check(
                key,
                value,
                Rule::NonNegativeFinite,
                value >= 0.0 && value.is_finite(),
            )?;
        }
        check(
            "crab_limit",
            gains.crab_limit,
            Rule::PositiveFinite,
            positive(gains.crab_limit),
        )?;
        Ok(Self {
            path,
            gains,
            alpha_hat: 0.0,
            beta_hat: 0.0,
        })
    }

    /// One guidance step at position `p` with step `h` \[s\]: the LOS angles
    /// from the estimates on entry, then the estimates' update.
    pub fn step(&mut self, p: [f64; 3], h: f64) -> AlosOutput {
        let g = &self.gains;
        let e = self.path.update(p);
        let out = AlosOutput {
            psi_ref: e.azimuth - self.beta_hat - atan(e.cross / g.look_ahead_h),
            theta_ref: e.elevation + self.alpha_hat + atan(e.vertical / g.look_ahead_v),
            errors: e,
            alpha_hat: self.alpha_hat,
            beta_hat: self.beta_hat,
        };
        self.alpha_hat += h
            * g.gamma_v
            * look_ahead_factor(g.look_ahead_v, e.vertical)
            * projection(self.alpha_hat, e.vertical, g.crab_limit);
        self.beta_hat += h
            * g.gamma_h
            * look_ahead_factor(g.look_ahead_h, e.cross)
            * projection(self.beta_hat, e.cross, g.crab_limit);
        out
    }
}

/// Δ / sqrt(Δ² + e²) = Δ² · d/de atan(e/Δ): the adaptation's weight.
fn look_ahead_factor(delta: f64, e: f64) -> f64 {
    delta / sqrt(delta * delta + e * e)
}

/// The adaptation direction `tau`, stopped when the estimate is beyond
/// `limit` and would grow further.
fn projection(estimate: f64, tau: f64, limit: f64) -> f64 {
    if estimate.abs() > limit && estimate * tau > 0.0 {
        0.0
    } else {
        tau
    }
}

/// The LOS observer of `LOSobserver.m`: a desired angle χ̂ and rate ω̂
/// that follow a stepwise LOS angle χ,
///
/// ```text
/// ξ = χ̂ − ω̂
/// χ̂⁺ = χ̂ + h (ω̂ + K_f ssa(χ − χ̂))
/// ξ⁺ = Φ ξ + (1 − Φ) χ̂⁺,   Φ = exp(−h/T_f),   T_f = 1/(5 K_f)
/// ω̂⁺ = χ̂⁺ − ξ⁺
/// ```
///
/// ω̂ is χ̂ through the washout T_f s/(T_f s + 1) (its exact
/// discretization): for slow motion it is about T_f χ̂̇, not χ̂̇, so a
/// constant rate χ̇ is followed with a lag of about (1 − T_f) χ̇ / K_f.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LosObserver {
    /// Desired angle χ̂ \[rad\].
    pub angle: f64,
    /// Its rate ω̂ \[rad/s\].
    pub rate: f64,
}

impl LosObserver {
    /// Advance one step `h` \[s\] towards the LOS angle `los` with gain
    /// `k_f` \[1/s\] (> 0).
    pub fn step(&mut self, los: f64, h: f64, k_f: f64) {
        let xi = self.angle - self.rate;
        self.angle += h * (self.rate + k_f * wrap(los - self.angle));
        let phi = exp(-h * 5.0 * k_f);
        let xi = phi * xi + (1.0 - phi) * self.angle;
        self.rate = self.angle - xi;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;
    use core::f64::consts::{FRAC_PI_4, PI};
    use proptest::prelude::*;

    fn gains() -> AlosGains {
        AlosGains {
            look_ahead_h: 20.0,
            look_ahead_v: 20.0,
            gamma_h: 0.001,
            gamma_v: 0.001,
            crab_limit: 20f64.to_radians(),
        }
    }

    #[test]
    fn errors_are_the_distances_to_the_segment_line() {
        // A segment north-east and climbing 3 in 4 m of horizontal run
        // (elevation atan(3/4)).
        let from = [0.0, 0.0, 10.0];
        let to = [4.0 / 2f64.sqrt(), 4.0 / 2f64.sqrt(), 7.0];
        let e = track_errors(from, to, to, 0);
        assert!((e.azimuth - FRAC_PI_4).abs() < 1e-15);
        assert!((e.elevation - (3.0f64 / 4.0).atan()).abs() < 1e-15);
        // The far end lies on the track: along = 5, no cross or vertical error.
        assert!((e.along - 5.0).abs() < 1e-14 && e.cross.abs() < 1e-14 && e.vertical.abs() < 1e-14);
        // 1 m to the right (south-east of a north-east track) is y_e = 1.
        let right = [
            from[0] - 1.0 / 2f64.sqrt(),
            from[1] + 1.0 / 2f64.sqrt(),
            10.0,
        ];
        let e = track_errors(from, to, right, 0);
        assert!((e.cross - 1.0).abs() < 1e-14 && e.along.abs() < 1e-14 && e.vertical.abs() < 1e-14);
        // 1 m straight down from the start: z_e = cos π_v = 4/5, x_e = −sin π_v = −3/5.
        let e = track_errors(from, to, [0.0, 0.0, 11.0], 0);
        assert!((e.vertical - 0.8).abs() < 1e-14 && (e.along + 0.6).abs() < 1e-14);
        // The three errors are a rotation of p − from: the length is kept.
        let p = [3.0, -2.0, 4.0];
        let e = track_errors(from, to, p, 0);
        let d2 = 9.0 + 4.0 + 36.0;
        assert!((e.along.powi(2) + e.cross.powi(2) + e.vertical.powi(2) - d2).abs() < 1e-12);
    }

    #[test]
    fn switching_inside_the_sphere_and_past_the_last_waypoint() {
        let mut path =
            SegmentPath::new(vec![[0.0; 3], [100.0, 0.0, 0.0], [100.0, 100.0, 0.0]], 5.0).unwrap();
        assert_eq!(path.update([90.0, 1.0, 0.0]).segment, 0);
        // Inside the sphere of waypoint 1: the error is still to segment 0, then it switches.
        let e = path.update([96.0, 1.0, 0.0]);
        assert_eq!((e.segment, e.cross), (0, 1.0));
        let e = path.update([99.0, 1.0, 0.0]);
        assert_eq!(e.segment, 1);
        // Heading east, south of the line is to the right.
        assert!((e.azimuth - PI / 2.0).abs() < 1e-15 && (e.cross - 1.0).abs() < 1e-12);
        // The last waypoint is never left: the path runs on east.
        path.update([100.0, 99.0, 0.0]);
        let e = path.update([103.0, 300.0, 2.0]);
        assert_eq!(e.segment, 2);
        assert!((e.cross + 3.0).abs() < 1e-6 && (e.vertical - 2.0).abs() < 1e-12);
        // Missing the sphere: ALOS3D's rule keeps segment 0; past its end the
        // metrics' rule moves on.
        let points = vec![[0.0; 3], [100.0, 0.0, 0.0], [100.0, 100.0, 0.0]];
        let mut mss = SegmentPath::new(points.clone(), 5.0).unwrap();
        let mut metric = SegmentPath::new(points, 5.0)
            .unwrap()
            .switching_past_the_end();
        for p in [[99.0, 10.0, 0.0], [101.0, 10.0, 0.0], [101.0, 20.0, 0.0]] {
            mss.update(p);
            metric.update(p);
        }
        assert_eq!(mss.update([101.0, 30.0, 0.0]).segment, 0);
        let e = metric.update([101.0, 30.0, 0.0]);
        assert_eq!(e.segment, 1);
        assert!((e.cross + 1.0).abs() < 1e-12);
        assert!(SegmentPath::new(vec![[0.0; 3]], 5.0).is_err());
        assert!(SegmentPath::new(vec![[0.0; 3], [1.0, 0.0, 0.0]], 0.0).is_err());
    }

    #[test]
    fn the_los_angles_of_the_law() {
        let path = SegmentPath::new(vec![[0.0; 3], [100.0, 0.0, 0.0]], 5.0).unwrap();
        let mut alos = Alos3d::new(path, gains()).unwrap();
        // y_e = Δ_h: 45° towards the path; z_e = −Δ_v (above it): 45° nose down.
        let out = alos.step([10.0, 20.0, -20.0], 0.05);
        assert!((out.psi_ref + FRAC_PI_4).abs() < 1e-15);
        assert!((out.theta_ref + FRAC_PI_4).abs() < 1e-15);
        assert_eq!((out.alpha_hat, out.beta_hat), (0.0, 0.0));
        // The estimates moved by h γ Δ/sqrt(Δ² + e²) e = 0.05 · 0.001 · 20/√2.
        let out = alos.step([10.0, 20.0, -20.0], 0.05);
        let step = 0.05 * 0.001 * 20.0 / 2f64.sqrt();
        assert!((out.beta_hat - step).abs() < 1e-15 && (out.alpha_hat + step).abs() < 1e-15);
        for (key, g) in [
            (
                "look_ahead_h",
                AlosGains {
                    look_ahead_h: 0.0,
                    ..gains()
                },
            ),
            (
                "look_ahead_v",
                AlosGains {
                    look_ahead_v: -1.0,
                    ..gains()
                },
            ),
            (
                "gamma_v",
                AlosGains {
                    gamma_v: f64::NAN,
                    ..gains()
                },
            ),
            (
                "crab_limit",
                AlosGains {
                    crab_limit: 0.0,
                    ..gains()
                },
            ),
        ] {
            let path = SegmentPath::new(vec![[0.0; 3], [1.0, 0.0, 0.0]], 0.5).unwrap();
            assert_eq!(Alos3d::new(path, g).unwrap_err().key, key);
        }
    }

    #[test]
    fn the_adaptation_weight_is_the_slope_of_the_los_angle() {
        // d/de atan(e/Δ) = Δ/(Δ² + e²) = factor²/Δ, against central differences.
        let d = 20.0;
        for e in [-50.0, -3.0, 0.0, 1.5, 40.0] {
            let h = 1e-5;
            let fd = (atan((e + h) / d) - atan((e - h) / d)) / (2.0 * h);
            let f = look_ahead_factor(d, e);
            assert!((fd - f * f / d).abs() < 1e-10, "e = {e}");
        }
    }

    #[test]
    fn the_projection_stops_only_outward_growth() {
        assert_eq!(projection(0.5, 2.0, 0.3), 0.0);
        assert_eq!(projection(0.5, -2.0, 0.3), -2.0);
        assert_eq!(projection(-0.5, -2.0, 0.3), 0.0);
        assert_eq!(projection(0.2, 2.0, 0.3), 2.0);
    }

    #[test]
    fn the_observer_settles_on_a_constant_angle_and_lags_a_ramp() {
        let (h, k_f) = (0.05, 0.5);
        let mut o = LosObserver::default();
        for _ in 0..4000 {
            o.step(1.0, h, k_f);
        }
        assert!((o.angle - 1.0).abs() < 1e-9 && o.rate.abs() < 1e-9);
        // A ramp χ = ω t: ω̂ → Φ h ω/(1 − Φ) (≈ T_f ω), and the lag
        // χ[k] − χ̂[k] → (ω − ω̂)/K_f.
        let omega = 0.01;
        let phi = (-h * 5.0 * k_f).exp();
        let rate = phi * h * omega / (1.0 - phi);
        assert!((rate - omega / (5.0 * k_f)).abs() < 0.1 * omega);
        let mut o = LosObserver::default();
        let mut t = 0.0;
        for _ in 0..20000 {
            o.step(omega * t, h, k_f);
            t += h;
        }
        // o.angle is χ̂[k + 1] = χ̂[k] + ω h for the last input χ[k] = ω (t − h).
        let lag = omega * (t - h) - (o.angle - omega * h);
        assert!((o.rate - rate).abs() < 1e-9, "{}", o.rate);
        assert!((lag - (omega - rate) / k_f).abs() < 1e-9, "{lag}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        #[test]
        fn guidance_is_finite_for_any_valid_input(
            pts in proptest::collection::vec(
                (-1e4f64..1e4, -1e4f64..1e4, -500f64..500.0), 2..8),
            p in (-1e5f64..1e5, -1e5f64..1e5, -1e3f64..1e3),
            delta in (0.01f64..500.0, 0.01f64..500.0),
            gamma in (0.0f64..10.0, 0.0f64..10.0),
            radius in 0.01f64..100.0,
            h in 1e-3f64..1.0,
        ) {
            let points: Vec<[f64; 3]> = pts.iter().map(|&(x, y, z)| [x, y, z]).collect();
            let path = SegmentPath::new(points, radius).unwrap();
            let g = AlosGains {
                look_ahead_h: delta.0,
                look_ahead_v: delta.1,
                gamma_h: gamma.0,
                gamma_v: gamma.1,
                crab_limit: 0.35,
            };
            let mut alos = Alos3d::new(path, g).unwrap();
            let mut obs = LosObserver::default();
            for i in 0..50 {
                let q = [p.0 + i as f64, p.1 - i as f64, p.2];
                let out = alos.step(q, h);
                obs.step(out.psi_ref, h, 0.5);
                prop_assert!(out.psi_ref.is_finite() && out.theta_ref.is_finite());
                prop_assert!(out.errors.cross.is_finite() && out.errors.vertical.is_finite());
                prop_assert!(obs.angle.is_finite() && obs.rate.is_finite());
            }
        }
    }
}
