//! The communication grid t_k = k h, k = 0..N, on which controllers run and memories live.

use crate::error::{ControllerError, Result};

/// Relative tolerance for "a time lies on the grid": |t − k h| ≤ `GRID_TOLERANCE` · h.
pub const GRID_TOLERANCE: f64 = 1e-6;

/// The most communication steps one trial or simulation may have. A trial keeps every
/// sample (at N = 10⁷ about 1 GB for two joints), so a step that is far too small is
/// refused up front instead of running out of memory or time.
pub const MAX_STEPS: usize = 10_000_000;

/// Number of communication steps N = T / h for a trial of `duration` T, so the grid has
/// N + 1 samples t_k = k h, k = 0..N.
///
/// Errors if `h` is not positive and finite, T is not a whole number of steps
/// (to within [`GRID_TOLERANCE`] of a step), or N exceeds [`MAX_STEPS`].
pub fn grid_steps(duration: f64, h: f64) -> Result<usize> {
    if !(h.is_finite() && h > 0.0) {
        return Err(ControllerError::InvalidParameter {
            name: "step".into(),
            value: format!("{h:?}"),
            reason: "the communication step must be positive and finite".into(),
        });
    }
    if !(duration.is_finite() && duration > 0.0) {
        return Err(ControllerError::InvalidParameter {
            name: "duration".into(),
            value: format!("{duration:?}"),
            reason: "the trajectory duration must be positive and finite".into(),
        });
    }
    let n = (duration / h).round();
    if n > MAX_STEPS as f64 {
        return Err(ControllerError::InvalidParameter {
            name: "step".into(),
            value: format!("{h:?}"),
            reason: format!(
                "a trajectory of {duration} s would take {n:e} steps, more than the {MAX_STEPS} \
                 a trial may have"
            ),
        });
    }
    if n < 1.0 || (n * h - duration).abs() > GRID_TOLERANCE * h {
        return Err(ControllerError::DurationNotMultiple { duration, h });
    }
    Ok(n as usize)
}

/// Checks that time `t` is the grid time k h of step `k`.
pub(crate) fn check_on_grid(k: usize, t: f64, h: f64) -> Result<()> {
    let expected = k as f64 * h;
    if (t - expected).abs() <= GRID_TOLERANCE * h {
        Ok(())
    } else {
        Err(ControllerError::OffGrid { k, t, expected, h })
    }
}
