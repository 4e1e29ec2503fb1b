//! The error type of the importer: every variant names the file, archive entry, symbol, variable
//! or FMI function concerned.

use std::path::PathBuf;

use model_description::{Causality, Variability, VariableKind};

use super::status::Status;

/// Everything that can go wrong opening an FMU or calling into it.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// The `.fmu` file cannot be read.
    #[error("cannot read FMU {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The archive's path names no regular file (a device, FIFO or directory).
    #[error("{path} is not a regular file (a device, FIFO or directory), so not a zip archive")]
    NotAFile {
        /// The path.
        path: PathBuf,
    },
    /// The `.fmu` file has no content.
    #[error("FMU {path} is an empty file, not a zip archive")]
    EmptyFile {
        /// The file.
        path: PathBuf,
    },
    /// The archive (an `.fmu`, or an `.ssp`) is not a readable zip archive (wrong format or
    /// truncated).
    #[error("{path} is not a valid zip archive (or is truncated): {reason}")]
    NotAZip {
        /// The file.
        path: PathBuf,
        /// The zip reader's message.
        reason: String,
    },
    /// An entry name would place a file outside the extraction directory.
    #[error("archive entry '{entry}' is rejected: {reason}")]
    UnsafeEntryName {
        /// The entry name as stored in the archive.
        entry: String,
        /// Why: `..` component, absolute path, NUL byte, ...
        reason: &'static str,
    },
    /// An entry is a symbolic link or another special file.
    #[error("archive entry '{entry}' is a {kind}; only regular files and directories are allowed")]
    LinkEntry {
        /// The entry name.
        entry: String,
        /// `"symbolic link"` or `"special file (mode 0o...)"`.
        kind: String,
    },
    /// An entry is (or would be, as it is being decompressed) bigger than allowed.
    #[error("archive entry '{entry}' is too large: {size} bytes uncompressed exceeds the limit of {limit} bytes per entry")]
    EntryTooLarge {
        /// The entry name.
        entry: String,
        /// The size found (declared in the header or reached while decompressing).
        size: u64,
        /// The limit ([`super::ArchiveLimits::max_entry_size`]).
        limit: u64,
    },
    /// The entries together are bigger than allowed.
    #[error("archive is too large: {size} bytes uncompressed (reached at entry '{entry}') exceeds the limit of {limit} bytes in total")]
    ArchiveTooLarge {
        /// The entry at which the limit was crossed.
        entry: String,
        /// The total size found.
        size: u64,
        /// The limit ([`super::ArchiveLimits::max_total_size`]).
        limit: u64,
    },
    /// An entry expands far more than real FMU content does (a zip bomb).
    #[error("archive entry '{entry}' expands {ratio}:1 ({size} bytes from {compressed} compressed), above the allowed compression ratio of {limit}:1 (zip bomb?)")]
    CompressionRatio {
        /// The entry name.
        entry: String,
        /// Uncompressed bytes produced so far.
        size: u64,
        /// The entry's compressed size.
        compressed: u64,
        /// The ratio reached.
        ratio: u64,
        /// The limit ([`super::ArchiveLimits::max_compression_ratio`]).
        limit: u64,
    },
    /// The archive has more entries than allowed.
    #[error("archive has {count} entries, more than the limit of {limit}")]
    TooManyEntries {
        /// Number of entries.
        count: usize,
        /// The limit ([`super::ArchiveLimits::max_entries`]).
        limit: usize,
    },
    /// An entry cannot be decompressed or written.
    #[error("cannot extract archive entry '{entry}': {reason}")]
    Extract {
        /// The entry name.
        entry: String,
        /// What went wrong (corrupt data, checksum mismatch, duplicate entry, I/O error).
        reason: String,
    },
    /// The archive has no `modelDescription.xml` at its root.
    #[error("FMU {path} has no modelDescription.xml at the root of the archive")]
    MissingModelDescription {
        /// The FMU file.
        path: PathBuf,
    },
    /// `modelDescription.xml` is not valid UTF-8.
    #[error("modelDescription.xml of {path} is not valid UTF-8: {reason}")]
    ModelDescriptionEncoding {
        /// The FMU file.
        path: PathBuf,
        /// Where the decoding failed.
        reason: String,
    },
    /// The FMU is not an FMI 2.0 FMU.
    #[error("FMU {path} is an FMI {version} FMU (fmiVersion=\"{version}\" in modelDescription.xml); only FMI 2.0 is supported")]
    UnsupportedFmiVersion {
        /// The FMU file.
        path: PathBuf,
        /// The declared `fmiVersion`.
        version: String,
    },
    /// `modelDescription.xml` is malformed or breaks an FMI 2.0 rule.
    #[error("invalid modelDescription.xml in {path}: {source}")]
    ModelDescription {
        /// The FMU file.
        path: PathBuf,
        /// The parser's or validator's error (names line or variable).
        source: model_description::Error,
    },
    /// The FMU has no `CoSimulation` element.
    #[error("FMU {path} (model '{model}') does not support Co-Simulation: modelDescription.xml has no CoSimulation element{}", if *.model_exchange { " (it is a Model Exchange only FMU)" } else { "" })]
    NotCoSimulation {
        /// The FMU file.
        path: PathBuf,
        /// The model name.
        model: String,
        /// Whether it has a `ModelExchange` element.
        model_exchange: bool,
    },
    /// The FMU has no binary for this platform.
    #[error("FMU has no binary for this platform: {path} is missing (platforms present: {}; files in its directory: {})", list(platforms), list(files))]
    MissingBinary {
        /// The expected path inside the archive, e.g. `binaries/linux64/Model.so`.
        path: String,
        /// Subdirectories of `binaries/` found in the archive.
        platforms: Vec<String>,
        /// Files found in the expected platform directory (another modelIdentifier?).
        files: Vec<String>,
    },
    /// The binary cannot be loaded as a shared library.
    #[error("cannot load {path} as a shared library: {reason}")]
    NotASharedLibrary {
        /// The binary's path inside the archive.
        path: String,
        /// The dynamic loader's message.
        reason: String,
    },
    /// The binary is not a complete ELF shared object (read from the file, before any load).
    #[error("shared library {path} ({size} bytes) cannot be used: {reason}")]
    UnusableLibrary {
        /// The binary's path inside the archive.
        path: String,
        /// The file's size in bytes.
        size: u64,
        /// What is wrong with it.
        reason: String,
    },
    /// The binary is an ELF file for another machine.
    #[error("shared library {path} is built for {found}, but this machine is {expected}")]
    ForeignArchitecture {
        /// The binary's path inside the archive.
        path: String,
        /// The architecture in its ELF header.
        found: String,
        /// This machine's architecture.
        expected: String,
    },
    /// The shared library lacks an FMI 2.0 function.
    #[error("shared library {path} does not export the FMI 2.0 function {symbol}")]
    MissingSymbol {
        /// The binary's path inside the archive.
        path: String,
        /// The missing function, e.g. `fmi2DoStep`.
        symbol: &'static str,
    },
    /// `fmi2GetVersion` or `fmi2GetTypesPlatform` returns something other than FMI 2.0's value.
    #[error("shared library {path} returns \"{value}\" from {function}, expected \"{expected}\"")]
    LibraryMismatch {
        /// The binary's path inside the archive.
        path: String,
        /// The function queried.
        function: &'static str,
        /// What the library returned (`NULL` for a null pointer).
        value: String,
        /// The FMI 2.0 value.
        expected: &'static str,
    },
    /// `fmi2Instantiate` returned NULL.
    #[error("fmi2Instantiate failed for instance '{instance}' of model '{model}': {message}")]
    Instantiate {
        /// The instance name.
        instance: String,
        /// The model name.
        model: String,
        /// The FMU's log messages during the call, or a note that there were none.
        message: String,
    },
    /// An FMI function returned `fmi2Error`, `fmi2Fatal`, an unknown status, or a status the
    /// function may not return (`fmi2Discard` or `fmi2Pending` outside `fmi2DoStep`).
    #[error("{function} failed with {status} on instance '{instance}': {message}")]
    Call {
        /// The FMI function, e.g. `fmi2DoStep`.
        function: &'static str,
        /// The status it returned.
        status: Status,
        /// The instance name.
        instance: String,
        /// The FMU's log messages during the call, or a note that there were none.
        message: String,
    },
    /// `fmi2DoStep` returned `fmi2Discard`: the step was not completed.
    #[error("fmi2DoStep returned fmi2Discard on instance '{instance}' for the step from t = {time} with h = {step}{}{}: {message}", last_successful_time.map(|t| format!(" (last successful time {t})")).unwrap_or_default(), if *.terminated { ", and the FMU requests termination" } else { "" })]
    StepDiscarded {
        /// The instance name.
        instance: String,
        /// The communication point of the step.
        time: f64,
        /// The communication step size.
        step: f64,
        /// `fmi2LastSuccessfulTime` reported by the FMU, if it could be read.
        last_successful_time: Option<f64>,
        /// Whether the FMU reports `fmi2Terminated` (it wants to stop the simulation).
        terminated: bool,
        /// The FMU's log messages during the call, or a note that there were none.
        message: String,
    },
    /// An asynchronous `fmi2DoStep` did not finish in time and was cancelled with `fmi2CancelStep`.
    #[error("fmi2DoStep on instance '{instance}' for the step from t = {time} was still pending after {timeout:?} and was cancelled (pending status: {pending_status})")]
    StepTimeout {
        /// The instance name.
        instance: String,
        /// The communication point of the step.
        time: f64,
        /// The timeout ([`super::InstanceOptions::pending_timeout`]).
        timeout: std::time::Duration,
        /// The FMU's `fmi2PendingStatus` string, if it gave one.
        pending_status: String,
    },
    /// A call is not allowed in the instance's current state.
    #[error("{function} is not allowed on instance '{instance}' in state {state}")]
    WrongState {
        /// The operation or FMI function.
        function: &'static str,
        /// The instance name.
        instance: String,
        /// The current state.
        state: &'static str,
    },
    /// No variable has this name.
    #[error("model '{model}' has no variable named '{name}'")]
    UnknownVariable {
        /// The model name.
        model: String,
        /// The name looked up.
        name: String,
    },
    /// No variable of this type has this value reference.
    #[error("model '{model}' has no {kind} variable with value reference {value_reference}")]
    UnknownValueReference {
        /// The model name.
        model: String,
        /// The type looked up.
        kind: VariableKind,
        /// The value reference.
        value_reference: u32,
    },
    /// The variable has another type than the access requested.
    #[error("variable '{variable}' is of type {actual}, not {requested}")]
    TypeMismatch {
        /// The variable name.
        variable: String,
        /// Its type.
        actual: VariableKind,
        /// The type of the access.
        requested: VariableKind,
    },
    /// The variable cannot be set in the current state (FMI 2.0 section 4.2.4 state machine).
    #[error("variable '{variable}' (causality {causality}, variability {variability}) cannot be set {when}")]
    NotSettable {
        /// The variable name.
        variable: String,
        /// Its causality.
        causality: Causality,
        /// Its variability.
        variability: Variability,
        /// When the set was attempted, e.g. `"after initialization"`.
        when: &'static str,
    },
    /// A parameter assignment `NAME=VALUE` names no parameter of the model.
    #[error("model '{model}' has no parameter named '{name}' (parameters: {})", known.join(", "))]
    UnknownParameter {
        /// The model name.
        model: String,
        /// The name given.
        name: String,
        /// The parameters of the model.
        known: Vec<String>,
    },
    /// A value is not valid for a variable.
    #[error("invalid value '{value}' for variable '{variable}': {reason}")]
    InvalidValue {
        /// The variable name (or the whole assignment text if it has no `=`).
        variable: String,
        /// The text given.
        value: String,
        /// What is wrong.
        reason: String,
    },
    /// A value is not an item of the variable's enumeration.
    #[error("'{item}' is not an item of enumeration '{enumeration}' of variable '{variable}' (items: {})", known.join(", "))]
    UnknownEnumerationItem {
        /// The variable name.
        variable: String,
        /// The enumeration type name.
        enumeration: String,
        /// The item name or value given.
        item: String,
        /// The items as `name=value`.
        known: Vec<String>,
    },
    /// Slices passed to a set/get call have different lengths.
    #[error("{function}: {references} value references but {values} values")]
    LengthMismatch {
        /// The operation.
        function: &'static str,
        /// Number of value references.
        references: usize,
        /// Number of values.
        values: usize,
    },
    /// The FMU does not declare a capability the call needs.
    #[error("model '{model}' does not support {capability} (its CoSimulation element does not declare it)")]
    NotSupported {
        /// The model name.
        model: String,
        /// The capability attribute, e.g. `canGetAndSetFMUstate`.
        capability: &'static str,
    },
    /// An FMU state handle belongs to another instance.
    #[error(
        "FMU state was taken from instance '{owner}' and cannot be used with instance '{instance}'"
    )]
    ForeignState {
        /// The instance the state belongs to.
        owner: String,
        /// The instance it was used with.
        instance: String,
    },
    /// `fmi2SerializedFMUstateSize` reported more bytes than the importer accepts.
    #[error(
        "fmi2SerializedFMUstateSize on instance '{instance}' reported {size} bytes, more than \
         the limit of {limit} bytes of a serialized FMU state"
    )]
    StateTooLarge {
        /// The instance name.
        instance: String,
        /// The size the FMU reported.
        size: usize,
        /// The limit.
        limit: usize,
    },
    /// The FMU returned a NULL pointer where it must return data.
    #[error("{function} on instance '{instance}' returned a NULL {what}")]
    NullFromFmu {
        /// The FMI function.
        function: &'static str,
        /// The instance name.
        instance: String,
        /// What was NULL.
        what: &'static str,
    },
}

/// Shorthand for results of the importer.
pub type Result<T, E = ImportError> = std::result::Result<T, E>;

/// Formats a list for a message, `none` if empty.
fn list(items: &[String]) -> String {
    if items.is_empty() {
        "none".to_owned()
    } else {
        items.join(", ")
    }
}
