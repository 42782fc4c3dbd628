//! `auvtrack report DIR [DIR…] --out FILE` (built by
//! `auvtrack_plot::report` from the folders' files; the `report.html` that
//! `run` and `mc` write into their output folder is
//! `auvtrack_study::report`'s).

use std::path::{Path, PathBuf};

use crate::failure::Failure;
use crate::out_file;
use auvtrack_plot::report::{Input, write_report};

/// The file `report --out` writes: replaced when it is a report.
const REPORT: out_file::Kind = out_file::Kind {
    name: "an auvtrack report",
    is_ours: is_report,
};

/// Whether the file at `path` is a report auvtrack wrote (its head names
/// auvtrack as the generator).
fn is_report(path: &Path) -> bool {
    use std::io::Read;
    let mut head = vec![0u8; 4096];
    let n = std::fs::File::open(path)
        .and_then(|mut f| f.read(&mut head))
        .unwrap_or(0);
    String::from_utf8_lossy(&head[..n]).contains("<meta name=\"generator\" content=\"auvtrack ")
}

/// Run `auvtrack report`.
pub(crate) fn command(
    dirs: &[PathBuf],
    out: &Path,
    quiet: bool,
    force: bool,
) -> Result<u8, Failure> {
    out_file::check(out, &REPORT, Some(force))?;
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
