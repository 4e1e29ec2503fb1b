//! Shared helpers of the tests that kill `cosim ilc` (`reliability_kill.rs`,
//! `ilc_crash_points.rs`): the command, the checks of a results directory after a kill, and
//! the comparison with an uninterrupted run. They need the plant FMU (`ILCOSIM_FMU`) and are
//! skipped with a printed reason without it.
//!
//! Each test binary uses a subset of the helpers.
#![allow(dead_code)]

use controller::TrialMemory;
use result_files::{ResultsDir, SummaryColumns};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// Grid points of a trial file: t = 0, 1 ms, ..., 1 s.
pub const GRID: usize = 1001;

/// The plant FMU from `ILCOSIM_FMU`, or `None` (printing why the test is skipped).
/// The plant FMU of `cargo xtask test` (`ILCOSIM_FMU`), or `None` after saying why the
/// test is skipped.
pub fn fmu() -> Option<PathBuf> {
    test_support::fmu_or_skip(module_path!())
}

/// `cosim ilc --friction stribeck --trials TRIALS` with `extra` arguments into `out`,
/// resuming from `out/memory.json` when the directory has one; no output. A SIGKILLed run
/// cannot remove the FMU it unpacked: those copies go to the test's own directory (the
/// parent of `out`) instead of the system's temporary one.
pub fn ilc(fmu: &Path, out: &Path, trials: u64, extra: &[&str]) -> Command {
    let tmp = out.parent().expect("out is inside the test directory");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_cosim"));
    cmd.env("TMPDIR", tmp)
        .args(["ilc", "--friction", "stribeck", "--trials"])
        .arg(trials.to_string())
        .arg("--fmu")
        .arg(fmu)
        .args(extra)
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

/// What a kill left in a results directory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Left {
    /// Whole rows of `summary.csv`.
    pub rows: u64,
    /// Trials of the memory a resume continues from: the completed trials.
    pub completed: u64,
    /// Trials in `memory.json` (the last checkpoint), if there is one.
    pub saved: Option<u64>,
}

/// Checks the directory left by a kill, which keeps the page cache (see
/// `result-files/src/ilc_dir/mod.rs`): `summary.csv` has whole rows 1..r (and at most the start
/// of row m + 1 after them), the memory a resume takes has m = r or r − 1 trials (it is
/// written after the row) and is taken without doubt (`memory.slots` moves `memory.json` on),
/// `memory.json` has at most m trials, and every trial file is complete.
pub fn check_consistent(dir: &Path, kill: usize) -> Left {
    // A row is appended with one write; a kill can cut it only when that write crosses a
    // page of the file at the instant of the kill, and then it is the last line.
    let mut cut = None;
    let rows = match std::fs::read_to_string(dir.join("summary.csv")) {
        Ok(text) => {
            let (whole, rest) = text.rsplit_once('\n').unwrap_or(("", &text));
            if !rest.is_empty() {
                cut = Some(rest.to_owned());
            }
            let mut lines = whole.lines();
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
            rows
        }
        Err(_) => 0,
    };
    let memory = dir.join("memory.json");
    let (completed, saved) = if memory.exists() {
        let saved = TrialMemory::load(&memory)
            .unwrap_or_else(|e| panic!("kill {kill}: memory.json does not load: {e}"))
            .trials();
        let (resumed, point) = ResultsDir::resume_point(dir, &SummaryColumns::errors(2), &memory)
            .unwrap_or_else(|e| panic!("kill {kill}: no resume: {e}"));
        assert_eq!(point.recovered(), None, "kill {kill}");
        let trials = resumed.trials();
        assert!(
            trials == rows || trials + 1 == rows,
            "kill {kill}: memory has {trials} trials, summary {rows} rows"
        );
        assert!(
            saved <= trials,
            "kill {kill}: memory.json at {saved}, resume at {trials}"
        );
        (trials, Some(saved))
    } else {
        assert!(
            rows <= 1,
            "kill {kill}: {rows} summary rows without a memory"
        );
        (0, None)
    };
    if let Some(cut) = cut {
        let next = format!("{},", completed + 1);
        let of_next = cut.starts_with(&next) || next.starts_with(&cut);
        assert!(
            of_next && rows == completed,
            "kill {kill}: the summary ends inside a row other than the trial after the \
             memory's {completed}: {cut:?}"
        );
    }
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
    Left {
        rows,
        completed,
        saved,
    }
}

/// Files in `dir` and `dir/trials` whose names mark them as unfinished atomic writes.
pub fn temporary_files(dir: &Path) -> Vec<String> {
    [dir.to_owned(), dir.join("trials")]
        .iter()
        .filter_map(|d| std::fs::read_dir(d).ok())
        .flatten()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.contains(".tmp"))
        .collect()
}

/// The names in `dir`, sorted.
pub fn sorted_entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Asserts that `killed` ended as the uninterrupted run `whole`: the same summary, memory
/// and trial files byte for byte, no `memory.slots` and no temporary file; `what` names the
/// history in messages.
pub fn assert_same_results(whole: &Path, killed: &Path, what: &str) {
    assert_eq!(
        temporary_files(killed),
        Vec::<String>::new(),
        "unfinished atomic writes were left behind ({what})"
    );
    assert!(
        !killed.join("memory.slots").exists(),
        "a finished run kept memory.slots ({what})"
    );
    for name in ["summary.csv", "memory.json"] {
        assert!(
            std::fs::read(whole.join(name)).unwrap() == std::fs::read(killed.join(name)).unwrap(),
            "{name} differs from the uninterrupted run's ({what})"
        );
    }
    let files = sorted_entries(&whole.join("trials"));
    assert_eq!(files, sorted_entries(&killed.join("trials")), "{what}");
    for name in files {
        let a = std::fs::read(whole.join("trials").join(&name)).unwrap();
        let b = std::fs::read(killed.join("trials").join(&name)).unwrap();
        assert!(a == b, "trial file {name} differs ({what})");
    }
}

/// A fixed pseudo-random sequence (a linear congruential generator) for kill delays and
/// damage, so that a failure can be replayed.
pub struct Lcg(pub u64);

impl Lcg {
    /// The next number in 0..`n`.
    pub fn below(&mut self, n: u64) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 33) % n
    }
}
