//! `cosim run` writes Integer and Boolean outputs of a system's components as FMPy writes
//! them (`3`, `True`), not as Reals, and passes them through connections with the
//! algorithm's delay.
//!
//! The components are the Stub FMU (`test_support::stub`) under a model description of its
//! own: the Stub's `fmi2GetInteger`/`fmi2SetInteger` reach one stored integer by value
//! reference 1 and `fmi2GetBoolean`/`fmi2SetBoolean` one stored flag by value reference 0,
//! so an Integer input and an Integer output sharing reference 1 (a Boolean pair sharing 0)
//! make an output that shows its input's value at once.

use crate::system_fixtures;

use std::process::Command;

use system_fixtures::*;
use test_support::stub::{stub_fmu_with, stub_library, STUB_CO_SIMULATION, STUB_GUID};

/// The Stub with x (Real output), u (Real input), the Integer pair ni → no, the Boolean pair
/// bi → bo, a String output `label` and a String input `tag`.
fn mixed_description() -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Stub" guid="{STUB_GUID}">
  {STUB_CO_SIMULATION}
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="ni" valueReference="1" causality="input" variability="discrete"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="no" valueReference="1" causality="output" variability="discrete" initial="exact"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="bi" valueReference="0" causality="input" variability="discrete"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="bo" valueReference="0" causality="output" variability="discrete" initial="exact"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="0" causality="output" variability="discrete" initial="exact"><String start="stub"/></ScalarVariable>
    <ScalarVariable name="tag" valueReference="0" causality="input" variability="discrete"><String start="stub"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="4" dependencies="3"/>
      <Unknown index="6" dependencies="5"/>
      <Unknown index="7" dependencies=""/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
"#
    )
}

/// A → B: A's Integer, Boolean and Real outputs drive B's inputs; A's inputs are bound to
/// ni = 3, bi = true, u = 2 (so A.x = 2 t).
fn mixed_system() -> String {
    mixed_system_with("")
}

/// [`mixed_system`] with `more` connections.
fn mixed_system_with(more: &str) -> String {
    let connectors = [
        ("x", "output"),
        ("u", "input"),
        ("ni", "input"),
        ("no", "output"),
        ("bi", "input"),
        ("bo", "output"),
        ("label", "output"),
        ("tag", "input"),
    ];
    let binding = inline_binding(
        "",
        &[
            parameter("ni", "Integer", "3", None),
            parameter("bi", "Boolean", "true", None),
            parameter("u", "Real", "2", None),
        ]
        .concat(),
    );
    ssd(
        &format!(
            "<ssd:Elements>{}{}</ssd:Elements><ssd:Connections>{}{}{}{more}</ssd:Connections>",
            component(
                "A",
                "resources/stub.fmu",
                &connectors,
                &format!("<ssd:ParameterBindings>{binding}</ssd:ParameterBindings>")
            ),
            component("B", "resources/stub.fmu", &connectors, ""),
            connection("A", "no", "B", "ni"),
            connection("A", "bo", "B", "bi"),
            connection("A", "x", "B", "u"),
        ),
        "",
    )
}

/// `cosim run` of the mixed system over [0, 0.3] with h = 0.1 and `extra` arguments:
/// (the CSV's lines, standard error).
fn run_mixed(algorithm: &str, extra: &[&str]) -> (Vec<String>, String) {
    let (output, csv) = run_system(&mixed_system(), algorithm, extra);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(output.status.success(), "{stderr}");
    let csv = csv.unwrap();
    (csv.lines().map(str::to_owned).collect(), stderr)
}

/// `cosim run` of `system` (on the mixed Stub) over [0, 0.3] with h = 0.1 and `extra`
/// arguments: its output and the result CSV, if written.
fn run_system(
    system: &str,
    algorithm: &str,
    extra: &[&str],
) -> (std::process::Output, Option<String>) {
    let fmu_dir = tempfile::tempdir().unwrap();
    let fmu = stub_fmu_with(
        fmu_dir.path(),
        "stub.fmu",
        &mixed_description(),
        stub_library(),
    );
    let dir = SystemDir::new(
        system,
        &[("resources/stub.fmu", &std::fs::read(fmu).unwrap())],
    );
    let out = dir.dir.path().join("result.csv");
    let output = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .arg("run")
        .arg(dir.ssd())
        .args(["--stop", "0.3", "--step", "0.1", "--algorithm", algorithm])
        .args(extra)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    (output, std::fs::read_to_string(&out).ok())
}

/// The cells of column `name` of a CSV's `lines`.
fn cells<'a>(lines: &'a [String], name: &str) -> Vec<&'a str> {
    let quoted = format!("\"{name}\"");
    let j = lines[0]
        .split(',')
        .position(|h| h == quoted)
        .unwrap_or_else(|| panic!("no column {name} in {}", lines[0]));
    lines[1..]
        .iter()
        .map(|l| l.split(',').nth(j).unwrap())
        .collect()
}

#[test]
fn run_writes_integer_and_boolean_outputs_as_fmpy_does() {
    let (lines, stderr) = run_mixed("jacobi", &[]);
    assert_eq!(lines.len(), 5, "{lines:?}");
    assert_eq!(
        lines[0],
        "\"time\",\"A.x\",\"A.no\",\"A.bo\",\"B.x\",\"B.no\",\"B.bo\""
    );
    assert!(
        stderr.contains("output A.label is a String and is not recorded"),
        "{stderr}"
    );
    // A's outputs show its bound inputs from t0 on.
    assert_eq!(cells(&lines, "A.no"), ["3", "3", "3", "3"]);
    assert_eq!(cells(&lines, "A.bo"), ["True", "True", "True", "True"]);
    // Jacobi: B receives A's values of t0 in the step from t0, so its row 0 still shows the
    // start values.
    assert_eq!(cells(&lines, "B.no"), ["0", "3", "3", "3"]);
    assert_eq!(cells(&lines, "B.bo"), ["False", "True", "True", "True"]);
    // The Real columns keep the shortest form: x = k u t with k = 1, u = 2 (explicit Euler,
    // exact for a held input up to the rounding of the sums).
    for (cell, t) in cells(&lines, "A.x").iter().zip([0.0, 0.1, 0.2, 0.3]) {
        let x: f64 = cell.parse().unwrap();
        assert!((x - 2.0 * t).abs() < 1e-15, "A.x = {cell} at t = {t}");
    }
}

#[test]
fn integer_and_boolean_cells_ignore_digits_and_follow_gauss_seidel() {
    let (lines, _) = run_mixed("gauss-seidel", &["--digits", "17"]);
    // No delay: B's inputs are A's outputs of the same communication point.
    assert_eq!(cells(&lines, "B.no"), ["3", "3", "3", "3"]);
    assert_eq!(cells(&lines, "B.bo"), ["True", "True", "True", "True"]);
    // --digits shapes the Reals only: the time column with 17 digits.
    assert_eq!(cells(&lines, "time")[1], "0.10000000000000001");
}

#[test]
fn a_string_connection_between_components_is_refused_by_name() {
    for isolate in [&[][..], &["--isolate"][..]] {
        let system = mixed_system_with(&connection("A", "label", "B", "tag"));
        let (output, _) = run_system(&system, "jacobi", isolate);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains("String connection A.label -> B.tag is not supported")
                && stderr.contains("values pass between components as numbers"),
            "{isolate:?}: {stderr}"
        );
    }
}
