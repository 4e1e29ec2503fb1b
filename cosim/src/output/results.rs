//! The results directory of an ILC experiment and how it is kept consistent across kills,
//! crashes and resumes.
//!
//! ```text
//! DIR/summary.csv            one row per completed trial (see [`super::summary`])
//! DIR/memory.json            the controller's trial memory at the last checkpoint, and after
//!                            the last trial once the run has ended
//! DIR/memory.slots           the memory after each trial while a run lasts
//!                            (see [`super::memory_slots`])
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

use super::memory_slots::{read_latest, MemorySlots};
use super::plots::{plot_error_vs_trial, plot_trial_samples, TrialSignal};
use super::summary::{scan_summary, SummaryError, SummaryLog, SummaryRow, SummaryScan};
use super::trial_csv::{read_trial_series, write_trial_csv, Measured};
use atomic_write::{remove_if_present, sync_dir, sync_file, write_atomically_with, Flush};
use controller::{ControllerError, TrialMemory, TrialRecord};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Why the results directory could not be prepared, read or written.
#[derive(Debug, thiserror::Error)]
pub enum ResultsError {
    /// A directory could not be created or listed, or a file not removed or synced.
    #[error("cannot prepare results directory {path}: {source}")]
    Dir {
        /// The directory or file.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// An existing `summary.csv` is unreadable or malformed, or it cannot be written.
    #[error(transparent)]
    Summary(#[from] SummaryError),
    /// The existing summary does not reach the memory being resumed.
    #[error("{path} has rows up to trial {last}{damage} but the trial memory has {trials} completed trials")]
    SummaryBehind {
        /// The summary file.
        path: PathBuf,
        /// Last whole row in the summary.
        last: u64,
        /// Completed trials in the memory.
        trials: u64,
        /// `, then line L is damaged (...)`, or nothing.
        damage: String,
    },
    /// A trial file that the memory to resume from counts as written is damaged.
    #[error("{path} is damaged ({reason}) but the trial memory counts trial {trial} as done")]
    TrialFile {
        /// The trial file.
        path: PathBuf,
        /// Its trial.
        trial: u64,
        /// What is wrong.
        reason: String,
    },
    /// Nothing to resume from: why the memory named cannot be used, and what to do.
    #[error("{why}; {hint}")]
    Unresumable {
        /// Why the memory cannot be used.
        why: Box<ResultsError>,
        /// What to do.
        hint: &'static str,
    },
    /// The memory to resume from cannot be loaded or saved.
    #[error(transparent)]
    Memory(#[from] ControllerError),
    /// Writing a results file failed.
    #[error(transparent)]
    Write(#[from] atomic_write::WriteError),
}

/// The advice when the directory's own memory cannot be used.
const START_AFRESH: &str = "to repeat the experiment, run it afresh without --memory";
/// The advice when a memory from elsewhere does not fit the directory.
const OTHER_DIRECTORY: &str = "resume into the directory the memory came from or a fresh one";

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

/// Where a resumed experiment starts ([`ResultsDir::resume_point`]): the summary rows that
/// go with the memory, and why `memory.slots` was not taken, if it was not.
#[derive(Debug)]
pub struct ResumePoint {
    n_joints: usize,
    rows: Vec<SummaryRow>,
    summary_len: Option<u64>,
    recovered: Option<String>,
    /// The memory when the slots moved it on past `memory.json`, which must then be saved.
    ahead: Option<TrialMemory>,
    /// Whether the directory has a `memory.slots` to remove at the end.
    slots: bool,
}

impl ResumePoint {
    /// When the newest slot of `memory.slots` was passed over for `memory.json`: why.
    pub fn recovered(&self) -> Option<&str> {
        self.recovered.as_deref()
    }
}

/// An ILC results directory (see the [module docs](self)).
#[derive(Debug)]
pub struct ResultsDir {
    dir: PathBuf,
    n_joints: usize,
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
    /// Prepares `dir` for a new experiment: creates it and `trials/`. The files of an
    /// earlier experiment there (`summary.csv`, `memory.json`, `memory.slots`,
    /// `trials/trial_*.csv`, plots) are removed when the first trial is recorded, so a run
    /// that fails or is stopped before it completes a trial leaves them as they were.
    pub fn create(dir: &Path, n_joints: usize) -> Result<Self, ResultsError> {
        Ok(Self {
            earlier: true,
            ..Self::open(dir, n_joints)?
        })
    }

    /// Finds where an experiment in `dir` resumes from the memory file `memory` (see the
    /// [module docs](self)) and loads that memory; reads only. A memory from elsewhere is
    /// used as it is: the summary rows after its trial count are dropped, and a directory
    /// without a summary starts a new one whose first row is the memory's next trial. The
    /// directory's own `memory.json` is moved forward by `memory.slots` when the summary and
    /// the trial files hold the trials of the slot.
    pub fn resume_point(
        dir: &Path,
        n_joints: usize,
        memory: &Path,
    ) -> Result<(TrialMemory, ResumePoint), ResultsError> {
        let summary_path = dir.join("summary.csv");
        let scan = match summary_path.try_exists() {
            Ok(true) => Some(scan_summary(&summary_path, n_joints)?),
            _ => None,
        };
        let own = same_file(&dir.join(MEMORY), memory);
        let unresumable = |why: ResultsError| {
            let hint = if own { START_AFRESH } else { OTHER_DIRECTORY };
            let why = Box::new(why);
            ResultsError::Unresumable { why, hint }
        };
        let base = match TrialMemory::load(memory) {
            Ok(m) => m,
            Err(e) if own => return Err(unresumable(e.into())),
            Err(e) => return Err(e.into()),
        };
        fit(scan.as_ref(), &summary_path, &base, own).map_err(unresumable)?;
        let slots = dir.join(SLOTS);
        let saved = base.trials();
        let latest = own
            .then(|| read_latest(&slots, &base))
            .flatten()
            .filter(|m| m.trials() > base.trials());
        let (memory, recovered) = match latest {
            None => (base, None),
            Some(latest) => {
                let trusted = fit(scan.as_ref(), &summary_path, &latest, own)
                    .and_then(|()| check_trial_files(dir, base.trials(), &latest));
                match trusted {
                    Ok(()) => (latest, None),
                    Err(why) => {
                        let note = format!(
                            "{} (trial {}) cannot be trusted ({why}); resuming from {} (trial \
                             {}) instead",
                            slots.display(),
                            latest.trials(),
                            memory.display(),
                            base.trials()
                        );
                        (base, Some(note))
                    }
                }
            }
        };
        let kept = memory.trials() as usize;
        let point = ResumePoint {
            ahead: (memory.trials() > saved).then(|| memory.clone()),
            slots: own && slots.exists(),
            n_joints,
            rows: scan
                .as_ref()
                .map_or_else(Vec::new, |s| s.rows[..kept.min(s.rows.len())].to_vec()),
            summary_len: scan.as_ref().map(|s| s.len_through(kept.min(s.rows.len()))),
            recovered,
        };
        Ok((memory, point))
    }

    /// Opens `dir` to continue an experiment from `point` ([`ResultsDir::resume_point`]).
    /// The summary is cut after the memory's last trial when the first new row is appended.
    /// A memory the slots moved on is saved to `memory.json` by the next checkpoint, at the
    /// latest by [`ResultsDir::finish`], which also removes the slots (trials or not).
    pub fn resume(dir: &Path, point: ResumePoint) -> Result<Self, ResultsError> {
        Ok(Self {
            rows: point.rows,
            summary_len: point.summary_len,
            keep_slots: point.ahead.is_some(),
            unsynced: point.ahead,
            unfinished: point.slots,
            ..Self::open(dir, point.n_joints)?
        })
    }

    fn open(dir: &Path, n_joints: usize) -> Result<Self, ResultsError> {
        let trials = dir.join("trials");
        std::fs::create_dir_all(&trials).map_err(|source| ResultsError::Dir {
            path: trials.clone(),
            source,
        })?;
        remove_unfinished_writes(dir)?;
        remove_unfinished_writes(&trials)?;
        Ok(Self {
            dir: dir.to_owned(),
            n_joints,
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
                let log = SummaryLog::open_at(&self.summary_path(), self.n_joints, len)?;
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
                    match read_trial_series(&self.trial_path(trial), self.n_joints) {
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

/// Whether `a` and `b` name the same file (which need not exist), by their canonical
/// directories and their names.
fn same_file(a: &Path, b: &Path) -> bool {
    let canonical = |p: &Path| {
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        Some((std::fs::canonicalize(dir).ok()?, p.file_name()?.to_owned()))
    };
    canonical(a).is_some_and(|x| Some(x) == canonical(b))
}

/// Checks that the summary of `dir` (`scan` of `path`, `None` if there is none) has whole
/// rows up to `memory`'s last trial. A memory of the directory itself (`own`) needs them;
/// one from elsewhere may start a directory without a summary.
fn fit(
    scan: Option<&SummaryScan>,
    path: &Path,
    memory: &TrialMemory,
    own: bool,
) -> Result<(), ResultsError> {
    let (rows, damage) = match scan {
        Some(s) => (s.rows.len() as u64, s.damage.as_ref()),
        None if own => (0, None),
        None => return Ok(()),
    };
    if rows >= memory.trials() {
        return Ok(());
    }
    Err(ResultsError::SummaryBehind {
        path: path.to_owned(),
        last: rows,
        trials: memory.trials(),
        damage: damage.map_or_else(String::new, |(line, why)| {
            format!(", then line {line} is damaged ({why})")
        }),
    })
}

/// Checks the trial files of trials `after` + 1 ..= `memory.trials()` in `dir`: those of the
/// 1-2-5 sequence must exist, and every one present must be complete.
fn check_trial_files(dir: &Path, after: u64, memory: &TrialMemory) -> Result<(), ResultsError> {
    let present = sampled_trials(dir)?;
    let last = memory.trials();
    let required = (after + 1..=last).filter(|&t| is_sampled_trial(t, u64::MAX));
    let wanted = present
        .iter()
        .copied()
        .filter(|&t| t > after && t <= last)
        .chain(required);
    for trial in wanted {
        let path = trial_path(dir, trial);
        let problem = match read_trial_series(&path, memory.n_joints()) {
            Ok(series) if series.time.len() == memory.samples() => continue,
            Ok(series) => format!(
                "{} samples, expected {}",
                series.time.len(),
                memory.samples()
            ),
            Err(e) => e,
        };
        return Err(ResultsError::TrialFile {
            path,
            trial,
            reason: problem,
        });
    }
    Ok(())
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

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    #[test]
    fn sampled_trials_follow_1_2_5_per_decade_plus_last() {
        let sampled: Vec<u64> = (1..=400).filter(|&t| is_sampled_trial(t, 400)).collect();
        assert_eq!(sampled, vec![1, 2, 5, 10, 20, 50, 100, 200, 400]);
        assert!(is_sampled_trial(37, 37));
        assert!(!is_sampled_trial(37, 38));
        // No overflow at the top of the range.
        assert!(!is_sampled_trial(u64::MAX, 1));
    }

    /// A memory of 2 joints on 3 samples after `trials` trials, its feedforward marking them.
    pub(in crate::output) fn memory(trials: u64) -> TrialMemory {
        let settings =
            controller::IlcSettings::paper().memory_settings(&controller::PaperTrajectory::new());
        let mut memory = TrialMemory::new(settings, 2, 3, 0.5).unwrap();
        for _ in 0..trials {
            memory.complete_trial();
        }
        memory.feedforward_mut()[0][1] = trials as f64;
        memory
    }

    fn row(trial: u64) -> SummaryRow {
        SummaryRow {
            trial,
            error_l1: 1.0 / trial as f64,
            error_max: 0.5,
            error_rms: vec![0.1, 0.2],
        }
    }

    /// A trial's record and measured series on the memory's 3 samples.
    fn samples() -> (TrialRecord, Measured) {
        let mut record = TrialRecord::new(2, 0.5, 3).unwrap();
        let mut measured = Measured::new(2, 3);
        for k in 0..3 {
            record
                .push(k as f64 * 0.5, &[0.0, 0.0], &[0.0, 0.0], &[0.0, 0.0])
                .unwrap();
            measured.push(&[0.0, 0.0], &[0.0, 0.0]);
        }
        (record, measured)
    }

    /// A directory after trials 1..=`trials` were recorded (trial files of 1, 2, 5) and
    /// finished, then left by a kill or crash with `memory.json` at `memory` trials and
    /// `memory.slots` holding trials `slots` − 1 and `slots`, if given.
    fn crashed(trials: u64, memory_at: u64, slots: Option<u64>) -> tempfile::TempDir {
        let dir = tempfile::tempdir().unwrap();
        let mut results = ResultsDir::create(dir.path(), 2).unwrap();
        let (record, measured) = samples();
        for t in 1..=trials {
            let sampled = is_sampled_trial(t, u64::MAX).then_some((&record, &measured));
            results.record_trial(row(t), sampled, &memory(t)).unwrap();
        }
        results.finish().unwrap();
        memory(memory_at).save(&results.memory_path()).unwrap();
        if let Some(k) = slots {
            let mut writer = MemorySlots::create(&results.slots_path()).unwrap();
            writer.write(&memory(k - 1)).unwrap();
            writer.write(&memory(k)).unwrap();
        }
        dir
    }

    fn resume(dir: &Path) -> Result<(TrialMemory, ResumePoint), ResultsError> {
        ResultsDir::resume_point(dir, 2, &dir.join("memory.json"))
    }

    #[test]
    fn a_resume_drops_the_rows_after_the_memory_and_appends_after_them() {
        // A kill between the summary row and the memory: memory 2 trials, summary 3 rows.
        let dir = crashed(3, 2, None);
        let summary = dir.path().join("summary.csv");
        let whole = std::fs::read_to_string(&summary).unwrap();
        let (m, point) = resume(dir.path()).unwrap();
        assert_eq!((m.trials(), point.recovered()), (2, None));
        let mut results = ResultsDir::resume(dir.path(), point).unwrap();
        assert_eq!(results.rows(), &[row(1), row(2)]);
        assert_eq!(
            std::fs::read_to_string(&summary).unwrap(),
            whole,
            "cut lazily"
        );
        results.record_trial(row(3), None, &memory(3)).unwrap();
        results.finish().unwrap();
        assert_eq!(std::fs::read_to_string(&summary).unwrap(), whole);

        // A row cut short (by a kill, or a crash before the summary's end was synced) is
        // dropped.
        let mut torn = whole.clone();
        torn.push_str("4,0.2");
        std::fs::write(&summary, &torn).unwrap();
        let (m, point) = resume(dir.path()).unwrap();
        assert_eq!(m.trials(), 3);
        let mut results = ResultsDir::resume(dir.path(), point).unwrap();
        results.record_trial(row(4), None, &memory(4)).unwrap();
        let text = std::fs::read_to_string(&summary).unwrap();
        assert_eq!(text, format!("{whole}4,0.25,0.5,0.1,0.2\n"));
    }

    #[test]
    fn a_memory_from_elsewhere_needs_the_rows_it_counts_unless_the_directory_is_new() {
        let dir = crashed(3, 3, Some(3));
        let other = tempfile::tempdir().unwrap();
        let elsewhere = other.path().join("m.json");
        memory(5).save(&elsewhere).unwrap();
        let err = ResultsDir::resume_point(dir.path(), 2, &elsewhere)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("up to trial 3") && err.contains("5 completed"),
            "{err}"
        );
        assert!(err.contains("the directory the memory came from"), "{err}");
        // The directory's slots are not this memory's.
        memory(2).save(&elsewhere).unwrap();
        let (m, _) = ResultsDir::resume_point(dir.path(), 2, &elsewhere).unwrap();
        assert_eq!(m.trials(), 2);
        // A fresh directory resumed from a memory elsewhere starts an empty summary.
        let fresh = other.path().join("fresh");
        let (m, point) = ResultsDir::resume_point(&fresh, 2, &elsewhere).unwrap();
        assert_eq!(m.trials(), 2);
        assert!(ResultsDir::resume(&fresh, point).unwrap().rows().is_empty());
    }

    #[test]
    fn the_slots_move_the_memory_on_when_the_directory_holds_their_trials() {
        // After a kill: memory.json at the checkpoint of trial 2, the slots at trials 4, 5.
        let dir = crashed(5, 2, Some(5));
        let (m, point) = resume(dir.path()).unwrap();
        assert_eq!((m, point.recovered()), (memory(5), None));
        // What a crash of the OS can leave of trials 3..=5: a summary cut inside row 4 or
        // zeros at its end, an empty trial file 5, slots of zeros.
        type Damage = fn(&Path);
        let cases: [(&str, Damage, Option<&str>); 4] = [
            (
                "summary cut",
                |d| {
                    let path = d.join("summary.csv");
                    let text = std::fs::read_to_string(&path).unwrap();
                    let cut = text.find("\n4,").unwrap() + 4;
                    std::fs::write(&path, &text[..cut]).unwrap();
                },
                Some("rows up to trial 3, then line 5 is damaged (the line is cut short"),
            ),
            (
                "summary zeros",
                |d| {
                    let path = d.join("summary.csv");
                    let mut bytes = std::fs::read(&path).unwrap();
                    let at = bytes.len() - 10;
                    bytes[at..].fill(0);
                    std::fs::write(&path, bytes).unwrap();
                },
                Some("rows up to trial 4"),
            ),
            (
                "trial file empty",
                |d| std::fs::write(d.join("trials/trial_0005.csv"), "").unwrap(),
                Some("trial_0005.csv is damaged"),
            ),
            (
                "slots of zeros",
                |d| std::fs::write(d.join("memory.slots"), vec![0; 4096]).unwrap(),
                None,
            ),
        ];
        for (case, damage, why) in cases {
            let dir = crashed(5, 2, Some(5));
            damage(dir.path());
            let (m, point) = resume(dir.path()).unwrap();
            assert_eq!(m, memory(2), "{case}");
            match (point.recovered(), why) {
                (Some(note), Some(why)) => {
                    assert!(note.contains(why), "{case}: {note}");
                    assert!(note.contains("memory.slots (trial 5) cannot be trusted"));
                    assert!(note.contains("memory.json (trial 2) instead"), "{note}");
                }
                (None, None) => {}
                (note, _) => panic!("{case}: {note:?}"),
            }
            let mut results = ResultsDir::resume(dir.path(), point).unwrap();
            assert_eq!(results.rows(), &[row(1), row(2)], "{case}");
            let (record, measured) = samples();
            for t in 3..=5 {
                let sampled = is_sampled_trial(t, u64::MAX).then_some((&record, &measured));
                results.record_trial(row(t), sampled, &memory(t)).unwrap();
            }
            results.finish().unwrap();
            let (m, point) = resume(dir.path()).unwrap();
            assert_eq!((m.trials(), point.recovered()), (5, None), "{case}");
            assert!(!dir.path().join(SLOTS).exists());
        }
    }

    #[test]
    fn a_resume_the_slots_moved_on_saves_the_memory_even_without_a_trial() {
        let dir = crashed(5, 2, Some(5));
        let (m, point) = resume(dir.path()).unwrap();
        assert_eq!(m.trials(), 5);
        let mut results = ResultsDir::resume(dir.path(), point).unwrap();
        results.finish().unwrap();
        assert_eq!(
            TrialMemory::load(&results.memory_path()).unwrap(),
            memory(5)
        );
        assert!(!results.slots_path().exists());
    }

    #[test]
    fn a_resume_with_nothing_to_trust_says_what_to_do() {
        let dir = crashed(3, 3, None);
        let summary = dir.path().join("summary.csv");
        let text = std::fs::read_to_string(&summary).unwrap();
        std::fs::write(&summary, &text[..text.len() - 3]).unwrap();
        let err = resume(dir.path()).unwrap_err().to_string();
        assert!(err.contains("rows up to trial 2, then line 4"), "{err}");
        assert!(err.contains("afresh without --memory"), "{err}");
        std::fs::remove_file(dir.path().join("memory.json")).unwrap();
        let err = resume(dir.path()).unwrap_err().to_string();
        assert!(err.contains("memory.json does not exist"), "{err}");
        assert!(err.contains("afresh without --memory"), "{err}");
    }

    #[test]
    fn checkpoints_follow_the_interval_and_finish_removes_the_slots() {
        let dir = tempfile::tempdir().unwrap();
        let mut results = ResultsDir::create(dir.path(), 2)
            .unwrap()
            .sync_interval(Duration::ZERO);
        let saved = results.memory_path();
        for t in 1..=2 {
            results.record_trial(row(t), None, &memory(t)).unwrap();
            assert_eq!(TrialMemory::load(&saved).unwrap(), memory(t));
        }
        results.finish().unwrap();
        assert!(!results.slots_path().exists());
        assert_eq!(TrialMemory::load(&saved).unwrap(), memory(2));

        // Only the first trial of a run is a checkpoint before the interval.
        let mut results = ResultsDir::resume(dir.path(), resume(dir.path()).unwrap().1)
            .unwrap()
            .sync_interval(Duration::MAX);
        for t in 3..=5 {
            results.record_trial(row(t), None, &memory(t)).unwrap();
            assert_eq!(TrialMemory::load(&saved).unwrap(), memory(3));
            assert_eq!(
                read_latest(&results.slots_path(), &memory(3)),
                Some(memory(t))
            );
        }
        results.finish().unwrap();
        assert_eq!(TrialMemory::load(&saved).unwrap(), memory(5));
        assert!(!results.slots_path().exists());
        // A finish without a new trial changes nothing.
        std::fs::write(results.slots_path(), "kept").unwrap();
        results.finish().unwrap();
        assert!(results.slots_path().exists());
    }

    #[test]
    fn unfinished_atomic_writes_of_a_killed_run_are_removed() {
        let dir = crashed(1, 1, None);
        let stale = [
            dir.path().join(".summary.csv.tmp-4242-7"),
            dir.path().join("trials").join(".trial_0002.csv.tmp-4242-8"),
        ];
        for path in &stale {
            std::fs::write(path, "half a fi").unwrap();
        }
        let keep = dir.path().join("notes.tmp-1");
        std::fs::write(&keep, "user file").unwrap();
        let resumed = ResultsDir::resume(dir.path(), resume(dir.path()).unwrap().1).unwrap();
        assert_eq!(resumed.rows(), &[row(1)]);
        assert!(stale.iter().all(|p| !p.exists()));
        assert!(keep.exists(), "only hidden temporary files are removed");
    }

    #[test]
    fn create_removes_an_earlier_experiment() {
        let dir = crashed(1, 1, Some(1));
        // A new experiment keeps them until it has a trial of its own.
        let mut fresh = ResultsDir::create(dir.path(), 2).unwrap();
        assert!(fresh.trial_path(1).exists() && fresh.summary_path().exists());
        assert!(fresh.memory_path().exists() && fresh.slots_path().exists());
        let mut other = memory(1);
        other.feedforward_mut()[1][1] = 7.0;
        fresh.record_trial(row(1), None, &other).unwrap();
        assert!(!fresh.trial_path(1).exists());
        assert_eq!(
            read_latest(&fresh.slots_path(), &memory(0)),
            Some(other.clone())
        );
        assert_eq!(TrialMemory::load(&fresh.memory_path()).unwrap(), other);
        let summary = std::fs::read_to_string(fresh.summary_path()).unwrap();
        assert_eq!(summary.lines().count(), 2, "{summary}");
    }
}
