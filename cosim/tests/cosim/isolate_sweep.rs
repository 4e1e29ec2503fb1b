//! `cosim sweep --isolate`: each parameter set's plant runs in a child process
//! (`cosim __fmu-worker sweep ARGS --set INDEX`). The sweep's files equal the in-process sweep's byte
//! for byte, a set the plant refuses included; a set whose FMU crashes fails that set alone,
//! with the function and the signal in sweep.csv, while the others complete as in process.

use crate::isolate_ilc::processes_mentioning;

use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Command, Output};
use std::time::Duration;

use test_support::stub::{compile_stub, stub_arm_description, stub_fmu_with, stub_library};

/// `cosim sweep --fmu FMU --out OUT extra` in `dir` with TMPDIR `dir/tmp`, ended by the test
/// (and failed) if it runs longer than a minute.
fn sweep(fmu: &Path, dir: &Path, out: &str, extra: &[&str]) -> Output {
    let tmp = dir.join("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    let mut command = Command::new(env!("CARGO_BIN_EXE_cosim"));
    command
        .arg("sweep")
        .arg("--fmu")
        .arg(fmu)
        .args(["--out", out])
        .args(extra)
        .current_dir(dir)
        .env("TMPDIR", &tmp);
    crate::cosim_cli::within(Duration::from_secs(60), &mut command).0
}

/// Asserts exit status 0 and returns `dir/out/sweep.csv` and `sweep.json`.
fn files(dir: &Path, out: &str, output: &Output) -> (String, String) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    let read = |file: &str| std::fs::read_to_string(dir.join(out).join(file)).unwrap();
    (read("sweep.csv"), read("sweep.json"))
}

/// The sweep of several Stub-arm tests: 2 trials of 10 ms steps, sets dq2_0 = 0, 0.5.
const TWO_STUB_SETS: [&str; 8] = [
    "--friction",
    "normal",
    "--step",
    "0.01",
    "--trials",
    "2",
    "--param",
    "dq2_0=0,0.5",
];

/// The Stub arm (q'' = tau) compiled with `defines`, as `dir/Arm.fmu`.
fn stub_arm(dir: &Path, defines: &[&str]) -> std::path::PathBuf {
    stub_fmu_with(
        dir,
        "Arm.fmu",
        &stub_arm_description(),
        &compile_stub(defines),
    )
}

/// Asserts that the sweep died by a SIGSEGV (its FMU's, in its own process).
fn assert_killed_by_segv(output: &Output) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(
        output.status.signal(),
        Some(11),
        "not killed by SIGSEGV: {stderr}"
    );
}

/// The cell of a sweep.csv's data row `row` in `column` (read as CSV: a failure's text may
/// hold commas and quotes).
fn cell(csv: &str, row: usize, column: &str) -> String {
    let mut reader = csv::Reader::from_reader(csv.as_bytes());
    let j = reader
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == column)
        .unwrap();
    let record = reader.records().nth(row).unwrap().unwrap();
    record[j].to_owned()
}

/// Runs the sweep `args` on `fmu` in process and with `--isolate --call-timeout 30`, asserts
/// that both write the same sweep.csv and sweep.json, and returns the isolated ones.
fn isolated_equals_in_process(fmu: &Path, dir: &Path, args: &[&str]) -> (String, String) {
    let in_process = files(dir, "in", &sweep(fmu, dir, "in", args));
    let isolated: Vec<&str> = args
        .iter()
        .copied()
        .chain(["--isolate", "--call-timeout", "30"])
        .collect();
    let iso = files(dir, "iso", &sweep(fmu, dir, "iso", &isolated));
    assert_eq!(iso.0, in_process.0, "sweep.csv differs");
    assert_eq!(iso.1, in_process.1, "sweep.json differs");
    iso
}

#[test]
fn an_isolated_sweep_equals_the_in_process_sweep() {
    let Some(fmu) = test_support::two_link_arm(module_path!()) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    // m1 = -1 is refused by the plant at initialization: a failed set, recorded alike.
    let args = ["--param", "m1=-1,5,6", "--trials", "3", "--jobs", "2"];
    let iso = isolated_equals_in_process(&fmu, dir.path(), &args);
    let refused = cell(&iso.0, 0, "failure");
    assert!(
        refused.contains("instance 'set0'") && refused.contains("m1 = -1: must be positive"),
        "{}",
        iso.0
    );
    for row in 1..3 {
        assert_eq!(cell(&iso.0, row, "failure"), "", "{}", iso.0);
        // The learning works through the workers: error_l1 falls over the 3 trials.
        let first: f64 = cell(&iso.0, row, "error_l1_trial1").parse().unwrap();
        let last: f64 = cell(&iso.0, row, "error_l1_final").parse().unwrap();
        assert!(last < first, "{}", iso.0);
    }
    let left: Vec<_> = std::fs::read_dir(dir.path().join("tmp")).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
}

/// The sweep of the sets dq2_0 = 0, 0.5 (`args`, `--jobs 2`) on the Stub arm compiled with
/// `defines`, which segfaults in set 1 only: asserts that in process the crash takes the
/// whole sweep down, and that isolated, set 0 completes with what the in-process sweep of
/// set 0 alone computes, leaving no worker and nothing in TMPDIR. Returns the isolated
/// sweep.csv.
fn sweep_crashing_in_set_1(defines: &[&str], args: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let library = compile_stub(defines);
    let fmu = stub_fmu_with(dir.path(), "Arm.fmu", &stub_arm_description(), &library);
    let both: Vec<&str> = args
        .iter()
        .copied()
        .chain(["--param", "dq2_0=0,0.5", "--jobs", "2"])
        .collect();
    assert_killed_by_segv(&sweep(&fmu, dir.path(), "in", &both));
    for entry in std::fs::read_dir(dir.path().join("tmp")).unwrap() {
        std::fs::remove_dir_all(entry.unwrap().path()).unwrap();
    }
    let isolated: Vec<&str> = both.iter().copied().chain(["--isolate"]).collect();
    let (csv, _) = files(
        dir.path(),
        "iso",
        &sweep(&fmu, dir.path(), "iso", &isolated),
    );
    let alone: Vec<&str> = args.iter().copied().chain(["--param", "dq2_0=0"]).collect();
    let (reference, _) = files(
        dir.path(),
        "alone",
        &sweep(&fmu, dir.path(), "alone", &alone),
    );
    assert_eq!(csv.lines().nth(1), reference.lines().nth(1), "{csv}");
    assert_eq!(cell(&csv, 0, "failure"), "");
    let left: Vec<_> = std::fs::read_dir(dir.path().join("tmp")).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
    let workers = processes_mentioning(&dir.path().display().to_string());
    assert!(workers.is_empty(), "workers left: {workers:?}");
    csv
}

#[test]
fn a_set_whose_fmu_crashes_fails_alone() {
    // The Stub arm (q'' = tau) that segfaults in fmi2DoStep past t = 0.1, but only in the
    // instance whose dq2_0 is 0.5: the second of the sets.
    let csv = sweep_crashing_in_set_1(
        &["-DSTUB_CRASH_IN_DOSTEP=0.105", "-DSTUB_ONLY_IF_DQ2_0=0.5"],
        &["--friction", "normal", "--step", "0.01", "--trials", "2"],
    );
    let failure = cell(&csv, 1, "failure");
    assert!(
        failure.contains("of trial 1")
            && failure.contains("Arm.fmu died in fmi2DoStep (t = 0.1)")
            && failure.contains("killed by signal 11 (SIGSEGV)"),
        "{csv}"
    );
    assert_eq!(cell(&csv, 1, "error_l1_final"), "", "{csv}");
}

#[test]
fn a_set_whose_fmu_hangs_is_ended_by_the_call_timeout() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = stub_arm(
        dir.path(),
        &["-DSTUB_HANG_IN_DOSTEP=0.105", "-DSTUB_ONLY_IF_DQ2_0=0.5"],
    );
    let args = [
        "--friction",
        "normal",
        "--step",
        "0.01",
        "--trials",
        "2",
        "--param",
        "dq2_0=0,0.5,1",
        "--jobs",
        "2",
        "--isolate",
        "--call-timeout",
        "1",
    ];
    let started = std::time::Instant::now();
    let (csv, _) = files(dir.path(), "out", &sweep(&fmu, dir.path(), "out", &args));
    let elapsed = started.elapsed();
    assert!(
        cell(&csv, 1, "failure")
            .contains("Arm.fmu: fmi2DoStep (t = 0.1) exceeded --call-timeout 1 s"),
        "{csv}"
    );
    for row in [0, 2] {
        assert_eq!(cell(&csv, row, "failure"), "", "{csv}");
    }
    // The hung set took its timeout, the others milliseconds.
    assert!(
        elapsed >= Duration::from_secs(1) && elapsed < Duration::from_secs(20),
        "{elapsed:?}"
    );
    let left: Vec<_> = std::fs::read_dir(dir.path().join("tmp")).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
    let workers = processes_mentioning(&dir.path().display().to_string());
    assert!(workers.is_empty(), "workers left: {workers:?}");
}

#[test]
fn an_isolated_norm_optimal_sweep_equals_the_in_process_sweep() {
    let Some(fmu) = test_support::two_link_arm(module_path!()) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    // 5 ms steps: each set's G is 400 × 400, built after trials 1 and 2.
    let args = [
        "--law",
        "norm-optimal",
        "--step",
        "0.005",
        "--param",
        "m1=5,6",
        "--trials",
        "3",
        "--jobs",
        "2",
    ];
    let iso = isolated_equals_in_process(&fmu, dir.path(), &args);
    for row in 0..2 {
        assert_eq!(cell(&iso.0, row, "failure"), "", "{}", iso.0);
        // The model's G is used: norm-optimal ILC cuts the error by orders of magnitude in
        // 3 trials, which the paper's PD law does not come near.
        let first: f64 = cell(&iso.0, row, "error_l1_trial1").parse().unwrap();
        let last: f64 = cell(&iso.0, row, "error_l1_final").parse().unwrap();
        assert!(last < 1e-2 * first, "{}", iso.0);
    }
    let left: Vec<_> = std::fs::read_dir(dir.path().join("tmp")).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
}

#[test]
fn a_set_whose_model_crashes_fails_alone() {
    // The Stub arm that segfaults in fmi2DoStep past t = 0.1 from the second instance its
    // process makes, and only with dq2_0 = 0.5: isolated, that is the model instance of set
    // 1's second linearisation (after trial 2); a plant's worker makes one instance only.
    let csv = sweep_crashing_in_set_1(
        &[
            "-DSTUB_CRASH_IN_DOSTEP=0.105",
            "-DSTUB_FROM_INSTANCE=2",
            "-DSTUB_ONLY_IF_DQ2_0=0.5",
        ],
        &[
            "--law",
            "norm-optimal",
            "--friction",
            "normal",
            "--step",
            "0.01",
            "--trials",
            "3",
        ],
    );
    let failure = cell(&csv, 1, "failure");
    assert!(
        failure.contains("Arm.fmu died in the sensitivity (linearise)")
            && failure.contains("killed by signal 11 (SIGSEGV)"),
        "{csv}"
    );
}

#[test]
fn an_isolated_sweep_loads_no_fmu_library_in_its_own_process() {
    // A library whose constructor segfaults: loading it anywhere kills that process.
    let dir = tempfile::tempdir().unwrap();
    let fmu = stub_arm(dir.path(), &["-DSTUB_CONSTRUCTOR_CRASH"]);
    let args = TWO_STUB_SETS;
    assert_killed_by_segv(&sweep(&fmu, dir.path(), "in", &args));
    for entry in std::fs::read_dir(dir.path().join("tmp")).unwrap() {
        std::fs::remove_dir_all(entry.unwrap().path()).unwrap();
    }
    // Isolated, the sweep's process plans from the model description alone: every set's
    // worker dies in its set-up, and the sweep reports that with the table written.
    let isolated: Vec<&str> = args.iter().copied().chain(["--isolate"]).collect();
    let output = sweep(&fmu, dir.path(), "iso", &isolated);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("error: every set failed (set 0: "),
        "{stderr}"
    );
    let csv = std::fs::read_to_string(dir.path().join("iso/sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    for row in 0..2 {
        let failure = cell(&csv, row, "failure");
        assert!(
            failure.contains("Arm.fmu died in the set-up (opening the FMU")
                && failure.contains("killed by signal 11 (SIGSEGV)"),
            "{csv}"
        );
    }
    let left: Vec<_> = std::fs::read_dir(dir.path().join("tmp")).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
}

#[test]
fn an_in_process_sweep_killed_by_its_fmu_keeps_the_completed_sets_as_partial() {
    // One worker: set 0 (dq2_0 = 0) completes, then set 1's plant segfaults in trial 1.
    let dir = tempfile::tempdir().unwrap();
    let fmu = stub_arm(
        dir.path(),
        &["-DSTUB_CRASH_IN_DOSTEP=0.105", "-DSTUB_ONLY_IF_DQ2_0=0.5"],
    );
    let args = ["--friction", "normal", "--step", "0.01", "--trials", "2"];
    // An earlier sweep's results in the directory: removed when the sets start to run.
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    for file in ["sweep.csv", "sweep.json", "sweep.png"] {
        std::fs::write(out.join(file), "an earlier sweep\n").unwrap();
    }
    let both: Vec<&str> = args
        .iter()
        .copied()
        .chain(["--param", "dq2_0=0,0.5", "--jobs", "1"])
        .collect();
    assert_killed_by_segv(&sweep(&fmu, dir.path(), "out", &both));
    let left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(left, ["sweep.csv.partial"]);
    let partial = std::fs::read_to_string(out.join("sweep.csv.partial")).unwrap();
    // Set 0's row, as the sweep of set 0 alone writes it.
    let alone: Vec<&str> = args.iter().copied().chain(["--param", "dq2_0=0"]).collect();
    let (reference, _) = files(
        dir.path(),
        "alone",
        &sweep(&fmu, dir.path(), "alone", &alone),
    );
    assert!(!dir.path().join("alone/sweep.csv.partial").exists());
    assert_eq!(partial, reference, "header and set 0");
}

#[test]
fn a_set_whose_plant_fails_to_end_keeps_its_results() {
    // Every trial completes, then fmi2Terminate fails: the set is failed, naming it, with
    // its final error and reduction kept (they were blanked as for a set that stopped).
    let dir = tempfile::tempdir().unwrap();
    let fmu = stub_arm(dir.path(), &["-DSTUB_TERMINATE_ERROR"]);
    let args = TWO_STUB_SETS;
    for (out, extra) in [("in", &[][..]), ("iso", &["--isolate"][..])] {
        let all: Vec<&str> = args.iter().chain(extra).copied().collect();
        let output = sweep(&fmu, dir.path(), out, &all);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{out}: {stderr}");
        assert!(
            stderr.contains("error: every set failed (set 0: "),
            "{stderr}"
        );
        let csv = std::fs::read_to_string(dir.path().join(out).join("sweep.csv")).unwrap();
        for row in 0..2 {
            let failure = cell(&csv, row, "failure");
            assert!(
                failure.starts_with("the trials completed, but ending the plant failed: ")
                    && failure.contains("fmi2Terminate"),
                "{out}: {csv}"
            );
            let first: f64 = cell(&csv, row, "error_l1_trial1").parse().unwrap();
            let last: f64 = cell(&csv, row, "error_l1_final").parse().unwrap();
            let reduction: f64 = cell(&csv, row, "reduction").parse().unwrap();
            assert_eq!(reduction, last / first, "{out}: {csv}");
        }
    }
}

#[test]
fn an_isolated_sweep_logs_each_finding_once_as_in_process() {
    // The Stub arm with q1 `calculated` but missing from InitialUnknowns: a warning.
    let dir = tempfile::tempdir().unwrap();
    let description = stub_arm_description().replacen(
        r#"causality="output" variability="continuous" initial="exact"><Real start="0"/>"#,
        r#"causality="output" variability="continuous" initial="calculated"><Real/>"#,
        1,
    );
    let fmu = stub_fmu_with(dir.path(), "Arm.fmu", &description, stub_library());
    let args = [
        "--friction",
        "normal",
        "--step",
        "0.01",
        "--trials",
        "2",
        "--param",
        "dq2_0=0,0.5,1",
    ];
    let mut counts = Vec::new();
    for extra in [
        &[][..],
        &["--isolate"],
        &["--isolate", "--law", "norm-optimal"],
    ] {
        let all: Vec<&str> = args.iter().chain(extra).copied().collect();
        let output = sweep(&fmu, dir.path(), "out", &all);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(0), "{extra:?}: {stderr}");
        let lines = crate::isolate_simulate::finding_lines(&stderr, "initial-unknowns-complete");
        assert!(
            lines
                .iter()
                .all(|l| l.contains("Arm.fmu") && l.contains("variable 'q1'")),
            "{stderr}"
        );
        counts.push(lines.len());
    }
    // Each set's plant worker (and model worker) logged it again: 4 and 7 lines.
    assert_eq!(
        counts,
        [1, 1, 1],
        "in process, isolated, isolated norm-optimal"
    );
}
