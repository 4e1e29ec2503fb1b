//! The `fmi` crate (rust-fmi 0.8) as an independent second importer under the ILC master:
//! three trials of the paper's experiment (stick-slip, each trial restarted by restoring the
//! FMU state saved after initialization) through the `fmi` crate and through cosim's
//! importer give bit-identical outputs and torques. Needs `ILCOSIM_FMU`.

use controller::{IlcController, IlcSettings, PaperTrajectory, Trajectory};
use cosim::master::arm::{arm_parameters, arm_signals, settings_with_run};
use cosim::master::{
    arm_experiment, ArmIlcConfig, Friction, IlcExperiment, Restart, Slave, SlaveError,
};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _, FmuState, InstanceCS};
use fmi::traits::FmiStatus as _;
use fmi_import::{Fmu, Value};
use ilcosim_tests::fmu_or_skip;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

const TRIALS: u64 = 3;

/// An `fmi` crate instance as a [`Slave`] with the arm's signals.
struct FmiCrateSlave {
    instance: InstanceCS,
    inputs: Vec<u32>,
    outputs: Vec<u32>,
    initial: FmuState,
}

impl FmiCrateSlave {
    fn new(import: &Fmi2Import, fmu: &Fmu, config: &ArmIlcConfig) -> Self {
        let trajectory = PaperTrajectory::new();
        let vr = |name: &str| fmu.variable(name).unwrap().value_reference;
        let mut instance = import.instantiate_cs("fmi-crate", false, false).unwrap();
        for a in arm_parameters(fmu, &trajectory, config).unwrap() {
            match a.value {
                Value::Real(v) => instance.set_real(&[vr(&a.name)], &[v]).map(drop),
                Value::Integer(v) => instance.set_integer(&[vr(&a.name)], &[v]).map(drop),
                other => panic!("unexpected parameter value {other:?}"),
            }
            .unwrap();
        }
        instance.setup_experiment(None, 0.0, Some(1.0)).unwrap();
        instance.enter_initialization_mode().unwrap();
        instance.exit_initialization_mode().unwrap();
        let initial = instance.get_fmu_state().unwrap();
        let (inputs, outputs) = arm_signals(2);
        Self {
            instance,
            inputs: inputs.iter().map(|n| vr(n)).collect(),
            outputs: outputs.iter().map(|n| vr(n)).collect(),
            initial,
        }
    }
}

impl Slave for FmiCrateSlave {
    fn n_inputs(&self) -> usize {
        self.inputs.len()
    }
    fn n_outputs(&self) -> usize {
        self.outputs.len()
    }
    fn set_inputs(&mut self, u: &[f64]) -> Result<(), SlaveError> {
        self.instance.set_real(&self.inputs, u)?;
        Ok(())
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), SlaveError> {
        self.instance.do_step(t, h, false)?;
        Ok(())
    }
    fn get_outputs(&mut self, y: &mut [f64]) -> Result<(), SlaveError> {
        self.instance.get_real(&self.outputs, y)?;
        Ok(())
    }
    fn restart(&mut self) -> Result<(), SlaveError> {
        self.instance.set_fmu_state(&self.initial).ok()?;
        Ok(())
    }
}

/// All q, q̇ and τ samples of every trial, as bits.
fn run<S: Slave>(mut experiment: IlcExperiment<S>) -> Vec<u64> {
    let mut bits = Vec::new();
    experiment
        .run(TRIALS, &AtomicBool::new(false), |o| {
            let m = o.measured;
            bits.extend(m.q.iter().chain(&m.dq).flatten().map(|v| v.to_bits()));
            bits.extend((0..2).flat_map(|j| o.record.torque(j).iter().map(|v| v.to_bits())));
            Ok::<(), std::io::Error>(())
        })
        .unwrap();
    bits
}

fn compare(path: &Path, friction: Friction) {
    let fmu = Fmu::open(path).unwrap();
    let config = ArmIlcConfig {
        friction: friction.clone(),
        parameters: Vec::new(),
        settings: IlcSettings::paper(),
        step: 1e-3,
        restart: Restart::RestoreState,
    };
    let trajectory: Arc<dyn Trajectory> = Arc::new(PaperTrajectory::new());
    let ours = run(arm_experiment(&fmu, "ours", trajectory.clone(), &config, None).unwrap());
    let import: Fmi2Import = fmi::import::from_path(path).unwrap();
    let settings = settings_with_run(fmu.described(), &config).unwrap();
    let controller = IlcController::new(trajectory, &settings, config.step).unwrap();
    let slave = FmiCrateSlave::new(&import, &fmu, &config);
    let theirs = run(IlcExperiment::new(slave, controller).unwrap());
    assert_eq!(ours.len(), theirs.len());
    let first = ours.iter().zip(&theirs).position(|(a, b)| a != b);
    assert_eq!(first, None, "{friction}: first differing sample {first:?}");
}

#[test]
fn fmi_crate_and_cosim_importer_agree_bitwise_over_ilc_trials() {
    let Some(path) = fmu_or_skip("fmi_crate_and_cosim_importer_agree_bitwise_over_ilc_trials")
    else {
        return;
    };
    compare(&path, "coulomb-viscous".parse::<Friction>().unwrap());
    compare(&path, "stribeck".parse::<Friction>().unwrap());
}
