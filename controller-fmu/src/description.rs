//! modelDescription.xml of the IlcController FMU, generated from the variable table, and the
//! model GUID derived from it.

use crate::model::IlcControllerModel;
use crate::variables::{ControllerParams, UNITS, VARIABLES};
use fmi_export::description::{self as build, GUID_PLACEHOLDER};
use fmi_export::Model;
use model_description::{
    CoSimulation, DefaultExperiment, ModelDescription, VariableNamingConvention,
};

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
    ModelDescription {
        description: Some(
            "Iterative learning controller for the two-link arm: PD feedback on the tracking \
             error plus the reference acceleration and a learned feedforward table read from \
             resources/memory.json, tau = v(t_k) + ddq_d(t_k) + Kp e + Kv de"
                .to_owned(),
        ),
        version: Some(env!("CARGO_PKG_VERSION").to_owned()),
        license: Some(env!("CARGO_PKG_LICENSE").to_owned()),
        generation_tool: Some(format!("controller-fmu {}", env!("CARGO_PKG_VERSION"))),
        variable_naming_convention: VariableNamingConvention::Structured,
        co_simulation: Some(CoSimulation {
            model_identifier: MODEL_IDENTIFIER.to_owned(),
            // Every step must end on the grid of the learned table, so the FMU cannot take
            // the steps of any size that this flag promises.
            can_handle_variable_communication_step_size: false,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            ..CoSimulation::default()
        }),
        unit_definitions: build::unit_definitions(&UNITS),
        type_definitions: build::type_definitions(&VARIABLES),
        log_categories: build::log_categories(IlcControllerModel::LOG_CATEGORIES),
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(1.0),
            tolerance: None,
            step_size: Some(ControllerParams::default().h),
        }),
        model_variables: build::model_variables(&VARIABLES, &ControllerParams::default()),
        model_structure: build::model_structure(&VARIABLES),
        ..ModelDescription::new(MODEL_IDENTIFIER, guid)
    }
}
