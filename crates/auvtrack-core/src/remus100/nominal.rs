//! The controllers' nominal 5-DOF model of REMUS 100 (`docs/remus100.md`
//! §7): a [`VehicleParams`] whose inertias are the diagonal of the REMUS
//! mass matrix and whose dampings are the REMUS hydrodynamic forces
//! linearised at straight, level flight at a design cruise speed U0.

use super::constants::{N_STRIP, RHO};
use super::dynamics::Remus100;
use crate::invalid::InvalidParameter;
use crate::math::exp;
use crate::model::VehicleParams;

/// The design speed of [`Remus100::nominal_params`] used by default
/// \[m/s\]: a speed REMUS flies with authority to spare (1525 rpm gives
/// 2.55 m/s) and at which a 30 m turn radius fits the fin limits
/// (`docs/remus100.md` §7).
pub const NOMINAL_CRUISE_SPEED: f64 = 1.5;

impl Remus100 {
    /// The nominal 5-DOF parameters identified at straight, level flight at
    /// `cruise_speed` U0 ≥ 0 (`docs/remus100.md` §7):
    ///
    /// * m11, m22, m33, m55, m66: the diagonal entries M11, M22, M33,
    ///   M55, M66 (rigid body with z_g and added mass); the M15, M24
    ///   couplings are left to the observers;
    /// * surge: d11 u + du2 u|u| matches the REMUS drag
    ///   d11_0 e^(−3u) u + ½ ρ S CD_0 u² in value and slope at U0:
    ///   d11 = d11_0 e^(−3U0) (1 + 3U0), du2 = ½ ρ S CD_0 − 3 d11_0 e^(−3U0);
    /// * sway: d22 = d22_0 e^(−3U0) (the fade frozen at U0),
    ///   dv2 = 21 · ½ ρ diameter Cd_2D dx (the cross flow of pure sway);
    /// * heave: d33 = d33 + ½ ρ U0 S (CD_0 + CL_α), the slope of the hull
    ///   lift and drag in w at U0; dw2 = 0 (that force is odd and smooth in w);
    /// * pitch: d55 = d55, dq2 = 0; gm = z_g W;
    /// * yaw: d66 = d66, dr2 = ½ ρ diameter Cd_2D dx · Σ|x_i|³ (the cross
    ///   flow of pure yaw).
    ///
    /// A negative or non-finite `cruise_speed` is refused.
    pub fn nominal_params(&self, cruise_speed: f64) -> Result<VehicleParams, InvalidParameter> {
        if !(cruise_speed.is_finite() && cruise_speed >= 0.0) {
            return Err(InvalidParameter {
                key: "cruise_speed",
                value: cruise_speed,
                rule: crate::invalid::Rule::NonNegativeFinite,
            });
        }
        let c = self.constants();
        let u0 = cruise_speed;
        let fade = exp(-3.0 * u0);
        let drag_quadratic = 0.5 * RHO * c.s * c.cd_0;
        let cubes: f64 = (0..=N_STRIP)
            .map(|i| {
                let x = -c.params.length / 2.0 + i as f64 * c.dx;
                (x * x * x).abs()
            })
            .sum();
        let m = &c.mass;
        Ok(VehicleParams {
            m11: m[0][0],
            m22: m[1][1],
            m33: m[2][2],
            m55: m[4][4],
            m66: m[5][5],
            d11: c.d11_0 * fade * (1.0 + 3.0 * u0),
            d22: c.d22_0 * fade,
            d33: c.d33 + 0.5 * RHO * u0 * c.s * (c.cd_0 + c.cl_alpha),
            d55: c.d55,
            d66: c.d66,
            du2: drag_quadratic - 3.0 * c.d11_0 * fade,
            dv2: (N_STRIP + 1) as f64 * c.crossflow_factor,
            dw2: 0.0,
            dq2: 0.0,
            dr2: c.crossflow_factor * cubes,
            gm: c.z_g_w,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The REMUS hydrodynamic and restoring force vector at (η, ν) with the
    /// actuators at zero and no current: M ν̇ (zero fins and n = 0 give
    /// τ = 0, so M ν̇ = τ_LD + τ_CF − (C + D) ν − g).
    fn remus_forces(v: &Remus100, theta: f64, nu: [f64; 6]) -> [f64; 6] {
        let eta = [0.0, 0.0, 0.0, 0.0, theta, 0.0];
        let d = v.derivatives(&eta, &nu, &[0.0; 3], &[0.0; 3], 0.0, 0.0);
        let m = &v.constants().mass;
        core::array::from_fn(|i| (0..6).map(|k| m[i][k] * d.nu_dot[k]).sum())
    }

    /// The nominal damping force of channel `i` (0..5 of the 5-DOF
    /// channels) at velocity `s`.
    fn nominal_force(p: &VehicleParams, i: usize, s: f64) -> f64 {
        let (d, d2) = [
            (p.d11, p.du2),
            (p.d22, p.dv2),
            (p.d33, p.dw2),
            (p.d55, p.dq2),
            (p.d66, p.dr2),
        ][i];
        -d * s - d2 * s.abs() * s
    }

    /// The property the nominal model is built on (docs/remus100.md §7):
    /// along each channel alone, from straight level flight at U0, the
    /// REMUS force and the nominal damping agree in value and slope at the
    /// design point (central differences of the full model); for sway and
    /// yaw also in the |s|s term, for pitch exactly, and heave has no even
    /// part. Checked at three design speeds.
    #[test]
    fn nominal_damping_matches_the_model_at_the_design_point() {
        let v = Remus100::new();
        for u0 in [0.8, NOMINAL_CRUISE_SPEED, 2.2] {
            let p = v.nominal_params(u0).unwrap();
            // Channel i of the 5-DOF model is 6-DOF index k.
            for (i, k) in [(0usize, 0usize), (1, 1), (2, 2), (3, 4), (4, 5)] {
                let base = if i == 0 { u0 } else { 0.0 };
                let force = |s: f64| {
                    let mut nu = [u0, 0.0, 0.0, 0.0, 0.0, 0.0];
                    nu[k] = base + s;
                    remus_forces(&v, 0.0, nu)[k]
                };
                let nominal = |s: f64| nominal_force(&p, i, base + s);
                let e = 1e-4;
                let slope = (force(e) - force(-e)) / (2.0 * e);
                let nominal_slope = (nominal(e) - nominal(-e)) / (2.0 * e);
                assert!(
                    (force(0.0) - nominal(0.0)).abs() < 1e-12 * (1.0 + force(0.0).abs()),
                    "U0 {u0} channel {i}: value {} vs {}",
                    force(0.0),
                    nominal(0.0)
                );
                assert!(
                    (slope - nominal_slope).abs() < 1e-6 * slope.abs(),
                    "U0 {u0} channel {i}: slope {slope} vs {nominal_slope}"
                );
            }
            // Sway and yaw: the quadratic cross flow is represented exactly
            // (sway differs only by the fade at √(U0² + v²) instead of U0).
            for s in [-0.3, 0.2] {
                let sway = remus_forces(&v, 0.0, [u0, s, 0.0, 0.0, 0.0, 0.0])[1];
                assert!(
                    (sway - nominal_force(&p, 1, s)).abs() < 1e-3 * sway.abs(),
                    "sway {s}"
                );
                let yaw = remus_forces(&v, 0.0, [u0, 0.0, 0.0, 0.0, 0.0, s])[5];
                assert!(
                    (yaw - nominal_force(&p, 4, s)).abs() < 1e-12 * yaw.abs(),
                    "yaw {s}"
                );
                let pitch = remus_forces(&v, 0.0, [u0, 0.0, 0.0, 0.0, s, 0.0])[4];
                assert!(
                    (pitch - nominal_force(&p, 3, s)).abs() < 1e-12 * pitch.abs(),
                    "pitch {s}"
                );
                let up = remus_forces(&v, 0.0, [u0, 0.0, s, 0.0, 0.0, 0.0])[2];
                let down = remus_forces(&v, 0.0, [u0, 0.0, -s, 0.0, 0.0, 0.0])[2];
                assert!((up + down).abs() < 1e-12 * up.abs(), "heave is odd in w");
            }
        }
    }

    #[test]
    fn inertia_and_restoring_terms_are_the_models() {
        let v = Remus100::new();
        let p = v.nominal_params(NOMINAL_CRUISE_SPEED).unwrap();
        let m = &v.constants().mass;
        assert_eq!(p.inertia(), [m[0][0], m[1][1], m[2][2], m[4][4], m[5][5]]);
        // At rest, pitched: the pitch moment is −z_g W sin θ = −gm sin θ.
        for theta in [-0.6, 0.3] {
            let pitch = remus_forces(&v, theta, [0.0; 6])[4];
            assert!((pitch + p.gm * theta.sin()).abs() < 1e-14, "θ = {theta}");
        }
        // Hand values at 1.5 m/s (docs/remus100.md §7).
        assert!((p.d33 - 55.7436).abs() < 1e-3, "d33 = {}", p.d33);
        assert!((p.dv2 - 196.128).abs() < 1e-3, "dv2 = {}", p.dv2);
        assert!((p.dr2 - 28.930).abs() < 1e-3, "dr2 = {}", p.dr2);
        assert!((p.du2 - 6.0558).abs() < 1e-3, "du2 = {}", p.du2);
        assert!((p.d11 - 0.097359).abs() < 1e-5, "d11 = {}", p.d11);
        let all = p.to_array();
        assert!(all.iter().all(|x| x.is_finite() && *x >= 0.0));
    }

    #[test]
    fn a_bad_design_speed_is_refused() {
        let v = Remus100::new();
        for bad in [-0.1, f64::NAN, f64::INFINITY] {
            let e = v.nominal_params(bad).unwrap_err();
            assert_eq!(e.key, "cruise_speed");
        }
        assert!(v.nominal_params(0.0).is_ok());
    }
}
