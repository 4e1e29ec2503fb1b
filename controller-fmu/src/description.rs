//! modelDescription.xml of the IlcController FMU, generated from the variable table, and the
//! model GUID derived from it.

use crate::model::IlcControllerModel;
use crate::variables::{ControllerParams, UNITS, VARIABLES};
use fmi_export::description::{self as build, DescriptionSpec, GUID_PLACEHOLDER};
use fmi_export::Model;
use model_description::{CoSimulation, DefaultExperiment, ModelDescription};

/// `modelIdentifier` and model name: the shared library is `IlcController.so`.
pub const MODEL_IDENTIFIER: &str = "IlcController";

/// The model description with its GUID.
pub fn model_description() -> ModelDescription {
    ModelDescription {
        guid: guid().to_owned(),
        ..undated_description(GUID_PLACEHOLDER)
    }
}

/// The model GUID (see [`fmi_export::description::guid_of`]).
pub fn guid() -> &'static str {
    static GUID: build::GuidCell = build::GuidCell::new();
    GUID.get_or_init(|| undated_description(GUID_PLACEHOLDER))
}

fn undated_description(guid: &str) -> ModelDescription {
    build::table_description(
        &DescriptionSpec {
            model_identifier: MODEL_IDENTIFIER,
            description: "Iterative learning controller for the two-link arm: PD feedback on \
                          the tracking error plus the reference acceleration and a learned \
                          feedforward table read from resources/memory.json, \
                          tau = v(t_k) + ddq_d(t_k) + Kp e + Kv de",
            crate_name: env!("CARGO_PKG_NAME"),
            version: env!("CARGO_PKG_VERSION"),
            license: env!("CARGO_PKG_LICENSE"),
            co_simulation: CoSimulation {
                // Every step must end on the grid of the learned table, so the FMU cannot
                // take the steps of any size that this flag promises.
                can_handle_variable_communication_step_size: false,
                can_not_use_memory_management_functions: true,
                can_get_and_set_fmu_state: true,
                can_serialize_fmu_state: true,
                ..CoSimulation::default()
            },
            units: &UNITS,
            table: &VARIABLES,
            defaults: &ControllerParams::default(),
            log_categories: IlcControllerModel::LOG_CATEGORIES,
            default_experiment: DefaultExperiment {
                start_time: Some(0.0),
                stop_time: Some(1.0),
                tolerance: None,
                step_size: Some(ControllerParams::default().h),
            },
        },
        guid,
    )
}
