//! `sweep.csv`: one [`SweepRow`] per parameter set, ordered by set index.
//!
//! Columns: `set`, the swept parameters by name (in `--param` order), `error_l1_trial1`,
//! `error_l1_trial10`, `error_l1_final`, `reduction` (= final/trial 1), `converged`
//! (`true`/`false`) and `failure` (empty, or why the set stopped). Numbers are finite (a
//! trial whose error_l1 is not finite fails its set) and written in their shortest
//! round-trip form, so the file reads back to the same bits; an empty cell is a value that
//! does not exist (e.g. trial 10 of a 5-trial sweep, or the final error of a failed set).
//!
//! Reading checks a table against its manifest's spec: every set index is one of the
//! sweep's, every parameter cell is exactly the value the spec gives that set, and every
//! number is finite.

use crate::design::set_values;
use crate::manifest::{Manifest, SWEEP_JSON};
use crate::outcome::SweepRow;
use crate::spec::SweepError;
use atomic_write::{read_to_string_capped, write_atomically, MAX_INPUT_FILE_BYTES};
use result_files::number::push_exact;
use std::path::Path;

/// File name of the table in a results directory.
pub const SWEEP_CSV: &str = "sweep.csv";

/// The result columns after the parameters.
const RESULT_COLUMNS: [&str; 6] = [
    "error_l1_trial1",
    "error_l1_trial10",
    "error_l1_final",
    "reduction",
    "converged",
    "failure",
];

/// The header for parameters `names`.
fn header(names: &[String]) -> Vec<String> {
    std::iter::once("set".to_owned())
        .chain(names.iter().cloned())
        .chain(RESULT_COLUMNS.iter().map(|c| (*c).to_owned()))
        .collect()
}

/// A number in shortest round-trip form, or an empty cell.
fn cell(value: Option<f64>) -> String {
    let mut s = String::new();
    if let Some(v) = value {
        push_exact(&mut s, v);
    }
    s
}

/// The cells of `row`, in the order of [`header`].
fn record(row: &SweepRow) -> Vec<String> {
    let mut record = vec![row.set.to_string()];
    record.extend(row.values.iter().map(|v| cell(Some(*v))));
    record.extend([
        cell(row.error_l1_first),
        cell(row.error_l1_10),
        cell(row.error_l1_final),
        cell(row.reduction),
        row.converged.to_string(),
        row.failure.clone(),
    ]);
    record
}

/// Writes `rows` (ordered by set) with parameter columns `names` to `path` atomically.
pub fn write_sweep_csv(path: &Path, names: &[String], rows: &[SweepRow]) -> Result<(), SweepError> {
    let mut out = csv::Writer::from_writer(Vec::new());
    let io = |e: csv::Error| SweepError::File {
        path: path.to_owned(),
        reason: e.to_string(),
    };
    out.write_record(header(names)).map_err(io)?;
    for row in rows {
        out.write_record(record(row)).map_err(io)?;
    }
    let bytes = out.into_inner().map_err(|e| SweepError::File {
        path: path.to_owned(),
        reason: e.to_string(),
    })?;
    write_atomically(path, |w| w.write_all(&bytes))?;
    Ok(())
}

/// Reads a `sweep.csv` of the sweep `manifest` describes: the parameter columns must be
/// its spec's parameters, each set index one of its `sets`, each parameter cell the value
/// the spec gives that set, and each number finite. Errors name the file, the line and the
/// column.
pub fn read_sweep_csv(path: &Path, manifest: &Manifest) -> Result<Vec<SweepRow>, SweepError> {
    let spec = &manifest.spec;
    let names = spec.param_names();
    let fail = |line: u64, reason: String| SweepError::File {
        path: path.to_owned(),
        reason: format!("line {line}: {reason}"),
    };
    let text = read_to_string_capped(path, MAX_INPUT_FILE_BYTES).map_err(|e| SweepError::File {
        path: path.to_owned(),
        reason: format!("cannot read: {e}"),
    })?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(text.as_bytes());
    let expected = header(&names);
    let found: Vec<String> = reader
        .headers()
        .map_err(|e| fail(1, e.to_string()))?
        .iter()
        .map(str::to_owned)
        .collect();
    if found != expected {
        return Err(fail(
            1,
            format!(
                "header `{}` is not `{}`",
                found.join(","),
                expected.join(",")
            ),
        ));
    }
    let p = names.len();
    let mut rows = Vec::new();
    for record in reader.records() {
        let record =
            record.map_err(|e| fail(e.position().map_or(0, |p| p.line()), e.to_string()))?;
        let line = record.position().map_or(0, |p| p.line());
        let number = |i: usize| -> Result<Option<f64>, SweepError> {
            let text = &record[i];
            if text.is_empty() {
                return Ok(None);
            }
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(Some(v)),
                Ok(_) => Err(fail(
                    line,
                    format!(
                        "{} `{text}` is not a finite number (a sweep writes only finite \
                         numbers, and an empty cell for a value that does not exist)",
                        expected[i]
                    ),
                )),
                Err(_) => Err(fail(
                    line,
                    format!("{} `{text}` is not a number", expected[i]),
                )),
            }
        };
        let required =
            |i: usize| number(i)?.ok_or_else(|| fail(line, format!("{} is empty", expected[i])));
        let set: u64 = record[0]
            .parse()
            .map_err(|_| fail(line, format!("set `{}` is not a set index", &record[0])))?;
        if set >= manifest.sets {
            return Err(fail(
                line,
                format!(
                    "set {set} is not one of the sweep's {} sets (see {SWEEP_JSON})",
                    manifest.sets
                ),
            ));
        }
        let values = (1..=p).map(required).collect::<Result<Vec<_>, _>>()?;
        let spec_values = set_values(&spec.params, spec.design, set);
        if let Some(j) = (0..p).find(|&j| values[j] != spec_values[j]) {
            return Err(fail(
                line,
                format!(
                    "{} `{}` is not the value of set {set} in {SWEEP_JSON}, {}",
                    names[j],
                    &record[1 + j],
                    cell(Some(spec_values[j]))
                ),
            ));
        }
        let converged = match &record[p + 5] {
            "true" => true,
            "false" => false,
            other => {
                return Err(fail(
                    line,
                    format!("converged `{other}` is neither true nor false"),
                ))
            }
        };
        rows.push(SweepRow {
            set,
            values,
            error_l1_first: number(p + 1)?,
            error_l1_10: number(p + 2)?,
            error_l1_final: number(p + 3)?,
            reduction: number(p + 4)?,
            converged,
            failure: record[p + 6].to_owned(),
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::{Axis, Design, SweptParam};
    use crate::manifest::SweepSpec;
    use crate::shard::Shard;

    /// A 2 × 2 grid whose sets 0 and 3 are the rows of [`rows`].
    fn manifest() -> Manifest {
        let param = |name: &str, values: Vec<f64>| SweptParam {
            name: name.into(),
            axis: Axis::Values(values),
        };
        let spec = SweepSpec {
            model: "TwoLinkArm".into(),
            guid: "{1}".into(),
            friction: "stribeck".into(),
            law: "pd".into(),
            law_params: Default::default(),
            trajectory: "paper".into(),
            trials: 3,
            step: 1e-3,
            converged_ratio: 0.002,
            params: vec![
                param("m1", vec![0.1 + 0.2, -2.0]),
                param("ilc.kp1", vec![1e-7, 5.0]),
            ],
            design: Design::Grid,
        };
        Manifest::new(spec, 4, Shard::ALL)
    }

    fn rows() -> Vec<SweepRow> {
        vec![
            SweepRow {
                set: 0,
                values: vec![0.1 + 0.2, 1e-7],
                error_l1_first: Some(0.2634),
                error_l1_10: None,
                error_l1_final: Some(1.0 / 3.0),
                reduction: Some(1.2654),
                converged: false,
                failure: String::new(),
            },
            SweepRow {
                set: 3,
                values: vec![-2.0, 5.0],
                error_l1_first: Some(0.25),
                error_l1_10: None,
                error_l1_final: None,
                reduction: None,
                converged: false,
                failure: "do_step failed, at \"t = 0.5\"".into(),
            },
        ]
    }

    #[test]
    fn round_trips_bitwise_with_quoted_failures() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(SWEEP_CSV);
        let manifest = manifest();
        write_sweep_csv(&path, &manifest.spec.param_names(), &rows()).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with(
            "set,m1,ilc.kp1,error_l1_trial1,error_l1_trial10,error_l1_final,reduction,converged,failure\n0,0.30000000000000004,1e-7,"
        ), "{text}");
        assert_eq!(read_sweep_csv(&path, &manifest).unwrap(), rows());
    }

    #[test]
    fn malformed_tables_name_file_line_and_column() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(SWEEP_CSV);
        let head = "set,m1,ilc.kp1,error_l1_trial1,error_l1_trial10,error_l1_final,reduction,\
                    converged,failure\n";
        let good = "0,0.30000000000000004,1e-7,0.25,,0.125,0.5,false,\n";
        for (body, want) in [
            ("set,m2\n", "line 1: header `set,m2`"),
            ("0,x,1e-7,1,,1,1,true,\n", "line 2: m1 `x` is not a number"),
            ("0,,1e-7,1,,1,1,true,\n", "line 2: m1 is empty"),
            (
                "0,0.30000000000000004,1e-7,1,,1,1,yes,\n",
                "converged `yes`",
            ),
            ("a,0.3,1e-7,1,,1,1,true,\n", "set `a`"),
            // Edited metric cells: the sweep writes only finite numbers.
            (
                "3,-2,5,0.25,,NaN,0.5,false,\n",
                "line 2: error_l1_final `NaN` is not a finite number",
            ),
            (
                "3,-2,5,inf,,,,false,x\n",
                "line 2: error_l1_trial1 `inf` is not a finite number",
            ),
            // Edited parameter cells: each must be the spec's value of its set.
            (
                "3,99,5,0.25,,0.125,0.5,false,\n",
                "line 2: m1 `99` is not the value of set 3 in sweep.json, -2.0",
            ),
            (
                "0,0.3,1e-7,0.25,,0.125,0.5,false,\n",
                "m1 `0.3` is not the value of set 0 in sweep.json, 0.30000000000000004",
            ),
            (
                "3,-2,5.5,0.25,,0.125,0.5,false,\n",
                "line 2: ilc.kp1 `5.5` is not the value of set 3 in sweep.json, 5.0",
            ),
            (
                "4,-2,5,0.25,,0.125,0.5,false,\n",
                "line 2: set 4 is not one of the sweep's 4 sets",
            ),
        ] {
            let text = if body.starts_with("set") {
                body.to_owned()
            } else {
                format!("{head}{body}")
            };
            std::fs::write(&path, text).unwrap();
            let err = read_sweep_csv(&path, &manifest()).unwrap_err().to_string();
            assert!(err.contains(want) && err.contains("sweep.csv"), "{err}");
            // The line is counted from the header, whatever comes before the bad row.
            if !body.starts_with("set") {
                std::fs::write(&path, format!("{head}{good}{body}")).unwrap();
                let err = read_sweep_csv(&path, &manifest()).unwrap_err().to_string();
                let want = want.replace("line 2", "line 3");
                assert!(err.contains(&want), "{err}");
            }
        }
        // A failed set (empty metrics, a reason) is a legitimate row.
        std::fs::write(
            &path,
            format!("{head}{good}3,-2,5,,,,,false,do_step failed\n"),
        )
        .unwrap();
        assert_eq!(read_sweep_csv(&path, &manifest()).unwrap().len(), 2);
    }
}

/// File name of the table a running sweep writes its rows to as its sets complete.
pub const SWEEP_CSV_PARTIAL: &str = "sweep.csv.partial";

/// The rows of a running sweep, each written to `sweep.csv.partial` as its set completes (in
/// the order the sets complete, so not necessarily by index), so that a sweep killed by a
/// signal or a crash of an FMU in its process keeps the sets it completed. The columns are
/// those of `sweep.csv`.
#[derive(Debug)]
pub struct PartialTable {
    path: std::path::PathBuf,
    out: csv::Writer<std::fs::File>,
}

impl PartialTable {
    /// Creates `path` (replacing an earlier one) with the header for parameters `names`.
    pub fn create(path: &Path, names: &[String]) -> Result<Self, SweepError> {
        let file = std::fs::File::create(path).map_err(|e| SweepError::File {
            path: path.to_owned(),
            reason: format!("cannot create it: {e}"),
        })?;
        let mut table = Self {
            path: path.to_owned(),
            out: csv::Writer::from_writer(file),
        };
        table.write(header(names))?;
        Ok(table)
    }

    /// Appends `row` and hands it to the operating system.
    pub fn push(&mut self, row: &SweepRow) -> Result<(), SweepError> {
        self.write(record(row))
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes one record and flushes it.
    fn write(&mut self, record: Vec<String>) -> Result<(), SweepError> {
        let failed = |reason: String| SweepError::File {
            path: self.path.clone(),
            reason,
        };
        self.out
            .write_record(record)
            .map_err(|e| failed(e.to_string()))?;
        self.out.flush().map_err(|e| failed(e.to_string()))
    }

    /// Removes the file: the complete table is written.
    pub fn remove(self) -> Result<(), SweepError> {
        let Self { path, out } = self;
        drop(out);
        atomic_write::remove_if_present(&path).map_err(|e| SweepError::File {
            path: path.clone(),
            reason: format!("cannot remove it after writing the complete table: {e}"),
        })
    }
}
