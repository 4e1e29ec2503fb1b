//! The system's inputs: external input connectors and parameter bindings, as assignments to
//! component variables.

use super::*;

impl<'s> Builder<'s> {
    /// The system input connectors `names`, each with the component inputs it drives: each
    /// must be an input connector of the system, connected to at least one component input,
    /// all of them Real.
    pub(super) fn external_inputs(
        &self,
        names: &[String],
    ) -> Result<Vec<ExternalInput>, PlanError> {
        let system = &self.structure.system;
        let problem = |connector: &str, problem: String| PlanError::ExternalInput {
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
    pub(super) fn parameters(
        &mut self,
        external: &[String],
    ) -> Result<Vec<Vec<Assignment>>, PlanError> {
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
                return Err(PlanError::Unbound {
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
}

/// The assignment of parameter `value` to `variable` of `md`: the variable must be settable
/// before initialization, the value of a fitting type (an enumeration also takes an Integer
/// item value) and within min/max; a Real with a unit is converted to the variable's unit.
pub(super) fn assignment(
    md: &ModelDescription,
    variable: &ScalarVariable,
    value: &ParameterValue,
    units: &[&[Unit]],
    name: &str,
    source: &str,
) -> Result<Assignment, PlanError> {
    let problem = |problem: String| PlanError::Parameter {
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
