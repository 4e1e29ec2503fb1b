//! `summary.csv`: one row of error measures per trial,
//! `trial,error_l1,error_max,error_rms1,error_rms2,...` (one `error_rms` column per joint),
//! numbers in their shortest exact form so that a reader gets the computed bits back.
//!
//! The file is a log. [`SummaryLog`] writes the header once and appends each trial's row
//! with a single `write`, so a process killed at any instant leaves whole rows; a crash of
//! the operating system may cut the rows that were not yet synced anywhere, or leave zeros
//! in their place. [`scan_summary`] reads the rows up to the first damaged line and says
//! where it is, so that a resume can drop it ([`crate::ilc_dir`]).

use super::number::push_exact;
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

/// The header line for `n_joints` joints (without line end).
pub fn header(n_joints: usize) -> String {
    let mut h = String::from("trial,error_l1,error_max");
    for j in 1..=n_joints {
        h.push_str(&format!(",error_rms{j}"));
    }
    h
}

/// Appends the line of `row` (with its line end) to `text`. Errors if the row has another
/// number of joints than `n_joints`.
pub fn push_row(text: &mut String, n_joints: usize, row: &SummaryRow) -> io::Result<()> {
    if row.error_rms.len() != n_joints {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "summary row of trial {} has {} joints, expected {n_joints}",
                row.trial,
                row.error_rms.len()
            ),
        ));
    }
    text.push_str(&row.trial.to_string());
    for v in [row.error_l1, row.error_max].iter().chain(&row.error_rms) {
        text.push(',');
        push_exact(text, *v);
    }
    text.push('\n');
    Ok(())
}

/// Parses one row line for `n_joints` joints whose trial must be `expected_trial`; the error
/// says what is wrong.
fn parse_row(line: &str, n_joints: usize, expected_trial: u64) -> Result<SummaryRow, String> {
    let cells: Vec<&str> = line.split(',').map(str::trim).collect();
    if cells.len() != 3 + n_joints {
        return Err(format!("{} cells, expected {}", cells.len(), 3 + n_joints));
    }
    let trial: u64 = cells[0]
        .parse()
        .map_err(|_| format!("trial `{}` is not a whole number", cells[0]))?;
    if trial != expected_trial {
        return Err(format!(
            "trial {trial} where trial {expected_trial} was expected"
        ));
    }
    let mut values = Vec::with_capacity(2 + n_joints);
    for (cell, column) in cells[1..].iter().zip(header(n_joints).split(',').skip(1)) {
        let v: f64 = cell
            .parse()
            .map_err(|_| format!("{column} `{cell}` is not a number"))?;
        values.push(v);
    }
    Ok(SummaryRow {
        trial,
        error_l1: values[0],
        error_max: values[1],
        error_rms: values[2..].to_vec(),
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

/// Reads a whole `summary.csv` written for `n_joints` joints, as [`scan_summary`] does; a
/// damaged line is an error naming the file and the line.
pub fn read_summary(path: &Path, n_joints: usize) -> Result<Vec<SummaryRow>, SummaryError> {
    let scan = scan_summary(path, n_joints)?;
    match scan.damage {
        Some((line, reason)) => Err(SummaryError::Malformed {
            path: path.display().to_string(),
            line,
            reason,
        }),
        None => Ok(scan.rows),
    }
}

/// Reads a `summary.csv` written for `n_joints` joints up to its first damaged line: a line
/// cut short (no line end), one that is not text (the zeros a crash can leave), a wrong
/// number of cells, a cell that is not a number, or a trial number out of the order 1, 2, 3,
/// ...; blank lines are skipped. Errors when the file cannot be read or when its header is a
/// whole line other than this summary's (another file, or other columns), which no crash
/// produces.
pub fn scan_summary(path: &Path, n_joints: usize) -> Result<SummaryScan, SummaryError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| SummaryError::Read {
        path: name.clone(),
        source,
    })?;
    let mut scan = SummaryScan {
        rows: Vec::new(),
        ends: Vec::new(),
        header_len: 0,
        damage: None,
    };
    let expected = header(n_joints);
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
            parse_row(t, n_joints, trial).map(Some)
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
    n_joints: usize,
    line: String,
}

impl SummaryLog {
    /// Opens `path` for `n_joints` joints to append rows after its first `len` bytes, cutting
    /// off the rest (rows a resume drops, a damaged end); `len` = 0 starts the file afresh
    /// with the header. The file is created if it does not exist.
    pub fn open_at(path: &Path, n_joints: usize, len: u64) -> Result<Self, SummaryError> {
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
            n_joints,
            line: String::new(),
        };
        if len == 0 {
            log.line = header(n_joints);
            log.line.push('\n');
            log.write_line()?;
        }
        Ok(log)
    }

    /// Appends the line of `row` with one `write` call.
    pub fn append(&mut self, row: &SummaryRow) -> Result<(), SummaryError> {
        self.line.clear();
        push_row(&mut self.line, self.n_joints, row).map_err(|source| self.error(source))?;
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
            trial,
            error_l1: l1,
            error_max: l1 / 3.0,
            error_rms: vec![l1 / 7.0, 1e-300],
        }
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
        let mut log = SummaryLog::open_at(&path, 2, 0).unwrap();
        for r in &rows {
            log.append(r).unwrap();
        }
        log.sync().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with(&format!("{HEADER}1,0.26,")), "{text}");
        let back = scan_summary(&path, 2).unwrap();
        assert_eq!(back.damage, None);
        assert_eq!(back.rows.len(), 3);
        for (a, b) in rows.iter().zip(&back.rows) {
            assert_eq!(a.error_l1.to_bits(), b.error_l1.to_bits());
            assert_eq!(a.error_rms[1].to_bits(), b.error_rms[1].to_bits());
        }
        assert_eq!(back.len_through(3), text.len() as u64);
        assert_eq!(back.len_through(0), HEADER.len() as u64);
        // Reopened after row 1: rows 2 and 3 are cut off and the next row follows row 1.
        let mut log = SummaryLog::open_at(&path, 2, back.len_through(1)).unwrap();
        log.append(&row(2, 0.5)).unwrap();
        let again = scan_summary(&path, 2).unwrap();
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
            let scan = scan_summary(&path, 2).unwrap();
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
        let scan = scan_summary(&path, 2).unwrap();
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
            let err = scan_summary(&path, 2).unwrap_err().to_string();
            assert!(err.contains("line 1: header is"), "{err}");
        }
    }
}
