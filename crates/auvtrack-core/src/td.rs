//! Han's time-optimal synthesis function `fhan` and the discrete tracking
//! differentiator built on it (docs/model.md §9; J. Han, IEEE TIE 56(3), 2009).
//!
//! The TD filters a virtual control and returns its derivative, which
//! replaces the analytic differentiation of u_d, q_d, r_d in the
//! backstepping design (the "explosion of terms").

use crate::math::{sign, sqrt};

/// Han's `fhan(x1, x2, r, h0)` (2009 form, docs/model.md §9): the discrete
/// time-optimal control that brings the double integrator (x1, x2) to rest
/// at the origin with acceleration bound `r`; `h0` is the filter factor.
/// Inside the linear zone it equals −(x1 + 2 h0 x2)/h0²; outside it is ±r.
#[inline]
pub fn fhan(x1: f64, x2: f64, r: f64, h0: f64) -> f64 {
    let d = r * h0 * h0;
    let a0 = h0 * x2;
    let y = x1 + a0;
    let a1 = sqrt(d * (d + 8.0 * y.abs()));
    let a2 = a0 + sign(y) * (a1 - d) / 2.0;
    let sy = (sign(y + d) - sign(y - d)) / 2.0;
    let a = (a0 + y - a2) * sy + a2;
    let sa = (sign(a + d) - sign(a - d)) / 2.0;
    -r * (a / d - sign(a)) * sa - r * sign(a)
}

/// Discrete tracking differentiator (docs/model.md §9): v1 tracks the input, v2 is its
/// derivative. The first call starts on the signal with zero slope.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingDifferentiator {
    /// Acceleration factor R \[unit/s²\]
    pub r: f64,
    /// Integration step h \[s\]
    pub h: f64,
    /// Filter factor h0 \[s\], h0 ≥ h (docs/model.md §16: smaller values chatter)
    pub h0: f64,
    v1: f64,
    v2: f64,
    started: bool,
}

impl TrackingDifferentiator {
    /// A TD that has not seen any input yet. The caller guarantees
    /// `r > 0`, `h > 0` and `h0 ≥ h` (see
    /// [`crate::control::BacksteppingConfig::validate`]).
    pub const fn new(r: f64, h: f64, h0: f64) -> Self {
        Self {
            r,
            h,
            h0,
            v1: 0.0,
            v2: 0.0,
            started: false,
        }
    }

    /// Feed the input sample `v` and return the updated (v1, v2).
    #[inline]
    pub fn update(&mut self, v: f64) -> (f64, f64) {
        if self.started {
            let fh = fhan(self.v1 - v, self.v2, self.r, self.h0);
            self.v1 += self.h * self.v2;
            self.v2 += self.h * fh;
        } else {
            self.v1 = v;
            self.v2 = 0.0;
            self.started = true;
        }
        (self.v1, self.v2)
    }

    /// Current (v1, v2) without feeding a sample.
    pub fn output(&self) -> (f64, f64) {
        (self.v1, self.v2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fhan_values_from_the_spec() {
        let cases = [
            ((1.0, 0.0), -100.0),
            ((-0.5, 0.2), 100.0),
            ((1e-4, -0.01), 1.0),
            ((2e-6, 1e-4), -0.04),
            ((-3e-4, 0.02), -1.0),
            ((0.0, 0.0), 0.0),
        ];
        for ((x1, x2), expect) in cases {
            let got = fhan(x1, x2, 100.0, 0.01);
            assert!(
                (got - expect).abs() <= 1e-9 * expect.abs().max(1.0),
                "fhan({x1}, {x2}) = {got}, expected {expect}"
            );
        }
    }

    #[test]
    fn fhan_is_linear_inside_the_boundary_layer() {
        let (r, h0) = (100.0, 0.01);
        for (x1, x2) in [(1e-5, 0.0), (-2e-4, 0.01), (3e-3, -0.3)] {
            let expect = -(x1 + 2.0 * h0 * x2) / (h0 * h0);
            assert!((fhan(x1, x2, r, h0) - expect).abs() < 1e-9);
        }
    }

    #[test]
    fn td_sequence_from_the_spec() {
        let mut td = TrackingDifferentiator::new(100.0, 0.01, 0.01);
        let inputs = [1.0, 1.0, 1.1, 1.2, 1.3];
        let expect = [(1.0, 0.0), (1.0, 0.0), (1.0, 1.0), (1.01, 2.0), (1.03, 3.0)];
        for (v, (e1, e2)) in inputs.into_iter().zip(expect) {
            let (v1, v2) = td.update(v);
            assert!(
                (v1 - e1).abs() < 1e-12 && (v2 - e2).abs() < 1e-12,
                "({v1}, {v2})"
            );
        }
    }

    #[test]
    fn td_reaches_a_step_without_overshoot() {
        // Time-optimal with |v̇2| ≤ R: a unit step needs at least 2/sqrt(R) = 0.2 s.
        let (r, h) = (100.0, 0.01);
        let mut td = TrackingDifferentiator::new(r, h, h);
        td.update(0.0);
        let mut max_v1: f64 = 0.0;
        let mut settled_at = None;
        for k in 1..=200 {
            let (v1, v2) = td.update(1.0);
            max_v1 = max_v1.max(v1);
            if settled_at.is_none() && (v1 - 1.0).abs() < 1e-6 && v2.abs() < 1e-4 {
                settled_at = Some(k as f64 * h);
            }
        }
        assert!(max_v1 <= 1.0 + 1e-9, "overshoot to {max_v1}");
        let t = settled_at.expect("the TD never settled");
        assert!((0.2..=0.3).contains(&t), "settled at {t} s");
    }

    #[test]
    fn td_differentiates_a_ramp() {
        let h = 0.01;
        let mut td = TrackingDifferentiator::new(100.0, h, h);
        let mut out = (0.0, 0.0);
        for k in 0..500 {
            out = td.update(0.5 * k as f64 * h);
        }
        assert!((out.1 - 0.5).abs() < 1e-9, "slope {}", out.1);
    }
}
