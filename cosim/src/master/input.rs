//! Input signals for plain simulation, read from CSV (`time,<input names>`) and evaluated the
//! way FMPy's `Input` class does: for continuous Real inputs, linear interpolation between
//! samples, the first value held before the first sample and the last held after the last,
//! and at a repeated time (a step in the signal) the value after the step; for discrete ones
//! (Integer, Enumeration, Boolean, and Reals of variability discrete or tunable, see
//! [`InputKind`]), the value of the last sample at or before t (within FMPy's
//! `math.isclose`, a relative 1e-9), held until the next.

use std::path::{Path, PathBuf};

/// Why an input CSV was rejected; every message names the file and, where it applies, the
/// line and column.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The file cannot be read.
    #[error("cannot read input file {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// The content is malformed.
    #[error("input file {path}, line {line}: {reason}")]
    Malformed {
        /// The file.
        path: PathBuf,
        /// 1-based line number (the header is line 1).
        line: u64,
        /// What is wrong.
        reason: String,
    },
}

/// What an input column feeds, which decides how its cells are checked and how it is
/// applied between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputKind {
    /// A continuous Real: interpolated linearly.
    Continuous,
    /// A Real of variability discrete or tunable: the last sample, held.
    DiscreteReal,
    /// An Integer or Enumeration: the last sample, held; cells are whole 32-bit numbers.
    Integer,
    /// A Boolean: the last sample, held; cells are 0, 1, `true` or `false` (any case).
    Boolean,
}

/// FMPy's `math.isclose` of time points (relative tolerance 1e-9, no absolute one).
fn isclose(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// Sampled input signals: a non-decreasing time column and one value column per input.
#[derive(Debug, Clone, PartialEq)]
pub struct InputTable {
    names: Vec<String>,
    time: Vec<f64>,
    /// `values[c][i]`: column c at sample i (`true`/`false` read as 1 and 0).
    values: Vec<Vec<f64>>,
    /// How each column is applied (all [`InputKind::Continuous`] until [`Self::with_kinds`]).
    kinds: Vec<InputKind>,
    /// The file line of each sample, for messages.
    lines: Vec<u64>,
    /// Per column, the line of the first `true`/`false` cell, if any.
    literal_booleans: Vec<Option<u64>>,
    /// Where the table was read from, for messages.
    source: PathBuf,
}

/// The most columns (`time` included) an input CSV may have.
pub const MAX_INPUT_COLUMNS: usize = 10_000;

impl InputTable {
    /// Reads a CSV file whose header is `time` followed by input names (names may be
    /// double-quoted, as FMPy writes them) and whose cells are finite numbers, with a
    /// non-decreasing time column and at least one row.
    pub fn from_csv(path: &Path) -> Result<Self, InputError> {
        Self::from_csv_text(&Self::read_csv_text(path)?, path)
    }

    /// The text of the CSV file at `path`, read once (up to
    /// [`atomic_write::MAX_INPUT_FILE_BYTES`]) as [`InputTable::from_csv`] reads it, for a
    /// caller that parses it with [`InputTable::from_csv_text`] and keeps it, e.g. to pass it
    /// on to another process.
    pub fn read_csv_text(path: &Path) -> Result<String, InputError> {
        atomic_write::read_to_string_capped(path, atomic_write::MAX_INPUT_FILE_BYTES).map_err(
            |source| InputError::Read {
                path: path.to_owned(),
                source,
            },
        )
    }

    /// Parses CSV `text` as [`InputTable::from_csv`] does; `source` names it in errors.
    pub fn from_csv_text(text: &str, source: &Path) -> Result<Self, InputError> {
        let mut table = Self::parse(text).map_err(|(line, reason)| InputError::Malformed {
            path: source.to_owned(),
            line,
            reason,
        })?;
        table.source = source.to_owned();
        Ok(table)
    }

    /// The table with column `c` applied as `kinds[c]` says, after checking that every cell
    /// of an Integer column is a whole 32-bit number and of a Boolean column 0 or 1, and that
    /// only Boolean columns have `true`/`false` cells; errors name the file, the line and the
    /// column. `kinds` has one entry per column (see [`Self::names`]).
    pub fn with_kinds(mut self, kinds: &[InputKind]) -> Result<Self, InputError> {
        assert_eq!(kinds.len(), self.names.len(), "one input kind per column");
        for (c, &kind) in kinds.iter().enumerate() {
            let name = &self.names[c];
            let bad = |line: u64, reason: String| InputError::Malformed {
                path: self.source.clone(),
                line,
                reason,
            };
            if let (Some(line), false) = (self.literal_booleans[c], kind == InputKind::Boolean) {
                return Err(bad(
                    line,
                    format!("{name} is not a Boolean input, but the cell is true or false"),
                ));
            }
            for (&v, &line) in self.values[c].iter().zip(&self.lines) {
                let fits = match kind {
                    InputKind::Continuous | InputKind::DiscreteReal => true,
                    InputKind::Integer => {
                        v.fract() == 0.0 && (f64::from(i32::MIN)..=f64::from(i32::MAX)).contains(&v)
                    }
                    InputKind::Boolean => v == 0.0 || v == 1.0,
                };
                if !fits {
                    let what = if kind == InputKind::Integer {
                        "an Integer input takes whole numbers of 32 bits"
                    } else {
                        "a Boolean input takes 0, 1, true or false"
                    };
                    return Err(bad(line, format!("{name} = {v}: {what}")));
                }
            }
        }
        self.kinds = kinds.to_vec();
        Ok(self)
    }

    /// Parses CSV text (see [`InputTable::from_csv`]); errors carry line and reason.
    fn parse(text: &str) -> Result<Self, (u64, String)> {
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let header = reader
            .headers()
            .map_err(|e| (1, format!("unreadable header: {e}")))?
            .clone();
        let columns: Vec<String> = header.iter().map(str::to_owned).collect();
        match columns.first().map(String::as_str) {
            Some("time") => {}
            Some(other) => return Err((1, format!("first column is `{other}`, expected `time`"))),
            None => return Err((1, "the file is empty (no header)".into())),
        }
        if columns.len() < 2 {
            return Err((1, "no input columns after `time`".into()));
        }
        if columns.len() > MAX_INPUT_COLUMNS {
            return Err((
                1,
                format!(
                    "{} columns, more than the limit of {MAX_INPUT_COLUMNS}",
                    columns.len()
                ),
            ));
        }
        let mut seen = std::collections::HashSet::with_capacity(columns.len());
        for (i, name) in columns.iter().enumerate() {
            if name.is_empty() {
                return Err((1, format!("column {} has an empty name", i + 1)));
            }
            if !seen.insert(name.as_str()) {
                return Err((1, format!("column `{name}` appears twice")));
            }
        }
        let mut time = Vec::new();
        let mut lines = Vec::new();
        let mut values = vec![Vec::new(); columns.len() - 1];
        let mut literal_booleans = vec![None; columns.len() - 1];
        for record in reader.records() {
            let record = record.map_err(|e| {
                let line = e.position().map_or(0, |p| p.line());
                (line, format!("malformed CSV: {e}"))
            })?;
            let line = record.position().map_or(0, |p| p.line());
            if record.len() != columns.len() {
                return Err((
                    line,
                    format!(
                        "{} cells, expected {} ({})",
                        record.len(),
                        columns.len(),
                        columns.join(",")
                    ),
                ));
            }
            lines.push(line);
            for (c, cell) in record.iter().enumerate() {
                let literal = match cell.to_ascii_lowercase().as_str() {
                    "true" if c > 0 => Some(1.0),
                    "false" if c > 0 => Some(0.0),
                    _ => None,
                };
                if literal.is_some() {
                    literal_booleans[c - 1].get_or_insert(line);
                }
                let v: f64 = match literal {
                    Some(v) => v,
                    None => cell
                        .parse()
                        .map_err(|_| (line, format!("{} `{cell}` is not a number", columns[c])))?,
                };
                if !v.is_finite() {
                    return Err((line, format!("{} = {cell} is not finite", columns[c])));
                }
                if c == 0 {
                    if let Some(&prev) = time.last() {
                        if v < prev {
                            return Err((
                                line,
                                format!("time {v} is before the previous row's time {prev} (time must not decrease)"),
                            ));
                        }
                    }
                    time.push(v);
                } else {
                    values[c - 1].push(v);
                }
            }
        }
        if time.is_empty() {
            return Err((2, "no data rows".into()));
        }
        Ok(Self {
            kinds: vec![InputKind::Continuous; values.len()],
            names: columns[1..].to_vec(),
            time,
            values,
            lines,
            literal_booleans,
            source: PathBuf::new(),
        })
    }

    /// How each input column is applied, in column order.
    pub fn kinds(&self) -> &[InputKind] {
        &self.kinds
    }

    /// Input names, in column order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Writes the input values at `t` into `out` (one per column, see the
    /// [module docs](self) for the interpolation).
    pub fn values_at(&self, t: f64, out: &mut [f64]) {
        let time = &self.time;
        let n = time.len();
        let column = |i: usize, out: &mut [f64]| {
            for (o, col) in out.iter_mut().zip(&self.values) {
                *o = col[i];
            }
        };
        if n < 2 {
            return column(0, out);
        }
        // First index with time[i] >= t (numpy's searchsorted, side='left').
        let mut i0 = time.partition_point(|&x| x < t);
        if i0 == 0 {
            return column(0, out);
        }
        if i0 == n {
            return column(n - 1, out);
        }
        // Discrete columns: the last sample at or before t (FMPy's after-event rule).
        let mut last = i0 - 1;
        while last + 1 < n && (time[last + 1] < t || isclose(t, time[last + 1])) {
            last += 1;
        }
        let discrete = |out: &mut [f64]| {
            for ((o, col), kind) in out.iter_mut().zip(&self.values).zip(&self.kinds) {
                if *kind != InputKind::Continuous {
                    *o = col[last];
                }
            }
        };
        if t == time[i0] && i0 < n - 1 && time[i0] == time[i0 + 1] {
            while i0 < n - 1 && time[i0] == time[i0 + 1] {
                i0 += 1;
            }
            column(i0, out);
            return discrete(out);
        }
        let (i0, i1) = (i0 - 1, i0);
        let (t0, t1) = (time[i0], time[i1]);
        // The same arithmetic as FMPy, so both give the same bits.
        let w0 = (t1 - t) / (t1 - t0);
        let w1 = 1.0 - w0;
        for (o, col) in out.iter_mut().zip(&self.values) {
            *o = w0 * col[i0] + w1 * col[i1];
        }
        discrete(out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> InputTable {
        InputTable::parse(text).unwrap()
    }

    fn at(t: &InputTable, time: f64) -> f64 {
        let mut out = [f64::NAN];
        t.values_at(time, &mut out);
        out[0]
    }

    #[test]
    fn interpolates_linearly_holds_ends_and_takes_the_value_after_a_step() {
        let t = table("\"time\",\"tau1\"\n0,0\n1,10\n2,10\n2,-4\n3,-4\n");
        assert_eq!(t.names(), &["tau1".to_owned()]);
        assert_eq!(at(&t, -1.0), 0.0);
        assert_eq!(at(&t, 0.0), 0.0);
        assert_eq!(at(&t, 0.25), 2.5);
        assert_eq!(at(&t, 1.0), 10.0);
        assert_eq!(at(&t, 1.5), 10.0);
        assert_eq!(at(&t, 2.0), -4.0);
        assert_eq!(at(&t, 2.5), -4.0);
        assert_eq!(at(&t, 7.0), -4.0);
    }

    #[test]
    fn discrete_columns_hold_the_last_row_at_or_before_t() {
        let t = table("time,u,n,b\n0,0,1,false\n1,10,3,TRUE\n2,20,-2,0\n")
            .with_kinds(&[
                InputKind::Continuous,
                InputKind::Integer,
                InputKind::Boolean,
            ])
            .unwrap();
        let at = |time: f64| {
            let mut out = [f64::NAN; 3];
            t.values_at(time, &mut out);
            out
        };
        assert_eq!(at(-1.0), [0.0, 1.0, 0.0]);
        assert_eq!(at(0.5), [5.0, 1.0, 0.0]);
        assert_eq!(at(1.0), [10.0, 3.0, 1.0]);
        // Within FMPy's isclose (relative 1e-9) of a sample counts as at it.
        assert_eq!(at(2.0 - 1e-10)[1..], [-2.0, 0.0]);
        assert_eq!(at(1.999)[1..], [3.0, 1.0]);
        assert_eq!(at(9.0), [20.0, -2.0, 0.0]);
    }

    #[test]
    fn integer_and_boolean_cells_are_checked_naming_file_line_and_column() {
        let kinds = [InputKind::Integer, InputKind::Boolean];
        for (text, line, want) in [
            (
                "time,n,b\n0,1,0\n1,1.5,0\n",
                3,
                "n = 1.5: an Integer input takes whole numbers",
            ),
            (
                "time,n,b\n0,1,2\n",
                2,
                "b = 2: a Boolean input takes 0, 1, true or false",
            ),
            ("time,n,b\n0,3e9,1\n", 2, "n = 3000000000"),
            ("time,n,b\n0,true,1\n", 2, "n is not a Boolean input"),
        ] {
            let err = InputTable::from_csv_text(text, Path::new("in.csv"))
                .unwrap()
                .with_kinds(&kinds)
                .unwrap_err()
                .to_string();
            assert!(
                err.contains(&format!("in.csv, line {line}: ")) && err.contains(want),
                "{text:?}: {err}"
            );
        }
    }

    #[test]
    fn a_single_row_is_held() {
        let t = table("time,u\n0.5,3\n");
        assert_eq!(at(&t, 0.0), 3.0);
        assert_eq!(at(&t, 9.0), 3.0);
    }

    #[test]
    fn malformed_files_name_line_column_and_problem() {
        let cases = [
            ("", 1, "empty"),
            ("t,u\n0,1\n", 1, "first column is `t`"),
            ("time\n0\n", 1, "no input columns"),
            ("time,u,u\n0,1,2\n", 1, "`u` appears twice"),
            ("time,u\n", 2, "no data rows"),
            ("time,u\n0,1\n1,x\n", 3, "u `x` is not a number"),
            ("time,u\n0,1\n1,NaN\n", 3, "u = NaN is not finite"),
            ("time,u\n0,1\n1\n", 3, "1 cells, expected 2"),
            ("time,u\n1,1\n0.5,1\n", 3, "time 0.5 is before"),
        ];
        for (text, line, want) in cases {
            let (got_line, reason) = InputTable::parse(text).unwrap_err();
            assert!(reason.contains(want), "{text:?}: {reason:?} lacks {want:?}");
            assert_eq!(got_line, line, "{text:?}: {reason}");
        }
    }

    #[test]
    fn file_errors_name_the_file() {
        let err = InputTable::from_csv(Path::new("/nonexistent/in.csv")).unwrap_err();
        assert!(err.to_string().contains("/nonexistent/in.csv"), "{err}");
    }
}
