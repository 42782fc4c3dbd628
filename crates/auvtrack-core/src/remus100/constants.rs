//! The REMUS 100 constants (`docs/remus100.md` §2–§3): the primary literals
//! as `const` items, and the quantities derived from them (mass, Lamb's
//! added-mass factors, the mass matrix and its inverse, the damping
//! coefficients, the propeller and fin coefficients), computed once by
//! [`DerivedConstants::new`].

use crate::invalid::InvalidParameter;
use crate::math::{log, sqrt};
use core::f64::consts::PI;

/// Water density ρ \[kg/m³\].
pub const RHO: f64 = 1026.0;
/// Gravity g \[m/s²\].
pub const GRAVITY: f64 = 9.81;
/// Hull length L \[m\].
pub const LENGTH: f64 = 1.6;
/// Hull diameter \[m\].
pub const DIAMETER: f64 = 0.19;
/// Centre of gravity below the body origin, z_g \[m\].
pub const Z_G: f64 = 0.02;
/// Hull drag coefficient on the frontal area.
pub const CD_HULL: f64 = 0.42;
/// Roll added inertia as a fraction of I_x.
pub const R44: f64 = 0.3;
/// Area of one fin \[m²\].
pub const S_FIN: f64 = 0.00665;
/// Rudder lift slope \[1/rad\].
pub const CL_DELTA_R: f64 = 0.5;
/// Stern-plane lift slope \[1/rad\].
pub const CL_DELTA_S: f64 = 0.7;
/// Surge linear-damping time constant \[s\].
pub const T_SURGE: f64 = 20.0;
/// Sway linear-damping time constant \[s\].
pub const T_SWAY: f64 = 20.0;
/// Heave linear-damping time constant \[s\] (equal to the sway one).
pub const T_HEAVE: f64 = T_SWAY;
/// Yaw linear-damping time constant \[s\].
pub const T_YAW: f64 = 1.0;
/// Relative damping ratio of roll.
pub const ZETA_ROLL: f64 = 0.3;
/// Relative damping ratio of pitch.
pub const ZETA_PITCH: f64 = 0.8;
/// Rudder and stern-plane amplitude limit, 15° \[rad\].
pub const DELTA_MAX: f64 = 15.0 * (PI / 180.0);
/// Propeller speed limit \[rpm\] (the model's box is ±`N_MAX`).
pub const N_MAX: f64 = 1525.0;
/// Fin actuator time constant \[s\] (rudder and stern plane).
pub const T_DELTA: f64 = 0.1;
/// Propeller actuator time constant \[s\].
pub const T_N: f64 = 1.0;
/// Propeller diameter \[m\].
pub const D_PROP: f64 = 0.14;
/// Thrust-deduction number.
pub const T_PROP: f64 = 0.1;
/// Advance-speed factor 1 − w: V_a = 0.944 U.
pub const WAKE_FACTOR: f64 = 0.944;
/// Advance number at which `KT_MAX` and `KQ_MAX` hold (a rounded literal,
/// used as written: `docs/remus100.md` §2).
pub const JA_MAX: f64 = 0.6632;
/// Thrust coefficient at J = 0.
pub const KT_0: f64 = 0.4566;
/// Torque coefficient at J = 0.
pub const KQ_0: f64 = 0.0700;
/// Thrust coefficient at J = `JA_MAX`.
pub const KT_MAX: f64 = 0.1798;
/// Torque coefficient at J = `JA_MAX`.
pub const KQ_MAX: f64 = 0.0312;
/// Oswald efficiency of the hull lift/drag.
pub const E_OSW: f64 = 0.7;
/// Number of cross-flow strip intervals; the rule samples `N_STRIP + 1` points.
pub const N_STRIP: usize = 20;

/// The physical parameters of a torpedo-shaped AUV that the model's
/// coefficients derive from (`docs/remus100.md` §2, §2.1): the free keys
/// of `[vehicle.torpedo]` in a scenario. `Default` is REMUS 100 (the
/// constants above). Everything else is derived by
/// [`DerivedConstants::of`]: the mass is that of the displaced prolate
/// spheroid (neutral buoyancy), the inertias, Lamb's added mass, the
/// damping from the time constants and damping ratios, the hull lift and
/// cross-flow from the diameter and length, the fin and propeller
/// coefficients; water density, gravity, the roll added-inertia fraction,
/// the Oswald factor and the 21-point strip rule stay fixed.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct TorpedoParams {
    /// Hull length L \[m\] (REMUS-type vehicle).
    pub length: f64,
    /// Hull diameter \[m\] (< length: a prolate spheroid).
    pub diameter: f64,
    /// Centre of gravity below the body origin z_g \[m\] (> 0: stable in roll and pitch)
    ///.
    pub z_g: f64,
    /// Hull drag coefficient on the frontal area.
    pub cd_hull: f64,
    /// x of the rudder and stern planes \[m\] (behind the origin: < 0, on the hull: ≥ −L/2);
    /// the fins must lie behind the centre.
    pub fin_x: f64,
    /// Area of one fin \[m²\] (two fins make the rudder, two the stern plane).
    pub fin_area: f64,
    /// Rudder lift slope \[1/rad\].
    pub cl_delta_r: f64,
    /// Stern-plane lift slope \[1/rad\].
    pub cl_delta_s: f64,
    /// Surge linear-damping time constant \[s\].
    pub t_surge: f64,
    /// Sway (and heave) linear-damping time constant \[s\].
    pub t_sway: f64,
    /// Yaw linear-damping time constant \[s\].
    pub t_yaw: f64,
    /// Relative damping ratio of roll.
    pub zeta_roll: f64,
    /// Relative damping ratio of pitch.
    pub zeta_pitch: f64,
    /// Fin amplitude limit \[rad\] (< π/2).
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::angle::deserialize")
    )]
    pub fin_limit: f64,
    /// Propeller speed limit \[rpm\].
    pub rpm_limit: f64,
    /// Fin actuator time constant \[s\].
    pub fin_time_constant: f64,
    /// Propeller actuator time constant \[s\].
    pub rpm_time_constant: f64,
    /// Propeller diameter \[m\] (< diameter).
    pub prop_diameter: f64,
    /// Thrust-deduction number t, 0 ≤ t < 1.
    pub thrust_deduction: f64,
    /// Advance-speed factor 1 − w (V_a = factor · U).
    pub wake_factor: f64,
    /// Advance number at which `kt_max` and `kq_max` hold.
    pub ja_max: f64,
    /// Thrust coefficient at J = 0.
    pub kt_0: f64,
    /// Thrust coefficient at J = `ja_max`.
    pub kt_max: f64,
    /// Torque coefficient at J = 0.
    pub kq_0: f64,
    /// Torque coefficient at J = `ja_max`.
    pub kq_max: f64,
}

impl Default for TorpedoParams {
    fn default() -> Self {
        Self {
            length: LENGTH,
            diameter: DIAMETER,
            z_g: Z_G,
            cd_hull: CD_HULL,
            fin_x: -LENGTH / 2.0,
            fin_area: S_FIN,
            cl_delta_r: CL_DELTA_R,
            cl_delta_s: CL_DELTA_S,
            t_surge: T_SURGE,
            t_sway: T_SWAY,
            t_yaw: T_YAW,
            zeta_roll: ZETA_ROLL,
            zeta_pitch: ZETA_PITCH,
            fin_limit: DELTA_MAX,
            rpm_limit: N_MAX,
            fin_time_constant: T_DELTA,
            rpm_time_constant: T_N,
            prop_diameter: D_PROP,
            thrust_deduction: T_PROP,
            wake_factor: WAKE_FACTOR,
            ja_max: JA_MAX,
            kt_0: KT_0,
            kt_max: KT_MAX,
            kq_0: KQ_0,
            kq_max: KQ_MAX,
        }
    }
}

impl TorpedoParams {
    /// The rules of a buildable vehicle (`docs/remus100.md` §2.1); the
    /// error names the key (relative to `vehicle.torpedo`).
    pub fn validate(&self) -> Result<(), InvalidParameter> {
        use crate::invalid::Rule;
        let bad = |key, value, rule| Err(InvalidParameter { key, value, rule });
        let positive = [
            ("length", self.length),
            ("diameter", self.diameter),
            ("fin_area", self.fin_area),
            ("cd_hull", self.cd_hull),
            ("cl_delta_r", self.cl_delta_r),
            ("cl_delta_s", self.cl_delta_s),
            ("t_surge", self.t_surge),
            ("t_sway", self.t_sway),
            ("t_yaw", self.t_yaw),
            ("zeta_roll", self.zeta_roll),
            ("zeta_pitch", self.zeta_pitch),
            ("fin_limit", self.fin_limit),
            ("rpm_limit", self.rpm_limit),
            ("fin_time_constant", self.fin_time_constant),
            ("rpm_time_constant", self.rpm_time_constant),
            ("prop_diameter", self.prop_diameter),
            ("wake_factor", self.wake_factor),
            ("ja_max", self.ja_max),
            ("kt_0", self.kt_0),
            ("kq_0", self.kq_0),
            ("z_g", self.z_g),
        ];
        for (key, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return bad(key, value, Rule::PositiveFinite);
            }
        }
        for (key, value) in [
            ("kt_max", self.kt_max),
            ("kq_max", self.kq_max),
            ("thrust_deduction", self.thrust_deduction),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return bad(key, value, Rule::NonNegativeFinite);
            }
        }
        // A prolate spheroid: longer than wide (the eccentricity is real and > 0).
        if self.diameter >= self.length {
            return bad(
                "diameter",
                self.diameter,
                Rule::BelowOther {
                    other: "length",
                    bound: self.length,
                },
            );
        }
        // Fins behind the origin (the centre) and on the hull.
        if !(self.fin_x.is_finite() && self.fin_x < 0.0 && self.fin_x >= -self.length / 2.0) {
            return bad(
                "fin_x",
                self.fin_x,
                Rule::FinsBehind {
                    half_length: self.length / 2.0,
                },
            );
        }
        if self.fin_limit >= core::f64::consts::FRAC_PI_2 {
            return bad("fin_limit", self.fin_limit, Rule::BelowRightAngle);
        }
        if self.thrust_deduction >= 1.0 {
            return bad(
                "thrust_deduction",
                self.thrust_deduction,
                Rule::ThrustDeduction,
            );
        }
        if self.prop_diameter >= self.diameter {
            return bad(
                "prop_diameter",
                self.prop_diameter,
                Rule::BelowOther {
                    other: "diameter",
                    bound: self.diameter,
                },
            );
        }
        Ok(())
    }
}

/// Hoerner's table of the 2-D cross-flow drag coefficient: (B/2T, C_D)
/// pairs (`docs/remus100.md` §4.8).
const HOERNER: [(f64, f64); 20] = [
    (0.0109, 1.9661),
    (0.1766, 1.9657),
    (0.3530, 1.8976),
    (0.4519, 1.7872),
    (0.4728, 1.5837),
    (0.4929, 1.2786),
    (0.4933, 1.2108),
    (0.5585, 1.0836),
    (0.6464, 0.9986),
    (0.8336, 0.8796),
    (0.9880, 0.8284),
    (1.3081, 0.7599),
    (1.6392, 0.6914),
    (1.8600, 0.6571),
    (2.3129, 0.6307),
    (2.6000, 0.5962),
    (3.0088, 0.5868),
    (3.4508, 0.5859),
    (3.7379, 0.5599),
    (4.0031, 0.5593),
];

/// Hoerner's 2-D cross-flow drag coefficient at `ratio` = B/(2T): linear
/// interpolation in the table, clamped to its end values outside it (the
/// rule of NumPy's `interp`).
pub fn hoerner_cd_2d(ratio: f64) -> f64 {
    let (first, last) = (HOERNER[0], HOERNER[HOERNER.len() - 1]);
    if ratio.is_nan() {
        return f64::NAN;
    }
    if ratio <= first.0 {
        return first.1;
    }
    if ratio >= last.0 {
        return last.1;
    }
    for pair in HOERNER.windows(2) {
        let ((x0, y0), (x1, y1)) = (pair[0], pair[1]);
        if ratio < x1 {
            return y0 + (ratio - x0) * (y1 - y0) / (x1 - x0);
        }
    }
    last.1
}

/// Every derived constant of `docs/remus100.md` §2–§3, from the primary
/// literals. Matrices are 0-based (the document's `M[1,5]` is `mass[0][4]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DerivedConstants {
    /// The physical parameters these derive from.
    pub params: TorpedoParams,
    /// Semi-major axis a = L/2 \[m\].
    pub a: f64,
    /// Semi-minor axis b = diameter/2 \[m\].
    pub b: f64,
    /// Reference area S = 0.7 L · diameter \[m²\].
    pub s: f64,
    /// Zero-lift drag coefficient on S: CD_0 = Cd π b² / S.
    pub cd_0: f64,
    /// Mass of the displaced prolate spheroid, (4/3) π ρ a b² \[kg\].
    pub m: f64,
    /// Roll inertia about the CG, (2/5) m b² \[kg·m²\].
    pub i_x: f64,
    /// Pitch and yaw inertia about the CG, (1/5) m (a² + b²) \[kg·m²\].
    pub i_y: f64,
    /// Weight W = m g, equal to the buoyancy B \[N\].
    pub weight: f64,
    /// Eccentricity sqrt(1 − (b/a)²).
    pub e: f64,
    /// Lamb's α₀.
    pub alpha_0: f64,
    /// Lamb's β₀.
    pub beta_0: f64,
    /// Lamb's k-factor of surge.
    pub k1: f64,
    /// Lamb's k-factor of sway and heave.
    pub k2: f64,
    /// Lamb's k-factor of pitch and yaw (k′).
    pub k_prime: f64,
    /// Added-mass diagonal (A11, A22, A33, A44, A55, A66).
    pub added_mass: [f64; 6],
    /// Total mass matrix M = M_RB + M_A about CO.
    pub mass: [[f64; 6]; 6],
    /// M⁻¹ in closed form from its {surge, pitch}, {sway, roll}, heave and
    /// yaw blocks.
    pub mass_inv: [[f64; 6]; 6],
    /// Roll natural frequency \[rad/s\].
    pub w_roll: f64,
    /// Pitch natural frequency \[rad/s\].
    pub w_pitch: f64,
    /// Surge linear damping before the speed fade, M11/T_surge \[kg/s\].
    pub d11_0: f64,
    /// Sway linear damping before the speed fade, M22/T_sway \[kg/s\].
    pub d22_0: f64,
    /// Heave linear damping, M33/T_heave (never faded) \[kg/s\].
    pub d33: f64,
    /// Roll linear damping, 2 ζ_roll ω_roll M44 \[kg·m²/s\].
    pub d44: f64,
    /// Pitch linear damping, 2 ζ_pitch ω_pitch M55 \[kg·m²/s\].
    pub d55: f64,
    /// Yaw linear damping, M66/T_yaw \[kg·m²/s\].
    pub d66: f64,
    /// Rudder area (two fins) \[m²\]; the stern plane has the same.
    pub a_fin: f64,
    /// x-position of the rudder and of the stern plane \[m\] (REMUS 100: −a).
    pub x_fin: f64,
    /// ½ ρ A_r CL_δr \[kg/m\].
    pub k_r: f64,
    /// ½ ρ A_s CL_δs \[kg/m\].
    pub k_s: f64,
    /// Hull aspect ratio diameter²/S.
    pub aspect_ratio: f64,
    /// Hull lift slope π AR / (1 + sqrt(1 + (AR/2)²)).
    pub cl_alpha: f64,
    /// Induced-drag denominator π e_osw AR.
    pub induced_drag_denominator: f64,
    /// Hoerner's cross-flow coefficient at B/(2T) = 0.5.
    pub cd_2d: f64,
    /// Strip width L/20 \[m\].
    pub dx: f64,
    /// ½ ρ diameter Cd_2D dx, the weight of one cross-flow strip \[kg/m\].
    pub crossflow_factor: f64,
    /// z_g W, the restoring moment at 90° \[N·m\].
    pub z_g_w: f64,
    /// ρ D⁴ KT_0: thrust per (rev/s)².
    pub c_t2: f64,
    /// ρ D⁴ (KT_max − KT_0)/Ja_max / D: thrust per (m/s · rev/s).
    pub c_tv: f64,
    /// ρ D⁵ KQ_0: torque per (rev/s)².
    pub c_q2: f64,
    /// ρ D⁵ (KQ_max − KQ_0)/Ja_max / D: torque per (m/s · rev/s).
    pub c_qv: f64,
}

impl Default for DerivedConstants {
    fn default() -> Self {
        Self::new()
    }
}

impl DerivedConstants {
    /// Evaluate every formula of `docs/remus100.md` §2–§3 for REMUS 100.
    pub fn new() -> Self {
        Self::of(&TorpedoParams::default())
    }

    /// Evaluate every formula of `docs/remus100.md` §2–§3 for the vehicle
    /// `p` (validated by [`TorpedoParams::validate`]; with invalid values
    /// the constants may be non-finite).
    pub fn of(p: &TorpedoParams) -> Self {
        let (length, diameter) = (p.length, p.diameter);
        let a = length / 2.0;
        let b = diameter / 2.0;
        let s = 0.7 * length * diameter;
        let cd_0 = p.cd_hull * PI * b * b / s;
        let m = 4.0 / 3.0 * PI * RHO * a * b * b;
        let i_x = 2.0 / 5.0 * m * b * b;
        let i_y = 1.0 / 5.0 * m * (a * a + b * b);
        let weight = m * GRAVITY;

        // Lamb's k-factors of a prolate spheroid (docs/remus100.md §2).
        let e = sqrt(1.0 - (b / a) * (b / a));
        let ln_ratio = log((1.0 + e) / (1.0 - e));
        let e2 = e * e;
        let e3 = e2 * e;
        let alpha_0 = 2.0 * (1.0 - e2) / e3 * (0.5 * ln_ratio - e);
        let beta_0 = 1.0 / e2 - (1.0 - e2) / (2.0 * e3) * ln_ratio;
        let k1 = alpha_0 / (2.0 - alpha_0);
        let k2 = beta_0 / (2.0 - beta_0);
        let k_prime = e2 * e2 * (beta_0 - alpha_0)
            / ((2.0 - e2) * (2.0 * e2 - (2.0 - e2) * (beta_0 - alpha_0)));
        let added_mass = [
            m * k1,
            m * k2,
            m * k2,
            R44 * i_x,
            k_prime * i_y,
            k_prime * i_y,
        ];

        // M = M_RB + M_A (docs/remus100.md §3).
        let mzg = m * p.z_g;
        let mut mass = [[0.0; 6]; 6];
        let rigid_diagonal = [m, m, m, i_x + mzg * p.z_g, i_y + mzg * p.z_g, i_y];
        for i in 0..6 {
            mass[i][i] = rigid_diagonal[i] + added_mass[i];
        }
        mass[0][4] = mzg;
        mass[4][0] = mzg;
        mass[1][3] = -mzg;
        mass[3][1] = -mzg;

        let det15 = mass[0][0] * mass[4][4] - mass[0][4] * mass[0][4];
        let det24 = mass[1][1] * mass[3][3] - mass[1][3] * mass[1][3];
        let mut mass_inv = [[0.0; 6]; 6];
        mass_inv[0][0] = mass[4][4] / det15;
        mass_inv[0][4] = -mass[0][4] / det15;
        mass_inv[4][0] = mass_inv[0][4];
        mass_inv[4][4] = mass[0][0] / det15;
        mass_inv[1][1] = mass[3][3] / det24;
        mass_inv[1][3] = -mass[1][3] / det24;
        mass_inv[3][1] = mass_inv[1][3];
        mass_inv[3][3] = mass[1][1] / det24;
        mass_inv[2][2] = 1.0 / mass[2][2];
        mass_inv[5][5] = 1.0 / mass[5][5];

        let z_g_w = p.z_g * weight;
        let w_roll = sqrt(z_g_w / mass[3][3]);
        let w_pitch = sqrt(z_g_w / mass[4][4]);

        let a_fin = 2.0 * p.fin_area;
        let aspect_ratio = diameter * diameter / s;
        let cd_2d = hoerner_cd_2d(diameter / (2.0 * diameter));
        let dx = length / N_STRIP as f64;
        let d_prop = p.prop_diameter;
        let d4 = d_prop * d_prop * d_prop * d_prop;
        let rho_d4 = RHO * d4;
        let rho_d5 = rho_d4 * d_prop;
        Self {
            params: *p,
            a,
            b,
            s,
            cd_0,
            m,
            i_x,
            i_y,
            weight,
            e,
            alpha_0,
            beta_0,
            k1,
            k2,
            k_prime,
            added_mass,
            mass,
            mass_inv,
            w_roll,
            w_pitch,
            d11_0: mass[0][0] / p.t_surge,
            d22_0: mass[1][1] / p.t_sway,
            d33: mass[2][2] / p.t_sway,
            d44: mass[3][3] * 2.0 * p.zeta_roll * w_roll,
            d55: mass[4][4] * 2.0 * p.zeta_pitch * w_pitch,
            d66: mass[5][5] / p.t_yaw,
            a_fin,
            x_fin: p.fin_x,
            k_r: 0.5 * RHO * a_fin * p.cl_delta_r,
            k_s: 0.5 * RHO * a_fin * p.cl_delta_s,
            aspect_ratio,
            cl_alpha: PI * aspect_ratio
                / (1.0 + sqrt(1.0 + (aspect_ratio / 2.0) * (aspect_ratio / 2.0))),
            induced_drag_denominator: PI * E_OSW * aspect_ratio,
            cd_2d,
            dx,
            crossflow_factor: 0.5 * RHO * diameter * cd_2d * dx,
            z_g_w,
            c_t2: rho_d4 * p.kt_0,
            c_tv: rho_d4 * (p.kt_max - p.kt_0) / p.ja_max / d_prop,
            c_q2: rho_d5 * p.kq_0,
            c_qv: rho_d5 * (p.kq_max - p.kq_0) / p.ja_max / d_prop,
        }
    }
}

#[cfg(test)]
// The expected values are the specification's 17-digit table, kept verbatim.
#[allow(clippy::excessive_precision)]
mod tests {
    use super::*;

    /// |got − want| ≤ tol·|want|.
    fn close(got: f64, want: f64, tol: f64, what: &str) {
        assert!(
            (got - want).abs() <= tol * want.abs(),
            "{what}: {got:e} vs {want:e} (rel {:e})",
            ((got - want) / want).abs()
        );
    }

    #[test]
    fn derived_constants_match_the_tabulated_values() {
        // The specification's 17-digit values (docs/remus100.md §2); a few ulps of slack
        // for evaluation order (the formulas, not the digits, are the model).
        let c = DerivedConstants::new();
        let tol = 1e-14;
        for (got, want, what) in [
            (c.a, 0.80000000000000004, "a"),
            (c.b, 0.095000000000000001, "b"),
            (c.s, 0.21279999999999999, "S"),
            (c.cd_0, 0.055959619142068193, "CD_0"),
            (c.m, 31.029384975800244, "m"),
            (c.i_x, 0.11201607976263889, "I_x"),
            (c.i_y, 4.0277693167837514, "I_y"),
            (c.weight, 304.39826661260042, "W"),
            (c.e, 0.99292418517226178, "e"),
            (c.alpha_0, 0.052648479060716555, "alpha_0"),
            (c.beta_0, 0.97367576046964177, "beta_0"),
            (c.k1, 0.027035940093302797, "k1"),
            (c.k2, 0.94870190429799439, "k2"),
            (c.k_prime, 0.85064705678315899, "k'"),
            (c.added_mass[0], 0.83890859333776524, "A11"),
            (c.added_mass[1], 29.437636615737269, "A22"),
            (c.added_mass[2], 29.437636615737269, "A33"),
            (c.added_mass[3], 0.033604823928791668, "A44"),
            (c.added_mass[4], 3.4262101147236135, "A55"),
            (c.added_mass[5], 3.4262101147236135, "A66"),
            (c.a_fin, 0.013299999999999999, "A_r"),
            (c.x_fin, -0.80000000000000004, "x_r"),
            (c.k_r, 3.4114499999999999, "k_r"),
            (c.k_s, 4.7760299999999996, "k_s"),
            (c.aspect_ratio, 0.16964285714285715, "AR"),
            (c.cl_alpha, 0.2659967942359403, "CL_alpha"),
            (c.induced_drag_denominator, 0.37306412761378793, "pi e AR"),
            (c.cd_2d, 1.1977288343558283, "Cd_2D"),
            (c.dx, 0.080000000000000002, "dx"),
            (c.crossflow_factor, 9.3394103587730068, "cross-flow factor"),
            (c.z_g_w, 6.0879653322520086, "z_g W"),
            (c.c_t2, 0.17996804985600007, "cT2"),
            (c.c_tv, -1.1750410422195421, "cTV"),
            (c.c_q2, 0.0038626519680000021, "cQ2"),
            (c.c_qv, -0.023059331435464427, "cQV"),
            (c.w_roll, 6.2067272839604657, "w_roll"),
            (c.w_pitch, 0.90298537265674261, "w_pitch"),
            (c.d11_0, 1.5934146784569005, "d11_0"),
            (c.d22_0, 3.0233510795768757, "d22_0"),
            (c.d33, 3.0233510795768757, "d33"),
            (c.d44, 0.58851936491406376, "d44"),
            (c.d55, 10.787267243260233, "d55"),
            (c.d66, 7.4539794315073653, "d66"),
        ] {
            close(got, want, tol, what);
        }
    }

    #[test]
    fn mass_matrix_and_its_closed_form_inverse() {
        let c = DerivedConstants::new();
        let tol = 1e-14;
        let m = &c.mass;
        for (got, want, what) in [
            (m[0][0], 31.868293569138011, "M11"),
            (m[1][1], 60.467021591537517, "M22"),
            (m[2][2], 60.467021591537517, "M33"),
            (m[3][3], 0.15803265768175065, "M44"),
            (m[4][4], 7.4663911854976845, "M55"),
            (m[5][5], 7.4539794315073653, "M66"),
            (m[0][4], 0.6205876995160049, "M15"),
            (m[4][0], 0.6205876995160049, "M51"),
            (m[1][3], -0.6205876995160049, "M24"),
            (m[3][1], -0.6205876995160049, "M42"),
        ] {
            close(got, want, tol, what);
        }
        let mi = &c.mass_inv;
        for (got, want, what) in [
            (mi[0][0], 0.031430023437722721, "Minv11"),
            (mi[0][4], -0.002612384679071743, "Minv15"),
            (mi[4][4], 0.13415064773778945, "Minv55"),
            (mi[1][1], 0.017232466142236409, "Minv22"),
            (mi[1][3], 0.067671180609606946, "Minv24"),
            (mi[3][3], 6.5935479260017287, "Minv44"),
            (mi[2][2], 0.016537940412463644, "Minv33"),
            (mi[5][5], 0.13415652795781557, "Minv66"),
        ] {
            close(got, want, tol, what);
        }
        // M M⁻¹ = I to rounding.
        for i in 0..6 {
            for j in 0..6 {
                let p: f64 = (0..6).map(|k| m[i][k] * mi[k][j]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((p - want).abs() < 1e-15, "(M M⁻¹)[{i}][{j}] = {p}");
            }
        }
    }

    #[test]
    fn hoerner_interpolates_and_clamps() {
        // Table points are reproduced, midpoints are averages, ends clamp.
        assert_eq!(hoerner_cd_2d(0.4933), 1.2108);
        assert_eq!(hoerner_cd_2d(0.5585), 1.0836);
        let mid = hoerner_cd_2d(0.5 * (0.9880 + 1.3081));
        assert!((mid - 0.5 * (0.8284 + 0.7599)).abs() < 1e-15);
        assert_eq!(hoerner_cd_2d(0.0), 1.9661);
        assert_eq!(hoerner_cd_2d(10.0), 0.5593);
        assert!(hoerner_cd_2d(f64::NAN).is_nan());
        // Hand value at 0.5: 1.2108 + 0.0067·(−0.1272)/0.0652.
        assert!((hoerner_cd_2d(0.5) - (1.2108 - 0.0067 * 0.1272 / 0.0652)).abs() < 1e-15);
    }
}
