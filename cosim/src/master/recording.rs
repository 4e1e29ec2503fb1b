//! Which variables a plain simulation records, chosen and ordered as FMPy 0.3.32 does
//! (`fmpy.simulation._get_output_variables` and its `Recorder`), so that `cosim simulate`
//! writes the columns `fmpy simulate` writes.
//!
//! By default the outputs are recorded. An FMU without outputs records its continuous states
//! (the variables that the `derivative` attributes of the ModelStructure/Derivatives name), at
//! most five; without those, the first five variables. (FMPy's step between the two looks for
//! variables of variability "local", which no variable has, so it never applies.) A selection
//! (`--output-variables`) names any variables, locals and parameters included. The columns
//! are then ordered by base type, Real first, then Integer and Enumeration, then Boolean, each
//! in model-description order; Strings and a variable named `time` (the time column's name)
//! have no column.

use fmi_import::{Fmu, ImportError, ValueType};
use model_description::{Causality, ModelDescription, ScalarVariable};
use result_files::ColumnKind;
use std::collections::HashSet;

/// How many states or variables FMPy records at most when an FMU has no outputs.
const FALLBACK_VARIABLES: usize = 5;

/// A recorded variable: its name and how its column is written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Recorded {
    /// The variable name (the column's header).
    pub name: String,
    /// Its base type.
    pub kind: ColumnKind,
}

/// The variables FMPy records by default (see the [module docs](self)), before ordering.
fn default_selection(md: &ModelDescription) -> Vec<&ScalarVariable> {
    let outputs: Vec<&ScalarVariable> = md
        .model_variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    if !outputs.is_empty() {
        return outputs;
    }
    let states: Vec<&ScalarVariable> = md
        .model_structure
        .derivatives
        .iter()
        .filter_map(|unknown| md.variable_at(unknown.index)?.as_real()?.derivative)
        .filter_map(|state| md.variable_at(state))
        .take(FALLBACK_VARIABLES)
        .collect();
    if !states.is_empty() {
        return states;
    }
    md.model_variables.iter().take(FALLBACK_VARIABLES).collect()
}

/// How a value of base type `value_type` is written in a result column, as FMPy writes it
/// (an Enumeration is an Integer), or `None` for a String, which FMPy does not record.
pub fn column_kind(value_type: ValueType) -> Option<ColumnKind> {
    match value_type {
        ValueType::Real => Some(ColumnKind::Real),
        ValueType::Integer => Some(ColumnKind::Integer),
        ValueType::Boolean => Some(ColumnKind::Boolean),
        ValueType::String => None,
    }
}

/// The variables `cosim simulate` records, in column order: `selection` (names of any
/// variables) or else FMPy's default (see the [module docs](self)). An unknown name in
/// `selection` is an error naming it; a String or a variable named `time` is left out with
/// a warning, as FMPy leaves it out.
pub fn recorded_variables(
    fmu: &Fmu,
    selection: Option<&[String]>,
) -> Result<Vec<Recorded>, ImportError> {
    let md = fmu.model_description();
    let chosen: Vec<&ScalarVariable> = match selection {
        Some(names) => names
            .iter()
            .map(|name| fmu.variable(name))
            .collect::<Result<_, _>>()?,
        None => default_selection(md),
    };
    Ok(in_column_order(md, &chosen))
}

/// The names of the variables `cosim simulate` records by default (see
/// [`recorded_variables`]).
pub fn recorded_outputs(fmu: &Fmu) -> Vec<String> {
    let md = fmu.model_description();
    in_column_order(md, &default_selection(md))
        .into_iter()
        .map(|r| r.name)
        .collect()
}

/// The recorded columns of the `chosen` variables, ordered as FMPy orders them.
fn in_column_order(md: &ModelDescription, chosen: &[&ScalarVariable]) -> Vec<Recorded> {
    let chosen: HashSet<*const ScalarVariable> = chosen.iter().map(|v| *v as *const _).collect();
    let mut recorded: Vec<(usize, &ScalarVariable, ColumnKind)> = Vec::new();
    for (position, variable) in md.model_variables.iter().enumerate() {
        if !chosen.contains(&(variable as *const _)) {
            continue;
        }
        match column_kind(ValueType::of(variable.kind())) {
            _ if variable.name == "time" => log::warn!(
                "variable 'time' is not recorded: the time column has that name (as in FMPy)"
            ),
            None => log::warn!(
                "variable '{}' is a String and is not recorded (FMPy records no Strings)",
                variable.name
            ),
            Some(kind) => recorded.push((position, variable, kind)),
        }
    }
    let rank = |kind: ColumnKind| match kind {
        ColumnKind::Real => 0,
        ColumnKind::Integer => 1,
        ColumnKind::Boolean => 2,
    };
    recorded.sort_by_key(|&(position, _, kind)| (rank(kind), position));
    recorded
        .into_iter()
        .map(|(_, variable, kind)| Recorded {
            name: variable.name.clone(),
            kind,
        })
        .collect()
}
