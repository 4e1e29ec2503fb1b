//! Concurrency (issue 7): sixteen TwoLinkArm instances, each with its own parameters and
//! torques, stepped at the same time in sixteen threads through the importer give results
//! bitwise equal to running them one after the other. The sixteen trajectories differ from
//! each other, so any cross-talk between instances (shared integrator state, a swapped
//! handle, a registry race) would change at least one of them.
//!
//! Needs TwoLinkArm.fmu (`ILCOSIM_FMU` or `target/fmu/TwoLinkArm.fmu`); skipped with a printed
//! reason without it.

use fmi_import::{Fmu, Instance, ValueType, VariableRefs};
use std::sync::Barrier;
use test_support::two_link_arm;

const INSTANCES: usize = 16;
/// 250 communication steps of 1 ms: long enough for stick-slip transitions at the joints.
const STEPS: usize = 250;
const H: f64 = 1e-3;
const OUTPUTS: [&str; 6] = ["q1", "q2", "dq1", "dq2", "tau_f1", "tau_f2"];

/// Parameters and torque law of instance `i`: all four friction models, masses, initial
/// angles and friction levels that differ per instance.
struct Case {
    parameters: Vec<String>,
    amplitude: [f64; 2],
    frequency: f64,
}

fn case(i: usize) -> Case {
    let model = ["none", "coulomb_viscous", "stribeck", "lugre"][i % 4];
    let x = i as f64;
    Case {
        parameters: vec![
            format!("friction_model={model}"),
            format!("m2={}", 0.8 + 0.05 * x),
            format!("q1_0={}", -1.0 + 0.02 * x),
            format!("joint1.fc={}", 0.5 + 0.1 * x),
        ],
        amplitude: [3.0 + 0.25 * x, 2.0 - 0.1 * x],
        frequency: 1.0 + 0.5 * x,
    }
}

/// The plant with its resolved input and output references.
struct Plant {
    fmu: Fmu,
    tau: VariableRefs,
    outputs: VariableRefs,
}

impl Plant {
    fn open(path: &std::path::Path) -> Self {
        let fmu = Fmu::open(path).unwrap();
        let tau = fmu.refs(ValueType::Real, &["tau1", "tau2"]).unwrap();
        let outputs = fmu.refs(ValueType::Real, &OUTPUTS).unwrap();
        Self { fmu, tau, outputs }
    }

    /// Instantiates and initializes instance `i` with its case's parameters.
    fn start(&self, i: usize, label: &str) -> Instance {
        let mut instance = self.fmu.instantiate(&format!("{label}{i}"), false).unwrap();
        for p in &case(i).parameters {
            instance.set_parameter_str(p).unwrap();
        }
        instance.initialize(0.0, None).unwrap();
        instance
    }

    /// Steps instance `i`, returning the bits of all outputs after every step.
    fn run(&self, instance: &mut Instance, i: usize) -> Vec<u64> {
        let c = case(i);
        let mut bits = Vec::with_capacity(STEPS * OUTPUTS.len());
        let mut y = [0.0; OUTPUTS.len()];
        for k in 0..STEPS {
            let t = k as f64 * H;
            let phase = std::f64::consts::TAU * c.frequency * t;
            let tau = [c.amplitude[0] * phase.sin(), c.amplitude[1] * phase.cos()];
            instance.set_reals(&self.tau, &tau).unwrap();
            instance.do_step(t, H, true).unwrap();
            instance.get_reals(&self.outputs, &mut y).unwrap();
            bits.extend(y.iter().map(|v| v.to_bits()));
        }
        bits
    }
}

#[test]
fn sixteen_instances_in_threads_equal_sequential_runs_bitwise() {
    let Some(path) = two_link_arm("sixteen_instances_in_threads_equal_sequential_runs_bitwise")
    else {
        return;
    };
    let plant = Plant::open(&path);

    let sequential: Vec<Vec<u64>> = (0..INSTANCES)
        .map(|i| {
            let mut instance = plant.start(i, "sequential");
            plant.run(&mut instance, i)
        })
        .collect();
    for i in 0..INSTANCES {
        for j in 0..i {
            assert_ne!(
                sequential[i], sequential[j],
                "instances {i} and {j} have the same trajectory; cross-talk would go unseen"
            );
        }
    }

    // Every thread instantiates its own instance (concurrent fmi2Instantiate), then all
    // step at the same time.
    let barrier = Barrier::new(INSTANCES);
    let concurrent: Vec<Vec<u64>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..INSTANCES)
            .map(|i| {
                let (plant, barrier) = (&plant, &barrier);
                scope.spawn(move || {
                    let mut instance = plant.start(i, "thread");
                    barrier.wait();
                    plant.run(&mut instance, i)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, (a, b)) in sequential.iter().zip(&concurrent).enumerate() {
        let first = a.iter().zip(b).position(|(x, y)| x != y);
        assert!(
            first.is_none(),
            "instance {i} differs in a thread: first at step {}, output {}",
            first.map_or(0, |p| p / OUTPUTS.len()),
            OUTPUTS[first.map_or(0, |p| p % OUTPUTS.len())]
        );
    }
}
