//! External time-varying disturbances (docs/model.md §6), held as data: per channel
//! an offset plus a list of sinusoids. Evaluated by the plant at the RK4
//! stage times.

use alloc::vec;
use alloc::vec::Vec;

use crate::math::{cos, sin, sin_cos};

/// Whether a term is a sine or a cosine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum SinusoidKind {
    /// `amplitude · sin(omega t + phase)`
    Sin,
    /// `amplitude · cos(omega t + phase)`
    Cos,
}

/// One term `amplitude · sin|cos(omega t + phase)`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SinusoidTerm {
    /// Amplitude \[N or N·m\] of sinusoid i of the channel.
    pub amplitude: f64,
    /// Angular frequency \[rad/s\] of sinusoid i.
    pub omega: f64,
    /// Phase \[rad\] of sinusoid i (may be omitted: 0); radians, |value| ≤ 2π (more is refused
    /// as likely degrees).
    #[cfg_attr(
        feature = "serde",
        serde(default, deserialize_with = "crate::angle::deserialize")
    )]
    pub phase: f64,
    /// `sin` or `cos`: amplitude · sin|cos(omega t + phase), written `"sin"` or `"cos"`.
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
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize, crate::key_table::KeyTable)
)]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ChannelDisturbance {
    /// Constant part \[N or N·m\] of the channel's external force or moment; a REMUS 100
    /// scenario takes none: what its file omits of `[disturbance]` is zero, and a non-zero
    /// value is refused.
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

/// Body-frame external forces/moments τd(t) on the five channels (docs/model.md §6).
/// `Default` is the paper scenario's disturbance.
///
/// Deserialized, each channel and each of its two keys (`offset`, `terms`)
/// that is not given keeps the paper's value, so `[disturbance.u]
/// offset = 0` removes the constant surge force and nothing else; a
/// `terms` list replaces the channel's whole list.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, crate::key_table::KeyTable)
)]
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

#[cfg(feature = "serde")]
mod partial {
    //! Deserialization of [`ExternalDisturbance`] over the paper's values.

    use alloc::vec::Vec;

    use super::{ExternalDisturbance, SinusoidTerm};

    /// The keys a file gives for one channel.
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Channel {
        offset: Option<f64>,
        terms: Option<Vec<SinusoidTerm>>,
    }

    /// The channels a file gives.
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Channels {
        u: Option<Channel>,
        v: Option<Channel>,
        w: Option<Channel>,
        q: Option<Channel>,
        r: Option<Channel>,
    }

    impl<'de> serde::Deserialize<'de> for ExternalDisturbance {
        fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            Self::deserialize_over(Self::default(), d)
        }
    }

    impl ExternalDisturbance {
        /// The channels and keys `d` gives, over `base`: what is not given
        /// keeps `base`'s value (the paper's for [`serde::Deserialize`]).
        pub fn deserialize_over<'de, D: serde::Deserializer<'de>>(
            base: Self,
            d: D,
        ) -> Result<Self, D::Error> {
            let given = <Channels as serde::Deserialize>::deserialize(d)?;
            let mut out = base;
            let parts = [given.u, given.v, given.w, given.q, given.r];
            for (channel, part) in out.channels_mut().into_iter().zip(parts) {
                let Some(part) = part else { continue };
                if let Some(offset) = part.offset {
                    channel.offset = offset;
                }
                if let Some(terms) = part.terms {
                    channel.terms = terms;
                }
            }
            Ok(out)
        }
    }
}

/// Most distinct sinusoid arguments a [`DisturbanceClock`] rotates; a
/// disturbance with more is evaluated term by term at every grid point.
const MAX_ARGS: usize = 8;

/// sin of each distinct argument in slots 0..MAX_ARGS, cos in
/// MAX_ARGS..2 MAX_ARGS: flat, so a term reads its factor by one index and
/// the rotation runs over plain arrays (which the compiler vectorizes).
type Trig = [f64; 2 * MAX_ARGS];

/// Grid points between exact re-evaluations of a [`DisturbanceClock`].
const RESYNC_EVERY: u64 = 64;

/// τd on the uniform time grid t_j = j δ, stepped one point at a time: the
/// closed loop's RK4 stage times, with δ half a plant sub-step
/// (docs/model.md §6, §16).
///
/// This is the one shortcut for τd; [`ExternalDisturbance::evaluate`] is the
/// plain form. Why it exists: the disturbance's sines would otherwise cost
/// one libm call per distinct argument at every stage time (16 per step
/// with the random phases of `paper-mc`). Each distinct argument ω t + φ is
/// carried instead as its phasor (sin, cos) and turned by the fixed
/// rotation ω δ per grid point, four multiplications; terms sharing an
/// argument share its phasor (the paper's eight terms have four). Each
/// turn adds at most a couple of ulps of rounding, and the phasors are
/// recomputed exactly every 64 points (the grid time is j δ, never
/// accumulated), so the values stay within about 1e-14 of the plain form
/// relative to the amplitudes (the test below checks it over 300 s). The
/// terms are added in the plain form's order.
#[derive(Clone, Debug, PartialEq)]
pub struct DisturbanceClock {
    delta: f64,
    j: u64,
    offsets: [f64; 5],
    /// Distinct (ω, φ).
    args: Vec<(f64, f64)>,
    /// (channel, index into [`Trig`], amplitude), in channel then list order.
    terms: Vec<(usize, usize, f64)>,
    /// The disturbance, evaluated directly when it has more than
    /// [`MAX_ARGS`] distinct arguments.
    source: Option<ExternalDisturbance>,
    /// sin and cos of each distinct argument at t_j.
    phasors: Trig,
    /// sin and cos of ω δ for each distinct argument.
    turns: Trig,
    /// τd(t_j), computed once per grid point.
    value: [f64; 5],
}

impl DisturbanceClock {
    /// The clock of `d` at grid point `j` of the grid t_j = j `delta`.
    pub fn new(d: &ExternalDisturbance, delta: f64, j: u64) -> Self {
        let mut args: Vec<(f64, f64)> = Vec::new();
        let mut terms = Vec::new();
        for (ch, channel) in d.channels().iter().enumerate() {
            for term in &channel.terms {
                let found = args.iter().position(|a| {
                    a.0.to_bits() == term.omega.to_bits() && a.1.to_bits() == term.phase.to_bits()
                });
                let i = found.unwrap_or_else(|| {
                    args.push((term.omega, term.phase));
                    args.len() - 1
                });
                let slot = match term.kind {
                    SinusoidKind::Sin => i,
                    SinusoidKind::Cos => MAX_ARGS + i,
                };
                terms.push((ch, slot, term.amplitude));
            }
        }
        let mut clock = Self {
            delta,
            j,
            offsets: d.channels().map(|c| c.offset),
            source: (args.len() > MAX_ARGS).then(|| d.clone()),
            args,
            terms,
            phasors: [0.0; 2 * MAX_ARGS],
            turns: [0.0; 2 * MAX_ARGS],
            value: [0.0; 5],
        };
        if clock.source.is_none() {
            // Unused slots turn by 0 (sin 0, cos 1).
            clock.turns[MAX_ARGS..].fill(1.0);
            for (i, &(omega, _)) in clock.args.iter().enumerate() {
                (clock.turns[i], clock.turns[MAX_ARGS + i]) = sin_cos(omega * delta);
            }
            clock.phasors = clock.phasors_at(clock.time());
        }
        clock.value = clock.evaluate();
        clock
    }

    /// Grid index j.
    pub fn index(&self) -> u64 {
        self.j
    }

    /// Grid time t_j = j δ.
    pub fn time(&self) -> f64 {
        self.j as f64 * self.delta
    }

    /// τd(t_j), within about 1e-14 of [`ExternalDisturbance::evaluate`]
    /// there, relative to the amplitudes.
    #[inline]
    pub fn value(&self) -> &[f64; 5] {
        &self.value
    }

    /// Move to the next grid point.
    #[inline]
    pub fn tick(&mut self) {
        self.j += 1;
        if self.source.is_none() {
            if self.j % RESYNC_EVERY == 0 {
                self.phasors = self.phasors_at(self.time());
            } else {
                let (sin, cos) = self.phasors.split_at_mut(MAX_ARGS);
                let (ts, tc) = self.turns.split_at(MAX_ARGS);
                for i in 0..MAX_ARGS {
                    let (s, c) = (sin[i], cos[i]);
                    sin[i] = s * tc[i] + c * ts[i];
                    cos[i] = c * tc[i] - s * ts[i];
                }
            }
        }
        self.value = self.evaluate();
    }

    /// (sin, cos) of every distinct argument at `t`.
    fn phasors_at(&self, t: f64) -> Trig {
        let mut trig = [0.0; 2 * MAX_ARGS];
        for (i, &(omega, phase)) in self.args.iter().enumerate() {
            (trig[i], trig[MAX_ARGS + i]) = sin_cos(omega * t + phase);
        }
        trig
    }

    /// τd at the clock's time: offset + Σ amplitude · (sin or cos of the
    /// term's argument), in channel then list order.
    #[inline]
    fn evaluate(&self) -> [f64; 5] {
        if let Some(d) = &self.source {
            return d.evaluate(self.time());
        }
        let mut out = self.offsets;
        for &(ch, slot, amplitude) in &self.terms {
            // slot < 2 MAX_ARGS by construction: the remainder is the slot
            // itself, and it spares the index its bounds check.
            out[ch] += amplitude * self.phasors[slot % (2 * MAX_ARGS)];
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
    fn clock_follows_the_direct_evaluation() {
        let mut d = ExternalDisturbance::default();
        // Phases make every argument distinct, as in `paper-mc`.
        for (i, ch) in d.channels_mut().into_iter().enumerate() {
            for (j, term) in ch.terms.iter_mut().enumerate() {
                term.phase = 0.37 * (i + 1) as f64 + 1.1 * j as f64;
            }
        }
        let delta = 0.005;
        let mut clock = DisturbanceClock::new(&d, delta, 6);
        assert_eq!(clock.args.len(), 8, "every argument distinct");
        let mut worst: f64 = 0.0;
        for _ in 0..60_000 {
            let t = clock.time();
            let (got, want) = (*clock.value(), d.evaluate(t));
            for ch in 0..5 {
                worst = worst.max((got[ch] - want[ch]).abs());
            }
            clock.tick();
        }
        assert_eq!(clock.index(), 60_006);
        // A channel's amplitudes add up to 13 N: 5e-13 N is a relative 4e-14
        // (measured: 1.2e-13 N; the direct value's own argument ω t + φ is
        // rounded to ~4e-15 rad at t = 300 s).
        assert!(worst < 5e-13, "worst |clock − direct| = {worst:e}");
        assert!(worst > 0.0, "the rotation path was not exercised");
    }

    #[test]
    fn clock_of_a_large_disturbance_evaluates_directly() {
        let mut many = ExternalDisturbance::none();
        many.q.terms = (0..12)
            .map(|i| SinusoidTerm::cos(1.0, 0.02 * f64::from(i)))
            .collect();
        let mut clock = DisturbanceClock::new(&many, 0.01, 0);
        for _ in 0..100 {
            clock.tick();
        }
        assert_eq!(*clock.value(), many.evaluate(1.0));
    }

    #[test]
    fn clock_shares_the_arguments_of_the_paper_terms() {
        let d = ExternalDisturbance::default();
        let mut clock = DisturbanceClock::new(&d, 0.005, 0);
        assert_eq!(
            clock.args.len(),
            4,
            "the paper's terms share four arguments"
        );
        // Before any rotation the clock is the plain form, bit for bit.
        assert_eq!(*clock.value(), d.evaluate(0.0));
        for _ in 0..64 {
            clock.tick();
        }
        assert_eq!(
            *clock.value(),
            d.evaluate(64.0 * 0.005),
            "exact at a resync point"
        );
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
