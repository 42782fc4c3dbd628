//! Kinematic backstepping steps 1–5 shared by the ADRC and the SMC
//! (`docs/model.md` §13, with the options of §13.1–13.4).
//!
//! Sway and heave are unactuated, so the lateral error ye is steered through
//! the yaw error (step 2) and the vertical error ze through the pitch angle
//! (step 3); steps 4–5 turn the desired angles into pitch- and yaw-rate
//! virtual controls. Surge is steered directly (step 1).

use core::f64::consts::PI;

use crate::barrier::BarrierTerms;
use crate::control::BacksteppingGains;
use crate::control::guidance::{AngleDerivative, GuidanceOptions};
use crate::errors::BodyErrors;
use crate::math::{asin, atan2, sin_cos, small_angle_sin_cos, sqrt, wrap};
use crate::model::State;
use crate::reference::DesiredMotion;
use crate::td::TrackingDifferentiator;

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
    /// ∂v̇̂/∂r, the sway Coriolis coupling −(m11ⁿ/m22ⁿ) u (§13.3).
    pub dv_hat_dr: f64,
    /// ∂ŵ̇/∂q, the heave Coriolis coupling (m11ⁿ/m33ⁿ) u (§13.3).
    pub dw_hat_dq: f64,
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
    /// Yaw loop gain G_ψ = ∂r_d/∂r of the law in use (§13.3–13.4; with
    /// `derivative = "td"` the analytic law's, which the TD passes on with a lag)
    pub loop_gain_psi: f64,
    /// Pitch loop gain G_θ = ∂q_d/∂q of the law in use (as `loop_gain_psi`)
    pub loop_gain_theta: f64,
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

/// Steps 1–5 of `docs/model.md` §13 with the paper's options: u_d, ψe*,
/// θ*, q_d, r_d and the analytic derivatives ψ̇e*, θ̇* (the derivatives of
/// u_d, q_d, r_d come from the TDs).
pub fn virtual_controls(g: &BacksteppingGains, inp: &KinematicInputs<'_>) -> VirtualControls {
    guided_virtual_controls(g, &GuidanceOptions::default(), inp, None)
}

/// Steps 1–5 with the guidance options of `docs/model.md` §13.1–13.4.
/// `angle_tds` are the tracking differentiators of ψe* and θ* (in that
/// order), used only when `opt.derivative` is [`AngleDerivative::Td`]
/// (without them the analytic derivatives are used).
pub fn guided_virtual_controls(
    g: &BacksteppingGains,
    opt: &GuidanceOptions,
    inp: &KinematicInputs<'_>,
    angle_tds: Option<&mut [TrackingDifferentiator; 2]>,
) -> VirtualControls {
    let s = inp.state;
    let dm = inp.desired;
    let err = inp.errors;
    let bar = inp.barrier;
    let [xe, ye, ze] = err.e;
    let e_dot = err.position_rates(s, dm);
    let (std_, ctd) = (err.sin_theta_d, err.cos_theta_d);
    let ct = err.attitude.cos_theta;
    // §13.2: without k̄ in the lateral gains its rate leaves σ̇y, σ̇z too.
    let (kbar_lat, dkbar_lat) = if opt.lateral_kbar {
        (bar.kbar, bar.dkbar)
    } else {
        (0.0, 0.0)
    };
    // Step 1: surge virtual control.
    let ud = dm.ud * err.a1 - (g.k1 + bar.kbar) * xe;

    // Step 2: desired yaw error from the lateral error.
    let kappa2 = g.k2 + kbar_lat;
    let delta = dm.ud * ctd;
    let ddelta = dm.dud * ctd - dm.ud * std_ * dm.dtheta_d;
    let num_y = s.v + kappa2 * ye;
    // Reciprocals shared by the quotients below (a division costs several
    // multiplications; the results agree to an ulp).
    let inv_delta = 1.0 / delta;
    let sigma_y = -num_y * inv_delta;
    let mut dsigma_y = -((inp.dv_hat + dkbar_lat * ye + kappa2 * e_dot[1]) * delta
        - num_y * ddelta)
        * (inv_delta * inv_delta);
    // §13.3: c_r = ∂σ̇y/∂r (v̇̂ and ẏe hold r), G_ψ = ∂r_d/∂r.
    let tt = err.attitude.tan_theta();
    let c_r = (kappa2 * (xe + tt * ze) - inp.dv_hat_dr) * inv_delta;
    let (sigma_y, slope_y) = opt.saturate(sigma_y, g.sigma_max);
    let cos_psie_star = sqrt(1.0 - sigma_y * sigma_y);
    let loop_gain_psi = ct * slope_y * c_r / cos_psie_star;
    let psie_star = asin(sigma_y);
    let psi_tilde = wrap(err.psi_e - psie_star);

    // Step 3: desired pitch from the vertical error, exact for the actual ψe.
    let kappa3 = g.k3 + kbar_lat;
    let num_z = s.w + kappa3 * ze;
    let inv_ud = 1.0 / dm.ud;
    let sigma_z = num_z * inv_ud;
    let mut dsigma_z = ((inp.dw_hat + dkbar_lat * ze + kappa3 * e_dot[2]) * dm.ud - num_z * dm.dud)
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
    let (mu, slope_mu) = opt.saturate(mu, g.sigma_max);
    // a3(θ) = ρA sin(θ − φ0) = σz has two solutions, θ − φ0 = asin μ and
    // θ − φ0 = π − asin μ. The paper gives only the first, which lies beyond
    // ±π/2 (the vehicle commanded upside down, where the kinematics are
    // singular) as soon as A = cθd cψe < 0, i.e. the heading is more than
    // 90° off the desired course (a vehicle that starts ahead of its
    // reference turns that far). There the second one is the physical
    // pitch, inside (−π/2, π/2). For A ≥ 0 (the paper's run throughout) this
    // is the paper's formula unchanged; Γθ below holds for either branch.
    let branch = if a >= 0.0 { 1.0 } else { -1.0 };
    let root_mu = sqrt(1.0 - mu * mu);
    // §13.3: c_q = ∂σ̇z/∂q (ŵ̇ and że hold q), G_θ = ∂q_d/∂q.
    let c_q = (inp.dw_hat_dq + kappa3 * xe) * inv_ud;
    let loop_gain_theta = branch * slope_mu * c_q * inv_rho_a / root_mu;
    let theta_star = if a >= 0.0 {
        phi0 + asin(mu)
    } else {
        wrap(phi0 + PI - asin(mu))
    };
    let theta_tilde = s.theta - theta_star;

    // §13.4: the loop-gain limiter, scheduled on |e| and the attitude
    // errors (which, like the targets, do not depend on r and q).
    let (mut loop_gain_psi, mut loop_gain_theta) = (loop_gain_psi, loop_gain_theta);
    if opt.derivative == AngleDerivative::Limited {
        let limit =
            opt.loop_gain_limit(sqrt(err.norm_sq()), theta_tilde.abs().max(psi_tilde.abs()));
        if loop_gain_psi > limit {
            // Only the r-part of σ̇y about the reference rate cθ ψ̇d.
            dsigma_y -= (1.0 - limit / loop_gain_psi) * c_r * (s.r - ct * dm.dpsi_d);
            loop_gain_psi = limit;
        }
        if loop_gain_theta > limit {
            dsigma_z -= (1.0 - limit / loop_gain_theta) * c_q * (s.q - dm.dtheta_d);
            loop_gain_theta = limit;
        }
    }
    let dsigma_y = opt.saturated_rate(slope_y, dsigma_y);
    let dmu = (dsigma_z * rho_a - sigma_z * drho_a) * inv_rho_a2;
    let dmu = opt.saturated_rate(slope_mu, dmu);
    let (dpsie_star, dtheta_star) = match angle_tds {
        Some([td_psi, td_theta]) if opt.derivative == AngleDerivative::Td => {
            // θ* is fed unwrapped about the TD's output, so a wrap of the
            // second branch near ±π is not a jump.
            let near = td_theta.output().0;
            (
                td_psi.update(psie_star).1,
                td_theta.update(near + wrap(theta_star - near)).1,
            )
        }
        _ => (dsigma_y / cos_psie_star, dphi0 + branch * dmu / root_mu),
    };

    // Step 4: pitch-rate virtual control; ρA Γθ θ̃ = a3(θ) − a3(θ*), with
    // Γθ = cos(θ* − φ0 + θ̃/2) sinc(θ̃/2) and sin(θ* − φ0) = μ,
    // cos(θ* − φ0) = ±sqrt(1 − μ²) on the two branches.
    let gamma_theta = cos_shifted_sinc(mu, branch * root_mu, theta_tilde);
    let qd = dtheta_star - g.k4 * theta_tilde + bar.weight * ze * dm.ud * rho_a * gamma_theta;

    // Step 5: yaw-rate virtual control; Γψ ψ̃ = sin ψe − sin ψe*.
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
        loop_gain_psi,
        loop_gain_theta,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::barrier::BarrierBound;
    use crate::control::guidance::AsinSaturation;
    use crate::reference::{ReferencePoint, Trajectory, tests::Wavy};
    use alloc::vec::Vec;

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

    /// Steps 1–5 at state `s` and time `t` on the `Wavy` reference with the
    /// paper's bound, sway/heave accelerations `dv`, `dw` and couplings
    /// `coupling` = (∂v̇̂/∂r, ∂ŵ̇/∂q); also the errors, barrier terms and
    /// desired motion they used.
    fn steps_at(
        opt: &GuidanceOptions,
        s: &State,
        t: f64,
        (dv, dw): (f64, f64),
        (dv_hat_dr, dw_hat_dq): (f64, f64),
        tds: Option<&mut [TrackingDifferentiator; 2]>,
    ) -> (VirtualControls, BodyErrors, BarrierTerms, DesiredMotion) {
        let gains = BacksteppingGains::default();
        let rp: ReferencePoint = Wavy.sample(t);
        let dm = DesiredMotion::from_reference(&rp);
        let err = BodyErrors::new(s, &rp, &dm);
        let bar = BarrierTerms::blf(&BarrierBound::default(), t, err.norm_sq(), gains.beta);
        let inp = KinematicInputs {
            state: s,
            desired: &dm,
            errors: &err,
            barrier: &bar,
            dv_hat: dv,
            dw_hat: dw,
            dv_hat_dr,
            dw_hat_dq,
        };
        (
            guided_virtual_controls(&gains, opt, &inp, tds),
            err,
            bar,
            dm,
        )
    }

    /// Option sets whose ψ̇e*, θ̇* are derivatives: every saturation, with
    /// and without k̄ in the lateral gains (analytic derivatives).
    fn derivative_option_sets() -> Vec<GuidanceOptions> {
        let mut out = Vec::new();
        for asin_saturation in [
            AsinSaturation::Clip,
            AsinSaturation::Tanh,
            AsinSaturation::Soft,
        ] {
            for lateral_kbar in [true, false] {
                out.push(GuidanceOptions {
                    asin_saturation,
                    lateral_kbar,
                    soft_linear: 0.3,
                    ..GuidanceOptions::default()
                });
            }
        }
        out
    }

    /// θ̇* and ψ̇e* against central finite differences of θ*(t), ψe*(t) along
    /// a motion whose state rates all follow the kinematics of §3.
    #[test]
    fn desired_angle_rates_match_finite_differences() {
        for opt in derivative_option_sets() {
            let checked = desired_angle_rates_match_along(0.0, &opt);
            assert!(
                checked > 0,
                "every ψe* sample was clipped: the test checked nothing ({opt:?})"
            );
        }
    }

    /// The same with the vehicle heading 150° off the course (cos ψe < 0),
    /// where θ* takes the second branch of the exact solve: it must stay a
    /// physical pitch in (−π/2, π/2), solve a3(θ*) = ρA μ, and its rate must
    /// still be the derivative.
    #[test]
    fn pitch_target_stays_physical_when_heading_away() {
        for opt in derivative_option_sets() {
            desired_angle_rates_match_along(2.6, &opt);
        }
    }

    /// Checks θ*, θ̇* at three times along the motion with yaw offset
    /// `psi0`, and ψ̇e* where ψe* is not clipped; returns how many ψ̇e* were
    /// checked.
    fn desired_angle_rates_match_along(psi0: f64, opt: &GuidanceOptions) -> usize {
        let gains = BacksteppingGains::default();
        let eval = |t: f64, pos: [f64; 5]| {
            let (mut s, dv, dw) = motion(t, psi0);
            [s.x, s.y, s.z, s.theta, s.psi] = pos;
            let (vc, err, bar, dm) = steps_at(opt, &s, t, (dv, dw), (-0.8 * s.u, 0.8 * s.u), None);
            // The target solves a3(θ*) = ρA μ with μ the saturated σz/ρA and
            // a3(θ) = cθd cψe sin θ − sθd cos θ, and is a physical pitch.
            let a3 = err.cos_theta_d * err.cos_psi_e * vc.theta_star.sin()
                - err.sin_theta_d * vc.theta_star.cos();
            let kbar = if opt.lateral_kbar { bar.kbar } else { 0.0 };
            let sigma_z = (s.w + (gains.k3 + kbar) * err.e[2]) / dm.ud;
            let rho_a = (err.cos_theta_d * err.cos_psi_e).hypot(err.sin_theta_d);
            let (mu, _) = opt.saturate(sigma_z / rho_a, gains.sigma_max);
            assert!(
                (a3 - rho_a * mu).abs() < 1e-12,
                "a3(θ*) {a3} vs ρA μ {}",
                rho_a * mu
            );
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

    /// r_d and q_d at the motion's state at time `t` with r and q replaced,
    /// v̇̂ and ŵ̇ holding their Coriolis terms in r and q, and the loop gains.
    fn rates_at(opt: &GuidanceOptions, t: f64, r: f64, q: f64) -> VirtualControls {
        let (mut s, dv, dw) = motion(t, 0.0);
        s.r = r;
        s.q = q;
        let (dv_hat_dr, dw_hat_dq) = (-0.81 * s.u, 0.81 * s.u);
        let coupled = (dv + dv_hat_dr * r, dw + dw_hat_dq * q);
        steps_at(opt, &s, t, coupled, (dv_hat_dr, dw_hat_dq), None).0
    }

    /// G_ψ = ∂r_d/∂r and G_θ = ∂q_d/∂q against central differences in r
    /// and q, for every saturation and k̄ choice; with the limiter the
    /// reported and the differenced gains must be min(G, G_lim) of the
    /// analytic law's G (§13.3–13.4), and a limit above G must change
    /// nothing.
    #[test]
    fn loop_gains_are_the_partial_derivatives() {
        // r_d and q_d are affine in r and q (the W terms make them large
        // here, ~1e6): a wide step keeps the rounding error small.
        let h = 1e-2;
        let mut limited_seen = [false; 2];
        for base in derivative_option_sets() {
            for derivative in [AngleDerivative::Analytic, AngleDerivative::Limited] {
                // Limits below this motion's gains (≈ 0.08–0.15), so the
                // limiter engages.
                let opt = GuidanceOptions {
                    derivative,
                    max_loop_gain: 0.03,
                    relaxed_loop_gain: 0.06,
                    loop_gain_error: 5.0,
                    ..base
                };
                for t in [0.7, 1.9, 3.4] {
                    let (s, _, _) = motion(t, 0.0);
                    let vc = rates_at(&opt, t, s.r, s.q);
                    let (gp, gt) = (vc.loop_gain_psi, vc.loop_gain_theta);
                    let fd_psi = (rates_at(&opt, t, s.r + h, s.q).rd
                        - rates_at(&opt, t, s.r - h, s.q).rd)
                        / (2.0 * h);
                    let fd_theta = (rates_at(&opt, t, s.r, s.q + h).qd
                        - rates_at(&opt, t, s.r, s.q - h).qd)
                        / (2.0 * h);
                    let (want_psi, want_theta) = (gp, gt);
                    if derivative == AngleDerivative::Limited {
                        // The analytic law's gains at the same state.
                        let raw = rates_at(&base, t, s.r, s.q);
                        let rp = Wavy.sample(t);
                        let dm = DesiredMotion::from_reference(&rp);
                        let e = BodyErrors::new(&s, &rp, &dm).norm_sq().sqrt();
                        let angle = vc.theta_tilde.abs().max(vc.psi_tilde.abs());
                        let limit = opt.loop_gain_limit(e, angle);
                        assert_eq!(gp, raw.loop_gain_psi.min(limit));
                        assert_eq!(gt, raw.loop_gain_theta.min(limit));
                        limited_seen[0] |= raw.loop_gain_psi > limit;
                        limited_seen[1] |= raw.loop_gain_theta > limit;
                    }
                    assert!(
                        (fd_psi - want_psi).abs() < 1e-6,
                        "∂r_d/∂r at t={t} {opt:?}: fd {fd_psi} vs {want_psi}"
                    );
                    assert!(
                        (fd_theta - want_theta).abs() < 1e-6,
                        "∂q_d/∂q at t={t} {opt:?}: fd {fd_theta} vs {want_theta}"
                    );
                }
            }
        }
        assert_eq!(limited_seen, [true, true], "the limiter never engaged");
        // A limit above the gains leaves the analytic law unchanged.
        let loose = GuidanceOptions {
            derivative: AngleDerivative::Limited,
            max_loop_gain: 50.0,
            relaxed_loop_gain: 50.0,
            ..GuidanceOptions::default()
        };
        let (s, _, _) = motion(1.9, 0.0);
        assert_eq!(
            rates_at(&loose, 1.9, s.r, s.q),
            rates_at(&GuidanceOptions::default(), 1.9, s.r, s.q)
        );
    }

    /// With `derivative = "td"`, ψ̇e* and θ̇* are the derivative outputs of
    /// TDs fed ψe* and θ*: along a sampled motion they follow the central
    /// differences of the ψe*, θ* samples to within the TD lag, and ψe*, θ*
    /// themselves are the analytic law's.
    #[test]
    fn td_angle_rates_follow_the_sampled_angles() {
        let opt = GuidanceOptions {
            derivative: AngleDerivative::Td,
            angle_td_r: 50.0,
            ..GuidanceOptions::default()
        };
        let step = 0.01;
        let mut tds = [TrackingDifferentiator::new(opt.angle_td_r, step, step); 2];
        let mut series = Vec::new();
        for k in 0..=500 {
            let t = 1.0 + k as f64 * step;
            let (s, dv, dw) = motion(t, 0.0);
            let td = steps_at(&opt, &s, t, (dv, dw), (0.0, 0.0), Some(&mut tds)).0;
            let exact = steps_at(
                &GuidanceOptions::default(),
                &s,
                t,
                (dv, dw),
                (0.0, 0.0),
                None,
            )
            .0;
            assert_eq!(
                (td.psie_star, td.theta_star),
                (exact.psie_star, exact.theta_star)
            );
            series.push(td);
        }
        let mut worst = [0.0_f64; 2];
        let mut scale = [0.0_f64; 2];
        // From 3 s after the start (TDs converged) to 5 s (μ reaches the
        // clip at ≈ 6.5 s, where θ* has a kink the TD cannot follow).
        for k in 300..500 {
            let (a, b) = (&series[k + 1], &series[k - 1]);
            let fd = [
                (a.psie_star - b.psie_star) / (2.0 * step),
                (a.theta_star - b.theta_star) / (2.0 * step),
            ];
            let td = [series[k].dpsie_star, series[k].dtheta_star];
            for i in 0..2 {
                worst[i] = worst[i].max((td[i] - fd[i]).abs());
                scale[i] = scale[i].max(fd[i].abs());
            }
        }
        assert!(
            worst[0] < 0.01 * scale[0] && worst[1] < 0.01 * scale[1],
            "TD rate errors {worst:?} against rates up to {scale:?}"
        );
    }
}
