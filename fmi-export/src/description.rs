//! Building blocks of modelDescription.xml from a variable table, and the model GUID derived
//! from the description itself.

use super::hash::fnv1a128;
use super::logging::{Category, LogCategory};
use super::variables::{Access, EnumType, InitialDependency, Table, UnitSpec, VariableSpec};
use model_description::{
    BaseUnit, BooleanVariable, Causality, EnumerationItem, EnumerationType, EnumerationVariable,
    ModelDescription, ModelStructure, RealVariable, ScalarVariable, SimpleType, SimpleTypeKind,
    Unit, Unknown, Variability, VariableType,
};
use std::sync::OnceLock;

/// GUID written while hashing, so that the hash does not depend on the GUID itself.
pub const GUID_PLACEHOLDER: &str = "{00000000-0000-0000-0000-000000000000}";

/// A model's GUID computed once and kept in a static without heap memory: a heap block
/// owned by a static of the shared library would be lost when the importer unloads the
/// library (valgrind: "definitely lost").
pub struct GuidCell(OnceLock<[u8; GUID_PLACEHOLDER.len()]>);

impl GuidCell {
    /// An empty cell.
    pub const fn new() -> Self {
        Self(OnceLock::new())
    }

    /// The GUID ([`guid_of`]) of the undated description `undated` returns, computed on the
    /// first call.
    pub fn get_or_init(&'static self, undated: impl FnOnce() -> ModelDescription) -> &'static str {
        let bytes = self.0.get_or_init(|| {
            guid_of(&undated())
                .into_bytes()
                .try_into()
                .expect("guid_of formats 38 characters")
        });
        std::str::from_utf8(bytes).expect("a GUID is ASCII")
    }
}

impl Default for GuidCell {
    fn default() -> Self {
        Self::new()
    }
}

/// The GUID of a model whose undated description (with [`GUID_PLACEHOLDER`] as GUID) is
/// `undated`: the FNV-1a-128 hash of its XML, formatted as
/// `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`. Any change to the variable table, start values,
/// units or capabilities changes it.
pub fn guid_of(undated: &ModelDescription) -> String {
    let xml = undated
        .to_xml()
        .expect("the generated model description is valid");
    let hex = format!("{:032x}", fnv1a128(xml.as_bytes()));
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

/// `LogCategories`: the framework's standard categories, then the model's `extra` ones.
pub fn log_categories(extra: &'static [LogCategory]) -> Vec<model_description::Category> {
    Category::all(extra)
        .map(|(_, c)| model_description::Category {
            name: c.name.to_owned(),
            description: Some(c.description.to_owned()),
        })
        .collect()
}

/// `UnitDefinitions` for `units`.
pub fn unit_definitions(units: &[&UnitSpec]) -> Vec<Unit> {
    units
        .iter()
        .map(|u| Unit {
            name: u.name.to_owned(),
            base_unit: Some(BaseUnit {
                kg: u.kg,
                m: u.m,
                s: u.s,
                rad: u.rad,
                ..BaseUnit::default()
            }),
            display_units: Vec::new(),
        })
        .collect()
}

/// The enumeration types used by `table`, each once, in order of first use.
pub fn enum_types<P, O>(table: &'static Table<P, O>) -> Vec<&'static EnumType> {
    let mut types: Vec<&'static EnumType> = Vec::new();
    for spec in table {
        if let Access::Enumeration { ty, .. } = spec.access {
            if !types.iter().any(|t| std::ptr::eq(*t, ty)) {
                types.push(ty);
            }
        }
    }
    types
}

/// `TypeDefinitions`: the enumeration types of `table`.
pub fn type_definitions<P, O>(table: &'static Table<P, O>) -> Vec<SimpleType> {
    enum_types(table).into_iter().map(simple_type).collect()
}

fn simple_type(ty: &EnumType) -> SimpleType {
    SimpleType {
        name: ty.name.to_owned(),
        description: Some(ty.description.to_owned()),
        ty: SimpleTypeKind::Enumeration(EnumerationType {
            quantity: None,
            items: ty
                .items
                .iter()
                .map(|item| EnumerationItem {
                    name: item.name.to_owned(),
                    value: item.value,
                    description: Some(item.description.to_owned()),
                })
                .collect(),
        }),
    }
}

/// 1-based index of `table[vr]` in `ModelVariables`.
fn index(vr: u32) -> u32 {
    vr + 1
}

fn real<P, O>(spec: &VariableSpec<P, O>, start: Option<f64>) -> VariableType {
    VariableType::Real(RealVariable {
        unit: spec.unit.map(|u| u.name.to_owned()),
        start,
        ..RealVariable::default()
    })
}

/// `ModelVariables`: every entry of `table` in order (value reference = position), with
/// parameter start values read from `defaults`.
pub fn model_variables<P, O>(table: &'static Table<P, O>, defaults: &P) -> Vec<ScalarVariable> {
    table
        .iter()
        .zip(0u32..)
        .map(|(spec, vr)| scalar_variable(spec, vr, defaults))
        .collect()
}

fn scalar_variable<P, O>(spec: &VariableSpec<P, O>, vr: u32, defaults: &P) -> ScalarVariable {
    let (causality, variability, ty) = match spec.access {
        Access::Input(_) => (
            Causality::Input,
            Variability::Continuous,
            real(spec, Some(0.0)),
        ),
        Access::Output { .. } => (Causality::Output, Variability::Continuous, real(spec, None)),
        Access::Real { get, .. } => (
            Causality::Parameter,
            Variability::Fixed,
            real(spec, Some(get(defaults))),
        ),
        Access::Boolean { get, .. } => (
            Causality::Parameter,
            Variability::Fixed,
            VariableType::Boolean(BooleanVariable {
                declared_type: None,
                start: Some(get(defaults)),
            }),
        ),
        Access::Enumeration { ty, get, .. } => (
            Causality::Parameter,
            Variability::Fixed,
            VariableType::Enumeration(EnumerationVariable {
                declared_type: ty.name.to_owned(),
                start: Some(get(defaults)),
                ..EnumerationVariable::default()
            }),
        ),
    };
    ScalarVariable {
        description: Some(spec.description.to_owned()),
        ..ScalarVariable::new(spec.name, vr, causality, variability, ty)
    }
}

/// `ModelStructure`: the outputs with their dependencies (all inputs if direct feedthrough,
/// none otherwise) and their initial unknowns.
pub fn model_structure<P, O>(table: &'static Table<P, O>) -> ModelStructure {
    let inputs: Vec<u32> = table
        .iter()
        .zip(0u32..)
        .filter(|(spec, _)| matches!(spec.access, Access::Input(_)))
        .map(|(_, vr)| index(vr))
        .collect();
    let mut structure = ModelStructure::default();
    for (spec, vr) in table.iter().zip(0u32..) {
        let Access::Output {
            feedthrough,
            initial,
            ..
        } = spec.access
        else {
            continue;
        };
        structure.outputs.push(Unknown {
            dependencies: Some(if feedthrough {
                inputs.clone()
            } else {
                Vec::new()
            }),
            ..Unknown::new(index(vr))
        });
        let initial_dependencies = match initial {
            InitialDependency::Parameter(name) => {
                let (param_vr, _) = super::variables::by_name(table, name)
                    .expect("initial dependency names a variable of the table");
                Some(vec![index(param_vr)])
            }
            InitialDependency::Everything => None,
        };
        structure.initial_unknowns.push(Unknown {
            dependencies: initial_dependencies,
            ..Unknown::new(index(vr))
        });
    }
    structure
}

/// What sets one table-driven model's description apart: everything else
/// ([`table_description`]) is the same for every model of the framework.
pub struct DescriptionSpec<'a, P: 'static, O: 'static> {
    /// `modelIdentifier` and model name.
    pub model_identifier: &'a str,
    /// The model's `description`.
    pub description: &'a str,
    /// The crate that builds the model, for `generationTool` (e.g. `plant-fmu`).
    pub crate_name: &'a str,
    /// The crate's version (`version`, and in `generationTool`).
    pub version: &'a str,
    /// The crate's license.
    pub license: &'a str,
    /// The `CoSimulation` element; its `modelIdentifier` is set from `model_identifier`.
    pub co_simulation: model_description::CoSimulation,
    /// The units of the table.
    pub units: &'a [&'a UnitSpec],
    /// The variable table.
    pub table: &'static Table<P, O>,
    /// The parameters whose values are the start values.
    pub defaults: &'a P,
    /// The model's own log categories (after the standard ones).
    pub log_categories: &'static [LogCategory],
    /// The default experiment.
    pub default_experiment: model_description::DefaultExperiment,
}

/// The undated model description of `spec` with GUID `guid` (use [`GUID_PLACEHOLDER`] to
/// compute the GUID with [`GuidCell`]).
pub fn table_description<P: 'static, O: 'static>(
    spec: &DescriptionSpec<'_, P, O>,
    guid: &str,
) -> ModelDescription {
    ModelDescription {
        description: Some(spec.description.to_owned()),
        version: Some(spec.version.to_owned()),
        license: Some(spec.license.to_owned()),
        generation_tool: Some(format!("{} {}", spec.crate_name, spec.version)),
        variable_naming_convention: model_description::VariableNamingConvention::Structured,
        co_simulation: Some(model_description::CoSimulation {
            model_identifier: spec.model_identifier.to_owned(),
            ..spec.co_simulation.clone()
        }),
        unit_definitions: unit_definitions(spec.units),
        type_definitions: type_definitions(spec.table),
        log_categories: log_categories(spec.log_categories),
        default_experiment: Some(spec.default_experiment.clone()),
        model_variables: model_variables(spec.table, spec.defaults),
        model_structure: model_structure(spec.table),
        ..ModelDescription::new(spec.model_identifier, guid)
    }
}
