//! The `fmi` crate (rust-fmi 0.8) as an independent second importer of IlcController.fmu: a
//! controller exported by `cosim::export` (a learned-looking memory with gains other than the
//! paper's, so that the start values come from the export) gives, through the `fmi` crate
//! and through cosim's importer, bit-identical torques for the same sequence of measured
//! inputs over the whole table, with no parameter set. Bitwise because both importers call
//! the same binary with the same arguments; the only importer-dependent input is the time
//! t, which both accumulate as t += h. Needs `ILCOSIM_CONTROLLER_FMU`.

use controller::{
    CsvTrajectory, IlcController, IlcSettings, PaperTrajectory, Trajectory, TrialMemory,
};
use cosim::export::ControllerExport;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _};
use fmi_import::{Fmu, ValueType};
use ilcosim_tests::controller_fmu_or_skip;
use std::path::Path;
use std::sync::Arc;

const H: f64 = 1e-3;
const INPUTS: [&str; 4] = ["q1", "q2", "dq1", "dq2"];
const OUTPUTS: [&str; 2] = ["tau1", "tau2"];
const GAINS: [&str; 4] = ["kp1", "kp2", "kv1", "kv2"];

/// A memory learned with Kp = diag(120, 60), Kv = diag(60, 30) whose feedforward differs at
/// every sample.
fn memory() -> (TrialMemory, IlcSettings) {
    let settings = IlcSettings {
        kp: vec![120.0, 60.0],
        kv: vec![60.0, 30.0],
        ..IlcSettings::paper()
    };
    let trajectory: Arc<dyn Trajectory> = Arc::new(PaperTrajectory::new());
    let mut memory = IlcController::new(trajectory, &settings, H)
        .unwrap()
        .into_memory();
    for (j, v) in memory.feedforward_mut().iter_mut().enumerate() {
        for (k, x) in v.iter_mut().enumerate() {
            *x = (j as f64 + 1.5) * (k as f64 * 0.011).cos() - 0.3;
        }
    }
    memory.complete_trial();
    (memory, settings)
}

/// Measured values near q_d(t_k), different at every step.
fn measured(k: usize) -> [f64; 4] {
    let t = k as f64 * H;
    let c = (2.0 * std::f64::consts::PI * t).cos();
    [
        -c + 0.02 * (5.0 * t).sin(),
        c - 0.01 * t,
        0.2 * t,
        -0.3 * t * t,
    ]
}

/// Torques through cosim's importer, as bits, and the gains it reads after initialization.
fn cosim_importer(path: &Path, steps: usize) -> (Vec<u64>, Vec<f64>) {
    let fmu = Fmu::open(path).unwrap();
    let inputs = fmu.refs(ValueType::Real, &INPUTS).unwrap();
    let outputs = fmu.refs(ValueType::Real, &OUTPUTS).unwrap();
    let gains_refs = fmu.refs(ValueType::Real, &GAINS).unwrap();
    let mut instance = fmu.instantiate("cosim", false).unwrap();
    instance.initialize(0.0, Some(1.0)).unwrap();
    let mut gains = vec![0.0; 4];
    instance.get_reals(&gains_refs, &mut gains).unwrap();
    let (mut bits, mut tau, mut t) = (Vec::new(), [0.0; 2], 0.0);
    for k in 0..=steps {
        instance.set_reals(&inputs, &measured(k)).unwrap();
        instance.get_reals(&outputs, &mut tau).unwrap();
        bits.extend(tau.map(f64::to_bits));
        if k < steps {
            instance.do_step(t, H, true).unwrap();
            t += H;
        }
    }
    (bits, gains)
}

/// The same through the `fmi` crate.
fn fmi_crate(path: &Path, steps: usize) -> (Vec<u64>, Vec<f64>) {
    let fmu = Fmu::open(path).unwrap();
    let vrs = |names: &[&str]| -> Vec<u32> {
        names
            .iter()
            .map(|n| fmu.variable(n).unwrap().value_reference)
            .collect()
    };
    let (inputs, outputs, gains_vr) = (vrs(&INPUTS), vrs(&OUTPUTS), vrs(&GAINS));
    let import: Fmi2Import = fmi::import::from_path(path).unwrap();
    let mut instance = import.instantiate_cs("fmi-crate", false, false).unwrap();
    instance.setup_experiment(None, 0.0, Some(1.0)).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
    let mut gains = vec![0.0; 4];
    instance.get_real(&gains_vr, &mut gains).unwrap();
    let (mut bits, mut tau, mut t) = (Vec::new(), [0.0; 2], 0.0);
    for k in 0..=steps {
        instance.set_real(&inputs, &measured(k)).unwrap();
        instance.get_real(&outputs, &mut tau).unwrap();
        bits.extend(tau.map(f64::to_bits));
        if k < steps {
            instance.do_step(t, H, true).unwrap();
            t += H;
        }
    }
    (bits, gains)
}

#[test]
fn fmi_crate_and_cosim_importer_give_the_same_torques_of_an_exported_controller() {
    let Some(template) = controller_fmu_or_skip(
        "fmi_crate_and_cosim_importer_give_the_same_torques_of_an_exported_controller",
    ) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("Exported.fmu");
    let (memory, settings) = memory();
    let export =
        ControllerExport::prepare(&template, &path, &PaperTrajectory::new(), None).unwrap();
    export.write(&memory).unwrap();
    let steps = memory.samples() - 1;

    let (ours, our_gains) = cosim_importer(&path, steps);
    let (theirs, their_gains) = fmi_crate(&path, steps);
    let expected_gains = [settings.kp.clone(), settings.kv.clone()].concat();
    assert_eq!(our_gains, expected_gains, "start values of the export");
    assert_eq!(their_gains, expected_gains);
    assert_eq!(ours.len(), 2 * (steps + 1));
    let first = ours.iter().zip(&theirs).position(|(a, b)| a != b);
    assert_eq!(first, None, "first differing torque sample {first:?}");
    // The memory is in use: tau at k = 0 is v(0) + q''_d(0) + Kp e + Kv de, with
    // q''_d(0) = (4 pi^2, -4 pi^2), e = q_d(0) - q = 0 and de = 0 for the inputs at k = 0.
    let w2 = 4.0 * std::f64::consts::PI.powi(2);
    let tau0 = [f64::from_bits(ours[0]), f64::from_bits(ours[1])];
    let v0 = [memory.feedforward(0)[0], memory.feedforward(1)[0]];
    assert!((tau0[0] - (v0[0] + w2)).abs() < 1e-12, "{tau0:?}");
    assert!((tau0[1] - (v0[1] - w2)).abs() < 1e-12, "{tau0:?}");
}

#[test]
fn an_export_refuses_a_trajectory_it_cannot_carry() {
    let Some(template) = controller_fmu_or_skip("an_export_refuses_a_trajectory_it_cannot_carry")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("Exported.fmu");
    let file = dir.path().join("q_d.csv");
    std::fs::write(
        &file,
        "time,q1,q2\n0,-1,1\n0.5,0,0\n0.75,0.5,-0.5\n1,-1,1\n",
    )
    .unwrap();
    let read = CsvTrajectory::from_path(&file).unwrap();
    let message = |file: Option<&Path>| {
        ControllerExport::prepare(&template, &target, &read, file)
            .unwrap_err()
            .to_string()
    };
    // A sampled trajectory without the file it came from: the FMU has only the paper's.
    assert!(
        message(None).contains("no CSV file was given"),
        "{}",
        message(None)
    );
    // The file no longer holds what the run read.
    std::fs::write(
        &file,
        "time,q1,q2\n0,-1,1\n0.5,0,0\n0.75,0.5,-0.4\n1,-1,1\n",
    )
    .unwrap();
    let changed = message(Some(&file));
    assert!(
        changed.contains("changed since the run read it"),
        "{changed}"
    );
    assert!(!target.exists(), "nothing written");
}
