//! The results directory of an ILC experiment and how it is kept consistent across kills
//! and resumes.
//!
//! ```text
//! DIR/summary.csv            one row per completed trial (see [`super::summary`])
//! DIR/memory.json            the controller's trial memory after the last completed trial
//! DIR/trials/trial_NNNN.csv  samples of selected trials (see [`is_sampled_trial`])
//! DIR/error_vs_trial.png     error_l1 against trial, log scale
//! DIR/errors.png, inputs.png e and τ over time for the sampled trials
//! ```
//!
//! After every trial the trial file (if sampled), then `summary.csv`, then `memory.json` are
//! each replaced atomically, in this order. A process killed at any instant therefore leaves
//! a memory of m trials and a summary of m or m + 1 rows; on resume, rows after trial m are
//! dropped (trial m + 1 is simply run again, deterministically giving the same row).

use super::plots::{plot_error_vs_trial, plot_trial_samples, TrialSignal};
use super::summary::{read_summary, write_summary, SummaryError, SummaryRow};
use super::trial_csv::{read_trial_series, write_trial_csv, Measured};
use atomic_write::{remove_if_present, write_atomically};
use controller::{ControllerError, TrialMemory, TrialRecord};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why the results directory could not be prepared or written.
#[derive(Debug, thiserror::Error)]
pub enum ResultsError {
    /// A directory could not be created or listed, or a stale file not removed.
    #[error("cannot prepare results directory {path}: {source}")]
    Dir {
        /// The directory or file.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// An existing `summary.csv` is unreadable or malformed.
    #[error(transparent)]
    Summary(#[from] SummaryError),
    /// The existing summary does not fit the memory being resumed.
    #[error("{path} has rows up to trial {last} but the trial memory has {trials} completed trials; resume into the directory the memory came from or a fresh one")]
    SummaryBehind {
        /// The summary file.
        path: PathBuf,
        /// Last trial in the summary.
        last: u64,
        /// Completed trials in the memory.
        trials: u64,
    },
    /// Saving the trial memory failed.
    #[error(transparent)]
    Memory(#[from] ControllerError),
    /// Writing a results file failed.
    #[error(transparent)]
    Write(#[from] atomic_write::WriteError),
}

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
    n_joints: usize,
    rows: Vec<SummaryRow>,
    /// Whether the files of an earlier experiment are still to be removed (by the first
    /// [`ResultsDir::record_trial`] of a new one).
    earlier: bool,
}

impl ResultsDir {
    /// Prepares `dir` for a new experiment: creates it and `trials/`. The files of an
    /// earlier experiment there (`summary.csv`, `memory.json`, `trials/trial_*.csv`, plots)
    /// are removed when the first trial is recorded, so a run that fails or is stopped
    /// before it completes a trial leaves them as they were.
    pub fn create(dir: &Path, n_joints: usize) -> Result<Self, ResultsError> {
        Ok(Self {
            earlier: true,
            ..Self::open(dir, n_joints)?
        })
    }

    /// Removes the files of an earlier experiment.
    fn remove_earlier(&self) -> Result<(), ResultsError> {
        let stale = [
            self.summary_path(),
            self.memory_path(),
            self.dir.join("error_vs_trial.png"),
            self.dir.join("errors.png"),
            self.dir.join("inputs.png"),
        ];
        for path in stale.iter().chain(&self.trial_files()?) {
            remove_if_present(path).map_err(|source| ResultsError::Dir {
                path: path.clone(),
                source,
            })?;
        }
        Ok(())
    }

    /// Opens `dir` to continue an experiment whose memory has `completed` trials: keeps the
    /// summary rows of trials 1..=`completed` (dropping any later row, see the
    /// [module docs](self)). A directory without a summary starts a new one whose first row
    /// will be trial `completed` + 1.
    pub fn resume(dir: &Path, n_joints: usize, completed: u64) -> Result<Self, ResultsError> {
        let mut results = Self::open(dir, n_joints)?;
        let path = results.summary_path();
        if path.exists() {
            let mut rows = read_summary(&path, n_joints)?;
            let last = rows.last().map_or(0, |r| r.trial);
            if last < completed {
                return Err(ResultsError::SummaryBehind {
                    path,
                    last,
                    trials: completed,
                });
            }
            rows.retain(|r| r.trial <= completed);
            results.rows = rows;
        }
        Ok(results)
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
        })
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
        self.dir.join("memory.json")
    }

    /// `DIR/trials/trial_NNNN.csv` for `trial` (at least four digits).
    pub fn trial_path(&self, trial: u64) -> PathBuf {
        self.dir
            .join("trials")
            .join(format!("trial_{trial:04}.csv"))
    }

    /// The summary rows so far (in trial order).
    pub fn rows(&self) -> &[SummaryRow] {
        &self.rows
    }

    /// Persists one completed trial: its samples (if `samples` is given), the summary with
    /// the new `row`, then `memory` (already updated by the learning law), each atomically.
    /// The first trial of a new experiment first removes the earlier one's files.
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
        if let Some((record, measured)) = samples {
            write_atomically(&self.trial_path(row.trial), |out: &mut dyn Write| {
                write_trial_csv(out, record, measured)
            })?;
        }
        self.rows.push(row);
        let (n, rows) = (self.n_joints, &self.rows);
        write_atomically(&self.summary_path(), |out: &mut dyn Write| {
            write_summary(out, n, rows)
        })?;
        memory.save(&self.memory_path())?;
        Ok(())
    }

    /// Trial CSV files present in `trials/`, sorted by trial number.
    fn trial_files(&self) -> Result<Vec<PathBuf>, ResultsError> {
        Ok(self
            .sampled_trials()?
            .into_iter()
            .map(|t| self.trial_path(t))
            .collect())
    }

    /// Trial numbers with a file in `trials/`, ascending.
    fn sampled_trials(&self) -> Result<Vec<u64>, ResultsError> {
        let trials = self.dir.join("trials");
        let entries = std::fs::read_dir(&trials).map_err(|source| ResultsError::Dir {
            path: trials.clone(),
            source,
        })?;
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
        Ok(found)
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
        match self.sampled_trials() {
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

/// Removes the temporary files of atomic writes that a killed run left in `dir`
/// (`.<name>.tmp-<pid>-<n>`, see [`write_atomically`]); their targets still hold the
/// previous complete content.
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
mod tests {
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

    fn memory() -> TrialMemory {
        let settings =
            controller::IlcSettings::paper().memory_settings(&controller::PaperTrajectory::new());
        TrialMemory::new(settings, 2, 3, 0.5).unwrap()
    }

    fn row(trial: u64) -> SummaryRow {
        SummaryRow {
            trial,
            error_l1: 1.0 / trial as f64,
            error_max: 0.5,
            error_rms: vec![0.1, 0.2],
        }
    }

    #[test]
    fn resume_drops_rows_after_the_memory_and_rejects_a_summary_behind_it() {
        let dir = tempfile::tempdir().unwrap();
        let mut results = ResultsDir::create(dir.path(), 2).unwrap();
        for t in 1..=3 {
            results.record_trial(row(t), None, &memory()).unwrap();
        }
        // A kill between summary and memory writes: memory says 2 trials, summary has 3.
        let resumed = ResultsDir::resume(dir.path(), 2, 2).unwrap();
        assert_eq!(resumed.rows(), &[row(1), row(2)]);
        let err = ResultsDir::resume(dir.path(), 2, 5)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("up to trial 3") && err.contains("5 completed"),
            "{err}"
        );
        // A fresh directory resumed from a memory elsewhere starts an empty summary.
        let other = tempfile::tempdir().unwrap();
        assert!(ResultsDir::resume(other.path(), 2, 7)
            .unwrap()
            .rows()
            .is_empty());
    }

    #[test]
    fn unfinished_atomic_writes_of_a_killed_run_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        let mut results = ResultsDir::create(dir.path(), 2).unwrap();
        results.record_trial(row(1), None, &memory()).unwrap();
        let stale = [
            dir.path().join(".summary.csv.tmp-4242-7"),
            dir.path().join("trials").join(".trial_0002.csv.tmp-4242-8"),
        ];
        for path in &stale {
            std::fs::write(path, "half a fi").unwrap();
        }
        let keep = dir.path().join("notes.tmp-1");
        std::fs::write(&keep, "user file").unwrap();
        let resumed = ResultsDir::resume(dir.path(), 2, 1).unwrap();
        assert_eq!(resumed.rows(), &[row(1)]);
        assert!(stale.iter().all(|p| !p.exists()));
        assert!(keep.exists(), "only hidden temporary files are removed");
    }

    #[test]
    fn create_removes_an_earlier_experiment() {
        let dir = tempfile::tempdir().unwrap();
        let mut results = ResultsDir::create(dir.path(), 2).unwrap();
        let mut record = TrialRecord::new(2, 0.5, 3).unwrap();
        let mut measured = Measured::new(2, 3);
        for k in 0..3 {
            record
                .push(k as f64 * 0.5, &[0.0, 0.0], &[0.0, 0.0], &[0.0, 0.0])
                .unwrap();
            measured.push(&[0.0, 0.0], &[0.0, 0.0]);
        }
        results
            .record_trial(row(1), Some((&record, &measured)), &memory())
            .unwrap();
        assert!(results.trial_path(1).exists() && results.memory_path().exists());
        // A new experiment keeps them until it has a trial of its own.
        let mut fresh = ResultsDir::create(dir.path(), 2).unwrap();
        assert!(fresh.trial_path(1).exists() && fresh.summary_path().exists());
        assert!(fresh.memory_path().exists());
        fresh.record_trial(row(1), None, &memory()).unwrap();
        assert!(!fresh.trial_path(1).exists());
        let summary = std::fs::read_to_string(fresh.summary_path()).unwrap();
        assert_eq!(summary.lines().count(), 2, "{summary}");
    }
}
