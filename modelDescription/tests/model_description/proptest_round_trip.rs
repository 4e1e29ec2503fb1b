//! Property: every valid description — random variables over all legal
//! causality/variability/initial combinations and all five types, random texts with XML
//! special characters, extreme numbers — survives writing and reading unchanged.

use model_description::rules::{allowed_initials, start_requirement};
use model_description::*;
use proptest::prelude::*;

/// The legal causality/variability cells of the FMI 2.0 table.
const LEGAL: &[(Causality, Variability)] = &[
    (Causality::Output, Variability::Constant),
    (Causality::Local, Variability::Constant),
    (Causality::Parameter, Variability::Fixed),
    (Causality::CalculatedParameter, Variability::Fixed),
    (Causality::Local, Variability::Fixed),
    (Causality::Parameter, Variability::Tunable),
    (Causality::CalculatedParameter, Variability::Tunable),
    (Causality::Local, Variability::Tunable),
    (Causality::Input, Variability::Discrete),
    (Causality::Output, Variability::Discrete),
    (Causality::Local, Variability::Discrete),
    (Causality::Input, Variability::Continuous),
    (Causality::Output, Variability::Continuous),
    (Causality::Local, Variability::Continuous),
];

const UNITS: &[&str] = &["m", "rad", "N.m"];

/// Texts with markup characters, quotes, non-ASCII, tabs and line breaks.
fn text() -> impl Strategy<Value = String> {
    "[a-zA-Z0-9 <>&\"'=/;é€😀\t\n\r-]{0,12}"
}

/// Finite doubles across the whole range, including signed zero and subnormals.
fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>().prop_filter("finite", |v| v.is_finite()),
        Just(0.0),
        Just(-0.0),
        Just(5e-324),
        -1e3..1e3f64,
    ]
}

/// Raw randomness for one variable; turned into a valid variable by `build_variable`.
#[derive(Debug, Clone)]
struct VariableSeed {
    cell: usize,
    initial_pick: usize,
    optional_start: bool,
    kind: usize,
    description: Option<String>,
    unit: Option<usize>,
    a: f64,
    b: f64,
    c: f64,
    int_a: i32,
    int_b: i32,
    flag: bool,
    string: String,
}

fn variable_seed() -> impl Strategy<Value = VariableSeed> {
    (
        (0..LEGAL.len(), 0..3usize, any::<bool>(), 0..5usize),
        (
            proptest::option::of(text()),
            proptest::option::of(0..UNITS.len()),
        ),
        (finite(), finite(), finite()),
        (any::<i32>(), any::<i32>(), any::<bool>(), text()),
    )
        .prop_map(
            |(
                (cell, initial_pick, optional_start, kind),
                (description, unit),
                (a, b, c),
                (int_a, int_b, flag, string),
            )| {
                VariableSeed {
                    cell,
                    initial_pick,
                    optional_start,
                    kind,
                    description,
                    unit,
                    a,
                    b,
                    c,
                    int_a,
                    int_b,
                    flag,
                    string,
                }
            },
        )
}

/// Sorted (min, start, max) from three numbers, so that min <= start <= max.
fn ordered<T: PartialOrd + Copy>(mut v: [T; 3]) -> [T; 3] {
    v.sort_by(|x, y| x.partial_cmp(y).unwrap());
    v
}

fn build_variable(
    position: usize,
    seed: &VariableSeed,
    enum_values: &[i32],
    structured: bool,
) -> ScalarVariable {
    let (causality, mut variability) = LEGAL[seed.cell];
    if seed.kind != 0 && variability == Variability::Continuous {
        // Only Real variables can be continuous.
        variability = Variability::Discrete;
    }
    let initials = allowed_initials(causality, variability);
    let initial = match initials.len() {
        0 => None,
        n if seed.initial_pick == 2 => Some(initials[position % n]),
        n => Some(initials[seed.initial_pick % n]).filter(|_| seed.optional_start),
    };
    let effective = initial.or_else(|| {
        ScalarVariable::new("", 0, causality, variability, VariableType::default())
            .effective_initial()
    });
    let has_start = start_requirement(causality, effective).unwrap_or(seed.optional_start);
    let [lo, mid, hi] = ordered([seed.a, seed.b, seed.c]);
    let [ilo, imid, ihi] = ordered([seed.int_a, seed.int_b, seed.int_a / 2]);
    let bounded = seed.flag;
    let ty = match seed.kind {
        0 => VariableType::Real(RealVariable {
            quantity: seed.description.clone(),
            unit: seed.unit.map(|u| UNITS[u].to_owned()),
            relative_quantity: seed.flag,
            min: Some(if bounded { lo } else { f64::NEG_INFINITY }),
            max: bounded.then_some(hi),
            nominal: Some(seed.c.abs()).filter(|_| seed.optional_start),
            unbounded: !seed.flag,
            start: has_start.then_some(mid),
            ..RealVariable::default()
        }),
        1 => VariableType::Integer(IntegerVariable {
            min: bounded.then_some(ilo),
            max: Some(ihi),
            start: has_start.then_some(imid),
            ..IntegerVariable::default()
        }),
        2 => VariableType::Boolean(BooleanVariable {
            start: has_start.then_some(seed.flag),
            ..BooleanVariable::default()
        }),
        3 => VariableType::String(StringVariable {
            start: has_start.then(|| seed.string.clone()),
            ..StringVariable::default()
        }),
        _ => VariableType::Enumeration(EnumerationVariable {
            declared_type: "Choice".to_owned(),
            start: has_start
                .then(|| enum_values[seed.int_a.unsigned_abs() as usize % enum_values.len()]),
            ..EnumerationVariable::default()
        }),
    };
    ScalarVariable {
        name: if structured {
            format!("v{position}.a_{}[{}]", seed.kind, seed.int_a.unsigned_abs())
        } else {
            format!(
                "v{position} {}",
                seed.string.replace(['\t', '\n', '\r'], " ")
            )
        },
        // Distinct value references: aliases are covered by the rule tests.
        value_reference: position as u32 * 7,
        description: seed.description.clone(),
        initial,
        ..ScalarVariable::new("", 0, causality, variability, ty)
    }
}

fn description() -> impl Strategy<Value = ModelDescription> {
    (
        (
            text(),
            text(),
            proptest::option::of(text()),
            any::<[bool; 6]>(),
            0..4u32,
        ),
        proptest::collection::vec(variable_seed(), 1..16),
        proptest::collection::btree_set(-50..50i32, 1..5),
        (
            proptest::option::of(finite()),
            1e-9..1e3f64,
            proptest::option::of(1e-12..1.0f64),
        ),
        proptest::option::of((2000..2100u16, 1..=12u8, 1..=28u8, 0..24u8, 0..60u8, 0..60u8)),
    )
        .prop_map(
            |(
                (name, guid, author, flags, order),
                seeds,
                items,
                (start, span, tolerance),
                stamp,
            )| {
                let items: Vec<i32> = items.into_iter().collect();
                let mut md = ModelDescription::new(name, guid);
                md.author = author;
                md.generation_date_and_time =
                    stamp.map(|(y, mo, d, h, mi, s)| DateTime::utc(y, mo, d, h, mi, s).unwrap());
                md.variable_naming_convention = if flags[5] {
                    VariableNamingConvention::Structured
                } else {
                    VariableNamingConvention::Flat
                };
                md.co_simulation = Some(CoSimulation {
                    model_identifier: "Model_1".to_owned(),
                    needs_execution_tool: flags[0],
                    can_handle_variable_communication_step_size: flags[1],
                    can_interpolate_inputs: flags[2],
                    max_output_derivative_order: order,
                    can_get_and_set_fmu_state: flags[3],
                    can_serialize_fmu_state: flags[4],
                    ..CoSimulation::default()
                });
                if flags[0] {
                    md.model_exchange = Some(ModelExchange {
                        model_identifier: "Model_1".to_owned(),
                        provides_directional_derivative: flags[1],
                        source_files: vec![SourceFile {
                            name: "a b.c".to_owned(),
                        }],
                        ..ModelExchange::default()
                    });
                }
                md.unit_definitions = UNITS
                    .iter()
                    .map(|u| Unit {
                        name: (*u).to_owned(),
                        base_unit: Some(BaseUnit {
                            m: 1,
                            factor: span,
                            offset: -span,
                            ..BaseUnit::default()
                        }),
                        display_units: Vec::new(),
                    })
                    .collect();
                md.type_definitions = vec![SimpleType {
                    name: "Choice".to_owned(),
                    description: None,
                    ty: SimpleTypeKind::Enumeration(EnumerationType {
                        quantity: None,
                        items: items
                            .iter()
                            .map(|&value| EnumerationItem {
                                name: format!("item{value}"),
                                value,
                                description: None,
                            })
                            .collect(),
                    }),
                }];
                md.default_experiment = Some(DefaultExperiment {
                    start_time: start,
                    stop_time: start.map(|s| s + span.max(s.abs())),
                    tolerance,
                    step_size: Some(span),
                });
                md.model_variables = seeds
                    .iter()
                    .enumerate()
                    .map(|(position, seed)| build_variable(position, seed, &items, flags[5]))
                    .collect();
                let all_knowns: Vec<u32> = (1..=md.model_variables.len() as u32).collect();
                for (i, v) in md.model_variables.iter().enumerate() {
                    let index = i as u32 + 1;
                    if v.causality == Causality::Output {
                        let deps = index
                            .is_multiple_of(2)
                            .then(|| all_knowns.iter().copied().filter(|d| d % 3 == 0).collect());
                        md.model_structure.outputs.push(Unknown {
                            index,
                            dependencies: deps,
                            dependencies_kind: None,
                        });
                    }
                    let calculated = matches!(
                        v.effective_initial(),
                        Some(Initial::Approx | Initial::Calculated)
                    );
                    if v.causality == Causality::CalculatedParameter
                        || (v.causality == Causality::Output && calculated)
                    {
                        md.model_structure.initial_unknowns.push(Unknown {
                            index,
                            dependencies: Some(vec![]),
                            dependencies_kind: Some(vec![]),
                        });
                    }
                }
                md
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn valid_descriptions_round_trip(md in description()) {
        prop_assert_eq!(md.problems(), Vec::<Error>::new());
        let xml = md.to_xml().unwrap();
        let back = ModelDescription::parse(&xml).unwrap();
        prop_assert_eq!(&back, &md);
        prop_assert_eq!(back.to_xml().unwrap(), xml);
    }

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        // Random text is rejected (or, very rarely, accepted) but never crashes the reader.
        let _ = ModelDescription::parse(&text);
    }

    #[test]
    fn truncations_of_a_valid_file_are_errors(cut in 0usize..4000) {
        let md = description_fixture();
        let xml = md.to_xml().unwrap();
        let end = xml.trim_end().len();
        let cut = cut.min(end.saturating_sub(1));
        if xml.is_char_boundary(cut) {
            prop_assert!(ModelDescription::parse(&xml[..cut]).is_err());
        }
    }
}

/// A fixed, moderately sized valid description for the truncation property.
fn description_fixture() -> ModelDescription {
    let mut md = ModelDescription::new("Fixture", "{1}");
    md.co_simulation = Some(CoSimulation {
        model_identifier: "Fixture".to_owned(),
        ..CoSimulation::default()
    });
    md.model_variables = (0..20)
        .map(|i| {
            ScalarVariable::new(
                format!("x{i}"),
                i,
                Causality::Output,
                Variability::Continuous,
                VariableType::Real(RealVariable {
                    unit: Some("m".to_owned()),
                    ..RealVariable::default()
                }),
            )
        })
        .collect();
    md.model_structure.outputs = (1..=20).map(Unknown::new).collect();
    md.model_structure.initial_unknowns = (1..=20).map(Unknown::new).collect();
    md
}
