//! Norm-optimal ILC (Amann, Owens and Rogers 1996): the update on the lifted trial
//!
//! ```text
//! v_{i+1} = v_i + γ_i (GᵀG + r I)⁻¹ Gᵀ e_i
//! ```
//!
//! minimises ‖e_{i+1}‖² + r ‖v_{i+1} − v_i‖² for the linearised trial e_{i+1} = e_i − G Δv,
//! where e_i stacks the tracking error of every joint at every communication point
//! t_1..t_N and v the learned feedforward at t_0..t_{N−1} (v(t_N) is never applied and stays
//! as it is). G = ∂q/∂v is the [`Sensitivity`] of the closed loop — with the current-trial
//! PD feedback in it — about a trajectory; the law does not compute it: a master hands it in
//! ([`LearningLaw::set_sensitivity`]) when the law asks ([`LearningLaw::linearise_about`]).
//!
//! With an exact linear model, e_{i+1} = r (GGᵀ + rI)⁻¹ e_i: every singular direction of G
//! with singular value σ shrinks by r / (σ² + r) per trial, so ‖e‖ falls monotonically.
//!
//! # Parameters and schedule
//!
//! - `r` (relative to ‖G‖², the largest eigenvalue of GᵀG; default 1e-8) until trial
//!   `lower_at` (default 6), `r_late` from there on (default 1e-10).
//! - G is linearised about the trial just run after trial 1 and after trials `rebuild` and
//!   `rebuild2` (default 2 and 6; 0 for none), since the friction's reversal instants move
//!   as the arm learns.
//! - `decay`: the update gain γ_i = 1 / (1 + decay · (i − lower_at)) from trial `lower_at`
//!   on (default 0: γ = 1), so noise on the measurement is averaged out instead of learnt.
//! - `noise_decay`: the decay rate used instead in a trial whose measured error is at its
//!   noise floor, rms(e) < 3 σ̂ with σ̂ the white noise estimated from the error's second
//!   differences ([`crate::noise_floor`]; default 0.5). A noise-free trial is far from it
//!   (ratio > 1000), so only noisy runs decay.
//!
//! The factorisation (Cholesky of GᵀG + rI, see [`crate::lifted`]) is made once per G and r
//! and reused by every update. The memory records the feedforward G was last linearised about
//! ([`TrialMemory::linearised_about`]), so a resumed run rebuilds the same G.

use crate::error::{ControllerError, Result};
use crate::law::LearningLaw;
use crate::lifted::{causal_gram, cholesky, cholesky_solve, largest_eigenvalue};
use crate::memory::TrialMemory;
use crate::noise_floor::noise_floor_ratio;
use crate::qfilter::QFilter;
use crate::record::TrialRecord;
use crate::trajectory::Trajectory;
use nalgebra::{DMatrix, DVector};
use std::collections::BTreeMap;
use std::sync::Mutex;

/// The law's registered name.
pub const NORM_OPTIMAL: &str = "norm-optimal";

/// The sensitivity G = ∂q/∂v of a trial's positions to the learned feedforward, lifted: row
/// (m − 1) n + j' is q_{j'}(t_m), m = 1..N; column k n + j is v_j(t_k), k = 0..N − 1 (n
/// joints, N steps). A causal system has G block lower-triangular (q(t_m) depends on v(t_k)
/// only for k < m).
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    n_joints: usize,
    matrix: DMatrix<f64>,
    about: Vec<Vec<f64>>,
}

impl Sensitivity {
    /// G for `n_joints` joints as `matrix` (nN × nN), linearised about the feedforward
    /// `about` (per joint, N + 1 samples). Errors on a shape mismatch or a non-finite entry.
    pub fn new(n_joints: usize, matrix: DMatrix<f64>, about: Vec<Vec<f64>>) -> Result<Self> {
        let invalid = |reason: String| ControllerError::InvalidParameter {
            name: "sensitivity".into(),
            value: format!("{} × {} matrix", matrix.nrows(), matrix.ncols()),
            reason,
        };
        let samples = about.first().map_or(0, Vec::len);
        let size = n_joints * samples.saturating_sub(1);
        if n_joints == 0 || about.len() != n_joints || about.iter().any(|v| v.len() != samples) {
            return Err(invalid(format!(
                "the feedforward it was linearised about must have {n_joints} joints of equal length"
            )));
        }
        if matrix.shape() != (size, size) {
            return Err(invalid(format!(
                "must be {size} × {size} for {n_joints} joints and {} steps",
                samples.saturating_sub(1)
            )));
        }
        if let Some(i) = matrix.iter().position(|x| !x.is_finite()) {
            return Err(invalid(format!(
                "entry ({}, {}) is {}",
                i % size,
                i / size,
                matrix[i]
            )));
        }
        Ok(Self {
            n_joints,
            matrix,
            about,
        })
    }

    /// The lifted matrix.
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.matrix
    }

    /// The feedforward the trial was linearised about.
    pub fn about(&self) -> &[Vec<f64>] {
        &self.about
    }

    /// Number of joints.
    pub fn n_joints(&self) -> usize {
        self.n_joints
    }
}

/// When G is rebuilt and how r and the update gain change (see the [module docs](self)).
#[derive(Debug, Clone, PartialEq)]
pub struct NormOptimalSchedule {
    /// r / ‖G‖² before trial `lower_at`.
    pub r: f64,
    /// r / ‖G‖² from trial `lower_at` on.
    pub r_late: f64,
    /// The trial from which `r_late` and the decay apply.
    pub lower_at: u64,
    /// A trial after which G is linearised again about that trial (besides trial 1), or 0.
    pub rebuild: u64,
    /// A second such trial, or 0.
    pub rebuild2: u64,
    /// Decay rate of the update gain from `lower_at` on (0: none).
    pub decay: f64,
    /// Decay rate from `lower_at` on in trials whose measured error is at its noise floor
    /// (when larger than `decay`).
    pub noise_decay: f64,
}

/// rms(e) / σ̂ below which a trial's measured error is at its noise floor
/// ([`crate::noise_floor::noise_floor_ratio`]).
pub const NOISE_FLOOR_RATIO: f64 = 3.0;

impl Default for NormOptimalSchedule {
    /// r = 1e-8 ‖G‖², lowered to 1e-10 ‖G‖² at trial 6, G rebuilt after trials 2 and 6, no
    /// decay but 0.5 at the noise floor (measured in docs/learning.md).
    fn default() -> Self {
        Self {
            r: 1e-8,
            r_late: 1e-10,
            lower_at: 6,
            rebuild: 2,
            rebuild2: 6,
            decay: 0.0,
            noise_decay: 0.5,
        }
    }
}

impl NormOptimalSchedule {
    /// Checks the values: r, r_late > 0 and finite, decay ≥ 0, lower_at ≥ 1.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &str, value: String, reason: &str| {
            Err(ControllerError::InvalidParameter {
                name: name.into(),
                value,
                reason: reason.into(),
            })
        };
        for (name, r) in [("r", self.r), ("r_late", self.r_late)] {
            if !(r.is_finite() && r > 0.0) {
                return bad(
                    name,
                    r.to_string(),
                    "must be positive and finite (relative to ‖G‖²)",
                );
            }
        }
        for (name, decay) in [("decay", self.decay), ("noise_decay", self.noise_decay)] {
            if !(decay.is_finite() && decay >= 0.0) {
                return bad(name, decay.to_string(), "must be finite and ≥ 0");
            }
        }
        if self.lower_at == 0 {
            return bad("lower_at", "0".into(), "trials are numbered from 1");
        }
        Ok(())
    }

    /// r / ‖G‖² for the update after `trial`.
    pub fn r_at(&self, trial: u64) -> f64 {
        if trial >= self.lower_at {
            self.r_late
        } else {
            self.r
        }
    }

    /// The update gain γ after `trial`, whose measured error is at its noise floor or not.
    pub fn gain_at(&self, trial: u64, at_noise_floor: bool) -> f64 {
        let decay = if at_noise_floor {
            self.decay.max(self.noise_decay)
        } else {
            self.decay
        };
        if trial >= self.lower_at {
            1.0 / (1.0 + decay * (trial - self.lower_at) as f64)
        } else {
            1.0
        }
    }

    /// True if G is linearised about `trial` (after it has run).
    pub fn rebuilds_at(&self, trial: u64) -> bool {
        trial == 1 || trial == self.rebuild || trial == self.rebuild2
    }
}

/// G with its Gram matrix and the factor for the r in use.
struct Linearised {
    g: Sensitivity,
    gram: DMatrix<f64>,
    norm_sq: f64,
    /// (r / ‖G‖², lower Cholesky factor of GᵀG + r I).
    factor: Option<(f64, DMatrix<f64>)>,
}

/// The norm-optimal law (see the [module docs](self)).
pub struct NormOptimalLaw {
    schedule: NormOptimalSchedule,
    q_filter: Option<QFilter>,
    state: Mutex<Option<Linearised>>,
}

impl NormOptimalLaw {
    /// A law with `schedule` and an optional zero-phase Q-filter on the updated memory.
    pub fn new(schedule: NormOptimalSchedule, q_filter: Option<QFilter>) -> Result<Self> {
        schedule.validate()?;
        Ok(Self {
            schedule,
            q_filter,
            state: Mutex::new(None),
        })
    }

    /// The schedule.
    pub fn schedule(&self) -> &NormOptimalSchedule {
        &self.schedule
    }

    /// Factors GᵀG + rI for the r of the update after `trial`, unless already done.
    fn prepare(&self, trial: u64) -> Result<()> {
        let r_rel = self.schedule.r_at(trial);
        let mut state = self.state();
        let Some(lin) = state.as_mut() else {
            return Ok(());
        };
        if lin.factor.as_ref().is_some_and(|(r, _)| *r == r_rel) {
            return Ok(());
        }
        let n = lin.gram.nrows();
        let mut a = lin.gram.clone();
        let r = r_rel * lin.norm_sq;
        for i in 0..n {
            a[(i, i)] += r;
        }
        lin.factor = Some((r_rel, cholesky(a)?));
        Ok(())
    }

    fn state(&self) -> std::sync::MutexGuard<'_, Option<Linearised>> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }
}

impl LearningLaw for NormOptimalLaw {
    fn name(&self) -> &str {
        NORM_OPTIMAL
    }

    fn recorded_settings(&self) -> BTreeMap<String, String> {
        let s = &self.schedule;
        BTreeMap::from([
            ("r".into(), s.r.to_string()),
            ("r_late".into(), s.r_late.to_string()),
            ("lower_at".into(), s.lower_at.to_string()),
            ("rebuild".into(), s.rebuild.to_string()),
            ("rebuild2".into(), s.rebuild2.to_string()),
            ("decay".into(), s.decay.to_string()),
            ("noise_decay".into(), s.noise_decay.to_string()),
        ])
    }

    fn needs_sensitivity(&self) -> bool {
        true
    }

    fn linearise_about(&self, trial: u64, memory: &TrialMemory) -> Option<Vec<Vec<f64>>> {
        if self.schedule.rebuilds_at(trial) {
            return Some(memory.feedforward_all().to_vec());
        }
        if self.state().is_some() {
            return None;
        }
        // Resumed: the G of the uninterrupted run, about the feedforward it was built about.
        Some(
            memory
                .linearised_about()
                .unwrap_or(memory.feedforward_all())
                .to_vec(),
        )
    }

    fn set_sensitivity(&self, g: Sensitivity) -> Result<()> {
        // The old G, Gram matrix and factor go first: 3 × 32 MB for a 1 s / 1 ms trial.
        *self.state() = None;
        let gram = causal_gram(g.matrix(), g.n_joints());
        let norm_sq = largest_eigenvalue(&gram);
        if !(norm_sq > 0.0 && norm_sq.is_finite()) {
            return Err(ControllerError::InvalidParameter {
                name: "sensitivity".into(),
                value: format!("‖G‖² = {norm_sq}"),
                reason: "G must be nonzero: the outputs do not respond to the feedforward".into(),
            });
        }
        *self.state() = Some(Linearised {
            g,
            gram,
            norm_sq,
            factor: None,
        });
        Ok(())
    }

    fn update(
        &self,
        memory: &mut TrialMemory,
        record: &TrialRecord,
        _trajectory: &dyn Trajectory,
    ) -> Result<()> {
        memory.check_record(record)?;
        let trial = memory.trials() + 1;
        self.prepare(trial)?;
        let state = self.state();
        let missing = || ControllerError::InvalidParameter {
            name: "sensitivity".into(),
            value: "none".into(),
            reason: "norm-optimal ILC needs G from the master before its first update".into(),
        };
        let lin = state.as_ref().ok_or_else(missing)?;
        let (_, l) = lin.factor.as_ref().ok_or_else(missing)?;
        let n = memory.n_joints();
        let steps = memory.samples() - 1;
        if lin.g.n_joints() != n || lin.g.matrix().nrows() != n * steps {
            return Err(ControllerError::RecordMismatch {
                reason: format!(
                    "the sensitivity is for {} joints and {} samples, the memory has {n} and {}",
                    lin.g.n_joints(),
                    lin.g.matrix().nrows() / lin.g.n_joints() + 1,
                    steps + 1
                ),
            });
        }
        let e = DVector::from_fn(n * steps, |i, _| record.error(i % n)[i / n + 1]);
        let mut delta = lin.g.matrix().tr_mul(&e);
        cholesky_solve(l, &mut delta);
        let at_floor = noise_floor_ratio(record) < NOISE_FLOOR_RATIO;
        let gain = self.schedule.gain_at(trial, at_floor);
        let about = lin.g.about().to_vec();
        drop(state);
        for (j, v) in memory.feedforward_mut().iter_mut().enumerate() {
            for k in 0..steps {
                v[k] += gain * delta[k * n + j];
            }
            if let Some(q) = &self.q_filter {
                q.apply(v);
            }
        }
        memory.set_linearised_about(Some(about));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schedule_lowers_r_and_decays_from_lower_at() {
        let s = NormOptimalSchedule {
            decay: 0.5,
            ..Default::default()
        };
        assert_eq!((s.r_at(5), s.r_at(6), s.r_at(100)), (1e-8, 1e-10, 1e-10));
        assert_eq!(
            (
                s.gain_at(5, false),
                s.gain_at(6, false),
                s.gain_at(8, false)
            ),
            (1.0, 1.0, 0.5)
        );
        // At the noise floor the larger of decay and noise_decay (default 0.5) applies.
        assert_eq!(s.gain_at(8, true), 0.5);
        let noisy = NormOptimalSchedule {
            decay: 0.0,
            ..NormOptimalSchedule::default()
        };
        assert_eq!(
            (noisy.gain_at(8, false), noisy.gain_at(8, true)),
            (1.0, 0.5)
        );
        assert_eq!(noisy.gain_at(5, true), 1.0, "not before lower_at");
        assert!(s.rebuilds_at(1) && s.rebuilds_at(2) && s.rebuilds_at(6) && !s.rebuilds_at(3));
        let bad = NormOptimalSchedule {
            r: -1.0,
            ..Default::default()
        };
        let err = NormOptimalLaw::new(bad, None).err().unwrap().to_string();
        assert!(err.contains("`r` = -1"), "{err}");
    }

    #[test]
    fn a_sensitivity_of_the_wrong_shape_is_refused() {
        let err = Sensitivity::new(2, DMatrix::zeros(4, 4), vec![vec![0.0; 4]; 2])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("must be 6 × 6 for 2 joints and 3 steps"),
            "{err}"
        );
    }
}
