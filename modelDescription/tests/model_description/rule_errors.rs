//! FMI 2.0 rule violations in an otherwise valid description: each error names the
//! variable (name and 1-based index) or the element, and states the rule.

use crate::common;

use model_description::*;

/// The first problem of `md`, which must exist.
fn problem(md: &ModelDescription) -> Error {
    md.validate()
        .expect_err("the description should be invalid")
}

/// Asserts the first problem concerns variable `name` at 1-based `index` and mentions
/// every fragment.
fn assert_variable_error(md: &ModelDescription, name: &str, index: usize, fragments: &[&str]) {
    let err = problem(md);
    let text = err.to_string();
    match &err {
        Error::Variable {
            name: n, index: i, ..
        } => {
            assert_eq!((n.as_str(), *i), (name, index), "{text}");
        }
        other => panic!("expected a variable error for {name}, got {other:?}"),
    }
    assert!(
        text.contains(&format!("'{name}' (index {index})")),
        "{text}"
    );
    for fragment in fragments {
        assert!(text.contains(fragment), "{fragment:?} missing in: {text}");
    }
    // Writing refuses what reading would refuse.
    assert_eq!(md.to_xml().unwrap_err(), err);
}

/// Asserts the first problem concerns `element` and mentions every fragment.
fn assert_model_error(md: &ModelDescription, element: &str, fragments: &[&str]) {
    let err = problem(md);
    let text = err.to_string();
    assert!(
        matches!(&err, Error::Model { element: e, .. } if e.contains(element)),
        "{err:?}"
    );
    for fragment in fragments {
        assert!(text.contains(fragment), "{fragment:?} missing in: {text}");
    }
}

fn var<'a>(md: &'a mut ModelDescription, name: &str) -> &'a mut ScalarVariable {
    md.model_variables
        .iter_mut()
        .find(|v| v.name == name)
        .unwrap()
}

fn real<'a>(md: &'a mut ModelDescription, name: &str) -> &'a mut RealVariable {
    match &mut var(md, name).ty {
        VariableType::Real(r) => r,
        other => panic!("{name} is {other:?}"),
    }
}

#[test]
fn the_base_description_is_valid() {
    assert_eq!(common::arm().problems(), Vec::<Error>::new());
}

#[test]
fn illegal_causality_variability_combinations() {
    let cases = [
        (
            "m1",
            Causality::Parameter,
            Variability::Continuous,
            "parameters must have variability fixed or tunable",
        ),
        (
            "tau1",
            Causality::Input,
            Variability::Constant,
            "a constant always has its own value",
        ),
        (
            "tau1",
            Causality::Input,
            Variability::Fixed,
            "is a parameter",
        ),
        (
            "q1",
            Causality::Output,
            Variability::Tunable,
            "is a calculatedParameter",
        ),
        (
            "time",
            Causality::Independent,
            Variability::Discrete,
            "must be continuous",
        ),
    ];
    for (name, causality, variability, reason) in cases {
        let mut md = common::arm();
        let index = md.variable_index(name).unwrap() as usize;
        let v = var(&mut md, name);
        v.causality = causality;
        v.variability = variability;
        let combination =
            format!("causality=\"{causality}\" with variability=\"{variability}\" is not allowed");
        assert_variable_error(&md, name, index, &[&combination, reason]);
    }
}

#[test]
fn illegal_initial_values() {
    let mut md = common::arm();
    var(&mut md, "m1").initial = Some(Initial::Approx);
    assert_variable_error(
        &md,
        "m1",
        10,
        &["initial=\"approx\" is not allowed", "allowed: exact"],
    );
    let mut md = common::arm();
    var(&mut md, "tau2").initial = Some(Initial::Exact);
    assert_variable_error(
        &md,
        "tau2",
        3,
        &[
            "initial=\"exact\" is not allowed with causality=\"input\"",
            "omit initial",
        ],
    );
    let mut md = common::arm();
    var(&mut md, "time").initial = Some(Initial::Calculated);
    assert_variable_error(&md, "time", 1, &["causality=\"independent\""]);
}

#[test]
fn required_start_values() {
    let mut md = common::arm();
    real(&mut md, "tau2").start = None;
    assert_variable_error(
        &md,
        "tau2",
        3,
        &["start value is required", "causality=\"input\""],
    );
    let mut md = common::arm();
    real(&mut md, "m1").start = None;
    assert_variable_error(
        &md,
        "m1",
        10,
        &["start value is required", "initial=\"exact\""],
    );
    let mut md = common::arm();
    var(&mut md, "q1").initial = Some(Initial::Approx);
    assert_variable_error(
        &md,
        "q1",
        4,
        &["start value is required", "initial=\"approx\""],
    );
}

#[test]
fn forbidden_start_values() {
    let mut md = common::arm();
    real(&mut md, "q2").start = Some(1.0);
    assert_variable_error(
        &md,
        "q2",
        5,
        &["start value is not allowed with initial=\"calculated\""],
    );
    let mut md = common::arm();
    real(&mut md, "time").start = Some(0.0);
    assert_variable_error(
        &md,
        "time",
        1,
        &["start value is not allowed with causality=\"independent\""],
    );
}

#[test]
fn duplicate_names() {
    let mut md = common::arm();
    var(&mut md, "tau2").name = "tau1".to_owned();
    assert_variable_error(&md, "tau1", 3, &["already used by variable 2"]);
}

#[test]
fn shared_value_references() {
    // Two inputs sharing a Real value reference cannot both be set.
    let mut md = common::arm();
    var(&mut md, "tau2").value_reference = 1;
    assert_variable_error(
        &md,
        "tau2",
        3,
        &[
            "shares Real valueReference 1 with 'tau1' (index 2)",
            "both are settable",
        ],
    );
    // An output aliasing an input is fine only with the same variability...
    let mut md = common::arm();
    var(&mut md, "tau_f1").value_reference = 1;
    assert_eq!(md.validate(), Ok(()));
    let mut md = common::arm();
    var(&mut md, "m1").value_reference = 101;
    assert_eq!(
        md.validate(),
        Ok(()),
        "different base types have separate value references"
    );
    // ...and with equal start values.
    let mut md = common::arm();
    var(&mut md, "tau_f1").value_reference = 1;
    let tau_f1 = var(&mut md, "tau_f1");
    tau_f1.initial = Some(Initial::Exact);
    if let VariableType::Real(r) = &mut tau_f1.ty {
        r.start = Some(2.0);
    }
    assert_variable_error(
        &md,
        "tau_f1",
        8,
        &[
            "shares Real valueReference 1 with 'tau1'",
            "start values 0.0 and 2.0 differ",
        ],
    );
    let mut md = common::arm();
    md.model_variables.push(ScalarVariable::new(
        "m1_alias",
        100,
        Causality::Local,
        Variability::Tunable,
        common::real("kg", None),
    ));
    assert_variable_error(
        &md,
        "m1_alias",
        12,
        &["with 'm1' (index 10)", "same variability"],
    );
}

#[test]
fn outputs_and_model_structure_outputs_must_match() {
    let mut md = common::arm();
    md.model_structure.outputs.remove(2);
    assert_variable_error(
        &md,
        "dq1",
        6,
        &[
            "causality=\"output\"",
            "not listed in ModelStructure/Outputs",
        ],
    );
    let mut md = common::arm();
    md.model_structure.outputs.push(Unknown::new(2));
    assert_variable_error(
        &md,
        "tau1",
        2,
        &["listed in ModelStructure/Outputs", "causality=\"input\""],
    );
}

#[test]
fn unknown_indices_and_dependencies_in_range() {
    let mut md = common::arm();
    md.model_structure.outputs[0].index = 12;
    assert_model_error(
        &md,
        "ModelStructure/Outputs/Unknown[1]",
        &["index 12 is not a variable index (1..11)"],
    );
    let mut md = common::arm();
    md.model_structure.derivatives[1].dependencies = Some(vec![2, 0]);
    assert_model_error(
        &md,
        "ModelStructure/Derivatives/Unknown[2]",
        &["'dq2' lists dependency 0"],
    );
    let mut md = common::arm();
    md.model_structure.outputs[3].dependencies_kind = Some(vec![DependencyKind::Fixed]);
    assert_model_error(
        &md,
        "Outputs/Unknown[4]",
        &["'dq2' has 2 dependencies but 1 dependenciesKind"],
    );
    let mut md = common::arm();
    md.model_structure.outputs[3].dependencies = None;
    md.model_structure.outputs[3].dependencies_kind = Some(vec![DependencyKind::Fixed]);
    assert_model_error(
        &md,
        "Outputs/Unknown[4]",
        &["dependenciesKind without dependencies"],
    );
    let mut md = common::arm();
    md.model_structure.outputs.push(Unknown::new(4));
    assert_model_error(&md, "Outputs/Unknown[7]", &["listed twice"]);
}

#[test]
fn bounds_and_start_ranges() {
    let mut md = common::arm();
    let m1 = real(&mut md, "m1");
    m1.min = Some(2.0);
    m1.max = Some(0.5);
    m1.start = Some(1.0);
    assert_variable_error(&md, "m1", 10, &["min 2 is greater than max 0.5"]);
    let mut md = common::arm();
    let m1 = real(&mut md, "m1");
    m1.min = Some(0.0);
    m1.max = Some(0.5);
    assert_variable_error(&md, "m1", 10, &["start 1 is outside [min, max] = [0, 0.5]"]);
    // Bounds inherited from the declared type apply too.
    let mut md = common::arm();
    md.type_definitions.push(SimpleType {
        name: "Mass".to_owned(),
        description: None,
        ty: SimpleTypeKind::Real(RealType {
            min: Some(2.0),
            ..RealType::default()
        }),
    });
    real(&mut md, "m1").declared_type = Some("Mass".to_owned());
    assert_variable_error(&md, "m1", 10, &["start 1 is outside [min, max] = [2, -]"]);
    let mut md = common::arm();
    if let VariableType::Enumeration(e) = &mut var(&mut md, "friction_model").ty {
        e.max = Some(2);
    }
    assert_variable_error(
        &md,
        "friction_model",
        11,
        &["start 3 is outside [min, max] = [-, 2]"],
    );
}

#[test]
fn declared_types_must_exist_and_match() {
    let mut md = common::arm();
    if let VariableType::Enumeration(e) = &mut var(&mut md, "friction_model").ty {
        e.declared_type = "Friction".to_owned();
    }
    assert_variable_error(
        &md,
        "friction_model",
        11,
        &["declaredType \"Friction\" is not defined in TypeDefinitions"],
    );
    let mut md = common::arm();
    real(&mut md, "m1").declared_type = Some("FrictionModel".to_owned());
    assert_variable_error(
        &md,
        "m1",
        10,
        &["declaredType \"FrictionModel\" is of type Enumeration but the variable is Real"],
    );
    let mut md = common::arm();
    if let VariableType::Enumeration(e) = &mut var(&mut md, "friction_model").ty {
        e.start = Some(7);
    }
    assert_variable_error(
        &md,
        "friction_model",
        11,
        &["start 7 is not an item value of \"FrictionModel\" (values: 1, 2, 3, 4)"],
    );
}

#[test]
fn units_must_be_defined_when_unit_definitions_exist() {
    let mut md = common::arm();
    real(&mut md, "q2").unit = Some("deg".to_owned());
    assert_variable_error(
        &md,
        "q2",
        5,
        &["unit \"deg\" is not defined in UnitDefinitions"],
    );
    let mut md = common::arm();
    real(&mut md, "q2").display_unit = Some("grad".to_owned());
    assert_variable_error(
        &md,
        "q2",
        5,
        &["displayUnit \"grad\" is not a DisplayUnit of unit \"rad\""],
    );
    let mut md = common::arm();
    real(&mut md, "q2").display_unit = Some("deg".to_owned());
    assert_eq!(md.validate(), Ok(()));
    // Without UnitDefinitions there is nothing to check units against.
    let mut md = common::arm();
    md.unit_definitions.clear();
    real(&mut md, "q2").unit = Some("deg".to_owned());
    assert_eq!(md.validate(), Ok(()));
}

#[test]
fn derivatives_must_be_consistent() {
    let mut md = common::arm();
    real(&mut md, "dq1").derivative = Some(40);
    assert_variable_error(
        &md,
        "dq1",
        6,
        &["derivative=\"40\" is not a variable index (1..11)"],
    );
    let mut md = common::arm();
    real(&mut md, "dq1").derivative = Some(11);
    assert_variable_error(
        &md,
        "dq1",
        6,
        &["names 'friction_model', which is not a Real variable"],
    );
    let mut md = common::arm();
    real(&mut md, "dq1").derivative = Some(6);
    assert_variable_error(&md, "dq1", 6, &["names the variable itself"]);
    let mut md = common::arm();
    md.model_structure.derivatives.remove(0);
    assert_variable_error(&md, "dq1", 6, &["not listed in ModelStructure/Derivatives"]);
    let mut md = common::arm();
    md.model_structure.derivatives.push(Unknown::new(8));
    assert_variable_error(
        &md,
        "tau_f1",
        8,
        &["listed in ModelStructure/Derivatives but is not a Real with a derivative attribute"],
    );
}

#[test]
fn initial_unknowns_must_be_complete() {
    let mut md = common::arm();
    md.model_structure.initial_unknowns.remove(5);
    assert_variable_error(
        &md,
        "tau_f2",
        9,
        &[
            "must be listed in ModelStructure/InitialUnknowns",
            "initial=\"calculated\"",
        ],
    );
}

#[test]
fn at_most_one_real_independent_variable() {
    let mut md = common::arm();
    md.model_variables.push(ScalarVariable::new(
        "t2",
        50,
        Causality::Independent,
        Variability::Continuous,
        common::real("s", None),
    ));
    assert_variable_error(
        &md,
        "t2",
        12,
        &["variable 1 is already the independent variable"],
    );
    let mut md = common::arm();
    var(&mut md, "time").ty = VariableType::Integer(IntegerVariable::default());
    assert_variable_error(&md, "time", 1, &["the independent variable must be Real"]);
}

#[test]
fn root_level_rules() {
    let mut md = common::arm();
    md.fmi_version = "3.0".to_owned();
    assert_model_error(&md, "fmiModelDescription", &["FMI 3.0"]);
    let mut md = common::arm();
    md.model_variables.clear();
    md.model_structure = ModelStructure::default();
    assert_model_error(&md, "ModelVariables", &["no ScalarVariable"]);
    let mut md = common::arm();
    md.co_simulation = None;
    assert_model_error(
        &md,
        "fmiModelDescription",
        &["neither ModelExchange nor CoSimulation"],
    );
    let mut md = common::arm();
    md.co_simulation.as_mut().unwrap().model_identifier = "Two Link-Arm".to_owned();
    assert_model_error(
        &md,
        "CoSimulation",
        &["\"Two Link-Arm\" is not a valid C identifier"],
    );
    let mut md = common::arm();
    md.default_experiment.as_mut().unwrap().stop_time = Some(0.0);
    assert_model_error(
        &md,
        "DefaultExperiment",
        &["startTime 0 is not before stopTime 0"],
    );
    let mut md = common::arm();
    md.default_experiment.as_mut().unwrap().step_size = Some(-1e-3);
    assert_model_error(
        &md,
        "DefaultExperiment",
        &["stepSize -0.001 is not a positive finite number"],
    );
}

#[test]
fn unique_definitions() {
    let mut md = common::arm();
    let again = md.unit_definitions[0].clone();
    md.unit_definitions.push(again);
    assert_model_error(
        &md,
        "UnitDefinitions/Unit 'rad'",
        &["defined more than once"],
    );
    let mut md = common::arm();
    md.type_definitions
        .push(common::enumeration("FrictionModel", &["a"]));
    assert_model_error(
        &md,
        "SimpleType 'FrictionModel'",
        &["defined more than once"],
    );
    let mut md = common::arm();
    if let SimpleTypeKind::Enumeration(e) = &mut md.type_definitions[0].ty {
        e.items[3].value = 2;
    }
    assert_model_error(
        &md,
        "SimpleType 'FrictionModel' Item 'lugre'",
        &["value 2 is used by an earlier item"],
    );
    let mut md = common::arm();
    md.log_categories.push(md.log_categories[0].clone());
    assert_model_error(
        &md,
        "LogCategories/Category 'logStatusError'",
        &["defined more than once"],
    );
}

#[test]
fn problems_lists_every_violation() {
    let mut md = common::arm();
    real(&mut md, "tau1").start = None;
    real(&mut md, "tau2").start = None;
    md.model_structure.outputs.pop();
    let problems = md.problems();
    assert_eq!(problems.len(), 3, "{problems:#?}");
    assert!(problems[2].to_string().contains("'tau_f2'"));
}

#[test]
fn only_real_variables_are_continuous() {
    let mut md = common::arm();
    md.type_definitions.clear();
    let fm = var(&mut md, "friction_model");
    fm.ty = VariableType::Integer(IntegerVariable {
        start: Some(1),
        ..IntegerVariable::default()
    });
    fm.causality = Causality::Input;
    fm.variability = Variability::Continuous;
    assert_variable_error(
        &md,
        "friction_model",
        11,
        &["variability=\"continuous\" is only allowed for Real variables, this one is Integer"],
    );
    var(&mut md, "friction_model").variability = Variability::Discrete;
    assert_eq!(md.validate(), Ok(()));
}

#[test]
fn names_follow_the_naming_convention() {
    let mut md = common::arm();
    var(&mut md, "q1").name = "q 1".to_owned();
    assert_eq!(md.validate(), Ok(()), "flat names may contain spaces");
    md.variable_naming_convention = VariableNamingConvention::Structured;
    assert_variable_error(
        &md,
        "q 1",
        4,
        &["variableNamingConvention=\"structured\"", "character 2"],
    );
    var(&mut md, "q 1").name = "arm.joint[1].q".to_owned();
    assert_eq!(md.validate(), Ok(()));
    var(&mut md, "tau1").name = "tau\n1".to_owned();
    assert_variable_error(&md, "tau\n1", 2, &["control character U+000A"]);
}

#[test]
fn initial_unknowns_must_not_hold_knowns() {
    let mut md = common::arm();
    md.model_structure.initial_unknowns.push(Unknown::new(10));
    assert_variable_error(
        &md,
        "m1",
        10,
        &[
            "listed in ModelStructure/InitialUnknowns but is not an initial unknown",
            "causality=\"parameter\"",
        ],
    );
    let mut md = common::arm();
    md.model_structure.initial_unknowns.push(Unknown::new(2));
    assert_variable_error(
        &md,
        "tau1",
        2,
        &["is not an initial unknown", "causality=\"input\""],
    );
}

#[test]
fn integer_and_enumeration_share_value_references() {
    // FMI 2.0: value references are unique per Real, Integer/Enumeration, Boolean, String.
    let mut md = common::arm();
    let integer = |start| {
        ScalarVariable::new(
            "mode_code",
            101,
            Causality::Local,
            Variability::Fixed,
            VariableType::Integer(IntegerVariable {
                start,
                ..IntegerVariable::default()
            }),
        )
    };
    md.model_variables.push(ScalarVariable {
        initial: Some(Initial::Approx),
        ..integer(Some(3))
    });
    assert_eq!(md.validate(), Ok(()), "same value 3: a legal alias");
    let names: Vec<&str> = md
        .aliases(VariableKind::Integer, 101)
        .map(|v| v.name.as_str())
        .collect();
    assert_eq!(names, ["friction_model", "mode_code"]);
    assert_eq!(
        md.variable_by_vr(VariableKind::Integer, 101).unwrap().name,
        "friction_model"
    );
    md.model_variables[11] = ScalarVariable {
        initial: Some(Initial::Approx),
        ..integer(Some(2))
    };
    assert_variable_error(
        &md,
        "mode_code",
        12,
        &[
            "shares Integer valueReference 101 with 'friction_model' (index 11)",
            "start values 3 and 2 differ",
        ],
    );
}
