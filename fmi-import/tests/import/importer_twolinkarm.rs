//! The importer on the real plant, TwoLinkArm.fmu (from `ILCOSIM_FMU` or
//! `target/fmu/TwoLinkArm.fmu`; each test is skipped with a printed reason if it is not built).
//!
//! The physics checks are independent of the plant's code: the arm's energy is computed here
//! from the point-mass positions and velocities (masses at the link tips, height
//! y = l1 sin q1 + l2 sin(q1 + q2)). Without friction, E = T + V must stay constant under zero
//! torque and grow by exactly τ·Δq under constant torque τ (the work of a constant torque).

use fmi_import::{Fmu, ImportError, Instance, InstanceState, ValueType, VariableRefs};
use model_description::Causality;
use test_support::*;

/// Communication step and step count: 1000 × 1 ms.
const H: f64 = 1e-3;
const STEPS: usize = 1000;

struct Arm {
    m1: f64,
    m2: f64,
    l1: f64,
    l2: f64,
    g: f64,
}

impl Arm {
    fn read(instance: &mut Instance) -> Self {
        let mut get = |name| instance.get_real(name).unwrap();
        Self {
            m1: get("m1"),
            m2: get("m2"),
            l1: get("l1"),
            l2: get("l2"),
            g: get("g"),
        }
    }

    /// Kinetic plus potential energy of the two tip masses for y = [q1, q2, dq1, dq2].
    fn energy(&self, y: &[f64]) -> f64 {
        let (q1, q12, dq1, dq12) = (y[0], y[0] + y[1], y[2], y[2] + y[3]);
        let v1 = [-self.l1 * q1.sin() * dq1, self.l1 * q1.cos() * dq1];
        let v2 = [
            v1[0] - self.l2 * q12.sin() * dq12,
            v1[1] + self.l2 * q12.cos() * dq12,
        ];
        let kinetic = 0.5 * self.m1 * (v1[0].powi(2) + v1[1].powi(2))
            + 0.5 * self.m2 * (v2[0].powi(2) + v2[1].powi(2));
        let y1 = self.l1 * q1.sin();
        let y2 = y1 + self.l2 * q12.sin();
        kinetic + self.g * (self.m1 * y1 + self.m2 * y2)
    }
}

struct Plant {
    fmu: Fmu,
    tau: VariableRefs,
    states: VariableRefs,
}

impl Plant {
    fn open(path: &std::path::Path) -> Self {
        let fmu = Fmu::open(path).unwrap();
        let tau = fmu.refs(ValueType::Real, &["tau1", "tau2"]).unwrap();
        let states = fmu
            .refs(ValueType::Real, &["q1", "q2", "dq1", "dq2"])
            .unwrap();
        Self { fmu, tau, states }
    }

    fn start(&self, name: &str, parameters: &[&str]) -> Instance {
        let mut instance = self.fmu.instantiate(name, false).unwrap();
        for p in parameters {
            instance.set_parameter_str(p).unwrap();
        }
        instance.initialize(0.0, Some(1.0)).unwrap();
        instance
    }

    /// Steps `n` times from `t0` with torque `tau`, returning [q1, q2, dq1, dq2] after each step.
    fn run(&self, instance: &mut Instance, t0: f64, n: usize, tau: [f64; 2]) -> Vec<[f64; 4]> {
        let mut out = Vec::with_capacity(n);
        for k in 0..n {
            instance.set_reals(&self.tau, &tau).unwrap();
            instance.do_step(t0 + k as f64 * H, H, false).unwrap();
            let mut y = [0.0; 4];
            instance.get_reals(&self.states, &mut y).unwrap();
            out.push(y);
        }
        out
    }

    fn current(&self, instance: &mut Instance) -> [f64; 4] {
        let mut y = [0.0; 4];
        instance.get_reals(&self.states, &mut y).unwrap();
        y
    }
}

#[test]
fn the_plant_fmu_is_inspected_with_its_variables() {
    let Some(path) = two_link_arm("the_plant_fmu_is_inspected_with_its_variables") else {
        return;
    };
    let fmu = Fmu::open(&path).unwrap();
    let md = fmu.model_description();
    assert_eq!(md.model_name, "TwoLinkArm");
    assert_eq!(fmu.co_simulation().model_identifier, "TwoLinkArm");
    assert!(fmu.co_simulation().can_get_and_set_fmu_state);
    assert!(fmu.co_simulation().can_serialize_fmu_state);
    let names = |c| {
        md.variables_with_causality(c)
            .map(|v| v.name.as_str())
            .collect::<Vec<_>>()
    };
    assert_eq!(names(Causality::Input), ["tau1", "tau2"]);
    assert_eq!(
        names(Causality::Output),
        ["q1", "q2", "dq1", "dq2", "tau_f1", "tau_f2"]
    );
    assert!(names(Causality::Parameter).contains(&"friction_model"));
    let friction = fmu
        .parse_assignment("friction_model=coulomb_viscous")
        .unwrap();
    assert_eq!(friction.value, fmi_import::Value::Integer(2));
    assert_mentions(
        &fmu.parse_assignment("friction_model=dry").unwrap_err(),
        &["'dry'", "none=1, coulomb_viscous=2, stribeck=3, lugre=4"],
    );
    assert_mentions(
        &fmu.parse_assignment("mass=1").unwrap_err(),
        &["no parameter named 'mass'", "m1, m2"],
    );
}

#[test]
fn energy_is_conserved_without_friction_and_torque() {
    let Some(path) = two_link_arm("energy_is_conserved_without_friction_and_torque") else {
        return;
    };
    let plant = Plant::open(&path);
    let mut arm = plant.start("free", &["friction_model=none", "dq1_0=1.5", "dq2_0=-2"]);
    let physics = Arm::read(&mut arm);
    let y0 = plant.current(&mut arm);
    assert_eq!(y0, [-1.0, 1.0, 1.5, -2.0]);
    let e0 = physics.energy(&y0);
    let trajectory = plant.run(&mut arm, 0.0, STEPS, [0.0, 0.0]);
    // The arm swings (it is not at rest), and the energy of the swing stays put. The plant's
    // integrator runs at rtol 1e-10: a state error of about 1e-10 · |y| (|y| ≈ 3) times
    // |∂E/∂y| ≈ 50 J per unit gives ≈ 2e-8 J, so 1e-7 J is the bound (observed: ≈ 1e-13 J).
    let travel = (trajectory[STEPS - 1][0] - y0[0]).abs();
    assert!(travel > 0.1, "q1 moved only {travel} rad");
    let drift = trajectory
        .iter()
        .map(|y| (physics.energy(y) - e0).abs())
        .fold(0.0, f64::max);
    println!("energy {e0} J, largest drift {drift:e} J over {STEPS} steps");
    assert!(drift < 1e-7, "energy drifted by {drift} J from {e0} J");
}

#[test]
fn constant_torque_adds_exactly_its_work() {
    let Some(path) = two_link_arm("constant_torque_adds_exactly_its_work") else {
        return;
    };
    let plant = Plant::open(&path);
    let mut arm = plant.start("driven", &["friction_model=none"]);
    let physics = Arm::read(&mut arm);
    let y0 = plant.current(&mut arm);
    let tau = [3.0, -1.5];
    let trajectory = plant.run(&mut arm, 0.0, STEPS, tau);
    let mut worst: f64 = 0.0;
    for y in &trajectory {
        let work = tau[0] * (y[0] - y0[0]) + tau[1] * (y[1] - y0[1]);
        let gained = physics.energy(y) - physics.energy(&y0);
        // The same tolerance argument as for the conservation test.
        assert!(
            (gained - work).abs() < 1e-7,
            "gained {gained} J, work {work} J"
        );
        worst = worst.max((gained - work).abs());
    }
    println!("largest |ΔE − τ·Δq| = {worst:e} J");
}

#[test]
fn friction_only_removes_energy() {
    let Some(path) = two_link_arm("friction_only_removes_energy") else {
        return;
    };
    let plant = Plant::open(&path);
    let mut arm = plant.start(
        "damped",
        &["friction_model=coulomb_viscous", "dq1_0=3", "dq2_0=-3"],
    );
    let physics = Arm::read(&mut arm);
    let mut previous = physics.energy(&plant.current(&mut arm));
    let start = previous;
    for y in plant.run(&mut arm, 0.0, STEPS, [0.0, 0.0]) {
        let e = physics.energy(&y);
        assert!(e <= previous + 1e-9, "energy rose from {previous} to {e}");
        previous = e;
    }
    assert!(
        previous < start - 0.1,
        "friction removed only {} J",
        start - previous
    );
}

#[test]
fn fmu_state_get_set_serialize_round_trips_bitwise() {
    let Some(path) = two_link_arm("fmu_state_get_set_serialize_round_trips_bitwise") else {
        return;
    };
    let plant = Plant::open(&path);
    let mut a = plant.start("a", &["friction_model=stribeck"]);
    let tau = [4.0, -2.0];
    plant.run(&mut a, 0.0, 500, tau);
    let saved = a.get_fmu_state().unwrap();
    let first = plant.run(&mut a, 0.5, 500, tau);
    a.set_fmu_state(&saved).unwrap();
    assert_eq!(a.state(), InstanceState::StepComplete);
    let again = plant.run(&mut a, 0.5, 500, tau);
    assert_eq!(first, again, "restored state diverged");

    let bytes = a.serialize_fmu_state(&saved).unwrap();
    let mut b = plant.start("b", &["friction_model=stribeck"]);
    let restored = b.deserialize_fmu_state(&bytes).unwrap();
    b.set_fmu_state(&restored).unwrap();
    assert_eq!(b.serialize_fmu_state(&restored).unwrap(), bytes);
    let elsewhere = plant.run(&mut b, 0.5, 500, tau);
    assert_eq!(first, elsewhere, "deserialized state diverged");
    let error = b
        .deserialize_fmu_state(&bytes[..bytes.len() / 2])
        .unwrap_err();
    assert_mentions(&error, &["fmi2DeSerializeFMUstate failed", "'b'"]);
}

#[test]
fn reset_returns_to_the_initial_state() {
    let Some(path) = two_link_arm("reset_returns_to_the_initial_state") else {
        return;
    };
    let plant = Plant::open(&path);
    let mut arm = plant.start("reset", &["q1_0=0.3", "q2_0=-0.2"]);
    let first = plant.run(&mut arm, 0.0, 200, [1.0, 1.0]);
    arm.terminate().unwrap();
    arm.reset().unwrap();
    // Parameters are back at their start values after fmi2Reset.
    arm.initialize(0.0, Some(1.0)).unwrap();
    assert_eq!(plant.current(&mut arm), [-1.0, 1.0, 0.0, 0.0]);
    arm.reset().unwrap();
    arm.set_parameter_str("q1_0=0.3").unwrap();
    arm.set_parameter_str("q2_0=-0.2").unwrap();
    arm.initialize(0.0, Some(1.0)).unwrap();
    assert_eq!(plant.run(&mut arm, 0.0, 200, [1.0, 1.0]), first);
}

#[test]
fn instances_in_two_threads_match_a_sequential_run() {
    let Some(path) = two_link_arm("instances_in_two_threads_match_a_sequential_run") else {
        return;
    };
    let plant = std::sync::Arc::new(Plant::open(&path));
    let reference = {
        let mut arm = plant.start("sequential", &["friction_model=stribeck"]);
        plant.run(&mut arm, 0.0, STEPS, [2.0, 1.0])
    };
    let threads: Vec<_> = (0..2)
        .map(|i| {
            let plant = std::sync::Arc::clone(&plant);
            let mut arm = plant.start(&format!("thread{i}"), &["friction_model=stribeck"]);
            std::thread::spawn(move || plant.run(&mut arm, 0.0, STEPS, [2.0, 1.0]))
        })
        .collect();
    for thread in threads {
        assert_eq!(thread.join().unwrap(), reference);
    }
}

#[test]
fn the_unpacked_directory_is_removed_after_the_last_drop() {
    let Some(path) = two_link_arm("the_unpacked_directory_is_removed_after_the_last_drop") else {
        return;
    };
    let fmu = Fmu::open(&path).unwrap();
    let dir = fmu.unpacked_dir().to_owned();
    assert!(dir.join("binaries/linux64/TwoLinkArm.so").is_file());
    let instance = fmu.instantiate("short", false).unwrap();
    drop(fmu);
    assert!(dir.is_dir());
    drop(instance);
    assert!(!dir.exists(), "{} was not removed", dir.display());
}

/// The plant checks the GUID: a repacked FMU with another GUID fails at instantiation with the
/// plant's own log message.
#[test]
fn a_guid_mismatch_is_rejected_by_the_plant() {
    let Some(path) = two_link_arm("a_guid_mismatch_is_rejected_by_the_plant") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let mut archive = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap();
    let mut description = String::new();
    std::io::Read::read_to_string(
        &mut archive.by_name("modelDescription.xml").unwrap(),
        &mut description,
    )
    .unwrap();
    let guid = &description[description.find("guid=\"").unwrap() + 6..];
    let guid = &guid[..guid.find('"').unwrap()];
    let forged = description.replace(guid, "{00000000-0000-0000-0000-000000000000}");
    let mut library = Vec::new();
    std::io::Read::read_to_end(
        &mut archive.by_name("binaries/linux64/TwoLinkArm.so").unwrap(),
        &mut library,
    )
    .unwrap();
    let forged_path = write_zip(
        dir.path(),
        "forged.fmu",
        &[
            Entry::File("modelDescription.xml", forged.as_bytes()),
            Entry::File("binaries/linux64/TwoLinkArm.so", &library),
        ],
    );
    let fmu = Fmu::open(&forged_path).unwrap();
    let error = fmu.instantiate("forged", true).unwrap_err();
    assert!(matches!(error, ImportError::Instantiate { .. }), "{error}");
    assert_mentions(&error, &["'forged'", "TwoLinkArm"]);
    let message = error.to_string();
    assert!(
        message.contains(guid) || message.to_lowercase().contains("guid"),
        "the plant's message should name the GUID problem: {message}"
    );
}

/// The `fmi` crate (0.8) as an independent second importer: driving the same FMU with the same
/// torques through both gives bitwise identical outputs.
#[test]
fn the_fmi_crate_importer_agrees_bitwise() {
    use fmi::fmi2::instance::{CoSimulation as _, Common as _};
    let Some(path) = two_link_arm("the_fmi_crate_importer_agrees_bitwise") else {
        return;
    };
    let names = ["q1", "q2", "dq1", "dq2", "tau_f1", "tau_f2"];
    let torque = |t: f64| {
        [
            8.0 * (2.0 * std::f64::consts::PI * t).sin(),
            3.0 * (5.0 * t).cos(),
        ]
    };

    let fmu = Fmu::open(&path).unwrap();
    let inputs = fmu.refs(ValueType::Real, &["tau1", "tau2"]).unwrap();
    let outputs = fmu.refs(ValueType::Real, &names).unwrap();
    let mut ours = fmu.instantiate("ours", false).unwrap();
    ours.initialize(0.0, Some(1.0)).unwrap();

    let import: fmi::fmi2::import::Fmi2Import = fmi::import::from_path(&path).unwrap();
    let mut theirs = import.instantiate_cs("theirs", false, false).unwrap();
    theirs.setup_experiment(None, 0.0, Some(1.0)).unwrap();
    theirs.enter_initialization_mode().unwrap();
    theirs.exit_initialization_mode().unwrap();
    let (input_vrs, output_vrs) = (inputs.value_references(), outputs.value_references());

    let (mut a, mut b) = ([0.0; 6], [0.0; 6]);
    let (q1_0, mut moved) = (ours.get_real("q1").unwrap(), 0.0f64);
    for k in 0..STEPS {
        let t = k as f64 * H;
        ours.set_reals(&inputs, &torque(t)).unwrap();
        ours.do_step(t, H, true).unwrap();
        ours.get_reals(&outputs, &mut a).unwrap();
        theirs.set_real(input_vrs, &torque(t)).unwrap();
        theirs.do_step(t, H, true).unwrap();
        theirs.get_real(output_vrs, &mut b).unwrap();
        assert_eq!(
            a.map(f64::to_bits),
            b.map(f64::to_bits),
            "step {k}: {a:?} vs {b:?}"
        );
        moved = moved.max((a[0] - q1_0).abs());
    }
    assert!(moved > 0.05, "the arm barely moved ({moved} rad)");
}
