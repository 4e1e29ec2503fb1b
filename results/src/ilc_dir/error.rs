//! Why an ILC results directory could not be prepared, read, written or resumed.

use crate::summary::SummaryError;
use controller::ControllerError;
use std::path::PathBuf;

/// Why the results directory could not be prepared, read or written.
#[derive(Debug, thiserror::Error)]
pub enum ResultsError {
    /// A directory could not be created or listed, or a file not removed or synced.
    #[error("cannot prepare results directory {path}: {source}")]
    Dir {
        /// The directory or file.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// An existing `summary.csv` is unreadable or malformed, or it cannot be written.
    #[error(transparent)]
    Summary(#[from] SummaryError),
    /// The existing summary does not reach the memory being resumed.
    #[error("{path} has rows up to trial {last}{damage} but the trial memory has {trials} completed trials")]
    SummaryBehind {
        /// The summary file.
        path: PathBuf,
        /// Last whole row in the summary.
        last: u64,
        /// Completed trials in the memory.
        trials: u64,
        /// `, then line L is damaged (...)`, or nothing.
        damage: String,
    },
    /// A trial file that the memory to resume from counts as written is damaged.
    #[error("{path} is damaged ({reason}) but the trial memory counts trial {trial} as done")]
    TrialFile {
        /// The trial file.
        path: PathBuf,
        /// Its trial.
        trial: u64,
        /// What is wrong.
        reason: String,
    },
    /// Nothing to resume from: why the memory named cannot be used, and what to do.
    #[error("{why}; {hint}")]
    Unresumable {
        /// Why the memory cannot be used.
        why: Box<ResultsError>,
        /// What to do.
        hint: &'static str,
    },
    /// The memory to resume from cannot be loaded or saved.
    #[error(transparent)]
    Memory(#[from] ControllerError),
    /// Writing a results file failed.
    #[error(transparent)]
    Write(#[from] atomic_write::WriteError),
}

/// The advice when the directory's own memory cannot be used.
pub(super) const START_AFRESH: &str = "to repeat the experiment, run it afresh without --memory";
/// The advice when a memory from elsewhere does not fit the directory.
pub(super) const OTHER_DIRECTORY: &str =
    "resume into the directory the memory came from or a fresh one";
