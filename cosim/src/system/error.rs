//! The error type of building and running a system: reading the SSP, planning it (a
//! [`PlanError`]), opening its FMUs and running them.

use std::path::PathBuf;

use crate::master::{MasterError, SlaveError};
use fmi_import::ImportError;
use ssp::plan::PlanError;
use ssp::SspError;

/// Everything that can go wrong between reading an SSP and the last communication point.
#[derive(Debug, thiserror::Error)]
pub enum SystemError {
    /// The SSP could not be read.
    #[error(transparent)]
    Ssp(#[from] SspError),
    /// The system does not fit its FMUs' model descriptions (checked before anything runs).
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// A component's FMU could not be opened, instantiated or initialized.
    #[error("component '{component}' ({path}): {source}")]
    Import {
        /// The component.
        component: String,
        /// Its FMU.
        path: PathBuf,
        /// The importer's error.
        source: Box<ImportError>,
    },
    /// A setting of the run is invalid.
    #[error("{0}")]
    Setting(String),
    /// An FMI call failed while running.
    #[error("component '{component}' failed in {operation} at t = {time}: {source}")]
    Run {
        /// The component.
        component: String,
        /// `fmi2DoStep`, `get`, `set`, `reset`, ...
        operation: &'static str,
        /// The communication point.
        time: f64,
        /// The component's error (the importer's, or an isolated process's).
        source: SlaveError,
    },
    /// The simulation loop failed (settings or a component).
    #[error(transparent)]
    Simulation(#[from] MasterError),
}
