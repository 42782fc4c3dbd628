//! `auvtrack report DIR [DIR…] --out FILE`, and the `report.html` that
//! `run` and `mc` write into their output folder (built by
//! `auvtrack_plot::report` from the files already in the staging folder).

use std::path::{Path, PathBuf};

use auvtrack_plot::report::{Input, REPORT_FILE, write_report};

use crate::Failure;

/// Write `report.html` into the staging folder `staging` of the output
/// folder `target`; on failure, the message to give once the other outputs
/// are committed.
pub(crate) fn into_folder(staging: &Path, target: &Path) -> Result<(), String> {
    let input = Input {
        dir: staging.to_path_buf(),
        shown: target.display().to_string(),
    };
    write_report(&[input], &staging.join(REPORT_FILE))
        .map(|_| ())
        .map_err(|e| {
            format!(
                "writing {REPORT_FILE} failed: {e}; every other output was written to {}",
                target.display()
            )
        })
}

/// Run `auvtrack report`.
pub(crate) fn command(dirs: &[PathBuf], out: &Path, quiet: bool) -> Result<u8, Failure> {
    let inputs: Vec<Input> = dirs.iter().map(|d| Input::new(d)).collect();
    let bytes = write_report(&inputs, out).map_err(Failure::input)?;
    if !quiet {
        println!(
            "report of {} folder(s) written to {} ({:.1} MiB)",
            dirs.len(),
            out.display(),
            bytes as f64 / (1024.0 * 1024.0)
        );
    }
    Ok(0)
}
