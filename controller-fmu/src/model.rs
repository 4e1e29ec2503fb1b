//! [`IlcControllerModel`]: the controller as an [`fmi_export::Model`], and the export of the
//! 34 FMI 2.0 Co-Simulation functions for it.

use crate::variables::{ControllerParams, Torques, CSV_TRAJECTORY, PAPER_TRAJECTORY, VARIABLES};
use crate::{description, resources};
use controller::{
    Controller, CsvTrajectory, IlcController, IlcSettings, LawKind, LearningLaw, PaperTrajectory,
    Trajectory, TrialMemory, TrialRecord,
};
use fmi_export::snapshot::{Reader, Writer};
use fmi_export::variables::Table;
use fmi_export::{CallResult, Failure, Model, Record, TIME_TOLERANCE};
use model_description::ModelDescription;
use std::sync::Arc;

/// The controller of an FMU instance: the memory and the sampled trajectory read at
/// instantiation and the [`IlcController`] built from them and the parameters (at
/// `fmi2ExitInitializationMode`, or on demand for output queries before).
pub struct IlcControllerModel {
    memory: Option<TrialMemory>,
    sampled: Option<Arc<CsvTrajectory>>,
    controller: Option<IlcController>,
}

/// The law of an exported controller: it replays the memory and never learns.
struct Frozen(String);

impl LearningLaw for Frozen {
    fn name(&self) -> &str {
        &self.0
    }

    fn update(
        &self,
        _memory: &mut TrialMemory,
        _record: &TrialRecord,
        _trajectory: &dyn Trajectory,
    ) -> controller::Result<()> {
        Err(controller::ControllerError::RecordMismatch {
            reason: "the exported controller replays its memory and does not learn".into(),
        })
    }
}

impl IlcControllerModel {
    /// The controller for `params`: the memory's settings (law, learning gains, filter,
    /// trajectory, run settings) with the feedback gains of `params`; a memory learned with
    /// other gains, trajectory or step is refused, naming the mismatch.
    fn build(&self, params: &ControllerParams) -> Result<IlcController, String> {
        let trajectory: Arc<dyn Trajectory> = match (params.trajectory, &self.sampled) {
            (PAPER_TRAJECTORY, _) => Arc::new(PaperTrajectory::new()),
            (CSV_TRAJECTORY, Some(sampled)) => sampled.clone(),
            (CSV_TRAJECTORY, None) => {
                return Err(format!(
                    "trajectory = csv, but the FMU has no resources/{}",
                    resources::TRAJECTORY_FILE
                ))
            }
            (other, _) => return Err(format!("trajectory = {other} is not known")),
        };
        let mut settings = match &self.memory {
            Some(memory) => {
                let s = memory.settings();
                IlcSettings {
                    law: LawKind::Pd,
                    learning_gain: s.learning_gain.clone(),
                    lambda: s.lambda.clone(),
                    kp: Vec::new(),
                    kv: Vec::new(),
                    q_filter_hz: s.q_filter_hz,
                    extra: s.extra.clone(),
                }
            }
            None => IlcSettings::paper(),
        };
        settings.kp = params.kp.to_vec();
        settings.kv = params.kv.to_vec();
        let law_name = self.memory.as_ref().map_or_else(
            || settings.law.name().to_owned(),
            |m| m.settings().law.clone(),
        );
        IlcController::with_law(
            trajectory,
            &settings,
            params.h,
            Box::new(Frozen(law_name)),
            self.memory.clone(),
        )
        .map_err(|e| format!("resources/{}: {e}", resources::MEMORY_FILE))
    }
}

impl Model for IlcControllerModel {
    type Params = ControllerParams;
    type Outputs = Torques;
    type Dynamic = ();

    const MODEL_IDENTIFIER: &'static str = description::MODEL_IDENTIFIER;
    const SNAPSHOT_MAGIC: [u8; 8] = *b"ILCFMUST";
    const NO_DIRECTIONAL_DERIVATIVE: &'static str =
        "not supported: providesDirectionalDerivative is false";
    const NO_INPUT_DERIVATIVES: &'static str =
        "not supported: canInterpolateInputs is false; the measured q and dq are sampled at \
         each communication point (set them with fmi2SetReal)";

    fn variables() -> &'static Table<ControllerParams, Torques> {
        &VARIABLES
    }

    fn model_description() -> ModelDescription {
        description::model_description()
    }

    fn guid() -> &'static str {
        description::guid()
    }

    /// Reads `memory.json` (none: v = 0) and `trajectory.csv` (none: only the paper's
    /// trajectory) from the resources; no resource location: neither.
    fn instantiate(resource_location: Option<&str>) -> Result<Self, String> {
        let (memory, sampled) = match resource_location {
            Some(uri) => (
                resources::load_memory(uri)?,
                resources::load_trajectory(uri)?.map(Arc::new),
            ),
            None => (None, None),
        };
        Ok(Self {
            memory,
            sampled,
            controller: None,
        })
    }

    /// With a memory: its feedback gains and step (the settings it was learned with, which
    /// `cosim ilc --export-controller` also writes as the start values of the model
    /// description), so that the FMU replays the memory with no parameter set; without one,
    /// [`ControllerParams::default`]. The trajectory is `csv` if the FMU carries
    /// `trajectory.csv` (also the start value the export writes), else `paper`.
    fn default_params(&self) -> ControllerParams {
        let defaults = ControllerParams {
            trajectory: if self.sampled.is_some() {
                CSV_TRAJECTORY
            } else {
                PAPER_TRAJECTORY
            },
            ..ControllerParams::default()
        };
        let Some(memory) = &self.memory else {
            return defaults;
        };
        let gains = |stored: &[f64], default: [f64; 2]| match stored {
            [a, b] => [*a, *b],
            // Another joint count: the memory is refused at initialization, naming it.
            _ => default,
        };
        let s = memory.settings();
        ControllerParams {
            kp: gains(&s.kp, defaults.kp),
            kv: gains(&s.kv, defaults.kv),
            h: memory.step(),
            trajectory: defaults.trajectory,
        }
    }

    fn initialize(&mut self, params: &ControllerParams) -> Result<(), String> {
        self.controller = Some(self.build(params)?);
        Ok(())
    }

    fn parameters_changed(&mut self) {
        self.controller = None;
    }

    fn reset(&mut self) {
        self.controller = None;
    }

    /// τ at the grid point k = round(t / h), t_k = k h (see the crate documentation).
    fn outputs(
        &mut self,
        params: &ControllerParams,
        time: f64,
        inputs: &[f64],
        _feedthrough: bool,
    ) -> CallResult<Torques> {
        let controller = match &mut self.controller {
            Some(c) => c,
            None => self.controller.insert(
                self.build(params)
                    .map_err(|e| Failure::error(format!("cannot compute the outputs: {e}")))?,
            ),
        };
        let k = grid_point(controller, time)?;
        let t_k = k as f64 * controller.step_size();
        let (q, dq) = inputs.split_at(2);
        let mut tau = [0.0; 2];
        controller
            .step(k, t_k, q, dq, &mut tau)
            .map_err(|e| Failure::error(e.to_string()))?;
        Ok(tau)
    }

    /// Nothing evolves between communication points; τ is computed from the inputs at the
    /// new time, which must be a grid point of the table (refused here, not at the next
    /// fmi2GetReal, so that a step the controller cannot end is not reported as done). The
    /// refusal is an fmi2Error that changes nothing ([`Failure::rejected`]): the instance
    /// stays at its time, and fmi2Terminate and fmi2FreeInstance succeed after it.
    fn do_step(
        &mut self,
        time: f64,
        h: f64,
        _inputs: &[f64],
        _log: &mut Vec<Record>,
    ) -> CallResult {
        let controller = self
            .controller
            .as_ref()
            .ok_or_else(|| Failure::fatal("controller missing after initialization"))?;
        grid_point(controller, time + h)
            .map(|_| ())
            .map_err(|f| Failure::rejected(f.message))
    }

    fn save(&self) -> Option<()> {
        self.controller.as_ref().map(|_| ())
    }

    fn restore(&mut self, params: &ControllerParams, dynamic: Option<&()>) -> Result<(), String> {
        self.controller = dynamic.map(|()| self.build(params)).transpose()?;
        Ok(())
    }

    fn check_restorable(
        &self,
        params: &ControllerParams,
        dynamic: Option<&()>,
    ) -> Result<(), String> {
        dynamic.map(|()| self.build(params)).transpose().map(|_| ())
    }

    fn write_dynamic(_: &(), _: &mut Writer) {}

    fn read_dynamic(_: &mut Reader<'_>) -> Result<(), String> {
        Ok(())
    }
}

/// The grid point k with t_k = k h = `time` (within `TIME_TOLERANCE`), which must lie in
/// the learned table (k ≤ N).
fn grid_point(controller: &IlcController, time: f64) -> CallResult<usize> {
    let h = controller.step_size();
    let steps = controller.steps();
    let k = (time / h).round();
    let tolerance = TIME_TOLERANCE * time.abs().max(1.0);
    if !(k >= 0.0 && (time - k * h).abs() <= tolerance) {
        return Err(Failure::error(format!(
            "t = {time} is not on the grid of the learned table (step h = {h})"
        )));
    }
    if k > steps as f64 {
        return Err(Failure::error(format!(
            "t = {time} is past the end of the learned table (t_N = {})",
            steps as f64 * h
        )));
    }
    Ok(k as usize)
}

fmi_export::export_fmi2_cs!(IlcControllerModel);
