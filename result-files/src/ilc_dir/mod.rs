//! The results directory of an ILC experiment and how it is kept consistent across kills,
//! crashes and resumes.
//!
//! ```text
//! DIR/summary.csv            one row per completed trial (see [`crate::summary`])
//! DIR/memory.json            the controller's trial memory at the last checkpoint, and after
//!                            the last trial once the run has ended
//! DIR/memory.slots           the memory after each trial while a run lasts
//!                            (see [`crate::memory_slots`])
//! DIR/trials/trial_NNNN.csv  samples of selected trials (see [`is_sampled_trial`])
//! DIR/error_vs_trial.png     error_l1 against trial, log scale
//! DIR/errors.png, inputs.png e and τ over time for the sampled trials
//! ```
//!
//! # Commit: after every trial, in the page cache
//!
//! [`ResultsDir::record_trial`] writes, in this order and without waiting for the disk: the
//! trial file (if sampled; a temporary file renamed over it), the summary row (appended with
//! one `write`), and the memory into `memory.slots` (one `write` in place). The page cache
//! keeps the order of these calls for every reader, so a process killed at any instant
//! leaves a memory of m trials (the newest whole slot), a summary of m or m + 1 rows (the
//! last possibly cut short, see below) and the complete trial files of trials up to m + 1.
//! A resume drops the rows after trial m, and trial m + 1 runs again (deterministically: the
//! same row, bit for bit).
//!
//! # Checkpoint: after the first trial and then at most about once a second, on the disk
//!
//! What is only in the page cache is lost when the operating system crashes or the power
//! fails, and the disk may then hold any mix of the files' states (a summary cut inside a
//! row, zeros in place of data, a renamed file without its content). So after the first
//! trial, and whenever [`ResultsDir::sync_interval`] (1 s by default) has passed since the
//! last checkpoint, `record_trial` also fsyncs the trial files written since then and
//! `trials/`, fsyncs `summary.csv`, and then writes `memory.json` durably (temporary file,
//! fsync, rename, fsync of `DIR`). The checkpoint's trials are thus on the disk, with all
//! they wrote, before the checkpoint itself is. [`ResultsDir::finish`] (at the end, after a
//! stop by signal and after a failed trial) makes a last checkpoint and removes
//! `memory.slots`.
//!
//! # Resume
//!
//! [`ResultsDir::resume_point`] takes the memory the user names. When that is the
//! directory's own `memory.json`, the newest whole slot of `memory.slots` moves it forward,
//! if the slot can be trusted: the summary has whole rows up to its trial count and the trial
//! files of the trials since `memory.json` are complete (after a kill they always are; after
//! a crash of the operating system they may not be, and then the resume starts from
//! `memory.json` and says why). The summary is cut after the memory's last trial (a damaged
//! end included) before the next row is appended.
//!
//! # A new experiment in a used directory
//!
//! The files of an earlier experiment stay until the new one completes its first trial.
//! Then they are removed (the memory first, so a kill in between never pairs an old memory
//! with a missing summary) and the removal is made durable (fsync of `DIR` and `trials/`)
//! before any file of the new experiment is written: no crash can pair the old experiment's
//! summary with the new one's memory.

mod error;
mod resume;
#[cfg(test)]
pub(crate) mod tests;

pub use error::ResultsError;
pub use resume::ResumePoint;

use crate::memory_slots::MemorySlots;
use crate::plots::{plot_error_vs_trial, plot_trial_samples, TrialSignal};
use crate::summary::{SummaryColumns, SummaryLog, SummaryRow};
use crate::trial_csv::{read_trial_series, write_trial_csv, Measured};
use atomic_write::{remove_if_present, sync_dir, sync_file, write_atomically_with, Flush};
use controller::{TrialMemory, TrialRecord};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// True for the trials whose samples are written to `trials/`: 1, 2, 5, 10, 20, 50, 100,
/// 200, 500, ... (1-2-5 steps per decade) and `last`.
pub fn is_sampled_trial(trial: u64, last: u64) -> bool {
    if trial == last {
        return true;
    }
    let mut decade = 1u64;
    while decade <= trial {
        if trial.is_multiple_of(decade) && matches!(trial / decade, 1 | 2 | 5) {
            return true;
        }
        decade = match decade.checked_mul(10) {
            Some(d) => d,
            None => break,
        };
    }
    false
}

/// An ILC results directory (see the [module docs](self)).
#[derive(Debug)]
pub struct ResultsDir {
    dir: PathBuf,
    columns: SummaryColumns,
    rows: Vec<SummaryRow>,
    /// Whether the files of an earlier experiment are still to be removed (by the first
    /// [`ResultsDir::record_trial`] of a new one).
    earlier: bool,
    /// The length of `summary.csv` to keep before the next row: `None` for a new summary.
    summary_len: Option<u64>,
    /// `summary.csv`, open once the first row is appended.
    summary: Option<SummaryLog>,
    /// `memory.slots`, open once the first trial is recorded.
    slots: Option<MemorySlots>,
    /// The memory of the last trial recorded since the last checkpoint, if any.
    unsynced: Option<TrialMemory>,
    /// Trial files written since the last checkpoint.
    unsynced_trials: Vec<PathBuf>,
    /// Whether a trial was recorded since the last [`ResultsDir::finish`].
    unfinished: bool,
    /// Whether `memory.slots` holds the memory this run resumed from, ahead of `memory.json`:
    /// it is then opened as it is, not emptied, so that a kill before the next checkpoint
    /// still finds that trial's slot (emptying it left a summary ahead of every memory).
    keep_slots: bool,
    sync_interval: Duration,
    /// When the last checkpoint was made (`None`: none yet in this run).
    last_sync: Option<Instant>,
}

impl ResultsDir {
    /// Prepares `dir` for a new experiment whose summary has `columns`: creates it and
    /// `trials/`. The files of an
    /// earlier experiment there (`summary.csv`, `memory.json`, `memory.slots`,
    /// `trials/trial_*.csv`, plots) are removed when the first trial is recorded, so a run
    /// that fails or is stopped before it completes a trial leaves them as they were.
    pub fn create(dir: &Path, columns: SummaryColumns) -> Result<Self, ResultsError> {
        Ok(Self {
            earlier: true,
            ..Self::open(dir, columns)?
        })
    }

    fn open(dir: &Path, columns: SummaryColumns) -> Result<Self, ResultsError> {
        let trials = dir.join("trials");
        std::fs::create_dir_all(&trials).map_err(|source| ResultsError::Dir {
            path: trials.clone(),
            source,
        })?;
        remove_unfinished_writes(dir)?;
        remove_unfinished_writes(&trials)?;
        Ok(Self {
            dir: dir.to_owned(),
            columns,
            rows: Vec::new(),
            earlier: false,
            summary_len: None,
            summary: None,
            slots: None,
            unsynced: None,
            unsynced_trials: Vec::new(),
            unfinished: false,
            keep_slots: false,
            sync_interval: DEFAULT_SYNC_INTERVAL,
            last_sync: None,
        })
    }

    /// Sets the time between checkpoints ([module docs](self)); zero makes every trial a
    /// checkpoint, [`Duration::MAX`] only the first trial and the end.
    pub fn sync_interval(mut self, interval: Duration) -> Self {
        self.sync_interval = interval;
        self
    }

    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// `DIR/summary.csv`.
    pub fn summary_path(&self) -> PathBuf {
        self.dir.join("summary.csv")
    }

    /// `DIR/memory.json`.
    pub fn memory_path(&self) -> PathBuf {
        self.dir.join(MEMORY)
    }

    /// `DIR/memory.slots`.
    pub fn slots_path(&self) -> PathBuf {
        self.dir.join(SLOTS)
    }

    /// `DIR/trials/trial_NNNN.csv` for `trial` (at least four digits).
    pub fn trial_path(&self, trial: u64) -> PathBuf {
        trial_path(&self.dir, trial)
    }

    /// The summary rows so far (in trial order).
    pub fn rows(&self) -> &[SummaryRow] {
        &self.rows
    }

    /// Commits one completed trial (see the [module docs](self)): its samples (if `samples`
    /// is given), the summary row `row`, then `memory` (already updated by the learning
    /// law), and a checkpoint when one is due. The first trial of a new experiment first
    /// removes the earlier one's files.
    pub fn record_trial(
        &mut self,
        row: SummaryRow,
        samples: Option<(&TrialRecord, &Measured)>,
        memory: &TrialMemory,
    ) -> Result<(), ResultsError> {
        if self.earlier {
            self.remove_earlier()?;
            self.earlier = false;
        }
        self.unfinished = true;
        if let Some((record, measured)) = samples {
            let path = self.trial_path(row.trial);
            write_atomically_with(&path, Flush::PageCache, |out: &mut dyn Write| {
                write_trial_csv(out, record, measured)
            })?;
            self.unsynced_trials.push(path);
        }
        let summary = match &mut self.summary {
            Some(log) => log,
            None => {
                let len = self.summary_len.unwrap_or(0);
                let log = SummaryLog::open_at(&self.summary_path(), &self.columns, len)?;
                self.summary.insert(log)
            }
        };
        summary.append(&row)?;
        self.rows.push(row);
        let slots = match &mut self.slots {
            Some(slots) => slots,
            None => {
                let path = self.slots_path();
                let slots = if self.keep_slots {
                    MemorySlots::open_existing(&path)
                } else {
                    MemorySlots::create(&path)
                };
                let slots = slots.map_err(|source| dir_error(&path, source))?;
                self.slots.insert(slots)
            }
        };
        slots
            .write(memory)
            .map_err(|source| dir_error(&self.dir.join(SLOTS), source))?;
        match &mut self.unsynced {
            Some(last) => last.clone_from(memory),
            None => self.unsynced = Some(memory.clone()),
        }
        if self
            .last_sync
            .is_none_or(|at| at.elapsed() >= self.sync_interval)
        {
            self.checkpoint()?;
        }
        Ok(())
    }

    /// Makes every trial recorded so far durable with a last checkpoint and removes
    /// `memory.slots`, which the directory then no longer needs; for the end of a run,
    /// however it ends. Does nothing when no trial was recorded since the last call.
    pub fn finish(&mut self) -> Result<(), ResultsError> {
        if !self.unfinished {
            return Ok(());
        }
        self.checkpoint()?;
        self.slots = None;
        let slots = self.slots_path();
        remove_if_present(&slots).map_err(|source| dir_error(&slots, source))?;
        self.unfinished = false;
        Ok(())
    }

    /// The checkpoint (see the [module docs](self)): fsyncs the trial files written since
    /// the last one, `trials/` and the summary, then writes `memory.json` durably.
    fn checkpoint(&mut self) -> Result<(), ResultsError> {
        let Some(memory) = self.unsynced.take() else {
            return Ok(());
        };
        for path in &self.unsynced_trials {
            sync_file(path).map_err(|source| dir_error(path, source))?;
        }
        if !self.unsynced_trials.is_empty() {
            sync_dir(&self.dir.join("trials"));
            self.unsynced_trials.clear();
        }
        if let Some(summary) = &self.summary {
            summary.sync()?;
        }
        memory.save(&self.memory_path())?;
        self.last_sync = Some(Instant::now());
        Ok(())
    }

    /// Removes the files of an earlier experiment, durably when there were any (see the
    /// [module docs](self)).
    fn remove_earlier(&self) -> Result<(), ResultsError> {
        let stale = [
            self.slots_path(),
            self.memory_path(),
            self.summary_path(),
            self.dir.join("error_vs_trial.png"),
            self.dir.join("errors.png"),
            self.dir.join("inputs.png"),
        ];
        let trial_files = self.trial_files()?;
        let mut removed = !trial_files.is_empty();
        for path in stale.iter().chain(&trial_files) {
            removed |= path.exists();
            remove_if_present(path).map_err(|source| ResultsError::Dir {
                path: path.clone(),
                source,
            })?;
        }
        if removed {
            sync_dir(&self.dir.join("trials"));
            sync_dir(&self.dir);
        }
        Ok(())
    }

    /// Trial CSV files present in `trials/`, sorted by trial number.
    fn trial_files(&self) -> Result<Vec<PathBuf>, ResultsError> {
        Ok(sampled_trials(&self.dir)?
            .into_iter()
            .map(|t| self.trial_path(t))
            .collect())
    }

    /// Draws `error_vs_trial.png`, `errors.png` and `inputs.png` from the summary and the
    /// sampled trial files up to the last summary row; `label` goes into the titles (e.g. the
    /// friction model). Returns one message per plot that could not be drawn (plots never
    /// fail an experiment).
    pub fn write_plots(&self, label: &str) -> Vec<String> {
        let mut problems = Vec::new();
        if let Err(e) = plot_error_vs_trial(
            &self.dir.join("error_vs_trial.png"),
            &self.rows,
            &format!("Tracking performance, {label}"),
        ) {
            problems.push(e);
        }
        let last = self.rows.last().map_or(0, |r| r.trial);
        let mut samples = Vec::new();
        match sampled_trials(&self.dir) {
            Ok(trials) => {
                for trial in trials.into_iter().filter(|&t| t <= last) {
                    match read_trial_series(&self.trial_path(trial), self.columns.n_joints()) {
                        Ok(series) => samples.push((trial, series)),
                        Err(e) => problems.push(e),
                    }
                }
            }
            Err(e) => problems.push(e.to_string()),
        }
        let plots = [
            ("errors.png", TrialSignal::Error, "Trial errors"),
            ("inputs.png", TrialSignal::Torque, "Trial inputs"),
        ];
        for (name, signal, what) in plots {
            let title = format!("{what}, {label}");
            if let Err(e) = plot_trial_samples(&self.dir.join(name), &samples, signal, &title) {
                problems.push(e);
            }
        }
        problems
    }
}

/// The time between checkpoints unless [`ResultsDir::sync_interval`] sets another.
pub const DEFAULT_SYNC_INTERVAL: Duration = Duration::from_secs(1);
/// The memory at the last checkpoint.
const MEMORY: &str = "memory.json";
/// The memory after each trial.
const SLOTS: &str = "memory.slots";

fn dir_error(path: &Path, source: std::io::Error) -> ResultsError {
    ResultsError::Dir {
        path: path.to_owned(),
        source,
    }
}

fn trial_path(dir: &Path, trial: u64) -> PathBuf {
    dir.join("trials").join(format!("trial_{trial:04}.csv"))
}
/// Trial numbers with a file in `dir/trials/`, ascending.
fn sampled_trials(dir: &Path) -> Result<Vec<u64>, ResultsError> {
    let trials = dir.join("trials");
    let entries = match std::fs::read_dir(&trials) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(source) => {
            return Err(ResultsError::Dir {
                path: trials,
                source,
            })
        }
    };
    let mut found: Vec<u64> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.strip_prefix("trial_")?
                .strip_suffix(".csv")?
                .parse()
                .ok()
        })
        .collect();
    found.sort_unstable();
    found.dedup();
    Ok(found)
}

/// Removes the temporary files of atomic writes that a killed run left in `dir`
/// (`.<name>.tmp-<pid>-<n>`, see [`atomic_write::write_atomically`]); their targets
/// still hold the previous complete content.
fn remove_unfinished_writes(dir: &Path) -> Result<(), ResultsError> {
    let wrap = |path: &Path, source| ResultsError::Dir {
        path: path.to_owned(),
        source,
    };
    for entry in std::fs::read_dir(dir).map_err(|e| wrap(dir, e))? {
        let path = entry.map_err(|e| wrap(dir, e))?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        if name.is_some_and(|n| n.starts_with('.') && n.contains(".tmp-")) && path.is_file() {
            std::fs::remove_file(&path).map_err(|e| wrap(&path, e))?;
        }
    }
    Ok(())
}
