//! The crash points of `cosim ilc`'s results (issue 20; the design is in
//! `result-files/src/ilc_dir/mod.rs` and `docs/reliability.md`, section 3):
//!
//! - SIGKILL at pseudo-random instants of runs that sync after every trial
//!   (`--sync-interval 0`), so that kills also land inside the fsyncs and the durable write
//!   of memory.json: after every kill the directory is consistent, the resumed run starts
//!   after the trial the killed one saved last (a completed trial is never run again), and
//!   the end is the uninterrupted run's result; SIGINT ends with everything synced.
//! - A crash of the operating system, emulated: a real one cannot be caused in a test, so the
//!   test kills a run whose only checkpoint is its first trial and then damages what that
//!   checkpoint did not sync, the ways a crash can leave it (memory.slots missing, zeroed or
//!   half zeroed; summary.csv cut inside the rows after the checkpoint and padded with zeros;
//!   trial files emptied). The resume takes the slots only when the directory holds their
//!   trials, reruns the trials after the memory it takes and ends with the uninterrupted
//!   run's files byte for byte.
//!
//! Need the plant FMU (`ILCOSIM_FMU`); skipped with a printed reason without it.

use crate::kill_fixtures;

use kill_fixtures::{assert_same_results, check_consistent, fmu, ilc, Lcg};
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const TRIALS: u64 = 24;

/// Runs `cmd` to its end with stderr captured.
fn output(mut cmd: Command) -> Output {
    cmd.stderr(Stdio::piped()).output().unwrap()
}

fn succeeded(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{}: {stderr}", out.status);
    stderr
}

/// Whole rows in `dir/summary.csv` (0 if it does not exist yet).
fn summary_rows(dir: &Path) -> u64 {
    std::fs::read_to_string(dir.join("summary.csv"))
        .map_or(0, |s| s.lines().count().saturating_sub(1) as u64)
}

/// Starts `cmd` and SIGKILLs it once `dir` has `rows` summary rows; false if it ended first.
fn kill_at_rows(mut cmd: Command, dir: &Path, rows: u64) -> bool {
    let mut child = cmd.spawn().unwrap();
    let started = Instant::now();
    while summary_rows(dir) < rows {
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        assert!(started.elapsed() < Duration::from_secs(120), "no progress");
        std::thread::sleep(Duration::from_millis(1));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    true
}

#[test]
fn sigkills_inside_the_syncs_never_cost_a_completed_trial() {
    let Some(fmu) = fmu() else { return };
    let dir = tempfile::tempdir().unwrap();
    let every = ["--sync-interval", "0"];
    let whole = dir.path().join("whole");
    let started = Instant::now();
    succeeded(&output(ilc(&fmu, &whole, TRIALS, &every)));
    let whole_run = started.elapsed();

    let killed = dir.path().join("killed");
    let mut random = Lcg(0x2545_f491_4f6c_dd1d);
    let mut progress: Vec<u64> = Vec::new();
    for kill in 0..16 {
        let delay =
            Duration::from_millis(5) + whole_run.mul_f64(random.below(1000) as f64 / 3000.0);
        let mut child = ilc(&fmu, &killed, TRIALS, &every)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(delay);
        let finished = child.try_wait().unwrap().is_some();
        if !finished {
            child.kill().unwrap();
        }
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        // The run resumed from the memory the killed run saved last, never from an older
        // checkpoint: no completed trial ran twice.
        assert!(
            !stderr.contains("cannot be trusted"),
            "kill {kill}: {stderr}"
        );
        if let (Some(&before), Some(at)) = (progress.last(), stderr.find("resuming after trial ")) {
            let number: String = stderr[at + 21..]
                .chars()
                .take_while(char::is_ascii_digit)
                .collect();
            assert_eq!(number, before.to_string(), "kill {kill}: {stderr}");
        }
        if finished {
            succeeded(&out);
            break;
        }
        let left = check_consistent(&killed, kill);
        // Every trial is a checkpoint: memory.json is at the last trial or the one before.
        if let Some(saved) = left.saved {
            assert!(saved + 1 >= left.completed, "kill {kill}: {left:?}");
        }
        assert!(
            progress
                .last()
                .is_none_or(|&before| left.completed >= before),
            "kill {kill}: {left:?} after {progress:?}"
        );
        progress.push(left.completed);
    }
    succeeded(&output(ilc(&fmu, &killed, TRIALS, &every)));
    println!("completed trials after each kill: {progress:?} (uninterrupted run {whole_run:?})");
    assert!(
        progress.iter().any(|&m| m > 0 && m < TRIALS),
        "no kill fell between the first and the last trial: {progress:?}"
    );
    assert_same_results(&whole, &killed, &format!("kills left {progress:?}"));

    // SIGINT: the run stops after its trial and syncs; nothing is left to recover.
    let mut child = ilc(&fmu, &killed, 2 * TRIALS, &[])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    while summary_rows(&killed) < TRIALS + 3 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "ended before trial {}",
            TRIALS + 3
        );
        std::thread::sleep(Duration::from_millis(1));
    }
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    let left = check_consistent(&killed, 16);
    assert_eq!(
        (left.rows, left.saved),
        (left.completed, Some(left.completed)),
        "{stderr}"
    );
    assert!(!killed.join("memory.slots").exists(), "{stderr}");
    let stopped = format!("stopped after trial {}", left.completed);
    assert!(stderr.contains(&stopped), "{stderr}");
}

/// What a crash of the operating system may do to what the last checkpoint did not sync.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Damage {
    /// memory.slots's creation never reached the disk.
    SlotsMissing,
    /// Its size did, its content did not.
    SlotsZeros,
    /// Only one slot's content did.
    SlotsHalf,
    /// summary.csv cut inside the rows after the checkpoint, the rest zeros.
    SummaryCut,
    /// The trial files after the checkpoint were renamed but their content was lost.
    TrialsEmpty,
    /// All but the slots' loss.
    Everything,
}

impl Damage {
    /// Applies the damage to `dir`, whose checkpoint is at trial `checkpoint` and whose
    /// slots are at trial `latest`.
    fn apply(self, dir: &Path, checkpoint: u64, latest: u64, random: &mut Lcg) {
        use Damage::*;
        let slots = dir.join("memory.slots");
        let len = std::fs::metadata(&slots).unwrap().len() as usize;
        match self {
            SlotsMissing => std::fs::remove_file(&slots).unwrap(),
            SlotsZeros => std::fs::write(&slots, vec![0; len]).unwrap(),
            SlotsHalf => {
                let mut bytes = std::fs::read(&slots).unwrap();
                let half = len / 2;
                // The slot of the latest trial is lost, the other one (a trial older) kept.
                let lost = if latest.is_multiple_of(2) {
                    0..half
                } else {
                    half..len
                };
                bytes[lost].fill(0);
                std::fs::write(&slots, bytes).unwrap();
            }
            _ => {}
        }
        if matches!(self, SummaryCut | Everything) {
            let path = dir.join("summary.csv");
            let mut bytes = std::fs::read(&path).unwrap();
            // Line ends: the header's, then each row's.
            let ends: Vec<usize> = bytes
                .iter()
                .enumerate()
                .filter(|(_, &b)| b == b'\n')
                .map(|(i, _)| i + 1)
                .collect();
            // Inside the rows after the checkpoint, before the end of the latest one.
            let (from, to) = (ends[checkpoint as usize], ends[latest as usize]);
            let cut = from + random.below((to - from) as u64) as usize;
            let zeros = random.below(64) as usize;
            bytes.truncate(cut);
            bytes.resize(cut + zeros, 0);
            std::fs::write(&path, bytes).unwrap();
        }
        if matches!(self, TrialsEmpty | Everything) {
            for entry in std::fs::read_dir(dir.join("trials")).unwrap() {
                let path = entry.unwrap().path();
                let trial: u64 = path.file_stem().unwrap().to_string_lossy()["trial_".len()..]
                    .parse()
                    .unwrap();
                if trial > checkpoint {
                    std::fs::write(&path, "").unwrap();
                }
            }
        }
    }
}

#[test]
fn a_crash_of_the_os_costs_at_most_the_trials_after_the_checkpoint() {
    let Some(fmu) = fmu() else { return };
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    succeeded(&output(ilc(&fmu, &whole, TRIALS, &[])));
    // The first trial is the only checkpoint before the kill.
    let never = ["--sync-interval", "1000"];
    let mut random = Lcg(0x0bad_5eed_1234_5678);
    use Damage::*;
    let damages = [
        SlotsMissing,
        SlotsZeros,
        SlotsHalf,
        SummaryCut,
        TrialsEmpty,
        Everything,
    ];
    for (case, damage) in damages.into_iter().enumerate() {
        let out = dir.path().join(format!("crash{case}"));
        let at = 6 + random.below(TRIALS - 8);
        assert!(
            kill_at_rows(ilc(&fmu, &out, TRIALS, &never), &out, at),
            "{damage:?}"
        );
        let left = check_consistent(&out, case);
        assert_eq!(left.saved, Some(1), "{damage:?}: {left:?}");
        damage.apply(&out, 1, left.completed, &mut random);
        let stderr = succeeded(&output(ilc(&fmu, &out, TRIALS, &never)));
        let resumed_at = |m: u64| stderr.contains(&format!("resuming after trial {m}\n"));
        let fell_back = stderr.contains("cannot be trusted");
        match damage {
            SlotsMissing | SlotsZeros => assert!(resumed_at(1) && !fell_back, "{stderr}"),
            SlotsHalf => assert!(resumed_at(left.completed - 1) && !fell_back, "{stderr}"),
            SummaryCut | TrialsEmpty | Everything => {
                assert!(resumed_at(1) && fell_back, "{damage:?}: {stderr}")
            }
        }
        assert_same_results(&whole, &out, &format!("{damage:?} at {left:?}"));
    }
}
