//! A parameter that makes a component ill-posed, with the rule it breaks
//! (the rules are those of docs/model.md §8, §9, §10, §12, §14, listed
//! beside the type they constrain: [`crate::BacksteppingConfig::problems`],
//! [`crate::SmcGains::problems`], [`crate::StraightLine::validate`]).

use core::fmt;

/// The rule a parameter breaks. A caller that names its keys differently
/// (a scenario file) can word the message itself from the variant's data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rule {
    /// The value must be a finite number.
    Finite,
    /// The value must be positive.
    Positive,
    /// The value must be finite and positive.
    PositiveFinite,
    /// The value must be finite and ≥ 0.
    NonNegativeFinite,
    /// The decay rate must be ≥ 0 (the bound may not grow).
    NotGrowing,
    /// ω h < 2 with the step `h` \[s\], or the forward-Euler observer is unstable.
    ObserverStable {
        /// The controller step h \[s\].
        h: f64,
    },
    /// The value must exceed another parameter's.
    LargerThan {
        /// The other parameter's key (relative, like [`InvalidParameter::key`]).
        other: &'static str,
        /// Its value.
        bound: f64,
    },
    /// The value must lie strictly between 0 and 1 (an asin argument clip).
    OpenUnitInterval,
    /// A thrust-deduction number t must lie in \[0, 1): the hull takes
    /// t·T of the propeller's thrust T, and the allocation divides by 1 − t.
    ThrustDeduction,
    /// The value must be ≥ the step `h` \[s\] (smaller TD factors make fhan chatter).
    AtLeastStep {
        /// The controller step h \[s\].
        h: f64,
    },
    /// The horizontal speed must be positive and finite (ψd needs horizontal motion).
    HorizontalMotion,
    /// The value must lie strictly between 0 and another parameter's.
    BelowOther {
        /// The other parameter's key (relative, like [`InvalidParameter::key`]).
        other: &'static str,
        /// Its value.
        bound: f64,
    },
    /// An angle that must be finite and below π/2 in size (the
    /// kinematics of docs/model.md §3 are singular at θ = ±π/2).
    BelowRightAngle,
    /// A fin position behind the body origin and on the hull:
    /// −L/2 ≤ x < 0.
    FinsBehind {
        /// Half the hull length L/2 \[m\].
        half_length: f64,
    },
    /// The value must be ≥ another parameter's.
    AtLeast {
        /// The other parameter's key (relative, like [`InvalidParameter::key`]).
        other: &'static str,
        /// Its value.
        bound: f64,
    },
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Rule::Finite => write!(f, "must be a finite number"),
            Rule::Positive => write!(f, "must be positive"),
            Rule::PositiveFinite => write!(f, "must be a positive finite number"),
            Rule::NonNegativeFinite => write!(f, "must be a finite number ≥ 0"),
            Rule::NotGrowing => write!(f, "must be ≥ 0 (the bound may not grow)"),
            Rule::ObserverStable { .. } => {
                write!(
                    f,
                    "ω·h must be < 2 or the forward-Euler observer is unstable"
                )
            }
            Rule::LargerThan { other, .. } => write!(f, "must be larger than {other}"),
            Rule::OpenUnitInterval => {
                write!(f, "must lie strictly between 0 and 1 (asin argument clip)")
            }
            Rule::ThrustDeduction => write!(
                f,
                "must lie in [0, 1): 0 ≤ t < 1 (the hull takes t·T of the propeller's thrust T, so at t ≥ 1 no net thrust is left)"
            ),
            Rule::AtLeastStep { .. } => {
                write!(f, "must be ≥ the step h (smaller values make fhan chatter)")
            }
            Rule::BelowOther { other, .. } => {
                write!(f, "must lie strictly between 0 and {other}")
            }
            Rule::AtLeast { other, .. } => write!(f, "must be ≥ {other}"),
            Rule::FinsBehind { half_length } => write!(
                f,
                "must lie behind the centre and on the hull: −{half_length} ≤ fin_x < 0 (−length/2 … 0)"
            ),
            Rule::BelowRightAngle => write!(
                f,
                "must be finite and below π/2 in size (the kinematics are singular at ±π/2)"
            ),
            Rule::HorizontalMotion => write!(
                f,
                "must be positive and finite (the desired yaw needs horizontal motion)"
            ),
        }
    }
}

/// A parameter that makes a component ill-posed: its name (relative key),
/// value and the rule it breaks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InvalidParameter {
    /// Key of the parameter, e.g. `"gains.k1"` or `"td.h0"`.
    pub key: &'static str,
    /// The offending value.
    pub value: f64,
    /// The rule it breaks.
    pub rule: Rule,
}

impl fmt::Display for InvalidParameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}: {}", self.key, self.value, self.rule)
    }
}

impl core::error::Error for InvalidParameter {}
