//! An ILC loop written independently in Python over FMPy's FMU2Slave
//! (`tests/python/ilc_fmpy.py`) reproduces the error_l1 of every trial of cosim's ILC
//! experiment (the one `cosim ilc` runs, [`arm_experiment`]) to 1e-9 relative, for 5 trials
//! of both paper cases. Both drive the same deterministic FMU with the same arithmetic, so
//! the only room for a difference is a disagreement in the loop (timing of torques, grid,
//! reset, error measure or update). Needs `ILCOSIM_PYTHON` and `ILCOSIM_FMU`.

use controller::{IlcSettings, PaperTrajectory};
use cosim::master::{arm_experiment, ArmIlcConfig, Friction, Restart};
use fmi_import::Fmu;
use ilcosim_tests::{fmu_or_skip, python_or_skip, workspace_root};
use std::path::Path;
use std::process::Command;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

const TRIALS: u64 = 5;

fn cosim_errors(fmu: &Path, friction: Friction) -> Vec<f64> {
    let fmu = Fmu::open(fmu).unwrap();
    let config = ArmIlcConfig {
        friction,
        parameters: Vec::new(),
        settings: IlcSettings::paper(),
        step: 1e-3,
        restart: Restart::RestoreState,
    };
    let trajectory = Arc::new(PaperTrajectory::new());
    let mut experiment = arm_experiment(&fmu, "plant", trajectory, &config, None).unwrap();
    let mut errors = Vec::new();
    experiment
        .run(TRIALS, &AtomicBool::new(false), |o| {
            errors.push(o.metrics.error_l1);
            Ok::<(), std::io::Error>(())
        })
        .unwrap();
    errors
}

fn fmpy_errors(python: &Path, fmu: &Path, friction: &Friction) -> Vec<f64> {
    let script = workspace_root().join("tests/python/ilc_fmpy.py");
    let out = Command::new(python)
        .arg(&script)
        .arg(fmu)
        .arg(friction.item())
        .arg(TRIALS.to_string())
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "{} failed: {}",
        script.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .enumerate()
        .map(|(i, line)| {
            let (trial, value) = line.split_once(' ').expect("`trial error_l1` lines");
            assert_eq!(trial, (i + 1).to_string());
            value.parse().expect("error_l1 is a number")
        })
        .collect()
}

#[test]
fn fmpy_ilc_loop_reproduces_cosim_error_l1_per_trial() {
    let test = "fmpy_ilc_loop_reproduces_cosim_error_l1_per_trial";
    let (Some(python), Some(fmu)) = (python_or_skip(test), fmu_or_skip(test)) else {
        return;
    };
    for friction in [
        "coulomb-viscous".parse::<Friction>().unwrap(),
        "stribeck".parse::<Friction>().unwrap(),
    ] {
        let ours = cosim_errors(&fmu, friction.clone());
        let theirs = fmpy_errors(&python, &fmu, &friction);
        assert_eq!(
            theirs.len(),
            TRIALS as usize,
            "{friction}: FMPy ran {} trials",
            theirs.len()
        );
        for (i, (a, b)) in ours.iter().zip(&theirs).enumerate() {
            let rel = (a - b).abs() / a.abs();
            eprintln!(
                "{friction} trial {}: cosim {a:.12e}, FMPy {b:.12e}, rel {rel:.1e}",
                i + 1
            );
            assert!(
                rel <= 1e-9,
                "{friction} trial {}: cosim {a} vs FMPy {b}",
                i + 1
            );
        }
    }
}
