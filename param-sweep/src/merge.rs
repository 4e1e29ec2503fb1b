//! Joining the shards of a sweep ([`merge_shards`]).

use crate::manifest::Manifest;
use crate::outcome::SweepRow;
use crate::results::{read_results, write_results};
use crate::shard::Shard;
use crate::spec::SweepError;
use std::path::{Path, PathBuf};

/// Reads the shard directories `dirs` and writes the whole sweep to `out` (table,
/// manifest with shard 1/1, plot). The shards must have the same spec hash and shard count
/// N and together be shards 1..=N, each exactly once, and each shard's table must agree
/// with its spec ([`read_results`]). Returns the merged manifest and rows
/// and the reason the plot could not be drawn, if it could not.
pub fn merge_shards(
    dirs: &[PathBuf],
    out: &Path,
) -> Result<(Manifest, Vec<SweepRow>, Option<String>), SweepError> {
    let Some(first_dir) = dirs.first() else {
        return Err(SweepError::Merge("no shard directories given".into()));
    };
    let shards = dirs
        .iter()
        .map(|d| read_results(d))
        .collect::<Result<Vec<_>, _>>()?;
    let first = shards[0].0.clone();
    let count = first.shard.count;
    let mut seen: Vec<Option<&PathBuf>> = vec![None; count as usize];
    for (dir, (manifest, _)) in dirs.iter().zip(&shards) {
        if manifest.spec_hash != first.spec_hash {
            return Err(SweepError::Merge(format!(
                "{} is from another sweep (spec hash {}) than {} (spec hash {})",
                dir.display(),
                manifest.spec_hash,
                first_dir.display(),
                first.spec_hash
            )));
        }
        if manifest.shard.count != count {
            return Err(SweepError::Merge(format!(
                "{} is shard {} but {} is shard {}: the shard counts differ",
                dir.display(),
                manifest.shard,
                first_dir.display(),
                first.shard
            )));
        }
        let slot = &mut seen[manifest.shard.k as usize - 1];
        if let Some(other) = slot {
            return Err(SweepError::Merge(format!(
                "shard {} is given twice: {} and {}",
                manifest.shard,
                other.display(),
                dir.display()
            )));
        }
        *slot = Some(dir);
    }
    let missing: Vec<String> = (1..=count)
        .filter(|k| seen[*k as usize - 1].is_none())
        .map(|k| format!("{k}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(SweepError::Merge(format!(
            "shard(s) {} missing",
            missing.join(", ")
        )));
    }
    let mut rows: Vec<SweepRow> = shards.into_iter().flat_map(|(_, rows)| rows).collect();
    rows.sort_by_key(|r| r.set);
    let manifest = Manifest::new(first.spec, first.sets, Shard::ALL);
    let plot = write_results(out, &manifest, &rows)?;
    Ok((manifest, rows, plot))
}
