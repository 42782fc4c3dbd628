//! The rules of a scenario's `[montecarlo]` table, checked entry by entry
//! against the scenario it varies (the list is in [`crate::montecarlo`]'s
//! module doc), and the one way a drawn value enters a scenario: written
//! into its TOML tree, read back and validated ([`read_back`]).

use serde::Deserialize;

use crate::distribution::Distribution;
use crate::error::{Problem, did_you_mean};
use crate::keypath::{self, KeyPath, Segment};
use crate::keys;
use crate::scenario::{MonteCarloSpec, Scenario};

/// One varied scenario value.
#[derive(Clone, Debug)]
pub struct Parameter {
    /// Its key path as written.
    pub key: String,
    /// Its distribution.
    pub distribution: Distribution,
    pub(crate) path: KeyPath,
}

/// A `[montecarlo]` table found valid: the base scenario (without the
/// table), the base as a TOML tree, and the entries in draw order.
pub(crate) struct CheckedCampaign {
    pub(crate) base: Scenario,
    pub(crate) tree: toml::Value,
    pub(crate) parameters: Vec<Parameter>,
}

/// Check `scenario`'s `[montecarlo]` table; every problem is collected,
/// each naming its entry (`montecarlo.<key>`). An invalid base scenario
/// gives its own problems.
pub(crate) fn campaign(scenario: &Scenario) -> Result<CheckedCampaign, Vec<Problem>> {
    let base = Scenario {
        montecarlo: MonteCarloSpec::default(),
        ..scenario.clone()
    };
    base.validate()?;
    let tree = toml::Value::try_from(&base).map_err(|e| {
        vec![Problem::new(
            "montecarlo",
            "?",
            format!("the scenario cannot be represented as TOML: {e}"),
        )]
    })?;
    let mut parameters = Vec::new();
    let mut problems = Vec::new();
    for (key, distribution) in &scenario.montecarlo.parameters {
        let unit = scenario.montecarlo.with_units.contains(key);
        match entry(&base, &tree, key, distribution, unit) {
            Ok(path) => parameters.push(Parameter {
                key: key.clone(),
                distribution: distribution.clone(),
                path,
            }),
            Err(reason) => problems.push(Problem::new(
                format!("montecarlo.{key}"),
                distribution,
                reason,
            )),
        }
    }
    if problems.is_empty() {
        Ok(CheckedCampaign {
            base,
            tree,
            parameters,
        })
    } else {
        Err(problems)
    }
}

/// The checks of one entry against the base scenario (`tree`: it as TOML; `unit`: its
/// numbers were written with a unit string); the reason of the first that
/// fails.
fn entry(
    base: &Scenario,
    tree: &toml::Value,
    key: &str,
    distribution: &Distribution,
    unit: bool,
) -> Result<KeyPath, String> {
    if let Some(reason) = distribution.problem() {
        return Err(reason);
    }
    if unit && !keys::is_angle(key) {
        return Err(format!(
            "`{key}` is not an angle key: a unit string (\"30 deg\") is accepted for the keys in {} only; write plain numbers in the key's unit",
            keys::ANGLE_UNIT
        ));
    }
    let path = KeyPath::parse(key).map_err(|e| format!("the key {e}"))?;
    if matches!(path.segments().first(), Some(Segment::Key(k)) if k == "montecarlo") {
        return Err("a campaign cannot vary its own `[montecarlo]` table".into());
    }
    let integer = match path.get(tree) {
        Ok(Some(toml::Value::Integer(_))) => true,
        Ok(Some(toml::Value::Float(_))) => false,
        Ok(None) => {
            if let Some(reason) = unknown_key(tree, &path) {
                return Err(reason);
            }
            false
        }
        Ok(Some(other)) => {
            return Err(format!(
                "`{key}` holds {}, not a number",
                keypath::kind(other)
            ));
        }
        Err(e) => return Err(format!("`{key}`: {e}")),
    };
    if integer && !distribution.is_whole() {
        return Err(format!(
            "`{key}` is a whole number: declare it as `{{ choice = [...] }}` of whole numbers"
        ));
    }
    for probe in distribution.probes() {
        if let Err(problems) = read_back(base, tree, &[(&path, probe)]) {
            let what = if distribution.is_bounded() {
                "the support includes invalid values"
            } else {
                "the support includes invalid values (an untruncated normal reaches any value: \
                 bound it with `min`/`max`)"
            };
            // A problem of the entry's own key is its reason alone.
            let broken: Vec<String> = problems
                .iter()
                .map(|p| {
                    if p.key == key {
                        p.reason.clone()
                    } else {
                        p.to_string()
                    }
                })
                .collect();
            return Err(format!(
                "{what}: with `{key}` = {probe}: {}",
                broken.join("; ")
            ));
        }
    }
    Ok(path)
}

/// Why `path`, absent from the serialized base scenario `tree`, is no
/// scenario key at all (`controller.gains.k9`), with the closest valid key;
/// `None` for an optional key left out (`controller.td.h0`).
pub(crate) fn unknown_key(tree: &toml::Value, path: &KeyPath) -> Option<String> {
    let mut tree = tree.clone();
    path.set(&mut tree, 1.0).ok()?;
    let err = Scenario::deserialize(tree).err()?;
    let message = err.message().trim_end();
    message.starts_with("unknown field").then(|| {
        let hint = did_you_mean(message).unwrap_or_else(|| message.to_string());
        format!("`{path}` does not exist: {hint}")
    })
}

/// The validated scenario `base` (`tree`: it as TOML) with `values`
/// written at their paths: the top-level sections the paths lead into are
/// taken from `tree`, edited, read back into `base`'s sections
/// ([`Scenario::replace_section`]) and the result validated; the other
/// sections stay `base`'s (what reading the whole edited tree gives, at a
/// fraction of a draw's cost). Only the written real numbers are checked
/// for finiteness and magnitude (an integer key takes whole numbers only,
/// [`KeyPath::set`]; the rest was checked with `base`). The trajectory's
/// rules, which sample the reference over the whole run, are checked again
/// only when a value sets a trajectory key or the duration.
pub(crate) fn read_back(
    base: &Scenario,
    tree: &toml::Value,
    values: &[(&KeyPath, f64)],
) -> Result<Scenario, Vec<Problem>> {
    let mut sections = toml::Table::new();
    for (path, value) in values {
        let Some(Segment::Key(key)) = path.segments().first() else {
            return Err(vec![Problem::new(
                path.as_str(),
                value,
                "is not a scenario key: a key path starts with a section's name",
            )]);
        };
        if !sections.contains_key(key) {
            let section = tree
                .get(key)
                .cloned()
                .unwrap_or_else(|| toml::Value::Table(toml::Table::new()));
            sections.insert(key.clone(), section);
        }
    }
    let mut edited = toml::Value::Table(sections);
    write(&mut edited, values)?;
    // A value refused by its kind of key counts for a real number only (an
    // integer key's whole numbers have no magnitude limit).
    let problems: Vec<Problem> = values
        .iter()
        .filter_map(|(path, value)| {
            let problem = super::unusable_number(path.segments(), *value)?;
            matches!(path.get(&edited), Ok(Some(toml::Value::Float(_)))).then_some(problem)
        })
        .collect();
    if !problems.is_empty() {
        return Err(problems);
    }
    let mut scenario = base.clone();
    let toml::Value::Table(sections) = edited else {
        unreachable!("the edited sections are a table")
    };
    for (key, section) in sections {
        scenario
            .replace_section(&key, section)
            .map_err(|reason| not_a_key(values, &reason))?;
    }
    scenario.validate_finite(touches_trajectory(values))?;
    Ok(scenario)
}

/// `tree` (any scenario as TOML, validated or not) with `values` written at
/// their paths and read back whole: every number of the edited tree is
/// checked for finiteness and magnitude, then the rules of [`read_back`].
pub(crate) fn read_back_any(
    mut tree: toml::Value,
    values: &[(&KeyPath, f64)],
) -> Result<Scenario, Vec<Problem>> {
    write(&mut tree, values)?;
    let mut problems = Vec::new();
    super::unusable_numbers_in_tree(&tree, &mut problems);
    if !problems.is_empty() {
        return Err(problems);
    }
    let scenario =
        Scenario::deserialize(tree).map_err(|e| not_a_key(values, e.message().trim_end()))?;
    scenario.validate_finite(touches_trajectory(values))?;
    Ok(scenario)
}

fn write(tree: &mut toml::Value, values: &[(&KeyPath, f64)]) -> Result<(), Vec<Problem>> {
    for (path, value) in values {
        path.set(tree, *value)
            .map_err(|e| vec![Problem::new(path.as_str(), value, e.to_string())])?;
    }
    Ok(())
}

/// A value that sets a trajectory key or the duration (the trajectory's
/// rules are checked again).
fn touches_trajectory(values: &[(&KeyPath, f64)]) -> bool {
    values.iter().any(|(path, _)| {
        let key = path.as_str();
        key.starts_with("trajectory.") || key == "simulation.duration"
    })
}

/// The problem of `values` that do not read back as a scenario.
fn not_a_key(values: &[(&KeyPath, f64)], reason: &str) -> Vec<Problem> {
    let key = match values {
        [(path, _)] => path.as_str().to_string(),
        _ => "montecarlo".to_string(),
    };
    let value = values
        .iter()
        .map(|(_, v)| v.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    // A key of the key table refuses the value (a negative whole number);
    // anything else is not a key.
    let reason = if crate::keys::doc_of(&key).is_some() {
        format!(
            "`{key}` does not take this value: {}",
            crate::error::humanize(reason)
        )
    } else {
        format!("is not a scenario key: {reason}")
    };
    vec![Problem::new(key, value, reason)]
}
