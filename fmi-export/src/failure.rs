//! How an FMI call fails: [`Failure`] with its [`Severity`], and [`CallResult`].

/// How a failed call ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// fmi2Discard: the requested information is not available; the state is unchanged.
    Discard,
    /// fmi2Error: the instance goes to the error state.
    Error,
    /// fmi2Error for a request refused before anything changed (a communication step the
    /// model cannot take): the instance stays in its state, so a master's usual cleanup
    /// after a failed call (fmi2Terminate, fmi2FreeInstance) succeeds.
    Rejected,
    /// fmi2Fatal: the instance goes to the fatal state.
    Fatal,
}

/// Why a call failed, with the message for the logger.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Failure {
    /// How the call ends.
    pub severity: Severity,
    /// What went wrong, naming the variable, value or argument.
    pub message: String,
}

impl Failure {
    /// An fmi2Error failure.
    pub fn error(message: impl Into<String>) -> Self {
        Self {
            severity: Severity::Error,
            message: message.into(),
        }
    }

    /// An fmi2Error that leaves the instance's state as it was (see [`Severity::Rejected`]).
    pub fn rejected(message: impl Into<String>) -> Self {
        Self {
            severity: Severity::Rejected,
            message: message.into(),
        }
    }

    /// An fmi2Discard outcome.
    pub fn discard(message: impl Into<String>) -> Self {
        Self {
            severity: Severity::Discard,
            message: message.into(),
        }
    }

    /// An fmi2Fatal failure.
    pub fn fatal(message: impl Into<String>) -> Self {
        Self {
            severity: Severity::Fatal,
            message: message.into(),
        }
    }
}

/// Result of an instance operation.
pub type CallResult<T = ()> = Result<T, Failure>;
