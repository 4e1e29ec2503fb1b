//! Result writers: CSV files (written atomically) and PNG plots.

pub mod memory_slots;
pub mod number;
pub mod partial_csv;
pub mod plots;
pub mod result_csv;
pub mod results;
pub mod summary;
pub mod trial_csv;

pub use partial_csv::{partial_path, PartialCsv};
pub use result_csv::{write_result_csv, ColumnKind, RealFormat};
pub use results::{is_sampled_trial, ResultsDir, ResultsError, ResumePoint, DEFAULT_SYNC_INTERVAL};
pub use summary::SummaryRow;
pub use trial_csv::Measured;
