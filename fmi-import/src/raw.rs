//! The raw layer under [`Fmu`](crate::Fmu) and [`Instance`](crate::Instance), for callers
//! that call an FMU's C functions themselves, as an FMU's own tests of its C ABI do: a shared
//! library loaded with its 34 functions resolved, and the importer's logger callback.
//!
//! Nothing here checks the FMI 2.0 state machine or the arguments; [`Instance`] does.
//!
//! [`Instance`]: crate::Instance

pub use crate::library::{FunctionPointer, Functions, Library};
pub use crate::logger::CallbackLog;
