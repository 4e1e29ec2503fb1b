//! Learning laws: the [`LearningLaw`] trait and the Arimoto-type laws of the paper
//! ([`ArimotoLaw`], selected by [`LawKind`]).
//!
//! # What is stored: only the learned part v
//!
//! The applied torque of trial i is (current-trial feedback, e = q_d − q)
//!
//! ```text
//! τ_i(t) = v_i(t) + q̈_d(t) + Kp e_i(t) + Kv ė_i(t)
//! ```
//!
//! and the memory holds only the learned feedforward v, updated after the trial by
//!
//! ```text
//! pd:  v_{i+1}(t_k) = v_i(t_k) + L (ė_i(t_k) + Λ e_i(t_k)),   v_1 = 0
//! p:   v_{i+1}(t_k) = v_i(t_k) + L Λ e_i(t_k)
//! d:   v_{i+1}(t_k) = v_i(t_k) + L ė_i(t_k)
//! current-iteration:
//!      v_{i+1}(t_k) = τ_i(t_k) − q̈_d(t_k) + L (ė_i(t_k) + Λ e_i(t_k))
//!                   = v_i + Kp e_i + Kv ė_i + L (ė_i + Λ e_i)
//! ```
//!
//! (L and Λ diagonal, one value per joint). A fixed point of `pd` requires
//! ė + Λ e = 0 on [0, T]; with e(0) = 0 (each trial starts on the trajectory) that means
//! e ≡ 0: perfect tracking. The `current-iteration` variant carries the previous trial's
//! feedback torque into the memory; its fixed point likewise requires
//! (Kv + L) ė + (Kp + L Λ) e = 0, hence e ≡ 0.
//!
//! Read literally, the paper's eq. (5) with its PD feedback,
//! u_{i+1} = u_i + L(ė_i + Λ e_i) + q̈_d + Kp e_{i+1} + Kv ė_{i+1}, stores the whole applied
//! torque u_i and adds q̈_d again every trial. At a fixed point u_{i+1} = u_i = u*, e_i = e*:
//!
//! ```text
//! 0 = (Kv + L) ė* + (Kp + L Λ) e* + q̈_d
//! ```
//!
//! so the converged error is the response of a stable filter to −q̈_d, not zero — for the
//! paper's trajectory (|q̈_d| = 4π² ≈ 39.5 at 1 Hz, Kp + LΛ = diag(174, 94),
//! Kv + L = diag(86, 46)) about 39.5 / |174 + 2πi·86| ≈ 0.07 rad on joint 1. If instead
//! e → 0, u grows by q̈_d every trial without bound. Keeping only v avoids both.
//!
//! # Q-filter
//!
//! With a Q-filter (cutoff f_c, see [`QFilter`]), the updated memory is low-pass filtered
//! with zero phase, v_{i+1} = Q[v_i + Δ_i] (Δ_i the law's increment), the classical robust
//! form: learning stops above f_c, trading a small residual error for robustness against
//! high-frequency growth.
//!
//! # The first sample
//!
//! Every trial starts on the trajectory, so e_i(t_0) = ė_i(t_0) = 0 and none of the laws
//! changes v(t_0) from v_1(t_0) = 0 (for `current-iteration`, τ_i(t_0) − q̈_d(t_0) = v_i(t_0)). Under the zero-order hold τ_0 acts over
//! [t_0, t_1], so the feedforward missing in the first step is compensated by a fast
//! transient that the law learns in v just after t_0 (tens of milliseconds on the test plant
//! of `tests/convergence.rs`). A Q-filter removes the part of that transient above f_c,
//! which leaves a residual error after convergence that grows as f_c decreases.

use crate::error::{check_gains, check_joints, ControllerError, Result};
use crate::memory::TrialMemory;
use crate::norm_optimal::Sensitivity;
use crate::qfilter::QFilter;
use crate::record::TrialRecord;
use crate::trajectory::Trajectory;
use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

/// A trial-to-trial learning law: after a trial, updates the learned feedforward of a
/// [`TrialMemory`] from the [`TrialRecord`] of that trial. The caller then counts the trial
/// with [`TrialMemory::complete_trial`].
pub trait LearningLaw: Send + Sync {
    /// Name stored in the memory settings (e.g. `pd`).
    fn name(&self) -> &str;

    /// Updates `memory`'s feedforward from `record` (a complete trial on the memory's grid)
    /// for the reference `trajectory`.
    fn update(
        &self,
        memory: &mut TrialMemory,
        record: &TrialRecord,
        trajectory: &dyn Trajectory,
    ) -> Result<()>;

    /// Settings of the law (parameters with their defaults filled in) that the memory
    /// records, as `law.NAME` ([`LAW_SETTING_PREFIX`]), so that a resume with other values is
    /// refused. None by default.
    fn recorded_settings(&self) -> BTreeMap<String, String> {
        BTreeMap::new()
    }

    /// True if the law learns from a model's [`Sensitivity`], which the master must then be
    /// able to compute (see [`LearningLaw::linearise_about`]). False by default.
    fn needs_sensitivity(&self) -> bool {
        false
    }

    /// Asked by the master after trial `trial` has run, before the update from it (`memory`
    /// is the memory that trial ran with): the feedforward about which the law wants the
    /// trial linearised now, or `None` if it keeps the sensitivity it has. The master then
    /// hands it in with [`LearningLaw::set_sensitivity`]. `None` by default.
    fn linearise_about(&self, _trial: u64, _memory: &TrialMemory) -> Option<Vec<Vec<f64>>> {
        None
    }

    /// Takes the sensitivity the law asked for. The default refuses it: the law uses none.
    fn set_sensitivity(&self, _sensitivity: Sensitivity) -> Result<()> {
        Err(ControllerError::InvalidParameter {
            name: "sensitivity".into(),
            value: self.name().into(),
            reason: "this learning law does not use a sensitivity".into(),
        })
    }
}

/// The prefix of a law's settings in [`crate::MemorySettings::extra`]: `law.NAME`.
pub const LAW_SETTING_PREFIX: &str = "law.";

/// Which of the Arimoto-type update laws to use (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LawKind {
    /// PD type, the paper's law: v += L (ė + Λ e).
    Pd,
    /// P type: v += L Λ e.
    P,
    /// D type: v += L ė.
    D,
    /// Current-iteration: v = τ − q̈_d + L (ė + Λ e).
    CurrentIteration,
}

impl LawKind {
    /// All laws, in the order of their names `pd`, `p`, `d`, `current-iteration`.
    pub const ALL: [LawKind; 4] = [Self::Pd, Self::P, Self::D, Self::CurrentIteration];

    /// The law's name as used on the command line and in memory files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pd => "pd",
            Self::P => "p",
            Self::D => "d",
            Self::CurrentIteration => "current-iteration",
        }
    }
}

impl fmt::Display for LawKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for LawKind {
    type Err = ControllerError;

    /// Parses `pd`, `p`, `d` or `current-iteration`.
    fn from_str(name: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| ControllerError::UnknownLaw { name: name.into() })
    }
}

/// The Arimoto-type laws of [`LawKind`] with per-joint learning gain L and error weight Λ and
/// an optional zero-phase Q-filter.
#[derive(Debug, Clone, PartialEq)]
pub struct ArimotoLaw {
    kind: LawKind,
    learning_gain: Vec<f64>,
    lambda: Vec<f64>,
    q_filter: Option<QFilter>,
}

impl ArimotoLaw {
    /// A law of `kind` with learning gains L > 0 and weights Λ > 0 per joint (equal lengths).
    pub fn new(
        kind: LawKind,
        learning_gain: Vec<f64>,
        lambda: Vec<f64>,
        q_filter: Option<QFilter>,
    ) -> Result<Self> {
        let n = learning_gain.len();
        check_gains("learning_gain", &learning_gain, n, "> 0", |g| g > 0.0)?;
        check_gains("lambda", &lambda, n, "> 0", |g| g > 0.0)?;
        Ok(Self {
            kind,
            learning_gain,
            lambda,
            q_filter,
        })
    }

    /// Which law this is.
    pub fn kind(&self) -> LawKind {
        self.kind
    }
}

impl LearningLaw for ArimotoLaw {
    fn name(&self) -> &str {
        self.kind.name()
    }

    fn update(
        &self,
        memory: &mut TrialMemory,
        record: &TrialRecord,
        trajectory: &dyn Trajectory,
    ) -> Result<()> {
        memory.check_record(record)?;
        let n = memory.n_joints();
        check_joints("learning_gain", n, self.learning_gain.len())?;
        check_joints("trajectory", n, trajectory.n_joints())?;
        if let Some(q) = &self.q_filter {
            if q.step() != memory.step() {
                return Err(ControllerError::InvalidParameter {
                    name: "q_filter step".into(),
                    value: q.step().to_string(),
                    reason: format!("must equal the memory's step {} s", memory.step()),
                });
            }
        }
        // q̈_d(t_k) per sample, only needed by the current-iteration law.
        let ddqd: Vec<Vec<f64>> = if self.kind == LawKind::CurrentIteration {
            let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            let mut per_joint = vec![Vec::with_capacity(record.len()); n];
            for &t in record.time() {
                trajectory.eval(t, &mut q, &mut dq, &mut ddq);
                for (col, &a) in per_joint.iter_mut().zip(&ddq) {
                    col.push(a);
                }
            }
            per_joint
        } else {
            Vec::new()
        };
        for (j, v) in memory.feedforward_mut().iter_mut().enumerate() {
            let (l, lambda) = (self.learning_gain[j], self.lambda[j]);
            let (e, de, tau) = (record.error(j), record.error_rate(j), record.torque(j));
            for k in 0..v.len() {
                v[k] = match self.kind {
                    LawKind::Pd => v[k] + l * (de[k] + lambda * e[k]),
                    LawKind::P => v[k] + l * lambda * e[k],
                    LawKind::D => v[k] + l * de[k],
                    LawKind::CurrentIteration => tau[k] - ddqd[j][k] + l * (de[k] + lambda * e[k]),
                };
            }
            if let Some(q) = &self.q_filter {
                q.apply(v);
            }
        }
        Ok(())
    }
}
