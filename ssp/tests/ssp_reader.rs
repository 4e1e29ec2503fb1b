//! The SSP reader on the example system (`examples/two_arms`) as a `.ssd` file and packed as
//! an `.ssp`, referenced versus inline parameter sets, and the errors of bad files (no FMU
//! is run: sources only have to exist).

use std::path::{Path, PathBuf};

use ssp::{
    self, BindingSource, ConnectorKind, ConnectorRef, ConnectorType, ParameterValue, SspError,
    SystemStructure,
};
use test_support::ssd::*;
use test_support::*;

fn example(file: &str) -> Vec<u8> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/two_arms")
        .join(file);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The example with a placeholder FMU.
fn example_dir() -> SystemDir {
    SystemDir::new(
        std::str::from_utf8(&example("SystemStructure.ssd")).unwrap(),
        &[
            ("arm_b.ssv", &example("arm_b.ssv")),
            ("resources/TwoLinkArm.fmu", b"placeholder"),
        ],
    )
}

/// `structure` with every path made relative to `base`, to compare readings of the same
/// system from different places.
fn relative(mut structure: SystemStructure, base: &Path) -> SystemStructure {
    let strip = |p: &mut PathBuf| *p = p.strip_prefix(base).unwrap().to_owned();
    strip(&mut structure.file);
    for c in &mut structure.system.components {
        strip(&mut c.path);
        for b in &mut c.bindings {
            if let BindingSource::File(p) = &mut b.source {
                strip(p);
            }
        }
    }
    structure
}

#[test]
fn the_example_reads_with_components_connections_bindings_and_units() {
    let dir = example_dir();
    let ssp = ssp::read(dir.ssd()).unwrap();
    assert!(ssp.warnings.is_empty(), "{:?}", ssp.warnings);
    assert!(ssp.unpacked_dir().is_none());
    let s = &ssp.structure;
    assert_eq!((s.name.as_str(), s.version.as_str()), ("two_arms", "1.0"));
    assert_eq!((s.start_time, s.stop_time), (Some(0.0), Some(0.25)));
    let names: Vec<&str> = s
        .system
        .components
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(names, ["A", "B"]);
    let (a, b) = (&s.system.components[0], &s.system.components[1]);
    assert_eq!(a.path, dir.dir.path().join("resources/TwoLinkArm.fmu"));
    assert_eq!(a.connectors.len(), 6);
    assert_eq!(b.connectors[0].name, "tau1");
    assert_eq!(b.connectors[0].kind, ConnectorKind::Input);
    assert_eq!(
        b.connectors[0].ty,
        Some(ConnectorType::Real {
            unit: Some("N.m".into())
        })
    );
    assert_eq!(a.bindings[0].source, BindingSource::Inline);
    assert_eq!(a.bindings[0].set.parameters[0].name, "friction_model");
    assert_eq!(
        a.bindings[0].set.parameters[0].value,
        ParameterValue::Enumeration("lugre".into())
    );
    assert_eq!(
        b.bindings[0].source,
        BindingSource::File(dir.dir.path().join("arm_b.ssv"))
    );
    let m2 = &b.bindings[0].set.parameters[0];
    assert_eq!(
        (m2.name.as_str(), &m2.value),
        (
            "m2",
            &ParameterValue::Real {
                value: 3.0,
                unit: Some("kg".into())
            }
        )
    );
    assert_eq!(b.bindings[0].set.units[0].name, "kg");
    assert_eq!(s.system.connections.len(), 2);
    let c = &s.system.connections[0];
    let r = |e: &str, c: &str| ConnectorRef {
        element: Some(e.into()),
        connector: c.into(),
    };
    assert_eq!((&c.start, &c.end), (&r("A", "tau_f1"), &r("B", "tau1")));
    let nm = s.units.iter().find(|u| u.name == "N.m").unwrap();
    assert_eq!(
        (nm.base.kg, nm.base.m, nm.base.s, nm.base.factor),
        (1, 2, -2, 1.0)
    );
}

#[test]
fn an_ssp_archive_reads_like_the_ssd_next_to_its_files() {
    let dir = example_dir();
    let out = tempfile::tempdir().unwrap();
    let archive = dir.pack(out.path());
    let from_ssp = ssp::read(&archive).unwrap();
    let unpacked = from_ssp.unpacked_dir().unwrap().to_owned();
    assert!(from_ssp.structure.system.components[0]
        .path
        .starts_with(&unpacked));
    assert!(from_ssp.structure.system.components[0].path.is_file());
    let structure = from_ssp.structure.clone();
    drop(from_ssp);
    assert!(
        !unpacked.exists(),
        "the unpacked archive goes away with the Ssp"
    );
    let from_ssd = ssp::read(dir.ssd()).unwrap();
    assert_eq!(
        relative(structure, &unpacked),
        relative(from_ssd.structure, dir.dir.path())
    );
}

#[test]
fn a_referenced_ssv_gives_the_same_parameters_as_the_same_set_inline() {
    let text = String::from_utf8(example("SystemStructure.ssd")).unwrap();
    let ssv = String::from_utf8(example("arm_b.ssv")).unwrap();
    let set_start = ssv.find("<ssv:ParameterSet").unwrap();
    let inline_set = ssv[set_start..].replace(
        r#"xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues""#,
        "",
    );
    let inline = text.replace(
        r#"<ssd:ParameterBinding source="arm_b.ssv"/>"#,
        &format!("<ssd:ParameterBinding><ssd:ParameterValues>{inline_set}</ssd:ParameterValues></ssd:ParameterBinding>"),
    );
    assert_ne!(inline, text);
    let referenced = example_dir();
    let inlined = SystemDir::new(&inline, &[("resources/TwoLinkArm.fmu", b"placeholder")]);
    let a = ssp::read(referenced.ssd()).unwrap().structure;
    let b = ssp::read(inlined.ssd()).unwrap().structure;
    assert_eq!(
        a.system.components[1].bindings[0].set,
        b.system.components[1].bindings[0].set
    );
    assert_eq!(
        b.system.components[1].bindings[0].source,
        BindingSource::Inline
    );
}

#[test]
fn archive_problems_are_reported_with_the_importer_checks() {
    let out = tempfile::tempdir().unwrap();
    let no_ssd = write_zip(
        out.path(),
        "empty.ssp",
        &[Entry::File("resources/a.fmu", b"x")],
    );
    let err = ssp::read(&no_ssd).unwrap_err();
    assert!(matches!(err, SspError::MissingSsd { .. }), "{err}");
    assert_mentions(
        &err,
        &["has no SystemStructure.ssd at its root (entries: resources)"],
    );
    let escaping = write_zip(out.path(), "evil.ssp", &[Entry::File("../x.ssd", b"x")]);
    let err = ssp::read(&escaping).unwrap_err();
    assert!(matches!(err, SspError::Archive { .. }), "{err}");
    assert_mentions(
        &err,
        &["cannot unpack SSP archive", "'../x.ssd'", "could escape"],
    );
    // A source leaving the archive.
    let text = ssd(
        &format!(
            "<ssd:Elements>{}</ssd:Elements>",
            component("A", "../outside.fmu", &[], "")
        ),
        "",
    );
    let archive = write_zip(
        out.path(),
        "up.ssp",
        &[Entry::File("SystemStructure.ssd", text.as_bytes())],
    );
    let err = ssp::read(&archive).unwrap_err();
    assert_mentions(
        &err,
        &["Component 'A': source '../outside.fmu'", "could escape"],
    );
}

/// Reads `text` as an SSD with `files` next to it (and `a.fmu`).
fn read(text: &str, files: &[(&str, &[u8])]) -> Result<ssp::Ssp, SspError> {
    let mut all = vec![("a.fmu", b"x".as_slice())];
    all.extend_from_slice(files);
    let dir = SystemDir::new(text, &all);
    let result = ssp::read(dir.ssd());
    drop(dir);
    result
}

fn one_component(extra_attributes: &str, content: &str) -> String {
    ssd(
        &format!("<ssd:Elements><ssd:Component name=\"A\" source=\"a.fmu\"{extra_attributes}>{content}</ssd:Component></ssd:Elements>"),
        "",
    )
}

#[test]
fn bad_content_is_an_error_naming_the_element() {
    let binding = |b: &str| format!("<ssd:ParameterBindings>{b}</ssd:ParameterBindings>");
    for (text, want) in [
        (one_component(" type=\"application/x-ssp-definition\"", ""), "Component 'A' has type 'application/x-ssp-definition': components that are SSDs or SSPs (nested systems) are not supported"),
        (one_component(" implementation=\"ModelExchange\"", ""), "Component 'A' asks for implementation 'ModelExchange'"),
        (one_component("", "<ssd:Connectors><ssd:Connector name=\"x\" kind=\"inout\"/></ssd:Connectors>"), "Connector 'x' of Component 'A' has kind 'inout'"),
        (one_component("", "<ssd:Connectors><ssd:Connector name=\"x\" kind=\"sideways\"/></ssd:Connectors>"), "has kind 'sideways' (expected input, output, parameter or calculatedParameter)"),
        (one_component("", "<ssd:Connectors><ssd:Connector name=\"x\" kind=\"input\"/><ssd:Connector name=\"x\" kind=\"output\"/></ssd:Connectors>"), "Component 'A' has two connectors named 'x'"),
        (one_component("", &binding(&inline_binding("", &parameter("k", "Real", "fast", None)))), "Parameter 'k' of ParameterSet 'set' (ParameterBinding 1 of Component 'A'): Real value 'fast' is not a number"),
        (one_component("", &binding(&inline_binding("", &parameter("n", "Integer", "1.5", None)))), "Integer value '1.5' is not a 32-bit integer"),
        (one_component("", &binding(&inline_binding("", &parameter("b", "Boolean", "yes", None)))), "Boolean value 'yes' is not true, false, 1 or 0"),
        (one_component("", &binding("<ssd:ParameterBinding/>")), "ParameterBinding 1 of Component 'A' has neither a source nor an inline ssv:ParameterSet"),
        (one_component("", &binding("<ssd:ParameterBinding source=\"missing.ssv\"/>")), "ParameterBinding 1 of Component 'A': source 'missing.ssv' does not exist"),
        (one_component("", &binding("<ssd:ParameterBinding sourceBase=\"component\" source=\"a.fmu\"/>")), "sourceBase 'component'"),
        (one_component("", &binding("<ssd:ParameterBinding type=\"text/csv\" source=\"a.fmu\"/>")), "has type 'text/csv': only SSV parameter sets"),
        (ssd(&format!("<ssd:Elements>{}</ssd:Elements>", component("A", "http://example.com/a.fmu", &[], "")), ""), "source 'http://example.com/a.fmu' is an absolute URI (scheme 'http:')"),
        (ssd(&format!("<ssd:Elements>{0}{0}</ssd:Elements>", component("A", "a.fmu", &[], "")), ""), "System 'top' has two elements named 'A'"),
        (ssd("", "").replace("version=\"1.0\"", "version=\"2.0\""), "SystemStructureDescription has version '2.0'; only SSP 1.x is supported"),
        (ssd("", "<ssd:DefaultExperiment stopTime=\"soon\"/>"), "DefaultExperiment stopTime 'soon' is not a number"),
    ] {
        let err = read(&text, &[]).unwrap_err();
        assert!(matches!(err, SspError::Invalid { .. }), "{err}");
        assert_mentions(&err, &["SystemStructure.ssd: ", want]);
    }
}

#[test]
fn unsupported_features_and_ignored_content_surface_through_read() {
    let nested = ssd(
        "<ssd:Elements>\n<ssd:System name=\"inner\"/>\n</ssd:Elements>",
        "",
    );
    let err = read(&nested, &[]).unwrap_err();
    assert!(matches!(err, SspError::Unsupported { .. }), "{err}");
    assert_mentions(
        &err,
        &[
            "SystemStructure.ssd: line 5",
            "ssd:System 'inner' is not supported",
        ],
    );
    // An .ssv with a Binary value: the error names the .ssv file and line.
    let ssv = format!(
        "<ssv:ParameterSet version=\"1.0\" name=\"p\" {NAMESPACES}>\n<ssv:Parameters>\n<ssv:Parameter name=\"blob\"><ssv:Binary value=\"00\"/></ssv:Parameter>\n</ssv:Parameters></ssv:ParameterSet>"
    );
    let text = one_component(
        "",
        "<ssd:ParameterBindings><ssd:ParameterBinding source=\"p.ssv\"/></ssd:ParameterBindings>",
    );
    let err = read(&text, &[("p.ssv", ssv.as_bytes())]).unwrap_err();
    assert_mentions(
        &err,
        &[
            "p.ssv: line 3",
            "ssv:Binary is not supported",
            "Parameter 'blob'",
        ],
    );
    // Ignored content is returned as warnings, the rest is read.
    let text = one_component(
        "",
        "<ssd:ElementGeometry x1=\"0\" y1=\"0\" x2=\"1\" y2=\"1\"/><ssd:Annotations><ssc:Annotation type=\"com.tool\"/></ssd:Annotations>",
    );
    let ssp = read(&text, &[]).unwrap();
    assert_eq!(ssp.warnings.len(), 2, "{:?}", ssp.warnings);
    assert!(ssp
        .warnings
        .iter()
        .any(|w| w.contains("annotation of type 'com.tool'")));
    assert!(ssp
        .warnings
        .iter()
        .any(|w| w.contains("graphical information ignored: ElementGeometry ×1")));
    assert_eq!(ssp.structure.system.components.len(), 1);
}

#[test]
fn the_component_step_annotation_is_read() {
    let text = one_component(
        "",
        "<ssd:Annotations><ssc:Annotation type=\"org.ilcosim\"><ComponentStep stepSize=\"2.5e-4\"/></ssc:Annotation></ssd:Annotations>",
    );
    assert_eq!(
        read(&text, &[]).unwrap().structure.system.components[0].step_size,
        Some(2.5e-4)
    );
    let err = read(&text.replace("2.5e-4", "-1"), &[]).unwrap_err();
    assert_mentions(
        &err,
        &["Component 'A': ComponentStep stepSize '-1' is not a positive number"],
    );
}
