//! Reading modelDescription.xml text into a [`ModelDescription`].
//!
//! Reading happens in three passes: a streaming pass over the XML events checks
//! well-formedness and every element against the schema table ([`crate::schema`]), so that
//! syntax and schema errors carry a line and column; serde then builds the typed model;
//! finally [`ModelDescription::validate`] checks the FMI rules.

use crate::error::{Error, Position};
use crate::findings::Finding;
use crate::model::{ModelDescription, FMI_VERSION};
use crate::schema::{self, ElementSpec, Occurs};
use crate::well_formed::check_well_formed;
use crate::xsd::trim_xml;
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

/// The explanation for a root `fmiVersion` other than 2.0.
pub(crate) fn version_message(version: &str) -> String {
    let family = match version.trim() {
        v if v == "1.0" || v.starts_with("1.") => Some("FMI 1.0"),
        v if v.starts_with("3.") => Some("FMI 3.0"),
        _ => None,
    };
    match family {
        Some(family) => format!(
            "fmiVersion=\"{version}\": this is an {family} model description, \
             only FMI {FMI_VERSION} is supported"
        ),
        None => format!(
            "fmiVersion=\"{version}\" is not supported, only FMI {FMI_VERSION} (fmiVersion=\"2.0\")"
        ),
    }
}

impl ModelDescription {
    /// Parses and validates modelDescription.xml text.
    ///
    /// Errors name the line and column for malformed XML and schema violations (wrong root,
    /// missing, unknown or malformed attributes, unexpected or missing elements, fmiVersion
    /// other than 2.0, naming FMI 1.0 and 3.0 files as such) and the variable name and
    /// 1-based index for rule violations (see [`Self::validate`]). A leading byte order mark
    /// is ignored.
    pub fn parse(xml: &str) -> Result<Self, Error> {
        let description = Self::read_unvalidated(xml)?;
        description.validate()?;
        Ok(description)
    }

    /// Reads modelDescription.xml text as an importer does: refuses what is not well-formed,
    /// breaks the schema, or breaks a rule that makes a simulation impossible or unsafe (see
    /// [`crate::Severity::Refuse`]); returns the model with every other finding, which the
    /// importer reports as a warning. [`Self::parse`] refuses any finding.
    pub fn read(xml: &str) -> Result<(Self, Vec<Finding>), Error> {
        let description = Self::read_unvalidated(xml)?;
        let findings = description.check_refusals()?;
        Ok((description, findings))
    }

    /// Reads modelDescription.xml text, checking well-formedness and the schema (errors with
    /// line and column) but not the FMI rules, which [`Self::findings`] then lists (what
    /// `cosim validate` reports).
    pub fn read_unvalidated(xml: &str) -> Result<Self, Error> {
        let xml = xml.strip_prefix('\u{feff}').unwrap_or(xml);
        check_document(xml)?;
        quick_xml::de::from_str(xml).map_err(|e| Error::Schema {
            position: Position { line: 1, column: 1 },
            message: format!("cannot read the model description: {e}"),
        })
    }

    /// Like [`Self::parse`] for raw file content, which FMI requires to be UTF-8.
    pub fn parse_bytes(bytes: &[u8]) -> Result<Self, Error> {
        let text = std::str::from_utf8(bytes).map_err(|e| {
            let valid = std::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or_default();
            Error::Syntax {
                position: Position::of_offset(valid, valid.len()),
                message: "the file is not UTF-8, which FMI 2.0 requires".to_owned(),
            }
        })?;
        Self::parse(text)
    }
}

/// One attribute of a start tag.
struct Attribute {
    key: String,
    /// The value with references replaced.
    value: String,
    /// The value as written, which serde parses numbers from.
    raw: String,
}

/// An open element during the streaming check.
struct Frame {
    spec: ElementSpec,
    /// Byte offset of the start tag.
    offset: usize,
    /// The identifying attribute (`name`, or `index` of an Unknown) for messages.
    ident: Option<(&'static str, String)>,
    /// Occurrences of each child of `spec.children`.
    counts: Vec<usize>,
}

/// The streaming well-formedness and schema check. Message texts are only built when
/// an error is found.
struct Checker<'a> {
    xml: &'a str,
    stack: Vec<Frame>,
    /// Depth inside `xs:any` content (vendor annotations), which is not checked.
    any_depth: usize,
    root_seen: bool,
    /// ScalarVariables opened so far (the 1-based index of the current one).
    variables: usize,
    /// Name of the open ScalarVariable, if inside one.
    variable: Option<String>,
}

fn check_document(xml: &str) -> Result<(), Error> {
    check_well_formed(xml).map_err(|e| Error::Syntax {
        position: e.position,
        message: e.message,
    })?;
    let mut checker = Checker {
        xml,
        stack: Vec::new(),
        any_depth: 0,
        root_seen: false,
        variables: 0,
        variable: None,
    };
    let mut reader = Reader::from_str(xml);
    reader.config_mut().trim_text(true);
    loop {
        let before = usize::try_from(reader.buffer_position()).unwrap_or(usize::MAX);
        let event = reader.read_event().map_err(|e| Error::Syntax {
            position: Position::of_offset(
                xml,
                usize::try_from(reader.error_position()).unwrap_or(usize::MAX),
            ),
            message: e.to_string(),
        })?;
        let rest = xml.get(before..).unwrap_or_default();
        let offset = before + (rest.len() - rest.trim_start().len());
        match event {
            Event::Start(start) => checker.open(&start, offset, false)?,
            Event::Empty(start) => checker.open(&start, offset, true)?,
            Event::End(_) => checker.close()?,
            Event::Text(text) if checker.any_depth == 0 => {
                let text = String::from_utf8_lossy(&text);
                checker.text(trim_xml(&text), offset)?;
            }
            Event::CData(text) if checker.any_depth == 0 => {
                // Even blank CDATA is content, which no FMI element (outside annotations) has.
                let text = format!("<![CDATA[{}]]>", String::from_utf8_lossy(&text));
                checker.text(&text, offset)?;
            }
            Event::GeneralRef(reference) if checker.any_depth == 0 => {
                let text = format!("&{};", String::from_utf8_lossy(&reference));
                checker.text(&text, offset)?;
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if let Some(frame) = checker.stack.last() {
        return Err(Error::Syntax {
            position: Position::of_offset(xml, frame.offset),
            message: format!("{} is never closed", checker.describe_frame(frame)),
        });
    }
    if !checker.root_seen {
        return Err(Error::Syntax {
            position: Position::of_offset(xml, xml.len()),
            message: "the document has no root element".to_owned(),
        });
    }
    Ok(())
}

impl Checker<'_> {
    fn schema_error(&self, offset: usize, message: String) -> Error {
        Error::Schema {
            position: Position::of_offset(self.xml, offset),
            message,
        }
    }

    /// How an element is named in messages: `<ScalarVariable name="x"> (variable index 3)`,
    /// `<Real> of variable 'x' (index 3)`, `<Unit name="m">`, ...
    fn describe(&self, spec: &ElementSpec, ident: Option<&(&'static str, String)>) -> String {
        let mut text = match ident {
            Some((key, value)) => format!("<{} {key}=\"{value}\">", spec.name),
            None => format!("<{}>", spec.name),
        };
        match &self.variable {
            Some(_) if spec.name == "ScalarVariable" => {
                text += &format!(" (variable index {})", self.variables);
            }
            Some(name) => text += &format!(" of variable '{name}' (index {})", self.variables),
            None => {}
        }
        text
    }

    fn describe_frame(&self, frame: &Frame) -> String {
        self.describe(&frame.spec, frame.ident.as_ref())
    }

    fn text(&self, text: &str, offset: usize) -> Result<(), Error> {
        if text.is_empty() {
            return Ok(());
        }
        let place = match self.stack.last() {
            Some(frame) => format!("inside {}", self.describe_frame(frame)),
            None => "outside the root element".to_owned(),
        };
        Err(self.schema_error(offset, format!("unexpected text '{text}' {place}")))
    }

    /// The specification of a new root element, checking name and fmiVersion first
    /// (FMI 1.0 and 3.0 files differ in everything else).
    fn root_spec(
        &mut self,
        name: &str,
        attributes: &[Attribute],
        offset: usize,
    ) -> Result<ElementSpec, Error> {
        if self.root_seen {
            return Err(self.schema_error(
                offset,
                format!("second root element <{name}> after </fmiModelDescription>"),
            ));
        }
        if name != schema::ROOT.name {
            return Err(self.schema_error(
                offset,
                format!("the root element is <{name}>, expected <fmiModelDescription>"),
            ));
        }
        self.root_seen = true;
        match attributes.iter().find(|a| a.key == "fmiVersion") {
            Some(version) if version.value.trim() != FMI_VERSION => {
                Err(self.schema_error(offset, version_message(&version.value)))
            }
            _ => Ok(schema::ROOT),
        }
    }

    /// The specification of a child of the element at stack position `depth`, checking
    /// that it is allowed, not repeated beyond its maxOccurs and in XSD order; counts it
    /// in the parent.
    fn child_spec(
        &mut self,
        depth: usize,
        name: &str,
        offset: usize,
    ) -> Result<ElementSpec, Error> {
        let parent = &self.stack[depth];
        let children = parent.spec.children;
        let Some((spec, slot)) = schema::child_spec(parent.spec.name, name)
            .zip(children.iter().position(|c| c.0 == name))
        else {
            let allowed: Vec<&str> = children.iter().map(|c| c.0).collect();
            let message = format!(
                "unexpected element <{name}> inside {} (allowed: {})",
                self.describe_frame(parent),
                if allowed.is_empty() {
                    "none".to_owned()
                } else {
                    allowed.join(", ")
                }
            );
            return Err(self.schema_error(offset, message));
        };
        let occurs = children[slot].1;
        let count = parent.counts[slot] + 1;
        let choices: usize = children
            .iter()
            .zip(&parent.counts)
            .filter(|(c, _)| c.1 == Occurs::Choice)
            .map(|(_, n)| n)
            .sum();
        let repeated = match occurs {
            Occurs::Optional | Occurs::Required => count > 1,
            Occurs::Choice => choices >= 1,
            Occurs::Any | Occurs::AtLeastOne => false,
        };
        if repeated {
            let what = if occurs == Occurs::Choice {
                "type"
            } else {
                name
            };
            let message = format!(
                "{} has more than one {what} element",
                self.describe_frame(parent)
            );
            return Err(self.schema_error(offset, message));
        }
        let later = children[slot + 1..]
            .iter()
            .zip(&parent.counts[slot + 1..])
            .find(|(c, &n)| n > 0 && !(c.1 == Occurs::Choice && occurs == Occurs::Choice));
        if let Some(((later, _), _)) = later {
            let message = format!(
                "<{name}> must come before <{later}> inside {} (the XSD fixes the order)",
                self.describe_frame(parent)
            );
            return Err(self.schema_error(offset, message));
        }
        self.stack[depth].counts[slot] = count;
        Ok(spec)
    }

    fn open(&mut self, start: &BytesStart<'_>, offset: usize, empty: bool) -> Result<(), Error> {
        if self.any_depth > 0 {
            self.any_depth += usize::from(!empty);
            return Ok(());
        }
        let name = String::from_utf8_lossy(start.name().as_ref()).into_owned();
        let attributes = self.attributes(start, offset)?;
        let spec = match self.stack.len().checked_sub(1) {
            None => self.root_spec(&name, &attributes, offset)?,
            Some(depth) => self.child_spec(depth, &name, offset)?,
        };
        let ident = attributes
            .iter()
            .find(|a| a.key == "name" || (spec.name == "Unknown" && a.key == "index"))
            .map(|a| {
                let key = if a.key == "name" { "name" } else { "index" };
                (key, a.value.clone())
            });
        if spec.name == "ScalarVariable" {
            self.variables += 1;
            self.variable = Some(ident.as_ref().map_or_else(String::new, |(_, v)| v.clone()));
        }
        self.check_attributes(&spec, ident.as_ref(), &attributes, offset)?;
        self.stack.push(Frame {
            spec,
            offset,
            ident,
            counts: vec![0; spec.children.len()],
        });
        if empty {
            self.close()
        } else {
            self.any_depth = usize::from(spec.any_content);
            Ok(())
        }
    }

    /// The attributes of a start tag.
    fn attributes(&self, start: &BytesStart<'_>, offset: usize) -> Result<Vec<Attribute>, Error> {
        let syntax = |message: String| Error::Syntax {
            position: Position::of_offset(self.xml, offset),
            message,
        };
        start
            .attributes()
            .map(|attribute| {
                let attribute = attribute.map_err(|e| syntax(e.to_string()))?;
                let key = String::from_utf8_lossy(attribute.key.as_ref()).into_owned();
                let value = attribute
                    .unescape_value()
                    .map_err(|e| syntax(format!("attribute {key}: {e}")))?
                    .into_owned();
                let raw = String::from_utf8_lossy(&attribute.value).into_owned();
                Ok(Attribute { key, value, raw })
            })
            .collect()
    }

    fn check_attributes(
        &self,
        spec: &ElementSpec,
        ident: Option<&(&'static str, String)>,
        attributes: &[Attribute],
        offset: usize,
    ) -> Result<(), Error> {
        let fail = |message: String| {
            self.schema_error(offset, format!("{}: {message}", self.describe(spec, ident)))
        };
        for Attribute { key, value, raw } in attributes {
            if key.starts_with("xmlns") || key.contains(':') {
                continue;
            }
            let Some(attr) = spec.attrs.iter().find(|a| a.name == key) else {
                let known: Vec<&str> = spec.attrs.iter().map(|a| a.name).collect();
                let known = if known.is_empty() {
                    "none".to_owned()
                } else {
                    known.join(", ")
                };
                return Err(fail(format!("unknown attribute {key} (allowed: {known})")));
            };
            schema::check_value(attr.ty, value, raw)
                .map_err(|message| fail(format!("attribute {key}: {message}")))?;
        }
        match spec
            .attrs
            .iter()
            .find(|attr| attr.required && !attributes.iter().any(|a| a.key == attr.name))
        {
            Some(missing) => Err(fail(format!(
                "required attribute {} is missing",
                missing.name
            ))),
            None => Ok(()),
        }
    }

    fn close(&mut self) -> Result<(), Error> {
        if self.any_depth > 1 {
            self.any_depth -= 1;
            return Ok(());
        }
        self.any_depth = 0;
        let Some(frame) = self.stack.pop() else {
            return Ok(());
        };
        let fail = |message: String| {
            self.schema_error(
                frame.offset,
                format!("{} {message}", self.describe_frame(&frame)),
            )
        };
        let mut choice_names = Vec::new();
        let mut choices = 0;
        for (&(child, occurs), &count) in frame.spec.children.iter().zip(&frame.counts) {
            match occurs {
                Occurs::Required | Occurs::AtLeastOne if count == 0 => {
                    return Err(fail(format!("has no <{child}> element")))
                }
                Occurs::Choice => {
                    choice_names.push(child);
                    choices += count;
                }
                _ => {}
            }
        }
        if !choice_names.is_empty() && choices == 0 {
            return Err(fail(format!(
                "has no type element (expected one of {})",
                choice_names.join(", ")
            )));
        }
        if frame.spec.name == "ScalarVariable" {
            self.variable = None;
        }
        Ok(())
    }
}
