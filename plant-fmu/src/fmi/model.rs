//! [`TwoLinkArm`]: the plant as an [`fmi_export::Model`], and the export of the 34 FMI 2.0
//! Co-Simulation functions for it.

use super::{description, variables};
use crate::physics::{Outputs, Plant, PlantConfig, PlantState};
use fmi_export::snapshot::{Reader, Writer};
use fmi_export::variables::Table;
use fmi_export::{CallResult, Category, Failure, LogCategory, Model, Record};
use model_description::ModelDescription;

/// The TwoLinkArm model of an FMU instance: the plant, built from the parameters at
/// `fmi2ExitInitializationMode`; before that, built on demand from the current parameters to
/// answer output queries, and dropped when a parameter changes.
#[derive(Debug, Default)]
pub struct TwoLinkArm {
    plant: Option<Plant>,
}

/// The `logEvents` category, declared after the framework's categories.
const EVENTS: Category = Category::model(0);

fn input_torques(inputs: &[f64]) -> CallResult<[f64; 2]> {
    inputs
        .try_into()
        .map_err(|_| Failure::fatal(format!("{} inputs, expected 2", inputs.len())))
}

impl Model for TwoLinkArm {
    type Params = PlantConfig;
    type Outputs = Outputs;
    type Dynamic = PlantState;

    const MODEL_IDENTIFIER: &'static str = description::MODEL_IDENTIFIER;
    const SNAPSHOT_MAGIC: [u8; 8] = *b"TLAFMUST";
    const LOG_CATEGORIES: &'static [LogCategory] = &[LogCategory {
        name: "logEvents",
        description: "Stick/slip transitions and velocity reversals located in a step",
    }];
    const NO_DIRECTIONAL_DERIVATIVE: &'static str =
        "not supported: providesDirectionalDerivative is false (the stick-slip switching makes \
         the outputs non-differentiable in the inputs)";
    const NO_INPUT_DERIVATIVES: &'static str =
        "not supported: canInterpolateInputs is false; the torques are held constant over \
         each communication step (set them with fmi2SetReal)";

    fn variables() -> &'static Table<PlantConfig, Outputs> {
        &variables::VARIABLES
    }

    fn model_description() -> ModelDescription {
        description::model_description(None)
    }

    fn guid() -> &'static str {
        description::guid()
    }

    /// The plant needs no resources.
    fn instantiate(_resource_location: Option<&str>) -> Result<Self, String> {
        Ok(Self::default())
    }

    fn default_params(&self) -> PlantConfig {
        PlantConfig::default()
    }

    /// The tolerance becomes `solver.rtol`.
    fn set_tolerance(params: &mut PlantConfig, tolerance: f64) {
        params.solver.rtol = tolerance;
    }

    fn initialize(&mut self, params: &PlantConfig) -> Result<(), String> {
        self.plant = Some(Plant::new(*params).map_err(|e| e.to_string())?);
        Ok(())
    }

    fn parameters_changed(&mut self) {
        self.plant = None;
    }

    fn reset(&mut self) {
        self.plant = None;
    }

    /// The friction torques (the only outputs with feedthrough) cost an evaluation of the
    /// equations of motion; without `feedthrough` they are left NaN, unread.
    fn outputs(
        &mut self,
        params: &PlantConfig,
        _time: f64,
        inputs: &[f64],
        feedthrough: bool,
    ) -> CallResult<Outputs> {
        let tau = input_torques(inputs)?;
        let plant = match &mut self.plant {
            Some(plant) => plant,
            None => self.plant.insert(
                Plant::new(*params)
                    .map_err(|e| Failure::error(format!("cannot compute the outputs: {e}")))?,
            ),
        };
        if feedthrough {
            return Ok(plant.outputs(tau));
        }
        let state = plant.state();
        Ok(Outputs {
            q: state.q,
            dq: state.dq,
            tau_f: [f64::NAN; 2],
        })
    }

    fn do_step(&mut self, time: f64, h: f64, inputs: &[f64], log: &mut Vec<Record>) -> CallResult {
        let tau = input_torques(inputs)?;
        let plant = self
            .plant
            .as_mut()
            .ok_or_else(|| Failure::fatal("plant missing after initialization"))?;
        let stats = plant
            .step(tau, h)
            .map_err(|e| Failure::error(e.to_string()))?;
        if stats.events > 0 {
            log.push(Record::info(
                EVENTS,
                format!(
                    "{} stick/slip or velocity-reversal event(s) in the step to t = {}",
                    stats.events,
                    time + h
                ),
            ));
        }
        Ok(())
    }

    fn save(&self) -> Option<PlantState> {
        self.plant.as_ref().map(|p| *p.state())
    }

    fn restore(
        &mut self,
        params: &PlantConfig,
        dynamic: Option<&PlantState>,
    ) -> Result<(), String> {
        self.plant = rebuild(params, dynamic)?;
        Ok(())
    }

    fn check_restorable(
        &self,
        params: &PlantConfig,
        dynamic: Option<&PlantState>,
    ) -> Result<(), String> {
        rebuild(params, dynamic).map(|_| ())
    }

    fn write_dynamic(p: &PlantState, out: &mut Writer) {
        p.q.iter()
            .chain(&p.dq)
            .chain(&p.z)
            .for_each(|&x| out.f64(x));
        p.stuck.iter().for_each(|&s| out.flag(s));
        out.f64(p.h_next);
    }

    fn read_dynamic(r: &mut Reader<'_>) -> Result<PlantState, String> {
        Ok(PlantState {
            q: [r.finite("q1")?, r.finite("q2")?],
            dq: [r.finite("dq1")?, r.finite("dq2")?],
            z: [r.finite("z1")?, r.finite("z2")?],
            stuck: [r.flag("stuck1")?, r.flag("stuck2")?],
            h_next: r.finite("h_next")?,
        })
    }
}

/// The plant with `params` in state `dynamic` (`None` before initialization).
fn rebuild(params: &PlantConfig, dynamic: Option<&PlantState>) -> Result<Option<Plant>, String> {
    dynamic
        .map(|state| {
            let mut plant = Plant::new(*params).map_err(|e| e.to_string())?;
            plant.set_state(*state);
            Ok(plant)
        })
        .transpose()
}

fmi_export::export_fmi2_cs!(TwoLinkArm);
