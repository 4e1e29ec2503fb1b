//! No silent non-finite results: `cosim simulate` writes NaN/inf outputs but reports the
//! first (variable, time) and exits non-zero unless `--allow-non-finite`; the master's output
//! buffers start as NaN, so an FMU whose fmi2GetReal returns fmi2OK without writing is
//! reported instead of recording zeros.

use std::path::Path;
use std::process::Command;

use test_support::stub::{compile_stub, stub_description, stub_fmu_with};

/// Exit status and stderr of `cosim simulate fmu --stop 0.1 --step 0.01 --out out.csv extra`.
fn simulate(fmu: &Path, dir: &Path, extra: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .arg("simulate")
        .arg(fmu)
        .args(["--stop", "0.1", "--step", "0.01", "--out", "out.csv"])
        .args(extra)
        .current_dir(dir)
        .output()
        .expect("the cosim binary runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn an_infinite_output_is_named_with_its_time_and_fails_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let library = compile_stub(&["-DSTUB_X_OUTPUT=(s->data.time > 0.055 ? __builtin_inf() : x)"]);
    let fmu = stub_fmu_with(dir.path(), "Inf.fmu", &stub_description(), &library);

    let (status, stderr) = simulate(&fmu, dir.path(), &[]);
    assert_eq!(status, Some(1), "{stderr}");
    // Rows at t = 0.06, 0.07, 0.08, 0.09, 0.1 are inf.
    assert!(
        stderr.contains("non-finite output x = inf at t = 0.06 (5 non-finite values in all)"),
        "{stderr}"
    );
    let written = std::fs::read_to_string(dir.path().join("out.csv")).unwrap();
    assert_eq!(
        written.lines().count(),
        12,
        "header and 11 rows kept: {written}"
    );

    let (status, stderr) = simulate(&fmu, dir.path(), &["--allow-non-finite"]);
    assert_eq!(status, Some(0), "{stderr}");
}

#[test]
fn an_fmu_that_returns_ok_without_writing_its_outputs_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let library = compile_stub(&["-DSTUB_GETREAL_NO_WRITE"]);
    let fmu = stub_fmu_with(dir.path(), "Mute.fmu", &stub_description(), &library);
    let (status, stderr) = simulate(&fmu, dir.path(), &[]);
    assert_eq!(status, Some(1), "{stderr}");
    assert!(
        stderr.contains("non-finite output x = NaN at t = 0 (11 non-finite values in all)"),
        "{stderr}"
    );
    assert!(stderr.contains("without writing the value"), "{stderr}");
}
