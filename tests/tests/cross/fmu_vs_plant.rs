//! The master drives TwoLinkArm.fmu and the in-process plant library through the same ILC
//! trials: since both integrate the same equations with the same code, every output sample
//! (and hence every torque the controller computes from it) must agree bit for bit. Also:
//! both ways of restarting a trial (restore the saved FMU state, or fmi2Reset and
//! initialize again) give bit-identical trials; their costs are printed.

use controller::{IlcController, IlcSettings, PaperTrajectory, Trajectory};
use cosim::master::{arm_experiment, ArmIlcConfig, Friction, IlcExperiment, Restart, Slave};
use fmi_import::Fmu;
use ilcosim_tests::{fmu_or_skip, paper_plant, PlantSlave};
use plant_fmu::physics::FrictionModel;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

const TRIALS: u64 = 3;

/// Per trial: q1, q2, dq1, dq2, tau1, tau2 samples as bits.
fn trials_of<S: Slave>(mut experiment: IlcExperiment<S>) -> Vec<Vec<u64>> {
    let mut out = Vec::new();
    experiment
        .run(TRIALS, &AtomicBool::new(false), |o| {
            let m = o.measured;
            let series = m.q.iter().chain(&m.dq).flatten().copied();
            let tau = (0..2).flat_map(|j| o.record.torque(j).iter().copied());
            out.push(series.chain(tau).map(f64::to_bits).collect());
            Ok::<(), std::io::Error>(())
        })
        .unwrap();
    out
}

fn config(friction: Friction, restart: Restart) -> ArmIlcConfig {
    ArmIlcConfig {
        friction,
        parameters: Vec::new(),
        settings: IlcSettings::paper(),
        step: 1e-3,
        restart,
    }
}

fn trajectory() -> Arc<dyn Trajectory> {
    Arc::new(PaperTrajectory::new())
}

#[test]
fn fmu_and_plant_library_give_identical_trials() {
    let Some(path) = fmu_or_skip("fmu_and_plant_library_give_identical_trials") else {
        return;
    };
    let fmu = Fmu::open(&path).unwrap();
    for (friction, model) in [
        (
            "coulomb-viscous".parse::<Friction>().unwrap(),
            FrictionModel::CoulombViscous,
        ),
        (
            "stribeck".parse::<Friction>().unwrap(),
            FrictionModel::Stribeck,
        ),
    ] {
        let cfg = config(friction.clone(), Restart::RestoreState);
        let through_fmu =
            trials_of(arm_experiment(&fmu, "plant", trajectory(), &cfg, None).unwrap());
        let controller = IlcController::new(trajectory(), &cfg.settings, cfg.step).unwrap();
        let slave = PlantSlave::new(paper_plant(model)).unwrap();
        let in_process = trials_of(IlcExperiment::new(slave, controller).unwrap());
        assert_eq!(through_fmu.len(), TRIALS as usize);
        for (i, (a, b)) in through_fmu.iter().zip(&in_process).enumerate() {
            let first = a.iter().zip(b).position(|(x, y)| x != y);
            assert_eq!(
                first,
                None,
                "{friction}: trial {} differs at value {first:?}",
                i + 1
            );
        }
    }
}

#[test]
fn restore_and_reset_restart_identically_and_are_timed() {
    let Some(path) = fmu_or_skip("restore_and_reset_restart_identically_and_are_timed") else {
        return;
    };
    let fmu = Fmu::open(&path).unwrap();
    let mut results = Vec::new();
    for restart in [Restart::RestoreState, Restart::ResetAndInitialize] {
        let cfg = config("stribeck".parse::<Friction>().unwrap(), restart);
        let mut experiment = arm_experiment(&fmu, "plant", trajectory(), &cfg, None).unwrap();
        let rounds = 2000;
        let started = Instant::now();
        for _ in 0..rounds {
            experiment.slave_mut().restart().unwrap();
        }
        let per_restart = started.elapsed().as_secs_f64() / rounds as f64;
        eprintln!("restart by {restart}: {:.2} us", per_restart * 1e6);
        results.push(trials_of(experiment));
    }
    assert_eq!(
        results[0], results[1],
        "restore and reset give different trials"
    );
}
