//! `cosim ilc --isolate`: the plant instance runs in a child process. Its trials equal the
//! in-process run's bit for bit; a crash or exit of the plant in trial 2 keeps trial 1's
//! results and fails the run naming the function and the signal or exit status; a plant
//! that hangs is ended by `--call-timeout`, leaving no process and no unpacked FMU.

use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

use crate::cosim_cli::interrupt_group_when;

use test_support::stub::{compile_stub, stub_arm_description, stub_fmu_with};

/// A 0.3 s two-joint reference (30 steps of 0.01 s).
const TRAJECTORY: &str = "time,q1,q2\n0,0,0\n0.1,0.05,-0.02\n0.2,0.15,-0.05\n0.3,0.2,-0.1\n";

/// The Stub arm FMU compiled with `defines`, and the trajectory, in `dir`.
pub(crate) fn stub_arm(dir: &Path, defines: &[&str]) -> PathBuf {
    std::fs::write(dir.join("traj.csv"), TRAJECTORY).unwrap();
    let library = compile_stub(defines);
    stub_fmu_with(dir, "Arm.fmu", &stub_arm_description(), &library)
}

/// `cosim ilc` on the Stub arm of `dir` into `dir/out` with `extra`, its TMPDIR
/// `dir/tmp`, ended by the test (and failed) if it runs longer than a minute.
pub(crate) fn ilc_on_stub(dir: &Path, extra: &[&str]) -> (Output, Duration) {
    ilc_on_stub_into(dir, "out", "tmp", extra)
}

/// [`ilc_on_stub`] into `dir/out` with TMPDIR `dir/tmp`; `--out` is given as an absolute
/// path, so that the workers' command lines name `dir`.
fn ilc_on_stub_into(dir: &Path, out: &str, tmp: &str, extra: &[&str]) -> (Output, Duration) {
    let tmp = dir.join(tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let mut command = Command::new(env!("CARGO_BIN_EXE_cosim"));
    command
        .args(["ilc", "--fmu", "Arm.fmu", "--friction", "normal"])
        .args([
            "--trajectory",
            "traj.csv",
            "--step",
            "0.01",
            "--trials",
            "3",
        ])
        .arg("--out")
        .arg(dir.join(out))
        .args(extra)
        .current_dir(dir)
        .env("TMPDIR", &tmp);
    crate::cosim_cli::within(Duration::from_secs(60), &mut command)
}

/// The trial numbers of `dir/out/summary.csv`.
fn summary_trials(dir: &Path) -> Vec<u64> {
    let text = std::fs::read_to_string(dir.join("out/summary.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|line| line.split(',').next().unwrap().parse().unwrap())
        .collect()
}

/// The worker processes (of a plant or of a model) whose command line mentions `needle`.
pub(crate) fn processes_mentioning(needle: &str) -> Vec<String> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        if let Ok(cmdline) = std::fs::read(entry.path().join("cmdline")) {
            let cmdline = String::from_utf8_lossy(&cmdline).replace('\0', " ");
            let worker = cmdline.contains("__fmu-worker") || cmdline.contains("__model-worker");
            if cmdline.contains(needle) && worker {
                found.push(format!(
                    "{}: {cmdline}",
                    entry.file_name().to_string_lossy()
                ));
            }
        }
    }
    found
}

/// Asserts that trial 1 was kept (its row and a memory of 1 trial), that nothing is left
/// in the run's TMPDIR and that no worker of `dir` runs.
pub(crate) fn assert_trial_1_kept_and_cleaned_up(dir: &Path, stderr: &str) {
    assert_eq!(summary_trials(dir), [1], "{stderr}");
    let memory = std::fs::read_to_string(dir.join("out/memory.json")).unwrap();
    assert!(
        memory.contains("\"trials\": 1") || memory.contains("\"trials\":1"),
        "{memory}"
    );
    let left: Vec<_> = std::fs::read_dir(dir.join("tmp")).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
    let workers = processes_mentioning(&dir.display().to_string());
    assert!(workers.is_empty(), "workers left: {workers:?}");
}

#[test]
fn an_isolated_ilc_run_equals_the_in_process_run_bit_for_bit() {
    let Some(fmu) = test_support::two_link_arm(module_path!()) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let run = |out: &str, extra: &[&str]| {
        let output = Command::new(env!("CARGO_BIN_EXE_cosim"))
            .arg("ilc")
            .arg("--fmu")
            .arg(&fmu)
            .args(["--trials", "3", "--out", out])
            .args(extra)
            .current_dir(dir.path())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        assert_eq!(output.status.code(), Some(0), "{stderr}");
        let read = |file: &str| std::fs::read(dir.path().join(out).join(file)).unwrap();
        (
            read("summary.csv"),
            read("memory.json"),
            read("trials/trial_0003.csv"),
        )
    };
    let in_process = run("in", &[]);
    let isolated = run("iso", &["--isolate", "--call-timeout", "30"]);
    let summary = String::from_utf8_lossy(&in_process.0).into_owned();
    assert_eq!(summary.lines().count(), 4, "{summary}");
    assert_eq!(isolated.0, in_process.0, "summary.csv differs");
    assert_eq!(isolated.1, in_process.1, "memory.json differs");
    assert_eq!(isolated.2, in_process.2, "trial 3's samples differ");
    // The learning works through the worker too: trial 3's error is below trial 1's.
    let error_l1 = |line: &str| line.split(',').nth(1).unwrap().parse::<f64>().unwrap();
    let rows: Vec<&str> = summary.lines().skip(1).collect();
    assert!(error_l1(rows[2]) < error_l1(rows[0]), "{summary}");
}

#[test]
fn an_isolated_ilc_run_takes_its_trajectory_from_a_pipe_as_in_process_from_the_file() {
    let Some(fmu) = test_support::two_link_arm(module_path!()) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    // The paper's q_d over 0.25 s, which starts away from rest (q_d(0) = (-1, 1)): the
    // plant's initial state comes from it.
    let file = crate::cosim_cli::short_trajectory(dir.path());
    let trajectory = std::fs::read_to_string(&file).unwrap();
    let ilc = |out: &str, from: &Path, extra: &[&str]| {
        let mut command = Command::new(env!("CARGO_BIN_EXE_cosim"));
        command
            .arg("ilc")
            .arg("--fmu")
            .arg(&fmu)
            .args(["--trials", "3", "--out", out, "--trajectory"])
            .arg(from)
            .args(extra)
            .current_dir(dir.path());
        command
    };
    let files = |out: &str, output: Output| {
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        assert_eq!(output.status.code(), Some(0), "{stderr}");
        let read = |file: &str| std::fs::read(dir.path().join(out).join(file)).unwrap();
        (read("summary.csv"), read("memory.json"))
    };
    // With the paper's law only the plant's worker needs the trajectory; norm-optimal ILC's
    // model worker too (its G is about the same trajectory).
    for law in ["pd", "norm-optimal"] {
        let (in_dir, iso_dir) = (format!("in-{law}"), format!("iso-{law}"));
        let in_process = files(
            &in_dir,
            ilc(&in_dir, &file, &["--law", law]).output().unwrap(),
        );
        // The master reads the pipe once and passes it to its workers (before, the plant's
        // worker read /dev/stdin again, its /dev/null: `trajectory CSV /dev/stdin, line 1:
        // missing column `time``).
        let isolated = files(
            &iso_dir,
            crate::cosim_cli::with_piped_stdin(
                &mut ilc(
                    &iso_dir,
                    Path::new("/dev/stdin"),
                    &["--law", law, "--isolate", "--call-timeout", "30"],
                ),
                &trajectory,
            ),
        );
        assert_eq!(isolated.0, in_process.0, "{law}: summary.csv differs");
        assert_eq!(isolated.1, in_process.1, "{law}: memory.json differs");
        let memory = String::from_utf8(isolated.1).unwrap();
        assert!(
            memory.contains("csv: 2 joints, 26 rows, T = 0.25 s"),
            "{law}: {memory}"
        );
    }
}

/// `cosim ilc --isolate extra` on the Stub arm compiled with `switch` from trial 2 on:
/// asserts exit status 1, an error of trial 2 naming the FMU, and trial 1 kept with nothing
/// left behind; returns stderr and how long the run took.
fn failing_in_trial_2(switch: &str, extra: &[&str]) -> (String, Duration) {
    let dir = tempfile::tempdir().unwrap();
    stub_arm(dir.path(), &[switch, "-DSTUB_FROM_RUN=2"]);
    let args: Vec<&str> = ["--isolate"].iter().chain(extra).copied().collect();
    let (output, elapsed) = ilc_on_stub(dir.path(), &args);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("of trial 2") && stderr.contains("Arm.fmu"),
        "{stderr}"
    );
    assert_trial_1_kept_and_cleaned_up(dir.path(), &stderr);
    (stderr, elapsed)
}

#[test]
fn a_segfault_in_trial_2_keeps_trial_1_and_names_the_function_and_signal() {
    // In process the crash takes cosim down (the signal is cosim's own) and leaves the
    // unpacked FMU behind.
    let dir = tempfile::tempdir().unwrap();
    stub_arm(
        dir.path(),
        &["-DSTUB_CRASH_IN_DOSTEP=0.105", "-DSTUB_FROM_RUN=2"],
    );
    let (output, _) = ilc_on_stub_into(dir.path(), "out", "tmp", &[]);
    assert_eq!(
        output.status.signal(),
        Some(11),
        "cosim died by the FMU's SIGSEGV"
    );
    let left = std::fs::read_dir(dir.path().join("tmp")).unwrap().count();
    assert_eq!(left, 1, "the unpacked FMU of the crashed cosim");
    let (stderr, _) = failing_in_trial_2("-DSTUB_CRASH_IN_DOSTEP=0.105", &[]);
    assert!(
        stderr.contains("died in fmi2DoStep (t = 0.1)")
            && stderr.contains("killed by signal 11 (SIGSEGV)"),
        "{stderr}"
    );
}

#[test]
fn an_exit_in_trial_2_keeps_trial_1_and_names_the_function_and_status() {
    let (stderr, _) = failing_in_trial_2("-DSTUB_EXIT_IN_DOSTEP=0.105", &[]);
    // The importer's at-exit hook in the worker turns the FMU's exit(0) into status 70.
    assert!(
        stderr.contains("died in fmi2DoStep (t = 0.1)") && stderr.contains("exit status 70"),
        "{stderr}"
    );
}

#[test]
fn a_hang_in_trial_2_is_ended_by_the_call_timeout() {
    let (stderr, elapsed) =
        failing_in_trial_2("-DSTUB_HANG_IN_DOSTEP=0.105", &["--call-timeout", "1"]);
    assert!(
        stderr.contains("Arm.fmu: fmi2DoStep (t = 0.1) exceeded --call-timeout 1 s"),
        "{stderr}"
    );
    // The run waited for the timeout, and not much longer (trial 1 takes milliseconds).
    assert!(
        elapsed >= Duration::from_secs(1) && elapsed < Duration::from_secs(20),
        "{elapsed:?}"
    );
}

#[test]
fn the_stub_arm_runs_all_trials_when_it_misbehaves_in_none() {
    // The switch acts from run 4 on, which 3 trials never reach: the failures above come
    // from the switches, not from the arm or the worker.
    let dir = tempfile::tempdir().unwrap();
    stub_arm(
        dir.path(),
        &["-DSTUB_CRASH_IN_DOSTEP=0.105", "-DSTUB_FROM_RUN=4"],
    );
    let (output, _) = ilc_on_stub(dir.path(), &["--isolate", "--call-timeout", "5"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    assert_eq!(summary_trials(dir.path()), [1, 2, 3]);
    let left: Vec<_> = std::fs::read_dir(dir.path().join("tmp")).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
}

#[test]
fn ctrl_c_to_the_process_group_stops_an_isolated_run_after_its_trial() {
    let Some(fmu) = test_support::two_link_arm(module_path!()) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let (out, tmp) = (dir.path().join("out"), dir.path().join("tmp"));
    std::fs::create_dir(&tmp).unwrap();
    // As a terminal's Ctrl-C does, the signal goes to cosim's whole process group; the
    // worker, in a group of its own, does not get it, and the trial in progress completes.
    let rows = |dir: &Path| {
        std::fs::read_to_string(dir.join("summary.csv"))
            .map_or(0, |s| s.lines().count().saturating_sub(1))
    };
    let output = interrupt_group_when(
        Command::new(env!("CARGO_BIN_EXE_cosim"))
            .args(["ilc", "--trials", "2000", "--isolate", "--fmu"])
            .arg(&fmu)
            .arg("--out")
            .arg(&out)
            .env("TMPDIR", &tmp)
            .stdout(std::process::Stdio::null()),
        || rows(&out) >= 3,
        Duration::from_secs(120),
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    let stopped: usize = stderr
        .split("stopped after trial ")
        .nth(1)
        .and_then(|rest| rest.split(';').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{stderr}"));
    assert!((3..2000).contains(&stopped), "{stderr}");
    assert_eq!(rows(&out), stopped, "{stderr}");
    let memory = std::fs::read_to_string(out.join("memory.json")).unwrap();
    assert!(
        memory.contains(&format!("\"trials\": {stopped}"))
            || memory.contains(&format!("\"trials\":{stopped}")),
        "memory.json is not at trial {stopped}"
    );
    let left: Vec<_> = std::fs::read_dir(&tmp).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
    let workers = processes_mentioning(&out.display().to_string());
    assert!(workers.is_empty(), "workers left: {workers:?}");
}
