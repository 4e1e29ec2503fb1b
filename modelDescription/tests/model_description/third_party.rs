//! Reading a hand-written description in the style of the Modelica Reference-FMUs and of
//! commercial exporters (ME and CS, vendor annotations with foreign content, comments,
//! namespaces, explicit defaults, CRLF line ends, byte order mark).

use model_description::*;

const SPRING_DAMPER: &str = "\u{feff}<?xml version=\"1.0\" encoding=\"UTF-8\"?>\r
<!-- exported by a fictitious tool -->\r
<fmiModelDescription\r
  xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\r
  fmiVersion=\"2.0\"\r
  modelName=\"Mechanics.SpringDamper\"\r
  guid=\"{0a1b2c3d-4e5f-6071-8293-a4b5c6d7e8f9}\"\r
  description=\"Mass on a spring &amp; damper\"\r
  author=\"Jane Doe\"\r
  version=\"1.2\"\r
  copyright=\"(c) 2024\"\r
  license=\"BSD-2-Clause\"\r
  generationTool=\"FictiTool 7\"\r
  generationDateAndTime=\"2024-03-05T08:09:10+01:00\"\r
  variableNamingConvention=\"structured\"\r
  numberOfEventIndicators=\"0\">\r
  <ModelExchange modelIdentifier=\"SpringDamper\" completedIntegratorStepNotNeeded=\"true\"\r
      canGetAndSetFMUstate=\"false\"/>\r
  <CoSimulation modelIdentifier=\"SpringDamper\" canHandleVariableCommunicationStepSize=\"1\"\r
      maxOutputDerivativeOrder=\"1\" canInterpolateInputs=\"true\" needsExecutionTool=\"false\">\r
    <SourceFiles><File name=\"model.c\"/><File name=\"solver/euler.c\"/></SourceFiles>\r
  </CoSimulation>\r
  <UnitDefinitions>\r
    <Unit name=\"m\"><BaseUnit m=\"1\"/><DisplayUnit name=\"mm\" factor=\"1000\"/></Unit>\r
    <Unit name=\"m/s\"><BaseUnit m=\"1\" s=\"-1\"/></Unit>\r
    <Unit name=\"N\"><BaseUnit kg=\"1\" m=\"1\" s=\"-2\"/></Unit>\r
    <Unit name=\"degC\"><BaseUnit K=\"1\" offset=\"273.15\"/></Unit>\r
    <Unit name=\"1\"/>\r
    <Unit name=\"s\"><BaseUnit s=\"1\"/></Unit>\r
  </UnitDefinitions>\r
  <TypeDefinitions>\r
    <SimpleType name=\"Position\" description=\"A length\"><Real quantity=\"Length\" unit=\"m\" displayUnit=\"mm\" min=\"-10\" max=\"10\"/></SimpleType>\r
    <SimpleType name=\"Mode\"><Enumeration quantity=\"Mode\"><Item name=\"off\" value=\"0\" description=\"switched off\"/><Item name=\"on\" value=\"1\"/></Enumeration></SimpleType>\r
    <SimpleType name=\"Count\"><Integer min=\"0\"/></SimpleType>\r
  </TypeDefinitions>\r
  <LogCategories>\r
    <Category name=\"logAll\"/>\r
    <Category name=\"logError\" description=\"Errors only\"/>\r
  </LogCategories>\r
  <DefaultExperiment startTime=\"0.0\" stopTime=\"10\" tolerance=\"1E-6\" stepSize=\"0.01\"/>\r
  <VendorAnnotations>\r
    <Tool name=\"FictiTool\"><Settings solver=\"euler\"><Option key=\"a\">text &lt;b&gt;</Option></Settings></Tool>\r
  </VendorAnnotations>\r
  <ModelVariables>\r
    <!-- index 1 -->\r
    <ScalarVariable name=\"time\" valueReference=\"0\" causality=\"independent\" variability=\"continuous\"><Real unit=\"s\"/></ScalarVariable>\r
    <ScalarVariable name=\"mass.x\" valueReference=\"1\" causality=\"output\" initial=\"exact\" description=\"Position\">\r
      <Real declaredType=\"Position\" start=\"0.5\"/>\r
      <Annotations><Tool name=\"FictiTool\"><Plot color=\"red\"/></Tool></Annotations>\r
    </ScalarVariable>\r
    <ScalarVariable name=\"mass.v\" valueReference=\"2\" causality=\"local\" initial=\"exact\">\r
      <Real unit=\"m/s\" start=\"0\" derivative=\"2\" reinit=\"false\"/>\r
    </ScalarVariable>\r
    <!-- comments between list items must not end the list -->\r
    <?tool-instruction keep?>\r
    <ScalarVariable name=\"der(mass.v)\" valueReference=\"3\"><Real derivative=\"3\"/></ScalarVariable>\r
    <ScalarVariable name=\"spring.c\" valueReference=\"4\" causality=\"parameter\" variability=\"tunable\">\r
      <Real unit=\"N/m\" start=\"1e3\" min=\"0\" nominal=\"1000\"/>\r
    </ScalarVariable>\r
    <ScalarVariable name=\"F_ext\" valueReference=\"5\" causality=\"input\" canHandleMultipleSetPerTimeInstant=\"false\">\r
      <Real unit=\"N\" start=\"0\"/>\r
    </ScalarVariable>\r
    <ScalarVariable name=\"mode\" valueReference=\"0\" causality=\"parameter\" variability=\"fixed\"><Enumeration declaredType=\"Mode\" start=\"1\"/></ScalarVariable>\r
    <ScalarVariable name=\"bounces\" valueReference=\"1\" causality=\"output\" variability=\"discrete\"><Integer declaredType=\"Count\"/></ScalarVariable>\r
    <ScalarVariable name=\"enabled\" valueReference=\"0\" causality=\"input\" variability=\"discrete\"><Boolean start=\"true\"/></ScalarVariable>\r
    <ScalarVariable name=\"label\" valueReference=\"0\" causality=\"parameter\" variability=\"fixed\"><String start=\"a &quot;b&quot;\"/></ScalarVariable>\r
    <ScalarVariable name=\"x_alias\" valueReference=\"1\" causality=\"local\" initial=\"calculated\"><Real declaredType=\"Position\"/></ScalarVariable>\r
  </ModelVariables>\r
  <ModelStructure>\r
    <Outputs>\r
      <Unknown index=\"2\" dependencies=\"\"/>\r
      <!-- discrete output -->\r
      <Unknown index=\"8\"/>\r
    </Outputs>\r
    <Derivatives>\r
      <Unknown index=\"3\" dependencies=\"4\"/>\r
      <Unknown index=\"4\" dependencies=\"2 5 6\" dependenciesKind=\"dependent fixed constant\"/>\r
    </Derivatives>\r
    <InitialUnknowns>\r
      <Unknown index=\"4\"/>\r
      <Unknown index=\"8\"/>\r
    </InitialUnknowns>\r
  </ModelStructure>\r
</fmiModelDescription>\r
";

#[test]
fn reads_every_part_of_a_third_party_description() {
    // "N/m" is used but not defined: a unit check failure would make this fail, so the
    // description first gets the unit it needs.
    let xml = SPRING_DAMPER.replace(
        "<Unit name=\"1\"/>",
        "<Unit name=\"1\"/><Unit name=\"N/m\"><BaseUnit kg=\"1\" s=\"-2\"/></Unit>",
    );
    let md = ModelDescription::parse(&xml).unwrap();
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.model_name, "Mechanics.SpringDamper");
    assert_eq!(md.description.as_deref(), Some("Mass on a spring & damper"));
    assert_eq!(md.author.as_deref(), Some("Jane Doe"));
    assert_eq!(md.license.as_deref(), Some("BSD-2-Clause"));
    assert_eq!(
        md.generation_date_and_time.as_ref().map(DateTime::as_str),
        Some("2024-03-05T08:09:10+01:00")
    );
    assert_eq!(
        md.variable_naming_convention,
        VariableNamingConvention::Structured
    );
    assert_eq!(md.number_of_event_indicators, Some(0));

    let me = md.model_exchange.as_ref().unwrap();
    assert!(me.completed_integrator_step_not_needed && !me.can_get_and_set_fmu_state);
    let cs = md.co_simulation().unwrap();
    assert!(cs.can_handle_variable_communication_step_size && cs.can_interpolate_inputs);
    assert!(!cs.needs_execution_tool);
    assert_eq!(cs.max_output_derivative_order, 1);
    assert_eq!(cs.source_files.len(), 2);
    assert_eq!(cs.source_files[1].name, "solver/euler.c");
    assert_eq!(md.model_identifier(), Some("SpringDamper"));

    let mm = &md.unit("m").unwrap().display_units[0];
    assert_eq!(
        (mm.name.as_str(), mm.factor, mm.offset),
        ("mm", 1000.0, 0.0)
    );
    let deg_c = md.unit("degC").unwrap().base_unit.as_ref().unwrap();
    assert_eq!((deg_c.k, deg_c.factor, deg_c.offset), (1, 1.0, 273.15));
    assert!(md.unit("1").unwrap().base_unit.is_none());

    let position = md.simple_type("Position").unwrap();
    assert_eq!(position.description.as_deref(), Some("A length"));
    match &position.ty {
        SimpleTypeKind::Real(r) => {
            assert_eq!(r.display_unit.as_deref(), Some("mm"));
            assert_eq!((r.min, r.max), (Some(-10.0), Some(10.0)));
        }
        other => panic!("Position is {other:?}"),
    }
    let mode = md.enumeration_type("Mode").unwrap();
    assert_eq!(mode.items.len(), 2);
    assert_eq!(mode.items[0].description.as_deref(), Some("switched off"));
    assert_eq!(
        md.log_categories[1].description.as_deref(),
        Some("Errors only")
    );
    let experiment = md.default_experiment.as_ref().unwrap();
    assert_eq!(experiment.tolerance, Some(1e-6));
    assert_eq!(experiment.stop_time, Some(10.0));
    assert_eq!(md.vendor_annotations[0].name, "FictiTool");

    assert_eq!(md.model_variables.len(), 11);
    let x = md.variable("mass.x").unwrap();
    assert_eq!(
        x.variability,
        Variability::Continuous,
        "default variability"
    );
    assert_eq!(x.initial, Some(Initial::Exact));
    assert_eq!(x.annotations[0].name, "FictiTool");
    assert_eq!(x.start(), Some(StartValue::Real(0.5)));
    let der = md.variable("der(mass.v)").unwrap();
    assert_eq!(der.causality, Causality::Local, "default causality");
    assert_eq!(der.as_real().unwrap().derivative, Some(3));
    let c = md.variable("spring.c").unwrap().as_real().unwrap();
    assert_eq!(
        (c.start, c.min, c.nominal),
        (Some(1000.0), Some(0.0), Some(1000.0))
    );
    assert_eq!(
        md.variable("F_ext")
            .unwrap()
            .can_handle_multiple_set_per_time_instant,
        Some(false)
    );
    assert_eq!(
        md.variable("mode").unwrap().start(),
        Some(StartValue::Enumeration(1))
    );
    assert_eq!(
        md.variable("bounces").unwrap().kind(),
        VariableKind::Integer
    );
    assert_eq!(
        md.variable("enabled").unwrap().start(),
        Some(StartValue::Boolean(true))
    );
    assert_eq!(
        md.variable("label").unwrap().start(),
        Some(StartValue::String("a \"b\"".to_owned()))
    );
    // Same Real value reference 1: an alias of mass.x, legal under the documented rules.
    assert_eq!(
        md.variable_by_vr(VariableKind::Real, 1).unwrap().name,
        "mass.x"
    );
    // Value references are per base type: Real 0, Enumeration 0, Boolean 0 and String 0 coexist.
    for (kind, name) in [
        (VariableKind::Real, "time"),
        (VariableKind::Enumeration, "mode"),
        (VariableKind::Boolean, "enabled"),
        (VariableKind::String, "label"),
        (VariableKind::Integer, "bounces"),
    ] {
        let vr = md.variable(name).unwrap().value_reference;
        assert_eq!(md.variable_by_vr(kind, vr).unwrap().name, name);
    }

    let structure = &md.model_structure;
    assert_eq!(structure.outputs[0].dependencies, Some(vec![]));
    assert_eq!(structure.outputs[1].dependencies, None);
    assert_eq!(
        structure.derivatives[1].dependencies_kind,
        Some(vec![
            DependencyKind::Dependent,
            DependencyKind::Fixed,
            DependencyKind::Constant
        ])
    );
    assert_eq!(structure.initial_unknowns.len(), 2);

    // What was read can be written and read back unchanged.
    let again = ModelDescription::parse(&md.to_xml().unwrap()).unwrap();
    assert_eq!(again, md);
    // And the same bytes are accepted through the byte entry point.
    assert_eq!(ModelDescription::parse_bytes(xml.as_bytes()).unwrap(), md);
}

#[test]
fn an_undefined_unit_in_a_third_party_file_is_named() {
    let err = ModelDescription::parse(SPRING_DAMPER)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("'spring.c'") && err.contains("\"N/m\""),
        "{err}"
    );
    assert!(err.contains("index 5"), "{err}");
}
