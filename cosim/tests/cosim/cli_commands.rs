//! The `cosim` commands on TwoLinkArm.fmu, run as a user would: `inspect` lists the
//! variables with causality, unit and start value; `simulate` writes FMPy's CSV format over
//! the DefaultExperiment and honours `--input`, `--param` and `--digits`; `ilc` writes the
//! results directory (summary, memory, sampled trial files, three PNG plots). Needs
//! `ILCOSIM_FMU`; skipped with a printed reason without it.

use std::path::{Path, PathBuf};
use std::process::Command;

fn fmu() -> Option<PathBuf> {
    test_support::fmu_or_skip(module_path!())
}

/// Runs `cosim args` in `cwd`, asserting success; returns stdout.
fn cosim(args: &[&str], cwd: &Path) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "cosim {args:?} failed: {stderr}");
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn inspect_shows_the_variable_table() {
    let Some(fmu) = fmu() else { return };
    let out = cosim(&["inspect", fmu.to_str().unwrap()], Path::new("."));
    assert!(
        out.contains("TwoLinkArm") && out.contains("canGetAndSetFMUstate"),
        "{out}"
    );
    let row = |name: &str| {
        out.lines()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("no row for {name}:\n{out}"))
            .split_whitespace()
            .collect::<Vec<_>>()
    };
    assert_eq!(row("tau1")[1..4], ["0", "Real", "input"]);
    assert!(row("q1").contains(&"output") && row("q1").contains(&"rad"));
    let friction = row("friction_model");
    assert!(
        friction.contains(&"Enumeration") && friction.contains(&"(stribeck)"),
        "{friction:?}"
    );
}

#[test]
fn simulate_writes_fmpy_csv_over_the_default_experiment() {
    let Some(fmu) = fmu() else { return };
    let f = fmu.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let cwd = dir.path();
    let text = cosim(&["simulate", f], cwd);
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(r#""time","q1","q2","dq1","dq2","tau_f1","tau_f2""#)
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    // DefaultExperiment 0..1 s with step 1 ms: t0 and 1000 steps.
    assert_eq!(rows.len(), 1001);
    assert_eq!(rows[0][..3], [0.0, -1.0, 1.0]);
    assert_eq!(rows[1000][0], 1.0);
    // Without torque the arm falls under gravity from rest: it must have moved.
    assert!(
        (rows[1000][1] + 1.0).abs() > 0.1,
        "q1(1) = {}",
        rows[1000][1]
    );

    // Constant torques from an input file, full precision, frictionless: a file and stdout
    // give the same numbers, and torque changes the motion.
    std::fs::write(cwd.join("in.csv"), "time,tau1,tau2\n0,20,-5\n1,20,-5\n").unwrap();
    let args = [
        "simulate",
        f,
        "--input",
        "in.csv",
        "--param",
        "friction_model=none",
        "--stop",
        "0.5",
        "--step",
        "0.01",
        "--digits",
        "17",
    ];
    let stdout = cosim(&args, cwd);
    cosim(&[&args[..], &["--out", "out.csv"]].concat(), cwd);
    let file = std::fs::read_to_string(cwd.join("out.csv")).unwrap();
    assert_eq!(file, stdout);
    let last: Vec<f64> = file
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|c| c.parse().unwrap())
        .collect();
    assert_eq!(file.lines().count(), 52);
    assert_eq!(last[0], 0.5);
    assert_eq!(
        last[5..],
        [0.0, 0.0],
        "no friction torque with friction_model=none"
    );
}

#[test]
fn ilc_writes_the_results_directory() {
    let Some(fmu) = fmu() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = cosim(
        &[
            "ilc",
            "--fmu",
            fmu.to_str().unwrap(),
            "--trials",
            "12",
            "--out",
            "res",
        ],
        dir.path(),
    );
    assert!(
        out.contains("reduction error_l1(12) / error_l1(1)"),
        "{out}"
    );
    let res = dir.path().join("res");
    let summary = std::fs::read_to_string(res.join("summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 13);
    let mut trials: Vec<String> = std::fs::read_dir(res.join("trials"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    trials.sort();
    assert_eq!(
        trials,
        [
            "trial_0001.csv",
            "trial_0002.csv",
            "trial_0005.csv",
            "trial_0010.csv",
            "trial_0012.csv"
        ]
    );
    let trial = std::fs::read_to_string(res.join("trials/trial_0012.csv")).unwrap();
    assert!(trial.starts_with("time,q1,q2,dq1,dq2,e1,e2,tau1,tau2\n"));
    assert_eq!(trial.lines().count(), 1002);
    for png in ["error_vs_trial.png", "errors.png", "inputs.png"] {
        let bytes = std::fs::read(res.join(png)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{png} is not a PNG");
    }
    assert!(res.join("memory.json").exists());
}
