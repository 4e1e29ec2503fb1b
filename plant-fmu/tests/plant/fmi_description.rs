//! modelDescription.xml and documentation/index.html as generated from the variable table,
//! and the `twolinkarm-files` tool that writes them.

use crate::fmi_support;

use model_description::{Causality, ModelDescription, StartValue, Variability, VariableKind};
use plant_fmu::fmi::description::{guid, model_description};
use plant_fmu::fmi::documentation::index_html;
use plant_fmu::fmi::variables::{Value, VARIABLES};
use plant_fmu::physics::PlantConfig;
use std::path::PathBuf;
use std::process::Command;

/// The contract of the FMU interface (issue 3): name, causality, unit.
const CONTRACT: [(&str, Causality, Option<&str>); 17] = [
    ("tau1", Causality::Input, Some("N.m")),
    ("tau2", Causality::Input, Some("N.m")),
    ("q1", Causality::Output, Some("rad")),
    ("q2", Causality::Output, Some("rad")),
    ("dq1", Causality::Output, Some("rad/s")),
    ("dq2", Causality::Output, Some("rad/s")),
    ("tau_f1", Causality::Output, Some("N.m")),
    ("tau_f2", Causality::Output, Some("N.m")),
    ("m1", Causality::Parameter, Some("kg")),
    ("m2", Causality::Parameter, Some("kg")),
    ("l1", Causality::Parameter, Some("m")),
    ("l2", Causality::Parameter, Some("m")),
    ("g", Causality::Parameter, Some("m/s2")),
    ("q1_0", Causality::Parameter, Some("rad")),
    ("q2_0", Causality::Parameter, Some("rad")),
    ("dq1_0", Causality::Parameter, Some("rad/s")),
    ("dq2_0", Causality::Parameter, Some("rad/s")),
];

fn description() -> ModelDescription {
    model_description(None)
}

#[test]
fn the_interface_contract_holds() {
    let md = description();
    for (name, causality, unit) in CONTRACT {
        let v = md
            .variable(name)
            .unwrap_or_else(|| panic!("{name} missing"));
        assert_eq!(v.causality, causality, "{name}");
        assert_eq!(v.as_real().unwrap().unit.as_deref(), unit, "{name}");
        let expected_variability = match causality {
            Causality::Parameter => Variability::Fixed,
            _ => Variability::Continuous,
        };
        assert_eq!(v.variability, expected_variability, "{name}");
    }
    for name in ["tau1", "tau2"] {
        assert_eq!(
            md.variable(name).unwrap().start(),
            Some(StartValue::Real(0.0))
        );
    }
    let fm = md.variable("friction_model").unwrap();
    assert_eq!(fm.kind(), VariableKind::Enumeration);
    let items = md.enumeration_type("FrictionModel").unwrap();
    let names: Vec<(i32, &str)> = items
        .items
        .iter()
        .map(|i| (i.value, i.name.as_str()))
        .collect();
    assert_eq!(
        names,
        [
            (1, "none"),
            (2, "coulomb_viscous"),
            (3, "stribeck"),
            (4, "lugre")
        ]
    );
    assert_eq!(fm.start(), Some(StartValue::Enumeration(3)));
    let st = md.enumeration_type("Stiction").unwrap();
    let names: Vec<(i32, &str)> = st
        .items
        .iter()
        .map(|i| (i.value, i.name.as_str()))
        .collect();
    assert_eq!(names, [(1, "stick_slip"), (2, "map")]);
    assert_eq!(
        md.variable("stiction").unwrap().start(),
        Some(StartValue::Enumeration(1))
    );
    for j in [1, 2] {
        for field in crate::physics_api::JOINT_FIELDS {
            let name = format!("joint{j}.{field}");
            let v = md
                .variable(&name)
                .unwrap_or_else(|| panic!("{name} missing"));
            assert_eq!(v.causality, Causality::Parameter);
        }
        let asym = md.variable(&format!("joint{j}.asymmetric")).unwrap();
        assert_eq!(asym.kind(), VariableKind::Boolean);
    }
    for name in ["solver.rtol", "solver.atol", "solver.max_step"] {
        assert!(md.variable(name).is_some(), "{name} missing");
    }
    let cs = md.co_simulation().unwrap();
    assert_eq!(cs.model_identifier, "TwoLinkArm");
    assert!(cs.can_handle_variable_communication_step_size);
    assert!(cs.can_get_and_set_fmu_state);
    assert!(cs.can_serialize_fmu_state);
    assert!(!cs.can_interpolate_inputs);
    assert_eq!(md.model_name, "TwoLinkArm");
    let de = md.default_experiment.as_ref().unwrap();
    assert_eq!(
        (de.start_time, de.stop_time, de.step_size),
        (Some(0.0), Some(1.0), Some(1e-3))
    );
    let categories: Vec<&str> = md.log_categories.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        categories,
        [
            "logStatusError",
            "logStatusWarning",
            "logCalls",
            "logEvents"
        ]
    );
}

/// Every parameter accessor reaches the `PlantConfig` field its name says (an explicit
/// listing, independent of the table's macros).
#[test]
fn parameter_accessors_reach_the_named_fields() {
    type Field = fn(&PlantConfig) -> f64;
    let mut expected: Vec<(String, Field)> = vec![
        ("m1".into(), |c| c.arm.m1),
        ("m2".into(), |c| c.arm.m2),
        ("l1".into(), |c| c.arm.l1),
        ("l2".into(), |c| c.arm.l2),
        ("g".into(), |c| c.arm.g),
        ("q1_0".into(), |c| c.q0[0]),
        ("q2_0".into(), |c| c.q0[1]),
        ("dq1_0".into(), |c| c.dq0[0]),
        ("dq2_0".into(), |c| c.dq0[1]),
        ("solver.rtol".into(), |c| c.solver.rtol),
        ("solver.atol".into(), |c| c.solver.atol),
        ("solver.max_step".into(), |c| c.solver.max_step),
    ];
    let joint: [(&str, Field, Field); 14] = [
        ("fc", |c| c.joints[0].fc, |c| c.joints[1].fc),
        ("fv", |c| c.joints[0].fv, |c| c.joints[1].fv),
        ("alpha0", |c| c.joints[0].alpha0, |c| c.joints[1].alpha0),
        ("alpha1", |c| c.joints[0].alpha1, |c| c.joints[1].alpha1),
        ("alpha2", |c| c.joints[0].alpha2, |c| c.joints[1].alpha2),
        ("beta1", |c| c.joints[0].beta1, |c| c.joints[1].beta1),
        ("beta2", |c| c.joints[0].beta2, |c| c.joints[1].beta2),
        (
            "alpha0_neg",
            |c| c.joints[0].alpha0_neg,
            |c| c.joints[1].alpha0_neg,
        ),
        (
            "alpha1_neg",
            |c| c.joints[0].alpha1_neg,
            |c| c.joints[1].alpha1_neg,
        ),
        (
            "alpha2_neg",
            |c| c.joints[0].alpha2_neg,
            |c| c.joints[1].alpha2_neg,
        ),
        ("sigma0", |c| c.joints[0].sigma0, |c| c.joints[1].sigma0),
        ("sigma1", |c| c.joints[0].sigma1, |c| c.joints[1].sigma1),
        ("fs", |c| c.joints[0].fs, |c| c.joints[1].fs),
        ("vs", |c| c.joints[0].vs, |c| c.joints[1].vs),
    ];
    for (field, j1, j2) in joint {
        expected.push((format!("joint1.{field}"), j1));
        expected.push((format!("joint2.{field}"), j2));
    }
    let real_params: Vec<_> = VARIABLES
        .iter()
        .filter(|v| matches!(v.param_value(&PlantConfig::default()), Some(Value::Real(_))))
        .collect();
    assert_eq!(real_params.len(), expected.len());
    for (name, field) in &expected {
        let spec = VARIABLES.iter().find(|v| v.name == name).unwrap();
        let mut config = PlantConfig::default();
        assert_eq!(
            spec.param_value(&config),
            Some(Value::Real(field(&config))),
            "{name}"
        );
        spec.set_param_value(&mut config, Value::Real(1234.5))
            .unwrap();
        assert_eq!(field(&config), 1234.5, "{name} writes another field");
        // Exactly one field changed: every other listed field keeps its default.
        for (other, other_field) in &expected {
            if other != name {
                assert_eq!(
                    other_field(&config),
                    other_field(&PlantConfig::default()),
                    "{name} also wrote {other}"
                );
            }
        }
    }
    for j in 0..2 {
        let spec = VARIABLES
            .iter()
            .find(|v| v.name == format!("joint{}.asymmetric", j + 1))
            .unwrap();
        let mut config = PlantConfig::default();
        spec.set_param_value(&mut config, Value::Boolean(true))
            .unwrap();
        assert!(config.joints[j].asymmetric && !config.joints[1 - j].asymmetric);
    }
}

#[test]
fn start_values_are_the_physics_defaults() {
    let md = description();
    let defaults = PlantConfig::default();
    for (spec, vr) in VARIABLES.iter().zip(0u32..) {
        let v = &md.model_variables[vr as usize];
        assert_eq!(v.name, spec.name);
        assert_eq!(v.value_reference, vr);
        match spec.param_value(&defaults) {
            Some(Value::Real(x)) => assert_eq!(v.start(), Some(StartValue::Real(x)), "{}", v.name),
            Some(Value::Boolean(b)) => assert_eq!(v.start(), Some(StartValue::Boolean(b))),
            Some(Value::Integer(i)) => assert_eq!(v.start(), Some(StartValue::Enumeration(i))),
            None => {}
        }
    }
    assert_eq!(
        md.variable("q1_0").unwrap().start(),
        Some(StartValue::Real(defaults.q0[0]))
    );
    assert_eq!(
        md.variable("m1").unwrap().start(),
        Some(StartValue::Real(defaults.arm.m1))
    );
}

#[test]
fn model_structure_declares_the_feedthrough() {
    let md = description();
    let index = |name: &str| md.variable_index(name).unwrap();
    let outputs: Vec<(u32, Option<Vec<u32>>)> = md
        .model_structure
        .outputs
        .iter()
        .map(|u| (u.index, u.dependencies.clone()))
        .collect();
    let inputs = vec![index("tau1"), index("tau2")];
    assert_eq!(
        outputs,
        [
            (index("q1"), Some(vec![])),
            (index("q2"), Some(vec![])),
            (index("dq1"), Some(vec![])),
            (index("dq2"), Some(vec![])),
            (index("tau_f1"), Some(inputs.clone())),
            (index("tau_f2"), Some(inputs)),
        ]
    );
    let initial: Vec<(u32, Option<Vec<u32>>)> = md
        .model_structure
        .initial_unknowns
        .iter()
        .map(|u| (u.index, u.dependencies.clone()))
        .collect();
    assert_eq!(
        initial,
        [
            (index("q1"), Some(vec![index("q1_0")])),
            (index("q2"), Some(vec![index("q2_0")])),
            (index("dq1"), Some(vec![index("dq1_0")])),
            (index("dq2"), Some(vec![index("dq2_0")])),
            (index("tau_f1"), None),
            (index("tau_f2"), None),
        ]
    );
}

#[test]
fn the_xml_round_trips_and_the_guid_is_stable() {
    let xml = description().to_xml().unwrap();
    let parsed = ModelDescription::parse(&xml).unwrap();
    assert_eq!(parsed, description());
    assert_eq!(parsed.guid, guid());
    let g = guid();
    assert_eq!(g.len(), 38);
    assert!(g.starts_with('{') && g.ends_with('}'));
    // The date does not enter the GUID.
    let dated = model_description(Some("2001-02-03T04:05:06Z".parse().unwrap()));
    assert_eq!(dated.guid, g);
}

fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("plant-fmu-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn twolinkarm_files_writes_the_description_and_the_documentation() {
    let out = scratch_dir("files");
    let status = Command::new(env!("CARGO_BIN_EXE_twolinkarm-files"))
        .arg(&out)
        .env("SOURCE_DATE_EPOCH", "951782400")
        .status()
        .unwrap();
    assert!(status.success());
    let xml = std::fs::read_to_string(out.join("modelDescription.xml")).unwrap();
    let md = ModelDescription::parse(&xml).unwrap();
    assert_eq!(md.guid, guid());
    assert_eq!(
        md.generation_date_and_time.as_ref().map(|d| d.as_str()),
        Some("2000-02-29T00:00:00Z")
    );
    let html = std::fs::read_to_string(out.join("documentation/index.html")).unwrap();
    assert_eq!(html, index_html());
    // No temporary files are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    // The GUID of the written file is accepted by the shared library.
    let guid = std::ffi::CString::new(md.guid).unwrap();
    let result = fmi_support::try_instantiate(
        Some(c"guid from file"),
        fmi_sys::fmi2::fmi2Type_fmi2CoSimulation,
        Some(&guid),
        false,
    );
    assert!(result.inst.is_some(), "{:?}", result.log);
    std::fs::remove_dir_all(&out).unwrap();

    let usage = Command::new(env!("CARGO_BIN_EXE_twolinkarm-files"))
        .output()
        .unwrap();
    assert_eq!(usage.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&usage.stderr).contains("usage: twolinkarm-files <out_dir>"));
}

#[test]
fn the_documentation_covers_variables_units_and_friction() {
    let html = index_html();
    for spec in &VARIABLES {
        assert!(
            html.contains(&format!("<code>{}</code>", spec.name)),
            "{} undocumented",
            spec.name
        );
        if let Some(unit) = spec.unit {
            assert!(
                html.contains(&format!("<td>{}</td>", unit.name)),
                "unit {}",
                unit.name
            );
        }
    }
    for topic in [
        "coulomb_viscous",
        "stribeck",
        "lugre",
        "stick_slip",
        "Stick-slip handling",
        "breakaway",
    ] {
        assert!(html.contains(topic), "{topic} undocumented");
    }
    assert!(html.contains(guid()));
}
