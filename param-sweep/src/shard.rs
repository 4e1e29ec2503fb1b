//! [`Shard`]: the K-th of N disjoint slices of a sweep's sets.

use crate::spec::SweepError;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Shard `k` of `count` (1 ≤ k ≤ count): the sets whose index i has i mod count = k − 1
/// (round robin). Shard 1/1 is the whole sweep. Read from a manifest, it is checked as
/// [`Shard::new`] checks it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "ShardFields")]
pub struct Shard {
    /// K, 1-based.
    pub k: u64,
    /// N, the number of shards.
    pub count: u64,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { k: 1, count: 1 };

    /// Shard `k` of `count`; errors unless 1 ≤ k ≤ count.
    pub fn new(k: u64, count: u64) -> Result<Self, SweepError> {
        if count == 0 || k == 0 || k > count {
            return Err(SweepError::Option {
                option: format!("--shard {k}/{count}"),
                reason: "expected K/N with 1 ≤ K ≤ N".into(),
            });
        }
        Ok(Self { k, count })
    }

    /// Whether set `index` belongs to this shard.
    pub fn contains(&self, index: u64) -> bool {
        index % self.count == self.k - 1
    }

    /// The indices of this shard's sets among `sets` sets, ascending.
    pub fn indices(&self, sets: u64) -> impl Iterator<Item = u64> {
        (self.k - 1..sets).step_by(self.count as usize)
    }
}

/// A shard as a manifest holds it, before [`Shard::new`]'s check.
#[derive(Deserialize)]
struct ShardFields {
    k: u64,
    count: u64,
}

impl TryFrom<ShardFields> for Shard {
    type Error = String;

    fn try_from(fields: ShardFields) -> Result<Self, String> {
        Shard::new(fields.k, fields.count).map_err(|e| e.to_string())
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.k, self.count)
    }
}

impl FromStr for Shard {
    type Err = SweepError;

    /// Parses `K/N`.
    fn from_str(text: &str) -> Result<Self, SweepError> {
        let fail = || SweepError::Option {
            option: format!("--shard {text}"),
            reason: "expected K/N with whole numbers 1 ≤ K ≤ N (e.g. 2/8)".into(),
        };
        let (k, n) = text.split_once('/').ok_or_else(fail)?;
        let k = k.trim().parse().map_err(|_| fail())?;
        let n = n.trim().parse().map_err(|_| fail())?;
        Self::new(k, n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_sets() {
        let sets = 23;
        let mut owner = vec![0; sets as usize];
        for k in 1..=4 {
            let shard = Shard::new(k, 4).unwrap();
            for i in shard.indices(sets) {
                assert!(shard.contains(i));
                owner[i as usize] += 1;
            }
            assert_eq!(
                shard.indices(sets).count() as u64,
                (0..sets).filter(|i| shard.contains(*i)).count() as u64
            );
        }
        assert!(owner.iter().all(|&o| o == 1), "{owner:?}");
        assert_eq!(Shard::ALL.indices(3).collect::<Vec<_>>(), [0, 1, 2]);
        assert!(Shard::new(5, 4).is_err() && Shard::new(0, 4).is_err());
    }

    #[test]
    fn parses_k_of_n_and_rejects_the_rest() {
        assert_eq!("2/8".parse::<Shard>().unwrap(), Shard { k: 2, count: 8 });
        for bad in ["0/3", "4/3", "1/0", "3", "a/b", "-1/2"] {
            let err = bad.parse::<Shard>().unwrap_err().to_string();
            assert!(err.contains(&format!("--shard {bad}")), "{err}");
        }
    }
}
