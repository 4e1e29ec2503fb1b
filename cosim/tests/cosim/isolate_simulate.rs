//! `cosim simulate --isolate`: the FMU instance runs in a child process (`cosim
//! __fmu-worker`); its results equal the in-process run's, and a crash of the FMU is an
//! error naming the FMU, the function and the signal, and a hang one that --call-timeout
//! ends, with the rows computed so far kept.

use std::path::Path;
use std::process::Command;

use test_support::stub::{compile_stub, stub_description, stub_fmu_with, stub_library};

/// Exit status and stderr of `cosim simulate fmu --stop 0.1 --step 0.01 --out OUT extra`
/// in `dir`, with TMPDIR `dir/tmp`.
fn simulate(fmu: &Path, dir: &Path, out: &str, extra: &[&str]) -> (Option<i32>, String) {
    std::fs::create_dir_all(dir.join("tmp")).unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .env("TMPDIR", dir.join("tmp"))
        .arg("simulate")
        .arg(fmu)
        .args(["--stop", "0.1", "--step", "0.01", "--out", out])
        .args(extra)
        .current_dir(dir)
        .output()
        .expect("the cosim binary runs");
    (
        run.status.code(),
        String::from_utf8_lossy(&run.stderr).into_owned(),
    )
}

#[test]
fn an_isolated_run_writes_what_the_in_process_run_writes() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = stub_fmu_with(dir.path(), "Stub.fmu", &stub_description(), stub_library());
    // x' = k u with u = 2 from the input file and k = 3: x(t) = 6 t.
    std::fs::write(dir.path().join("u.csv"), "time,u\n0,2\n1,2\n").unwrap();
    let args = ["--input", "u.csv", "--param", "k=3"];
    let (status, stderr) = simulate(&fmu, dir.path(), "in.csv", &args);
    assert_eq!(status, Some(0), "{stderr}");
    let isolated: Vec<&str> = args.iter().copied().chain(["--isolate"]).collect();
    let (status, stderr) = simulate(&fmu, dir.path(), "iso.csv", &isolated);
    assert_eq!(status, Some(0), "{stderr}");
    let read = |name: &str| std::fs::read_to_string(dir.path().join(name)).unwrap();
    assert_eq!(read("iso.csv"), read("in.csv"));
    let last: f64 = read("iso.csv")
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert!((last - 0.6).abs() < 1e-12, "x(0.1) = {last}");
}

#[test]
fn a_segfault_in_an_isolated_fmu_is_named_and_the_rows_are_kept() {
    let dir = tempfile::tempdir().unwrap();
    let library = compile_stub(&["-DSTUB_CRASH_IN_DOSTEP=0.055"]);
    let fmu = stub_fmu_with(dir.path(), "Crash.fmu", &stub_description(), &library);
    let (status, stderr) = simulate(&fmu, dir.path(), "out.csv", &["--isolate"]);
    assert_eq!(status, Some(1), "{stderr}");
    assert!(
        stderr.contains("the isolated process of FMU")
            && stderr.contains("Crash.fmu died in fmi2DoStep (t = 0.05")
            && stderr.contains("killed by signal 11 (SIGSEGV)"),
        "{stderr}"
    );
    assert!(
        stderr.contains("the rows computed so far are in out.csv.partial"),
        "{stderr}"
    );
    let partial = std::fs::read_to_string(dir.path().join("out.csv.partial")).unwrap();
    assert_eq!(
        partial.lines().count(),
        7,
        "header and t = 0 … 0.05: {partial}"
    );
    assert!(!dir.path().join("out.csv").exists());
    // The worker's unpacked FMU, which its crash left, went with its TMPDIR.
    let left: Vec<_> = std::fs::read_dir(dir.path().join("tmp")).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
}

#[test]
fn a_hang_in_an_isolated_fmu_is_ended_by_the_call_timeout_keeping_the_rows() {
    let dir = tempfile::tempdir().unwrap();
    let library = compile_stub(&["-DSTUB_HANG_IN_DOSTEP=0.055"]);
    let fmu = stub_fmu_with(dir.path(), "Hang.fmu", &stub_description(), &library);
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let started = std::time::Instant::now();
    let run = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .arg("simulate")
        .arg(&fmu)
        .args(["--stop", "0.1", "--step", "0.01", "--out", "out.csv"])
        .args(["--isolate", "--call-timeout", "0.5"])
        .current_dir(dir.path())
        .env("TMPDIR", &tmp)
        .output()
        .unwrap();
    let elapsed = started.elapsed();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("Hang.fmu: fmi2DoStep (t = 0.05) exceeded --call-timeout 0.5 s")
            && stderr.contains("the rows computed so far are in out.csv.partial"),
        "{stderr}"
    );
    assert!(
        elapsed >= std::time::Duration::from_millis(500)
            && elapsed < std::time::Duration::from_secs(20),
        "{elapsed:?}"
    );
    let partial = std::fs::read_to_string(dir.path().join("out.csv.partial")).unwrap();
    assert_eq!(
        partial.lines().count(),
        7,
        "header and t = 0 … 0.05: {partial}"
    );
    let left: Vec<_> = std::fs::read_dir(&tmp).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
}

#[test]
fn the_call_timeout_needs_isolate() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = stub_fmu_with(dir.path(), "Stub.fmu", &stub_description(), stub_library());
    let (status, stderr) = simulate(&fmu, dir.path(), "out.csv", &["--call-timeout", "1"]);
    assert_eq!(status, Some(2), "{stderr}");
    assert!(stderr.contains("--isolate"), "{stderr}");
}

#[test]
fn an_fmu_error_through_the_worker_reads_as_in_process() {
    // mode=discard: fmi2DoStep returns fmi2Discard for the step past t = 0.5, a failure the
    // worker sends back (numbered) while the master has already queued the next read.
    let dir = tempfile::tempdir().unwrap();
    let fmu = stub_fmu_with(dir.path(), "Stub.fmu", &stub_description(), stub_library());
    let run = |out: &str, extra: &[&str]| {
        let output = Command::new(env!("CARGO_BIN_EXE_cosim"))
            .arg("simulate")
            .arg(&fmu)
            .args(["--param", "mode=discard", "--stop", "1", "--step", "0.1"])
            .args(["--out", out])
            .args(extra)
            .current_dir(dir.path())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        stderr
    };
    let in_process = run("in.csv", &[]);
    let isolated = run("iso.csv", &["--isolate"]);
    let reason = |stderr: &str| {
        let at = stderr
            .find("fmi2DoStep returned fmi2Discard")
            .unwrap_or_else(|| panic!("{stderr}"));
        stderr[at..].trim_end().to_owned()
    };
    assert_eq!(reason(&isolated), reason(&in_process));
    assert!(
        reason(&isolated).contains("rejected (limit 0.5)"),
        "{isolated}"
    );
    let read = |name: &str| std::fs::read_to_string(dir.path().join(name)).unwrap();
    assert_eq!(read("iso.csv.partial"), read("in.csv.partial"));
    assert_eq!(
        read("iso.csv.partial").lines().count(),
        7,
        "header and t = 0 … 0.5"
    );
}

#[test]
fn an_abort_in_free_instance_after_a_complete_isolated_run_keeps_the_results() {
    let dir = tempfile::tempdir().unwrap();
    let library = compile_stub(&["-DSTUB_FREE_ABORT"]);
    let fmu = stub_fmu_with(dir.path(), "Abort.fmu", &stub_description(), &library);
    let (status, stderr) = simulate(&fmu, dir.path(), "out.csv", &["--isolate"]);
    // In process the abort is cosim's own end (H11); isolated it is a reported error.
    assert_eq!(status, Some(1), "{stderr}");
    assert!(
        stderr.contains("the simulation completed and its results are in out.csv")
            && stderr.contains("Abort.fmu died in fmi2FreeInstance (after fmi2Terminate)")
            && stderr.contains("killed by signal 6 (SIGABRT)"),
        "{stderr}"
    );
    let out = std::fs::read_to_string(dir.path().join("out.csv")).unwrap();
    assert_eq!(out.lines().count(), 12, "header and t = 0 … 0.1: {out}");
    let left: Vec<_> = std::fs::read_dir(dir.path().join("tmp")).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
}

#[test]
fn an_fmu_that_ends_its_process_without_at_exit_hooks_is_caught_only_isolated() {
    // _exit(0) inside fmi2DoStep runs no at-exit hook: in process nothing can tell the
    // exit from the FMU's, and cosim ends with status 0 (the importer's hook turns exit(0)
    // into 70, H12). What the run computed is still only in out.csv.partial, so the result
    // is not presented as complete; isolated, the worker's status 0 in mid-call is a death.
    let dir = tempfile::tempdir().unwrap();
    let library = compile_stub(&["-DSTUB_UNDERSCORE_EXIT_IN_DOSTEP=0.055"]);
    let fmu = stub_fmu_with(dir.path(), "Exit.fmu", &stub_description(), &library);
    let (status, stderr) = simulate(&fmu, dir.path(), "out.csv", &[]);
    assert_eq!(status, Some(0), "{stderr}");
    assert!(!dir.path().join("out.csv").exists());
    let partial = std::fs::read_to_string(dir.path().join("out.csv.partial")).unwrap();
    assert_eq!(
        partial.lines().count(),
        7,
        "header and t = 0 … 0.05: {partial}"
    );

    let (status, stderr) = simulate(&fmu, dir.path(), "iso.csv", &["--isolate"]);
    assert_eq!(status, Some(1), "{stderr}");
    assert!(
        stderr.contains("the rows computed so far are in iso.csv.partial")
            && stderr.contains("Exit.fmu died in fmi2DoStep (t = 0.05)")
            && stderr.contains("(exit status 0)"),
        "{stderr}"
    );
    assert!(!dir.path().join("iso.csv").exists());
    let partial = std::fs::read_to_string(dir.path().join("iso.csv.partial")).unwrap();
    assert_eq!(partial.lines().count(), 7, "{partial}");
}

/// `cosim simulate fmu --stop 0.1 --step 0.01 --out OUT --input /dev/stdin extra` in `dir`
/// (TMPDIR `dir/tmp`), its standard input a pipe that carries `csv` once
/// ([`crate::cosim_cli::with_piped_stdin`]). Exit status and stderr.
fn simulate_piped(
    fmu: &Path,
    dir: &Path,
    out: &str,
    csv: &str,
    extra: &[&str],
) -> (Option<i32>, String) {
    std::fs::create_dir_all(dir.join("tmp")).unwrap();
    let output = crate::cosim_cli::with_piped_stdin(
        Command::new(env!("CARGO_BIN_EXE_cosim"))
            .env("TMPDIR", dir.join("tmp"))
            .arg("simulate")
            .arg(fmu)
            .args(["--stop", "0.1", "--step", "0.01", "--out", out])
            .args(["--input", "/dev/stdin"])
            .args(extra)
            .current_dir(dir),
        csv,
    );
    (
        output.status.code(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

#[test]
fn an_isolated_run_takes_its_input_from_a_pipe_as_in_process_from_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = stub_fmu_with(dir.path(), "Stub.fmu", &stub_description(), stub_library());
    // u steps from 1 to 3 at t = 0.05 (the later of two rows at one time applies), x' = 2 u:
    // x(0.1) = 0.05 · 2 + 0.05 · 6 = 0.4.
    let csv = "time,u\n0,1\n0.05,1\n0.05,3\n1,3\n";
    std::fs::write(dir.path().join("u.csv"), csv).unwrap();
    let (status, stderr) = simulate(
        &fmu,
        dir.path(),
        "in.csv",
        &["--input", "u.csv", "--param", "k=2"],
    );
    assert_eq!(status, Some(0), "{stderr}");
    // The master reads the pipe once and passes the text to its worker (before, the worker
    // read /dev/stdin again, its own /dev/null: `the file is empty (no header)`).
    let (status, stderr) = simulate_piped(
        &fmu,
        dir.path(),
        "iso.csv",
        csv,
        &["--param", "k=2", "--isolate"],
    );
    assert_eq!(status, Some(0), "{stderr}");
    let read = |name: &str| std::fs::read_to_string(dir.path().join(name)).unwrap();
    assert_eq!(read("iso.csv"), read("in.csv"));
    let result = read("iso.csv");
    let (t, x) = result.lines().last().unwrap().split_once(',').unwrap();
    let (t, x): (f64, f64) = (t.parse().unwrap(), x.parse().unwrap());
    assert!(
        (t - 0.1).abs() < 1e-12 && (x - 0.4).abs() < 1e-12,
        "{result}"
    );
    // A malformed table is refused by the master, naming the stream, before any worker.
    let (status, stderr) = simulate_piped(
        &fmu,
        dir.path(),
        "bad.csv",
        "time,u\n0,1\n0.1,x\n",
        &["--isolate"],
    );
    assert_eq!(status, Some(1), "{stderr}");
    assert!(stderr.contains("input file /dev/stdin, line 3"), "{stderr}");
    let left: Vec<_> = std::fs::read_dir(dir.path().join("tmp")).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
}

/// The lines of `stderr` that log a model-description finding of rule `rule`.
pub(crate) fn finding_lines<'a>(stderr: &'a str, rule: &str) -> Vec<&'a str> {
    stderr
        .lines()
        .filter(|l| l.starts_with("[WARN ") && l.contains(&format!("[rule {rule},")))
        .collect()
}

#[test]
fn an_isolated_run_logs_each_finding_once_as_in_process() {
    let dir = tempfile::tempdir().unwrap();
    let description = crate::importer_findings::missing_initial_unknown();
    let fmu = stub_fmu_with(dir.path(), "Finding.fmu", &description, stub_library());
    let mut counts = Vec::new();
    for extra in [&[][..], &["--isolate"]] {
        let (status, stderr) = simulate(&fmu, dir.path(), "out.csv", extra);
        assert_eq!(status, Some(0), "{stderr}");
        let lines = finding_lines(&stderr, "initial-unknowns-complete");
        assert!(
            lines
                .iter()
                .all(|l| l.contains("Finding.fmu") && l.contains("variable 'x'")),
            "{stderr}"
        );
        counts.push(lines.len());
    }
    assert_eq!(counts, [1, 1], "in process, isolated");
}
