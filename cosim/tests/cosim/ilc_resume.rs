//! `cosim ilc` interrupted — killed with SIGKILL at an arbitrary instant, or stopped with
//! SIGINT — and resumed with `--memory` ends with exactly the files of an uninterrupted run:
//! the same summary (error_l1 bit for bit, since numbers are written in their exact
//! shortest form), the same memory and the same trial files. A second signal quits at once
//! and still removes the unpacked FMU, as the first does for the other commands. Needs the
//! plant FMU (`ILCOSIM_FMU`); skipped with a printed reason without it.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const TRIALS: &str = "40";

fn fmu() -> Option<PathBuf> {
    test_support::fmu_or_skip(module_path!())
}

/// `cosim ilc` writing to `out`. Its temporary files (the unpacked FMU) go next to `out`, so
/// that the test's directory removes what a killed run leaves.
fn ilc(fmu: &Path, out: &Path, memory: Option<&Path>) -> Command {
    let tmp = out.parent().expect("out is inside the test directory");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_cosim"));
    cmd.env("TMPDIR", tmp)
        .args(["ilc", "--friction", "stribeck", "--trials", TRIALS, "--fmu"])
        .arg(fmu)
        .arg("--out")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    if let Some(m) = memory {
        cmd.arg("--memory").arg(m);
    }
    cmd
}

/// Sends `signal` (a `kill` option such as `-INT`) to `child`.
pub(crate) fn signal(child: &Child, signal: &str) {
    let status = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success(), "kill {signal} failed");
}

/// Completed trials in `dir/summary.csv` (0 if it does not exist yet).
fn summary_rows(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("summary.csv"))
        .map_or(0, |s| s.lines().count().saturating_sub(1))
}

/// Waits until `dir` has at least `rows` summary rows; panics if the child exits first.
fn wait_for_rows(child: &mut Child, dir: &Path, rows: usize) {
    let started = Instant::now();
    while summary_rows(dir) < rows {
        assert!(
            child.try_wait().unwrap().is_none(),
            "cosim ilc ended before trial {rows}"
        );
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no progress in {}",
            dir.display()
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn run_to_end(mut cmd: Command) {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Asserts that the summary, memory and every trial file of `a` and `b` are identical.
fn same_results(a: &Path, b: &Path) {
    for name in ["summary.csv", "memory.json"] {
        let (x, y) = (
            std::fs::read(a.join(name)).unwrap(),
            std::fs::read(b.join(name)).unwrap(),
        );
        assert!(
            x == y,
            "{name} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
    let list = |d: &Path| {
        let mut v: Vec<_> = std::fs::read_dir(d.join("trials"))
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        v.sort();
        v
    };
    let files = list(a);
    assert_eq!(files, list(b));
    for f in files {
        let (x, y) = (
            std::fs::read(a.join("trials").join(&f)).unwrap(),
            std::fs::read(b.join("trials").join(&f)).unwrap(),
        );
        assert!(x == y, "trial file {f:?} differs");
    }
}

#[test]
fn killed_or_interrupted_runs_resume_to_the_uninterrupted_result() {
    let Some(fmu) = fmu() else { return };
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    run_to_end(ilc(&fmu, &whole, None));
    assert_eq!(summary_rows(&whole), 40);

    // SIGKILL at an arbitrary instant during trial 6 or later.
    let killed = dir.path().join("killed");
    let mut child = ilc(&fmu, &killed, None).spawn().unwrap();
    wait_for_rows(&mut child, &killed, 5);
    child.kill().unwrap();
    child.wait().unwrap();
    let rows = summary_rows(&killed);
    assert!(rows < 40, "the run finished before it was killed");
    run_to_end(ilc(&fmu, &killed, Some(&killed.join("memory.json"))));
    same_results(&whole, &killed);

    // SIGINT: stops after the current trial with status 130, everything saved.
    let stopped = dir.path().join("stopped");
    let mut child = ilc(&fmu, &stopped, None).spawn().unwrap();
    wait_for_rows(&mut child, &stopped, 3);
    signal(&child, "-INT");
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("stopped after trial"), "{stderr}");
    let rows = summary_rows(&stopped);
    assert!((3..40).contains(&rows), "{rows} rows after SIGINT");
    let memory = std::fs::read_to_string(stopped.join("memory.json")).unwrap();
    assert!(
        memory.contains(&format!("\"trials\": {rows}")),
        "memory does not have {rows} trials"
    );
    run_to_end(ilc(&fmu, &stopped, Some(&stopped.join("memory.json"))));
    same_results(&whole, &stopped);
}

/// The entries of `dir` that are FMUs unpacked by cosim.
fn unpacked_fmus(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.starts_with("ilcosim-fmu-"))
        .collect()
}

#[test]
fn a_second_signal_quits_at_once_and_leaves_no_unpacked_fmu() {
    let Some(fmu) = fmu() else { return };
    let dir = tempfile::tempdir().unwrap();
    // A second signal during a trial exits at once, skipping the destructors that remove the
    // unpacked FMU. SIGINT then SIGTERM (two distinct signals, which cannot merge while
    // pending), sent back to back; the trials of h = 0.1 ms take several milliseconds, so the
    // second signal comes before the first's trial ends, unless the machine stalls the
    // handler that long: then the run stops after the trial, which also removes the FMU, and
    // the test tries again.
    let mut quit_at_once = 0;
    for attempt in 0..3 {
        let out = dir.path().join(format!("quit{attempt}"));
        let mut cmd = ilc(&fmu, &out, None);
        let mut child = cmd.args(["--step", "1e-4"]).spawn().unwrap();
        wait_for_rows(&mut child, &out, 1);
        signal(&child, "-INT");
        signal(&child, "-TERM");
        let output = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(130), "{stderr}");
        assert_eq!(unpacked_fmus(dir.path()), Vec::<String>::new(), "{stderr}");
        if !stderr.contains("stopped after trial") {
            quit_at_once += 1;
            break;
        }
    }
    assert_eq!(
        quit_at_once, 1,
        "the second signal never came during a trial"
    );
}

#[test]
fn a_signal_ends_simulate_and_sweep_at_once_leaving_no_unpacked_fmu_nor_stale_output() {
    let Some(fmu) = fmu() else { return };
    let dir = tempfile::tempdir().unwrap();
    // Earlier results that the interrupted runs would replace.
    let results = dir.path().join("results");
    std::fs::create_dir(&results).unwrap();
    let earlier = [
        ("out.csv", "an earlier simulation\n"),
        ("sweep.csv", "an earlier sweep\n"),
    ];
    for (name, text) in earlier {
        std::fs::write(results.join(name), text).unwrap();
    }
    // Runs of several seconds (5e6 communication steps; 2 sets of 40 trials of 1e5 steps).
    let out = results.join("out.csv");
    let runs: [(&[&str], &Path, &str); 2] = [
        (&["simulate", "--step", "1e-6", "--stop", "5"], &out, "-INT"),
        (
            &[
                "sweep", "--trials", "40", "--step", "1e-5", "--param", "m1=5,6", "--fmu",
            ],
            &results,
            "-TERM",
        ),
    ];
    for (args, target, kill) in runs {
        let mut child = Command::new(env!("CARGO_BIN_EXE_cosim"))
            .env("TMPDIR", dir.path())
            .args(args)
            .arg(&fmu)
            .arg("--out")
            .arg(target)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let started = Instant::now();
        while unpacked_fmus(dir.path()).is_empty() {
            assert!(
                child.try_wait().unwrap().is_none(),
                "cosim {} ended early",
                args[0]
            );
            assert!(
                started.elapsed() < Duration::from_secs(60),
                "no FMU unpacked"
            );
            std::thread::sleep(Duration::from_millis(2));
        }
        std::thread::sleep(Duration::from_millis(100));
        signal(&child, kill);
        let output = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(
            output.status.code(),
            Some(130),
            "cosim {}: {stderr}",
            args[0]
        );
        assert_eq!(
            unpacked_fmus(dir.path()),
            Vec::<String>::new(),
            "cosim {}",
            args[0]
        );
        let mut left: Vec<_> = std::fs::read_dir(&results)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        // Each removed the earlier result when it started (a stale result is never
        // presented as this run's) and keeps the rows it computed under a name that says
        // they are partial (the sweep's: the header, no set having completed).
        let expected: &[&str] = match args[0] {
            "simulate" => &["out.csv.partial", "sweep.csv"],
            _ => &["out.csv.partial", "sweep.csv.partial"],
        };
        assert_eq!(left, expected, "cosim {}", args[0]);
        let partial = std::fs::read_to_string(results.join("out.csv.partial")).unwrap();
        assert!(
            partial.starts_with("\"time\""),
            "{}",
            &partial[..partial.len().min(80)]
        );
    }
    let partial = std::fs::read_to_string(results.join("sweep.csv.partial")).unwrap();
    assert_eq!(
        partial,
        "set,m1,error_l1_trial1,error_l1_trial10,error_l1_final,reduction,converged,failure\n"
    );
}
