//! A harness for an FMU's tests of its own C ABI: the library loaded through fmi-import's raw
//! layer (one table of the 34 functions for the whole workspace) and a log per instance
//! through the importer's logger callback (one C logger shim for the whole workspace).

use std::path::Path;

use fmi_import::raw::{CallbackLog, Library};
use fmi_sys::fmi2::*;

/// fmi2OK.
pub const OK: fmi2Status = fmi2Status_fmi2OK;
/// fmi2Discard.
pub const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
/// fmi2Error.
pub const ERROR: fmi2Status = fmi2Status_fmi2Error;
/// fmi2Fatal.
pub const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

/// The instance name a [`Sink`] reports for messages whose `instanceName` is NULL.
pub const NULL_NAME: &str = "<NULL>";

/// Loads the FMU library at `path` and resolves its functions, or panics naming the reason.
pub fn load(path: &Path) -> Library {
    Library::load(path, &path.display().to_string())
        .unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()))
}

/// One message received by the logger.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogEntry {
    /// `instanceName` argument ([`NULL_NAME`] for NULL).
    pub instance: String,
    /// `status` argument.
    pub status: fmi2Status,
    /// `category` argument (empty for NULL).
    pub category: String,
    /// The formatted message.
    pub message: String,
}

/// The log of one instance; its [`Sink::callbacks`] go to `fmi2Instantiate`.
pub struct Sink {
    log: CallbackLog,
}

impl Sink {
    /// An empty log. Boxed, so the address behind the callbacks stays put.
    pub fn new() -> Box<Self> {
        Box::new(Self {
            log: CallbackLog::new(NULL_NAME),
        })
    }

    /// Everything logged so far.
    pub fn entries(&self) -> Vec<LogEntry> {
        self.log.messages().into_iter().map(entry).collect()
    }

    /// Removes and returns everything logged so far.
    pub fn take(&self) -> Vec<LogEntry> {
        self.log.take().into_iter().map(entry).collect()
    }

    /// The formatted messages logged so far.
    pub fn messages(&self) -> Vec<String> {
        self.log.messages().into_iter().map(|m| m.message).collect()
    }

    /// The callbacks for `fmi2Instantiate` with this sink as environment; they must not
    /// outlive the sink.
    pub fn callbacks(&self) -> Box<fmi2CallbackFunctions> {
        Box::new(self.log.callbacks())
    }
}

fn entry(m: fmi_import::LogMessage) -> LogEntry {
    LogEntry {
        instance: m.instance,
        status: m.status.raw(),
        category: m.category,
        message: m.message,
    }
}

/// `file://` URI of `path`, with every byte outside [A-Za-z0-9/._-] percent-encoded.
pub fn file_uri(path: &Path) -> String {
    let mut uri = String::from("file://");
    for &b in path.to_str().expect("a UTF-8 path").as_bytes() {
        if b.is_ascii_alphanumeric() || b"/._-".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}
