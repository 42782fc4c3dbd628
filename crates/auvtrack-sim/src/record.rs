//! Recorders observe the simulation loop (they never steer it), and the
//! output folder that collects what they write.
//!
//! Outputs are written into a hidden staging folder next to the target and
//! moved into place as a whole by [`OutputDir::commit`], so a folder never
//! holds half-written files or a mix of two runs.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Component, Path, PathBuf};

use auvtrack_core::{Sample, State, Telemetry};

pub use crate::simulation::Recorder;
use crate::simulation::{Frame, Layout};

/// Whether sample `k` is one of every `decimation` samples. Decimated
/// recorders also keep the last sample of a run (see [`Recorder::finish`]),
/// so a run that stops early still ends with its final row.
pub fn keep(k: u64, decimation: u32) -> bool {
    k % u64::from(decimation.max(1)) == 0
}

/// Where a CSV column's value comes from in a [`Frame`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Source {
    Time,
    State(usize),
    Reference(usize),
    Applied(usize),
    Commanded(usize),
    Lumped(usize),
    Error(usize),
    Kb,
    Channel(usize),
    Full(usize),
}

impl Source {
    fn value(self, f: &Frame) -> f64 {
        match self {
            Source::Time => f.t,
            Source::State(i) => f.state.to_array()[i],
            Source::Reference(i) => f.reference.p[i],
            Source::Applied(i) => f.applied.to_array()[i],
            Source::Commanded(i) => f.commanded.to_array()[i],
            Source::Lumped(i) => f.lumped[i],
            Source::Error(i) => f.errors.e[i],
            Source::Kb => f.barrier.kb,
            Source::Channel(i) => f.channels[i],
            Source::Full(i) => f.full[i],
        }
    }
}

/// The columns of a run: those of the reference CSVs ([`Sample::COLUMNS`],
/// with the commanded inputs after `tau_r` when `commanded`) that the run
/// has, then the controller's other channels, then the vehicle's states
/// beyond the ten-state projection.
fn columns(layout: &Layout<'_>, commanded: bool) -> Vec<(String, Source)> {
    let mut out: Vec<(String, Source)> = Vec::new();
    let fixed = |name: &str| -> Option<Source> {
        let i3 = |names: [&str; 3]| names.iter().position(|n| *n == name);
        if name == "t" {
            return Some(Source::Time);
        }
        if name == "kb" {
            return Some(Source::Kb);
        }
        if let Some(i) = State::FIELDS.iter().position(|n| *n == name) {
            return Some(Source::State(i));
        }
        if let Some(i) = i3(["xd", "yd", "zd"]) {
            return Some(Source::Reference(i));
        }
        if let Some(i) = i3(["tau_u", "tau_q", "tau_r"]) {
            return Some(Source::Applied(i));
        }
        if let Some(i) = i3(COMMANDED_COLUMNS) {
            return Some(Source::Commanded(i));
        }
        if let Some(i) = i3(["xe", "ye", "ze"]) {
            return Some(Source::Error(i));
        }
        ["Du", "Dv", "Dw", "Dq", "Dr"]
            .iter()
            .position(|n| *n == name)
            .map(Source::Lumped)
    };
    let mut names: Vec<&str> = Sample::COLUMNS.to_vec();
    if commanded {
        for (j, c) in COMMANDED_COLUMNS.iter().enumerate() {
            names.insert(COMMANDED_AFTER + 1 + j, c);
        }
    }
    for name in names {
        let source = fixed(name).or_else(|| {
            layout
                .channels
                .iter()
                .position(|c| c == name)
                .map(Source::Channel)
        });
        if let Some(source) = source {
            out.push((name.to_string(), source));
        }
    }
    for (i, c) in layout.channels.iter().enumerate() {
        if !out.iter().any(|(n, _)| n == c) {
            out.push((c.clone(), Source::Channel(i)));
        }
    }
    for (i, c) in layout.state.iter().enumerate() {
        if !State::FIELDS.contains(&c.as_str()) {
            out.push((c.clone(), Source::Full(i)));
        }
    }
    out
}

/// Writes the columns of the reference CSVs ([`Sample::COLUMNS`]; for
/// another controller or vehicle, see [`Recorder::start`]) at full
/// precision (shortest round-trip decimal, e.g. `150.0`,
/// `-0.19739555984988078`, `2.4e-5`), one row every `decimation` samples.
pub struct CsvRecorder {
    writer: csv::Writer<BufWriter<File>>,
    decimation: u32,
    commanded: bool,
    sources: Vec<Source>,
    field: ryu::Buffer,
}

/// Columns of the commanded inputs, written right after the applied
/// `tau_r` when actuators are modelled (docs/model.md §17).
pub const COMMANDED_COLUMNS: [&str; 3] = ["tau_u_cmd", "tau_q_cmd", "tau_r_cmd"];
/// Index in [`Sample::COLUMNS`] after which [`COMMANDED_COLUMNS`] go.
const COMMANDED_AFTER: usize = 18;

impl CsvRecorder {
    /// Create the file; the header is written when the run starts.
    pub fn create(path: &Path, decimation: u32) -> io::Result<Self> {
        Self::create_with(path, decimation, false)
    }

    /// The recorder for a run of `scenario`: its decimation, plus the
    /// commanded-input columns when the scenario models actuators.
    pub fn for_scenario(path: &Path, scenario: &crate::Scenario) -> io::Result<Self> {
        Self::create_with(
            path,
            scenario.simulation.decimation,
            !scenario.actuators.is_ideal(),
        )
    }

    fn create_with(path: &Path, decimation: u32, commanded: bool) -> io::Result<Self> {
        let file = File::create(path)?;
        let writer = csv::Writer::from_writer(BufWriter::with_capacity(1 << 16, file));
        Ok(Self {
            writer,
            decimation,
            commanded,
            sources: Vec::new(),
            field: ryu::Buffer::new(),
        })
    }

    /// Flush buffered rows to disk.
    pub fn flush(&mut self) -> io::Result<()> {
        self.writer.flush()
    }

    fn write_row(&mut self, frame: &Frame) -> io::Result<()> {
        for source in &self.sources {
            // ryu: the shortest decimal that reads back to the same f64, about
            // ten times faster than `Display` (which dominated a run's cost).
            self.writer
                .write_field(self.field.format(source.value(frame)))?;
        }
        self.writer.write_record(None::<&[u8]>)?;
        Ok(())
    }
}

impl Recorder for CsvRecorder {
    fn start(&mut self, layout: &Layout<'_>) -> io::Result<()> {
        let columns = columns(layout, self.commanded);
        self.writer
            .write_record(columns.iter().map(|(name, _)| name.as_str()))?;
        self.sources = columns.into_iter().map(|(_, s)| s).collect();
        Ok(())
    }

    fn record(&mut self, frame: &Frame) -> io::Result<()> {
        if keep(frame.k, self.decimation) {
            self.write_row(frame)?;
        }
        Ok(())
    }

    fn finish(&mut self, last: Option<&Frame>) -> io::Result<()> {
        if let Some(f) = last.filter(|f| !keep(f.k, self.decimation)) {
            self.write_row(f)?;
        }
        self.flush()
    }
}

/// Keeps decimated samples of a backstepping run in memory for the figures,
/// as typed [`Sample`]s (read from the controller's channels named in
/// [`Telemetry::CHANNELS`]; a channel the controller lacks reads NaN).
#[derive(Clone, Debug, Default)]
pub struct TraceRecorder {
    decimation: u32,
    /// Index of each of [`Telemetry::CHANNELS`] among the run's channels.
    channels: Vec<Option<usize>>,
    /// The kept samples.
    pub samples: Vec<Sample>,
}

impl TraceRecorder {
    /// Keep one sample every `decimation`, with room for `expected` samples.
    pub fn new(decimation: u32, expected: usize) -> Self {
        Self {
            decimation,
            channels: Vec::new(),
            samples: Vec::with_capacity(expected),
        }
    }

    fn sample(&self, f: &Frame) -> Sample {
        let values: [f64; 20] = core::array::from_fn(|i| {
            self.channels
                .get(i)
                .copied()
                .flatten()
                .map_or(f64::NAN, |j| f.channels[j])
        });
        Sample {
            k: f.k,
            t: f.t,
            state: f.state,
            reference: f.reference,
            applied: f.applied,
            lumped: f.lumped,
            telemetry: Telemetry::from_channels(
                &values,
                &f.state,
                f.commanded,
                f.desired,
                f.errors,
                f.barrier,
            ),
        }
    }
}

impl Recorder for TraceRecorder {
    fn start(&mut self, layout: &Layout<'_>) -> io::Result<()> {
        self.channels = Telemetry::CHANNELS
            .iter()
            .map(|name| layout.channels.iter().position(|c| c == name))
            .collect();
        Ok(())
    }

    fn record(&mut self, frame: &Frame) -> io::Result<()> {
        if keep(frame.k, self.decimation) {
            let sample = self.sample(frame);
            self.samples.push(sample);
        }
        Ok(())
    }

    fn finish(&mut self, last: Option<&Frame>) -> io::Result<()> {
        if let Some(f) = last.filter(|f| !keep(f.k, self.decimation)) {
            let sample = self.sample(f);
            self.samples.push(sample);
        }
        Ok(())
    }
}

/// Why an output folder cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The folder holds files that are not an earlier auvtrack run.
    #[error("{}: the folder exists and holds files that are not an auvtrack run; choose another --out or pass --force to replace it", .0.display())]
    Foreign(PathBuf),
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
    /// The path exists but is not a folder.
    #[error("{}: exists and is not a folder", .0.display())]
    NotADirectory(PathBuf),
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
    /// The folder (or its parent) cannot be written.
    #[error("{}: cannot write the output folder: {source}", path.display())]
    Unwritable {
        /// The path.
        path: PathBuf,
        /// The I/O error.
        source: io::Error,
    },
}

/// Name of the file that marks a folder as an auvtrack run.
pub const MANIFEST: &str = "manifest.json";

/// SHA-256 of `text` as lowercase hex: the `scenario_sha256` of manifests.
pub fn sha256_hex(text: &str) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Remove the staging folders `.NAME.partial-PID` in `parent` left by
/// processes that no longer run (killed, or stopped by a second interrupt).
/// Liveness is read from `/proc`, so this is done on Linux only; a folder
/// whose PID is alive again (reused) is left alone, which errs on the safe
/// side. Failures are ignored: the folders are hidden leftovers, and the run
/// does not depend on them.
fn remove_abandoned_staging(parent: &Path, name: &str) {
    if !cfg!(target_os = "linux") {
        return;
    }
    let prefix = format!(".{name}.partial-");
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(pid) = file_name
            .to_str()
            .and_then(|n| n.strip_prefix(&prefix))
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        let alive = Path::new("/proc").join(pid.to_string()).exists();
        if !alive && entry.path().is_dir() {
            let _ = fs::remove_dir_all(entry.path());
        }
    }
}

/// An output folder being written: files go to a staging folder until
/// [`OutputDir::commit`] moves it into place. Dropped without a commit (an
/// error while writing), it removes the staging folder.
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    committed: bool,
}

impl OutputDir {
    /// Check that `target` may be (re)placed and create the staging folder.
    /// A folder holding an earlier auvtrack run (a manifest written by
    /// auvtrack) is replaced; any other non-empty folder is refused unless
    /// `force`. Fails before any simulation when the place is unwritable.
    ///
    /// Refused whatever `force` says: a path that does not end in a folder
    /// name (empty, `.`, `..`, `/`), a folder holding the current directory,
    /// and a path through a file.
    pub fn prepare(target: &Path, force: bool) -> Result<Self, OutputError> {
        if !matches!(target.components().next_back(), Some(Component::Normal(_))) {
            return Err(OutputError::NotAFolderName(target.to_path_buf()));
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
        if target.exists() {
            if !target.is_dir() {
                return Err(OutputError::NotADirectory(target.to_path_buf()));
            }
            if !force && !is_auvtrack_run(target) && !is_empty_dir(target) {
                return Err(OutputError::Foreign(target.to_path_buf()));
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
        let name = target
            .file_name()
            .map_or_else(|| "run".into(), |n| n.to_string_lossy().into_owned());
        remove_abandoned_staging(&parent, &name);
        let staging = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if staging.exists() {
            fs::remove_dir_all(&staging).map_err(unwritable)?;
        }
        fs::create_dir_all(&staging).map_err(unwritable)?;
        // Probe: a folder that exists but refuses files fails here, not after the run.
        let probe = staging.join(".probe");
        File::create(&probe)
            .and_then(|_| fs::remove_file(&probe))
            .map_err(unwritable)?;
        Ok(Self {
            target: target.to_path_buf(),
            staging,
            committed: false,
        })
    }

    /// [`Self::prepare`] for the outputs of the scenario named `scenario`:
    /// a folder holding a run of a scenario with another name is refused
    /// unless `force` (a run of the same name is replaced, as by
    /// [`Self::prepare`]).
    pub fn prepare_for(target: &Path, scenario: &str, force: bool) -> Result<Self, OutputError> {
        if let Some(found) = recorded_scenario(target).filter(|f| !force && f != scenario) {
            return Err(OutputError::OtherScenario {
                path: target.to_path_buf(),
                scenario: scenario.to_string(),
                found,
            });
        }
        Self::prepare(target, force)
    }

    /// Path of `name` inside the staging folder.
    pub fn file(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// Where the outputs will be once committed.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Write `text` to `name` in the staging folder.
    pub fn write(&self, name: &str, text: &str) -> io::Result<()> {
        let mut f = BufWriter::new(File::create(self.file(name))?);
        f.write_all(text.as_bytes())?;
        f.flush()
    }

    /// Replace the target by the staging folder. An earlier folder is first
    /// renamed aside and removed only once the new one is in place, so the
    /// target never holds a mix, and a failure leaves the old one.
    pub fn commit(mut self) -> io::Result<PathBuf> {
        let aside = self.target.with_file_name(format!(
            ".{}.old-{}",
            self.target
                .file_name()
                .map_or_else(|| "run".into(), |n| n.to_string_lossy()),
            std::process::id()
        ));
        let had_old = fs::symlink_metadata(&self.target).is_ok();
        if had_old {
            if aside.exists() {
                // Left by an earlier process with this id that died mid-commit.
                fs::remove_dir_all(&aside)?;
            }
            fs::rename(&self.target, &aside)?;
        }
        if let Err(e) = fs::rename(&self.staging, &self.target) {
            if had_old {
                // Put the earlier outputs back; the error is what counts.
                let _ = fs::rename(&aside, &self.target);
            }
            return Err(e);
        }
        self.committed = true;
        if had_old {
            // Symlinks are removed, not followed.
            fs::remove_dir_all(&aside).or_else(|_| fs::remove_file(&aside))?;
        }
        Ok(self.target.clone())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            // Best effort: nothing half-written stays behind after an error.
            let _ = fs::remove_dir_all(&self.staging);
        }
    }
}

fn is_empty_dir(dir: &Path) -> bool {
    fs::read_dir(dir)
        .map(|mut it| it.next().is_none())
        .unwrap_or(false)
}

fn is_auvtrack_run(dir: &Path) -> bool {
    fs::read_to_string(dir.join(MANIFEST))
        .ok()
        .and_then(|text| serde_json::from_str::<serde_json::Value>(&text).ok())
        .is_some_and(|v| v.get("tool").and_then(|t| t.as_str()) == Some("auvtrack"))
}

/// The `scenario` named in the manifest of the auvtrack run in `dir`, if
/// it holds one.
fn recorded_scenario(dir: &Path) -> Option<String> {
    let text = fs::read_to_string(dir.join(MANIFEST)).ok()?;
    let manifest: serde_json::Value = serde_json::from_str(&text).ok()?;
    (manifest.get("tool")?.as_str()? == "auvtrack")
        .then(|| manifest.get("scenario")?.as_str().map(str::to_string))
        .flatten()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_every_nth_and_the_last() {
        let mut trace = TraceRecorder::new(10, 4);
        let mut frame = Frame::default();
        for k in 0..=23 {
            frame.k = k;
            trace.record(&frame).unwrap();
        }
        trace.finish(Some(&frame)).unwrap();
        let kept: Vec<u64> = trace.samples.iter().map(|s| s.k).collect();
        assert_eq!(kept, vec![0, 10, 20, 23]);
    }

    #[test]
    fn foreign_folder_is_refused_and_a_run_is_replaced() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        fs::create_dir(&dir).unwrap();
        fs::write(dir.join("thesis.tex"), "precious").unwrap();
        assert!(matches!(
            OutputDir::prepare(&dir, false),
            Err(OutputError::Foreign(_))
        ));
        assert!(dir.join("thesis.tex").exists(), "nothing was touched");

        let out = OutputDir::prepare(&dir, true).unwrap();
        out.write(MANIFEST, r#"{"tool": "auvtrack"}"#).unwrap();
        out.write("adrc.csv", "t\n0\n").unwrap();
        out.commit().unwrap();
        assert!(!dir.join("thesis.tex").exists() && dir.join("adrc.csv").exists());

        // An earlier run is replaced as a whole, without --force.
        let out = OutputDir::prepare(&dir, false).unwrap();
        out.write(MANIFEST, r#"{"tool": "auvtrack"}"#).unwrap();
        out.commit().unwrap();
        assert!(
            !dir.join("adrc.csv").exists(),
            "old outputs do not mix with new ones"
        );
        let leftovers: Vec<_> = fs::read_dir(tmp.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(leftovers.len(), 1, "no staging folder left: {leftovers:?}");
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn staging_folders_of_dead_processes_are_removed() {
        let tmp = tempfile::tempdir().unwrap();
        let dead = tmp.path().join(".out.partial-4000000000");
        let alive = tmp.path().join(".out.partial-1");
        let other = tmp.path().join(".other.partial-4000000000");
        for d in [&dead, &alive, &other] {
            fs::create_dir(d).unwrap();
            fs::write(d.join("adrc.csv"), "t\n").unwrap();
        }
        let out = OutputDir::prepare(&tmp.path().join("out"), false).unwrap();
        assert!(!dead.exists(), "no process 4000000000: its leftover goes");
        assert!(alive.exists(), "process 1 runs: its folder stays");
        assert!(other.exists(), "another output's folder stays");
        out.write(MANIFEST, r#"{"tool": "auvtrack"}"#).unwrap();
        out.commit().unwrap();
    }

    #[test]
    fn an_abandoned_output_leaves_nothing_and_keeps_the_earlier_run() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        let out = OutputDir::prepare(&dir, false).unwrap();
        out.write(MANIFEST, r#"{"tool": "auvtrack"}"#).unwrap();
        out.write("first.csv", "t\n0\n").unwrap();
        out.commit().unwrap();
        {
            // A run whose writing fails: the output is dropped uncommitted.
            let out = OutputDir::prepare(&dir, false).unwrap();
            out.write("second.csv", "t\n").unwrap();
        }
        assert!(dir.join("first.csv").exists() && !dir.join("second.csv").exists());
        let names: Vec<_> = fs::read_dir(tmp.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("out")]);
    }

    #[test]
    fn paths_that_name_no_folder_are_refused_even_with_force() {
        for path in ["", ".", "..", "/", "runs/.."] {
            assert!(
                matches!(
                    OutputDir::prepare(Path::new(path), true),
                    Err(OutputError::NotAFolderName(_))
                ),
                "{path:?}"
            );
        }
    }
}
