//! [`SystemPlan`]: a system structure checked against its FMUs' model descriptions, before
//! anything is instantiated — connectors against FMU variables, connections (dangling,
//! duplicate, direction, type, unit, inputs driven twice), parameter values (type, range,
//! unit), component steps, and for Gauss-Seidel the evaluation order with the algebraic-loop
//! check.

use std::collections::HashMap;
use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

use model_description::{
    Causality, Initial, ModelDescription, ScalarVariable, Variability, VariableKind, VariableType,
};

use crate::{
    Component, Connection, Connector, ConnectorKind, ConnectorRef, ConnectorType, ParameterValue,
    System, SystemStructure, Unit,
};
use fmi_import::{parse_value, Assignment, ValueType};
use graph::Graph;
use model_description::units::{conversion, variable_unit, Conversion, UnitRef};

mod connections;
mod error;
mod graph;
mod inputs;
mod order;
mod ports;

use connections::{items_text, kind_name};
use order::substeps;

pub use error::PlanError;

/// The co-simulation algorithm (cosim's `system` module documents the exact semantics).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Algorithm {
    /// Every input at t_k is set from the outputs as read at t_k before any input is set:
    /// an output that depends on its component's inputs reaches its consumers one step late.
    Jacobi,
    /// At each t_k the inputs are set and outputs read in the order of the dependency graph,
    /// so every input equals its source's output at t_k; algebraic loops are rejected.
    GaussSeidel,
}

impl Algorithm {
    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Jacobi => "jacobi",
            Self::GaussSeidel => "gauss-seidel",
        }
    }
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Algorithm {
    type Err = String;

    /// Parses `jacobi` or `gauss-seidel`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "jacobi" => Ok(Self::Jacobi),
            "gauss-seidel" => Ok(Self::GaussSeidel),
            other => Err(format!(
                "unknown algorithm `{other}` (known: jacobi, gauss-seidel)"
            )),
        }
    }
}

/// How a plan is made.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    /// The algorithm (decides whether the evaluation order and loop check are needed).
    pub algorithm: Algorithm,
    /// The system's communication step h.
    pub step: f64,
    /// Component steps `(component, h_c)` overriding the SSD's `ComponentStep` annotations;
    /// each must be h / N for a whole N.
    pub component_steps: Vec<(String, f64)>,
    /// System input connectors whose values come from outside at every communication point
    /// (`cosim run --input`), in the order of those values. They need no bound value; one
    /// bound all the same is applied before initialization.
    pub external_inputs: Vec<String>,
}

/// One component: its FMU, the values applied before initialization, its sub-steps.
#[derive(Debug, Clone, PartialEq)]
pub struct ComponentPlan {
    /// The component's name (also its instance name).
    pub name: String,
    /// Its FMU file.
    pub path: PathBuf,
    /// Parameter and start values set after instantiation, in order (each variable once,
    /// with the value of highest precedence).
    pub parameters: Vec<Assignment>,
    /// fmi2DoStep calls per communication step (h / h_c; 1 without a component step).
    pub substeps: usize,
}

/// An output variable of a component (all outputs of all components are read).
#[derive(Debug, Clone, PartialEq)]
pub struct OutputPlan {
    /// Index of the component in [`SystemPlan::components`].
    pub component: usize,
    /// The variable's name.
    pub variable: String,
    /// Its base type.
    pub value_type: ValueType,
}

/// A connection from a component output to a component input.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Index of the source in [`SystemPlan::outputs`].
    pub from: usize,
    /// Index of the target component.
    pub component: usize,
    /// The target input variable.
    pub input: String,
    /// The base type of both ends.
    pub value_type: ValueType,
    /// Unit conversion applied to Real values (`None`: passed unchanged).
    pub conversion: Option<Conversion>,
    /// The connection as written (`A.y -> B.u`), for messages.
    pub connection: String,
}

/// A system input connector whose value comes from outside at every communication point,
/// with the component inputs it is connected to.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalInput {
    /// The system connector's name.
    pub connector: String,
    /// The component inputs it drives (at least one).
    pub targets: Vec<InputTarget>,
}

/// A component input driven by an [`ExternalInput`].
#[derive(Debug, Clone, PartialEq)]
pub struct InputTarget {
    /// Index of the component.
    pub component: usize,
    /// The input variable (Real).
    pub variable: String,
    /// Conversion from the connector's unit to the variable's (`None`: passed unchanged).
    pub conversion: Option<Conversion>,
}

/// One step of the Gauss-Seidel evaluation at a communication point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Node {
    /// Read output [`SystemPlan::outputs`]`[i]`.
    Output(usize),
    /// Set the input of [`SystemPlan::links`]`[i]` from its source.
    Link(usize),
}

/// A checked system, ready to be instantiated.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemPlan {
    /// The system's name.
    pub name: String,
    /// The components, in SSD order.
    pub components: Vec<ComponentPlan>,
    /// All outputs of all components: by component, then in model-description order.
    pub outputs: Vec<OutputPlan>,
    /// The component-to-component connections.
    pub links: Vec<Link>,
    /// The external inputs, in the order of [`PlanOptions::external_inputs`].
    pub inputs: Vec<ExternalInput>,
    /// The algorithm.
    pub algorithm: Algorithm,
    /// For Gauss-Seidel, every output and link once, each after everything it depends on
    /// (empty for Jacobi).
    pub order: Vec<Node>,
    /// What was accepted but not applied (unmatched parameter names), one message each.
    pub warnings: Vec<String>,
}

impl SystemPlan {
    /// Checks `structure` against `descriptions` (one per component, in order) and plans
    /// the run. Every problem is a [`PlanError`] naming the elements concerned.
    pub fn new(
        structure: &SystemStructure,
        descriptions: &[&ModelDescription],
        options: &PlanOptions,
    ) -> Result<Self, PlanError> {
        let system = &structure.system;
        if descriptions.len() != system.components.len() {
            return Err(PlanError::Setting(format!(
                "{} model descriptions for the {} components of system '{}'",
                descriptions.len(),
                system.components.len(),
                system.name
            )));
        }
        let mut builder = Builder {
            structure,
            descriptions,
            ports: Vec::new(),
            outputs: Vec::new(),
            output_index: HashMap::new(),
            links: Vec::new(),
            values: Vec::new(),
            warnings: Vec::new(),
        };
        for (c, component) in system.components.iter().enumerate() {
            builder.add_component(c, component)?;
        }
        builder.connect()?;
        let inputs = builder.external_inputs(&options.external_inputs)?;
        let parameters = builder.parameters(&options.external_inputs)?;
        let substeps = substeps(structure, options)?;
        let order = match options.algorithm {
            Algorithm::Jacobi => Vec::new(),
            Algorithm::GaussSeidel => builder.order()?,
        };
        let components = system
            .components
            .iter()
            .zip(parameters)
            .zip(substeps)
            .map(|((c, parameters), substeps)| ComponentPlan {
                name: c.name.clone(),
                path: c.path.clone(),
                parameters,
                substeps,
            })
            .collect();
        Ok(Self {
            name: system.name.clone(),
            components,
            outputs: builder.outputs,
            links: builder.links,
            inputs,
            algorithm: options.algorithm,
            order,
            warnings: builder.warnings,
        })
    }

    /// `component.variable` of output `i`.
    pub fn output_name(&self, i: usize) -> String {
        let o = &self.outputs[i];
        format!("{}.{}", self.components[o.component].name, o.variable)
    }
}

/// A component connector resolved against its FMU variable.
struct Port<'a> {
    kind: ConnectorKind,
    variable: &'a ScalarVariable,
    /// 0-based position of the variable in `ModelVariables`.
    position: usize,
    value_type: ValueType,
    /// `Real`, `Enumeration 'FrictionModel'`, ...
    type_label: String,
    /// Enumeration items by value, for comparing enumerations.
    items: Vec<(i32, String)>,
    unit: Option<UnitRef>,
}

/// One end of a connection.
enum End<'s, 'p> {
    Component { index: usize, port: &'p Port<'s> },
    System(&'s Connector),
}

/// A system connector's value flowing into a component variable: set before
/// initialization, like a parameter binding at system level, and for an external input at
/// every communication point.
struct SystemValue<'s> {
    connector: &'s Connector,
    component: usize,
    variable: String,
    value_type: ValueType,
    /// From the connector's declared unit to the variable's.
    conversion: Option<Conversion>,
    connection: String,
}

impl SystemValue<'_> {
    /// `component.variable`, the component variable the value flows into.
    fn target(&self, system: &System) -> String {
        format!(
            "{}.{}",
            system.components[self.component].name, self.variable
        )
    }
}

struct Builder<'s> {
    structure: &'s SystemStructure,
    descriptions: &'s [&'s ModelDescription],
    /// Per component: connector name → port.
    ports: Vec<HashMap<&'s str, Port<'s>>>,
    outputs: Vec<OutputPlan>,
    /// (component, variable position) → index in `outputs`.
    output_index: HashMap<(usize, usize), usize>,
    links: Vec<Link>,
    values: Vec<SystemValue<'s>>,
    warnings: Vec<String>,
}

/// The FMI causality a connector of `kind` must have.
fn causality_of(kind: ConnectorKind) -> Causality {
    match kind {
        ConnectorKind::Input => Causality::Input,
        ConnectorKind::Output => Causality::Output,
        ConnectorKind::Parameter => Causality::Parameter,
        ConnectorKind::CalculatedParameter => Causality::CalculatedParameter,
    }
}

/// Names in a list for messages: `a, b, c` or `none`.
fn list(names: impl IntoIterator<Item = impl AsRef<str>>) -> String {
    let names: Vec<String> = names.into_iter().map(|n| n.as_ref().to_owned()).collect();
    if names.is_empty() {
        "none".to_owned()
    } else {
        names.join(", ")
    }
}
