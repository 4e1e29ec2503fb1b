//! [`SweepSummary`]: the distribution of the reduction ratio over a sweep's sets.

use crate::outcome::SweepRow;

/// Statistics of a sweep's rows.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSummary {
    /// Number of sets.
    pub sets: usize,
    /// Sets whose trials all completed.
    pub completed: usize,
    /// Sets that converged.
    pub converged: usize,
    /// Smallest, median and largest reduction error_l1(final)/error_l1(1) of the completed
    /// sets (the median of an even count is the mean of the middle two), if any completed.
    pub reduction: Option<[f64; 3]>,
}

impl SweepSummary {
    /// The summary of `rows`.
    pub fn of(rows: &[SweepRow]) -> Self {
        let mut reductions: Vec<f64> = rows.iter().filter_map(|r| r.reduction).collect();
        reductions.sort_by(f64::total_cmp);
        let n = reductions.len();
        let reduction = (n > 0).then(|| {
            let median = if n % 2 == 1 {
                reductions[n / 2]
            } else {
                0.5 * (reductions[n / 2 - 1] + reductions[n / 2])
            };
            [reductions[0], median, reductions[n - 1]]
        });
        Self {
            sets: rows.len(),
            completed: rows.iter().filter(|r| r.failure.is_empty()).count(),
            converged: rows.iter().filter(|r| r.converged).count(),
            reduction,
        }
    }

    /// The `n` completed rows with the largest reduction (the least learning), worst first;
    /// failed sets are listed by [`SweepSummary::failed`].
    pub fn worst(rows: &[SweepRow], n: usize) -> Vec<&SweepRow> {
        let mut done: Vec<&SweepRow> = rows.iter().filter(|r| r.reduction.is_some()).collect();
        done.sort_by(|a, b| b.reduction.unwrap().total_cmp(&a.reduction.unwrap()));
        done.truncate(n);
        done
    }

    /// The rows of sets that failed.
    pub fn failed(rows: &[SweepRow]) -> Vec<&SweepRow> {
        rows.iter().filter(|r| !r.failure.is_empty()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(set: u64, reduction: Option<f64>, converged: bool) -> SweepRow {
        SweepRow {
            set,
            values: vec![],
            error_l1_first: Some(1.0),
            error_l1_10: None,
            error_l1_final: reduction,
            reduction,
            converged,
            failure: if reduction.is_some() {
                String::new()
            } else {
                "failed".into()
            },
        }
    }

    #[test]
    fn distribution_worst_and_failed() {
        let rows = [
            row(0, Some(1e-3), true),
            row(1, Some(4e-3), false),
            row(2, None, false),
            row(3, Some(2e-3), true),
            row(4, Some(1e-4), true),
        ];
        let s = SweepSummary::of(&rows);
        assert_eq!((s.sets, s.completed, s.converged), (5, 4, 3));
        assert_eq!(s.reduction, Some([1e-4, 0.5 * (1e-3 + 2e-3), 4e-3]));
        let worst: Vec<u64> = SweepSummary::worst(&rows, 2)
            .iter()
            .map(|r| r.set)
            .collect();
        assert_eq!(worst, [1, 3]);
        assert_eq!(SweepSummary::failed(&rows)[0].set, 2);
        assert_eq!(SweepSummary::of(&rows[2..3]).reduction, None);
    }
}
