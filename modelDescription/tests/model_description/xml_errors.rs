//! Malformed and schema-violating modelDescription.xml: every error names the line (and
//! column) and the element, attribute or variable at fault. Expected lines are found by
//! searching the test input, independently of the parser's position bookkeeping.

use crate::common;

use model_description::{Error, ModelDescription};

/// The arm description as written by this crate: a valid, realistic base text.
fn base() -> String {
    common::arm().to_xml().unwrap()
}

/// `base()` with `from` replaced by `to` (which must occur exactly once).
fn edited(from: &str, to: &str) -> String {
    let xml = base();
    assert_eq!(xml.matches(from).count(), 1, "{from:?} is not unique");
    xml.replacen(from, to, 1)
}

/// 1-based line of the first occurrence of `needle`.
fn line_of(xml: &str, needle: &str) -> usize {
    let at = xml
        .find(needle)
        .unwrap_or_else(|| panic!("{needle:?} not in input"));
    xml[..at].matches('\n').count() + 1
}

fn parse_err(xml: &str) -> (Error, String) {
    let err = ModelDescription::parse(xml).unwrap_err();
    let text = err.to_string();
    (err, text)
}

/// Asserts a schema error at the line of `needle` whose message contains every fragment.
fn assert_schema_error(xml: &str, needle: &str, fragments: &[&str]) {
    let (err, text) = parse_err(xml);
    let Error::Schema { position, .. } = &err else {
        panic!("expected a schema error, got {err:?}");
    };
    assert_eq!(position.line, line_of(xml, needle), "{text}");
    assert!(text.contains(&format!("line {}", position.line)), "{text}");
    for fragment in fragments {
        assert!(text.contains(fragment), "{fragment:?} missing in: {text}");
    }
}

#[test]
fn not_xml_at_all() {
    let (_, text) = parse_err("this is not XML");
    assert!(
        text.contains("line 1") && text.contains("outside the root element"),
        "{text}"
    );
    let (err, text) = parse_err("");
    assert!(
        matches!(err, Error::Syntax { .. }) && text.contains("no root element"),
        "{text}"
    );
    let (err, text) = parse_err("PK\u{3}\u{4}\u{14}\0binary<");
    assert!(
        matches!(err, Error::Syntax { .. } | Error::Schema { .. }),
        "{text}"
    );
}

#[test]
fn syntax_error_names_line_and_column() {
    // A mismatched end tag on the q2 variable's element.
    let xml = edited(
        "<Real unit=\"rad\"/>\n    </ScalarVariable>\n    <ScalarVariable name=\"dq1\"",
        "<Real unit=\"rad\"/>\n    </ScalarVariabel>\n    <ScalarVariable name=\"dq1\"",
    );
    let (err, text) = parse_err(&xml);
    let Error::Syntax { position, .. } = err else {
        panic!("{text}")
    };
    assert_eq!(position.line, line_of(&xml, "</ScalarVariabel>"), "{text}");
    assert_eq!(position.column, 5, "{text}");
    assert!(text.contains("ScalarVariabel"), "{text}");
}

#[test]
fn truncated_file_names_the_unclosed_element() {
    let xml = base();
    let cut = &xml[..xml.find("<ModelStructure>").unwrap()];
    let (err, text) = parse_err(cut);
    assert!(matches!(err, Error::Syntax { .. }), "{text}");
    assert!(
        text.contains("ModelVariables") || text.contains("fmiModelDescription"),
        "{text}"
    );
}

#[test]
fn undefined_entity_and_duplicate_attribute_are_syntax_errors() {
    let xml = edited(
        "description=\"Friction model\"",
        "description=\"Friction &model;\"",
    );
    let (err, text) = parse_err(&xml);
    let Error::Syntax { position, .. } = err else {
        panic!("{text}")
    };
    assert_eq!(position.line, line_of(&xml, "&model;"), "{text}");
    let xml = edited(
        "name=\"tau2\" valueReference=\"2\"",
        "name=\"tau2\" valueReference=\"2\" valueReference=\"3\"",
    );
    let (err, text) = parse_err(&xml);
    let Error::Syntax { position, .. } = err else {
        panic!("{text}")
    };
    assert_eq!(position.line, line_of(&xml, "name=\"tau2\""), "{text}");
}

#[test]
fn invalid_utf8_is_reported_with_its_line() {
    let mut bytes = base().into_bytes();
    let at = String::from_utf8(bytes.clone())
        .unwrap()
        .find("Two-link")
        .unwrap();
    bytes[at] = 0xff;
    let err = ModelDescription::parse_bytes(&bytes).unwrap_err();
    let Error::Syntax { position, message } = &err else {
        panic!("{err:?}")
    };
    assert_eq!(position.line, 2);
    assert!(message.contains("UTF-8"), "{err}");
}

#[test]
fn wrong_root_element() {
    let xml = "<?xml version=\"1.0\"?>\n<SystemStructureDescription version=\"1.0\" name=\"s\"/>";
    assert_schema_error(
        xml,
        "<SystemStructureDescription",
        &[
            "root element is <SystemStructureDescription>",
            "fmiModelDescription",
        ],
    );
}

#[test]
fn fmi_1_and_3_are_named_as_such() {
    let fmi1 = "<?xml version=\"1.0\"?>\n<fmiModelDescription fmiVersion=\"1.0\" modelName=\"m\" modelIdentifier=\"m\" guid=\"{x}\" numberOfContinuousStates=\"0\" numberOfEventIndicators=\"0\"/>";
    assert_schema_error(
        fmi1,
        "<fmiModelDescription",
        &["FMI 1.0", "fmiVersion=\"1.0\"", "only FMI 2.0"],
    );
    let fmi3 = "<?xml version=\"1.0\"?>\n\n<fmiModelDescription fmiVersion=\"3.0\" modelName=\"m\" instantiationToken=\"{x}\"><ModelVariables/></fmiModelDescription>";
    assert_schema_error(fmi3, "<fmiModelDescription", &["FMI 3.0", "only FMI 2.0"]);
    let other = edited("fmiVersion=\"2.0\"", "fmiVersion=\"2.1\"");
    assert_schema_error(
        &other,
        "fmiVersion",
        &["fmiVersion=\"2.1\" is not supported"],
    );
}

#[test]
fn missing_required_attributes_name_attribute_and_element() {
    let xml = edited(" valueReference=\"4\"", "");
    assert_schema_error(
        &xml,
        "name=\"q2\"",
        &[
            "<ScalarVariable name=\"q2\">",
            "variable index 5",
            "required attribute valueReference is missing",
        ],
    );
    let xml = edited(" guid=\"{5b3c2a4e-1d2f-4a6b-9c8d-7e6f5a4b3c2d}\"", "");
    assert_schema_error(
        &xml,
        "<fmiModelDescription",
        &["<fmiModelDescription>", "guid"],
    );
    let xml = edited(
        "<CoSimulation modelIdentifier=\"TwoLinkArm\"",
        "<CoSimulation",
    );
    assert_schema_error(
        &xml,
        "<CoSimulation",
        &["<CoSimulation>", "modelIdentifier"],
    );
    let xml = edited(
        "<Enumeration declaredType=\"FrictionModel\" start=\"3\"/>",
        "<Enumeration start=\"3\"/>",
    );
    assert_schema_error(
        &xml,
        "<Enumeration start=",
        &[
            "<Enumeration> of variable 'friction_model' (index 11)",
            "declaredType",
        ],
    );
    let xml = edited(
        "<Unknown index=\"9\" dependencies=\"10 11\"/>",
        "<Unknown dependencies=\"10 11\"/>",
    );
    assert_schema_error(
        &xml,
        "<Unknown dependencies=\"10 11\"/>",
        &["<Unknown>", "index"],
    );
}

#[test]
fn malformed_attribute_values_are_named() {
    let cases = [
        (
            "valueReference=\"4\"",
            "valueReference=\"-4\"",
            &["variable index 5", "valueReference", "'-4'", "unsigned"][..],
        ),
        (
            "<Real unit=\"kg\" start=\"1.0\"/>",
            "<Real unit=\"kg\" start=\"one\"/>",
            &[
                "of variable 'm1' (index 10)",
                "attribute start",
                "'one'",
                "xs:double",
            ][..],
        ),
        (
            "name=\"tau1\" valueReference=\"1\" causality=\"input\"",
            "name=\"tau1\" valueReference=\"1\" causality=\"inputt\"",
            &[
                "'inputt'",
                "parameter, calculatedParameter, input, output, local, independent",
            ][..],
        ),
        (
            "canSerializeFMUstate=\"true\"",
            "canSerializeFMUstate=\"yes\"",
            &["<CoSimulation>", "canSerializeFMUstate", "xs:boolean"][..],
        ),
        (
            "generationDateAndTime=\"2024-05-01T12:30:00Z\"",
            "generationDateAndTime=\"2024-05-01 12:30\"",
            &["generationDateAndTime", "xs:dateTime"][..],
        ),
        (
            "<Unknown index=\"5\" dependencies=\"2 3\"/>",
            "<Unknown index=\"5\" dependencies=\"2, 3\"/>",
            &["dependencies", "'2, 3'", "list of unsigned"][..],
        ),
        (
            "<Item name=\"lugre\" value=\"4\"/>",
            "<Item name=\"lugre\" value=\"4.5\"/>",
            &["<Item name=\"lugre\">", "value", "xs:int"][..],
        ),
    ];
    for (from, to, fragments) in cases {
        let xml = edited(from, to);
        assert_schema_error(&xml, to, fragments);
    }
}

#[test]
fn unknown_attributes_and_elements_are_named() {
    let xml = edited(
        "name=\"q1\" valueReference=\"3\"",
        "name=\"q1\" valueRef=\"3\"",
    );
    assert_schema_error(
        &xml,
        "valueRef=",
        &["unknown attribute valueRef", "variable index 4"],
    );
    let xml = edited("<Outputs>", "<Output>").replacen("</Outputs>", "</Output>", 1);
    assert_schema_error(
        &xml,
        "<Output>",
        &[
            "unexpected element <Output> inside <ModelStructure>",
            "Outputs, Derivatives, InitialUnknowns",
        ],
    );
    let xml = edited(
        "<Real unit=\"rad/s\" derivative=\"4\"/>",
        "<Real unit=\"rad/s\" derivative=\"4\"/><Integer/>",
    );
    assert_schema_error(
        &xml,
        "<Integer/>",
        &["variable index 6", "more than one type element"],
    );
    let xml = edited(
        "<DefaultExperiment ",
        "<DefaultExperiment stopTime=\"2\"/><DefaultExperiment ",
    );
    assert_schema_error(
        &xml,
        "<DefaultExperiment startTime",
        &["more than one DefaultExperiment"],
    );
}

#[test]
fn missing_elements_are_named() {
    let xml = edited(
        "\n      <Real unit=\"N.m\"/>\n    </ScalarVariable>\n    <ScalarVariable name=\"tau_f2\"",
        "\n    </ScalarVariable>\n    <ScalarVariable name=\"tau_f2\"",
    );
    assert_schema_error(
        &xml,
        "name=\"tau_f1\"",
        &[
            "<ScalarVariable name=\"tau_f1\"> (variable index 8)",
            "no type element",
            "Real, Integer, Boolean, String, Enumeration",
        ],
    );
    let xml = base();
    let start = xml.find("  <ModelStructure>").unwrap();
    let end = xml.find("</ModelStructure>\n").unwrap() + "</ModelStructure>\n".len();
    let without = format!("{}{}", &xml[..start], &xml[end..]);
    assert_schema_error(
        &without,
        "<fmiModelDescription",
        &["no <ModelStructure> element"],
    );
    let xml = edited("<Item name=\"none\" value=\"1\"/>\n        <Item name=\"coulomb_viscous\" value=\"2\"/>\n        <Item name=\"stribeck\" value=\"3\"/>\n        <Item name=\"lugre\" value=\"4\"/>", "");
    assert_schema_error(
        &xml,
        "<Enumeration>",
        &["<Enumeration>", "no <Item> element"],
    );
}

#[test]
fn empty_model_variables_is_a_schema_error() {
    let xml = base();
    let start = xml.find("<ModelVariables>").unwrap() + "<ModelVariables>".len();
    let end = xml.find("  </ModelVariables>").unwrap();
    let emptied = format!("{}\n{}", &xml[..start], &xml[end..]);
    assert_schema_error(
        &emptied,
        "<ModelVariables>",
        &["<ModelVariables> has no <ScalarVariable> element"],
    );
}

#[test]
fn stray_text_is_rejected() {
    let xml = edited(
        "<Real unit=\"rad/s\" derivative=\"4\"/>",
        "<Real unit=\"rad/s\" derivative=\"4\"/>oops",
    );
    assert_schema_error(
        &xml,
        "oops",
        &["unexpected text 'oops'", "<ScalarVariable name=\"dq1\">"],
    );
}

#[test]
fn semantic_errors_from_a_file_name_the_variable() {
    // Syntax and schema are fine; the FMI rules are not.
    let xml = edited(
        "name=\"m1\" valueReference=\"100\" causality=\"parameter\" variability=\"fixed\"",
        "name=\"m1\" valueReference=\"100\" causality=\"parameter\" variability=\"continuous\"",
    );
    let (err, text) = parse_err(&xml);
    assert!(
        matches!(&err, Error::Variable { name, index: 10, .. } if name == "m1"),
        "{err:?}"
    );
    assert!(
        text.contains("causality=\"parameter\" with variability=\"continuous\" is not allowed"),
        "{text}"
    );
}

/// Regressions found by the mutation property test: inputs the schema pass used to let
/// through to the deserializer, which then failed without a position.
#[test]
fn characters_and_references_the_deserializer_cannot_take_are_located() {
    let xml = edited("<Real unit=\"N.m\" start=\"0.0\"/>\n    </ScalarVariable>\n    <ScalarVariable name=\"tau2\"", "<Real unit=\"N.m\" start=\"0.0\"/>\u{c}\n    </ScalarVariable>\n    <ScalarVariable name=\"tau2\"");
    let (err, text) = parse_err(&xml);
    let Error::Syntax { position, .. } = err else {
        panic!("{text}")
    };
    assert_eq!(position.line, line_of(&xml, "\u{c}"), "{text}");
    assert!(text.contains("U+000C is not allowed in XML"), "{text}");

    let xml = edited(
        "<Real unit=\"rad/s\" derivative=\"4\"/>",
        "<Real unit=\"rad/s\" derivative=\"4\"/>&bogus;",
    );
    // An undefined entity is not well-formed XML (XML 1.0 section 4.1, WFC: Entity
    // Declared), whatever the schema says about text there.
    let (err, text) = parse_err(&xml);
    let Error::Syntax { position, .. } = err else {
        panic!("{text}")
    };
    assert_eq!(position.line, line_of(&xml, "&bogus;"), "{text}");
    assert!(
        text.contains("&bogus; refers to an undefined entity"),
        "{text}"
    );
    let xml = edited(
        "<Real unit=\"rad/s\" derivative=\"4\"/>",
        "<Real unit=\"rad/s\" derivative=\"4\"/><![CDATA[ ]]>",
    );
    assert_schema_error(&xml, "<![CDATA[", &["unexpected text '<![CDATA[ ]]>'"]);

    let xml = edited(
        "name=\"q2\" valueReference=\"4\"",
        "name=\"q2\" valueReference=\"&#10;4\"",
    );
    assert_schema_error(&xml, "name=\"q2\"", &["valueReference", "unsigned"]);
    let xml = edited(
        "<Unknown index=\"5\" dependencies=\"2 3\"/>",
        "<Unknown index=\"5\" dependencies=\"&#10;2 3\"/>",
    );
    assert_schema_error(
        &xml,
        "dependencies=\"&#10;",
        &["dependencies", "list of unsigned integers"],
    );
    // Plain whitespace around numbers is XSD whitespace collapsing and accepted.
    let xml = edited(
        "name=\"q2\" valueReference=\"4\"",
        "name=\"q2\" valueReference=\" 4\n\"",
    );
    assert_eq!(
        ModelDescription::parse(&xml)
            .unwrap()
            .variable("q2")
            .unwrap()
            .value_reference,
        4
    );
}

#[test]
fn elements_out_of_xsd_order_are_named() {
    let xml = base();
    let experiment = xml
        .lines()
        .find(|l| l.contains("<DefaultExperiment"))
        .unwrap()
        .to_owned()
        + "\n";
    let moved = xml.replacen(&experiment, "", 1).replacen(
        "  <ModelStructure>",
        &format!("{experiment}  <ModelStructure>"),
        1,
    );
    assert_schema_error(
        &moved,
        "<DefaultExperiment",
        &["<DefaultExperiment> must come before <ModelVariables> inside <fmiModelDescription>"],
    );
    let xml = edited(
        "<BaseUnit rad=\"1\"/>\n      <DisplayUnit name=\"deg\" factor=\"57.29577951308232\"/>",
        "<DisplayUnit name=\"deg\" factor=\"57.29577951308232\"/>\n      <BaseUnit rad=\"1\"/>",
    );
    assert_schema_error(
        &xml,
        "<BaseUnit rad=\"1\"/>",
        &["<BaseUnit> must come before <DisplayUnit> inside <Unit name=\"rad\">"],
    );
}
