//! A strict FMI 2.0 Co-Simulation export framework, shared by the FMUs of the workspace (one
//! small model crate per FMU on one framework, as the Modelica Reference-FMUs do).
//!
//! A model describes itself with a variable table ([`variables`]) and implements [`Model`];
//! its crate (a `cdylib`) invokes [`export_fmi2_cs!`] once, which defines the 34 unprefixed
//! `extern "C"` functions of FMI 2.0 CS, each checked against its fmi-sys `fmi2…TYPE` typedef.
//! This crate itself defines no `#[no_mangle]` item, so linking it exports nothing.
//!
//! What the framework does for every model:
//! - [`machine`]: the FMI 2.0 state machine, checked before every call;
//! - a registry of instances by opaque handle (NULL, freed or foreign components are
//!   recognised) in a fixed static table, one atomic word per instance, concurrent calls on
//!   one instance refused (and logged);
//! - [`logging`]: messages through the importer's variadic logger, always with format `"%s"`,
//!   honouring `fmi2SetDebugLogging` and the declared categories, emitted after the instance
//!   is unlocked;
//! - panics caught in every function (fmi2Fatal with a log line, instance fatal);
//! - every pointer, array, value reference, type, finite value, time and step checked;
//! - FMU states saved, restored and serialized in a versioned, checksummed format
//!   ([`snapshot`]);
//! - modelDescription.xml and the GUID built from the table ([`description`]).

pub mod description;
mod export;
mod failure;
#[doc(hidden)]
pub mod ffi;
pub mod hash;
mod instance;
pub mod logging;
pub mod machine;
mod model;
mod registry;
pub mod snapshot;
#[cfg(test)]
mod test_model;
pub mod variables;

pub use failure::{CallResult, Failure, Severity};
pub use instance::{StatusKind, TIME_TOLERANCE};
pub use logging::{Category, LogCategory, Record};
pub use model::Model;

/// Re-exported for [`export_fmi2_cs!`], so that model crates need no direct fmi-sys
/// dependency for the exported signatures.
#[doc(hidden)]
pub use fmi_sys;
