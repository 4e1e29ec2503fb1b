//! The system master on TwoLinkArm.fmu (from `ILCOSIM_FMU` or `target/fmu/TwoLinkArm.fmu`;
//! each test is skipped with a printed reason if it is not built), against loops written
//! here over the importer: Gauss-Seidel and Jacobi equal bitwise the loops that implement
//! their documented semantics, component steps equal sub-stepping by hand, and the same
//! system gives bit-identical results as `.ssd` or `.ssp` and with its parameter set
//! referenced or inline.
//!
//! The test system is a chain of arms, A → B → C: the joint friction torques τ_f of one arm
//! are the motor torques τ of the next. A has LuGre friction, whose friction torque starts at
//! zero and builds up as A falls under gravity. B is horizontal (g = 0): at rest its static
//! friction holds it and τ_f is the holding torque, opposite to the applied torque — an output
//! with true direct feedthrough, which is what makes Jacobi and Gauss-Seidel differ for C.

use crate::system_fixtures;

use std::path::Path;

use cosim::master::{
    recorded_outputs, simulate, FmuSlave, InputTable, Restart, SimulationSpec, SlaveSetup,
};
use cosim::system::{run, Algorithm, PlanError, RunOptions, SystemError, SystemRun};
use fmi_import::{Fmu, Instance, ValueType, VariableRefs};
use system_fixtures::*;

const H: f64 = 1e-3;
const STOP: f64 = 0.1;
const OUTPUTS: [&str; 6] = ["q1", "q2", "dq1", "dq2", "tau_f1", "tau_f2"];

fn arm(name: &str, extra: &str) -> String {
    let mut connectors: Vec<(&str, &str)> = vec![("tau1", "input"), ("tau2", "input")];
    connectors.extend(OUTPUTS.iter().map(|o| (*o, "output")));
    component(name, "resources/TwoLinkArm.fmu", &connectors, extra)
}

fn lugre() -> String {
    format!(
        "<ssd:ParameterBindings>{}</ssd:ParameterBindings>",
        inline_binding(
            "",
            &parameter("friction_model", "Enumeration", "lugre", None)
        )
    )
}

fn horizontal() -> String {
    format!(
        "<ssd:ParameterBindings>{}</ssd:ParameterBindings>",
        inline_binding("", &parameter("g", "Real", "0", None))
    )
}

/// `from`'s friction torques drive `to`'s motors.
fn friction_drives(from: &str, to: &str) -> String {
    connection(from, "tau_f1", to, "tau1") + &connection(from, "tau_f2", to, "tau2")
}

/// The chain A → B → C, B with `b_extra` after its parameter bindings.
fn chain(b_extra: &str) -> String {
    ssd(
        &format!(
            "<ssd:Elements>{}{}{}</ssd:Elements><ssd:Connections>{}{}</ssd:Connections>",
            arm("A", &lugre()),
            arm("B", &(horizontal() + b_extra)),
            arm("C", ""),
            friction_drives("A", "B"),
            friction_drives("B", "C")
        ),
        "",
    )
}

/// Runs `text` as `SystemStructure.ssd` with the FMU in `resources/` and `files` next to it.
fn run_ssd(
    fmu: &Path,
    text: &str,
    files: &[(&str, &[u8])],
    options: &RunOptions,
) -> Result<SystemRun, SystemError> {
    let bytes = std::fs::read(fmu).unwrap();
    let mut all = vec![("resources/TwoLinkArm.fmu", bytes.as_slice())];
    all.extend_from_slice(files);
    let dir = SystemDir::new(text, &all);
    run(dir.ssd(), options)
}

fn options(algorithm: Algorithm) -> RunOptions {
    RunOptions {
        start: Some(0.0),
        stop: Some(STOP),
        step: Some(H),
        algorithm,
        component_steps: Vec::new(),
        input: None,
    }
}

/// One arm stepped by hand.
struct Arm {
    instance: Instance,
    tau: VariableRefs,
    outputs: VariableRefs,
    y: [f64; 6],
}

impl Arm {
    fn new(fmu: &Fmu, name: &str, parameters: &[&str]) -> Self {
        let mut instance = fmu.instantiate(name, false).unwrap();
        for p in parameters {
            instance.set_parameter_str(p).unwrap();
        }
        instance.initialize(0.0, Some(STOP)).unwrap();
        Self {
            instance,
            tau: fmu.refs(ValueType::Real, &["tau1", "tau2"]).unwrap(),
            outputs: fmu.refs(ValueType::Real, &OUTPUTS).unwrap(),
            y: [0.0; 6],
        }
    }

    fn read(&mut self) {
        self.instance.get_reals(&self.outputs, &mut self.y).unwrap();
    }

    fn set_tau(&mut self, tau: [f64; 2]) {
        self.instance.set_reals(&self.tau, &tau).unwrap();
    }

    fn friction(&self) -> [f64; 2] {
        [self.y[4], self.y[5]]
    }

    /// `n` equal sub-steps over [t, t + h], the last ending exactly at t + h.
    fn step(&mut self, t: f64, h: f64, n: usize) {
        let sub = h / n as f64;
        for i in 0..n {
            let size = if i + 1 == n { h - i as f64 * sub } else { sub };
            self.instance
                .do_step(t + i as f64 * sub, size, true)
                .unwrap();
        }
    }
}

/// The chain stepped by hand on the grid t_k = k·h: `evaluate` brings the three arms'
/// outputs (and the inputs it sets) to t_k; Jacobi sets the inputs after reading everything.
fn hand_loop(fmu: &Path, algorithm: Algorithm, b_substeps: usize) -> Vec<Vec<f64>> {
    let fmu = Fmu::open(fmu).unwrap();
    let mut arms = [
        Arm::new(&fmu, "A", &["friction_model=lugre"]),
        Arm::new(&fmu, "B", &["g=0"]),
        Arm::new(&fmu, "C", &[]),
    ];
    let steps = (STOP / H).round() as usize;
    let mut rows = Vec::new();
    for k in 0..=steps {
        let t = k as f64 * H;
        match algorithm {
            Algorithm::GaussSeidel => {
                arms[0].read();
                let f = arms[0].friction();
                arms[1].set_tau(f);
                arms[1].read();
                let f = arms[1].friction();
                arms[2].set_tau(f);
                arms[2].read();
            }
            Algorithm::Jacobi => {
                for a in &mut arms {
                    a.read();
                }
            }
        }
        let mut row = vec![t];
        for a in &arms {
            row.extend_from_slice(&a.y);
        }
        rows.push(row);
        if k == steps {
            break;
        }
        if algorithm == Algorithm::Jacobi {
            let (fa, fb) = (arms[0].friction(), arms[1].friction());
            arms[1].set_tau(fa);
            arms[2].set_tau(fb);
        }
        let next = (k + 1) as f64 * H;
        for (i, a) in arms.iter_mut().enumerate() {
            a.step(t, next - t, if i == 1 { b_substeps } else { 1 });
        }
    }
    rows
}

/// Asserts bitwise equality of two result tables, naming the first difference.
fn assert_bitwise(a: &[Vec<f64>], b: &[Vec<f64>], names: &[String]) {
    assert_eq!(a.len(), b.len(), "number of rows");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        for (j, (u, v)) in x.iter().zip(y).enumerate() {
            assert!(
                u.to_bits() == v.to_bits(),
                "row {k}, {}: {u:e} vs {v:e}",
                names[j]
            );
        }
    }
}

fn column<'a>(run: &'a SystemRun, name: &str) -> impl Iterator<Item = f64> + 'a {
    let j = run.names.iter().position(|n| n == name).unwrap();
    run.rows.iter().map(move |r| r[j])
}

/// External inputs at t_k = k·h: `torque1` in N·m (a sine), `torque2` in kN·m, multiples of
/// 1/1024 so that their N·m values (× 1000) are exact.
fn torques(k: usize) -> [f64; 2] {
    let t = k as f64 * H;
    let kilo = ((k % 16) as f64 - 8.0) / 1024.0;
    [2.0 * (2.0 * std::f64::consts::PI * 5.0 * t).sin(), kilo]
}

/// Arms A and B driven by the system inputs `torque1` (N·m, no unit declared) and `torque2`
/// (kN·m), both connected to both arms.
fn driven_arms() -> String {
    let connectors = "<ssd:Connectors>\
        <ssd:Connector name=\"torque1\" kind=\"input\"><ssc:Real/></ssd:Connector>\
        <ssd:Connector name=\"torque2\" kind=\"input\"><ssc:Real unit=\"kN.m\"/></ssd:Connector>\
        </ssd:Connectors>";
    let connections: String = ["A", "B"]
        .iter()
        .flat_map(|a| {
            [
                connection("", "torque1", a, "tau1"),
                connection("", "torque2", a, "tau2"),
            ]
        })
        .collect();
    ssd(
        &format!(
            "{connectors}<ssd:Elements>{}{}</ssd:Elements><ssd:Connections>{connections}</ssd:Connections>",
            arm("A", ""),
            arm("B", "")
        ),
        r#"<ssd:Units><ssc:Unit name="kN.m"><ssc:BaseUnit kg="1" m="2" s="-2" factor="1000"/></ssc:Unit></ssd:Units>"#,
    )
}

#[test]
fn external_inputs_drive_every_connected_input_like_a_hand_written_loop_bitwise() {
    let Some(fmu) = two_link_arm("external_inputs_drive_every_connected_input") else {
        return;
    };
    let steps = (STOP / H).round() as usize;
    // One row per communication point: the table gives each row's values exactly there.
    let mut csv = String::from("time,torque1,torque2\n");
    for k in 0..=steps {
        let [a, b] = torques(k);
        csv += &format!("{:?},{a:?},{b:?}\n", k as f64 * H);
    }
    let input = InputTable::from_csv_text(&csv, Path::new("torques.csv")).unwrap();
    // By hand: each arm's τ at t_k is (torque1, 1000 · torque2), set before reading.
    let opened = Fmu::open(&fmu).unwrap();
    let mut arms = [Arm::new(&opened, "A", &[]), Arm::new(&opened, "B", &[])];
    let mut expected = Vec::new();
    for k in 0..=steps {
        let t = k as f64 * H;
        let [a, b] = torques(k);
        let mut row = vec![t];
        for arm in &mut arms {
            arm.set_tau([a, 1000.0 * b]);
            arm.read();
            row.extend_from_slice(&arm.y);
        }
        expected.push(row);
        if k < steps {
            for arm in &mut arms {
                arm.step(t, (k + 1) as f64 * H - t, 1);
            }
        }
    }
    for algorithm in [Algorithm::Jacobi, Algorithm::GaussSeidel] {
        let options = RunOptions {
            input: Some(input.clone()),
            ..options(algorithm)
        };
        let result = run_ssd(&fmu, &driven_arms(), &[], &options).unwrap();
        assert_bitwise(&result.rows, &expected, &result.names);
    }
    // The arm moved under the torques (so the comparison above can fail): without inputs the
    // same system has no value for its input connectors.
    let q1: Vec<f64> = expected.iter().map(|r| r[1]).collect();
    assert!(
        (q1[steps] - q1[0]).abs() > 1e-3,
        "q1 {} -> {}",
        q1[0],
        q1[steps]
    );
    let err = run_ssd(&fmu, &driven_arms(), &[], &options(Algorithm::Jacobi)).unwrap_err();
    assert_mentions(
        &err,
        &[
            "system connector 'torque1' (input)",
            "has no value",
            "`cosim run --input`",
        ],
    );
}

#[test]
fn gauss_seidel_equals_the_hand_written_loop_without_delay_bitwise() {
    let Some(fmu) = two_link_arm("gauss_seidel_equals_the_hand_written_loop") else {
        return;
    };
    let result = run_ssd(&fmu, &chain(""), &[], &options(Algorithm::GaussSeidel)).unwrap();
    let mut names = vec!["time".to_owned()];
    for c in ["A", "B", "C"] {
        names.extend(OUTPUTS.iter().map(|o| format!("{c}.{o}")));
    }
    assert_eq!(result.names, names);
    assert_eq!(result.rows.len(), 101);
    assert_bitwise(
        &result.rows,
        &hand_loop(&fmu, Algorithm::GaussSeidel, 1),
        &names,
    );
    // The coupling does something: A's LuGre friction builds up and reaches C through B.
    let peak = column(&result, "A.tau_f1").fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak > 0.1, "A's friction torque stays at {peak} N.m");
}

#[test]
fn jacobi_delays_feedthrough_outputs_by_one_step_like_the_hand_written_loop() {
    let Some(fmu) = two_link_arm("jacobi_delays_feedthrough_outputs") else {
        return;
    };
    let jacobi = run_ssd(&fmu, &chain(""), &[], &options(Algorithm::Jacobi)).unwrap();
    assert_bitwise(
        &jacobi.rows,
        &hand_loop(&fmu, Algorithm::Jacobi, 1),
        &jacobi.names,
    );
    // The delay is visible downstream of B (B's holding torque is its applied torque): C
    // moves differently, by a small amount (one step of delay of a torque of a few N.m).
    let gs = run_ssd(&fmu, &chain(""), &[], &options(Algorithm::GaussSeidel)).unwrap();
    let differ = |name: &str| {
        column(&jacobi, name)
            .zip(column(&gs, name))
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    // A has no inputs connected: its outputs are the same under both algorithms.
    assert_eq!(differ("A.q1"), 0.0);
    assert_eq!(differ("A.tau_f1"), 0.0);
    let dq = differ("C.dq1");
    assert!(
        dq > 0.0 && dq < 0.1,
        "C.dq1 differs by {dq:e} rad/s between Jacobi and Gauss-Seidel"
    );
}

#[test]
fn a_component_step_equals_sub_stepping_by_hand() {
    let Some(fmu) = two_link_arm("a_component_step_equals_sub_stepping") else {
        return;
    };
    let annotation = "<ssd:Annotations><ssc:Annotation type=\"org.ilcosim\"><ComponentStep stepSize=\"2.5e-4\"/></ssc:Annotation></ssd:Annotations>";
    let result = run_ssd(
        &fmu,
        &chain(annotation),
        &[],
        &options(Algorithm::GaussSeidel),
    )
    .unwrap();
    assert_bitwise(
        &result.rows,
        &hand_loop(&fmu, Algorithm::GaussSeidel, 4),
        &result.names,
    );
    // The option gives the same as the annotation.
    let mut by_option = options(Algorithm::GaussSeidel);
    by_option.component_steps = vec![("B".to_owned(), 2.5e-4)];
    let same = run_ssd(&fmu, &chain(""), &[], &by_option).unwrap();
    assert_bitwise(&result.rows, &same.rows, &result.names);
}

#[test]
fn an_algebraic_loop_through_the_arms_is_named_and_jacobi_runs_it() {
    let Some(fmu) = two_link_arm("an_algebraic_loop_through_the_arms") else {
        return;
    };
    let text = ssd(
        &format!(
            "<ssd:Elements>{}{}</ssd:Elements><ssd:Connections>{}{}</ssd:Connections>",
            arm("A", &lugre()),
            arm("B", ""),
            friction_drives("A", "B"),
            friction_drives("B", "A")
        ),
        "",
    );
    let err = run_ssd(&fmu, &text, &[], &options(Algorithm::GaussSeidel)).unwrap_err();
    let SystemError::Plan(PlanError::AlgebraicLoop { cycle }) = &err else {
        panic!("expected an algebraic loop: {err}");
    };
    // A.τ_f (depends on A.τ1, A.τ2) -> B.τ -> B.τ_f -> A.τ -> back.
    assert_eq!(cycle.len(), 5, "{err}");
    assert_eq!(cycle.first(), cycle.last());
    assert!(
        cycle[0].starts_with("A.tau_f") && cycle[1].starts_with("B.tau") && !cycle[1].contains('_')
    );
    assert!(
        cycle[2].starts_with("B.tau_f") && cycle[3].starts_with("A.tau") && !cycle[3].contains('_')
    );
    let jacobi = run_ssd(&fmu, &text, &[], &options(Algorithm::Jacobi)).unwrap();
    assert!(jacobi.rows.iter().flatten().all(|v| v.is_finite()));
}

#[test]
fn the_example_gives_identical_results_as_ssd_and_as_ssp() {
    let Some(fmu) = two_link_arm("the_example_gives_identical_results_as_ssd_and_as_ssp") else {
        return;
    };
    let text = String::from_utf8(example("SystemStructure.ssd")).unwrap();
    let dir = SystemDir::new(
        &text,
        &[
            ("arm_b.ssv", &example("arm_b.ssv")),
            ("resources/TwoLinkArm.fmu", &std::fs::read(&fmu).unwrap()),
        ],
    );
    let out = tempfile::tempdir().unwrap();
    let archive = dir.pack(out.path());
    for algorithm in [Algorithm::Jacobi, Algorithm::GaussSeidel] {
        let options = RunOptions {
            stop: Some(STOP),
            algorithm,
            ..RunOptions::default()
        };
        let from_ssd = run(dir.ssd(), &options).unwrap();
        let from_ssp = run(&archive, &options).unwrap();
        assert_eq!(from_ssd.names, from_ssp.names);
        assert_bitwise(&from_ssd.rows, &from_ssp.rows, &from_ssd.names);
        // Defaults: the FMU's DefaultExperiment step of 1 ms.
        assert_eq!(
            (from_ssd.start, from_ssd.step, from_ssd.rows.len()),
            (0.0, 1e-3, 101)
        );
    }
}

#[test]
fn a_referenced_parameter_set_acts_exactly_like_the_same_set_inline() {
    let Some(fmu) =
        two_link_arm("a_referenced_parameter_set_acts_exactly_like_the_same_set_inline")
    else {
        return;
    };
    let text = String::from_utf8(example("SystemStructure.ssd")).unwrap();
    let ssv = String::from_utf8(example("arm_b.ssv")).unwrap();
    let set = &ssv[ssv.find("<ssv:ParameterSet").unwrap()..];
    let inline = text.replace(
        r#"<ssd:ParameterBinding source="arm_b.ssv"/>"#,
        &format!("<ssd:ParameterBinding><ssd:ParameterValues>{set}</ssd:ParameterValues></ssd:ParameterBinding>"),
    );
    assert_ne!(inline, text);
    let options = options(Algorithm::GaussSeidel);
    let referenced = run_ssd(
        &fmu,
        &text,
        &[("arm_b.ssv", &example("arm_b.ssv"))],
        &options,
    )
    .unwrap();
    let inlined = run_ssd(&fmu, &inline, &[], &options).unwrap();
    assert_bitwise(&referenced.rows, &inlined.rows, &referenced.names);
    // The values are applied: B starts at q2_0 = 0.5 rad from the set, A at the FMU's 1.0.
    assert_eq!(column(&referenced, "B.q2").next(), Some(0.5));
    assert_eq!(column(&referenced, "A.q2").next(), Some(1.0));
    // Without the binding B would move differently (m2 = 3 kg instead of 4 kg).
    let unbound = text.replace(r#"<ssd:ParameterBinding source="arm_b.ssv"/>"#, "");
    let plain = run_ssd(&fmu, &unbound, &[], &options).unwrap();
    assert_ne!(
        column(&plain, "B.q1").last(),
        column(&referenced, "B.q1").last()
    );
}

#[test]
fn the_system_slave_restarts_to_its_initial_state() {
    use cosim::master::{simulate, SimulationSpec, Slave};
    use cosim::system::{PlanOptions, SystemPlan, SystemSlave};
    let Some(fmu_path) = two_link_arm("the_system_slave_restarts_to_its_initial_state") else {
        return;
    };
    let bytes = std::fs::read(&fmu_path).unwrap();
    let dir = SystemDir::new(&chain(""), &[("resources/TwoLinkArm.fmu", &bytes)]);
    let ssp = ssp::read(dir.ssd()).unwrap();
    let fmu = Fmu::open(&ssp.structure.system.components[0].path).unwrap();
    let fmus = vec![fmu.clone(), fmu.clone(), fmu];
    let descriptions: Vec<_> = fmus.iter().map(Fmu::model_description).collect();
    let options = PlanOptions {
        algorithm: Algorithm::GaussSeidel,
        step: H,
        component_steps: Vec::new(),
        external_inputs: Vec::new(),
    };
    let plan = SystemPlan::new(&ssp.structure, &descriptions, &options).unwrap();
    let mut slave = SystemSlave::new(plan, &fmus, 0.0, STOP).unwrap();
    let spec = SimulationSpec {
        start: 0.0,
        stop: STOP,
        step: H,
        variable_step: true,
    };
    let first = simulate(&mut slave, None, &spec).unwrap();
    slave.restart().unwrap();
    let second = simulate(&mut slave, None, &spec).unwrap();
    let mut names = vec!["time".to_owned()];
    names.extend(slave.output_names());
    assert_bitwise(&first, &second, &names);
    assert_bitwise(
        &first,
        &hand_loop(&fmu_path, Algorithm::GaussSeidel, 1),
        &names,
    );
    slave.terminate().unwrap();
}

#[test]
fn the_driven_arm_example_is_the_arm_simulated_with_the_same_csv() {
    let Some(fmu) = two_link_arm("the_driven_arm_example") else {
        return;
    };
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let text = std::fs::read_to_string(examples.join("driven_arm.ssd")).unwrap();
    let csv_path = examples.join("driven_arm.csv");
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let options = RunOptions {
        input: Some(InputTable::from_csv(&csv_path).unwrap()),
        ..RunOptions::default()
    };
    let result = run_ssd(&fmu, &text, &[], &options).unwrap();
    // The same torques as the FMU's own inputs, through `simulate`.
    let renamed = csv.replacen("time,shoulder,elbow", "time,tau1,tau2", 1);
    let table = InputTable::from_csv_text(&renamed, Path::new("renamed.csv")).unwrap();
    let opened = Fmu::open(&fmu).unwrap();
    let spec = SimulationSpec::for_fmu(&opened, Some(0.0), Some(1.0), None);
    let setup = SlaveSetup {
        inputs: table.names().to_vec(),
        outputs: recorded_outputs(&opened),
        parameters: Vec::new(),
        start_time: 0.0,
        stop_time: Some(1.0),
        restart: Restart::ResetAndInitialize,
    };
    let mut slave = FmuSlave::new(&opened, "arm", setup).unwrap();
    let expected = simulate(&mut slave, Some(&table), &spec).unwrap();
    assert_bitwise(&result.rows, &expected, &result.names);
    // What examples/README.md says: the first torques are the static ones at q = (−1, 1)
    // (point masses m1 = 6, m2 = 4 at l1 = l2 = 0.4, g = 9.8) to 4 digits, so the arm stays
    // put (static friction holds the rest) until t = 0.5 s; then joint 1 turns and joint 2
    // stays stuck.
    let (g, l, c1, c12) = (9.8, 0.4, (-1.0f64).cos(), 0.0f64.cos());
    let hold = [10.0 * g * l * c1 + 4.0 * g * l * c12, 4.0 * g * l * c12];
    let first: Vec<f64> = csv
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .skip(1)
        .map(|v| v.parse().unwrap())
        .collect();
    for j in 0..2 {
        assert!((first[j] - hold[j]).abs() < 5e-3, "{first:?} vs {hold:?}");
    }
    let q1: Vec<(f64, f64)> = result.rows.iter().map(|r| (r[0], r[1])).collect();
    assert!(q1
        .iter()
        .filter(|(t, _)| *t <= 0.5)
        .all(|(_, q)| *q == -1.0));
    assert!(column(&result, "arm.q2").all(|q| q == 1.0));
    let end = q1.last().unwrap().1;
    assert!(end > -0.9, "q1(1 s) = {end}");
}
