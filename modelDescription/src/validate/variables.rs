//! Scalar variables: the causality/variability/initial table, start values, declared types and units, and alias sets.

use super::types::{check_typed_attributes, declared_type};
use crate::enums::{Causality, Variability};
use crate::error::Error;
use crate::findings::{Findings, Rule};
use crate::model::ModelDescription;
use crate::naming;
use crate::rules;
use crate::variables::{StartValue, VariableKind};
use std::collections::HashMap;

/// Every variable: name, causality/variability/initial, start, declared type, units, derivative.
pub(super) fn check_variables(md: &ModelDescription, problems: &mut Findings) {
    let mut first_by_name: HashMap<&str, usize> = HashMap::new();
    let mut independent: Option<usize> = None;
    for (position, variable) in md.model_variables.iter().enumerate() {
        let fail = |problems: &mut Findings, rule: Rule, message: String| {
            problems.add(rule, Error::variable(&variable.name, position, message));
        };
        if variable.name.is_empty() {
            fail(
                problems,
                Rule::VariableNameEmpty,
                "the name is empty".to_owned(),
            );
        } else if let Err(message) =
            naming::check_name(md.variable_naming_convention, &variable.name)
        {
            fail(problems, Rule::NamingConvention, message);
        }
        if let Some(first) = first_by_name.insert(&variable.name, position) {
            fail(
                problems,
                Rule::UniqueVariableName,
                format!("the name is already used by variable {}", first + 1),
            );
            first_by_name.insert(&variable.name, first);
        }
        if let Err(message) =
            rules::check_combination(variable.causality, variable.variability, variable.initial)
        {
            fail(problems, Rule::Combination, message);
            continue;
        }
        let not_real = variable.kind() != VariableKind::Real;
        if variable.variability == Variability::Continuous
            && not_real
            && variable.causality != Causality::Independent
        {
            fail(
                problems,
                Rule::ContinuousReal,
                format!(
                    "variability=\"continuous\" is only allowed for Real variables, this one is \
                     {} (continuous is the default when variability is omitted)",
                    variable.kind()
                ),
            );
        }
        let initial = variable.effective_initial();
        let has_start = variable.start().is_some();
        match rules::start_requirement(variable.causality, initial) {
            Some(true) if !has_start => fail(
                problems,
                Rule::StartRequired,
                match initial {
                    Some(initial) if variable.causality != Causality::Input => format!(
                        "a start value is required (causality=\"{}\", initial=\"{initial}\")",
                        variable.causality
                    ),
                    _ => format!(
                        "a start value is required (causality=\"{}\")",
                        variable.causality
                    ),
                },
            ),
            Some(false) if has_start => fail(
                problems,
                Rule::StartForbidden,
                match initial {
                    Some(initial) => format!(
                        "a start value is not allowed with initial=\"{initial}\" \
                         (causality=\"{}\", variability=\"{}\")",
                        variable.causality, variable.variability
                    ),
                    None => format!(
                        "a start value is not allowed with causality=\"{}\"",
                        variable.causality
                    ),
                },
            ),
            _ => {}
        }
        if variable.causality == Causality::Independent {
            if let Some(first) = independent {
                fail(
                    problems,
                    Rule::Independent,
                    format!(
                        "variable {} is already the independent variable; at most one is allowed",
                        first + 1
                    ),
                );
            }
            independent.get_or_insert(position);
            if variable.kind() != VariableKind::Real {
                fail(
                    problems,
                    Rule::Independent,
                    "the independent variable must be Real".to_owned(),
                );
            }
        }
        match declared_type(md, variable) {
            Err(message) => fail(problems, Rule::DeclaredType, message),
            Ok(declared) => {
                for (rule, message) in check_typed_attributes(md, variable, declared) {
                    fail(problems, rule, message);
                }
            }
        }
    }
}

/// The alias rules of the module documentation, per shared value reference.
pub(super) fn check_aliases(md: &ModelDescription, problems: &mut Findings) {
    let mut first_by_vr: HashMap<(VariableKind, u32), usize> = HashMap::new();
    let mut settable_by_vr: HashMap<(VariableKind, u32), usize> = HashMap::new();
    let mut start_by_vr: HashMap<(VariableKind, u32), (usize, StartValue)> = HashMap::new();
    for (position, variable) in md.model_variables.iter().enumerate() {
        let key = (
            variable.kind().value_reference_space(),
            variable.value_reference,
        );
        let first = *first_by_vr.entry(key).or_insert(position);
        let shared = |other: usize, why: &str| {
            let other_variable = &md.model_variables[other];
            Error::variable(
                &variable.name,
                position,
                format!(
                    "shares {} valueReference {} with '{}' (index {}), but {why}",
                    key.0,
                    variable.value_reference,
                    other_variable.name,
                    other + 1
                ),
            )
        };
        if first != position && md.model_variables[first].variability != variable.variability {
            problems.add(
                Rule::AliasVariability,
                shared(first, "aliases must have the same variability"),
            );
        }
        if matches!(variable.causality, Causality::Input | Causality::Parameter) {
            if let Some(&other) = settable_by_vr.get(&key) {
                problems.add(
                    Rule::AliasSettable,
                    shared(
                        other,
                        "both are settable (input/parameter) and an alias set has one value",
                    ),
                );
            } else {
                settable_by_vr.insert(key, position);
            }
        }
        if let Some(start) = variable.start() {
            match start_by_vr.get(&key) {
                Some((other, other_start)) if !same_start(other_start, &start) => problems.add(
                    Rule::AliasStart,
                    shared(
                        *other,
                        &format!("their start values {other_start} and {start} differ"),
                    ),
                ),
                Some(_) => {}
                None => {
                    start_by_vr.insert(key, (position, start));
                }
            }
        }
    }
}

/// Start values compare by bits for Real so that identical NaNs are equal, and Integer
/// with Enumeration by number (they share one value).
fn same_start(a: &StartValue, b: &StartValue) -> bool {
    use StartValue::{Enumeration, Integer};
    match (a, b) {
        (StartValue::Real(x), StartValue::Real(y)) => x.to_bits() == y.to_bits(),
        (Integer(x) | Enumeration(x), Integer(y) | Enumeration(y)) => x == y,
        _ => a == b,
    }
}
