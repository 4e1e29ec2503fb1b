//! [`ComponentSlave`]: one component of a system as a [`Slave`], so that the system master
//! drives an FMU instance in this process and one in a worker process
//! (`slave_host::isolate::IsolatedSlave`, `cosim run --isolate`) the same way.
//!
//! Its inputs are the component's link targets, then its external-input targets
//! ([`ComponentPorts`]); its outputs are its outputs the system reads (all but Strings).
//! Integer and Boolean values cross as `f64`, which is exact for every `i32` and for 0 and 1.

use crate::master::{EndingSlave, Slave, SlaveError};
use fmi_import::{Assignment, Fmu, ImportError, Instance, ValueType, VariableRefs};
use ssp::plan::SystemPlan;

/// The value of an input that has not been given one yet (a link whose source has not been
/// read at the first communication point): [`ComponentSlave::set_inputs`] leaves such an
/// input as the FMU has it. A NaN with a payload of its own, so a NaN an FMU computes is
/// still set (and refused by the FMU that checks its inputs).
pub const UNSET: f64 = f64::from_bits(0x7ff8_0000_0000_1717);

/// Whether `value` is [`UNSET`] (bit for bit).
pub fn is_unset(value: f64) -> bool {
    value.to_bits() == UNSET.to_bits()
}

/// The variables of one component that the system master exchanges, in the order of its
/// slave's inputs and outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct ComponentPorts {
    /// Inputs: for each link into the component (in [`SystemPlan::links`] order) its
    /// input, then for each external input's target in the component (in
    /// [`SystemPlan::inputs`] order) its variable.
    pub inputs: Vec<(String, ValueType)>,
    /// Outputs: the component's outputs in [`SystemPlan::outputs`] order, Strings left out.
    pub outputs: Vec<(String, ValueType)>,
}

impl ComponentPorts {
    /// The ports of component `c` of `plan`.
    pub fn of(plan: &SystemPlan, c: usize) -> Self {
        let links = plan
            .links
            .iter()
            .filter(|l| l.component == c)
            .map(|l| (l.input.clone(), l.value_type));
        let external = plan
            .inputs
            .iter()
            .flat_map(|i| &i.targets)
            .filter(|t| t.component == c)
            .map(|t| (t.variable.clone(), ValueType::Real));
        let outputs = plan
            .outputs
            .iter()
            .filter(|o| o.component == c && o.value_type != ValueType::String)
            .map(|o| (o.variable.clone(), o.value_type))
            .collect();
        Self {
            inputs: links.chain(external).collect(),
            outputs,
        }
    }
}

/// An initialized instance of one component of a system.
pub struct ComponentSlave {
    instance: Instance,
    inputs: Vec<VariableRefs>,
    outputs: Vec<VariableRefs>,
    parameters: Vec<Assignment>,
    start: f64,
    stop: f64,
}

impl ComponentSlave {
    /// Instantiates component `c` of `plan` from `fmu` (named as the component), applies its
    /// parameters and initializes it for [`start`, `stop`].
    pub fn new(
        plan: &SystemPlan,
        c: usize,
        fmu: &Fmu,
        start: f64,
        stop: f64,
    ) -> Result<Self, ImportError> {
        let ports = ComponentPorts::of(plan, c);
        let refs = |ports: &[(String, ValueType)]| {
            ports
                .iter()
                .map(|(name, value_type)| fmu.refs(*value_type, &[name.as_str()]))
                .collect::<Result<Vec<_>, _>>()
        };
        let component = &plan.components[c];
        let mut slave = Self {
            inputs: refs(&ports.inputs)?,
            outputs: refs(&ports.outputs)?,
            instance: fmu.instantiate(&component.name, false)?,
            parameters: component.parameters.clone(),
            start,
            stop,
        };
        slave.initialize()?;
        Ok(slave)
    }

    /// Applies the parameters and initializes the instance.
    fn initialize(&mut self) -> Result<(), ImportError> {
        for assignment in &self.parameters {
            self.instance.apply(assignment)?;
        }
        self.instance.initialize(self.start, Some(self.stop))
    }
}

impl Slave for ComponentSlave {
    fn n_inputs(&self) -> usize {
        self.inputs.len()
    }

    fn n_outputs(&self) -> usize {
        self.outputs.len()
    }

    /// Sets each input, one variable per call, except those that are [`UNSET`].
    fn set_inputs(&mut self, u: &[f64]) -> Result<(), SlaveError> {
        if u.len() != self.inputs.len() {
            return Err(format!(
                "{} input values for the {} inputs of the component",
                u.len(),
                self.inputs.len()
            )
            .into());
        }
        for (refs, &v) in self.inputs.iter().zip(u) {
            if is_unset(v) {
                continue;
            }
            match refs.value_type() {
                ValueType::Real => self.instance.set_reals(refs, &[v])?,
                // Whole numbers of 32 bits: they were read from an Integer output.
                ValueType::Integer => self.instance.set_integers(refs, &[v as i32])?,
                ValueType::Boolean => self.instance.set_booleans(refs, &[v != 0.0])?,
                ValueType::String => unreachable!("String ports are refused"),
            }
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), SlaveError> {
        Ok(self.instance.do_step(t, h, true)?)
    }

    /// Reads each output, one variable per call.
    fn get_outputs(&mut self, y: &mut [f64]) -> Result<(), SlaveError> {
        for (refs, slot) in self.outputs.iter().zip(y.iter_mut()) {
            *slot = match refs.value_type() {
                ValueType::Real => {
                    let mut v = [f64::NAN];
                    self.instance.get_reals(refs, &mut v)?;
                    v[0]
                }
                ValueType::Integer => {
                    let mut v = [0];
                    self.instance.get_integers(refs, &mut v)?;
                    f64::from(v[0])
                }
                ValueType::Boolean => {
                    let mut v = [false];
                    self.instance.get_booleans(refs, &mut v)?;
                    f64::from(u8::from(v[0]))
                }
                ValueType::String => unreachable!("String outputs are not read"),
            };
        }
        Ok(())
    }

    /// `fmi2Reset`, then the parameters and initialization again.
    fn restart(&mut self) -> Result<(), SlaveError> {
        self.instance.reset()?;
        Ok(self.initialize()?)
    }
}

impl EndingSlave for ComponentSlave {
    /// `fmi2Terminate` (the instance is freed when the slave is dropped).
    fn end(&mut self) -> Result<(), SlaveError> {
        Ok(self.instance.terminate()?)
    }
}
