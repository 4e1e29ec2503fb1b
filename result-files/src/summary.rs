//! `summary.csv`: one row of error measures per trial,
//! `trial,error_l1,error_max,error_rms1,error_rms2,...` (one `error_rms` column per joint),
//! numbers in their shortest exact form so that a reader gets the computed bits back.
//! Optional columns follow ([`SummaryColumns`]): the same measures of the noisy measurements
//! the controller saw (`measured_error_l1,measured_error_max,measured_error_rms1,...`, with
//! measurement noise), then the value of each drifting plant parameter in the trial (one
//! column named as the parameter).
//!
//! The file is a log. [`SummaryLog`] writes the header once and appends each trial's row
//! with a single `write`, so a process killed at any instant leaves whole rows; a crash of
//! the operating system may cut the rows that were not yet synced anywhere, or leave zeros
//! in their place. [`scan_summary`] reads the rows up to the first damaged line and says
//! where it is, so that a resume can drop it ([`crate::ilc_dir`]).

use super::number::push_exact;
use atomic_write::{read_capped, MAX_INPUT_FILE_BYTES};
use controller::TrialMetrics;
use std::fs::{File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Error measures of one trial as stored in `summary.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    /// 1-based trial number.
    pub trial: u64,
    /// Σ_k Σ_j |e_j(t_k)| · h over the grid k = 0..N.
    pub error_l1: f64,
    /// max over k and j of |e_j(t_k)|.
    pub error_max: f64,
    /// Per joint, sqrt(mean_k e_j(t_k)²).
    pub error_rms: Vec<f64>,
    /// The same measures of the error the controller measured (the noisy q), when the
    /// summary has those columns ([`SummaryColumns::measured`]).
    pub measured: Option<TrialMetrics>,
    /// The value of each parameter of [`SummaryColumns::parameters`] in this trial.
    pub parameters: Vec<f64>,
}

impl SummaryRow {
    /// The row of trial `trial` with the true error measures `metrics` and nothing else.
    pub fn new(trial: u64, metrics: &TrialMetrics) -> Self {
        Self {
            trial,
            error_l1: metrics.error_l1,
            error_max: metrics.error_max,
            error_rms: metrics.error_rms.clone(),
            measured: None,
            parameters: Vec::new(),
        }
    }
}

/// The columns of a `summary.csv`: the error measures of `n_joints` joints, optionally those
/// of the measured error, and the values of named parameters.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SummaryColumns {
    n_joints: usize,
    measured: bool,
    parameters: Vec<String>,
}

/// The prefix of the measured error's columns.
const MEASURED: &str = "measured_";

impl SummaryColumns {
    /// The true error measures of `n_joints` joints only (the summary of a run without
    /// measurement noise or drift).
    pub fn errors(n_joints: usize) -> Self {
        Self {
            n_joints,
            measured: false,
            parameters: Vec::new(),
        }
    }

    /// These columns and the measured error's (`measured_error_l1`, ...).
    pub fn with_measured(mut self) -> Self {
        self.measured = true;
        self
    }

    /// These columns and one per parameter of `names`, in that order.
    pub fn with_parameters(mut self, names: Vec<String>) -> Self {
        self.parameters = names;
        self
    }

    /// The number of joints.
    pub fn n_joints(&self) -> usize {
        self.n_joints
    }

    /// Whether the measured error has columns.
    pub fn measured(&self) -> bool {
        self.measured
    }

    /// The parameters with a column.
    pub fn parameters(&self) -> &[String] {
        &self.parameters
    }

    /// The names of the error measures' columns, each preceded by `prefix`.
    fn error_names(&self, prefix: &str) -> Vec<String> {
        let fixed = ["error_l1".to_owned(), "error_max".to_owned()];
        let rms = (1..=self.n_joints).map(|j| format!("error_rms{j}"));
        fixed
            .into_iter()
            .chain(rms)
            .map(|n| format!("{prefix}{n}"))
            .collect()
    }

    /// The names of every column after `trial`.
    fn names(&self) -> Vec<String> {
        let mut names = self.error_names("");
        if self.measured {
            names.extend(self.error_names(MEASURED));
        }
        names.extend(self.parameters.iter().cloned());
        names
    }

    /// The header line (without line end).
    pub fn header(&self) -> String {
        let mut h = String::from("trial");
        for name in self.names() {
            h.push(',');
            h.push_str(&name);
        }
        h
    }

    /// The columns a header line of a summary of `n_joints` joints names; the error says
    /// what is wrong with it.
    pub fn from_header(line: &str, n_joints: usize) -> Result<Self, String> {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let mut columns = Self::errors(n_joints);
        let base = columns.header();
        let errors = columns.error_names(MEASURED);
        let fixed = 1 + errors.len();
        if cells.len() < fixed || cells[..fixed].join(",") != base {
            return Err(format!(
                "header is `{line}`, expected it to begin with `{base}`"
            ));
        }
        let mut rest = &cells[fixed..];
        if rest.len() >= errors.len() && rest.iter().zip(&errors).all(|(a, b)| a == b) {
            columns.measured = true;
            rest = &rest[errors.len()..];
        }
        if let Some(bad) = rest
            .iter()
            .find(|c| c.is_empty() || c.starts_with(MEASURED))
        {
            return Err(format!(
                "header is `{line}`: column `{bad}` is neither a measured error of {n_joints} \
                 joints nor a parameter"
            ));
        }
        columns.parameters = rest.iter().map(|c| (*c).to_owned()).collect();
        Ok(columns)
    }

    /// The number of cells of a row.
    fn cells(&self) -> usize {
        1 + self.names().len()
    }
}

/// Why `summary.csv` could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum SummaryError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// Underlying error.
        source: io::Error,
    },
    /// The content is malformed.
    #[error("{path}, line {line}: {reason}")]
    Malformed {
        /// The file.
        path: String,
        /// 1-based line number (the header is line 1).
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// The file could not be opened, cut, written or synced.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: String,
        /// Underlying error.
        source: io::Error,
    },
}

/// Appends the line of `row` (with its line end) to `text`. Errors if the row does not fit
/// `columns` (another number of joints, a measured error missing or unexpected, another
/// number of parameters).
pub fn push_row(text: &mut String, columns: &SummaryColumns, row: &SummaryRow) -> io::Result<()> {
    let misfit = |what: String| {
        Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("summary row of trial {} {what}", row.trial),
        ))
    };
    let n = columns.n_joints;
    if row.error_rms.len() != n {
        return misfit(format!("has {} joints, expected {n}", row.error_rms.len()));
    }
    match &row.measured {
        Some(_) if !columns.measured => {
            return misfit("has a measured error, the summary none".into())
        }
        None if columns.measured => return misfit("lacks the measured error".into()),
        Some(m) if m.error_rms.len() != n => {
            return misfit(format!(
                "has a measured error of {} joints, expected {n}",
                m.error_rms.len()
            ))
        }
        _ => {}
    }
    if row.parameters.len() != columns.parameters.len() {
        return misfit(format!(
            "has {} parameter values, expected {} ({})",
            row.parameters.len(),
            columns.parameters.len(),
            columns.parameters.join(", ")
        ));
    }
    text.push_str(&row.trial.to_string());
    let measured = row.measured.iter().flat_map(|m| {
        [m.error_l1, m.error_max]
            .into_iter()
            .chain(m.error_rms.iter().copied())
    });
    let values = [row.error_l1, row.error_max]
        .into_iter()
        .chain(row.error_rms.iter().copied())
        .chain(measured)
        .chain(row.parameters.iter().copied());
    for v in values {
        text.push(',');
        push_exact(text, v);
    }
    text.push('\n');
    Ok(())
}

/// Parses one row line of `columns` whose trial must be `expected_trial`; the error says
/// what is wrong.
fn parse_row(
    line: &str,
    columns: &SummaryColumns,
    expected_trial: u64,
) -> Result<SummaryRow, String> {
    let cells: Vec<&str> = line.split(',').map(str::trim).collect();
    let expected = columns.cells();
    if cells.len() != expected {
        return Err(format!("{} cells, expected {expected}", cells.len()));
    }
    let trial: u64 = cells[0]
        .parse()
        .map_err(|_| format!("trial `{}` is not a whole number", cells[0]))?;
    if trial != expected_trial {
        return Err(format!(
            "trial {trial} where trial {expected_trial} was expected"
        ));
    }
    let mut values = Vec::with_capacity(expected - 1);
    for (cell, column) in cells[1..].iter().zip(columns.names()) {
        let v: f64 = cell
            .parse()
            .map_err(|_| format!("{column} `{cell}` is not a number"))?;
        values.push(v);
    }
    let n = columns.n_joints;
    let metrics = |v: &[f64]| TrialMetrics {
        error_l1: v[0],
        error_max: v[1],
        error_rms: v[2..2 + n].to_vec(),
    };
    let truth = metrics(&values);
    let mut rest = &values[2 + n..];
    let measured = columns.measured.then(|| {
        let m = metrics(rest);
        rest = &rest[2 + n..];
        m
    });
    Ok(SummaryRow {
        measured,
        parameters: rest.to_vec(),
        ..SummaryRow::new(trial, &truth)
    })
}

/// What [`scan_summary`] found in a `summary.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryScan {
    /// The rows of trials 1, 2, 3, ... before the first damaged line.
    pub rows: Vec<SummaryRow>,
    /// `ends[i]`: the length in bytes of the file up to the end of `rows[i]`'s line.
    ends: Vec<u64>,
    /// The length of the header line (0 if it is damaged).
    header_len: u64,
    /// The first damaged line, if any: its 1-based number and what is wrong with it.
    pub damage: Option<(usize, String)>,
}

impl SummaryScan {
    /// The length in bytes of the header and the first `rows` rows (at most
    /// `self.rows.len()`): where the row of trial `rows` + 1 goes.
    pub fn len_through(&self, rows: usize) -> u64 {
        match rows {
            0 => self.header_len,
            r => self.ends[r - 1],
        }
    }
}

/// Reads a whole `summary.csv` of `n_joints` joints with whatever optional columns its
/// header names ([`SummaryColumns::from_header`]), as [`scan_summary`] does; a damaged line
/// is an error naming the file and the line.
pub fn read_summary(path: &Path, n_joints: usize) -> Result<Vec<SummaryRow>, SummaryError> {
    let name = path.display().to_string();
    let text = read_capped(path, MAX_INPUT_FILE_BYTES).map_err(|source| SummaryError::Read {
        path: name.clone(),
        source,
    })?;
    let first = text.split(|&b| b == b'\n').next().unwrap_or_default();
    let columns = SummaryColumns::from_header(&String::from_utf8_lossy(first), n_joints).map_err(
        |reason| SummaryError::Malformed {
            path: name.clone(),
            line: 1,
            reason,
        },
    )?;
    let scan = scan_summary(path, &columns)?;
    match scan.damage {
        Some((line, reason)) => Err(SummaryError::Malformed {
            path: name,
            line,
            reason,
        }),
        None => Ok(scan.rows),
    }
}

/// Reads a `summary.csv` of `columns` up to its first damaged line: a line
/// cut short (no line end), one that is not text (the zeros a crash can leave), a wrong
/// number of cells, a cell that is not a number, or a trial number out of the order 1, 2, 3,
/// ...; blank lines are skipped. Errors when the file cannot be read or when its header is a
/// whole line other than this summary's (another file, or other columns), which no crash
/// produces.
pub fn scan_summary(path: &Path, columns: &SummaryColumns) -> Result<SummaryScan, SummaryError> {
    let name = path.display().to_string();
    let bytes = read_capped(path, MAX_INPUT_FILE_BYTES).map_err(|source| SummaryError::Read {
        path: name.clone(),
        source,
    })?;
    let mut scan = SummaryScan {
        rows: Vec::new(),
        ends: Vec::new(),
        header_len: 0,
        damage: None,
    };
    let expected = columns.header();
    let mut start = 0;
    for (index, piece) in bytes.split_inclusive(|&b| b == b'\n').enumerate() {
        let number = index + 1;
        start += piece.len();
        let text = match piece.strip_suffix(b"\n").map(std::str::from_utf8) {
            None => Err("the line is cut short (no line end)".to_owned()),
            Some(Err(_)) => Err("the line is not UTF-8 text".to_owned()),
            Some(Ok(t)) if t.contains('\0') => Err("the line holds NUL bytes".to_owned()),
            Some(Ok(t)) => Ok(t),
        };
        let parsed = text.and_then(|t| {
            if number == 1 {
                if t.trim() == expected {
                    return Ok(None);
                }
                // A whole header of other columns is another file, not damage.
                return Err(format!("header is `{t}`, expected `{expected}`"));
            }
            if t.trim().is_empty() {
                return Ok(None);
            }
            let trial = scan.rows.len() as u64 + 1;
            parse_row(t, columns, trial).map(Some)
        });
        match parsed {
            Ok(row) => {
                if number == 1 {
                    scan.header_len = start as u64;
                } else if let Some(row) = row {
                    scan.rows.push(row);
                    scan.ends.push(start as u64);
                } else if let Some(end) = scan.ends.last_mut() {
                    *end = start as u64;
                } else {
                    scan.header_len = start as u64;
                }
            }
            Err(reason) if number == 1 && reason.starts_with("header is") => {
                return Err(SummaryError::Malformed {
                    path: name,
                    line: 1,
                    reason,
                });
            }
            Err(reason) => {
                scan.damage = Some((number, reason));
                break;
            }
        }
    }
    if bytes.is_empty() {
        scan.damage = Some((1, "the file is empty (no header)".into()));
    }
    Ok(scan)
}

/// `summary.csv` open for appending rows.
#[derive(Debug)]
pub struct SummaryLog {
    path: PathBuf,
    file: File,
    columns: SummaryColumns,
    line: String,
}

impl SummaryLog {
    /// Opens `path` for rows of `columns`, to append them after its first `len` bytes, cutting
    /// off the rest (rows a resume drops, a damaged end); `len` = 0 starts the file afresh
    /// with the header. The file is created if it does not exist.
    pub fn open_at(path: &Path, columns: &SummaryColumns, len: u64) -> Result<Self, SummaryError> {
        let wrap = |source| SummaryError::Write {
            path: path.display().to_string(),
            source,
        };
        let file = OpenOptions::new()
            .append(true)
            .create(true)
            .open(path)
            .map_err(wrap)?;
        file.set_len(len).map_err(wrap)?;
        let mut log = Self {
            path: path.to_owned(),
            file,
            columns: columns.clone(),
            line: String::new(),
        };
        if len == 0 {
            log.line = columns.header();
            log.line.push('\n');
            log.write_line()?;
        }
        Ok(log)
    }

    /// Appends the line of `row` with one `write` call.
    pub fn append(&mut self, row: &SummaryRow) -> Result<(), SummaryError> {
        self.line.clear();
        push_row(&mut self.line, &self.columns, row).map_err(|source| self.error(source))?;
        self.write_line()
    }

    /// fsyncs the file: the rows appended so far survive a crash of the operating system.
    pub fn sync(&self) -> Result<(), SummaryError> {
        self.file.sync_data().map_err(|source| self.error(source))
    }

    fn write_line(&mut self) -> Result<(), SummaryError> {
        // One write of the whole line: a killed process leaves it whole or not at all.
        let result = self.file.write_all(self.line.as_bytes());
        result.map_err(|source| self.error(source))
    }

    fn error(&self, source: io::Error) -> SummaryError {
        SummaryError::Write {
            path: self.path.display().to_string(),
            source,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(trial: u64, l1: f64) -> SummaryRow {
        SummaryRow {
            error_max: l1 / 3.0,
            error_rms: vec![l1 / 7.0, 1e-300],
            ..SummaryRow::new(trial, &metrics(l1))
        }
    }

    fn metrics(l1: f64) -> TrialMetrics {
        TrialMetrics {
            error_l1: l1,
            error_max: l1,
            error_rms: vec![l1, l1],
        }
    }

    fn two() -> SummaryColumns {
        SummaryColumns::errors(2)
    }

    const HEADER: &str = "trial,error_l1,error_max,error_rms1,error_rms2\n";

    #[test]
    fn appended_rows_read_back_bitwise() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.csv");
        let rows = vec![
            row(1, 0.26),
            row(2, 0.1 + 0.2),
            row(3, 2.0f64.sqrt() * 1e-4),
        ];
        let mut log = SummaryLog::open_at(&path, &two(), 0).unwrap();
        for r in &rows {
            log.append(r).unwrap();
        }
        log.sync().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with(&format!("{HEADER}1,0.26,")), "{text}");
        let back = scan_summary(&path, &two()).unwrap();
        assert_eq!(back.damage, None);
        assert_eq!(back.rows.len(), 3);
        for (a, b) in rows.iter().zip(&back.rows) {
            assert_eq!(a.error_l1.to_bits(), b.error_l1.to_bits());
            assert_eq!(a.error_rms[1].to_bits(), b.error_rms[1].to_bits());
        }
        assert_eq!(back.len_through(3), text.len() as u64);
        assert_eq!(back.len_through(0), HEADER.len() as u64);
        // Reopened after row 1: rows 2 and 3 are cut off and the next row follows row 1.
        let mut log = SummaryLog::open_at(&path, &two(), back.len_through(1)).unwrap();
        log.append(&row(2, 0.5)).unwrap();
        let again = scan_summary(&path, &two()).unwrap();
        assert_eq!(again.rows, vec![rows[0].clone(), row(2, 0.5)]);
        let err = log.append(&SummaryRow {
            error_rms: vec![1.0],
            ..row(3, 1.0)
        });
        assert!(err.unwrap_err().to_string().contains("has 1 joints"));
    }

    #[test]
    fn damage_ends_the_rows_and_is_located() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.csv");
        let one = "1,0.1,0.1,0.1,0.1\n";
        let cases: [(String, usize, usize, &str); 7] = [
            (String::new(), 0, 1, "empty"),
            ("trial,error_l1,err".into(), 0, 1, "cut short"),
            ("\0".repeat(10), 0, 1, "cut short"),
            (
                format!("{HEADER}{one}2,0.1,0.1,x,0.1\n"),
                1,
                3,
                "error_rms1 `x` is not a number",
            ),
            (format!("{HEADER}{one}2,0.1,0."), 1, 3, "cut short"),
            (format!("{HEADER}{one}\0\0\0\0\n"), 1, 3, "NUL"),
            (
                format!("{HEADER}{one}3,0.1,0.1,0.1,0.1\n"),
                1,
                3,
                "trial 3 where trial 2",
            ),
        ];
        for (bytes, rows, line, want) in cases {
            std::fs::write(&path, &bytes).unwrap();
            let scan = scan_summary(&path, &two()).unwrap();
            assert_eq!(scan.rows.len(), rows, "{bytes:?}");
            let (at, reason) = scan.damage.clone().unwrap();
            assert_eq!(at, line, "{bytes:?}: {reason}");
            assert!(reason.contains(want), "{reason:?} lacks {want:?}");
            let expected_len = if rows == 0 {
                0
            } else {
                HEADER.len() + one.len()
            };
            assert_eq!(scan.len_through(rows), expected_len as u64);
        }
        std::fs::write(&path, format!("{HEADER}{one}\n  \n")).unwrap();
        let scan = scan_summary(&path, &two()).unwrap();
        assert_eq!((scan.rows.len(), scan.damage), (1, None), "blank lines");
    }

    #[test]
    fn another_header_is_an_error_not_damage() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.csv");
        for text in [
            "trial,error\n",
            "trial,error_l1,error_max,error_rms1\n1,1,1,1\n",
        ] {
            std::fs::write(&path, text).unwrap();
            let err = scan_summary(&path, &two()).unwrap_err().to_string();
            assert!(err.contains("line 1: header is"), "{err}");
        }
    }

    #[test]
    fn measured_error_and_parameter_columns_follow_the_errors_and_read_back_bitwise() {
        let columns = two()
            .with_measured()
            .with_parameters(vec!["joint1.fc".into(), "joint2.fc".into()]);
        assert_eq!(
            columns.header(),
            "trial,error_l1,error_max,error_rms1,error_rms2,measured_error_l1,\
             measured_error_max,measured_error_rms1,measured_error_rms2,joint1.fc,joint2.fc"
        );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.csv");
        let rows: Vec<SummaryRow> = (1..=3)
            .map(|t| SummaryRow {
                measured: Some(metrics(0.1 * t as f64 + 1e-17)),
                parameters: vec![1.0 + 0.01 * t as f64, 2.0f64.sqrt()],
                ..row(t, 1.0 / (3.0 * t as f64))
            })
            .collect();
        let mut log = SummaryLog::open_at(&path, &columns, 0).unwrap();
        for r in &rows {
            log.append(r).unwrap();
        }
        let scan = scan_summary(&path, &columns).unwrap();
        assert_eq!((scan.rows.as_slice(), scan.damage), (rows.as_slice(), None));
        let bits = |r: &SummaryRow| {
            let m = r.measured.as_ref().unwrap();
            [m.error_l1, m.error_rms[1], r.parameters[0], r.parameters[1]].map(f64::to_bits)
        };
        for (a, b) in rows.iter().zip(&scan.rows) {
            assert_eq!(bits(a), bits(b));
        }
        assert_eq!(read_summary(&path, 2).unwrap(), rows, "found by the header");
        // The summary of other columns is another file, in either direction.
        for other in [
            two(),
            two().with_measured(),
            columns.clone().with_parameters(vec![]),
        ] {
            let err = scan_summary(&path, &other).unwrap_err().to_string();
            assert!(err.contains("line 1: header is"), "{err}");
        }
        // A row must fit the columns.
        let misfits = [
            (
                SummaryRow {
                    measured: None,
                    ..rows[0].clone()
                },
                "lacks the measured error",
            ),
            (
                SummaryRow {
                    parameters: vec![1.0],
                    ..rows[0].clone()
                },
                "1 parameter values, expected 2 (joint1.fc, joint2.fc)",
            ),
            (
                SummaryRow {
                    measured: Some(TrialMetrics {
                        error_rms: vec![1.0],
                        ..metrics(1.0)
                    }),
                    ..rows[0].clone()
                },
                "measured error of 1 joints",
            ),
        ];
        for (bad, want) in misfits {
            let err = log.append(&bad).unwrap_err().to_string();
            assert!(err.contains(want), "{err}");
        }
        let err = SummaryLog::open_at(&dir.path().join("b.csv"), &two(), 0)
            .unwrap()
            .append(&rows[0])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("has a measured error, the summary none"),
            "{err}"
        );
    }

    #[test]
    fn the_columns_are_read_from_a_header() {
        let cases = [
            two(),
            two().with_measured(),
            two().with_parameters(vec!["m1".into()]),
            two()
                .with_measured()
                .with_parameters(vec!["joint1.fc".into(), "g".into()]),
            SummaryColumns::errors(3).with_measured(),
        ];
        for columns in cases {
            let n = columns.n_joints();
            assert_eq!(
                SummaryColumns::from_header(&columns.header(), n),
                Ok(columns)
            );
        }
        for (line, want) in [
            (
                "trial,error_l1,error_max,error_rms1",
                "expected it to begin with",
            ),
            (
                "trial,error_l1,error_max,error_rms2,error_rms1",
                "expected it to begin with",
            ),
            (
                "trial,error_l1,error_max,error_rms1,error_rms2,measured_error_l1,m1",
                "column `measured_error_l1` is neither",
            ),
            (
                "trial,error_l1,error_max,error_rms1,error_rms2,,m1",
                "column `` is neither",
            ),
        ] {
            let err = SummaryColumns::from_header(line, 2).unwrap_err();
            assert!(err.contains(want), "{line}: {err}");
        }
    }
}
