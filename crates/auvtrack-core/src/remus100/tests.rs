//! Unit tests of the REMUS 100 model against `docs/remus100.md`: the test
//! vectors of the specification (§4, accuracy) and the steady states
//! derived by hand in §8.

use super::constants::{DerivedConstants, N_MAX, RHO, T_PROP, WAKE_FACTOR, Z_G};
use super::*;

const DEG: f64 = core::f64::consts::PI / 180.0;

/// max_i |got_i − want_i| ≤ tol · max_i |want_i| (relative to the ∞-norm,
/// the accuracy measure of `docs/remus100.md` §4).
fn close_inf(got: &[f64], want: &[f64], tol: f64, what: &str) {
    let scale = want.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    let err = got
        .iter()
        .zip(want)
        .fold(0.0f64, |m, (g, w)| m.max((g - w).abs()));
    assert!(
        err <= tol * scale.max(f64::MIN_POSITIVE),
        "{what}: error {err:e} over ∞-norm {scale:e}\n got  {got:?}\n want {want:?}"
    );
}

struct Vector {
    eta: [f64; 6],
    nu: [f64; 6],
    u_actual: [f64; 3],
    u_command: [f64; 3],
    v_c: f64,
    beta_c: f64,
    eta_dot: [f64; 6],
    nu_dot: [f64; 6],
    u_actual_dot: [f64; 3],
}

/// The three test vectors of the specification (`docs/remus100.md` §4).
fn vectors() -> [Vector; 3] {
    [
        Vector {
            eta: [10.0, -5.0, 20.0, 0.1, -0.2, 0.5],
            nu: [2.0, 0.1, -0.05, 0.02, -0.03, 0.04],
            u_actual: [5.0 * DEG, -3.0 * DEG, 1200.0],
            u_command: [10.0 * DEG, 2.0 * DEG, 1525.0],
            v_c: 0.5,
            beta_c: 1.2,
            eta_dot: [
                1.6770158042443617,
                1.035226008366432,
                0.35836448473075716,
                0.012539223876011495,
                -0.033843461624213901,
                0.037553738637619537,
            ],
            nu_dot: [
                0.26134584543505457,
                0.069692909997529445,
                0.040818822733366331,
                -2.8262273071444364,
                0.25477825428308781,
                -0.06394594446940674,
            ],
            u_actual_dot: [0.87266462599716466, 0.87266462599716488, 325.0],
        },
        Vector {
            eta: [0.0, 0.0, 5.0, -0.8, 1.0, -2.5],
            nu: [0.3, -1.2, 0.9, -0.7, 0.6, -0.9],
            u_actual: [20.0 * DEG, -18.0 * DEG, 1700.0],
            u_command: [-20.0 * DEG, 20.0 * DEG, -300.0],
            v_c: 0.9,
            beta_c: -2.0,
            eta_dot: [
                -1.2468503872376706,
                -0.69373036798218102,
                0.55145470202418101,
                -2.346880320237652,
                -0.22759645620127131,
                -1.9571445123727309,
            ],
            nu_dot: [
                13.996403848695662,
                9.6617362587313842,
                -4.6531588039601157,
                57.894063355672081,
                -1.9151698232979824,
                19.722402752201162,
            ],
            u_actual_dot: [-6.1086523819801526, 6.1086523819801526, -1825.0],
        },
        Vector {
            eta: [0.0; 6],
            nu: [0.0; 6],
            u_actual: [0.0, 0.0, -600.0],
            u_command: [0.0; 3],
            v_c: 0.0,
            beta_c: 0.0,
            eta_dot: [0.0; 6],
            nu_dot: [
                -0.50907600225138006,
                -0.0026139021895858188,
                0.0,
                -0.25468580872472912,
                0.042313119854961077,
                0.0,
            ],
            u_actual_dot: [0.0, 0.0, 600.0],
        },
    ]
}

#[test]
fn test_vectors_match_to_1e_12_relative() {
    let vehicle = Remus100::new();
    for (k, tv) in vectors().iter().enumerate() {
        let d = vehicle.derivatives(
            &tv.eta,
            &tv.nu,
            &tv.u_actual,
            &tv.u_command,
            tv.v_c,
            tv.beta_c,
        );
        close_inf(
            &d.eta_dot,
            &tv.eta_dot,
            1e-12,
            &format!("TV{} eta_dot", k + 1),
        );
        close_inf(&d.nu_dot, &tv.nu_dot, 1e-12, &format!("TV{} nu_dot", k + 1));
        close_inf(
            &d.u_actual_dot,
            &tv.u_actual_dot,
            1e-12,
            &format!("TV{} u_actual_dot", k + 1),
        );
    }
}

/// Run the vehicle from rest with a constant command for `seconds` at
/// h = 0.01 s in still water.
fn run_constant(command: [f64; 3], seconds: f64) -> Remus100State {
    let vehicle = Remus100::new();
    let still = WaterCurrent::default();
    let steps = (seconds / 0.01).round() as usize;
    let mut s = Remus100State::default();
    for _ in 0..steps {
        s = vehicle.rk4_step(&s, &command, &still, 0.01);
    }
    s
}

/// Root of `f` in [lo, hi] by bisection (f(lo), f(hi) of opposite signs).
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let positive_at_lo = f(lo) > 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == positive_at_lo {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Forward-branch propeller thrust and torque at n rpm and ground speed U,
/// written from `docs/remus100.md` §4.4 with the tabulated coefficients.
fn propeller_by_hand(c: &DerivedConstants, n: f64, speed: f64) -> (f64, f64) {
    let n_s = n / 60.0;
    let v_a = WAKE_FACTOR * speed;
    (
        c.c_t2 * n_s * n_s + c.c_tv * v_a * n_s,
        c.c_q2 * n_s * n_s + c.c_qv * v_a * n_s,
    )
}

/// Straight, level cruise at full rpm (`docs/remus100.md` §8.1).
///
/// With fins at zero, v = w = p = q = r = 0 and θ = 0 every Coriolis term
/// vanishes (ω = 0 and v × M v = 0 for the linear part), the angle of
/// attack is 0 and the cross flow is 0, so the surge balance alone fixes U:
///
/// (1 − t) (cT2 n_s² + cTV · 0.944 U · n_s) = d11_0 e^(−3U) U + ½ ρ S CD_0 U²,
///
/// with n_s = 1525/60 rev/s; its root is U = 2.55365 m/s (the docs' 2.5536).
/// The propeller torque K_prop/10 is then balanced by the restoring moment
/// alone, sin φ = (K_prop/10)/(z_g W): φ = 1.0188°. The sway kicked by the
/// roll transient (through M24) is damped only by the faded d22 and the
/// quadratic cross flow, so it decays over many minutes; it is ~2e-4 m/s
/// after 200 s and changes U only through v², far below the tolerances.
#[test]
fn full_rpm_cruise_speed_and_heel_match_the_hand_balance() {
    let c = DerivedConstants::new();
    let speed = bisect(
        |u| {
            let (thrust, _) = propeller_by_hand(&c, N_MAX, u);
            (1.0 - T_PROP) * thrust
                - c.d11_0 * (-3.0 * u).exp() * u
                - 0.5 * RHO * c.s * c.cd_0 * u * u
        },
        1.0,
        4.0,
    );
    assert!((speed - 2.5536).abs() < 5e-5, "hand root {speed}");
    let (_, torque) = propeller_by_hand(&c, N_MAX, speed);
    let heel = (torque / 10.0 / c.z_g_w).asin();
    assert!(
        (heel.to_degrees() - 1.019).abs() < 5e-4,
        "heel {}°",
        heel.to_degrees()
    );

    let s = run_constant([0.0, 0.0, N_MAX], 200.0);
    assert!(
        (s.nu[0] - speed).abs() < 1e-7 * speed,
        "u = {} vs {speed}",
        s.nu[0]
    );
    assert!((s.eta[3] - heel).abs() < 1e-7, "φ = {} vs {heel}", s.eta[3]);
    assert!(s.nu[1].abs() < 1e-3 && s.nu[2].abs() < 1e-9 && s.eta[4].abs() < 1e-9);
    assert!(s.nu[3].abs() < 1e-9 && s.nu[4].abs() < 1e-9 && s.nu[5].abs() < 1e-9);
}

/// Steady climb under a constant stern plane δ_s = −5° at full rpm
/// (`docs/remus100.md` §8.2).
///
/// A straight trim has ω = 0, so every Coriolis term and the cross flow
/// vanish and the six balances decouple:
/// * pitch: −x_s Z_s = z_g W sin θ (no other pitch moment acts: the hull
///   lift acts at CO and d55 multiplies q = 0), so
///   sin θ = 0.8 Z_s/(z_g W) with Z_s = −k_s (u² + w²) δ_s;
/// * surge and heave, in (u, w) with α = atan2(w, u), U² = u² + w²:
///   (1 − t) X_prop(U) + X_s − d11_0 e^(−3U) u − cos α F_D + sin α F_L = 0,
///   Z_s − d33 w − sin α F_D − cos α F_L = 0;
/// * roll: sin φ = (K_prop/10)/(z_g W cos θ); sway and yaw: v = r = 0.
///
/// Solved by Newton in (u, w): u = 2.54947 m/s, w = 0.02925 m/s,
/// θ = 20.857° nose up, φ = 1.0925°, climbing on a path 20.2° up.
#[test]
fn stern_plane_trim_matches_the_hand_balance() {
    let c = DerivedConstants::new();
    let delta_s = -5.0 * DEG;
    let balances = |u: f64, w: f64| {
        let u2 = u * u + w * w;
        let speed = u2.sqrt();
        let alpha = w.atan2(u);
        let cl = c.cl_alpha * alpha;
        let pressure = 0.5 * RHO * u2 * c.s;
        let (f_d, f_l) = (
            pressure * (c.cd_0 + cl * cl / c.induced_drag_denominator),
            pressure * cl,
        );
        let z_s = -c.k_s * u2 * delta_s;
        let x_s = -c.k_s * u2 * delta_s * delta_s;
        let (thrust, _) = propeller_by_hand(&c, N_MAX, speed);
        [
            (1.0 - T_PROP) * thrust + x_s - c.d11_0 * (-3.0 * speed).exp() * u - alpha.cos() * f_d
                + alpha.sin() * f_l,
            z_s - c.d33 * w - alpha.sin() * f_d - alpha.cos() * f_l,
        ]
    };
    let (mut u, mut w) = (2.5, 0.0);
    for _ in 0..30 {
        let f = balances(u, w);
        let e = 1e-7;
        let (fu, fw) = (balances(u + e, w), balances(u, w + e));
        let j = [
            [(fu[0] - f[0]) / e, (fw[0] - f[0]) / e],
            [(fu[1] - f[1]) / e, (fw[1] - f[1]) / e],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        u -= (j[1][1] * f[0] - j[0][1] * f[1]) / det;
        w -= (j[0][0] * f[1] - j[1][0] * f[0]) / det;
    }
    let u2 = u * u + w * w;
    let theta = (-c.x_fin * (-c.k_s * u2 * delta_s) / c.z_g_w).asin();
    let (_, torque) = propeller_by_hand(&c, N_MAX, u2.sqrt());
    let phi = (torque / 10.0 / (c.z_g_w * theta.cos())).asin();
    assert!(
        (theta.to_degrees() - 20.857).abs() < 1e-3,
        "θ = {}°",
        theta.to_degrees()
    );

    let s = run_constant([0.0, delta_s, N_MAX], 300.0);
    assert!((s.nu[0] - u).abs() < 1e-7 * u, "u {} vs {u}", s.nu[0]);
    assert!((s.nu[2] - w).abs() < 1e-7, "w {} vs {w}", s.nu[2]);
    assert!((s.eta[4] - theta).abs() < 1e-7, "θ {} vs {theta}", s.eta[4]);
    assert!((s.eta[3] - phi).abs() < 1e-7, "φ {} vs {phi}", s.eta[3]);
    assert!(s.nu[3].abs() < 1e-9 && s.nu[4].abs() < 1e-9 && s.nu[5].abs() < 1e-9);
    // Climbing: ż = −u sθ + … < 0 at about U sin(θ − α).
    let dz = Remus100::new()
        .state_derivative(&s, &[0.0, delta_s, N_MAX], &WaterCurrent::default())
        .eta_dot[2];
    let path = theta - w.atan2(u);
    assert!((dz + u2.sqrt() * path.sin()).abs() < 1e-3, "ż = {dz}");
}

/// Steady turn under a constant rudder δ_r = 5° at full rpm
/// (`docs/remus100.md` §8.3).
///
/// In the horizontal plane (w = p = q = 0, φ = θ = 0 in the dynamics)
/// C_RB(ν)ν reduces to (−m v r, m u r, 0, −m z_g u r, −m z_g v r, 0), the
/// C_A terms vanish (each has a factor p), α = 0, and the surge, sway and
/// yaw balances are, with every force on the left:
/// * surge: (1 − t) X_prop(U) + X_r + m v r − d11_0 e^(−3U) u − ½ ρ S CD_0 U² = 0
/// * sway:  Y_r + Y_h(v, r) − m u r − d22_0 e^(−3U) v = 0
/// * yaw:   x_r Y_r + N_h(v, r) − d66 r = 0
///
/// with U² = u² + v², Y_r = −k_r U² δ_r, X_r = Y_r δ_r and the 21-point
/// cross flow Y_h, N_h. Newton gives u = 2.53755 m/s, v = −0.18489 m/s,
/// r = 0.062997 rad/s: a 40.4 m radius at 4.2° drift angle. The roll and
/// pitch balances then give the heel and the trim:
/// * roll: z_g W sin φ = K_prop/10 + m z_g u r  → φ = 1.958°;
/// * pitch: z_g W sin θ = m z_g v r − d55 q with the turn's
///   q = ψ̇ cos θ sin φ ≈ r sin φ  → θ = −0.287°.
///
/// The simulated turn also has the small q, p and w this reduced form
/// leaves out of the horizontal balances; they enter those only at
/// second order (e.g. m w q in surge, ~1e-5 N against tens of N), so u, v
/// and r agree to 1e-4 relative. The heel and trim formulas drop d44 p,
/// the heave coupling and cos φ, cos θ factors (each ~1e-3 of the kept
/// terms), hence 1 % and 2 %.
#[test]
fn rudder_turn_matches_the_hand_balance() {
    let c = DerivedConstants::new();
    let delta_r = 5.0 * DEG;
    let cross_flow = |v: f64, r: f64| {
        let (mut y, mut n) = (0.0, 0.0);
        for i in 0..=20 {
            let x = -0.8 + 0.08 * f64::from(i);
            let flow = v + x * r;
            y -= c.crossflow_factor * flow.abs() * flow;
            n -= c.crossflow_factor * x * flow.abs() * flow;
        }
        (y, n)
    };
    let balances = |x: [f64; 3]| {
        let [u, v, r] = x;
        let u2 = u * u + v * v;
        let speed = u2.sqrt();
        let fade = (-3.0 * speed).exp();
        let y_r = -c.k_r * u2 * delta_r;
        let (y_h, n_h) = cross_flow(v, r);
        let (thrust, _) = propeller_by_hand(&c, N_MAX, speed);
        [
            (1.0 - T_PROP) * thrust + y_r * delta_r + c.m * v * r
                - c.d11_0 * fade * u
                - 0.5 * RHO * c.s * c.cd_0 * u2,
            y_r + y_h - c.m * u * r - c.d22_0 * fade * v,
            c.x_fin * y_r + n_h - c.d66 * r,
        ]
    };
    let mut x = [2.5, -0.1, 0.05];
    for _ in 0..40 {
        let f = balances(x);
        // Jacobian by forward differences, solved by Cramer's rule.
        let mut j = [[0.0; 3]; 3];
        for k in 0..3 {
            let mut xp = x;
            xp[k] += 1e-7;
            let fp = balances(xp);
            for i in 0..3 {
                j[i][k] = (fp[i] - f[i]) / 1e-7;
            }
        }
        let det3 = |m: [[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let d = det3(j);
        for k in 0..3 {
            let mut jk = j;
            for i in 0..3 {
                jk[i][k] = f[i];
            }
            x[k] -= det3(jk) / d;
        }
    }
    let [u, v, r] = x;
    let speed = (u * u + v * v).sqrt();
    assert!((speed / r - 40.39).abs() < 0.01, "radius {}", speed / r);
    let (_, torque) = propeller_by_hand(&c, N_MAX, speed);
    let heel = ((torque / 10.0 + c.m * Z_G * u * r) / c.z_g_w).asin();
    let trim = ((c.m * Z_G * v * r - c.d55 * r * heel.sin()) / c.z_g_w).asin();

    let s = run_constant([delta_r, 0.0, N_MAX], 300.0);
    for (got, want, what) in [(s.nu[0], u, "u"), (s.nu[1], v, "v"), (s.nu[5], r, "r")] {
        assert!(
            (got - want).abs() < 1e-4 * want.abs(),
            "{what} {got} vs {want}"
        );
    }
    assert!(
        (s.eta[3] - heel).abs() < 0.01 * heel,
        "φ {} vs {heel}",
        s.eta[3]
    );
    assert!(
        (s.eta[4] - trim).abs() < 0.02 * trim.abs(),
        "θ {} vs {trim}",
        s.eta[4]
    );
    // A steady turn: the body rates are ψ̇ (−sθ, cθ sφ, cθ cφ) exactly.
    let d = Remus100::new().state_derivative(&s, &[delta_r, 0.0, N_MAX], &WaterCurrent::default());
    let psi_dot = d.eta_dot[5];
    let (sp, cp) = s.eta[3].sin_cos();
    let (st, ct) = s.eta[4].sin_cos();
    close_inf(
        &s.nu[3..],
        &[-psi_dot * st, psi_dot * ct * sp, psi_dot * ct * cp],
        1e-9,
        "turn body rates",
    );
    assert!(
        d.nu_dot.iter().all(|a| a.abs() < 1e-9),
        "not steady: {:?}",
        d.nu_dot
    );
}

/// A vehicle drifting with the water (ground velocity = the current's,
/// relative velocity 0) feels no force (`docs/remus100.md` §4.1): level,
/// without rates, it is in equilibrium and moves with the current. With a
/// yaw rate r added, the body-frame current turns, ν̇ gets Dν_c =
/// (r v_c, −r u_c), and pure yaw adds only −(d66 r + dr2 r|r|)/M66 (the
/// cross flow of pure yaw has no side force, C(ν_r) ν_r = 0).
#[test]
fn drifting_with_the_current_is_force_free() {
    let vehicle = Remus100::new();
    let c = vehicle.constants();
    let (speed, direction, psi): (f64, f64, f64) = (0.7, 2.0, -0.4);
    let (u_c, v_c) = (
        speed * (direction - psi).cos(),
        speed * (direction - psi).sin(),
    );
    let eta = [0.0, 0.0, 10.0, 0.0, 0.0, psi];
    let d = vehicle.derivatives(
        &eta,
        &[u_c, v_c, 0.0, 0.0, 0.0, 0.0],
        &[0.0; 3],
        &[0.0; 3],
        speed,
        direction,
    );
    assert!(d.nu_dot.iter().all(|a| a.abs() < 1e-15), "{:?}", d.nu_dot);
    close_inf(
        &d.eta_dot,
        &[
            speed * direction.cos(),
            speed * direction.sin(),
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        1e-15,
        "drift",
    );
    let r = 0.3;
    let d = vehicle.derivatives(
        &eta,
        &[u_c, v_c, 0.0, 0.0, 0.0, r],
        &[0.0; 3],
        &[0.0; 3],
        speed,
        direction,
    );
    let nominal = vehicle.nominal_params(0.0).unwrap();
    let yaw = -(c.d66 * r + nominal.dr2 * r * r) / c.mass[5][5];
    close_inf(
        &d.nu_dot,
        &[r * v_c, -r * u_c, 0.0, 0.0, 0.0, yaw],
        1e-14,
        "turning drift",
    );
}

/// Drifting with a current that changes in time (speed, direction and the
/// vertical current w_c): ν_r = 0, so the only acceleration is the current's
/// own, d/dt (V cos(β − ψ), V sin(β − ψ), w_c) at ψ̇ = 0, and f equals its
/// finite difference along the current's time history.
#[test]
fn drifting_with_a_changing_current_accelerates_with_it() {
    let vehicle = Remus100::new();
    let psi = 0.3;
    let at = |t: f64| WaterCurrent {
        speed: 0.5 + 0.01 * t,
        direction: 2.6 + 0.02 * t,
        vertical: 0.1 - 0.003 * t,
        speed_rate: 0.01,
        direction_rate: 0.02,
        vertical_rate: -0.003,
    };
    let body = |c: &WaterCurrent| {
        [
            c.speed * (c.direction - psi).cos(),
            c.speed * (c.direction - psi).sin(),
            c.vertical,
        ]
    };
    let t = 4.0;
    let [u, v, w] = body(&at(t));
    let d = vehicle.derivatives_in(
        &[0.0, 0.0, 10.0, 0.0, 0.0, psi],
        &[u, v, w, 0.0, 0.0, 0.0],
        &[0.0; 3],
        &[0.0; 3],
        &at(t),
    );
    let h = 1e-5;
    let (p, m) = (body(&at(t + h)), body(&at(t - h)));
    let fd: Vec<f64> = (0..3).map(|i| (p[i] - m[i]) / (2.0 * h)).collect();
    close_inf(&d.nu_dot[..3], &fd, 1e-9, "changing drift");
    close_inf(&d.nu_dot[3..], &[0.0; 3], 1e-15, "no moment");
}

/// The fin and propeller signs of `docs/remus100.md` §1 on the whole model,
/// at 1.5 m/s straight and level: δ_r > 0 → ṙ > 0; δ_s > 0 → q̇ < 0 (nose
/// down); forward rpm accelerates and heels to starboard (ṗ > 0).
#[test]
fn actuator_signs_on_the_whole_model() {
    let vehicle = Remus100::new();
    let nu = [1.5, 0.0, 0.0, 0.0, 0.0, 0.0];
    let f = |act: [f64; 3]| {
        vehicle
            .derivatives(&[0.0; 6], &nu, &act, &act, 0.0, 0.0)
            .nu_dot
    };
    let base = f([0.0; 3]);
    assert!(f([0.1, 0.0, 0.0])[5] > 0.0 && base[5] == 0.0);
    // (The surge drag alone gives q̇ ≠ 0 through M15, hence the comparison.)
    assert!(f([0.0, 0.1, 0.0])[4] < base[4]);
    let prop = f([0.0, 0.0, 1500.0]);
    assert!(prop[0] > base[0] && prop[3] > 0.0);
}
