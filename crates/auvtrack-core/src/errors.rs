//! Body-frame tracking errors and their time derivatives (docs/model.md §11).

use crate::math::wrap;
use crate::model::{Attitude, State};
use crate::reference::{DesiredMotion, ReferencePoint};

/// Tracking errors of docs/model.md §11 at one instant, with the sines and cosines
/// the backstepping steps reuse.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyErrors {
    /// e = Rᵀ(θ, ψ)(p − p_d) = (xe, ye, ze) \[m\]
    pub e: [f64; 3],
    /// θe = θ − θd \[rad\]
    pub theta_e: f64,
    /// ψe = wrap(ψ − ψd) \[rad\]
    pub psi_e: f64,
    /// a1 = cθ cθd cψe + sθ sθd (projection of the reference direction on the body x axis)
    pub a1: f64,
    /// a3 = sθ cθd cψe − cθ sθd (minus its projection on the body z axis)
    pub a3: f64,
    /// Sines and cosines of the vehicle's θ and ψ.
    pub attitude: Attitude,
    /// sin θd
    pub sin_theta_d: f64,
    /// cos θd
    pub cos_theta_d: f64,
    /// sin ψe
    pub sin_psi_e: f64,
    /// cos ψe
    pub cos_psi_e: f64,
}

/// One state against one reference sample: the reference, the desired
/// motion it implies (docs/model.md §10) and the state's body-frame errors
/// (§11). The loop computes it once per sample at the measured state and
/// gives it to the controller ([`crate::Controller::step`]), which
/// would otherwise compute the same quantities again.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tracking {
    /// The reference sample p_d(t) and its derivatives.
    pub reference: ReferencePoint,
    /// ψd, θd, Ud and their rates.
    pub desired: DesiredMotion,
    /// The errors of the state the tracking was computed at.
    pub errors: BodyErrors,
}

impl Tracking {
    /// The tracking of `state` against `reference`.
    pub fn new(state: &State, reference: ReferencePoint) -> Self {
        Self::with_attitude(state, &Attitude::of(state.theta, state.psi), reference)
    }

    /// [`Self::new`] given the sines and cosines of the state's θ and ψ
    /// (`attitude`, as [`Attitude::of`] makes them), which the loop already
    /// has for the true state.
    pub fn with_attitude(state: &State, attitude: &Attitude, reference: ReferencePoint) -> Self {
        let desired = DesiredMotion::from_reference(&reference);
        let errors = BodyErrors::with_attitude(state, attitude, &reference, &desired);
        Self {
            reference,
            desired,
            errors,
        }
    }
}

impl BodyErrors {
    /// Errors of `state` with respect to the reference point and desired attitude.
    pub fn new(state: &State, rp: &ReferencePoint, dm: &DesiredMotion) -> Self {
        Self::with_attitude(state, &Attitude::of(state.theta, state.psi), rp, dm)
    }

    /// [`Self::new`] given the sines and cosines of the state's θ and ψ
    /// (`attitude`, as [`Attitude::of`] makes them).
    #[inline]
    pub fn with_attitude(
        state: &State,
        attitude: &Attitude,
        rp: &ReferencePoint,
        dm: &DesiredMotion,
    ) -> Self {
        let attitude = *attitude;
        let d = [state.x - rp.p[0], state.y - rp.p[1], state.z - rp.p[2]];
        let e = attitude.earth_to_body(&d);
        let theta_e = state.theta - dm.theta_d;
        let psi_e = wrap(state.psi - dm.psi_d);
        let (st, ct) = (attitude.sin_theta, attitude.cos_theta);
        let (std_, ctd) = (dm.sin_theta_d, dm.cos_theta_d);
        // sin and cos of ψe = ψ − ψd by the difference formulas (the wrap
        // does not change them).
        let (sp, cp) = (attitude.sin_psi, attitude.cos_psi);
        let spe = sp * dm.cos_psi_d - cp * dm.sin_psi_d;
        let cpe = cp * dm.cos_psi_d + sp * dm.sin_psi_d;
        Self {
            e,
            theta_e,
            psi_e,
            a1: ct * ctd * cpe + st * std_,
            a3: st * ctd * cpe - ct * std_,
            attitude,
            sin_theta_d: std_,
            cos_theta_d: ctd,
            sin_psi_e: spe,
            cos_psi_e: cpe,
        }
    }

    /// Squared norm eᵀe (the norm equals the earth-frame position error).
    pub fn norm_sq(&self) -> f64 {
        self.e.iter().map(|x| x * x).sum()
    }

    /// ė = (ẋe, ẏe, że) along the motion (docs/model.md §11); the cross terms equal −ω × e.
    pub fn position_rates(&self, state: &State, dm: &DesiredMotion) -> [f64; 3] {
        let [xe, ye, ze] = self.e;
        let (q, r) = (state.q, state.r);
        let tt = self.attitude.tan_theta();
        [
            state.u - dm.ud * self.a1 + r * ye - q * ze,
            state.v + dm.ud * self.cos_theta_d * self.sin_psi_e - r * xe - r * tt * ze,
            state.w - dm.ud * self.a3 + q * xe + r * tt * ye,
        ]
    }

    /// ψ̇e = r / cθ − ψ̇d.
    pub fn psi_e_rate(&self, state: &State, dm: &DesiredMotion) -> f64 {
        state.r / self.attitude.cos_theta - dm.dpsi_d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::rk4_step;
    use crate::reference::{Trajectory, tests::Wavy};

    /// Moves the vehicle open-loop with a smooth, known body-velocity profile
    /// (the state rates are then exact), and compares ė with central finite
    /// differences of e along that motion.
    #[test]
    fn error_rates_match_finite_differences() {
        let fill = |t: f64, x: [f64; 10]| {
            let mut s = State::from_array(x);
            s.u = 1.0 + 0.2 * (0.3 * t).sin();
            s.v = 0.1 * (0.5 * t).cos();
            s.w = -0.05 + 0.04 * (0.7 * t).sin();
            s.q = 0.1 * (0.4 * t).cos();
            s.r = 0.2 * (0.25 * t).sin();
            s
        };
        let motion = |t: f64, x: &[f64; 10]| {
            let [a, b, c, d, e] = fill(t, *x).kinematics();
            [a, b, c, d, e, 0.0, 0.0, 0.0, 0.0, 0.0]
        };
        let x0 = State {
            x: 0.7,
            y: -0.4,
            z: 1.1,
            theta: 0.15,
            psi: 0.4,
            ..State::default()
        };
        let h = 1e-4;
        let mut x = x0.to_array();
        let mut t = 0.0;
        let at = |t: f64, x: [f64; 10]| {
            let s = fill(t, x);
            let rp = Wavy.sample(t);
            let dm = DesiredMotion::from_reference(&rp);
            (s, dm, BodyErrors::new(&s, &rp, &dm))
        };
        for _ in 0..3 {
            for _ in 0..10_000 {
                x = rk4_step(motion, t, &x, h);
                t += h;
            }
            let prev = rk4_step(motion, t, &x, -h);
            let next = rk4_step(motion, t, &x, h);
            let (s, dm, e) = at(t, x);
            let (_, _, em) = at(t - h, prev);
            let (_, _, ep) = at(t + h, next);
            let rates = e.position_rates(&s, &dm);
            for i in 0..3 {
                let fd = (ep.e[i] - em.e[i]) / (2.0 * h);
                assert!(
                    (fd - rates[i]).abs() < 1e-7,
                    "axis {i} at t={t}: fd {fd} vs {}",
                    rates[i]
                );
            }
            let fd_psi = wrap(ep.psi_e - em.psi_e) / (2.0 * h);
            assert!((fd_psi - e.psi_e_rate(&s, &dm)).abs() < 1e-7);
        }
    }

    #[test]
    fn norm_equals_earth_frame_error() {
        let s = State {
            x: 1.0,
            y: 2.0,
            z: -0.5,
            theta: 0.3,
            psi: -1.2,
            ..State::default()
        };
        let rp = ReferencePoint {
            p: [0.5, 1.0, 0.5],
            dp: [1.0, 0.0, 0.0],
            ddp: [0.0; 3],
        };
        let dm = DesiredMotion::from_reference(&rp);
        let e = BodyErrors::new(&s, &rp, &dm);
        assert!((e.norm_sq() - (0.25 + 1.0 + 1.0)).abs() < 1e-14);
    }
}
