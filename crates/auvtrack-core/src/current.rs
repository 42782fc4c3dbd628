//! Ocean current: an earth-frame water velocity that enters the
//! dynamics through the relative velocity ν_r = ν − ν_c.
//!
//! The current's earth-frame velocity is
//! `v_c(t) = (V(t) cos β(t), V(t) sin β(t), w_c(t))` (NED, β the direction the
//! water flows towards, from north to east), with
//! `V(t) = V0 + V1 sin(ω_V t + φ_V)`, `β(t) = β0 + β1 sin(ω_β t + φ_β)`,
//! `w_c(t) = w0 + w1 sin(ω_w t + φ_w)`, each optionally moving from its
//! constant part towards a target from a time t0 on, first order with a
//! time constant τ ([`FirstOrderChange`]). In the body frame
//! `ν_c = Rᵀ(θ, ψ) v_c` (linear part; the current does not rotate).
//!
//! Following the common relative-velocity form (Fossen, *Handbook of Marine
//! Craft Hydrodynamics and Motion Control*, 2011, §10.3), the hydrodynamic
//! and Coriolis terms and the control act on ν_r:
//! `ν̇_r = f(ν_r, θ) + (τ + τd)/m`, and the state keeps the ground velocity
//! ν with `ν̇ = ν̇_r + ν̇_c`, `ν̇_c = −ω × ν_c + Rᵀ v̇_c`, ω = (−r tan θ, q, r)
//! the body angular velocity with roll neglected (docs/model.md §3). The
//! kinematics use ν. The split of rigid-body and added-mass inertia of the
//! exact form is not modelled: the whole diagonal inertia m_ii acts on ν̇_r,
//! which is exact for a constant current and a fair approximation for the
//! slow variations modelled here.

use crate::math::{cos, exp, sin};

/// A first-order change of a [`SlowVariation`]'s constant part: from time
/// `t0` on, the constant part moves from `mean` towards `target` as
/// `(target − mean)(1 − exp(−(t − t0)/time_constant))` (the discretized
/// first-order filter of Fossen's MSS mission, in continuous time).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct FirstOrderChange {
    /// Time the change starts, t0 \[s\] (≥ 0).
    pub t0: f64,
    /// Value the constant part tends to (unit of the variation): mean + (target − mean)(1 −
    /// exp(−(t − t0)/τ)) for t > t0.
    pub target: f64,
    /// Time constant τ \[s\] (> 0).
    pub time_constant: f64,
}

/// One slowly varying scalar: `mean + amplitude sin(omega t + phase)`,
/// plus an optional [`FirstOrderChange`] of the constant part.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct SlowVariation {
    /// Constant part.
    pub mean: f64,
    /// Amplitude of the sinusoidal variation.
    pub amplitude: f64,
    /// Angular frequency \[rad/s\].
    pub omega: f64,
    /// Phase \[rad\].
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::angle::deserialize")
    )]
    pub phase: f64,
    /// First-order change of the constant part (none by default).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub change: Option<FirstOrderChange>,
}

impl SlowVariation {
    /// A constant.
    pub const fn constant(mean: f64) -> Self {
        Self {
            mean,
            amplitude: 0.0,
            omega: 0.0,
            phase: 0.0,
            change: None,
        }
    }

    /// Value and time derivative at `t`.
    #[inline]
    pub fn evaluate(&self, t: f64) -> (f64, f64) {
        let arg = self.omega * t + self.phase;
        let (value, rate) = (
            self.mean + self.amplitude * sin(arg),
            self.amplitude * self.omega * cos(arg),
        );
        match self.change {
            Some(c) if t > c.t0 => {
                let step = c.target - self.mean;
                let decay = exp(-(t - c.t0) / c.time_constant);
                (
                    value + step * (1.0 - decay),
                    rate + step * decay / c.time_constant,
                )
            }
            _ => (value, rate),
        }
    }

    /// True when the value never changes (no sinusoid, no change).
    pub fn is_constant(&self) -> bool {
        self.amplitude == 0.0 && self.change.is_none()
    }
}

/// Earth-frame ocean current; `Default` is no current.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct OceanCurrent {
    /// Horizontal speed V(t) \[m/s\].
    pub speed: SlowVariation,
    /// Direction β(t) the water flows towards, from north towards east \[rad\].
    #[cfg_attr(feature = "serde", serde(deserialize_with = "angles::direction"))]
    pub direction: SlowVariation,
    /// Vertical velocity w_c(t) \[m/s\], positive down.
    pub vertical: SlowVariation,
}

impl OceanCurrent {
    /// True when the current is identically zero (the plant then skips it).
    pub fn is_zero(&self) -> bool {
        let zero = |v: &SlowVariation| {
            v.mean == 0.0 && v.amplitude == 0.0 && v.change.is_none_or(|c| c.target == 0.0)
        };
        zero(&self.speed) && zero(&self.vertical)
    }

    /// Earth-frame velocity v_c and its time derivative at `t`.
    pub fn earth_velocity(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        let (v, dv) = self.speed.evaluate(t);
        let (b, db) = self.direction.evaluate(t);
        let (w, dw) = self.vertical.evaluate(t);
        let (sb, cb) = (sin(b), cos(b));
        (
            [v * cb, v * sb, w],
            [dv * cb - v * sb * db, dv * sb + v * cb * db, dw],
        )
    }
}

#[cfg(feature = "serde")]
mod angles {
    //! The direction's [`SlowVariation`]: its mean, amplitude and phase are
    //! angles (omega is a rate).

    use super::{FirstOrderChange, SlowVariation};

    /// The keys of a direction table, each an angle but `omega`.
    #[derive(serde::Deserialize)]
    #[serde(default, deny_unknown_fields)]
    struct Direction {
        #[serde(deserialize_with = "crate::angle::deserialize")]
        mean: f64,
        #[serde(deserialize_with = "crate::angle::deserialize")]
        amplitude: f64,
        omega: f64,
        #[serde(deserialize_with = "crate::angle::deserialize")]
        phase: f64,
        change: Option<Change>,
    }

    /// A direction's [`FirstOrderChange`]: its `target` is an angle.
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Change {
        t0: f64,
        #[serde(deserialize_with = "crate::angle::deserialize")]
        target: f64,
        time_constant: f64,
    }

    impl From<Change> for FirstOrderChange {
        fn from(
            Change {
                t0,
                target,
                time_constant,
            }: Change,
        ) -> Self {
            Self {
                t0,
                target,
                time_constant,
            }
        }
    }

    impl Default for Direction {
        fn default() -> Self {
            let SlowVariation {
                mean,
                amplitude,
                omega,
                phase,
                ..
            } = SlowVariation::default();
            Self {
                mean,
                amplitude,
                omega,
                phase,
                change: None,
            }
        }
    }

    /// `current.direction`: a [`SlowVariation`] of angles.
    pub fn direction<'de, D: serde::Deserializer<'de>>(d: D) -> Result<SlowVariation, D::Error> {
        let Direction {
            mean,
            amplitude,
            omega,
            phase,
            change,
        } = serde::Deserialize::deserialize(d)?;
        Ok(SlowVariation {
            mean,
            amplitude,
            omega,
            phase,
            change: change.map(FirstOrderChange::from),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn direction_and_rate() {
        let c = OceanCurrent {
            speed: SlowVariation {
                mean: 0.5,
                amplitude: 0.1,
                omega: 0.2,
                phase: 0.0,
                change: Some(FirstOrderChange {
                    t0: 2.0,
                    target: 0.65,
                    time_constant: 20.0,
                }),
            },
            direction: SlowVariation {
                mean: core::f64::consts::FRAC_PI_2,
                amplitude: 0.3,
                omega: 0.1,
                phase: 0.4,
                change: None,
            },
            vertical: SlowVariation::constant(0.02),
        };
        let (v0, _) = OceanCurrent {
            direction: SlowVariation::constant(core::f64::consts::FRAC_PI_2),
            ..c
        }
        .earth_velocity(0.0);
        assert!(
            v0[0].abs() < 1e-15 && (v0[1] - 0.5).abs() < 1e-15,
            "flows east: {v0:?}"
        );
        let h = 1e-6;
        for t in [0.0, 3.0, 17.0] {
            let (_, dv) = c.earth_velocity(t);
            let (p, _) = c.earth_velocity(t + h);
            let (m, _) = c.earth_velocity(t - h);
            for i in 0..3 {
                assert!(((p[i] - m[i]) / (2.0 * h) - dv[i]).abs() < 1e-8);
            }
        }
        assert!(OceanCurrent::default().is_zero() && !c.is_zero());
    }

    #[test]
    fn a_first_order_change_moves_the_constant_part_to_its_target() {
        let v = SlowVariation {
            change: Some(FirstOrderChange {
                t0: 500.0,
                target: 0.65,
                time_constant: 20.0,
            }),
            ..SlowVariation::constant(0.5)
        };
        assert_eq!(v.evaluate(500.0), (0.5, 0.0));
        // One time constant later: 1 − 1/e of the way, at the rate 0.15/(20 e).
        let (x, dx) = v.evaluate(520.0);
        let e = core::f64::consts::E;
        assert!((x - (0.5 + 0.15 * (1.0 - 1.0 / e))).abs() < 1e-15);
        assert!((dx - 0.15 / (20.0 * e)).abs() < 1e-15);
        assert!((v.evaluate(1e6).0 - 0.65).abs() < 1e-15);
        // Continuous at t0, and the rate is the derivative.
        let h = 1e-6;
        for t in [500.0 + 2.0 * h, 510.0, 600.0] {
            let fd = (v.evaluate(t + h).0 - v.evaluate(t - h).0) / (2.0 * h);
            assert!((fd - v.evaluate(t).1).abs() < 1e-8, "t = {t}");
        }
        assert!(!v.is_constant() && SlowVariation::constant(0.5).is_constant());
    }
}
