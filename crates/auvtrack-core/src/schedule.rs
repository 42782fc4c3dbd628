//! A piecewise-constant input schedule (docs/model.md §15): rows
//! (t_i, value_i), row i applying from the first control sample at or
//! after t_i until the next row applies. Open-loop runs hold one.

use alloc::vec::Vec;

/// Rows (t, value) sorted by t; before the first row applies the schedule
/// has no value.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Schedule<T: Copy> {
    rows: Vec<(f64, T)>,
}

impl<T: Copy> Schedule<T> {
    /// The schedule of `rows`, which must be sorted by strictly increasing
    /// time (the scenario validation checks it; unsorted rows are sorted
    /// here, stably, so the result never depends on the input order of
    /// distinct times).
    pub fn new(mut rows: Vec<(f64, T)>) -> Self {
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        Self { rows }
    }

    /// The value of the last row with t_i ≤ `t` (the sample time k h), or
    /// `None` before the first row.
    pub fn at(&self, t: f64) -> Option<T> {
        let applied = self.rows.partition_point(|(ti, _)| *ti <= t);
        applied.checked_sub(1).map(|i| self.rows[i].1)
    }

    /// The rows.
    pub fn rows(&self) -> &[(f64, T)] {
        &self.rows
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    #[test]
    fn a_row_applies_from_its_time_until_the_next() {
        let s = Schedule::new(vec![(0.0, 1), (50.005, 2), (100.005, 3)]);
        assert_eq!(s.at(0.0), Some(1));
        assert_eq!(s.at(50.0), Some(1));
        assert_eq!(s.at(50.005), Some(2));
        assert_eq!(s.at(50.01), Some(2));
        assert_eq!(s.at(1e9), Some(3));
        let late = Schedule::new(vec![(2.0, 7)]);
        assert_eq!(late.at(1.99), None);
        assert_eq!(late.at(2.0), Some(7));
        assert_eq!(Schedule::<i32>::default().at(0.0), None);
    }
}
