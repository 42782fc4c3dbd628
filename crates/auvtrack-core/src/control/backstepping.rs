//! Kinematic backstepping steps 1–5 shared by the ADRC and the SMC (docs/model.md §13).
//!
//! Sway and heave are unactuated, so the lateral error ye is steered through
//! the yaw error (step 2) and the vertical error ze through the pitch angle
//! (step 3); steps 4–5 turn the desired angles into pitch- and yaw-rate
//! virtual controls. Surge is steered directly (step 1).

use core::f64::consts::PI;

use crate::barrier::BarrierTerms;
use crate::control::BacksteppingGains;
use crate::errors::BodyErrors;
use crate::math::{asin, atan2, sign, sin_cos, small_angle_sin_cos, sqrt, wrap};
use crate::model::State;
use crate::reference::DesiredMotion;

/// What the kinematic steps need at one sample.
#[derive(Clone, Copy, Debug)]
pub struct KinematicInputs<'a> {
    /// Measured state.
    pub state: &'a State,
    /// Desired attitude and speed (docs/model.md §10).
    pub desired: &'a DesiredMotion,
    /// Body-frame errors (docs/model.md §11).
    pub errors: &'a BodyErrors,
    /// Barrier terms (BLF or quadratic).
    pub barrier: &'a BarrierTerms,
    /// Estimated sway acceleration v̇̂ (f_v^n + D̂_v for the ADRC, f_v^n for the SMC).
    pub dv_hat: f64,
    /// Estimated heave acceleration ŵ̇.
    pub dw_hat: f64,
}

/// Results of steps 1–5.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VirtualControls {
    /// Surge virtual control u_d \[m/s\] (step 1)
    pub ud: f64,
    /// Pitch-rate virtual control q_d \[rad/s\] (step 4)
    pub qd: f64,
    /// Yaw-rate virtual control r_d \[rad/s\] (step 5)
    pub rd: f64,
    /// Desired pitch θ* \[rad\] (step 3)
    pub theta_star: f64,
    /// θ̇* \[rad/s\]
    pub dtheta_star: f64,
    /// Desired yaw error ψe* \[rad\] (step 2)
    pub psie_star: f64,
    /// ψ̇e* \[rad/s\]
    pub dpsie_star: f64,
    /// θ̃ = θ − θ* \[rad\]
    pub theta_tilde: f64,
    /// ψ̃ = wrap(ψe − ψe*) \[rad\]
    pub psi_tilde: f64,
}

/// Clip an asin argument to ±σmax; a clipped argument has zero derivative.
#[inline]
fn clip(value: f64, rate: f64, sigma_max: f64) -> (f64, f64) {
    if value.abs() >= sigma_max {
        (sign(value) * sigma_max, 0.0)
    } else {
        (value, rate)
    }
}

/// cos(X + x/2) · sinc(x/2) from sin X and cos X, which steps 4–5 know
/// without a libm call (X is an asin, or π minus one), and one sine and
/// cosine of x/2, from the small-angle series once the attitude errors θ̃, ψ̃
/// are small, as they are after the transient.
#[inline]
fn cos_shifted_sinc(sin_x: f64, cos_x: f64, x: f64) -> f64 {
    let half = 0.5 * x;
    let (s, c) = small_angle_sin_cos(half).unwrap_or_else(|| sin_cos(half));
    // As `math::sinc`: exactly 1 near 0.
    let sinc = if half.abs() < 1e-8 { 1.0 } else { s / half };
    (cos_x * c - sin_x * s) * sinc
}

/// Steps 1–5 of docs/model.md §13: u_d, ψe*, θ*, q_d, r_d and the analytic derivatives
/// ψ̇e*, θ̇* (the derivatives of u_d, q_d, r_d come from the TDs).
pub fn virtual_controls(g: &BacksteppingGains, inp: &KinematicInputs<'_>) -> VirtualControls {
    let s = inp.state;
    let dm = inp.desired;
    let err = inp.errors;
    let bar = inp.barrier;
    let [xe, ye, ze] = err.e;
    let e_dot = err.position_rates(s, dm);
    let (std_, ctd) = (err.sin_theta_d, err.cos_theta_d);
    let ct = err.attitude.cos_theta;

    // Step 1: surge virtual control.
    let ud = dm.ud * err.a1 - (g.k1 + bar.kbar) * xe;

    // Step 2: desired yaw error from the lateral error.
    let kappa2 = g.k2 + bar.kbar;
    let delta = dm.ud * ctd;
    let ddelta = dm.dud * ctd - dm.ud * std_ * dm.dtheta_d;
    let num_y = s.v + kappa2 * ye;
    // Reciprocals shared by the quotients below (a division costs several
    // multiplications; the results agree to an ulp).
    let inv_delta = 1.0 / delta;
    let sigma_y = -num_y * inv_delta;
    let dsigma_y = -((inp.dv_hat + bar.dkbar * ye + kappa2 * e_dot[1]) * delta - num_y * ddelta)
        * (inv_delta * inv_delta);
    let (sigma_y, dsigma_y) = clip(sigma_y, dsigma_y, g.sigma_max);
    let psie_star = asin(sigma_y);
    let cos_psie_star = sqrt(1.0 - sigma_y * sigma_y);
    let dpsie_star = dsigma_y / cos_psie_star;

    // Step 3: desired pitch from the vertical error, exact for the actual ψe.
    let kappa3 = g.k3 + bar.kbar;
    let num_z = s.w + kappa3 * ze;
    let inv_ud = 1.0 / dm.ud;
    let sigma_z = num_z * inv_ud;
    let dsigma_z = ((inp.dw_hat + bar.dkbar * ze + kappa3 * e_dot[2]) * dm.ud - num_z * dm.dud)
        * (inv_ud * inv_ud);
    let (spe, cpe) = (err.sin_psi_e, err.cos_psi_e);
    let a = ctd * cpe;
    let b = std_;
    let rho_a2 = a * a + b * b;
    let rho_a = sqrt(rho_a2);
    let inv_rho_a = 1.0 / rho_a;
    let inv_rho_a2 = inv_rho_a * inv_rho_a;
    let phi0 = atan2(b, a);
    let dpsi_e = err.psi_e_rate(s, dm);
    let da = -std_ * dm.dtheta_d * cpe - ctd * spe * dpsi_e;
    let db = ctd * dm.dtheta_d;
    let dphi0 = (a * db - b * da) * inv_rho_a2;
    let drho_a = (a * da + b * db) * inv_rho_a;
    let mu = sigma_z * inv_rho_a;
    let dmu = (dsigma_z * rho_a - sigma_z * drho_a) * inv_rho_a2;
    let (mu, dmu) = clip(mu, dmu, g.sigma_max);
    // a3(θ) = ρA sin(θ − φ0) = σz has two solutions, θ − φ0 = asin μ and
    // θ − φ0 = π − asin μ. The spec gives only the first, which lies beyond
    // ±π/2 (the vehicle commanded upside down, where the kinematics are
    // singular) as soon as A = cθd cψe < 0, i.e. the heading is more than
    // 90° off the desired course (a vehicle that starts ahead of its
    // reference turns that far). There the second one is the physical
    // pitch, inside (−π/2, π/2). For A ≥ 0 (the paper's run throughout) this
    // is the spec's formula unchanged; Γθ below holds for either branch.
    let (theta_star, branch) = if a >= 0.0 {
        (phi0 + asin(mu), 1.0)
    } else {
        (wrap(phi0 + PI - asin(mu)), -1.0)
    };
    let root_mu = sqrt(1.0 - mu * mu);
    let dtheta_star = dphi0 + branch * dmu / root_mu;

    // Step 4: pitch-rate virtual control; ρA Γθ θ̃ = a3(θ) − a3(θ*), with
    // Γθ = cos(θ* − φ0 + θ̃/2) sinc(θ̃/2) and sin(θ* − φ0) = μ,
    // cos(θ* − φ0) = ±sqrt(1 − μ²) on the two branches.
    let theta_tilde = s.theta - theta_star;
    let gamma_theta = cos_shifted_sinc(mu, branch * root_mu, theta_tilde);
    let qd = dtheta_star - g.k4 * theta_tilde + bar.weight * ze * dm.ud * rho_a * gamma_theta;

    // Step 5: yaw-rate virtual control; Γψ ψ̃ = sin ψe − sin ψe*.
    let psi_tilde = wrap(err.psi_e - psie_star);
    let gamma_psi = cos_shifted_sinc(sigma_y, cos_psie_star, psi_tilde);
    let rd = ct
        * (dm.dpsi_d + dpsie_star - g.k5 * psi_tilde - bar.weight * ye * dm.ud * ctd * gamma_psi);

    VirtualControls {
        ud,
        qd,
        rd,
        theta_star,
        dtheta_star,
        psie_star,
        dpsie_star,
        theta_tilde,
        psi_tilde,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::barrier::BarrierBound;
    use crate::reference::{ReferencePoint, Trajectory, tests::Wavy};

    /// A smooth open-loop motion with analytic velocities and accelerations,
    /// its yaw offset by `psi0` from a heading close to the reference's.
    fn motion(t: f64, psi0: f64) -> (State, f64, f64) {
        let s = State {
            x: 0.3 + t,
            y: -0.2 + 0.5 * t,
            z: 0.4 + 0.1 * t,
            theta: 0.1 + 0.05 * (0.6 * t).sin(),
            psi: 0.5 + psi0 + 0.1 * t,
            u: 1.0,
            v: 0.05 * (0.8 * t).sin(),
            w: 0.03 * (0.5 * t).cos(),
            q: 0.03 * (0.6 * t).cos(),
            r: 0.1,
        };
        // θ̇ = q holds; v̇ and ẇ are returned. Position and yaw are carried by
        // the kinematics in the test, so every rate the formulas use is exact.
        (s, 0.04 * (0.8 * t).cos(), -0.015 * (0.5 * t).sin())
    }

    #[test]
    fn asin_clip_reports_zero_rate() {
        assert_eq!(clip(0.95, 3.0, 0.9), (0.9, 0.0));
        assert_eq!(clip(-0.95, 3.0, 0.9), (-0.9, 0.0));
        assert_eq!(clip(0.5, 3.0, 0.9), (0.5, 3.0));
    }

    /// θ̇* and ψ̇e* against central finite differences of θ*(t), ψe*(t) along
    /// a motion whose state rates all follow the kinematics of docs/model.md §3.
    #[test]
    fn desired_angle_rates_match_finite_differences() {
        let checked = desired_angle_rates_match_along(0.0);
        assert!(
            checked > 0,
            "every ψe* sample was clipped: the test checked nothing"
        );
    }

    /// The same with the vehicle heading 150° off the course (cos ψe < 0),
    /// where θ* takes the second branch of the exact solve: it must stay a
    /// physical pitch in (−π/2, π/2), solve a3(θ*) = σz, and its rate must
    /// still be the derivative.
    #[test]
    fn pitch_target_stays_physical_when_heading_away() {
        desired_angle_rates_match_along(2.6);
    }

    /// Checks θ*, θ̇* at three times along the motion with yaw offset
    /// `psi0`, and ψ̇e* where ψe* is not clipped; returns how many ψ̇e* were
    /// checked.
    fn desired_angle_rates_match_along(psi0: f64) -> usize {
        let bound = BarrierBound::default();
        let gains = BacksteppingGains::default();
        let eval = |t: f64, pos: [f64; 5]| {
            let (mut s, dv, dw) = motion(t, psi0);
            [s.x, s.y, s.z, s.theta, s.psi] = pos;
            let rp: ReferencePoint = Wavy.sample(t);
            let dm = DesiredMotion::from_reference(&rp);
            let err = BodyErrors::new(&s, &rp, &dm);
            let bar = BarrierTerms::blf(&bound, t, err.norm_sq(), gains.beta);
            let vc = virtual_controls(
                &gains,
                &KinematicInputs {
                    state: &s,
                    desired: &dm,
                    errors: &err,
                    barrier: &bar,
                    dv_hat: dv,
                    dw_hat: dw,
                },
            );
            // The target solves a3(θ*) = σz (unless μ was clipped) with
            // a3(θ) = cθd cψe sin θ − sθd cos θ, and is a physical pitch.
            let a3 = err.cos_theta_d * err.cos_psi_e * vc.theta_star.sin()
                - err.sin_theta_d * vc.theta_star.cos();
            let sigma_z = (s.w + (gains.k3 + bar.kbar) * err.e[2]) / dm.ud;
            let rho_a = (err.cos_theta_d * err.cos_psi_e).hypot(err.sin_theta_d);
            if (sigma_z / rho_a).abs() < gains.sigma_max {
                assert!((a3 - sigma_z).abs() < 1e-12, "a3(θ*) {a3} vs σz {sigma_z}");
            }
            assert!(vc.theta_star.abs() < core::f64::consts::FRAC_PI_2);
            (vc, err.cos_psi_e)
        };
        // Integrate the pose with the kinematics so that all rates are exact.
        let advance = |t0: f64, pos: [f64; 5], h: f64| {
            let f = |t: f64, p: &[f64; 10]| {
                let (mut s, _, _) = motion(t, psi0);
                [s.x, s.y, s.z, s.theta, s.psi] = [p[0], p[1], p[2], p[3], p[4]];
                let k = s.kinematics();
                [k[0], k[1], k[2], k[3], k[4], 0.0, 0.0, 0.0, 0.0, 0.0]
            };
            let x = [
                pos[0], pos[1], pos[2], pos[3], pos[4], 0.0, 0.0, 0.0, 0.0, 0.0,
            ];
            let y = crate::integrate::rk4_step(f, t0, &x, h);
            [y[0], y[1], y[2], y[3], y[4]]
        };
        let mut checked = 0;
        for t in [0.7, 1.9, 3.4] {
            let (s, _, _) = motion(t, psi0);
            let pos = [s.x, s.y, s.z, s.theta, s.psi];
            let h = 1e-5;
            let (vc, cos_psi_e) = eval(t, pos);
            assert_eq!(cos_psi_e < 0.0, psi0 > 2.0, "the branch meant at t={t}");
            let (ahead, _) = eval(t + h, advance(t, pos, h));
            let (behind, _) = eval(t - h, advance(t, pos, -h));
            if vc.psie_star.abs() < 0.85 {
                let fd = (ahead.psie_star - behind.psie_star) / (2.0 * h);
                assert!(
                    (fd - vc.dpsie_star).abs() < 1e-6,
                    "ψ̇e* at t={t}: fd {fd} vs {}",
                    vc.dpsie_star
                );
                checked += 1;
            }
            let fd = (ahead.theta_star - behind.theta_star) / (2.0 * h);
            assert!(
                (fd - vc.dtheta_star).abs() < 1e-6,
                "θ̇* at t={t}: fd {fd} vs {}",
                vc.dtheta_star
            );
        }
        checked
    }
}
