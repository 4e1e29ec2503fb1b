//! [`SystemSlave`]: the instantiated system as one [`Slave`] whose inputs are its external
//! inputs ([`SystemPlan::inputs`]) and whose outputs are all (non-String) outputs of all
//! components, so that [`crate::master::simulate()`] runs it on the same communication grid,
//! with the same input CSV, as a single FMU.

use crate::master::{column_kind, Slave, SlaveError};
use fmi_import::{Fmu, ImportError, Instance, Value, ValueType, VariableRefs};
use result_files::ColumnKind;

use super::error::SystemError;
use super::plan::{Algorithm, Node, SystemPlan};

/// A system of initialized FMU instances, advanced by [`Slave::do_step`] with the plan's
/// algorithm.
pub struct SystemSlave {
    plan: SystemPlan,
    instances: Vec<Instance>,
    /// One-variable references per output and per link target.
    output_refs: Vec<VariableRefs>,
    input_refs: Vec<VariableRefs>,
    /// Per external input, one-variable references per target.
    external_refs: Vec<Vec<VariableRefs>>,
    /// The outputs' values as last read.
    values: Vec<Value>,
    /// Indices of the outputs in [`Slave::get_outputs`] (all but Strings), with the kind of
    /// their result column.
    recorded: Vec<(usize, ColumnKind)>,
    /// Whether the outputs (and for Gauss-Seidel the inputs) are up to date at `time`.
    evaluated: bool,
    time: f64,
    start: f64,
    stop: f64,
}

impl SystemSlave {
    /// Instantiates every component of `plan` from `fmus` (one per component, in order),
    /// applies its parameters and initializes it for [`start`, `stop`].
    pub fn new(plan: SystemPlan, fmus: &[Fmu], start: f64, stop: f64) -> Result<Self, SystemError> {
        if fmus.len() != plan.components.len() {
            return Err(SystemError::Setting(format!(
                "{} FMUs for the {} components of system '{}'",
                fmus.len(),
                plan.components.len(),
                plan.name
            )));
        }
        let import = |c: usize| {
            let component = &plan.components[c];
            move |source| SystemError::Import {
                component: component.name.clone(),
                path: component.path.clone(),
                source: Box::new(source),
            }
        };
        // The references of one variable of component `c`.
        let one = |c: usize, value_type, variable: &str| {
            fmus[c].refs(value_type, &[variable]).map_err(import(c))
        };
        let output_refs = plan
            .outputs
            .iter()
            .map(|o| one(o.component, o.value_type, &o.variable))
            .collect::<Result<Vec<_>, _>>()?;
        let input_refs = plan
            .links
            .iter()
            .map(|l| one(l.component, l.value_type, &l.input))
            .collect::<Result<Vec<_>, _>>()?;
        let external_refs = plan
            .inputs
            .iter()
            .map(|input| {
                input
                    .targets
                    .iter()
                    .map(|t| one(t.component, ValueType::Real, &t.variable))
                    .collect::<Result<Vec<_>, _>>()
            })
            .collect::<Result<Vec<_>, _>>()?;
        let instances = plan
            .components
            .iter()
            .enumerate()
            .map(|(c, component)| {
                fmus[c]
                    .instantiate(&component.name, false)
                    .map_err(import(c))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let recorded = (0..plan.outputs.len())
            .filter_map(|o| Some((o, column_kind(plan.outputs[o].value_type)?)))
            .collect();
        let mut slave = Self {
            values: vec![Value::Real(f64::NAN); plan.outputs.len()],
            plan,
            instances,
            output_refs,
            input_refs,
            external_refs,
            recorded,
            evaluated: false,
            time: start,
            start,
            stop,
        };
        slave.initialize()?;
        Ok(slave)
    }

    /// Applies the parameters and initializes every instance.
    fn initialize(&mut self) -> Result<(), SystemError> {
        for (c, component) in self.plan.components.iter().enumerate() {
            let instance = &mut self.instances[c];
            let failed = |source| SystemError::Import {
                component: component.name.clone(),
                path: component.path.clone(),
                source: Box::new(source),
            };
            for assignment in &component.parameters {
                instance.apply(assignment).map_err(failed)?;
            }
            instance
                .initialize(self.start, Some(self.stop))
                .map_err(failed)?;
        }
        self.time = self.start;
        self.evaluated = false;
        Ok(())
    }

    /// The plan this system runs.
    pub fn plan(&self) -> &SystemPlan {
        &self.plan
    }

    /// `component.variable` of each value [`Slave::get_outputs`] fills.
    pub fn output_names(&self) -> Vec<String> {
        self.recorded
            .iter()
            .map(|&(o, _)| self.plan.output_name(o))
            .collect()
    }

    /// How each value [`Slave::get_outputs`] fills is written in a result file (Integers and
    /// Enumerations as whole numbers, Booleans as `True`/`False`, as FMPy writes them).
    pub fn output_kinds(&self) -> Vec<ColumnKind> {
        self.recorded.iter().map(|&(_, kind)| kind).collect()
    }

    /// `fmi2Terminate` on every instance.
    pub fn terminate(&mut self) -> Result<(), SystemError> {
        for c in 0..self.instances.len() {
            let time = self.time;
            self.instances[c]
                .terminate()
                .map_err(|source| self.run_error(c, "fmi2Terminate", time, source))?;
        }
        Ok(())
    }

    fn run_error(
        &self,
        c: usize,
        operation: &'static str,
        time: f64,
        source: ImportError,
    ) -> SystemError {
        SystemError::Run {
            component: self.plan.components[c].name.clone(),
            operation,
            time,
            source: Box::new(source),
        }
    }

    /// Reads output `o` into `values`.
    fn read(&mut self, o: usize) -> Result<(), SystemError> {
        let c = self.plan.outputs[o].component;
        let (instance, refs) = (&mut self.instances[c], &self.output_refs[o]);
        let value = match refs.value_type() {
            ValueType::Real => {
                let mut v = [0.0];
                instance.get_reals(refs, &mut v).map(|()| Value::Real(v[0]))
            }
            ValueType::Integer => {
                let mut v = [0];
                instance
                    .get_integers(refs, &mut v)
                    .map(|()| Value::Integer(v[0]))
            }
            ValueType::Boolean => {
                let mut v = [false];
                instance
                    .get_booleans(refs, &mut v)
                    .map(|()| Value::Boolean(v[0]))
            }
            ValueType::String => instance
                .get_strings(refs)
                .map(|mut v| Value::String(v.remove(0))),
        };
        let time = self.time;
        self.values[o] = value.map_err(|source| self.run_error(c, "get", time, source))?;
        Ok(())
    }

    /// Sets the input of link `l` from its source's value (converted to the input's unit).
    fn write(&mut self, l: usize) -> Result<(), SystemError> {
        let link = &self.plan.links[l];
        let (instance, refs) = (&mut self.instances[link.component], &self.input_refs[l]);
        let result = match &self.values[link.from] {
            Value::Real(v) => {
                let v = link.conversion.map_or(*v, |c| c.apply(*v));
                instance.set_reals(refs, &[v])
            }
            Value::Integer(v) => instance.set_integers(refs, &[*v]),
            Value::Boolean(v) => instance.set_booleans(refs, &[*v]),
            Value::String(v) => instance.set_strings(refs, &[v.as_str()]),
        };
        let (c, time) = (link.component, self.time);
        result.map_err(|source| self.run_error(c, "set", time, source))
    }

    /// Brings the values up to date at the current communication point: Jacobi reads every
    /// output; Gauss-Seidel sets inputs and reads outputs in dependency order.
    fn evaluate(&mut self) -> Result<(), SystemError> {
        if self.evaluated {
            return Ok(());
        }
        match self.plan.algorithm {
            Algorithm::Jacobi => {
                for o in 0..self.values.len() {
                    self.read(o)?;
                }
            }
            Algorithm::GaussSeidel => {
                for i in 0..self.plan.order.len() {
                    match self.plan.order[i] {
                        Node::Output(o) => self.read(o)?,
                        Node::Link(l) => self.write(l)?,
                    }
                }
            }
        }
        self.evaluated = true;
        Ok(())
    }

    /// One communication step from `t` over `h`: inputs (Jacobi: all now, from the values
    /// read at `t`), then every component steps, in `substeps` equal parts of `h`.
    fn step(&mut self, t: f64, h: f64) -> Result<(), SystemError> {
        self.time = t;
        self.evaluate()?;
        if self.plan.algorithm == Algorithm::Jacobi {
            for l in 0..self.plan.links.len() {
                self.write(l)?;
            }
        }
        for c in 0..self.instances.len() {
            let n = self.plan.components[c].substeps;
            let sub = h / n as f64;
            for i in 0..n {
                let (t_i, h_i) = if i + 1 == n {
                    (t + i as f64 * sub, h - i as f64 * sub)
                } else {
                    (t + i as f64 * sub, sub)
                };
                self.instances[c]
                    .do_step(t_i, h_i, true)
                    .map_err(|source| self.run_error(c, "fmi2DoStep", t_i, source))?;
            }
        }
        self.time = t + h;
        self.evaluated = false;
        Ok(())
    }
}

impl Slave for SystemSlave {
    fn n_inputs(&self) -> usize {
        self.plan.inputs.len()
    }

    fn n_outputs(&self) -> usize {
        self.recorded.len()
    }

    /// Sets every component input each external input drives (converted to its unit).
    fn set_inputs(&mut self, u: &[f64]) -> Result<(), SlaveError> {
        if u.len() != self.plan.inputs.len() {
            return Err(format!(
                "system '{}' has {} external inputs, got {} values",
                self.plan.name,
                self.plan.inputs.len(),
                u.len()
            )
            .into());
        }
        for (i, &value) in u.iter().enumerate() {
            for (j, target) in self.plan.inputs[i].targets.iter().enumerate() {
                let v = target.conversion.map_or(value, |c| c.apply(value));
                let (c, time) = (target.component, self.time);
                self.instances[c]
                    .set_reals(&self.external_refs[i][j], &[v])
                    .map_err(|source| self.run_error(c, "set", time, source))?;
            }
        }
        self.evaluated = false;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), SlaveError> {
        Ok(self.step(t, h)?)
    }

    fn get_outputs(&mut self, y: &mut [f64]) -> Result<(), SlaveError> {
        self.evaluate()?;
        for (slot, &(o, _)) in y.iter_mut().zip(&self.recorded) {
            *slot = match &self.values[o] {
                Value::Real(v) => *v,
                Value::Integer(v) => f64::from(*v),
                Value::Boolean(v) => f64::from(u8::from(*v)),
                Value::String(_) => unreachable!("String outputs are not recorded"),
            };
        }
        Ok(())
    }

    /// `fmi2Reset` of every instance, then parameters and initialization again.
    fn restart(&mut self) -> Result<(), SlaveError> {
        for c in 0..self.instances.len() {
            let time = self.time;
            self.instances[c]
                .reset()
                .map_err(|source| self.run_error(c, "fmi2Reset", time, source))?;
        }
        Ok(self.initialize()?)
    }
}
