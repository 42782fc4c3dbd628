//! External time-varying disturbances (spec C.2), held as data: per channel
//! an offset plus a list of sinusoids. Evaluated by the plant at the RK4
//! stage times.

use alloc::vec;
use alloc::vec::Vec;

use crate::math::{cos, sin, sin_cos};

/// Whether a term is a sine or a cosine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum SinusoidKind {
    /// `amplitude · sin(omega t + phase)`
    Sin,
    /// `amplitude · cos(omega t + phase)`
    Cos,
}

/// One term `amplitude · sin|cos(omega t + phase)`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SinusoidTerm {
    /// Amplitude \[N or N·m\]
    pub amplitude: f64,
    /// Angular frequency \[rad/s\]
    pub omega: f64,
    /// Phase \[rad\]
    #[cfg_attr(feature = "serde", serde(default))]
    pub phase: f64,
    /// `sin` or `cos`
    pub kind: SinusoidKind,
}

impl SinusoidTerm {
    /// `amplitude · sin(omega t)`.
    pub const fn sin(amplitude: f64, omega: f64) -> Self {
        Self {
            amplitude,
            omega,
            phase: 0.0,
            kind: SinusoidKind::Sin,
        }
    }

    /// `amplitude · cos(omega t)`.
    pub const fn cos(amplitude: f64, omega: f64) -> Self {
        Self {
            amplitude,
            omega,
            phase: 0.0,
            kind: SinusoidKind::Cos,
        }
    }

    /// Value at time `t`.
    #[inline]
    pub fn evaluate(&self, t: f64) -> f64 {
        let arg = self.omega * t + self.phase;
        self.amplitude
            * match self.kind {
                SinusoidKind::Sin => sin(arg),
                SinusoidKind::Cos => cos(arg),
            }
    }
}

/// Disturbance of one channel: `offset + Σ terms`.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ChannelDisturbance {
    /// Constant part \[N or N·m\]
    pub offset: f64,
    /// Sinusoidal terms.
    pub terms: Vec<SinusoidTerm>,
}

impl ChannelDisturbance {
    /// Value at time `t`. Terms are added in list order (this fixes the
    /// floating-point rounding, so results are reproducible).
    #[inline]
    pub fn evaluate(&self, t: f64) -> f64 {
        self.terms
            .iter()
            .fold(self.offset, |acc, term| acc + term.evaluate(t))
    }
}

/// Body-frame external forces/moments τd(t) on the five channels (spec C.2).
/// `Default` is the paper scenario's disturbance.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ExternalDisturbance {
    /// Surge force τdu \[N\]
    pub u: ChannelDisturbance,
    /// Sway force τdv \[N\]
    pub v: ChannelDisturbance,
    /// Heave force τdw \[N\]
    pub w: ChannelDisturbance,
    /// Pitch moment τdq \[N·m\]
    pub q: ChannelDisturbance,
    /// Yaw moment τdr \[N·m\]
    pub r: ChannelDisturbance,
}

impl Default for ExternalDisturbance {
    fn default() -> Self {
        let ch = |offset, terms: Vec<SinusoidTerm>| ChannelDisturbance { offset, terms };
        Self {
            u: ch(10.0, vec![SinusoidTerm::sin(10.0, 0.1)]),
            v: ch(
                0.0,
                vec![SinusoidTerm::sin(8.0, 0.15), SinusoidTerm::cos(5.0, 0.05)],
            ),
            w: ch(4.0, vec![SinusoidTerm::cos(8.0, 0.1)]),
            q: ch(
                0.0,
                vec![SinusoidTerm::sin(5.0, 0.1), SinusoidTerm::cos(3.0, 0.2)],
            ),
            r: ch(
                0.0,
                vec![SinusoidTerm::cos(5.0, 0.1), SinusoidTerm::sin(3.0, 0.2)],
            ),
        }
    }
}

impl ExternalDisturbance {
    /// No external disturbance at all.
    pub fn none() -> Self {
        let zero = ChannelDisturbance::default();
        Self {
            u: zero.clone(),
            v: zero.clone(),
            w: zero.clone(),
            q: zero.clone(),
            r: zero,
        }
    }

    /// The channels in array order (u, v, w, q, r).
    pub fn channels(&self) -> [&ChannelDisturbance; 5] {
        [&self.u, &self.v, &self.w, &self.q, &self.r]
    }

    /// Mutable access to the channels in array order.
    pub fn channels_mut(&mut self) -> [&mut ChannelDisturbance; 5] {
        [
            &mut self.u,
            &mut self.v,
            &mut self.w,
            &mut self.q,
            &mut self.r,
        ]
    }

    /// τd(t) per channel.
    #[inline]
    pub fn evaluate(&self, t: f64) -> [f64; 5] {
        self.channels().map(|c| c.evaluate(t))
    }
}

/// Most distinct sinusoid arguments the compiled evaluator handles on the
/// stack; a disturbance with more falls back to term-by-term evaluation.
const MAX_ARGS: usize = 8;

/// A faster evaluator of an [`ExternalDisturbance`]: the sine and cosine of
/// each distinct argument ω t + φ are computed once per call (the paper's
/// eight terms share four frequencies), with the same additions in the same
/// order as [`ExternalDisturbance::evaluate`], so the results are the same.
#[derive(Clone, Debug, PartialEq)]
pub struct CompiledDisturbance {
    offsets: [f64; 5],
    /// Distinct (ω, φ) with whether the sine and/or cosine is needed.
    args: Vec<(f64, f64, bool, bool)>,
    /// (channel, argument index, amplitude, kind), in channel then list order.
    terms: Vec<(usize, usize, f64, SinusoidKind)>,
    source: ExternalDisturbance,
}

impl CompiledDisturbance {
    /// Compile `d`.
    pub fn new(d: &ExternalDisturbance) -> Self {
        let mut args: Vec<(f64, f64, bool, bool)> = Vec::new();
        let mut terms = Vec::new();
        for (ch, channel) in d.channels().iter().enumerate() {
            for term in &channel.terms {
                let found = args.iter().position(|a| {
                    a.0.to_bits() == term.omega.to_bits() && a.1.to_bits() == term.phase.to_bits()
                });
                let i = found.unwrap_or_else(|| {
                    args.push((term.omega, term.phase, false, false));
                    args.len() - 1
                });
                match term.kind {
                    SinusoidKind::Sin => args[i].2 = true,
                    SinusoidKind::Cos => args[i].3 = true,
                }
                terms.push((ch, i, term.amplitude, term.kind));
            }
        }
        Self {
            offsets: d.channels().map(|c| c.offset),
            args,
            terms,
            source: d.clone(),
        }
    }

    /// The disturbance this was compiled from.
    pub fn source(&self) -> &ExternalDisturbance {
        &self.source
    }

    /// τd(t) per channel, equal to [`ExternalDisturbance::evaluate`].
    #[inline]
    pub fn evaluate(&self, t: f64) -> [f64; 5] {
        if self.args.len() > MAX_ARGS {
            return self.source.evaluate(t);
        }
        let mut trig = [(0.0, 0.0); MAX_ARGS];
        for (slot, &(omega, phase, need_sin, need_cos)) in trig.iter_mut().zip(&self.args) {
            let arg = omega * t + phase;
            *slot = match (need_sin, need_cos) {
                (true, true) => sin_cos(arg),
                (true, false) => (sin(arg), 0.0),
                _ => (0.0, cos(arg)),
            };
        }
        let mut out = self.offsets;
        for &(ch, i, amplitude, kind) in &self.terms {
            out[ch] += amplitude
                * match kind {
                    SinusoidKind::Sin => trig[i].0,
                    SinusoidKind::Cos => trig[i].1,
                };
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_matches_spec_c2() {
        let d = ExternalDisturbance::default();
        for t in [0.0, 1.3, 42.0, 149.99] {
            let got = d.evaluate(t);
            let expect = [
                10.0 + 10.0 * (0.1 * t).sin(),
                8.0 * (0.15 * t).sin() + 5.0 * (0.05 * t).cos(),
                4.0 + 8.0 * (0.1 * t).cos(),
                5.0 * (0.1 * t).sin() + 3.0 * (0.2 * t).cos(),
                5.0 * (0.1 * t).cos() + 3.0 * (0.2 * t).sin(),
            ];
            for i in 0..5 {
                assert!((got[i] - expect[i]).abs() < 1e-12, "channel {i} at t={t}");
            }
        }
    }

    #[test]
    fn compiled_evaluator_gives_the_same_numbers() {
        let d = ExternalDisturbance::default();
        let c = CompiledDisturbance::new(&d);
        assert_eq!(c.args.len(), 4, "the paper's terms share four arguments");
        for k in 0..2000 {
            let t = k as f64 * 0.0731;
            assert_eq!(c.evaluate(t), d.evaluate(t));
        }
        let mut many = ExternalDisturbance::none();
        many.u.terms = (0..12)
            .map(|i| SinusoidTerm::sin(1.0, 0.01 * f64::from(i)))
            .collect();
        let cm = CompiledDisturbance::new(&many);
        assert_eq!(cm.evaluate(3.3), many.evaluate(3.3), "fallback path");
    }

    #[test]
    fn phase_shifts_a_term() {
        let s = SinusoidTerm {
            amplitude: 2.0,
            omega: 1.0,
            phase: core::f64::consts::FRAC_PI_2,
            kind: SinusoidKind::Sin,
        };
        let c = SinusoidTerm::cos(2.0, 1.0);
        assert!((s.evaluate(0.7) - c.evaluate(0.7)).abs() < 1e-15);
    }
}
