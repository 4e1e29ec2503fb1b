//! [`SystemSlave`]: the instantiated system as one [`Slave`] whose inputs are its external
//! inputs ([`SystemPlan::inputs`]) and whose outputs are all (non-String) outputs of all
//! components, so that [`crate::master::simulate()`] runs it on the same communication grid,
//! with the same input CSV, as a single FMU.
//!
//! Each component is a slave of its own ([`ComponentSlave`] in this process, or any
//! [`EndingSlave`] with the same [`ComponentPorts`], such as an isolated one in a worker
//! process): the system keeps each component's input values, sets them all before the
//! component's outputs are read or it steps when one has changed, and reads all of a
//! component's outputs at once, again only when its inputs or its state changed since.

use crate::master::{column_kind, EndingSlave, Slave, SlaveError};
use fmi_import::{Fmu, ValueType};
use result_files::ColumnKind;

use super::component::{ComponentPorts, ComponentSlave, UNSET};
use super::error::SystemError;
use ssp::plan::{Algorithm, Node, PlanError, SystemPlan};

/// One component as the system drives it: its slave, its input values, its outputs as last
/// read.
struct Unit {
    slave: Box<dyn EndingSlave>,
    inputs: Vec<f64>,
    /// Inputs changed since they were last set.
    changed: bool,
    outputs: Vec<f64>,
    /// `outputs` are what the slave gives now.
    fresh: bool,
}

/// A system of initialized components, advanced by [`Slave::do_step`] with the plan's
/// algorithm.
pub struct SystemSlave {
    plan: SystemPlan,
    units: Vec<Unit>,
    /// Per output: its component's output slot (`None` for a String, which is not read).
    output_slots: Vec<Option<usize>>,
    /// The outputs' values as last read (NaN for Strings).
    values: Vec<f64>,
    /// Per link: its input slot in the target component.
    link_slots: Vec<usize>,
    /// Per external input, per target: its input slot in the target component.
    external_slots: Vec<Vec<usize>>,
    /// Indices of the outputs in [`Slave::get_outputs`] (all but Strings), with the kind of
    /// their result column.
    recorded: Vec<(usize, ColumnKind)>,
    /// Whether the outputs (and for Gauss-Seidel the inputs) are up to date at `time`.
    evaluated: bool,
    time: f64,
}

impl SystemSlave {
    /// Instantiates every component of `plan` in this process from `fmus` (one per
    /// component, in order), applies its parameters and initializes it for [`start`,
    /// `stop`].
    pub fn new(plan: SystemPlan, fmus: &[Fmu], start: f64, stop: f64) -> Result<Self, SystemError> {
        if fmus.len() != plan.components.len() {
            return Err(SystemError::Setting(format!(
                "{} FMUs for the {} components of system '{}'",
                fmus.len(),
                plan.components.len(),
                plan.name
            )));
        }
        check_numeric_links(&plan)?;
        let components = (0..plan.components.len())
            .map(|c| {
                ComponentSlave::new(&plan, c, &fmus[c], start, stop)
                    .map(|s| Box::new(s) as Box<dyn EndingSlave>)
                    .map_err(|source| SystemError::Import {
                        component: plan.components[c].name.clone(),
                        path: plan.components[c].path.clone(),
                        source: Box::new(source),
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Self::with_components(plan, components, start)
    }

    /// The system of `plan` on `components`, initialized slaves at `start` with the
    /// [`ComponentPorts`] of their components (one per component, in order).
    pub fn with_components(
        plan: SystemPlan,
        components: Vec<Box<dyn EndingSlave>>,
        start: f64,
    ) -> Result<Self, SystemError> {
        check_numeric_links(&plan)?;
        let mut units = Vec::with_capacity(components.len());
        for (c, slave) in components.into_iter().enumerate() {
            let ports = ComponentPorts::of(&plan, c);
            if (slave.n_inputs(), slave.n_outputs()) != (ports.inputs.len(), ports.outputs.len()) {
                return Err(SystemError::Setting(format!(
                    "component '{}' has {} inputs and {} outputs, its slave {} and {}",
                    plan.components[c].name,
                    ports.inputs.len(),
                    ports.outputs.len(),
                    slave.n_inputs(),
                    slave.n_outputs()
                )));
            }
            units.push(Unit {
                inputs: vec![UNSET; ports.inputs.len()],
                changed: false,
                outputs: vec![f64::NAN; ports.outputs.len()],
                fresh: false,
                slave,
            });
        }
        if units.len() != plan.components.len() {
            return Err(SystemError::Setting(format!(
                "{} slaves for the {} components of system '{}'",
                units.len(),
                plan.components.len(),
                plan.name
            )));
        }
        // The slots in the order of ComponentPorts: links, then external targets; outputs.
        let mut next_input = vec![0usize; units.len()];
        let mut slot = |c: usize| {
            next_input[c] += 1;
            next_input[c] - 1
        };
        let link_slots = plan.links.iter().map(|l| slot(l.component)).collect();
        let external_slots = plan
            .inputs
            .iter()
            .map(|i| i.targets.iter().map(|t| slot(t.component)).collect())
            .collect();
        let mut next_output = vec![0usize; units.len()];
        let output_slots = plan
            .outputs
            .iter()
            .map(|o| {
                (o.value_type != ValueType::String).then(|| {
                    next_output[o.component] += 1;
                    next_output[o.component] - 1
                })
            })
            .collect();
        let recorded = (0..plan.outputs.len())
            .filter_map(|o| Some((o, column_kind(plan.outputs[o].value_type)?)))
            .collect();
        Ok(Self {
            values: vec![f64::NAN; plan.outputs.len()],
            plan,
            units,
            output_slots,
            link_slots,
            external_slots,
            recorded,
            evaluated: false,
            time: start,
        })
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

    /// Ends every component (`fmi2Terminate`; an isolated one's process too), all of them
    /// also when one fails; the first failure is returned.
    pub fn terminate(&mut self) -> Result<(), SystemError> {
        let mut first = None;
        for c in 0..self.units.len() {
            if let Err(source) = self.units[c].slave.end() {
                first.get_or_insert(self.run_error(c, "fmi2Terminate", self.time, source));
            }
        }
        first.map_or(Ok(()), Err)
    }

    fn run_error(
        &self,
        c: usize,
        operation: &'static str,
        time: f64,
        source: SlaveError,
    ) -> SystemError {
        SystemError::Run {
            component: self.plan.components[c].name.clone(),
            operation,
            time,
            source,
        }
    }

    /// Sets component `c`'s inputs if they changed since they were last set.
    fn flush(&mut self, c: usize) -> Result<(), SystemError> {
        let unit = &mut self.units[c];
        if !unit.changed {
            return Ok(());
        }
        unit.changed = false;
        unit.fresh = false;
        let result = unit.slave.set_inputs(&unit.inputs);
        result.map_err(|source| self.run_error(c, "set", self.time, source))
    }

    /// Reads output `o` into `values` (a String is not read).
    fn read(&mut self, o: usize) -> Result<(), SystemError> {
        let Some(slot) = self.output_slots[o] else {
            return Ok(());
        };
        let c = self.plan.outputs[o].component;
        self.flush(c)?;
        let unit = &mut self.units[c];
        if !unit.fresh {
            let result = unit.slave.get_outputs(&mut unit.outputs);
            result.map_err(|source| self.run_error(c, "get", self.time, source))?;
            self.units[c].fresh = true;
        }
        self.values[o] = self.units[c].outputs[slot];
        Ok(())
    }

    /// Gives the input of link `l` its source's value as last read (converted to the
    /// input's unit).
    fn write(&mut self, l: usize) {
        let link = &self.plan.links[l];
        let v = self.values[link.from];
        let v = match (link.value_type, link.conversion) {
            (ValueType::Real, Some(conversion)) => conversion.apply(v),
            _ => v,
        };
        let unit = &mut self.units[link.component];
        unit.inputs[self.link_slots[l]] = v;
        unit.changed = true;
    }

    /// Brings the values up to date at the current communication point: Jacobi reads every
    /// output; Gauss-Seidel sets inputs and reads outputs in dependency order.
    fn evaluate(&mut self) -> Result<(), SystemError> {
        if self.evaluated {
            return Ok(());
        }
        match self.plan.algorithm {
            Algorithm::Jacobi => {
                for o in 0..self.plan.outputs.len() {
                    self.read(o)?;
                }
            }
            Algorithm::GaussSeidel => {
                for i in 0..self.plan.order.len() {
                    match self.plan.order[i] {
                        Node::Output(o) => self.read(o)?,
                        Node::Link(l) => self.write(l),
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
                self.write(l);
            }
        }
        for c in 0..self.units.len() {
            self.flush(c)?;
            let n = self.plan.components[c].substeps;
            let sub = h / n as f64;
            for i in 0..n {
                let (t_i, h_i) = if i + 1 == n {
                    (t + i as f64 * sub, h - i as f64 * sub)
                } else {
                    (t + i as f64 * sub, sub)
                };
                let result = self.units[c].slave.do_step(t_i, h_i);
                result.map_err(|source| self.run_error(c, "fmi2DoStep", t_i, source))?;
            }
            self.units[c].fresh = false;
        }
        self.time = t + h;
        self.evaluated = false;
        Ok(())
    }
}

/// Values pass between components as numbers: a String connection between components is
/// refused, naming it (before any component is set up: [`SystemSetup`](super::SystemSetup)
/// and [`SystemSlave::new`] check it first, and a component's slave refuses String ports).
pub(super) fn check_numeric_links(plan: &SystemPlan) -> Result<(), SystemError> {
    match plan
        .links
        .iter()
        .find(|l| l.value_type == ValueType::String)
    {
        Some(link) => Err(PlanError::Unsupported {
            what: format!("String connection {}", link.connection),
            reason: "values pass between components as numbers (Real, Integer, Enumeration, \
                     Boolean); bind the String as a parameter instead"
                .into(),
        }
        .into()),
        None => Ok(()),
    }
}

impl Slave for SystemSlave {
    fn n_inputs(&self) -> usize {
        self.plan.inputs.len()
    }

    fn n_outputs(&self) -> usize {
        self.recorded.len()
    }

    /// Gives every component input each external input drives its value (converted to its
    /// unit); they are set before the component's outputs are read or it steps.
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
                let unit = &mut self.units[target.component];
                unit.inputs[self.external_slots[i][j]] = v;
                unit.changed = true;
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
            *slot = self.values[o];
        }
        Ok(())
    }

    /// Every component back to its initial state (`fmi2Reset`, parameters and
    /// initialization), its input values forgotten.
    fn restart(&mut self) -> Result<(), SlaveError> {
        for c in 0..self.units.len() {
            let unit = &mut self.units[c];
            unit.inputs.fill(UNSET);
            unit.changed = false;
            unit.fresh = false;
            let result = unit.slave.restart();
            result.map_err(|source| self.run_error(c, "fmi2Reset", self.time, source))?;
        }
        self.evaluated = false;
        Ok(())
    }
}

impl EndingSlave for SystemSlave {
    /// [`SystemSlave::terminate`].
    fn end(&mut self) -> Result<(), SlaveError> {
        Ok(self.terminate()?)
    }
}
