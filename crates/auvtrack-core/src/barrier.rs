//! Time-varying barrier Lyapunov function on the body-frame position error
//! (docs/model.md §12; Tee, Ren & Ge 2011 with a constant weight kc²).

use crate::math::{exp, sqrt};

/// Below this margin kb² − eᵀe the constraint counts as lost (docs/model.md §12).
pub const MIN_MARGIN: f64 = 1e-9;

/// The shrinking bound kb(t) = (kb0 − kb∞) e^(−λt) + kb∞ (docs/model.md §12).
/// `Default` is the paper scenario's bound (2.5 m → 0.05 m, λ = 0.3 1/s).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct BarrierBound {
    /// Position-error bound kb(0) \[m\].
    pub kb0: f64,
    /// kb(∞) \[m\]; also the BLF weight kc (docs/model.md §16).
    pub kb_inf: f64,
    /// Decay rate λ \[1/s\] of kb(t) = (kb0 − kb_inf) e^(−λt) + kb_inf.
    pub lambda: f64,
    /// What the ADRC does when |e| approaches kb (`docs/model.md` §13.5): `"stop"`: the run
    /// ends when |e| reaches kb; `"quadratic"`: quadratic Lyapunov terms from |e| ≥ 0.9 kb
    /// until |e| ≤ 0.7 kb, the run continues.
    pub on_loss: BarrierFallback,
}

impl Default for BarrierBound {
    fn default() -> Self {
        Self {
            kb0: 2.5,
            kb_inf: 0.05,
            lambda: 0.3,
            on_loss: BarrierFallback::Stop,
        }
    }
}

impl BarrierBound {
    /// (kb, k̇b, k̈b) at time `t`.
    #[inline]
    pub fn evaluate(&self, t: f64) -> (f64, f64, f64) {
        let decay = (self.kb0 - self.kb_inf) * exp(-self.lambda * t);
        (
            decay + self.kb_inf,
            -self.lambda * decay,
            self.lambda * self.lambda * decay,
        )
    }
}

/// What the ADRC does when its position error approaches the barrier
/// (`[controller.barrier] on_loss`, `docs/model.md` §13.5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum BarrierFallback {
    /// The paper's behaviour: the run ends when |e| reaches kb.
    #[default]
    Stop,
    /// Switch the kinematic steps to the quadratic Lyapunov terms at
    /// |e| ≥ [`FALLBACK_ENTER`]·kb, back to the BLF at |e| ≤ [`FALLBACK_LEAVE`]·kb.
    Quadratic,
}

/// |e|/kb at which the `quadratic` fallback engages.
pub const FALLBACK_ENTER: f64 = 0.9;
/// |e|/kb at or below which the `quadratic` fallback returns to the BLF.
pub const FALLBACK_LEAVE: f64 = 0.7;

impl BarrierFallback {
    /// Whether the kinematic steps use the quadratic terms at this sample,
    /// given whether they did at the previous one (hysteresis between
    /// [`FALLBACK_LEAVE`] and [`FALLBACK_ENTER`]).
    #[inline]
    pub fn engaged(self, was_engaged: bool, ratio: f64) -> bool {
        match self {
            Self::Stop => false,
            Self::Quadratic => {
                if was_engaged {
                    ratio > FALLBACK_LEAVE
                } else {
                    ratio >= FALLBACK_ENTER
                }
            }
        }
    }
}

/// The barrier quantities the backstepping steps use at one instant (docs/model.md §12).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BarrierTerms {
    /// kb(t) \[m\]
    pub kb: f64,
    /// k̄ = sqrt((k̇b/kb)² + β) ≥ |k̇b/kb| \[1/s\] (0 for the quadratic Lyapunov function)
    pub kbar: f64,
    /// dk̄/dt \[1/s²\]
    pub dkbar: f64,
    /// Barrier gradient weight W = kc² / (kb² − eᵀe) (1 for the quadratic Lyapunov function)
    pub weight: f64,
    /// |e| / kb(t): below 1 while the constraint holds
    pub ratio: f64,
    /// True when kb² − eᵀe ≤ [`MIN_MARGIN`]: the constraint is lost and W was
    /// computed with the margin clamped.
    pub lost: bool,
}

impl BarrierTerms {
    /// Time-varying BLF V1 = (kc²/2) ln(kb²/(kb² − eᵀe)) with kc = kb∞.
    pub fn blf(bound: &BarrierBound, t: f64, e_norm_sq: f64, beta: f64) -> Self {
        let (kb, dkb, ddkb) = bound.evaluate(t);
        let g = dkb / kb;
        let dg = (ddkb * kb - dkb * dkb) / (kb * kb);
        let kbar = sqrt(g * g + beta);
        let margin = kb * kb - e_norm_sq;
        let lost = margin <= MIN_MARGIN;
        let kc = bound.kb_inf;
        Self {
            kb,
            kbar,
            dkbar: g * dg / kbar,
            weight: kc * kc / margin.max(MIN_MARGIN),
            ratio: sqrt(e_norm_sq) / kb,
            lost,
        }
    }

    /// The ordinary quadratic Lyapunov function V1 = ½ eᵀe (docs/model.md §14):
    /// k̄ = k̄̇ = 0, W = 1. The bound is still evaluated so the ratio can be
    /// reported, but it does not influence the control.
    pub fn quadratic(bound: &BarrierBound, t: f64, e_norm_sq: f64) -> Self {
        let (kb, _, _) = bound.evaluate(t);
        Self {
            kb,
            kbar: 0.0,
            dkbar: 0.0,
            weight: 1.0,
            ratio: sqrt(e_norm_sq) / kb,
            lost: e_norm_sq >= kb * kb,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fallback_hysteresis() {
        let q = BarrierFallback::Quadratic;
        assert!(!q.engaged(false, 0.89));
        assert!(q.engaged(false, 0.9));
        assert!(q.engaged(true, 0.8));
        assert!(!q.engaged(true, 0.7));
        assert!(!BarrierFallback::Stop.engaged(true, 2.0));
    }

    #[test]
    fn bound_shape_and_derivatives() {
        let b = BarrierBound::default();
        let (kb, dkb, ddkb) = b.evaluate(0.0);
        assert!((kb - 2.5).abs() < 1e-15);
        assert!((dkb + 0.3 * 2.45).abs() < 1e-15);
        assert!((ddkb - 0.09 * 2.45).abs() < 1e-15);
        assert!((b.evaluate(200.0).0 - 0.05).abs() < 1e-15);
        let h = 1e-6;
        for t in [0.1, 2.0, 9.0] {
            let fd = (b.evaluate(t + h).0 - b.evaluate(t - h).0) / (2.0 * h);
            assert!((fd - b.evaluate(t).1).abs() < 1e-8);
            let fd2 = (b.evaluate(t + h).1 - b.evaluate(t - h).1) / (2.0 * h);
            assert!((fd2 - b.evaluate(t).2).abs() < 1e-8);
        }
    }

    #[test]
    fn kbar_dominates_and_its_rate_matches_finite_differences() {
        let b = BarrierBound::default();
        let h = 1e-6;
        for t in [0.0, 0.5, 3.0, 12.0, 40.0] {
            let terms = BarrierTerms::blf(&b, t, 0.0, 0.01);
            let (kb, dkb, _) = b.evaluate(t);
            assert!(terms.kbar >= (dkb / kb).abs());
            assert!(terms.kbar >= 0.1);
            if t > 0.0 {
                let fd = (BarrierTerms::blf(&b, t + h, 0.0, 0.01).kbar
                    - BarrierTerms::blf(&b, t - h, 0.0, 0.01).kbar)
                    / (2.0 * h);
                assert!(
                    (fd - terms.dkbar).abs() < 1e-8,
                    "t={t}: {fd} vs {}",
                    terms.dkbar
                );
            }
        }
    }

    #[test]
    fn weight_grows_towards_the_bound_and_flags_loss() {
        let b = BarrierBound::default();
        let inside = BarrierTerms::blf(&b, 0.0, 1.0, 0.01);
        assert!((inside.weight - 0.0025 / (6.25 - 1.0)).abs() < 1e-15);
        assert!((inside.ratio - 0.4).abs() < 1e-15 && !inside.lost);
        let near = BarrierTerms::blf(&b, 0.0, 6.2, 0.01);
        assert!(near.weight > 10.0 * inside.weight);
        let out = BarrierTerms::blf(&b, 0.0, 7.0, 0.01);
        assert!(out.lost && out.weight.is_finite() && out.ratio > 1.0);
    }
}
