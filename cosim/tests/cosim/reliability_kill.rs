//! Durability under repeated SIGKILL (issues 7 and 20): `cosim ilc` is killed again and
//! again at pseudo-random instants — during start-up, during trials and during the saving
//! after a trial — and restarted each time with the same `--out` and (once one exists)
//! `--memory`. After every kill the results directory is consistent (see
//! `kill_fixtures::check_consistent`): `summary.csv` has whole rows for trials 1..r, the
//! memory a resume takes holds r or r − 1 trials (the order of the writes), every trial file
//! is complete, and the count of completed trials never goes down from one kill to the
//! next. The run that finally completes leaves exactly the files of an uninterrupted run
//! (summary and memory byte for byte, so error_l1 bit for bit), no temporary files and no
//! `memory.slots`.
//!
//! `ilc_resume.rs` checks one SIGKILL and one SIGINT, `ilc_crash_points.rs` kills inside the
//! syncs and emulates a crash of the OS; this test checks many kills at arbitrary points.
//! Needs the plant FMU (`ILCOSIM_FMU`); skipped with a printed reason without it.

use crate::kill_fixtures;

use kill_fixtures::{assert_same_results, check_consistent, fmu, ilc, Lcg};
use std::time::{Duration, Instant};

const TRIALS: u64 = 24;
const KILLS: usize = 8;

#[test]
fn repeated_sigkills_lose_no_trial_and_corrupt_no_file() {
    let Some(fmu) = fmu() else { return };
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    let started = Instant::now();
    let status = ilc(&fmu, &whole, TRIALS, &[]).status().unwrap();
    assert!(status.success(), "the uninterrupted run failed: {status}");
    let whole_run = started.elapsed();

    let killed = dir.path().join("killed");
    // The kills alternate between two schedules from a fixed linear congruential sequence.
    // Even kills wait until the summary has 1 to 3 rows more than the last kill left, then a
    // further 0 to 1 ms, so that they fall among the trials however fast the machine runs
    // them (the trials are a small part of a run: start-up and the plots at the end take
    // most of it). Odd kills come 5 ms + up to 1/4 of the uninterrupted run's time after the
    // start of the process (relative, so that they spread over the run on a fast or a loaded
    // machine): before the first trial, inside trials and inside the writes that follow one.
    let mut random = Lcg(0x9e37_79b9_7f4a_7c15);
    let mut progress: Vec<u64> = Vec::new();
    for kill in 0..KILLS {
        let mut child = ilc(&fmu, &killed, TRIALS, &[]).spawn().unwrap();
        let before = progress.last().copied().unwrap_or(0);
        let rows = before + 1 + random.below(3);
        if kill % 2 == 0 && rows < TRIALS {
            wait_for_rows(&mut child, &killed.join("summary.csv"), rows);
            std::thread::sleep(Duration::from_micros(random.below(1000)));
        } else {
            let fraction = random.below(1000) as f64 / 4000.0;
            std::thread::sleep(Duration::from_millis(5) + whole_run.mul_f64(fraction));
        }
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
        let completed = check_consistent(&killed, kill).completed;
        assert!(
            progress.last().is_none_or(|&before| completed >= before),
            "kill {kill}: {completed} completed trials, fewer than the {progress:?} before"
        );
        progress.push(completed);
    }
    let status = ilc(&fmu, &killed, TRIALS, &[]).status().unwrap();
    assert!(status.success(), "the final resumed run failed: {status}");
    println!("completed trials after each kill: {progress:?} (uninterrupted run {whole_run:?})");
    assert!(
        progress.iter().any(|&m| m > 0 && m < TRIALS),
        "no kill fell between the first and the last trial: {progress:?}"
    );
    assert_same_results(&whole, &killed, &format!("kills left {progress:?}"));
}

/// Waits until `summary` has at least `rows` whole rows (lines after the header) or `child`
/// has ended, polling every 0.1 ms; fails the test after 60 s.
fn wait_for_rows(child: &mut std::process::Child, summary: &std::path::Path, rows: u64) {
    let started = Instant::now();
    loop {
        let lines = std::fs::read(summary)
            .map(|bytes| bytes.iter().filter(|&&b| b == b'\n').count() as u64)
            .unwrap_or(0);
        if lines > rows || child.try_wait().unwrap().is_some() {
            return;
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "{} did not reach {rows} rows in 60 s",
            summary.display()
        );
        std::thread::sleep(Duration::from_micros(100));
    }
}
