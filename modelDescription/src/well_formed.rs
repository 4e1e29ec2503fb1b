//! [`check_well_formed`]: the well-formedness constraints of XML 1.0 that quick-xml's
//! tokenizer does not enforce itself, checked before a document is read, so that cosim
//! refuses what every strict XML parser (expat, libxml2, Xerces) refuses: `--` inside a
//! comment, a comment ending in `-`, names that are not XML Names, repeated attributes, `<`
//! in an attribute value, undefined entity references and character references to
//! non-characters, `]]>` in text, an XML declaration that is not at the very start, a
//! processing instruction named `xml`, text, CDATA or a second element outside the root
//! element, and characters outside the XML `Char` production. Tag nesting, quoting and the
//! rest of the syntax are quick-xml's own checks.
//!
//! Used for modelDescription.xml ([`crate::ModelDescription::parse`]) and by cosim's SSP
//! reader for .ssd and .ssv files.

use crate::error::Position;
use crate::xsd::is_xml_char;
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use std::collections::HashSet;

/// A violation of XML 1.0 well-formedness: where and what.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NotWellFormed {
    /// Where in the text (line and column of the construct).
    pub position: Position,
    /// What is wrong.
    pub message: String,
}

/// `NameStartChar` of XML 1.0 (fifth edition).
fn is_name_start(c: char) -> bool {
    matches!(c,
        ':' | 'A'..='Z' | '_' | 'a'..='z'
        | '\u{C0}'..='\u{D6}' | '\u{D8}'..='\u{F6}' | '\u{F8}'..='\u{2FF}'
        | '\u{370}'..='\u{37D}' | '\u{37F}'..='\u{1FFF}' | '\u{200C}'..='\u{200D}'
        | '\u{2070}'..='\u{218F}' | '\u{2C00}'..='\u{2FEF}' | '\u{3001}'..='\u{D7FF}'
        | '\u{F900}'..='\u{FDCF}' | '\u{FDF0}'..='\u{FFFD}' | '\u{10000}'..='\u{EFFFF}')
}

/// `NameChar` of XML 1.0 (fifth edition).
fn is_name_char(c: char) -> bool {
    is_name_start(c)
        || matches!(c, '-' | '.' | '0'..='9' | '\u{B7}' | '\u{300}'..='\u{36F}' | '\u{203F}'..='\u{2040}')
}

/// Whether `name` is an XML `Name`.
fn is_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(is_name_start) && chars.all(is_name_char)
}

/// Checks a reference `&name;` (without `&` and `;`): a predefined entity, or a character
/// reference to a character XML allows; any entity name when `doctype` (the document has an
/// internal DTD subset, which may declare entities).
fn check_reference(name: &str, doctype: bool) -> Result<(), String> {
    if let Some(number) = name.strip_prefix('#') {
        let code = match number.strip_prefix('x') {
            Some(hex) => u32::from_str_radix(hex, 16),
            None => number.parse::<u32>(),
        };
        let digits_ok = !number.is_empty()
            && match number.strip_prefix('x') {
                Some(hex) => !hex.is_empty() && hex.bytes().all(|b| b.is_ascii_hexdigit()),
                None => number.bytes().all(|b| b.is_ascii_digit()),
            };
        return match code.ok().and_then(char::from_u32) {
            Some(c) if digits_ok && is_xml_char(c) => Ok(()),
            _ => Err(format!(
                "&{name}; is not a reference to a character XML allows"
            )),
        };
    }
    if matches!(name, "lt" | "gt" | "amp" | "apos" | "quot") || (doctype && is_name(name)) {
        Ok(())
    } else {
        Err(format!(
            "&{name}; refers to an undefined entity (XML predefines lt, gt, amp, apos, quot)"
        ))
    }
}

/// Checks the references in raw text (attribute value or character data).
fn check_references(raw: &str, doctype: bool) -> Result<(), String> {
    let mut rest = raw;
    while let Some(at) = rest.find('&') {
        let after = &rest[at + 1..];
        let Some(end) = after.find(';') else {
            return Err("'&' that does not start a reference (write &amp;)".to_owned());
        };
        check_reference(&after[..end], doctype)?;
        rest = &after[end + 1..];
    }
    Ok(())
}

/// The checks of one start tag: its name, each attribute name, no repeats, no `<` in a
/// value, valid references.
/// The most attributes, namespace declarations included, that one element may have: the
/// later stages resolve names per attribute against the element's declarations, which is
/// quadratic in their number (10^5 took minutes), and no FMI or SSP element needs more than
/// a few dozen.
pub const MAX_ATTRIBUTES_PER_ELEMENT: usize = 1000;

fn check_start(start: &BytesStart, doctype: bool) -> Result<(), String> {
    let name = String::from_utf8_lossy(start.name().as_ref()).into_owned();
    if !is_name(&name) {
        return Err(format!("<{name}>: '{name}' is not an XML name"));
    }
    let mut seen = HashSet::new();
    for (count, attribute) in start.attributes().with_checks(false).enumerate() {
        if count == MAX_ATTRIBUTES_PER_ELEMENT {
            return Err(format!(
                "<{name}> has more than the limit of {MAX_ATTRIBUTES_PER_ELEMENT} attributes \
                 (namespace declarations included)"
            ));
        }
        let attribute = attribute.map_err(|e| format!("<{name}>: {e}"))?;
        let key = String::from_utf8_lossy(attribute.key.as_ref()).into_owned();
        if !is_name(&key) {
            return Err(format!("<{name}>: attribute '{key}' is not an XML name"));
        }
        if !seen.insert(key.clone()) {
            return Err(format!("<{name}>: attribute '{key}' is given twice"));
        }
        let value = String::from_utf8_lossy(&attribute.value);
        if value.contains('<') {
            return Err(format!(
                "<{name}>: the value of '{key}' contains '<' (write &lt;)"
            ));
        }
        check_references(&value, doctype)
            .map_err(|e| format!("<{name}> attribute '{key}': {e}"))?;
    }
    Ok(())
}

/// Checks that `xml` (without a byte order mark) is well-formed XML 1.0, as far as quick-xml
/// does not check it itself (see the module docs of `well_formed`).
pub fn check_well_formed(xml: &str) -> Result<(), NotWellFormed> {
    let fail = |offset: usize, message: String| NotWellFormed {
        position: Position::of_offset(xml, offset),
        message,
    };
    if let Some((offset, c)) = xml.char_indices().find(|&(_, c)| !is_xml_char(c)) {
        return Err(fail(
            offset,
            format!("character U+{:04X} is not allowed in XML", u32::from(c)),
        ));
    }
    let mut reader = Reader::from_str(xml);
    let mut depth = 0usize;
    let mut roots = 0usize;
    let mut doctype = false;
    loop {
        let before = usize::try_from(reader.buffer_position()).unwrap_or(usize::MAX);
        let event = reader.read_event().map_err(|e| {
            let at = usize::try_from(reader.error_position()).unwrap_or(usize::MAX);
            fail(at, e.to_string())
        })?;
        // The construct starts after any whitespace the event's text would hold.
        let rest = xml.get(before..).unwrap_or_default();
        let offset = before + (rest.len() - rest.trim_start().len());
        let outside = depth == 0;
        let result = match &event {
            Event::Start(start) | Event::Empty(start) => {
                if outside {
                    roots += 1;
                }
                if outside && roots > 1 {
                    Err("a second root element (a document has exactly one)".to_owned())
                } else {
                    check_start(start, doctype)
                }
            }
            Event::Comment(text) => {
                let text = String::from_utf8_lossy(text);
                if text.contains("--") {
                    Err(
                        "'--' inside a comment (XML 1.0 allows it only in the closing '-->')"
                            .to_owned(),
                    )
                } else if text.ends_with('-') {
                    Err("a comment ends in '--->' ('-' before the closing '-->')".to_owned())
                } else {
                    Ok(())
                }
            }
            Event::Decl(_) if before != 0 => Err(
                "an XML declaration '<?xml ...?>' that is not at the very start of the document"
                    .to_owned(),
            ),
            Event::PI(pi) => {
                let target = String::from_utf8_lossy(pi.target()).into_owned();
                if target.eq_ignore_ascii_case("xml") {
                    Err(format!(
                        "a processing instruction named '{target}' (reserved for the XML declaration)"
                    ))
                } else if !is_name(&target) {
                    Err(format!(
                        "processing instruction target '{target}' is not an XML name"
                    ))
                } else {
                    Ok(())
                }
            }
            Event::DocType(text) => {
                if roots > 0 {
                    Err("a DOCTYPE after the root element".to_owned())
                } else {
                    // An internal subset may declare entities.
                    doctype = String::from_utf8_lossy(text).contains('[');
                    Ok(())
                }
            }
            Event::Text(text) => {
                let raw = String::from_utf8_lossy(text);
                if outside && !raw.trim_matches([' ', '\t', '\r', '\n']).is_empty() {
                    Err("text outside the root element".to_owned())
                } else if raw.contains("]]>") {
                    Err("']]>' in text (allowed only to end a CDATA section)".to_owned())
                } else {
                    Ok(())
                }
            }
            Event::GeneralRef(name) => {
                if outside {
                    Err("a reference outside the root element".to_owned())
                } else {
                    check_reference(&String::from_utf8_lossy(name), doctype)
                }
            }
            Event::CData(_) if outside => {
                Err("a CDATA section outside the root element".to_owned())
            }
            Event::End(_) => {
                depth = depth.saturating_sub(1);
                Ok(())
            }
            Event::Eof => break,
            _ => Ok(()),
        };
        result.map_err(|message| fail(offset, message))?;
        if let Event::Start(_) = event {
            depth += 1;
        }
    }
    if roots == 0 {
        return Err(fail(
            xml.len(),
            "the document has no root element".to_owned(),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error(xml: &str) -> (usize, usize, String) {
        let e = check_well_formed(xml).expect_err(xml);
        (e.position.line, e.position.column, e.message)
    }

    #[test]
    fn well_formed_documents_pass() {
        for xml in [
            "<a/>",
            "<?xml version=\"1.0\"?>\n<!-- a - b -->\n<a x=\"&lt;&#60;&#x3C;\">t &amp; <![CDATA[a]]b <c>]]></a>\n",
            "<!DOCTYPE a [<!ENTITY e \"v\">]><a>&e;</a>",
            "<a><?pi data?><b:c xmlns:b=\"u\" b:d=\"1\"/></a><!-- after -->",
        ] {
            assert_eq!(check_well_formed(xml), Ok(()), "{xml}");
        }
    }

    #[test]
    fn violations_name_line_column_and_the_rule() {
        let cases: &[(&str, (usize, usize), &str)] = &[
            (
                "<a>\n  <!-- x -- y -->\n</a>",
                (2, 3),
                "'--' inside a comment",
            ),
            ("<a><!-- x ---></a>", (1, 4), "ends in '--->'"),
            (
                "<a b=\"1\" b=\"2\"/>",
                (1, 1),
                "attribute 'b' is given twice",
            ),
            ("<a b=\"x<y\"/>", (1, 1), "contains '<'"),
            ("<a b=\"&nbsp;\"/>", (1, 1), "undefined entity"),
            ("<a>&#0;</a>", (1, 4), "not a reference to a character"),
            ("<a>x ]]> y</a>", (1, 4), "']]>' in text"),
            (
                "\n<?xml version=\"1.0\"?><a/>",
                (2, 1),
                "not at the very start",
            ),
            (
                "<a><?XML x?></a>",
                (1, 4),
                "reserved for the XML declaration",
            ),
            ("<a/><b/>", (1, 5), "second root element"),
            ("<a/>x", (1, 5), "text outside the root element"),
            ("<1a/>", (1, 1), "is not an XML name"),
            ("", (1, 1), "no root element"),
            ("<a>\u{1}</a>", (1, 4), "U+0001"),
        ];
        for &(xml, (line, column), want) in cases {
            let (l, c, message) = error(xml);
            assert!(message.contains(want), "{xml:?}: {message}");
            assert_eq!((l, c), (line, column), "{xml:?}: {message}");
        }
    }
}
