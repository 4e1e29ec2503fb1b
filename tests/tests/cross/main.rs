//! Cross-crate tests, one binary: the FMU against the in-process plant, ILC through the FMU, rust-fmi as a second importer, FMPy.

mod fmi_crate_controller;
mod fmi_crate_ilc;
mod fmu_vs_plant;
mod ilc_convergence;
mod ilc_fmpy;
mod ilc_long_run;
