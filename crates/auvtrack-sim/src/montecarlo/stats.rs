//! Campaign statistics: the `summary.json` content and the |e|/kb(t)
//! envelope. Everything is computed from the run records in run order
//! with fixed rules, so the same records give bit-identical numbers
//! whatever the thread count or shard split that produced them.
//!
//! * Statistics of a metric use the finite values of the runs that
//!   finished (reached the duration); runs that ended early are counted
//!   (`diverged`, `ends`) and keep their partial metrics in `runs.csv`.
//! * mean: the sum in run order divided by n; sd: the sample standard
//!   deviation (n − 1), `null` for n < 2.
//! * p-quantiles ([`quantile`]): linear interpolation between order
//!   statistics at position p·(n − 1) of the ascending values (NumPy's
//!   default, Hyndman–Fan type 7); the median is p = 0.5.
//! * The barrier-violation rate is the share of all runs in which
//!   |e| ≥ kb(t) at some sample.
//! * The paired win rate of ADRC over SMC for a metric is, over the runs
//!   both controllers finished, the share where the ADRC's value is the
//!   smaller, ties counting one half; for every numeric metric except the
//!   disturbance RMS values `D*_rms`, which describe the run, not the
//!   controller.
//! * The envelope at time t uses the runs (finished or not) that reached t.

use std::collections::BTreeMap;

use serde::Serialize;
use serde::ser::SerializeMap;

use super::{Campaign, CampaignId, RunRecord};
use crate::metrics::{MetricValue, Metrics};
use crate::runner::{ControllerKind, EndReason};

/// The rules above in one line, written into `summary.json`.
const RULES: &str = "metric statistics over the finished runs' finite values; sd with n − 1; \
    p5/median/p95 by linear interpolation between order statistics at p·(n − 1) (NumPy default); \
    barrier_violation_rate over all runs; adrc_win_rate over runs both controllers finished, \
    smaller value wins, ties count 1/2";

/// The p-quantile of ascending `sorted` values: linear interpolation
/// between the order statistics at position p·(n − 1). NaN when empty.
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    if n == 0 {
        return f64::NAN;
    }
    let position = p.clamp(0.0, 1.0) * (n - 1) as f64;
    let lo = position.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    let fraction = position - lo as f64;
    if fraction == 0.0 {
        sorted[lo]
    } else {
        sorted[lo] + fraction * (sorted[hi] - sorted[lo])
    }
}

/// Summary statistics of one quantity over runs (NaN, written `null`,
/// where undefined).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stats {
    /// Finite values used.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation.
    pub sd: f64,
    /// Smallest value.
    pub min: f64,
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest value.
    pub max: f64,
}

impl Stats {
    /// The statistics of the finite `values`, taken in the given order.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Self {
        let values: Vec<f64> = values.into_iter().filter(|v| v.is_finite()).collect();
        let n = values.len();
        let mean = if n == 0 {
            f64::NAN
        } else {
            values.iter().sum::<f64>() / n as f64
        };
        let sd = if n < 2 {
            f64::NAN
        } else {
            (values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64).sqrt()
        };
        let mut sorted = values;
        sorted.sort_by(f64::total_cmp);
        Self {
            n,
            mean,
            sd,
            min: sorted.first().copied().unwrap_or(f64::NAN),
            p5: quantile(&sorted, 0.05),
            median: quantile(&sorted, 0.5),
            p95: quantile(&sorted, 0.95),
            max: sorted.last().copied().unwrap_or(f64::NAN),
        }
    }
}

/// A JSON object whose keys keep the given order.
#[derive(Clone, Debug, PartialEq)]
pub struct Ordered<T>(pub Vec<(String, T)>);

impl<T> Ordered<T> {
    /// The value under `key`.
    pub fn get(&self, key: &str) -> Option<&T> {
        self.0.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }
}

impl<T: Serialize> Serialize for Ordered<T> {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let mut map = ser.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// The drawn values of one parameter.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParameterSummary {
    /// Key path.
    pub key: String,
    /// The declared distribution.
    pub distribution: String,
    /// Statistics of the drawn values.
    pub drawn: Stats,
}

/// One controller over the campaign.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControllerSummary {
    /// Runs.
    pub runs: usize,
    /// Runs that reached the duration.
    pub finished: usize,
    /// Runs that ended before the duration (non-finite state, pitch limit,
    /// or the ADRC's barrier lost).
    pub diverged: usize,
    /// Runs per end reason.
    pub ends: BTreeMap<String, usize>,
    /// Share of the runs with |e| ≥ kb(t) at some sample.
    pub barrier_violation_rate: f64,
    /// Statistics of every metric over the finished runs.
    pub metrics: Ordered<Stats>,
}

/// The paired comparison of the first two controllers (ADRC vs SMC).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairedSummary {
    /// Runs.
    pub runs: usize,
    /// Runs both controllers finished (the runs compared).
    pub both_finished: usize,
    /// Per metric, the share of compared runs where the ADRC's value is
    /// the smaller (ties count 1/2).
    pub adrc_win_rate: Ordered<f64>,
}

/// The content of `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// SHA-256 of the resolved scenario.
    pub scenario_sha256: String,
    /// Campaign seed.
    pub seed: u64,
    /// Runs of the whole campaign.
    pub runs: u64,
    /// Runs in these results.
    pub completed: usize,
    /// How the statistics are computed.
    pub rules: &'static str,
    /// The drawn values, per parameter in draw order.
    pub parameters: Vec<ParameterSummary>,
    /// Per controller (`adrc`, `smc`).
    pub controllers: Ordered<ControllerSummary>,
    /// ADRC vs SMC on the same draws.
    pub paired: PairedSummary,
}

/// The name under which serde writes an end reason (`finished`, …).
pub(crate) fn end_name(end: EndReason) -> String {
    match serde_json::to_value(end) {
        Ok(serde_json::Value::String(s)) => s,
        _ => format!("{end:?}"),
    }
}

/// Metric names and kinds in the order of [`Metrics::entries`].
pub(crate) fn metric_columns() -> Vec<(&'static str, MetricValue)> {
    Metrics::default().entries().to_vec()
}

/// Whether a paired win rate is computed for the metric.
fn compared(name: &str, kind: &MetricValue) -> bool {
    matches!(kind, MetricValue::Number(_)) && !name.ends_with("_rms")
}

impl Summary {
    /// The summary of `records` (in run order) of `campaign`.
    pub fn compute(campaign: &Campaign, id: &CampaignId, records: &[RunRecord]) -> Self {
        let columns = metric_columns();
        let parameters = campaign
            .parameters()
            .iter()
            .enumerate()
            .map(|(i, p)| ParameterSummary {
                key: p.key.clone(),
                distribution: p.distribution.to_string(),
                drawn: Stats::of(records.iter().map(|r| r.values[i])),
            })
            .collect();
        let controllers = ControllerKind::BOTH
            .iter()
            .enumerate()
            .map(|(c, kind)| {
                let parts: Vec<_> = records.iter().map(|r| &r.controllers[c]).collect();
                let finished: Vec<_> = parts
                    .iter()
                    .filter(|p| p.end == EndReason::Finished)
                    .collect();
                let mut ends = BTreeMap::new();
                for p in &parts {
                    *ends.entry(end_name(p.end)).or_insert(0) += 1;
                }
                let violated = columns
                    .iter()
                    .position(|(n, _)| *n == "barrier_violated")
                    .map_or(0, |m| {
                        parts
                            .iter()
                            .filter(|p| p.metrics[m] == MetricValue::Flag(true))
                            .count()
                    });
                let metrics = columns
                    .iter()
                    .enumerate()
                    .map(|(m, (name, _))| {
                        let stats = Stats::of(finished.iter().map(|p| p.metrics[m].as_f64()));
                        ((*name).to_string(), stats)
                    })
                    .collect();
                let summary = ControllerSummary {
                    runs: parts.len(),
                    finished: finished.len(),
                    diverged: parts.len() - finished.len(),
                    ends,
                    barrier_violation_rate: violated as f64 / parts.len() as f64,
                    metrics: Ordered(metrics),
                };
                (kind.name().to_string(), summary)
            })
            .collect();
        let both: Vec<&RunRecord> = records
            .iter()
            .filter(|r| r.controllers.iter().all(|c| c.end == EndReason::Finished))
            .collect();
        let adrc_win_rate = columns
            .iter()
            .enumerate()
            .filter(|(_, (name, kind))| compared(name, kind))
            .map(|(m, (name, _))| {
                let score: f64 = both
                    .iter()
                    .map(|r| {
                        let (a, s) = (
                            r.controllers[0].metrics[m].as_f64(),
                            r.controllers[1].metrics[m].as_f64(),
                        );
                        if a < s {
                            1.0
                        } else if a == s {
                            0.5
                        } else {
                            0.0
                        }
                    })
                    .sum();
                ((*name).to_string(), score / both.len() as f64)
            })
            .collect();
        Self {
            scenario: campaign.base().name.clone(),
            scenario_sha256: id.scenario_sha256.clone(),
            seed: id.seed,
            runs: id.runs,
            completed: records.len(),
            rules: RULES,
            parameters,
            controllers: Ordered(controllers),
            paired: PairedSummary {
                runs: records.len(),
                both_finished: both.len(),
                adrc_win_rate: Ordered(adrc_win_rate),
            },
        }
    }
}

/// The spread of |e|/kb over the runs at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvelopePoint {
    /// Runs that reached this time.
    pub n: usize,
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
}

/// |e|/kb(t) over the runs: per controller, p5, median and p95 at each time.
#[derive(Clone, Debug, PartialEq)]
pub struct Envelope {
    /// The times \[s\].
    pub t: Vec<f64>,
    /// Per controller (order of [`ControllerKind::BOTH`]), one point per time.
    pub controllers: Vec<(ControllerKind, Vec<EnvelopePoint>)>,
}

impl Envelope {
    /// The envelope of `records` at `times` (the campaign's envelope times).
    pub fn compute(times: Vec<f64>, records: &[RunRecord]) -> Self {
        let controllers = ControllerKind::BOTH
            .iter()
            .enumerate()
            .map(|(c, kind)| {
                let points = (0..times.len())
                    .map(|j| {
                        let mut values: Vec<f64> = records
                            .iter()
                            .filter_map(|r| r.controllers[c].ratio.get(j).copied())
                            .filter(|v| v.is_finite())
                            .collect();
                        values.sort_by(f64::total_cmp);
                        EnvelopePoint {
                            n: values.len(),
                            p5: quantile(&values, 0.05),
                            median: quantile(&values, 0.5),
                            p95: quantile(&values, 0.95),
                        }
                    })
                    .collect();
                (*kind, points)
            })
            .collect();
        Self {
            t: times,
            controllers,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&v, 0.5), 3.0);
        assert_eq!(quantile(&v, 1.0), 5.0);
        assert_eq!(quantile(&v, 0.05), 1.2);
        assert!((quantile(&v, 0.95) - 4.8).abs() < 1e-12);
        assert_eq!(quantile(&[1.0, 2.0], 0.5), 1.5);
        assert_eq!(quantile(&[7.0], 0.95), 7.0);
        assert!(quantile(&[], 0.5).is_nan());
    }

    #[test]
    fn stats_skip_non_finite_values() {
        let s = Stats::of([3.0, f64::NAN, 1.0, 2.0]);
        assert_eq!((s.n, s.mean, s.sd, s.min, s.max), (3, 2.0, 1.0, 1.0, 3.0));
        assert_eq!(s.median, 2.0);
        let one = Stats::of([5.0]);
        assert!(one.sd.is_nan() && one.mean == 5.0);
        assert!(Stats::of([]).mean.is_nan());
        let json = serde_json::to_string(&Stats::of([])).unwrap();
        assert!(json.contains("\"mean\":null"), "{json}");
    }
}
