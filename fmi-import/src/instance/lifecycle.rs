//! The instance's life cycle: debug logging, experiment set-up, initialization, steps
//! (synchronous or asynchronous), termination and reset.

use super::*;

impl Instance {
    /// Turns debug logging on or off (`fmi2SetDebugLogging`); `categories` restricts it to the
    /// given log categories (empty: all).
    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Result<()> {
        self.require("fmi2SetDebugLogging", NOT_FATAL)?;
        let owned = categories
            .iter()
            .map(|c| {
                CString::new(*c).map_err(|_| ImportError::InvalidValue {
                    variable: "log category".to_owned(),
                    value: (*c).to_owned(),
                    reason: "contains a NUL byte".to_owned(),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let pointers: Vec<fmi2::fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        self.call("fmi2SetDebugLogging", |f, c| unsafe {
            (f.set_debug_logging)(
                c,
                fmi2::fmi2Boolean::from(logging_on),
                pointers.len(),
                pointers.as_ptr(),
            )
        })
    }

    /// `fmi2SetupExperiment` with an optional tolerance, the start time and an optional stop time.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<()> {
        self.require("fmi2SetupExperiment", &[InstanceState::Instantiated])?;
        self.call("fmi2SetupExperiment", |f, c| unsafe {
            (f.setup_experiment)(
                c,
                fmi2::fmi2Boolean::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start_time,
                fmi2::fmi2Boolean::from(stop_time.is_some()),
                stop_time.unwrap_or(0.0),
            )
        })
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<()> {
        self.require(
            "fmi2EnterInitializationMode",
            &[InstanceState::Instantiated],
        )?;
        self.call("fmi2EnterInitializationMode", |f, c| unsafe {
            (f.enter_initialization_mode)(c)
        })?;
        self.state = InstanceState::InitializationMode;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`; the instance is then ready to step.
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        self.require(
            "fmi2ExitInitializationMode",
            &[InstanceState::InitializationMode],
        )?;
        self.call("fmi2ExitInitializationMode", |f, c| unsafe {
            (f.exit_initialization_mode)(c)
        })?;
        self.state = InstanceState::StepComplete;
        Ok(())
    }

    /// Set-up and initialization in one: `fmi2SetupExperiment` (no tolerance),
    /// `fmi2EnterInitializationMode`, `fmi2ExitInitializationMode`. Parameters must be set
    /// before.
    pub fn initialize(&mut self, start_time: f64, stop_time: Option<f64>) -> Result<()> {
        self.setup_experiment(None, start_time, stop_time)?;
        self.enter_initialization_mode()?;
        self.exit_initialization_mode()
    }

    /// `fmi2DoStep` from `time` over `step`. `no_set_prior` is
    /// `noSetFMUStatePriorToCurrentPoint` (true if the FMU state will not be set back before
    /// `time`).
    ///
    /// `fmi2Pending` (an asynchronous step) is handled by polling `fmi2GetStatus(fmi2DoStepStatus)`
    /// until the step finishes or [`InstanceOptions::pending_timeout`] passes (then the step is
    /// cancelled: [`ImportError::StepTimeout`]). `fmi2Discard` gives
    /// [`ImportError::StepDiscarded`] with `fmi2LastSuccessfulTime` and `fmi2Terminated`.
    pub fn do_step(&mut self, time: f64, step: f64, no_set_prior: bool) -> Result<()> {
        self.require("fmi2DoStep", &[InstanceState::StepComplete])?;
        let mark = self.log.mark();
        let in_call = crate::in_call::InCall::enter("fmi2DoStep");
        // SAFETY: the component is live; the arguments are plain values.
        let raw = unsafe {
            (self.functions().do_step)(
                self.component.as_ptr(),
                time,
                step,
                fmi2::fmi2Boolean::from(no_set_prior),
            )
        };
        drop(in_call);
        let mut status = Status::from_raw(raw);
        if status == Status::Pending {
            status = self.wait_for_step(time, mark)?;
        }
        match status {
            Status::Ok | Status::Warning => {
                self.state = InstanceState::StepComplete;
                Ok(())
            }
            Status::Discard => {
                self.state = InstanceState::StepFailed;
                let message = self.logged_since(mark);
                let mut last_successful_time = f64::NAN;
                let mut terminated: fmi2::fmi2Boolean = 0;
                let component = self.component.as_ptr();
                // SAFETY: plain out-parameters; failures only leave the defaults (these queries
                // are informative and must not move the instance to the error state).
                let (time_status, terminated_status) = unsafe {
                    (
                        Status::from_raw((self.functions().get_real_status)(
                            component,
                            fmi2::fmi2StatusKind_fmi2LastSuccessfulTime,
                            &mut last_successful_time,
                        )),
                        Status::from_raw((self.functions().get_boolean_status)(
                            component,
                            fmi2::fmi2StatusKind_fmi2Terminated,
                            &mut terminated,
                        )),
                    )
                };
                let ok = |s: Status| matches!(s, Status::Ok | Status::Warning);
                Err(ImportError::StepDiscarded {
                    instance: self.name.clone(),
                    time,
                    step,
                    last_successful_time: ok(time_status).then_some(last_successful_time),
                    terminated: ok(terminated_status) && terminated != 0,
                    message,
                })
            }
            other => Err(self.failure("fmi2DoStep", other, mark)),
        }
    }

    /// Polls a pending step until it is done; returns the step's final status.
    fn wait_for_step(&mut self, time: f64, mark: u64) -> Result<Status> {
        let started = Instant::now();
        let mut pause = Duration::from_micros(10);
        loop {
            let mut value: fmi2::fmi2Status = fmi2::fmi2Status_fmi2Pending;
            let status = Status::from_raw(unsafe {
                (self.functions().get_status)(
                    self.component.as_ptr(),
                    fmi2::fmi2StatusKind_fmi2DoStepStatus,
                    &mut value,
                )
            });
            if !matches!(status, Status::Ok | Status::Warning) {
                return Err(self.failure("fmi2GetStatus", status, mark));
            }
            let step_status = Status::from_raw(value);
            if step_status != Status::Pending {
                return Ok(step_status);
            }
            if started.elapsed() >= self.pending_timeout {
                let pending_status = self
                    .pending_status_text()
                    .unwrap_or_else(|| "none given".to_owned());
                let cancel = Status::from_raw(unsafe {
                    (self.functions().cancel_step)(self.component.as_ptr())
                });
                if cancel.is_failure() {
                    return Err(self.failure("fmi2CancelStep", cancel, mark));
                }
                self.state = InstanceState::StepCanceled;
                return Err(ImportError::StepTimeout {
                    instance: self.name.clone(),
                    time,
                    timeout: self.pending_timeout,
                    pending_status,
                });
            }
            std::thread::sleep(pause);
            pause = (pause * 2).min(Duration::from_millis(10));
        }
    }

    /// `fmi2GetStringStatus(fmi2PendingStatus)` while a step is pending, if the FMU gives one.
    fn pending_status_text(&self) -> Option<String> {
        let mut text: fmi2::fmi2String = std::ptr::null();
        let status = Status::from_raw(unsafe {
            (self.functions().get_string_status)(
                self.component.as_ptr(),
                fmi2::fmi2StatusKind_fmi2PendingStatus,
                &mut text,
            )
        });
        // SAFETY: a non-NULL result is a NUL-terminated string owned by the FMU.
        (!status.is_failure() && !text.is_null()).then(|| {
            unsafe { CStr::from_ptr(text) }
                .to_string_lossy()
                .into_owned()
        })
    }

    /// `fmi2Terminate`: ends the simulation; afterwards only getters, reset and drop remain.
    pub fn terminate(&mut self) -> Result<()> {
        self.require(
            "fmi2Terminate",
            &[
                InstanceState::StepComplete,
                InstanceState::StepFailed,
                InstanceState::StepCanceled,
            ],
        )?;
        self.free_dropped_states();
        self.call("fmi2Terminate", |f, c| unsafe { (f.terminate)(c) })?;
        self.state = InstanceState::Terminated;
        Ok(())
    }

    /// `fmi2Reset`: back to the state after instantiation (parameters at their start values).
    pub fn reset(&mut self) -> Result<()> {
        self.require("fmi2Reset", NOT_FATAL)?;
        self.free_dropped_states();
        self.call("fmi2Reset", |f, c| unsafe { (f.reset)(c) })?;
        self.state = InstanceState::Instantiated;
        Ok(())
    }
}
