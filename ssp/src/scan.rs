//! The structure pass over an SSD or SSV document, before it is deserialized.
//!
//! It walks every element with namespace resolution and checks it against a table of the SSP
//! 1.0 schema (elements allowed under each parent, their namespace, required attributes). Each
//! element is either read, rejected as an unsupported feature (an error naming the feature and
//! its line), or ignored with a warning (graphical information, signal dictionaries,
//! annotations of foreign tools) — nothing is dropped silently. The deserialization that
//! follows matches local names only, so this pass is also what enforces the namespaces and
//! rejects unknown attributes (a misspelt `startElment` would otherwise be dropped).

use std::collections::BTreeMap;
use std::path::Path;

use model_description::Position;
use quick_xml::events::{BytesStart, Event};
use quick_xml::name::ResolveResult;
use quick_xml::NsReader;

use super::error::{Result, SspError};

/// `ssd:` SystemStructureDescription namespace.
pub(crate) const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
/// `ssc:` SystemStructureCommon namespace.
pub(crate) const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
/// `ssv:` SystemStructureParameterValues namespace.
pub(crate) const SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

/// The `type` of the annotation cosim reads (on a Component: its own communication step).
pub const ILCOSIM_ANNOTATION: &str = "org.ilcosim";

/// What the pass does with an element.
enum Rule {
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
struct Spec {
    /// Required attributes.
    required: &'static [&'static str],
    /// Optional attributes besides `id` and `description` (allowed everywhere).
    optional: &'static [&'static str],
    /// Allowed children: namespace, local name and what to do with them.
    children: &'static [(&'static str, &'static str, Rule)],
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
static PARAMETER_SET: Spec = spec(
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
static SSD_ROOT: Spec = spec(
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
static ILCOSIM_CONTENT: Spec = spec(&[], &[("", "ComponentStep", Rule::Read(&COMPONENT_STEP))]);
static COMPONENT_STEP: Spec = spec(&["stepSize"], &[]);

/// The kind of document scanned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Document {
    /// A `.ssd` file: root `ssd:SystemStructureDescription`.
    Ssd,
    /// A `.ssv` file: root `ssv:ParameterSet`.
    Ssv,
}

impl Document {
    fn root(self) -> (&'static str, &'static str, &'static Spec) {
        match self {
            Self::Ssd => (SSD, "SystemStructureDescription", &SSD_ROOT),
            Self::Ssv => (SSV, "ParameterSet", &PARAMETER_SET),
        }
    }
}

/// The short prefix of a namespace for messages (`ssd:`), or the namespace itself.
fn prefix(namespace: &str) -> String {
    match namespace {
        SSD => "ssd:".to_owned(),
        SSC => "ssc:".to_owned(),
        SSV => "ssv:".to_owned(),
        "" => String::new(),
        other => format!("{{{other}}}"),
    }
}

/// One open element: its description for messages and the spec its children follow
/// (`None` while skipping an ignored subtree).
struct Frame {
    label: String,
    spec: Option<&'static Spec>,
    /// Inside cosim's own annotation (children in any namespace).
    ours: bool,
}

/// Checks `text` (the document `file`, for messages) and returns the warnings.
pub(crate) fn scan(text: &str, file: &Path, document: Document) -> Result<Vec<String>> {
    Scanner {
        text,
        file,
        warnings: Vec::new(),
        graphical: BTreeMap::new(),
        stack: Vec::new(),
        root_seen: false,
    }
    .run(document)
}

struct Scanner<'a> {
    text: &'a str,
    file: &'a Path,
    warnings: Vec<String>,
    graphical: BTreeMap<String, usize>,
    stack: Vec<Frame>,
    root_seen: bool,
}

impl Scanner<'_> {
    fn run(mut self, document: Document) -> Result<Vec<String>> {
        let mut reader = NsReader::from_str(self.text);
        loop {
            let offset = reader.buffer_position() as usize;
            let (resolved, event) = match reader.read_resolved_event() {
                Ok(read) => read,
                Err(e) => {
                    return Err(SspError::Syntax {
                        file: self.file.to_owned(),
                        position: Position::of_offset(self.text, reader.error_position() as usize),
                        reason: e.to_string(),
                    })
                }
            };
            let namespace = match &resolved {
                ResolveResult::Bound(ns) => String::from_utf8_lossy(ns.as_ref()).into_owned(),
                ResolveResult::Unbound => String::new(),
                ResolveResult::Unknown(p) => {
                    return Err(self.schema(
                        offset,
                        format!(
                            "undeclared namespace prefix '{}'",
                            String::from_utf8_lossy(p)
                        ),
                    ))
                }
            };
            match event {
                Event::Start(start) => self.open(&start, &namespace, offset, document, false)?,
                Event::Empty(start) => self.open(&start, &namespace, offset, document, true)?,
                Event::End(_) => {
                    self.stack.pop();
                }
                Event::Eof => break,
                _ => {}
            }
        }
        if !self.root_seen {
            return Err(self.schema(0, "the document has no root element".to_owned()));
        }
        if !self.graphical.is_empty() {
            let list: Vec<String> = self
                .graphical
                .iter()
                .map(|(name, n)| format!("{name} ×{n}"))
                .collect();
            self.warnings.push(format!(
                "{}: graphical information ignored: {}",
                self.file.display(),
                list.join(", ")
            ));
        }
        Ok(self.warnings)
    }

    /// Checks an element's start tag and opens it (an empty element is closed at once).
    fn open(
        &mut self,
        start: &BytesStart,
        namespace: &str,
        offset: usize,
        document: Document,
        empty: bool,
    ) -> Result<()> {
        let frame = if self.stack.is_empty() {
            if self.root_seen {
                return Err(self.schema(offset, "a second root element".to_owned()));
            }
            self.root_seen = true;
            let (ns, name, spec) = document.root();
            let local = local_name(start);
            if namespace != ns || local != name {
                return Err(self.schema(
                    offset,
                    format!(
                        "the root element is {}{local}, expected {}{name} (namespace {ns})",
                        prefix(namespace),
                        prefix(ns)
                    ),
                ));
            }
            let label = labelled(start, name);
            self.check_attributes(start, spec, &label, offset)?;
            Frame {
                label,
                spec: Some(spec),
                ours: false,
            }
        } else {
            self.enter(start, namespace, offset)?
        };
        if !empty {
            self.stack.push(frame);
        }
        Ok(())
    }

    /// Classifies a child element of the innermost open element.
    fn enter(&mut self, start: &BytesStart, namespace: &str, offset: usize) -> Result<Frame> {
        let parent = self.stack.last().expect("inside the root element");
        let local = local_name(start);
        let Some(spec) = parent.spec else {
            return Ok(Frame {
                label: local,
                spec: None,
                ours: false,
            });
        };
        let ours = parent.ours;
        let rule = spec
            .children
            .iter()
            .find(|(ns, name, _)| *name == local && (ours || *ns == namespace));
        let context = self.context();
        let Some((_, _, rule)) = rule else {
            let known: Vec<String> = spec
                .children
                .iter()
                .map(|(ns, name, _)| format!("{}{name}", prefix(ns)))
                .collect();
            let expected = if known.is_empty() {
                "no child elements".to_owned()
            } else {
                known.join(", ")
            };
            return Err(self.schema(
                offset,
                format!(
                    "unexpected element {}{local} in {context} (expected {expected})",
                    prefix(namespace)
                ),
            ));
        };
        let label = labelled(start, &local);
        match rule {
            Rule::Read(child) => {
                self.check_attributes(start, child, &label, offset)?;
                Ok(Frame {
                    label,
                    spec: Some(child),
                    ours,
                })
            }
            Rule::Unsupported(reason) => Err(SspError::Unsupported {
                file: self.file.to_owned(),
                position: Position::of_offset(self.text, offset),
                feature: format!("{}{label}", prefix(namespace)),
                context: format!("in {context}: {reason}"),
            }),
            Rule::Graphical => {
                *self.graphical.entry(local.clone()).or_default() += 1;
                Ok(Frame {
                    label,
                    spec: None,
                    ours: false,
                })
            }
            Rule::Ignored(reason) => {
                self.warnings.push(format!(
                    "{}: {}: {}{local} in {context} ignored: {reason}",
                    self.file.display(),
                    Position::of_offset(self.text, offset),
                    prefix(namespace)
                ));
                Ok(Frame {
                    label,
                    spec: None,
                    ours: false,
                })
            }
            Rule::Annotation(ours_allowed) => {
                let ty = attribute(start, "type").unwrap_or_default();
                if ty.is_empty() {
                    return Err(self.schema(
                        offset,
                        format!("ssc:Annotation in {context} has no type attribute"),
                    ));
                }
                if ty != ILCOSIM_ANNOTATION {
                    self.warnings.push(format!(
                        "{}: {}: annotation of type '{ty}' in {context} ignored",
                        self.file.display(),
                        Position::of_offset(self.text, offset)
                    ));
                    return Ok(Frame {
                        label,
                        spec: None,
                        ours: false,
                    });
                }
                if !ours_allowed {
                    return Err(self.schema(
                        offset,
                        format!(
                            "the '{ILCOSIM_ANNOTATION}' annotation is only read on Components, not in {context}"
                        ),
                    ));
                }
                Ok(Frame {
                    label,
                    spec: Some(&ILCOSIM_CONTENT),
                    ours: true,
                })
            }
        }
    }

    /// Checks that `start` has the required attributes of `spec` and no attribute it does not
    /// know (namespaced ones such as `xmlns:ssd` or `xsi:schemaLocation` aside).
    fn check_attributes(
        &self,
        start: &BytesStart,
        spec: &Spec,
        label: &str,
        offset: usize,
    ) -> Result<()> {
        let context = if self.stack.is_empty() {
            String::new()
        } else {
            format!(" in {}", self.context())
        };
        for name in spec.required {
            if attribute(start, name).is_none() {
                return Err(self.schema(
                    offset,
                    format!("{label}{context} has no {name} attribute (it is required)"),
                ));
            }
        }
        for a in start.attributes().flatten() {
            let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
            let known = key.contains(':')
                || key == "xmlns"
                || ["id", "description"].contains(&key.as_str())
                || spec.required.contains(&key.as_str())
                || spec.optional.contains(&key.as_str());
            if !known {
                let mut allowed: Vec<&str> =
                    spec.required.iter().chain(spec.optional).copied().collect();
                allowed.extend(["id", "description"]);
                return Err(self.schema(
                    offset,
                    format!(
                        "{label}{context} has an unknown attribute '{key}' (allowed: {})",
                        allowed.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Where the innermost open element is: its named ancestors, innermost first.
    fn context(&self) -> String {
        // The root is named only when it is the innermost element: it is the document itself.
        let skip_root = usize::from(self.stack.len() > 1);
        let mut parts: Vec<&str> = Vec::new();
        for frame in self.stack.iter().skip(skip_root).rev() {
            if parts.is_empty() || frame.label.contains('\'') {
                parts.push(&frame.label);
            }
        }
        parts.join(" in ")
    }

    fn schema(&self, offset: usize, message: String) -> SspError {
        SspError::Schema {
            file: self.file.to_owned(),
            position: Position::of_offset(self.text, offset),
            message,
        }
    }
}

/// The local name of an element.
fn local_name(start: &BytesStart) -> String {
    String::from_utf8_lossy(start.local_name().as_ref()).into_owned()
}

/// `Name 'value-of-name'` if the element has a name attribute, else `Name`.
fn labelled(start: &BytesStart, local: &str) -> String {
    match attribute(start, "name") {
        Some(name) => format!("{local} '{name}'"),
        None => local.to_owned(),
    }
}

/// The unescaped value of the attribute with this (unprefixed) name.
pub(crate) fn attribute(start: &BytesStart, name: &str) -> Option<String> {
    start
        .attributes()
        .flatten()
        .find(|a| a.key.as_ref() == name.as_bytes())
        .map(|a| {
            a.unescape_value()
                .map(|v| v.into_owned())
                .unwrap_or_else(|_| String::from_utf8_lossy(&a.value).into_owned())
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = concat!(
        r#"<ssd:SystemStructureDescription version="1.0" name="s" "#,
        r#"xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" "#,
        r#"xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" "#,
        r#"xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">"#
    );

    fn ssd(body: &str) -> String {
        format!("{HEAD}\n{body}\n</ssd:SystemStructureDescription>")
    }

    fn scan_ssd(body: &str) -> Result<Vec<String>> {
        scan(&ssd(body), Path::new("t.ssd"), Document::Ssd)
    }

    #[test]
    fn a_plain_system_passes_without_warnings() {
        let warnings = scan_ssd(
            r#"<ssd:System name="top">
                 <ssd:Elements>
                   <ssd:Component name="A" source="a.fmu">
                     <ssd:Connectors>
                       <ssd:Connector name="y" kind="output"><ssc:Real unit="m"/></ssd:Connector>
                     </ssd:Connectors>
                   </ssd:Component>
                 </ssd:Elements>
               </ssd:System>"#,
        )
        .unwrap();
        assert!(warnings.is_empty(), "{warnings:?}");
    }

    #[test]
    fn unsupported_features_are_errors_naming_them_and_their_line() {
        let cases = [
            (
                r#"<ssd:System name="top"><ssd:Elements>
                   <ssd:System name="sub"/></ssd:Elements></ssd:System>"#,
                "ssd:System 'sub' is not supported (in Elements in System 'top'",
                "line 3",
            ),
            (
                r#"<ssd:System name="top"><ssd:Connections>
                   <ssd:Connection startElement="A" startConnector="y" endElement="B" endConnector="u">
                   <ssc:LinearTransformation factor="2"/></ssd:Connection></ssd:Connections></ssd:System>"#,
                "ssc:LinearTransformation is not supported",
                "line 4",
            ),
            (
                r#"<ssd:System name="top"><ssd:Elements><ssd:SignalDictionaryReference name="r" dictionary="d"/>
                   </ssd:Elements></ssd:System>"#,
                "ssd:SignalDictionaryReference 'r' is not supported",
                "line 2",
            ),
            (
                r#"<ssd:System name="top"><ssd:ParameterBindings><ssd:ParameterBinding>
                   <ssd:ParameterMapping source="m.ssm"/></ssd:ParameterBinding></ssd:ParameterBindings></ssd:System>"#,
                "ssd:ParameterMapping is not supported",
                "parameter mappings (ssm)",
            ),
        ];
        for (body, feature, where_) in cases {
            let err = scan_ssd(body).unwrap_err();
            assert!(matches!(err, SspError::Unsupported { .. }), "{err}");
            let message = err.to_string();
            assert!(
                message.contains(feature) && message.contains(where_),
                "{message}"
            );
        }
    }

    #[test]
    fn ignored_content_is_reported_as_warnings() {
        let warnings = scan_ssd(
            r#"<ssd:System name="top">
                 <ssd:Elements>
                   <ssd:Component name="A" source="a.fmu">
                     <ssd:ElementGeometry x1="0" y1="0" x2="1" y2="1"/>
                     <ssd:Annotations>
                       <ssc:Annotation type="com.example.tool"><x:y xmlns:x="urn:x"/></ssc:Annotation>
                     </ssd:Annotations>
                   </ssd:Component>
                 </ssd:Elements>
                 <ssd:SignalDictionaries/>
                 <ssd:SystemGeometry x1="0" y1="0" x2="1" y2="1"/>
               </ssd:System>"#,
        )
        .unwrap();
        let all = warnings.join("\n");
        assert_eq!(warnings.len(), 3, "{all}");
        assert!(
            all.contains("line 7, column 24: annotation of type 'com.example.tool' in Annotations in Component 'A'"),
            "{all}"
        );
        assert!(
            all.contains("ssd:SignalDictionaries in System 'top' ignored"),
            "{all}"
        );
        assert!(
            all.contains("ElementGeometry ×1, SystemGeometry ×1"),
            "{all}"
        );
    }

    #[test]
    fn schema_violations_name_the_element_and_line() {
        let cases = [
            (
                r#"<ssd:System name="top"><ssd:Bogus/></ssd:System>"#,
                "unexpected element ssd:Bogus in System 'top'",
            ),
            (
                r#"<ssd:System name="top"><ssd:Elements><ssd:Component name="A"/></ssd:Elements></ssd:System>"#,
                "Component 'A' in Elements in System 'top' has no source attribute",
            ),
            (
                r#"<ssd:System name="top"><ssd:Connectors><ssd:Connector name="u" kind="input"><ssd:Real/></ssd:Connector></ssd:Connectors></ssd:System>"#,
                "unexpected element ssd:Real in Connector 'u'",
            ),
            (
                r#"<ssd:System><ssd:Elements/></ssd:System>"#,
                "System in SystemStructureDescription 's' has no name attribute",
            ),
            (
                r#"<ssd:System name="top"><x:y/></ssd:System>"#,
                "undeclared namespace prefix 'x'",
            ),
        ];
        for (body, want) in cases {
            let err = scan_ssd(body).unwrap_err().to_string();
            assert!(err.contains(want) && err.contains("t.ssd: line 2"), "{err}");
        }
        let err = scan("<ssd:X xmlns:ssd='u'", Path::new("bad.ssd"), Document::Ssd).unwrap_err();
        assert!(matches!(err, SspError::Syntax { .. }), "{err}");
        let err = scan("<ssv:ParameterSet/>", Path::new("p.ssv"), Document::Ssd).unwrap_err();
        assert!(
            err.to_string()
                .contains("undeclared namespace prefix 'ssv'"),
            "{err}"
        );
    }

    #[test]
    fn cosim_annotation_is_checked_and_only_allowed_on_components() {
        let component = |content: &str| {
            format!(
                r#"<ssd:System name="top"><ssd:Elements><ssd:Component name="A" source="a.fmu">
                   <ssd:Annotations><ssc:Annotation type="org.ilcosim">{content}</ssc:Annotation>
                   </ssd:Annotations></ssd:Component></ssd:Elements></ssd:System>"#
            )
        };
        assert!(scan_ssd(&component(
            r#"<i:ComponentStep xmlns:i="urn:i" stepSize="1e-4"/>"#
        ))
        .unwrap()
        .is_empty());
        let err = scan_ssd(&component(r#"<ComponentStep/>"#))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(
                "ComponentStep in Annotation in Component 'A' in System 'top' has no stepSize"
            ),
            "{err}"
        );
        let err = scan_ssd(&component(r#"<Other/>"#)).unwrap_err().to_string();
        assert!(
            err.contains("unexpected element Other in Annotation"),
            "{err}"
        );
        let err = scan_ssd(
            r#"<ssd:System name="top"><ssd:Annotations><ssc:Annotation type="org.ilcosim"/>
               </ssd:Annotations></ssd:System>"#,
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("only read on Components"), "{err}");
    }
}
