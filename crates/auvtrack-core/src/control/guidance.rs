//! Options of the kinematic guidance steps 2–5 beyond the paper's law
//! (`docs/model.md` §13.1–13.5): the saturation of the two asin arguments,
//! whether k̄ enters the lateral gains, how ψ̇e* and θ̇* are obtained (the
//! analytic derivative, tracking differentiators, or the analytic
//! derivative with a scheduled loop-gain limiter). `Default` is the
//! paper's law, bit for bit.

use alloc::vec::Vec;

use crate::control::{InvalidParameter, check_rule};
use crate::invalid::Rule;
use crate::math::{sign, tanh};

/// How the asin arguments σy and μ are kept inside (−σmax, σmax)
/// (`docs/model.md` §13.1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum AsinSaturation {
    /// The paper's hard clip; a clipped argument has zero rate.
    #[default]
    Clip,
    /// σ = σmax tanh(σraw/σmax) everywhere.
    Tanh,
    /// Identity up to `soft_linear`, a tanh knee from there to σmax.
    Soft,
}

/// Where ψ̇e* and θ̇* come from (`docs/model.md` §13.3–13.4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum AngleDerivative {
    /// The paper's analytic derivatives.
    #[default]
    Analytic,
    /// The derivative outputs of two tracking differentiators fed ψe*, θ*.
    Td,
    /// The analytic derivatives with the loop gains ∂r_d/∂r, ∂q_d/∂q held
    /// below a limit scheduled on the position error.
    Limited,
}

/// Options of the kinematic steps shared by the ADRC and the SMC
/// (`[controller.guidance]`). `Default` is the paper's law.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct GuidanceOptions {
    /// Saturation of σy and μ (the asin arguments): `"clip"` (the paper's), `"tanh"` or
    /// `"soft"` (identity up to soft_linear, tanh knee beyond; docs/model.md §13.1).
    pub asin_saturation: AsinSaturation,
    /// σ_l: end of the identity part of the `soft` saturation, in (0, σmax) with σmax =
    /// `gains.sigma_max`.
    pub soft_linear: f64,
    /// Whether k̄ is added to k2, k3 (κ2 = k2 + k̄, κ3 = k3 + k̄) as in the paper: `true` (the
    /// paper's) or `false` (κ2 = k2, κ3 = k3; §13.2).
    pub lateral_kbar: bool,
    /// Source of ψ̇e*, θ̇*: `"analytic"` (the paper's), `"td"` (tracking differentiators on
    /// ψe*, θ*) or `"limited"` (analytic with the loop gains ∂r_d/∂r, ∂q_d/∂q held below a
    /// scheduled limit; §13.3–13.4).
    pub derivative: AngleDerivative,
    /// Loop-gain limit G_max while the position error is large (`limited` only): while |e| ≥
    /// loop_gain_error, > 0.
    pub max_loop_gain: f64,
    /// Loop-gain limit at zero position error (`limited` only), ≥ `max_loop_gain`; at zero
    /// attitude error too, linear in between.
    pub relaxed_loop_gain: f64,
    /// |e| \[m\] at and above which the limit is `max_loop_gain` (`limited` only), > 0.
    pub loop_gain_error: f64,
    /// Attitude error max(|θ̃|, |ψ̃|) \[rad\] at and above which the limit is `max_loop_gain`
    /// (`limited` only), > 0.
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::angle::deserialize")
    )]
    pub loop_gain_angle: f64,
    /// Speed factor R of the two TDs on ψe*, θ* \[rad/s²\] (`td` only; their h0 is the
    /// controller's).
    pub angle_td_r: f64,
}

impl Default for GuidanceOptions {
    fn default() -> Self {
        Self {
            asin_saturation: AsinSaturation::Clip,
            soft_linear: 0.6,
            lateral_kbar: true,
            derivative: AngleDerivative::Analytic,
            max_loop_gain: 0.5,
            relaxed_loop_gain: 0.8,
            loop_gain_error: 0.1,
            loop_gain_angle: 0.05,
            angle_td_r: 10.0,
        }
    }
}

impl GuidanceOptions {
    /// Every broken rule, with keys relative to the controller section
    /// (`guidance.…`); `sigma_max` is the asin clip of the gains.
    pub fn problems(&self, sigma_max: f64) -> Vec<InvalidParameter> {
        let mut out = Vec::new();
        let mut check = |key, value, ok, reason| check_rule(&mut out, key, value, ok, reason);
        // σ_l is checked where it is used, so that a smaller σmax alone
        // does not make the default σ_l an error.
        check(
            "guidance.soft_linear",
            self.soft_linear,
            self.asin_saturation != AsinSaturation::Soft
                || (self.soft_linear > 0.0 && self.soft_linear < sigma_max),
            Rule::BelowOther {
                other: "gains.sigma_max",
                bound: sigma_max,
            },
        );
        check(
            "guidance.max_loop_gain",
            self.max_loop_gain,
            self.max_loop_gain > 0.0,
            Rule::Positive,
        );
        check(
            "guidance.relaxed_loop_gain",
            self.relaxed_loop_gain,
            self.relaxed_loop_gain >= self.max_loop_gain,
            Rule::AtLeast {
                other: "guidance.max_loop_gain",
                bound: self.max_loop_gain,
            },
        );
        check(
            "guidance.loop_gain_error",
            self.loop_gain_error,
            self.loop_gain_error > 0.0,
            Rule::Positive,
        );
        check(
            "guidance.loop_gain_angle",
            self.loop_gain_angle,
            self.loop_gain_angle > 0.0,
            Rule::Positive,
        );
        check(
            "guidance.angle_td_r",
            self.angle_td_r,
            self.angle_td_r > 0.0,
            Rule::Positive,
        );
        out
    }

    /// Saturate an asin argument `raw` to ±`sigma_max`: (σ, s′) with
    /// s′ = dσ/dσraw (`docs/model.md` §13.1; 0 where the clip holds).
    #[inline]
    pub fn saturate(&self, raw: f64, sigma_max: f64) -> (f64, f64) {
        match self.asin_saturation {
            AsinSaturation::Clip => {
                if raw.abs() >= sigma_max {
                    (sign(raw) * sigma_max, 0.0)
                } else {
                    (raw, 1.0)
                }
            }
            AsinSaturation::Tanh => {
                let ratio = tanh(raw / sigma_max);
                (sigma_max * ratio, 1.0 - ratio * ratio)
            }
            AsinSaturation::Soft => {
                let lin = self.soft_linear;
                if raw.abs() <= lin {
                    (raw, 1.0)
                } else {
                    let span = sigma_max - lin;
                    let knee = tanh((raw.abs() - lin) / span);
                    (sign(raw) * (lin + span * knee), 1.0 - knee * knee)
                }
            }
        }
    }

    /// The rate σ̇ = s′ σ̇raw of a saturated argument with slope `slope`
    /// from [`Self::saturate`]; the clip passes the rate through unchanged
    /// or gives exactly 0, as the paper's law does.
    #[inline]
    pub fn saturated_rate(&self, slope: f64, rate: f64) -> f64 {
        match self.asin_saturation {
            AsinSaturation::Clip => {
                if slope == 0.0 {
                    0.0
                } else {
                    rate
                }
            }
            AsinSaturation::Tanh | AsinSaturation::Soft => slope * rate,
        }
    }

    /// The loop-gain limit at position error |e| = `e_norm` \[m\] and
    /// attitude error max(|θ̃|, |ψ̃|) = `angle` \[rad\] (`docs/model.md`
    /// §13.4): `relaxed_loop_gain` when both are 0, falling linearly to
    /// `max_loop_gain` as the larger of |e|/`loop_gain_error` and
    /// angle/`loop_gain_angle` reaches 1, and held there.
    #[inline]
    pub fn loop_gain_limit(&self, e_norm: f64, angle: f64) -> f64 {
        let large = (e_norm / self.loop_gain_error)
            .max(angle / self.loop_gain_angle)
            .min(1.0);
        self.relaxed_loop_gain + (self.max_loop_gain - self.relaxed_loop_gain) * large
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(sat: AsinSaturation) -> GuidanceOptions {
        GuidanceOptions {
            asin_saturation: sat,
            ..GuidanceOptions::default()
        }
    }

    #[test]
    fn clip_is_the_papers() {
        let g = GuidanceOptions::default();
        assert_eq!(g.saturate(0.95, 0.9), (0.9, 0.0));
        assert_eq!(g.saturate(-0.95, 0.9), (-0.9, 0.0));
        assert_eq!(g.saturate(0.5, 0.9), (0.5, 1.0));
        assert_eq!(g.saturated_rate(0.0, 3.0), 0.0);
        assert_eq!(g.saturated_rate(1.0, 3.0), 3.0);
    }

    /// σ(σraw) is odd, stays inside ±σmax, is the identity near 0 (soft:
    /// up to σ_l) and its slope s′ and rate match central differences.
    #[test]
    fn smooth_saturations_bounded_odd_and_differentiated() {
        let sm = 0.9;
        for sat in [AsinSaturation::Tanh, AsinSaturation::Soft] {
            let g = with(sat);
            for raw in [
                -3.0, -0.95, -0.7, -0.3, 0.0, 0.2, 0.59, 0.61, 0.8, 1.5, 40.0,
            ] {
                let (s, slope) = g.saturate(raw, sm);
                assert!(s.abs() <= sm, "{sat:?} {raw}: {s}");
                assert_eq!(g.saturate(-raw, sm).0, -s);
                let h = 1e-6;
                let fd = (g.saturate(raw + h, sm).0 - g.saturate(raw - h, sm).0) / (2.0 * h);
                assert!(
                    (fd - slope).abs() < 1e-7,
                    "{sat:?} {raw}: fd {fd} vs {slope}"
                );
                assert_eq!(g.saturated_rate(slope, 2.0), 2.0 * slope);
            }
        }
        let soft = with(AsinSaturation::Soft);
        assert_eq!(soft.saturate(0.55, sm), (0.55, 1.0));
        // tanh: slope 1 and value ≈ σraw only at the origin.
        let (s, slope) = with(AsinSaturation::Tanh).saturate(0.5, sm);
        assert!(s < 0.5 && slope < 1.0);
    }

    #[test]
    fn loop_gain_schedule_endpoints() {
        let g = GuidanceOptions::default();
        assert_eq!(g.loop_gain_limit(0.0, 0.0), g.relaxed_loop_gain);
        assert_eq!(g.loop_gain_limit(g.loop_gain_error, 0.0), g.max_loop_gain);
        assert_eq!(g.loop_gain_limit(0.0, g.loop_gain_angle), g.max_loop_gain);
        assert_eq!(g.loop_gain_limit(10.0, 0.0), g.max_loop_gain);
        let mid = g.loop_gain_limit(0.5 * g.loop_gain_error, 0.0);
        assert!((mid - 0.5 * (g.max_loop_gain + g.relaxed_loop_gain)).abs() < 1e-15);
        // The larger of the two normalised errors counts.
        let both = g.loop_gain_limit(0.5 * g.loop_gain_error, 0.25 * g.loop_gain_angle);
        assert_eq!(both, mid);
    }

    #[test]
    fn rules_name_their_keys() {
        let bad = GuidanceOptions {
            asin_saturation: AsinSaturation::Soft,
            soft_linear: 0.95,
            max_loop_gain: 0.0,
            relaxed_loop_gain: -1.0,
            loop_gain_error: f64::NAN,
            loop_gain_angle: -1.0,
            angle_td_r: 0.0,
            ..GuidanceOptions::default()
        };
        let keys: Vec<_> = bad.problems(0.9).iter().map(|p| p.key).collect();
        assert_eq!(
            keys,
            [
                "guidance.soft_linear",
                "guidance.max_loop_gain",
                "guidance.relaxed_loop_gain",
                "guidance.loop_gain_error",
                "guidance.loop_gain_angle",
                "guidance.angle_td_r"
            ]
        );
        assert!(GuidanceOptions::default().problems(0.9).is_empty());
        // σ_l only counts for the soft saturation.
        assert!(GuidanceOptions::default().problems(0.5).is_empty());
    }
}
