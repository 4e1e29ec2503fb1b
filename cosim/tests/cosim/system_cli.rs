//! `cosim run` as a user runs it: the CSV it writes equals the library's result, warnings go
//! to standard error, and a bad system is an error naming the problem (exit status 1).

use crate::system_fixtures;

use std::process::Command;

use cosim::system::{run, Algorithm, RunOptions};
use system_fixtures::*;

fn cosim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cosim"))
}

#[test]
fn run_writes_every_output_with_all_digits_like_the_library() {
    let Some(fmu) = two_link_arm("run_writes_every_output_with_all_digits_like_the_library") else {
        return;
    };
    // An annotation of another tool: read past with a warning.
    let text = String::from_utf8(example("SystemStructure.ssd")).unwrap().replace(
        "</ssd:System>",
        "<ssd:Annotations><ssc:Annotation type=\"com.example.editor\"/></ssd:Annotations></ssd:System>",
    );
    let dir = SystemDir::new(
        &text,
        &[
            ("arm_b.ssv", &example("arm_b.ssv")),
            ("resources/TwoLinkArm.fmu", &std::fs::read(&fmu).unwrap()),
        ],
    );
    let out = dir.dir.path().join("result.csv");
    let output = cosim()
        .arg("run")
        .arg(dir.ssd())
        .args([
            "--stop",
            "0.05",
            "--step",
            "2e-3",
            "--algorithm",
            "gauss-seidel",
            "--digits",
            "17",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(
        stderr.contains("warning: ") && stderr.contains("annotation of type 'com.example.editor'"),
        "{stderr}"
    );
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("\"time\",\"A.q1\",\"A.q2\",\"A.dq1\"")
            && header.ends_with("\"B.tau_f1\",\"B.tau_f2\""),
        "{header}"
    );
    let options = RunOptions {
        stop: Some(0.05),
        step: Some(2e-3),
        algorithm: Algorithm::GaussSeidel,
        ..RunOptions::default()
    };
    let expected = run(dir.ssd(), &options).unwrap();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 26);
    for (k, (row, want)) in rows.iter().zip(&expected.rows).enumerate() {
        for (j, (a, b)) in row.iter().zip(want).enumerate() {
            assert!(
                a.to_bits() == b.to_bits(),
                "row {k} column {}: {a:e} vs {b:e}",
                expected.names[j]
            );
        }
    }
}

#[test]
fn a_bad_system_fails_with_the_problem_named() {
    let text = |source: &str| {
        ssd(
            &format!(
                "<ssd:Elements>{}</ssd:Elements><ssd:Connections>{}</ssd:Connections>",
                component("A", source, &[("tau_f1", "output")], ""),
                connection("A", "tau_f1", "Nobody", "tau1")
            ),
            "",
        )
    };
    let failure = |dir: &SystemDir| {
        let output = cosim().arg("run").arg(dir.ssd()).output().unwrap();
        assert_eq!(output.status.code(), Some(1));
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        assert!(stderr.starts_with("error: cannot run system "), "{stderr}");
        stderr
    };
    // The FMUs are opened (for their model descriptions) before the connections are checked.
    let stderr = failure(&SystemDir::new(
        &text("box.fmu"),
        &[("box.fmu", b"not an FMU")],
    ));
    assert!(
        stderr.contains("component 'A'")
            && stderr.contains("box.fmu")
            && stderr.contains("not a valid zip archive"),
        "{stderr}"
    );
    if let Some(fmu) = two_link_arm("a_bad_system_fails_with_the_problem_named") {
        let dir = SystemDir::new(
            &text("arm.fmu"),
            &[("arm.fmu", &std::fs::read(fmu).unwrap())],
        );
        let stderr = failure(&dir);
        assert!(
            stderr.contains("connection A.tau_f1 -> Nobody.tau1: system 'top' has no element 'Nobody' (its elements: A)"),
            "{stderr}"
        );
    }
    let output = cosim()
        .args(["run", "x.ssd", "--algorithm", "newton"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !output.status.success()
            && stderr.contains("unknown algorithm `newton` (known: jacobi, gauss-seidel)"),
        "{stderr}"
    );
    let output = cosim()
        .args(["run", "x.ssd", "--component-step", "A=0"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !output.status.success() && stderr.contains("`0` must be greater than zero"),
        "{stderr}"
    );
}

#[test]
fn run_takes_the_system_inputs_from_a_csv_like_the_library() {
    let Some(fmu) = two_link_arm("run_takes_the_system_inputs_from_a_csv_like_the_library") else {
        return;
    };
    let text = ssd(
        &format!(
            "<ssd:Connectors><ssd:Connector name=\"torque\" kind=\"input\"><ssc:Real/></ssd:Connector></ssd:Connectors><ssd:Elements>{}</ssd:Elements><ssd:Connections>{}</ssd:Connections>",
            component("A", "arm.fmu", &[("tau1", "input"), ("q1", "output")], ""),
            connection("", "torque", "A", "tau1")
        ),
        "",
    );
    let dir = SystemDir::new(&text, &[("arm.fmu", &std::fs::read(fmu).unwrap())]);
    let write = |name: &str, csv: &str| {
        let path = dir.dir.path().join(name);
        std::fs::write(&path, csv).unwrap();
        path
    };
    let ramp = write("ramp.csv", "time,torque\n0,0\n0.05,4\n");
    let out = dir.dir.path().join("result.csv");
    let cli = |input: &std::path::Path| {
        cosim()
            .arg("run")
            .arg(dir.ssd())
            .arg("--input")
            .arg(input)
            .args([
                "--stop", "0.05", "--step", "1e-3", "--digits", "17", "--out",
            ])
            .arg(&out)
            .output()
            .unwrap()
    };
    let output = cli(&ramp);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let options = RunOptions {
        stop: Some(0.05),
        step: Some(1e-3),
        input: Some(cosim::master::InputTable::from_csv(&ramp).unwrap()),
        ..RunOptions::default()
    };
    let expected = run(dir.ssd(), &options).unwrap();
    let result = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<Vec<f64>> = result
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows, expected.rows);
    // Without the input the connector has no value.
    let unforced = run(
        dir.ssd(),
        &RunOptions {
            input: None,
            ..options.clone()
        },
    );
    assert_mentions(
        &unforced.unwrap_err(),
        &["system connector 'torque' (input)", "has no value"],
    );
    // A column that is no input connector, and a bad cell, each fail naming the problem;
    // the result of the good run is removed, so that it cannot pass for theirs (as
    // `cosim simulate` removes an earlier --out).
    for (name, csv, want) in [
        (
            "typo.csv",
            "time,torq\n0,0\n",
            "external input 'torq' of system 'top': the system has no such connector (its input connectors: torque)",
        ),
        ("nan.csv", "time,torque\n0,NaN\n", "nan.csv"),
    ] {
        let output = cli(&write(name, csv));
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains(want), "{stderr}");
        assert!(!out.exists(), "the earlier result is left as {}", out.display());
        std::fs::write(&out, &result).unwrap();
    }
}
