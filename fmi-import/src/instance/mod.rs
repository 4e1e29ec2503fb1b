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

use crate::error::{ImportError, Result};
use crate::fmu::{Fmu, Shared};
use crate::library::Functions;
use crate::logger::{self, LogContext, LogHook, LogMessage, Registration};
use crate::state::{FmuState, StateBook};
use crate::status::Status;
use crate::variables::{not_settable, Assignment, SetPhase, Value, ValueType, VariableRefs};

mod by_name;
mod derivatives;
mod fmu_state;
mod lifecycle;
mod status_queries;
mod values;

pub use fmu_state::MAX_SERIALIZED_STATE_BYTES;
pub use status_queries::StatusKind;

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
        let model = shared.described.description.model_name.clone();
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
        let c_guid = to_c(&shared.described.description.guid, "GUID")?;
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
        crate::in_call::watch_exits();
        let in_call = crate::in_call::InCall::enter("fmi2Instantiate");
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
        drop(in_call);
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
        &self.shared.described.description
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
        let in_call = crate::in_call::InCall::enter(function);
        let status = Status::from_raw(call(self.functions(), self.component.as_ptr()));
        drop(in_call);
        match status {
            Status::Ok | Status::Warning => Ok(()),
            other => Err(self.failure(function, other, mark)),
        }
    }
}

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
        let _in_call = crate::in_call::InCall::enter("fmi2FreeInstance");
        // SAFETY: the component is live and freed exactly once, here.
        unsafe { (self.functions().free_instance)(self.component.as_ptr()) };
    }
}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name)
            .field("model", &self.shared.described.description.model_name)
            .field("state", &self.state)
            .finish()
    }
}
