//! Outputs through the C ABI equal the plant library's outputs for the same inputs and
//! parameters, bit for bit, and the parameters set through the FMU reach the plant.

use crate::fmi_support;

use fmi_support::{Inst, OK, OUTPUTS};
use plant_fmu::physics::{FrictionModel, Outputs, Plant, PlantConfig, Stiction};

const H: f64 = 1e-3;

/// A torque history with sign changes, so joints stick, break away and reverse.
fn torque(k: usize) -> [f64; 2] {
    let t = k as f64 * H;
    [
        12.0 * (7.0 * t).sin() + 3.0 * (31.0 * t).cos(),
        -5.0 * (11.0 * t).cos() + 2.0 * (3.0 * t).sin(),
    ]
}

fn output_vector(o: &Outputs) -> [f64; 6] {
    [o.q[0], o.q[1], o.dq[0], o.dq[1], o.tau_f[0], o.tau_f[1]]
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

/// Runs `steps` communication steps through the FMU and the library side by side and
/// asserts bitwise equal outputs after every step; returns the final library outputs.
fn compare(inst: &Inst, config: PlantConfig, steps: usize) -> Outputs {
    let mut plant = Plant::new(config).expect("valid configuration");
    let (status, initial) = inst.get_real(&OUTPUTS);
    assert_eq!(status, OK);
    assert_eq!(
        bits(&initial),
        bits(&output_vector(&plant.outputs([0.0; 2])))
    );
    let mut last = plant.outputs([0.0; 2]);
    for k in 0..steps {
        let tau = torque(k);
        assert_eq!(inst.set_real(&["tau1", "tau2"], &tau), OK);
        assert_eq!(
            inst.do_step(k as f64 * H, H),
            OK,
            "{:?}",
            inst.sink.entries()
        );
        plant.step(tau, H).expect("library step");
        last = plant.outputs(tau);
        let (status, through_fmu) = inst.get_real(&OUTPUTS);
        assert_eq!(status, OK);
        assert_eq!(
            bits(&through_fmu),
            bits(&output_vector(&last)),
            "step {k}: FMU {through_fmu:?} vs library {last:?}"
        );
        // Subsets, with and without the feedthrough outputs (the friction torques, which the
        // FMU evaluates only when one of them is requested), in any order.
        for (names, expected) in [
            (vec!["dq2", "q1"], vec![last.dq[1], last.q[0]]),
            (vec!["tau_f2", "q2"], vec![last.tau_f[1], last.q[1]]),
            (
                vec!["q1", "tau_f1", "dq1"],
                vec![last.q[0], last.tau_f[0], last.dq[0]],
            ),
        ] {
            let (status, values) = inst.get_real(&names);
            assert_eq!(status, OK);
            assert_eq!(bits(&values), bits(&expected), "step {k}: {names:?}");
        }
    }
    last
}

#[test]
fn default_plant_outputs_match_the_library_bitwise() {
    let inst = Inst::new("outputs default");
    inst.initialize();
    let last = compare(&inst, PlantConfig::default(), 300);
    // The comparison is not vacuous: the arm moved away from its start state.
    let start = PlantConfig::default().q0;
    assert!((last.q[0] - start[0]).abs() + (last.q[1] - start[1]).abs() > 1e-3);
}

#[test]
fn parameters_set_through_the_fmu_reach_the_plant() {
    let config = PlantConfig {
        friction: FrictionModel::CoulombViscous,
        stiction: Stiction::Map,
        q0: [0.3, -0.2],
        dq0: [0.5, 0.0],
        ..PlantConfig::default()
    };
    let mut config = config;
    config.arm.m2 = 2.5;
    config.joints[1].fc = 1.25;
    config.joints[0].asymmetric = true;
    config.joints[0].alpha0_neg = 3.0;

    let inst = Inst::new("outputs configured");
    assert_eq!(
        inst.set_integer(&["friction_model", "stiction"], &[2, 2]),
        OK
    );
    assert_eq!(
        inst.set_real(
            &[
                "q1_0",
                "q2_0",
                "dq1_0",
                "m2",
                "joint2.fc",
                "joint1.alpha0_neg"
            ],
            &[0.3, -0.2, 0.5, 2.5, 1.25, 3.0]
        ),
        OK
    );
    assert_eq!(inst.set_boolean(&["joint1.asymmetric"], &[true]), OK);
    assert_eq!(inst.setup_experiment(0.0), OK);
    assert_eq!(inst.enter_initialization_mode(), OK);
    // Initialization mode: the outputs are those of the start state.
    let (status, q) = inst.get_real(&["q1", "q2", "dq1", "dq2"]);
    assert_eq!(status, OK);
    assert_eq!(q, [0.3, -0.2, 0.5, 0.0]);
    assert_eq!(inst.exit_initialization_mode(), OK);
    assert_eq!(
        inst.get_integer(&["friction_model", "stiction"]),
        (OK, vec![2, 2])
    );
    assert_eq!(inst.get_boolean(&["joint1.asymmetric"]), (OK, vec![1]));
    compare(&inst, config, 200);
}

#[test]
fn lugre_and_frictionless_plants_match_the_library() {
    for (code, model) in [(1, FrictionModel::None), (4, FrictionModel::LuGre)] {
        let inst = Inst::new("outputs model");
        assert_eq!(inst.set_integer(&["friction_model"], &[code]), OK);
        inst.initialize();
        compare(
            &inst,
            PlantConfig {
                friction: model,
                ..PlantConfig::default()
            },
            100,
        );
    }
}

#[test]
fn friction_of_a_stuck_joint_balances_the_applied_torque() {
    // Direct feedthrough (declared in ModelStructure): without gravity, an arm at rest under
    // torques below breakaway sticks, and M q'' + tau_f = tau with q'' = 0 and no velocity
    // terms gives tau_f = tau at the same instant, without a step.
    let config = PlantConfig {
        arm: plant_fmu::physics::ArmParams {
            g: 0.0,
            ..PlantConfig::default().arm
        },
        ..PlantConfig::default()
    };
    let inst = Inst::new("feedthrough");
    assert_eq!(inst.set_real(&["g"], &[0.0]), OK);
    inst.initialize();
    let plant = Plant::new(config).unwrap();
    let tau = [0.5, -0.75];
    let (_, before) = inst.get_real(&["tau_f1", "tau_f2"]);
    assert_eq!(inst.set_real(&["tau1", "tau2"], &tau), OK);
    let (_, after) = inst.get_real(&["tau_f1", "tau_f2"]);
    for j in 0..2 {
        assert!(
            before[j].abs() < 1e-12,
            "no torque, no friction: {before:?}"
        );
        assert!(
            (after[j] - tau[j]).abs() < 1e-12,
            "tau_f {after:?} must balance {tau:?}"
        );
    }
    assert_eq!(bits(&after), bits(&plant.outputs(tau).tau_f));
    // Still at rest after a step: the joints stuck.
    assert_eq!(inst.do_step(0.0, H), OK);
    let (_, dq) = inst.get_real(&["dq1", "dq2"]);
    assert_eq!(dq, [0.0, 0.0]);
}

#[test]
fn variable_step_sizes_are_accepted() {
    let inst = Inst::new("variable steps");
    inst.initialize();
    let mut plant = Plant::new(PlantConfig::default()).unwrap();
    let mut t = 0.0;
    for (k, h) in [1e-3, 5e-4, 2e-3, 1e-4, 3e-3].into_iter().enumerate() {
        let tau = torque(100 * k);
        assert_eq!(inst.set_real(&["tau1", "tau2"], &tau), OK);
        assert_eq!(inst.do_step(t, h), OK);
        plant.step(tau, h).unwrap();
        t += h;
        let (_, through_fmu) = inst.get_real(&OUTPUTS);
        assert_eq!(
            bits(&through_fmu),
            bits(&output_vector(&plant.outputs(tau)))
        );
    }
}
