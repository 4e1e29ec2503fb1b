//! The table of the SSP 1.0 schema the structure pass checks against: the elements allowed
//! under each parent, their namespace, their attributes, and what the pass does with each.

/// `ssd:` SystemStructureDescription namespace.
pub(crate) const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
/// `ssc:` SystemStructureCommon namespace.
pub(crate) const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
/// `ssv:` SystemStructureParameterValues namespace.
pub(crate) const SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

/// The `type` of the annotation cosim reads (on a Component: its own communication step).
pub const ILCOSIM_ANNOTATION: &str = "org.ilcosim";

/// What the pass does with an element.
pub(super) enum Rule {
    /// The element is read: its attributes and children are checked against the spec.
    Read(&'static Spec),
    /// A standard feature cosim does not implement: an error naming it.
    Unsupported(&'static str),
    /// Graphical information without effect on the simulation: counted and reported in one
    /// warning.
    Graphical,
    /// Known, without effect here, skipped with a warning giving the reason.
    Ignored(&'static str),
    /// `ssc:Annotation`: foreign types are skipped with a warning; cosim's own type is
    /// checked where it is allowed (`true`) and an error elsewhere.
    Annotation(bool),
}

/// The schema of one element kind.
pub(super) struct Spec {
    /// Required attributes.
    pub(super) required: &'static [&'static str],
    /// Optional attributes besides `id` and `description` (allowed everywhere).
    pub(super) optional: &'static [&'static str],
    /// Allowed children: namespace, local name and what to do with them.
    pub(super) children: &'static [(&'static str, &'static str, Rule)],
}

const fn spec(
    required: &'static [&'static str],
    children: &'static [(&'static str, &'static str, Rule)],
) -> Spec {
    Spec {
        required,
        optional: &[],
        children,
    }
}

impl Spec {
    /// The spec with these optional attributes.
    const fn allowing(self, optional: &'static [&'static str]) -> Self {
        Self { optional, ..self }
    }
}

/// The optional attributes of the SSP root elements (`ssc:ATopLevelMetaData`).
const TOP_LEVEL_METADATA: &[&str] = &[
    "author",
    "fileversion",
    "copyright",
    "license",
    "generationTool",
    "generationDateAndTime",
];

const LEAF: Spec = spec(&[], &[]);

/// `Annotations` (in the namespace of its parent) with `ssc:Annotation` children.
static ANNOTATIONS: Spec = spec(&[], &[(SSC, "Annotation", Rule::Annotation(false))]);
/// A Component's `Annotations`, where cosim's own annotation is read.
static ANNOTATIONS_COMPONENT: Spec = spec(&[], &[(SSC, "Annotation", Rule::Annotation(true))]);

static BASE_UNIT: Spec = LEAF.allowing(&[
    "kg", "m", "s", "A", "K", "mol", "cd", "rad", "factor", "offset",
]);
static UNIT: Spec = spec(
    &["name"],
    &[
        (SSC, "BaseUnit", Rule::Read(&BASE_UNIT)),
        (SSC, "Annotations", Rule::Read(&ANNOTATIONS)),
    ],
);
static UNITS: Spec = spec(&[], &[(SSC, "Unit", Rule::Read(&UNIT))]);
static ITEM: Spec = spec(&["name", "value"], &[]);
static ENUMERATION: Spec = spec(
    &["name"],
    &[
        (SSC, "Item", Rule::Read(&ITEM)),
        (SSC, "Annotations", Rule::Read(&ANNOTATIONS)),
    ],
);
static ENUMERATIONS: Spec = spec(&[], &[(SSC, "Enumeration", Rule::Read(&ENUMERATION))]);

static TYPE_REAL: Spec = LEAF.allowing(&["unit"]);
static TYPE_ENUMERATION: Spec = spec(&["name"], &[]);
static CONNECTOR: Spec = spec(
    &["name", "kind"],
    &[
        (SSC, "Real", Rule::Read(&TYPE_REAL)),
        (SSC, "Integer", Rule::Read(&LEAF)),
        (SSC, "Boolean", Rule::Read(&LEAF)),
        (SSC, "String", Rule::Read(&LEAF)),
        (SSC, "Enumeration", Rule::Read(&TYPE_ENUMERATION)),
        (
            SSC,
            "Binary",
            Rule::Unsupported("connectors of type Binary cannot be exchanged"),
        ),
        (SSD, "ConnectorGeometry", Rule::Graphical),
        (SSD, "Annotations", Rule::Read(&ANNOTATIONS)),
    ],
);
static CONNECTORS: Spec = spec(&[], &[(SSD, "Connector", Rule::Read(&CONNECTOR))]);

static VALUE: Spec = spec(&["value"], &[]);
static REAL_VALUE: Spec = spec(&["value"], &[]).allowing(&["unit"]);
static ENUMERATION_VALUE: Spec = spec(&["value"], &[]).allowing(&["name"]);
static PARAMETER: Spec = spec(
    &["name"],
    &[
        (SSV, "Real", Rule::Read(&REAL_VALUE)),
        (SSV, "Integer", Rule::Read(&VALUE)),
        (SSV, "Boolean", Rule::Read(&VALUE)),
        (SSV, "String", Rule::Read(&VALUE)),
        (SSV, "Enumeration", Rule::Read(&ENUMERATION_VALUE)),
        (
            SSV,
            "Binary",
            Rule::Unsupported("Binary parameter values cannot be applied"),
        ),
        (SSV, "Annotations", Rule::Read(&ANNOTATIONS)),
    ],
);
static PARAMETERS: Spec = spec(&[], &[(SSV, "Parameter", Rule::Read(&PARAMETER))]);
pub(super) static PARAMETER_SET: Spec = spec(
    &["version", "name"],
    &[
        (SSV, "Parameters", Rule::Read(&PARAMETERS)),
        (SSV, "Enumerations", Rule::Read(&ENUMERATIONS)),
        (SSV, "Units", Rule::Read(&UNITS)),
        (SSV, "Annotations", Rule::Read(&ANNOTATIONS)),
    ],
)
.allowing(TOP_LEVEL_METADATA);
static PARAMETER_VALUES: Spec = spec(&[], &[(SSV, "ParameterSet", Rule::Read(&PARAMETER_SET))]);
const MAPPING: Rule = Rule::Unsupported(
    "parameter mappings (ssm) are not implemented; name the parameters as the FMU variables",
);
static PARAMETER_BINDING: Spec = spec(
    &[],
    &[
        (SSD, "ParameterValues", Rule::Read(&PARAMETER_VALUES)),
        (SSD, "ParameterMapping", MAPPING),
        (SSD, "Annotations", Rule::Read(&ANNOTATIONS)),
    ],
)
.allowing(&["type", "source", "sourceBase", "prefix"]);
static PARAMETER_BINDINGS: Spec = spec(
    &[],
    &[(SSD, "ParameterBinding", Rule::Read(&PARAMETER_BINDING))],
);

static COMPONENT: Spec = spec(
    &["name", "source"],
    &[
        (SSD, "Connectors", Rule::Read(&CONNECTORS)),
        (SSD, "ElementGeometry", Rule::Graphical),
        (SSD, "ParameterBindings", Rule::Read(&PARAMETER_BINDINGS)),
        (SSD, "Annotations", Rule::Read(&ANNOTATIONS_COMPONENT)),
    ],
)
.allowing(&["type", "implementation"]);
static ELEMENTS: Spec = spec(
    &[],
    &[
        (SSD, "Component", Rule::Read(&COMPONENT)),
        (
            SSD,
            "SignalDictionaryReference",
            Rule::Unsupported("signal dictionaries are not implemented"),
        ),
        (
            SSD,
            "System",
            Rule::Unsupported("only flat systems of FMU components are implemented"),
        ),
    ],
);

const TRANSFORMATION: Rule =
    Rule::Unsupported("connection transformations are not implemented; values pass unchanged only");
static CONNECTION: Spec = spec(
    &["startConnector", "endConnector"],
    &[
        (SSC, "LinearTransformation", TRANSFORMATION),
        (SSC, "BooleanMappingTransformation", TRANSFORMATION),
        (SSC, "IntegerMappingTransformation", TRANSFORMATION),
        (SSC, "EnumerationMappingTransformation", TRANSFORMATION),
        // Some tools write the transformations in the ssd namespace (FMPy reads them there).
        (SSD, "LinearTransformation", TRANSFORMATION),
        (SSD, "BooleanMappingTransformation", TRANSFORMATION),
        (SSD, "IntegerMappingTransformation", TRANSFORMATION),
        (SSD, "EnumerationMappingTransformation", TRANSFORMATION),
        (SSD, "ConnectionGeometry", Rule::Graphical),
        (SSD, "Annotations", Rule::Read(&ANNOTATIONS)),
    ],
)
.allowing(&["startElement", "endElement", "suppressUnitConversion"]);
static CONNECTIONS: Spec = spec(&[], &[(SSD, "Connection", Rule::Read(&CONNECTION))]);

static SYSTEM: Spec = spec(
    &["name"],
    &[
        (SSD, "Connectors", Rule::Read(&CONNECTORS)),
        (SSD, "ElementGeometry", Rule::Graphical),
        (SSD, "ParameterBindings", Rule::Read(&PARAMETER_BINDINGS)),
        (SSD, "Elements", Rule::Read(&ELEMENTS)),
        (SSD, "Connections", Rule::Read(&CONNECTIONS)),
        (
            SSD,
            "SignalDictionaries",
            Rule::Ignored("signal dictionaries are not implemented and no element may use them"),
        ),
        (SSD, "SystemGeometry", Rule::Graphical),
        (SSD, "GraphicalElements", Rule::Graphical),
        (SSD, "Annotations", Rule::Read(&ANNOTATIONS)),
    ],
);
static DEFAULT_EXPERIMENT: Spec = spec(&[], &[(SSD, "Annotations", Rule::Read(&ANNOTATIONS))])
    .allowing(&["startTime", "stopTime"]);
pub(super) static SSD_ROOT: Spec = spec(
    &["version", "name"],
    &[
        (SSD, "System", Rule::Read(&SYSTEM)),
        (SSD, "Enumerations", Rule::Read(&ENUMERATIONS)),
        (SSD, "Units", Rule::Read(&UNITS)),
        (SSD, "DefaultExperiment", Rule::Read(&DEFAULT_EXPERIMENT)),
        (SSD, "Annotations", Rule::Read(&ANNOTATIONS)),
    ],
)
.allowing(TOP_LEVEL_METADATA);

/// The content of cosim's own annotation.
pub(super) static ILCOSIM_CONTENT: Spec =
    spec(&[], &[("", "ComponentStep", Rule::Read(&COMPONENT_STEP))]);
static COMPONENT_STEP: Spec = spec(&["stepSize"], &[]);
