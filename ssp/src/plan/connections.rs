//! Connections: what each one does (a link, a system value, a pass-through), checked for
//! causality, type and unit.

use super::*;

impl<'s> Builder<'s> {
    /// Checks every connection and turns it into a link or a system value.
    pub(super) fn connect(&mut self) -> Result<(), PlanError> {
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
                return Err(PlanError::Duplicate {
                    connection: label,
                    first,
                });
            }
            if let Some(first) = driven.insert(target.to_string(), label.clone()) {
                return Err(PlanError::DrivenTwice {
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
    ) -> Result<Classified<'s>, PlanError> {
        let direction = |problem: String| PlanError::Direction {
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
                        return Err(PlanError::Unsupported {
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
                    (Some(u), Some(v)) => conversion(u, v).map_err(|problem| PlanError::Unit {
                        connection: label.to_owned(),
                        problem: format!("{from_ref} has unit {problem} with {to_ref}"),
                    })?,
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
                    ConnectorKind::CalculatedParameter => Err(PlanError::Unsupported {
                        what: format!("connection {label}"),
                        reason: "calculated parameters are not passed between components and \
                                 the system"
                            .to_owned(),
                    }),
                }
            }
            (End::System(_), End::System(_)) => Err(PlanError::Unsupported {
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
    ) -> Result<Option<Conversion>, PlanError> {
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
            return Err(PlanError::Type {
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
        conversion(&declared, actual).map_err(|problem| PlanError::Unit {
            connection: label.to_owned(),
            problem: format!(
                "system connector '{}' has unit {problem} with {comp_ref}",
                s.name
            ),
        })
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

pub(super) fn kind_name(kind: VariableKind) -> &'static str {
    match kind {
        VariableKind::Real => "Real",
        VariableKind::Integer => "Integer",
        VariableKind::Boolean => "Boolean",
        VariableKind::String => "String",
        VariableKind::Enumeration => "Enumeration",
    }
}

pub(super) fn items_text(items: &[(i32, String)]) -> String {
    list(items.iter().map(|(v, n)| format!("{n}={v}")))
}

/// Both ends of a component-to-component connection have the same type (enumerations: the
/// same items).
pub(super) fn check_type(
    label: &str,
    from_ref: &ConnectorRef,
    from: &Port,
    to_ref: &ConnectorRef,
    to: &Port,
) -> Result<(), PlanError> {
    let same = from.variable.kind() == to.variable.kind() && from.items == to.items;
    if same {
        Ok(())
    } else {
        Err(PlanError::Type {
            connection: label.to_owned(),
            from: from_ref.to_string(),
            from_type: from.type_label.clone(),
            to: to_ref.to_string(),
            to_type: to.type_label.clone(),
        })
    }
}
