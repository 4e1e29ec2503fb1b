//! What an importer reads (`ModelDescription::read`): rules whose violation leaves a
//! simulation well defined give findings that name the rule and the variable, and the model
//! is returned; rules that make it ambiguous or unsafe refuse it; `parse` refuses any.
//! Each case edits the XML text of the valid arm description.

use crate::common;

use model_description::*;

fn arm_xml() -> String {
    common::arm().to_xml().unwrap()
}

/// `xml` with `from` (which must occur) replaced by `to`.
fn edited(xml: &str, from: &str, to: &str) -> String {
    assert!(xml.contains(from), "{from:?} not in the XML");
    xml.replacen(from, to, 1)
}

/// The one finding of reading `xml`, which must open with exactly that finding.
fn only_warning(xml: &str) -> Finding {
    let (md, findings) = ModelDescription::read(xml).expect("read accepts it");
    assert_eq!(md.model_name, "TwoLinkArm");
    assert_eq!(findings.len(), 1, "{findings:?}");
    assert_eq!(findings[0].severity(), Severity::Warn);
    assert_eq!(
        ModelDescription::parse(xml).unwrap_err(),
        findings[0].error,
        "parse refuses what read warns about"
    );
    findings[0].clone()
}

#[test]
fn a_clean_description_has_no_findings() {
    let (_, findings) = ModelDescription::read(&arm_xml()).unwrap();
    assert!(findings.is_empty(), "{findings:?}");
}

#[test]
fn an_output_missing_from_initial_unknowns_is_a_warning() {
    let xml = arm_xml();
    let line = xml
        .lines()
        .skip_while(|l| !l.contains("<InitialUnknowns>"))
        .find(|l| l.contains("<Unknown index=\"9\""))
        .expect("tau_f2 (index 9) is an initial unknown")
        .to_owned();
    let finding = only_warning(&edited(&xml, &format!("{line}\n"), ""));
    assert_eq!(finding.rule, Rule::InitialUnknownsComplete);
    let text = finding.to_string();
    assert!(
        text.starts_with(
            "variable 'tau_f2' (index 9): must be listed in ModelStructure/InitialUnknowns"
        ),
        "{text}"
    );
    assert!(
        text.ends_with("[rule initial-unknowns-complete, FMI 2.0 2.2.8]"),
        "{text}"
    );
}

#[test]
fn aliases_of_different_variability_are_a_warning() {
    let xml = arm_xml();
    // A discrete local that shares q1's Real value reference.
    let q1 = common::arm()
        .model_variables
        .iter()
        .find(|v| v.name == "q1")
        .unwrap()
        .value_reference;
    let alias = format!(
        "<ScalarVariable name=\"q1_sampled\" valueReference=\"{q1}\" causality=\"local\" \
         variability=\"discrete\" initial=\"calculated\"><Real/></ScalarVariable>\n  </ModelVariables>"
    );
    let finding = only_warning(&edited(&xml, "</ModelVariables>", &alias));
    assert_eq!(finding.rule, Rule::AliasVariability);
    assert!(
        finding.to_string().contains("'q1_sampled'") && finding.to_string().contains("'q1'"),
        "{finding}"
    );
}

#[test]
fn a_start_value_with_initial_calculated_is_a_warning() {
    let xml = arm_xml();
    let md = common::arm();
    let output = md.model_variables.iter().find(|v| v.name == "q2").unwrap();
    assert_eq!(output.effective_initial(), Some(Initial::Calculated));
    let tag = xml
        .lines()
        .skip_while(|l| !l.contains("name=\"q2\""))
        .find(|l| l.contains("<Real"))
        .unwrap()
        .trim()
        .to_owned();
    let with_start = tag.replacen("<Real", "<Real start=\"0.5\"", 1);
    let finding = only_warning(&edited(&xml, &tag, &with_start));
    assert_eq!(finding.rule, Rule::StartForbidden);
}

#[test]
fn ambiguous_names_are_refused() {
    let xml = arm_xml();
    let duplicate = edited(&xml, "name=\"q2\"", "name=\"q1\"");
    let error = ModelDescription::read(&duplicate).unwrap_err();
    assert!(
        error
            .to_string()
            .contains("the name is already used by variable"),
        "{error}"
    );
    let md = ModelDescription::read_unvalidated(&duplicate).unwrap();
    let refusals: Vec<Rule> = md
        .findings()
        .iter()
        .filter(|f| f.severity() == Severity::Refuse)
        .map(|f| f.rule)
        .collect();
    assert_eq!(refusals, [Rule::UniqueVariableName]);
}

#[test]
fn malformed_xml_is_refused_by_read_with_its_position() {
    let xml = edited(
        &arm_xml(),
        "<ModelVariables>",
        "<!-- a -- b --><ModelVariables>",
    );
    let error = ModelDescription::read(&xml).unwrap_err();
    let Error::Syntax { position, message } = &error else {
        panic!("{error}")
    };
    assert!(message.contains("'--' inside a comment"), "{message}");
    let line = xml[..xml.find("<!-- a").unwrap()].matches('\n').count() + 1;
    assert_eq!(position.line, line);
}
