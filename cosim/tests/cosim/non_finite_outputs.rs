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

#[test]
fn an_ilc_plant_that_does_not_write_its_outputs_fails_the_first_trial() {
    // The Stub arm whose fmi2GetReal returns fmi2OK without writing: in process it read as
    // the zeros of the master's buffer (a trial "learned" from a plant at rest, exit 0),
    // isolated as whatever the worker's buffer held.
    for isolate in [false, true] {
        let dir = tempfile::tempdir().unwrap();
        crate::isolate_ilc::stub_arm(dir.path(), &["-DSTUB_GETREAL_NO_WRITE"]);
        let extra: &[&str] = if isolate { &["--isolate"] } else { &[] };
        let (output, _) = crate::isolate_ilc::ilc_on_stub(dir.path(), extra);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "isolate {isolate}: {stderr}");
        assert!(
            stderr.contains(
                "error: non-finite plant output q1 = NaN at step 0 (t = 0 s) of trial 1; the \
                 trial is not learned from (NaN is also what the master reads when the FMU \
                 returns fmi2OK from fmi2GetReal without writing the value)"
            ),
            "isolate {isolate}: {stderr}"
        );
        assert!(
            !dir.path().join("out/memory.json").exists(),
            "isolate {isolate}: a memory was saved"
        );
    }
}

#[test]
fn an_infinite_output_of_a_system_component_fails_cosim_run() {
    // A → B, B's x inf from t = 0.06 on: `cosim run` wrote it with exit status 0.
    let dir = tempfile::tempdir().unwrap();
    let system = crate::isolate_run::stub_chain(
        dir.path(),
        &["-DSTUB_X_OUTPUT=(s->data.time > 0.055 ? __builtin_inf() : x)"],
    );
    for extra in [&[][..], &["--isolate"], &["--allow-non-finite"]] {
        let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
            .arg("run")
            .arg(&system)
            .args(["--stop", "0.1", "--step", "0.01", "--out", "out.csv"])
            .args(extra)
            .current_dir(dir.path())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        let written = std::fs::read_to_string(dir.path().join("out.csv")).unwrap();
        assert_eq!(written.lines().count(), 12, "{extra:?}: {written}");
        if extra == ["--allow-non-finite"] {
            assert_eq!(out.status.code(), Some(0), "{stderr}");
            continue;
        }
        assert_eq!(out.status.code(), Some(1), "{extra:?}: {stderr}");
        assert!(
            stderr.contains(
                "error: non-finite output B.x = inf at t = 0.06 (5 non-finite values in all); \
                 the results are written, --allow-non-finite accepts them"
            ),
            "{extra:?}: {stderr}"
        );
    }
}
