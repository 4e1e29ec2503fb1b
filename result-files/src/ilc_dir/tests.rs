//! Tests of the results directory: commit, checkpoint, resume.
use super::*;
use crate::memory_slots::read_latest;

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
pub(crate) fn memory(trials: u64) -> TrialMemory {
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
        measured: None,
        parameters: Vec::new(),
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
    let mut results = ResultsDir::create(dir.path(), SummaryColumns::errors(2)).unwrap();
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
    ResultsDir::resume_point(dir, &SummaryColumns::errors(2), &dir.join("memory.json"))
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
    let err = ResultsDir::resume_point(dir.path(), &SummaryColumns::errors(2), &elsewhere)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("up to trial 3") && err.contains("5 completed"),
        "{err}"
    );
    assert!(err.contains("the directory the memory came from"), "{err}");
    // The directory's slots are not this memory's.
    memory(2).save(&elsewhere).unwrap();
    let (m, _) =
        ResultsDir::resume_point(dir.path(), &SummaryColumns::errors(2), &elsewhere).unwrap();
    assert_eq!(m.trials(), 2);
    // A fresh directory resumed from a memory elsewhere starts an empty summary.
    let fresh = other.path().join("fresh");
    let (m, point) =
        ResultsDir::resume_point(&fresh, &SummaryColumns::errors(2), &elsewhere).unwrap();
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
    let mut results = ResultsDir::create(dir.path(), SummaryColumns::errors(2))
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
    let mut fresh = ResultsDir::create(dir.path(), SummaryColumns::errors(2)).unwrap();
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

#[test]
fn a_summary_with_measured_and_parameter_columns_resumes_as_the_plain_one() {
    let columns = SummaryColumns::errors(2)
        .with_measured()
        .with_parameters(vec!["joint1.fc".into()]);
    let full = |t: u64| SummaryRow {
        measured: Some(controller::TrialMetrics {
            error_l1: 2.0 / t as f64,
            error_max: 0.7,
            error_rms: vec![0.3, 0.4],
        }),
        parameters: vec![2.0 + 0.02 * t as f64],
        ..row(t)
    };
    let dir = tempfile::tempdir().unwrap();
    let mut results = ResultsDir::create(dir.path(), columns.clone()).unwrap();
    for t in 1..=3 {
        results.record_trial(full(t), None, &memory(t)).unwrap();
    }
    results.finish().unwrap();
    // A kill inside row 3's measured columns; the memory is at trial 2.
    memory(2).save(&results.memory_path()).unwrap();
    let summary = results.summary_path();
    let whole = std::fs::read_to_string(&summary).unwrap();
    let cut = whole.rfind(",0.7,").unwrap();
    std::fs::write(&summary, &whole[..cut]).unwrap();
    let memory_path = results.memory_path();
    let (m, point) = ResultsDir::resume_point(dir.path(), &columns, &memory_path).unwrap();
    assert_eq!(m.trials(), 2);
    let mut resumed = ResultsDir::resume(dir.path(), point).unwrap();
    assert_eq!(
        resumed.rows(),
        &[full(1), full(2)],
        "read back, parameters and all"
    );
    resumed.record_trial(full(3), None, &memory(3)).unwrap();
    resumed.finish().unwrap();
    assert_eq!(std::fs::read_to_string(&summary).unwrap(), whole);
    // The plain columns are another summary.
    let plain = SummaryColumns::errors(2);
    let err = ResultsDir::resume_point(dir.path(), &plain, &memory_path).unwrap_err();
    assert!(err.to_string().contains("line 1: header is"), "{err}");
}
