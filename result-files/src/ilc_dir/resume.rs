//! Where an experiment resumes: the memory named, moved forward by `memory.slots` when the
//! summary and the trial files hold its trials (see the [module docs](super)).

use super::error::{OTHER_DIRECTORY, START_AFRESH};
use super::{
    is_sampled_trial, sampled_trials, trial_path, ResultsDir, ResultsError, MEMORY, SLOTS,
};
use crate::memory_slots::read_latest;
use crate::summary::{scan_summary, SummaryColumns, SummaryRow, SummaryScan};
use crate::trial_csv::read_trial_series;
use controller::TrialMemory;
use std::path::Path;

/// Where a resumed experiment starts ([`ResultsDir::resume_point`]): the summary rows that
/// go with the memory, and why `memory.slots` was not taken, if it was not.
#[derive(Debug)]
pub struct ResumePoint {
    columns: SummaryColumns,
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

impl ResultsDir {
    /// Finds where an experiment in `dir` whose summary has `columns` (a summary of other
    /// columns is an error) resumes from the memory file `memory` (see the
    /// [module docs](super)) and loads that memory; reads only. A memory from elsewhere is
    /// used as it is: the summary rows after its trial count are dropped, and a directory
    /// without a summary starts a new one whose first row is the memory's next trial. The
    /// directory's own `memory.json` is moved forward by `memory.slots` when the summary and
    /// the trial files hold the trials of the slot.
    pub fn resume_point(
        dir: &Path,
        columns: &SummaryColumns,
        memory: &Path,
    ) -> Result<(TrialMemory, ResumePoint), ResultsError> {
        let summary_path = dir.join("summary.csv");
        let scan = match summary_path.try_exists() {
            Ok(true) => Some(scan_summary(&summary_path, columns)?),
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
            columns: columns.clone(),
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
            ..Self::open(dir, point.columns)?
        })
    }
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
