//! Reading finished output folders: `manifest.json` says what a folder is
//! (a `run` or an `mc` campaign); the rest is read from the files it lists.

use std::path::Path;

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

fn read_trace(path: &Path, controller: &str) -> Result<Trace, ReportError> {
    let table = read_table(path)?;
    if table.index("t").is_none() {
        return Err(parse_error(path, "no `t` column: not an auvtrack trace"));
    }
    let data = (0..table.header.len()).map(|c| table.numbers(c)).collect();
    Ok(Trace {
        controller: controller.to_string(),
        columns: table.header,
        data,
    })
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
