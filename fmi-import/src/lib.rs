//! Importer of FMI 2.0 Co-Simulation FMUs: unpacking, model description, library loading and a
//! safe instance API.
//!
//! ```no_run
//! use fmi_import::{Fmu, ValueType};
//!
//! # fn main() -> Result<(), fmi_import::ImportError> {
//! let fmu = Fmu::open("target/fmu/TwoLinkArm.fmu")?;
//! let inputs = fmu.refs(ValueType::Real, &["tau1", "tau2"])?;
//! let outputs = fmu.refs(ValueType::Real, &["q1", "q2"])?;
//! let mut plant = fmu.instantiate("plant", false)?;
//! plant.set_parameter_str("friction_model=stribeck")?;
//! plant.initialize(0.0, Some(1.0))?;
//! let (mut t, h, mut q) = (0.0, 1e-3, [0.0; 2]);
//! for _ in 0..1000 {
//!     plant.set_reals(&inputs, &[0.1, -0.1])?;
//!     plant.do_step(t, h, true)?;
//!     t += h;
//!     plant.get_reals(&outputs, &mut q)?;
//! }
//! plant.terminate()?;
//! # Ok(())
//! # }
//! ```
//!
//! - [`Fmu::open`] unpacks the `.fmu` into a temporary directory (see [`ArchiveLimits`] for what
//!   is rejected), parses `modelDescription.xml` with the `model-description` crate, requires
//!   FMI 2.0 and a `CoSimulation` element, loads `binaries/linux64/<modelIdentifier>.so` and
//!   resolves all 34 FMI 2.0 CS functions ([`FMI2_CS_FUNCTIONS`]) up front.
//! - [`Instance`] (`Send`) tracks the FMI state machine and checks types and causality of every
//!   set/get; [`VariableRefs`] are pre-resolved value references for allocation-free calls.
//! - The FMU's log messages go to the `log` crate (target [`LOG_TARGET`], message
//!   `"<instance> [<category>] <status>: <text>"`), to [`Instance::recent_log`] and to an optional
//!   [`LogHook`]. The variadic message is formatted by a C shim (`csrc/logger.c`).
//! - The shared library stays loaded, and the directory exists, until the last [`Fmu`] clone and
//!   [`Instance`] are dropped.

mod archive;
mod described;
mod elf;
mod error;
mod fmu;
mod in_call;
mod instance;
mod library;
mod logger;
mod state;
mod status;
mod unpacked;
mod validation;
mod variables;

pub use archive::ArchiveLimits;
/// Safe unpacking and entry-name checks, shared with the SSP reader (`ssp`).
pub use archive::{
    entry_names as archive_entry_names, relative_path as archive_entry_path,
    unpack as unpack_archive,
};
pub use described::Described;
pub use elf::{read_library, LibraryImage};
pub use error::{ImportError, Result};
pub use fmu::{inspect, Fmu, Inspection, OpenOptions};
pub use in_call::EXIT_IN_FMI_CALL;
pub use instance::{
    Instance, InstanceOptions, InstanceState, StatusKind, MAX_SERIALIZED_STATE_BYTES,
};
pub use library::{FMI2_CS_FUNCTIONS, PLATFORM};
pub mod raw;
pub use logger::{LogHook, LogMessage, LOG_TARGET, RECENT_LOG_CAPACITY};
pub use state::FmuState;
pub use status::Status;
pub use unpacked::UnpackedDir;
pub use validation::{validate, Validation};
/// Typed parsing of a value for a variable of a model description (used by the system master).
pub use variables::parse_value;
pub use variables::{Assignment, Value, ValueType, VariableRefs};
