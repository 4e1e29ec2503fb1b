//! Units, type definitions and the attributes a variable takes from its declared type.

use super::{at_most, check_unique};
use crate::error::Error;
use crate::findings::{Findings, Rule};
use crate::model::{ModelDescription, SimpleTypeKind, Unit};
use crate::variables::{ScalarVariable, VariableKind, VariableType};
use std::collections::HashSet;

/// Unique unit and display-unit names.
pub(super) fn check_units(units: &[Unit], problems: &mut Findings) {
    check_unique(
        Rule::UniqueUnit,
        "UnitDefinitions/Unit",
        units.iter().map(|u| u.name.as_str()),
        problems,
    );
    for unit in units {
        check_unique(
            Rule::UniqueDisplayUnit,
            &format!("Unit '{}' DisplayUnit", unit.name),
            unit.display_units.iter().map(|d| d.name.as_str()),
            problems,
        );
    }
}

/// `min <= max` for a pair of optional bounds, with the error text naming them.
fn bounds_error<T: PartialOrd + std::fmt::Display>(
    min: Option<T>,
    max: Option<T>,
) -> Option<String> {
    match (min, max) {
        (Some(min), Some(max)) if !at_most(&min, &max) => {
            Some(format!("min {min} is greater than max {max}"))
        }
        _ => None,
    }
}

/// Unique type names, enumeration items, min <= max, and units of each SimpleType.
pub(super) fn check_type_definitions(md: &ModelDescription, problems: &mut Findings) {
    check_unique(
        Rule::UniqueType,
        "TypeDefinitions/SimpleType",
        md.type_definitions.iter().map(|t| t.name.as_str()),
        problems,
    );
    for simple_type in &md.type_definitions {
        let element = format!("SimpleType '{}'", simple_type.name);
        let bounds = match &simple_type.ty {
            SimpleTypeKind::Real(real) => {
                if let Some(message) =
                    check_unit_reference(md, real.unit.as_deref(), real.display_unit.as_deref())
                {
                    problems.add(Rule::UnitDefined, Error::model(&element, message));
                }
                bounds_error(real.min, real.max)
            }
            SimpleTypeKind::Integer(integer) => bounds_error(integer.min, integer.max),
            SimpleTypeKind::Enumeration(enumeration) => {
                if enumeration.items.is_empty() {
                    problems.add(
                        Rule::EnumerationItems,
                        Error::model(&element, "Enumeration has no Item"),
                    );
                }
                check_unique(
                    Rule::UniqueItemName,
                    &format!("{element} Item"),
                    enumeration.items.iter().map(|i| i.name.as_str()),
                    problems,
                );
                let mut values = HashSet::new();
                for item in &enumeration.items {
                    if !values.insert(item.value) {
                        problems.add(
                            Rule::UniqueItemValue,
                            Error::model(
                                format!("{element} Item '{}'", item.name),
                                format!("value {} is used by an earlier item", item.value),
                            ),
                        );
                    }
                }
                None
            }
            SimpleTypeKind::Boolean | SimpleTypeKind::String => None,
        };
        if let Some(message) = bounds {
            problems.add(Rule::Bounds, Error::model(element, message));
        }
    }
}

/// Checks that `unit` is defined (when UnitDefinitions is present) and that `display_unit`
/// is one of its display units.
fn check_unit_reference(
    md: &ModelDescription,
    unit: Option<&str>,
    display_unit: Option<&str>,
) -> Option<String> {
    if md.unit_definitions.is_empty() {
        return None;
    }
    let unit_name = unit?;
    let Some(unit) = md.unit(unit_name) else {
        return Some(format!(
            "unit \"{unit_name}\" is not defined in UnitDefinitions"
        ));
    };
    let display = display_unit?;
    if unit.display_units.iter().any(|d| d.name == display) {
        None
    } else {
        Some(format!(
            "displayUnit \"{display}\" is not a DisplayUnit of unit \"{unit_name}\""
        ))
    }
}

/// Checks a numeric start against [min, max].
fn range_error<T: PartialOrd + std::fmt::Display>(
    start: Option<T>,
    min: Option<T>,
    max: Option<T>,
) -> Option<String> {
    let start = start?;
    let below = min.as_ref().is_some_and(|min| !at_most(min, &start));
    let above = max.as_ref().is_some_and(|max| !at_most(&start, max));
    if below || above {
        let show = |b: Option<T>| b.map_or_else(|| "-".to_owned(), |b| b.to_string());
        Some(format!(
            "start {start} is outside [min, max] = [{}, {}]",
            show(min),
            show(max)
        ))
    } else {
        None
    }
}

/// The declared type's kind must match the variable's; returns the type element if found.
pub(super) fn declared_type<'a>(
    md: &'a ModelDescription,
    variable: &ScalarVariable,
) -> Result<Option<&'a SimpleTypeKind>, String> {
    let Some(name) = variable.ty.declared_type() else {
        return Ok(None);
    };
    let simple_type = md
        .simple_type(name)
        .ok_or_else(|| format!("declaredType \"{name}\" is not defined in TypeDefinitions"))?;
    let kind = match simple_type.ty {
        SimpleTypeKind::Real(_) => VariableKind::Real,
        SimpleTypeKind::Integer(_) => VariableKind::Integer,
        SimpleTypeKind::Boolean => VariableKind::Boolean,
        SimpleTypeKind::String => VariableKind::String,
        SimpleTypeKind::Enumeration(_) => VariableKind::Enumeration,
    };
    if kind != variable.kind() {
        return Err(format!(
            "declaredType \"{name}\" is of type {kind} but the variable is {}",
            variable.kind()
        ));
    }
    Ok(Some(&simple_type.ty))
}

/// Type-specific checks: bounds (own or inherited), start in range, units, derivative; each
/// message with the rule it reports.
pub(super) fn check_typed_attributes(
    md: &ModelDescription,
    variable: &ScalarVariable,
    declared: Option<&SimpleTypeKind>,
) -> Vec<(Rule, String)> {
    let mut messages = Vec::new();
    match (&variable.ty, declared) {
        (VariableType::Real(real), declared) => {
            let base = match declared {
                Some(SimpleTypeKind::Real(t)) => Some(t),
                _ => None,
            };
            let min = real.min.or(base.and_then(|t| t.min));
            let max = real.max.or(base.and_then(|t| t.max));
            messages.extend(bounds_error(min, max).map(|m| (Rule::Bounds, m)));
            messages.extend(range_error(real.start, min, max).map(|m| (Rule::StartRange, m)));
            let unit = real
                .unit
                .as_deref()
                .or(base.and_then(|t| t.unit.as_deref()));
            let display = real
                .display_unit
                .as_deref()
                .or(base.and_then(|t| t.display_unit.as_deref()));
            messages
                .extend(check_unit_reference(md, unit, display).map(|m| (Rule::UnitDefined, m)));
            if let Some(index) = real.derivative {
                match md.variable_at(index) {
                    None => messages.push((
                        Rule::Derivative,
                        format!(
                            "derivative=\"{index}\" is not a variable index (1..{})",
                            md.model_variables.len()
                        ),
                    )),
                    Some(state) if state.kind() != VariableKind::Real => messages.push((
                        Rule::Derivative,
                        format!(
                            "derivative=\"{index}\" names '{}', which is not a Real variable",
                            state.name
                        ),
                    )),
                    Some(state) if std::ptr::eq(state, variable) => messages.push((
                        Rule::Derivative,
                        format!("derivative=\"{index}\" names the variable itself"),
                    )),
                    Some(_) => {}
                }
            }
        }
        (VariableType::Integer(integer), declared) => {
            let base = match declared {
                Some(SimpleTypeKind::Integer(t)) => Some(t),
                _ => None,
            };
            let min = integer.min.or(base.and_then(|t| t.min));
            let max = integer.max.or(base.and_then(|t| t.max));
            messages.extend(bounds_error(min, max).map(|m| (Rule::Bounds, m)));
            messages.extend(range_error(integer.start, min, max).map(|m| (Rule::StartRange, m)));
        }
        (VariableType::Enumeration(enumeration), declared) => {
            messages
                .extend(bounds_error(enumeration.min, enumeration.max).map(|m| (Rule::Bounds, m)));
            messages.extend(
                range_error(enumeration.start, enumeration.min, enumeration.max)
                    .map(|m| (Rule::StartRange, m)),
            );
            if let (Some(SimpleTypeKind::Enumeration(items)), Some(start)) =
                (declared, enumeration.start)
            {
                if items.item_by_value(start).is_none() {
                    let values: Vec<String> =
                        items.items.iter().map(|i| i.value.to_string()).collect();
                    messages.push((
                        Rule::EnumerationStart,
                        format!(
                            "start {start} is not an item value of \"{}\" (values: {})",
                            enumeration.declared_type,
                            values.join(", ")
                        ),
                    ));
                }
            }
        }
        (VariableType::Boolean(_) | VariableType::String(_), _) => {}
    }
    messages
}
