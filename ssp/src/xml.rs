//! Serde mirror of the SSD and SSV elements cosim reads (local names, attributes as `@name`).
//!
//! Numbers and booleans are kept as text so that the conversion into [`super::model`] can
//! report a bad value naming its element; elements the structure pass ([`super::scan`])
//! rejected or ignored are absent here.

use serde::Deserialize;

/// `ssd:SystemStructureDescription`.
#[derive(Debug, Deserialize)]
pub(crate) struct Ssd {
    #[serde(rename = "@version")]
    pub version: String,
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "System")]
    pub system: Option<System>,
    #[serde(rename = "Enumerations")]
    pub enumerations: Option<Enumerations>,
    #[serde(rename = "Units")]
    pub units: Option<Units>,
    #[serde(rename = "DefaultExperiment")]
    pub default_experiment: Option<DefaultExperiment>,
}

/// `ssd:System`.
#[derive(Debug, Deserialize)]
pub(crate) struct System {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "Connectors")]
    pub connectors: Option<Connectors>,
    #[serde(rename = "ParameterBindings")]
    pub bindings: Option<ParameterBindings>,
    #[serde(rename = "Elements")]
    pub elements: Option<Elements>,
    #[serde(rename = "Connections")]
    pub connections: Option<Connections>,
}

/// `ssd:Elements` (only components pass the structure pass).
#[derive(Debug, Deserialize)]
pub(crate) struct Elements {
    #[serde(rename = "Component", default)]
    pub components: Vec<Component>,
}

/// `ssd:Component`.
#[derive(Debug, Deserialize)]
pub(crate) struct Component {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@source")]
    pub source: String,
    #[serde(rename = "@type")]
    pub mime_type: Option<String>,
    #[serde(rename = "@implementation")]
    pub implementation: Option<String>,
    #[serde(rename = "Connectors")]
    pub connectors: Option<Connectors>,
    #[serde(rename = "ParameterBindings")]
    pub bindings: Option<ParameterBindings>,
    #[serde(rename = "Annotations")]
    pub annotations: Option<Annotations>,
}

/// `ssd:Connectors`.
#[derive(Debug, Deserialize)]
pub(crate) struct Connectors {
    #[serde(rename = "Connector", default)]
    pub list: Vec<Connector>,
}

/// `ssd:Connector` with its optional type element.
#[derive(Debug, Deserialize)]
pub(crate) struct Connector {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@kind")]
    pub kind: String,
    #[serde(rename = "Real")]
    pub real: Option<RealType>,
    #[serde(rename = "Integer")]
    pub integer: Option<Empty>,
    #[serde(rename = "Boolean")]
    pub boolean: Option<Empty>,
    #[serde(rename = "String")]
    pub string: Option<Empty>,
    #[serde(rename = "Enumeration")]
    pub enumeration: Option<Named>,
}

/// An element without content that matters.
#[derive(Debug, Deserialize)]
pub(crate) struct Empty {}

/// `ssc:Real` of a connector.
#[derive(Debug, Deserialize)]
pub(crate) struct RealType {
    #[serde(rename = "@unit")]
    pub unit: Option<String>,
}

/// An element with a required `name` attribute.
#[derive(Debug, Deserialize)]
pub(crate) struct Named {
    #[serde(rename = "@name")]
    pub name: String,
}

/// `ssd:ParameterBindings`.
#[derive(Debug, Deserialize)]
pub(crate) struct ParameterBindings {
    #[serde(rename = "ParameterBinding", default)]
    pub list: Vec<ParameterBinding>,
}

/// `ssd:ParameterBinding`.
#[derive(Debug, Deserialize)]
pub(crate) struct ParameterBinding {
    #[serde(rename = "@type")]
    pub mime_type: Option<String>,
    #[serde(rename = "@source")]
    pub source: Option<String>,
    #[serde(rename = "@sourceBase")]
    pub source_base: Option<String>,
    #[serde(rename = "@prefix")]
    pub prefix: Option<String>,
    #[serde(rename = "ParameterValues")]
    pub values: Option<ParameterValues>,
}

/// `ssd:ParameterValues` holding an inline parameter set.
#[derive(Debug, Deserialize)]
pub(crate) struct ParameterValues {
    #[serde(rename = "ParameterSet")]
    pub set: Option<ParameterSet>,
}

/// `ssv:ParameterSet` (inline, or the root of a `.ssv` file).
#[derive(Debug, Deserialize)]
pub(crate) struct ParameterSet {
    #[serde(rename = "@version")]
    pub version: String,
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "Parameters")]
    pub parameters: Option<Parameters>,
    #[serde(rename = "Units")]
    pub units: Option<Units>,
}

/// `ssv:Parameters`.
#[derive(Debug, Deserialize)]
pub(crate) struct Parameters {
    #[serde(rename = "Parameter", default)]
    pub list: Vec<Parameter>,
}

/// `ssv:Parameter` with its value element.
#[derive(Debug, Deserialize)]
pub(crate) struct Parameter {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "Real")]
    pub real: Option<RealValue>,
    #[serde(rename = "Integer")]
    pub integer: Option<Value>,
    #[serde(rename = "Boolean")]
    pub boolean: Option<Value>,
    #[serde(rename = "String")]
    pub string: Option<Value>,
    #[serde(rename = "Enumeration")]
    pub enumeration: Option<Value>,
}

/// `ssv:Real`.
#[derive(Debug, Deserialize)]
pub(crate) struct RealValue {
    #[serde(rename = "@value")]
    pub value: String,
    #[serde(rename = "@unit")]
    pub unit: Option<String>,
}

/// `ssv:Integer`, `ssv:Boolean`, `ssv:String` or `ssv:Enumeration`.
#[derive(Debug, Deserialize)]
pub(crate) struct Value {
    #[serde(rename = "@value")]
    pub value: String,
}

/// `ssd:Connections`.
#[derive(Debug, Deserialize)]
pub(crate) struct Connections {
    #[serde(rename = "Connection", default)]
    pub list: Vec<Connection>,
}

/// `ssd:Connection`.
#[derive(Debug, Deserialize)]
pub(crate) struct Connection {
    #[serde(rename = "@startElement")]
    pub start_element: Option<String>,
    #[serde(rename = "@startConnector")]
    pub start_connector: String,
    #[serde(rename = "@endElement")]
    pub end_element: Option<String>,
    #[serde(rename = "@endConnector")]
    pub end_connector: String,
    #[serde(rename = "@suppressUnitConversion")]
    pub suppress_unit_conversion: Option<String>,
}

/// `Annotations`.
#[derive(Debug, Deserialize)]
pub(crate) struct Annotations {
    #[serde(rename = "Annotation", default)]
    pub list: Vec<Annotation>,
}

/// `ssc:Annotation`; only cosim's own content is read.
#[derive(Debug, Deserialize)]
pub(crate) struct Annotation {
    #[serde(rename = "@type")]
    pub ty: String,
    #[serde(rename = "ComponentStep")]
    pub component_step: Option<ComponentStep>,
}

/// `ComponentStep` in cosim's annotation: the component's own communication step.
#[derive(Debug, Deserialize)]
pub(crate) struct ComponentStep {
    #[serde(rename = "@stepSize")]
    pub step_size: String,
}

/// `Enumerations`.
#[derive(Debug, Deserialize)]
pub(crate) struct Enumerations {
    #[serde(rename = "Enumeration", default)]
    pub list: Vec<Enumeration>,
}

/// `ssc:Enumeration` (a definition with items).
#[derive(Debug, Deserialize)]
pub(crate) struct Enumeration {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "Item", default)]
    pub items: Vec<Item>,
}

/// `ssc:Item`.
#[derive(Debug, Deserialize)]
pub(crate) struct Item {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@value")]
    pub value: String,
}

/// `Units`.
#[derive(Debug, Deserialize)]
pub(crate) struct Units {
    #[serde(rename = "Unit", default)]
    pub list: Vec<Unit>,
}

/// `ssc:Unit`.
#[derive(Debug, Deserialize)]
pub(crate) struct Unit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "BaseUnit")]
    pub base: Option<BaseUnit>,
}

/// `ssc:BaseUnit`: exponents of the SI base units, factor and offset.
#[derive(Debug, Deserialize)]
pub(crate) struct BaseUnit {
    #[serde(rename = "@kg")]
    pub kg: Option<String>,
    #[serde(rename = "@m")]
    pub m: Option<String>,
    #[serde(rename = "@s")]
    pub s: Option<String>,
    #[serde(rename = "@A")]
    pub a: Option<String>,
    #[serde(rename = "@K")]
    pub k: Option<String>,
    #[serde(rename = "@mol")]
    pub mol: Option<String>,
    #[serde(rename = "@cd")]
    pub cd: Option<String>,
    #[serde(rename = "@rad")]
    pub rad: Option<String>,
    #[serde(rename = "@factor")]
    pub factor: Option<String>,
    #[serde(rename = "@offset")]
    pub offset: Option<String>,
}

/// `ssd:DefaultExperiment`.
#[derive(Debug, Deserialize)]
pub(crate) struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    pub start_time: Option<String>,
    #[serde(rename = "@stopTime")]
    pub stop_time: Option<String>,
}
