//! A realistic description shaped like the project's plant FMU, shared by the tests.

#![allow(dead_code)]

use model_description::*;

/// A Real variable element with the given unit and start.
pub fn real(unit: &str, start: Option<f64>) -> VariableType {
    VariableType::Real(RealVariable {
        unit: Some(unit.to_owned()),
        start,
        ..RealVariable::default()
    })
}

/// A unit made of base-unit exponents.
pub fn unit(name: &str, base: BaseUnit) -> Unit {
    Unit {
        name: name.to_owned(),
        base_unit: Some(base),
        display_units: Vec::new(),
    }
}

/// An enumeration type with items numbered from 1.
pub fn enumeration(name: &str, items: &[&str]) -> SimpleType {
    SimpleType {
        name: name.to_owned(),
        description: None,
        ty: SimpleTypeKind::Enumeration(EnumerationType {
            quantity: None,
            items: items
                .iter()
                .zip(1..)
                .map(|(item, value)| EnumerationItem {
                    name: (*item).to_owned(),
                    value,
                    description: None,
                })
                .collect(),
        }),
    }
}

/// A two-link-arm description: time, 2 inputs, 6 outputs (q and dq are states with
/// derivatives), parameters including an enumeration, all units defined.
pub fn arm() -> ModelDescription {
    let mut md = ModelDescription::new("TwoLinkArm", "{5b3c2a4e-1d2f-4a6b-9c8d-7e6f5a4b3c2d}");
    md.description = Some("Two-link robot arm with stick-slip friction".to_owned());
    md.generation_tool = Some("ilcosim".to_owned());
    md.generation_date_and_time = Some(DateTime::utc(2024, 5, 1, 12, 30, 0).unwrap());
    md.co_simulation = Some(CoSimulation {
        model_identifier: "TwoLinkArm".to_owned(),
        can_handle_variable_communication_step_size: true,
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: true,
        ..CoSimulation::default()
    });
    let rad = BaseUnit {
        rad: 1,
        ..BaseUnit::default()
    };
    md.unit_definitions = vec![
        Unit {
            display_units: vec![DisplayUnit {
                name: "deg".to_owned(),
                factor: 180.0 / std::f64::consts::PI,
                offset: 0.0,
            }],
            ..unit("rad", rad.clone())
        },
        unit("rad/s", BaseUnit { s: -1, ..rad }),
        unit(
            "N.m",
            BaseUnit {
                kg: 1,
                m: 2,
                s: -2,
                ..BaseUnit::default()
            },
        ),
        unit(
            "kg",
            BaseUnit {
                kg: 1,
                ..BaseUnit::default()
            },
        ),
        unit(
            "s",
            BaseUnit {
                s: 1,
                ..BaseUnit::default()
            },
        ),
    ];
    md.type_definitions = vec![enumeration(
        "FrictionModel",
        &["none", "coulomb_viscous", "stribeck", "lugre"],
    )];
    md.log_categories = vec![Category {
        name: "logStatusError".to_owned(),
        description: Some("Errors".to_owned()),
    }];
    md.default_experiment = Some(DefaultExperiment {
        start_time: Some(0.0),
        stop_time: Some(1.0),
        tolerance: None,
        step_size: Some(1e-3),
    });
    use Causality::*;
    use Variability::*;
    let output = |name: &str, unit: &str, vr: u32| {
        ScalarVariable::new(name, vr, Output, Continuous, real(unit, None))
    };
    let mut dq1 = output("dq1", "rad/s", 5);
    let mut dq2 = output("dq2", "rad/s", 6);
    for (dq, state) in [(&mut dq1, 4), (&mut dq2, 5)] {
        if let VariableType::Real(r) = &mut dq.ty {
            r.derivative = Some(state);
        }
    }
    md.model_variables = vec![
        ScalarVariable::new("time", 0, Independent, Continuous, real("s", None)),
        ScalarVariable::new("tau1", 1, Input, Continuous, real("N.m", Some(0.0))),
        ScalarVariable::new("tau2", 2, Input, Continuous, real("N.m", Some(0.0))),
        output("q1", "rad", 3),
        output("q2", "rad", 4),
        dq1,
        dq2,
        output("tau_f1", "N.m", 7),
        output("tau_f2", "N.m", 8),
        ScalarVariable::new("m1", 100, Parameter, Fixed, real("kg", Some(1.0))),
        ScalarVariable {
            description: Some("Friction model".to_owned()),
            ..ScalarVariable::new(
                "friction_model",
                101,
                Parameter,
                Fixed,
                VariableType::Enumeration(EnumerationVariable {
                    declared_type: "FrictionModel".to_owned(),
                    start: Some(3),
                    ..EnumerationVariable::default()
                }),
            )
        },
    ];
    let deps = |index, deps: &[u32]| Unknown::with_dependencies(index, deps.to_vec());
    md.model_structure = ModelStructure {
        outputs: (4..=9).map(|i| deps(i, &[2, 3])).collect(),
        derivatives: vec![deps(6, &[2, 3]), deps(7, &[2, 3])],
        initial_unknowns: (4..=9).map(|i| deps(i, &[10, 11])).collect(),
    };
    md
}
