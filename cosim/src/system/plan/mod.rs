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

use super::error::SystemError;
use super::graph::Graph;
use super::units::{conversion, variable_unit, Conversion, UnitRef};
use crate::importer::{parse_value, Assignment, ValueType};
use crate::ssp::{
    Component, Connection, Connector, ConnectorKind, ConnectorRef, ConnectorType, ParameterValue,
    System, SystemStructure, Unit,
};

/// The co-simulation algorithm (see the [module docs](super) for the exact semantics).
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
    /// the run. Every problem is a [`SystemError`] naming the elements concerned.
    pub fn new(
        structure: &SystemStructure,
        descriptions: &[&ModelDescription],
        options: &PlanOptions,
    ) -> Result<Self, SystemError> {
        let system = &structure.system;
        if descriptions.len() != system.components.len() {
            return Err(SystemError::Setting(format!(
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

impl<'s> Builder<'s> {
    fn md(&self, c: usize) -> &'s ModelDescription {
        self.descriptions[c]
    }

    fn component(&self, c: usize) -> &'s Component {
        &self.structure.system.components[c]
    }

    fn unit_ref(name: &str, scopes: &[&[Unit]]) -> UnitRef {
        UnitRef {
            name: name.to_owned(),
            base: scopes
                .iter()
                .flat_map(|s| s.iter())
                .find(|u| u.name == name)
                .map(|u| u.base.clone()),
        }
    }

    /// Resolves the component's connectors and lists its outputs.
    fn add_component(&mut self, c: usize, component: &'s Component) -> Result<(), SystemError> {
        let md = self.md(c);
        let mut ports = HashMap::new();
        for connector in &component.connectors {
            ports.insert(connector.name.as_str(), self.port(c, connector)?);
        }
        for (position, v) in md.model_variables.iter().enumerate() {
            if v.causality == Causality::Output {
                self.output_index.insert((c, position), self.outputs.len());
                self.outputs.push(OutputPlan {
                    component: c,
                    variable: v.name.clone(),
                    value_type: ValueType::of(v.kind()),
                });
            }
        }
        self.ports.push(ports);
        Ok(())
    }

    fn port(&self, c: usize, connector: &'s Connector) -> Result<Port<'s>, SystemError> {
        let md = self.md(c);
        let component = self.component(c);
        let problem = |problem: String| SystemError::Connector {
            component: component.name.clone(),
            connector: connector.name.clone(),
            problem,
        };
        let Some(position) = md
            .model_variables
            .iter()
            .position(|v| v.name == connector.name)
        else {
            let inputs = md.inputs().map(|v| &v.name);
            let outputs = md.outputs().map(|v| &v.name);
            return Err(SystemError::Dangling {
                what: format!(
                    "connector '{}' of component '{}'",
                    connector.name, component.name
                ),
                problem: format!(
                    "FMU '{}' ({}) has no variable '{}' (inputs: {}; outputs: {})",
                    md.model_name,
                    component.path.display(),
                    connector.name,
                    list(inputs),
                    list(outputs)
                ),
            });
        };
        let variable = &md.model_variables[position];
        if variable.causality != causality_of(connector.kind) {
            return Err(problem(format!(
                "the connector's kind is {} but the FMU variable's causality is {}",
                connector.kind, variable.causality
            )));
        }
        let (type_label, items) = match &variable.ty {
            VariableType::Enumeration(e) => {
                let mut items: Vec<(i32, String)> = md
                    .enumeration_type(&e.declared_type)
                    .map(|t| t.items.iter().map(|i| (i.value, i.name.clone())).collect())
                    .unwrap_or_default();
                items.sort();
                (format!("Enumeration '{}'", e.declared_type), items)
            }
            other => (kind_name(other.kind()).to_owned(), Vec::new()),
        };
        let unit = variable_unit(md, variable);
        if let Some(declared) = &connector.ty {
            let fits = matches!(
                (declared, variable.kind()),
                (ConnectorType::Real { .. }, VariableKind::Real)
                    | (ConnectorType::Integer, VariableKind::Integer)
                    | (ConnectorType::Boolean, VariableKind::Boolean)
                    | (ConnectorType::String, VariableKind::String)
                    | (ConnectorType::Enumeration { .. }, VariableKind::Enumeration)
            );
            if !fits {
                return Err(problem(format!(
                    "declared as ssc:{} but the FMU variable is {type_label}",
                    declared.name()
                )));
            }
            if let ConnectorType::Enumeration { name } = declared {
                let Some(defined) = self.structure.enumerations.iter().find(|e| &e.name == name)
                else {
                    return Err(problem(format!(
                        "declared as Enumeration '{name}', which the SSD's Enumerations do not define"
                    )));
                };
                let mut declared_items: Vec<(i32, String)> =
                    defined.items.iter().map(|(n, v)| (*v, n.clone())).collect();
                declared_items.sort();
                if declared_items != items {
                    return Err(problem(format!(
                        "Enumeration '{name}' of the SSD has items {} but the FMU variable's {type_label} has {}",
                        items_text(&declared_items),
                        items_text(&items)
                    )));
                }
            }
            if let (ConnectorType::Real { unit: Some(name) }, Some(actual)) = (declared, &unit) {
                let declared_unit = Self::unit_ref(name, &[&self.structure.units]);
                match conversion(&declared_unit, actual) {
                    Ok(None) => {}
                    Ok(Some(_)) | Err(_) => {
                        return Err(problem(format!(
                            "declared with unit '{name}' but the FMU variable's unit is '{}'",
                            actual.name
                        )))
                    }
                }
            }
        }
        let unit = unit.or_else(|| match &connector.ty {
            Some(ConnectorType::Real { unit: Some(name) }) => {
                Some(Self::unit_ref(name, &[&self.structure.units]))
            }
            _ => None,
        });
        Ok(Port {
            kind: connector.kind,
            variable,
            position,
            value_type: ValueType::of(variable.kind()),
            type_label,
            items,
            unit,
        })
    }

    /// Resolves one end of `connection` (`label` for messages).
    fn end(&self, r: &ConnectorRef, label: &str) -> Result<End<'s, '_>, SystemError> {
        let system = &self.structure.system;
        let dangling = |problem: String| SystemError::Dangling {
            what: format!("connection {label}"),
            problem,
        };
        match &r.element {
            None => system
                .connectors
                .iter()
                .find(|c| c.name == r.connector)
                .map(End::System)
                .ok_or_else(|| {
                    dangling(format!(
                        "system '{}' has no connector '{}' (its connectors: {})",
                        system.name,
                        r.connector,
                        list(system.connectors.iter().map(|c| &c.name))
                    ))
                }),
            Some(element) => {
                let Some(index) = system.components.iter().position(|c| &c.name == element) else {
                    return Err(dangling(format!(
                        "system '{}' has no element '{element}' (its elements: {})",
                        system.name,
                        list(system.components.iter().map(|c| &c.name))
                    )));
                };
                let component = &system.components[index];
                match self.ports[index].get(r.connector.as_str()) {
                    Some(port) => Ok(End::Component { index, port }),
                    None => {
                        let hint = if self.md(index).variable(&r.connector).is_some() {
                            format!(
                                "; the FMU has a variable '{}': declare it in the component's Connectors",
                                r.connector
                            )
                        } else {
                            String::new()
                        };
                        Err(dangling(format!(
                            "component '{element}' has no connector '{}' (its connectors: {}){hint}",
                            r.connector,
                            list(component.connectors.iter().map(|c| &c.name))
                        )))
                    }
                }
            }
        }
    }

    /// Checks every connection and turns it into a link or a system value.
    fn connect(&mut self) -> Result<(), SystemError> {
        let structure = self.structure;
        let mut seen: HashMap<(String, String), String> = HashMap::new();
        let mut driven: HashMap<String, String> = HashMap::new();
        for connection in &structure.system.connections {
            let label = connection.to_string();
            let start = self.end(&connection.start, &label)?;
            let end = self.end(&connection.end, &label)?;
            let Classified {
                flow,
                source,
                target,
            } = self.classify(connection, &label, start, end)?;
            if let Some(first) =
                seen.insert((source.to_string(), target.to_string()), label.clone())
            {
                return Err(SystemError::Duplicate {
                    connection: label,
                    first,
                });
            }
            if let Some(first) = driven.insert(target.to_string(), label.clone()) {
                return Err(SystemError::DrivenTwice {
                    input: target.to_string(),
                    first,
                    second: label,
                });
            }
            match flow {
                Flow::Link(link) => self.links.push(link),
                Flow::Value(value) => self.values.push(value),
                Flow::PassThrough => {}
            }
        }
        Ok(())
    }

    /// The data flow of one connection, with its kinds, type and unit checked.
    fn classify(
        &self,
        connection: &Connection,
        label: &str,
        start: End<'s, '_>,
        end: End<'s, '_>,
    ) -> Result<Classified<'s>, SystemError> {
        let direction = |problem: String| SystemError::Direction {
            connection: label.to_owned(),
            problem,
        };
        match (start, end) {
            (End::Component { index: a, port: pa }, End::Component { index: b, port: pb }) => {
                let (from, pf, to, pt, swapped) = match (pa.kind, pb.kind) {
                    (ConnectorKind::Output, ConnectorKind::Input) => (a, pa, b, pb, false),
                    (ConnectorKind::Input, ConnectorKind::Output) => (b, pb, a, pa, true),
                    (ConnectorKind::CalculatedParameter, ConnectorKind::Parameter)
                    | (ConnectorKind::Parameter, ConnectorKind::CalculatedParameter) => {
                        return Err(SystemError::Unsupported {
                            what: format!("connection {label}"),
                            reason: "parameter connections between components \
                                     (calculatedParameter -> parameter) are not implemented"
                                .to_owned(),
                        })
                    }
                    (ka, kb) => {
                        return Err(direction(format!(
                            "{} is {ka} and {} is {kb}; a connection between components must join an output to an input",
                            connection.start, connection.end
                        )))
                    }
                };
                let (from_ref, to_ref) = if swapped {
                    (&connection.end, &connection.start)
                } else {
                    (&connection.start, &connection.end)
                };
                check_type(label, from_ref, pf, to_ref, pt)?;
                let unit = match (&pf.unit, &pt.unit) {
                    (Some(u), Some(v)) => {
                        conversion(u, v).map_err(|problem| SystemError::Unit {
                            connection: label.to_owned(),
                            problem: format!("{from_ref} has unit {problem} with {to_ref}"),
                        })?
                    }
                    _ => None,
                };
                Ok(Classified {
                    flow: Flow::Link(Link {
                        from: self.output_index[&(from, pf.position)],
                        component: to,
                        input: pt.variable.name.clone(),
                        value_type: pt.value_type,
                        conversion: unit.filter(|_| !connection.suppress_unit_conversion),
                        connection: label.to_owned(),
                    }),
                    source: from_ref.clone(),
                    target: to_ref.clone(),
                })
            }
            (End::System(s), End::Component { index, port })
            | (End::Component { index, port }, End::System(s)) => {
                let comp_ref = ConnectorRef {
                    element: Some(self.component(index).name.clone()),
                    connector: port.variable.name.clone(),
                };
                if s.kind != port.kind {
                    return Err(direction(format!(
                        "system connector '{}' is {} but {comp_ref} is {}; a connection between \
                         the system and a component joins connectors of the same kind",
                        s.name, s.kind, port.kind
                    )));
                }
                let conversion = self
                    .check_system_type(label, s, &comp_ref, port)?
                    .filter(|_| !connection.suppress_unit_conversion);
                let system_ref = ConnectorRef {
                    element: None,
                    connector: s.name.clone(),
                };
                match s.kind {
                    ConnectorKind::Output => Ok(Classified {
                        flow: Flow::PassThrough,
                        source: comp_ref,
                        target: system_ref,
                    }),
                    ConnectorKind::Input | ConnectorKind::Parameter => Ok(Classified {
                        flow: Flow::Value(SystemValue {
                            connector: s,
                            component: index,
                            variable: port.variable.name.clone(),
                            value_type: port.value_type,
                            conversion,
                            connection: label.to_owned(),
                        }),
                        source: system_ref,
                        target: comp_ref,
                    }),
                    ConnectorKind::CalculatedParameter => Err(SystemError::Unsupported {
                        what: format!("connection {label}"),
                        reason: "calculated parameters are not passed between components and \
                                 the system"
                            .to_owned(),
                    }),
                }
            }
            (End::System(_), End::System(_)) => Err(SystemError::Unsupported {
                what: format!("connection {label}"),
                reason: "connections between two connectors of the system itself are not \
                         implemented"
                    .to_owned(),
            }),
        }
    }

    /// A system connector's declared type (if any) against a component port; the conversion
    /// from the connector's unit to the port's, if both have one.
    fn check_system_type(
        &self,
        label: &str,
        s: &Connector,
        comp_ref: &ConnectorRef,
        port: &Port,
    ) -> Result<Option<Conversion>, SystemError> {
        let Some(ty) = &s.ty else {
            return Ok(None);
        };
        let fits = match (ty, port.value_type) {
            (ConnectorType::Enumeration { .. }, _) => {
                port.variable.kind() == VariableKind::Enumeration
            }
            (ConnectorType::Integer, _) => port.variable.kind() == VariableKind::Integer,
            (ConnectorType::Real { .. }, ValueType::Real)
            | (ConnectorType::Boolean, ValueType::Boolean)
            | (ConnectorType::String, ValueType::String) => true,
            _ => false,
        };
        if !fits {
            return Err(SystemError::Type {
                connection: label.to_owned(),
                from: format!("system connector '{}'", s.name),
                from_type: ty.name().to_owned(),
                to: comp_ref.to_string(),
                to_type: port.type_label.clone(),
            });
        }
        let (ConnectorType::Real { unit: Some(name) }, Some(actual)) = (ty, &port.unit) else {
            return Ok(None);
        };
        let declared = Self::unit_ref(name, &[&self.structure.units]);
        conversion(&declared, actual).map_err(|problem| SystemError::Unit {
            connection: label.to_owned(),
            problem: format!(
                "system connector '{}' has unit {problem} with {comp_ref}",
                s.name
            ),
        })
    }

    /// The system input connectors `names`, each with the component inputs it drives: each
    /// must be an input connector of the system, connected to at least one component input,
    /// all of them Real.
    fn external_inputs(&self, names: &[String]) -> Result<Vec<ExternalInput>, SystemError> {
        let system = &self.structure.system;
        let problem = |connector: &str, problem: String| SystemError::ExternalInput {
            connector: connector.to_owned(),
            system: system.name.clone(),
            problem,
        };
        let inputs = || {
            system
                .connectors
                .iter()
                .filter(|c| c.kind == ConnectorKind::Input)
                .map(|c| &c.name)
        };
        let mut planned: Vec<ExternalInput> = Vec::new();
        for name in names {
            if planned.iter().any(|p| &p.connector == name) {
                return Err(problem(name, "given twice".to_owned()));
            }
            let Some(connector) = system.connectors.iter().find(|c| &c.name == name) else {
                return Err(problem(
                    name,
                    format!(
                        "the system has no such connector (its input connectors: {})",
                        list(inputs())
                    ),
                ));
            };
            if connector.kind != ConnectorKind::Input {
                return Err(problem(
                    name,
                    format!(
                        "the connector is {}, not input; only input connectors take a value \
                         at every communication point (its input connectors: {})",
                        connector.kind,
                        list(inputs())
                    ),
                ));
            }
            let mut targets = Vec::new();
            for value in self.values.iter().filter(|v| v.connector.name == *name) {
                let variable = value.target(system);
                if value.value_type != ValueType::Real {
                    return Err(problem(
                        name,
                        format!(
                            "it drives {variable} by connection {}, which is not a Real; \
                             external inputs are Real",
                            value.connection
                        ),
                    ));
                }
                targets.push(InputTarget {
                    component: value.component,
                    variable: value.variable.clone(),
                    conversion: value.conversion,
                });
            }
            if targets.is_empty() {
                return Err(problem(
                    name,
                    "the connector is connected to no component input, so its values would \
                     have no effect"
                        .to_owned(),
                ));
            }
            planned.push(ExternalInput {
                connector: name.clone(),
                targets,
            });
        }
        Ok(planned)
    }

    /// The values set before initialization, per component: component bindings in order,
    /// then system bindings (higher in the hierarchy takes precedence, SSP 1.0), then the
    /// values of system connectors connected to component variables.
    fn parameters(&mut self, external: &[String]) -> Result<Vec<Vec<Assignment>>, SystemError> {
        let structure = self.structure;
        let system = &structure.system;
        let mut assignments: Vec<Vec<Assignment>> = vec![Vec::new(); system.components.len()];
        let set = |list: &mut Vec<Assignment>, a: Assignment| match list
            .iter_mut()
            .find(|x| x.name == a.name)
        {
            Some(existing) => *existing = a,
            None => list.push(a),
        };
        for (c, component) in system.components.iter().enumerate() {
            for binding in &component.bindings {
                for p in &binding.set.parameters {
                    let name = format!("{}{}", binding.prefix, p.name);
                    let source =
                        format!("{} bound to component '{}'", binding.source, component.name);
                    match self.md(c).variable(&name) {
                        Some(v) => {
                            let units: [&[Unit]; 2] = [&binding.set.units, &structure.units];
                            let a = assignment(self.md(c), v, &p.value, &units, &name, &source)?;
                            set(&mut assignments[c], a);
                        }
                        None => self.warnings.push(format!(
                            "parameter '{name}' from {source} matches no variable of FMU '{}' and is ignored (as SSP 1.0 specifies)",
                            self.md(c).model_name
                        )),
                    }
                }
            }
        }
        let mut connector_values: HashMap<&str, (&ParameterValue, Vec<&[Unit]>, String)> =
            HashMap::new();
        for binding in &system.bindings {
            let source = format!("{} bound to system '{}'", binding.source, system.name);
            for p in &binding.set.parameters {
                let name = format!("{}{}", binding.prefix, p.name);
                let units: Vec<&[Unit]> = vec![&binding.set.units, &structure.units];
                if let Some(connector) = system.connectors.iter().find(|c| c.name == name) {
                    connector_values.insert(&connector.name, (&p.value, units, source.clone()));
                    continue;
                }
                let target = system
                    .components
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| {
                        name.len() > c.name.len() + 1
                            && name.starts_with(&c.name)
                            && name.as_bytes()[c.name.len()] == b'.'
                    })
                    .max_by_key(|(_, c)| c.name.len());
                match target.map(|(c, comp)| (c, &name[comp.name.len() + 1..])) {
                    Some((c, variable)) => match self.md(c).variable(variable) {
                        Some(v) => {
                            let a = assignment(self.md(c), v, &p.value, &units, &name, &source)?;
                            set(&mut assignments[c], a);
                        }
                        None => self.warnings.push(format!(
                            "parameter '{name}' from {source} matches no variable of component '{}' and is ignored (as SSP 1.0 specifies)",
                            system.components[c].name
                        )),
                    },
                    None => self.warnings.push(format!(
                        "parameter '{name}' from {source} matches neither a connector of the system nor COMPONENT.VARIABLE and is ignored (as SSP 1.0 specifies)"
                    )),
                }
            }
        }
        for value in &self.values {
            let name = value.connector.name.as_str();
            let is_external = external.iter().any(|e| e == name);
            let Some((parameter, units, source)) = connector_values.get(name) else {
                if is_external {
                    continue;
                }
                let or_input = if value.connector.kind == ConnectorKind::Input {
                    " or its values at every communication point as an external input \
                     (`cosim run --input`)"
                } else {
                    ""
                };
                return Err(SystemError::Unbound {
                    connector: value.connector.name.clone(),
                    kind: value.connector.kind,
                    system: system.name.clone(),
                    feeds: format!(
                        "{} by connection {}",
                        value.target(system),
                        value.connection
                    ),
                    hint: or_input,
                });
            };
            // A value without its own unit is in the unit the connector declares.
            let declared_unit = match &value.connector.ty {
                Some(ConnectorType::Real { unit }) => unit.clone(),
                _ => None,
            };
            let parameter = match parameter {
                ParameterValue::Real { value, unit: None } if declared_unit.is_some() => {
                    ParameterValue::Real {
                        value: *value,
                        unit: declared_unit,
                    }
                }
                other => (*other).clone(),
            };
            let md = self.md(value.component);
            let variable = md.variable(&value.variable).expect("resolved port");
            let full = value.target(system);
            let warning = format!(
                "system connector '{name}' has a value from {source} and is an external input: \
                 the value applies during initialization, the input's from the start time on"
            );
            if is_external && !self.warnings.contains(&warning) {
                self.warnings.push(warning);
            }
            let source = format!("system connector '{}' ({source})", value.connector.name);
            let a = assignment(md, variable, &parameter, units, &full, &source)?;
            set(&mut assignments[value.component], a);
        }
        Ok(assignments)
    }

    /// The Gauss-Seidel evaluation order: nodes are the outputs (`0..n`) and the links
    /// (`n..`); a link follows its source output, and an output follows every link into an
    /// input it depends on (ModelStructure/Outputs: no `dependencies` attribute means all
    /// inputs, an empty one none).
    fn order(&self) -> Result<Vec<Node>, SystemError> {
        let n = self.outputs.len();
        let mut graph = Graph::new(n + self.links.len());
        for (l, link) in self.links.iter().enumerate() {
            graph.add_edge(link.from, n + l);
            let md = self.md(link.component);
            let input_index = md.variable_index(&link.input).expect("resolved input");
            for (o, output) in self.outputs.iter().enumerate() {
                if output.component != link.component {
                    continue;
                }
                let index = md.variable_index(&output.variable).expect("listed output");
                let unknown = md.model_structure.outputs.iter().find(|u| u.index == index);
                let depends = match unknown.and_then(|u| u.dependencies.as_ref()) {
                    Some(dependencies) => dependencies.contains(&input_index),
                    None => true,
                };
                if depends {
                    graph.add_edge(n + l, o);
                }
            }
        }
        let node = |i: usize| {
            if i < n {
                Node::Output(i)
            } else {
                Node::Link(i - n)
            }
        };
        match graph.topological_order() {
            Ok(order) => Ok(order.into_iter().map(node).collect()),
            Err(cycle) => Err(SystemError::AlgebraicLoop {
                cycle: cycle
                    .into_iter()
                    .map(|i| match node(i) {
                        Node::Output(o) => {
                            let out = &self.outputs[o];
                            format!("{}.{}", self.component(out.component).name, out.variable)
                        }
                        Node::Link(l) => {
                            let link = &self.links[l];
                            format!("{}.{}", self.component(link.component).name, link.input)
                        }
                    })
                    .collect(),
            }),
        }
    }
}

/// What a connection does.
enum Flow<'s> {
    /// Component output → component input, every communication point.
    Link(Link),
    /// A system connector's value into a component variable, before initialization.
    Value(SystemValue<'s>),
    /// A component output exposed as an output of the system (nothing to do: all component
    /// outputs are recorded).
    PassThrough,
}

/// A classified connection: what it does, and the ends data flows from and into.
struct Classified<'s> {
    flow: Flow<'s>,
    source: ConnectorRef,
    target: ConnectorRef,
}

fn kind_name(kind: VariableKind) -> &'static str {
    match kind {
        VariableKind::Real => "Real",
        VariableKind::Integer => "Integer",
        VariableKind::Boolean => "Boolean",
        VariableKind::String => "String",
        VariableKind::Enumeration => "Enumeration",
    }
}

fn items_text(items: &[(i32, String)]) -> String {
    list(items.iter().map(|(v, n)| format!("{n}={v}")))
}

/// Both ends of a component-to-component connection have the same type (enumerations: the
/// same items).
fn check_type(
    label: &str,
    from_ref: &ConnectorRef,
    from: &Port,
    to_ref: &ConnectorRef,
    to: &Port,
) -> Result<(), SystemError> {
    let same = from.variable.kind() == to.variable.kind() && from.items == to.items;
    if same {
        Ok(())
    } else {
        Err(SystemError::Type {
            connection: label.to_owned(),
            from: from_ref.to_string(),
            from_type: from.type_label.clone(),
            to: to_ref.to_string(),
            to_type: to.type_label.clone(),
        })
    }
}

/// The assignment of parameter `value` to `variable` of `md`: the variable must be settable
/// before initialization, the value of a fitting type (an enumeration also takes an Integer
/// item value) and within min/max; a Real with a unit is converted to the variable's unit.
fn assignment(
    md: &ModelDescription,
    variable: &ScalarVariable,
    value: &ParameterValue,
    units: &[&[Unit]],
    name: &str,
    source: &str,
) -> Result<Assignment, SystemError> {
    let problem = |problem: String| SystemError::Parameter {
        parameter: name.to_owned(),
        source_name: source.to_owned(),
        problem,
    };
    let initial = variable.effective_initial();
    let settable = variable.causality == Causality::Input
        || (variable.variability != Variability::Constant
            && matches!(initial, Some(Initial::Exact | Initial::Approx)));
    if !settable {
        return Err(problem(format!(
            "variable '{}' ({}, {} variability) cannot be set before initialization, where \
             SSP applies parameter values (it needs variability other than constant and \
             initial exact or approx)",
            variable.name, variable.causality, variable.variability
        )));
    }
    let kind = variable.kind();
    let text = match (value, kind) {
        (ParameterValue::Real { value, unit }, VariableKind::Real) => {
            let converted = match (unit, variable_unit(md, variable)) {
                (Some(unit), Some(target)) => {
                    let from = Builder::unit_ref(unit, units);
                    match conversion(&from, &target)
                        .map_err(|e| problem(format!("unit mismatch: {e}")))?
                    {
                        Some(c) => c.apply(*value),
                        None => *value,
                    }
                }
                _ => *value,
            };
            format!("{converted:?}")
        }
        (ParameterValue::Integer(v), VariableKind::Integer | VariableKind::Enumeration) => {
            v.to_string()
        }
        (ParameterValue::Boolean(v), VariableKind::Boolean) => v.to_string(),
        (ParameterValue::String(v), VariableKind::String)
        | (ParameterValue::Enumeration(v), VariableKind::Enumeration) => v.clone(),
        (value, kind) => {
            return Err(problem(format!(
                "type mismatch: an ssv:{} value for the {} variable '{}'",
                value.type_name(),
                kind_name(kind),
                variable.name
            )))
        }
    };
    let value = parse_value(md, variable, &text).map_err(|e| problem(e.to_string()))?;
    Ok(Assignment {
        name: variable.name.clone(),
        value,
    })
}

/// The sub-steps of each component: h / h_c for its step h_c (an option, else its
/// `ComponentStep` annotation), which must be a whole number.
fn substeps(structure: &SystemStructure, options: &PlanOptions) -> Result<Vec<usize>, SystemError> {
    let components = &structure.system.components;
    for (name, _) in &options.component_steps {
        if !components.iter().any(|c| &c.name == name) {
            return Err(SystemError::ComponentStep {
                component: name.clone(),
                problem: format!(
                    "no such component in system '{}' (components: {})",
                    structure.system.name,
                    list(components.iter().map(|c| &c.name))
                ),
            });
        }
    }
    components
        .iter()
        .map(|c| {
            let chosen = options
                .component_steps
                .iter()
                .rev()
                .find(|(name, _)| *name == c.name)
                .map(|(_, h)| *h)
                .or(c.step_size);
            let Some(h_c) = chosen else {
                return Ok(1);
            };
            let problem = |problem: String| SystemError::ComponentStep {
                component: c.name.clone(),
                problem,
            };
            let h = options.step;
            if !(h_c.is_finite() && h_c > 0.0) {
                return Err(problem(format!("its step {h_c} is not a positive number")));
            }
            if h_c > h * (1.0 + 1e-9) {
                return Err(problem(format!(
                    "its step {h_c} is larger than the system step {h}"
                )));
            }
            let ratio = h / h_c;
            let n = ratio.round();
            if (n * h_c - h).abs() > 1e-9 * h {
                return Err(problem(format!(
                    "its step {h_c} does not divide the system step {h} (ratio {ratio}); it must be h/N for a whole N"
                )));
            }
            Ok(n as usize)
        })
        .collect()
}
