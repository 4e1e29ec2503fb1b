//! Co-simulation master algorithms: plain simulation and ILC experiments over trials.
//!
//! Both drive a [`Slave`] — an FMU instance ([`FmuSlave`]) or any in-process model — with
//! inputs held constant over each communication step.

pub mod arm;
pub mod drift;
mod error;
pub mod fmu_slave;
pub mod ilc;
pub mod input;
pub mod laws;
pub mod linearise;
pub mod mixed_refs;
pub mod noise;
pub mod non_finite;
pub mod recording;
pub mod sensitivity;
pub mod simulate;

pub use arm::{
    arm_controller, arm_drift, arm_experiment, arm_experiment_with_law, arm_sensitivity_model,
    arm_slave, run_records, ArmIlcConfig, Friction, FRICTION_PARAMETER,
};
pub use drift::{DriftKind, DriftSpec, ParameterDrift};
pub use error::MasterError;
pub use fmu_slave::{FmuSlave, Restart, SlaveSetup};
pub use ilc::{IlcExperiment, RunSummary, TrialOutcome};
pub use input::{InputError, InputTable};
pub use laws::{law_params, set_law_param, LawError, LawFactory, LawSpec, Laws, LAW_PARAM_PREFIX};
pub use linearise::Linearise;
pub use mixed_refs::MixedRefs;
pub use noise::MeasurementNoise;
pub use non_finite::{first_non_finite, NonFinite, NonFiniteScan};
pub use recording::{column_kind, recorded_outputs, recorded_variables, Recorded};
pub use sensitivity::{Difference, FiniteDifference, Linearisation, SensitivityModel};
pub use simulate::{simulate, simulate_with, SimulationSpec, MAX_STEPS};
pub use slave_host::{EndingSlave, Slave, SlaveError};
