//! Trim and linearisation (docs/model.md §22): equilibria whose
//! derivatives vanish, Jacobians against central differences and against
//! entries derived by hand from docs/model.md §3–§4 and docs/remus100.md.

use auvtrack_core::linear::{LinearModel, TrimCondition, TrimError, Vertical, linearize, trim};
use auvtrack_core::remus100::Remus100;
use auvtrack_core::remus100::constants::{
    D_PROP, JA_MAX, KT_0, KT_MAX, N_MAX, RHO, T_DELTA, T_N, T_PROP, WAKE_FACTOR,
};
use auvtrack_core::{TrueFactors, VehicleParams};

/// The simulated WL-II of the paper scenario (nominal × true factors).
fn paper_plant() -> VehicleParams {
    VehicleParams::default().scaled(&TrueFactors::default())
}

/// The full derivative vector at a trim point.
fn derivatives<M: LinearModel>(model: &M, x: &[f64], u: &[f64]) -> Vec<f64> {
    let mut dx = vec![0.0; x.len()];
    model.derivatives(x, u, &mut dx);
    dx
}

/// Every derivative except the positions' (x y z ψ) within 1e-10 of 0,
/// ψ̇ of `turn_rate`; returns the derivatives.
fn assert_steady<M: LinearModel>(model: &M, x: &[f64], u: &[f64], turn_rate: f64) -> Vec<f64> {
    let names = model.state_names();
    let dx = derivatives(model, x, u);
    for (name, d) in names.iter().zip(&dx) {
        match *name {
            "x" | "y" | "z" => {}
            "psi" => assert!((d - turn_rate).abs() <= 1e-10, "ψ̇ = {d}"),
            _ => assert!(d.abs() <= 1e-10, "d{name}/dt = {d:e}"),
        }
    }
    dx
}

#[test]
fn wl2_level_trim_at_the_paper_cruise_balances_the_surge_drag() {
    let p = paper_plant();
    let t = trim(&p, &TrimCondition::level(1.0)).unwrap();
    let dx = assert_steady(&p, &t.state, &t.inputs, 0.0);
    // Hand: τu = d11 u + du2 u² = 56 + 120 at u = 1; no pitch or yaw moment.
    assert!((t.inputs[0] - 176.0).abs() < 1e-9, "τu = {}", t.inputs[0]);
    assert!(t.inputs[1].abs() < 1e-12 && t.inputs[2].abs() < 1e-12);
    assert!(t.state[3].abs() < 1e-12, "θ = {}", t.state[3]);
    assert!(
        (dx[0] - 1.0).abs() < 1e-12 && dx[2].abs() < 1e-12,
        "ẋ = 1, ż = 0"
    );
}

#[test]
fn wl2_pitch_trim_holds_the_restoring_moment_and_climbs() {
    let p = paper_plant();
    let theta = 0.1;
    let condition = TrimCondition {
        vertical: Vertical::Pitch(theta),
        ..TrimCondition::level(1.0)
    };
    let t = trim(&p, &condition).unwrap();
    let dx = assert_steady(&p, &t.state, &t.inputs, 0.0);
    // Hand: w = 0 (heave balance), τq = G_M sin θ, ż = −u sin θ.
    assert!((t.inputs[1] - p.gm * theta.sin()).abs() < 1e-10);
    assert!((dx[2] + theta.sin()).abs() < 1e-12);
}

#[test]
fn wl2_trim_of_the_paper_helix_is_a_steady_descending_turn() {
    // The paper's helix: 0.05 rad/s, 0.2 m/s down, at 1 m/s surge.
    let p = paper_plant();
    let condition = TrimCondition {
        speed: 1.0,
        vertical: Vertical::DepthRate(0.2),
        turn_rate: 0.05,
    };
    let t = trim(&p, &condition).unwrap();
    let dx = assert_steady(&p, &t.state, &t.inputs, 0.05);
    assert!((dx[2] - 0.2).abs() <= 1e-10, "ż = {}", dx[2]);
    // Hand: ψ̇ = r / cos θ (§3), nose down to descend, sway outward (v < 0).
    let theta = t.state[3];
    assert!((t.state[9] - 0.05 * theta.cos()).abs() < 1e-12);
    assert!(
        theta < 0.0 && t.state[6] < 0.0,
        "θ = {theta}, v = {}",
        t.state[6]
    );
}

#[test]
fn remus100_level_trim_at_its_cruise_speed() {
    let remus = Remus100::new();
    let t = trim(&remus, &TrimCondition::level(1.5)).unwrap();
    assert_steady(&remus, &t.state, &t.inputs, 0.0);
    // Level: ż = 0; commands equal the actuator states, inside their limits.
    let dx = derivatives(&remus, &t.state, &t.inputs);
    assert!(dx[2].abs() <= 1e-10);
    let n = t.inputs[2];
    assert!(n > 0.0 && n < N_MAX, "n = {n}");
    assert!((t.state[14] - n).abs() < 1e-9);
    assert!(t.inputs[0].abs() < 0.26 && t.inputs[1].abs() < 0.26);
    // The same with a steady turn at 0.05 rad/s.
    let turn = TrimCondition {
        turn_rate: 0.05,
        ..TrimCondition::level(1.5)
    };
    let t = trim(&remus, &turn).unwrap();
    assert_steady(&remus, &t.state, &t.inputs, 0.05);
}

#[test]
fn trim_refuses_what_it_cannot_reach_with_the_residual() {
    // 4 m/s is beyond full propeller speed (1525 rpm gives about 2.55 m/s).
    let err = trim(&Remus100::new(), &TrimCondition::level(4.0)).unwrap_err();
    let TrimError::NotConverged { residual, .. } = err else {
        panic!("{err:?}");
    };
    assert!(residual > 1e-6, "{residual}");
    assert!(err.to_string().contains("did not converge"), "{err}");
    let bad = trim(&paper_plant(), &TrimCondition::level(-1.0)).unwrap_err();
    assert!(bad.to_string().starts_with("speed = -1"), "{bad}");
    let steep = TrimCondition {
        vertical: Vertical::Pitch(2.0),
        ..TrimCondition::level(1.0)
    };
    assert!(
        trim(&paper_plant(), &steep)
            .unwrap_err()
            .to_string()
            .starts_with("pitch = 2")
    );
}

/// Central differences of f with the steps `step(v)`, A then B.
fn differences<M: LinearModel>(
    model: &M,
    x: &[f64],
    u: &[f64],
    step: impl Fn(f64) -> f64,
) -> (Vec<f64>, Vec<f64>) {
    let (n, m) = (x.len(), u.len());
    let column = |plus: Vec<f64>, minus: Vec<f64>, h: f64| -> Vec<f64> {
        plus.iter()
            .zip(&minus)
            .map(|(p, q)| (p - q) / (2.0 * h))
            .collect()
    };
    let mut a = vec![0.0; n * n];
    for j in 0..n {
        let h = step(x[j]);
        let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
        xp[j] += h;
        xm[j] -= h;
        let c = column(derivatives(model, &xp, u), derivatives(model, &xm, u), h);
        for i in 0..n {
            a[i * n + j] = c[i];
        }
    }
    let mut b = vec![0.0; n * m];
    for j in 0..m {
        let h = step(u[j]);
        let (mut up, mut um) = (u.to_vec(), u.to_vec());
        up[j] += h;
        um[j] -= h;
        let c = column(derivatives(model, x, &up), derivatives(model, x, &um), h);
        for i in 0..n {
            b[i * m + j] = c[i];
        }
    }
    (a, b)
}

/// |got − want| ≤ 1e-6 |want| entry by entry (1e-9 absolute for zeros).
fn assert_relative(got: &[f64], want: &[f64], what: &str) {
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= 1e-6 * w.abs() + 1e-9,
            "{what}[{k}]: {g:e} vs {w:e}"
        );
    }
}

#[test]
fn wl2_analytic_jacobians_equal_central_differences() {
    let p = paper_plant();
    // A generic point (every coupling active) and the helix trim.
    let generic = [3.0, -2.0, 5.0, 0.3, -2.1, 1.2, -0.15, 0.08, 0.04, -0.2];
    let helix = trim(
        &p,
        &TrimCondition {
            speed: 1.0,
            vertical: Vertical::DepthRate(0.2),
            turn_rate: 0.05,
        },
    )
    .unwrap();
    for (x, u) in [
        (generic.to_vec(), vec![150.0, -3.0, 4.0]),
        (helix.state, helix.inputs),
    ] {
        let lin = linearize(&p, &x, &u).unwrap();
        // A step of 1e-7: the trim has v = w = q = 0, where |v| v is not twice
        // differentiable and a central difference errs by O(h).
        let (a, b) = differences(&p, &x, &u, |v| 1e-7 * v.abs().max(1.0));
        assert_relative(&lin.a, &a, "A");
        assert_relative(&lin.b, &b, "B");
    }
}

#[test]
fn wl2_jacobian_entries_derived_by_hand() {
    // docs/model.md §4 at level cruise u0 = 1 m/s (θ = ψ = 0, v = w = q = r = 0).
    let p = paper_plant();
    let t = trim(&p, &TrimCondition::level(1.0)).unwrap();
    let lin = linearize(&p, &t.state, &t.inputs).unwrap();
    let a = |i: usize, j: usize| lin.a[i * 10 + j];
    let b = |i: usize, j: usize| lin.b[i * 3 + j];
    let u0 = 1.0;
    let close = |got: f64, want: f64| {
        assert!(
            (got - want).abs() < 1e-13 * want.abs().max(1.0),
            "{got} vs {want}"
        )
    };
    // States: x0 y1 z2 θ3 ψ4 u5 v6 w7 q8 r9; inputs τu τq τr.
    close(b(5, 0), 1.0 / p.m11);
    close(b(8, 1), 1.0 / p.m55);
    close(b(9, 2), 1.0 / p.m66);
    close(a(5, 5), -(p.d11 + 2.0 * p.du2 * u0) / p.m11);
    close(a(6, 6), -p.d22 / p.m22);
    close(a(6, 9), -p.m11 * u0 / p.m22);
    close(a(7, 7), -p.d33 / p.m33);
    close(a(7, 8), p.m11 * u0 / p.m33);
    close(a(8, 7), (p.m33 - p.m11) * u0 / p.m55);
    close(a(8, 3), -p.gm / p.m55);
    close(a(8, 8), -p.d55 / p.m55);
    close(a(9, 6), (p.m11 - p.m22) * u0 / p.m66);
    close(a(9, 9), -p.d66 / p.m66);
    // Kinematics: ẋ = u, ẏ = u ψ + v, ż = −u θ + w, θ̇ = q, ψ̇ = r.
    close(a(0, 5), 1.0);
    close(a(1, 4), u0);
    close(a(1, 6), 1.0);
    close(a(2, 3), -u0);
    close(a(2, 7), 1.0);
    close(a(3, 8), 1.0);
    close(a(4, 9), 1.0);
    assert_eq!(lin.dims, (10, 3, 10));
}

#[test]
fn remus100_jacobians_agree_with_a_finer_stencil_and_with_hand_entries() {
    let remus = Remus100::new();
    let t = trim(&remus, &TrimCondition::level(1.5)).unwrap();
    let lin = linearize(&remus, &t.state, &t.inputs).unwrap();
    assert_eq!(lin.dims, (15, 3, 12));
    // An independent estimate with a step 16 times larger than fd_step's:
    // 2 D(h/2) − D(h) with h = 1e-4·max(1, |v|) (exact for the |v| v drag at
    // v = 0, O(h²) elsewhere).
    let (coarse_a, coarse_b) =
        differences(&remus, &t.state, &t.inputs, |v| 1e-4 * v.abs().max(1.0));
    let (fine_a, fine_b) = differences(&remus, &t.state, &t.inputs, |v| 5e-5 * v.abs().max(1.0));
    let richardson =
        |c: &[f64], f: &[f64]| -> Vec<f64> { c.iter().zip(f).map(|(c, f)| 2.0 * f - c).collect() };
    assert_relative(&lin.a, &richardson(&coarse_a, &fine_a), "A");
    assert_relative(&lin.b, &richardson(&coarse_b, &fine_b), "B");
    // The same in a steady turn (every strip's cross flow away from its kink).
    let turn = trim(
        &remus,
        &TrimCondition {
            turn_rate: 0.05,
            ..TrimCondition::level(1.5)
        },
    )
    .unwrap();
    let turning = linearize(&remus, &turn.state, &turn.inputs).unwrap();
    let (ca, _) = differences(&remus, &turn.state, &turn.inputs, |v| {
        1e-4 * v.abs().max(1.0)
    });
    let (fa, _) = differences(&remus, &turn.state, &turn.inputs, |v| {
        5e-5 * v.abs().max(1.0)
    });
    assert_relative(&turning.a, &richardson(&ca, &fa), "A (turn)");
    // Hand entries (docs/remus100.md §4.4, §4.12): the lags take the commands,
    // ṅ = (n_c − n)/T_n, δ̇ = (δ_c − δ)/T_δ; the commands act on nothing else.
    let b = |i: usize, j: usize| lin.b[i * 3 + j];
    let a = |i: usize, j: usize| lin.a[i * 15 + j];
    let rel =
        |got: f64, want: f64| assert!((got - want).abs() <= 1e-6 * want.abs(), "{got} vs {want}");
    rel(b(12, 0), 1.0 / T_DELTA);
    rel(b(13, 1), 1.0 / T_DELTA);
    rel(b(14, 2), 1.0 / T_N);
    rel(a(14, 14), -1.0 / T_N);
    for i in 0..12 {
        assert_eq!((b(i, 0), b(i, 1), b(i, 2)), (0.0, 0.0, 0.0), "row {i}");
    }
    // ∂u̇/∂n = M⁻¹₁₁ (1 − t) ∂X_prop/∂n with X_prop = ρD⁴(KT0 n_s² + (KTmax − KT0)/Ja_max · V_a n_s / D),
    // n_s = n/60 and V_a = 0.944 U (straight flight: U = |(u, v, w)|).
    let (n_s, x) = (t.state[14] / 60.0, &t.state);
    let ground = (x[6] * x[6] + x[7] * x[7] + x[8] * x[8]).sqrt();
    let dthrust = RHO
        * D_PROP.powi(4)
        * (2.0 * KT_0 * n_s + (KT_MAX - KT_0) / JA_MAX * WAKE_FACTOR * ground / D_PROP)
        / 60.0;
    let minv = remus.constants().mass_inv;
    rel(a(6, 14), minv[0][0] * (1.0 - T_PROP) * dthrust);
}

#[test]
fn linearize_refuses_a_non_finite_point_and_the_pitch_singularity() {
    use auvtrack_core::Rule;
    use auvtrack_core::linear::LinearizeError;
    let p = paper_plant();
    let remus = Remus100::new();
    let half_pi = core::f64::consts::FRAC_PI_2;
    // The 10-state WL-II point and REMUS 100's 15 states, θ at index 3 / 4.
    let wl2 = |theta: f64| vec![0.0, 0.0, 0.0, theta, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0];
    let rem = |theta: f64| {
        let mut x = vec![0.0; 15];
        x[4] = theta;
        x[6] = 1.5;
        x
    };
    let refused = |e: Result<_, LinearizeError>| e.map(|_| ()).unwrap_err();
    let e = refused(linearize(&p, &[f64::NAN; 10], &[0.0; 3]));
    assert!(
        matches!(
            e,
            LinearizeError::Invalid {
                argument: "state",
                index: 0,
                name: "x",
                rule: Rule::Finite,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(e.to_string(), "state[0] (x) = NaN: must be a finite number");
    let e = refused(linearize(&p, &wl2(0.0), &[0.0, f64::INFINITY, 0.0]));
    assert_eq!(
        e.to_string(),
        "inputs[1] (tau_q) = inf: must be a finite number"
    );
    for theta in [half_pi, -half_pi, 2.0, -3.0] {
        for (e, index) in [
            (refused(linearize(&p, &wl2(theta), &[0.0; 3])), 3),
            (
                refused(linearize(&remus, &rem(theta), &[0.0, 0.0, 1000.0])),
                4,
            ),
        ] {
            assert_eq!(
                e,
                LinearizeError::Invalid {
                    argument: "state",
                    index,
                    name: "theta",
                    value: theta,
                    rule: Rule::BelowRightAngle,
                }
            );
            assert!(e.to_string().contains("below π/2"), "{e}");
        }
    }
    let e = refused(linearize(&remus, &rem(0.1), &[0.0, f64::NAN, 1000.0]));
    assert!(
        e.to_string().starts_with("inputs[1] (delta_s) = NaN"),
        "{e}"
    );
    // Just inside the singularity the Jacobians are still computed.
    let theta = half_pi - 1e-3;
    assert!(linearize(&p, &wl2(theta), &[0.0; 3]).is_ok());
    assert!(linearize(&remus, &rem(theta), &[0.0, 0.0, 1000.0]).is_ok());
    assert_eq!(
        refused(linearize(&p, &[0.0; 9], &[0.0; 3])),
        LinearizeError::Length {
            states: 10,
            inputs: 3
        }
    );
}
