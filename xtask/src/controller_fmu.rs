//! `cargo xtask fmu` (second FMU): `<target>/fmu/IlcController.fmu` from `controller-fmu`,
//! with `modelDescription.xml` from its `ilccontroller-files` binary and, if
//! `ILCOSIM_CONTROLLER_MEMORY` names a saved trial memory, `resources/memory.json` (without
//! it the FMU has no learned table: pure PD + q̈_d).

use crate::fmu::{self, Entry, FmuSpec};
use crate::test_build::Artifacts;
use crate::util::Workspace;
use anyhow::Result;
use std::path::PathBuf;

/// The controller, `IlcController.fmu`.
pub const ILC_CONTROLLER: FmuSpec = FmuSpec {
    model_identifier: "IlcController",
    package: "controller-fmu",
    library: "libilc_controller_fmu.so",
    files_bin: "ilccontroller-files",
    documented: false,
};

/// Builds `IlcController.fmu`; returns its path.
pub fn build(ws: &Workspace) -> Result<PathBuf> {
    fmu::build_spec(ws, &ILC_CONTROLLER, resources())
}

/// Packages `IlcController.fmu` from the release test build; returns its path.
pub fn package_built(ws: &Workspace, built: &Artifacts) -> Result<PathBuf> {
    fmu::package_built(ws, &ILC_CONTROLLER, built, resources())
}

/// The archive's resources: the trial memory that `ILCOSIM_CONTROLLER_MEMORY` names, if any.
fn resources() -> Vec<Entry> {
    let memory = std::env::var_os("ILCOSIM_CONTROLLER_MEMORY").map(|memory| Entry {
        name: "resources/memory.json".into(),
        source: PathBuf::from(memory),
        executable: false,
    });
    memory.into_iter().collect()
}
