//! A guard for the disk: the size of the CSV traces a run would write,
//! estimated before it starts, and refused above [`LIMIT_BYTES`] unless
//! the user insists (`--force`).
//!
//! The estimate is rows × columns × [`BYTES_PER_FIELD`] per controller,
//! with rows = ⌊N / decimation⌋ + 2 (every `decimation`-th sample of
//! k = 0 … N and the last one, counted once more: an upper bound) and the columns of
//! [`crate::record::CsvRecorder::for_scenario`]. Metrics, manifests and
//! figures are small and not counted.

use std::fmt;

use auvtrack_core::integrate::Sample;

use crate::Scenario;
use crate::record::COMMANDED_COLUMNS;

/// Largest estimated output accepted without `--force` \[bytes\] (2 GB).
pub const LIMIT_BYTES: f64 = 2e9;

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
                COMMANDED_COLUMNS.len()
            };
        Self {
            files,
            rows: sim.last_sample() / u64::from(sim.decimation.max(1)) + 2,
            columns,
            decimation: sim.decimation,
        }
    }

    /// Estimated size \[bytes\].
    pub fn bytes(&self) -> f64 {
        self.files as f64 * self.rows as f64 * self.columns as f64 * BYTES_PER_FIELD
    }

    /// True above [`LIMIT_BYTES`].
    pub fn too_large(&self) -> bool {
        self.bytes() > LIMIT_BYTES
    }

    /// `Err` with the estimate and what to change when [`Self::too_large`]
    /// and not `force`d.
    pub fn check(self, force: bool) -> Result<(), TooLarge> {
        if self.too_large() && !force {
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
        write!(
            f,
            "the CSV traces would take about {:.1} GB ({} file(s) × {} rows × {} columns × ~{BYTES_PER_FIELD} bytes), \
             above the limit of {:.0} GB: raise `simulation.decimation` (now {}) to write every n-th sample only, \
             shorten `simulation.duration`, or pass --force to write them anyway",
            e.bytes() / 1e9,
            e.files,
            e.rows,
            e.columns,
            LIMIT_BYTES / 1e9,
            e.decimation
        )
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
