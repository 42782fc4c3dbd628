//! Reading finished output folders: `manifest.json` says what a folder is
//! (a `run` or an `mc` campaign); the rest is read from the files it lists.

use std::path::Path;

use auvtrack_sim::folder::RecordedManifest;
use serde_json::Value;

use super::ReportError;

/// The files of a campaign folder that are not traces of a controller.
const CAMPAIGN_FILES: [&str; 4] = [
    "runs.csv",
    "ratio_traces.csv",
    "envelope.csv",
    "summary.json",
];

/// One output folder, read.
#[derive(Debug)]
pub(crate) struct Folder {
    /// `manifest.json`.
    pub manifest: Value,
    /// `scenario.toml`, verbatim.
    pub scenario_text: String,
    /// `scenario.toml`, parsed.
    pub scenario: toml::Table,
    /// What the folder holds.
    pub content: Content,
}

/// What an output folder holds.
#[derive(Debug)]
pub(crate) enum Content {
    /// `auvtrack run`: one trace and one metrics object per controller.
    Run {
        /// The controllers' traces, in the manifest's order.
        traces: Vec<Trace>,
        /// `metrics.json`.
        metrics: serde_json::Map<String, Value>,
    },
    /// `auvtrack mc`.
    Campaign(Campaign),
}

/// One controller's recorded trace (`<controller>.csv`), column-major.
#[derive(Debug)]
pub(crate) struct Trace {
    /// The controller's name (the file stem).
    pub controller: String,
    /// Column names in file order.
    pub columns: Vec<String>,
    /// `data[c][row]`; empty or unreadable cells are NaN.
    pub data: Vec<Vec<f64>>,
}

impl Trace {
    /// The column named `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .position(|c| c == name)
            .map(|i| self.data[i].as_slice())
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.data.first().map_or(0, Vec::len)
    }
}

/// A campaign's result files.
#[derive(Debug)]
pub(crate) struct Campaign {
    /// `runs.csv`: header and text cells.
    pub runs: Table,
    /// `summary.json`.
    pub summary: Value,
    /// `envelope.csv`.
    pub envelope: Table,
}

/// A CSV file as text cells.
#[derive(Debug)]
pub(crate) struct Table {
    /// Header names.
    pub header: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// Index of the column `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The numeric values of column `c` (NaN where empty or not a number).
    pub fn numbers(&self, c: usize) -> Vec<f64> {
        self.rows
            .iter()
            .map(|r| r.get(c).map_or(f64::NAN, |s| number(s)))
            .collect()
    }
}

fn number(s: &str) -> f64 {
    s.trim().parse().unwrap_or(f64::NAN)
}

fn read_text(path: &Path) -> Result<String, ReportError> {
    std::fs::read_to_string(path).map_err(|source| ReportError::Read {
        path: path.to_path_buf(),
        source,
    })
}

fn parse_error(path: &Path, detail: impl std::fmt::Display) -> ReportError {
    ReportError::Parse {
        path: path.to_path_buf(),
        detail: detail.to_string(),
    }
}

fn read_json(path: &Path) -> Result<Value, ReportError> {
    serde_json::from_str(&read_text(path)?).map_err(|e| parse_error(path, e))
}

fn read_table(path: &Path) -> Result<Table, ReportError> {
    let text = read_text(path)?;
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_reader(text.as_bytes());
    let header = reader
        .headers()
        .map_err(|e| parse_error(path, e))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| parse_error(path, e))?;
        rows.push(record.iter().map(str::to_string).collect());
    }
    Ok(Table { header, rows })
}

/// Most rows of a trace read as recorded; a longer one is read as
/// [`READ_BUCKETS`] buckets of consecutive rows, each as two rows holding
/// every column's minimum and maximum in the order they occur (the time
/// column: the bucket's first and last time), so the memory of a report
/// does not grow with the run's length and every peak keeps its value.
pub(crate) const READ_MAX_ROWS: usize = 200_000;
/// Buckets of a trace longer than [`READ_MAX_ROWS`].
pub(crate) const READ_BUCKETS: usize = 50_000;

fn csv_reader(path: &Path) -> Result<csv::Reader<std::io::BufReader<std::fs::File>>, ReportError> {
    let file = std::fs::File::open(path).map_err(|source| ReportError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(csv::ReaderBuilder::new()
        .flexible(true)
        .from_reader(std::io::BufReader::new(file)))
}

/// Read a per-step CSV as numbers, streaming (see [`READ_MAX_ROWS`]).
fn read_trace(path: &Path, controller: &str) -> Result<Trace, ReportError> {
    let mut reader = csv_reader(path)?;
    let columns: Vec<String> = reader
        .headers()
        .map_err(|e| parse_error(path, e))?
        .iter()
        .map(str::to_string)
        .collect();
    let Some(t) = columns.iter().position(|c| c == "t") else {
        return Err(parse_error(path, "no `t` column: not an auvtrack trace"));
    };
    let mut record = csv::StringRecord::new();
    let mut rows = 0usize;
    while reader
        .read_record(&mut record)
        .map_err(|e| parse_error(path, e))?
    {
        rows += 1;
    }
    let mut reader = csv_reader(path)?;
    reader.headers().map_err(|e| parse_error(path, e))?;
    let width = columns.len();
    let cell = |record: &csv::StringRecord, c: usize| record.get(c).map_or(f64::NAN, number);
    let data = if rows <= READ_MAX_ROWS {
        let mut data = vec![Vec::with_capacity(rows); width];
        while reader
            .read_record(&mut record)
            .map_err(|e| parse_error(path, e))?
        {
            for (c, series) in data.iter_mut().enumerate() {
                series.push(cell(&record, c));
            }
        }
        data
    } else {
        let mut data = vec![Vec::with_capacity(2 * READ_BUCKETS); width];
        let mut bucket = Bucket::new(width);
        let mut index = 0usize;
        let mut b = 0usize;
        while reader
            .read_record(&mut record)
            .map_err(|e| parse_error(path, e))?
        {
            while index >= (b + 1) * rows / READ_BUCKETS {
                bucket.flush(&mut data, t);
                b += 1;
            }
            bucket.add(index, (0..width).map(|c| cell(&record, c)));
            index += 1;
        }
        bucket.flush(&mut data, t);
        data
    };
    Ok(Trace {
        controller: controller.to_string(),
        columns,
        data,
    })
}

/// Per column of one bucket of rows: the first and last value and the
/// finite minimum and maximum with their row indices.
struct Bucket {
    first: Vec<f64>,
    last: Vec<f64>,
    lo: Vec<Option<(usize, f64)>>,
    hi: Vec<Option<(usize, f64)>>,
    empty: bool,
}

impl Bucket {
    fn new(width: usize) -> Self {
        Self {
            first: vec![f64::NAN; width],
            last: vec![f64::NAN; width],
            lo: vec![None; width],
            hi: vec![None; width],
            empty: true,
        }
    }

    fn add(&mut self, index: usize, values: impl Iterator<Item = f64>) {
        for (c, x) in values.enumerate() {
            if self.empty {
                self.first[c] = x;
            }
            self.last[c] = x;
            if x.is_finite() {
                if self.lo[c].is_none_or(|(_, l)| x < l) {
                    self.lo[c] = Some((index, x));
                }
                if self.hi[c].is_none_or(|(_, h)| x > h) {
                    self.hi[c] = Some((index, x));
                }
            }
        }
        self.empty = false;
    }

    /// Append the bucket's two rows to `data` (column `t`: first and last
    /// time) and start an empty one.
    fn flush(&mut self, data: &mut [Vec<f64>], t: usize) {
        if self.empty {
            return;
        }
        for (c, series) in data.iter_mut().enumerate() {
            let pair = if c == t {
                [self.first[c], self.last[c]]
            } else {
                match (self.lo[c], self.hi[c]) {
                    (Some((i, l)), Some((j, h))) if i <= j => [l, h],
                    (Some((_, l)), Some((_, h))) => [h, l],
                    _ => [f64::NAN; 2],
                }
            };
            series.extend(pair);
        }
        *self = Self::new(data.len());
    }
}

/// Read one output folder. A folder without an auvtrack `manifest.json` is
/// [`ReportError::NotOutput`].
pub(crate) fn folder(dir: &Path) -> Result<Folder, ReportError> {
    let not_output = |reason: String| ReportError::NotOutput {
        dir: dir.to_path_buf(),
        reason,
    };
    if !dir.is_dir() {
        return Err(not_output("not a folder".into()));
    }
    let manifest_path = dir.join("manifest.json");
    if !manifest_path.is_file() {
        return Err(not_output("it has no manifest.json".into()));
    }
    let manifest = read_json(&manifest_path)?;
    if manifest.get("tool").and_then(Value::as_str) != Some("auvtrack") {
        return Err(not_output(
            "its manifest.json does not say `\"tool\": \"auvtrack\"`".into(),
        ));
    }
    // The report shows what auvtrack wrote: a listed file that changed
    // since (its SHA-256 is not the manifest's) is refused, as `mc merge`
    // refuses it. A folder from before the hashes (format < 3) is read as
    // it is.
    let recorded: RecordedManifest = serde_json::from_value(manifest.clone()).unwrap_or_default();
    if recorded.sha256.is_some() {
        if let Some((file, why)) = recorded.changed_files(dir).into_iter().next() {
            return Err(not_output(format!(
                "`{file}` {why} (its SHA-256 differs from the manifest's): a report shows only unaltered outputs; re-run the command that wrote the folder"
            )));
        }
    }
    let scenario_path = dir.join("scenario.toml");
    let scenario_text = read_text(&scenario_path)?;
    let scenario: toml::Table = scenario_text
        .parse()
        .map_err(|e| parse_error(&scenario_path, e))?;
    let command = manifest
        .get("command")
        .and_then(Value::as_str)
        .unwrap_or("run");
    let content = if command.starts_with("mc") {
        Content::Campaign(Campaign {
            runs: read_table(&dir.join("runs.csv"))?,
            summary: read_json(&dir.join("summary.json"))?,
            envelope: read_table(&dir.join("envelope.csv"))?,
        })
    } else {
        let metrics = match read_json(&dir.join("metrics.json"))? {
            Value::Object(m) => m,
            _ => {
                return Err(parse_error(
                    &dir.join("metrics.json"),
                    "expected an object of controllers",
                ));
            }
        };
        let mut traces = Vec::new();
        for name in controllers(&manifest) {
            traces.push(read_trace(&dir.join(format!("{name}.csv")), &name)?);
        }
        if traces.is_empty() {
            return Err(not_output("its manifest lists no controller traces".into()));
        }
        Content::Run { traces, metrics }
    };
    Ok(Folder {
        manifest,
        scenario_text,
        scenario,
        content,
    })
}

/// The controllers of a run folder: the `<name>.csv` files the manifest
/// lists (in its order), else the keys of its `runs`.
fn controllers(manifest: &Value) -> Vec<String> {
    let listed: Vec<String> = manifest
        .get("files")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .filter_map(Value::as_str)
        .filter(|f| !f.contains('/') && !CAMPAIGN_FILES.contains(f))
        .filter_map(|f| f.strip_suffix(".csv"))
        .map(str::to_string)
        .collect();
    if !listed.is_empty() {
        return listed;
    }
    manifest
        .get("runs")
        .and_then(Value::as_object)
        .map(|m| m.keys().cloned().collect())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_without_manifest_is_not_an_output() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("notes.txt"), "hello").unwrap();
        let e = folder(dir.path()).unwrap_err();
        assert!(matches!(e, ReportError::NotOutput { .. }), "{e}");
        assert!(e.to_string().contains("no manifest.json"), "{e}");
    }

    #[test]
    fn a_foreign_manifest_is_not_an_output() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("manifest.json"), "{\"tool\": \"other\"}").unwrap();
        let e = folder(dir.path()).unwrap_err();
        assert!(matches!(e, ReportError::NotOutput { .. }), "{e}");
    }

    #[test]
    fn controllers_follow_the_manifest_files() {
        let m: Value = serde_json::json!({
            "files": ["scenario.toml", "metrics.json", "smc.csv", "mine.csv", "figures/x.png"],
            "runs": {"adrc": {}}
        });
        assert_eq!(controllers(&m), ["smc", "mine"]);
        let m: Value = serde_json::json!({"runs": {"adrc": {}, "smc": {}}});
        assert_eq!(controllers(&m), ["adrc", "smc"]);
    }
}

#[cfg(test)]
mod trace_tests {
    use super::*;

    fn write_csv(rows: usize) -> (tempfile::TempDir, std::path::PathBuf) {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("adrc.csv");
        let mut text = String::from("t,x,kb\n");
        for i in 0..rows {
            let t = i as f64 * 0.1;
            // A spike in the middle of the run, a gap (empty cell) at row 7.
            let x = if i == rows / 2 { 1e3 } else { (t * 0.37).sin() };
            let kb = if i == 7 {
                String::new()
            } else {
                format!("{}", 1.0 + t)
            };
            text.push_str(&format!("{t},{x},{kb}\n"));
        }
        std::fs::write(&path, text).unwrap();
        (tmp, path)
    }

    #[test]
    fn a_short_trace_is_read_as_recorded() {
        let (_tmp, path) = write_csv(1000);
        let trace = read_trace(&path, "adrc").unwrap();
        assert_eq!(trace.columns, ["t", "x", "kb"]);
        assert_eq!(trace.data[0].len(), 1000);
        assert_eq!(trace.data[0][3], 0.30000000000000004);
        assert!(trace.data[2][7].is_nan());
        assert_eq!(trace.data[1][500], 1e3);
    }

    #[test]
    fn a_long_trace_is_read_in_bounded_buckets_keeping_every_peak() {
        let rows = READ_MAX_ROWS + 12_345;
        let (_tmp, path) = write_csv(rows);
        let trace = read_trace(&path, "adrc").unwrap();
        assert_eq!(trace.data[0].len(), 2 * READ_BUCKETS);
        let t = &trace.data[0];
        assert_eq!(t[0], 0.0);
        assert_eq!(*t.last().unwrap(), (rows - 1) as f64 * 0.1);
        assert!(t.windows(2).all(|w| w[0] <= w[1]), "times stay in order");
        let max = trace.data[1].iter().copied().fold(f64::MIN, f64::max);
        assert_eq!(max, 1e3, "the spike keeps its value");
        let last_kb = *trace.data[2].last().unwrap();
        assert_eq!(last_kb, 1.0 + (rows - 1) as f64 * 0.1, "the last maximum");
    }
}
