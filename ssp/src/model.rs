//! The system structure as cosim uses it: one flat system of FMU components, with every
//! referenced file resolved to a path and every parameter set read.

use std::fmt;
use std::path::PathBuf;

use model_description::BaseUnit;

/// A system structure description (`SystemStructure.ssd` or another `.ssd`).
#[derive(Debug, Clone, PartialEq)]
pub struct SystemStructure {
    /// The `.ssd` file read (inside the unpacked archive for an `.ssp`).
    pub file: PathBuf,
    /// `name` of the root element.
    pub name: String,
    /// `version` of the root element (`1.0` for SSP 1.0).
    pub version: String,
    /// The top-level system.
    pub system: System,
    /// `ssd:Units`: the units connectors and parameter values may refer to.
    pub units: Vec<Unit>,
    /// `ssd:Enumerations`.
    pub enumerations: Vec<Enumeration>,
    /// `ssd:DefaultExperiment` start time, if given.
    pub start_time: Option<f64>,
    /// `ssd:DefaultExperiment` stop time, if given.
    pub stop_time: Option<f64>,
}

/// The top-level `ssd:System`.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    /// The system's name.
    pub name: String,
    /// The system's own connectors (its interface).
    pub connectors: Vec<Connector>,
    /// The FMU components, in file order.
    pub components: Vec<Component>,
    /// The connections, in file order.
    pub connections: Vec<Connection>,
    /// Parameter bindings of the system (hierarchical names `Component.variable`, or names of
    /// the system's connectors), in file order.
    pub bindings: Vec<ParameterBinding>,
}

/// An `ssd:Component` whose source is an FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    /// The component's name (unique in the system).
    pub name: String,
    /// The `source` attribute as written.
    pub source: String,
    /// The FMU file the source resolves to.
    pub path: PathBuf,
    /// The declared connectors (they name FMU variables).
    pub connectors: Vec<Connector>,
    /// Parameter bindings of the component (names of FMU variables), in file order.
    pub bindings: Vec<ParameterBinding>,
    /// The component's own communication step from cosim's `org.ilcosim` annotation
    /// (`<ComponentStep stepSize="…"/>`), if given.
    pub step_size: Option<f64>,
}

/// The kind of a connector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConnectorKind {
    /// `input`.
    Input,
    /// `output`.
    Output,
    /// `parameter`.
    Parameter,
    /// `calculatedParameter`.
    CalculatedParameter,
}

impl ConnectorKind {
    /// The name used in SSP files.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Input => "input",
            Self::Output => "output",
            Self::Parameter => "parameter",
            Self::CalculatedParameter => "calculatedParameter",
        }
    }
}

impl fmt::Display for ConnectorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The declared type of a connector.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ConnectorType {
    /// `ssc:Real`, with an optional unit (a name in the SSD's units).
    Real {
        /// The unit, if declared.
        unit: Option<String>,
    },
    /// `ssc:Integer`.
    Integer,
    /// `ssc:Boolean`.
    Boolean,
    /// `ssc:String`.
    String,
    /// `ssc:Enumeration` of the named enumeration.
    Enumeration {
        /// The enumeration's name.
        name: String,
    },
}

impl ConnectorType {
    /// The type's element name (`Real`, `Integer`, ...).
    pub fn name(&self) -> &'static str {
        match self {
            Self::Real { .. } => "Real",
            Self::Integer => "Integer",
            Self::Boolean => "Boolean",
            Self::String => "String",
            Self::Enumeration { .. } => "Enumeration",
        }
    }
}

/// An `ssd:Connector`.
#[derive(Debug, Clone, PartialEq)]
pub struct Connector {
    /// The connector's name (for a component: the FMU variable's name).
    pub name: String,
    /// Its kind.
    pub kind: ConnectorKind,
    /// Its declared type, if any (otherwise the FMU variable's type applies).
    pub ty: Option<ConnectorType>,
}

/// One end of a connection: a connector of a component, or of the system itself when
/// `element` is `None`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ConnectorRef {
    /// The element's name, `None` for the system.
    pub element: Option<String>,
    /// The connector's name.
    pub connector: String,
}

impl fmt::Display for ConnectorRef {
    /// `Component.connector`, or `connector` alone for a connector of the system.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.element {
            Some(element) => write!(f, "{element}.{}", self.connector),
            None => write!(f, "{}", self.connector),
        }
    }
}

/// An `ssd:Connection`. `start` and `end` are as written: the direction of the data flow
/// follows from the connectors' kinds, not from the attribute names.
#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    /// `startElement`/`startConnector`.
    pub start: ConnectorRef,
    /// `endElement`/`endConnector`.
    pub end: ConnectorRef,
    /// `suppressUnitConversion`.
    pub suppress_unit_conversion: bool,
}

impl fmt::Display for Connection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} -> {}", self.start, self.end)
    }
}

/// Where the values of a parameter binding come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BindingSource {
    /// Inline `ssd:ParameterValues`.
    Inline,
    /// A referenced `.ssv` file.
    File(PathBuf),
}

impl fmt::Display for BindingSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Inline => f.write_str("inline parameter set"),
            Self::File(path) => write!(f, "{}", path.display()),
        }
    }
}

/// An `ssd:ParameterBinding` with its parameter set read.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterBinding {
    /// `prefix`, prepended to every parameter name of the set (empty if none).
    pub prefix: String,
    /// Where the values come from.
    pub source: BindingSource,
    /// The parameter set.
    pub set: ParameterSet,
}

/// An `ssv:ParameterSet`.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterSet {
    /// The set's name.
    pub name: String,
    /// The parameters, in file order.
    pub parameters: Vec<Parameter>,
    /// The set's own unit definitions (looked up before the SSD's).
    pub units: Vec<Unit>,
}

/// An `ssv:Parameter`.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// The parameter's name (before the binding's prefix is prepended).
    pub name: String,
    /// Its value.
    pub value: ParameterValue,
}

/// The value of a parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum ParameterValue {
    /// `ssv:Real`, with an optional unit.
    Real {
        /// The value.
        value: f64,
        /// The value's unit, if given.
        unit: Option<String>,
    },
    /// `ssv:Integer`.
    Integer(i32),
    /// `ssv:Boolean`.
    Boolean(bool),
    /// `ssv:String`.
    String(String),
    /// `ssv:Enumeration`: the item's name.
    Enumeration(String),
}

impl ParameterValue {
    /// The value's element name (`Real`, ...).
    pub fn type_name(&self) -> &'static str {
        match self {
            Self::Real { .. } => "Real",
            Self::Integer(_) => "Integer",
            Self::Boolean(_) => "Boolean",
            Self::String(_) => "String",
            Self::Enumeration(_) => "Enumeration",
        }
    }
}

impl fmt::Display for ParameterValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Real { value, .. } => write!(f, "{value}"),
            Self::Integer(v) => write!(f, "{v}"),
            Self::Boolean(v) => write!(f, "{v}"),
            Self::String(v) | Self::Enumeration(v) => f.write_str(v),
        }
    }
}

/// An `ssc:Unit` definition.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// The unit's name.
    pub name: String,
    /// Exponents of the SI base units, factor and offset (as in FMI 2.0:
    /// value in base units = factor · value + offset).
    pub base: BaseUnit,
}

/// An `ssc:Enumeration` definition.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Enumeration {
    /// The enumeration's name.
    pub name: String,
    /// Its items: name and value.
    pub items: Vec<(String, i32)>,
}
