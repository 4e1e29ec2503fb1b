//! The error type of reading SSP files: every variant names the file and, where the XML is at
//! fault, the line and column and the element.

use std::path::PathBuf;

use model_description::Position;

use fmi_import::ImportError;

/// Everything that can go wrong reading an `.ssp` archive, a `.ssd` or a `.ssv` file.
#[derive(Debug, thiserror::Error)]
pub enum SspError {
    /// A file cannot be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The `.ssp` archive cannot be unpacked (the importer's safe unpacking rejected it).
    #[error("cannot unpack SSP archive {path}: {source}")]
    Archive {
        /// The archive.
        path: PathBuf,
        /// Why unpacking failed.
        source: Box<ImportError>,
    },
    /// The `.ssp` archive has no `SystemStructure.ssd` at its root.
    #[error("SSP archive {path} has no SystemStructure.ssd at its root (entries: {entries})")]
    MissingSsd {
        /// The archive.
        path: PathBuf,
        /// The top-level entries found, comma-separated.
        entries: String,
    },
    /// The file is not well-formed XML (or not UTF-8).
    #[error("{file}: {position}: not well-formed XML: {reason}")]
    Syntax {
        /// The file.
        file: PathBuf,
        /// Where the problem is.
        position: Position,
        /// The XML reader's message.
        reason: String,
    },
    /// The XML does not follow the SSP 1.0 schema: unknown or misplaced element, wrong
    /// namespace, missing or invalid attribute.
    #[error("{file}: {position}: {message}")]
    Schema {
        /// The file.
        file: PathBuf,
        /// Where the problem is.
        position: Position,
        /// What is wrong, naming the element and attribute.
        message: String,
    },
    /// The file uses an SSP feature this reader does not implement.
    #[error("{file}: {position}: {feature} is not supported ({context})")]
    Unsupported {
        /// The file.
        file: PathBuf,
        /// Where the feature is used.
        position: Position,
        /// The feature, e.g. `nested System 'sub'` or `ssc:LinearTransformation`.
        feature: String,
        /// Where it is and what would be needed.
        context: String,
    },
    /// The content is well-formed and schema-conforming but wrong: a bad number, duplicate
    /// names, a source that cannot be resolved.
    #[error("{file}: {message}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// What is wrong, naming the element.
        message: String,
    },
}

/// Result type of the SSP reader.
pub type Result<T> = std::result::Result<T, SspError>;
