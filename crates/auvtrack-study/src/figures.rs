//! Figures are drawn last, after every computed output is committed (a
//! process that dies while drawing loses no data). If drawing them fails (a
//! full disk, a font that cannot be read), the computed outputs are still
//! committed, the manifest records why there are no figures, and the
//! workflow reports the failure naming the folder
//! ([`crate::output::Sealed::failure`]): nothing computed is lost to a figure.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::output::FigureReport;

/// Run `write`, which draws into `dir` inside the staging folder
/// `staging`. On failure the partly written `dir` is removed, so the
/// folder holds only complete figures or none.
pub fn draw<E: std::fmt::Display>(
    staging: &Path,
    dir: &Path,
    write: impl FnOnce() -> Result<Vec<PathBuf>, E>,
) -> FigureReport {
    let started = Instant::now();
    if cfg!(debug_assertions) && std::env::var_os("AUVTRACK_TEST_ABORT_FIGURES").is_some() {
        // Test hook (debug builds): the process dies while drawing, as an
        // out-of-memory abort or a kill would end it.
        std::process::abort();
    }
    if let Some(go) =
        std::env::var_os("AUVTRACK_TEST_PAUSE_FIGURES").filter(|_| cfg!(debug_assertions))
    {
        // Test hook (debug builds): drawing waits for the file `go`, so a
        // test can signal the process while it writes its outputs.
        let ready = std::path::PathBuf::from(&go).with_extension("drawing");
        let _ = std::fs::write(&ready, "");
        while !std::path::Path::new(&go).exists() {
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
    }
    let result = if injected_failure() {
        Err("injected by AUVTRACK_TEST_FAIL_FIGURES".to_string())
    } else {
        // A panic inside the plotting library costs the figures only.
        match std::panic::catch_unwind(std::panic::AssertUnwindSafe(write)) {
            Ok(drawn) => drawn.map_err(|e| e.to_string()),
            Err(_) => Err("the plotting library failed (panicked)".to_string()),
        }
    };
    match result {
        Ok(written) => FigureReport {
            files: written
                .iter()
                .map(|p| p.strip_prefix(staging).unwrap_or(p).display().to_string())
                .collect(),
            seconds: Some(started.elapsed().as_secs_f64()),
            error: None,
        },
        Err(error) => {
            let _ = std::fs::remove_dir_all(dir);
            FigureReport {
                files: Vec::new(),
                seconds: None,
                error: Some(error),
            }
        }
    }
}

/// Draw with `write` into `figures/` of the folder given to a
/// [`crate::output::Sealed::add_pages`] call (`pages`).
pub fn into_pages<E: std::fmt::Display>(
    pages: &Path,
    write: impl FnOnce(&Path) -> Result<Vec<PathBuf>, E>,
) -> FigureReport {
    let dir = pages.join("figures");
    draw(pages, &dir, || write(&dir))
}

/// Test hook: debug builds (the ones `cargo test` runs) fail the figures on
/// request, since a real failure cannot be provoked portably; release
/// builds never do.
fn injected_failure() -> bool {
    cfg!(debug_assertions) && std::env::var_os("AUVTRACK_TEST_FAIL_FIGURES").is_some()
}
