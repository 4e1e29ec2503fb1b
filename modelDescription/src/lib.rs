//! The FMI 2.0 `fmiModelDescription` data model, read and written with quick-xml and serde.
//!
//! One set of types serves both directions: the plant FMU builds a [`ModelDescription`] in
//! Rust and writes modelDescription.xml with [`ModelDescription::to_xml`]; the importer reads
//! third-party files with [`ModelDescription::parse`]. Both validate with
//! [`ModelDescription::validate`], so nothing that breaks the FMI 2.0 rules is written or
//! accepted.
//!
//! ```
//! use model_description::*;
//!
//! let mut md = ModelDescription::new("Gain", "{00000000-0000-0000-0000-000000000001}");
//! md.co_simulation = Some(CoSimulation {
//!     model_identifier: "Gain".to_owned(),
//!     can_handle_variable_communication_step_size: true,
//!     ..CoSimulation::default()
//! });
//! let real = |start| VariableType::Real(RealVariable { start, ..RealVariable::default() });
//! md.model_variables = vec![
//!     ScalarVariable::new("u", 0, Causality::Input, Variability::Continuous, real(Some(0.0))),
//!     ScalarVariable::new("y", 1, Causality::Output, Variability::Continuous, real(None)),
//! ];
//! md.model_structure.outputs = vec![Unknown::with_dependencies(2, vec![1])];
//! md.model_structure.initial_unknowns = vec![Unknown::with_dependencies(2, vec![1])];
//!
//! let xml = md.to_xml()?;
//! let read = ModelDescription::parse(&xml)?;
//! assert_eq!(read, md);
//! assert_eq!(read.variable_by_vr(VariableKind::Real, 1).unwrap().name, "y");
//!
//! // Errors name the place: here the variable and its 1-based index.
//! let err = ModelDescription::parse(&xml.replace(r#" start="0.0""#, "")).unwrap_err();
//! assert_eq!(
//!     err.to_string(),
//!     r#"variable 'u' (index 1): a start value is required (causality="input")"#
//! );
//! # Ok::<(), Error>(())
//! ```
//!
//! Reading checks, in order: well-formed XML and the FMI 2.0 XSD (elements, their order,
//! attributes and their types; errors carry line and column), then the FMI rules of
//! [`ModelDescription::validate`] (errors carry the variable name and index or the element).
//! [`ModelDescription::parse`] refuses any broken rule; [`ModelDescription::read`], what an
//! importer uses, refuses only those that make a simulation impossible or unsafe and returns
//! the others as [`Finding`]s (see [`Rule::severity`]).

#![warn(missing_docs)]

mod datetime;
mod enums;
mod error;
mod findings;
mod lookup;
mod model;
mod naming;
mod read;
pub mod rules;
mod schema;
mod structure;
pub mod units;
mod validate;
mod variables;
mod well_formed;
mod write;
mod xsd;

pub use datetime::{DateTime, DateTimeError};
pub use enums::{Causality, DependencyKind, Initial, Variability, VariableNamingConvention};
pub use error::{Error, Position};
pub use findings::{Finding, Rule, Severity};
pub use model::{
    BaseUnit, Category, CoSimulation, DefaultExperiment, DisplayUnit, EnumerationItem,
    EnumerationType, IntegerType, ModelDescription, ModelExchange, RealType, SimpleType,
    SimpleTypeKind, SourceFile, Tool, Unit, FMI_VERSION,
};
pub use structure::{ModelStructure, Unknown};
pub use variables::{
    BooleanVariable, EnumerationVariable, IntegerVariable, RealVariable, ScalarVariable,
    StartValue, StringVariable, VariableKind, VariableType,
};
pub use well_formed::{check_well_formed, NotWellFormed, MAX_ATTRIBUTES_PER_ELEMENT};
pub use xsd::{format_double, parse_double};
