//! `trials/trial_NNNN.csv`: the samples of one trial on the grid,
//! `time,q1,q2,dq1,dq2,e1,e2,tau1,tau2` (per-joint groups for any number of joints), numbers
//! in their shortest exact form.

use super::number::push_exact;
use controller::TrialRecord;
use std::io::{self, Write};
use std::path::Path;

/// Measured joint positions and velocities of one trial, per joint, on the same grid as the
/// trial's [`TrialRecord`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Measured {
    /// q_j(t_k): `q[j][k]`.
    pub q: Vec<Vec<f64>>,
    /// q̇_j(t_k): `dq[j][k]`.
    pub dq: Vec<Vec<f64>>,
}

impl Measured {
    /// Empty series for `n_joints` joints with room for `capacity` samples.
    pub fn new(n_joints: usize, capacity: usize) -> Self {
        Self {
            q: vec![Vec::with_capacity(capacity); n_joints],
            dq: vec![Vec::with_capacity(capacity); n_joints],
        }
    }

    /// Removes all samples, keeping capacity.
    pub fn clear(&mut self) {
        self.q.iter_mut().chain(&mut self.dq).for_each(Vec::clear);
    }

    /// Appends one sample (`q` and `dq` have one value per joint).
    pub fn push(&mut self, q: &[f64], dq: &[f64]) {
        for (series, &v) in self.q.iter_mut().zip(q) {
            series.push(v);
        }
        for (series, &v) in self.dq.iter_mut().zip(dq) {
            series.push(v);
        }
    }
}

/// The errors and torques of a trial read back from its CSV file (for plots).
#[derive(Debug, Clone, PartialEq)]
pub struct TrialSeries {
    /// Sample times.
    pub time: Vec<f64>,
    /// e_j(t_k): `e[j][k]`.
    pub e: Vec<Vec<f64>>,
    /// τ_j(t_k): `tau[j][k]`.
    pub tau: Vec<Vec<f64>>,
}

/// The header line for `n_joints` joints (without line end).
pub fn header(n_joints: usize) -> String {
    let mut cols = vec!["time".to_owned()];
    for prefix in ["q", "dq", "e", "tau"] {
        cols.extend((1..=n_joints).map(|j| format!("{prefix}{j}")));
    }
    cols.join(",")
}

/// Writes the trial's samples: time from `record`, q and q̇ from `measured`, e and τ from
/// `record`. Errors if the two have different joint counts or lengths.
pub fn write_trial_csv(
    out: &mut dyn Write,
    record: &TrialRecord,
    measured: &Measured,
) -> io::Result<()> {
    let n = record.n_joints();
    let len = record.len();
    let consistent = measured.q.len() == n
        && measured.dq.len() == n
        && measured
            .q
            .iter()
            .chain(&measured.dq)
            .all(|s| s.len() == len);
    if !consistent {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("measured series do not match the trial record ({n} joints, {len} samples)"),
        ));
    }
    let mut text = header(n);
    text.push('\n');
    for k in 0..len {
        push_exact(&mut text, record.time()[k]);
        let columns = (0..n)
            .map(|j| measured.q[j][k])
            .chain((0..n).map(|j| measured.dq[j][k]))
            .chain((0..n).map(|j| record.error(j)[k]))
            .chain((0..n).map(|j| record.torque(j)[k]));
        for v in columns {
            text.push(',');
            push_exact(&mut text, v);
        }
        text.push('\n');
    }
    out.write_all(text.as_bytes())
}

/// Reads the time, errors and torques of a trial CSV written for `n_joints` joints. Errors
/// name the file, line and column.
pub fn read_trial_series(path: &Path, n_joints: usize) -> Result<TrialSeries, String> {
    let name = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {name}: {e}"))?;
    let mut lines = text.lines();
    let expected = header(n_joints);
    match lines.next() {
        Some(h) if h.trim() == expected => {}
        other => {
            return Err(format!(
                "{name}, line 1: header is `{}`, expected `{expected}`",
                other.unwrap_or("")
            ))
        }
    }
    let columns: Vec<&str> = expected.split(',').collect();
    let mut series = TrialSeries {
        time: Vec::new(),
        e: vec![Vec::new(); n_joints],
        tau: vec![Vec::new(); n_joints],
    };
    for (i, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let line_no = i + 2;
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != columns.len() {
            return Err(format!(
                "{name}, line {line_no}: {} cells, expected {}",
                cells.len(),
                columns.len()
            ));
        }
        let value = |c: usize| {
            cells[c].parse::<f64>().map_err(|_| {
                format!(
                    "{name}, line {line_no}: {} `{}` is not a number",
                    columns[c], cells[c]
                )
            })
        };
        series.time.push(value(0)?);
        for j in 0..n_joints {
            series.e[j].push(value(1 + 2 * n_joints + j)?);
            series.tau[j].push(value(1 + 3 * n_joints + j)?);
        }
    }
    Ok(series)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_and_reads_back_errors_and_torques() {
        let h = 0.5;
        let mut record = TrialRecord::new(2, h, 3).unwrap();
        let mut measured = Measured::new(2, 3);
        for k in 0..3 {
            let t = k as f64 * h;
            let x = 0.1 * (k as f64 + 1.0);
            record
                .push(t, &[x, -x], &[0.0, 0.0], &[10.0 * x, 1.0 / 3.0])
                .unwrap();
            measured.push(&[1.0 + x, 2.0], &[3.0, 4.0 + x]);
        }
        let mut buf = Vec::new();
        write_trial_csv(&mut buf, &record, &measured).unwrap();
        let text = String::from_utf8(buf).unwrap();
        assert!(text
            .starts_with("time,q1,q2,dq1,dq2,e1,e2,tau1,tau2\n0.0,1.1,2.0,3.0,4.1,0.1,-0.1,1.0,"));
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trial_0001.csv");
        std::fs::write(&path, text).unwrap();
        let back = read_trial_series(&path, 2).unwrap();
        assert_eq!(back.time, vec![0.0, 0.5, 1.0]);
        assert_eq!(back.e[1], record.error(1));
        assert_eq!(back.tau[0], record.torque(0));
        assert_eq!(back.tau[1][2].to_bits(), (1.0f64 / 3.0).to_bits());
    }

    #[test]
    fn mismatched_measured_series_is_rejected() {
        let mut record = TrialRecord::new(2, 0.1, 1).unwrap();
        record
            .push(0.0, &[0.0, 0.0], &[0.0, 0.0], &[0.0, 0.0])
            .unwrap();
        let err = write_trial_csv(&mut Vec::new(), &record, &Measured::new(2, 0)).unwrap_err();
        assert!(err.to_string().contains("do not match"), "{err}");
    }
}
