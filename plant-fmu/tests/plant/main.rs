//! plant-fmu's integration tests, one binary: the physics and the FMU through its C ABI.

mod fmi_description;
mod fmi_errors;
mod fmi_exports;
mod fmi_fmu_state;
mod fmi_outputs;
mod fmi_proptest;
mod fmi_state_machine;
mod fmi_support;
mod physics_api;
mod physics_dynamics;
mod physics_friction;
mod physics_stiction;
