//! `auvtrack report DIR [DIR…] --out FILE` (built by
//! `auvtrack_plot::report` from the folders' files; the `report.html` that
//! `run` and `mc` write into their output folder is
//! `auvtrack_study::report`'s).

use std::path::{Path, PathBuf};

use auvtrack_plot::report::{Input, write_report};
use auvtrack_sim::folder::RecordedManifest;

use crate::failure::Failure;

/// Whether the report may be written to `out`: never over a file of an
/// auvtrack output folder (one its folder's manifest lists), nor over
/// anything but a regular file; over an existing file that is not an
/// auvtrack report only with `force`.
fn check_report_path(out: &Path, force: bool) -> Result<(), Failure> {
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = out.file_name().map(|n| n.to_string_lossy().into_owned());
    if let (Some(manifest), Some(name)) = (RecordedManifest::read(parent), &name) {
        if manifest.files.iter().any(|f| f == name) {
            return Err(Failure::input(format!(
                "--out {}: is a file of the auvtrack output folder {}; write the report elsewhere",
                out.display(),
                parent.display()
            )));
        }
    }
    let Ok(meta) = std::fs::symlink_metadata(out) else {
        return Ok(());
    };
    if !meta.is_file() {
        return Err(Failure::input(format!(
            "--out {}: exists and is not a regular file",
            out.display()
        )));
    }
    if !force && !is_report(out) {
        return Err(Failure::input(format!(
            "--out {}: exists and is not an auvtrack report; choose another file, or pass --force to replace it",
            out.display()
        )));
    }
    Ok(())
}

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
    check_report_path(out, force)?;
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
