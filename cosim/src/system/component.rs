//! [`ComponentSlave`]: one component of a system as a [`Slave`], so that the system master
//! drives an FMU instance in this process and one in a worker process
//! (`slave_host::isolate::IsolatedSlave`, `cosim run --isolate`) the same way.
//!
//! Its inputs are the component's link targets, then its external-input targets
//! ([`ComponentPorts`]); its outputs are its outputs the system reads (all but Strings).
//! Integer and Boolean values cross as `f64`, which is exact for every `i32` and for 0 and 1.

use crate::master::{EndingSlave, MixedRefs, Slave, SlaveError};
use fmi_import::{Assignment, Fmu, ImportError, Instance, ValueType};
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
    /// One per input: each is set on its own, so that an [`UNSET`] one can be left out.
    inputs: Vec<MixedRefs>,
    outputs: MixedRefs,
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
        let names = |ports: Vec<(String, ValueType)>| ports.into_iter().map(|(name, _)| name);
        let inputs = names(ports.inputs)
            .map(|name| MixedRefs::new(fmu, &[name]))
            .collect::<Result<_, _>>()?;
        let outputs: Vec<String> = names(ports.outputs).collect();
        let component = &plan.components[c];
        let mut slave = Self {
            inputs,
            outputs: MixedRefs::new(fmu, &outputs)?,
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
        for (refs, &v) in self.inputs.iter_mut().zip(u) {
            if !is_unset(v) {
                refs.set(&mut self.instance, &[v])?;
            }
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), SlaveError> {
        Ok(self.instance.do_step(t, h, true)?)
    }

    fn get_outputs(&mut self, y: &mut [f64]) -> Result<(), SlaveError> {
        Ok(self.outputs.get(&mut self.instance, y)?)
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
