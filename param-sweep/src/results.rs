//! A sweep's results directory: `sweep.csv`, `sweep.json` and `sweep.png`, written and read
//! together.

use crate::manifest::{Manifest, SWEEP_JSON};
use crate::outcome::SweepRow;
use crate::plot::plot_sweep;
use crate::spec::SweepError;
use crate::table::{read_sweep_csv, write_sweep_csv, PartialTable, SWEEP_CSV, SWEEP_CSV_PARTIAL};
use atomic_write::remove_if_present;
use std::path::Path;

/// File name of the plot in a results directory.
pub const SWEEP_PNG: &str = "sweep.png";

/// Makes `dir` ready to receive results: creates it (and its parents) if needed and checks
/// that a file can be created in it, with a probe file that is removed again. Nothing else in
/// `dir` is touched ([`start_results`] removes an earlier sweep's files).
pub fn prepare_results_dir(dir: &Path) -> Result<(), SweepError> {
    let fail = |reason: String| SweepError::File {
        path: dir.to_owned(),
        reason,
    };
    if dir.exists() && !dir.is_dir() {
        return Err(fail(
            "cannot be the results directory: it exists and is not a directory".into(),
        ));
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| fail(format!("cannot create the results directory: {e}")))?;
    let probe = dir.join(format!(".sweep-probe-{}", std::process::id()));
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(|e| fail(format!("cannot write in the results directory: {e}")))?;
    // The probe is empty and ours; failing to remove it leaves a harmless hidden file.
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Starts the results of a sweep with parameters `names` in `dir`, when its sets are about to
/// run: prepares `dir` ([`prepare_results_dir`]), removes an earlier sweep's table, manifest
/// and plot (so that a sweep that does not complete never leaves them looking like its own
/// results) and creates the [`PartialTable`] its rows go to as they complete.
pub fn start_results(dir: &Path, names: &[String]) -> Result<PartialTable, SweepError> {
    prepare_results_dir(dir)?;
    for name in [SWEEP_CSV, SWEEP_JSON, SWEEP_PNG] {
        let path = dir.join(name);
        remove_if_present(&path).map_err(|e| SweepError::File {
            path: path.clone(),
            reason: format!("cannot remove the earlier sweep's file: {e}"),
        })?;
    }
    PartialTable::create(&dir.join(SWEEP_CSV_PARTIAL), names)
}

/// Prepares `dir` ([`prepare_results_dir`]) and writes the table, the manifest and the plot,
/// each atomically (the table first, so a manifest always describes a complete table).
/// Returns the reason the plot could not be drawn, if it could not (the data files are
/// written regardless, and an earlier plot in `dir` is removed).
pub fn write_results(
    dir: &Path,
    manifest: &Manifest,
    rows: &[SweepRow],
) -> Result<Option<String>, SweepError> {
    prepare_results_dir(dir)?;
    write_sweep_csv(&dir.join(SWEEP_CSV), &manifest.spec.param_names(), rows)?;
    manifest.write(dir)?;
    let png = dir.join(SWEEP_PNG);
    let problem = plot_sweep(&png, &manifest.spec, rows).err();
    if problem.is_some() {
        // No plot of this sweep: an earlier sweep's must not stay beside its table.
        remove_if_present(&png).map_err(|e| SweepError::File {
            path: png.clone(),
            reason: format!("cannot remove the earlier sweep's plot: {e}"),
        })?;
    }
    Ok(problem)
}

/// Reads the manifest and the table of `dir`, checking the table against the manifest's
/// spec ([`read_sweep_csv`]: set indices, parameter values, finite numbers) and that it holds
/// exactly the sets of the manifest's shard, in order.
pub fn read_results(dir: &Path) -> Result<(Manifest, Vec<SweepRow>), SweepError> {
    let manifest = Manifest::read(dir)?;
    let path = dir.join(SWEEP_CSV);
    let rows = read_sweep_csv(&path, &manifest)?;
    let expected: Vec<u64> = manifest.shard.indices(manifest.sets).collect();
    let found: Vec<u64> = rows.iter().map(|r| r.set).collect();
    if found != expected {
        let first_difference = expected
            .iter()
            .zip(&found)
            .position(|(a, b)| a != b)
            .unwrap_or(expected.len().min(found.len()));
        return Err(SweepError::File {
            path,
            reason: format!(
                "holds {} sets, but shard {} of a {}-set sweep has {}; first difference at row \
                 {} (expected set {}, found {})",
                found.len(),
                manifest.shard,
                manifest.sets,
                expected.len(),
                first_difference + 1,
                expected
                    .get(first_difference)
                    .map_or("none".into(), u64::to_string),
                found
                    .get(first_difference)
                    .map_or("none".into(), u64::to_string),
            ),
        });
    }
    Ok((manifest, rows))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preparing_keeps_earlier_results_and_refuses_a_file() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("a/b");
        prepare_results_dir(&dir).unwrap();
        assert!(dir.is_dir());
        std::fs::write(dir.join(SWEEP_CSV), "earlier\n").unwrap();
        prepare_results_dir(&dir).unwrap();
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left, [SWEEP_CSV], "the probe is removed, the table kept");
        assert_eq!(
            std::fs::read_to_string(dir.join(SWEEP_CSV)).unwrap(),
            "earlier\n"
        );
        let file = dir.join(SWEEP_CSV);
        let err = prepare_results_dir(&file).unwrap_err().to_string();
        assert!(err.contains("exists and is not a directory"), "{err}");
        let err = prepare_results_dir(&file.join("c"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("cannot create the results directory"), "{err}");
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "earlier\n");
    }
}
