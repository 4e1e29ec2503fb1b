//! Support for the FMI tests: loads the built `libplant_fmu.so` through the C ABI with
//! libloading, and wraps instances with a logger that records every message.
//!
//! The logger is the C function `fmi_test_logger` (tests/plant/fmi_support/logger.c, linked into
//! the integration tests by build.rs): it formats the variadic message with `vsnprintf`, as
//! an importer does, and hands it to the [`Sink`] that the instance's `componentEnvironment`
//! points to, so every instance has its own log.
#![allow(dead_code)] // each test file uses a different part of the support module

use fmi_sys::fmi2::*;
use libloading::Library;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::PathBuf;
use std::ptr;
use std::sync::{Mutex, OnceLock};

/// fmi2OK.
pub const OK: fmi2Status = fmi2Status_fmi2OK;
/// fmi2Discard.
pub const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
/// fmi2Error.
pub const ERROR: fmi2Status = fmi2Status_fmi2Error;
/// fmi2Fatal.
pub const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

extern "C" {
    fn fmi_test_logger(
        env: fmi2ComponentEnvironment,
        instance_name: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        format: fmi2String,
        ...
    );
}

macro_rules! api {
    ($($field:ident: $ty:ident = $symbol:literal,)*) => {
        /// The 34 FMI functions resolved from the shared library.
        pub struct Api {
            _library: Library,
            $(
                #[doc = $symbol]
                pub $field: $ty,
            )*
        }

        impl Api {
            fn load(path: &PathBuf) -> Self {
                // SAFETY: loading the crate's own cdylib, whose initialisers are Rust's.
                let library = unsafe { Library::new(path) }
                    .unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()));
                $(
                    // SAFETY: the symbol is an FMI function of exactly this type (checked at
                    // compile time in the library).
                    let $field: $ty = unsafe {
                        *library
                            .get::<$ty>(concat!($symbol, "\0").as_bytes())
                            .unwrap_or_else(|e| panic!("{} missing: {e}", $symbol))
                    };
                    assert!($field.is_some(), "{} is NULL", $symbol);
                )*
                Self { _library: library, $($field,)* }
            }
        }
    };
}

api! {
    get_types_platform: fmi2GetTypesPlatformTYPE = "fmi2GetTypesPlatform",
    get_version: fmi2GetVersionTYPE = "fmi2GetVersion",
    set_debug_logging: fmi2SetDebugLoggingTYPE = "fmi2SetDebugLogging",
    instantiate: fmi2InstantiateTYPE = "fmi2Instantiate",
    free_instance: fmi2FreeInstanceTYPE = "fmi2FreeInstance",
    setup_experiment: fmi2SetupExperimentTYPE = "fmi2SetupExperiment",
    enter_initialization_mode: fmi2EnterInitializationModeTYPE = "fmi2EnterInitializationMode",
    exit_initialization_mode: fmi2ExitInitializationModeTYPE = "fmi2ExitInitializationMode",
    terminate: fmi2TerminateTYPE = "fmi2Terminate",
    reset: fmi2ResetTYPE = "fmi2Reset",
    get_real: fmi2GetRealTYPE = "fmi2GetReal",
    get_integer: fmi2GetIntegerTYPE = "fmi2GetInteger",
    get_boolean: fmi2GetBooleanTYPE = "fmi2GetBoolean",
    get_string: fmi2GetStringTYPE = "fmi2GetString",
    set_real: fmi2SetRealTYPE = "fmi2SetReal",
    set_integer: fmi2SetIntegerTYPE = "fmi2SetInteger",
    set_boolean: fmi2SetBooleanTYPE = "fmi2SetBoolean",
    set_string: fmi2SetStringTYPE = "fmi2SetString",
    get_fmu_state: fmi2GetFMUstateTYPE = "fmi2GetFMUstate",
    set_fmu_state: fmi2SetFMUstateTYPE = "fmi2SetFMUstate",
    free_fmu_state: fmi2FreeFMUstateTYPE = "fmi2FreeFMUstate",
    serialized_fmu_state_size: fmi2SerializedFMUstateSizeTYPE = "fmi2SerializedFMUstateSize",
    serialize_fmu_state: fmi2SerializeFMUstateTYPE = "fmi2SerializeFMUstate",
    deserialize_fmu_state: fmi2DeSerializeFMUstateTYPE = "fmi2DeSerializeFMUstate",
    get_directional_derivative: fmi2GetDirectionalDerivativeTYPE = "fmi2GetDirectionalDerivative",
    set_real_input_derivatives: fmi2SetRealInputDerivativesTYPE = "fmi2SetRealInputDerivatives",
    get_real_output_derivatives: fmi2GetRealOutputDerivativesTYPE = "fmi2GetRealOutputDerivatives",
    do_step: fmi2DoStepTYPE = "fmi2DoStep",
    cancel_step: fmi2CancelStepTYPE = "fmi2CancelStep",
    get_status: fmi2GetStatusTYPE = "fmi2GetStatus",
    get_real_status: fmi2GetRealStatusTYPE = "fmi2GetRealStatus",
    get_integer_status: fmi2GetIntegerStatusTYPE = "fmi2GetIntegerStatus",
    get_boolean_status: fmi2GetBooleanStatusTYPE = "fmi2GetBooleanStatus",
    get_string_status: fmi2GetStringStatusTYPE = "fmi2GetStringStatus",
}

/// Path of the cdylib cargo built for this test run: `target/<profile>/deps/libplant_fmu.so`,
/// next to the test executable (cargo builds the library with all its crate types for the
/// integration tests; the copy in `target/<profile>/` is only refreshed by `cargo build`).
pub fn library_path() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let deps = exe
        .parent()
        .expect("test executable lives in target/<profile>/deps");
    let path = deps.join("libplant_fmu.so");
    assert!(
        path.is_file(),
        "{} not found (plant-fmu is built as cdylib for its integration tests)",
        path.display()
    );
    path
}

/// The library, loaded once per test process and never unloaded.
pub fn api() -> &'static Api {
    static API: OnceLock<Api> = OnceLock::new();
    API.get_or_init(|| Api::load(&library_path()))
}

/// One message received by the logger.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogEntry {
    /// `instanceName` argument.
    pub instance: String,
    /// `status` argument.
    pub status: fmi2Status,
    /// `category` argument.
    pub category: String,
    /// The formatted message.
    pub message: String,
}

/// Per-instance log, reached through `componentEnvironment`. `#[repr(C)]` with the callback
/// first, as logger.c expects.
#[repr(C)]
pub struct Sink {
    callback: extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
    entries: Mutex<Vec<LogEntry>>,
}

fn text(p: *const c_char) -> String {
    if p.is_null() {
        "<NULL>".to_owned()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings (checked by the tests' expectations).
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

extern "C" fn record(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: env is the Box<Sink> of the instance, alive until after fmi2FreeInstance.
    let sink = unsafe { &*env.cast::<Sink>() };
    let entry = LogEntry {
        instance: text(instance),
        status: status as fmi2Status,
        category: text(category),
        message: text(message),
    };
    sink.entries
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .push(entry);
}

impl Sink {
    /// An empty log.
    pub fn new() -> Box<Self> {
        Box::new(Self {
            callback: record,
            entries: Mutex::new(Vec::new()),
        })
    }

    /// Everything logged so far.
    pub fn entries(&self) -> Vec<LogEntry> {
        self.entries.lock().unwrap().clone()
    }

    /// Removes and returns everything logged so far.
    pub fn take(&self) -> Vec<LogEntry> {
        std::mem::take(&mut *self.entries.lock().unwrap())
    }

    /// The callbacks for `fmi2Instantiate` with this sink as environment.
    pub fn callbacks(&self) -> Box<fmi2CallbackFunctions> {
        Box::new(fmi2CallbackFunctions {
            logger: Some(fmi_test_logger),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: (self as *const Sink).cast_mut().cast(),
        })
    }
}

/// The model GUID, from the generated model description.
pub fn guid() -> CString {
    CString::new(plant_fmu::fmi::description::guid()).unwrap()
}

/// Value reference of the variable `name` (from the variable table).
pub fn vr(name: &str) -> u32 {
    plant_fmu::fmi::variables::by_name(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .0
}

/// A live instance with its own log; freed on drop.
pub struct Inst {
    /// The component handle.
    pub c: fmi2Component,
    /// The instance's log.
    pub sink: Box<Sink>,
    _callbacks: Box<fmi2CallbackFunctions>,
}

// SAFETY: FMI instances are independent; each `Inst` is used by one thread at a time.
unsafe impl Send for Inst {}

/// Result of `fmi2Instantiate`: the instance (if any) and the log of the attempt.
pub struct Instantiated {
    /// The instance, or `None` if `fmi2Instantiate` returned NULL.
    pub inst: Option<Inst>,
    /// What the FMU logged.
    pub log: Vec<LogEntry>,
}

/// Calls `fmi2Instantiate` with the given arguments and the test logger.
pub fn try_instantiate(
    name: Option<&CStr>,
    fmu_type: fmi2Type,
    guid: Option<&CStr>,
    logging_on: bool,
) -> Instantiated {
    let sink = Sink::new();
    let callbacks = sink.callbacks();
    // SAFETY: all pointers are valid C strings or NULL and the callbacks outlive the call.
    let c = unsafe {
        (api().instantiate.unwrap())(
            name.map_or(ptr::null(), CStr::as_ptr),
            fmu_type,
            guid.map_or(ptr::null(), CStr::as_ptr),
            c"file:///nonexistent".as_ptr(),
            &*callbacks,
            0,
            i32::from(logging_on),
        )
    };
    let log = sink.entries();
    let inst = (!c.is_null()).then(|| Inst {
        c,
        sink,
        _callbacks: callbacks,
    });
    Instantiated { inst, log }
}

impl Inst {
    /// A Co-Simulation instance named `name` with the right GUID, logging errors only.
    pub fn new(name: &str) -> Self {
        let name = CString::new(name).unwrap();
        let result = try_instantiate(Some(&name), fmi2Type_fmi2CoSimulation, Some(&guid()), false);
        result
            .inst
            .unwrap_or_else(|| panic!("fmi2Instantiate failed: {:?}", result.log))
    }

    /// Wraps an arbitrary component handle (NULL, freed or made up) to call functions with
    /// it; dropping it calls `fmi2FreeInstance`, which ignores such handles.
    pub fn from_handle(c: fmi2Component) -> Self {
        let sink = Sink::new();
        let callbacks = sink.callbacks();
        Self {
            c,
            sink,
            _callbacks: callbacks,
        }
    }

    /// `fmi2SetupExperiment(start = 0)`, enter and exit initialization mode, all OK.
    pub fn initialize(&self) {
        assert_eq!(self.setup_experiment(0.0), OK);
        assert_eq!(self.enter_initialization_mode(), OK);
        assert_eq!(
            self.exit_initialization_mode(),
            OK,
            "{:?}",
            self.sink.entries()
        );
    }

    /// `fmi2SetupExperiment` without tolerance and stop time.
    pub fn setup_experiment(&self, start: f64) -> fmi2Status {
        // SAFETY: valid component.
        unsafe { (api().setup_experiment.unwrap())(self.c, 0, 0.0, start, 0, 0.0) }
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&self) -> fmi2Status {
        // SAFETY: valid component.
        unsafe { (api().enter_initialization_mode.unwrap())(self.c) }
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&self) -> fmi2Status {
        // SAFETY: valid component.
        unsafe { (api().exit_initialization_mode.unwrap())(self.c) }
    }

    /// `fmi2Terminate`.
    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: valid component.
        unsafe { (api().terminate.unwrap())(self.c) }
    }

    /// `fmi2Reset`.
    pub fn reset(&self) -> fmi2Status {
        // SAFETY: valid component.
        unsafe { (api().reset.unwrap())(self.c) }
    }

    /// `fmi2SetReal` of `names` to `values`.
    pub fn set_real(&self, names: &[&str], values: &[f64]) -> fmi2Status {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        self.set_real_vr(&vrs, values)
    }

    /// `fmi2SetReal` by value reference.
    pub fn set_real_vr(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: arrays of nvr elements.
        unsafe { (api().set_real.unwrap())(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    /// `fmi2SetInteger` of `names` to `values`.
    pub fn set_integer(&self, names: &[&str], values: &[i32]) -> fmi2Status {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        // SAFETY: arrays of nvr elements.
        unsafe { (api().set_integer.unwrap())(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    /// `fmi2SetBoolean` of `names` to `values`.
    pub fn set_boolean(&self, names: &[&str], values: &[bool]) -> fmi2Status {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let values: Vec<fmi2Boolean> = values.iter().map(|&b| i32::from(b)).collect();
        // SAFETY: arrays of nvr elements.
        unsafe { (api().set_boolean.unwrap())(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    /// `fmi2GetReal` of `names`.
    pub fn get_real(&self, names: &[&str]) -> (fmi2Status, Vec<f64>) {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        self.get_real_vr(&vrs)
    }

    /// `fmi2GetReal` by value reference.
    pub fn get_real_vr(&self, vrs: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut values = vec![f64::NAN; vrs.len()];
        // SAFETY: arrays of nvr elements.
        let status = unsafe {
            (api().get_real.unwrap())(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        };
        (status, values)
    }

    /// `fmi2GetInteger` of `names`.
    pub fn get_integer(&self, names: &[&str]) -> (fmi2Status, Vec<i32>) {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let mut values = vec![i32::MIN; vrs.len()];
        // SAFETY: arrays of nvr elements.
        let status = unsafe {
            (api().get_integer.unwrap())(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        };
        (status, values)
    }

    /// `fmi2GetBoolean` of `names`.
    pub fn get_boolean(&self, names: &[&str]) -> (fmi2Status, Vec<i32>) {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let mut values = vec![-1; vrs.len()];
        // SAFETY: arrays of nvr elements.
        let status = unsafe {
            (api().get_boolean.unwrap())(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        };
        (status, values)
    }

    /// `fmi2DoStep`.
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: valid component.
        unsafe { (api().do_step.unwrap())(self.c, t, h, 0) }
    }

    /// `fmi2GetFMUstate` into a new state.
    pub fn get_state(&self) -> (fmi2Status, fmi2FMUstate) {
        let mut state: fmi2FMUstate = ptr::null_mut();
        // SAFETY: pointer to a local.
        let status = unsafe { (api().get_fmu_state.unwrap())(self.c, &mut state) };
        (status, state)
    }

    /// `fmi2SetFMUstate`.
    pub fn set_state(&self, state: fmi2FMUstate) -> fmi2Status {
        // SAFETY: valid component; the state handle is opaque.
        unsafe { (api().set_fmu_state.unwrap())(self.c, state) }
    }

    /// `fmi2FreeFMUstate`.
    pub fn free_state(&self, state: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: pointer to the caller's handle.
        unsafe { (api().free_fmu_state.unwrap())(self.c, state) }
    }

    /// `fmi2SerializedFMUstateSize` and `fmi2SerializeFMUstate`.
    pub fn serialize(&self, state: fmi2FMUstate) -> (fmi2Status, Vec<u8>) {
        let mut size = 0usize;
        // SAFETY: pointer to a local.
        let status =
            unsafe { (api().serialized_fmu_state_size.unwrap())(self.c, state, &mut size) };
        if status != OK {
            return (status, Vec::new());
        }
        let mut bytes = vec![0u8; size];
        // SAFETY: buffer of `size` bytes.
        let status = unsafe {
            (api().serialize_fmu_state.unwrap())(self.c, state, bytes.as_mut_ptr().cast(), size)
        };
        (status, bytes)
    }

    /// `fmi2DeSerializeFMUstate` into a new state.
    pub fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut state: fmi2FMUstate = ptr::null_mut();
        // SAFETY: buffer of bytes.len() bytes, pointer to a local.
        let status = unsafe {
            (api().deserialize_fmu_state.unwrap())(
                self.c,
                bytes.as_ptr().cast(),
                bytes.len(),
                &mut state,
            )
        };
        (status, state)
    }

    /// The messages logged with status fmi2Error, removing the whole log.
    pub fn take_errors(&self) -> Vec<String> {
        self.sink
            .take()
            .into_iter()
            .filter(|e| e.status == ERROR)
            .map(|e| e.message)
            .collect()
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        // SAFETY: the component came from fmi2Instantiate and is freed once.
        unsafe { (api().free_instance.unwrap())(self.c) }
    }
}

/// Names of the outputs, in table order.
pub const OUTPUTS: [&str; 6] = ["q1", "q2", "dq1", "dq2", "tau_f1", "tau_f2"];
