//! A guard for the disk: the size of the CSV files a run or a campaign
//! would write, estimated before it starts, and refused above
//! [`LIMIT_BYTES`] unless the user insists (`--allow-large`).
//!
//! The estimate of the traces is rows × columns × [`BYTES_PER_FIELD`] per
//! controller (and, for a campaign, per kept run), with
//! rows = ⌊N / decimation⌋ + 2 (every `decimation`-th sample of k = 0 … N
//! and the last one, counted once more: an upper bound) and the columns of
//! [`crate::record::CsvRecorder::for_scenario`]; a campaign adds its
//! per-run tables ([`OutputEstimate::with_campaign_tables`]). Metrics,
//! summaries, manifests and figures are small and not counted.

use std::fmt;

use auvtrack_core::Sample;

use crate::Scenario;
use auvtrack_core::columns;

/// Largest estimated output accepted without `--allow-large` \[bytes\] (2 GB).
pub const LIMIT_BYTES: f64 = 2e9;

/// Largest trace kept in memory (Python's in-memory runs) \[bytes\] (4 GB).
pub const MEMORY_LIMIT_BYTES: f64 = 4e9;

/// Mean bytes of one CSV field with its separator: values are written at
/// full precision (shortest round-trip decimal), which averages 19.8
/// bytes per field on the paper run's traces.
pub const BYTES_PER_FIELD: f64 = 20.0;

/// The estimated CSV output of some runs of one scenario.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputEstimate {
    /// CSV files (one per controller and run).
    pub files: u64,
    /// Rows of each file.
    pub rows: u64,
    /// Columns of each file.
    pub columns: usize,
    /// `simulation.decimation` of the scenario.
    pub decimation: u32,
    /// Bytes of a campaign's per-run tables (`runs.csv`,
    /// `ratio_traces.csv`); 0 for a single run.
    pub tables_bytes: f64,
}

impl OutputEstimate {
    /// The traces of `files` CSV files (one per controller and run) of `scenario`.
    ///
    /// ```
    /// use auvtrack_sim::Scenario;
    /// use auvtrack_sim::disk::OutputEstimate;
    ///
    /// // The paper run: about 1500 rows of 46 columns per controller, 2.8 MB.
    /// let paper = OutputEstimate::of(&Scenario::default(), 2);
    /// assert!(paper.bytes() < 3e6 && !paper.too_large());
    /// ```
    pub fn of(scenario: &Scenario, files: u64) -> Self {
        let sim = &scenario.simulation;
        let columns = Sample::COLUMNS.len()
            + if scenario.actuators.is_ideal() {
                0
            } else {
                columns::COMMANDED.len()
            };
        Self {
            files,
            rows: sim.last_sample() / u64::from(sim.decimation.max(1)) + 2,
            columns,
            decimation: sim.decimation,
            tables_bytes: 0.0,
        }
    }

    /// With the per-run tables of a campaign of `runs` runs (of a shard)
    /// drawing `parameters` values of `scenario`: one row of `runs.csv`
    /// (run, controller, the drawn values, the metrics, the end) and one
    /// of `ratio_traces.csv` (run, controller and |e|/kb(t) every
    /// [`crate::montecarlo::ENVELOPE_STEP`]) per run and controller.
    pub fn with_campaign_tables(self, scenario: &Scenario, runs: u64, parameters: usize) -> Self {
        let metrics = serde_json::to_value(crate::Metrics::default())
            .ok()
            .and_then(|v| v.as_object().map(serde_json::Map::len))
            .unwrap_or(0);
        let ratios =
            (scenario.simulation.duration / crate::montecarlo::ENVELOPE_STEP).max(0.0) + 1.0;
        let fields_per_run = (5 + parameters + metrics) as f64 + 2.0 + ratios;
        Self {
            tables_bytes: 2.0 * runs as f64 * fields_per_run * BYTES_PER_FIELD,
            ..self
        }
    }

    /// Bytes of the traces kept in memory as `f64` columns (Python's
    /// `RunResult`): rows × columns × 8 per file, plus a column for each of
    /// `extra` channels (a user controller's telemetry, a vehicle's states).
    pub fn memory_bytes(&self, extra: usize) -> f64 {
        self.files as f64 * self.rows as f64 * (self.columns + extra) as f64 * 8.0
    }

    /// `Err` with the size and what to change when the traces kept in
    /// memory ([`Self::memory_bytes`]) would exceed [`MEMORY_LIMIT_BYTES`]:
    /// refused before the run rather than aborting the process mid-run.
    pub fn check_memory(&self, extra: usize) -> Result<(), String> {
        let bytes = self.memory_bytes(extra);
        if bytes > MEMORY_LIMIT_BYTES {
            return Err(format!(
                "the run would keep {} rows × {} columns in memory ({:.1} GB, above the limit of {:.0} GB): raise the decimation (now {}) or shorten `simulation.duration`",
                self.rows,
                self.columns + extra,
                bytes / 1e9,
                MEMORY_LIMIT_BYTES / 1e9,
                self.decimation
            ));
        }
        Ok(())
    }

    /// Bytes of the CSV traces.
    pub fn trace_bytes(&self) -> f64 {
        self.files as f64 * self.rows as f64 * self.columns as f64 * BYTES_PER_FIELD
    }

    /// Estimated size \[bytes\].
    pub fn bytes(&self) -> f64 {
        self.trace_bytes() + self.tables_bytes
    }

    /// True above [`LIMIT_BYTES`].
    pub fn too_large(&self) -> bool {
        self.bytes() > LIMIT_BYTES
    }

    /// `Err` with the estimate and what to change when [`Self::too_large`]
    /// and not `allowed`.
    pub fn check(self, allowed: bool) -> Result<(), TooLarge> {
        if self.too_large() && !allowed {
            Err(TooLarge(self))
        } else {
            Ok(())
        }
    }
}

/// A refused output: its estimate.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub struct TooLarge(pub OutputEstimate);

impl fmt::Display for TooLarge {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let e = &self.0;
        let gb = |bytes: f64| bytes / 1e9;
        write!(
            f,
            "the outputs would take about {:.1} GB (CSV traces: {} file(s) × {} rows × {} columns × ~{BYTES_PER_FIELD} bytes",
            gb(e.bytes()),
            e.files,
            e.rows,
            e.columns,
        )?;
        if e.tables_bytes > 0.0 {
            write!(f, "; campaign tables: {:.1} GB", gb(e.tables_bytes))?;
        }
        write!(
            f,
            "), above the limit of {:.0} GB: raise `simulation.decimation` (now {}) to write every n-th sample only, \
             shorten `simulation.duration`",
            gb(LIMIT_BYTES),
            e.decimation
        )?;
        if e.tables_bytes > 0.0 {
            write!(f, ", run fewer runs per shard (--shard K/M)")?;
        }
        write!(f, ", or pass --allow-large to write them anyway")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_estimate_counts_rows_columns_and_files() {
        let mut s = Scenario::default();
        // 150 s at 0.01 s: N = 15000, every 10th sample and the last.
        let e = OutputEstimate::of(&s, 2);
        assert_eq!((e.rows, e.columns), (1502, 46));
        assert_eq!(e.bytes(), 2.0 * 1502.0 * 46.0 * 20.0);
        s.simulation.duration = 1e7;
        let e = OutputEstimate::of(&s, 2);
        assert_eq!(e.rows, 100_000_002);
        assert!((e.bytes() / 1e9 - 184.0).abs() < 0.1, "{}", e.bytes());
        assert!(e.check(false).is_err() && e.check(true).is_ok());
        let message = e.check(false).unwrap_err().to_string();
        assert!(message.contains("184.0 GB") && message.contains("simulation.decimation"));
    }

    #[test]
    fn a_campaign_counts_its_tables() {
        let s = Scenario::default();
        // 1000 runs of 150 s: 2000 rows of ratio_traces.csv with 153
        // fields, and of runs.csv with the metrics and 3 drawn values.
        let e = OutputEstimate::of(&s, 0).with_campaign_tables(&s, 1000, 3);
        let ratios = 2000.0 * 153.0 * 20.0;
        assert!(
            e.bytes() > ratios && e.bytes() < ratios + 2000.0 * 100.0 * 20.0,
            "{}",
            e.bytes()
        );
        let long = Scenario {
            simulation: crate::scenario::SimulationSettings {
                duration: 1e6,
                ..s.simulation
            },
            ..Scenario::default()
        };
        let e = OutputEstimate::of(&long, 0).with_campaign_tables(&long, 1000, 3);
        let message = e.check(false).unwrap_err().to_string();
        assert!(
            message.contains("campaign tables: 40.0 GB") && message.contains("--shard"),
            "{message}"
        );
    }

    #[test]
    fn actuators_add_the_commanded_columns() {
        let mut s = Scenario::default();
        s.actuators.tau_u.limit = Some(100.0);
        assert_eq!(OutputEstimate::of(&s, 1).columns, 49);
    }

    #[test]
    fn the_estimate_matches_a_written_trace() {
        // A real 5-s paper trace against the estimate: within 15 %.
        let mut s = Scenario::default();
        s.simulation.duration = 5.0;
        s.metrics.steady_after = 1.0;
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("adrc.csv");
        let mut csv = crate::record::CsvRecorder::for_scenario(&path, &s).unwrap();
        crate::run(
            &s,
            crate::ControllerKind::Adrc,
            &mut [&mut csv],
            &std::sync::atomic::AtomicBool::new(false),
        )
        .unwrap();
        drop(csv);
        let written = std::fs::metadata(&path).unwrap().len() as f64;
        let estimate = OutputEstimate::of(&s, 1).bytes();
        assert!(
            (written / estimate - 1.0).abs() < 0.15,
            "written {written} B, estimated {estimate} B"
        );
    }
}
