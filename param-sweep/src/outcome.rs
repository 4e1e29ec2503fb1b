//! What one parameter set gave ([`SetOutcome`]) and its row of `sweep.csv` ([`SweepRow`]),
//! with the convergence criterion ([`converged`]).

/// The result of running one parameter set.
#[derive(Debug, Clone, PartialEq)]
pub struct SetOutcome {
    /// Set index.
    pub index: u64,
    /// Parameter values, in `--param` order.
    pub values: Vec<f64>,
    /// error_l1 of each completed trial (trial 1 first).
    pub error_l1: Vec<f64>,
    /// Whether every trial of the set completed.
    pub all_trials: bool,
    /// Why the set failed, if it did: before its last trial (set-up or a failed trial), or
    /// after it, in ending the plant (then `all_trials` holds, and its results are kept).
    pub failure: Option<String>,
}

/// One row of `sweep.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// Set index.
    pub set: u64,
    /// Parameter values, in `--param` order.
    pub values: Vec<f64>,
    /// error_l1 of trial 1, if it completed.
    pub error_l1_first: Option<f64>,
    /// error_l1 of trial 10, if it completed.
    pub error_l1_10: Option<f64>,
    /// error_l1 of the last trial, if every trial completed.
    pub error_l1_final: Option<f64>,
    /// error_l1(final) / error_l1(1), if every trial completed.
    pub reduction: Option<f64>,
    /// See [`converged`]; false for a set whose trials did not all complete.
    pub converged: bool,
    /// Empty when the set completed, else why it failed (after all its trials when
    /// `error_l1_final` is there).
    pub failure: String,
}

/// The trials over whose tail error_l1 must not increase: the last ⌈n/10⌉, at least 2 (at
/// most n).
pub fn tail_length(trials: usize) -> usize {
    trials.div_ceil(10).max(2).min(trials)
}

/// Whether a set whose trials gave `error_l1` (trial 1 first) has converged: at least two
/// trials, error_l1(final)/error_l1(1) ≤ `ratio`, and error_l1(k + 1) ≤ error_l1(k) for every
/// pair of consecutive trials in the tail ([`tail_length`]). All values must be finite.
pub fn converged(error_l1: &[f64], ratio: f64) -> bool {
    let n = error_l1.len();
    if n < 2 || error_l1.iter().any(|e| !e.is_finite()) {
        return false;
    }
    let reduced = error_l1[n - 1] / error_l1[0] <= ratio;
    let tail = &error_l1[n - tail_length(n)..];
    reduced && tail.windows(2).all(|w| w[1] <= w[0])
}

impl SweepRow {
    /// The row of `outcome`, with `ratio` the convergence threshold.
    pub fn new(outcome: &SetOutcome, ratio: f64) -> Self {
        let e = &outcome.error_l1;
        let complete = outcome.all_trials;
        let last = e.last().copied().filter(|_| complete);
        Self {
            set: outcome.index,
            values: outcome.values.clone(),
            error_l1_first: e.first().copied(),
            error_l1_10: e.get(9).copied(),
            error_l1_final: last,
            reduction: last.zip(e.first()).map(|(l, f)| l / f),
            converged: complete && converged(e, ratio),
            failure: outcome.failure.clone().unwrap_or_default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tail_is_a_tenth_rounded_up_at_least_two() {
        assert_eq!(
            [1, 2, 5, 10, 11, 100, 101].map(tail_length),
            [1, 2, 2, 2, 2, 10, 11]
        );
    }

    #[test]
    fn convergence_needs_the_ratio_and_a_non_increasing_tail() {
        let geometric: Vec<f64> = (0..100).map(|k| 0.26 * 0.9f64.powi(k)).collect();
        // 0.9^99 = 3.0e-5 <= 1/500.
        assert!(converged(&geometric, 1.0 / 500.0));
        assert!(!converged(&geometric, 1e-5));
        let mut bump = geometric.clone();
        bump[95] = bump[94] * 1.000001; // an increase inside the last 10 trials
        assert!(!converged(&bump, 1.0 / 500.0));
        let mut early = geometric.clone();
        early[50] = early[49] * 2.0; // an increase before the tail does not count
        assert!(converged(&early, 1.0 / 500.0));
        assert!(!converged(&geometric[..1], 1.0));
        let mut nan = geometric;
        nan[3] = f64::NAN;
        assert!(!converged(&nan, 1.0));
    }

    #[test]
    fn rows_of_complete_and_failed_sets() {
        let errors: Vec<f64> = (1..=12).map(|k| 1.0 / k as f64).collect();
        let mut outcome = SetOutcome {
            index: 4,
            values: vec![1.5],
            error_l1: errors,
            all_trials: true,
            failure: None,
        };
        let row = SweepRow::new(&outcome, 0.1);
        assert_eq!(row.error_l1_first, Some(1.0));
        assert_eq!(row.error_l1_10, Some(0.1));
        assert_eq!(row.error_l1_final, Some(1.0 / 12.0));
        assert_eq!(row.reduction, Some(1.0 / 12.0));
        assert!(row.converged && row.failure.is_empty());
        // All trials, then ending the plant failed: the results are kept.
        outcome.failure = Some("fmi2Terminate failed".into());
        let row = SweepRow::new(&outcome, 0.1);
        assert_eq!(row.error_l1_final, Some(1.0 / 12.0));
        assert!(row.converged && row.failure == "fmi2Terminate failed");
        outcome.all_trials = false;
        outcome.failure = Some("do_step failed".into());
        let row = SweepRow::new(&outcome, 0.1);
        assert_eq!(
            (row.error_l1_final, row.reduction, row.converged),
            (None, None, false)
        );
        assert_eq!(row.error_l1_10, Some(0.1));
        assert_eq!(row.failure, "do_step failed");
    }
}
