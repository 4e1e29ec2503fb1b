//! The FMI 2.0 status codes (`fmi2Status`) as a Rust enum.

use std::fmt;

use fmi_sys::fmi2;

/// A status code returned by an FMI 2.0 function or passed to the logger callback.
///
/// Codes outside the standard's range are kept as [`Status::Unknown`] instead of being rejected,
/// because the value comes from foreign code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// `fmi2OK`: all well.
    Ok,
    /// `fmi2Warning`: things are not quite right, but the computation can continue.
    Warning,
    /// `fmi2Discard`: the call was not carried out (e.g. the step was rejected); the state is unchanged.
    Discard,
    /// `fmi2Error`: the call failed; the instance may only be reset or freed.
    Error,
    /// `fmi2Fatal`: the model computations are irreparably corrupted for all instances.
    Fatal,
    /// `fmi2Pending`: an asynchronous `fmi2DoStep` is still running.
    Pending,
    /// A code outside the FMI 2.0 range.
    Unknown(u32),
}

impl Status {
    /// Converts a raw `fmi2Status`.
    pub fn from_raw(raw: fmi2::fmi2Status) -> Self {
        match raw {
            fmi2::fmi2Status_fmi2OK => Status::Ok,
            fmi2::fmi2Status_fmi2Warning => Status::Warning,
            fmi2::fmi2Status_fmi2Discard => Status::Discard,
            fmi2::fmi2Status_fmi2Error => Status::Error,
            fmi2::fmi2Status_fmi2Fatal => Status::Fatal,
            fmi2::fmi2Status_fmi2Pending => Status::Pending,
            other => Status::Unknown(other),
        }
    }

    /// The `fmi2Status` code.
    pub fn raw(self) -> fmi2::fmi2Status {
        match self {
            Status::Ok => fmi2::fmi2Status_fmi2OK,
            Status::Warning => fmi2::fmi2Status_fmi2Warning,
            Status::Discard => fmi2::fmi2Status_fmi2Discard,
            Status::Error => fmi2::fmi2Status_fmi2Error,
            Status::Fatal => fmi2::fmi2Status_fmi2Fatal,
            Status::Pending => fmi2::fmi2Status_fmi2Pending,
            Status::Unknown(code) => code,
        }
    }

    /// True for `fmi2Error`, `fmi2Fatal` and codes outside the standard: the call failed.
    pub fn is_failure(self) -> bool {
        matches!(self, Status::Error | Status::Fatal | Status::Unknown(_))
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Ok => f.write_str("fmi2OK"),
            Status::Warning => f.write_str("fmi2Warning"),
            Status::Discard => f.write_str("fmi2Discard"),
            Status::Error => f.write_str("fmi2Error"),
            Status::Fatal => f.write_str("fmi2Fatal"),
            Status::Pending => f.write_str("fmi2Pending"),
            Status::Unknown(code) => write!(f, "unknown status code {code}"),
        }
    }
}
