//! Unit tests of the REMUS 100 model against `docs/remus100.md`: the test
//! vectors of §10.1 and the steady states derived by hand in §8.

use super::constants::{DELTA_MAX, N_MAX};
use super::*;

const DEG: f64 = core::f64::consts::PI / 180.0;

/// max_i |got_i − want_i| ≤ tol · max_i |want_i| (relative to the ∞-norm,
/// the accuracy measure of `docs/remus100.md` §10).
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

/// The three test vectors of `docs/remus100.md` §10.1.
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
