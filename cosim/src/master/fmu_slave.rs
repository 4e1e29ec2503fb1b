//! [`FmuSlave`]: an FMU instance as a [`Slave`], with named inputs and outputs (Real,
//! Integer, Enumeration or Boolean, as `f64`s: see [`MixedRefs`]), the parameters applied
//! before initialization, and two ways back to the initial state.

use super::mixed_refs::MixedRefs;
use fmi_import::{Assignment, Fmu, FmuState, ImportError, Instance, Value};
use model_description::Causality;
use slave_host::{EndingSlave, Slave, SlaveError};
use std::fmt;
use std::str::FromStr;

/// How [`FmuSlave::restart`](Slave::restart) returns to the state right after
/// initialization.
///
/// Both give bit-identical trials on TwoLinkArm.fmu (test `tests/tests/cross/fmu_vs_plant.rs`).
/// Restoring is the faster (figures in `docs/performance.md`), so `cosim ilc` restores by
/// default.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Restart {
    /// `fmi2SetFMUstate` with a state taken by `fmi2GetFMUstate` right after
    /// initialization (needs `canGetAndSetFMUstate`).
    RestoreState,
    /// `fmi2Reset`, the parameters set again, `fmi2SetupExperiment` and initialization.
    ResetAndInitialize,
}

impl Restart {
    /// The name used on the command line (`restore` or `reset`).
    pub fn name(self) -> &'static str {
        match self {
            Self::RestoreState => "restore",
            Self::ResetAndInitialize => "reset",
        }
    }
}

impl fmt::Display for Restart {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Restart {
    type Err = String;

    /// Parses `restore` or `reset`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "restore" => Ok(Self::RestoreState),
            "reset" => Ok(Self::ResetAndInitialize),
            other => Err(format!(
                "unknown restart method `{other}` (known: restore, reset)"
            )),
        }
    }
}

/// How an [`FmuSlave`] is set up.
#[derive(Debug, Clone, PartialEq)]
pub struct SlaveSetup {
    /// Inputs (Real, Integer, Enumeration or Boolean), in the order [`Slave::set_inputs`]
    /// takes them (causality input).
    pub inputs: Vec<String>,
    /// Variables read as outputs (any Real, Integer, Enumeration or Boolean variable), in
    /// the order [`Slave::get_outputs`] fills them.
    pub outputs: Vec<String>,
    /// Values set after instantiation, before initialization (applied in order, so a later
    /// assignment of the same variable wins).
    pub parameters: Vec<Assignment>,
    /// `startTime` of `fmi2SetupExperiment`.
    pub start_time: f64,
    /// `stopTime` of `fmi2SetupExperiment`, if defined.
    pub stop_time: Option<f64>,
    /// How to restart.
    pub restart: Restart,
}

/// An initialized FMU instance driven through named inputs and outputs.
pub struct FmuSlave {
    instance: Instance,
    inputs: MixedRefs,
    outputs: MixedRefs,
    setup: SlaveSetup,
    initial: Option<FmuState>,
    /// Values set after `setup.parameters` from the next restart on
    /// ([`Slave::set_restart_parameters`]).
    overrides: Vec<Assignment>,
}

impl FmuSlave {
    /// Instantiates `fmu` as `name`, applies the parameters, initializes, and (for
    /// [`Restart::RestoreState`]) saves the initial state. Errors name the variable that is
    /// unknown, a String, or not an input, a parameter assignment of one of the inputs
    /// (which [`Slave::set_inputs`] overwrites at every communication point), and the FMI
    /// call that failed.
    pub fn new(fmu: &Fmu, name: &str, setup: SlaveSetup) -> Result<Self, ImportError> {
        for input in &setup.inputs {
            let variable = fmu.variable(input)?;
            let when = if variable.causality != Causality::Input {
                "as an input (its causality is not input)"
            } else if setup.parameters.iter().any(|a| &a.name == input) {
                "by a parameter assignment: it is an input the master sets at every \
                 communication point"
            } else {
                continue;
            };
            return Err(ImportError::NotSettable {
                variable: input.clone(),
                causality: variable.causality,
                variability: variable.variability,
                when,
            });
        }
        let inputs = MixedRefs::new(fmu, &setup.inputs)?;
        let outputs = MixedRefs::new(fmu, &setup.outputs)?;
        let instance = fmu.instantiate(name, false)?;
        let mut slave = Self {
            instance,
            inputs,
            outputs,
            setup,
            initial: None,
            overrides: Vec::new(),
        };
        slave.initialize()?;
        if slave.setup.restart == Restart::RestoreState {
            slave.initial = Some(slave.instance.get_fmu_state()?);
        }
        Ok(slave)
    }

    /// Applies the parameters (the set-up's, then those set for restarts) and runs set-up
    /// and initialization.
    fn initialize(&mut self) -> Result<(), ImportError> {
        for assignment in self.setup.parameters.iter().chain(&self.overrides) {
            self.instance.apply(assignment)?;
        }
        self.instance
            .initialize(self.setup.start_time, self.setup.stop_time)
    }

    /// The instance (e.g. to read further variables).
    pub fn instance_mut(&mut self) -> &mut Instance {
        &mut self.instance
    }

    /// The set-up this slave was made with.
    pub fn setup(&self) -> &SlaveSetup {
        &self.setup
    }
}

impl Slave for FmuSlave {
    fn n_inputs(&self) -> usize {
        self.inputs.len()
    }

    fn n_outputs(&self) -> usize {
        self.outputs.len()
    }

    fn set_inputs(&mut self, u: &[f64]) -> Result<(), SlaveError> {
        Ok(self.inputs.set(&mut self.instance, u)?)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), SlaveError> {
        // The state is set back to t = start only when restarting by restoring it.
        let no_set_prior = self.setup.restart != Restart::RestoreState;
        Ok(self.instance.do_step(t, h, no_set_prior)?)
    }

    fn get_outputs(&mut self, y: &mut [f64]) -> Result<(), SlaveError> {
        Ok(self.outputs.get(&mut self.instance, y)?)
    }

    /// Only with [`Restart::ResetAndInitialize`]: a `fixed` parameter can be set only before
    /// initialization, and restoring the state saved after the first initialization would
    /// bring the old values back.
    fn set_restart_parameters(&mut self, parameters: &[(String, f64)]) -> Result<(), SlaveError> {
        if self.setup.restart == Restart::RestoreState {
            return Err(format!(
                "parameters ({}) can change between trials only when each trial restarts by \
                 fmi2Reset and initialization (restart `reset`): under FMI 2.0 a fixed \
                 parameter is set before initialization, and restoring the state saved \
                 after it brings the old values back",
                parameters
                    .iter()
                    .map(|(n, _)| n.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
            .into());
        }
        self.overrides = parameters
            .iter()
            .map(|(name, value)| Assignment {
                name: name.clone(),
                value: Value::Real(*value),
            })
            .collect();
        Ok(())
    }

    fn restart(&mut self) -> Result<(), SlaveError> {
        match &self.initial {
            Some(state) => self.instance.set_fmu_state(state)?,
            None => {
                self.instance.reset()?;
                self.initialize()?;
            }
        }
        Ok(())
    }
}

impl EndingSlave for FmuSlave {
    /// fmi2Terminate (the instance is freed when the slave is dropped).
    fn end(&mut self) -> Result<(), SlaveError> {
        Ok(self.instance.terminate()?)
    }
}
