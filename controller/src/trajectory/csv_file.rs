//! Trajectories sampled in a CSV file (columns `time,q1,q2,...`), differentiated by
//! interpolating cubic splines.

use super::spline::CubicSpline;
use super::Trajectory;
use crate::error::{ControllerError, Result};
use std::path::Path;

/// A trajectory read from CSV with a header naming the columns `time` and `q1`, `q2`, ...
/// (consecutive from `q1`; other columns are ignored; names are matched case-insensitively
/// after trimming). The first time must be 0, times must increase strictly (they need not be
/// uniform), and at least 4 rows are required.
///
/// Each joint is the not-a-knot [`CubicSpline`] through its samples; q̇_d and q̈_d are the
/// spline's first and second derivatives, continuous in t. For samples of a smooth
/// trajectory at spacing Δ the errors are O(Δ³) for q̇_d and O(Δ²) for q̈_d, with the
/// constants given at [`CubicSpline`]. Data
/// are interpolated, not smoothed: pre-filter noisy measurements. Beyond the last time the
/// end cubic is extrapolated.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvTrajectory {
    splines: Vec<CubicSpline>,
    duration: f64,
    id: String,
}

/// 64-bit FNV-1a hash, identifying the file's numeric content in [`Trajectory::id`].
fn fnv1a(values: impl Iterator<Item = f64>) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in values.flat_map(|v| v.to_bits().to_le_bytes()) {
        hash ^= u64::from(byte);
        hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
    hash
}

impl CsvTrajectory {
    /// Reads and validates the CSV file at `path`. Errors name the file and the line (and
    /// column) of the problem: missing `time`/`q1` column, a non-numeric or non-finite cell,
    /// a row with the wrong number of fields, a first time other than 0, non-increasing time,
    /// fewer than 4 rows.
    pub fn from_path(path: &Path) -> Result<Self> {
        Self::from_reader(path, Self::read_bytes(path)?.as_slice())
    }

    /// The content of the CSV file at `path`, read once as [`CsvTrajectory::from_path`] reads
    /// it (up to [`atomic_write::MAX_INPUT_FILE_BYTES`]), for a caller that parses it with
    /// [`CsvTrajectory::from_reader`] and keeps it, e.g. to pass it on to another process.
    pub fn read_bytes(path: &Path) -> Result<Vec<u8>> {
        atomic_write::read_capped(path, atomic_write::MAX_INPUT_FILE_BYTES).map_err(|source| {
            ControllerError::Read {
                path: path.to_owned(),
                source,
            }
        })
    }

    /// Reads and validates CSV content from `reader`, as [`CsvTrajectory::from_path`] does;
    /// `path` names the content in errors.
    pub fn from_reader(path: &Path, reader: impl std::io::Read) -> Result<Self> {
        let fail = |line: Option<u64>, reason: String| ControllerError::Csv {
            path: path.to_owned(),
            line,
            reason,
        };
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(reader);
        let csv_error = |e: csv::Error| {
            let line = e.position().map(csv::Position::line);
            fail(line, e.to_string())
        };
        let header = reader.headers().map_err(csv_error)?.clone();
        let find = |name: &str| header.iter().position(|h| h.eq_ignore_ascii_case(name));
        let missing = |name: &str| {
            fail(
                Some(1),
                format!(
                    "missing column `{name}` (header: {})",
                    header.iter().collect::<Vec<_>>().join(",")
                ),
            )
        };
        let time_col = find("time").ok_or_else(|| missing("time"))?;
        let q_cols: Vec<usize> = (1..).map_while(|j| find(&format!("q{j}"))).collect();
        if q_cols.is_empty() {
            return Err(missing("q1"));
        }
        let columns: Vec<(usize, String)> = std::iter::once((time_col, "time".to_owned()))
            .chain(
                q_cols
                    .iter()
                    .enumerate()
                    .map(|(j, &c)| (c, format!("q{}", j + 1))),
            )
            .collect();
        let mut values: Vec<Vec<f64>> = vec![Vec::new(); columns.len()];
        let mut last_line = 1;
        for row in reader.records() {
            let row = row.map_err(csv_error)?;
            let line = row.position().map_or(last_line + 1, csv::Position::line);
            for ((col, name), out) in columns.iter().zip(&mut values) {
                let cell = &row[*col];
                let v: f64 = cell.parse().map_err(|_| {
                    fail(
                        Some(line),
                        format!("column `{name}`: `{cell}` is not a number"),
                    )
                })?;
                if !v.is_finite() {
                    return Err(fail(
                        Some(line),
                        format!("column `{name}`: `{cell}` is not finite"),
                    ));
                }
                out.push(v);
            }
            let time = &values[0];
            let k = time.len() - 1;
            if k == 0 && time[0] != 0.0 {
                return Err(fail(
                    Some(line),
                    format!(
                        "the first time is {} s; the trajectory must start at t = 0",
                        time[0]
                    ),
                ));
            }
            if k > 0 && time[k] <= time[k - 1] {
                return Err(fail(
                    Some(line),
                    format!(
                        "time {} s is not greater than the previous time {} s (line {last_line}); time must increase strictly",
                        time[k],
                        time[k - 1]
                    ),
                ));
            }
            last_line = line;
        }
        let rows = values[0].len();
        if rows < 4 {
            return Err(fail(
                None,
                format!("{rows} data row(s); at least 4 are needed for the cubic spline"),
            ));
        }
        let id = format!(
            "csv: {} joints, {rows} rows, T = {} s, fnv1a64 {:016x}",
            q_cols.len(),
            values[0][rows - 1],
            fnv1a(values.iter().flatten().copied())
        );
        let mut columns = values.into_iter();
        let time = columns.next().expect("time column is always present");
        let duration = time[rows - 1];
        let splines = columns
            .enumerate()
            .map(|(j, q)| {
                CubicSpline::new(time.clone(), q)
                    .map_err(|e| fail(None, format!("column `q{}`: {e}", j + 1)))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            splines,
            duration,
            id,
        })
    }
}

impl Trajectory for CsvTrajectory {
    fn n_joints(&self) -> usize {
        self.splines.len()
    }

    fn duration(&self) -> f64 {
        self.duration
    }

    fn eval(&self, t: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]) {
        for (j, spline) in self.splines.iter().enumerate() {
            (q[j], dq[j], ddq[j]) = spline.eval(t);
        }
    }

    fn id(&self) -> String {
        self.id.clone()
    }
}
