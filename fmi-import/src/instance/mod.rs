//! [`Instance`]: one instantiated Co-Simulation slave with a checked, safe API over the FMU's
//! C functions.
//!
//! The instance tracks the FMI 2.0 Co-Simulation state machine (section 4.2.4) and refuses calls
//! the current state does not allow, with an error naming the call and the state, before they
//! reach the FMU. Every call returning `fmi2Error` or `fmi2Fatal` becomes [`ImportError::Call`]
//! with the messages the FMU logged during the call.

use std::ffi::{c_void, CStr, CString};
use std::ptr::NonNull;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::{Duration, Instant};

use fmi_sys::fmi2;
use model_description::{ModelDescription, VariableType};

use super::error::{ImportError, Result};
use super::fmu::{Fmu, Shared};
use super::library::Functions;
use super::logger::{self, LogContext, LogHook, LogMessage, Registration};
use super::state::{FmuState, StateBook};
use super::status::Status;
use super::variables::{not_settable, Assignment, SetPhase, Value, ValueType, VariableRefs};

extern "C" {
    fn calloc(count: usize, size: usize) -> *mut c_void;
    fn free(pointer: *mut c_void);
}

/// How an instance is created (see [`Fmu::instantiate_with`]).
#[derive(Clone)]
pub struct InstanceOptions {
    /// `loggingOn` of `fmi2Instantiate`: whether the FMU logs debug messages. Default false.
    pub logging_on: bool,
    /// `visible` of `fmi2Instantiate` (interactive mode for tool-coupling FMUs). Default false.
    pub visible: bool,
    /// Called with every message the FMU logs, on the thread it logs from. Default none; the
    /// messages always go to the `log` crate (target `"fmu"`) and to
    /// [`Instance::recent_log`].
    pub log_hook: Option<LogHook>,
    /// How long [`Instance::do_step`] waits for an asynchronous step (`fmi2Pending`) before
    /// cancelling it with `fmi2CancelStep`. Default 60 s.
    pub pending_timeout: Duration,
}

impl Default for InstanceOptions {
    fn default() -> Self {
        Self {
            logging_on: false,
            visible: false,
            log_hook: None,
            pending_timeout: Duration::from_secs(60),
        }
    }
}

/// The state of an instance in the FMI 2.0 Co-Simulation state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InstanceState {
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated,
    /// After `fmi2EnterInitializationMode`.
    InitializationMode,
    /// After `fmi2ExitInitializationMode` or a completed `fmi2DoStep` (`stepComplete`).
    StepComplete,
    /// After a step returned `fmi2Discard` (`stepFailed`).
    StepFailed,
    /// After a pending step was cancelled (`stepCanceled`).
    StepCanceled,
    /// After `fmi2Terminate`.
    Terminated,
    /// After a call returned `fmi2Error`: only reset, getters (for debugging) and drop remain.
    Error,
    /// After a call returned `fmi2Fatal`: no further call is made, not even `fmi2FreeInstance`.
    Fatal,
}

impl InstanceState {
    /// The state's name in the FMI 2.0 standard.
    pub fn name(self) -> &'static str {
        match self {
            Self::Instantiated => "instantiated",
            Self::InitializationMode => "initializationMode",
            Self::StepComplete => "stepComplete",
            Self::StepFailed => "stepFailed",
            Self::StepCanceled => "stepCanceled",
            Self::Terminated => "terminated",
            Self::Error => "error",
            Self::Fatal => "fatal",
        }
    }
}

/// Everything but `Fatal`.
const NOT_FATAL: &[InstanceState] = &[
    InstanceState::Instantiated,
    InstanceState::InitializationMode,
    InstanceState::StepComplete,
    InstanceState::StepFailed,
    InstanceState::StepCanceled,
    InstanceState::Terminated,
    InstanceState::Error,
];
/// States in which variables may be read.
const READABLE: &[InstanceState] = &[
    InstanceState::InitializationMode,
    InstanceState::StepComplete,
    InstanceState::StepFailed,
    InstanceState::StepCanceled,
    InstanceState::Terminated,
    InstanceState::Error,
];
/// States after a step, in which the `fmi2Get*Status` functions may be called.
const AFTER_STEP: &[InstanceState] = &[
    InstanceState::StepComplete,
    InstanceState::StepFailed,
    InstanceState::StepCanceled,
    InstanceState::Terminated,
];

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

/// An instance of a Co-Simulation FMU.
///
/// `Send` (it may move to another thread) but not `Sync`: FMI allows calls on one instance
/// from any thread, but not at the same time. Dropping it frees all its FMU states and then the
/// instance (`fmi2FreeInstance`); the library stays loaded while any instance lives.
pub struct Instance {
    component: NonNull<c_void>,
    name: String,
    state: InstanceState,
    pending_timeout: Duration,
    states: Arc<StateBook>,
    log: Registration,
    /// Must stay valid until `fmi2FreeInstance`: the FMU may keep the pointer.
    _callbacks: Box<fmi2::fmi2CallbackFunctions>,
    /// Counts this instance in [`Shared::instances`] until dropped (after `fmi2FreeInstance`).
    _count: InstanceCount,
    shared: Arc<Shared>,
}

/// Decrements the FMU's live-instance count when dropped.
struct InstanceCount(Arc<Shared>);

impl Drop for InstanceCount {
    fn drop(&mut self) {
        self.0.instances.fetch_sub(1, Ordering::AcqRel);
    }
}

// SAFETY: FMI 2.0 lets an instance be used from any thread as long as calls do not overlap,
// which `&mut self` on every FMU call guarantees; the callbacks struct and log context are
// owned by the instance (the context is shared only through a mutex-protected registry).
unsafe impl Send for Instance {}

impl Instance {
    pub(crate) fn new(shared: Arc<Shared>, name: &str, options: InstanceOptions) -> Result<Self> {
        let model = shared.description.model_name.clone();
        let live = shared.instances.fetch_add(1, Ordering::AcqRel);
        let guard = InstanceCount(Arc::clone(&shared));
        if live > 0
            && shared
                .co_simulation
                .can_be_instantiated_only_once_per_process
        {
            return Err(ImportError::NotSupported {
                model,
                capability: "more than one instance (canBeInstantiatedOnlyOncePerProcess is true)",
            });
        }
        let to_c = |text: &str, what: &str| {
            CString::new(text).map_err(|_| ImportError::Instantiate {
                instance: name.to_owned(),
                model: model.clone(),
                message: format!("the {what} contains a NUL byte"),
            })
        };
        let c_name = to_c(name, "instance name")?;
        let c_guid = to_c(&shared.description.guid, "GUID")?;
        let c_resources = to_c(&shared.resource_uri, "resource location")?;
        let log = LogContext::register(name, options.log_hook);
        let callbacks = Box::new(fmi2::fmi2CallbackFunctions {
            logger: logger::callback(),
            allocateMemory: Some(calloc),
            freeMemory: Some(free),
            stepFinished: None,
            componentEnvironment: log.environment(),
        });
        let mark = log.mark();
        // SAFETY: all strings are NUL-terminated and outlive the call; the callbacks struct
        // outlives the instance.
        let component = unsafe {
            (shared.library.functions.instantiate)(
                c_name.as_ptr(),
                fmi2::fmi2Type_fmi2CoSimulation,
                c_guid.as_ptr(),
                c_resources.as_ptr(),
                &*callbacks,
                fmi2::fmi2Boolean::from(options.visible),
                fmi2::fmi2Boolean::from(options.logging_on),
            )
        };
        let Some(component) = NonNull::new(component) else {
            return Err(ImportError::Instantiate {
                instance: name.to_owned(),
                model,
                message: log
                    .messages_since(mark)
                    .unwrap_or_else(|| "it returned NULL and logged no message".to_owned()),
            });
        };
        Ok(Self {
            component,
            name: name.to_owned(),
            state: InstanceState::Instantiated,
            pending_timeout: options.pending_timeout,
            states: Arc::new(StateBook::default()),
            log,
            _callbacks: callbacks,
            _count: guard,
            shared,
        })
    }

    /// The instance name given to `fmi2Instantiate`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The current state in the FMI 2.0 CS state machine.
    pub fn state(&self) -> InstanceState {
        self.state
    }

    /// The FMU this instance belongs to.
    pub fn fmu(&self) -> Fmu {
        Fmu {
            shared: Arc::clone(&self.shared),
        }
    }

    /// The FMU's model description.
    pub fn model_description(&self) -> &ModelDescription {
        &self.shared.description
    }

    /// The last messages the FMU logged for this instance (at most
    /// [`super::RECENT_LOG_CAPACITY`]), oldest first.
    pub fn recent_log(&self) -> Vec<LogMessage> {
        self.log.recent()
    }

    // ----- calling into the FMU -----------------------------------------------------------

    fn functions(&self) -> &Functions {
        &self.shared.library.functions
    }

    fn require(&self, function: &'static str, allowed: &[InstanceState]) -> Result<()> {
        if allowed.contains(&self.state) {
            Ok(())
        } else {
            Err(ImportError::WrongState {
                function,
                instance: self.name.clone(),
                state: self.state.name(),
            })
        }
    }

    /// The error for a failed call, moving the instance to `error` or `fatal`.
    fn failure(&mut self, function: &'static str, status: Status, mark: u64) -> ImportError {
        self.state = if status == Status::Fatal {
            InstanceState::Fatal
        } else {
            InstanceState::Error
        };
        ImportError::Call {
            function,
            status,
            instance: self.name.clone(),
            message: self.logged_since(mark),
        }
    }

    fn logged_since(&self, mark: u64) -> String {
        self.log
            .messages_since(mark)
            .unwrap_or_else(|| "the FMU logged no message".to_owned())
    }

    /// Calls `call` with the function table and component and checks the returned status:
    /// `fmi2OK` and `fmi2Warning` pass, anything else is an error.
    fn call(
        &mut self,
        function: &'static str,
        call: impl FnOnce(&Functions, fmi2::fmi2Component) -> fmi2::fmi2Status,
    ) -> Result<()> {
        let mark = self.log.mark();
        let status = Status::from_raw(call(self.functions(), self.component.as_ptr()));
        match status {
            Status::Ok | Status::Warning => Ok(()),
            other => Err(self.failure(function, other, mark)),
        }
    }

    // ----- lifecycle ------------------------------------------------------------------------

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
        // SAFETY: the component is live; the arguments are plain values.
        let raw = unsafe {
            (self.functions().do_step)(
                self.component.as_ptr(),
                time,
                step,
                fmi2::fmi2Boolean::from(no_set_prior),
            )
        };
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

    // ----- status queries -------------------------------------------------------------------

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

    fn copy_string(&self, function: &'static str, text: fmi2::fmi2String) -> Result<String> {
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

    // ----- variables: pre-resolved slices (no allocation) -----------------------------------

    fn check_refs(
        &self,
        function: &'static str,
        refs: &VariableRefs,
        requested: ValueType,
        values: usize,
    ) -> Result<()> {
        if let (true, Some(&position)) = (refs.value_type != requested, refs.positions.first()) {
            let variable = &self.shared.description.model_variables[position];
            return Err(ImportError::TypeMismatch {
                variable: variable.name.clone(),
                actual: variable.kind(),
                requested: requested.kind(),
            });
        }
        if refs.len() != values {
            return Err(ImportError::LengthMismatch {
                function,
                references: refs.len(),
                values,
            });
        }
        Ok(())
    }

    fn set_phase(&self, function: &'static str) -> Result<SetPhase> {
        match self.state {
            InstanceState::Instantiated => Ok(SetPhase::Instantiated),
            InstanceState::InitializationMode => Ok(SetPhase::Initialization),
            InstanceState::StepComplete => Ok(SetPhase::Stepping),
            _ => Err(ImportError::WrongState {
                function,
                instance: self.name.clone(),
                state: self.state.name(),
            }),
        }
    }

    #[inline]
    fn check_set(
        &self,
        function: &'static str,
        refs: &VariableRefs,
        requested: ValueType,
        values: usize,
    ) -> Result<()> {
        self.check_refs(function, refs, requested, values)?;
        let phase = self.set_phase(function)?;
        match refs.first_unsettable(phase) {
            Some(position) => Err(not_settable(&self.shared.description, position, phase)),
            None => Ok(()),
        }
    }

    /// `fmi2GetReal` of `refs` into `values` (same length).
    pub fn get_reals(&mut self, refs: &VariableRefs, values: &mut [f64]) -> Result<()> {
        self.require("fmi2GetReal", READABLE)?;
        self.check_refs("fmi2GetReal", refs, ValueType::Real, values.len())?;
        let vr = refs.value_references();
        self.call("fmi2GetReal", |f, c| unsafe {
            (f.get_real)(c, vr.as_ptr(), vr.len(), values.as_mut_ptr())
        })
    }

    /// `fmi2SetReal` of `refs` to `values` (same length); every variable must be settable in
    /// the current state.
    pub fn set_reals(&mut self, refs: &VariableRefs, values: &[f64]) -> Result<()> {
        self.check_set("fmi2SetReal", refs, ValueType::Real, values.len())?;
        let vr = refs.value_references();
        self.call("fmi2SetReal", |f, c| unsafe {
            (f.set_real)(c, vr.as_ptr(), vr.len(), values.as_ptr())
        })
    }

    /// `fmi2GetInteger` of `refs` (Integer and Enumeration variables) into `values`.
    pub fn get_integers(&mut self, refs: &VariableRefs, values: &mut [i32]) -> Result<()> {
        self.require("fmi2GetInteger", READABLE)?;
        self.check_refs("fmi2GetInteger", refs, ValueType::Integer, values.len())?;
        let vr = refs.value_references();
        self.call("fmi2GetInteger", |f, c| unsafe {
            (f.get_integer)(c, vr.as_ptr(), vr.len(), values.as_mut_ptr())
        })
    }

    /// `fmi2SetInteger` of `refs` (Integer and Enumeration variables) to `values`.
    pub fn set_integers(&mut self, refs: &VariableRefs, values: &[i32]) -> Result<()> {
        self.check_set("fmi2SetInteger", refs, ValueType::Integer, values.len())?;
        let vr = refs.value_references();
        self.call("fmi2SetInteger", |f, c| unsafe {
            (f.set_integer)(c, vr.as_ptr(), vr.len(), values.as_ptr())
        })
    }

    /// `fmi2GetBoolean` of `refs` into `values`.
    pub fn get_booleans(&mut self, refs: &VariableRefs, values: &mut [bool]) -> Result<()> {
        self.require("fmi2GetBoolean", READABLE)?;
        self.check_refs("fmi2GetBoolean", refs, ValueType::Boolean, values.len())?;
        let mut raw = [0 as fmi2::fmi2Boolean; BOOLEAN_CHUNK];
        for (vr, out) in refs
            .value_references()
            .chunks(BOOLEAN_CHUNK)
            .zip(values.chunks_mut(BOOLEAN_CHUNK))
        {
            let raw = &mut raw[..vr.len()];
            self.call("fmi2GetBoolean", |f, c| unsafe {
                (f.get_boolean)(c, vr.as_ptr(), vr.len(), raw.as_mut_ptr())
            })?;
            for (out, raw) in out.iter_mut().zip(raw.iter()) {
                *out = *raw != 0;
            }
        }
        Ok(())
    }

    /// `fmi2SetBoolean` of `refs` to `values`.
    pub fn set_booleans(&mut self, refs: &VariableRefs, values: &[bool]) -> Result<()> {
        self.check_set("fmi2SetBoolean", refs, ValueType::Boolean, values.len())?;
        let mut raw = [0 as fmi2::fmi2Boolean; BOOLEAN_CHUNK];
        for (vr, chunk) in refs
            .value_references()
            .chunks(BOOLEAN_CHUNK)
            .zip(values.chunks(BOOLEAN_CHUNK))
        {
            let raw = &mut raw[..vr.len()];
            for (raw, value) in raw.iter_mut().zip(chunk) {
                *raw = fmi2::fmi2Boolean::from(*value);
            }
            self.call("fmi2SetBoolean", |f, c| unsafe {
                (f.set_boolean)(c, vr.as_ptr(), vr.len(), raw.as_ptr())
            })?;
        }
        Ok(())
    }

    /// `fmi2GetString` of `refs` (the strings are copied).
    pub fn get_strings(&mut self, refs: &VariableRefs) -> Result<Vec<String>> {
        self.require("fmi2GetString", READABLE)?;
        self.check_refs("fmi2GetString", refs, ValueType::String, refs.len())?;
        let vr = refs.value_references();
        let mut raw: Vec<fmi2::fmi2String> = vec![std::ptr::null(); vr.len()];
        self.call("fmi2GetString", |f, c| unsafe {
            (f.get_string)(c, vr.as_ptr(), vr.len(), raw.as_mut_ptr())
        })?;
        raw.into_iter()
            .map(|text| self.copy_string("fmi2GetString", text))
            .collect()
    }

    /// `fmi2SetString` of `refs` to `values`; strings must not contain NUL bytes.
    pub fn set_strings(&mut self, refs: &VariableRefs, values: &[&str]) -> Result<()> {
        self.check_set("fmi2SetString", refs, ValueType::String, values.len())?;
        let owned = values
            .iter()
            .zip(&refs.positions)
            .map(|(value, &position)| {
                CString::new(*value).map_err(|_| ImportError::InvalidValue {
                    variable: self.shared.description.model_variables[position]
                        .name
                        .clone(),
                    value: (*value).to_owned(),
                    reason: "a String value cannot contain a NUL byte".to_owned(),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let pointers: Vec<fmi2::fmi2String> = owned.iter().map(|s| s.as_ptr()).collect();
        let vr = refs.value_references();
        self.call("fmi2SetString", |f, c| unsafe {
            (f.set_string)(c, vr.as_ptr(), vr.len(), pointers.as_ptr())
        })
    }

    // ----- variables by name ----------------------------------------------------------------

    /// A one-variable [`VariableRefs`] for `name`, type-checked against `value_type`.
    fn single(&self, name: &str, value_type: ValueType) -> Result<VariableRefs> {
        self.fmu().refs(value_type, &[name])
    }

    /// The value of the Real variable `name`.
    pub fn get_real(&mut self, name: &str) -> Result<f64> {
        let refs = self.single(name, ValueType::Real)?;
        let mut value = [0.0];
        self.get_reals(&refs, &mut value)?;
        Ok(value[0])
    }

    /// Sets the Real variable `name`.
    pub fn set_real(&mut self, name: &str, value: f64) -> Result<()> {
        let refs = self.single(name, ValueType::Real)?;
        self.set_reals(&refs, &[value])
    }

    /// The value of the Integer or Enumeration variable `name`.
    pub fn get_integer(&mut self, name: &str) -> Result<i32> {
        let refs = self.single(name, ValueType::Integer)?;
        let mut value = [0];
        self.get_integers(&refs, &mut value)?;
        Ok(value[0])
    }

    /// Sets the Integer or Enumeration variable `name`; for an enumeration the value must be
    /// one of its items' values.
    pub fn set_integer(&mut self, name: &str, value: i32) -> Result<()> {
        let refs = self.single(name, ValueType::Integer)?;
        let variable = &self.shared.description.model_variables[refs.positions[0]];
        if let VariableType::Enumeration(_) = variable.ty {
            // Reuse the assignment parser's item check (it names the items).
            self.fmu().parse_value(name, &value.to_string())?;
        }
        self.set_integers(&refs, &[value])
    }

    /// The value of the Boolean variable `name`.
    pub fn get_boolean(&mut self, name: &str) -> Result<bool> {
        let refs = self.single(name, ValueType::Boolean)?;
        let mut value = [false];
        self.get_booleans(&refs, &mut value)?;
        Ok(value[0])
    }

    /// Sets the Boolean variable `name`.
    pub fn set_boolean(&mut self, name: &str, value: bool) -> Result<()> {
        let refs = self.single(name, ValueType::Boolean)?;
        self.set_booleans(&refs, &[value])
    }

    /// The value of the String variable `name`.
    pub fn get_string(&mut self, name: &str) -> Result<String> {
        let refs = self.single(name, ValueType::String)?;
        Ok(self.get_strings(&refs)?.remove(0))
    }

    /// Sets the String variable `name`.
    pub fn set_string(&mut self, name: &str, value: &str) -> Result<()> {
        let refs = self.single(name, ValueType::String)?;
        self.set_strings(&refs, &[value])
    }

    /// The value of variable `name`, whatever its type.
    pub fn get(&mut self, name: &str) -> Result<Value> {
        let kind = self.fmu().variable(name)?.kind();
        Ok(match ValueType::of(kind) {
            ValueType::Real => Value::Real(self.get_real(name)?),
            ValueType::Integer => Value::Integer(self.get_integer(name)?),
            ValueType::Boolean => Value::Boolean(self.get_boolean(name)?),
            ValueType::String => Value::String(self.get_string(name)?),
        })
    }

    /// Sets variable `name` to `value`, which must match its type.
    pub fn set(&mut self, name: &str, value: &Value) -> Result<()> {
        match value {
            Value::Real(v) => self.set_real(name, *v),
            Value::Integer(v) => self.set_integer(name, *v),
            Value::Boolean(v) => self.set_boolean(name, *v),
            Value::String(v) => self.set_string(name, v),
        }
    }

    /// Applies a parsed assignment (see [`Fmu::parse_assignment`]).
    pub fn apply(&mut self, assignment: &Assignment) -> Result<()> {
        self.set(&assignment.name, &assignment.value)
    }

    /// Parses and applies `NAME=VALUE` (enumeration items by name or value), e.g.
    /// `"friction=stribeck"`; errors name unknown parameters and items.
    pub fn set_parameter_str(&mut self, text: &str) -> Result<()> {
        let assignment = self.fmu().parse_assignment(text)?;
        self.apply(&assignment)
    }

    // ----- derivatives ----------------------------------------------------------------------

    /// `fmi2GetDirectionalDerivative`: `unknowns` (Real) by `knowns` (Real) seeded with `seed`,
    /// written to `sensitivity` (one value per unknown).
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &VariableRefs,
        knowns: &VariableRefs,
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<()> {
        self.require_capability(
            self.shared.co_simulation.provides_directional_derivative,
            "providesDirectionalDerivative",
        )?;
        self.require("fmi2GetDirectionalDerivative", READABLE)?;
        self.check_refs(
            "fmi2GetDirectionalDerivative",
            unknowns,
            ValueType::Real,
            sensitivity.len(),
        )?;
        self.check_refs(
            "fmi2GetDirectionalDerivative",
            knowns,
            ValueType::Real,
            seed.len(),
        )?;
        let (u, k) = (unknowns.value_references(), knowns.value_references());
        self.call("fmi2GetDirectionalDerivative", |f, c| unsafe {
            (f.get_directional_derivative)(
                c,
                u.as_ptr(),
                u.len(),
                k.as_ptr(),
                k.len(),
                seed.as_ptr(),
                sensitivity.as_mut_ptr(),
            )
        })
    }

    /// `fmi2SetRealInputDerivatives`: the `orders`-th time derivatives of the Real inputs
    /// `refs` (needs `canInterpolateInputs`).
    pub fn set_real_input_derivatives(
        &mut self,
        refs: &VariableRefs,
        orders: &[i32],
        values: &[f64],
    ) -> Result<()> {
        self.require_capability(
            self.shared.co_simulation.can_interpolate_inputs,
            "canInterpolateInputs",
        )?;
        self.check_set(
            "fmi2SetRealInputDerivatives",
            refs,
            ValueType::Real,
            values.len(),
        )?;
        self.check_refs(
            "fmi2SetRealInputDerivatives",
            refs,
            ValueType::Real,
            orders.len(),
        )?;
        let vr = refs.value_references();
        self.call("fmi2SetRealInputDerivatives", |f, c| unsafe {
            (f.set_real_input_derivatives)(
                c,
                vr.as_ptr(),
                vr.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        })
    }

    /// `fmi2GetRealOutputDerivatives`: the `orders`-th time derivatives of the Real outputs
    /// `refs` (order at most `maxOutputDerivativeOrder`).
    pub fn get_real_output_derivatives(
        &mut self,
        refs: &VariableRefs,
        orders: &[i32],
        values: &mut [f64],
    ) -> Result<()> {
        self.require_capability(
            self.shared.co_simulation.max_output_derivative_order > 0,
            "maxOutputDerivativeOrder",
        )?;
        self.require("fmi2GetRealOutputDerivatives", AFTER_STEP)?;
        self.check_refs(
            "fmi2GetRealOutputDerivatives",
            refs,
            ValueType::Real,
            values.len(),
        )?;
        self.check_refs(
            "fmi2GetRealOutputDerivatives",
            refs,
            ValueType::Real,
            orders.len(),
        )?;
        let vr = refs.value_references();
        self.call("fmi2GetRealOutputDerivatives", |f, c| unsafe {
            (f.get_real_output_derivatives)(
                c,
                vr.as_ptr(),
                vr.len(),
                orders.as_ptr(),
                values.as_mut_ptr(),
            )
        })
    }

    // ----- FMU state ------------------------------------------------------------------------

    fn require_capability(&self, declared: bool, capability: &'static str) -> Result<()> {
        if declared {
            Ok(())
        } else {
            Err(ImportError::NotSupported {
                model: self.shared.description.model_name.clone(),
                capability,
            })
        }
    }

    /// Frees the FMU states that were dropped since the last FMU-state call.
    fn free_dropped_states(&mut self) {
        for mut handle in self.states.take_dropped() {
            self.free_handle(&mut handle);
        }
    }

    /// `fmi2FreeFMUstate` of one handle; a failure is logged, not returned (it happens on drop).
    fn free_handle(&mut self, handle: &mut fmi2::fmi2FMUstate) {
        let mark = self.log.mark();
        let status = Status::from_raw(unsafe {
            (self.functions().free_fmu_state)(self.component.as_ptr(), handle)
        });
        if status.is_failure() {
            log::warn!(
                "fmi2FreeFMUstate failed with {status} on instance '{}': {}",
                self.name,
                self.logged_since(mark)
            );
        }
    }

    fn check_owner(&self, state: &FmuState) -> Result<()> {
        if Arc::ptr_eq(&state.book, &self.states) {
            Ok(())
        } else {
            Err(ImportError::ForeignState {
                owner: state.owner.clone(),
                instance: self.name.clone(),
            })
        }
    }

    fn new_state(&self, handle: fmi2::fmi2FMUstate, machine: Option<InstanceState>) -> FmuState {
        self.states.add(handle);
        FmuState {
            handle,
            book: Arc::clone(&self.states),
            owner: self.name.clone(),
            machine,
        }
    }

    /// `fmi2GetFMUstate`: a copy of the instance's complete state (needs `canGetAndSetFMUstate`).
    pub fn get_fmu_state(&mut self) -> Result<FmuState> {
        self.require_capability(
            self.shared.co_simulation.can_get_and_set_fmu_state,
            "canGetAndSetFMUstate",
        )?;
        self.require("fmi2GetFMUstate", NOT_FATAL)?;
        self.free_dropped_states();
        let mut handle: fmi2::fmi2FMUstate = std::ptr::null_mut();
        self.call("fmi2GetFMUstate", |f, c| unsafe {
            (f.get_fmu_state)(c, &mut handle)
        })?;
        if handle.is_null() {
            return Err(ImportError::NullFromFmu {
                function: "fmi2GetFMUstate",
                instance: self.name.clone(),
                what: "FMU state",
            });
        }
        Ok(self.new_state(handle, Some(self.state)))
    }

    /// `fmi2GetFMUstate` into an existing state of this instance (overwriting it in place).
    pub fn update_fmu_state(&mut self, state: &mut FmuState) -> Result<()> {
        self.check_owner(state)?;
        self.require("fmi2GetFMUstate", NOT_FATAL)?;
        self.free_dropped_states();
        let before = state.handle;
        let mut handle = state.handle;
        self.call("fmi2GetFMUstate", |f, c| unsafe {
            (f.get_fmu_state)(c, &mut handle)
        })?;
        if handle != before {
            self.states.remove(before);
            self.states.add(handle);
            state.handle = handle;
        }
        state.machine = Some(self.state);
        Ok(())
    }

    /// `fmi2SetFMUstate`: restores a state of this instance. The tracked state-machine state
    /// becomes the one at [`Instance::get_fmu_state`]; for a deserialized state it becomes
    /// `stepComplete` (states are normally saved in step mode).
    pub fn set_fmu_state(&mut self, state: &FmuState) -> Result<()> {
        self.check_owner(state)?;
        self.require("fmi2SetFMUstate", NOT_FATAL)?;
        self.free_dropped_states();
        let handle = state.handle;
        self.call("fmi2SetFMUstate", |f, c| unsafe {
            (f.set_fmu_state)(c, handle)
        })?;
        self.state = state.machine.unwrap_or(InstanceState::StepComplete);
        Ok(())
    }

    /// `fmi2FreeFMUstate` now (dropping the state frees it at the next FMU-state call instead).
    pub fn free_fmu_state(&mut self, mut state: FmuState) -> Result<()> {
        self.check_owner(&state)?;
        self.require("fmi2FreeFMUstate", NOT_FATAL)?;
        self.states.remove(state.handle);
        let mut handle = std::mem::replace(&mut state.handle, std::ptr::null_mut());
        self.call("fmi2FreeFMUstate", |f, c| unsafe {
            (f.free_fmu_state)(c, &mut handle)
        })
    }

    /// `fmi2SerializedFMUstateSize` and `fmi2SerializeFMUstate`: the state as bytes (needs
    /// `canSerializeFMUstate`).
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> Result<Vec<u8>> {
        self.require_capability(
            self.shared.co_simulation.can_serialize_fmu_state,
            "canSerializeFMUstate",
        )?;
        self.check_owner(state)?;
        self.require("fmi2SerializeFMUstate", NOT_FATAL)?;
        self.free_dropped_states();
        let handle = state.handle;
        let mut size = 0usize;
        self.call("fmi2SerializedFMUstateSize", |f, c| unsafe {
            (f.serialized_fmu_state_size)(c, handle, &mut size)
        })?;
        let mut bytes = vec![0u8; size];
        self.call("fmi2SerializeFMUstate", |f, c| unsafe {
            (f.serialize_fmu_state)(c, handle, bytes.as_mut_ptr().cast(), size)
        })?;
        Ok(bytes)
    }

    /// `fmi2DeSerializeFMUstate`: a new state of this instance from bytes written by
    /// [`Instance::serialize_fmu_state`] (of this or another instance of the same FMU).
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<FmuState> {
        self.require_capability(
            self.shared.co_simulation.can_serialize_fmu_state,
            "canSerializeFMUstate",
        )?;
        self.require("fmi2DeSerializeFMUstate", NOT_FATAL)?;
        self.free_dropped_states();
        let mut handle: fmi2::fmi2FMUstate = std::ptr::null_mut();
        self.call("fmi2DeSerializeFMUstate", |f, c| unsafe {
            (f.deserialize_fmu_state)(c, bytes.as_ptr().cast(), bytes.len(), &mut handle)
        })?;
        if handle.is_null() {
            return Err(ImportError::NullFromFmu {
                function: "fmi2DeSerializeFMUstate",
                instance: self.name.clone(),
                what: "FMU state",
            });
        }
        Ok(self.new_state(handle, None))
    }
}

/// How many booleans are converted at a time on the stack.
const BOOLEAN_CHUNK: usize = 64;

impl Drop for Instance {
    fn drop(&mut self) {
        let handles = self.states.close();
        if self.state == InstanceState::Fatal {
            log::warn!(
                "instance '{}' ended with fmi2Fatal; not calling fmi2FreeInstance (FMI 2.0 forbids further calls)",
                self.name
            );
            return;
        }
        for mut handle in handles {
            self.free_handle(&mut handle);
        }
        // SAFETY: the component is live and freed exactly once, here.
        unsafe { (self.functions().free_instance)(self.component.as_ptr()) };
    }
}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name)
            .field("model", &self.shared.description.model_name)
            .field("state", &self.state)
            .finish()
    }
}
