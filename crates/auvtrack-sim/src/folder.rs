//! Output folders that never lose a user's data.
//!
//! Every command writes its folder into a hidden staging folder beside the
//! target (`.NAME.partial-PID`, marked as auvtrack's own by a marker file
//! with a random nonce) and swaps it into place as a whole at the end, so a
//! folder never holds half-written files or a mix of two runs. The rules:
//!
//! * **Nothing auvtrack did not write is ever deleted.** A folder is
//!   replaced only when it holds an auvtrack output whose `manifest.json`
//!   lists every file in it (with a SHA-256 of each); a folder with any
//!   other file is refused whatever the flags, naming the files. Replacing
//!   removes exactly the files the old manifest lists, then the folders
//!   they leave empty.
//! * **Nothing a user did not ask to replace is replaced.** Without
//!   `force`, the folder must hold the output of the same command kind,
//!   of a scenario of the same name from the same source (the same
//!   canonical file path, or the same built-in name), with every listed
//!   file unchanged since auvtrack wrote it. `force` lifts these checks,
//!   never the first rule.
//! * **An interrupted re-run keeps the earlier results**: when the target
//!   holds a complete output, the partial results go to `DIR.interrupted`
//!   beside it (replaced by the same rules); when that holds files auvtrack
//!   did not write (or is a file or a link), to the first of
//!   `DIR.interrupted-2`, `-3` … that is free or replaceable, and the
//!   note says where and why.
//! * **The swap is atomic** on Linux (`renameat2` with `RENAME_EXCHANGE`,
//!   or `RENAME_NOREPLACE` for a new folder, so a concurrent writer is
//!   detected); elsewhere two renames, and a folder left aside by a kill
//!   between them is restored by the next run.
//! * **Leftovers**: a staging folder of a process that no longer runs is
//!   removed only when it carries auvtrack's marker; an earlier output
//!   left aside by a killed swap is restored or reported, never deleted.

use std::collections::{BTreeMap, BTreeSet};
use std::fs::{self, File};
use std::hash::{BuildHasher, Hasher};
use std::io::{self, BufWriter, Read, Write};
use std::path::{Component, Path, PathBuf};

use serde::Deserialize;

/// Name of the file that marks a folder as an auvtrack output.
pub const MANIFEST: &str = "manifest.json";

/// The marker file of a staging folder (removed before the swap).
const STAGING_MARKER: &str = ".auvtrack-staging";

/// How many foreign files an error message names before "and N more".
const NAMED_FILES: usize = 8;

/// SHA-256 of `text` as lowercase hex: the `scenario_sha256` of manifests.
pub fn sha256_hex(text: &str) -> String {
    use sha2::{Digest, Sha256};
    hex(&Sha256::digest(text.as_bytes()))
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of the file at `path`, as lowercase hex, read in blocks.
pub fn file_sha256(path: &Path) -> io::Result<String> {
    use sha2::{Digest, Sha256};
    let mut file = File::open(path)?;
    let mut hasher = Sha256::new();
    let mut buffer = vec![0u8; 1 << 16];
    loop {
        let n = file.read(&mut buffer)?;
        if n == 0 {
            break;
        }
        hasher.update(&buffer[..n]);
    }
    Ok(hex(&hasher.finalize()))
}

/// The SHA-256 of each of `files` (relative to `dir`): the manifest's
/// `sha256` table.
pub fn hash_files(dir: &Path, files: &[String]) -> io::Result<BTreeMap<String, String>> {
    files
        .iter()
        .filter(|f| f.as_str() != MANIFEST)
        .map(|f| Ok((f.clone(), file_sha256(&dir.join(f))?)))
        .collect()
}

/// What a new output folder will hold: the command kind and the scenario,
/// compared with what an existing folder holds before it is replaced.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Owner {
    /// The command: `run`, `mc`, `mc merge`, `tune`.
    pub command: String,
    /// The scenario's name.
    pub scenario: String,
    /// Where the scenario came from ([`scenario_origin`]).
    pub origin: String,
}

impl Owner {
    /// The owner of an output of `command` for scenario `scenario` given as
    /// `source` (a file path or a built-in name).
    pub fn new(command: &str, scenario: &str, source: &str) -> Self {
        Self {
            command: command.to_string(),
            scenario: scenario.to_string(),
            origin: scenario_origin(source),
        }
    }
}

/// The identity of a scenario source for the replacement rule, resolved
/// as [`crate::Scenario::load`] resolves it: `builtin:` and the name for a
/// built-in scenario's name (also when a file of that name exists here: the
/// built-in is what runs), `file:` and the canonical path when `source`
/// names an existing file, else `builtin:` and the name as given (a
/// scenario made in memory).
pub fn scenario_origin(source: &str) -> String {
    if crate::scenario::BUILTIN
        .iter()
        .any(|(name, _)| *name == source)
    {
        return format!("builtin:{source}");
    }
    match Path::new(source).canonicalize() {
        Ok(path) if path.is_file() => format!("file:{}", path.display()),
        _ => format!("builtin:{source}"),
    }
}

/// The parts of a `manifest.json` that decide whether its folder may be replaced.
#[derive(Clone, Debug, Default, Deserialize)]
pub struct RecordedManifest {
    /// `auvtrack` for an auvtrack output.
    #[serde(default)]
    pub tool: String,
    /// The command that wrote it.
    #[serde(default)]
    pub command: String,
    /// The scenario's name.
    #[serde(default)]
    pub scenario: String,
    /// The scenario source's identity ([`scenario_origin`]); absent before
    /// format version 3.
    #[serde(default)]
    pub scenario_origin: Option<String>,
    /// `finished`, `ended_early` or `interrupted`.
    #[serde(default)]
    pub status: String,
    /// Every file of the folder, relative to it.
    #[serde(default)]
    pub files: Vec<String>,
    /// SHA-256 of every file but the manifest; absent before format version 3.
    #[serde(default)]
    pub sha256: Option<BTreeMap<String, String>>,
}

impl RecordedManifest {
    /// The manifest of the folder `dir`, if it holds a readable auvtrack one.
    pub fn read(dir: &Path) -> Option<Self> {
        let text = fs::read_to_string(dir.join(MANIFEST)).ok()?;
        let manifest: Self = serde_json::from_str(&text).ok()?;
        (manifest.tool == "auvtrack").then_some(manifest)
    }

    /// The listed files that differ from their recorded SHA-256 (or have
    /// none), as `(file, why)`; missing files are not reported (a user may
    /// delete outputs).
    pub fn changed_files(&self, dir: &Path) -> Vec<(String, &'static str)> {
        let Some(hashes) = &self.sha256 else {
            return vec![(MANIFEST.to_string(), "records no SHA-256 of its files")];
        };
        self.files
            .iter()
            .filter(|f| f.as_str() != MANIFEST)
            .filter_map(|f| {
                let path = dir.join(f);
                if fs::symlink_metadata(&path).is_err() {
                    return None;
                }
                match (hashes.get(f), file_sha256(&path)) {
                    (Some(want), Ok(got)) if *want == got => None,
                    (None, _) => Some((f.clone(), "has no recorded SHA-256")),
                    (_, Err(_)) => Some((f.clone(), "cannot be read")),
                    _ => Some((f.clone(), "changed since auvtrack wrote it")),
                }
            })
            .collect()
    }
}

/// Why an output folder cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The folder holds files that are not an auvtrack output.
    #[error("{}: the folder exists and is not an auvtrack output (it holds {}); auvtrack never deletes files it did not write: choose another --out", path.display(), name_files(files))]
    Foreign {
        /// The output folder.
        path: PathBuf,
        /// Some of its files.
        files: Vec<String>,
    },
    /// The folder holds an auvtrack output and files its manifest does not list.
    #[error("{}: holds files auvtrack did not write ({}); auvtrack never deletes them, whatever the flags: move them out or choose another --out", path.display(), name_files(files))]
    ForeignFiles {
        /// The output folder.
        path: PathBuf,
        /// The files not in its manifest.
        files: Vec<String>,
    },
    /// The folder holds the output of another command.
    #[error("{}: holds the results of `auvtrack {found}`, not of `auvtrack {command}`; choose another --out, or pass --force to replace them", path.display())]
    OtherCommand {
        /// The output folder.
        path: PathBuf,
        /// The command now writing.
        command: String,
        /// The command whose output the folder holds.
        found: String,
    },
    /// The folder holds a run of a scenario with another name.
    #[error("{}: holds a run of scenario `{found}`, not of `{scenario}`; choose another --out, or pass --force to replace it", path.display())]
    OtherScenario {
        /// The output folder.
        path: PathBuf,
        /// The scenario now being run.
        scenario: String,
        /// The scenario whose run the folder holds.
        found: String,
    },
    /// The folder holds a run of a same-named scenario from another source.
    #[error("{}: holds a run of scenario `{scenario}` from {found}, not from {origin}; choose another --out, or pass --force to replace it", path.display(), found = describe_origin(found), origin = describe_origin(origin))]
    OtherSource {
        /// The output folder.
        path: PathBuf,
        /// The scenario's name.
        scenario: String,
        /// Where the scenario now being run comes from.
        origin: String,
        /// Where the folder's scenario came from.
        found: String,
    },
    /// Files auvtrack wrote were changed since (or cannot be verified).
    #[error("{}: {}; pass --force to replace the folder all the same", path.display(), describe_changes(files))]
    Modified {
        /// The output folder.
        path: PathBuf,
        /// The changed files and why.
        files: Vec<(String, &'static str)>,
    },
    /// The path exists but is not a folder.
    #[error("{}: exists and is not a folder", .0.display())]
    NotADirectory(PathBuf),
    /// The path is a symbolic link.
    #[error("{}: is a symbolic link; give the folder it points to as --out", .0.display())]
    Symlink(PathBuf),
    /// The path cannot name a folder to replace: empty, or ending in `.`,
    /// `..` or a root.
    #[error("`{}`: not the name of a folder to create or replace (give a path ending in a folder name, e.g. runs/my-study)", .0.display())]
    NotAFolderName(PathBuf),
    /// The folder holds the current directory: replacing it would delete it.
    #[error("{}: holds the current directory, which replacing it would delete; choose another output folder", .0.display())]
    HoldsWorkingDirectory(PathBuf),
    /// A file stands where a folder on the way to the output folder must be.
    #[error("{}: cannot create the output folder: {} is a file, not a folder", path.display(), file.display())]
    BlockedByFile {
        /// The output folder.
        path: PathBuf,
        /// The file on its way.
        file: PathBuf,
    },
    /// The folder name is too long for its staging folder's name.
    #[error("{}: the folder name is {len} bytes long; at most {max} fit beside auvtrack's staging suffix", path.display())]
    NameTooLong {
        /// The output folder.
        path: PathBuf,
        /// Its name's length in bytes.
        len: usize,
        /// The longest name accepted.
        max: usize,
    },
    /// The folder (or its parent) cannot be written.
    #[error("{}: cannot write the output folder: {source}", path.display())]
    Unwritable {
        /// The path.
        path: PathBuf,
        /// The I/O error.
        source: io::Error,
    },
}

/// The longest folder name accepted: 255 bytes (the usual file-name limit)
/// less what the staging folder's name adds (`.`, `.partial-PID-N`).
pub const MAX_FOLDER_NAME: usize = 255 - ".".len() - ".partial-4294967295-99".len();

fn name_files(files: &[String]) -> String {
    let mut text = files
        .iter()
        .take(NAMED_FILES)
        .map(|f| format!("`{f}`"))
        .collect::<Vec<_>>()
        .join(", ");
    if files.len() > NAMED_FILES {
        text.push_str(&format!(" and {} more", files.len() - NAMED_FILES));
    }
    if files.is_empty() {
        text.push_str("no manifest.json of auvtrack");
    }
    text
}

fn describe_changes(files: &[(String, &'static str)]) -> String {
    let mut parts: Vec<String> = files
        .iter()
        .take(NAMED_FILES)
        .map(|(f, why)| format!("`{f}` {why}"))
        .collect();
    if files.len() > NAMED_FILES {
        parts.push(format!("and {} more", files.len() - NAMED_FILES));
    }
    parts.join(", ")
}

fn describe_origin(origin: &str) -> String {
    if let Some(path) = origin.strip_prefix("file:") {
        format!("the file {path}")
    } else {
        format!("`{}`", origin.strip_prefix("builtin:").unwrap_or(origin))
    }
}

/// Every entry below `dir` that is not a folder holding entries, relative
/// to `dir` with `/` between names, sorted: files, symbolic links and
/// empty folders (those end in `/`).
pub fn folder_entries(dir: &Path) -> io::Result<Vec<String>> {
    let mut found = Vec::new();
    let mut stack = vec![(dir.to_path_buf(), String::new())];
    while let Some((path, prefix)) = stack.pop() {
        let mut empty = true;
        for entry in fs::read_dir(&path)? {
            let entry = entry?;
            empty = false;
            let name = format!("{prefix}{}", entry.file_name().to_string_lossy());
            if entry.file_type()?.is_dir() {
                stack.push((entry.path(), format!("{name}/")));
            } else {
                found.push(name);
            }
        }
        if empty && !prefix.is_empty() {
            found.push(prefix);
        }
    }
    found.sort();
    Ok(found)
}

/// Check that `target` may be replaced by an output of `owner`: see the
/// module doc. Returns the manifest of the output it holds, if any.
pub fn check_replaceable(
    target: &Path,
    owner: &Owner,
    force: bool,
) -> Result<Option<RecordedManifest>, OutputError> {
    let Ok(meta) = fs::symlink_metadata(target) else {
        return Ok(None);
    };
    if meta.file_type().is_symlink() {
        return Err(OutputError::Symlink(target.to_path_buf()));
    }
    if !meta.is_dir() {
        return Err(OutputError::NotADirectory(target.to_path_buf()));
    }
    let unreadable = |source| OutputError::Unwritable {
        path: target.to_path_buf(),
        source,
    };
    let entries = folder_entries(target).map_err(unreadable)?;
    if entries.is_empty() {
        return Ok(None);
    }
    let Some(manifest) = RecordedManifest::read(target) else {
        return Err(OutputError::Foreign {
            path: target.to_path_buf(),
            files: entries,
        });
    };
    let listed: BTreeSet<&str> = manifest.files.iter().map(String::as_str).collect();
    let foreign: Vec<String> = entries
        .into_iter()
        .filter(|e| !listed.contains(e.as_str()))
        .collect();
    if !foreign.is_empty() {
        return Err(OutputError::ForeignFiles {
            path: target.to_path_buf(),
            files: foreign,
        });
    }
    if force {
        return Ok(Some(manifest));
    }
    if manifest.command != owner.command {
        return Err(OutputError::OtherCommand {
            path: target.to_path_buf(),
            command: owner.command.clone(),
            found: manifest.command,
        });
    }
    if manifest.scenario != owner.scenario {
        return Err(OutputError::OtherScenario {
            path: target.to_path_buf(),
            scenario: owner.scenario.clone(),
            found: manifest.scenario,
        });
    }
    if let Some(found) = manifest
        .scenario_origin
        .as_ref()
        .filter(|f| **f != owner.origin)
    {
        return Err(OutputError::OtherSource {
            path: target.to_path_buf(),
            scenario: owner.scenario.clone(),
            origin: owner.origin.clone(),
            found: found.clone(),
        });
    }
    let changed = manifest.changed_files(target);
    if !changed.is_empty() {
        return Err(OutputError::Modified {
            path: target.to_path_buf(),
            files: changed,
        });
    }
    Ok(Some(manifest))
}

/// Where an output folder went, and what the user should know about it.
#[derive(Clone, Debug, PartialEq)]
pub struct Committed {
    /// The folder the outputs are in now.
    pub path: PathBuf,
    /// A sentence for the user (interrupted results put beside the earlier
    /// ones, a leftover kept), if any.
    pub note: Option<String>,
}

/// An output folder being written: files go to a staging folder until
/// [`OutputDir::commit`] swaps it into place. Dropped without a commit (an
/// error while writing), it removes the staging folder.
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    owner: Owner,
    force: bool,
    /// The manifest text of the folder being replaced, as checked.
    replaced: Option<String>,
    committed: bool,
    notes: Vec<String>,
}

impl OutputDir {
    /// Check that `target` may receive the output of `owner` (see the
    /// module doc) and create the staging folder. Fails before any
    /// simulation when the place is unwritable.
    ///
    /// Refused whatever `force` says: a path that does not end in a folder
    /// name (empty, `.`, `..`, `/`), a name too long for the staging
    /// folder's, a folder holding the current directory, a path through a
    /// file, a symbolic link, and a folder with files auvtrack did not write.
    pub fn prepare(target: &Path, owner: Owner, force: bool) -> Result<Self, OutputError> {
        let Some(Component::Normal(name)) = target.components().next_back() else {
            return Err(OutputError::NotAFolderName(target.to_path_buf()));
        };
        let name = name.to_string_lossy().into_owned();
        if name.len() > MAX_FOLDER_NAME {
            return Err(OutputError::NameTooLong {
                path: target.to_path_buf(),
                len: name.len(),
                max: MAX_FOLDER_NAME,
            });
        }
        if let Some(file) = target
            .ancestors()
            .skip(1)
            .find(|a| !a.as_os_str().is_empty() && a.exists())
            .filter(|a| !a.is_dir())
        {
            return Err(OutputError::BlockedByFile {
                path: target.to_path_buf(),
                file: file.to_path_buf(),
            });
        }
        if let (Ok(dir), Ok(cwd)) = (target.canonicalize(), std::env::current_dir()) {
            if cwd.canonicalize().unwrap_or(cwd).starts_with(&dir) {
                return Err(OutputError::HoldsWorkingDirectory(target.to_path_buf()));
            }
        }
        let unwritable = |source| OutputError::Unwritable {
            path: target.to_path_buf(),
            source,
        };
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        fs::create_dir_all(&parent).map_err(unwritable)?;
        let notes = tidy_leftovers(&parent, &name, target);
        check_replaceable(target, &owner, force)?;
        let replaced = fs::read_to_string(target.join(MANIFEST)).ok();
        let staging = free_staging_path(&parent, &name);
        fs::create_dir(&staging).map_err(unwritable)?;
        let this = Self {
            target: target.to_path_buf(),
            staging,
            owner,
            force,
            replaced,
            committed: false,
            notes,
        };
        // The marker also probes that the folder takes files.
        fs::write(
            this.staging.join(STAGING_MARKER),
            staging_marker(std::process::id()),
        )
        .map_err(unwritable)?;
        Ok(this)
    }

    /// A marked staging folder beside the committed folder `target`, for
    /// files added to it afterwards (figures, the report: drawn after the
    /// data are committed, so that a failure while drawing never costs
    /// them); see [`Self::add_to_target`].
    pub fn beside(target: &Path) -> io::Result<Self> {
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .ok_or_else(|| io::Error::other("not a folder name"))?;
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let staging = free_staging_path(&parent, &name);
        fs::create_dir(&staging)?;
        fs::write(
            staging.join(STAGING_MARKER),
            staging_marker(std::process::id()),
        )?;
        let manifest = fs::read_to_string(target.join(MANIFEST)).ok();
        Ok(Self {
            target: target.to_path_buf(),
            staging,
            owner: Owner::new("", "", ""),
            force: false,
            replaced: manifest,
            committed: false,
            notes: Vec::new(),
        })
    }

    /// Add the staging folder's `manifest.json` and then its `entries`
    /// (names of files or folders directly in it) to the committed target
    /// made by this process: the manifest first (it lists the entries, and
    /// a listed file that is missing is allowed, so a stop in between
    /// leaves a valid folder), replacing the target's; each entry must not
    /// exist there. Refused when the target's manifest is no longer the one
    /// this process wrote (another process replaced the folder meanwhile).
    pub fn add_to_target(mut self, entries: &[&str]) -> io::Result<()> {
        if fs::read_to_string(self.target.join(MANIFEST)).ok() != self.replaced {
            return Err(concurrent(&self.target));
        }
        fs::rename(self.staging.join(MANIFEST), self.target.join(MANIFEST))?;
        for entry in entries {
            rename_new(&self.staging.join(entry), &self.target.join(entry))?;
        }
        self.committed = true;
        let _ = fs::remove_file(self.staging.join(STAGING_MARKER));
        fs::remove_dir(&self.staging)
    }

    /// Path of `name` inside the staging folder.
    pub fn file(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// Where the outputs will be once committed.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// What the user should know about leftovers found while preparing.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// Write `text` to `name` in the staging folder.
    pub fn write(&self, name: &str, text: &str) -> io::Result<()> {
        let mut f = BufWriter::new(File::create(self.file(name))?);
        f.write_all(text.as_bytes())?;
        f.flush()
    }

    /// Swap the staging folder into place and remove the files of the
    /// output it replaces (only those its manifest lists). `interrupted`
    /// results do not replace a complete earlier output: they go to
    /// `DIR.interrupted` beside it, or `DIR.interrupted-N` when that one
    /// cannot be replaced.
    pub fn commit(mut self, interrupted: bool) -> io::Result<Committed> {
        let _ = fs::remove_file(self.staging.join(STAGING_MARKER));
        let earlier = RecordedManifest::read(&self.target);
        let mut destination = self.target.clone();
        let mut note = None;
        if interrupted && earlier.as_ref().is_some_and(|m| m.status != "interrupted") {
            let (beside, passed) = interrupted_destination(&self.target, &self.owner);
            destination = beside;
            self.replaced = fs::read_to_string(destination.join(MANIFEST)).ok();
            // Why DIR.interrupted was passed over: the error's reason,
            // without its remedy (which is about --out).
            let passed = passed
                .map(|e| {
                    format!(
                        " ({})",
                        e.to_string().split("; ").next().unwrap_or_default()
                    )
                })
                .unwrap_or_default();
            note = Some(format!(
                "interrupted: the partial results are in {}{passed}; {} keeps the earlier complete results",
                destination.display(),
                self.target.display()
            ));
        } else if self.replaced.is_some() || fs::symlink_metadata(&self.target).is_ok() {
            // What is there now must be what was checked: another process
            // may have written the folder meanwhile.
            let now = fs::read_to_string(self.target.join(MANIFEST)).ok();
            if now != self.replaced {
                return Err(concurrent(&self.target));
            }
            check_replaceable(&self.target, &self.owner, self.force).map_err(io::Error::other)?;
        }
        let had_old = fs::symlink_metadata(&destination).is_ok();
        if had_old {
            swap(&self.staging, &destination)?;
        } else {
            rename_new(&self.staging, &destination)?;
        }
        self.committed = true;
        if had_old {
            // The staging path now holds the earlier output.
            if let Some(left) = remove_listed(&self.staging) {
                let kept = format!(
                    "kept {}: it holds files auvtrack did not write ({left})",
                    self.staging.display()
                );
                note = Some(match note {
                    Some(n) => format!("{n}; {kept}"),
                    None => kept,
                });
            }
        }
        Ok(Committed {
            path: destination,
            note,
        })
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed && is_own_staging(&self.staging) {
            // Best effort: nothing half-written stays behind after an error.
            let _ = fs::remove_dir_all(&self.staging);
        }
    }
}

fn concurrent(target: &Path) -> io::Error {
    io::Error::other(format!(
        "another process wrote {} while this one ran; its results are kept and this run's are not written",
        target.display()
    ))
}

/// Where the interrupted results of a re-run into the complete output
/// `target` go: `DIR.interrupted`, replaced by the rules of `force` (never
/// a folder with files auvtrack did not write, a file or a symbolic link);
/// when that cannot be used, the first of `DIR.interrupted-2`, `-3` … that
/// can, and why `DIR.interrupted` could not.
fn interrupted_destination(target: &Path, owner: &Owner) -> (PathBuf, Option<OutputError>) {
    let first = sibling(target, ".interrupted");
    let Err(refused) = check_replaceable(&first, owner, true) else {
        return (first, None);
    };
    let free = (2..)
        .map(|n| sibling(target, &format!(".interrupted-{n}")))
        .find(|p| check_replaceable(p, owner, true).is_ok())
        .expect("a usable DIR.interrupted-N");
    (free, Some(refused))
}

/// `path` with `suffix` appended to its last name.
fn sibling(path: &Path, suffix: &str) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(suffix);
    path.with_file_name(name)
}

/// The marker text of a staging folder of process `pid`: a random nonce
/// that only auvtrack writes, and the process.
fn staging_marker(pid: u32) -> String {
    let nonce = std::collections::hash_map::RandomState::new()
        .build_hasher()
        .finish();
    format!("auvtrack staging folder\npid {pid}\nnonce {nonce:016x}\n")
}

/// A free staging folder path for the folder `name` in `parent`:
/// `.NAME.partial-PID`, or `-2`, `-3` … for further outputs of this process
/// into the same folder at once.
fn free_staging_path(parent: &Path, name: &str) -> PathBuf {
    let pid = std::process::id();
    (1..)
        .map(|n| match n {
            1 => parent.join(format!(".{name}.partial-{pid}")),
            _ => parent.join(format!(".{name}.partial-{pid}-{n}")),
        })
        .find(|p| fs::symlink_metadata(p).is_err())
        .expect("a free staging name")
}

/// The process id of a staging folder name `.NAME.partial-PID[-N]`.
fn staging_pid(dir: &Path) -> Option<u32> {
    let name = dir.file_name()?.to_str()?;
    leading_pid(name.rsplit_once(".partial-")?.1)
}

/// The process id at the start of `PID` or `PID-N`.
fn leading_pid(text: &str) -> Option<u32> {
    text.split('-').next()?.parse().ok()
}

/// Whether `dir` is a staging folder auvtrack made: its marker names the
/// process of the folder's name and carries a nonce.
fn is_own_staging(dir: &Path) -> bool {
    let (Some(pid), Ok(text)) = (
        staging_pid(dir),
        fs::read_to_string(dir.join(STAGING_MARKER)),
    ) else {
        return false;
    };
    let mut lines = text.lines();
    lines.next() == Some("auvtrack staging folder")
        && lines.next() == Some(&format!("pid {pid}"))
        && lines
            .next()
            .and_then(|l| l.strip_prefix("nonce "))
            .is_some_and(|n| n.len() == 16 && n.bytes().all(|b| b.is_ascii_hexdigit()))
}

/// Remove the files of the auvtrack output in `dir` that its manifest
/// lists, then the folders left empty, then `dir`. Returns what is left
/// when `dir` still holds anything.
fn remove_listed(dir: &Path) -> Option<String> {
    let Some(manifest) = RecordedManifest::read(dir) else {
        // An empty folder was replaced; anything else is kept.
        return fs::remove_dir(dir)
            .err()
            .map(|_| "no manifest.json of auvtrack".into());
    };
    for file in &manifest.files {
        if file != MANIFEST && safe_relative(file) {
            let _ = fs::remove_file(dir.join(file));
        }
    }
    let _ = fs::remove_file(dir.join(MANIFEST));
    // Folders the files were in, deepest first; only empty ones go.
    let mut folders: Vec<PathBuf> = manifest
        .files
        .iter()
        .filter(|f| safe_relative(f))
        .flat_map(|f| {
            Path::new(f)
                .ancestors()
                .skip(1)
                .filter(|a| !a.as_os_str().is_empty())
                .map(Path::to_path_buf)
                .collect::<Vec<_>>()
        })
        .collect();
    folders.sort_by_key(|f| std::cmp::Reverse(f.components().count()));
    folders.dedup();
    for folder in folders {
        let _ = fs::remove_dir(dir.join(folder));
    }
    match fs::remove_dir(dir) {
        Ok(()) => None,
        Err(_) => Some(
            folder_entries(dir)
                .map(|e| name_files(&e))
                .unwrap_or_else(|e| e.to_string()),
        ),
    }
}

/// A manifest's file name that stays inside its folder.
fn safe_relative(file: &str) -> bool {
    !file.is_empty()
        && Path::new(file)
            .components()
            .all(|c| matches!(c, Component::Normal(_)))
}

/// Deal with what earlier processes left beside `target` (named `name` in
/// `parent`): remove their marked staging folders, restore an earlier
/// output left aside by a killed swap when the target is missing, and
/// report one kept otherwise. Linux only (liveness from `/proc`); a
/// folder whose process runs (or whose id was reused) is left alone.
fn tidy_leftovers(parent: &Path, name: &str, target: &Path) -> Vec<String> {
    let mut notes = Vec::new();
    if !cfg!(target_os = "linux") {
        return notes;
    }
    let Ok(entries) = fs::read_dir(parent) else {
        return notes;
    };
    let prefix = format!(".{name}.");
    for entry in entries.flatten() {
        let path = entry.path();
        let Some(rest) = entry
            .file_name()
            .to_str()
            .and_then(|n| n.strip_prefix(&prefix))
            .map(str::to_string)
        else {
            continue;
        };
        let Some(pid) = ["partial-", "old-"]
            .iter()
            .find_map(|p| rest.strip_prefix(p))
            .and_then(leading_pid)
        else {
            continue;
        };
        let alive = Path::new("/proc").join(pid.to_string()).exists();
        if alive || !path.is_dir() {
            continue;
        }
        if is_own_staging(&path) {
            let _ = fs::remove_dir_all(&path);
        } else if let Some(manifest) = RecordedManifest::read(&path) {
            if fs::symlink_metadata(target).is_err() && fs::rename(&path, target).is_ok() {
                notes.push(format!(
                    "restored {} from {}, where a stopped process had left it",
                    target.display(),
                    path.display()
                ));
            } else {
                notes.push(format!(
                    "{} holds an earlier output of scenario `{}` that a stopped process left while replacing {}; it was kept: remove it when you no longer need it",
                    path.display(),
                    manifest.scenario,
                    target.display()
                ));
            }
        }
    }
    notes
}

/// Swap the folders `new` and `old` atomically: `old`'s place gets `new`,
/// `new`'s place gets the earlier folder.
#[cfg(target_os = "linux")]
fn swap(new: &Path, old: &Path) -> io::Result<()> {
    use rustix::fs::{CWD, RenameFlags, renameat_with};
    renameat_with(CWD, new, CWD, old, RenameFlags::EXCHANGE).map_err(io::Error::from)
}

/// Swap the folders `new` and `old` with two renames (a kill between them
/// leaves the earlier folder at `.NAME.old-PID`, which the next run restores).
#[cfg(not(target_os = "linux"))]
fn swap(new: &Path, old: &Path) -> io::Result<()> {
    let aside = old.with_file_name(format!(
        ".{}.old-{}",
        old.file_name().unwrap_or_default().to_string_lossy(),
        std::process::id()
    ));
    fs::rename(old, &aside)?;
    if let Err(e) = fs::rename(new, old) {
        let _ = fs::rename(&aside, old);
        return Err(e);
    }
    fs::rename(&aside, new)
}

/// Move `new` to `target`, which must not exist (another process may have
/// created it meanwhile: then nothing is moved).
#[cfg(target_os = "linux")]
fn rename_new(new: &Path, target: &Path) -> io::Result<()> {
    use rustix::fs::{CWD, RenameFlags, renameat_with};
    match renameat_with(CWD, new, CWD, target, RenameFlags::NOREPLACE) {
        Ok(()) => Ok(()),
        Err(rustix::io::Errno::EXIST) => Err(concurrent(target)),
        Err(e) => Err(e.into()),
    }
}

/// Move `new` to `target`, which must not exist.
#[cfg(not(target_os = "linux"))]
fn rename_new(new: &Path, target: &Path) -> io::Result<()> {
    if target.exists() {
        return Err(concurrent(target));
    }
    fs::rename(new, target)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn owner(command: &str, scenario: &str) -> Owner {
        Owner::new(command, scenario, scenario)
    }

    /// Commit an output of `owner` holding `files` (name, text) into `dir`,
    /// with a manifest as the writers make it: files listed and hashed.
    fn write_output(
        dir: &Path,
        owner: &Owner,
        files: &[(&str, &str)],
        interrupted: bool,
    ) -> Committed {
        let out = OutputDir::prepare(dir, owner.clone(), false).unwrap();
        let mut names = Vec::new();
        for (name, text) in files {
            if let Some(parent) = Path::new(name).parent() {
                fs::create_dir_all(out.file("").join(parent)).unwrap();
            }
            out.write(name, text).unwrap();
            names.push(name.to_string());
        }
        names.push(MANIFEST.into());
        let manifest = serde_json::json!({
            "tool": "auvtrack",
            "command": owner.command,
            "scenario": owner.scenario,
            "scenario_origin": owner.origin,
            "status": if interrupted { "interrupted" } else { "finished" },
            "files": names,
            "sha256": hash_files(&out.file(""), &names).unwrap(),
        });
        out.write(MANIFEST, &manifest.to_string()).unwrap();
        out.commit(interrupted).unwrap()
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut n: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        n.sort();
        n
    }

    #[test]
    fn force_never_deletes_a_file_auvtrack_did_not_write() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("thesis");
        fs::create_dir(&dir).unwrap();
        fs::write(dir.join("thesis.tex"), "precious").unwrap();
        for force in [false, true] {
            let e = OutputDir::prepare(&dir, owner("run", "paper"), force).unwrap_err();
            assert!(matches!(e, OutputError::Foreign { .. }), "{e}");
            assert!(e.to_string().contains("thesis.tex"), "{e}");
        }
        assert_eq!(
            fs::read_to_string(dir.join("thesis.tex")).unwrap(),
            "precious"
        );
        assert_eq!(names(tmp.path()), ["thesis"], "no staging folder left");
    }

    #[test]
    fn a_rerun_replaces_its_own_files_and_refuses_a_folder_with_a_users_file() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        let paper = owner("run", "paper");
        write_output(
            &dir,
            &paper,
            &[("adrc.csv", "t\n0\n"), ("figures/a.png", "png")],
            false,
        );
        // Re-run: replaced as a whole, the old files gone.
        write_output(&dir, &paper, &[("smc.csv", "t\n1\n")], false);
        assert_eq!(names(&dir), ["manifest.json", "smc.csv"]);
        assert_eq!(names(tmp.path()), ["out"], "nothing left beside it");
        // A user's note makes the folder untouchable, --force or not.
        fs::write(dir.join("notes.txt"), "mine").unwrap();
        for force in [false, true] {
            let e = OutputDir::prepare(&dir, paper.clone(), force).unwrap_err();
            assert!(
                matches!(&e, OutputError::ForeignFiles { files, .. } if files == &["notes.txt"]),
                "{e}"
            );
        }
        fs::remove_file(dir.join("notes.txt")).unwrap();
        // An empty folder the user made inside counts too.
        fs::create_dir(dir.join("mine")).unwrap();
        let e = OutputDir::prepare(&dir, paper.clone(), true).unwrap_err();
        assert!(e.to_string().contains("`mine/`"), "{e}");
    }

    #[test]
    fn another_command_scenario_source_or_changed_file_needs_force() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        write_output(
            &dir,
            &owner("mc", "paper-mc"),
            &[("runs.csv", "run\n")],
            false,
        );
        let e = OutputDir::prepare(&dir, owner("run", "paper-mc"), false).unwrap_err();
        assert!(matches!(e, OutputError::OtherCommand { .. }), "{e}");
        assert!(e.to_string().contains("auvtrack mc"), "{e}");
        let e = OutputDir::prepare(&dir, owner("mc", "paper"), false).unwrap_err();
        assert!(matches!(e, OutputError::OtherScenario { .. }), "{e}");
        // The same name from another file.
        let file = tmp.path().join("paper-mc.toml");
        fs::write(&file, "").unwrap();
        let other = Owner::new("mc", "paper-mc", file.to_str().unwrap());
        let e = OutputDir::prepare(&dir, other, false).unwrap_err();
        assert!(matches!(e, OutputError::OtherSource { .. }), "{e}");
        assert!(e.to_string().contains("paper-mc.toml"), "{e}");
        // A file changed since auvtrack wrote it.
        fs::write(dir.join("runs.csv"), "run\nedited\n").unwrap();
        let e = OutputDir::prepare(&dir, owner("mc", "paper-mc"), false).unwrap_err();
        assert!(matches!(e, OutputError::Modified { .. }), "{e}");
        assert!(e.to_string().contains("runs.csv"), "{e}");
        // --force lifts these, and only the listed files go.
        write_output_forced(&dir, &owner("run", "paper"));
        assert_eq!(names(&dir), ["manifest.json"]);
    }

    fn write_output_forced(dir: &Path, owner: &Owner) {
        let out = OutputDir::prepare(dir, owner.clone(), true).unwrap();
        let manifest = serde_json::json!({
            "tool": "auvtrack", "command": owner.command, "scenario": owner.scenario,
            "files": [MANIFEST], "sha256": {},
        });
        out.write(MANIFEST, &manifest.to_string()).unwrap();
        out.commit(false).unwrap();
    }

    #[test]
    fn a_hand_written_manifest_does_not_make_a_folder_deletable() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        fs::create_dir(&dir).unwrap();
        fs::write(dir.join("thesis.tex"), "precious").unwrap();
        fs::write(
            dir.join(MANIFEST),
            r#"{"tool": "auvtrack", "command": "run", "scenario": "paper"}"#,
        )
        .unwrap();
        for force in [false, true] {
            let e = OutputDir::prepare(&dir, owner("run", "paper"), force).unwrap_err();
            assert!(e.to_string().contains("thesis.tex"), "{e}");
        }
        // Listing the file without its hash is not enough either.
        fs::write(
            dir.join(MANIFEST),
            r#"{"tool": "auvtrack", "command": "run", "scenario": "paper", "files": ["thesis.tex", "manifest.json"]}"#,
        )
        .unwrap();
        let e = OutputDir::prepare(&dir, owner("run", "paper"), false).unwrap_err();
        assert!(matches!(e, OutputError::Modified { .. }), "{e}");
        assert!(dir.join("thesis.tex").exists());
    }

    #[test]
    fn an_interrupted_rerun_goes_beside_the_complete_results() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        let paper = owner("run", "paper");
        write_output(&dir, &paper, &[("adrc.csv", "complete")], false);
        let c = write_output(&dir, &paper, &[("adrc.csv", "partial")], true);
        assert_eq!(c.path, tmp.path().join("out.interrupted"));
        assert!(
            c.note
                .unwrap()
                .contains("keeps the earlier complete results")
        );
        assert_eq!(
            fs::read_to_string(dir.join("adrc.csv")).unwrap(),
            "complete"
        );
        assert_eq!(
            fs::read_to_string(c.path.join("adrc.csv")).unwrap(),
            "partial"
        );
        // A second interruption replaces the interrupted one, not the complete one.
        let c = write_output(&dir, &paper, &[("adrc.csv", "partial 2")], true);
        assert_eq!(
            fs::read_to_string(c.path.join("adrc.csv")).unwrap(),
            "partial 2"
        );
        // A DIR.interrupted holding a user's file is left alone: the
        // partial results go to the next usable name, which is reused.
        fs::write(c.path.join("notes.txt"), "mine").unwrap();
        for text in ["partial 3", "partial 4"] {
            let c = write_output(&dir, &paper, &[("adrc.csv", text)], true);
            assert_eq!(c.path, tmp.path().join("out.interrupted-2"));
            let note = c.note.unwrap();
            assert!(
                note.contains("out.interrupted-2 (") && note.contains("notes.txt"),
                "{note}"
            );
            assert_eq!(fs::read_to_string(c.path.join("adrc.csv")).unwrap(), text);
        }
        assert_eq!(
            fs::read_to_string(tmp.path().join("out.interrupted/notes.txt")).unwrap(),
            "mine"
        );
        // An interrupted folder itself is replaced in place.
        let fresh = tmp.path().join("fresh");
        write_output(&fresh, &paper, &[("adrc.csv", "partial")], true);
        let c = write_output(&fresh, &paper, &[("adrc.csv", "partial 2")], true);
        assert_eq!(c.path, fresh);
        assert!(c.note.is_none());
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn only_marked_staging_folders_of_dead_processes_are_removed() {
        let tmp = tempfile::tempdir().unwrap();
        let dead = tmp.path().join(".out.partial-4000000000");
        let users = tmp.path().join(".out.partial-4000000001");
        let alive = tmp
            .path()
            .join(format!(".out.partial-{}", std::process::id()));
        let other = tmp.path().join(".other.partial-4000000000");
        for d in [&dead, &users, &other] {
            fs::create_dir(d).unwrap();
            fs::write(d.join("adrc.csv"), "t\n").unwrap();
        }
        fs::write(dead.join(STAGING_MARKER), staging_marker(4_000_000_000)).unwrap();
        fs::write(other.join(STAGING_MARKER), staging_marker(4_000_000_000)).unwrap();
        // A marker naming another process does not count.
        fs::write(users.join(STAGING_MARKER), staging_marker(7)).unwrap();
        let out =
            OutputDir::prepare(&tmp.path().join("out"), owner("run", "paper"), false).unwrap();
        assert!(
            !dead.exists(),
            "no process 4000000000: its marked leftover goes"
        );
        assert!(users.exists(), "a folder without a matching marker stays");
        assert!(other.exists(), "another output's folder stays");
        assert!(alive.exists(), "this process's own staging folder");
        drop(out);
        assert!(!alive.exists(), "an uncommitted output leaves nothing");
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn an_earlier_output_left_aside_is_restored_or_reported_never_deleted() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        let paper = owner("run", "paper");
        write_output(&dir, &paper, &[("adrc.csv", "earlier")], false);
        // A kill between two renames: the target is gone, the output aside.
        let aside = tmp.path().join(".out.old-4000000000");
        fs::rename(&dir, &aside).unwrap();
        let out = OutputDir::prepare(&dir, paper.clone(), false).unwrap();
        assert!(out.notes()[0].contains("restored"), "{:?}", out.notes());
        assert_eq!(fs::read_to_string(dir.join("adrc.csv")).unwrap(), "earlier");
        drop(out);
        // A kill after the swap, before the earlier files were removed:
        // reported and kept.
        let left = tmp.path().join(".out.partial-4000000000");
        write_output(
            &left.with_file_name("copy"),
            &owner("run", "copy"),
            &[("a.csv", "x")],
            false,
        );
        fs::rename(tmp.path().join("copy"), &left).unwrap();
        let out = OutputDir::prepare(&dir, paper, false).unwrap();
        assert!(out.notes()[0].contains("was kept"), "{:?}", out.notes());
        assert!(left.join("a.csv").exists());
    }

    #[test]
    fn a_folder_written_meanwhile_by_another_process_is_not_replaced() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        let paper = owner("run", "paper");
        let slow = OutputDir::prepare(&dir, paper.clone(), false).unwrap();
        write_output(&dir, &paper, &[("adrc.csv", "the other's")], false);
        slow.write(MANIFEST, r#"{"tool": "auvtrack"}"#).unwrap();
        let e = slow.commit(false).unwrap_err();
        assert!(e.to_string().contains("another process wrote"), "{e}");
        assert_eq!(
            fs::read_to_string(dir.join("adrc.csv")).unwrap(),
            "the other's"
        );
    }

    #[test]
    fn names_too_long_for_the_staging_folder_and_non_folder_paths_are_refused() {
        let tmp = tempfile::tempdir().unwrap();
        let long = tmp.path().join("x".repeat(MAX_FOLDER_NAME + 1));
        let e = OutputDir::prepare(&long, owner("run", "x"), true).unwrap_err();
        assert!(matches!(e, OutputError::NameTooLong { .. }), "{e}");
        let fits = tmp.path().join("x".repeat(MAX_FOLDER_NAME));
        write_output(&fits, &owner("run", "x"), &[], true);
        assert!(fits.join(MANIFEST).exists());
        for path in ["", ".", "..", "/", "runs/.."] {
            assert!(
                matches!(
                    OutputDir::prepare(Path::new(path), owner("run", "x"), true),
                    Err(OutputError::NotAFolderName(_))
                ),
                "{path:?}"
            );
        }
    }

    #[cfg(unix)]
    #[test]
    fn a_symlinked_output_folder_is_refused() {
        let tmp = tempfile::tempdir().unwrap();
        let real = tmp.path().join("real");
        fs::create_dir(&real).unwrap();
        std::os::unix::fs::symlink(&real, tmp.path().join("link")).unwrap();
        let e = OutputDir::prepare(&tmp.path().join("link"), owner("run", "x"), true).unwrap_err();
        assert!(matches!(e, OutputError::Symlink(_)), "{e}");
    }
}
