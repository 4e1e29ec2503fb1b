//! Variable lookup for the importer: by name and by value reference, the rules of when a
//! variable may be set, typed values, and `NAME=VALUE` assignments.

use std::collections::HashMap;
use std::fmt;

use model_description::{
    Causality, Initial, ModelDescription, ScalarVariable, SimpleTypeKind, Variability,
    VariableKind, VariableType,
};

use super::error::{ImportError, Result};

/// The FMI 2.0 base type of a get/set call. Enumerations are accessed as [`ValueType::Integer`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ValueType {
    /// `fmi2Real` (`fmi2GetReal`/`fmi2SetReal`).
    Real,
    /// `fmi2Integer`, also used for enumerations.
    Integer,
    /// `fmi2Boolean`.
    Boolean,
    /// `fmi2String`.
    String,
}

impl ValueType {
    /// The access type of a variable type: Enumeration maps to Integer.
    pub fn of(kind: VariableKind) -> Self {
        match kind {
            VariableKind::Real => Self::Real,
            VariableKind::Integer | VariableKind::Enumeration => Self::Integer,
            VariableKind::Boolean => Self::Boolean,
            VariableKind::String => Self::String,
        }
    }

    /// The variable type of this base type (Integer for enumerations).
    pub(crate) fn kind(self) -> VariableKind {
        match self {
            Self::Real => VariableKind::Real,
            Self::Integer => VariableKind::Integer,
            Self::Boolean => VariableKind::Boolean,
            Self::String => VariableKind::String,
        }
    }
}

/// A typed value of a variable (enumeration values are [`Value::Integer`] item values).
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A Real value.
    Real(f64),
    /// An Integer or Enumeration value.
    Integer(i32),
    /// A Boolean value.
    Boolean(bool),
    /// A String value.
    String(String),
}

impl Value {
    /// The base type of the value.
    pub fn value_type(&self) -> ValueType {
        match self {
            Self::Real(_) => ValueType::Real,
            Self::Integer(_) => ValueType::Integer,
            Self::Boolean(_) => ValueType::Boolean,
            Self::String(_) => ValueType::String,
        }
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Real(v) => write!(f, "{v}"),
            Self::Integer(v) => write!(f, "{v}"),
            Self::Boolean(v) => write!(f, "{v}"),
            Self::String(v) => f.write_str(v),
        }
    }
}

/// The phases of the FMI 2.0 CS state machine that decide which variables may be set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SetPhase {
    /// After `fmi2Instantiate` (or `fmi2Reset`), before `fmi2EnterInitializationMode`.
    Instantiated,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    Initialization,
    /// Step mode (`stepComplete`).
    Stepping,
}

impl SetPhase {
    fn describe(self) -> &'static str {
        match self {
            Self::Instantiated => "before initialization",
            Self::Initialization => "in initialization mode",
            Self::Stepping => "after initialization",
        }
    }
}

/// When a variable may be set (FMI 2.0 section 4.2.4, the conditions of `fmi2SetXXX`):
/// before initialization if not constant and initial is exact or approx (and inputs), in
/// initialization mode if not constant and initial is exact (and inputs), in step mode inputs
/// and tunable parameters only.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct SetRule {
    instantiated: bool,
    initialization: bool,
    stepping: bool,
}

impl SetRule {
    fn of(variable: &ScalarVariable) -> Self {
        let input = variable.causality == Causality::Input;
        let variable_value = variable.variability != Variability::Constant;
        let initial = variable.effective_initial();
        let exact = initial == Some(Initial::Exact);
        let approx = initial == Some(Initial::Approx);
        let tunable_parameter = variable.causality == Causality::Parameter
            && variable.variability == Variability::Tunable;
        Self {
            instantiated: input || (variable_value && (exact || approx)),
            initialization: input || (variable_value && exact),
            stepping: input || tunable_parameter,
        }
    }

    /// The phases in which every variable with one of `rules` may be set.
    fn all(rules: &[SetRule]) -> Self {
        rules.iter().fold(
            Self {
                instantiated: true,
                initialization: true,
                stepping: true,
            },
            |all, rule| Self {
                instantiated: all.instantiated && rule.instantiated,
                initialization: all.initialization && rule.initialization,
                stepping: all.stepping && rule.stepping,
            },
        )
    }

    pub(crate) fn allows(self, phase: SetPhase) -> bool {
        match phase {
            SetPhase::Instantiated => self.instantiated,
            SetPhase::Initialization => self.initialization,
            SetPhase::Stepping => self.stepping,
        }
    }
}

/// Fast lookup of the variables of a model description.
pub(crate) struct VariableIndex {
    by_name: HashMap<String, usize>,
    by_reference: HashMap<(ValueType, u32), usize>,
    rules: Vec<SetRule>,
}

impl VariableIndex {
    /// Indexes all variables. For aliases (same base type and value reference) the value
    /// reference resolves to the settable member if there is one, else to the first.
    pub(crate) fn new(description: &ModelDescription) -> Self {
        let variables = &description.model_variables;
        let rules: Vec<SetRule> = variables.iter().map(SetRule::of).collect();
        let mut by_reference: HashMap<(ValueType, u32), usize> = HashMap::new();
        for (i, v) in variables.iter().enumerate() {
            let key = (ValueType::of(v.kind()), v.value_reference);
            let settable = |r: SetRule| r.instantiated || r.initialization || r.stepping;
            by_reference
                .entry(key)
                .and_modify(|known| {
                    if !settable(rules[*known]) && settable(rules[i]) {
                        *known = i;
                    }
                })
                .or_insert(i);
        }
        Self {
            by_name: variables
                .iter()
                .enumerate()
                .map(|(i, v)| (v.name.clone(), i))
                .collect(),
            by_reference,
            rules,
        }
    }

    /// The position of the named variable in `ModelVariables`.
    pub(crate) fn position(&self, description: &ModelDescription, name: &str) -> Result<usize> {
        self.by_name
            .get(name)
            .copied()
            .ok_or_else(|| ImportError::UnknownVariable {
                model: description.model_name.clone(),
                name: name.to_owned(),
            })
    }

    /// The position of the variable with this base type and value reference.
    pub(crate) fn position_of_reference(
        &self,
        description: &ModelDescription,
        value_type: ValueType,
        value_reference: u32,
    ) -> Result<usize> {
        self.by_reference
            .get(&(value_type, value_reference))
            .copied()
            .ok_or_else(|| ImportError::UnknownValueReference {
                model: description.model_name.clone(),
                kind: value_type.kind(),
                value_reference,
            })
    }

    /// The set rule of the variable at `position`.
    pub(crate) fn rule(&self, position: usize) -> SetRule {
        self.rules[position]
    }
}

/// Checks that the variable at `position` has base type `value_type`.
pub(crate) fn check_type(
    description: &ModelDescription,
    position: usize,
    value_type: ValueType,
) -> Result<()> {
    let variable = &description.model_variables[position];
    if ValueType::of(variable.kind()) == value_type {
        Ok(())
    } else {
        Err(ImportError::TypeMismatch {
            variable: variable.name.clone(),
            actual: variable.kind(),
            requested: value_type.kind(),
        })
    }
}

/// The error for setting the variable at `position` in `phase` where its rule forbids it.
pub(crate) fn not_settable(
    description: &ModelDescription,
    position: usize,
    phase: SetPhase,
) -> ImportError {
    let variable = &description.model_variables[position];
    ImportError::NotSettable {
        variable: variable.name.clone(),
        causality: variable.causality,
        variability: variable.variability,
        when: phase.describe(),
    }
}

/// Value references of one base type, resolved and type-checked once, for calls in the
/// simulation loop that must not allocate. Create them with [`super::Fmu::refs`] or
/// [`super::Fmu::refs_by_value_reference`].
#[derive(Debug, Clone, PartialEq)]
pub struct VariableRefs {
    pub(crate) value_type: ValueType,
    pub(crate) value_references: Vec<u32>,
    pub(crate) positions: Vec<usize>,
    pub(crate) rules: Vec<SetRule>,
    /// When all of them may be set (computed once: a master sets the same references at
    /// every step).
    settable: SetRule,
}

impl VariableRefs {
    /// Resolves positions (already type-checked) into references.
    pub(crate) fn new(
        index: &VariableIndex,
        description: &ModelDescription,
        value_type: ValueType,
        positions: Vec<usize>,
    ) -> Self {
        let rules: Vec<SetRule> = positions.iter().map(|&p| index.rule(p)).collect();
        Self {
            value_type,
            value_references: positions
                .iter()
                .map(|&p| description.model_variables[p].value_reference)
                .collect(),
            settable: SetRule::all(&rules),
            rules,
            positions,
        }
    }

    /// The base type of all references.
    pub fn value_type(&self) -> ValueType {
        self.value_type
    }

    /// The value references, in the order given at resolution.
    pub fn value_references(&self) -> &[u32] {
        &self.value_references
    }

    /// The number of references.
    pub fn len(&self) -> usize {
        self.value_references.len()
    }

    /// True if there are no references.
    pub fn is_empty(&self) -> bool {
        self.value_references.is_empty()
    }

    /// The first variable that may not be set in `phase`, if any.
    #[inline]
    pub(crate) fn first_unsettable(&self, phase: SetPhase) -> Option<usize> {
        if self.settable.allows(phase) {
            return None;
        }
        self.rules
            .iter()
            .zip(&self.positions)
            .find(|(rule, _)| !rule.allows(phase))
            .map(|(_, &position)| position)
    }
}

/// A parsed `NAME=VALUE` assignment, checked against the model description.
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// The variable name.
    pub name: String,
    /// The typed value (an enumeration item name is turned into its value).
    pub value: Value,
}

/// Parses `NAME=VALUE` for a parameter or input of `description`.
pub(crate) fn parse_assignment(
    description: &ModelDescription,
    index: &VariableIndex,
    text: &str,
) -> Result<Assignment> {
    let Some((name, value)) = text.split_once('=') else {
        return Err(ImportError::InvalidValue {
            variable: text.to_owned(),
            value: text.to_owned(),
            reason: "expected NAME=VALUE".to_owned(),
        });
    };
    let name = name.trim();
    let position =
        index
            .by_name
            .get(name)
            .copied()
            .ok_or_else(|| ImportError::UnknownParameter {
                model: description.model_name.clone(),
                name: name.to_owned(),
                known: description
                    .model_variables
                    .iter()
                    .filter(|v| v.causality == Causality::Parameter)
                    .map(|v| v.name.clone())
                    .collect(),
            })?;
    let variable = &description.model_variables[position];
    if !matches!(variable.causality, Causality::Parameter | Causality::Input) {
        return Err(ImportError::NotSettable {
            variable: variable.name.clone(),
            causality: variable.causality,
            variability: variable.variability,
            when: "from a NAME=VALUE assignment (only parameters and inputs are)",
        });
    }
    Ok(Assignment {
        name: name.to_owned(),
        value: parse_value(description, variable, value.trim())?,
    })
}

/// Parses `text` as a value of `variable`: Real and Integer within the variable's (or its
/// declared type's) min/max, Boolean as `true`/`false`/`1`/`0`, an enumeration item by name or
/// value, a String as is.
pub fn parse_value(
    description: &ModelDescription,
    variable: &ScalarVariable,
    text: &str,
) -> Result<Value> {
    let invalid = |reason: String| ImportError::InvalidValue {
        variable: variable.name.clone(),
        value: text.to_owned(),
        reason,
    };
    let value = match &variable.ty {
        VariableType::Real(_) => Value::Real(
            text.parse::<f64>()
                .map_err(|_| invalid("not a number".to_owned()))?,
        ),
        VariableType::Integer(_) => Value::Integer(
            text.parse::<i32>()
                .map_err(|_| invalid("not a 32-bit integer".to_owned()))?,
        ),
        VariableType::Boolean(_) => Value::Boolean(match text {
            "true" | "1" => true,
            "false" | "0" => false,
            _ => return Err(invalid("expected true, false, 1 or 0".to_owned())),
        }),
        VariableType::String(_) => Value::String(text.to_owned()),
        VariableType::Enumeration(e) => {
            let items = description.enumeration_type(&e.declared_type);
            let item = items.and_then(|items| {
                items.item_by_name(text).or_else(|| {
                    text.parse::<i32>()
                        .ok()
                        .and_then(|value| items.item_by_value(value))
                })
            });
            match item {
                Some(item) => Value::Integer(item.value),
                None => {
                    return Err(ImportError::UnknownEnumerationItem {
                        variable: variable.name.clone(),
                        enumeration: e.declared_type.clone(),
                        item: text.to_owned(),
                        known: items
                            .map(|items| {
                                items
                                    .items
                                    .iter()
                                    .map(|i| format!("{}={}", i.name, i.value))
                                    .collect()
                            })
                            .unwrap_or_default(),
                    })
                }
            }
        }
    };
    let number = match value {
        Value::Real(v) => Some(v),
        Value::Integer(v) if variable.kind() == VariableKind::Integer => Some(f64::from(v)),
        _ => None,
    };
    if let Some(number) = number {
        if number.is_nan() {
            return Err(invalid("NaN is not a valid value".to_owned()));
        }
        let (min, max) = bounds(description, variable);
        if min.is_some_and(|min| number < min) || max.is_some_and(|max| number > max) {
            let show = |b: Option<f64>| b.map_or_else(|| "unbounded".to_owned(), |b| b.to_string());
            return Err(invalid(format!(
                "outside the range [{}, {}]",
                show(min),
                show(max)
            )));
        }
    }
    Ok(value)
}

/// The min and max of a Real or Integer variable, falling back to its declared type's.
fn bounds(description: &ModelDescription, variable: &ScalarVariable) -> (Option<f64>, Option<f64>) {
    let declared = variable
        .ty
        .declared_type()
        .and_then(|name| description.simple_type(name))
        .map(|t| &t.ty);
    match &variable.ty {
        VariableType::Real(v) => {
            let (tmin, tmax) = match declared {
                Some(SimpleTypeKind::Real(t)) => (t.min, t.max),
                _ => (None, None),
            };
            (v.min.or(tmin), v.max.or(tmax))
        }
        VariableType::Integer(v) => {
            let (tmin, tmax) = match declared {
                Some(SimpleTypeKind::Integer(t)) => (t.min, t.max),
                _ => (None, None),
            };
            (v.min.or(tmin).map(f64::from), v.max.or(tmax).map(f64::from))
        }
        _ => (None, None),
    }
}
