//! Semantic validation of a model description against the FMI 2.0 rules that the XSD
//! cannot express.
//!
//! Aliases: FMI 2.0 (section 2.2.7, `valueReference`) lets variables of the same base type
//! (Real, Integer/Enumeration, Boolean, String) share a value reference; they are then
//! aliases with identical values. This crate reports an alias set as a finding naming both
//! variables when (a) its members differ in variability, (b) more than one member is
//! settable by the importer (causality `input` or `parameter`), because two separately
//! settable variables cannot share one value, or (c) the start values given by the members
//! differ. All three only warn when an importer reads ([`crate::Rule`]).

use crate::enums::{Causality, Variability};
use crate::error::Error;
use crate::findings::{Finding, Findings, Rule, Severity};
use crate::model::{ModelDescription, SimpleTypeKind, Unit, FMI_VERSION};
use crate::naming;
use crate::rules;
use crate::structure::Unknown;
use crate::variables::{ScalarVariable, StartValue, VariableKind, VariableType};
use std::cmp::Ordering;
use std::collections::{HashMap, HashSet};

/// `a <= b`, false when either is NaN.
fn at_most<T: PartialOrd>(a: &T, b: &T) -> bool {
    matches!(a.partial_cmp(b), Some(Ordering::Less | Ordering::Equal))
}

impl ModelDescription {
    /// Checks the FMI 2.0 rules and returns the first violation.
    ///
    /// Rules: fmiVersion 2.0; at least one variable; at least one of ModelExchange/CoSimulation with a
    /// modelIdentifier usable as a C identifier; unique unit, type, category and variable
    /// names; enumeration types with unique item names and values; min <= max everywhere;
    /// the causality/variability/initial table of FMI 2.0 section 2.2.7; start required for
    /// inputs and initial exact/approx, forbidden for initial calculated and the independent
    /// variable; start within [min, max] (including min/max inherited from the declared
    /// type); enumeration starts that are item values; declaredType existing and of the
    /// variable's base type; units and display units defined (when UnitDefinitions is
    /// present); derivative indices naming another Real variable; at most one independent
    /// variable, of type Real; the alias rules in the module documentation; ModelStructure
    /// Outputs listing exactly the outputs, Derivatives exactly the variables with a
    /// derivative attribute's targets, InitialUnknowns holding no knowns and every required
    /// unknown; Unknown indices and dependencies within range, no duplicates, and
    /// dependenciesKind matching dependencies in length; DefaultExperiment with
    /// startTime < stopTime and positive tolerance and stepSize.
    pub fn validate(&self) -> Result<(), Error> {
        match self.problems().into_iter().next() {
            Some(problem) => Err(problem),
            None => Ok(()),
        }
    }

    /// All rule violations (see [`Self::validate`]), in document order.
    pub fn problems(&self) -> Vec<Error> {
        self.findings().into_iter().map(|f| f.error).collect()
    }

    /// The first finding that refuses the model (see [`Severity::Refuse`]), else all the
    /// findings, which only warn.
    pub fn check_refusals(&self) -> Result<Vec<Finding>, Error> {
        let findings = self.findings();
        match findings.iter().find(|f| f.severity() == Severity::Refuse) {
            Some(refusal) => Err(refusal.error.clone()),
            None => Ok(findings),
        }
    }

    /// Every rule violation (see [`Self::validate`]) with the rule it breaks, in document
    /// order.
    pub fn findings(&self) -> Vec<Finding> {
        let mut problems = Findings::default();
        check_root(self, &mut problems);
        check_units(&self.unit_definitions, &mut problems);
        check_type_definitions(self, &mut problems);
        check_variables(self, &mut problems);
        check_aliases(self, &mut problems);
        check_model_structure(self, &mut problems);
        problems.0
    }
}

/// Reports every name that occurs more than once in `names` as `element[...]: duplicate`.
fn check_unique<'a>(
    rule: Rule,
    element: &str,
    names: impl Iterator<Item = &'a str>,
    problems: &mut Findings,
) {
    let mut seen = HashSet::new();
    for name in names {
        if !seen.insert(name) {
            problems.add(
                rule,
                Error::model(
                    format!("{element} '{name}'"),
                    "the name is defined more than once",
                ),
            );
        }
    }
}

fn is_c_identifier(text: &str) -> bool {
    let mut chars = text.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn check_root(md: &ModelDescription, problems: &mut Findings) {
    if md.fmi_version != FMI_VERSION {
        problems.add(
            Rule::FmiVersion,
            Error::model(
                "fmiModelDescription",
                crate::read::version_message(&md.fmi_version),
            ),
        );
    }
    if md.model_variables.is_empty() {
        problems.add(
            Rule::HasVariables,
            Error::model(
                "ModelVariables",
                "there is no ScalarVariable; the XSD requires at least one",
            ),
        );
    }
    if md.model_exchange.is_none() && md.co_simulation.is_none() {
        problems.add(Rule::HasInterface, Error::model(
            "fmiModelDescription",
            "neither ModelExchange nor CoSimulation is present; an FMU must support at least one",
        ));
    }
    let identifiers = [
        (
            "ModelExchange",
            md.model_exchange.as_ref().map(|me| &me.model_identifier),
        ),
        (
            "CoSimulation",
            md.co_simulation.as_ref().map(|cs| &cs.model_identifier),
        ),
    ];
    for (element, identifier) in identifiers {
        if let Some(identifier) = identifier.filter(|id| !is_c_identifier(id)) {
            problems.add(
                Rule::ModelIdentifier,
                Error::model(
                    element,
                    format!(
                        "modelIdentifier \"{identifier}\" is not a valid C identifier \
                     (letters, digits and '_', not starting with a digit)"
                    ),
                ),
            );
        }
    }
    if let Some(experiment) = &md.default_experiment {
        if let (Some(start), Some(stop)) = (experiment.start_time, experiment.stop_time) {
            if start.partial_cmp(&stop) != Some(Ordering::Less) {
                problems.add(
                    Rule::DefaultExperiment,
                    Error::model(
                        "DefaultExperiment",
                        format!("startTime {start} is not before stopTime {stop}"),
                    ),
                );
            }
        }
        for (attribute, value) in [
            ("tolerance", experiment.tolerance),
            ("stepSize", experiment.step_size),
        ] {
            if let Some(value) = value.filter(|v| !(v.is_finite() && *v > 0.0)) {
                problems.add(
                    Rule::DefaultExperiment,
                    Error::model(
                        "DefaultExperiment",
                        format!("{attribute} {value} is not a positive finite number"),
                    ),
                );
            }
        }
    }
    check_unique(
        Rule::UniqueCategory,
        "LogCategories/Category",
        md.log_categories.iter().map(|c| c.name.as_str()),
        problems,
    );
}

fn check_units(units: &[Unit], problems: &mut Findings) {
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

fn check_type_definitions(md: &ModelDescription, problems: &mut Findings) {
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
fn declared_type<'a>(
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
fn check_typed_attributes(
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

fn check_variables(md: &ModelDescription, problems: &mut Findings) {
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

fn check_aliases(md: &ModelDescription, problems: &mut Findings) {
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

fn check_model_structure(md: &ModelDescription, problems: &mut Findings) {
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
