//! Running the Rust work off the Python thread: the GIL is released while
//! it runs, Ctrl-C is noticed within a polling period, and a Rust panic
//! becomes a Python exception instead of unwinding into the interpreter.

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    _core,
    ScenarioError,
    PyValueError,
    "A scenario that cannot be used: an unknown key, a wrong type or a broken rule. \
     The message is the command line's (source, key path, value, rule)."
);

/// How often the waiting Python thread looks for a pending signal. Well
/// below the 0.5 s in which Ctrl-C must take effect.
const POLL: Duration = Duration::from_millis(20);

/// The text of a panic payload.
fn panic_text(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".to_string()
    }
}

/// The Python exception for a Rust panic.
pub fn internal_error(payload: &(dyn Any + Send)) -> PyErr {
    PyRuntimeError::new_err(format!(
        "internal error in auvtrack (please report it): {}",
        panic_text(payload)
    ))
}

/// Run `work` on a worker thread with the GIL released. Meanwhile the
/// calling thread wakes every [`POLL`] to run Python's signal handlers
/// (`Python::check_signals`): if one raises (Ctrl-C gives
/// `KeyboardInterrupt`), the `interrupt` flag handed to `work` is set, the
/// worker is waited for (the simulation loops stop after their current
/// sample) and the handler's exception is returned. A panic in `work`
/// becomes a `RuntimeError`.
pub fn background<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce(&AtomicBool) -> T + Send,
{
    background_with(py, &AtomicBool::new(false), work)
}

/// [`background`] with the caller's `interrupt` flag (which the work may
/// also set itself, e.g. a campaign whose controller failed).
pub fn background_with<T, F>(py: Python<'_>, interrupt: &AtomicBool, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce(&AtomicBool) -> T + Send,
{
    std::thread::scope(|scope| {
        let (tx, mut rx) = mpsc::channel();
        let flag = interrupt;
        let worker = scope.spawn(move || {
            let result = catch_unwind(AssertUnwindSafe(|| work(flag)));
            // The receiver outlives the worker (both are in this scope).
            let _ = tx.send(result);
        });
        let outcome = loop {
            let (back, received) = py.detach(move || {
                let r = rx.recv_timeout(POLL);
                (rx, r)
            });
            rx = back;
            match received {
                Ok(result) => break Ok(result),
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    break Ok(Err(
                        Box::new("the worker thread ended without a result") as Box<dyn Any + Send>
                    ));
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if let Err(signal) = py.check_signals() {
                        interrupt.store(true, Ordering::Relaxed);
                        break Err(signal);
                    }
                }
            }
        };
        // The worker has sent its result or been told to stop: join it
        // without holding the GIL.
        let joined = py.detach(move || worker.join());
        match (outcome, joined) {
            (Err(signal), _) => Err(signal),
            (Ok(Ok(value)), _) => Ok(value),
            (Ok(Err(payload)), _) => Err(internal_error(payload.as_ref())),
        }
    })
}

/// `pandas`, or an `ImportError` that says `to_pandas()` needs it.
pub fn pandas(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    py.import("pandas").map_err(|e| {
        if e.is_instance_of::<pyo3::exceptions::PyImportError>(py) {
            let err = pyo3::exceptions::PyImportError::new_err(
                "to_pandas() needs pandas, which is not installed (pip install pandas)",
            );
            err.set_cause(py, Some(e));
            err
        } else {
            e
        }
    })
}

/// Where Python code called from a run (a controller's methods, a plant's
/// derivatives) keeps the run's first exception, to raise it afterwards.
pub type ErrorSlot = std::sync::Arc<std::sync::Mutex<Option<PyErr>>>;

/// The exception kept in `slot`, if any (taken out).
pub fn take_error(slot: &ErrorSlot) -> Option<PyErr> {
    slot.lock().ok().and_then(|mut e| e.take())
}

/// Keep `err` in `slot` if it is the run's first exception, with `note`
/// (where it happened) added to it: `add_note` (Python ≥ 3.11), else the
/// attribute `auvtrack_note`.
pub fn keep_noted(py: Python<'_>, slot: &ErrorSlot, err: PyErr, note: String) {
    let value = err.value(py);
    if value.hasattr("add_note").unwrap_or(false) {
        let _ = value.call_method1("add_note", (note,));
    } else {
        let _ = value.setattr("auvtrack_note", note);
    }
    if let Ok(mut kept) = slot.lock() {
        kept.get_or_insert(err);
    }
}
