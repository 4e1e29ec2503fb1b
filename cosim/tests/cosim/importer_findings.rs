//! Model descriptions that break rules of FMI 2.0 (issue 18), built from the Stub FMU
//! (`importer_fixtures/stub_fmu.c`): a rule whose violation leaves a simulation well defined
//! opens the FMU with a finding that names the rule and the variable, `--strict` refuses it,
//! a rule that makes a simulation ambiguous or unsafe refuses it always, and
//! `cosim validate` lists every finding with exit status 1 (0 for a clean FMU).

use crate::cosim_cli::cosim;
use std::path::{Path, PathBuf};

use fmi_import::{validate, Fmu, ImportError, OpenOptions};
use model_description::{Rule, Severity};
use test_support::stub::*;
use test_support::*;

/// The Stub output `x` with initial="calculated" (the stub computes it) but not listed in
/// ModelStructure/InitialUnknowns, as PythonFMU and several modelling tools write it.
pub(crate) fn missing_initial_unknown() -> String {
    stub_description().replace(
        r#"causality="output" variability="continuous" initial="exact"><Real start="0"/>"#,
        r#"causality="output" variability="continuous" initial="calculated"><Real/>"#,
    )
}

/// An alias of the Stub's `x` (Real valueReference 0) declared discrete.
fn alias_of_other_variability() -> String {
    stub_description().replace(
        "  </ModelVariables>",
        r#"    <ScalarVariable name="x_seen" valueReference="0" causality="local" variability="discrete" initial="calculated"><Real/></ScalarVariable>
  </ModelVariables>"#,
    )
}

/// A second variable named `k`.
fn duplicate_name() -> String {
    stub_description().replace(
        "  </ModelVariables>",
        r#"    <ScalarVariable name="k" valueReference="7" causality="local" variability="continuous" initial="calculated"><Real/></ScalarVariable>
  </ModelVariables>"#,
    )
}

fn fmu(dir: &Path, name: &str, description: &str) -> PathBuf {
    stub_fmu_with(dir, name, description, stub_library())
}

fn strict() -> OpenOptions {
    OpenOptions {
        strict: true,
        ..OpenOptions::default()
    }
}

#[test]
fn a_missing_initial_unknown_opens_with_a_finding_and_strict_refuses_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = fmu(dir.path(), "m.fmu", &missing_initial_unknown());
    let opened = Fmu::open(&path).unwrap();
    let findings = opened.findings();
    assert_eq!(findings.len(), 1, "{findings:?}");
    assert_eq!(findings[0].rule, Rule::InitialUnknownsComplete);
    assert_eq!(findings[0].severity(), Severity::Warn);
    assert_mentions(
        &findings[0],
        &[
            "variable 'x' (index 1)",
            "ModelStructure/InitialUnknowns",
            "rule initial-unknowns-complete",
            "FMI 2.0 2.2.8",
        ],
    );
    let error = Fmu::open_with(&path, &strict()).unwrap_err();
    assert!(
        matches!(error, ImportError::ModelDescription { .. }),
        "{error}"
    );
    assert_mentions(&error, &["variable 'x' (index 1)", "InitialUnknowns"]);
}

#[test]
fn aliases_of_different_variability_open_and_share_their_value() {
    let dir = tempfile::tempdir().unwrap();
    let path = fmu(dir.path(), "a.fmu", &alias_of_other_variability());
    let opened = Fmu::open(&path).unwrap();
    let rules: Vec<Rule> = opened.findings().iter().map(|f| f.rule).collect();
    assert_eq!(rules, [Rule::AliasVariability]);
    assert_mentions(
        &opened.findings()[0],
        &["'x_seen' (index 9)", "'x' (index 1)"],
    );
    // The alias reads the value of x: dx/dt = k u with k = 2, u = 0.5 over 4 steps of 0.25.
    let mut instance = opened.instantiate("alias", false).unwrap();
    instance.set_real("k", 2.0).unwrap();
    instance.set_real("u", 0.5).unwrap();
    instance.initialize(0.0, Some(1.0)).unwrap();
    for n in 0..4 {
        instance.do_step(f64::from(n) * 0.25, 0.25, true).unwrap();
    }
    assert_eq!(instance.get_real("x_seen").unwrap(), 1.0);
    assert_eq!(instance.get_real("x").unwrap(), 1.0);
    assert!(Fmu::open_with(&path, &strict()).is_err());
}

#[test]
fn a_duplicate_variable_name_is_refused_even_when_not_strict() {
    let dir = tempfile::tempdir().unwrap();
    let path = fmu(dir.path(), "d.fmu", &duplicate_name());
    let error = Fmu::open(&path).unwrap_err();
    assert_mentions(
        &error,
        &["variable 'k' (index 9)", "already used by variable 3"],
    );
    // validate lists it as the refusing finding and does not try to open the FMU.
    let validation = validate(&path).unwrap();
    assert!(!validation.opens());
    assert!(validation.open_error.is_none());
    assert_eq!(validation.findings.len(), 1);
    assert_eq!(validation.findings[0].rule, Rule::UniqueVariableName);
    assert_eq!(validation.findings[0].severity(), Severity::Refuse);
}

#[test]
fn cosim_validate_lists_every_finding_with_its_exit_status() {
    let dir = tempfile::tempdir().unwrap();
    let clean = fmu(dir.path(), "clean.fmu", &stub_description());
    let (status, stdout, _) = cosim(&["validate", clean.to_str().unwrap()]);
    assert_eq!((status, stdout.trim()), (Some(0), "No problems found."));

    let both = missing_initial_unknown().replace(
        "  </ModelVariables>",
        r#"    <ScalarVariable name="x_seen" valueReference="0" causality="local" variability="discrete" initial="calculated"><Real/></ScalarVariable>
  </ModelVariables>"#,
    );
    let path = fmu(dir.path(), "both.fmu", &both);
    let (status, stdout, _) = cosim(&["validate", path.to_str().unwrap()]);
    assert_eq!(status, Some(1), "{stdout}");
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 3, "{stdout}");
    assert!(
        lines[0].starts_with("warning: variable 'x_seen' (index 9)"),
        "{stdout}"
    );
    assert!(lines[0].contains("rule alias-variability"), "{stdout}");
    assert!(
        lines[1].starts_with("warning: variable 'x' (index 1)"),
        "{stdout}"
    );
    assert!(
        lines[1].contains("rule initial-unknowns-complete"),
        "{stdout}"
    );
    assert!(
        lines[2].contains("2 problems were found: 0 errors"),
        "{stdout}"
    );
    assert!(lines[2].ends_with("cosim simulate runs it"), "{stdout}");

    let duplicate = fmu(dir.path(), "dup.fmu", &duplicate_name());
    let (status, stdout, _) = cosim(&["validate", duplicate.to_str().unwrap()]);
    assert_eq!(status, Some(1));
    assert!(
        stdout.starts_with("error: variable 'k' (index 9)"),
        "{stdout}"
    );
    assert!(stdout.contains("cosim simulate refuses it"), "{stdout}");
}

#[test]
fn cosim_simulate_warns_and_runs_and_strict_refuses() {
    let dir = tempfile::tempdir().unwrap();
    let path = fmu(dir.path(), "m.fmu", &missing_initial_unknown());
    let path = path.to_str().unwrap();
    let input = dir.path().join("u.csv");
    std::fs::write(&input, "time,u\n0,0.5\n1,0.5\n").unwrap();
    let input = input.to_str().unwrap();
    let (status, stdout, stderr) = cosim(&[
        "simulate", path, "--input", input, "--stop", "1", "--step", "0.5",
    ]);
    assert_eq!(status, Some(0), "{stderr}");
    assert!(
        stderr.contains("variable 'x' (index 1)") && stderr.contains("initial-unknowns-complete"),
        "{stderr}"
    );
    // x = k u t with the Stub's k = 1 and u = 0.5: the CSV of the output x.
    assert_eq!(stdout, "\"time\",\"x\"\n0.0,0.0\n0.5,0.25\n1.0,0.5\n");
    let (status, _, stderr) = cosim(&["simulate", path, "--strict"]);
    assert_eq!(status, Some(1));
    assert!(stderr.starts_with("error: cannot open FMU"), "{stderr}");
    assert!(stderr.contains("InitialUnknowns"), "{stderr}");
}
