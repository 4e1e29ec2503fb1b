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

use crate::error::Error;
use crate::findings::{Finding, Findings, Rule, Severity};
use crate::model::{ModelDescription, FMI_VERSION};
use std::cmp::Ordering;
use std::collections::HashSet;

mod structure;
mod types;
mod variables;

use structure::check_model_structure;
use types::{check_type_definitions, check_units};
use variables::{check_aliases, check_variables};

/// `a <= b`, false when either is NaN.
pub(super) fn at_most<T: PartialOrd>(a: &T, b: &T) -> bool {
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
pub(super) fn check_unique<'a>(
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

pub(super) fn is_c_identifier(text: &str) -> bool {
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
