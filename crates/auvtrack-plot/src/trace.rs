//! One recorded run as named columns (the CSV column names of the run
//! outputs, `docs/model.md` §21): the figures look quantities up by name, so
//! any controller or vehicle can be drawn. A figure or panel whose columns a
//! run lacks leaves that run out; extra columns are ignored unless a figure
//! knows them.

use crate::PlotError;

/// How a run ended before its planned duration, marked on every time axis.
#[derive(Clone, Debug, PartialEq)]
pub struct RunEnd {
    /// Time of the last recorded sample \[s\].
    pub t: f64,
    /// Why the run ended, in a few words (e.g. "barrier lost: |e| reached kb").
    pub reason: String,
}

/// One labelled run: equally long columns of values, each under its CSV
/// column name, stored column by column. The column `t` (time \[s\],
/// ascending) is required.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    label: String,
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
    end: Option<RunEnd>,
}

impl Trace {
    /// A trace from `names` and `columns` (same order). Errors: a name
    /// given twice, columns of different lengths, no column `t`.
    pub fn new(
        label: impl Into<String>,
        names: Vec<String>,
        columns: Vec<Vec<f64>>,
    ) -> Result<Self, PlotError> {
        let label = label.into();
        let bad = |message: String| PlotError::BadTrace {
            label: label.clone(),
            message,
        };
        if names.len() != columns.len() {
            return Err(bad(format!(
                "{} column names for {} columns",
                names.len(),
                columns.len()
            )));
        }
        for (i, name) in names.iter().enumerate() {
            if names[..i].contains(name) {
                return Err(bad(format!("column `{name}` is given twice")));
            }
        }
        if !names.iter().any(|n| n == "t") {
            return Err(bad("there is no time column `t`".to_string()));
        }
        let len = columns.first().map_or(0, Vec::len);
        if let Some((name, column)) = names.iter().zip(&columns).find(|(_, c)| c.len() != len) {
            return Err(bad(format!(
                "column `{name}` has {} values, column `{}` has {len}",
                column.len(),
                names[0]
            )));
        }
        Ok(Self {
            label,
            names,
            columns,
            end: None,
        })
    }

    /// A trace from rows of values in the order of `names`, e.g. a CSV
    /// file's rows or `Sample::row()` under `Sample::COLUMNS`. Errors as
    /// [`Trace::new`], and a row of the wrong width (naming the row).
    pub fn from_rows<R: AsRef<[f64]>>(
        label: impl Into<String>,
        names: &[&str],
        rows: impl IntoIterator<Item = R>,
    ) -> Result<Self, PlotError> {
        let label = label.into();
        let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
        for (i, row) in rows.into_iter().enumerate() {
            let row = row.as_ref();
            if row.len() != names.len() {
                return Err(PlotError::BadTrace {
                    label,
                    message: format!(
                        "row {i} has {} values for {} columns",
                        row.len(),
                        names.len()
                    ),
                });
            }
            for (column, &value) in columns.iter_mut().zip(row) {
                column.push(value);
            }
        }
        let names = names.iter().map(|n| (*n).to_string()).collect();
        Self::new(label, names, columns)
    }

    /// Add the column `name`. Errors: the name exists already, or the
    /// length differs from the other columns'.
    pub fn push_column(
        &mut self,
        name: impl Into<String>,
        values: Vec<f64>,
    ) -> Result<(), PlotError> {
        let name = name.into();
        let message = if self.names.contains(&name) {
            format!("column `{name}` is given twice")
        } else if values.len() != self.len() {
            format!(
                "column `{name}` has {} values, the others {}",
                values.len(),
                self.len()
            )
        } else {
            self.names.push(name);
            self.columns.push(values);
            return Ok(());
        };
        Err(PlotError::BadTrace {
            label: self.label.clone(),
            message,
        })
    }

    /// The same trace, marked as ended early at `t` for `reason`.
    #[must_use]
    pub fn ended_early(mut self, t: f64, reason: impl Into<String>) -> Self {
        self.end = Some(RunEnd {
            t,
            reason: reason.into(),
        });
        self
    }

    /// Legend label of the run.
    pub fn label(&self) -> &str {
        &self.label
    }

    /// The column names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The values of column `name`, if the run has it.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let i = self.names.iter().position(|n| n == name)?;
        Some(&self.columns[i])
    }

    /// Whether the run has every column of `names`.
    pub fn has(&self, names: &[&str]) -> bool {
        names.iter().all(|n| self.column(n).is_some())
    }

    /// The time column.
    pub fn t(&self) -> &[f64] {
        self.column("t").unwrap_or(&[])
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// No samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The early end, if the run ended before its duration.
    pub fn end(&self) -> Option<&RunEnd> {
        self.end.as_ref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_are_found_by_name_and_rows_transposed() {
        let trace = Trace::from_rows("A", &["t", "x"], [[0.0, 1.0], [0.1, 2.0]]).unwrap();
        assert_eq!(trace.column("x"), Some(&[1.0, 2.0][..]));
        assert_eq!(trace.t(), &[0.0, 0.1]);
        assert!(trace.column("kb").is_none());
        assert!(trace.has(&["t", "x"]) && !trace.has(&["x", "kb"]));
        assert_eq!(trace.len(), 2);
    }

    #[test]
    fn inconsistent_input_is_an_error_naming_the_run_and_column() {
        let e = Trace::from_rows("A", &["t", "x"], [vec![0.0, 1.0], vec![0.1]]).unwrap_err();
        assert!(
            e.to_string().contains("\"A\"") && e.to_string().contains("row 1"),
            "{e}"
        );
        let e = Trace::from_rows("A", &["x"], [[1.0]]).unwrap_err();
        assert!(e.to_string().contains("`t`"), "{e}");
        let e = Trace::from_rows("A", &["t", "t"], [[1.0, 1.0]]).unwrap_err();
        assert!(e.to_string().contains("twice"), "{e}");
        let mut ok = Trace::from_rows("A", &["t"], [[0.0]]).unwrap();
        let e = ok.push_column("kb", vec![1.0, 2.0]).unwrap_err();
        assert!(e.to_string().contains("`kb`"), "{e}");
        ok.push_column("kb", vec![1.0]).unwrap();
        assert_eq!(ok.column("kb"), Some(&[1.0][..]));
    }
}
