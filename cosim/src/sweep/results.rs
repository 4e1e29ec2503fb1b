//! A sweep's results directory: `sweep.csv`, `sweep.json` and `sweep.png`, written and read
//! together.

use super::manifest::Manifest;
use super::outcome::SweepRow;
use super::plot::plot_sweep;
use super::spec::SweepError;
use super::table::{read_sweep_csv, write_sweep_csv, SWEEP_CSV};
use std::path::Path;

/// File name of the plot in a results directory.
pub const SWEEP_PNG: &str = "sweep.png";

/// Creates `dir` if needed and writes the table, the manifest and the plot, each atomically
/// (the table first, so a manifest always describes a complete table). Returns the reason
/// the plot could not be drawn, if it could not (the data files are written regardless).
pub fn write_results(
    dir: &Path,
    manifest: &Manifest,
    rows: &[SweepRow],
) -> Result<Option<String>, SweepError> {
    std::fs::create_dir_all(dir).map_err(|e| SweepError::File {
        path: dir.to_owned(),
        reason: format!("cannot create the results directory: {e}"),
    })?;
    write_sweep_csv(&dir.join(SWEEP_CSV), &manifest.spec.param_names(), rows)?;
    manifest.write(dir)?;
    Ok(plot_sweep(&dir.join(SWEEP_PNG), &manifest.spec, rows).err())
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
