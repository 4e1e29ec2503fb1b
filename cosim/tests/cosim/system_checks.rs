//! The checks of `SystemPlan::new` before anything runs, one test per kind of error, on
//! systems of "Box" components (a model description with every kind of variable the checks
//! distinguish; see `system_fixtures`). No FMU binary is needed.

use crate::system_fixtures;

use cosim::system::{
    Algorithm, Conversion, ExternalInput, InputTarget, Node, PlanError, SystemError,
};
use fmi_import::{Assignment, Value};
use system_fixtures::*;

/// Two Box components A and B with all connectors, and `connections`.
fn two_boxes(connections: &[String]) -> String {
    ssd(
        &format!(
            "<ssd:Elements>{}{}</ssd:Elements><ssd:Connections>{}</ssd:Connections>",
            box_component("A", ""),
            box_component("B", ""),
            connections.concat()
        ),
        "",
    )
}

#[test]
fn dangling_connections_name_what_is_missing_and_what_exists() {
    let err = plan(&two_boxes(&[connection("X", "y", "B", "u")])).unwrap_err();
    assert!(
        matches!(err, SystemError::Plan(PlanError::Dangling { .. })),
        "{err}"
    );
    assert_mentions(
        &err,
        &[
            "connection X.y -> B.u",
            "system 'top' has no element 'X'",
            "(its elements: A, B)",
        ],
    );
    let err = plan(&two_boxes(&[connection("A", "nope", "B", "u")])).unwrap_err();
    assert_mentions(
        &err,
        &[
            "component 'A' has no connector 'nope'",
            "its connectors: u, v, y",
        ],
    );
    let err = plan(&two_boxes(&[connection("", "sys", "B", "u")])).unwrap_err();
    assert_mentions(
        &err,
        &[
            "connection sys -> B.u",
            "system 'top' has no connector 'sys' (its connectors: none)",
        ],
    );
    // A variable the FMU has but the component does not declare as a connector.
    let text = ssd(
        &format!(
            "<ssd:Elements>{}{}</ssd:Elements><ssd:Connections>{}</ssd:Connections>",
            component("A", "box.fmu", &[("y", "output")], ""),
            box_component("B", ""),
            connection("A", "z", "B", "u")
        ),
        "",
    );
    let err = plan(&text).unwrap_err();
    assert_mentions(
        &err,
        &[
            "component 'A' has no connector 'z' (its connectors: y)",
            "the FMU has a variable 'z': declare it",
        ],
    );
    // A connector naming no FMU variable, even if unconnected.
    let text = ssd(
        &format!(
            "<ssd:Elements>{}</ssd:Elements>",
            component("A", "box.fmu", &[("ghost", "output")], "")
        ),
        "",
    );
    let err = plan(&text).unwrap_err();
    assert!(
        matches!(err, SystemError::Plan(PlanError::Dangling { .. })),
        "{err}"
    );
    assert_mentions(
        &err,
        &[
            "connector 'ghost' of component 'A'",
            "FMU 'Box'",
            "has no variable 'ghost'",
            "inputs: u, v, ni",
            "outputs: y, z, w",
        ],
    );
}

#[test]
fn duplicate_connections_are_found_also_with_start_and_end_swapped() {
    let once = connection("A", "y", "B", "u");
    let err = plan(&two_boxes(&[once.clone(), once.clone()])).unwrap_err();
    assert!(
        matches!(err, SystemError::Plan(PlanError::Duplicate { .. })),
        "{err}"
    );
    assert_mentions(
        &err,
        &[
            "duplicate connection A.y -> B.u",
            "already connected by A.y -> B.u",
        ],
    );
    let swapped = connection("B", "u", "A", "y");
    let err = plan(&two_boxes(&[once, swapped])).unwrap_err();
    assert_mentions(
        &err,
        &[
            "duplicate connection B.u -> A.y",
            "already connected by A.y -> B.u",
        ],
    );
}

#[test]
fn connections_join_an_output_to_an_input_whatever_their_order() {
    for (c, kinds) in [
        (
            connection("A", "y", "B", "z"),
            "A.y is output and B.z is output",
        ),
        (
            connection("A", "u", "B", "v"),
            "A.u is input and B.v is input",
        ),
        (
            connection("A", "k", "B", "u"),
            "A.k is parameter and B.u is input",
        ),
    ] {
        let err = plan(&two_boxes(&[c])).unwrap_err();
        assert!(
            matches!(err, SystemError::Plan(PlanError::Direction { .. })),
            "{err}"
        );
        assert_mentions(&err, &[kinds, "must join an output to an input"]);
    }
    // start/end do not say the direction: the output is the source.
    let p = plan(&two_boxes(&[connection("B", "u", "A", "y")])).unwrap();
    assert_eq!(p.links.len(), 1);
    assert_eq!(p.output_name(p.links[0].from), "A.y");
    assert_eq!((p.links[0].component, p.links[0].input.as_str()), (1, "u"));
    // The standard's parameter connections are reported, not dropped.
    let err = plan(&two_boxes(&[connection("A", "cp", "B", "k")])).unwrap_err();
    assert!(
        matches!(err, SystemError::Plan(PlanError::Unsupported { .. })),
        "{err}"
    );
    assert_mentions(
        &err,
        &["connection A.cp -> B.k", "calculatedParameter -> parameter"],
    );
    // System-to-component connections join connectors of the same kind.
    let text = ssd(
        &format!(
            "<ssd:Connectors><ssd:Connector name=\"out\" kind=\"output\"/></ssd:Connectors><ssd:Elements>{}</ssd:Elements><ssd:Connections>{}</ssd:Connections>",
            box_component("A", ""),
            connection("", "out", "A", "u")
        ),
        "",
    );
    let err = plan(&text).unwrap_err();
    assert_mentions(
        &err,
        &[
            "system connector 'out' is output but A.u is input",
            "same kind",
        ],
    );
}

#[test]
fn both_ends_have_the_same_type() {
    for (c, want) in [
        (
            connection("A", "y", "B", "ni"),
            "A.y is Real but B.ni is Integer",
        ),
        (
            connection("A", "e", "B", "eo"),
            "A.e is Enumeration 'Mode' but B.eo is Enumeration 'Other'",
        ),
        (
            connection("A", "n", "B", "ei"),
            "A.n is Integer but B.ei is Enumeration 'Mode'",
        ),
        (
            connection("A", "flag_out", "B", "u"),
            "A.flag_out is Boolean but B.u is Real",
        ),
    ] {
        let err = plan(&two_boxes(&[c])).unwrap_err();
        assert!(
            matches!(err, SystemError::Plan(PlanError::Type { .. })),
            "{err}"
        );
        assert_mentions(&err, &["type mismatch", want]);
    }
    let ok = [
        connection("A", "e", "B", "ei"),
        connection("A", "n", "B", "ni"),
        connection("A", "flag_out", "B", "bi"),
    ];
    assert_eq!(plan(&two_boxes(&ok)).unwrap().links.len(), 3);
}

#[test]
fn units_of_different_quantities_are_rejected_and_scales_converted() {
    let err = plan(&two_boxes(&[connection("A", "y", "B", "speed")])).unwrap_err();
    assert!(
        matches!(err, SystemError::Plan(PlanError::Unit { .. })),
        "{err}"
    );
    assert_mentions(
        &err,
        &[
            "connection A.y -> B.speed: unit mismatch",
            "'m' (m) and 'm/s' (m·s^-1) measure different quantities",
        ],
    );
    // m -> mm: values are multiplied by 1000.
    let p = plan(&two_boxes(&[connection("A", "y", "B", "mm")])).unwrap();
    let c = p.links[0].conversion.expect("m to mm converts");
    assert_eq!((c.apply(1.5), c.apply(0.0)), (1500.0, 0.0));
    assert_eq!(
        plan(&two_boxes(&[connection("A", "y", "B", "u")]))
            .unwrap()
            .links[0]
            .conversion,
        None
    );
    // suppressUnitConversion passes the values unchanged (the quantity must still match).
    let suppressed =
        connection("A", "y", "B", "mm").replace("/>", " suppressUnitConversion=\"true\"/>");
    assert_eq!(
        plan(&two_boxes(&[suppressed])).unwrap().links[0].conversion,
        None
    );
}

#[test]
fn an_input_is_driven_by_one_connection_only() {
    let text = ssd(
        &format!(
            "<ssd:Elements>{}{}{}</ssd:Elements><ssd:Connections>{}{}</ssd:Connections>",
            box_component("A", ""),
            box_component("B", ""),
            box_component("C", ""),
            connection("A", "y", "C", "u"),
            connection("C", "u", "B", "z")
        ),
        "",
    );
    let err = plan(&text).unwrap_err();
    assert!(
        matches!(err, SystemError::Plan(PlanError::DrivenTwice { .. })),
        "{err}"
    );
    assert_mentions(
        &err,
        &["C.u is driven twice: by A.y -> C.u and by C.u -> B.z"],
    );
}

#[test]
fn connectors_must_fit_the_fmu_variables_they_name() {
    let one = |connector: &str, after: &str| {
        ssd(
            &format!(
                "<ssd:Elements><ssd:Component name=\"A\" source=\"box.fmu\"><ssd:Connectors>{connector}</ssd:Connectors></ssd:Component></ssd:Elements>"
            ),
            after,
        )
    };
    for (connector, after, want) in [
        (r#"<ssd:Connector name="y" kind="input"/>"#, "", "the connector's kind is input but the FMU variable's causality is output"),
        (r#"<ssd:Connector name="u" kind="input"><ssc:Integer/></ssd:Connector>"#, "", "declared as ssc:Integer but the FMU variable is Real"),
        (
            r#"<ssd:Connector name="u" kind="input"><ssc:Real unit="mm"/></ssd:Connector>"#,
            r#"<ssd:Units><ssc:Unit name="mm"><ssc:BaseUnit m="1" factor="0.001"/></ssc:Unit></ssd:Units>"#,
            "declared with unit 'mm' but the FMU variable's unit is 'm'",
        ),
        (r#"<ssd:Connector name="ei" kind="input"><ssc:Enumeration name="Mode"/></ssd:Connector>"#, "", "Enumeration 'Mode', which the SSD's Enumerations do not define"),
        (
            r#"<ssd:Connector name="ei" kind="input"><ssc:Enumeration name="Mode"/></ssd:Connector>"#,
            r#"<ssd:Enumerations><ssc:Enumeration name="Mode"><ssc:Item name="a" value="1"/></ssc:Enumeration></ssd:Enumerations>"#,
            "Enumeration 'Mode' of the SSD has items a=1 but the FMU variable's Enumeration 'Mode' has a=1, b=2",
        ),
    ] {
        let err = plan(&one(connector, after)).unwrap_err();
        assert!(matches!(err, SystemError::Plan(PlanError::Connector { .. })), "{err}");
        assert_mentions(&err, &["connector '", "of component 'A'", want]);
    }
    // A fitting declaration (unit under another name with the same definition) passes.
    let ok = one(
        r#"<ssd:Connector name="u" kind="input"><ssc:Real unit="metre"/></ssd:Connector><ssd:Connector name="ei" kind="input"><ssc:Enumeration name="Mode"/></ssd:Connector>"#,
        r#"<ssd:Enumerations><ssc:Enumeration name="Mode"><ssc:Item name="b" value="2"/><ssc:Item name="a" value="1"/></ssc:Enumeration></ssd:Enumerations><ssd:Units><ssc:Unit name="metre"><ssc:BaseUnit m="1"/></ssc:Unit></ssd:Units>"#,
    );
    plan(&ok).unwrap();
}

/// The cycle of an algebraic-loop error.
fn cycle(err: SystemError) -> Vec<String> {
    match err {
        SystemError::Plan(PlanError::AlgebraicLoop { cycle }) => cycle,
        other => panic!("expected an algebraic loop, got: {other}"),
    }
}

#[test]
fn algebraic_loops_follow_the_declared_dependencies_exactly() {
    // y depends on u: A.y -> B.u -> B.y -> A.u -> A.y.
    let looped = two_boxes(&[
        connection("A", "y", "B", "u"),
        connection("B", "y", "A", "u"),
    ]);
    let err = plan(&looped).unwrap_err();
    assert_mentions(
        &err,
        &[
            "algebraic loop through direct feedthrough: A.y -> B.u -> B.y -> A.u -> A.y",
            "--algorithm jacobi",
        ],
    );
    assert_eq!(cycle(err), ["A.y", "B.u", "B.y", "A.u", "A.y"]);
    // Jacobi delays every connection: no loop to order.
    assert!(plan_with(&looped, Algorithm::Jacobi, &[])
        .unwrap()
        .order
        .is_empty());
    // y does not depend on v, z on nothing (dependencies=""): no loop.
    plan(&two_boxes(&[
        connection("A", "y", "B", "v"),
        connection("B", "y", "A", "v"),
    ]))
    .unwrap();
    plan(&two_boxes(&[
        connection("A", "z", "B", "u"),
        connection("B", "z", "A", "u"),
    ]))
    .unwrap();
    // w has no dependencies attribute: it depends on every input (FMI 2.0), v included.
    let err = plan(&two_boxes(&[
        connection("A", "w", "B", "v"),
        connection("B", "w", "A", "v"),
    ]))
    .unwrap_err();
    assert_eq!(cycle(err), ["A.w", "B.v", "B.w", "A.v", "A.w"]);
    // A component feeding itself through direct feedthrough.
    let err = plan(&two_boxes(&[connection("A", "y", "A", "u")])).unwrap_err();
    assert_eq!(cycle(err), ["A.y", "A.u", "A.y"]);
}

#[test]
fn the_gauss_seidel_order_puts_every_node_after_what_it_depends_on() {
    let text = ssd(
        &format!(
            "<ssd:Elements>{}{}{}</ssd:Elements><ssd:Connections>{}{}{}</ssd:Connections>",
            box_component("C", ""),
            box_component("B", ""),
            box_component("A", ""),
            connection("B", "y", "C", "u"),
            connection("A", "y", "B", "u"),
            connection("C", "z", "A", "u")
        ),
        "",
    );
    let p = plan(&text).unwrap();
    let n = p.outputs.len();
    assert_eq!(p.order.len(), n + p.links.len());
    let position = |node: Node| p.order.iter().position(|&x| x == node).unwrap();
    let output = |name: &str| Node::Output((0..n).find(|&o| p.output_name(o) == name).unwrap());
    // A.y -> B.u -> B.y -> C.u -> C.y, and C.z (no dependencies) -> A.u before A.y is not
    // needed: A.y depends on A.u, so C.z must come first.
    let chain = [
        output("C.z"),
        Node::Link(2),
        output("A.y"),
        Node::Link(1),
        output("B.y"),
        Node::Link(0),
        output("C.y"),
    ];
    for pair in chain.windows(2) {
        assert!(
            position(pair[0]) < position(pair[1]),
            "{pair:?} in {:?}",
            p.order
        );
    }
    let mut all = p.order.clone();
    all.sort_by_key(|node| match node {
        Node::Output(o) => *o,
        Node::Link(l) => n + l,
    });
    all.dedup();
    assert_eq!(all.len(), p.order.len(), "every node exactly once");
}

/// A with the given content after its connectors, B plain, and system content `system`.
fn bound(a_extra: &str, system: &str) -> Result<cosim::system::SystemPlan, SystemError> {
    plan(&ssd(
        &format!(
            "{system}<ssd:Elements>{}{}</ssd:Elements>",
            box_component("A", a_extra),
            box_component("B", "")
        ),
        r#"<ssd:Units><ssc:Unit name="mm"><ssc:BaseUnit m="1" factor="0.001"/></ssc:Unit><ssc:Unit name="m"><ssc:BaseUnit m="1"/></ssc:Unit></ssd:Units>"#,
    ))
}

fn bindings(content: &str) -> String {
    format!("<ssd:ParameterBindings>{content}</ssd:ParameterBindings>")
}

#[test]
fn parameter_values_are_typed_checked_and_applied_with_precedence() {
    let p = bound(
        &bindings(
            &[
                inline_binding(
                    "",
                    &[
                        parameter("k", "Real", "1.5", None),
                        parameter("mode", "Enumeration", "b", None),
                        parameter("count", "Integer", "7", None),
                        parameter("flag", "Boolean", "1", None),
                        parameter("label", "String", "hi", None),
                        parameter("km", "Real", "0.5", Some("m")),
                    ]
                    .concat(),
                ),
                inline_binding("", &parameter("k", "Real", "2.5e3", Some("mm"))),
            ]
            .concat(),
        ),
        &bindings(
            &[
                inline_binding("", &parameter("A.count", "Integer", "8", None)),
                inline_binding("B.", &parameter("k", "Real", "4", None)),
            ]
            .concat(),
        ),
    )
    .unwrap();
    let a = |name: &str, value: Value| Assignment {
        name: name.to_owned(),
        value,
    };
    assert_eq!(
        p.components[0].parameters,
        [
            a("k", Value::Real(2.5)),
            a("mode", Value::Integer(2)),
            a("count", Value::Integer(8)),
            a("flag", Value::Boolean(true)),
            a("label", Value::String("hi".to_owned())),
            a("km", Value::Real(500.0)),
        ]
    );
    assert_eq!(p.components[1].parameters, [a("k", Value::Real(4.0))]);
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
}

#[test]
fn unmatched_parameter_names_are_ignored_with_a_warning_each() {
    let p = bound(
        &bindings(&inline_binding(
            "",
            &parameter("nothing", "Real", "1", None),
        )),
        &bindings(&inline_binding(
            "",
            &[
                parameter("A.nothing", "Real", "1", None),
                parameter("loose", "Real", "1", None),
            ]
            .concat(),
        )),
    )
    .unwrap();
    assert_eq!(p.warnings.len(), 3, "{:?}", p.warnings);
    assert!(p.warnings[0].contains("'nothing' from inline parameter set bound to component 'A' matches no variable of FMU 'Box'"));
    assert!(
        p.warnings[1].contains("'A.nothing'")
            && p.warnings[1].contains("matches no variable of component 'A'")
    );
    assert!(
        p.warnings[2].contains("'loose'")
            && p.warnings[2].contains("neither a connector of the system nor COMPONENT.VARIABLE")
    );
    assert!(p.components.iter().all(|c| c.parameters.is_empty()));
}

#[test]
fn bad_parameter_values_name_the_parameter_and_the_problem() {
    for (p, want) in [
        (parameter("k", "Real", "11", None), "outside the range [0, 10]"),
        (parameter("k", "Integer", "3", None), "type mismatch: an ssv:Integer value for the Real variable 'k'"),
        (parameter("mode", "Enumeration", "zzz", None), "zzz"),
        (parameter("cp", "Real", "1", None), "variable 'cp' (calculatedParameter, fixed variability) cannot be set before initialization"),
        (parameter("c", "Real", "1", None), "variable 'c' (local, constant variability)"),
        (parameter("k", "Real", "1", Some("m/s")), "unit mismatch"),
    ] {
        let err = bound(&bindings(&inline_binding("", &p)), "").unwrap_err();
        assert!(matches!(err, SystemError::Plan(PlanError::Parameter { .. })), "{err}");
        assert_mentions(&err, &["parameter '", "inline parameter set bound to component 'A'", want]);
    }
}

#[test]
fn system_parameter_connectors_pass_their_bound_value_to_components() {
    let system = |binding: &str| {
        format!(
            "<ssd:Connectors><ssd:Connector name=\"gain\" kind=\"parameter\"><ssc:Real unit=\"mm\"/></ssd:Connector></ssd:Connectors>{binding}"
        )
    };
    let connections = format!(
        "<ssd:Connections>{}{}</ssd:Connections>",
        connection("", "gain", "A", "k"),
        connection("B", "k", "", "gain")
    );
    let text = |binding: &str| {
        ssd(
            &format!(
                "{}<ssd:Elements>{}{}</ssd:Elements>{connections}",
                system(binding),
                box_component(
                    "A",
                    &bindings(&inline_binding("", &parameter("k", "Real", "9", None)))
                ),
                box_component("B", "")
            ),
            r#"<ssd:Units><ssc:Unit name="mm"><ssc:BaseUnit m="1" factor="0.001"/></ssc:Unit></ssd:Units>"#,
        )
    };
    // 5000 mm (the connector's unit) = 5 m, overriding A's own binding.
    let p = plan(&text(&bindings(&inline_binding(
        "",
        &parameter("gain", "Real", "5000", None),
    ))))
    .unwrap();
    for c in 0..2 {
        assert_eq!(
            p.components[c].parameters,
            [Assignment {
                name: "k".into(),
                value: Value::Real(5.0)
            }]
        );
    }
    let err = plan(&text("")).unwrap_err();
    assert_mentions(
        &err,
        &[
            "system connector 'gain' (parameter) of system",
            "feeds A.k by connection gain -> A.k but has no value",
        ],
    );
}

/// Box components A and B under a system with input connectors `force` (Real, mm; to A.u
/// and B.mm), `level` (Integer-valued: to A.ni), `spare` (connected to nothing) and the
/// parameter connector `gain` (to A.k, bound to 2).
fn system_inputs() -> String {
    let connectors = [
        ("force", "input", "<ssc:Real unit=\"mm\"/>"),
        ("level", "input", ""),
        ("spare", "input", "<ssc:Real/>"),
        ("gain", "parameter", "<ssc:Real/>"),
    ]
    .map(|(n, k, ty)| format!("<ssd:Connector name=\"{n}\" kind=\"{k}\">{ty}</ssd:Connector>"))
    .concat();
    ssd(
        &format!(
            "<ssd:Connectors>{connectors}</ssd:Connectors>{}<ssd:Elements>{}{}</ssd:Elements><ssd:Connections>{}{}{}{}</ssd:Connections>",
            bindings(&inline_binding("", &parameter("gain", "Real", "2", None))),
            box_component("A", ""),
            box_component("B", ""),
            connection("", "force", "A", "u"),
            connection("", "force", "B", "mm"),
            connection("", "level", "A", "ni"),
            connection("", "gain", "A", "k"),
        ),
        r#"<ssd:Units><ssc:Unit name="mm"><ssc:BaseUnit m="1" factor="0.001"/></ssc:Unit></ssd:Units>"#,
    )
}

#[test]
fn external_inputs_are_connected_real_input_connectors_of_the_system() {
    let text = system_inputs();
    // Without a value the input connectors are an error that points to external inputs.
    let err = plan(&text).unwrap_err();
    assert_mentions(
        &err,
        &[
            "system connector 'force' (input) of system",
            "feeds A.u by connection force -> A.u but has no value",
            "as an external input (`cosim run --input`)",
        ],
    );
    // `force` as an external input (without `level`, which would still need a value): mm on
    // the connector, m on A.u (× 0.001), mm on B.mm (unchanged).
    let p = plan_inputs(
        &text.replace(&connection("", "level", "A", "ni"), ""),
        &["force"],
    )
    .unwrap();
    assert_eq!(
        p.inputs,
        [ExternalInput {
            connector: "force".into(),
            targets: vec![
                InputTarget {
                    component: 0,
                    variable: "u".into(),
                    conversion: Some(Conversion {
                        scale: 0.001,
                        shift: 0.0
                    }),
                },
                InputTarget {
                    component: 1,
                    variable: "mm".into(),
                    conversion: None,
                },
            ],
        }]
    );
    // Not set before initialization: only the bound parameter is.
    assert_eq!(
        p.components[0].parameters,
        [Assignment {
            name: "k".into(),
            value: Value::Real(2.0)
        }]
    );
    // A bound value as well: it applies before initialization (1000 mm = 1 m), with one
    // warning although the connector drives two inputs.
    let gain = parameter("gain", "Real", "2", None);
    let both = text
        .replace(
            &gain,
            &(gain.clone() + &parameter("force", "Real", "1000", None)),
        )
        .replace(&connection("", "level", "A", "ni"), "");
    let p = plan_inputs(&both, &["force"]).unwrap();
    let warned = p.warnings.iter().filter(|w| {
        w.contains("system connector 'force' has a value from")
            && w.contains("the input's from the start time on")
    });
    assert_eq!(warned.count(), 1, "{:?}", p.warnings);
    assert!(p.components[0].parameters.contains(&Assignment {
        name: "u".into(),
        value: Value::Real(1.0)
    }));
    let cases: [(&[&str], &[&str]); 5] = [
        (
            &["force", "nope"],
            &[
                "external input 'nope' of system 'top'",
                "no such connector (its input connectors: force, level, spare)",
            ],
        ),
        (
            &["gain"],
            &[
                "external input 'gain'",
                "the connector is parameter, not input",
            ],
        ),
        (
            &["force", "level"],
            &[
                "external input 'level'",
                "drives A.ni by connection level -> A.ni, which is not a Real",
            ],
        ),
        (
            &["force", "spare"],
            &["external input 'spare'", "connected to no component input"],
        ),
        (
            &["force", "force"],
            &["external input 'force'", "given twice"],
        ),
    ];
    for (inputs, want) in cases {
        let err = plan_inputs(&text, inputs).unwrap_err();
        assert!(
            matches!(err, SystemError::Plan(PlanError::ExternalInput { .. })),
            "{err}"
        );
        assert_mentions(&err, want);
    }
}

#[test]
fn component_steps_must_divide_the_system_step() {
    let annotated = |step: &str| {
        ssd(
            &format!(
                "<ssd:Elements>{}{}</ssd:Elements>",
                box_component(
                    "A",
                    &format!("<ssd:Annotations><ssc:Annotation type=\"org.ilcosim\"><ComponentStep stepSize=\"{step}\"/></ssc:Annotation></ssd:Annotations>")
                ),
                box_component("B", "")
            ),
            "",
        )
    };
    let substeps =
        |p: &cosim::system::SystemPlan| p.components.iter().map(|c| c.substeps).collect::<Vec<_>>();
    assert_eq!(substeps(&plan(&annotated("2.5e-4")).unwrap()), [4, 1]);
    // The option overrides the annotation; h/h_c is rounded only within 1e-9.
    let p = plan_with(
        &annotated("2.5e-4"),
        Algorithm::Jacobi,
        &[("A", 5e-4), ("B", 1e-3 / 3.0)],
    )
    .unwrap();
    assert_eq!(substeps(&p), [2, 3]);
    for (steps, want) in [
        (
            vec![("A", 3e-4)],
            "component 'A': its step 0.0003 does not divide the system step 0.001",
        ),
        (
            vec![("B", 2e-3)],
            "component 'B': its step 0.002 is larger than the system step 0.001",
        ),
        (
            vec![("Z", 1e-4)],
            "component 'Z': no such component in system 'top' (components: A, B)",
        ),
    ] {
        let err = plan_with(&annotated("2.5e-4"), Algorithm::Jacobi, &steps).unwrap_err();
        assert!(
            matches!(err, SystemError::Plan(PlanError::ComponentStep { .. })),
            "{err}"
        );
        assert_mentions(&err, &[want]);
    }
}
