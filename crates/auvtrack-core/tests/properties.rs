//! Property tests: "never NaN, never panics" over random valid inputs, plus
//! the analytic-derivative property of the desired angles (docs/model.md §13 steps 2–3).
//!
//! * (a) `fhan` and the tracking differentiator (docs/model.md §9);
//! * (b) the vehicle drift and the plant derivatives (docs/model.md §3–4);
//! * (c) both controllers stepped on random states, times and gains (docs/model.md §13, §14);
//! * (d) θ̇* and ψ̇e* against central finite differences along the kinematics;
//! * (e) the desired attitude from the reference tangent (docs/model.md §10).
//!
//! Failure persistence is switched off so that a failing run leaves no
//! `proptest-regressions/` file behind; a failure prints its minimal input.

use auvtrack_core::control::{
    AngleDerivative, AsinSaturation, GuidanceOptions, KinematicInputs, virtual_controls,
};
use auvtrack_core::{
    BacksteppingAdrc, BacksteppingConfig, BacksteppingGains, BacksteppingSmc, BarrierBound,
    BarrierFallback, BarrierTerms, BodyErrors, Command, Controller, DesiredMotion,
    ExternalDisturbance, Helix, ObserverBandwidths, Plant, ReferencePoint, SmcGains, State,
    TdParams, Telemetry, Tracking, TrackingDifferentiator, Trajectory, TrueFactors, VehicleParams,
    fhan, rk4_step,
};
use core::f64::consts::PI;
use proptest::prelude::*;

/// `cases` random cases, no regression file.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

fn all_finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// Every number a controller reports for one step.
fn telemetry_values(tm: &Telemetry) -> Vec<f64> {
    let d = &tm.desired;
    let e = &tm.errors;
    let b = &tm.barrier;
    let v = &tm.virtuals;
    let mut out = Vec::with_capacity(48);
    out.extend(tm.command.to_array());
    out.extend([d.psi_d, d.theta_d, d.ud, d.dpsi_d, d.dtheta_d, d.dud]);
    out.extend(e.e);
    out.extend([e.theta_e, e.psi_e, e.a1, e.a3]);
    out.extend([b.kb, b.kbar, b.dkbar, b.weight, b.ratio]);
    out.extend(tm.d_hat);
    out.extend([
        v.ud,
        v.qd,
        v.rd,
        v.theta_star,
        v.dtheta_star,
        v.psie_star,
        v.dpsie_star,
        v.theta_tilde,
        v.psi_tilde,
    ]);
    out.extend(tm.filtered);
    out.extend(tm.filtered_rates);
    out
}

// ---------------------------------------------------------------------------
// (a) fhan and the tracking differentiator
// ---------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(2000))]

    /// fhan is finite, bounded by the acceleration factor and odd in (x1, x2).
    #[test]
    fn fhan_is_finite_bounded_and_odd(
        x1 in -1e6..1e6f64,
        x2 in -1e6..1e6f64,
        r in 1.0..1e4f64,
        h in 1e-4..0.1f64,
        h0_factor in 1.0..10.0f64,
    ) {
        let h0 = h * h0_factor;
        let f = fhan(x1, x2, r, h0);
        prop_assert!(f.is_finite(), "fhan({x1}, {x2}, {r}, {h0}) = {f}");
        prop_assert!(f.abs() <= r * (1.0 + 1e-12), "|fhan| = {} > r = {r}", f.abs());
        prop_assert_eq!(fhan(-x1, -x2, r, h0), -f);
    }

    /// Near the origin (the TD's working region) fhan is finite too, down to
    /// inputs far inside the linear zone.
    #[test]
    fn fhan_is_finite_near_the_origin(
        x1 in -1e-3..1e-3f64,
        x2 in -1e-1..1e-1f64,
        r in 1.0..1e4f64,
        h0 in 1e-4..0.1f64,
    ) {
        let f = fhan(x1, x2, r, h0);
        prop_assert!(f.is_finite() && f.abs() <= r * (1.0 + 1e-12));
    }
}

proptest! {
    #![proptest_config(config(300))]

    /// The TD starts on its first input with zero slope and stays finite on
    /// any bounded input sequence.
    #[test]
    fn td_outputs_are_finite(
        inputs in prop::collection::vec(-1e3..1e3f64, 1..300),
        r in 1.0..1e4f64,
        h in 1e-4..0.1f64,
        h0_factor in 1.0..10.0f64,
    ) {
        let mut td = TrackingDifferentiator::new(r, h, h * h0_factor);
        let first = td.update(inputs[0]);
        prop_assert_eq!(first, (inputs[0], 0.0));
        let mut last = first;
        for &v in &inputs[1..] {
            last = td.update(v);
            let (v1, v2) = last;
            prop_assert!(v1.is_finite() && v2.is_finite(), "({v1}, {v2}) after input {v}");
        }
        prop_assert_eq!(td.output(), last);
    }
}

// ---------------------------------------------------------------------------
// (b) drift and plant derivatives
// ---------------------------------------------------------------------------

prop_compose! {
    /// A bounded state with |θ| < 1.4 (away from the cθ = 0 singularity).
    fn bounded_state()(
        pos in prop::array::uniform3(-1e3..1e3f64),
        theta in -1.4..1.4f64,
        psi in -50.0..50.0f64,
        u in -5.0..5.0f64,
        vw in prop::array::uniform2(-3.0..3.0f64),
        qr in prop::array::uniform2(-3.0..3.0f64),
    ) -> State {
        State {
            x: pos[0], y: pos[1], z: pos[2], theta, psi,
            u, v: vw[0], w: vw[1], q: qr[0], r: qr[1],
        }
    }
}

prop_compose! {
    /// Nominal parameters scaled by random factors in [0.5, 1.5].
    fn vehicle()(factors in prop::array::uniform16(0.5..1.5f64)) -> VehicleParams {
        VehicleParams::default().scaled(&TrueFactors::from_array(factors))
    }
}

prop_compose! {
    fn command()(tau in prop::array::uniform3(-1e4..1e4f64)) -> Command {
        Command { tau_u: tau[0], tau_q: tau[1], tau_r: tau[2] }
    }
}

proptest! {
    #![proptest_config(config(1000))]

    #[test]
    fn drift_is_finite(params in vehicle(), s in bounded_state()) {
        let f = params.drift(&s.nu(), s.theta.sin());
        prop_assert!(all_finite(&f), "drift {f:?} at {s:?}");
    }

    /// ẋ is finite; the kinematics rotate the body velocity (norm preserved)
    /// and θ̇ = q.
    #[test]
    fn plant_derivatives_are_finite(
        params in vehicle(),
        s in bounded_state(),
        c in command(),
        t in 0.0..1e4f64,
    ) {
        let plant = Plant::new(params, ExternalDisturbance::default());
        let att = auvtrack_core::Attitude::of(s.theta, s.psi);
        let dx = plant.derivatives(t, &s, &att, &c, &plant.external_disturbance(t));
        prop_assert!(all_finite(&dx), "derivatives {dx:?} at {s:?}, {c:?}, t = {t}");
        prop_assert_eq!(dx[3], s.q);
        let speed2 = s.u * s.u + s.v * s.v + s.w * s.w;
        let pdot2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
        prop_assert!((pdot2 - speed2).abs() <= 1e-12 * (1.0 + speed2));
        let d = plant.lumped_disturbance(&VehicleParams::default(), t, &s, &c, &c);
        prop_assert!(all_finite(&d));
    }
}

// ---------------------------------------------------------------------------
// (c) controllers on random valid states, times and gains
// ---------------------------------------------------------------------------

prop_compose! {
    /// A configuration in sensible positive ranges; always passes `validate`.
    fn controller_config()(
        k123 in prop::array::uniform3(0.05..2.0f64),
        k45 in prop::array::uniform2(0.1..5.0f64),
        k678 in prop::array::uniform3(0.5..10.0f64),
        beta in 1e-4..0.1f64,
        sigma_max in 0.5..0.99f64,
        h in 1e-3..0.05f64,
        td_r in prop::array::uniform3(1.0..1e3f64),
        h0_factor in prop::option::of(1.0..3.0f64),
        omega in prop::array::uniform5(1.0..30.0f64),
        kb_inf in 0.01..0.5f64,
        kb_span in 0.5..5.0f64,
        lambda in 0.0..1.0f64,
    ) -> BacksteppingConfig {
        BacksteppingConfig {
            h,
            gains: BacksteppingGains {
                k1: k123[0], k2: k123[1], k3: k123[2],
                k4: k45[0], k5: k45[1],
                k6: k678[0], k7: k678[1], k8: k678[2],
                beta, sigma_max,
            },
            td: TdParams { r1: td_r[0], r2: td_r[1], r3: td_r[2], h0: h0_factor.map(|f| h * f) },
            observer: ObserverBandwidths {
                u: omega[0], v: omega[1], w: omega[2], q: omega[3], r: omega[4],
            },
            barrier: BarrierBound { kb0: kb_inf + kb_span, kb_inf, lambda, ..BarrierBound::default() },
            ..BacksteppingConfig::default()
        }
    }
}

prop_compose! {
    /// [`controller_config`] with random guidance options and barrier
    /// fallback (`docs/model.md` §13.1–13.5), valid by construction.
    fn guided_config()(
        cfg in controller_config(),
        saturation in 0..3usize,
        derivative in 0..3usize,
        lateral_kbar in any::<bool>(),
        soft_fraction in 0.05..0.95f64,
        gains in (0.05..2.0f64, 0.0..1.0f64),
        scales in (1e-3..1.0f64, 1e-3..1.0f64),
        angle_td_r in 1.0..200.0f64,
        fallback in any::<bool>(),
    ) -> BacksteppingConfig {
        let mut cfg = cfg;
        cfg.guidance = GuidanceOptions {
            asin_saturation: [AsinSaturation::Clip, AsinSaturation::Tanh, AsinSaturation::Soft][saturation],
            soft_linear: soft_fraction * cfg.gains.sigma_max,
            lateral_kbar,
            derivative: [AngleDerivative::Analytic, AngleDerivative::Td, AngleDerivative::Limited][derivative],
            max_loop_gain: gains.0,
            relaxed_loop_gain: gains.0 + gains.1,
            loop_gain_error: scales.0,
            loop_gain_angle: scales.1,
            angle_td_r,
        };
        if fallback {
            cfg.barrier.on_loss = BarrierFallback::Quadratic;
        }
        cfg
    }
}

prop_compose! {
    fn smc_gains()(
        eta in prop::array::uniform3(0.0..1.0f64),
        phi in prop::array::uniform3(0.01..0.5f64),
    ) -> SmcGains {
        SmcGains {
            eta_u: eta[0], eta_q: eta[1], eta_r: eta[2],
            phi_u: phi[0], phi_q: phi[1], phi_r: phi[2],
        }
    }
}

prop_compose! {
    /// A helix with a nonzero horizontal speed (ρd = R|ω| ≥ 0.05 m/s).
    fn helix()(
        radius in 5.0..50.0f64,
        omega in prop_oneof![0.01..0.2f64, -0.2..-0.01f64],
        descent_rate in -0.5..0.5f64,
        center in prop::array::uniform3(-100.0..100.0f64),
    ) -> Helix {
        Helix { radius, omega, descent_rate, center }
    }
}

/// Where the vehicle is relative to the reference at one sample.
#[derive(Clone, Copy, Debug)]
struct Offset {
    t: f64,
    /// Position offset, scaled by the caller.
    dp: [f64; 3],
    theta: f64,
    /// ψ − ψd before the 2π turns are added.
    dpsi: f64,
    turns: i32,
    nu: [f64; 5],
}

prop_compose! {
    fn offset(max_t: f64)(
        t in 0.0..max_t,
        dp in prop::array::uniform3(-1.0..1.0f64),
        theta in -1.2..1.2f64,
        dpsi in -1.4..1.4f64,
        turns in -3..=3i32,
        u in -0.5..3.0f64,
        vw in prop::array::uniform2(-1.0..1.0f64),
        qr in prop::array::uniform2(-1.0..1.0f64),
    ) -> Offset {
        Offset { t, dp, theta, dpsi, turns, nu: [u, vw[0], vw[1], qr[0], qr[1]] }
    }
}

/// The state described by `o` around the reference point `rp`, with the
/// position offset scaled by `scale`.
fn place(o: &Offset, rp: &ReferencePoint, scale: f64) -> State {
    let dm = DesiredMotion::from_reference(rp);
    State {
        x: rp.p[0] + scale * o.dp[0],
        y: rp.p[1] + scale * o.dp[1],
        z: rp.p[2] + scale * o.dp[2],
        theta: o.theta,
        psi: dm.psi_d + o.dpsi + 2.0 * PI * f64::from(o.turns),
        u: o.nu[0],
        v: o.nu[1],
        w: o.nu[2],
        q: o.nu[3],
        r: o.nu[4],
    }
}

/// How far from the reference the random states are put.
#[derive(Clone, Copy)]
enum Placement {
    /// Within ±2 m per axis (may lie outside the shrinking bound kb(t)).
    Box2m,
    /// Strictly inside the bound: |e| < 0.99 kb(t).
    InsideBound,
}

fn run_controller<C: Controller + auvtrack_core::BacksteppingTelemetry>(
    mut controller: C,
    bound: &BarrierBound,
    traj: &Helix,
    samples: &[(Offset, f64)],
    placement: Placement,
) -> Result<(), TestCaseError> {
    for (o, frac) in samples {
        let rp = traj.sample(o.t);
        let scale = match placement {
            Placement::Box2m => 2.0,
            Placement::InsideBound => {
                // |dp| ≤ √3, so this keeps |e| ≤ 0.99 frac kb(t) < kb(t).
                let (kb, _, _) = bound.evaluate(o.t);
                0.99 * frac * kb / 3f64.sqrt()
            }
        };
        let s = place(o, &rp, scale);
        let c = controller.step(o.t, &s, &s.to_array(), &Tracking::new(&s, rp));
        let tm = *controller.telemetry();
        prop_assert!(
            c.is_finite(),
            "{} command {c:?} at {s:?}, t = {}",
            controller.name(),
            o.t
        );
        let values = telemetry_values(&tm);
        prop_assert!(
            all_finite(&values),
            "{} telemetry {tm:?}",
            controller.name()
        );
        prop_assert_eq!(tm.command, c);
        if let Placement::InsideBound = placement {
            prop_assert!(
                tm.barrier.ratio < 1.0 && !tm.barrier.lost,
                "{:?}",
                tm.barrier
            );
        }
        controller.observe(&c);
    }
    Ok(())
}

/// The ADRC of `cfg` on the random states, both placements.
fn adrc_on_states(
    cfg: BacksteppingConfig,
    traj: &Helix,
    samples: &[(Offset, f64)],
) -> Result<(), TestCaseError> {
    prop_assert_eq!(cfg.validate(), Ok(()));
    for placement in [Placement::Box2m, Placement::InsideBound] {
        let adrc = BacksteppingAdrc::new(VehicleParams::default(), cfg)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        run_controller(adrc, &cfg.barrier, traj, samples, placement)?;
    }
    Ok(())
}

/// The SMC of `cfg`, `smc` on the random states, both placements.
fn smc_on_states(
    cfg: BacksteppingConfig,
    smc: SmcGains,
    traj: &Helix,
    samples: &[(Offset, f64)],
) -> Result<(), TestCaseError> {
    prop_assert_eq!(cfg.validate(), Ok(()));
    for placement in [Placement::Box2m, Placement::InsideBound] {
        let ctrl = BacksteppingSmc::new(VehicleParams::default(), cfg, smc)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        run_controller(ctrl, &cfg.barrier, traj, samples, placement)?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(500))]

    #[test]
    fn adrc_is_finite_on_random_states(
        cfg in controller_config(),
        traj in helix(),
        samples in prop::collection::vec((offset(150.0), 0.0..1.0f64), 1..8),
    ) {
        adrc_on_states(cfg, &traj, &samples)?;
    }

    #[test]
    fn smc_is_finite_on_random_states(
        cfg in controller_config(),
        smc in smc_gains(),
        traj in helix(),
        samples in prop::collection::vec((offset(150.0), 0.0..1.0f64), 1..8),
    ) {
        smc_on_states(cfg, smc, &traj, &samples)?;
    }

    /// Every guidance option set and the barrier fallback keep both laws
    /// finite on the same random states.
    #[test]
    fn guidance_options_keep_both_laws_finite(
        cfg in guided_config(),
        smc in smc_gains(),
        traj in helix(),
        samples in prop::collection::vec((offset(150.0), 0.0..1.0f64), 1..8),
    ) {
        adrc_on_states(cfg, &traj, &samples)?;
        smc_on_states(cfg, smc, &traj, &samples)?;
    }

    /// The two rules that keep the discrete parts sound are enforced.
    #[test]
    fn validate_rejects_h0_below_h_and_unstable_observers(
        cfg in controller_config(),
        shrink in 0.1..0.999f64,
        excess in 2.0..10.0f64,
    ) {
        let mut bad_h0 = cfg;
        bad_h0.td.h0 = Some(cfg.h * shrink);
        prop_assert_eq!(bad_h0.validate().map_err(|e| e.key), Err("td.h0"));
        let mut bad_omega = cfg;
        bad_omega.observer.q = excess / cfg.h;
        prop_assert_eq!(bad_omega.validate().map_err(|e| e.key), Err("observer.q"));
        prop_assert!(BacksteppingAdrc::new(VehicleParams::default(), bad_h0).is_err());
    }
}

// ---------------------------------------------------------------------------
// (d) θ̇* and ψ̇e* against central finite differences
// ---------------------------------------------------------------------------

/// An open-loop motion: body velocities linear in time, ν(t) = ν0 + ν1 (t − t0),
/// pose carried by the kinematics of docs/model.md §3. Every rate the formulas of
/// steps 2–3 use is then exact, v̇ = ν1\[1\] and ẇ = ν1\[2\].
#[derive(Clone, Copy, Debug)]
struct Motion {
    t0: f64,
    nu0: [f64; 5],
    nu1: [f64; 5],
}

impl Motion {
    fn state(&self, t: f64, pose: &[f64; 5]) -> State {
        let nu: [f64; 5] = core::array::from_fn(|i| self.nu0[i] + self.nu1[i] * (t - self.t0));
        let [x, y, z, theta, psi] = *pose;
        let [u, v, w, q, r] = nu;
        State {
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

    /// The pose after moving from (`t`, `pose`) over `dt` (RK4 on the kinematics).
    fn advance(&self, t: f64, pose: &[f64; 5], dt: f64) -> [f64; 5] {
        let f = |tt: f64, p: &[f64; 5]| self.state(tt, p).kinematics();
        rk4_step(f, t, pose, dt)
    }
}

/// Which kinematic design the virtual controls follow.
#[derive(Clone, Copy, Debug)]
enum Lyapunov {
    Barrier,
    Quadratic,
}

fn evaluate(
    motion: &Motion,
    lyap: Lyapunov,
    t: f64,
    pose: &[f64; 5],
) -> (auvtrack_core::control::VirtualControls, f64, f64) {
    let gains = BacksteppingGains::default();
    let bound = BarrierBound::default();
    let s = motion.state(t, pose);
    let rp = Helix::default().sample(t);
    let dm = DesiredMotion::from_reference(&rp);
    let err = BodyErrors::new(&s, &rp, &dm);
    let bar = match lyap {
        Lyapunov::Barrier => BarrierTerms::blf(&bound, t, err.norm_sq(), gains.beta),
        Lyapunov::Quadratic => BarrierTerms::quadratic(&bound, t, err.norm_sq()),
    };
    let vc = virtual_controls(
        &gains,
        &KinematicInputs {
            state: &s,
            desired: &dm,
            errors: &err,
            barrier: &bar,
            dv_hat: motion.nu1[1],
            dw_hat: motion.nu1[2],
            dv_hat_dr: 0.0,
            dw_hat_dq: 0.0,
        },
    );
    // The asin arguments of steps 2 and 3: σy = sin ψe*, μ = sin(θ* − φ0).
    let phi0 = dm.theta_d.sin().atan2(dm.theta_d.cos() * err.psi_e.cos());
    (vc, vc.psie_star.sin(), (vc.theta_star - phi0).sin())
}

prop_compose! {
    fn motion_case()(
        t0 in 0.0..150.0f64,
        dp in prop::array::uniform3(-2.0..2.0f64),
        theta in -1.2..1.2f64,
        dpsi in -1.3..1.3f64,
        turns in -2..=2i32,
        u in -0.5..3.0f64,
        vw in prop::array::uniform2(-0.6..0.6f64),
        qr in prop::array::uniform2(-1.0..1.0f64),
        nu1 in prop::array::uniform5(-0.5..0.5f64),
    ) -> (Motion, [f64; 5]) {
        let rp = Helix::default().sample(t0);
        let psi_d = DesiredMotion::from_reference(&rp).psi_d;
        let pose = [
            rp.p[0] + dp[0],
            rp.p[1] + dp[1],
            rp.p[2] + dp[2],
            theta,
            psi_d + dpsi + 2.0 * PI * f64::from(turns),
        ];
        (Motion { t0, nu0: [u, vw[0], vw[1], qr[0], qr[1]], nu1 }, pose)
    }
}

proptest! {
    #![proptest_config(config(1000))]

    #[test]
    fn desired_angle_rates_match_finite_differences(
        (motion, pose) in motion_case(),
        quadratic in any::<bool>(),
    ) {
        let lyap = if quadratic { Lyapunov::Quadratic } else { Lyapunov::Barrier };
        let sigma_max = BacksteppingGains::default().sigma_max;
        let h = 1e-5;
        let t = motion.t0;
        let (vc, sy, mu) = evaluate(&motion, lyap, t, &pose);
        let (ahead, sy_a, mu_a) = evaluate(&motion, lyap, t + h, &motion.advance(t, &pose, h));
        let (behind, sy_b, mu_b) = evaluate(&motion, lyap, t - h, &motion.advance(t, &pose, -h));
        let margin = sigma_max - 1e-3;
        // Only where no clip is active (a clipped argument has zero rate by design).
        prop_assume!([sy, sy_a, sy_b, mu, mu_a, mu_b].iter().all(|a| a.abs() < margin));

        let fd_theta = (ahead.theta_star - behind.theta_star) / (2.0 * h);
        prop_assert!(
            (fd_theta - vc.dtheta_star).abs() <= 1e-6 * (1.0 + vc.dtheta_star.abs()),
            "θ̇*: analytic {}, finite difference {fd_theta} ({lyap:?})",
            vc.dtheta_star
        );
        let fd_psi = (ahead.psie_star - behind.psie_star) / (2.0 * h);
        prop_assert!(
            (fd_psi - vc.dpsie_star).abs() <= 1e-6 * (1.0 + vc.dpsie_star.abs()),
            "ψ̇e*: analytic {}, finite difference {fd_psi} ({lyap:?})",
            vc.dpsie_star
        );
    }
}

// ---------------------------------------------------------------------------
// (e) desired attitude from the reference tangent
// ---------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(2000))]

    #[test]
    fn desired_motion_is_finite_with_horizontal_speed(
        rho in 1e-3..100.0f64,
        heading in -PI..PI,
        dz in -100.0..100.0f64,
        ddp in prop::array::uniform3(-100.0..100.0f64),
        p in prop::array::uniform3(-1e3..1e3f64),
    ) {
        let rp = ReferencePoint {
            p,
            dp: [rho * heading.cos(), rho * heading.sin(), dz],
            ddp,
        };
        // ρd computed back from the components may round just below 1e-3.
        prop_assume!(rp.horizontal_speed() >= 1e-3);
        let dm = DesiredMotion::from_reference(&rp);
        let values = [dm.psi_d, dm.theta_d, dm.ud, dm.dpsi_d, dm.dtheta_d, dm.dud];
        prop_assert!(all_finite(&values), "{dm:?} from {rp:?}");
        prop_assert!((-PI..PI).contains(&dm.psi_d), "ψd = {}", dm.psi_d);
        prop_assert!(dm.theta_d.abs() <= PI / 2.0);
        prop_assert!(dm.ud >= rp.horizontal_speed() * (1.0 - 1e-15));
    }
}
