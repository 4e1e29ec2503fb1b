//! The FMI 2.0 Co-Simulation state machine: the states an instance can be in and, for every
//! function, the states in which it may be called (FMI 2.0.4, section 4.2.4, table of
//! allowed calling sequences).
//!
//! `fmi2DoStep` runs synchronously, so *stepInProgress* is never entered and a failed step
//! returns fmi2Error (not fmi2Discard), so *stepFailed* and *stepCanceled* are never entered
//! either; they are kept out of [`State`] rather than carried as dead variants.

use std::fmt;

/// State of one FMU instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum State {
    /// After `fmi2Instantiate` or `fmi2Reset`: parameters and inputs may be set.
    Instantiated,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode,
    /// Ready for the next `fmi2DoStep`.
    StepComplete,
    /// After `fmi2Terminate`: outputs can still be read.
    Terminated,
    /// A function returned fmi2Error; only inspection, FMU-state restore, reset and free are
    /// allowed.
    Error,
    /// A function returned fmi2Fatal (an internal failure); only `fmi2FreeInstance` is allowed.
    Fatal,
}

impl State {
    /// The state's name in the FMI 2.0 standard.
    pub fn fmi_name(self) -> &'static str {
        match self {
            Self::Instantiated => "instantiated",
            Self::InitializationMode => "initializationMode",
            Self::StepComplete => "stepComplete",
            Self::Terminated => "terminated",
            Self::Error => "error",
            Self::Fatal => "fatal",
        }
    }

    /// Stable code of the state in serialized FMU states.
    pub fn code(self) -> u8 {
        match self {
            Self::Instantiated => 1,
            Self::InitializationMode => 2,
            Self::StepComplete => 3,
            Self::Terminated => 4,
            Self::Error => 5,
            Self::Fatal => 6,
        }
    }

    /// The state with serialization code `code`.
    pub fn from_code(code: u8) -> Option<Self> {
        [
            Self::Instantiated,
            Self::InitializationMode,
            Self::StepComplete,
            Self::Terminated,
            Self::Error,
            Self::Fatal,
        ]
        .into_iter()
        .find(|state| state.code() == code)
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.fmi_name())
    }
}

/// The FMI 2.0 Co-Simulation functions that take an instance.
///
/// `fmi2GetTypesPlatform`, `fmi2GetVersion` and `fmi2Instantiate` take none and are allowed
/// at any time, so they are not listed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(missing_docs)] // each variant is the FMI function of the same name
pub enum Function {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeserializeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Function {
    /// Every function, for tables and tests.
    pub const ALL: [Function; 31] = [
        Self::SetDebugLogging,
        Self::FreeInstance,
        Self::SetupExperiment,
        Self::EnterInitializationMode,
        Self::ExitInitializationMode,
        Self::Terminate,
        Self::Reset,
        Self::GetReal,
        Self::GetInteger,
        Self::GetBoolean,
        Self::GetString,
        Self::SetReal,
        Self::SetInteger,
        Self::SetBoolean,
        Self::SetString,
        Self::GetFmuState,
        Self::SetFmuState,
        Self::FreeFmuState,
        Self::SerializedFmuStateSize,
        Self::SerializeFmuState,
        Self::DeserializeFmuState,
        Self::GetDirectionalDerivative,
        Self::SetRealInputDerivatives,
        Self::GetRealOutputDerivatives,
        Self::DoStep,
        Self::CancelStep,
        Self::GetStatus,
        Self::GetRealStatus,
        Self::GetIntegerStatus,
        Self::GetBooleanStatus,
        Self::GetStringStatus,
    ];

    /// The C name of the function.
    pub fn c_name(self) -> &'static str {
        match self {
            Self::SetDebugLogging => "fmi2SetDebugLogging",
            Self::FreeInstance => "fmi2FreeInstance",
            Self::SetupExperiment => "fmi2SetupExperiment",
            Self::EnterInitializationMode => "fmi2EnterInitializationMode",
            Self::ExitInitializationMode => "fmi2ExitInitializationMode",
            Self::Terminate => "fmi2Terminate",
            Self::Reset => "fmi2Reset",
            Self::GetReal => "fmi2GetReal",
            Self::GetInteger => "fmi2GetInteger",
            Self::GetBoolean => "fmi2GetBoolean",
            Self::GetString => "fmi2GetString",
            Self::SetReal => "fmi2SetReal",
            Self::SetInteger => "fmi2SetInteger",
            Self::SetBoolean => "fmi2SetBoolean",
            Self::SetString => "fmi2SetString",
            Self::GetFmuState => "fmi2GetFMUstate",
            Self::SetFmuState => "fmi2SetFMUstate",
            Self::FreeFmuState => "fmi2FreeFMUstate",
            Self::SerializedFmuStateSize => "fmi2SerializedFMUstateSize",
            Self::SerializeFmuState => "fmi2SerializeFMUstate",
            Self::DeserializeFmuState => "fmi2DeSerializeFMUstate",
            Self::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Self::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Self::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Self::DoStep => "fmi2DoStep",
            Self::CancelStep => "fmi2CancelStep",
            Self::GetStatus => "fmi2GetStatus",
            Self::GetRealStatus => "fmi2GetRealStatus",
            Self::GetIntegerStatus => "fmi2GetIntegerStatus",
            Self::GetBooleanStatus => "fmi2GetBooleanStatus",
            Self::GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The states in which the standard allows the call (the fatal state allows nothing;
    /// `fmi2FreeInstance` is accepted there anyway so that the memory can be released).
    #[inline]
    pub fn allowed_states(self) -> &'static [State] {
        use State::*;
        const ANY_LIVE: &[State] = &[
            Instantiated,
            InitializationMode,
            StepComplete,
            Terminated,
            Error,
        ];
        const AFTER_INIT: &[State] = &[InitializationMode, StepComplete, Terminated, Error];
        const SETTABLE: &[State] = &[Instantiated, InitializationMode, StepComplete];
        match self {
            Self::SetDebugLogging | Self::Reset => ANY_LIVE,
            Self::FreeInstance => &[
                Instantiated,
                InitializationMode,
                StepComplete,
                Terminated,
                Error,
                Fatal,
            ],
            Self::SetupExperiment | Self::EnterInitializationMode => &[Instantiated],
            Self::ExitInitializationMode => &[InitializationMode],
            Self::Terminate | Self::DoStep => &[StepComplete],
            Self::GetReal | Self::GetInteger | Self::GetBoolean | Self::GetString => AFTER_INIT,
            Self::SetReal | Self::SetInteger | Self::SetBoolean | Self::SetString => SETTABLE,
            Self::GetFmuState
            | Self::SetFmuState
            | Self::FreeFmuState
            | Self::SerializedFmuStateSize
            | Self::SerializeFmuState
            | Self::DeserializeFmuState => ANY_LIVE,
            Self::GetDirectionalDerivative => AFTER_INIT,
            Self::SetRealInputDerivatives => SETTABLE,
            Self::GetRealOutputDerivatives => &[StepComplete, Terminated, Error],
            Self::CancelStep => &[],
            Self::GetStatus
            | Self::GetRealStatus
            | Self::GetIntegerStatus
            | Self::GetBooleanStatus
            | Self::GetStringStatus => &[StepComplete, Terminated],
        }
    }

    /// Whether the call is allowed in `state`.
    #[inline]
    pub fn allowed_in(self, state: State) -> bool {
        self.allowed_states().contains(&state)
    }
}
