//! Angles as scenario files write them: a plain number is radians; a string
//! carries its unit, `"30 deg"`, `"30°"` or `"0.5 rad"` (the space is
//! optional). [`parse`] reads the string form; with the `serde` feature,
//! [`deserialize`] and [`deserialize_option`] read either form into radians
//! and are the deserializer of every angle field (written back, an angle is
//! always a plain number of radians).
//!
//! ```
//! use auvtrack_core::angle;
//!
//! assert_eq!(angle::parse("180 deg"), Ok(core::f64::consts::PI));
//! assert_eq!(angle::parse("-90°"), Ok(-core::f64::consts::FRAC_PI_2));
//! assert_eq!(angle::parse("0.5 rad"), Ok(0.5));
//! assert!(angle::parse("30 degs").is_err());
//! ```

use core::fmt;

/// The accepted forms, for messages.
pub const SPELLINGS: &str =
    "a number of radians, or a string with its unit: \"30 deg\", \"30°\" or \"0.5 rad\"";

/// A string that is not a finite number followed by `deg`, `°` or `rad`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AngleError;

impl fmt::Display for AngleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "an angle is {SPELLINGS}")
    }
}

/// Radians of `text`: a finite number followed by `deg`, `°` or `rad`.
pub fn parse(text: &str) -> Result<f64, AngleError> {
    let text = text.trim();
    let (number, degrees) = if let Some(n) = text.strip_suffix("deg").or(text.strip_suffix('°')) {
        (n, true)
    } else {
        (text.strip_suffix("rad").ok_or(AngleError)?, false)
    };
    let value: f64 = number.trim_end().parse().map_err(|_| AngleError)?;
    if !value.is_finite() {
        return Err(AngleError);
    }
    Ok(if degrees { value.to_radians() } else { value })
}

#[cfg(feature = "serde")]
mod de {
    use core::fmt;

    /// Reads a number (radians) or a string with its unit.
    struct Radians;

    impl serde::de::Visitor<'_> for Radians {
        type Value = f64;

        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str(super::SPELLINGS)
        }

        fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<f64, E> {
            Ok(v)
        }

        fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<f64, E> {
            Ok(v as f64)
        }

        fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<f64, E> {
            Ok(v as f64)
        }

        fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<f64, E> {
            super::parse(v).map_err(|e| E::custom(format_args!("`{v}` is not an angle: {e}")))
        }
    }

    /// An angle field: a number of radians or a string with its unit.
    pub fn deserialize<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        d.deserialize_any(Radians)
    }

    /// An optional angle field (absent or written as for [`deserialize`]).
    pub fn deserialize_option<'de, D: serde::Deserializer<'de>>(
        d: D,
    ) -> Result<Option<f64>, D::Error> {
        deserialize(d).map(Some)
    }
}

#[cfg(feature = "serde")]
pub use de::{deserialize, deserialize_option};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_and_spellings() {
        assert_eq!(parse("30 deg"), Ok(30f64.to_radians()));
        assert_eq!(parse("30deg"), Ok(30f64.to_radians()));
        assert_eq!(parse("30°"), Ok(30f64.to_radians()));
        assert_eq!(parse(" -1.5e1 ° "), Ok(-15f64.to_radians()));
        assert_eq!(parse("0.5 rad"), Ok(0.5));
        for bad in [
            "30",
            "30 degrees",
            "deg",
            "x deg",
            "inf deg",
            "NaN rad",
            "30 grad",
            "",
        ] {
            assert_eq!(parse(bad), Err(AngleError), "{bad:?}");
        }
    }
}
