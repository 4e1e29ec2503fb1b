//! Bad command-line input makes the built `cosim` binary exit non-zero with a message that
//! names the problem (the file, parameter, value, line or column). Cases that need the real
//! plant FMU read it from `ILCOSIM_FMU` and are skipped (with a printed reason) without it.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs `cosim` with `args`; returns (exit code, stderr).
fn cosim(args: &[&str], cwd: &Path) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the cosim binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Asserts that `cosim args` fails and its stderr contains every one of `wanted`.
fn fails_naming(args: &[&str], cwd: &Path, wanted: &[&str]) {
    let (code, stderr) = cosim(args, cwd);
    assert_ne!(code, 0, "cosim {args:?} succeeded; stderr: {stderr}");
    for w in wanted {
        assert!(
            stderr.contains(w),
            "cosim {args:?}: stderr lacks {w:?}:\n{stderr}"
        );
    }
}

/// The plant FMU of `cargo xtask test` (`ILCOSIM_FMU`), or `None` after saying why the
/// test is skipped.
fn fmu() -> Option<PathBuf> {
    test_support::fmu_or_skip(module_path!())
}

/// A Model-Exchange-only FMU (modelDescription.xml without a CoSimulation element).
fn model_exchange_only(dir: &Path) -> PathBuf {
    let path = dir.join("MeOnly.fmu");
    let file = std::fs::File::create(&path).unwrap();
    let mut zip = zip::ZipWriter::new(file);
    zip.start_file(
        "modelDescription.xml",
        zip::write::SimpleFileOptions::default(),
    )
    .unwrap();
    zip.write_all(
        br#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="MeOnly" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="MeOnly"/>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="0" causality="parameter" variability="fixed" initial="exact">
      <Real start="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>
"#,
    )
    .unwrap();
    zip.finish().unwrap();
    path
}

#[test]
fn missing_fmu_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let cwd = dir.path();
    fails_naming(&["inspect", "no/such.fmu"], cwd, &["no/such.fmu"]);
    fails_naming(&["simulate", "gone.fmu"], cwd, &["gone.fmu"]);
    fails_naming(
        &["ilc", "--fmu", "absent.fmu", "--out", "r"],
        cwd,
        &["absent.fmu"],
    );
    // The default FMU path is relative to the working directory.
    fails_naming(&["ilc", "--out", "r"], cwd, &["target/fmu/TwoLinkArm.fmu"]);
    // The cause is said once, not once per error in the chain that shows it.
    let (_, stderr) = cosim(&["simulate", "gone.fmu"], cwd);
    assert_eq!(stderr.matches("(os error 2)").count(), 1, "{stderr}");
}

#[test]
fn model_exchange_only_fmu_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let me = model_exchange_only(dir.path());
    let me = me.to_str().unwrap();
    for args in [
        vec!["inspect", me],
        vec!["simulate", me],
        vec!["ilc", "--fmu", me],
    ] {
        fails_naming(&args, dir.path(), &["MeOnly", "Co-Simulation"]);
    }
}

#[test]
fn bad_numbers_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let cwd = dir.path();
    let cases: &[(&[&str], &str)] = &[
        (&["ilc", "--step", "0"], "`0` must be greater than zero"),
        (
            &["ilc", "--step=-0.001"],
            "`-0.001` must be greater than zero",
        ),
        (&["ilc", "--step", "NaN"], "`NaN` is not a finite number"),
        (&["ilc", "--step", "1ms"], "`1ms` is not a number"),
        (
            &["ilc", "--q-filter", "nan"],
            "`nan` is not a finite number",
        ),
        (&["ilc", "--trials", "0"], "`0` must be at least 1"),
        (
            &["ilc", "--friction", "lu gre"],
            "`lu gre` is not a friction model name",
        ),
        (
            &["ilc", "--law", "pid"],
            "unknown learning law `pid` (known: pd, p, d, current-iteration, norm-optimal)",
        ),
        (
            &["ilc", "--law-param", "gamma"],
            "`gamma` is not NAME=VALUE",
        ),
        (
            &["ilc", "--law-param", "gamma=0.1"],
            "learning law `pd` has no parameter `gamma` (it takes: none)",
        ),
        (
            &["ilc", "--restart", "reboot"],
            "unknown restart method `reboot`",
        ),
        (
            &["simulate", "x.fmu", "--step=-1"],
            "`-1` must be greater than zero",
        ),
        (
            &["simulate", "x.fmu", "--stop", "inf"],
            "`inf` is not a finite number",
        ),
        (&["simulate", "x.fmu", "--digits", "30"], "30"),
    ];
    for (args, wanted) in cases {
        fails_naming(args, cwd, &[wanted]);
    }
}

#[test]
fn malformed_csv_files_name_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let cwd = dir.path();
    std::fs::write(cwd.join("in.csv"), "time,tau1\n0,1\n0.5,abc\n").unwrap();
    fails_naming(
        &["simulate", "x.fmu", "--input", "in.csv"],
        cwd,
        &["in.csv", "line 3", "tau1 `abc` is not a number"],
    );
    std::fs::write(cwd.join("nan.csv"), "time,tau1\n0,1\n0.5,NaN\n").unwrap();
    fails_naming(
        &["simulate", "x.fmu", "--input", "nan.csv"],
        cwd,
        &["nan.csv", "line 3", "NaN"],
    );
    std::fs::write(cwd.join("back.csv"), "time,tau1\n1,1\n0.5,1\n").unwrap();
    fails_naming(
        &["simulate", "x.fmu", "--input", "back.csv"],
        cwd,
        &["back.csv", "line 3", "time"],
    );
    std::fs::write(cwd.join("traj.csv"), "time,q1\n0,1\n").unwrap();
    fails_naming(&["ilc", "--trajectory", "traj.csv"], cwd, &["traj.csv"]);
    fails_naming(&["ilc", "--memory", "none.json"], cwd, &["none.json"]);
}

#[test]
fn bad_input_with_the_plant_fmu_is_named() {
    let Some(fmu) = fmu() else { return };
    let f = fmu.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let cwd = dir.path();
    fails_naming(&["simulate", f, "--param", "nosuch=1"], cwd, &["nosuch"]);
    fails_naming(
        &["simulate", f, "--param", "m1=heavy"],
        cwd,
        &["m1", "heavy"],
    );
    fails_naming(
        &["simulate", f, "--param", "friction_model=glue"],
        cwd,
        &["glue", "stribeck"],
    );
    fails_naming(&["simulate", f, "--param", "q1=1"], cwd, &["q1"]);
    // The friction models are the items of the FMU's enumeration: an unknown one is named
    // with the FMU's list.
    fails_naming(
        &["ilc", "--fmu", f, "--friction", "coulomb"],
        cwd,
        &[
            "'coulomb'",
            "friction_model",
            "coulomb_viscous=2",
            "lugre=4",
        ],
    );
    // An input the master drives at every step cannot also be a parameter.
    let driven = "cannot be set by a parameter assignment: it is an input the master sets";
    fails_naming(
        &["ilc", "--fmu", f, "--param", "tau1=100"],
        cwd,
        &["'tau1'", driven],
    );
    std::fs::write(cwd.join("tau.csv"), "time,tau2\n0,1\n").unwrap();
    fails_naming(
        &["simulate", f, "--input", "tau.csv", "--param", "tau2=3"],
        cwd,
        &["'tau2'", driven],
    );
    fails_naming(
        &["simulate", f, "--start", "1", "--stop", "0.5"],
        cwd,
        &["stop", "0.5"],
    );
    std::fs::write(cwd.join("in.csv"), "time,q1\n0,1\n").unwrap();
    fails_naming(&["simulate", f, "--input", "in.csv"], cwd, &["q1", "input"]);
    fails_naming(
        &["ilc", "--fmu", f, "--param", "joint1.fcc=2", "--out", "r"],
        cwd,
        &["joint1.fcc"],
    );
    fails_naming(
        &["ilc", "--fmu", f, "--step", "0.0003", "--out", "r"],
        cwd,
        &["0.0003"],
    );
    // A memory learned with another law cannot be resumed; the error names the setting.
    let (code, stderr) = cosim(&["ilc", "--fmu", f, "--trials", "1", "--out", "r"], cwd);
    assert_eq!(code, 0, "{stderr}");
    fails_naming(
        &[
            "ilc",
            "--fmu",
            f,
            "--law",
            "d",
            "--memory",
            "r/memory.json",
            "--out",
            "r",
        ],
        cwd,
        &["law", "pd", "d"],
    );
    fails_naming(
        &[
            "ilc",
            "--fmu",
            f,
            "--friction",
            "coulomb-viscous",
            "--memory",
            "r/memory.json",
            "--out",
            "r",
        ],
        cwd,
        &["friction", "stribeck", "coulomb-viscous"],
    );
}

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    let mut pending = vec![dir.to_owned()];
    while let Some(d) = pending.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                pending.push(path);
            } else {
                let bytes = std::fs::read(&path).unwrap();
                files.push((path, bytes));
            }
        }
    }
    files.sort();
    files
}

#[test]
fn a_failed_ilc_run_leaves_the_earlier_results_as_they_were() {
    let Some(fmu) = fmu() else { return };
    let dir = tempfile::tempdir().unwrap();
    let fmu = fmu.to_str().unwrap();
    let (code, stderr) = cosim(
        &["ilc", "--fmu", fmu, "--trials", "2", "--out", "r"],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    let before = snapshot(&dir.path().join("r"));
    assert!(
        before.iter().any(|(p, _)| p.ends_with("summary.csv"))
            && before
                .iter()
                .any(|(p, _)| p.ends_with("trials/trial_0002.csv")),
        "{before:?}"
    );
    // A q_d of 1e200 rad: accepted as a trajectory, but the trial cannot run.
    let mut huge = String::from("time,q1,q2\n");
    for k in 0..=100 {
        let t = f64::from(k) / 100.0;
        let c = (2.0 * std::f64::consts::PI * t).cos();
        huge += &format!("{t},{},{c}\n", -1e200 * c);
    }
    std::fs::write(dir.path().join("huge.csv"), huge).unwrap();
    for (extra, wanted) in [
        (&["--step", "0.0003"][..], "not a whole number of steps"),
        (&["--trajectory", "huge.csv"][..], "trial 1"),
    ] {
        let mut args = vec!["ilc", "--fmu", fmu, "--trials", "2", "--out", "r"];
        args.extend_from_slice(extra);
        fails_naming(&args, dir.path(), &[wanted]);
        assert!(
            snapshot(&dir.path().join("r")) == before,
            "cosim {args:?} changed r/"
        );
    }
}
