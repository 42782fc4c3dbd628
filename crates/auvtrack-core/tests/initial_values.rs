//! The t = 0 intermediate values listed at the end of docs/model.md §15, for
//! both controllers in the paper scenario, each to relative error ≤ 1e-6.
//!
//! These pin the first sample of the closed loop (RLESO output D̂ = 0, TDs
//! starting on their input with zero slope), so a failure here points at one
//! step of the controller rather than at an accumulated drift.
//!
//! docs/model.md §15 prints the values with seven decimals (ψ̇e* = 0.0021087
//! has only five significant digits, so its rounding alone is a relative
//! error of 1.2e-5). The expected values below therefore carry the ten
//! significant digits of the t = 0 row of the reference runs
//! (`tests/data/adrc_ref.csv`, `tests/data/smc_ref.csv`), and
//! `spec_k_prints_these_values` checks that they round to the numbers
//! printed in docs/model.md §15.

use auvtrack_core::paper;

/// Relative tolerance of the docs/model.md §15 values.
const REL_TOL: f64 = 1e-6;

/// Asserts |got − expected| ≤ REL_TOL · |expected|. The spec prints seven or
/// eight significant digits, so every expected value is nonzero.
fn check(name: &str, got: f64, expected: f64) {
    assert!(
        expected != 0.0,
        "{name}: a relative check needs a nonzero value"
    );
    let rel = (got - expected).abs() / expected.abs();
    assert!(
        rel <= REL_TOL,
        "{name}: got {got}, docs/model.md §15 value {expected}, relative error {rel:e}"
    );
}

#[test]
fn adrc_intermediates_at_t0() {
    let mut lp = paper::adrc_loop();
    let s = lp.step();
    assert_eq!(s.k, 0);
    assert_eq!(s.t, 0.0);
    let tm = &s.telemetry;
    let v = &tm.virtuals;

    // D̂[0] = 0 by the RLESO initialisation z[0] = −ω ν[0].
    assert!(
        tm.d_hat.iter().all(|d| d.abs() < 1e-12),
        "D̂(0) = {:?}",
        tm.d_hat
    );

    check("u_d", v.ud, 1.610541463);
    check("ψe*", v.psie_star, -0.6567440894);
    check("ψ̇e*", v.dpsie_star, 0.002108675479);
    check("θ*", v.theta_star, 0.4444630099);
    check("θ̇*", v.dtheta_star, -0.1515318303);
    check("q_d", v.qd, 0.2936417024);
    check("r_d", v.rd, -0.6053505285);
    check("τu", s.applied.tau_u, 593.6982135);
    check("τq", s.applied.tau_q, 106.0310494);
    check("τr", s.applied.tau_r, -197.823654);
    // The command the controller computed is the one that was applied.
    assert_eq!(tm.command, s.applied);
}

#[test]
fn adrc_actual_lumped_disturbance_at_t0() {
    let mut lp = paper::adrc_loop();
    let s = lp.step();
    let expected = [
        -0.1859189064,
        0.01640689089,
        0.03937653815,
        -0.08639891973,
        0.2816177886,
    ];
    for (i, (got, want)) in s.lumped.into_iter().zip(expected).enumerate() {
        check(&format!("D[{i}]"), got, want);
    }
}

#[test]
fn smc_intermediates_at_t0() {
    let mut lp = paper::smc_loop();
    let s = lp.step();
    assert_eq!(s.k, 0);
    let v = &s.telemetry.virtuals;

    check("u_d", v.ud, 1.3);
    check("ψe*", v.psie_star, -0.304692654);
    check("θ*", v.theta_star, 0.1011958148);
    check("q_d", v.qd, 1.027820273);
    check("r_d", v.rd, -1.239291383);
    check("τu", s.applied.tau_u, 696.5);
    check("τq", s.applied.tau_q, 266.7725308);
    check("τr", s.applied.tau_r, -337.8053443);
    assert_eq!(s.telemetry.command, s.applied);
}

#[test]
fn tds_start_on_their_input_with_zero_slope() {
    // Spec I start-up rule, seen through the first closed-loop sample.
    for (name, s) in [
        ("adrc", paper::adrc_loop().step()),
        ("smc", paper::smc_loop().step()),
    ] {
        let tm = &s.telemetry;
        let v = &tm.virtuals;
        assert_eq!(tm.filtered, [v.ud, v.qd, v.rd], "{name}: v1 at k = 0");
        assert_eq!(tm.filtered_rates, [0.0; 3], "{name}: v2 at k = 0");
    }
}

/// (docs/model.md §15 printed value, full-precision value used above, printed decimals).
const SPEC_K_PRINTS: &[(f64, f64, i32)] = &[
    // ADRC
    (1.6105415, 1.610541463, 7),
    (-0.6567441, -0.6567440894, 7),
    (0.0021087, 0.002108675479, 7),
    (0.4444630, 0.4444630099, 7),
    (-0.1515318, -0.1515318303, 7),
    (0.2936417, 0.2936417024, 7),
    (-0.6053505, -0.6053505285, 7),
    (593.69821, 593.6982135, 5),
    (106.03105, 106.0310494, 5),
    (-197.82365, -197.823654, 5),
    // lumped disturbance D(0) under the ADRC input
    (-0.1859189, -0.1859189064, 7),
    (0.0164069, 0.01640689089, 7),
    (0.0393765, 0.03937653815, 7),
    (-0.0863989, -0.08639891973, 7),
    (0.2816178, 0.2816177886, 7),
    // SMC
    (-0.3046927, -0.304692654, 7),
    (0.1011958, 0.1011958148, 7),
    (1.0278203, 1.027820273, 7),
    (-1.2392914, -1.239291383, 7),
    (266.77253, 266.7725308, 5),
    (-337.80534, -337.8053443, 5),
];

#[test]
fn spec_k_prints_these_values() {
    for &(printed, full, decimals) in SPEC_K_PRINTS {
        let half_unit = 0.5 * 10f64.powi(-decimals);
        assert!(
            (printed - full).abs() <= half_unit * (1.0 + 1e-9),
            "{full} does not round to the docs/model.md §15 value {printed}"
        );
    }
}
