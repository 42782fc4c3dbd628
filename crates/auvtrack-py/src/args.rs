//! Argument checks the bindings share (a leaf: it imports no other module
//! of the crate, so every module may use it).

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// A whole-number argument from `min` to 2^64 − 1 (a seed, a run index, a
/// count): `TypeError` for another type (a bool too), `ValueError` naming
/// `name`, the value and the range for one outside it.
pub fn count_arg(name: &str, arg: &Bound<'_, PyAny>, min: u64) -> PyResult<u64> {
    let type_error = || {
        PyTypeError::new_err(format!(
            "{name}: expected an int, not {}",
            arg.get_type().name().map_or("?".into(), |n| n.to_string())
        ))
    };
    if arg.is_instance_of::<pyo3::types::PyBool>() {
        return Err(type_error());
    }
    let out_of_range = |text: String, below: bool| {
        PyValueError::new_err(if below {
            format!("{name} = {text}: must be ≥ {min} (a whole number)")
        } else {
            format!(
                "{name} = {text}: must be ≤ 2^64 − 1 = {} (a whole number)",
                u64::MAX
            )
        })
    };
    match arg.extract::<i128>() {
        Ok(v) => u64::try_from(v)
            .ok()
            .filter(|v| *v >= min)
            .ok_or_else(|| out_of_range(v.to_string(), v < i128::from(min))),
        // An int beyond i128 (or an object with `__index__`): out of range.
        Err(_) => match arg.call_method0("__index__") {
            Ok(i) => {
                let text = i.str().map_or_else(|_| "?".into(), |t| t.to_string());
                let below = text.starts_with('-');
                Err(out_of_range(text, below))
            }
            Err(_) => Err(type_error()),
        },
    }
}
