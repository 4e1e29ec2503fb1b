//! `cosim ilc --law norm-optimal --isolate`: the model instances of the sensitivity run in a
//! child process of their own (`cosim __model-worker ilc …`). The run equals the in-process
//! one bit for bit; a model that crashes, exits or hangs in the linearisation after trial 2
//! fails the run naming the model FMU and the linearisation, keeping trial 1 and leaving no
//! process and nothing in TMPDIR.

use crate::cosim_cli::short_trajectory;
use crate::isolate_ilc::{assert_trial_1_kept_and_cleaned_up, ilc_on_stub, stub_arm};
use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Command, Output};
use std::time::Duration;
use test_support::stub::{compile_stub, stub_arm_description, stub_fmu_with};

#[test]
fn an_isolated_model_gives_the_in_process_run_bit_for_bit() {
    let Some(fmu) = test_support::two_link_arm(module_path!()) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let trajectory = short_trajectory(dir.path());
    std::fs::create_dir(dir.path().join("tmp")).unwrap();
    // 7 trials: G is built after trials 1, 2 and 6 (each 500 × 500, 250 steps of 1 ms).
    let run = |out: &str, extra: &[&str]| {
        let output = Command::new(env!("CARGO_BIN_EXE_cosim"))
            .args(["ilc", "--law", "norm-optimal", "--trials", "7", "--fmu"])
            .arg(&fmu)
            .arg("--trajectory")
            .arg(&trajectory)
            .args(["--out", out])
            .args(extra)
            .current_dir(dir.path())
            .env("TMPDIR", dir.path().join("tmp"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        assert_eq!(output.status.code(), Some(0), "{stderr}");
        let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
        for trial in [1, 2, 6] {
            let built = format!("trial {trial}: G built about this trial in");
            assert!(stdout.contains(&built), "{stdout}");
        }
        let read = |file: &str| std::fs::read(dir.path().join(out).join(file)).unwrap();
        (read("summary.csv"), read("memory.json"))
    };
    let in_process = run("in", &[]);
    let isolated = run("iso", &["--isolate", "--call-timeout", "60"]);
    assert!(isolated.0 == in_process.0, "summary.csv differs");
    assert!(isolated.1 == in_process.1, "memory.json differs");
    // The learning works through the model's process: the error fell by orders of magnitude.
    let summary = String::from_utf8_lossy(&isolated.0).into_owned();
    let l1: Vec<f64> = summary
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(l1.len(), 7, "{summary}");
    assert!(l1[6] < 1e-3 * l1[0], "{l1:?}");
    let left: Vec<_> = std::fs::read_dir(dir.path().join("tmp")).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
}

/// `cosim ilc --law norm-optimal` on the sound Stub arm `Arm.fmu` of a new directory with
/// the model `Model.fmu`, the Stub arm compiled with `switch` in its second instance (the
/// model instance of the linearisation after trial 2, with one worker), and `extra`.
fn with_misbehaving_model(switch: &str, extra: &[&str]) -> (tempfile::TempDir, Output, Duration) {
    let dir = tempfile::tempdir().unwrap();
    stub_arm(dir.path(), &[]);
    let library = compile_stub(&[switch, "-DSTUB_FROM_INSTANCE=2"]);
    // An absolute path: the workers' command lines then name the directory.
    let model = stub_fmu_with(dir.path(), "Model.fmu", &stub_arm_description(), &library);
    let mut args = vec!["--law", "norm-optimal", "--workers", "1", "--model-fmu"];
    args.push(model.to_str().unwrap());
    args.extend(extra);
    let (output, elapsed) = ilc_on_stub(dir.path(), &args);
    (dir, output, elapsed)
}

/// [`with_misbehaving_model`] with `--isolate`: asserts exit status 1, an error naming the
/// model FMU and the linearisation, and trial 1 kept with nothing left behind; returns
/// stderr and how long the run took.
fn failing_linearisation(switch: &str, extra: &[&str]) -> (String, Duration) {
    let args: Vec<&str> = ["--isolate"].iter().chain(extra).copied().collect();
    let (dir, output, elapsed) = with_misbehaving_model(switch, &args);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    let model = dir.path().join("Model.fmu");
    assert!(
        stderr.contains(&format!("FMU {}", model.display()))
            && stderr.contains("the sensitivity (linearise)"),
        "{stderr}"
    );
    assert_trial_1_kept_and_cleaned_up(dir.path(), &stderr);
    (stderr, elapsed)
}

#[test]
fn a_segfault_of_the_model_keeps_trial_1_and_names_the_model_and_signal() {
    // In process the model's crash takes cosim down, with the unpacked plant and model left
    // in TMPDIR; trial 1 was saved before (G is built after trials 1 and 2).
    let (dir, output, _) = with_misbehaving_model("-DSTUB_CRASH_IN_DOSTEP=0.105", &[]);
    assert_eq!(output.status.signal(), Some(11), "cosim died by SIGSEGV");
    let left = std::fs::read_dir(dir.path().join("tmp")).unwrap().count();
    assert_eq!(left, 2, "the unpacked FMUs of the crashed cosim");
    let (stderr, _) = failing_linearisation("-DSTUB_CRASH_IN_DOSTEP=0.105", &[]);
    assert!(
        stderr.contains("died in the sensitivity (linearise) (killed by signal 11 (SIGSEGV))"),
        "{stderr}"
    );
}

#[test]
fn an_exit_of_the_model_keeps_trial_1_and_names_the_status() {
    let (stderr, _) = failing_linearisation("-DSTUB_EXIT_IN_DOSTEP=0.105", &[]);
    // The importer's at-exit hook in the worker turns the FMU's exit(0) into status 70.
    assert!(
        stderr.contains("died in the sensitivity (linearise) (exit status 70)"),
        "{stderr}"
    );
}

#[test]
fn a_hanging_model_is_ended_by_the_call_timeout() {
    let (stderr, elapsed) =
        failing_linearisation("-DSTUB_HANG_IN_DOSTEP=0.105", &["--call-timeout", "1"]);
    assert!(
        stderr.contains(
            "the sensitivity (linearise) exceeded --call-timeout 1 s; its isolated process \
             was killed"
        ),
        "{stderr}"
    );
    // The run waited for the timeout, and not much longer (a trial takes milliseconds).
    assert!(
        elapsed >= Duration::from_secs(1) && elapsed < Duration::from_secs(20),
        "{elapsed:?}"
    );
}

#[test]
fn the_model_switch_acts_only_from_the_second_instance() {
    // The same switch from the third instance on, which the two linearisations of 3 trials
    // (after trials 1 and 2, one instance each) never reach: the failures above come from
    // the second linearisation's instance.
    let dir = tempfile::tempdir().unwrap();
    stub_arm(dir.path(), &[]);
    let library = compile_stub(&["-DSTUB_CRASH_IN_DOSTEP=0.105", "-DSTUB_FROM_INSTANCE=3"]);
    let model = stub_fmu_with(dir.path(), "Model.fmu", &stub_arm_description(), &library);
    let args = ["--law", "norm-optimal", "--workers", "1", "--isolate"];
    let model_args = ["--model-fmu", model.to_str().unwrap()];
    let (output, _) = ilc_on_stub(dir.path(), &[&args[..], &model_args].concat());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    let summary = std::fs::read_to_string(dir.path().join("out/summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 4, "{summary}");
    let memory = std::fs::read_to_string(dir.path().join("out/memory.json")).unwrap();
    assert!(memory.contains("StubArm"), "the model's source: {memory}");
    assert!(Path::new(&dir.path().join("tmp"))
        .read_dir()
        .unwrap()
        .next()
        .is_none());
}
