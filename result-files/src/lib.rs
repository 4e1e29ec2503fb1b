//! The result files of co-simulations and ILC runs, apart from the master that computes
//! them: FMPy-format result CSV ([`result_csv`], numbers as FMPy writes them: [`number`]),
//! rows that reach disk as they are computed ([`partial_csv`]), the directory of an ILC run
//! with its summary, trial memory and sampled trials ([`ilc_dir`], [`summary`],
//! [`memory_slots`], [`trial_csv`]) and PNG plots ([`plots`]). Every file is written
//! atomically (`atomic-write`).

pub mod ilc_dir;
pub mod memory_slots;
pub mod number;
pub mod partial_csv;
pub mod plots;
pub mod result_csv;
pub mod summary;
pub mod trial_csv;

pub use ilc_dir::{is_sampled_trial, ResultsDir, ResultsError, ResumePoint, DEFAULT_SYNC_INTERVAL};
pub use partial_csv::{partial_path, PartialCsv};
pub use result_csv::{write_result_csv, ColumnKind, RealFormat};
pub use summary::{SummaryColumns, SummaryRow};
pub use trial_csv::Measured;
