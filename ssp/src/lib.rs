//! Reader of SSP 1.0 systems (System Structure and Parameterization, Modelica Association):
//! an `.ssp` archive or a `SystemStructure.ssd` file, with the `.ssv` parameter sets it
//! references.
//!
//! ```no_run
//! # fn main() -> Result<(), ssp::SspError> {
//! let ssp = ssp::read("examples/two_arms/SystemStructure.ssd")?;
//! for warning in &ssp.warnings {
//!     eprintln!("warning: {warning}");
//! }
//! for component in &ssp.structure.system.components {
//!     println!("{} from {}", component.name, component.path.display());
//! }
//! # Ok(())
//! # }
//! ```
//!
//! What is read: one top-level `System` with FMU `Component`s (`source` a relative path
//! resolved against the SSD's directory — inside the archive for an `.ssp`), `Connector`s
//! (kind input, output, parameter or calculatedParameter; type Real with unit, Integer,
//! Boolean, String or Enumeration), `Connection`s (an absent element is the system itself),
//! `ParameterBinding`s with an inline `ssv:ParameterSet` or a `source` `.ssv` file (with
//! `prefix`), `Units`, `Enumerations`, `DefaultExperiment`, and cosim's own annotation
//! (type `org.ilcosim` on a Component: `<ComponentStep stepSize="…"/>`).
//!
//! Nothing is dropped silently. Standard features that are not implemented are errors naming
//! the feature, file and line: nested `System`s and components of type
//! `application/x-ssp-definition`/`-package`, `SignalDictionaryReference`s, connection
//! transformations (`LinearTransformation`, `Boolean`/`Integer`/`EnumerationMappingTransformation`),
//! `ParameterMapping` (ssm), `Binary` types and values, `inout` connectors, absolute or
//! fragment URIs, `sourceBase="component"`, Model Exchange. Content without effect on the
//! simulation is skipped with a warning: graphical elements (geometry, notes),
//! `SignalDictionaries`, and annotations of other tools. Everything else not in the SSP 1.0
//! schema is an error naming the element and line.
//!
//! [`plan`] checks a read system against its components' model descriptions (ports,
//! connections, units, parameter values, external inputs, component steps, the Gauss-Seidel
//! order) and plans its run, each problem a [`plan::PlanError`] naming the elements.

mod error;
mod model;
mod package;
pub mod plan;
mod read;
mod scan;
mod xml;

pub use error::{Result, SspError};
pub use model::{
    BindingSource, Component, Connection, Connector, ConnectorKind, ConnectorRef, ConnectorType,
    Enumeration, Parameter, ParameterBinding, ParameterSet, ParameterValue, System,
    SystemStructure, Unit,
};
pub use package::{read, Ssp, SYSTEM_STRUCTURE};
pub use scan::ILCOSIM_ANNOTATION;
