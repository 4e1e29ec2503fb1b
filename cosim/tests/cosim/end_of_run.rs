//! Nothing lost at the end of `cosim simulate --out FILE`: rows reach `FILE.partial` as they
//! are computed and become `FILE` only when the run completes; a failing fmi2Terminate or a
//! crash in fmi2FreeInstance after a complete run keeps the complete results and exits
//! non-zero; an earlier `FILE` never passes for a failed run's; an FMU calling exit() inside
//! fmi2DoStep is reported with a non-zero status; the unpacked copy of an FMU that crashed
//! the process is removed by the next run.

use std::path::Path;
use std::process::Command;

use test_support::stub::{compile_stub, stub_description, stub_fmu_with, stub_library};

/// Exit status and stderr of `cosim simulate fmu --stop 0.1 --step 0.01 --out out.csv` in `dir`,
/// with `dir/tmp` as the temporary directory.
fn simulate(fmu: &Path, dir: &Path) -> (Option<i32>, String) {
    std::fs::create_dir_all(dir.join("tmp")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .env("TMPDIR", dir.join("tmp"))
        .arg("simulate")
        .arg(fmu)
        .args(["--stop", "0.1", "--step", "0.01", "--out", "out.csv"])
        .current_dir(dir)
        .output()
        .expect("the cosim binary runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The times of the rows of a results CSV.
fn times(csv: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("\"time\",\"x\""), "{text}");
    lines
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect()
}

/// t = 0, 0.01, …, 0.1 (within rounding).
fn assert_complete(csv: &Path) {
    let t = times(csv);
    assert_eq!(t.len(), 11, "{t:?}");
    assert!((t[10] - 0.1).abs() < 1e-12, "{t:?}");
}

#[test]
fn a_complete_run_renames_the_partial_file() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = stub_fmu_with(dir.path(), "Stub.fmu", &stub_description(), stub_library());
    let (status, stderr) = simulate(&fmu, dir.path());
    assert_eq!(status, Some(0), "{stderr}");
    assert_complete(&dir.path().join("out.csv"));
    assert!(!dir.path().join("out.csv.partial").exists());
}

#[test]
fn a_failing_terminate_keeps_the_complete_results_and_fails_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let library = compile_stub(&["-DSTUB_TERMINATE_ERROR"]);
    let fmu = stub_fmu_with(dir.path(), "Term.fmu", &stub_description(), &library);
    let (status, stderr) = simulate(&fmu, dir.path());
    assert_eq!(status, Some(1), "{stderr}");
    assert!(
        stderr.contains("the simulation completed and its results are in out.csv")
            && stderr.contains("fmi2Terminate failed with fmi2Error")
            && stderr.contains("terminate fails on purpose"),
        "{stderr}"
    );
    assert_complete(&dir.path().join("out.csv"));
}

#[test]
fn a_crash_in_free_instance_keeps_the_complete_results() {
    let dir = tempfile::tempdir().unwrap();
    let library = compile_stub(&["-DSTUB_FREE_ABORT"]);
    let fmu = stub_fmu_with(dir.path(), "Free.fmu", &stub_description(), &library);
    let (status, stderr) = simulate(&fmu, dir.path());
    assert_ne!(status, Some(0), "an abort is no success: {stderr}");
    assert_complete(&dir.path().join("out.csv"));
}

#[test]
fn exit_inside_do_step_is_reported_and_keeps_the_rows_as_partial() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("out.csv"), "\"time\",\"x\"\n0,42\n").unwrap();
    let library = compile_stub(&["-DSTUB_EXIT_IN_DOSTEP=0.055"]);
    let fmu = stub_fmu_with(dir.path(), "Exit.fmu", &stub_description(), &library);
    let (status, stderr) = simulate(&fmu, dir.path());
    assert_eq!(status, Some(fmi_import::EXIT_IN_FMI_CALL), "{stderr}");
    assert!(
        stderr.contains("the FMU ended the process (exit) inside fmi2DoStep"),
        "{stderr}"
    );
    assert!(
        !dir.path().join("out.csv").exists(),
        "the earlier out.csv is not presented as this run's"
    );
    // Rows of t = 0 … 0.05 were on disk before the step to 0.06 exited.
    assert_eq!(times(&dir.path().join("out.csv.partial")).len(), 6);
}

#[test]
fn an_earlier_result_is_removed_when_the_run_fails_early() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("out.csv"), "\"time\",\"x\"\n0,42\n").unwrap();
    let full = stub_library();
    let fmu = stub_fmu_with(
        dir.path(),
        "Cut.fmu",
        &stub_description(),
        &full[..full.len() / 2],
    );
    let (status, stderr) = simulate(&fmu, dir.path());
    assert_eq!(status, Some(1), "{stderr}");
    assert!(!dir.path().join("out.csv").exists());
}

/// The unpacked FMUs in `dir/tmp`.
fn unpacked(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir.join("tmp"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.starts_with("ilcosim-fmu-"))
        .collect()
}

#[test]
fn the_copy_a_crash_left_is_removed_by_the_next_run() {
    let dir = tempfile::tempdir().unwrap();
    let library = compile_stub(&["-DSTUB_CRASH_IN_DOSTEP=0.055"]);
    let crash = stub_fmu_with(dir.path(), "Crash.fmu", &stub_description(), &library);
    let (status, stderr) = simulate(&crash, dir.path());
    assert_eq!(status, None, "a segfault kills cosim in process: {stderr}");
    let left = unpacked(dir.path());
    assert_eq!(
        left.len(),
        1,
        "the crash leaves its unpacked copy: {left:?}"
    );

    let good = stub_fmu_with(dir.path(), "Good.fmu", &stub_description(), stub_library());
    let (status, stderr) = simulate(&good, dir.path());
    assert_eq!(status, Some(0), "{stderr}");
    assert_complete(&dir.path().join("out.csv"));
    assert_eq!(unpacked(dir.path()), Vec::<String>::new(), "{stderr}");
}
