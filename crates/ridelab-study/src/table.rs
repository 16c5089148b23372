//! A table of results — named columns of real values, counts or flags — as a study
//! returns it where the command line writes a CSV file. One writer, [`Table::write_csv`],
//! gives every such file its form: a header row, then one row per entry, reals in
//! shortest round-trip form ([`crate::output::num`]), counts as integers, flags as
//! `true`/`false`, names as they are, and a missing value as an empty field.

use serde::Serialize;

/// The values of one column.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Column {
    /// Real values (in the unit of the column; NaN and ±∞ are written `NaN`, `inf`, `-inf`).
    Real(Vec<f64>),
    /// Real values that may be missing (`None`: an empty field).
    MaybeReal(Vec<Option<f64>>),
    /// Counts and indices.
    Count(Vec<u64>),
    /// Counts that may be missing (`None`: an empty field).
    MaybeCount(Vec<Option<u64>>),
    /// Flags.
    Flag(Vec<bool>),
    /// Names (written as they are: a name holds no comma, quote or line break).
    Text(Vec<String>),
}

impl Column {
    /// The number of entries.
    pub fn len(&self) -> usize {
        match self {
            Self::Real(v) => v.len(),
            Self::MaybeReal(v) => v.len(),
            Self::Count(v) => v.len(),
            Self::MaybeCount(v) => v.len(),
            Self::Flag(v) => v.len(),
            Self::Text(v) => v.len(),
        }
    }

    /// Whether the column has no entries.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Entry `i` as the CSV field writes it.
    fn field(&self, i: usize) -> String {
        match self {
            Self::Real(v) => crate::output::num(v[i]),
            Self::MaybeReal(v) => v[i].map(crate::output::num).unwrap_or_default(),
            Self::Count(v) => v[i].to_string(),
            Self::MaybeCount(v) => v[i].map(|c| c.to_string()).unwrap_or_default(),
            Self::Flag(v) => v[i].to_string(),
            Self::Text(v) => v[i].clone(),
        }
    }
}

/// Columns of equal length, in order, each with its name.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Table {
    /// `(name, values)` in the order of the file's columns.
    pub columns: Vec<(String, Column)>,
}

impl Table {
    /// A table without columns.
    pub fn new() -> Self {
        Self::default()
    }

    /// Append a column; every column must have the same length (checked in debug builds).
    pub fn push(&mut self, name: impl Into<String>, column: Column) {
        debug_assert!(
            self.columns
                .first()
                .is_none_or(|(_, c)| c.len() == column.len()),
            "a column of another length"
        );
        self.columns.push((name.into(), column));
    }

    /// The column named `name`.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, c)| c)
    }

    /// The column names, in order.
    pub fn names(&self) -> Vec<&str> {
        self.columns.iter().map(|(n, _)| n.as_str()).collect()
    }

    /// The number of rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |(_, c)| c.len())
    }

    /// Every `n`-th row (`k = 0, n, 2n, …`; `n ≥ 1`).
    pub fn every(&self, n: usize) -> Self {
        fn pick<T: Clone>(v: &[T], n: usize) -> Vec<T> {
            v.iter().step_by(n).cloned().collect()
        }
        let n = n.max(1);
        Self {
            columns: self
                .columns
                .iter()
                .map(|(name, c)| {
                    let c = match c {
                        Column::Real(v) => Column::Real(pick(v, n)),
                        Column::MaybeReal(v) => Column::MaybeReal(pick(v, n)),
                        Column::Count(v) => Column::Count(pick(v, n)),
                        Column::MaybeCount(v) => Column::MaybeCount(pick(v, n)),
                        Column::Flag(v) => Column::Flag(pick(v, n)),
                        Column::Text(v) => Column::Text(pick(v, n)),
                    };
                    (name.clone(), c)
                })
                .collect(),
        }
    }

    /// Write the table as CSV (header row, then the rows; `\n` line ends).
    pub fn write_csv(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        self.write_csv_rows(w, true)
    }

    /// The rows of [`Self::write_csv`], after the header row when `header`: a file
    /// written in pieces, tables of the same columns one after the other, is the CSV of
    /// the tables' rows in one table.
    pub fn write_csv_rows(&self, w: &mut dyn std::io::Write, header: bool) -> std::io::Result<()> {
        let mut out = crate::output::csv_writer(w);
        if header {
            out.write_record(self.columns.iter().map(|(n, _)| n.as_str()))?;
        }
        for i in 0..self.rows() {
            out.write_record(self.columns.iter().map(|(_, c)| c.field(i)))?;
        }
        out.flush()?;
        Ok(())
    }

    /// The CSV text of [`Self::write_csv`].
    pub fn to_csv(&self) -> String {
        let mut bytes = Vec::new();
        self.write_csv(&mut bytes)
            .expect("writing into memory does not fail");
        String::from_utf8(bytes).expect("the fields are UTF-8")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_has_the_documented_form() {
        let mut t = Table::new();
        t.push("id", Column::Count(vec![0, 1]));
        t.push("x", Column::Real(vec![0.1, f64::NAN]));
        t.push("hv", Column::MaybeReal(vec![None, Some(2.5e-7)]));
        t.push("ok", Column::Flag(vec![true, false]));
        t.push("n", Column::MaybeCount(vec![Some(3), None]));
        t.push("kind", Column::Text(vec!["smc".into(), "lqr".into()]));
        assert_eq!(
            t.to_csv(),
            "id,x,hv,ok,n,kind\n0,0.1,,true,3,smc\n1,NaN,2.5e-7,false,,lqr\n"
        );
        assert_eq!(t.rows(), 2);
        assert_eq!(
            t.every(2).to_csv(),
            "id,x,hv,ok,n,kind\n0,0.1,,true,3,smc\n"
        );
        assert_eq!(t.names(), ["id", "x", "hv", "ok", "n", "kind"]);
        assert_eq!(
            t.column("hv"),
            Some(&Column::MaybeReal(vec![None, Some(2.5e-7)]))
        );
        // a header alone for an empty table
        let mut e = Table::new();
        e.push("a", Column::Real(vec![]));
        assert_eq!(e.to_csv(), "a\n");
    }
}
