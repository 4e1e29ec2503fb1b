//! The variable table of the TwoLinkArm FMU, defined once (types from
//! [`fmi_export::variables`]).
//!
//! Everything the FMU says about its variables comes from [`VARIABLES`]: the value reference
//! of a variable is its position in the table, modelDescription.xml and
//! documentation/index.html are generated from it, and the `fmi2Get…`/`fmi2Set…` functions
//! look variables up in it. Parameter start values are read from [`PlantConfig::default`]
//! through the accessors, so the physics defaults are the only place the numbers live.

use crate::physics::{FrictionModel, Outputs, PlantConfig, SolverMethod, Stiction};
use fmi_export::variables;
pub use fmi_export::variables::{BaseType, EnumItem, EnumType, InitialDependency, UnitSpec, Value};

/// Radian.
pub static RAD: UnitSpec = UnitSpec::new("rad", 0, 0, 0, 1);
/// Radian per second.
pub static RAD_PER_S: UnitSpec = UnitSpec::new("rad/s", 0, 0, -1, 1);
/// Newton metre (torque).
pub static N_M: UnitSpec = UnitSpec::new("N.m", 1, 2, -2, 0);
/// Newton metre second per radian (viscous friction, bristle damping).
pub static N_M_S_PER_RAD: UnitSpec = UnitSpec::new("N.m.s/rad", 1, 2, -1, -1);
/// Newton metre per radian (bristle stiffness).
pub static N_M_PER_RAD: UnitSpec = UnitSpec::new("N.m/rad", 1, 2, -2, -1);
/// Second per radian (Stribeck decay rates).
pub static S_PER_RAD: UnitSpec = UnitSpec::new("s/rad", 0, 0, 1, -1);
/// Kilogram.
pub static KG: UnitSpec = UnitSpec::new("kg", 1, 0, 0, 0);
/// Metre.
pub static M: UnitSpec = UnitSpec::new("m", 0, 1, 0, 0);
/// Metre per second squared.
pub static M_PER_S2: UnitSpec = UnitSpec::new("m/s2", 0, 1, -2, 0);
/// Second.
pub static S: UnitSpec = UnitSpec::new("s", 0, 0, 1, 0);

/// Every unit used by [`VARIABLES`], in the order of `UnitDefinitions`.
pub static UNITS: [&UnitSpec; 10] = [
    &RAD,
    &RAD_PER_S,
    &N_M,
    &N_M_S_PER_RAD,
    &N_M_PER_RAD,
    &S_PER_RAD,
    &KG,
    &M,
    &M_PER_S2,
    &S,
];

/// The friction model selector (`friction_model`).
pub static FRICTION_MODEL_TYPE: EnumType = EnumType {
    name: "FrictionModel",
    description: "Friction model acting on both joints",
    items: &[
        EnumItem {
            name: "none",
            value: 1,
            description: "No friction",
        },
        EnumItem {
            name: "coulomb_viscous",
            value: 2,
            description: "Coulomb plus viscous friction F = fv v + fc sgn(v)",
        },
        EnumItem {
            name: "stribeck",
            value: 3,
            description: "Five-parameter Stribeck map (alpha0, alpha1, alpha2, beta1, beta2)",
        },
        EnumItem {
            name: "lugre",
            value: 4,
            description: "LuGre dynamic friction with one bristle state per joint",
        },
    ],
};

/// The zero-velocity treatment selector (`stiction`).
pub static STICTION_TYPE: EnumType = EnumType {
    name: "Stiction",
    description: "Treatment of friction at zero velocity (static friction models)",
    items: &[
        EnumItem {
            name: "stick_slip",
            value: 1,
            description: "A joint at rest sticks while its holding torque is below breakaway",
        },
        EnumItem {
            name: "map",
            value: 2,
            description: "Plain static map with sgn(0) = 0",
        },
    ],
};

/// The Runge-Kutta pair selector (`solver.method`).
pub static SOLVER_METHOD_TYPE: EnumType = EnumType {
    name: "SolverMethod",
    description: "Runge-Kutta pair integrating the static friction models",
    items: &[
        EnumItem {
            name: "dopri5",
            value: 1,
            description: "Dormand-Prince 5(4): the cheaper one for short communication steps",
        },
        EnumItem {
            name: "dop853",
            value: 2,
            description: "Dormand-Prince 8(5,3): the cheaper one for long steps at tight tolerance",
        },
    ],
};

fn method_code(method: SolverMethod) -> i32 {
    match method {
        SolverMethod::Dopri5 => 1,
        SolverMethod::Dop853 => 2,
    }
}

fn set_method(config: &mut PlantConfig, code: i32) -> bool {
    config.solver.method = match code {
        1 => SolverMethod::Dopri5,
        2 => SolverMethod::Dop853,
        _ => return false,
    };
    true
}

/// A variable of the table.
pub type VariableSpec = fmi_export::variables::VariableSpec<PlantConfig, Outputs>;
/// How a variable of the table is read and written.
pub type Access = fmi_export::variables::Access<PlantConfig, Outputs>;

fn friction_code(model: FrictionModel) -> i32 {
    match model {
        FrictionModel::None => 1,
        FrictionModel::CoulombViscous => 2,
        FrictionModel::Stribeck => 3,
        FrictionModel::LuGre => 4,
    }
}

fn set_friction(config: &mut PlantConfig, code: i32) -> bool {
    config.friction = match code {
        1 => FrictionModel::None,
        2 => FrictionModel::CoulombViscous,
        3 => FrictionModel::Stribeck,
        4 => FrictionModel::LuGre,
        _ => return false,
    };
    true
}

fn stiction_code(stiction: Stiction) -> i32 {
    match stiction {
        Stiction::StickSlip => 1,
        Stiction::Map => 2,
    }
}

fn set_stiction(config: &mut PlantConfig, code: i32) -> bool {
    config.stiction = match code {
        1 => Stiction::StickSlip,
        2 => Stiction::Map,
        _ => return false,
    };
    true
}

/// A fixed Real parameter reached through a field path of [`PlantConfig`].
macro_rules! real_param {
    ($name:expr, $unit:expr, $desc:expr, $($path:tt)+) => {
        VariableSpec {
            name: $name,
            description: $desc,
            unit: $unit,
            access: Access::Real {
                get: |c: &PlantConfig| c.$($path)+,
                set: |c: &mut PlantConfig, v: f64| c.$($path)+ = v,
            },
        }
    };
}

/// One per-joint parameter entry: `real` or `boolean` kind, field of
/// [`crate::physics::JointFriction`], unit and description.
macro_rules! joint_param {
    ($j:literal, real, $field:ident, $unit:expr, $desc:literal) => {
        real_param!(
            concat!("joint", $j, ".", stringify!($field)),
            $unit,
            concat!("Joint ", $j, ": ", $desc),
            joints[$j - 1].$field
        )
    };
    ($j:literal, boolean, $field:ident, $unit:expr, $desc:literal) => {
        VariableSpec {
            name: concat!("joint", $j, ".", stringify!($field)),
            description: concat!("Joint ", $j, ": ", $desc),
            unit: $unit,
            access: Access::Boolean {
                get: |c: &PlantConfig| c.joints[$j - 1].$field,
                set: |c: &mut PlantConfig, v: bool| c.joints[$j - 1].$field = v,
            },
        }
    };
}

/// Builds the table: the leading entries, then the per-joint fields for every joint (listed
/// once, expanded per joint by recursion over the joint numbers), then the trailing entries.
macro_rules! variable_table {
    (@joints [$($done:expr,)*] [] $fields:tt [$($tail:expr,)*]) => {
        [$($done,)* $($tail,)*]
    };
    (@joints [$($done:expr,)*] [$j:literal $($js:literal)*]
        [$($kind:ident $field:ident $unit:expr, $desc:literal;)*] $tail:tt) => {
        variable_table!(@joints
            [$($done,)* $(joint_param!($j, $kind, $field, $unit, $desc),)*]
            [$($js)*]
            [$($kind $field $unit, $desc;)*]
            $tail)
    };
    (head: [$($head:expr,)*] joints: [$($j:literal)*] fields: $fields:tt tail: $tail:tt) => {
        variable_table!(@joints [$($head,)*] [$($j)*] $fields $tail)
    };
}

/// Number of variables in [`VARIABLES`].
pub const VARIABLE_COUNT: usize = 53;

/// The variable table; the value reference of `VARIABLES[i]` is `i`.
pub static VARIABLES: [VariableSpec; VARIABLE_COUNT] = variable_table!(
    head: [
        VariableSpec {
            name: "tau1",
            description: "Input torque at joint 1",
            unit: Some(&N_M),
            access: Access::Input(0),
        },
        VariableSpec {
            name: "tau2",
            description: "Input torque at joint 2",
            unit: Some(&N_M),
            access: Access::Input(1),
        },
        VariableSpec {
            name: "q1",
            description: "Angle of joint 1",
            unit: Some(&RAD),
            access: Access::Output {
                get: |o: &Outputs| o.q[0],
                feedthrough: false,
                initial: InitialDependency::Parameter("q1_0"),
            },
        },
        VariableSpec {
            name: "q2",
            description: "Angle of joint 2 (relative to link 1)",
            unit: Some(&RAD),
            access: Access::Output {
                get: |o: &Outputs| o.q[1],
                feedthrough: false,
                initial: InitialDependency::Parameter("q2_0"),
            },
        },
        VariableSpec {
            name: "dq1",
            description: "Angular velocity of joint 1",
            unit: Some(&RAD_PER_S),
            access: Access::Output {
                get: |o: &Outputs| o.dq[0],
                feedthrough: false,
                initial: InitialDependency::Parameter("dq1_0"),
            },
        },
        VariableSpec {
            name: "dq2",
            description: "Angular velocity of joint 2",
            unit: Some(&RAD_PER_S),
            access: Access::Output {
                get: |o: &Outputs| o.dq[1],
                feedthrough: false,
                initial: InitialDependency::Parameter("dq2_0"),
            },
        },
        VariableSpec {
            name: "tau_f1",
            description: "Friction torque at joint 1, acting against the motion \
                          (the holding torque while the joint sticks)",
            unit: Some(&N_M),
            access: Access::Output {
                get: |o: &Outputs| o.tau_f[0],
                feedthrough: true,
                initial: InitialDependency::Everything,
            },
        },
        VariableSpec {
            name: "tau_f2",
            description: "Friction torque at joint 2, acting against the motion \
                          (the holding torque while the joint sticks)",
            unit: Some(&N_M),
            access: Access::Output {
                get: |o: &Outputs| o.tau_f[1],
                feedthrough: true,
                initial: InitialDependency::Everything,
            },
        },
        real_param!("m1", Some(&KG), "Point mass at the tip of link 1", arm.m1),
        real_param!("m2", Some(&KG), "Point mass at the tip of link 2", arm.m2),
        real_param!("l1", Some(&M), "Length of link 1", arm.l1),
        real_param!("l2", Some(&M), "Length of link 2", arm.l2),
        real_param!("g", Some(&M_PER_S2), "Gravitational acceleration in the plane of motion", arm.g),
        real_param!("q1_0", Some(&RAD), "Initial angle of joint 1", q0[0]),
        real_param!("q2_0", Some(&RAD), "Initial angle of joint 2", q0[1]),
        real_param!("dq1_0", Some(&RAD_PER_S), "Initial angular velocity of joint 1", dq0[0]),
        real_param!("dq2_0", Some(&RAD_PER_S), "Initial angular velocity of joint 2", dq0[1]),
        VariableSpec {
            name: "friction_model",
            description: "Friction model of both joints",
            unit: None,
            access: Access::Enumeration {
                ty: &FRICTION_MODEL_TYPE,
                get: |c: &PlantConfig| friction_code(c.friction),
                set: set_friction,
            },
        },
        VariableSpec {
            name: "stiction",
            description: "Treatment of zero velocity for the static friction models",
            unit: None,
            access: Access::Enumeration {
                ty: &STICTION_TYPE,
                get: |c: &PlantConfig| stiction_code(c.stiction),
                set: set_stiction,
            },
        },
    ]
    joints: [1 2]
    fields: [
        real fc Some(&N_M), "Coulomb friction level (Coulomb + viscous and LuGre)";
        real fv Some(&N_M_S_PER_RAD), "Viscous friction coefficient (Coulomb + viscous and LuGre)";
        real alpha0 Some(&N_M), "Stribeck alpha0, constant term";
        real alpha1 Some(&N_M), "Stribeck alpha1, amplitude of the exp(-beta1 |v|) term";
        real alpha2 Some(&N_M), "Stribeck alpha2, amplitude of the (1 - exp(-beta2 |v|)) term";
        real beta1 Some(&S_PER_RAD), "Stribeck beta1, decay rate of the alpha1 term";
        real beta2 Some(&S_PER_RAD), "Stribeck beta2, rise rate of the alpha2 term";
        boolean asymmetric None, "Use the *_neg Stribeck alphas for negative velocity";
        real alpha0_neg Some(&N_M), "Stribeck alpha0 for negative velocity (asymmetric)";
        real alpha1_neg Some(&N_M), "Stribeck alpha1 for negative velocity (asymmetric)";
        real alpha2_neg Some(&N_M), "Stribeck alpha2 for negative velocity (asymmetric)";
        real sigma0 Some(&N_M_PER_RAD), "LuGre bristle stiffness sigma0";
        real sigma1 Some(&N_M_S_PER_RAD), "LuGre bristle damping sigma1";
        real fs Some(&N_M), "LuGre static (breakaway) friction level Fs";
        real vs Some(&RAD_PER_S), "LuGre Stribeck velocity vs";
    ]
    tail: [
        real_param!("solver.rtol", None, "Relative tolerance of the internal adaptive integrator", solver.rtol),
        real_param!("solver.atol", None, "Absolute tolerance of the internal adaptive integrator", solver.atol),
        real_param!("solver.max_step", Some(&S), "Largest internal integrator step", solver.max_step),
        VariableSpec {
            name: "solver.method",
            description: "Runge-Kutta pair of the static friction models (LuGre: Rosenbrock)",
            unit: None,
            access: Access::Enumeration {
                ty: &SOLVER_METHOD_TYPE,
                get: |c: &PlantConfig| method_code(c.solver.method),
                set: set_method,
            },
        },
    ]
);

/// The variable with value reference `vr`.
pub fn by_vr(vr: u32) -> Option<&'static VariableSpec> {
    variables::by_vr(&VARIABLES, vr)
}

/// The value reference and specification of the variable named `name`.
pub fn by_name(name: &str) -> Option<(u32, &'static VariableSpec)> {
    variables::by_name(&VARIABLES, name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_structured() {
        for (i, a) in VARIABLES.iter().enumerate() {
            assert!(
                VARIABLES[i + 1..].iter().all(|b| b.name != a.name),
                "{} twice",
                a.name
            );
            assert!(a
                .name
                .split('.')
                .all(|part| part.starts_with(|c: char| c.is_ascii_alphabetic())
                    && part.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')));
        }
    }

    #[test]
    fn every_enumeration_item_round_trips_and_nothing_else_is_accepted() {
        for spec in &VARIABLES {
            let Access::Enumeration { ty, get, set } = spec.access else {
                continue;
            };
            for item in ty.items {
                let mut config = PlantConfig::default();
                assert!(set(&mut config, item.value), "{} {}", spec.name, item.name);
                assert_eq!(get(&config), item.value);
            }
            let mut config = PlantConfig::default();
            for outside in [0, ty.items.len() as i32 + 1, -1, i32::MAX] {
                assert!(
                    !set(&mut config, outside),
                    "{} accepted {outside}",
                    spec.name
                );
                assert_eq!(config, PlantConfig::default());
            }
        }
    }

    #[test]
    fn the_unit_list_is_exactly_the_units_used() {
        for spec in &VARIABLES {
            if let Some(unit) = spec.unit {
                assert!(
                    UNITS.iter().any(|u| std::ptr::eq(*u, unit)),
                    "{}",
                    unit.name
                );
            }
        }
        for unit in UNITS {
            assert!(
                VARIABLES.iter().any(|v| v.unit.is_some_and(|u| u == unit)),
                "{} unused",
                unit.name
            );
        }
    }
}
