//! modelDescription.xml of the TwoLinkArm FMU, generated from the variable table, and the
//! model GUID derived from it.

use super::model::TwoLinkArm;
use super::variables::{EnumType, UNITS, VARIABLES};
use crate::physics::PlantConfig;
use fmi_export::description::{self as build, DescriptionSpec, GUID_PLACEHOLDER};
use fmi_export::Model;
use model_description::{CoSimulation, DateTime, DefaultExperiment, ModelDescription};

/// `modelIdentifier` and model name: the shared library is `TwoLinkArm.so`.
pub const MODEL_IDENTIFIER: &str = "TwoLinkArm";

/// Default experiment: start time \[s\].
pub const DEFAULT_START_TIME: f64 = 0.0;
/// Default experiment: stop time \[s\].
pub const DEFAULT_STOP_TIME: f64 = 1.0;
/// Default experiment: communication step size \[s\].
pub const DEFAULT_STEP_SIZE: f64 = 1e-3;

/// The model description with its GUID, stamped with `generated` as
/// `generationDateAndTime` (which does not enter the GUID).
pub fn model_description(generated: Option<DateTime>) -> ModelDescription {
    ModelDescription {
        guid: guid().to_owned(),
        generation_date_and_time: generated,
        ..undated_description(GUID_PLACEHOLDER)
    }
}

/// The model GUID: the FNV-1a-128 hash of the undated modelDescription.xml written with a
/// placeholder GUID, formatted as `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`. Any change to
/// the variable table, start values, units or capabilities changes it.
pub fn guid() -> &'static str {
    static GUID: build::GuidCell = build::GuidCell::new();
    GUID.get_or_init(|| undated_description(GUID_PLACEHOLDER))
}

fn undated_description(guid: &str) -> ModelDescription {
    let defaults = PlantConfig::default();
    build::table_description(
        &DescriptionSpec {
            model_identifier: MODEL_IDENTIFIER,
            description: "Planar two-link robot arm (point masses at the link tips, gravity in \
                          the plane) with joint friction (none, Coulomb + viscous, Stribeck, \
                          LuGre) and stick-slip handling; inputs are the joint torques",
            crate_name: env!("CARGO_PKG_NAME"),
            version: env!("CARGO_PKG_VERSION"),
            license: env!("CARGO_PKG_LICENSE"),
            co_simulation: CoSimulation {
                can_handle_variable_communication_step_size: true,
                can_not_use_memory_management_functions: true,
                can_get_and_set_fmu_state: true,
                can_serialize_fmu_state: true,
                ..CoSimulation::default()
            },
            units: &UNITS,
            table: &VARIABLES,
            defaults: &defaults,
            log_categories: TwoLinkArm::LOG_CATEGORIES,
            default_experiment: DefaultExperiment {
                start_time: Some(DEFAULT_START_TIME),
                stop_time: Some(DEFAULT_STOP_TIME),
                tolerance: None,
                step_size: Some(DEFAULT_STEP_SIZE),
            },
        },
        guid,
    )
}

/// The enumeration types used by the table, each once, in order of first use.
pub fn enum_types() -> Vec<&'static EnumType> {
    build::enum_types(&VARIABLES)
}
