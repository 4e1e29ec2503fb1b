//! A minimal model for the framework's unit tests.

use crate::failure::CallResult;
use crate::logging::Record;
use crate::snapshot::{Reader, Writer};
use crate::variables::{Access, InitialDependency, Table, VariableSpec};
use crate::Model;

/// A one-input, one-output model: y = u + k, k a parameter. Distinct `ID`s are distinct
/// model types.
pub struct Echo<const ID: u8 = 0>;

static TABLE: [VariableSpec<f64, f64>; 3] = [
    VariableSpec {
        name: "u",
        description: "input",
        unit: None,
        access: Access::Input(0),
    },
    VariableSpec {
        name: "y",
        description: "output",
        unit: None,
        access: Access::Output {
            get: |y: &f64| *y,
            feedthrough: true,
            initial: InitialDependency::Everything,
        },
    },
    VariableSpec {
        name: "k",
        description: "offset",
        unit: None,
        access: Access::Real {
            get: |k: &f64| *k,
            set: |k: &mut f64, v| *k = v,
        },
    },
];

impl<const ID: u8> Model for Echo<ID> {
    type Params = f64;
    type Outputs = f64;
    type Dynamic = ();
    const MODEL_IDENTIFIER: &'static str = "Echo";
    const SNAPSHOT_MAGIC: [u8; 8] = *b"ECHOSTAT";
    const NO_DIRECTIONAL_DERIVATIVE: &'static str = "no";
    const NO_INPUT_DERIVATIVES: &'static str = "no";
    fn variables() -> &'static Table<f64, f64> {
        &TABLE
    }
    fn model_description() -> model_description::ModelDescription {
        model_description::ModelDescription::new("Echo", Self::guid())
    }
    fn guid() -> &'static str {
        "{echo}"
    }
    fn instantiate(_: Option<&str>) -> Result<Self, String> {
        Ok(Echo)
    }
    fn default_params(&self) -> f64 {
        1.0
    }
    fn initialize(&mut self, _: &f64) -> Result<(), String> {
        Ok(())
    }
    fn parameters_changed(&mut self) {}
    fn reset(&mut self) {}
    fn outputs(&mut self, k: &f64, _: f64, u: &[f64], _: bool) -> CallResult<f64> {
        Ok(u[0] + k)
    }
    fn do_step(&mut self, _: f64, _: f64, _: &[f64], _: &mut Vec<Record>) -> CallResult {
        Ok(())
    }
    fn save(&self) -> Option<()> {
        Some(())
    }
    fn restore(&mut self, _: &f64, _: Option<&()>) -> Result<(), String> {
        Ok(())
    }
    fn check_restorable(&self, _: &f64, _: Option<&()>) -> Result<(), String> {
        Ok(())
    }
    fn write_dynamic(_: &(), _: &mut Writer) {}
    fn read_dynamic(_: &mut Reader<'_>) -> Result<(), String> {
        Ok(())
    }
}
