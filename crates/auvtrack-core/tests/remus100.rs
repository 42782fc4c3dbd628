//! REMUS 100 (`docs/remus100.md`): the open-loop step run against the
//! reference figures (§5), and "never NaN, never panics" over valid
//! inputs for f, the RK4 step and the allocation.
//!
//! Failure persistence is switched off so that a failing run leaves no
//! `proptest-regressions/` file behind; a failure prints its minimal input.

use auvtrack_core::Command;
use auvtrack_core::remus100::constants::{DELTA_MAX, N_MAX};
use auvtrack_core::remus100::{FlowSpeeds, Remus100, Remus100State, WaterCurrent, step_input};
use core::f64::consts::PI;
use proptest::prelude::*;

/// The open-loop reference run (`docs/remus100.md` §5): from rest,
/// the step command at the sample times t_k = k h, RK4 at h = 0.01 s for
/// 200 s. The figures are the reference's, to the digits it prints.
#[test]
fn open_loop_step_run_matches_the_reference_figures() {
    let vehicle = Remus100::new();
    let still = WaterCurrent::default();
    let h = 0.01;
    let mut s = Remus100State::default();
    for k in 0..20_000u32 {
        let t = f64::from(k) * h;
        s = vehicle.rk4_step(&s, &step_input(t), &still, h);
        assert!(s.is_finite(), "non-finite at t = {t}");
    }
    let [x, y, z, phi, theta, psi] = s.eta;
    // Each figure to half a unit of its last printed digit.
    for (got, want, half_unit, what) in [
        (x, 257.66, 0.005, "x [m]"),
        (y, 17.64, 0.005, "y [m]"),
        (z, -39.55, 0.005, "z [m]"),
        (phi.to_degrees(), 1.019, 0.0005, "φ [°]"),
        (psi.to_degrees(), 366.3, 0.05, "ψ [°]"),
        (s.nu[0], 2.55364, 0.000005, "u [m/s]"),
    ] {
        assert!((got - want).abs() <= half_unit, "{what}: {got} vs {want}");
    }
    assert!(
        theta.to_degrees().abs() < 0.01,
        "θ ≈ 0: {}°",
        theta.to_degrees()
    );
    // The actuator states reached their commands: rudder and stern at 0,
    // full rpm.
    assert!(s.u_actual[0].abs() < 1e-12 && s.u_actual[1].abs() < 1e-12);
    assert!((s.u_actual[2] - N_MAX).abs() < 1e-9);
}

#[test]
fn the_step_command_switches_strictly_after_its_times() {
    let deg = PI / 180.0;
    assert_eq!(step_input(0.0), [5.0 * deg, -5.0 * deg, N_MAX]);
    assert_eq!(step_input(50.0)[1], -5.0 * deg);
    assert_eq!(step_input(50.01)[1], 0.0);
    assert_eq!(step_input(100.0)[0], 5.0 * deg);
    assert_eq!(step_input(100.01), [0.0, 0.0, N_MAX]);
    // At h = 0.01 the sample t = 5000 h is exactly 50 (no switch yet).
    assert_eq!(5000.0 * 0.01, 50.0);
}

#[test]
fn a_state_beyond_its_box_is_clipped_at_the_step_start() {
    // docs/remus100.md §5: a 20° rudder command at h = 0.02 steps the
    // clipped 15° state to 15° + 1° = 16° inside the step, whatever the
    // state was before; the returned state is clipped to the stop, 15°
    // (the reference simulator stores the 16°; the next step clips it, so
    // the motion is the same).
    let vehicle = Remus100::new();
    let deg = PI / 180.0;
    for start in [15.0 * deg, 16.0 * deg, 40.0 * deg] {
        let s = Remus100State {
            u_actual: [start, -start, 1600.0],
            ..Remus100State::default()
        };
        let next = vehicle.rk4_step(
            &s,
            &[20.0 * deg, -20.0 * deg, 1e6],
            &WaterCurrent::default(),
            0.02,
        );
        assert_eq!(
            next.u_actual,
            [DELTA_MAX, -DELTA_MAX, N_MAX],
            "from {start}"
        );
        let back = vehicle.rk4_step(&s, &[-1.0, 1.0, -3000.0], &WaterCurrent::default(), 0.02);
        assert!(back.u_actual[0].abs() <= DELTA_MAX && back.u_actual[1].abs() <= DELTA_MAX);
        assert!(back.u_actual[2].abs() <= N_MAX);
    }
    // The motion is that of the unclipped step: the state stepped on from
    // the clipped end equals the state stepped on from the unclipped one.
    let s = Remus100State {
        nu: [1.5, 0.0, 0.0, 0.0, 0.0, 0.0],
        u_actual: [14.9 * deg, 0.0, 1500.0],
        ..Remus100State::default()
    };
    let cmd = [30.0 * deg, 0.0, 3000.0];
    let a = vehicle.rk4_step(&s, &cmd, &WaterCurrent::default(), 0.02);
    assert_eq!(a.u_actual, [DELTA_MAX, 0.0, N_MAX]);
    let unclipped = Remus100State {
        u_actual: [16.0 * deg, 0.0, 1600.0],
        ..a
    };
    assert_eq!(
        vehicle.rk4_step(&a, &cmd, &WaterCurrent::default(), 0.02),
        vehicle.rk4_step(&unclipped, &cmd, &WaterCurrent::default(), 0.02)
    );
    // Inside the box the lag is linear, and one RK4 step of x' = (c − x)/T
    // is exactly x1 = c + (x0 − c) R(−h/T) with R(z) = 1 + z + z²/2 + z³/6 + z⁴/24.
    let s = Remus100State {
        u_actual: [0.0, 0.1, 500.0],
        ..Remus100State::default()
    };
    let next = vehicle.rk4_step(&s, &[0.05, -0.1, 1000.0], &WaterCurrent::default(), 0.01);
    let lag = |x0: f64, c: f64, t: f64| {
        let z = -0.01 / t;
        c + (x0 - c) * (1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0)
    };
    assert!((next.u_actual[0] - lag(0.0, 0.05, 0.1)).abs() < 1e-15);
    assert!((next.u_actual[1] - lag(0.1, -0.1, 0.1)).abs() < 1e-15);
    assert!((next.u_actual[2] - lag(500.0, 1000.0, 1.0)).abs() < 1e-12);
}

#[test]
fn the_five_dof_view_drops_roll_and_the_actuators() {
    let s = Remus100State {
        eta: [1.0, 2.0, 3.0, 0.4, 0.5, 0.6],
        nu: [7.0, 8.0, 9.0, 1.0, 1.1, 1.2],
        u_actual: [0.1, 0.2, 300.0],
    };
    let v = s.five_dof();
    assert_eq!(
        v.to_array(),
        [1.0, 2.0, 3.0, 0.5, 0.6, 7.0, 8.0, 9.0, 1.1, 1.2]
    );
    assert_eq!(Remus100State::from_array(&s.to_array()), s);
    let d = auvtrack_core::remus100::Derivatives {
        nu_dot: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
        ..Default::default()
    };
    assert_eq!(d.five_dof_nu_dot(), [1.0, 2.0, 3.0, 5.0, 6.0]);
}

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Body velocities up to 4 m/s in surge, 3 m/s in sway and heave and
/// 3 rad/s in each rate.
fn velocities() -> impl Strategy<Value = [f64; 6]> {
    (
        -4f64..4.0,
        -3f64..3.0,
        -3f64..3.0,
        -3f64..3.0,
        -3f64..3.0,
        -3f64..3.0,
    )
        .prop_map(|(u, v, w, p, q, r)| [u, v, w, p, q, r])
}

/// Valid inputs: |θ| ≤ 80°, speeds to a few m/s, rates to 3 rad/s,
/// actuator states and commands up to twice their limits (either sign),
/// currents to 2 m/s in any direction.
fn valid_inputs() -> impl Strategy<Value = (Remus100State, [f64; 3], WaterCurrent)> {
    let eta = (
        -1e3f64..1e3,
        -1e3f64..1e3,
        -100f64..300.0,
        -PI..PI,
        -80f64.to_radians()..80f64.to_radians(),
        -20f64..20.0,
    );
    let nu = velocities();
    let act = (
        -2.0 * DELTA_MAX..2.0 * DELTA_MAX,
        -2.0 * DELTA_MAX..2.0 * DELTA_MAX,
        -2.0 * N_MAX..2.0 * N_MAX,
    );
    let cmd = (
        -2.0 * DELTA_MAX..2.0 * DELTA_MAX,
        -2.0 * DELTA_MAX..2.0 * DELTA_MAX,
        -2.0 * N_MAX..2.0 * N_MAX,
    );
    let current = (0f64..2.0, -2.0 * PI..2.0 * PI);
    (eta, nu, act, cmd, current).prop_map(|(e, nu, a, c, (speed, direction))| {
        (
            Remus100State {
                eta: [e.0, e.1, e.2, e.3, e.4, e.5],
                nu,
                u_actual: [a.0, a.1, a.2],
            },
            [c.0, c.1, c.2],
            WaterCurrent::constant(speed, direction),
        )
    })
}

proptest! {
    #![proptest_config(config(3000))]

    #[test]
    fn derivatives_are_finite_over_valid_inputs((s, cmd, current) in valid_inputs()) {
        let d = Remus100::new().state_derivative(&s, &cmd, &current);
        prop_assert!(d.to_array().iter().all(|x| x.is_finite()), "{:?}", d);
    }

    #[test]
    fn rk4_steps_are_finite_over_valid_inputs((s, cmd, current) in valid_inputs(), h in 0.001f64..0.05) {
        let next = Remus100::new().rk4_step(&s, &cmd, &current, h);
        prop_assert!(next.is_finite(), "{:?}", next);
    }

    #[test]
    fn allocation_and_forces_are_finite_over_valid_inputs(
        (s, _, _) in valid_inputs(),
        tu in -1e4f64..1e4, tq in -1e3f64..1e3, tr in -1e3f64..1e3,
    ) {
        let v = Remus100::new();
        let speeds = FlowSpeeds::from_velocity(s.nu[0], s.nu[1], s.nu[2]);
        let a = v.allocate(&Command { tau_u: tu, tau_q: tq, tau_r: tr }, &speeds);
        prop_assert!(a.iter().all(|x| x.is_finite()));
        let limited = v.generalized_forces(&a, &speeds);
        let applied = v.generalized_forces(&s.u_actual, &speeds);
        prop_assert!(limited.is_finite() && applied.is_finite());
    }
}

/// Valid unforced states: any attitude with |θ| ≤ 80°, velocities and rates
/// up to a few m/s and rad/s.
fn unforced_states() -> impl Strategy<Value = ([f64; 6], [f64; 6])> {
    (
        (-PI..PI, -80f64.to_radians()..80f64.to_radians(), -PI..PI),
        velocities(),
    )
        .prop_map(|((phi, theta, psi), nu)| ([0.0, 0.0, 0.0, phi, theta, psi], nu))
}

proptest! {
    #![proptest_config(config(3000))]

    /// The energy balance of the unforced vehicle in still water (hand
    /// derivation, `docs/remus100.md` §4): with
    /// E = ½ νᵀMν + z_g W (1 − cos φ cos θ),
    /// Ė = νᵀ M ν̇ + z_g W (sin φ cos θ φ̇ + cos φ sin θ θ̇). The restoring
    /// power cancels the second term exactly, C_RB is skew, the zeroed C_A
    /// still has νᵀC_Aν = (A22 − A33) v w p + (A55 − A66) p q r = 0, the hull
    /// lift is normal to the (u, w) flow and its drag along it (power
    /// −sqrt(u² + w²) F_D), the cross flow's power is −k Σ|v + x_i r|³ and
    /// the damping's −νᵀDν. So Ė equals minus that dissipation (and is ≤ 0);
    /// a sign error in any force term breaks the equality.
    #[test]
    fn the_unforced_vehicle_dissipates_exactly((eta, nu) in unforced_states()) {
        let v = Remus100::new();
        let c = v.constants();
        let d = v.derivatives(&eta, &nu, &[0.0; 3], &[0.0; 3], 0.0, 0.0);
        let kinetic: f64 = (0..6)
            .map(|i| (0..6).map(|k| nu[i] * c.mass[i][k] * d.nu_dot[k]).sum::<f64>())
            .sum();
        let (phi, theta) = (eta[3], eta[4]);
        let potential = c.z_g_w
            * (phi.sin() * theta.cos() * d.eta_dot[3] + phi.cos() * theta.sin() * d.eta_dot[4]);
        let [u, sway, w, p, q, r] = nu;
        let speed2 = u * u + sway * sway + w * w;
        let fade = (-3.0 * speed2.sqrt()).exp();
        let damping = c.d11_0 * fade * u * u + c.d22_0 * fade * sway * sway + c.d33 * w * w
            + c.d44 * p * p + c.d55 * q * q + c.d66 * r * r;
        let cl = c.cl_alpha * w.atan2(u);
        let drag = 0.5 * 1026.0 * speed2 * c.s * (c.cd_0 + cl * cl / c.induced_drag_denominator);
        let lift_drag = (u * u + w * w).sqrt() * drag;
        let cross_flow: f64 = (0..=20)
            .map(|i| c.crossflow_factor * (sway + (-0.8 + 0.08 * f64::from(i)) * r).abs().powi(3))
            .sum();
        let dissipation = damping + lift_drag + cross_flow;
        let scale = dissipation + (0..6).map(|i| (nu[i] * c.mass[i][i] * d.nu_dot[i]).abs()).sum::<f64>();
        prop_assert!(
            (kinetic + potential + dissipation).abs() <= 1e-12 * scale,
            "Ė = {} against −{} (scale {})", kinetic + potential, dissipation, scale
        );
    }
}
