//! The one rule for a single file a command writes with `--out FILE`
//! (`report`, `fmu`): it never goes into an auvtrack output folder, never
//! replaces anything but a regular file, and replaces an existing file
//! only when it is one auvtrack wrote of the same kind (or with `--force`,
//! where the command has it).

use std::path::{Path, PathBuf};

use auvtrack_sim::folder::RecordedManifest;

use crate::failure::Failure;

/// What kind of file a command writes, and how to recognise one that
/// auvtrack wrote earlier.
pub(crate) struct Kind {
    /// The file in words, e.g. `an auvtrack report`.
    pub name: &'static str,
    /// Whether the existing regular file at the path is one auvtrack wrote.
    pub is_ours: fn(&Path) -> bool,
}

/// Whether `kind` may be written to `out`: never into an auvtrack output
/// folder (at any depth: its manifest lists every file it holds, and a
/// file it does not list would make the next run into it refuse), nor
/// over anything but a regular file (a symbolic link, a folder, a FIFO);
/// over an existing file that is not `kind` only with `force`, which is
/// `None` for a command without `--force` (then never).
pub(crate) fn check(out: &Path, kind: &Kind, force: Option<bool>) -> Result<(), Failure> {
    if let Some((folder, listed)) = output_folder_around(out) {
        let why = if listed {
            "is a file of the auvtrack output folder"
        } else {
            "is inside the auvtrack output folder"
        };
        return Err(Failure::input(format!(
            "--out {}: {why} {} (auvtrack never adds to or replaces a file of an output folder); write it elsewhere",
            out.display(),
            folder.display()
        )));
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
    if !(kind.is_ours)(out) && force != Some(true) {
        let remedy = match force {
            Some(_) => "choose another file, or pass --force to replace it",
            None => "choose another file (auvtrack never replaces a file it did not write)",
        };
        return Err(Failure::input(format!(
            "--out {}: exists and is not {}; {remedy}",
            out.display(),
            kind.name
        )));
    }
    Ok(())
}

/// The auvtrack output folder that `out` would be in, as the user named
/// it, and whether its manifest lists `out`: the nearest folder above
/// `out` (its parent, with symbolic links resolved, and that one's
/// ancestors) holding an auvtrack `manifest.json`.
fn output_folder_around(out: &Path) -> Option<(PathBuf, bool)> {
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let resolved = parent.canonicalize().ok()?;
    let name = out.file_name()?;
    resolved.ancestors().find_map(|folder| {
        let manifest = RecordedManifest::read(folder)?;
        // As the manifest names its files: relative, `/` between names.
        let relative: Vec<String> = resolved
            .strip_prefix(folder)
            .ok()?
            .iter()
            .chain([name])
            .map(|c| c.to_string_lossy().into_owned())
            .collect();
        let relative = relative.join("/");
        let listed = manifest.files.contains(&relative);
        let shown = if folder == resolved {
            parent.to_path_buf()
        } else {
            folder.to_path_buf()
        };
        Some((shown, listed))
    })
}
