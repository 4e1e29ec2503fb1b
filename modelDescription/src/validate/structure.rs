//! ModelStructure: Outputs, Derivatives and InitialUnknowns against the variables.

use crate::enums::Causality;
use crate::error::Error;
use crate::findings::{Findings, Rule};
use crate::model::ModelDescription;
use crate::structure::Unknown;
use crate::variables::ScalarVariable;
use std::collections::HashSet;

/// Range, duplicate and dependency checks of one Unknown list; returns the valid indices.
fn check_unknowns(
    md: &ModelDescription,
    list: &str,
    unknowns: &[Unknown],
    problems: &mut Findings,
) -> Vec<usize> {
    let count = md.model_variables.len();
    let in_range = |index: u32| (1..=count).contains(&(index as usize));
    let mut seen = HashSet::new();
    let mut positions = Vec::new();
    for (i, unknown) in unknowns.iter().enumerate() {
        let element = format!(
            "ModelStructure/{list}/Unknown[{}] (index {})",
            i + 1,
            unknown.index
        );
        if !in_range(unknown.index) {
            problems.add(
                Rule::UnknownIndex,
                Error::model(
                    element,
                    format!(
                        "index {} is not a variable index (1..{count})",
                        unknown.index
                    ),
                ),
            );
            continue;
        }
        if !seen.insert(unknown.index) {
            problems.add(
                Rule::UnknownDuplicate,
                Error::model(&element, "the variable is listed twice"),
            );
        }
        positions.push(unknown.index as usize - 1);
        let name = &md.model_variables[unknown.index as usize - 1].name;
        if let Some(dependencies) = &unknown.dependencies {
            for &dependency in dependencies.iter().filter(|&&d| !in_range(d)) {
                problems.add(Rule::UnknownIndex, Error::model(
                    &element,
                    format!(
                        "'{name}' lists dependency {dependency}, which is not a variable index (1..{count})"
                    ),
                ));
            }
        }
        match (&unknown.dependencies, &unknown.dependencies_kind) {
            (None, Some(_)) => problems.add(
                Rule::DependenciesKind,
                Error::model(
                    &element,
                    format!("'{name}' has dependenciesKind without dependencies"),
                ),
            ),
            (Some(deps), Some(kinds)) if deps.len() != kinds.len() => problems.add(
                Rule::DependenciesKind,
                Error::model(
                    &element,
                    format!(
                        "'{name}' has {} dependencies but {} dependenciesKind entries",
                        deps.len(),
                        kinds.len()
                    ),
                ),
            ),
            _ => {}
        }
    }
    positions
}

/// Whether the variable at `position` is a continuous state: the target of some
/// `derivative` attribute.
fn state_positions(md: &ModelDescription) -> HashSet<usize> {
    md.model_variables
        .iter()
        .filter_map(|v| v.as_real()?.derivative)
        .filter_map(|index| (index as usize).checked_sub(1))
        .collect()
}

/// Outputs, Derivatives and InitialUnknowns against the variables they must list.
pub(super) fn check_model_structure(md: &ModelDescription, problems: &mut Findings) {
    let structure = &md.model_structure;
    let outputs = check_unknowns(md, "Outputs", &structure.outputs, problems);
    let derivatives = check_unknowns(md, "Derivatives", &structure.derivatives, problems);
    let initial = check_unknowns(md, "InitialUnknowns", &structure.initial_unknowns, problems);
    let set = |positions: &[usize]| positions.iter().copied().collect::<HashSet<usize>>();
    let (output_set, derivative_set, initial_set) =
        (set(&outputs), set(&derivatives), set(&initial));
    let variable = |p: usize| &md.model_variables[p];

    for (position, v) in md.model_variables.iter().enumerate() {
        if v.causality == Causality::Output && !output_set.contains(&position) {
            problems.add(
                Rule::OutputsComplete,
                Error::variable(
                    &v.name,
                    position,
                    "has causality=\"output\" but is not listed in ModelStructure/Outputs",
                ),
            );
        }
        let is_derivative = v.as_real().is_some_and(|r| r.derivative.is_some());
        if is_derivative && !derivative_set.contains(&position) {
            problems.add(
                Rule::DerivativesComplete,
                Error::variable(
                    &v.name,
                    position,
                    "has a derivative attribute but is not listed in ModelStructure/Derivatives",
                ),
            );
        }
    }
    for &p in &outputs {
        if variable(p).causality != Causality::Output {
            problems.add(
                Rule::OutputsComplete,
                Error::variable(
                    &variable(p).name,
                    p,
                    format!(
                        "is listed in ModelStructure/Outputs but has causality=\"{}\"",
                        variable(p).causality
                    ),
                ),
            );
        }
    }
    for &p in &derivatives {
        if variable(p).as_real().and_then(|r| r.derivative).is_none() {
            problems.add(Rule::DerivativesComplete, Error::variable(
                &variable(p).name,
                p,
                "is listed in ModelStructure/Derivatives but is not a Real with a derivative attribute",
            ));
        }
    }

    let states = state_positions(md);
    let calculated = |v: &ScalarVariable| {
        matches!(
            v.effective_initial(),
            Some(crate::enums::Initial::Approx | crate::enums::Initial::Calculated)
        )
    };
    let required = |position: usize| {
        let v = variable(position);
        (v.causality == Causality::Output && calculated(v))
            || v.causality == Causality::CalculatedParameter
            || ((states.contains(&position) || derivative_set.contains(&position)) && calculated(v))
    };
    for &p in initial.iter().filter(|&&p| !required(p)) {
        let v = variable(p);
        problems.add(
            Rule::InitialUnknownsOnly,
            Error::variable(
                &v.name,
                p,
                format!(
                    "is listed in ModelStructure/InitialUnknowns but is not an initial unknown \
                 (causality=\"{}\", variability=\"{}\", initial=\"{}\"; only outputs, states and \
                 derivatives with initial approx/calculated and calculated parameters are)",
                    v.causality,
                    v.variability,
                    v.effective_initial().map_or("", |i| i.as_str())
                ),
            ),
        );
    }
    for (position, v) in md.model_variables.iter().enumerate() {
        let required = required(position);
        if required && !initial_set.contains(&position) {
            problems.add(Rule::InitialUnknownsComplete, Error::variable(
                &v.name,
                position,
                format!(
                    "must be listed in ModelStructure/InitialUnknowns (causality=\"{}\", initial=\"{}\")",
                    v.causality,
                    v.effective_initial().map_or("", |i| i.as_str())
                ),
            ));
        }
    }
}
