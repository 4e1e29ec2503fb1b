//! Loading the FMU's shared library and resolving every FMI 2.0 Co-Simulation function up front.
//!
//! The 34 functions of FMI 2.0 CS (25 common ones and 9 Co-Simulation ones) must all be exported,
//! even those the FMU does not support (they then return `fmi2Error`). They are resolved once into
//! a [`Functions`] table typed with fmi-sys's `fmi2…TYPE` typedefs, so a missing symbol is an
//! error naming it at load time, and later calls cannot fail to find a function.

use std::ffi::CStr;
use std::path::Path;

use fmi_sys::fmi2;
use libloading::os::unix::{Library as RawLibrary, RTLD_LOCAL, RTLD_NOW};

use super::elf::read_library;
use super::error::{ImportError, Result};

/// The FMI platform directory under `binaries/` and the shared-library extension of this target.
#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
pub const PLATFORM: (&str, &str) = ("linux64", "so");
/// The FMI platform directory under `binaries/` and the shared-library extension of this target.
#[cfg(all(target_os = "linux", target_pointer_width = "32"))]
pub const PLATFORM: (&str, &str) = ("linux32", "so");
/// The FMI platform directory under `binaries/` and the shared-library extension of this target.
#[cfg(target_os = "macos")]
pub const PLATFORM: (&str, &str) = ("darwin64", "dylib");

/// Strips the `Option` from fmi-sys's `fmi2…TYPE` typedefs (`Option<unsafe extern "C" fn …>`).
pub trait FunctionPointer {
    /// The function pointer itself.
    type Pointer: Copy;
}

impl<F: Copy> FunctionPointer for Option<F> {
    type Pointer = F;
}

macro_rules! function_table {
    ($($field:ident: $typedef:ident = $symbol:literal,)+) => {
        /// The resolved FMI 2.0 CS functions of one shared library. Calling them is unsafe:
        /// the caller keeps to FMI 2.0's rules (arguments, call order), which
        /// [`Instance`](crate::Instance) checks for its callers.
        pub struct Functions {
            $(
                #[doc = concat!("`", $symbol, "`")]
                pub $field: <fmi2::$typedef as FunctionPointer>::Pointer,
            )+
        }

        /// The names of all functions in the table, in FMI order.
        pub const FMI2_CS_FUNCTIONS: &[&str] = &[$($symbol),+];

        impl Functions {
            /// Resolves every function, failing on the first missing one.
            ///
            /// # Safety
            /// The symbols must have the FMI 2.0 signatures (the FMI standard requires it).
            unsafe fn resolve(library: &RawLibrary, path: &str) -> Result<Self> {
                Ok(Self {
                    $(
                        $field: *library
                            .get::<<fmi2::$typedef as FunctionPointer>::Pointer>(
                                concat!($symbol, "\0").as_bytes(),
                            )
                            .map_err(|_| ImportError::MissingSymbol {
                                path: path.to_owned(),
                                symbol: $symbol,
                            })?,
                    )+
                })
            }
        }
    };
}

function_table! {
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

/// A loaded FMU library with its function table. Dropping it unloads the library, so it is kept
/// (behind the FMU's `Arc`) until the last instance is gone.
pub struct Library {
    /// The resolved functions; valid as long as `_library` is loaded.
    pub(crate) functions: Functions,
    _library: RawLibrary,
}

impl Library {
    /// Loads `file` (shown in errors as `shown`, its path inside the archive), resolves all
    /// functions and checks `fmi2GetVersion` and `fmi2GetTypesPlatform`.
    ///
    /// The file is first read as ELF ([`read_library`]): a truncated library or one for
    /// another architecture is refused before the loader maps it. Loading then runs the
    /// library's initialisers: the library is trusted to that extent.
    pub fn load(file: &Path, shown: &str) -> Result<Self> {
        read_library(file, shown)?;
        // SAFETY: loading runs the library's initialisers; an FMU is trusted to that extent.
        // RTLD_NOW reports unresolved dependencies now instead of crashing at a later call.
        let library =
            unsafe { RawLibrary::open(Some(file), RTLD_NOW | RTLD_LOCAL) }.map_err(|e| {
                ImportError::NotASharedLibrary {
                    path: shown.to_owned(),
                    reason: e.to_string(),
                }
            })?;
        // SAFETY: FMI 2.0 prescribes the signatures of these symbols.
        let functions = unsafe { Functions::resolve(&library, shown)? };
        let loaded = Self {
            functions,
            _library: library,
        };
        loaded.check_identity("fmi2GetVersion", loaded.functions.get_version, "2.0", shown)?;
        loaded.check_identity(
            "fmi2GetTypesPlatform",
            loaded.functions.get_types_platform,
            "default",
            shown,
        )?;
        Ok(loaded)
    }

    /// The resolved functions, valid while `self` lives.
    pub fn functions(&self) -> &Functions {
        &self.functions
    }

    fn check_identity(
        &self,
        function: &'static str,
        query: unsafe extern "C" fn() -> *const std::ffi::c_char,
        expected: &'static str,
        shown: &str,
    ) -> Result<()> {
        // SAFETY: both functions take no arguments and return a static string (or NULL).
        let value = unsafe {
            let text = query();
            (!text.is_null()).then(|| CStr::from_ptr(text).to_string_lossy().into_owned())
        };
        match value {
            Some(value) if value == expected => Ok(()),
            other => Err(ImportError::LibraryMismatch {
                path: shown.to_owned(),
                function,
                value: other.unwrap_or_else(|| "NULL".to_owned()),
                expected,
            }),
        }
    }
}
