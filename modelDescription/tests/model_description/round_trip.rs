//! Build → write → read gives back the same description, and the written XML follows the
//! XSD's element order and omits absent optional elements.

use crate::common;

use model_description::*;

#[test]
fn arm_round_trips_exactly() {
    let md = common::arm();
    md.validate().unwrap();
    let xml = md.to_xml().unwrap();
    let back = ModelDescription::parse(&xml).unwrap();
    assert_eq!(back, md);
    // Writing the parsed description again gives the identical text.
    assert_eq!(back.to_xml().unwrap(), xml);
}

#[test]
fn written_xml_has_declaration_and_xsd_element_order() {
    let xml = common::arm().to_xml().unwrap();
    assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription "));
    let order = [
        "<CoSimulation ",
        "<UnitDefinitions>",
        "<TypeDefinitions>",
        "<LogCategories>",
        "<DefaultExperiment ",
        "<ModelVariables>",
        "<ModelStructure>",
        "<Outputs>",
        "<Derivatives>",
        "<InitialUnknowns>",
    ];
    let positions: Vec<usize> = order
        .iter()
        .map(|tag| {
            xml.find(tag)
                .unwrap_or_else(|| panic!("{tag} missing in\n{xml}"))
        })
        .collect();
    assert!(
        positions.windows(2).all(|w| w[0] < w[1]),
        "{positions:?}\n{xml}"
    );
    // Root attributes in XSD order.
    let root = &xml[xml.find("<fmiModelDescription").unwrap()..xml.find("<CoSimulation").unwrap()];
    let attrs = [
        "fmiVersion=",
        "modelName=",
        "guid=",
        "description=",
        "generationTool=",
        "generationDateAndTime=",
    ];
    let at: Vec<usize> = attrs.iter().map(|a| root.find(a).unwrap()).collect();
    assert!(at.windows(2).all(|w| w[0] < w[1]), "{root}");
}

#[test]
fn absent_optional_elements_are_not_written() {
    let mut md = common::arm();
    md.model_structure.derivatives.clear();
    for v in &mut md.model_variables {
        if let VariableType::Real(r) = &mut v.ty {
            r.derivative = None;
        }
    }
    md.type_definitions.clear();
    md.model_variables.pop(); // the enumeration parameter needs the type
    for unknown in &mut md.model_structure.initial_unknowns {
        unknown.dependencies = Some(vec![10]);
    }
    md.log_categories.clear();
    md.default_experiment = None;
    let xml = md.to_xml().unwrap();
    for absent in [
        "Derivatives",
        "TypeDefinitions",
        "LogCategories",
        "DefaultExperiment",
        "VendorAnnotations",
        "ModelExchange",
        "SourceFiles",
        "Annotations",
    ] {
        assert!(!xml.contains(absent), "{absent} written:\n{xml}");
    }
    // No empty wrapper element of any kind.
    for wrapper in [
        "Outputs",
        "InitialUnknowns",
        "UnitDefinitions",
        "ModelVariables",
        "ModelStructure",
    ] {
        assert!(
            !xml.contains(&format!("<{wrapper}/>")),
            "empty {wrapper}:\n{xml}"
        );
    }
    assert_eq!(ModelDescription::parse(&xml).unwrap(), md);
}

#[test]
fn values_that_need_care_round_trip() {
    let mut md = common::arm();
    let tau1 = &mut md.model_variables[1];
    tau1.description = Some("torque <joint 1> & \"quoted\" 'x' é\n\tline 2\r".to_owned());
    if let VariableType::Real(r) = &mut tau1.ty {
        r.min = Some(f64::NEG_INFINITY);
        r.max = Some(f64::INFINITY);
        r.start = Some(0.1 + 0.2); // not exactly representable in short decimal
        r.nominal = Some(1e-300);
    }
    md.model_structure.outputs[0].dependencies = Some(Vec::new());
    md.model_structure.outputs[1].dependencies_kind =
        Some(vec![DependencyKind::Fixed, DependencyKind::Dependent]);
    md.vendor_annotations = vec![Tool {
        name: "ilcosim".to_owned(),
    }];
    md.model_variables[3].annotations = vec![Tool {
        name: "plotter".to_owned(),
    }];
    let xml = md.to_xml().unwrap();
    assert!(xml.contains("min=\"-INF\" max=\"INF\""), "{xml}");
    // Line breaks and tabs in values are character references, which conforming readers
    // keep (literal ones would be normalized to spaces).
    assert!(xml.contains("é&#10;&#9;line 2&#13;\""), "{xml}");
    assert!(xml.contains("dependencies=\"\""), "{xml}");
    assert!(
        xml.contains("dependenciesKind=\"fixed dependent\""),
        "{xml}"
    );
    let back = ModelDescription::parse(&xml).unwrap();
    assert_eq!(back, md);
    let start = back
        .variable("tau1")
        .unwrap()
        .as_real()
        .unwrap()
        .start
        .unwrap();
    assert_eq!(start.to_bits(), (0.1f64 + 0.2).to_bits());
    // An empty dependency list ("depends on nothing") stays distinct from an absent one.
    assert_eq!(back.model_structure.outputs[0].dependencies, Some(vec![]));
}

#[test]
fn lookups_find_variables() {
    let md = common::arm();
    assert_eq!(md.model_identifier(), Some("TwoLinkArm"));
    assert!(md.co_simulation().unwrap().can_serialize_fmu_state);
    assert_eq!(
        md.inputs().map(|v| v.name.as_str()).collect::<Vec<_>>(),
        ["tau1", "tau2"]
    );
    assert_eq!(md.outputs().count(), 6);
    assert_eq!(
        md.parameters().map(|v| v.name.as_str()).collect::<Vec<_>>(),
        ["m1", "friction_model"]
    );
    assert_eq!(
        md.variable_by_vr(VariableKind::Real, 5).unwrap().name,
        "dq1"
    );
    assert!(md.variable_by_vr(VariableKind::Integer, 5).is_none());
    assert_eq!(
        md.variable_by_vr(VariableKind::Enumeration, 101)
            .unwrap()
            .name,
        "friction_model"
    );
    assert_eq!(md.variable_index("q1"), Some(4));
    assert_eq!(md.variable_at(4).unwrap().name, "q1");
    assert!(md.variable_at(0).is_none());
    let fm = md.variable("friction_model").unwrap();
    assert_eq!(fm.kind(), VariableKind::Enumeration);
    assert_eq!(fm.start(), Some(StartValue::Enumeration(3)));
    let items = md.enumeration_type(fm.ty.declared_type().unwrap()).unwrap();
    assert_eq!(items.item_by_value(3).unwrap().name, "stribeck");
    assert_eq!(
        md.variable("tau1").unwrap().start(),
        Some(StartValue::Real(0.0))
    );
    assert_eq!(
        md.variable("q1").unwrap().effective_initial(),
        Some(Initial::Calculated)
    );
    assert_eq!(md.variable("tau1").unwrap().effective_initial(), None);
    assert_eq!(md.unit("N.m").unwrap().base_unit.as_ref().unwrap().kg, 1);
}
