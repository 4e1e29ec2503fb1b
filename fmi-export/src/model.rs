//! The [`Model`] trait: what a model provides to the framework.

use crate::failure::CallResult;
use crate::logging::{LogCategory, Record};
use crate::snapshot::{Reader, Writer};
use crate::variables::Table;
use model_description::ModelDescription;

/// One FMI 2.0 Co-Simulation model: its variable table, parameters, outputs and the model
/// state that evolves in `fmi2DoStep`.
///
/// The framework owns everything FMI-generic of an instance: the FMI state, time, stop time,
/// the input values (`Access::Input` entries, in input order), the parameter values (a
/// `Self::Params`, changed only through the table's accessors) and saved FMU states. The
/// model value (`Self`) holds what is built from the parameters at
/// `fmi2ExitInitializationMode` (e.g. the plant) and any resources read at instantiation.
pub trait Model: Sized + Send + 'static {
    /// Parameter values (all `Access::Real/Boolean/Enumeration` entries of the table).
    type Params: Clone + Send + 'static;
    /// What `Access::Output` entries read.
    type Outputs: 'static;
    /// The model's dynamic state saved in FMU states (e.g. the plant state); `None` while
    /// the model is not initialized.
    type Dynamic: Clone + Send + 'static;

    /// `modelIdentifier`: the shared library is `<MODEL_IDENTIFIER>.so`.
    const MODEL_IDENTIFIER: &'static str;
    /// Magic bytes at the start of this model's serialized FMU states.
    const SNAPSHOT_MAGIC: [u8; 8];
    /// Log categories of the model, declared after the framework's
    /// [`crate::logging::STANDARD_CATEGORIES`] and reached with [`crate::Category::model`].
    const LOG_CATEGORIES: &'static [LogCategory] = &[];
    /// Why `fmi2GetDirectionalDerivative` is not provided (logged with fmi2Error).
    const NO_DIRECTIONAL_DERIVATIVE: &'static str;
    /// Why `fmi2SetRealInputDerivatives` is not supported (logged with fmi2Error).
    const NO_INPUT_DERIVATIVES: &'static str;

    /// The variable table; the value reference of `variables()[i]` is `i`.
    fn variables() -> &'static Table<Self::Params, Self::Outputs>;

    /// The complete model description with its GUID (without generation date).
    fn model_description() -> ModelDescription;

    /// The model GUID, which `fmi2Instantiate` checks (computed once).
    fn guid() -> &'static str;

    /// A model at instantiation, with the resources of the FMU at `resource_location` (the
    /// `fmuResourceLocation` URI as given, `None` if the importer passed NULL). An error is
    /// logged by `fmi2Instantiate`, which then returns NULL.
    fn instantiate(resource_location: Option<&str>) -> Result<Self, String>;

    /// The parameter values at instantiation and after `fmi2Reset` (the start values).
    fn default_params(&self) -> Self::Params;

    /// Applies the `tolerance` of `fmi2SetupExperiment`; models without a tolerance ignore it.
    fn set_tolerance(_params: &mut Self::Params, _tolerance: f64) {}

    /// `fmi2ExitInitializationMode`: builds the model from `params`; the error names the
    /// invalid parameter.
    fn initialize(&mut self, params: &Self::Params) -> Result<(), String>;

    /// A parameter changed before initialization: drop whatever was built from the old ones.
    fn parameters_changed(&mut self);

    /// Back to the state right after instantiation (`fmi2Reset`; resources stay loaded).
    fn reset(&mut self);

    /// The outputs at `time` with the current `inputs` (called before initialization, too).
    /// `feedthrough` says whether an output with direct feedthrough (`Access::Output {
    /// feedthrough: true, .. }`) is among those requested; when it is false the model may
    /// leave those outputs unevaluated, as the framework reads only the others.
    fn outputs(
        &mut self,
        params: &Self::Params,
        time: f64,
        inputs: &[f64],
        feedthrough: bool,
    ) -> CallResult<Self::Outputs>;

    /// `fmi2DoStep` from `time` over `h` (both checked by the framework) with `inputs` held;
    /// messages go to `log`.
    fn do_step(&mut self, time: f64, h: f64, inputs: &[f64], log: &mut Vec<Record>) -> CallResult;

    /// The dynamic state for an FMU state (`None` before initialization).
    fn save(&self) -> Option<Self::Dynamic>;

    /// Rebuilds the model from `params` and a saved `dynamic` state (`None`: not initialized).
    fn restore(
        &mut self,
        params: &Self::Params,
        dynamic: Option<&Self::Dynamic>,
    ) -> Result<(), String>;

    /// Whether [`Model::restore`] would accept `params` and `dynamic` (checked when an FMU
    /// state is deserialized, so that a bad buffer is refused there).
    fn check_restorable(
        &self,
        params: &Self::Params,
        dynamic: Option<&Self::Dynamic>,
    ) -> Result<(), String>;

    /// Writes `dynamic` into a serialized FMU state.
    fn write_dynamic(dynamic: &Self::Dynamic, out: &mut Writer);

    /// Reads what [`Model::write_dynamic`] wrote.
    fn read_dynamic(input: &mut Reader<'_>) -> Result<Self::Dynamic, String>;
}
