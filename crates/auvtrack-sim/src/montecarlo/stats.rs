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
//!   at least one controller finished, the share the ADRC wins: when both
//!   finished, the smaller value wins and a tie counts one half; when only
//!   one finished, that one wins (a run a controller did not finish is
//!   lost by it, whatever its partial metrics say); runs neither finished
//!   are not counted, nor runs where a controller that finished has the
//!   metric null (not defined for it: a path metric off a path, a loop
//!   gain without the guidance option), so a metric null everywhere has a
//!   null win rate. `adrc_win_rate_both_finished` keeps the comparison
//!   over the runs both finished only. For every numeric metric except the
//!   disturbance RMS values `D*_rms`, which describe the run, not the
//!   controller.
//! * The envelope at time t uses the runs (finished or not) that reached t.

use std::collections::BTreeMap;

use serde::Serialize;
use serde::ser::SerializeMap;

use super::{Campaign, CampaignId, Entrant, RunRecord};
use crate::metrics::{MetricValue, Metrics};
use crate::runner::EndReason;

/// The rules above in one line, written into `summary.json`.
const RULES: &str = "metric statistics over the finished runs' finite values; sd with n − 1; \
    p5/median/p95 by linear interpolation between order statistics at p·(n − 1) (NumPy default); \
    barrier_violation_rate over all runs; adrc_win_rate over runs at least one controller finished: \
    if both finished the smaller value wins (ties count 1/2), else the one that finished wins, \
    runs neither finished or with a null metric of a finished controller are not counted; \
    adrc_win_rate_both_finished over runs both finished";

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
    /// `finished / runs` (NaN, written `null`, without runs).
    pub finished_share: f64,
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

/// The paired comparison of the first two controllers of the lineup (by
/// default the ADRC vs the SMC). Written with the controllers' names in
/// its keys: `only_<first>_finished`, `only_<second>_finished`,
/// `<first>_win_rate`, `<first>_win_rate_both_finished`.
#[derive(Clone, Debug, PartialEq)]
pub struct PairedSummary {
    /// The first controller's name (`adrc`).
    pub first: String,
    /// The second controller's name (`smc`).
    pub second: String,
    /// Runs.
    pub runs: usize,
    /// Runs both controllers finished.
    pub both_finished: usize,
    /// Runs only the first finished (won by it on every metric).
    pub only_first_finished: usize,
    /// Runs only the second finished (lost by the first on every metric).
    pub only_second_finished: usize,
    /// Runs neither controller finished (not compared).
    pub neither_finished: usize,
    /// Runs compared by `win_rate`: at least one controller finished.
    pub compared: usize,
    /// Per metric, the share of the compared runs the first wins: the
    /// smaller value when both finished (ties count 1/2), else the one
    /// that finished.
    pub win_rate: Ordered<f64>,
    /// Per metric, the share of the runs both finished where the first's
    /// value is the smaller (ties count 1/2).
    pub win_rate_both_finished: Ordered<f64>,
}

impl Serialize for PairedSummary {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let (a, b) = (&self.first, &self.second);
        let mut map = ser.serialize_map(Some(8))?;
        map.serialize_entry("runs", &self.runs)?;
        map.serialize_entry("both_finished", &self.both_finished)?;
        map.serialize_entry(&format!("only_{a}_finished"), &self.only_first_finished)?;
        map.serialize_entry(&format!("only_{b}_finished"), &self.only_second_finished)?;
        map.serialize_entry("neither_finished", &self.neither_finished)?;
        map.serialize_entry("compared", &self.compared)?;
        map.serialize_entry(&format!("{a}_win_rate"), &self.win_rate)?;
        map.serialize_entry(
            &format!("{a}_win_rate_both_finished"),
            &self.win_rate_both_finished,
        )?;
        map.end()
    }
}

/// The ADRC's score on one run: 1 won, ½ tie, 0 lost; `None` when neither
/// controller finished. A controller that did not finish loses.
pub(crate) fn adrc_score(adrc: Option<f64>, smc: Option<f64>) -> Option<f64> {
    match (adrc, smc) {
        (Some(a), Some(s)) => Some(if a < s {
            1.0
        } else if a == s {
            0.5
        } else {
            0.0
        }),
        (Some(_), None) => Some(1.0),
        (None, Some(_)) => Some(0.0),
        (None, None) => None,
    }
}

/// Per metric column `m` in `metrics`, the mean ADRC score over `records`
/// (NaN without a counted run); `both_only` counts the runs both finished only.
fn win_rates(records: &[RunRecord], metrics: &[(usize, String)], both_only: bool) -> Ordered<f64> {
    pair_win_rates(records, metrics, both_only, (0, 1))
}

/// [`win_rates`] of controller `pair.0` over controller `pair.1` (indices
/// into each record's controllers).
fn pair_win_rates(
    records: &[RunRecord],
    metrics: &[(usize, String)],
    both_only: bool,
    (a, b): (usize, usize),
) -> Ordered<f64> {
    let finished = |r: &RunRecord, c: usize| r.controllers[c].end == EndReason::Finished;
    Ordered(
        metrics
            .iter()
            .map(|(m, name)| {
                let value = |r: &RunRecord, c: usize| {
                    finished(r, c).then(|| r.controllers[c].metrics[*m].as_f64())
                };
                // A finished run whose metric is null (NaN: not defined
                // for it, e.g. a path metric off a path) decides nothing.
                let undefined =
                    |r: &RunRecord| [a, b].iter().any(|&c| value(r, c).is_some_and(f64::is_nan));
                let scores: Vec<f64> = records
                    .iter()
                    .filter(|r| !both_only || (finished(r, a) && finished(r, b)))
                    .filter(|r| !undefined(r))
                    .filter_map(|r| adrc_score(value(r, a), value(r, b)))
                    .collect();
                let rate = scores.iter().sum::<f64>() / scores.len() as f64;
                (name.clone(), rate)
            })
            .collect(),
    )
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
    /// Per controller (`adrc`, `smc`, or the campaign's lineup).
    pub controllers: Ordered<ControllerSummary>,
    /// The first two controllers on the same draws (ADRC vs SMC by
    /// default; not written for a campaign of one controller).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paired: Option<PairedSummary>,
    /// The path follower (ALOS) against each trajectory tracker on the same
    /// draws, on the path metrics (empty, and then not written, for a
    /// campaign without `[controller.alos]`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub path_following: Vec<PathPair>,
}

/// The path follower against one trajectory tracker on the path metrics.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PathPair {
    /// The path follower (`alos`).
    pub follower: String,
    /// The trajectory tracker (`adrc`, `smc`).
    pub tracker: String,
    /// Runs both finished.
    pub both_finished: usize,
    /// Per path metric, the share of the runs at least one finished that
    /// the follower wins (the rule of `adrc_win_rate`).
    pub follower_win_rate: Ordered<f64>,
    /// The same over the runs both finished.
    pub follower_win_rate_both_finished: Ordered<f64>,
}

/// The metrics the path follower is compared on.
pub const PATH_METRICS: [&str; 3] = ["path_cross_rms", "path_vertical_rms", "path_max"];

/// Metric names and kinds in the order of [`Metrics::entries`].
pub(crate) fn metric_columns() -> Vec<(&'static str, MetricValue)> {
    Metrics::default().entries().to_vec()
}

/// Whether a paired win rate is computed for the metric: every numeric
/// one but the disturbance RMS values `D*_rms`, which describe the run.
fn compared(name: &str, kind: &MetricValue) -> bool {
    matches!(kind, MetricValue::Number(_)) && !(name.starts_with('D') && name.ends_with("_rms"))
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
        let lineup = campaign.lineup();
        let controllers = lineup
            .iter()
            .enumerate()
            .map(|(c, entrant)| {
                let parts: Vec<_> = records.iter().map(|r| &r.controllers[c]).collect();
                let finished: Vec<_> = parts
                    .iter()
                    .filter(|p| p.end == EndReason::Finished)
                    .collect();
                let mut ends = BTreeMap::new();
                for p in &parts {
                    *ends.entry(p.end.as_str().to_string()).or_insert(0) += 1;
                }
                let violated = columns
                    .iter()
                    .position(|(n, _)| *n == "barrier_violated")
                    .map_or(0, |m| {
                        parts
                            .iter()
                            .filter(|p| p.metrics[m] == MetricValue::Flag(Some(true)))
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
                    finished_share: finished.len() as f64 / parts.len() as f64,
                    diverged: parts.len() - finished.len(),
                    ends,
                    barrier_violation_rate: violated as f64 / parts.len() as f64,
                    metrics: Ordered(metrics),
                };
                (entrant.name().to_string(), summary)
            })
            .collect();
        let compared: Vec<(usize, String)> = columns
            .iter()
            .enumerate()
            .filter(|(_, (name, kind))| compared(name, kind))
            .map(|(m, (name, _))| (m, (*name).to_string()))
            .collect();
        let count = |adrc: bool, smc: bool| {
            records
                .iter()
                .filter(|r| {
                    let f = |c: usize| r.controllers[c].end == EndReason::Finished;
                    f(0) == adrc && f(1) == smc
                })
                .count()
        };
        let paired = (lineup.len() >= 2).then(|| {
            let neither = count(false, false);
            PairedSummary {
                first: lineup[0].name().to_string(),
                second: lineup[1].name().to_string(),
                runs: records.len(),
                both_finished: count(true, true),
                only_first_finished: count(true, false),
                only_second_finished: count(false, true),
                neither_finished: neither,
                compared: records.len() - neither,
                win_rate: win_rates(records, &compared, false),
                win_rate_both_finished: win_rates(records, &compared, true),
            }
        });
        let path_metrics: Vec<(usize, String)> = columns
            .iter()
            .enumerate()
            .filter(|(_, (name, _))| PATH_METRICS.contains(name))
            .map(|(m, (name, _))| (m, (*name).to_string()))
            .collect();
        let follower = lineup.iter().position(Entrant::is_path_follower);
        let path_following = follower
            .map(|f| {
                (0..lineup.len())
                    .filter(|&t| t != f)
                    .take(2)
                    .map(|t| PathPair {
                        follower: lineup[f].name().to_string(),
                        tracker: lineup[t].name().to_string(),
                        both_finished: records
                            .iter()
                            .filter(|r| {
                                [f, t]
                                    .iter()
                                    .all(|&c| r.controllers[c].end == EndReason::Finished)
                            })
                            .count(),
                        follower_win_rate: pair_win_rates(records, &path_metrics, false, (f, t)),
                        follower_win_rate_both_finished: pair_win_rates(
                            records,
                            &path_metrics,
                            true,
                            (f, t),
                        ),
                    })
                    .collect()
            })
            .unwrap_or_default();
        Self {
            scenario: campaign.base().name.clone(),
            scenario_sha256: id.scenario_sha256.clone(),
            seed: id.seed,
            runs: id.runs,
            completed: records.len(),
            rules: RULES,
            parameters,
            controllers: Ordered(controllers),
            paired,
            path_following,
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
    /// Per trajectory tracker of the lineup (not the path follower), one
    /// point per time.
    pub controllers: Vec<(Entrant, Vec<EnvelopePoint>)>,
}

impl Envelope {
    /// The envelope of `records` of a campaign with `lineup` at `times`
    /// (the campaign's envelope times).
    pub fn compute(times: Vec<f64>, lineup: &[Entrant], records: &[RunRecord]) -> Self {
        let controllers = lineup
            .iter()
            .enumerate()
            .filter(|(_, entrant)| !entrant.is_path_follower())
            .map(|(c, entrant)| {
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
                (entrant.clone(), points)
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
    fn a_run_one_controller_did_not_finish_is_lost_by_it() {
        assert_eq!(adrc_score(Some(1.0), Some(2.0)), Some(1.0));
        assert_eq!(adrc_score(Some(2.0), Some(2.0)), Some(0.5));
        assert_eq!(adrc_score(Some(3.0), Some(2.0)), Some(0.0));
        // Whatever the unfinished run's partial value: it loses.
        assert_eq!(adrc_score(Some(9.0), None), Some(1.0));
        assert_eq!(adrc_score(None, Some(1e-9)), Some(0.0));
        assert_eq!(adrc_score(None, None), None);
    }

    /// A record of two controllers with one metric value each (`None`: ended early).
    fn record(run: u64, adrc: Option<f64>, smc: Option<f64>) -> RunRecord {
        let part = |value: Option<f64>| {
            let mut metrics = vec![MetricValue::Number(0.0); metric_columns().len()];
            metrics[0] = MetricValue::Number(value.unwrap_or(1e-12));
            super::super::ControllerRecord {
                controller: Entrant::Builtin(crate::ControllerKind::Adrc),
                end: if value.is_some() {
                    EndReason::Finished
                } else {
                    EndReason::BarrierLost
                },
                end_time: 1.0,
                detail: String::new(),
                metrics,
                ratio: Vec::new(),
            }
        };
        RunRecord {
            run,
            values: Vec::new(),
            controllers: vec![part(adrc), part(smc)],
        }
    }

    #[test]
    fn win_rates_count_early_ends_as_losses_and_skip_runs_neither_finished() {
        // ADRC: wins run 0, loses run 1 on the value, did not finish run 2
        // (its tiny partial value must not win it), finished alone run 3;
        // nobody finished run 4.
        let records = [
            record(0, Some(1.0), Some(2.0)),
            record(1, Some(3.0), Some(2.0)),
            record(2, None, Some(5.0)),
            record(3, Some(4.0), None),
            record(4, None, None),
        ];
        let name = metric_columns()[0].0.to_string();
        let metrics = [(0, name.clone())];
        let all = win_rates(&records, &metrics, false);
        assert_eq!(all.get(&name), Some(&0.5), "2 of 4 compared runs won");
        let both = win_rates(&records, &metrics, true);
        assert_eq!(both.get(&name), Some(&0.5), "1 of the 2 runs both finished");
        let only_early = [record(0, None, Some(1.0)), record(1, None, Some(1.0))];
        assert_eq!(
            win_rates(&only_early, &metrics, false).get(&name),
            Some(&0.0)
        );
        assert!(
            win_rates(&only_early, &metrics, true)
                .get(&name)
                .is_some_and(|r| r.is_nan())
        );
    }

    /// A metric null for a controller that finished (not defined for the
    /// run) decides nothing: null everywhere gives a null win rate, not a
    /// loss of every run.
    #[test]
    fn a_null_metric_of_a_finished_run_is_not_counted() {
        let name = metric_columns()[0].0.to_string();
        let metrics = [(0, name.clone())];
        let null = [
            record(0, Some(f64::NAN), Some(f64::NAN)),
            record(1, Some(f64::NAN), Some(f64::NAN)),
        ];
        for both in [false, true] {
            assert!(
                win_rates(&null, &metrics, both)
                    .get(&name)
                    .is_some_and(|r| r.is_nan())
            );
        }
        // One side null, or the only finisher null: not counted either.
        let mixed = [
            record(0, Some(f64::NAN), Some(2.0)),
            record(1, None, Some(f64::NAN)),
            record(2, Some(1.0), Some(2.0)),
        ];
        assert_eq!(win_rates(&mixed, &metrics, false).get(&name), Some(&1.0));
        // The path metrics are compared like every controller metric; only
        // the disturbance RMS values are not.
        let kinds = metric_columns();
        let kind = |n: &str| kinds.iter().find(|(m, _)| *m == n).unwrap().1;
        assert!(compared("path_cross_rms", &kind("path_cross_rms")));
        assert!(!compared("Du_rms", &kind("Du_rms")));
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
