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

use crate::error::{Result, SspError};

mod schema;

pub use schema::ILCOSIM_ANNOTATION;
use schema::{Rule, Spec, ILCOSIM_CONTENT, PARAMETER_SET, SSD_ROOT};
pub(crate) use schema::{SSC, SSD, SSV};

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
mod tests;
