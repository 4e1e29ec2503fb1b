//! Tests of the structure pass.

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
        all.contains("line 7, column 20: annotation of type 'com.example.tool' in Annotations in Component 'A'"),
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
