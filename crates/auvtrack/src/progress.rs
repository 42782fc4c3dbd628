//! Progress of a long command, for tests: a command is interrupted after
//! an event (a run or an evaluation completed), not after a guessed time.

/// Test hook: in debug builds (the ones `cargo test` runs), append a line
/// to the file `AUVTRACK_TEST_PROGRESS` names after each completed run or
/// evaluation, so that a test interrupts a command after an event rather
/// than after a guessed time; release builds never write it.
pub(crate) fn test_progress() {
    if !cfg!(debug_assertions) {
        return;
    }
    if let Some(path) = std::env::var_os("AUVTRACK_TEST_PROGRESS") {
        use std::io::Write;
        if let Ok(mut f) = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
        {
            let _ = writeln!(f, "done");
        }
    }
}
