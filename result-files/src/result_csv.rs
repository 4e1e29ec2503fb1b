//! Simulation results as CSV in FMPy's `write_csv` format: a header of double-quoted column
//! names (`"time","q1",...`), comma-separated rows and `\n` line ends. Each value is written
//! as FMPy 0.3.32 writes it (`str()` of the numpy value): a Real as the shortest text that
//! reads back to the same double (`1.8495471578750478`, `1e-05`, `0.0`), or `%.<N>g` when
//! `--digits N` asks for it; an Integer as a whole number (`-3`); a Boolean as `True` or
//! `False`.

use super::number::{push_g, push_shortest};
use std::fmt::Write as _;
use std::io::{self, Write};

/// The FMI base type of a result column, which decides how its values are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    /// A Real (and the time column).
    Real,
    /// An Integer or Enumeration, held exactly in the row's `f64`.
    Integer,
    /// A Boolean, 0 or 1 in the row's `f64`.
    Boolean,
}

/// How Real values are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RealFormat {
    /// The shortest text that reads back to the same double, as FMPy 0.3.32 writes it.
    Shortest,
    /// C's `%.<N>g` with N significant digits.
    Significant(usize),
}

impl RealFormat {
    /// `--digits N` as given on a command line: `%.<N>g` with N, else the shortest form.
    pub fn from_digits(digits: Option<u8>) -> Self {
        digits.map_or(Self::Shortest, |n| Self::Significant(usize::from(n)))
    }
}

/// Writes `names` as the header and `rows` (each as long as `names`) to `out` in FMPy's CSV
/// format, column `i` written as `kinds[i]` and Reals as `format` says.
///
/// Errors if `kinds` or a row has another length than the header, naming the row.
pub fn write_result_csv(
    out: &mut dyn Write,
    names: &[String],
    kinds: &[ColumnKind],
    rows: &[Vec<f64>],
    format: RealFormat,
) -> io::Result<()> {
    let invalid = |message: String| io::Error::new(io::ErrorKind::InvalidInput, message);
    if kinds.len() != names.len() {
        return Err(invalid(format!(
            "{} column kinds for {} columns",
            kinds.len(),
            names.len()
        )));
    }
    out.write_all(header_line(names).as_bytes())?;
    let mut line = String::new();
    for (r, row) in rows.iter().enumerate() {
        if row.len() != names.len() {
            return Err(invalid(format!(
                "result row {r} has {} values but there are {} columns",
                row.len(),
                names.len()
            )));
        }
        line.clear();
        push_row(&mut line, row, kinds, format);
        out.write_all(line.as_bytes())?;
    }
    Ok(())
}

/// The header line: the double-quoted `names`, comma-separated, with its `\n`.
pub fn header_line(names: &[String]) -> String {
    let mut line = String::new();
    for (i, name) in names.iter().enumerate() {
        if i > 0 {
            line.push(',');
        }
        line.push('"');
        line.push_str(name);
        line.push('"');
    }
    line.push('\n');
    line
}

/// Appends one row (as long as `kinds`) with its `\n`.
pub fn push_row(line: &mut String, row: &[f64], kinds: &[ColumnKind], format: RealFormat) {
    for (i, (&v, kind)) in row.iter().zip(kinds).enumerate() {
        if i > 0 {
            line.push(',');
        }
        push_value(line, v, *kind, format);
    }
    line.push('\n');
}

/// Appends one value of a column of `kind`.
fn push_value(line: &mut String, v: f64, kind: ColumnKind, format: RealFormat) {
    match (kind, format) {
        (ColumnKind::Real, RealFormat::Shortest) => push_shortest(line, v),
        (ColumnKind::Real, RealFormat::Significant(n)) => push_g(line, v, n),
        // An fmi2Integer is an i32, which an f64 holds exactly.
        (ColumnKind::Integer, _) => {
            let _ = write!(line, "{}", v as i64);
        }
        (ColumnKind::Boolean, _) => line.push_str(if v != 0.0 { "True" } else { "False" }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn csv(kinds: &[ColumnKind], rows: &[Vec<f64>], format: RealFormat) -> String {
        let names: Vec<String> = (0..kinds.len()).map(|i| format!("c{i}")).collect();
        let mut out = Vec::new();
        write_result_csv(&mut out, &names, kinds, rows, format).unwrap();
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn header_quoted_values_as_fmpy_writes_them() {
        use ColumnKind::{Boolean, Integer, Real};
        let rows = vec![
            vec![0.0, -1.0, 3.0, 1.0],
            vec![0.001, -0.999_980_260_856_137, -7.0, 0.0],
        ];
        assert_eq!(
            csv(&[Real, Real, Integer, Boolean], &rows, RealFormat::Shortest),
            "\"c0\",\"c1\",\"c2\",\"c3\"\n0.0,-1.0,3,True\n0.001,-0.999980260856137,-7,False\n"
        );
        assert_eq!(
            csv(
                &[Real, Real, Integer, Boolean],
                &rows,
                RealFormat::Significant(6)
            ),
            "\"c0\",\"c1\",\"c2\",\"c3\"\n0,-1,3,True\n0.001,-0.99998,-7,False\n"
        );
    }

    #[test]
    fn ragged_rows_and_kinds_are_errors_naming_them() {
        let names = vec!["time".to_owned(), "q1".to_owned()];
        let kinds = [ColumnKind::Real; 2];
        let err = write_result_csv(
            &mut Vec::new(),
            &names,
            &kinds,
            &[vec![0.0]],
            RealFormat::Shortest,
        )
        .unwrap_err();
        assert!(err.to_string().contains("row 0"), "{err}");
        let err = write_result_csv(
            &mut Vec::new(),
            &names,
            &kinds[..1],
            &[],
            RealFormat::Shortest,
        )
        .unwrap_err();
        assert!(err.to_string().contains("1 column kinds for 2"), "{err}");
    }
}
