//! Durability under repeated SIGKILL (issue 7): `cosim ilc` is killed again and again at
//! pseudo-random instants — during start-up, during trials and during the file writes after
//! a trial — and restarted each time with the same `--out` and (once one exists) `--memory`.
//! After every kill the results directory is consistent: `summary.csv` has whole rows for
//! trials 1..m, `memory.json` loads and holds m or m − 1 trials (the order of the atomic
//! writes), every trial file is complete, and the count of completed trials (those in the
//! memory) never goes down from one kill to the next. The run that finally completes leaves exactly the
//! files of an uninterrupted run (summary and memory byte for byte, so error_l1 bit for bit)
//! and no temporary files.
//!
//! `ilc_resume.rs` checks one SIGKILL and one SIGINT; this test checks many kills at
//! arbitrary points. Needs the plant FMU (`ILCOSIM_FMU`); skipped with a printed reason
//! without it.

use controller::TrialMemory;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const TRIALS: u64 = 24;
/// Grid points of a trial file: t = 0, 1 ms, ..., 1 s.
const GRID: usize = 1001;
const KILLS: usize = 8;

fn fmu() -> Option<PathBuf> {
    match std::env::var_os("ILCOSIM_FMU") {
        Some(p) if !p.is_empty() => Some(PathBuf::from(p)),
        _ => {
            println!("skipping: ILCOSIM_FMU is not set (cargo xtask test sets it)");
            None
        }
    }
}

fn ilc(fmu: &Path, out: &Path) -> Command {
    // A SIGKILLed run cannot remove the FMU it unpacked: keep those copies in the test's own
    // directory instead of the system's temporary one.
    let tmp = out.parent().expect("out is inside the test directory");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_cosim"));
    cmd.env("TMPDIR", tmp)
        .args(["ilc", "--friction", "stribeck", "--trials"])
        .arg(TRIALS.to_string())
        .arg("--fmu")
        .arg(fmu)
        .arg("--out")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    let memory = out.join("memory.json");
    if memory.exists() {
        cmd.arg("--memory").arg(memory);
    }
    cmd
}

/// Checks the directory left by a kill; returns the number of completed trials, those in
/// `memory.json` (written last after a trial, so the summary may be one row ahead of it).
fn check_consistent(dir: &Path, kill: usize) -> u64 {
    let rows = match std::fs::read_to_string(dir.join("summary.csv")) {
        Ok(text) => {
            let mut lines = text.lines();
            assert_eq!(
                lines.next(),
                Some("trial,error_l1,error_max,error_rms1,error_rms2"),
                "kill {kill}: summary header"
            );
            let mut rows = 0;
            for (i, line) in lines.enumerate() {
                let cells: Vec<&str> = line.split(',').collect();
                assert_eq!(cells.len(), 5, "kill {kill}: summary row {line:?}");
                assert_eq!(cells[0], (i + 1).to_string(), "kill {kill}: trial numbers");
                for c in &cells[1..] {
                    let v: f64 = c.parse().unwrap_or_else(|_| panic!("kill {kill}: {c:?}"));
                    assert!(v.is_finite() && v >= 0.0, "kill {kill}: {line}");
                }
                rows += 1;
            }
            assert!(
                text.ends_with('\n'),
                "kill {kill}: summary ends inside a row"
            );
            rows
        }
        Err(_) => 0,
    };
    let memory_path = dir.join("memory.json");
    let completed = if memory_path.exists() {
        let memory = TrialMemory::load(&memory_path)
            .unwrap_or_else(|e| panic!("kill {kill}: memory.json does not load: {e}"));
        let trials = memory.trials();
        assert!(
            trials == rows || trials + 1 == rows,
            "kill {kill}: memory has {trials} trials, summary {rows} rows"
        );
        trials
    } else {
        assert!(
            rows <= 1,
            "kill {kill}: {rows} summary rows without a memory"
        );
        0
    };
    if let Ok(entries) = std::fs::read_dir(dir.join("trials")) {
        for entry in entries {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "csv") {
                let text = std::fs::read_to_string(&path).unwrap();
                assert_eq!(
                    text.lines().count(),
                    GRID + 1,
                    "kill {kill}: {} is incomplete",
                    path.display()
                );
            }
        }
    }
    completed
}

/// Files in `dir` and `dir/trials` whose names mark them as unfinished atomic writes.
fn temporary_files(dir: &Path) -> Vec<String> {
    [dir.to_owned(), dir.join("trials")]
        .iter()
        .filter_map(|d| std::fs::read_dir(d).ok())
        .flatten()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.contains(".tmp"))
        .collect()
}

fn sorted_entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn repeated_sigkills_lose_no_trial_and_corrupt_no_file() {
    let Some(fmu) = fmu() else { return };
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    let started = Instant::now();
    let status = ilc(&fmu, &whole).status().unwrap();
    assert!(status.success(), "the uninterrupted run failed: {status}");
    let whole_run = started.elapsed();

    let killed = dir.path().join("killed");
    // A fixed linear congruential sequence of kill delays between 5 ms and 5 ms + 1/4 of the
    // uninterrupted run's time after the start of each process (relative, so that the kills
    // spread over the run on a fast or a loaded machine): before the first trial, inside
    // trials and inside the writes that follow a trial.
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut progress = Vec::new();
    for kill in 0..KILLS {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let fraction = ((seed >> 33) % 1000) as f64 / 4000.0;
        let delay = Duration::from_millis(5) + whole_run.mul_f64(fraction);
        let mut child = ilc(&fmu, &killed).spawn().unwrap();
        std::thread::sleep(delay);
        let finished = child.try_wait().unwrap();
        if finished.is_none() {
            child.kill().unwrap();
        }
        let status = child.wait().unwrap();
        if finished.is_some() {
            assert!(
                status.success(),
                "kill {kill}: the run failed on its own: {status}"
            );
            break;
        }
        let completed = check_consistent(&killed, kill);
        assert!(
            progress.last().is_none_or(|&before| completed >= before),
            "kill {kill}: {completed} completed trials, fewer than the {progress:?} before"
        );
        progress.push(completed);
    }
    let status = ilc(&fmu, &killed).status().unwrap();
    assert!(status.success(), "the final resumed run failed: {status}");
    println!("completed trials after each kill: {progress:?} (uninterrupted run {whole_run:?})");
    assert!(
        progress.iter().any(|&m| m > 0 && m < TRIALS),
        "no kill fell between the first and the last trial: {progress:?}"
    );

    assert_eq!(
        temporary_files(&killed),
        Vec::<String>::new(),
        "unfinished atomic writes were left behind"
    );
    for name in ["summary.csv", "memory.json"] {
        assert!(
            std::fs::read(whole.join(name)).unwrap() == std::fs::read(killed.join(name)).unwrap(),
            "{name} differs from the uninterrupted run's (kills left {progress:?})"
        );
    }
    assert_eq!(
        sorted_entries(&whole.join("trials")),
        sorted_entries(&killed.join("trials"))
    );
    for name in sorted_entries(&whole.join("trials")) {
        let a = std::fs::read(whole.join("trials").join(&name)).unwrap();
        let b = std::fs::read(killed.join("trials").join(&name)).unwrap();
        assert!(a == b, "trial file {name} differs");
    }
}
