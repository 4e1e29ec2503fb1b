//! The plant's contract towards its users (the FMU export above all): parameter validation with
//! named errors, bad inputs rejected without touching the state, state save/restore and
//! determinism bit for bit.

use plant_fmu::physics::{
    FrictionModel, JointFriction, Plant, PlantConfig, PlantState, StepError, Stiction,
};

/// Sets one parameter, addressed by its FMU variable name, in a copy of `cfg`.
fn with(cfg: PlantConfig, name: &str, value: f64) -> PlantConfig {
    let mut c = cfg;
    let (joint, field) = match name.split_once('.') {
        Some((j, f)) if j.starts_with("joint") => (Some(if j == "joint1" { 0 } else { 1 }), f),
        _ => (None, name),
    };
    if let Some(i) = joint {
        let j: &mut JointFriction = &mut c.joints[i];
        let slot = match field {
            "fc" => &mut j.fc,
            "fv" => &mut j.fv,
            "alpha0" => &mut j.alpha0,
            "alpha1" => &mut j.alpha1,
            "alpha2" => &mut j.alpha2,
            "beta1" => &mut j.beta1,
            "beta2" => &mut j.beta2,
            "alpha0_neg" => &mut j.alpha0_neg,
            "alpha1_neg" => &mut j.alpha1_neg,
            "alpha2_neg" => &mut j.alpha2_neg,
            "sigma0" => &mut j.sigma0,
            "sigma1" => &mut j.sigma1,
            "fs" => &mut j.fs,
            "vs" => &mut j.vs,
            _ => panic!("unknown joint parameter {name}"),
        };
        *slot = value;
        return c;
    }
    let slot = match name {
        "m1" => &mut c.arm.m1,
        "m2" => &mut c.arm.m2,
        "l1" => &mut c.arm.l1,
        "l2" => &mut c.arm.l2,
        "g" => &mut c.arm.g,
        "q1_0" => &mut c.q0[0],
        "q2_0" => &mut c.q0[1],
        "dq1_0" => &mut c.dq0[0],
        "dq2_0" => &mut c.dq0[1],
        "solver.rtol" => &mut c.solver.rtol,
        "solver.atol" => &mut c.solver.atol,
        "solver.max_step" => &mut c.solver.max_step,
        _ => panic!("unknown parameter {name}"),
    };
    *slot = value;
    c
}

/// The per-joint friction parameters, as `joint<j>.<field>` names them.
pub(crate) const JOINT_FIELDS: [&str; 14] = [
    "fc",
    "fv",
    "alpha0",
    "alpha1",
    "alpha2",
    "beta1",
    "beta2",
    "alpha0_neg",
    "alpha1_neg",
    "alpha2_neg",
    "sigma0",
    "sigma1",
    "fs",
    "vs",
];

fn rejected(cfg: PlantConfig, name: &str, value: f64) {
    let err = Plant::new(cfg).expect_err(&format!("{name} = {value} must be rejected"));
    assert_eq!(err.name, name);
    assert!(err.value.to_bits() == value.to_bits() || (err.value.is_nan() && value.is_nan()));
    let msg = err.to_string();
    assert!(
        msg.contains(name) && msg.contains(&value.to_string()),
        "message: {msg}"
    );
}

#[test]
fn defaults_are_valid() {
    for friction in [
        FrictionModel::None,
        FrictionModel::CoulombViscous,
        FrictionModel::Stribeck,
        FrictionModel::LuGre,
    ] {
        let cfg = PlantConfig {
            friction,
            ..PlantConfig::default()
        };
        assert_eq!(cfg.validate(), Ok(()));
        let plant = Plant::new(cfg).unwrap();
        assert_eq!(plant.state().q, [-1.0, 1.0]);
    }
}

#[test]
fn non_finite_values_are_rejected_everywhere() {
    let mut names: Vec<String> = [
        "m1",
        "m2",
        "l1",
        "l2",
        "g",
        "q1_0",
        "q2_0",
        "dq1_0",
        "dq2_0",
        "solver.rtol",
        "solver.atol",
        "solver.max_step",
    ]
    .map(String::from)
    .to_vec();
    for j in ["joint1", "joint2"] {
        names.extend(JOINT_FIELDS.iter().map(|f| format!("{j}.{f}")));
    }
    for name in &names {
        for value in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            rejected(with(PlantConfig::default(), name, value), name, value);
        }
    }
}

#[test]
fn out_of_range_values_are_rejected_with_name_and_value() {
    let base = PlantConfig::default();
    for name in [
        "m1",
        "m2",
        "l1",
        "l2",
        "solver.rtol",
        "solver.atol",
        "solver.max_step",
    ] {
        for value in [0.0, -0.5] {
            rejected(with(base, name, value), name, value);
        }
    }
    rejected(with(base, "g", -9.8), "g", -9.8);
    for j in ["joint1", "joint2"] {
        for f in JOINT_FIELDS {
            let name = format!("{j}.{f}");
            rejected(with(base, &name, -1.0), &name, -1.0);
        }
        for f in ["beta1", "beta2", "vs"] {
            let name = format!("{j}.{f}");
            rejected(with(base, &name, 0.0), &name, 0.0);
        }
    }
    // LuGre divides by g(v), which lies between Fc and Fs.
    let lugre = PlantConfig {
        friction: FrictionModel::LuGre,
        ..base
    };
    rejected(with(lugre, "joint2.fc", 0.0), "joint2.fc", 0.0);
    rejected(with(lugre, "joint1.fs", 0.0), "joint1.fs", 0.0);
    // Zero friction coefficients are fine for the static models.
    assert!(Plant::new(with(base, "joint1.fc", 0.0)).is_ok());
}

#[test]
fn bad_step_inputs_leave_the_state_alone() {
    let mut plant = Plant::new(PlantConfig {
        dq0: [0.5, -0.2],
        ..PlantConfig::default()
    })
    .unwrap();
    let before = *plant.state();
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            plant.step([0.0, 0.0], h),
            Err(StepError::BadStepSize(_))
        ));
    }
    assert!(matches!(
        plant.step([1.0, f64::NAN], 1e-3),
        Err(StepError::BadInput { joint: 2, value }) if value.is_nan()
    ));
    assert!(matches!(
        plant.step([f64::INFINITY, 0.0], 1e-3),
        Err(StepError::BadInput { joint: 1, .. })
    ));
    assert_eq!(*plant.state(), before);
    let msg = plant.step([0.0, 0.0], -1.0).unwrap_err().to_string();
    assert!(msg.contains("-1"), "{msg}");
}

#[test]
fn a_tolerance_that_cannot_be_met_fails_at_once_naming_the_settings() {
    // With atol = 1e-300 the first-step estimate overflows to a step of 0 s. That step used
    // to be accepted (no error over 0 s) a hundred thousand times before the work limit
    // reported "more than 100000 internal steps". Huge torques did the same.
    let cases = [
        (
            PlantConfig {
                friction: FrictionModel::None,
                ..with(PlantConfig::default(), "solver.atol", 1e-300)
            },
            [0.0, 0.0],
            "solver.atol = 1e-300",
        ),
        (
            PlantConfig::default(),
            [1e300, -1e300],
            "tau1 = 1e300, tau2 = -1e300",
        ),
    ];
    for (config, tau, names) in cases {
        let mut plant = Plant::new(config).unwrap();
        let before = *plant.state();
        let msg = plant.step(tau, 1e-3).unwrap_err().to_string();
        assert!(msg.contains("step size underflow (0e0 s)"), "{msg}");
        assert!(msg.contains(names), "{msg}");
        assert_eq!(*plant.state(), before);
    }
}

/// A run that exercises every mechanism: stick, breakaway, reversals, sticking again.
fn torque(k: usize) -> [f64; 2] {
    let t = k as f64 * 1e-3;
    // Gravity at q0 = (-1, 1) plus pushes that exceed the breakaway torque 4.5 only part of
    // the time.
    let tau = 2.0 * std::f64::consts::PI;
    [
        36.88 + 6.0 * (2.0 * tau * t).sin(),
        15.68 + 5.5 * (1.5 * tau * t).cos(),
    ]
}

fn configs() -> Vec<PlantConfig> {
    let base = PlantConfig::default();
    vec![
        base,
        PlantConfig {
            stiction: Stiction::Map,
            ..base
        },
        PlantConfig {
            friction: FrictionModel::CoulombViscous,
            ..base
        },
        PlantConfig {
            friction: FrictionModel::LuGre,
            ..base
        },
    ]
}

fn run(plant: &mut Plant, from: usize, to: usize) -> Vec<PlantState> {
    (from..to)
        .map(|k| {
            plant.step(torque(k), 1e-3).unwrap();
            *plant.state()
        })
        .collect()
}

fn bits(states: &[PlantState]) -> Vec<u64> {
    states
        .iter()
        .flat_map(|s| {
            [s.q[0], s.q[1], s.dq[0], s.dq[1], s.z[0], s.z[1], s.h_next]
                .map(f64::to_bits)
                .into_iter()
                .chain(s.stuck.map(u64::from))
        })
        .collect()
}

#[test]
fn restoring_a_state_reproduces_the_run_bit_for_bit() {
    for cfg in configs() {
        let mut plant = Plant::new(cfg).unwrap();
        run(&mut plant, 0, 150);
        let saved = *plant.state();
        let first = run(&mut plant, 150, 400);
        // Restore into the same plant and into a fresh one.
        plant.set_state(saved);
        let again = run(&mut plant, 150, 400);
        let mut other = Plant::new(cfg).unwrap();
        other.set_state(saved);
        let fresh = run(&mut other, 150, 400);
        assert_eq!(bits(&first), bits(&again), "{:?}", cfg.friction);
        assert_eq!(bits(&first), bits(&fresh), "{:?}", cfg.friction);
        // And the run did something: it moved, and (stick-slip) it stuck at times.
        assert!(first.first().unwrap().q != first.last().unwrap().q);
        let sticks = first.iter().any(|s| s.stuck.contains(&true));
        let static_stick_slip =
            cfg.stiction == Stiction::StickSlip && cfg.friction != FrictionModel::LuGre;
        assert_eq!(
            sticks, static_stick_slip,
            "{:?}/{:?}",
            cfg.friction, cfg.stiction
        );
    }
}

#[test]
fn identical_inputs_give_identical_outputs_and_reset_restarts() {
    for cfg in configs() {
        let mut a = Plant::new(cfg).unwrap();
        let mut b = Plant::new(cfg).unwrap();
        let ra = run(&mut a, 0, 250);
        let rb = run(&mut b, 0, 250);
        assert_eq!(bits(&ra), bits(&rb));
        a.reset();
        assert_eq!(*a.state(), *Plant::new(cfg).unwrap().state());
        assert_eq!(bits(&run(&mut a, 0, 250)), bits(&ra));
        let out = a.outputs(torque(250));
        assert!(out.tau_f.iter().all(|f| f.is_finite()));
        assert_eq!((out.q, out.dq), (a.state().q, a.state().dq));
    }
}
