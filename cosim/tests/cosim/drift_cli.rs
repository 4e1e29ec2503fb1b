//! `cosim ilc --drift`: plant parameters that change from trial to trial. A trial runs the
//! plant with that trial's values (the same bits as a run given them by --param), the
//! values are in summary.csv, runs repeat by seed, and a resumed run equals an uninterrupted
//! one bit for bit. The paper's law on a 0.25 s trajectory keeps the runs short. Needs
//! `ILCOSIM_FMU`; skipped without it.

use crate::cosim_cli::short_trajectory;
use result_files::summary::read_summary;
use result_files::SummaryRow;
use std::path::Path;
use std::process::{Command, Output};
use test_support::artifacts::fmu_or_skip;

/// `cosim ilc --friction coulomb-viscous` on the paper's q_d over 0.25 s for `trials` into
/// `dir/out`, with `extra` arguments.
fn ilc(fmu: &Path, dir: &Path, trials: &str, out: &str, extra: &[&str]) -> Output {
    let trajectory = short_trajectory(dir);
    Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(["ilc", "--fmu", fmu.to_str().unwrap(), "--trials", trials])
        .args(["--trajectory", trajectory.to_str().unwrap()])
        .args(["--friction", "coulomb-viscous", "--out"])
        .arg(dir.join(out))
        .args(extra)
        .output()
        .unwrap()
}

/// [`ilc`] that must succeed; the summary rows.
fn rows(fmu: &Path, dir: &Path, trials: &str, out: &str, extra: &[&str]) -> Vec<SummaryRow> {
    let run = ilc(fmu, dir, trials, out, extra);
    assert!(
        run.status.success(),
        "cosim ilc {extra:?}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    read_summary(&dir.join(out).join("summary.csv"), 2).unwrap()
}

const DRIFT: [&str; 4] = [
    "--drift",
    "joint1.fc=ramp:10%",
    "--drift",
    "joint2.fv=walk:0.05",
];

#[test]
fn each_trial_runs_the_plant_with_that_trials_drifted_parameters() {
    let Some(fmu) = fmu_or_skip(module_path!()) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    // A learning gain of 1e-300 keeps the feedforward below the torques' last bit, so every
    // trial repeats the first unless the plant changed.
    let frozen = ["--gain", "learning_gain=1e-300"];
    let drifted = rows(
        &fmu,
        dir.path(),
        "3",
        "drift",
        &[&frozen[..], &DRIFT].concat(),
    );
    let header = std::fs::read_to_string(dir.path().join("drift/summary.csv")).unwrap();
    assert!(
        header.starts_with("trial,error_l1,error_max,error_rms1,error_rms2,joint1.fc,joint2.fv\n")
    );
    let steady = rows(
        &fmu,
        dir.path(),
        "1",
        "steady",
        &[&frozen[..], &["--restart", "reset"]].concat(),
    );
    assert_eq!(
        drifted[0].error_l1.to_bits(),
        steady[0].error_l1.to_bits(),
        "trial 1 undrifted"
    );
    let (fc, fv) = (drifted[0].parameters[0], drifted[0].parameters[1]);
    for row in &drifted {
        let i = row.trial as f64;
        let ramp = fc * (1.0 + 0.1 * (i - 1.0));
        assert!((row.parameters[0] - ramp).abs() <= 1e-15 * ramp, "{row:?}");
        // The plant of trial i is the plant with those values from the start.
        let given = [
            "--param".to_owned(),
            format!("joint1.fc={:?}", row.parameters[0]),
            "--param".to_owned(),
            format!("joint2.fv={:?}", row.parameters[1]),
        ];
        let given: Vec<&str> = given.iter().map(String::as_str).collect();
        let once = rows(
            &fmu,
            dir.path(),
            "1",
            "once",
            &[&frozen[..], &given].concat(),
        );
        assert_eq!(
            (once[0].error_l1.to_bits(), once[0].error_rms.clone()),
            (row.error_l1.to_bits(), row.error_rms.clone()),
            "trial {}",
            row.trial
        );
    }
    // The walk moved, by steps of about 5 % (5 standard deviations bound one).
    for pair in drifted.windows(2) {
        let step = (pair[1].parameters[1] - pair[0].parameters[1]) / fv;
        assert!(step != 0.0 && step.abs() < 5.0 * 0.05, "{step}");
    }
    assert!(drifted[2].error_l1 != drifted[1].error_l1);
}

#[test]
fn a_drifting_run_repeats_by_seed_and_resumes_bit_for_bit() {
    let Some(fmu) = fmu_or_skip(module_path!()) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let seeded = |seed: &'static str| [&DRIFT[..], &["--drift-seed", seed]].concat();
    let whole = rows(&fmu, dir.path(), "4", "whole", &seeded("3"));
    let again = rows(&fmu, dir.path(), "4", "again", &seeded("3"));
    let other = rows(&fmu, dir.path(), "4", "other", &seeded("4"));
    assert_eq!(whole, again);
    assert_eq!(other[0], whole[0], "trial 1 runs with the start values");
    assert!(other[3].parameters[1] != whole[3].parameters[1]);
    rows(&fmu, dir.path(), "2", "parts", &seeded("3"));
    let memory = dir.path().join("parts/memory.json");
    let resume = [&seeded("3")[..], &["--memory", memory.to_str().unwrap()]].concat();
    rows(&fmu, dir.path(), "4", "parts", &resume);
    for file in ["summary.csv", "memory.json"] {
        let read = |run: &str| std::fs::read(dir.path().join(run).join(file)).unwrap();
        assert!(
            read("whole") == read("parts"),
            "{file} differs after the resume"
        );
    }
    // A resume with another drift is refused by name.
    let other_seed = [&seeded("5")[..], &["--memory", memory.to_str().unwrap()]].concat();
    let refused = ilc(&fmu, dir.path(), "5", "parts", &other_seed);
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        !refused.status.success() && err.contains("drift.seed"),
        "{err}"
    );
}

#[test]
fn a_drift_needs_a_reset_restart_and_a_real_parameter() {
    let Some(fmu) = fmu_or_skip(module_path!()) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    for (extra, want) in [
        (
            &["--drift", "joint1.fc=ramp:1%", "--restart", "restore"][..],
            "--drift needs --restart reset",
        ),
        (
            &["--drift", "q1=ramp:1%"],
            "--drift q1: the FMU's variable is not a parameter",
        ),
        (
            &["--drift", "friction_model=ramp:1%"],
            "is not a Real variable",
        ),
        (
            &[
                "--drift",
                "joint1.fc=ramp:1%",
                "--drift",
                "joint1.fc=walk:1%",
            ],
            "drifts twice",
        ),
        (&["--drift", "joint1.fc=sine:1"], "unknown drift `sine`"),
    ] {
        let out = ilc(&fmu, dir.path(), "1", "bad", extra);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(want),
            "{extra:?}: {err}"
        );
    }
    assert!(!dir.path().join("bad/summary.csv").exists());
}
