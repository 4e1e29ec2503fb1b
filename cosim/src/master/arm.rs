//! Setting up an ILC experiment on a plant FMU that follows the TwoLinkArm contract:
//! real inputs `tau1..tau<n>`, real outputs `q1..q<n>` and `dq1..dq<n>`, parameters
//! `q<j>_0`, `dq<j>_0` (initial state) and the enumeration `friction_model`.
//!
//! Parameters are applied in this order, a later one winning: the friction model, the
//! initial state q(0) = q_d(0), q̇(0) = q̇_d(0) from the trajectory (so that every trial
//! starts on the reference, as in the paper), then the user's `NAME=VALUE` assignments
//! (which may override either deliberately).

use super::drift::{DriftSpec, ParameterDrift};
use super::error::MasterError;
use super::fmu_slave::{FmuSlave, Restart, SlaveSetup};
use super::ilc::IlcExperiment;
use super::sensitivity::{FiniteDifference, SensitivityModel};
use controller::{IlcController, IlcSettings, LearningLaw, Trajectory, TrialMemory};
use fmi_import::{Assignment, Described, Fmu, ImportError, Value};
use std::fmt;
use std::str::FromStr;
use std::sync::Arc;

/// The name of the plant's friction selector, an enumeration parameter.
pub const FRICTION_PARAMETER: &str = "friction_model";

/// A friction model of the plant: an item of the enumeration type of the FMU's
/// [`FRICTION_PARAMETER`]. The FMU's model description is the one list of the choices: a
/// name is checked against it when the experiment is built, and an unknown one is an error
/// that lists the FMU's items.
///
/// On the command line an item is written with `-` for `_` (`coulomb-viscous` for the item
/// `coulomb_viscous`); either spelling is accepted.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Friction {
    item: String,
}

impl Friction {
    /// The command-line name (`coulomb-viscous`, ...).
    pub fn name(&self) -> String {
        self.item.replace('_', "-")
    }

    /// The enumeration item of [`FRICTION_PARAMETER`] in the FMU (`coulomb_viscous`, ...).
    pub fn item(&self) -> &str {
        &self.item
    }
}

impl fmt::Display for Friction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

impl FromStr for Friction {
    type Err = String;

    /// Takes a [`Friction::name`] or [`Friction::item`]; whether the FMU has it is checked
    /// when the experiment is built.
    fn from_str(s: &str) -> Result<Self, String> {
        if s.is_empty()
            || !s
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(format!(
                "`{s}` is not a friction model name (letters, digits, '-' and '_'; \
                 `cosim inspect FMU` lists the FMU's {FRICTION_PARAMETER} items)"
            ));
        }
        Ok(Friction {
            item: s.replace('-', "_"),
        })
    }
}

/// Everything that defines an ILC experiment on an arm FMU besides the FMU and the
/// trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmIlcConfig {
    /// Friction model.
    pub friction: Friction,
    /// Further `NAME=VALUE` parameter assignments, applied last.
    pub parameters: Vec<String>,
    /// Law, gains and Q-filter of the controller.
    pub settings: IlcSettings,
    /// Communication step h.
    pub step: f64,
    /// How each trial returns to the initial state.
    pub restart: Restart,
}

/// The checked parameter assignments of `config` for `fmu` and `trajectory`, in the order
/// they are applied (see the [module docs](self)).
pub fn arm_parameters(
    fmu: &Fmu,
    trajectory: &dyn Trajectory,
    config: &ArmIlcConfig,
) -> Result<Vec<Assignment>, ImportError> {
    let n = trajectory.n_joints();
    let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    trajectory.eval(0.0, &mut q, &mut dq, &mut ddq);
    let mut assignments =
        vec![fmu.parse_assignment(&format!("{FRICTION_PARAMETER}={}", config.friction.item()))?];
    for j in 0..n {
        for (name, value) in [
            (format!("q{}_0", j + 1), q[j]),
            (format!("dq{}_0", j + 1), dq[j]),
        ] {
            // The variable's existence and type are checked like any assignment.
            fmu.parse_value(&name, "0")?;
            assignments.push(Assignment {
                name,
                value: Value::Real(value),
            });
        }
    }
    for text in &config.parameters {
        assignments.push(fmu.parse_assignment(text)?);
    }
    Ok(assignments)
}

/// Names of the inputs (`tau1..`) and outputs (`q1.., dq1..`) for `n` joints.
pub fn arm_signals(n: usize) -> (Vec<String>, Vec<String>) {
    let inputs = (1..=n).map(|j| format!("tau{j}")).collect();
    let outputs = (1..=n)
        .map(|j| format!("q{j}"))
        .chain((1..=n).map(|j| format!("dq{j}")))
        .collect();
    (inputs, outputs)
}

/// The run settings the memory depends on, as [`IlcSettings::extra`] records them: the
/// model name, the friction model and each user parameter (as parsed, so `m1=6` and
/// `m1=6.0` compare equal), read from the plant's model description alone
/// ([`Fmu::described`], or that of an FMU only inspected).
pub fn run_records(
    plant: &Described,
    config: &ArmIlcConfig,
) -> Result<Vec<(String, String)>, ImportError> {
    let mut records = vec![
        (
            "model".to_owned(),
            plant.model_description().model_name.clone(),
        ),
        ("friction".to_owned(), config.friction.name()),
    ];
    for text in &config.parameters {
        let a = plant.parse_assignment(text)?;
        records.push((format!("param.{}", a.name), a.value.to_string()));
    }
    Ok(records)
}

/// The controller settings with the [`run_records`] in [`IlcSettings::extra`].
pub fn settings_with_run(
    plant: &Described,
    config: &ArmIlcConfig,
) -> Result<IlcSettings, ImportError> {
    Ok(settings_with_records(config, run_records(plant, config)?))
}

/// `config.settings` with `records` (from [`run_records`]) in [`IlcSettings::extra`].
fn settings_with_records(config: &ArmIlcConfig, records: Vec<(String, String)>) -> IlcSettings {
    let mut settings = config.settings.clone();
    settings.extra.extend(records);
    settings
}

/// Builds the experiment: the slave (instantiated as `name`, parameters applied,
/// initialized) and the controller with the Arimoto-type law of `config.settings`, new or
/// resumed from `memory` (whose settings must match, the error naming the first that
/// differs).
pub fn arm_experiment(
    fmu: &Fmu,
    name: &str,
    trajectory: Arc<dyn Trajectory>,
    config: &ArmIlcConfig,
    memory: Option<TrialMemory>,
) -> Result<IlcExperiment<FmuSlave>, MasterError> {
    let law = Box::new(config.settings.arimoto_law(config.step)?);
    arm_experiment_with_law(fmu, name, trajectory, config, law, memory)
}

/// [`arm_experiment`] with the learning law `law` (e.g. from a [`Laws`](super::Laws)
/// registry) in place of `config.settings.law`; the memory records `law.name()`.
pub fn arm_experiment_with_law(
    fmu: &Fmu,
    name: &str,
    trajectory: Arc<dyn Trajectory>,
    config: &ArmIlcConfig,
    law: Box<dyn LearningLaw>,
    memory: Option<TrialMemory>,
) -> Result<IlcExperiment<FmuSlave>, MasterError> {
    let records = run_records(fmu.described(), config)?;
    let controller = arm_controller(trajectory.clone(), config, records, law, memory)?;
    let slave = arm_slave(fmu, name, &*trajectory, config)?;
    IlcExperiment::new(slave, controller)
}

/// The controller of an arm experiment with the law `law`, new or resumed from `memory`,
/// its settings `config.settings` with the `records` of the plant ([`run_records`]).
pub fn arm_controller(
    trajectory: Arc<dyn Trajectory>,
    config: &ArmIlcConfig,
    records: Vec<(String, String)>,
    law: Box<dyn LearningLaw>,
    memory: Option<TrialMemory>,
) -> Result<IlcController, MasterError> {
    let settings = settings_with_records(config, records);
    Ok(IlcController::with_law(
        trajectory,
        &settings,
        config.step,
        law,
        memory,
    )?)
}

/// The plant of an arm experiment: `fmu` instantiated as `name`, with the parameters of
/// `config` and the initial state of `trajectory` ([`arm_parameters`]), initialized.
pub fn arm_slave(
    fmu: &Fmu,
    name: &str,
    trajectory: &dyn Trajectory,
    config: &ArmIlcConfig,
) -> Result<FmuSlave, MasterError> {
    let (inputs, outputs) = arm_signals(trajectory.n_joints());
    let setup = SlaveSetup {
        inputs,
        outputs,
        parameters: arm_parameters(fmu, trajectory, config)?,
        start_time: 0.0,
        stop_time: Some(trajectory.duration()),
        restart: config.restart,
    };
    Ok(FmuSlave::new(fmu, name, setup)?)
}

/// The drift of `specs` (from `seed`) on the plant of `experiment` (instantiated from `fmu`),
/// each parameter drifting from its value in the initialized instance (its start value or
/// the run's `--param`). The experiment's restart must be [`Restart::ResetAndInitialize`]
/// (see [`super::drift`]).
pub fn arm_drift(
    slave: &mut FmuSlave,
    fmu: &Fmu,
    specs: &[DriftSpec],
    seed: u64,
) -> Result<ParameterDrift, MasterError> {
    let instance = slave.instance_mut();
    ParameterDrift::new(fmu, specs, seed, |name| instance.get_real(name))
}

/// The model a model-based law (norm-optimal ILC) is linearised on: `model_fmu` (the plant
/// FMU, or another) set up like the plant of `config` — friction model, initial state, the
/// run's parameters — and then `model_parameters` on top, so that the learner may use a
/// model that differs from the plant it controls.
pub fn arm_sensitivity_model(
    model_fmu: &Fmu,
    trajectory: Arc<dyn Trajectory>,
    config: &ArmIlcConfig,
    model_parameters: &[String],
    method: FiniteDifference,
) -> Result<SensitivityModel, MasterError> {
    let model_config = ArmIlcConfig {
        parameters: config
            .parameters
            .iter()
            .chain(model_parameters)
            .cloned()
            .collect(),
        ..config.clone()
    };
    let (inputs, outputs) = arm_signals(trajectory.n_joints());
    let setup = SlaveSetup {
        inputs,
        outputs,
        parameters: arm_parameters(model_fmu, &*trajectory, &model_config)?,
        start_time: 0.0,
        stop_time: Some(trajectory.duration()),
        restart: Restart::RestoreState,
    };
    SensitivityModel::new(
        model_fmu,
        setup,
        trajectory,
        &config.settings,
        config.step,
        method,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn friction_names_map_dashes_to_the_items_underscores_and_refuse_other_characters() {
        let f: Friction = "coulomb-viscous".parse().unwrap();
        assert_eq!(
            (f.item(), f.name().as_str()),
            ("coulomb_viscous", "coulomb-viscous")
        );
        assert_eq!("coulomb_viscous".parse::<Friction>().unwrap(), f);
        for bad in ["", "stribeck=1", "lu gre"] {
            let err = bad.parse::<Friction>().unwrap_err();
            assert!(err.contains("friction_model items"), "{err}");
        }
    }

    #[test]
    fn signals_are_torques_then_positions_and_velocities() {
        let (i, o) = arm_signals(2);
        assert_eq!(i, ["tau1", "tau2"]);
        assert_eq!(o, ["q1", "q2", "dq1", "dq2"]);
    }
}
