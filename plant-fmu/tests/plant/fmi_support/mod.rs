//! Support for the FMI tests: loads the built `libplant_fmu.so` through the C ABI, and
//! wraps instances with a logger that records every message.
//!
//! The library is loaded, and each instance's log kept, by `test_support::c_abi` (fmi-import's
//! raw layer and logger), so every instance has its own log.
#![allow(dead_code)] // each test file uses a different part of the support module

use fmi_import::raw::{Functions, Library};
use fmi_sys::fmi2::*;
use std::ffi::{CStr, CString};
use std::path::PathBuf;
use std::ptr;
use std::sync::OnceLock;

pub use test_support::c_abi::{LogEntry, Sink, DISCARD, ERROR, FATAL, OK};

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

/// The library's functions; the library is loaded once per test process and never unloaded.
pub fn api() -> &'static Functions {
    static LIBRARY: OnceLock<Library> = OnceLock::new();
    LIBRARY
        .get_or_init(|| test_support::c_abi::load(&library_path()))
        .functions()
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
        (api().instantiate)(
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
        unsafe { (api().setup_experiment)(self.c, 0, 0.0, start, 0, 0.0) }
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&self) -> fmi2Status {
        // SAFETY: valid component.
        unsafe { (api().enter_initialization_mode)(self.c) }
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&self) -> fmi2Status {
        // SAFETY: valid component.
        unsafe { (api().exit_initialization_mode)(self.c) }
    }

    /// `fmi2Terminate`.
    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: valid component.
        unsafe { (api().terminate)(self.c) }
    }

    /// `fmi2Reset`.
    pub fn reset(&self) -> fmi2Status {
        // SAFETY: valid component.
        unsafe { (api().reset)(self.c) }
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
        unsafe { (api().set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    /// `fmi2SetInteger` of `names` to `values`.
    pub fn set_integer(&self, names: &[&str], values: &[i32]) -> fmi2Status {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        // SAFETY: arrays of nvr elements.
        unsafe { (api().set_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    /// `fmi2SetBoolean` of `names` to `values`.
    pub fn set_boolean(&self, names: &[&str], values: &[bool]) -> fmi2Status {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let values: Vec<fmi2Boolean> = values.iter().map(|&b| i32::from(b)).collect();
        // SAFETY: arrays of nvr elements.
        unsafe { (api().set_boolean)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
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
        let status =
            unsafe { (api().get_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        (status, values)
    }

    /// `fmi2GetInteger` of `names`.
    pub fn get_integer(&self, names: &[&str]) -> (fmi2Status, Vec<i32>) {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let mut values = vec![i32::MIN; vrs.len()];
        // SAFETY: arrays of nvr elements.
        let status =
            unsafe { (api().get_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        (status, values)
    }

    /// `fmi2GetBoolean` of `names`.
    pub fn get_boolean(&self, names: &[&str]) -> (fmi2Status, Vec<i32>) {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let mut values = vec![-1; vrs.len()];
        // SAFETY: arrays of nvr elements.
        let status =
            unsafe { (api().get_boolean)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        (status, values)
    }

    /// `fmi2DoStep`.
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: valid component.
        unsafe { (api().do_step)(self.c, t, h, 0) }
    }

    /// `fmi2GetFMUstate` into a new state.
    pub fn get_state(&self) -> (fmi2Status, fmi2FMUstate) {
        let mut state: fmi2FMUstate = ptr::null_mut();
        // SAFETY: pointer to a local.
        let status = unsafe { (api().get_fmu_state)(self.c, &mut state) };
        (status, state)
    }

    /// `fmi2SetFMUstate`.
    pub fn set_state(&self, state: fmi2FMUstate) -> fmi2Status {
        // SAFETY: valid component; the state handle is opaque.
        unsafe { (api().set_fmu_state)(self.c, state) }
    }

    /// `fmi2FreeFMUstate`.
    pub fn free_state(&self, state: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: pointer to the caller's handle.
        unsafe { (api().free_fmu_state)(self.c, state) }
    }

    /// `fmi2SerializedFMUstateSize` and `fmi2SerializeFMUstate`.
    pub fn serialize(&self, state: fmi2FMUstate) -> (fmi2Status, Vec<u8>) {
        let mut size = 0usize;
        // SAFETY: pointer to a local.
        let status = unsafe { (api().serialized_fmu_state_size)(self.c, state, &mut size) };
        if status != OK {
            return (status, Vec::new());
        }
        let mut bytes = vec![0u8; size];
        // SAFETY: buffer of `size` bytes.
        let status =
            unsafe { (api().serialize_fmu_state)(self.c, state, bytes.as_mut_ptr().cast(), size) };
        (status, bytes)
    }

    /// `fmi2DeSerializeFMUstate` into a new state.
    pub fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut state: fmi2FMUstate = ptr::null_mut();
        // SAFETY: buffer of bytes.len() bytes, pointer to a local.
        let status = unsafe {
            (api().deserialize_fmu_state)(self.c, bytes.as_ptr().cast(), bytes.len(), &mut state)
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
        unsafe { (api().free_instance)(self.c) }
    }
}

/// Names of the outputs, in table order.
pub const OUTPUTS: [&str; 6] = ["q1", "q2", "dq1", "dq2", "tau_f1", "tau_f2"];
