//! Recorders observe the simulation loop (they never steer it), and the
//! output folder that collects what they write.
//!
//! Outputs are written into a hidden staging folder next to the target and
//! moved into place as a whole by [`OutputDir::commit`], so a folder never
//! holds half-written files or a mix of two runs.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use auvtrack_core::integrate::Sample;

/// An observer of every sample of a run.
pub trait Recorder {
    /// Called for every sample k of the run, in order.
    fn record(&mut self, sample: &Sample) -> io::Result<()>;

    /// Called once when the run ends (finished or stopped early) with its
    /// last recorded sample, if any: flush, and complete decimated series.
    fn finish(&mut self, _last: Option<&Sample>) -> io::Result<()> {
        Ok(())
    }
}

/// Whether sample `k` is one of every `decimation` samples. Decimated
/// recorders also keep the last sample of a run (see [`Recorder::finish`]),
/// so a run that stops early still ends with its final row.
pub fn keep(k: u64, decimation: u32) -> bool {
    k % u64::from(decimation.max(1)) == 0
}

/// Writes the columns of spec O ([`Sample::COLUMNS`]) at full precision
/// (shortest round-trip decimal), one row every `decimation` samples.
pub struct CsvRecorder {
    writer: csv::Writer<BufWriter<File>>,
    decimation: u32,
    field: String,
}

impl CsvRecorder {
    /// Create the file and write the header.
    pub fn create(path: &Path, decimation: u32) -> io::Result<Self> {
        let file = File::create(path)?;
        let mut writer = csv::Writer::from_writer(BufWriter::with_capacity(1 << 16, file));
        writer.write_record(Sample::COLUMNS)?;
        Ok(Self {
            writer,
            decimation,
            field: String::with_capacity(32),
        })
    }

    /// Flush buffered rows to disk.
    pub fn flush(&mut self) -> io::Result<()> {
        self.writer.flush()
    }

    fn write_row(&mut self, sample: &Sample) -> io::Result<()> {
        use std::fmt::Write as _;
        for value in sample.row() {
            self.field.clear();
            write!(self.field, "{value}").expect("writing to a String cannot fail");
            self.writer.write_field(&self.field)?;
        }
        self.writer.write_record(None::<&[u8]>)?;
        Ok(())
    }
}

impl Recorder for CsvRecorder {
    fn record(&mut self, sample: &Sample) -> io::Result<()> {
        if keep(sample.k, self.decimation) {
            self.write_row(sample)?;
        }
        Ok(())
    }

    fn finish(&mut self, last: Option<&Sample>) -> io::Result<()> {
        if let Some(s) = last.filter(|s| !keep(s.k, self.decimation)) {
            self.write_row(s)?;
        }
        self.flush()
    }
}

/// Keeps decimated samples in memory for the figures.
#[derive(Clone, Debug, Default)]
pub struct TraceRecorder {
    decimation: u32,
    /// The kept samples.
    pub samples: Vec<Sample>,
}

impl TraceRecorder {
    /// Keep one sample every `decimation`, with room for `expected` samples.
    pub fn new(decimation: u32, expected: usize) -> Self {
        Self {
            decimation,
            samples: Vec::with_capacity(expected),
        }
    }
}

impl Recorder for TraceRecorder {
    fn record(&mut self, sample: &Sample) -> io::Result<()> {
        if keep(sample.k, self.decimation) {
            self.samples.push(*sample);
        }
        Ok(())
    }

    fn finish(&mut self, last: Option<&Sample>) -> io::Result<()> {
        if let Some(s) = last.filter(|s| !keep(s.k, self.decimation)) {
            self.samples.push(*s);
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
    /// The path exists but is not a folder.
    #[error("{}: exists and is not a folder", .0.display())]
    NotADirectory(PathBuf),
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

/// An output folder being written: files go to a staging folder until
/// [`OutputDir::commit`] moves it into place.
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
}

impl OutputDir {
    /// Check that `target` may be (re)placed and create the staging folder.
    /// A folder holding an earlier auvtrack run (a manifest written by
    /// auvtrack) is replaced; any other non-empty folder is refused unless
    /// `force`. Fails before any simulation when the place is unwritable.
    pub fn prepare(target: &Path, force: bool) -> Result<Self, OutputError> {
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
        })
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

    /// Replace the target by the staging folder.
    pub fn commit(self) -> io::Result<PathBuf> {
        if self.target.exists() {
            fs::remove_dir_all(&self.target)?;
        }
        fs::rename(&self.staging, &self.target)?;
        Ok(self.target)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_every_nth_and_the_last() {
        let mut trace = TraceRecorder::new(10, 4);
        let mut sample = Sample::default();
        for k in 0..=23 {
            sample.k = k;
            trace.record(&sample).unwrap();
        }
        trace.finish(Some(&sample)).unwrap();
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
}
