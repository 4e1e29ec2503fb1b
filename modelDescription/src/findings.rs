//! What validation finds, by rule, and which findings make an FMU impossible or unsafe to
//! simulate ([`Severity::Refuse`]) rather than merely non-conforming ([`Severity::Warn`]).
//!
//! An importer is judged by the FMUs people have, and tools export many that break a rule of
//! FMI 2.0 without harm to a simulation: an output missing from
//! ModelStructure/InitialUnknowns, a start value with `initial="calculated"`, aliases of
//! different variability. [`ModelDescription::read`] accepts those with warnings;
//! [`ModelDescription::parse`] (what this project writes and its strict mode) refuses any
//! finding. Each rule's [`Rule::severity`] says why it is what it is.
//!
//! [`ModelDescription::read`]: crate::ModelDescription::read
//! [`ModelDescription::parse`]: crate::ModelDescription::parse

use crate::error::Error;
use std::fmt;

/// Whether a finding stops a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    /// Non-conforming, but a simulation is still well defined: warn and run.
    Warn,
    /// A simulation would be impossible, ambiguous or unsafe: refuse the FMU.
    Refuse,
}

impl Severity {
    /// `warning` or `error`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Warn => "warning",
            Self::Refuse => "error",
        }
    }
}

macro_rules! rules {
    ($($(#[$doc:meta])* $name:ident = $id:literal, $section:literal, $severity:ident;)*) => {
        /// A rule of FMI 2.0 (or of its XSD) that a model description can break.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum Rule {
            $($(#[$doc])* $name,)*
        }

        impl Rule {
            /// Every rule, in the order validation checks them.
            pub const ALL: &'static [Rule] = &[$(Rule::$name,)*];

            /// A short stable name (`initial-unknowns-complete`).
            pub fn id(self) -> &'static str {
                match self { $(Self::$name => $id,)* }
            }

            /// Where FMI 2.0.x states the rule (`2.2.8`, `XSD`).
            pub fn section(self) -> &'static str {
                match self { $(Self::$name => $section,)* }
            }

            /// Whether breaking it refuses the FMU (see each rule's documentation for why).
            pub fn severity(self) -> Severity {
                match self { $(Self::$name => Severity::$severity,)* }
            }
        }
    };
}

rules! {
    /// fmiVersion 2.0. Refused: another version has another C API.
    FmiVersion = "fmi-version", "2.2.1", Refuse;
    /// At least one ScalarVariable (XSD). Warned: a model with time only still runs.
    HasVariables = "has-variables", "XSD", Warn;
    /// ModelExchange or CoSimulation present. Refused: there is no interface to run.
    HasInterface = "has-interface", "2.2.1", Refuse;
    /// modelIdentifier a C identifier. Refused: it names the binary's file
    /// (`binaries/<platform>/<id>.so`), so a `/` or `..` would load a file outside binaries/.
    ModelIdentifier = "model-identifier", "2.2.1", Refuse;
    /// DefaultExperiment startTime < stopTime, tolerance and stepSize positive. Warned: the
    /// master checks the settings it uses and a user can override them.
    DefaultExperiment = "default-experiment", "2.2.5", Warn;
    /// Unique LogCategories names. Warned: only log filtering is affected.
    UniqueCategory = "unique-category", "2.2.4", Warn;
    /// Unique Unit names. Refused: unit conversions between connected variables would be
    /// ambiguous, and a wrong factor silently scales a signal.
    UniqueUnit = "unique-unit", "2.2.2", Refuse;
    /// Unique DisplayUnit names within a unit. Warned: display only.
    UniqueDisplayUnit = "unique-display-unit", "2.2.2", Warn;
    /// Unique SimpleType names. Refused: a declaredType would be ambiguous, and with it the
    /// bounds, unit and enumeration items of its variables.
    UniqueType = "unique-type", "2.2.3", Refuse;
    /// An Enumeration has Items (XSD). Warned: its variables then take values by number.
    EnumerationItems = "enumeration-items", "XSD", Warn;
    /// Unique item names within an Enumeration. Refused: a value given by item name would
    /// be ambiguous.
    UniqueItemName = "unique-item-name", "2.2.3", Refuse;
    /// Unique item values within an Enumeration. Warned: a value shows under two names, but
    /// every name still has one value.
    UniqueItemValue = "unique-item-value", "2.2.3", Warn;
    /// min <= max (types and variables). Warned: the master then rejects values it is given
    /// outside the bounds, which is the FMU's declaration.
    Bounds = "min-max", "2.2.3", Warn;
    /// A non-empty variable name. Warned: such a variable cannot be named on a command line,
    /// but the simulation is unaffected.
    VariableNameEmpty = "variable-name-empty", "2.2.7", Warn;
    /// Names follow variableNamingConvention. Warned: names are only looked up as written.
    NamingConvention = "naming-convention", "2.2.9", Warn;
    /// Unique variable names. Refused: names address variables (parameters, inputs,
    /// recorded columns, SSP connections), and a duplicate makes them ambiguous.
    UniqueVariableName = "unique-variable-name", "2.2.7", Refuse;
    /// A combination of causality, variability and initial of the table in 2.2.7. Warned:
    /// when a variable may be set follows from the attributes as written.
    Combination = "causality-variability-initial", "2.2.7", Warn;
    /// variability="continuous" only for Reals. Warned: the value is read and set by its
    /// type either way (old exporters omit variability on Integers).
    ContinuousReal = "continuous-real", "2.2.7", Warn;
    /// A start value where required (inputs, initial exact or approx). Warned: the FMU
    /// starts from its own value; an input is set by the master anyway.
    StartRequired = "start-required", "2.2.7", Warn;
    /// No start value with initial="calculated" or on the independent variable. Warned:
    /// the FMU calculates the value and the start is ignored.
    StartForbidden = "start-forbidden", "2.2.7", Warn;
    /// At most one independent variable, of type Real. Warned: the master keeps its own time.
    Independent = "independent-variable", "2.2.7", Warn;
    /// declaredType names a SimpleType of the variable's type. Warned: the variable keeps
    /// its own attributes, without inherited bounds or unit.
    DeclaredType = "declared-type", "2.2.3", Warn;
    /// start within [min, max]. Warned: the FMU's own start is its business.
    StartRange = "start-in-range", "2.2.7", Warn;
    /// unit and displayUnit defined in UnitDefinitions. Warned: an undefined unit converts
    /// to nothing, which the system checks report where units meet.
    UnitDefined = "unit-defined", "2.2.2", Warn;
    /// derivative names another Real variable. Warned: a Co-Simulation master does not use
    /// it.
    Derivative = "derivative", "2.2.7", Warn;
    /// An Enumeration start is one of its items' values. Warned: the FMU's own start.
    EnumerationStart = "enumeration-start", "2.2.7", Warn;
    /// Aliases (shared value reference) have one variability. Warned: FMI 2.0 does not
    /// require it (the standard's discussion moved the rule to FMI 3.0), and a shared value
    /// is read the same way whatever each alias declares.
    AliasVariability = "alias-variability", "2.2.7", Warn;
    /// At most one settable (input or parameter) member per alias set. Warned: setting one
    /// sets the other, which only matters to a user who sets both.
    AliasSettable = "alias-settable", "2.2.7", Warn;
    /// Aliases give equal start values. Warned: the FMU starts from one of them.
    AliasStart = "alias-start", "2.2.7", Warn;
    /// ModelStructure Unknown indices and dependencies name variables. Refused: the
    /// dependency graph of a system (direct feedthrough, loops) is built from them.
    UnknownIndex = "unknown-index", "2.2.8", Refuse;
    /// No variable listed twice in one ModelStructure list. Warned: a repeat adds nothing.
    UnknownDuplicate = "unknown-duplicate", "2.2.8", Warn;
    /// dependenciesKind as long as dependencies. Warned: only the dependencies are used.
    DependenciesKind = "dependencies-kind", "2.2.8", Warn;
    /// Outputs lists exactly the outputs. Warned: an output that is not listed is taken to
    /// depend on every input, which is the safe assumption.
    OutputsComplete = "outputs-complete", "2.2.8", Warn;
    /// Derivatives lists exactly the derivatives. Warned: a Co-Simulation master does not
    /// use it.
    DerivativesComplete = "derivatives-complete", "2.2.8", Warn;
    /// InitialUnknowns lists only initial unknowns. Warned: an extra entry is not used.
    InitialUnknownsOnly = "initial-unknowns-only", "2.2.8", Warn;
    /// InitialUnknowns lists every output, state and derivative with initial approx or
    /// calculated and every calculated parameter. Warned: a master that does not iterate
    /// the initialization (as this one) does not need the list.
    InitialUnknownsComplete = "initial-unknowns-complete", "2.2.8", Warn;
}

/// One rule broken at one place.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    /// The rule.
    pub rule: Rule,
    /// Where and how it is broken (names the variable or element).
    pub error: Error,
}

impl Finding {
    /// Whether it refuses the FMU.
    pub fn severity(&self) -> Severity {
        self.rule.severity()
    }
}

impl fmt::Display for Finding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} [rule {}, FMI 2.0 {}]",
            self.error,
            self.rule.id(),
            self.rule.section()
        )
    }
}

/// The findings of one validation, in document order.
#[derive(Debug, Default)]
pub(crate) struct Findings(pub(crate) Vec<Finding>);

impl Findings {
    /// Records that `rule` is broken as `error` says.
    pub(crate) fn add(&mut self, rule: Rule, error: Error) {
        self.0.push(Finding { rule, error });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rule_ids_are_unique_and_the_refusals_are_the_unsafe_ones() {
        let mut ids: Vec<&str> = Rule::ALL.iter().map(|r| r.id()).collect();
        ids.sort_unstable();
        let before = ids.len();
        ids.dedup();
        assert_eq!(ids.len(), before, "duplicate rule ids");
        let refused: Vec<&str> = Rule::ALL
            .iter()
            .filter(|r| r.severity() == Severity::Refuse)
            .map(|r| r.id())
            .collect();
        assert_eq!(
            refused,
            [
                "fmi-version",
                "has-interface",
                "model-identifier",
                "unique-unit",
                "unique-type",
                "unique-item-name",
                "unique-variable-name",
                "unknown-index"
            ]
        );
        // The two rules third-party FMUs break most (issue 18) only warn.
        assert_eq!(Rule::InitialUnknownsComplete.severity(), Severity::Warn);
        assert_eq!(Rule::AliasVariability.severity(), Severity::Warn);
    }
}
