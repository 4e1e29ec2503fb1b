//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong in the controller crate. Every message names the offending
/// parameter, file, line or column.
#[derive(Debug, thiserror::Error)]
pub enum ControllerError {
    /// A parameter has a value outside its valid range.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name, e.g. `kp[1]` or `q_filter_hz`.
        name: String,
        /// The rejected value, formatted.
        value: String,
        /// Why it was rejected.
        reason: String,
    },
    /// A slice or vector has the wrong number of joints.
    #[error("`{what}` has {got} joint value(s), but the trajectory has {expected} joint(s)")]
    JointCount {
        /// Which argument or field.
        what: String,
        /// Expected number of joints.
        expected: usize,
        /// Number given.
        got: usize,
    },
    /// A communication step index outside the trial's grid.
    #[error("step index {k} is outside the trial grid of {samples} samples (k = 0..{last})", last = samples.saturating_sub(1))]
    StepIndex {
        /// Requested step index.
        k: usize,
        /// Number of grid samples (N + 1).
        samples: usize,
    },
    /// A time that does not lie on the communication grid t_k = k h.
    #[error("time {t} s at step {k} is not on the grid t_k = k*h = {expected} s (h = {h} s)")]
    OffGrid {
        /// Step index.
        k: usize,
        /// Given time.
        t: f64,
        /// Grid time k h.
        expected: f64,
        /// Communication step size.
        h: f64,
    },
    /// The trajectory duration is not a whole number of communication steps.
    #[error("trajectory duration {duration} s is not a whole number of steps h = {h} s")]
    DurationNotMultiple {
        /// Trajectory duration.
        duration: f64,
        /// Communication step size.
        h: f64,
    },
    /// An unknown learning-law name.
    #[error("unknown learning law `{name}` (known: pd, p, d, current-iteration)")]
    UnknownLaw {
        /// The name given.
        name: String,
    },
    /// A trial record that does not fit the trial memory it should update.
    #[error("trial record does not match the trial memory: {reason}")]
    RecordMismatch {
        /// What differs.
        reason: String,
    },
    /// The trial-memory file does not exist.
    #[error("trial memory file {path} does not exist")]
    MemoryNotFound {
        /// The file.
        path: PathBuf,
    },
    /// The trial-memory file is not valid JSON of the expected shape.
    #[error("trial memory file {path} is not valid: {source}")]
    MemoryJson {
        /// The file.
        path: PathBuf,
        /// Parser error (names line and column).
        source: serde_json::Error,
    },
    /// The trial-memory file's content does not match the digest written with it.
    #[error("trial memory file {path} was changed after it was written (its digest is {stored}, its content's {computed}); to use an edited memory on purpose, delete its \"digest\" line")]
    MemoryEdited {
        /// The file.
        path: PathBuf,
        /// The digest in the file.
        stored: String,
        /// The digest of its content.
        computed: String,
    },
    /// The trial memory's grid is inconsistent (lengths, step size, non-finite values).
    #[error("trial memory{} has an invalid grid: {reason}", path.as_ref().map(|p| format!(" {}", p.display())).unwrap_or_default())]
    MemoryGrid {
        /// The file, if the memory came from one.
        path: Option<PathBuf>,
        /// What is wrong.
        reason: String,
    },
    /// A stored trial memory was produced with different settings than the current run.
    #[error("trial memory does not match this run: `{field}` is {stored} in the memory but {expected} now")]
    MemoryMismatch {
        /// The differing setting.
        field: String,
        /// Value stored in the memory.
        stored: String,
        /// Value of the current run.
        expected: String,
    },
    /// Reading a file failed.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Underlying I/O error.
        source: std::io::Error,
    },
    /// Writing a file (atomically) failed.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// Underlying I/O error.
        source: std::io::Error,
    },
    /// A trajectory CSV file is malformed.
    #[error("trajectory CSV {path}{}: {reason}", line.map(|l| format!(", line {l}")).unwrap_or_default())]
    Csv {
        /// The file.
        path: PathBuf,
        /// 1-based line number (the header is line 1), if the problem is on one line.
        line: Option<u64>,
        /// What is wrong, naming the column where applicable.
        reason: String,
    },
}

/// Shorthand for results with [`ControllerError`].
pub type Result<T, E = ControllerError> = std::result::Result<T, E>;

/// Checks that a slice has `expected` joint values.
pub(crate) fn check_joints(what: &str, expected: usize, got: usize) -> Result<()> {
    if expected == got {
        Ok(())
    } else {
        Err(ControllerError::JointCount {
            what: what.to_owned(),
            expected,
            got,
        })
    }
}

/// Checks that a per-joint gain vector has `n` finite entries, each satisfying `valid`.
pub(crate) fn check_gains(
    name: &str,
    gains: &[f64],
    n: usize,
    requirement: &str,
    valid: impl Fn(f64) -> bool,
) -> Result<()> {
    check_joints(name, n, gains.len())?;
    for (j, &g) in gains.iter().enumerate() {
        if !g.is_finite() || !valid(g) {
            return Err(ControllerError::InvalidParameter {
                name: format!("{name}[{}]", j + 1),
                value: g.to_string(),
                reason: format!("must be finite and {requirement}"),
            });
        }
    }
    Ok(())
}

impl From<atomic_write::WriteError> for ControllerError {
    fn from(e: atomic_write::WriteError) -> Self {
        ControllerError::Write {
            path: e.path,
            source: e.source,
        }
    }
}
