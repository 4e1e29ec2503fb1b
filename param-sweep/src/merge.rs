//! Joining the shards of a sweep ([`merge_shards`]).

use crate::manifest::Manifest;
use crate::outcome::SweepRow;
use crate::results::{read_results, write_results};
use crate::shard::Shard;
use crate::spec::SweepError;
use std::collections::BTreeMap;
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
    // By K: a manifest's N is the user's word (it may be 10^18), so nothing is sized by it.
    let mut seen: BTreeMap<u64, &PathBuf> = BTreeMap::new();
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
        if let Some(other) = seen.insert(manifest.shard.k, dir) {
            return Err(SweepError::Merge(format!(
                "shard {} is given twice: {} and {}",
                manifest.shard,
                other.display(),
                dir.display()
            )));
        }
    }
    let absent = count - seen.len() as u64;
    if absent > 0 {
        const LISTED: usize = 10;
        let mut missing: Vec<String> = (1..=count)
            .filter(|k| !seen.contains_key(k))
            .take(LISTED)
            .map(|k| format!("{k}/{count}"))
            .collect();
        if absent > LISTED as u64 {
            missing.push(format!("and {} more", absent - LISTED as u64));
        }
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
