//! The plotted data of a report: display decimation that keeps extrema,
//! and a store of columns aligned to shared time axes (what uPlot draws).
//!
//! Decimation: a trace with more than [`MAX_ROWS`] rows is cut into
//! [`BUCKETS`] buckets of consecutive rows; each bucket is shown by two
//! rows, at the times of its first and last sample, holding each series'
//! minimum and maximum in the order they occur. Every peak keeps its value;
//! its time moves by less than one bucket (duration / 2000, under a pixel of
//! a full-width plot). Traces up to [`MAX_ROWS`] rows are shown as recorded.

use super::format::compact;

/// Traces longer than this are decimated for display.
pub(crate) const MAX_ROWS: usize = 4000;
/// Buckets of a decimated trace (two display rows each).
pub(crate) const BUCKETS: usize = 2000;

/// How one trace's rows are shown: `None` as recorded, else the row ranges
/// of the buckets.
#[derive(Clone, Debug)]
pub(crate) struct Decimation {
    buckets: Option<Vec<(usize, usize)>>,
}

impl Decimation {
    /// The decimation of a trace of `rows` rows.
    pub fn for_rows(rows: usize) -> Self {
        if rows <= MAX_ROWS {
            return Self { buckets: None };
        }
        let buckets = (0..BUCKETS)
            .map(|b| (b * rows / BUCKETS, (b + 1) * rows / BUCKETS))
            .filter(|(a, b)| b > a)
            .collect();
        Self {
            buckets: Some(buckets),
        }
    }

    /// The displayed times of the time column `t`.
    pub fn times(&self, t: &[f64]) -> Vec<f64> {
        match &self.buckets {
            None => t.to_vec(),
            Some(buckets) => buckets
                .iter()
                .flat_map(|&(a, b)| [t[a], t[b - 1]])
                .collect(),
        }
    }

    /// The displayed values of `values` (same length as the time column).
    pub fn values(&self, values: &[f64]) -> Vec<f64> {
        match &self.buckets {
            None => values.to_vec(),
            Some(buckets) => buckets
                .iter()
                .flat_map(|&(a, b)| extremes(&values[a..b]))
                .collect(),
        }
    }
}

/// The minimum and maximum of the finite values of `v`, in the order they
/// occur (NaN twice when none is finite).
fn extremes(v: &[f64]) -> [f64; 2] {
    let mut lo: Option<(usize, f64)> = None;
    let mut hi: Option<(usize, f64)> = None;
    for (i, &x) in v.iter().enumerate().filter(|(_, x)| x.is_finite()) {
        if lo.is_none_or(|(_, l)| x < l) {
            lo = Some((i, x));
        }
        if hi.is_none_or(|(_, h)| x > h) {
            hi = Some((i, x));
        }
    }
    match (lo, hi) {
        (Some((i, l)), Some((j, h))) if i <= j => [l, h],
        (Some((_, l)), Some((_, h))) => [h, l],
        _ => [f64::NAN; 2],
    }
}

/// A shared time axis and the runs mapped onto it.
#[derive(Debug, Default)]
pub(crate) struct Axis {
    /// Sorted distinct display times.
    pub t: Vec<f64>,
}

impl Axis {
    /// The union of the display times of several runs.
    pub fn union(times: &[Vec<f64>]) -> Self {
        let mut t: Vec<f64> = times
            .iter()
            .flatten()
            .copied()
            .filter(|x| x.is_finite())
            .collect();
        t.sort_by(f64::total_cmp);
        t.dedup();
        Self { t }
    }

    /// `values` at display times `times`, spread onto this axis (NaN where
    /// the run has no sample).
    pub fn align(&self, times: &[f64], values: &[f64]) -> Vec<f64> {
        if times == self.t.as_slice() {
            return values.to_vec();
        }
        let mut out = vec![f64::NAN; self.t.len()];
        for (t, v) in times.iter().zip(values) {
            if let Ok(i) = self.t.binary_search_by(|x| x.total_cmp(t)) {
                out[i] = *v;
            }
        }
        out
    }
}

/// Columns of numbers, written as JSON arrays of four-digit numbers.
#[derive(Debug, Default)]
pub(crate) struct Store {
    columns: Vec<String>,
}

impl Store {
    /// Add a column; returns its index.
    pub fn push(&mut self, values: &[f64]) -> usize {
        let mut s = String::with_capacity(values.len() * 8 + 2);
        s.push('[');
        for (i, v) in values.iter().enumerate() {
            if i > 0 {
                s.push(',');
            }
            compact(*v, &mut s);
        }
        s.push(']');
        self.columns.push(s);
        self.columns.len() - 1
    }

    /// All columns as one JSON array.
    pub fn json(&self) -> String {
        let mut s = String::with_capacity(self.columns.iter().map(String::len).sum::<usize>() + 8);
        s.push('[');
        for (i, c) in self.columns.iter().enumerate() {
            if i > 0 {
                s.push_str(",\n");
            }
            s.push_str(c);
        }
        s.push(']');
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_traces_are_shown_as_recorded() {
        let d = Decimation::for_rows(1501);
        let t: Vec<f64> = (0..1501).map(|i| i as f64 * 0.1).collect();
        assert_eq!(d.times(&t), t);
    }

    #[test]
    fn decimation_keeps_every_peak_and_the_order_of_extremes() {
        let n = 100_001;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        // A slow sine with one narrow spike of height 7 and one dip of −5.
        let mut v: Vec<f64> = t.iter().map(|t| t.sin()).collect();
        v[31_337] = 7.0;
        v[77_001] = -5.0;
        v[500] = f64::NAN;
        let d = Decimation::for_rows(n);
        let (dt, dv) = (d.times(&t), d.values(&v));
        assert_eq!(dt.len(), 2 * BUCKETS);
        assert_eq!(dv.len(), 2 * BUCKETS);
        let max = dv.iter().copied().fold(f64::MIN, f64::max);
        let min = dv.iter().copied().fold(f64::MAX, f64::min);
        assert_eq!(max, 7.0);
        assert_eq!(min, -5.0);
        // The spike is shown within one bucket of its time.
        let i = dv.iter().position(|&x| x == 7.0).unwrap();
        assert!((dt[i] - t[31_337]).abs() <= (n as f64 / BUCKETS as f64) * 1e-3);
        // Times never go backwards.
        assert!(dt.windows(2).all(|w| w[0] <= w[1]));
        // A rising bucket shows its minimum first.
        assert_eq!(extremes(&[1.0, 2.0, 3.0]), [1.0, 3.0]);
        assert_eq!(extremes(&[3.0, 2.0, 1.0]), [3.0, 1.0]);
        assert!(extremes(&[f64::NAN]).iter().all(|x| x.is_nan()));
    }

    #[test]
    fn runs_of_different_lengths_share_one_axis() {
        let a = vec![0.0, 0.1, 0.2, 0.3];
        let b = vec![0.0, 0.1];
        let c = vec![0.0, 0.15];
        let axis = Axis::union(&[a.clone(), b.clone(), c.clone()]);
        assert_eq!(axis.t, [0.0, 0.1, 0.15, 0.2, 0.3]);
        let aligned = axis.align(&c, &[1.0, 2.0]);
        assert_eq!(aligned[0], 1.0);
        assert_eq!(aligned[2], 2.0);
        assert!(aligned[1].is_nan() && aligned[4].is_nan());
    }

    #[test]
    fn store_writes_json_arrays() {
        let mut s = Store::default();
        assert_eq!(s.push(&[1.0, f64::NAN, 0.25]), 0);
        assert_eq!(s.push(&[]), 1);
        let v: serde_json::Value = serde_json::from_str(&s.json()).unwrap();
        assert_eq!(v, serde_json::json!([[1, null, 0.25], []]));
    }
}
