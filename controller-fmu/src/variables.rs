//! The variable table of the IlcController FMU, defined once; value references, XML and the
//! C get/set lookup all come from it.

use fmi_export::variables::{self, EnumItem, EnumType, InitialDependency, UnitSpec};

/// Parameter values of the controller FMU.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerParams {
    /// Proportional feedback gain Kp per joint \[N·m/rad\].
    pub kp: [f64; 2],
    /// Derivative feedback gain Kv per joint \[N·m·s/rad\].
    pub kv: [f64; 2],
    /// Step h of the learned table and communication grid \[s\].
    pub h: f64,
    /// Reference trajectory (item value of [`TRAJECTORY_TYPE`]).
    pub trajectory: i32,
}

impl Default for ControllerParams {
    /// The paper's gains Kp = diag(160, 80), Kv = diag(80, 40), h = 1 ms, the paper's q_d.
    fn default() -> Self {
        let paper = controller::IlcSettings::paper();
        Self {
            kp: [paper.kp[0], paper.kp[1]],
            kv: [paper.kv[0], paper.kv[1]],
            h: 1e-3,
            trajectory: PAPER_TRAJECTORY,
        }
    }
}

/// Item value of the paper's trajectory.
pub const PAPER_TRAJECTORY: i32 = 1;

/// Item value of the trajectory sampled in the FMU's `resources/trajectory.csv`.
pub const CSV_TRAJECTORY: i32 = 2;

/// The outputs: commanded torques τ \[N·m\].
pub type Torques = [f64; 2];

/// Radian.
pub static RAD: UnitSpec = UnitSpec::new("rad", 0, 0, 0, 1);
/// Radian per second.
pub static RAD_PER_S: UnitSpec = UnitSpec::new("rad/s", 0, 0, -1, 1);
/// Newton metre.
pub static N_M: UnitSpec = UnitSpec::new("N.m", 1, 2, -2, 0);
/// Newton metre per radian (Kp).
pub static N_M_PER_RAD: UnitSpec = UnitSpec::new("N.m/rad", 1, 2, -2, -1);
/// Newton metre second per radian (Kv).
pub static N_M_S_PER_RAD: UnitSpec = UnitSpec::new("N.m.s/rad", 1, 2, -1, -1);
/// Second.
pub static S: UnitSpec = UnitSpec::new("s", 0, 0, 1, 0);

/// Every unit of the table, in the order of `UnitDefinitions`.
pub static UNITS: [&UnitSpec; 6] = [&RAD, &RAD_PER_S, &N_M, &N_M_PER_RAD, &N_M_S_PER_RAD, &S];

/// The reference trajectory selector (`trajectory`).
pub static TRAJECTORY_TYPE: EnumType = EnumType {
    name: "Trajectory",
    description: "Reference trajectory q_d(t) of both joints",
    items: &[
        EnumItem {
            name: "paper",
            value: PAPER_TRAJECTORY,
            description: "q_d = [-cos 2 pi t, cos 2 pi t] on [0, 1] s (the paper's sinusoid)",
        },
        EnumItem {
            name: "csv",
            value: CSV_TRAJECTORY,
            description: "q_d sampled in resources/trajectory.csv (columns time,q1,q2), \
                          interpolated by not-a-knot cubic splines, as cosim ilc --trajectory \
                          reads it; only in FMUs that carry that file",
        },
    ],
};

/// A variable of the table.
pub type VariableSpec = variables::VariableSpec<ControllerParams, Torques>;
/// How a variable of the table is read and written.
pub type Access = variables::Access<ControllerParams, Torques>;

macro_rules! input {
    ($name:literal, $j:literal, $unit:expr, $desc:literal) => {
        VariableSpec {
            name: $name,
            description: $desc,
            unit: Some($unit),
            access: Access::Input($j),
        }
    };
}

macro_rules! gain {
    ($name:literal, $unit:expr, $desc:literal, $field:ident[$j:literal]) => {
        VariableSpec {
            name: $name,
            description: $desc,
            unit: Some($unit),
            access: Access::Real {
                get: |p: &ControllerParams| p.$field[$j],
                set: |p: &mut ControllerParams, v: f64| p.$field[$j] = v,
            },
        }
    };
}

macro_rules! torque {
    ($name:literal, $j:literal, $desc:literal) => {
        VariableSpec {
            name: $name,
            description: $desc,
            unit: Some(&N_M),
            access: Access::Output {
                get: |tau: &Torques| tau[$j],
                feedthrough: true,
                initial: InitialDependency::Everything,
            },
        }
    };
}

/// The variable table; the value reference of `VARIABLES[i]` is `i`.
pub static VARIABLES: [VariableSpec; 12] = [
    input!("q1", 0, &RAD, "Measured angle of joint 1"),
    input!("q2", 1, &RAD, "Measured angle of joint 2"),
    input!("dq1", 2, &RAD_PER_S, "Measured angular velocity of joint 1"),
    input!("dq2", 3, &RAD_PER_S, "Measured angular velocity of joint 2"),
    torque!(
        "tau1",
        0,
        "Commanded torque at joint 1, v1 + ddq_d1 + kp1 e1 + kv1 de1"
    ),
    torque!(
        "tau2",
        1,
        "Commanded torque at joint 2, v2 + ddq_d2 + kp2 e2 + kv2 de2"
    ),
    gain!(
        "kp1",
        &N_M_PER_RAD,
        "Proportional feedback gain of joint 1",
        kp[0]
    ),
    gain!(
        "kp2",
        &N_M_PER_RAD,
        "Proportional feedback gain of joint 2",
        kp[1]
    ),
    gain!(
        "kv1",
        &N_M_S_PER_RAD,
        "Derivative feedback gain of joint 1",
        kv[0]
    ),
    gain!(
        "kv2",
        &N_M_S_PER_RAD,
        "Derivative feedback gain of joint 2",
        kv[1]
    ),
    VariableSpec {
        name: "h",
        description: "Step of the learned feedforward table (the communication step)",
        unit: Some(&S),
        access: Access::Real {
            get: |p: &ControllerParams| p.h,
            set: |p: &mut ControllerParams, v: f64| p.h = v,
        },
    },
    VariableSpec {
        name: "trajectory",
        description: "Reference trajectory q_d",
        unit: None,
        access: Access::Enumeration {
            ty: &TRAJECTORY_TYPE,
            get: |p: &ControllerParams| p.trajectory,
            set: |p: &mut ControllerParams, v: i32| {
                let known = TRAJECTORY_TYPE.item(v).is_some();
                if known {
                    p.trajectory = v;
                }
                known
            },
        },
    },
];

/// The value reference and specification of the variable named `name`.
pub fn by_name(name: &str) -> Option<(u32, &'static VariableSpec)> {
    variables::by_name(&VARIABLES, name)
}
