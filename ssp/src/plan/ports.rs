//! The ends of connections: each component's model description and the variable behind
//! each of its connectors, with its unit.

use super::*;

impl<'s> Builder<'s> {
    pub(super) fn md(&self, c: usize) -> &'s ModelDescription {
        self.descriptions[c]
    }

    pub(super) fn component(&self, c: usize) -> &'s Component {
        &self.structure.system.components[c]
    }

    pub(super) fn unit_ref(name: &str, scopes: &[&[Unit]]) -> UnitRef {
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
    pub(super) fn add_component(
        &mut self,
        c: usize,
        component: &'s Component,
    ) -> Result<(), PlanError> {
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

    fn port(&self, c: usize, connector: &'s Connector) -> Result<Port<'s>, PlanError> {
        let md = self.md(c);
        let component = self.component(c);
        let problem = |problem: String| PlanError::Connector {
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
            return Err(PlanError::Dangling {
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
    pub(super) fn end(&self, r: &ConnectorRef, label: &str) -> Result<End<'s, '_>, PlanError> {
        let system = &self.structure.system;
        let dangling = |problem: String| PlanError::Dangling {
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
}
