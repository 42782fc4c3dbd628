//! Reference through timed waypoints (an alternative to the helix of
//! docs/model.md §10): two interpolations, chosen by [`Interpolation`].
//!
//! * [`Interpolation::BoundedHermite`] (the default): quintic Hermite pieces
//!   in time through the waypoints, with the velocity and acceleration at
//!   each waypoint taken from the parabola through it and its neighbours
//!   and scaled down where the path would leave the waypoints' bounding box
//!   by more than a tenth of the shortest leg. C² (ṗd and p̈d continuous),
//!   and it keeps moving through corners.
//! * [`Interpolation::NaturalSpline`]: each coordinate a natural C² cubic
//!   spline in time; it overshoots corners by a large part of a leg.
//!
//! Both continue by straight lines outside the waypoint times, so the
//! desired-angle rates of docs/model.md §10 exist everywhere. The end
//! conditions are documented on [`WaypointPath`].

use alloc::vec::Vec;
use core::fmt;

use super::{ReferencePoint, Trajectory};

/// One timed waypoint in the NED earth frame (z = depth, positive down).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Waypoint {
    /// Time at which the reference passes the waypoint \[s\]
    pub t: f64,
    /// North position \[m\]
    pub x: f64,
    /// East position \[m\]
    pub y: f64,
    /// Depth \[m\]
    pub z: f64,
}

impl Waypoint {
    /// Waypoint at time `t` \[s\] and position (`x`, `y`, `z`) \[m\].
    pub const fn new(t: f64, x: f64, y: f64, z: f64) -> Self {
        Self { t, x, y, z }
    }

    /// The position (x, y, z) \[m\].
    pub const fn position(&self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
}

/// Why a waypoint list cannot define a [`WaypointPath`]. Indices count from 0
/// in the order given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WaypointError {
    /// Fewer than two waypoints.
    TooFew {
        /// Number of waypoints given
        count: usize,
    },
    /// A time or coordinate is NaN or infinite.
    NotFinite {
        /// Index of the waypoint
        index: usize,
        /// Which value: `"t"`, `"x"`, `"y"` or `"z"`
        field: &'static str,
        /// The offending value
        value: f64,
    },
    /// A waypoint's time is not later than its predecessor's.
    TimeNotIncreasing {
        /// Index of the waypoint (≥ 1)
        index: usize,
        /// Its time \[s\]
        t: f64,
        /// Time of waypoint `index − 1` \[s\]
        previous: f64,
    },
    /// A waypoint has no time and the path no `speed` to time it.
    Untimed {
        /// Index of the waypoint
        index: usize,
    },
    /// A waypoint has a time although the path's `speed` times it.
    TimedWithSpeed {
        /// Index of the waypoint
        index: usize,
    },
    /// The constant speed is not positive and finite.
    SpeedNotPositive {
        /// The offending value \[m/s\]
        value: f64,
    },
    /// The corner radius is negative or not finite.
    CornerRadiusNegative {
        /// The offending value \[m\]
        value: f64,
    },
    /// A corner radius on a path timed by its waypoints' `t`.
    CornerRadiusWithoutSpeed,
    /// A waypoint of a speed-timed path lies on its predecessor.
    Coincident {
        /// Index of the waypoint (≥ 1)
        index: usize,
    },
}

impl fmt::Display for WaypointError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::TooFew { count } => {
                write!(f, "a waypoint path needs at least 2 waypoints, got {count}")
            }
            Self::NotFinite {
                index,
                field,
                value,
            } => write!(f, "waypoint {index}: {field} = {value} is not finite"),
            Self::TimeNotIncreasing { index, t, previous } => write!(
                f,
                "waypoint {index}: t = {t} s is not after waypoint {} (t = {previous} s); \
                 waypoint times must be strictly increasing",
                index - 1
            ),
            Self::Untimed { index } => write!(
                f,
                "waypoint {index} has no time t: give every waypoint a t, or none and the path a speed"
            ),
            Self::TimedWithSpeed { index } => write!(
                f,
                "waypoint {index} has a time t although the path's speed times the waypoints: give t or speed, not both"
            ),
            Self::SpeedNotPositive { value } => {
                write!(f, "speed = {value}: must be a positive, finite speed [m/s]")
            }
            Self::CornerRadiusNegative { value } => {
                write!(f, "corner_radius = {value}: must be ≥ 0 and finite [m]")
            }
            Self::CornerRadiusWithoutSpeed => write!(
                f,
                "corner_radius applies to a path timed by speed only: add speed (and drop the waypoints' t) or omit it"
            ),
            Self::Coincident { index } => write!(
                f,
                "waypoint {index} lies on waypoint {}: a speed-timed path needs legs of positive length",
                index - 1
            ),
        }
    }
}

impl core::error::Error for WaypointError {}

/// How a [`WaypointPath`] joins its waypoints (the scenario key
/// `trajectory.interpolation`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Interpolation {
    /// Quintic Hermite pieces with bounded overshoot (`"bounded_hermite"`):
    /// see [`WaypointPath`].
    #[default]
    BoundedHermite,
    /// Natural C² cubic spline per coordinate (`"natural_spline"`).
    NaturalSpline,
}

impl Interpolation {
    /// The name written in scenario files.
    pub const fn name(self) -> &'static str {
        match self {
            Self::BoundedHermite => "bounded_hermite",
            Self::NaturalSpline => "natural_spline",
        }
    }
}

/// Largest distance the [`Interpolation::BoundedHermite`] path may leave
/// the waypoints' bounding box, as a share of the shortest leg.
pub const MAX_OVERSHOOT: f64 = 0.1;

/// The share of the shortest leg the construction aims below (a margin
/// under [`MAX_OVERSHOOT`] for the excursion between its check points).
const OVERSHOOT_TARGET: f64 = 0.095;

/// Check points per piece of the overshoot limiter.
const OVERSHOOT_SAMPLES: u32 = 64;

/// Factor by which the limiter shrinks the waypoint velocities and
/// accelerations of a piece that leaves the box too far, per round.
const SHRINK: f64 = 0.9;

/// Rounds of the limiter (0.9^200 ≈ 7e-10: the pieces are then straight).
const MAX_ROUNDS: u32 = 200;

/// One piece on \[t0, t0 + h\]: per axis, p(s) = c0 + c1 s + … + c5 s⁵
/// with s = t − t0 (c4 = c5 = 0 for the cubic spline).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Segment {
    t0: f64,
    coeffs: [[f64; 6]; 3],
}

impl Segment {
    fn eval(&self, s: f64) -> ReferencePoint {
        let mut rp = ReferencePoint::default();
        for (k, [c0, c1, c2, c3, c4, c5]) in self.coeffs.into_iter().enumerate() {
            rp.p[k] = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))));
            rp.dp[k] = c1 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)));
            rp.ddp[k] = 2.0 * c2 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5));
        }
        rp
    }

    fn jerk(&self, s: f64) -> [f64; 3] {
        self.coeffs
            .map(|[_, _, _, c3, c4, c5]| 6.0 * c3 + s * (24.0 * c4 + s * 60.0 * c5))
    }

    /// The piece that holds `t` (inside the waypoint times).
    fn holding(segments: &[Segment], t: f64) -> &Segment {
        let i = segments.partition_point(|s| s.t0 <= t).saturating_sub(1);
        &segments[i]
    }
}

/// Reference through timed waypoints (t_i, x_i, y_i, z_i), passing
/// waypoint i at time t_i, continued by straight lines outside the
/// waypoint times.
///
/// # Interpolations
///
/// **Bounded Hermite** ([`Interpolation::BoundedHermite`], the default).
/// Piece i is the quintic in time with position, velocity and acceleration
/// (p_i, v_i, a_i) at t_i and (p_{i+1}, v_{i+1}, a_{i+1}) at t_{i+1}. With
/// leg velocities Δ_i = (p_{i+1} − p_i)/h_i, h_i = t_{i+1} − t_i, an inner
/// waypoint takes the derivatives of the parabola through it and its two
/// neighbours,
///
/// ```text
/// v_i = (h_i Δ_{i−1} + h_{i−1} Δ_i) / (h_{i−1} + h_i),   a_i = 2 (Δ_i − Δ_{i−1}) / (h_{i−1} + h_i),
/// ```
///
/// and the first and last take their leg's velocity and a = 0. Then v and a
/// of the two ends of any piece that leaves the waypoints' bounding box by
/// more than 9.5 % of the shortest leg (checked at 64 points per piece)
/// are shrunk by 0.9, round after round, until none does: the path leaves
/// the box by at most [`MAX_OVERSHOOT`] (10 %) of the shortest leg. The
/// velocity at a corner is not zero (it points between the two legs), so
/// the reference keeps moving through it, unlike a monotone cubic per axis.
/// Waypoints on a line at constant velocity give exactly that line.
///
/// **Natural spline** ([`Interpolation::NaturalSpline`]). Each coordinate is
/// a C² cubic spline in time with p̈d = 0 at the first and the last waypoint;
/// the end velocities are whatever the data imply. It overshoots: a square
/// of 50-m legs gives a reference that leaves the square by more than 5 m.
///
/// # End conditions
///
/// Both interpolations have p̈d = 0 at the first and the last waypoint, and
/// outside \[t_first, t_last\] the path continues along a straight line
/// with the end velocity (p̈d = 0), which joins the pieces with continuous
/// position, velocity *and* acceleration: the reference is C² for every t.
/// Before the first waypoint the line runs backwards with the start
/// velocity; after the last one it runs on with the end velocity. Two
/// waypoints give the straight line through them.
///
/// The desired yaw needs ρd > 0 (docs/model.md §10); a path can pass
/// through ρd = 0 (for instance when it reverses, or stops on a leg between
/// two equal waypoints), so callers should check
/// [`WaypointPath::min_horizontal_speed`] over the simulated interval.
///
/// Build it with [`WaypointPath::new`] (the default interpolation),
/// [`WaypointPath::with_interpolation`] or `TryFrom<Vec<Waypoint>>`. With
/// the `serde` feature it (de)serializes as
/// `{ interpolation = "bounded_hermite", waypoints = [{ t, x, y, z }, …] }`
/// (`interpolation` may be omitted) and is validated while deserializing.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "WaypointSpec", into = "WaypointSpec")
)]
pub struct WaypointPath {
    interpolation: Interpolation,
    /// The constant-speed timing, if the waypoints were timed by it.
    timing: Option<ConstantSpeed>,
    waypoints: Vec<Waypoint>,
    /// `waypoints.len() − 1` pieces; piece i spans waypoints i and i + 1.
    segments: Vec<Segment>,
    /// ṗd at the first waypoint (velocity of the line before it) \[m/s\]
    start_velocity: [f64; 3],
    /// ṗd at the last waypoint (velocity of the line after it) \[m/s\]
    end_velocity: [f64; 3],
}

impl WaypointPath {
    /// The default ([`Interpolation::BoundedHermite`]) path through
    /// `waypoints`. Requires at least two waypoints, finite values and
    /// strictly increasing times.
    pub fn new(waypoints: Vec<Waypoint>) -> Result<Self, WaypointError> {
        Self::with_interpolation(waypoints, Interpolation::default())
    }

    /// The path through `waypoints` joined by `interpolation`; the
    /// requirements of [`Self::new`].
    pub fn with_interpolation(
        waypoints: Vec<Waypoint>,
        interpolation: Interpolation,
    ) -> Result<Self, WaypointError> {
        validate(&waypoints)?;
        let segments = match interpolation {
            Interpolation::BoundedHermite => bounded_hermite(&waypoints),
            Interpolation::NaturalSpline => natural_spline(&waypoints),
        };
        Ok(Self::from_segments(
            interpolation,
            None,
            waypoints,
            segments,
        ))
    }

    /// The path at constant `speed` \[m/s\] along the straight legs
    /// between the untimed `points` (NED \[m\]), each inner corner cut by
    /// a blend of tangent distance d = min(R tan(α/2), half of either leg)
    /// for the turning angle α and the corner radius R =
    /// `timing.corner_radius` \[m\] (0: sharp corners). A leg is the
    /// straight line at velocity V u (u its direction); a blend is the
    /// quintic over 2d/V from the point d before the corner to the point d
    /// after it, with velocities V u_in, V u_out and zero acceleration at
    /// both ends, so the reference is C²; between the two legs' directions
    /// its speed dips slightly below V. The first point is passed at t = 0,
    /// an inner one at the middle of its blend, the last one at the path
    /// length over V. The interpolation is not used.
    pub fn at_constant_speed(
        points: &[[f64; 3]],
        timing: ConstantSpeed,
    ) -> Result<Self, WaypointError> {
        let ConstantSpeed {
            speed,
            corner_radius,
        } = timing;
        if !(speed > 0.0 && speed.is_finite()) {
            return Err(WaypointError::SpeedNotPositive { value: speed });
        }
        if !(corner_radius >= 0.0 && corner_radius.is_finite()) {
            return Err(WaypointError::CornerRadiusNegative {
                value: corner_radius,
            });
        }
        // Finite values, at least two points (the times are checked below).
        validate(
            &points
                .iter()
                .enumerate()
                .map(|(i, p)| Waypoint::new(i as f64, p[0], p[1], p[2]))
                .collect::<Vec<_>>(),
        )?;
        let n = points.len();
        let legs: Vec<([f64; 3], f64)> = points
            .windows(2)
            .map(|w| {
                let length = distance(w[0], w[1]);
                (
                    core::array::from_fn(|k| (w[1][k] - w[0][k]) / length),
                    length,
                )
            })
            .collect();
        if let Some(i) = legs.iter().position(|(_, l)| *l <= 0.0) {
            return Err(WaypointError::Coincident { index: i + 1 });
        }
        // Tangent distance of each corner (0 at the two ends).
        let cut: Vec<f64> = (0..n)
            .map(|i| {
                if i == 0 || i == n - 1 {
                    return 0.0;
                }
                let ((a, la), (b, lb)) = (legs[i - 1], legs[i]);
                let dot: f64 = (0..3).map(|k| a[k] * b[k]).sum();
                let cross = [
                    a[1] * b[2] - a[2] * b[1],
                    a[2] * b[0] - a[0] * b[2],
                    a[0] * b[1] - a[1] * b[0],
                ];
                let sin = crate::math::sqrt(cross.iter().map(|c| c * c).sum());
                // tan(α/2) = sin α / (1 + cos α); a reversal takes the half legs.
                let wanted = if 1.0 + dot > 0.0 {
                    corner_radius * sin / (1.0 + dot)
                } else {
                    f64::INFINITY
                };
                wanted.min(0.5 * la).min(0.5 * lb)
            })
            .collect();
        let mut segments = Vec::with_capacity(2 * n);
        let mut waypoints = Vec::with_capacity(n);
        let mut t = 0.0;
        waypoints.push(Waypoint::new(0.0, points[0][0], points[0][1], points[0][2]));
        for (i, &(u, length)) in legs.iter().enumerate() {
            let v = u.map(|x| x * speed);
            let start: [f64; 3] = core::array::from_fn(|k| points[i][k] + cut[i] * u[k]);
            let straight = length - cut[i] - cut[i + 1];
            if straight > 0.0 {
                segments.push(Segment {
                    t0: t,
                    coeffs: core::array::from_fn(|k| [start[k], v[k], 0.0, 0.0, 0.0, 0.0]),
                });
                t += straight / speed;
            }
            let corner = points[i + 1];
            if i + 1 == n - 1 {
                waypoints.push(Waypoint::new(t, corner[0], corner[1], corner[2]));
            } else if cut[i + 1] > 0.0 {
                let d = cut[i + 1];
                let next = legs[i + 1].0;
                let k0 = Knot {
                    t,
                    p: core::array::from_fn(|k| corner[k] - d * u[k]),
                    v,
                    a: [0.0; 3],
                };
                let k1 = Knot {
                    t: t + 2.0 * d / speed,
                    p: core::array::from_fn(|k| corner[k] + d * next[k]),
                    v: next.map(|x| x * speed),
                    a: [0.0; 3],
                };
                segments.push(quintic(&k0, &k1));
                waypoints.push(Waypoint::new(
                    t + d / speed,
                    corner[0],
                    corner[1],
                    corner[2],
                ));
                t = k1.t;
            } else {
                waypoints.push(Waypoint::new(t, corner[0], corner[1], corner[2]));
            }
        }
        Ok(Self::from_segments(
            Interpolation::default(),
            Some(timing),
            waypoints,
            segments,
        ))
    }

    fn from_segments(
        interpolation: Interpolation,
        timing: Option<ConstantSpeed>,
        waypoints: Vec<Waypoint>,
        segments: Vec<Segment>,
    ) -> Self {
        let first = segments[0].eval(0.0);
        let last = &segments[segments.len() - 1];
        let span = waypoints[waypoints.len() - 1].t - last.t0;
        let end = last.eval(span);
        Self {
            interpolation,
            timing,
            waypoints,
            segments,
            start_velocity: first.dp,
            end_velocity: end.dp,
        }
    }

    /// How the waypoints are joined.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// The waypoints, as given.
    pub fn waypoints(&self) -> &[Waypoint] {
        &self.waypoints
    }

    /// Time of the first waypoint \[s\].
    pub fn start_time(&self) -> f64 {
        self.waypoints[0].t
    }

    /// Time of the last waypoint \[s\]; beyond it the path is a straight line.
    pub fn end_time(&self) -> f64 {
        self.waypoints[self.waypoints.len() - 1].t
    }

    /// The slowest point of the horizontal speed ρd = sqrt(ẋd² + ẏd²) on
    /// \[`t0`, `t1`\] (either order): `(t, ρd(t))`. Exact up to rounding:
    /// ρd² is a polynomial on each piece, so its minimum lies at an end of
    /// the piece (or of the interval) or at a real root of its derivative,
    /// and every such root is found (between the roots of the next
    /// derivative, where it is monotone); the straight continuations have a
    /// constant speed. NaN (speed and time) if `t0` or `t1` is not finite.
    ///
    /// Use it to reject a path on which the desired yaw ψd is undefined
    /// (ρd → 0, docs/model.md §10).
    pub fn min_horizontal_speed(&self, t0: f64, t1: f64) -> (f64, f64) {
        if !(t0.is_finite() && t1.is_finite()) {
            return (f64::NAN, f64::NAN);
        }
        let (lo, hi) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
        let mut times = Vec::from([lo, hi]);
        let ends = self.segments.iter().skip(1).map(|s| s.t0);
        let ends: Vec<f64> = ends.chain([self.end_time()]).collect();
        for (segment, &end) in self.segments.iter().zip(&ends) {
            let (a, b) = (segment.t0.max(lo), end.min(hi));
            if a > b {
                continue;
            }
            times.extend([a, b]);
            let slope = segment.horizontal_speed_squared_slope();
            let roots = real_roots(&slope, a - segment.t0, b - segment.t0);
            times.extend(roots.into_iter().map(|s| segment.t0 + s));
        }
        times
            .into_iter()
            .map(|t| (t, self.sample(t).horizontal_speed()))
            .fold((f64::NAN, f64::INFINITY), |slowest, point| {
                if point.1.is_nan() || point.1 < slowest.1 {
                    point
                } else {
                    slowest
                }
            })
    }
}

impl Segment {
    /// d(ẋ² + ẏ²)/ds on the piece, a polynomial of degree ≤ 7 in s
    /// (coefficients from the constant term).
    fn horizontal_speed_squared_slope(&self) -> [f64; 8] {
        let mut slope = [0.0; 8];
        for [_, c1, c2, c3, c4, c5] in &self.coeffs[..2] {
            let v = [*c1, 2.0 * c2, 3.0 * c3, 4.0 * c4, 5.0 * c5];
            let a = [v[1], 2.0 * v[2], 3.0 * v[3], 4.0 * v[4]];
            // 2 v(s) a(s)
            for (i, vi) in v.iter().enumerate() {
                for (j, aj) in a.iter().enumerate() {
                    slope[i + j] += 2.0 * vi * aj;
                }
            }
        }
        slope
    }
}

/// The real roots in \[`a`, `b`\] of the polynomial `p` (coefficients from
/// the constant term), in increasing order. Between two consecutive roots
/// of its derivative (found the same way) a polynomial is monotone, so it
/// has a root there exactly when it changes sign, and bisection finds it.
/// The zero polynomial has none (a constant has no interior extremum).
fn real_roots(p: &[f64], a: f64, b: f64) -> Vec<f64> {
    let degree = p.iter().rposition(|c| *c != 0.0).unwrap_or(0);
    if degree == 0 || a > b {
        return Vec::new();
    }
    let p = &p[..=degree];
    let eval = |s: f64| p.iter().rev().fold(0.0, |acc, c| acc * s + c);
    let derivative: Vec<f64> = (1..=degree).map(|i| i as f64 * p[i]).collect();
    let mut knots = Vec::from([a]);
    knots.extend(real_roots(&derivative, a, b));
    knots.push(b);
    let mut roots = Vec::new();
    for w in knots.windows(2) {
        let (mut l, mut r) = (w[0], w[1]);
        let (pl, pr) = (eval(l), eval(r));
        if pl == 0.0 {
            roots.push(l);
        } else if pl.signum() != pr.signum() && pr != 0.0 {
            // Monotone on [l, r]: halve until the floats meet.
            loop {
                let m = 0.5 * (l + r);
                if m <= l || m >= r {
                    break;
                }
                if eval(m).signum() == pl.signum() {
                    l = m;
                } else {
                    r = m;
                }
            }
            roots.push(0.5 * (l + r));
        }
    }
    if eval(b) == 0.0 {
        roots.push(b);
    }
    roots.dedup();
    roots
}

impl Trajectory for WaypointPath {
    fn sample(&self, t: f64) -> ReferencePoint {
        let end = &self.waypoints[self.waypoints.len() - 1];
        if t >= end.t {
            return line_from(end, self.end_velocity, t);
        }
        let first = &self.waypoints[0];
        // NaN takes this branch too (yielding NaN positions, no panic).
        if t < first.t || t.is_nan() {
            return line_from(first, self.start_velocity, t);
        }
        let segment = Segment::holding(&self.segments, t);
        segment.eval(t - segment.t0)
    }

    /// Zero on the straight continuations (and at NaN: NaN).
    fn jerk(&self, t: f64) -> [f64; 3] {
        let (first, end) = (
            &self.waypoints[0],
            &self.waypoints[self.waypoints.len() - 1],
        );
        if t.is_nan() {
            return [f64::NAN; 3];
        }
        if t >= end.t || t < first.t {
            return [0.0; 3];
        }
        let segment = Segment::holding(&self.segments, t);
        segment.jerk(t - segment.t0)
    }
}

impl TryFrom<Vec<Waypoint>> for WaypointPath {
    type Error = WaypointError;

    fn try_from(waypoints: Vec<Waypoint>) -> Result<Self, WaypointError> {
        Self::new(waypoints)
    }
}

/// Constant-speed timing of a waypoint path (the scenario keys
/// `trajectory.speed` and `trajectory.corner_radius`): see
/// [`WaypointPath::at_constant_speed`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ConstantSpeed {
    /// Speed along the path V \[m/s\] (> 0).
    pub speed: f64,
    /// Corner radius R \[m\] (≥ 0; 0 gives sharp corners).
    pub corner_radius: f64,
}

/// One waypoint as written: its time may be omitted on a speed-timed path.
#[cfg(feature = "serde")]
#[derive(
    Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize, crate::key_table::KeyTable,
)]
#[serde(deny_unknown_fields)]
pub struct WaypointEntry {
    /// Time the reference passes the waypoint \[s\] (omitted with `speed`); at least two,
    /// strictly increasing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t: Option<f64>,
    /// North position \[m\] of waypoint i.
    pub x: f64,
    /// East position \[m\] of waypoint i.
    pub y: f64,
    /// Depth \[m\] of waypoint i, positive down.
    pub z: f64,
}

/// Serialized form of a [`WaypointPath`]:
/// `{ interpolation, speed, corner_radius, waypoints = [...] }`, the
/// waypoints timed by their `t` or, with `speed`, by the constant speed.
#[cfg(feature = "serde")]
#[derive(
    Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize, crate::key_table::KeyTable,
)]
#[serde(deny_unknown_fields)]
pub struct WaypointSpec {
    /// How timed waypoints are joined: `bounded_hermite` (default) or `natural_spline`, written
    /// `"bounded_hermite"` (C² quintic pieces that leave the waypoints' bounding box by at most
    /// 10 % of the shortest leg and keep moving through corners) or `"natural_spline"` (C²
    /// cubic spline per axis, which overshoots corners).
    #[serde(default)]
    pub interpolation: Interpolation,
    /// Constant speed along the path that times the waypoints \[m/s\], exclusive with their `t`
    /// (> 0): straight legs at V, each corner blended by a C² quintic (docs/remus100.md §12),
    /// `interpolation` then does not apply; none by default (timed by `t`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
    /// Corner radius of a speed-timed path \[m\] (0 when omitted): each corner is cut at the
    /// tangent distance min(R tan(α/2), half of either leg) for the turning angle α (≥ 0; 0
    /// gives sharp corners).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner_radius: Option<f64>,
    /// The waypoints, in path order.
    pub waypoints: Vec<WaypointEntry>,
}

#[cfg(feature = "serde")]
impl TryFrom<WaypointSpec> for WaypointPath {
    type Error = WaypointError;

    fn try_from(spec: WaypointSpec) -> Result<Self, WaypointError> {
        let w = &spec.waypoints;
        match spec.speed {
            Some(speed) => {
                if let Some(index) = w.iter().position(|e| e.t.is_some()) {
                    return Err(WaypointError::TimedWithSpeed { index });
                }
                let points: Vec<[f64; 3]> = w.iter().map(|e| [e.x, e.y, e.z]).collect();
                Self::at_constant_speed(
                    &points,
                    ConstantSpeed {
                        speed,
                        corner_radius: spec.corner_radius.unwrap_or(0.0),
                    },
                )
            }
            None => {
                if let Some(index) = w.iter().position(|e| e.t.is_none()) {
                    return Err(WaypointError::Untimed { index });
                }
                if spec.corner_radius.is_some() {
                    return Err(WaypointError::CornerRadiusWithoutSpeed);
                }
                let timed = w
                    .iter()
                    .map(|e| Waypoint::new(e.t.unwrap_or(f64::NAN), e.x, e.y, e.z))
                    .collect();
                Self::with_interpolation(timed, spec.interpolation)
            }
        }
    }
}

#[cfg(feature = "serde")]
impl From<WaypointPath> for WaypointSpec {
    fn from(path: WaypointPath) -> Self {
        let timing = path.timing;
        Self {
            interpolation: path.interpolation,
            speed: timing.map(|t| t.speed),
            corner_radius: timing.map(|t| t.corner_radius),
            waypoints: path
                .waypoints
                .iter()
                .map(|w| WaypointEntry {
                    t: timing.is_none().then_some(w.t),
                    x: w.x,
                    y: w.y,
                    z: w.z,
                })
                .collect(),
        }
    }
}

/// Straight line through waypoint `w` with velocity `v`, at time `t`.
fn line_from(w: &Waypoint, v: [f64; 3], t: f64) -> ReferencePoint {
    let s = t - w.t;
    let p0 = w.position();
    ReferencePoint {
        p: [p0[0] + v[0] * s, p0[1] + v[1] * s, p0[2] + v[2] * s],
        dp: v,
        ddp: [0.0; 3],
    }
}

fn validate(waypoints: &[Waypoint]) -> Result<(), WaypointError> {
    if waypoints.len() < 2 {
        return Err(WaypointError::TooFew {
            count: waypoints.len(),
        });
    }
    for (index, w) in waypoints.iter().enumerate() {
        for (field, value) in [("t", w.t), ("x", w.x), ("y", w.y), ("z", w.z)] {
            if !value.is_finite() {
                return Err(WaypointError::NotFinite {
                    index,
                    field,
                    value,
                });
            }
        }
    }
    for (index, pair) in waypoints.windows(2).enumerate() {
        if pair[1].t <= pair[0].t {
            return Err(WaypointError::TimeNotIncreasing {
                index: index + 1,
                t: pair[1].t,
                previous: pair[0].t,
            });
        }
    }
    Ok(())
}

/// Natural cubic spline through validated waypoints (n ≥ 2, times strictly
/// increasing), all three axes at once.
///
/// Unknowns are the second derivatives M_i at the knots with M_0 = M_{n−1} = 0;
/// interior rows h_{i−1} M_{i−1} + 2 (h_{i−1} + h_i) M_i + h_i M_{i+1}
/// = 6 (Δ_i − Δ_{i−1}), Δ_i = (y_{i+1} − y_i) / h_i, form a strictly
/// diagonally dominant tridiagonal system, solved by the Thomas algorithm
/// without pivoting.
fn natural_spline(w: &[Waypoint]) -> Vec<Segment> {
    let n = w.len();
    let h: Vec<f64> = w.windows(2).map(|p| p[1].t - p[0].t).collect();
    let slope = |i: usize, k: usize| (w[i + 1].position()[k] - w[i].position()[k]) / h[i];

    // Forward sweep over interior knots 1..n−1: c' (normalised super-diagonal)
    // and r' (normalised right-hand side) per axis.
    let mut c_prime = alloc::vec![0.0; n];
    let mut r_prime = alloc::vec![[0.0; 3]; n];
    for i in 1..n - 1 {
        let (sub, sup) = (h[i - 1], h[i]);
        let denom = 2.0 * (sub + sup) - sub * c_prime[i - 1];
        c_prime[i] = sup / denom;
        let prev = r_prime[i - 1];
        r_prime[i] = core::array::from_fn(|k| {
            let rhs = 6.0 * (slope(i, k) - slope(i - 1, k));
            (rhs - sub * prev[k]) / denom
        });
    }
    // Back substitution; m[0] and m[n − 1] stay 0 (natural ends).
    let mut m = alloc::vec![[0.0; 3]; n];
    for i in (1..n - 1).rev() {
        let next = m[i + 1];
        m[i] = core::array::from_fn(|k| r_prime[i][k] - c_prime[i] * next[k]);
    }

    (0..n - 1)
        .map(|i| {
            let hi = h[i];
            let y = w[i].position();
            let mut coeffs = [[0.0; 6]; 3];
            for (k, c) in coeffs.iter_mut().enumerate() {
                let (m0, m1) = (m[i][k], m[i + 1][k]);
                *c = [
                    y[k],
                    slope(i, k) - hi * (2.0 * m0 + m1) / 6.0,
                    m0 / 2.0,
                    (m1 - m0) / (6.0 * hi),
                    0.0,
                    0.0,
                ];
            }
            Segment { t0: w[i].t, coeffs }
        })
        .collect()
}

/// Position, velocity and acceleration of the path at one waypoint.
#[derive(Clone, Copy)]
struct Knot {
    t: f64,
    p: [f64; 3],
    v: [f64; 3],
    a: [f64; 3],
}

/// The quintic on \[k0.t, k1.t\] with the derivatives of both knots, in
/// powers of s = t − k0.t.
fn quintic(k0: &Knot, k1: &Knot) -> Segment {
    let h = k1.t - k0.t;
    let coeffs = core::array::from_fn(|k| {
        let (p0, v0, a0) = (k0.p[k], k0.v[k], k0.a[k]);
        // What the quadratic Taylor polynomial of knot 0 misses at knot 1.
        let d = k1.p[k] - p0 - v0 * h - 0.5 * a0 * h * h;
        let e = k1.v[k] - v0 - a0 * h;
        let f = k1.a[k] - a0;
        let (h2, h3) = (h * h, h * h * h);
        [
            p0,
            v0,
            0.5 * a0,
            (10.0 * d - 4.0 * e * h + 0.5 * f * h2) / h3,
            (-15.0 * d + 7.0 * e * h - f * h2) / (h3 * h),
            (6.0 * d - 3.0 * e * h + 0.5 * f * h2) / (h3 * h2),
        ]
    });
    Segment { t0: k0.t, coeffs }
}

/// The [`Interpolation::BoundedHermite`] pieces through validated
/// waypoints (n ≥ 2, times strictly increasing); see [`WaypointPath`].
fn bounded_hermite(w: &[Waypoint]) -> Vec<Segment> {
    let n = w.len();
    let h: Vec<f64> = w.windows(2).map(|p| p[1].t - p[0].t).collect();
    let leg: Vec<[f64; 3]> = w
        .windows(2)
        .zip(&h)
        .map(|(p, h)| core::array::from_fn(|k| (p[1].position()[k] - p[0].position()[k]) / h))
        .collect();
    let knots: Vec<Knot> = (0..n)
        .map(|i| {
            let (v, a) = if i == 0 {
                (leg[0], [0.0; 3])
            } else if i == n - 1 {
                (leg[n - 2], [0.0; 3])
            } else {
                let (hl, hr) = (h[i - 1], h[i]);
                let sum = hl + hr;
                (
                    core::array::from_fn(|k| (hr * leg[i - 1][k] + hl * leg[i][k]) / sum),
                    core::array::from_fn(|k| 2.0 * (leg[i][k] - leg[i - 1][k]) / sum),
                )
            };
            Knot {
                t: w[i].t,
                p: w[i].position(),
                v,
                a,
            }
        })
        .collect();

    let (lo, hi) = bounding_box(w);
    let shortest = w
        .windows(2)
        .map(|p| distance(p[0].position(), p[1].position()))
        .fold(f64::INFINITY, f64::min);
    let allowed = OVERSHOOT_TARGET * shortest;
    let excursion = |segment: &Segment, span: f64| {
        (1..OVERSHOOT_SAMPLES)
            .map(|j| {
                segment
                    .eval(span * f64::from(j) / f64::from(OVERSHOOT_SAMPLES))
                    .p
            })
            .flat_map(|p| (0..3).map(move |k| (lo[k] - p[k]).max(p[k] - hi[k])))
            .fold(0.0, f64::max)
    };

    let mut scale = alloc::vec![1.0; n];
    let build = |scale: &[f64]| -> Vec<Segment> {
        let scaled: Vec<Knot> = knots
            .iter()
            .zip(scale)
            .map(|(k, s)| Knot {
                v: k.v.map(|x| x * s),
                a: k.a.map(|x| x * s),
                ..*k
            })
            .collect();
        scaled.windows(2).map(|k| quintic(&k[0], &k[1])).collect()
    };
    let mut segments = build(&scale);
    if allowed <= 0.0 {
        // Coincident waypoints: no leg to measure against.
        return segments;
    }
    for _ in 0..MAX_ROUNDS {
        let mut within = true;
        for (i, segment) in segments.iter().enumerate() {
            if excursion(segment, h[i]) > allowed {
                within = false;
                scale[i] *= SHRINK;
                scale[i + 1] *= SHRINK;
            }
        }
        if within {
            break;
        }
        segments = build(&scale);
    }
    segments
}

/// The smallest and the largest coordinates of the waypoints, per axis.
fn bounding_box(w: &[Waypoint]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in w.iter().map(Waypoint::position) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// Euclidean distance of two points.
fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    crate::math::sqrt((0..3).map(|k| (b[k] - a[k]) * (b[k] - a[k])).sum())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::StraightLine;
    use alloc::string::ToString;
    use alloc::vec;
    use proptest::prelude::*;

    fn central<F: Fn(f64) -> f64>(f: F, t: f64) -> f64 {
        let h = 1e-5;
        (f(t + h) - f(t - h)) / (2.0 * h)
    }

    const BOTH: [Interpolation; 2] = [Interpolation::BoundedHermite, Interpolation::NaturalSpline];

    /// A curving, climbing and diving path with uneven time spacing.
    fn sample_path() -> WaypointPath {
        sample_path_with(Interpolation::default())
    }

    fn sample_path_with(interpolation: Interpolation) -> WaypointPath {
        WaypointPath::with_interpolation(
            vec![
                Waypoint::new(0.0, 0.0, 0.0, 0.0),
                Waypoint::new(12.0, 10.0, 3.0, 2.0),
                Waypoint::new(20.0, 16.0, 9.0, 2.5),
                Waypoint::new(35.0, 20.0, 25.0, 1.0),
                Waypoint::new(41.0, 18.0, 31.0, 4.0),
            ],
            interpolation,
        )
        .expect("valid waypoints")
    }

    fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
        assert!((a - b).abs() <= tol, "{what}: {a} vs {b}");
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for interpolation in BOTH {
            let path = sample_path_with(interpolation);
            // Inside pieces, near knots, and on the lines before and after.
            for t in [-5.0, 0.5, 6.0, 11.9, 12.1, 27.0, 36.5, 40.9, 41.5, 60.0] {
                let rp = path.sample(t);
                for i in 0..3 {
                    assert_close(central(|s| path.sample(s).p[i], t), rp.dp[i], 1e-8, "dp");
                    assert_close(central(|s| path.sample(s).dp[i], t), rp.ddp[i], 1e-8, "ddp");
                    let jerk = central(|s| path.sample(s).ddp[i], t);
                    assert_close(jerk, path.jerk(t)[i], 1e-8, "jerk");
                }
            }
        }
    }

    #[test]
    fn passes_through_every_waypoint_exactly() {
        for interpolation in BOTH {
            let path = sample_path_with(interpolation);
            for w in path.waypoints() {
                assert_eq!(path.sample(w.t).p, w.position(), "at t = {}", w.t);
            }
        }
    }

    #[test]
    fn velocity_and_acceleration_are_continuous_at_every_knot() {
        for interpolation in BOTH {
            continuous_at_every_knot(&sample_path_with(interpolation));
        }
    }

    fn continuous_at_every_knot(path: &WaypointPath) {
        let wps = path.waypoints();
        let last = wps.len() - 1;
        for j in 0..=last {
            // Left limit: the piece (or the start line) ending at knot j.
            let left = if j == 0 {
                line_from(&wps[0], path.start_velocity, wps[0].t)
            } else {
                path.segments[j - 1].eval(wps[j].t - wps[j - 1].t)
            };
            let right = path.sample(wps[j].t);
            for k in 0..3 {
                assert_close(left.p[k], right.p[k], 1e-9, "p");
                assert_close(left.dp[k], right.dp[k], 1e-9, "dp");
                assert_close(left.ddp[k], right.ddp[k], 1e-9, "ddp");
            }
        }
        // Natural ends: zero acceleration where the lines take over.
        for t in [wps[0].t, wps[last].t] {
            let inside = path.segments[if t == wps[0].t { 0 } else { last - 1 }];
            let a = inside.eval(t - inside.t0).ddp;
            assert!(a.iter().all(|v| v.abs() < 1e-12), "{a:?}");
        }
    }

    #[test]
    fn the_quintic_matches_its_knots() {
        let k0 = Knot {
            t: 2.0,
            p: [1.0, -2.0, 3.0],
            v: [0.5, 0.1, -0.2],
            a: [0.01, -0.03, 0.0],
        };
        let k1 = Knot {
            t: 7.0,
            p: [4.0, 1.0, 2.5],
            v: [-0.3, 0.7, 0.0],
            a: [0.2, 0.0, -0.05],
        };
        let segment = quintic(&k0, &k1);
        for (knot, s) in [(k0, 0.0), (k1, 5.0)] {
            let rp = segment.eval(s);
            for k in 0..3 {
                assert_close(rp.p[k], knot.p[k], 1e-12, "p");
                assert_close(rp.dp[k], knot.v[k], 1e-12, "v");
                assert_close(rp.ddp[k], knot.a[k], 1e-12, "a");
            }
        }
    }

    /// A square of 50-m legs, 50 s per leg, back to its start.
    fn square(interpolation: Interpolation) -> WaypointPath {
        WaypointPath::with_interpolation(
            vec![
                Waypoint::new(0.0, 0.0, 0.0, 0.0),
                Waypoint::new(50.0, 50.0, 0.0, 0.0),
                Waypoint::new(100.0, 50.0, 50.0, 0.0),
                Waypoint::new(150.0, 0.0, 50.0, 0.0),
                Waypoint::new(200.0, 0.0, 0.0, 0.0),
            ],
            interpolation,
        )
        .expect("valid waypoints")
    }

    /// Largest distance of `path` outside its waypoints' bounding box on
    /// [t_first, t_last], and its smallest horizontal speed there, from
    /// `samples` evenly spaced times.
    fn excursion_and_slowest(path: &WaypointPath, samples: u32) -> (f64, f64) {
        let (lo, hi) = bounding_box(path.waypoints());
        let (t0, t1) = (path.start_time(), path.end_time());
        let mut out = 0.0f64;
        let mut slowest = f64::INFINITY;
        for j in 0..=samples {
            let rp = path.sample(t0 + (t1 - t0) * f64::from(j) / f64::from(samples));
            for k in 0..3 {
                out = out.max(lo[k] - rp.p[k]).max(rp.p[k] - hi[k]);
            }
            slowest = slowest.min(rp.horizontal_speed());
        }
        (out, slowest)
    }

    fn shortest_leg(path: &WaypointPath) -> f64 {
        path.waypoints()
            .windows(2)
            .map(|p| distance(p[0].position(), p[1].position()))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn a_square_stays_near_its_box_and_keeps_moving() {
        let path = square(Interpolation::BoundedHermite);
        let (out, slowest) = excursion_and_slowest(&path, 20_000);
        assert!(out <= MAX_OVERSHOOT * 50.0, "leaves the box by {out} m");
        assert!(slowest > 0.1, "horizontal speed down to {slowest} m/s");
        // Through each corner at a speed between the legs' directions.
        for (t, v) in [
            (50.0, [0.5, 0.5]),
            (100.0, [-0.5, 0.5]),
            (150.0, [-0.5, -0.5]),
        ] {
            let dp = path.sample(t).dp;
            assert!(
                dp[0] * v[0] > 0.0 && dp[1] * v[1] > 0.0,
                "at t = {t}: {dp:?}"
            );
        }
        // The natural spline overshoots the same square by more than 10 %.
        let (out, _) = excursion_and_slowest(&square(Interpolation::NaturalSpline), 20_000);
        assert!(out > MAX_OVERSHOOT * 50.0, "natural spline: {out} m");
    }

    #[test]
    fn collinear_constant_speed_waypoints_give_the_line() {
        let line = StraightLine {
            start: [4.0, -3.0, 10.0],
            heading: 0.7,
            speed: 1.3,
            depth_rate: 0.15,
        };
        let times = [-2.0, 1.0, 1.5, 9.0, 20.0, 21.0];
        let wps: Vec<Waypoint> = times
            .iter()
            .map(|&t| {
                let p = line.sample(t).p;
                Waypoint::new(t, p[0], p[1], p[2])
            })
            .collect();
        for interpolation in BOTH {
            let path = WaypointPath::with_interpolation(wps.clone(), interpolation)
                .expect("valid waypoints");
            for t in [-10.0, -2.0, 0.0, 1.2, 5.0, 14.0, 21.0, 30.0] {
                let (a, b) = (path.sample(t), line.sample(t));
                for k in 0..3 {
                    assert_close(a.p[k], b.p[k], 1e-9, "p");
                    assert_close(a.dp[k], b.dp[k], 1e-9, "dp");
                    assert_close(a.ddp[k], b.ddp[k], 1e-9, "ddp");
                }
            }
            assert_close(path.min_horizontal_speed(-5.0, 25.0).1, 1.3, 1e-9, "ρd");
        }
    }

    #[test]
    fn two_waypoints_give_a_straight_line() {
        for interpolation in BOTH {
            let path = WaypointPath::with_interpolation(
                vec![
                    Waypoint::new(1.0, 0.0, 0.0, 5.0),
                    Waypoint::new(11.0, 10.0, 20.0, 3.0),
                ],
                interpolation,
            )
            .expect("valid waypoints");
            for t in [0.0, 1.0, 4.0, 11.0, 15.0] {
                let rp = path.sample(t);
                let s = t - 1.0;
                assert_close(rp.p[0], s, 1e-12, "x");
                assert_close(rp.p[1], 2.0 * s, 1e-12, "y");
                assert_close(rp.p[2], 5.0 - 0.2 * s, 1e-12, "z");
                assert!(rp.ddp.iter().all(|a| a.abs() < 1e-14), "{:?}", rp.ddp);
            }
        }
    }

    #[test]
    fn min_horizontal_speed_finds_a_reversal() {
        // Out and back along north: ẋ = 0 at the turning waypoint.
        for interpolation in BOTH {
            let path = WaypointPath::with_interpolation(
                vec![
                    Waypoint::new(0.0, 0.0, 0.0, 0.0),
                    Waypoint::new(10.0, 10.0, 0.0, 1.0),
                    Waypoint::new(20.0, 0.0, 0.0, 2.0),
                ],
                interpolation,
            )
            .expect("valid waypoints");
            let (t, speed) = path.min_horizontal_speed(0.0, 20.0);
            assert!(speed < 1e-12 && (t - 10.0).abs() < 1e-6, "{t} {speed}");
            assert!(path.min_horizontal_speed(20.0, 0.0).1 < 1e-12);
            assert!(path.min_horizontal_speed(0.0, 5.0).1 > 0.5);
            assert!(path.min_horizontal_speed(f64::NAN, 5.0).1.is_nan());
            assert!(
                sample_path_with(interpolation)
                    .min_horizontal_speed(0.0, 41.0)
                    .1
                    > 0.1
            );
        }
    }

    /// Stops a sampled check can step over: a held waypoint (the path goes
    /// on past it and comes back, within the still leg) and a reversal
    /// inside one short leg of a natural spline; each speed is ≈ 0 at a
    /// single instant.
    #[test]
    fn min_horizontal_speed_finds_every_stop() {
        let wp = |t, x| Waypoint::new(t, x, 0.0, 0.0);
        let held = vec![wp(0.0, 0.0), wp(10.0, 10.0), wp(20.0, 10.0), wp(30.0, 20.0)];
        let reversal = vec![
            wp(0.0, 0.0),
            wp(10.0, 10.0),
            wp(20.0, 20.0),
            wp(21.0, 5.0),
            wp(30.0, 0.0),
        ];
        for (waypoints, interpolation) in [
            (held, Interpolation::BoundedHermite),
            (reversal, Interpolation::NaturalSpline),
        ] {
            let path = WaypointPath::with_interpolation(waypoints, interpolation).unwrap();
            let (t, speed) = path.min_horizontal_speed(0.0, 30.0);
            assert!(speed < 1e-9, "{interpolation:?}: {speed} at t = {t}");
            assert!(path.sample(t).horizontal_speed() < 1e-9);
            // 2000 samples over the run see no speed below 1 mm/s.
            let sampled = (0..=2000)
                .map(|i| path.sample(30.0 * f64::from(i) / 2000.0).horizontal_speed())
                .fold(f64::INFINITY, f64::min);
            assert!(sampled > 1e-3, "{interpolation:?}: sampled {sampled}");
        }
    }

    #[test]
    fn real_roots_are_all_found_in_order() {
        // (s − 1)(s − 1.000001)(s − 3)(s + 2) = s⁴ − 3.000001 s³ − 2.999998 s² + 11.000005 s − 6.000006
        let p = [-6.000006, 11.000005, -2.999998, -3.000001, 1.0];
        let roots = real_roots(&p, 0.0, 4.0);
        assert_eq!(roots.len(), 3, "{roots:?}");
        for (got, want) in roots.iter().zip([1.0, 1.000001, 3.0]) {
            assert!((got - want).abs() < 1e-9, "{roots:?}");
        }
        // A double root (a touch, no sign change) and none at all.
        let touch = real_roots(&[1.0, -2.0, 1.0], -5.0, 5.0);
        assert!(
            touch.len() == 1 && (touch[0] - 1.0).abs() < 1e-6,
            "{touch:?}"
        );
        assert!(real_roots(&[1.0, 0.0, 1.0], -5.0, 5.0).is_empty());
        assert!(real_roots(&[0.0; 4], -5.0, 5.0).is_empty());
    }

    #[test]
    fn sampling_never_panics() {
        let path = sample_path();
        for t in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1e300, 1e300] {
            let _ = path.sample(t);
        }
        assert!(path.sample(f64::NAN).p[0].is_nan());
    }

    #[test]
    fn validation_errors_name_the_waypoint_and_value() {
        let ok = Waypoint::new(0.0, 0.0, 0.0, 0.0);
        let at = |t| Waypoint { t, ..ok };

        assert_eq!(
            WaypointPath::new(vec![]),
            Err(WaypointError::TooFew { count: 0 })
        );
        let one = WaypointPath::new(vec![ok]);
        assert_eq!(one, Err(WaypointError::TooFew { count: 1 }));
        assert_eq!(
            one.map(|_| ()).unwrap_err().to_string(),
            "a waypoint path needs at least 2 waypoints, got 1"
        );

        let nan_y = Waypoint {
            y: f64::NAN,
            ..at(2.0)
        };
        let err = WaypointPath::new(vec![ok, at(1.0), nan_y]).unwrap_err();
        assert!(matches!(
            err,
            WaypointError::NotFinite { index: 2, field: "y", value } if value.is_nan()
        ));
        assert_eq!(err.to_string(), "waypoint 2: y = NaN is not finite");

        let err = WaypointPath::new(vec![ok, at(f64::INFINITY)]).unwrap_err();
        assert_eq!(
            err,
            WaypointError::NotFinite {
                index: 1,
                field: "t",
                value: f64::INFINITY
            }
        );

        let err = WaypointPath::new(vec![ok, at(1.0), at(3.0), at(3.0)]).unwrap_err();
        assert_eq!(
            err,
            WaypointError::TimeNotIncreasing {
                index: 3,
                t: 3.0,
                previous: 3.0
            }
        );
        assert_eq!(
            err.to_string(),
            "waypoint 3: t = 3 s is not after waypoint 2 (t = 3 s); \
             waypoint times must be strictly increasing"
        );
        let err = WaypointPath::try_from(vec![at(5.0), at(4.0)]).unwrap_err();
        assert_eq!(
            err,
            WaypointError::TimeNotIncreasing {
                index: 1,
                t: 4.0,
                previous: 5.0
            }
        );
    }

    fn constant_speed(points: &[[f64; 3]], radius: f64) -> WaypointPath {
        WaypointPath::at_constant_speed(
            points,
            ConstantSpeed {
                speed: 1.5,
                corner_radius: radius,
            },
        )
        .unwrap()
    }

    #[test]
    fn constant_speed_runs_the_legs_at_the_speed_and_blends_corners() {
        let points = [[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [100.0, 100.0, 10.0]];
        let path = constant_speed(&points, 20.0);
        // A right angle (nearly: the second leg dives 10 in 100 m): d ≈ R.
        let (a, b) = ([1.0, 0.0, 0.0], [0.0, 100.0, 10.0]);
        let lb = (100.0f64 * 100.0 + 100.0).sqrt();
        let cos = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / lb;
        let d = 20.0 * (1.0 - cos * cos).sqrt() / (1.0 + cos);
        assert_eq!(path.waypoints()[0].t, 0.0);
        assert_close(
            path.waypoints()[1].t,
            (100.0 - d + d) / 1.5,
            1e-12,
            "corner time",
        );
        assert_close(
            path.end_time(),
            (200.0 - 2.0 * d + lb) / 1.5 + 0.0,
            1e9,
            "end",
        );
        // On the first leg, before the blend: on the line at 1.5 m/s.
        let rp = path.sample((100.0 - d - 1.0) / 1.5);
        assert_close(rp.p[0], 99.0 - d, 1e-12, "x on leg");
        assert_close(rp.dp[0], 1.5, 1e-15, "speed on leg");
        assert_eq!(rp.ddp, [0.0; 3]);
        // Past the end: the last leg's line, at the speed.
        let far = path.sample(path.end_time() + 10.0);
        let v = far.dp.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert_close(v, 1.5, 1e-12, "speed after the end");
        assert_close(
            far.p[2],
            10.0 + 15.0 * 10.0 / lb,
            1e-9,
            "depth after the end",
        );
        // C²: position, velocity and acceleration continuous at every join.
        for w in path.segments.windows(2) {
            let t = w[1].t0;
            let (l, r) = (w[0].eval(t - w[0].t0), w[1].eval(0.0));
            for k in 0..3 {
                assert_close(l.p[k], r.p[k], 1e-9, "p");
                assert_close(l.dp[k], r.dp[k], 1e-9, "dp");
                assert_close(l.ddp[k], r.ddp[k], 1e-9, "ddp");
            }
        }
        // The blend's derivatives are those of its position.
        let tc = path.waypoints()[1].t;
        for t in [tc - 5.0, tc, tc + 7.0] {
            let rp = path.sample(t);
            for k in 0..3 {
                assert_close(central(|s| path.sample(s).p[k], t), rp.dp[k], 1e-6, "dp fd");
                assert_close(
                    central(|s| path.sample(s).dp[k], t),
                    rp.ddp[k],
                    1e-6,
                    "ddp fd",
                );
            }
        }
        // Collinear waypoints: one straight line at the speed.
        let line = constant_speed(&[[0.0; 3], [3.0, 4.0, 0.0], [6.0, 8.0, 0.0]], 20.0);
        let rp = line.sample(2.0);
        assert_close(
            rp.p[0],
            3.0 * 3.0 / 5.0 * 2.0 * 1.5 / 3.0 * 5.0 / 5.0,
            1e-12,
            "x",
        );
        assert_close(line.end_time(), 10.0 / 1.5, 1e-12, "length over speed");
    }

    #[test]
    fn constant_speed_refuses_what_it_cannot_time() {
        let two = [[0.0; 3], [1.0, 0.0, 0.0]];
        let timing = |speed, corner_radius| ConstantSpeed {
            speed,
            corner_radius,
        };
        assert_eq!(
            WaypointPath::at_constant_speed(&two, timing(0.0, 1.0)).unwrap_err(),
            WaypointError::SpeedNotPositive { value: 0.0 }
        );
        assert_eq!(
            WaypointPath::at_constant_speed(&two, timing(1.0, -1.0)).unwrap_err(),
            WaypointError::CornerRadiusNegative { value: -1.0 }
        );
        assert_eq!(
            WaypointPath::at_constant_speed(&[[0.0; 3], [0.0; 3]], timing(1.0, 1.0)).unwrap_err(),
            WaypointError::Coincident { index: 1 }
        );
        assert!(matches!(
            WaypointPath::at_constant_speed(&[[0.0; 3]], timing(1.0, 1.0)),
            Err(WaypointError::TooFew { count: 1 })
        ));
    }

    #[cfg(feature = "serde")]
    #[test]
    fn a_speed_timed_path_serializes_without_times() {
        let spec = WaypointSpec {
            interpolation: Interpolation::default(),
            speed: Some(1.5),
            corner_radius: Some(30.0),
            waypoints: vec![
                WaypointEntry {
                    t: None,
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                },
                WaypointEntry {
                    t: None,
                    x: 100.0,
                    y: 0.0,
                    z: 5.0,
                },
                WaypointEntry {
                    t: None,
                    x: 100.0,
                    y: 80.0,
                    z: 5.0,
                },
            ],
        };
        let path = WaypointPath::try_from(spec.clone()).unwrap();
        assert_eq!(WaypointSpec::from(path), spec);
        let timed = WaypointSpec {
            waypoints: vec![
                WaypointEntry {
                    t: Some(1.0),
                    ..spec.waypoints[0]
                };
                2
            ],
            ..spec.clone()
        };
        assert_eq!(
            WaypointPath::try_from(timed).unwrap_err(),
            WaypointError::TimedWithSpeed { index: 0 }
        );
        let untimed = WaypointSpec {
            speed: None,
            corner_radius: None,
            ..spec.clone()
        };
        assert_eq!(
            WaypointPath::try_from(untimed).unwrap_err(),
            WaypointError::Untimed { index: 0 }
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn random_paths_interpolate_and_are_c2(
            steps in prop::collection::vec(
                (0.5f64..20.0, -30.0f64..30.0, -30.0f64..30.0, -5.0f64..5.0), 1..8),
        ) {
            let mut wps = vec![Waypoint::new(0.0, 0.0, 0.0, 0.0)];
            for (dt, dx, dy, dz) in steps {
                let prev = wps[wps.len() - 1];
                wps.push(Waypoint::new(prev.t + dt, prev.x + dx, prev.y + dy, prev.z + dz));
            }
            for interpolation in BOTH {
                let path = WaypointPath::with_interpolation(wps.clone(), interpolation)
                    .expect("valid waypoints");
                for w in &wps {
                    prop_assert_eq!(path.sample(w.t).p, w.position());
                }
                for j in 1..wps.len() - 1 {
                    let left = path.segments[j - 1].eval(wps[j].t - wps[j - 1].t);
                    let right = path.sample(wps[j].t);
                    for k in 0..3 {
                        let scale = 1.0 + right.dp[k].abs() + right.ddp[k].abs();
                        let p_scale = 1.0 + right.p[k].abs();
                        prop_assert!((left.p[k] - right.p[k]).abs() < 1e-9 * p_scale);
                        prop_assert!((left.dp[k] - right.dp[k]).abs() < 1e-9 * scale);
                        prop_assert!((left.ddp[k] - right.ddp[k]).abs() < 1e-9 * scale);
                    }
                }
            }
            // The default path leaves the waypoints' box by at most 10 % of
            // the shortest leg.
            let path = WaypointPath::new(wps).expect("valid waypoints");
            let (out, _) = excursion_and_slowest(&path, 4000);
            prop_assert!(
                out <= MAX_OVERSHOOT * shortest_leg(&path),
                "leaves the box by {} m, shortest leg {} m", out, shortest_leg(&path)
            );
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]
        #[test]
        fn a_speed_timed_path_is_finite_and_never_faster_than_its_speed(
            pts in proptest::collection::vec(
                (-1e3f64..1e3, -1e3f64..1e3, -100f64..100.0), 2..8),
            speed in 0.1f64..5.0,
            radius in 0.0f64..200.0,
            t in -100f64..5000.0,
        ) {
            let points: Vec<[f64; 3]> = pts.iter().map(|&(x, y, z)| [x, y, z]).collect();
            let timing = ConstantSpeed { speed, corner_radius: radius };
            if let Ok(path) = WaypointPath::at_constant_speed(&points, timing) {
                let rp = path.sample(t);
                prop_assert!(rp.p.iter().chain(&rp.dp).chain(&rp.ddp).all(|x| x.is_finite()));
                let v = rp.dp.iter().map(|x| x * x).sum::<f64>().sqrt();
                prop_assert!(v <= speed * (1.0 + 1e-9), "{v} > {speed}");
            }
        }
    }
}
