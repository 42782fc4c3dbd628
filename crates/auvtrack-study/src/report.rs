//! The `report.html` written into a committed output folder (built by
//! `auvtrack_plot::report` from the folder's files).

use std::path::Path;

use auvtrack_plot::report::{Input, REPORT_FILE, write_report};

/// Write the `report.html` of the committed output folder `folder` into
/// `pages` (the staging folder of the files added to it); on failure, the
/// message to give (the other outputs are committed).
pub fn into_folder(folder: &Path, pages: &Path) -> Result<(), String> {
    write_report(&[Input::new(folder)], &pages.join(REPORT_FILE))
        .map(|_| ())
        .map_err(|e| {
            format!(
                "writing {REPORT_FILE} failed: {e}; every other output was written to {}",
                folder.display()
            )
        })
}
