//! The files of a campaign's results and the merge of shard outputs.
//!
//! | file | content |
//! |---|---|
//! | `runs.csv` | one row per run and controller, by run index: `run, controller`, the drawn values (one column per key path, draw order), every metric ([`crate::Metrics::entries`] order), `end, end_time, detail` |
//! | `ratio_traces.csv` | one row per run and controller: |e|/kb at t = 0, 1, 2 … s (columns named by t), empty after the run ended — what `mc merge` needs to rebuild the envelope exactly |
//! | `envelope.csv` | per time: for each controller the runs that reached it, p5, median and p95 of |e|/kb |
//! | `summary.json` | [`Summary`] |
//! | `traces/run-<i>/` | for the runs kept with `--keep-traces`: the drawn `scenario.toml` (re-runnable with `auvtrack run`) and the per-step `adrc.csv`, `smc.csv` |
//!
//! Numbers are written in the shortest form that reads back to the same
//! `f64` (NaN as an empty field, flags as `true`/`false`), so merging shard
//! files reproduces the unsharded run's values bit for bit, and with them
//! every statistic.

use std::collections::BTreeMap;
use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use super::stats::metric_columns;
use super::{
    Campaign, CampaignId, ControllerRecord, Entrant, RunRecord, Shard, Summary, trace_folder,
};
use crate::folder::{MANIFEST, RecordedManifest, sha256_hex};
use crate::metrics::MetricValue;
use crate::runner::EndReason;
use crate::scenario::Scenario;

use super::stats::Envelope;

/// Per-run results.
pub const RUNS_CSV: &str = "runs.csv";
/// Per-run |e|/kb(t) at the envelope times.
pub const RATIO_TRACES_CSV: &str = "ratio_traces.csv";
/// The p5–median–p95 envelope of |e|/kb(t).
pub const ENVELOPE_CSV: &str = "envelope.csv";
/// The campaign statistics.
pub const SUMMARY_JSON: &str = "summary.json";
/// Folder of the kept per-step traces.
pub const TRACES_DIR: &str = "traces";

/// The trailing columns of `runs.csv` after the metrics.
const END_COLUMNS: [&str; 3] = ["end", "end_time", "detail"];

fn number(x: f64) -> String {
    if x.is_nan() {
        String::new()
    } else {
        x.to_string()
    }
}

fn metric_text(value: &MetricValue) -> String {
    match *value {
        MetricValue::Number(x) => number(x),
        MetricValue::Flag(b) => b.map_or_else(String::new, |b| b.to_string()),
        MetricValue::Time(t) => t.map_or_else(String::new, number),
    }
}

fn csv_writer(path: &Path) -> io::Result<csv::Writer<BufWriter<fs::File>>> {
    Ok(csv::Writer::from_writer(BufWriter::with_capacity(
        1 << 16,
        fs::File::create(path)?,
    )))
}

fn write_runs(path: &Path, keys: &[String], records: &[RunRecord]) -> io::Result<()> {
    let mut w = csv_writer(path)?;
    let columns = metric_columns();
    let mut header: Vec<String> = vec!["run".into(), "controller".into()];
    header.extend(keys.iter().cloned());
    header.extend(columns.iter().map(|(n, _)| (*n).to_string()));
    header.extend(END_COLUMNS.iter().map(|c| (*c).to_string()));
    w.write_record(&header)?;
    for r in records {
        for c in &r.controllers {
            let mut row = vec![r.run.to_string(), c.controller.name().to_string()];
            row.extend(r.values.iter().map(|v| number(*v)));
            row.extend(c.metrics.iter().map(metric_text));
            row.push(c.end.as_str().to_string());
            row.push(number(c.end_time));
            row.push(c.detail.clone());
            w.write_record(&row)?;
        }
    }
    w.flush()
}

fn write_ratio_traces(path: &Path, times: &[f64], records: &[RunRecord]) -> io::Result<()> {
    let mut w = csv_writer(path)?;
    let mut header = vec!["run".to_string(), "controller".to_string()];
    header.extend(times.iter().map(|t| t.to_string()));
    w.write_record(&header)?;
    for r in records {
        for c in &r.controllers {
            let mut row = vec![r.run.to_string(), c.controller.name().to_string()];
            row.extend(
                (0..times.len()).map(|j| c.ratio.get(j).map_or_else(String::new, |v| number(*v))),
            );
            w.write_record(&row)?;
        }
    }
    w.flush()
}

fn write_envelope(path: &Path, envelope: &Envelope) -> io::Result<()> {
    let mut w = csv_writer(path)?;
    let mut header = vec!["t".to_string()];
    for (entrant, _) in &envelope.controllers {
        for q in ["n", "p5", "median", "p95"] {
            header.push(format!("{}_{q}", entrant.name()));
        }
    }
    w.write_record(&header)?;
    for (j, t) in envelope.t.iter().enumerate() {
        let mut row = vec![number(*t)];
        for (_, points) in &envelope.controllers {
            let p = points[j];
            row.extend([
                p.n.to_string(),
                number(p.p5),
                number(p.median),
                number(p.p95),
            ]);
        }
        w.write_record(&row)?;
    }
    w.flush()
}

/// Write `runs.csv`, `ratio_traces.csv`, `envelope.csv` and `summary.json`
/// of `records` (in run order) into `dir`; returns the summary and the
/// envelope for figures and printing.
pub fn write_results(
    dir: &Path,
    campaign: &Campaign,
    id: &CampaignId,
    records: &[RunRecord],
) -> io::Result<(Summary, Envelope)> {
    let times = campaign.envelope_times();
    write_runs(&dir.join(RUNS_CSV), &campaign.keys(), records)?;
    write_ratio_traces(&dir.join(RATIO_TRACES_CSV), &times, records)?;
    let envelope = Envelope::compute(times, campaign.lineup(), records);
    write_envelope(&dir.join(ENVELOPE_CSV), &envelope)?;
    let summary = Summary::compute(campaign, id, records);
    let mut f = BufWriter::new(fs::File::create(dir.join(SUMMARY_JSON))?);
    serde_json::to_writer_pretty(&mut f, &summary)?;
    f.write_all(b"\n")?;
    f.flush()?;
    Ok((summary, envelope))
}

/// Why shard outputs cannot be merged.
#[derive(Debug, thiserror::Error)]
#[error("{}{message}", path.as_ref().map(|p| format!("{}: ", p.display())).unwrap_or_default())]
pub struct MergeError {
    /// The file or folder concerned, if one.
    pub path: Option<PathBuf>,
    /// What is wrong.
    pub message: String,
}

impl MergeError {
    fn at(path: &Path, message: impl Into<String>) -> Self {
        Self {
            path: Some(path.to_path_buf()),
            message: message.into(),
        }
    }
}

/// Shard outputs combined: the same records (and kept traces) an
/// unsharded run of the campaign produces.
#[derive(Debug)]
pub struct Merged {
    /// The resolved scenario TOML the shards share.
    pub scenario_toml: String,
    /// That scenario.
    pub scenario: Scenario,
    /// Its campaign.
    pub campaign: Campaign,
    /// The campaign (shard `1/1`).
    pub id: CampaignId,
    /// Every run, by index.
    pub records: Vec<RunRecord>,
    /// Kept per-step trace folders: (run, folder in a shard output).
    pub traces: Vec<(u64, PathBuf)>,
}

fn read_text(path: &Path) -> Result<String, MergeError> {
    fs::read_to_string(path).map_err(|e| MergeError::at(path, format!("cannot read: {e}")))
}

fn parse_f64(path: &Path, line: u64, text: &str) -> Result<f64, MergeError> {
    if text.is_empty() {
        return Ok(f64::NAN);
    }
    text.parse()
        .map_err(|_| MergeError::at(path, format!("line {line}: `{text}` is not a number")))
}

fn parse_run(path: &Path, line: u64, text: &str) -> Result<u64, MergeError> {
    text.parse()
        .map_err(|_| MergeError::at(path, format!("line {line}: `{text}` is not a run index")))
}

fn parse_entrant(path: &Path, line: u64, text: &str) -> Result<Entrant, MergeError> {
    Entrant::parse(text).map_err(|e| MergeError::at(path, format!("line {line}: {e}")))
}

/// A CSV file's header and its rows with their line numbers.
type CsvTable = (Vec<String>, Vec<(u64, csv::StringRecord)>);

fn csv_rows(path: &Path) -> Result<CsvTable, MergeError> {
    let mut reader = csv::Reader::from_path(path)
        .map_err(|e| MergeError::at(path, format!("cannot read: {e}")))?;
    let header = reader
        .headers()
        .map_err(|e| MergeError::at(path, e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for (i, row) in reader.records().enumerate() {
        let row = row.map_err(|e| MergeError::at(path, e.to_string()))?;
        rows.push((i as u64 + 2, row));
    }
    Ok((header, rows))
}

/// Read `runs.csv` and `ratio_traces.csv` of one results folder whose
/// parameters are `keys`.
/// Every file a shard's manifest lists must hold what auvtrack wrote:
/// its SHA-256 is recorded in the manifest.
fn verify_files(dir: &Path, manifest: &serde_json::Value) -> Result<(), MergeError> {
    let recorded: RecordedManifest = serde_json::from_value(manifest.clone()).unwrap_or_default();
    let manifest_path = dir.join(MANIFEST);
    if recorded.sha256.is_none() {
        return Err(MergeError::at(
            &manifest_path,
            "records no SHA-256 of its files (written by an auvtrack before output format 3), so its results cannot be verified: re-run this shard",
        ));
    }
    if let Some((file, why)) = recorded.changed_files(dir).into_iter().next() {
        return Err(MergeError::at(
            &dir.join(&file),
            format!("{why} (its SHA-256 differs from the manifest's): only unaltered shards merge"),
        ));
    }
    for file in [RUNS_CSV, RATIO_TRACES_CSV, "scenario.toml"] {
        if !recorded.files.iter().any(|f| f == file) {
            return Err(MergeError::at(
                &manifest_path,
                format!("does not list `{file}`: not the output of `auvtrack mc`"),
            ));
        }
    }
    Ok(())
}

fn read_records(dir: &Path, keys: &[String]) -> Result<Vec<RunRecord>, MergeError> {
    let path = dir.join(RUNS_CSV);
    let (header, rows) = csv_rows(&path)?;
    let columns = metric_columns();
    let mut expected: Vec<String> = vec!["run".into(), "controller".into()];
    expected.extend(keys.iter().cloned());
    expected.extend(columns.iter().map(|(n, _)| (*n).to_string()));
    expected.extend(END_COLUMNS.iter().map(|c| (*c).to_string()));
    if header != expected {
        return Err(MergeError::at(
            &path,
            "the header does not match the scenario's parameters and metrics (written by another auvtrack version?)",
        ));
    }
    let mut records: Vec<RunRecord> = Vec::new();
    for (line, row) in rows {
        let field = |i: usize| row.get(i).unwrap_or("");
        let run = parse_run(&path, line, field(0))?;
        let controller = parse_entrant(&path, line, field(1))?;
        let values = (0..keys.len())
            .map(|i| parse_f64(&path, line, field(2 + i)))
            .collect::<Result<Vec<_>, _>>()?;
        let base = 2 + keys.len();
        let metrics = columns
            .iter()
            .enumerate()
            .map(|(m, (name, kind))| {
                let text = field(base + m);
                Ok(match kind {
                    MetricValue::Number(_) => MetricValue::Number(parse_f64(&path, line, text)?),
                    MetricValue::Flag(_) => MetricValue::Flag(match text {
                        "true" => Some(true),
                        "false" => Some(false),
                        "" => None,
                        _ => {
                            return Err(MergeError::at(
                                &path,
                                format!("line {line}: `{name}` = `{text}` is not true/false"),
                            ));
                        }
                    }),
                    MetricValue::Time(_) => {
                        let t = parse_f64(&path, line, text)?;
                        MetricValue::Time((!t.is_nan()).then_some(t))
                    }
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let tail = base + columns.len();
        let end: EndReason =
            serde_json::from_value(serde_json::Value::String(field(tail).to_string())).map_err(
                |_| MergeError::at(&path, format!("line {line}: unknown end `{}`", field(tail))),
            )?;
        if end == EndReason::Finished {
            // The writer spells a missing value as an empty field; a
            // finished run's metrics are never NaN or infinite.
            for (m, (name, _)) in columns.iter().enumerate() {
                let text = field(base + m);
                if !text.is_empty()
                    && !text.parse::<f64>().is_ok_and(f64::is_finite)
                    && text != "true"
                    && text != "false"
                {
                    return Err(MergeError::at(
                        &path,
                        format!("line {line}: `{name}` = `{text}` is not finite in a finished run"),
                    ));
                }
            }
        }
        let record = ControllerRecord {
            controller,
            end,
            detail: field(tail + 2).to_string(),
            end_time: parse_f64(&path, line, field(tail + 1))?,
            metrics,
            ratio: Vec::new(),
        };
        match records.last_mut() {
            Some(last) if last.run == run => last.controllers.push(record),
            _ => records.push(RunRecord {
                run,
                values,
                controllers: vec![record],
            }),
        }
    }
    let first = records.first().map(lineup_of).unwrap_or_default();
    for r in &records {
        if lineup_of(r) != first {
            return Err(MergeError::at(
                &path,
                format!(
                    "run {} does not have one row per controller of the campaign ({})",
                    r.run,
                    first
                        .iter()
                        .map(Entrant::name)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
    }
    let path = dir.join(RATIO_TRACES_CSV);
    let (_, rows) = csv_rows(&path)?;
    let mut traces: BTreeMap<(u64, String), Vec<f64>> = BTreeMap::new();
    for (line, row) in rows {
        let run = parse_run(&path, line, row.get(0).unwrap_or(""))?;
        let controller = parse_entrant(&path, line, row.get(1).unwrap_or(""))?;
        let values = row
            .iter()
            .skip(2)
            .take_while(|f| !f.is_empty())
            .map(|f| parse_f64(&path, line, f))
            .collect::<Result<Vec<_>, _>>()?;
        traces.insert((run, controller.name().to_string()), values);
    }
    for r in &mut records {
        for c in &mut r.controllers {
            let key = (r.run, c.controller.name().to_string());
            c.ratio = traces.remove(&key).ok_or_else(|| {
                MergeError::at(
                    &path,
                    format!("no |e|/kb trace of run {} ({})", r.run, key.1),
                )
            })?;
        }
    }
    Ok(records)
}

/// The controllers of a run, in order.
fn lineup_of(record: &RunRecord) -> Vec<Entrant> {
    record
        .controllers
        .iter()
        .map(|c| c.controller.clone())
        .collect()
}

/// A human list of run indices, shortened.
fn index_list(runs: &[u64]) -> String {
    let shown: Vec<String> = runs.iter().take(8).map(u64::to_string).collect();
    let more = if runs.len() > 8 { ", …" } else { "" };
    format!("{}{more} ({} in all)", shown.join(", "), runs.len())
}

/// One shard's results to merge: read from its folder ([`read_shard`]) or
/// held in memory (a Python `McResult`).
#[derive(Clone, Debug)]
pub struct ShardResults {
    /// How messages name the shard: its folder, or the caller's name for
    /// results held in memory.
    pub origin: PathBuf,
    /// Its campaign and shard.
    pub id: CampaignId,
    /// The resolved scenario TOML it ran.
    pub scenario_toml: String,
    /// Its runs.
    pub records: Vec<RunRecord>,
    /// Its kept per-step trace folders: (run, folder).
    pub traces: Vec<(u64, PathBuf)>,
}

/// The results in the folder `dir` of a shard (`auvtrack mc --shard`,
/// `McResult.save`): its manifest and file hashes checked, its scenario
/// read, its runs and kept trace folders listed.
pub fn read_shard(dir: &Path) -> Result<ShardResults, MergeError> {
    let manifest_path = dir.join(MANIFEST);
    let manifest: serde_json::Value = serde_json::from_str(&read_text(&manifest_path)?)
        .map_err(|e| MergeError::at(&manifest_path, format!("not JSON: {e}")))?;
    verify_files(dir, &manifest)?;
    let id: CampaignId = serde_json::from_value(manifest["campaign"].clone()).map_err(|_| {
        MergeError::at(
            &manifest_path,
            "has no `campaign` entry: not the output of `auvtrack mc`",
        )
    })?;
    let scenario_path = dir.join("scenario.toml");
    let scenario_toml = read_text(&scenario_path)?;
    if sha256_hex(&scenario_toml) != id.scenario_sha256 {
        return Err(MergeError::at(
            &scenario_path,
            "does not match the scenario_sha256 of its manifest (edited after the run?)",
        ));
    }
    let (_, campaign) = campaign_of(&scenario_toml, &scenario_path)?;
    let records = read_records(dir, &campaign.keys())?;
    let mut traces = Vec::new();
    let kept = dir.join(TRACES_DIR);
    if kept.is_dir() {
        for entry in fs::read_dir(&kept).map_err(|e| MergeError::at(&kept, e.to_string()))? {
            let entry = entry.map_err(|e| MergeError::at(&kept, e.to_string()))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            if let Some(run) = name
                .strip_prefix("run-")
                .and_then(|n| n.parse::<u64>().ok())
            {
                if trace_folder(run) == name {
                    traces.push((run, entry.path()));
                }
            }
        }
    }
    Ok(ShardResults {
        origin: dir.to_path_buf(),
        id,
        scenario_toml,
        records,
        traces,
    })
}

/// The scenario of the resolved TOML `text` (read from `path`) and its campaign.
fn campaign_of(text: &str, path: &Path) -> Result<(Scenario, Campaign), MergeError> {
    let scenario = Scenario::from_toml(text, &path.display().to_string())
        .map_err(|e| MergeError::at(path, e.to_string()))?;
    let campaign = Campaign::new(&scenario).map_err(|problems| {
        let list: Vec<String> = problems.iter().map(|p| p.to_string()).collect();
        MergeError::at(path, list.join("; "))
    })?;
    Ok((scenario, campaign))
}

/// Combine the results folders `dirs` of shards of one campaign (see
/// [`merge_results`]).
pub fn merge(dirs: &[PathBuf]) -> Result<Merged, MergeError> {
    let shards: Vec<ShardResults> = dirs
        .iter()
        .map(|d| read_shard(d))
        .collect::<Result<_, _>>()?;
    merge_results(shards)
}

/// Combine the results of shards of one campaign: they must come from the
/// same resolved scenario (SHA-256), seed, run count and controllers, and
/// together hold every run index exactly once.
pub fn merge_results(shards: Vec<ShardResults>) -> Result<Merged, MergeError> {
    let Some(first) = shards.first() else {
        return Err(MergeError {
            path: None,
            message: "no shard folders given".into(),
        });
    };
    let id0 = first.id.clone();
    let first_origin = first.origin.clone();
    let scenario_toml = first.scenario_toml.clone();
    let (scenario, campaign) = campaign_of(&scenario_toml, &first_origin.join("scenario.toml"))?;
    let mut records: Vec<RunRecord> = Vec::new();
    let mut source: BTreeMap<u64, PathBuf> = BTreeMap::new();
    let mut duplicates = Vec::new();
    let mut traces = Vec::new();
    for shard in shards {
        let (id, dir) = (&shard.id, &shard.origin);
        let mismatch = if id.scenario_sha256 != id0.scenario_sha256 {
            Some(format!(
                "comes from another scenario (SHA-256 {} vs {})",
                &id.scenario_sha256[..12.min(id.scenario_sha256.len())],
                &id0.scenario_sha256[..12.min(id0.scenario_sha256.len())]
            ))
        } else if id.seed != id0.seed {
            Some(format!("has seed {} vs {}", id.seed, id0.seed))
        } else if id.runs != id0.runs {
            Some(format!("has {} runs vs {}", id.runs, id0.runs))
        } else {
            None
        };
        if let Some(what) = mismatch {
            return Err(MergeError::at(
                dir,
                format!(
                    "{what} in {}: only shards of one campaign merge",
                    first_origin.display()
                ),
            ));
        }
        if let (Some(r), Some(r0)) = (shard.records.first(), records.first()) {
            if lineup_of(r) != lineup_of(r0) {
                return Err(MergeError::at(
                    dir,
                    format!(
                        "runs other controllers than {}: only shards of one campaign merge",
                        first_origin.display()
                    ),
                ));
            }
        }
        for r in shard.records {
            if r.run >= id0.runs {
                return Err(MergeError::at(
                    dir,
                    format!("holds run {} of a campaign of {} runs", r.run, id0.runs),
                ));
            }
            if let Some(other) = source.insert(r.run, dir.clone()) {
                duplicates.push(format!(
                    "run {} in {} and {}",
                    r.run,
                    other.display(),
                    dir.display()
                ));
            }
            records.push(r);
        }
        traces.extend(shard.traces);
    }
    if !duplicates.is_empty() {
        return Err(MergeError {
            path: None,
            message: format!(
                "runs appear in more than one shard: {}{} ({} in all; is a folder given twice?)",
                duplicates[..duplicates.len().min(3)].join("; "),
                if duplicates.len() > 3 { "; …" } else { "" },
                duplicates.len()
            ),
        });
    }
    let missing: Vec<u64> = (0..id0.runs).filter(|i| !source.contains_key(i)).collect();
    if !missing.is_empty() {
        return Err(MergeError {
            path: None,
            message: format!(
                "runs {} are missing: give every shard's folder (an interrupted shard must be run again)",
                index_list(&missing)
            ),
        });
    }
    records.sort_by_key(|r| r.run);
    traces.sort();
    let campaign = match records.first() {
        Some(r) => campaign
            .with_lineup(lineup_of(r))
            .map_err(|e| MergeError::at(&first_origin, e))?,
        None => campaign,
    };
    Ok(Merged {
        scenario_toml,
        scenario,
        campaign,
        id: CampaignId {
            shard: Shard::WHOLE,
            ..id0
        },
        records,
        traces,
    })
}
