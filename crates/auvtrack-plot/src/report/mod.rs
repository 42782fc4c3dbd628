//! The interactive HTML report: one self-contained `report.html` built from
//! finished output folders (`auvtrack run` and `auvtrack mc`), alone or
//! several side by side. It reads only the files in the folders, so it
//! works on any folder an auvtrack of this format wrote.
//!
//! It shows the facts of the figure set (docs/model.md §11 position errors
//! and §12 barrier, §8 RLESO estimates, §9 TD outputs, §17 actuators and
//! faults) with linked, zoomable time axes (uPlot), the rotatable 3-D path
//! and the plane views (drawn by `app.js` on a 2-D canvas), the metrics and
//! manifest tables (four significant digits), a campaign's statistics, and
//! each resolved scenario as copyable TOML.
//!
//! The page needs no network: uPlot is embedded (see `vendor/README.md`). Nothing from a folder can run in the reader's
//! browser: text is HTML-escaped, the data is JSON with `<`, `>`, `&`
//! escaped inside a non-executed `application/json` script element, and a
//! Content-Security-Policy allows only the page's own two scripts (by
//! SHA-256 hash). The same folders give the same bytes: the page holds
//! no wall times and no time of writing.
//!
//! Displayed traces are decimated as `data` describes (extrema kept);
//! tables show the recorded values.

mod campaign;
mod data;
mod format;
mod model;
mod read;
mod runs;
mod scenario;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::Value;
use sha2::{Digest, Sha256};

pub use format::significant;

use data::Store;
use format::{html, script_safe};
use model::Chart;
use read::{Content, Folder};
use runs::{Run, controller_label};
use scenario::Facts;

/// The report's file name in an output folder.
pub const REPORT_FILE: &str = "report.html";

const UPLOT_JS: &str = include_str!("../../vendor/uplot-1.6.32/uPlot.iife.min.js");
const UPLOT_CSS: &str = include_str!("../../vendor/uplot-1.6.32/uPlot.min.css");
const APP_JS: &str = include_str!("app.js");
const STYLE_CSS: &str = include_str!("style.css");

/// Why a report could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The folder is not an output folder of auvtrack.
    #[error("{} is not an auvtrack output folder: {reason}", dir.display())]
    NotOutput {
        /// The folder.
        dir: PathBuf,
        /// What is missing.
        reason: String,
    },
    /// A file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A file does not have the expected format.
    #[error("{}: {detail}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        detail: String,
    },
    /// The report could not be written.
    #[error("cannot write the report {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// No folder given.
    #[error("no output folder given")]
    NoFolders,
}

/// One folder to report on, and the name the page shows for it.
#[derive(Clone, Debug)]
pub struct Input {
    /// Where to read the folder.
    pub dir: PathBuf,
    /// The folder as the reader should see it (e.g. `runs/paper`, not the
    /// staging folder it is written in).
    pub shown: String,
}

impl Input {
    /// A folder shown under its own path.
    pub fn new(dir: &Path) -> Self {
        Self {
            dir: dir.to_path_buf(),
            shown: dir.display().to_string(),
        }
    }
}

/// Build the report of `inputs` and write it to `out` (written to a
/// temporary file beside it, then renamed, so `out` is never half
/// written). Returns the number of bytes written.
pub fn write_report(inputs: &[Input], out: &Path) -> Result<usize, ReportError> {
    let page = render(inputs)?;
    let write_error = |source| ReportError::Write {
        path: out.to_path_buf(),
        source,
    };
    let name = out
        .file_name()
        .map_or_else(|| REPORT_FILE.into(), |n| n.to_string_lossy().into_owned());
    let tmp = out.with_file_name(format!(".{name}.partial-{}", std::process::id()));
    std::fs::write(&tmp, page.as_bytes()).map_err(write_error)?;
    std::fs::rename(&tmp, out).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        write_error(e)
    })?;
    Ok(page.len())
}

/// The report of `inputs` as one HTML page.
pub fn render(inputs: &[Input]) -> Result<String, ReportError> {
    if inputs.is_empty() {
        return Err(ReportError::NoFolders);
    }
    let folders: Vec<Folder> = inputs
        .iter()
        .map(|i| read::folder(&i.dir))
        .collect::<Result<_, _>>()?;
    let facts: Vec<Facts> = folders.iter().map(|f| Facts::of(&f.scenario)).collect();
    let labels = folder_labels(inputs, &folders);

    let mut runs: Vec<Run<'_>> = Vec::new();
    for (i, f) in folders.iter().enumerate() {
        if let Content::Run { traces, metrics } = &f.content {
            for trace in traces {
                let ctrl = controller_label(&trace.controller);
                let end = f
                    .manifest
                    .get("runs")
                    .and_then(|r| r.get(&trace.controller))
                    .map(|e| {
                        (
                            e.get("end")
                                .and_then(Value::as_str)
                                .unwrap_or("")
                                .to_string(),
                            e.get("end_time")
                                .and_then(Value::as_f64)
                                .unwrap_or(f64::NAN),
                            e.get("detail")
                                .and_then(Value::as_str)
                                .unwrap_or("")
                                .to_string(),
                        )
                    });
                runs.push(Run {
                    folder: i,
                    trace,
                    metrics: metrics.get(&trace.controller).and_then(Value::as_object),
                    // Several folders (runs or campaigns, any mix): each
                    // curve names its folder, as the markers and the
                    // reference curves do.
                    label: if folders.len() > 1 {
                        format!("{} · {ctrl}", labels[i])
                    } else {
                        ctrl
                    },
                    end,
                });
            }
        }
    }

    let mut charts: Vec<Chart> = Vec::new();
    let mut store = Store::default();
    let mut axes = Vec::new();
    let mut body = String::new();
    body.push_str(&facts_table(inputs, &folders, &facts, &labels));
    if !runs.is_empty() {
        body.push_str(&runs::metrics_table(&runs, &facts));
    }
    let content = runs::content(
        &runs,
        &folders,
        &run_facts_by_folder(&folders, &facts),
        &labels,
        &mut charts,
        &mut store,
        &mut axes,
    );
    body.push_str(&content.html);
    for (i, f) in folders.iter().enumerate() {
        if let Content::Campaign(c) = &f.content {
            body.push_str(&campaign::content(
                &format!("campaign-{i}"),
                &labels[i],
                c,
                &mut charts,
                &mut store,
            ));
        }
    }
    body.push_str(&scenarios(&folders, &labels));

    let title = if folders.len() == 1 {
        format!("auvtrack report: {}", labels[0])
    } else {
        format!("auvtrack comparison: {}", labels.join(", "))
    };
    let meta = serde_json::json!({
        "title": title,
        "charts": charts,
        "markers": content.markers,
    });
    let meta = serde_json::to_string(&meta).unwrap_or_else(|_| "{}".into());
    // `{"columns": [...], <meta fields>}` without re-serialising the columns.
    let json = format!(
        "{{\"columns\":{},{}",
        store.json(),
        meta.strip_prefix('{').unwrap_or("}")
    );
    Ok(page(&title, &nav(&body), &body, &script_safe(&json)))
}

/// Facts per folder (campaign folders get the defaults: they add no
/// markers to the run charts).
fn run_facts_by_folder(folders: &[Folder], facts: &[Facts]) -> Vec<Facts> {
    folders
        .iter()
        .zip(facts)
        .map(|(f, x)| match f.content {
            Content::Run { .. } => x.clone(),
            Content::Campaign(_) => Facts::default(),
        })
        .collect()
}

/// A short, unique label per folder: its scenario name, or the folder name
/// with the scenario when two folders share a scenario name.
fn folder_labels(inputs: &[Input], folders: &[Folder]) -> Vec<String> {
    let names: Vec<String> = folders
        .iter()
        .zip(inputs)
        .map(|(f, i)| {
            f.manifest
                .get("scenario")
                .and_then(Value::as_str)
                .map_or_else(|| i.shown.clone(), str::to_string)
        })
        .collect();
    names
        .iter()
        .zip(inputs)
        .map(|(n, i)| {
            if names.iter().filter(|m| *m == n).count() > 1 {
                let base = Path::new(&i.shown)
                    .file_name()
                    .map_or_else(|| i.shown.clone(), |b| b.to_string_lossy().into_owned());
                let labelled = format!("{base} ({n})");
                if names
                    .iter()
                    .zip(inputs)
                    .filter(|(m, j)| *m == n && j.shown.ends_with(&base))
                    .count()
                    > 1
                {
                    format!("{} ({n})", i.shown)
                } else {
                    labelled
                }
            } else {
                n.clone()
            }
        })
        .collect()
}

fn text(v: Option<&Value>) -> String {
    match v {
        Some(Value::String(s)) => s.clone(),
        Some(Value::Null) | None => "—".into(),
        Some(Value::Number(n)) if n.is_i64() || n.is_u64() => n.to_string(),
        Some(Value::Number(n)) => n.as_f64().map_or_else(|| n.to_string(), significant),
        Some(other) => other.to_string(),
    }
}

/// The manifest facts of every folder (no wall times: they differ between
/// identical runs).
fn facts_table(inputs: &[Input], folders: &[Folder], facts: &[Facts], labels: &[String]) -> String {
    let mut out = String::from(
        "<section id=\"facts\"><h2>What was run</h2>\n<table class=\"facts\"><tbody>\n",
    );
    let mut row = |name: &str, cells: Vec<String>, class: Vec<bool>| {
        let _ = write!(out, "<tr><th>{}</th>", html(name));
        for (c, early) in cells.iter().zip(class) {
            let cls = if early { " class=\"early\"" } else { "" };
            let _ = write!(out, "<td{cls}>{}</td>", html(c));
        }
        out.push_str("</tr>\n");
    };
    let n = folders.len();
    let plain = vec![false; n];
    row("", labels.to_vec(), plain.clone());
    row(
        "folder",
        inputs.iter().map(|i| i.shown.clone()).collect(),
        plain.clone(),
    );
    row(
        "kind",
        folders
            .iter()
            .map(|f| match f.content {
                Content::Run { .. } => "auvtrack run".into(),
                Content::Campaign(_) => format!("auvtrack {}", text(f.manifest.get("command"))),
            })
            .collect(),
        plain.clone(),
    );
    row(
        "description",
        facts.iter().map(|f| f.description.clone()).collect(),
        plain.clone(),
    );
    let m =
        |key: &str| -> Vec<String> { folders.iter().map(|f| text(f.manifest.get(key))).collect() };
    row("scenario source", m("scenario_source"), plain.clone());
    row("auvtrack version", m("version"), plain.clone());
    row("scenario SHA-256", m("scenario_sha256"), plain.clone());
    row(
        "seed",
        folders
            .iter()
            .zip(facts)
            .map(|(f, x)| match (&f.content, f.manifest.get("campaign")) {
                (Content::Campaign(_), Some(c)) => format!(
                    "campaign seed {}, {} runs, shard {}",
                    text(c.get("seed")),
                    text(c.get("runs")),
                    text(c.get("shard"))
                ),
                _ => x.seed.map_or("—".into(), |s| format!("sensors.seed = {s}")),
            })
            .collect(),
        plain.clone(),
    );
    let status = m("status");
    let early: Vec<bool> = status.iter().map(|s| s != "finished").collect();
    row("status", status, early);
    let mut names: Vec<String> = Vec::new();
    for f in folders {
        for k in f
            .manifest
            .get("runs")
            .and_then(Value::as_object)
            .into_iter()
            .flatten()
            .map(|(k, _)| k)
        {
            if !names.contains(k) {
                names.push(k.clone());
            }
        }
    }
    for name in names {
        let cells: Vec<(String, bool)> = folders
            .iter()
            .map(
                |f| match f.manifest.get("runs").and_then(|r| r.get(&name)) {
                    Some(e) => {
                        let end = text(e.get("end"));
                        let at = text(e.get("end_time"));
                        let detail = text(e.get("detail"));
                        let samples = text(e.get("samples"));
                        let early = end != "finished";
                        let mut s = format!("{end} at t = {at} s, {samples} samples");
                        if early && detail != "—" && !detail.is_empty() {
                            s.push_str(": ");
                            s.push_str(&detail);
                        }
                        (s, early)
                    }
                    None => ("—".into(), false),
                },
            )
            .collect();
        let (c, e): (Vec<String>, Vec<bool>) = cells.into_iter().unzip();
        row(&format!("{} run", controller_label(&name)), c, e);
    }
    if folders.iter().any(|f| f.manifest.get("diverged").is_some()) {
        row(
            "runs completed / planned",
            folders
                .iter()
                .map(|f| match f.content {
                    Content::Campaign(_) => format!(
                        "{} / {}",
                        text(f.manifest.get("runs_completed")),
                        text(f.manifest.get("runs_planned"))
                    ),
                    Content::Run { .. } => "—".into(),
                })
                .collect(),
            plain,
        );
    }
    out.push_str("</tbody></table></section>\n");
    out
}

/// Each folder's resolved scenario, collapsible and copyable.
fn scenarios(folders: &[Folder], labels: &[String]) -> String {
    let mut out = String::from(
        "<section id=\"scenarios\"><h2>Resolved scenarios</h2>\n<p class=\"note\">Save the text as a .toml file and run it with <code>auvtrack run FILE</code> (or <code>auvtrack mc FILE …</code>) to repeat the study.</p>\n",
    );
    for (i, (f, label)) in folders.iter().zip(labels).enumerate() {
        let _ = writeln!(
            out,
            "<details><summary>scenario.toml of {}</summary><button class=\"copy\" data-target=\"scenario-{i}\">copy</button><pre class=\"scenario\" id=\"scenario-{i}\">{}</pre></details>",
            html(label),
            html(&f.scenario_text)
        );
    }
    out.push_str("</section>\n");
    out
}

/// Links to the sections (their `<h2>` titles).
fn nav(body: &str) -> String {
    let mut out = String::from("<nav>");
    for part in body.split("<section id=\"").skip(1) {
        let Some((id, rest)) = part.split_once('"') else {
            continue;
        };
        let Some(title) = rest
            .split_once("<h2>")
            .and_then(|(_, t)| t.split_once("</h2>"))
            .map(|(t, _)| t)
        else {
            continue;
        };
        let _ = write!(out, "<a href=\"#{id}\">{title}</a>");
    }
    out.push_str("<button class=\"reset\">reset time zoom</button></nav>\n");
    out
}

fn csp_hash(script: &str) -> String {
    format!("'sha256-{}'", base64(&Sha256::digest(script.as_bytes())))
}

fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The whole page.
fn page(title: &str, nav: &str, body: &str, json: &str) -> String {
    let scripts = [UPLOT_JS, APP_JS];
    // Only these two inline scripts (by hash) may run; no eval, no
    // network. uPlot and app.js set styles at run time, hence the inline
    // styles.
    let csp = format!(
        "default-src 'none'; script-src {}; style-src 'unsafe-inline'; connect-src 'none'; base-uri 'none'; form-action 'none'",
        scripts.map(csp_hash).join(" ")
    );
    let mut out =
        String::with_capacity(body.len() + json.len() + UPLOT_JS.len() + APP_JS.len() + 16_384);
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta http-equiv=\"Content-Security-Policy\" content=\"{csp}\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<meta name=\"generator\" content=\"auvtrack {}\">\n<title>{}</title>\n<style>\n{UPLOT_CSS}\n{STYLE_CSS}</style>\n</head>\n<body>\n<h1>{}</h1>\n{nav}{body}",
        env!("CARGO_PKG_VERSION"),
        html(title),
        html(title)
    );
    let _ = writeln!(
        out,
        "<footer>Written by auvtrack {}. Drag across a time plot to zoom (all time axes follow), double-click to zoom out. Tables show the recorded values to four significant digits; plots show the data to four significant digits, and a trace of more than {} rows is drawn as {} buckets, each by its minimum and maximum (peaks kept, moved in time by under one bucket). Embedded: uPlot 1.6.32 (MIT licence); the page loads nothing from the network.</footer>",
        env!("CARGO_PKG_VERSION"),
        data::MAX_ROWS,
        data::BUCKETS
    );
    let _ = writeln!(
        out,
        "<script type=\"application/json\" id=\"report-data\">{json}</script>"
    );
    for s in scripts {
        out.push_str("<script>");
        out.push_str(s);
        out.push_str("</script>\n");
    }
    out.push_str("</body>\n</html>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_known_vectors() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
    }

    #[test]
    fn vendored_scripts_cannot_end_their_element() {
        for s in [UPLOT_JS, APP_JS] {
            assert!(!s.to_ascii_lowercase().contains("</script"));
        }
    }

    #[test]
    fn no_folders_is_an_error() {
        assert!(matches!(render(&[]), Err(ReportError::NoFolders)));
    }
}
