//! The distributions a `[montecarlo]` entry can declare, how they are
//! written in TOML, checked, sampled and probed at the ends of their
//! support.
//!
//! | TOML | distribution | support |
//! |---|---|---|
//! | `{ uniform = [lo, hi] }` | uniform on \[lo, hi\] | \[lo, hi\] |
//! | `{ normal = { mean = m, sd = s } }` | normal N(m, s²) | all reals |
//! | `{ normal = { mean = m, sd = s, min = a, max = b } }` | N(m, s²) truncated to \[a, b\] (either bound may be left out) | \[a, b\] |
//! | `{ choice = [a, b, c] }` | one of the values, each equally likely | the values |

use std::fmt;

use auvtrack_core::key_table::KeyTable;
use rand::{Rng, RngExt};
use rand_distr::{Distribution as _, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::keypath::MAX_MAGNITUDE;

/// Least probability a truncated normal must keep inside its bounds: the
/// truncation is sampled by rejection, so this caps the expected number
/// of normal draws per value at 1000.
pub const MIN_TRUNCATED_MASS: f64 = 1e-3;

/// Attempts after which a rejection sampler gives up and returns NaN
/// (which the scenario validation then reports). Unreachable for a
/// distribution that passed [`Distribution::problem`].
const MAX_REJECTIONS: u32 = 10_000_000;

/// How far the probes of an unbounded normal lie from its mean, in units
/// of `|mean| + sd`: "arbitrarily far" for any key with a range limit.
const FAR: f64 = 1e6;

/// A normal distribution, optionally truncated to `[min, max]`; its
/// numbers are `f64` but as written ([`Written`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, KeyTable)]
#[serde(deny_unknown_fields, bound(deserialize = "N: Deserialize<'de>"))]
pub struct NormalSpec<N = f64> {
    /// Mean of the untruncated normal distribution of the value at `<key>`.
    pub mean: N,
    /// Standard deviation of the untruncated normal (> 0).
    pub sd: N,
    /// Lower truncation bound of the normal (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<N>,
    /// Upper truncation bound of the normal (optional); a key with a range limit needs both.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<N>,
}

/// The distribution of one varied scenario value; its numbers are `f64`
/// but as written ([`Written`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, KeyTable)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Distribution<N = f64> {
    /// `[lo, hi]`: uniform on \[lo, hi\], `lo < hi`.
    #[serde(deserialize_with = "exactly_two")]
    Uniform([N; 2]),
    /// Normal, optionally truncated.
    Normal(NormalSpec<N>),
    /// `[a, b, …]`: one of the listed values, each with the same probability (the only form
    /// for whole-number keys).
    Choice(Vec<N>),
}

/// A number of a `[montecarlo]` entry as a file writes it: a plain number,
/// or a string with its unit (`"30 deg"`, for a key in radians).
#[derive(Clone, Debug, PartialEq)]
pub enum Written {
    /// A plain number, in the key's unit.
    Number(f64),
    /// A string, to be read with its unit.
    Text(String),
}

impl<'de> Deserialize<'de> for Written {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = Written;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(
                    "a number (or, for an angle key, a string with its unit such as \"30 deg\")",
                )
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Written, E> {
                Ok(Written::Number(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Written, E> {
                Ok(Written::Number(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Written, E> {
                Ok(Written::Number(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Written, E> {
                Ok(Written::Text(v.to_string()))
            }
        }
        d.deserialize_any(Visitor)
    }
}

/// Read a list of exactly two values: serde's fixed-size arrays stop
/// after their length, so a longer list would be cut silently.
fn exactly_two<'de, D, N>(d: D) -> Result<[N; 2], D::Error>
where
    D: serde::Deserializer<'de>,
    N: Deserialize<'de>,
{
    let values = Vec::<N>::deserialize(d)?;
    let len = values.len();
    <[N; 2]>::try_from(values)
        .map_err(|_| serde::de::Error::invalid_length(len, &"an array of length 2"))
}

impl<N> Distribution<N> {
    /// The same distribution with every number mapped by `f`, or `f`'s
    /// first error.
    pub fn try_map<M, E>(self, mut f: impl FnMut(N) -> Result<M, E>) -> Result<Distribution<M>, E> {
        Ok(match self {
            Self::Uniform([lo, hi]) => Distribution::Uniform([f(lo)?, f(hi)?]),
            Self::Normal(n) => Distribution::Normal(NormalSpec {
                mean: f(n.mean)?,
                sd: f(n.sd)?,
                min: n.min.map(&mut f).transpose()?,
                max: n.max.map(&mut f).transpose()?,
            }),
            Self::Choice(values) => {
                Distribution::Choice(values.into_iter().map(f).collect::<Result<_, _>>()?)
            }
        })
    }
}

/// Standard normal cumulative distribution function.
fn phi(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

impl NormalSpec {
    /// Probability of the untruncated normal inside `[min, max]`.
    pub fn mass(&self) -> f64 {
        let z = |b: Option<f64>, inf: f64| b.map_or(inf, |b| (b - self.mean) / self.sd);
        phi(z(self.max, f64::INFINITY)) - phi(z(self.min, f64::NEG_INFINITY))
    }
}

impl Distribution {
    /// What is wrong with the distribution's own numbers, if anything.
    pub fn problem(&self) -> Option<String> {
        match self {
            Self::Uniform([lo, hi]) => {
                if !lo.is_finite() || !hi.is_finite() {
                    Some("the bounds must be finite numbers".into())
                } else if lo >= hi {
                    Some("needs lo < hi in `uniform = [lo, hi]`".into())
                } else {
                    None
                }
            }
            Self::Normal(n) => {
                let finite = |b: Option<f64>| b.is_none_or(f64::is_finite);
                if !n.mean.is_finite() || !n.sd.is_finite() || !finite(n.min) || !finite(n.max) {
                    Some("mean, sd, min and max must be finite numbers".into())
                } else if n.sd <= 0.0 {
                    Some("needs sd > 0".into())
                } else if matches!((n.min, n.max), (Some(a), Some(b)) if a >= b) {
                    Some("needs min < max".into())
                } else if n.mass() < MIN_TRUNCATED_MASS {
                    Some(format!(
                        "the truncation keeps only {:.2e} of the normal's probability (at least {MIN_TRUNCATED_MASS} is needed: move min/max towards the mean or widen sd)",
                        n.mass()
                    ))
                } else {
                    None
                }
            }
            Self::Choice(values) => {
                if values.is_empty() {
                    Some("needs at least one value in `choice = [...]`".into())
                } else if values.iter().any(|v| !v.is_finite()) {
                    Some("the choices must be finite numbers".into())
                } else {
                    None
                }
            }
        }
    }

    /// True when the support is bounded (every kind but a normal without
    /// `min` or `max`).
    pub fn is_bounded(&self) -> bool {
        !matches!(self, Self::Normal(n) if n.min.is_none() || n.max.is_none())
    }

    /// Values the scenario must accept for every value of the support to
    /// be valid: the ends of an interval, every choice, and for an open
    /// end of a normal a point 10⁶ × (|mean| + sd) away from the mean, or
    /// the magnitude limit of keys (10⁶) if that is nearer.
    /// Validity is checked at these points one parameter at a time.
    pub fn probes(&self) -> Vec<f64> {
        match self {
            Self::Uniform([lo, hi]) => vec![*lo, *hi],
            Self::Normal(n) => {
                // No further than any key accepts (a draw out there is
                // refused by the validation of its run).
                let far = FAR * (n.mean.abs() + n.sd);
                let (lo, hi) = (
                    (n.mean - far).max(-MAX_MAGNITUDE.max(-n.mean)),
                    (n.mean + far).min(MAX_MAGNITUDE.max(n.mean)),
                );
                vec![n.min.unwrap_or(lo), n.max.unwrap_or(hi)]
            }
            Self::Choice(values) => {
                let mut v = values.clone();
                v.sort_by(f64::total_cmp);
                v.dedup();
                v
            }
        }
    }

    /// True when every value it can produce is a whole number (only a
    /// choice of whole numbers), as integer keys need.
    pub fn is_whole(&self) -> bool {
        matches!(self, Self::Choice(v) if v.iter().all(|x| x.fract() == 0.0 && x.abs() < 9.0e15))
    }

    /// One value drawn from `rng`. Uniform: `lo + (hi − lo)·u` with one
    /// `u` uniform in \[0, 1); normal: the ziggurat of `rand_distr`
    /// (`StandardNormal`), redrawn until inside the truncation bounds;
    /// choice: one uniform index (`random_range`). The number of values
    /// taken from `rng` is therefore fixed for uniform and choice, and
    /// random for normals.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        match self {
            Self::Uniform([lo, hi]) => lo + (hi - lo) * rng.random::<f64>(),
            Self::Normal(n) => {
                let inside = |x: f64| n.min.is_none_or(|a| x >= a) && n.max.is_none_or(|b| x <= b);
                for _ in 0..MAX_REJECTIONS {
                    let z: f64 = StandardNormal.sample(rng);
                    let x = n.mean + n.sd * z;
                    if inside(x) {
                        return x;
                    }
                }
                f64::NAN
            }
            Self::Choice(values) => match values.len() {
                0 => f64::NAN,
                len => values[rng.random_range(0..len)],
            },
        }
    }
}

impl fmt::Display for Distribution {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Uniform([lo, hi]) => write!(f, "uniform({lo}, {hi})"),
            Self::Normal(n) => {
                write!(f, "normal(mean {}, sd {}", n.mean, n.sd)?;
                match (n.min, n.max) {
                    (None, None) => {}
                    (a, b) => write!(
                        f,
                        ", truncated to [{}, {}]",
                        a.map_or("-inf".into(), |a| a.to_string()),
                        b.map_or("inf".into(), |b| b.to_string())
                    )?,
                }
                f.write_str(")")
            }
            Self::Choice(values) => {
                let list: Vec<String> = values.iter().map(f64::to_string).collect();
                write!(f, "choice({})", list.join(", "))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    const SAMPLES: usize = 200_000;

    fn draws(d: &Distribution) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        (0..SAMPLES).map(|_| d.sample(&mut rng)).collect()
    }

    fn mean_sd(v: &[f64]) -> (f64, f64) {
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (mean, var.sqrt())
    }

    /// |a − b| within `k` standard errors of a mean of SAMPLES values of sd `sd`.
    fn close(what: &str, got: f64, want: f64, sd: f64) {
        let se = sd / (SAMPLES as f64).sqrt();
        assert!(
            (got - want).abs() < 5.0 * se,
            "{what}: {got} vs {want} (5 standard errors = {})",
            5.0 * se
        );
    }

    #[test]
    fn uniform_stays_in_bounds_with_the_right_moments() {
        let d = Distribution::Uniform([2.0, 5.0]);
        let v = draws(&d);
        assert!(v.iter().all(|x| (2.0..=5.0).contains(x)));
        let (mean, sd) = mean_sd(&v);
        let want_sd = 3.0 / 12f64.sqrt();
        close("mean", mean, 3.5, want_sd);
        // The sample sd of a uniform has a standard error of about sd·0.45/√n.
        assert!((sd - want_sd).abs() < 0.01 * want_sd, "sd {sd}");
        let min = v.iter().copied().fold(f64::INFINITY, f64::min);
        let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!(
            min < 2.001 && max > 4.999,
            "covers the interval: {min} … {max}"
        );
    }

    #[test]
    fn normal_has_its_mean_and_sd() {
        let d = Distribution::Normal(NormalSpec {
            mean: 1.0,
            sd: 2.0,
            min: None,
            max: None,
        });
        let (mean, sd) = mean_sd(&draws(&d));
        close("mean", mean, 1.0, 2.0);
        assert!((sd - 2.0).abs() < 0.01 * 2.0, "sd {sd}");
    }

    #[test]
    fn truncated_normal_stays_in_bounds_with_the_truncated_moments() {
        // N(0, 1) on [-1, 1]: variance 1 − 2φ(1)/(Φ(1) − Φ(−1)).
        let d = Distribution::Normal(NormalSpec {
            mean: 0.0,
            sd: 1.0,
            min: Some(-1.0),
            max: Some(1.0),
        });
        let v = draws(&d);
        assert!(v.iter().all(|x| (-1.0..=1.0).contains(x)));
        let density = (-0.5f64).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let want_var = 1.0 - 2.0 * density / (phi(1.0) - phi(-1.0));
        let (mean, sd) = mean_sd(&v);
        close("mean", mean, 0.0, want_var.sqrt());
        assert!(
            (sd * sd - want_var).abs() < 0.01 * want_var,
            "var {}",
            sd * sd
        );
        // One-sided: N(1, 1) on [1, ∞) is a half-normal with mean 1 + √(2/π).
        let half = Distribution::Normal(NormalSpec {
            mean: 1.0,
            sd: 1.0,
            min: Some(1.0),
            max: None,
        });
        let v = draws(&half);
        assert!(v.iter().all(|x| *x >= 1.0));
        let want_sd = (1.0 - 2.0 / std::f64::consts::PI).sqrt();
        close(
            "half-normal mean",
            mean_sd(&v).0,
            1.0 + (2.0 / std::f64::consts::PI).sqrt(),
            want_sd,
        );
    }

    #[test]
    fn choice_picks_each_value_equally_often() {
        let d = Distribution::Choice(vec![1.0, 2.0, 4.0, 8.0]);
        let v = draws(&d);
        for value in [1.0, 2.0, 4.0, 8.0] {
            let share = v.iter().filter(|x| **x == value).count() as f64 / SAMPLES as f64;
            // Binomial: sd of the share is √(p(1 − p)/n).
            close("share", share, 0.25, (0.25f64 * 0.75).sqrt());
        }
        assert!(v.iter().all(|x| [1.0, 2.0, 4.0, 8.0].contains(x)));
    }

    #[test]
    fn the_same_seed_gives_the_same_values() {
        let d = Distribution::Uniform([0.0, 1.0]);
        assert_eq!(draws(&d)[..10], draws(&d)[..10]);
    }

    #[test]
    fn bad_parameters_are_named() {
        let normal = |mean, sd, min, max| Distribution::Normal(NormalSpec { mean, sd, min, max });
        let cases = [
            (Distribution::Uniform([1.0, 1.0]), "lo < hi"),
            (Distribution::Uniform([f64::NAN, 1.0]), "finite"),
            (normal(0.0, 0.0, None, None), "sd > 0"),
            (normal(0.0, 1.0, Some(1.0), Some(-1.0)), "min < max"),
            (normal(0.0, 1.0, Some(5.0), None), "probability"),
            (Distribution::Choice(vec![]), "at least one"),
        ];
        for (d, needle) in cases {
            let problem = d.problem().unwrap_or_else(|| panic!("{d} accepted"));
            assert!(problem.contains(needle), "{d}: {problem}");
        }
        assert_eq!(normal(0.0, 1.0, Some(-3.0), Some(0.5)).problem(), None);
    }

    #[test]
    fn probes_are_the_ends_of_the_support() {
        assert_eq!(Distribution::Uniform([0.8, 1.2]).probes(), vec![0.8, 1.2]);
        assert_eq!(
            Distribution::Choice(vec![3.0, 1.0, 3.0]).probes(),
            vec![1.0, 3.0]
        );
        let open = Distribution::Normal(NormalSpec {
            mean: 1.0,
            sd: 0.1,
            min: Some(0.5),
            max: None,
        });
        let p = open.probes();
        assert_eq!(p[0], 0.5);
        assert!(p[1] > 1e5, "an open end is probed far out: {}", p[1]);
        assert!(!open.is_bounded());
    }

    #[test]
    fn toml_forms_round_trip() {
        #[derive(Deserialize, Serialize, PartialEq, Debug)]
        struct Holder {
            d: Distribution,
        }
        for text in [
            "d = { uniform = [0.8, 1.2] }",
            "d = { normal = { mean = 0.0, sd = 0.1 } }",
            "d = { normal = { mean = 0.0, sd = 0.1, min = -0.2 } }",
            "d = { choice = [1, 2.5] }",
        ] {
            let h: Holder = toml::from_str(text).unwrap_or_else(|e| panic!("{text}: {e}"));
            let back: Holder = toml::from_str(&toml::to_string(&h).unwrap()).unwrap();
            assert_eq!(h, back);
        }
        for bad in [
            "d = { uniform = [1.0] }",
            "d = { uniform = [0.9, 1.0, 1.1] }",
            "d = { uniform = [] }",
            "d = { uniforme = [0.0, 1.0] }",
            "d = { normal = { mean = 0.0, sd = 1.0, max_ = 2.0 } }",
            "d = { uniform = [0.0, 1.0], choice = [1.0] }",
        ] {
            assert!(toml::from_str::<Holder>(bad).is_err(), "{bad} accepted");
        }
    }
}
