//! The field's baseline for REMUS 100 (`docs/remus100.md` §11): 3-D ALOS
//! path following ([`crate::control::alos`]) with the PID pole-placement
//! pitch autopilot on the stern plane, the integral sliding-mode heading
//! autopilot on the rudder and the propeller ramped to a commanded rpm, as
//! Fossen's MSS `CRAFT/AUV/SIMremus100.m` runs them in its 3-D ALOS case.
//!
//! [`PathAutopilot::step`] turns the measured state into the actuator
//! commands (δ_r, δ_s, n) directly; there is no allocation.

use alloc::vec::Vec;

use super::constants::{DELTA_MAX, DerivedConstants, N_MAX};
use crate::control::alos::{Alos3d, AlosGains, LosObserver, SegmentPath};
use crate::invalid::{InvalidParameter, Rule};
use crate::math::wrap;
use crate::model::State;

/// The ALOS guidance and autopilot settings (scenario table
/// `[controller.alos]`). `Default` is MSS's 3-D ALOS case, except the fin
/// limit (auvtrack's REMUS has ±15°, MSS ±20°).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct PathAutopilotConfig {
    /// Horizontal look-ahead distance Δ_h \[m\] (> 0); ψ_ref = π_h − β̂ − atan(y_e/Δ_h).
    pub look_ahead_h: f64,
    /// Vertical look-ahead distance Δ_v \[m\] (> 0); θ_ref = π_v + α̂ + atan(z_e/Δ_v).
    pub look_ahead_v: f64,
    /// Adaptation gain γ_h of the horizontal crab-angle estimate (≥ 0).
    pub gamma_h: f64,
    /// Adaptation gain γ_v of the vertical crab-angle estimate (≥ 0).
    pub gamma_v: f64,
    /// Bound M_θ of the crab-angle estimates \[rad\] (> 0).
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::angle::deserialize")
    )]
    pub crab_limit: f64,
    /// Radius of the sphere around the next waypoint that makes it active \[m\] (> 0); also the
    /// switching of the path metrics.
    pub switching_radius: f64,
    /// LOS observer gain K_f \[1/s\] (> 0).
    pub observer_gain: f64,
    /// Limit on the desired yaw rate r_d \[rad/s\] (> 0).
    pub yaw_rate_limit: f64,
    /// Pitch loop natural frequency ω_θ \[rad/s\] (> 0); K_p = M55 ω², K_d = 2 ζ ω M55, K_i =
    /// K_p ω/10.
    pub pitch_frequency: f64,
    /// Pitch loop damping ratio ζ_θ (≥ 0).
    pub pitch_damping: f64,
    /// Sliding-surface constant λ of the heading autopilot \[1/s\] (> 0).
    pub heading_lambda: f64,
    /// Heading PID gain K_d on the sliding variable \[1/s\] (≥ 0).
    pub heading_k_d: f64,
    /// Heading sliding-mode gain K_σ \[rad/s²\] (≥ 0).
    pub heading_k_sigma: f64,
    /// Boundary-layer thickness φ_b of the heading autopilot \[rad/s\] (> 0).
    pub heading_boundary: f64,
    /// Nomoto gain K (yaw rate per rudder angle) \[1/s\] (> 0); the heading model ṙ + r/T =
    /// (K/T) δ_r.
    pub nomoto_gain: f64,
    /// Nomoto time constant T \[s\] (> 0).
    pub nomoto_time_constant: f64,
    /// Limit of the rudder and stern-plane commands \[rad\] (> 0).
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::angle::deserialize")
    )]
    pub fin_limit: f64,
    /// Commanded propeller speed n_d \[rpm\] (0 … 1525).
    pub rpm: f64,
    /// Rate at which the propeller command moves towards n_d \[rpm/s\] (> 0).
    pub rpm_rate: f64,
}

impl Default for PathAutopilotConfig {
    fn default() -> Self {
        Self {
            look_ahead_h: 20.0,
            look_ahead_v: 20.0,
            gamma_h: 0.001,
            gamma_v: 0.001,
            crab_limit: 20.0_f64.to_radians(),
            switching_radius: 5.0,
            observer_gain: 0.5,
            yaw_rate_limit: 5.0_f64.to_radians(),
            pitch_frequency: 0.8,
            pitch_damping: 0.8,
            heading_lambda: 1.0,
            heading_k_d: 0.0,
            heading_k_sigma: 0.05,
            heading_boundary: 0.1,
            nomoto_gain: 5.0 / 20.0,
            nomoto_time_constant: 1.0,
            fin_limit: DELTA_MAX,
            rpm: 1300.0,
            rpm_rate: 2.0,
        }
    }
}

impl PathAutopilotConfig {
    /// The first key whose value breaks its rule (keys relative to the
    /// scenario's `[controller]` table, `alos.look_ahead_h`, as
    /// [`crate::BacksteppingConfig::problems`] names its keys).
    pub fn problem(&self) -> Option<InvalidParameter> {
        let positive = |v: f64| v > 0.0 && v.is_finite();
        let non_negative = |v: f64| v >= 0.0 && v.is_finite();
        let checks: [(&'static str, f64, bool, Rule); 19] = [
            (
                "alos.look_ahead_h",
                self.look_ahead_h,
                positive(self.look_ahead_h),
                Rule::PositiveFinite,
            ),
            (
                "alos.look_ahead_v",
                self.look_ahead_v,
                positive(self.look_ahead_v),
                Rule::PositiveFinite,
            ),
            (
                "alos.gamma_h",
                self.gamma_h,
                non_negative(self.gamma_h),
                Rule::NonNegativeFinite,
            ),
            (
                "alos.gamma_v",
                self.gamma_v,
                non_negative(self.gamma_v),
                Rule::NonNegativeFinite,
            ),
            (
                "alos.crab_limit",
                self.crab_limit,
                positive(self.crab_limit),
                Rule::PositiveFinite,
            ),
            (
                "alos.switching_radius",
                self.switching_radius,
                positive(self.switching_radius),
                Rule::PositiveFinite,
            ),
            (
                "alos.observer_gain",
                self.observer_gain,
                positive(self.observer_gain),
                Rule::PositiveFinite,
            ),
            (
                "alos.yaw_rate_limit",
                self.yaw_rate_limit,
                positive(self.yaw_rate_limit),
                Rule::PositiveFinite,
            ),
            (
                "alos.pitch_frequency",
                self.pitch_frequency,
                positive(self.pitch_frequency),
                Rule::PositiveFinite,
            ),
            (
                "alos.pitch_damping",
                self.pitch_damping,
                non_negative(self.pitch_damping),
                Rule::NonNegativeFinite,
            ),
            (
                "alos.heading_lambda",
                self.heading_lambda,
                positive(self.heading_lambda),
                Rule::PositiveFinite,
            ),
            (
                "alos.heading_k_d",
                self.heading_k_d,
                non_negative(self.heading_k_d),
                Rule::NonNegativeFinite,
            ),
            (
                "alos.heading_k_sigma",
                self.heading_k_sigma,
                non_negative(self.heading_k_sigma),
                Rule::NonNegativeFinite,
            ),
            (
                "alos.heading_boundary",
                self.heading_boundary,
                positive(self.heading_boundary),
                Rule::PositiveFinite,
            ),
            (
                "alos.nomoto_gain",
                self.nomoto_gain,
                positive(self.nomoto_gain),
                Rule::PositiveFinite,
            ),
            (
                "alos.nomoto_time_constant",
                self.nomoto_time_constant,
                positive(self.nomoto_time_constant),
                Rule::PositiveFinite,
            ),
            (
                "alos.fin_limit",
                self.fin_limit,
                positive(self.fin_limit),
                Rule::PositiveFinite,
            ),
            (
                "alos.rpm",
                self.rpm,
                non_negative(self.rpm) && self.rpm <= N_MAX,
                Rule::BelowOther {
                    other: "the propeller limit",
                    bound: N_MAX,
                },
            ),
            (
                "alos.rpm_rate",
                self.rpm_rate,
                positive(self.rpm_rate),
                Rule::PositiveFinite,
            ),
        ];
        checks
            .into_iter()
            .find(|(_, _, ok, _)| !ok)
            .map(|(key, value, _, rule)| InvalidParameter { key, value, rule })
    }

    fn gains(&self) -> AlosGains {
        AlosGains {
            look_ahead_h: self.look_ahead_h,
            look_ahead_v: self.look_ahead_v,
            gamma_h: self.gamma_h,
            gamma_v: self.gamma_v,
            crab_limit: self.crab_limit,
        }
    }
}

/// PID pole placement of the pitch loop on the pitch inertia M55 (MSS's
/// `SIMremus100.m`): K_p = M55 ω², K_d = 2 ζ ω M55, K_i = K_p ω / 10.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PitchGains {
    /// Proportional gain K_p.
    pub kp: f64,
    /// Derivative gain K_d \[s\].
    pub kd: f64,
    /// Integral gain K_i \[1/s\].
    pub ki: f64,
}

impl PitchGains {
    /// The gains for inertia `m55` \[kg·m²\], frequency `omega` \[rad/s\]
    /// and damping ratio `zeta`.
    pub fn pole_placement(m55: f64, omega: f64, zeta: f64) -> Self {
        let kp = m55 * omega * omega;
        Self {
            kp,
            kd: m55 * 2.0 * zeta * omega,
            ki: kp * omega / 10.0,
        }
    }
}

/// ALOS guidance with the pitch, heading and propeller autopilots of
/// `SIMremus100.m`'s 3-D ALOS case (`docs/remus100.md` §11). Each step, in
/// MSS's order:
///
/// 1. heading (integral SMC, `integralSMCheading.m`), e_ψ = ssa(ψ − ψ_d),
///    e_r = r − r_d: ṙ_r = a_d − 2λe_r − λ²e_ψ, r_r = r_d − 2λe_ψ − λ²∫e_ψ,
///    σ = r − r_r, δ_r = (T ṙ_r + r_r − K_d σ − K_σ sat(σ/φ_b))/K, clipped;
///    a_d = 0 (the LOS observer gives no acceleration);
/// 2. pitch (PID), δ_s = K_p ssa(θ − θ_d) + K_d (q − q_d) + K_i ∫ssa(θ − θ_d),
///    clipped — MSS's stern command with its sign turned, since here a
///    positive δ_s pitches nose down (`docs/remus100.md` §1);
/// 3. the ALOS step and the two LOS observers (ψ_d, r_d ← ψ_ref with r_d
///    clipped to the rate limit; θ_d, q_d ← θ_ref);
/// 4. the propeller command moves towards n_d by at most `rpm_rate` h;
/// 5. the integrals: ∫e_ψ with the e_ψ of step 1, ∫ssa(θ − θ_d) with the
///    new θ_d.
#[derive(Clone, Debug, PartialEq)]
pub struct PathAutopilot {
    config: PathAutopilotConfig,
    pitch_gains: PitchGains,
    guidance: Alos3d,
    heading: LosObserver,
    pitch: LosObserver,
    heading_integral: f64,
    pitch_integral: f64,
    rpm: f64,
}

impl PathAutopilot {
    /// The autopilot over the waypoints `points` (NED \[m\], at least two)
    /// with `config`, for a vehicle with pitch inertia M55 from `constants`,
    /// starting at heading `psi0` \[rad\] with the propeller command at
    /// `rpm0` \[rpm\]. The desired pitch and rates start at 0.
    pub fn new(
        config: PathAutopilotConfig,
        points: Vec<[f64; 3]>,
        constants: &DerivedConstants,
        psi0: f64,
        rpm0: f64,
    ) -> Result<Self, InvalidParameter> {
        if let Some(p) = config.problem() {
            return Err(p);
        }
        let path = SegmentPath::new(points, config.switching_radius)?;
        Ok(Self {
            pitch_gains: PitchGains::pole_placement(
                constants.mass[4][4],
                config.pitch_frequency,
                config.pitch_damping,
            ),
            guidance: Alos3d::new(path, config.gains())?,
            heading: LosObserver {
                angle: psi0,
                rate: 0.0,
            },
            pitch: LosObserver::default(),
            heading_integral: 0.0,
            pitch_integral: 0.0,
            rpm: rpm0,
            config,
        })
    }

    /// The pitch gains in use.
    pub fn pitch_gains(&self) -> PitchGains {
        self.pitch_gains
    }

    /// The commands (δ_r, δ_s, n) for the measured state, with step `h` \[s\].
    pub fn step(&mut self, measured: &State, h: f64) -> [f64; 3] {
        let c = &self.config;
        let (heading, pitch) = (self.heading, self.pitch);

        // 1. Heading.
        let e_psi = wrap(measured.psi - heading.angle);
        let e_r = measured.r - heading.rate;
        let lambda = c.heading_lambda;
        let r_r_dot = -2.0 * lambda * e_r - lambda * lambda * e_psi;
        let r_r = heading.rate - 2.0 * lambda * e_psi - lambda * lambda * self.heading_integral;
        let sigma = measured.r - r_r;
        let delta_r = (c.nomoto_time_constant * r_r_dot + r_r
            - c.heading_k_d * sigma
            - c.heading_k_sigma * (sigma / c.heading_boundary).clamp(-1.0, 1.0))
            / c.nomoto_gain;

        // 2. Pitch.
        let g = self.pitch_gains;
        let delta_s = g.kp * wrap(measured.theta - pitch.angle)
            + g.kd * (measured.q - pitch.rate)
            + g.ki * self.pitch_integral;

        // 3. Guidance and the LOS observers.
        let out = self.guidance.step([measured.x, measured.y, measured.z], h);
        self.heading.step(out.psi_ref, h, c.observer_gain);
        self.heading.rate = self.heading.rate.clamp(-c.yaw_rate_limit, c.yaw_rate_limit);
        self.pitch.step(out.theta_ref, h, c.observer_gain);

        // 4. Propeller.
        let ramp = c.rpm_rate * h;
        self.rpm = (self.rpm + (c.rpm - self.rpm).clamp(-ramp, ramp)).clamp(-N_MAX, N_MAX);

        // 5. Integrals.
        self.heading_integral += h * e_psi;
        self.pitch_integral += h * wrap(measured.theta - self.pitch.angle);

        [
            delta_r.clamp(-c.fin_limit, c.fin_limit),
            delta_s.clamp(-c.fin_limit, c.fin_limit),
            self.rpm,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::remus100::Remus100;
    use alloc::vec;

    fn autopilot(psi0: f64) -> PathAutopilot {
        PathAutopilot::new(
            PathAutopilotConfig::default(),
            vec![[0.0; 3], [1000.0, 0.0, 0.0]],
            Remus100::new().constants(),
            psi0,
            1000.0,
        )
        .unwrap()
    }

    #[test]
    fn on_the_path_and_level_nothing_is_commanded_but_the_propeller() {
        let mut a = autopilot(0.0);
        let s = State {
            x: 10.0,
            u: 1.0,
            ..State::default()
        };
        for k in 0..100 {
            let [dr, ds, n] = a.step(&s, 0.05);
            assert_eq!((dr, ds), (0.0, 0.0));
            // 2 rpm/s over 0.05 s steps.
            assert!((n - (1000.0 + 0.1 * (k + 1) as f64)).abs() < 1e-9);
        }
    }

    #[test]
    fn the_first_commands_are_the_hand_values() {
        // Heading 0.1 rad to starboard of ψ_d = 0, r = 0: e_ψ = 0.1,
        // r_r = −2λ e_ψ = −0.2, ṙ_r = −λ² e_ψ = −0.1, σ = 0.2 (beyond
        // φ_b, so the switching term is −K_σ), δ_r = (−0.1 − 0.2 − 0.05)/0.25.
        let mut a = autopilot(0.0);
        let s = State {
            x: 10.0,
            psi: 0.1,
            theta: 0.02,
            q: 0.01,
            ..State::default()
        };
        let [dr, ds, _] = a.step(&s, 0.05);
        assert!((dr - (-1.4f64).max(-DELTA_MAX)).abs() < 1e-15);
        // Pitch 0.02 rad nose up of θ_d = 0: δ_s = K_p 0.02 + K_d 0.01 (nose down).
        let g = a.pitch_gains();
        assert!((ds - (g.kp * 0.02 + g.kd * 0.01)).abs() < 1e-15, "{ds}");
        let m55 = Remus100::new().constants().mass[4][4];
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * b.abs();
        assert!(close(g.kp, m55 * 0.64) && close(g.kd, m55 * 1.28) && close(g.ki, g.kp * 0.08));
        // A small heading error stays inside the boundary layer and the clip.
        let mut a = autopilot(0.0);
        let s = State {
            x: 10.0,
            psi: 0.01,
            ..State::default()
        };
        let [dr, _, _] = a.step(&s, 0.05);
        let (e, sigma) = (0.01, 0.02);
        let want = (-e - 2.0 * e - 0.05 * sigma / 0.1) / 0.25;
        assert!((dr - want).abs() < 1e-12, "{dr} vs {want}");
    }

    #[test]
    fn invalid_settings_name_their_key() {
        let bad = PathAutopilotConfig {
            look_ahead_h: 0.0,
            ..PathAutopilotConfig::default()
        };
        assert_eq!(bad.problem().unwrap().key, "alos.look_ahead_h");
        let bad = PathAutopilotConfig {
            rpm: 2000.0,
            ..PathAutopilotConfig::default()
        };
        assert_eq!(bad.problem().unwrap().key, "alos.rpm");
        assert!(PathAutopilotConfig::default().problem().is_none());
        let c = Remus100::new();
        let e = PathAutopilot::new(
            PathAutopilotConfig::default(),
            vec![[0.0; 3]],
            c.constants(),
            0.0,
            0.0,
        );
        assert_eq!(e.unwrap_err().key, "waypoints");
    }
}
