//! The `fmi2Get*Status` queries after a step.

use super::*;

/// The kinds of status information of `fmi2Get*Status` (`fmi2StatusKind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatusKind {
    /// `fmi2DoStepStatus` (status of an asynchronous step, via `fmi2GetStatus`).
    DoStepStatus,
    /// `fmi2PendingStatus` (description of a pending step, via `fmi2GetStringStatus`).
    PendingStatus,
    /// `fmi2LastSuccessfulTime` (after a discarded step, via `fmi2GetRealStatus`).
    LastSuccessfulTime,
    /// `fmi2Terminated` (whether the slave wants to stop, via `fmi2GetBooleanStatus`).
    Terminated,
}

impl StatusKind {
    fn raw(self) -> fmi2::fmi2StatusKind {
        match self {
            Self::DoStepStatus => fmi2::fmi2StatusKind_fmi2DoStepStatus,
            Self::PendingStatus => fmi2::fmi2StatusKind_fmi2PendingStatus,
            Self::LastSuccessfulTime => fmi2::fmi2StatusKind_fmi2LastSuccessfulTime,
            Self::Terminated => fmi2::fmi2StatusKind_fmi2Terminated,
        }
    }
}

impl Instance {
    /// `fmi2GetStatus` (only [`StatusKind::DoStepStatus`] is defined for it).
    pub fn status(&mut self, kind: StatusKind) -> Result<Status> {
        self.require("fmi2GetStatus", AFTER_STEP)?;
        let mut value: fmi2::fmi2Status = fmi2::fmi2Status_fmi2OK;
        self.call("fmi2GetStatus", |f, c| unsafe {
            (f.get_status)(c, kind.raw(), &mut value)
        })?;
        Ok(Status::from_raw(value))
    }

    /// `fmi2GetRealStatus` (only [`StatusKind::LastSuccessfulTime`] is defined for it).
    pub fn real_status(&mut self, kind: StatusKind) -> Result<f64> {
        self.require("fmi2GetRealStatus", AFTER_STEP)?;
        let mut value = 0.0;
        self.call("fmi2GetRealStatus", |f, c| unsafe {
            (f.get_real_status)(c, kind.raw(), &mut value)
        })?;
        Ok(value)
    }

    /// `fmi2GetIntegerStatus` (FMI 2.0 defines no kind for it; provided for completeness).
    pub fn integer_status(&mut self, kind: StatusKind) -> Result<i32> {
        self.require("fmi2GetIntegerStatus", AFTER_STEP)?;
        let mut value = 0;
        self.call("fmi2GetIntegerStatus", |f, c| unsafe {
            (f.get_integer_status)(c, kind.raw(), &mut value)
        })?;
        Ok(value)
    }

    /// `fmi2GetBooleanStatus` (only [`StatusKind::Terminated`] is defined for it).
    pub fn boolean_status(&mut self, kind: StatusKind) -> Result<bool> {
        self.require("fmi2GetBooleanStatus", AFTER_STEP)?;
        let mut value = 0;
        self.call("fmi2GetBooleanStatus", |f, c| unsafe {
            (f.get_boolean_status)(c, kind.raw(), &mut value)
        })?;
        Ok(value != 0)
    }

    /// `fmi2GetStringStatus` (only [`StatusKind::PendingStatus`] is defined for it).
    pub fn string_status(&mut self, kind: StatusKind) -> Result<String> {
        self.require("fmi2GetStringStatus", AFTER_STEP)?;
        let mut value: fmi2::fmi2String = std::ptr::null();
        self.call("fmi2GetStringStatus", |f, c| unsafe {
            (f.get_string_status)(c, kind.raw(), &mut value)
        })?;
        self.copy_string("fmi2GetStringStatus", value)
    }

    pub(super) fn copy_string(
        &self,
        function: &'static str,
        text: fmi2::fmi2String,
    ) -> Result<String> {
        if text.is_null() {
            return Err(ImportError::NullFromFmu {
                function,
                instance: self.name.clone(),
                what: "string",
            });
        }
        // SAFETY: a non-NULL fmi2String is NUL-terminated and valid until the next call.
        Ok(unsafe { CStr::from_ptr(text) }
            .to_string_lossy()
            .into_owned())
    }
}
