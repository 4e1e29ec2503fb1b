//! [`TrialMemory`]: the learned feedforward torque per joint on the communication grid, with
//! its trial count and the settings that produced it, saved and loaded as JSON atomically.

use crate::error::{ControllerError, Result};
use crate::grid::GRID_TOLERANCE;
use crate::record::TrialRecord;
use atomic_write::write_atomically;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

/// Format tag written into every memory file.
const FORMAT: &str = "ilcosim-trial-memory/1";

/// The settings a trial memory was learned with. A memory is only valid for a run with equal
/// settings; [`TrialMemory::check_compatible`] names the first difference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MemorySettings {
    /// Learning-law name (`pd`, `p`, `d`, `current-iteration`, or a user law's name).
    pub law: String,
    /// Learning gain L per joint.
    pub learning_gain: Vec<f64>,
    /// Error weight Λ per joint (diagonal of Λ).
    pub lambda: Vec<f64>,
    /// Proportional feedback gain Kp per joint.
    pub kp: Vec<f64>,
    /// Derivative feedback gain Kv per joint.
    pub kv: Vec<f64>,
    /// Q-filter cutoff in Hz, if the memory update is low-pass filtered.
    pub q_filter_hz: Option<f64>,
    /// [`Trajectory::id`](crate::Trajectory::id) of the reference trajectory.
    pub trajectory: String,
    /// Further settings of the run that the memory depends on (e.g. plant parameters,
    /// friction model), compared as strings on resume.
    #[serde(default)]
    pub extra: BTreeMap<String, String>,
}

/// The learned feedforward torque v_j(t_k) per joint j on the grid t_k = k h, k = 0..N
/// (N + 1 samples), after [`TrialMemory::trials`] completed learning updates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialMemory {
    format: String,
    step: f64,
    trials: u64,
    settings: MemorySettings,
    feedforward: Vec<Vec<f64>>,
    /// The feedforward a model-based law last linearised the trial about (see
    /// [`crate::LearningLaw::linearise_about`]), so that a resume rebuilds the same model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    linearised_about: Option<Vec<Vec<f64>>>,
}

/// A memory as [`TrialMemory::to_json`] writes it: its fields, then its
/// [`TrialMemory::digest`].
#[derive(Serialize)]
struct Stamped<'a> {
    #[serde(flatten)]
    memory: &'a TrialMemory,
    digest: String,
}

/// A memory as [`TrialMemory::load`] reads it: the digest is absent from a memory written
/// by hand.
#[derive(Deserialize)]
struct Stored {
    #[serde(flatten)]
    memory: TrialMemory,
    #[serde(default)]
    digest: Option<String>,
}

impl TrialMemory {
    /// A zero memory (v_1 = 0, no trials yet) for `n_joints` joints on `samples` = N + 1 grid
    /// points with step `h`.
    pub fn new(settings: MemorySettings, n_joints: usize, samples: usize, h: f64) -> Result<Self> {
        let memory = Self {
            format: FORMAT.into(),
            step: h,
            trials: 0,
            settings,
            feedforward: vec![vec![0.0; samples]; n_joints],
            linearised_about: None,
        };
        memory.validate()?;
        Ok(memory)
    }

    /// Communication step h.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// Number of completed learning updates (trials learned from).
    pub fn trials(&self) -> u64 {
        self.trials
    }

    /// Number of joints.
    pub fn n_joints(&self) -> usize {
        self.feedforward.len()
    }

    /// Number of grid samples N + 1.
    pub fn samples(&self) -> usize {
        self.feedforward.first().map_or(0, Vec::len)
    }

    /// The settings the memory was learned with.
    pub fn settings(&self) -> &MemorySettings {
        &self.settings
    }

    /// Learned feedforward v_j(t_k) of joint `j` (0-based). Panics if `j` ≥ n.
    pub fn feedforward(&self, j: usize) -> &[f64] {
        &self.feedforward[j]
    }

    /// The learned feedforward of every joint.
    pub fn feedforward_all(&self) -> &[Vec<f64>] {
        &self.feedforward
    }

    /// The feedforward a model-based law last linearised the trial about, if any.
    pub fn linearised_about(&self) -> Option<&[Vec<f64>]> {
        self.linearised_about.as_deref()
    }

    /// Records the feedforward a model-based law linearised the trial about (its shape must
    /// be the memory's; [`TrialMemory::save`] checks it).
    pub fn set_linearised_about(&mut self, about: Option<Vec<Vec<f64>>>) {
        self.linearised_about = about;
    }

    /// Mutable learned feedforward, one vector of N + 1 samples per joint, for learning laws.
    /// Only the values may change, not the lengths.
    pub fn feedforward_mut(&mut self) -> &mut [Vec<f64>] {
        &mut self.feedforward
    }

    /// Counts one completed learning update.
    pub fn complete_trial(&mut self) {
        self.trials += 1;
    }

    /// Checks that a recorded trial fits this memory: same joints, same step, all N + 1 samples.
    pub fn check_record(&self, record: &TrialRecord) -> Result<()> {
        let mismatch = |reason: String| Err(ControllerError::RecordMismatch { reason });
        if record.n_joints() != self.n_joints() {
            return mismatch(format!(
                "record has {} joints, memory {}",
                record.n_joints(),
                self.n_joints()
            ));
        }
        if (record.step() - self.step).abs() > GRID_TOLERANCE * self.step {
            return mismatch(format!(
                "record step {} s, memory step {} s",
                record.step(),
                self.step
            ));
        }
        if record.len() != self.samples() {
            return mismatch(format!(
                "record has {} samples, memory {} (a complete trial has N + 1 samples)",
                record.len(),
                self.samples()
            ));
        }
        Ok(())
    }

    /// Checks that this memory was learned with `settings` on a grid of `samples` points with
    /// step `h`; the error names the first differing field with both values.
    pub fn check_compatible(
        &self,
        settings: &MemorySettings,
        samples: usize,
        h: f64,
    ) -> Result<()> {
        let differ = |field: &str, stored: String, expected: String| {
            Err(ControllerError::MemoryMismatch {
                field: field.into(),
                stored,
                expected,
            })
        };
        if (self.step - h).abs() > GRID_TOLERANCE * h {
            return differ("step", self.step.to_string(), h.to_string());
        }
        if self.samples() != samples {
            return differ("samples", self.samples().to_string(), samples.to_string());
        }
        let (s, e) = (&self.settings, settings);
        if self.n_joints() != e.kp.len() {
            return differ(
                "joints",
                self.n_joints().to_string(),
                e.kp.len().to_string(),
            );
        }
        if s.law != e.law {
            return differ("law", s.law.clone(), e.law.clone());
        }
        let vectors = [
            ("learning_gain", &s.learning_gain, &e.learning_gain),
            ("lambda", &s.lambda, &e.lambda),
            ("kp", &s.kp, &e.kp),
            ("kv", &s.kv, &e.kv),
        ];
        for (field, stored, expected) in vectors {
            if stored != expected {
                return differ(field, format!("{stored:?}"), format!("{expected:?}"));
            }
        }
        if s.q_filter_hz != e.q_filter_hz {
            let show = |q: Option<f64>| q.map_or("none".to_owned(), |f| format!("{f} Hz"));
            return differ("q_filter_hz", show(s.q_filter_hz), show(e.q_filter_hz));
        }
        if s.trajectory != e.trajectory {
            return differ("trajectory", s.trajectory.clone(), e.trajectory.clone());
        }
        for key in s.extra.keys().chain(e.extra.keys()) {
            let (stored, expected) = (s.extra.get(key), e.extra.get(key));
            if stored != expected {
                let show = |v: Option<&String>| v.cloned().unwrap_or_else(|| "unset".into());
                return differ(key, show(stored), show(expected));
            }
        }
        Ok(())
    }

    /// Saves the memory as JSON at `path` ([`TrialMemory::to_json`]), atomically (temporary
    /// file in the same directory, fsync, rename). Errors if a value is not finite.
    pub fn save(&self, path: &Path) -> Result<()> {
        let json = self.to_json()?;
        write_atomically(path, |out: &mut dyn Write| out.write_all(&json))
            .map_err(ControllerError::from)
    }

    /// The memory as pretty JSON with its digest, as [`TrialMemory::save`] writes it and
    /// [`TrialMemory::load`] reads it. Errors if a value is not finite.
    pub fn to_json(&self) -> Result<Vec<u8>> {
        self.validate()?;
        let stamped = Stamped {
            memory: self,
            digest: self.digest(),
        };
        let mut json = serde_json::to_vec_pretty(&stamped).expect("a validated memory serializes");
        json.push(b'\n');
        Ok(json)
    }

    /// The digest of the memory's content (every field but the digest itself):
    /// `fnv1a64:` and the 64-bit FNV-1a hash, in hex, of its compact JSON. JSON numbers are
    /// written as the shortest text that reads back to the same double, so a loaded memory
    /// has the digest of the one saved exactly when no value was changed. It notices edits
    /// and damage; it is not a signature (anyone can compute it).
    pub fn digest(&self) -> String {
        let json = serde_json::to_vec(self).expect("a validated memory serializes");
        let hash = json.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        });
        format!("fnv1a64:{hash:016x}")
    }

    /// Loads a memory saved by [`TrialMemory::save`]. Errors name the file and say whether it
    /// is missing, unreadable, not valid JSON (with line and column), has an invalid grid,
    /// or was changed after it was written (its digest does not match its content; a memory
    /// without a digest, e.g. one written by hand, is taken as it is).
    pub fn load(path: &Path) -> Result<Self> {
        let text = atomic_write::read_to_string_capped(path, atomic_write::MAX_INPUT_FILE_BYTES)
            .map_err(|source| {
                if source.kind() == std::io::ErrorKind::NotFound {
                    ControllerError::MemoryNotFound {
                        path: path.to_owned(),
                    }
                } else {
                    ControllerError::Read {
                        path: path.to_owned(),
                        source,
                    }
                }
            })?;
        let Stored { memory, digest } =
            serde_json::from_str(&text).map_err(|source| ControllerError::MemoryJson {
                path: path.to_owned(),
                source,
            })?;
        memory.validate().map_err(|e| match e {
            ControllerError::MemoryGrid { reason, .. } => ControllerError::MemoryGrid {
                path: Some(path.to_owned()),
                reason,
            },
            other => other,
        })?;
        if let Some(stored) = digest {
            let computed = memory.digest();
            if stored != computed {
                return Err(ControllerError::MemoryEdited {
                    path: path.to_owned(),
                    stored,
                    computed,
                });
            }
        }
        Ok(memory)
    }

    /// Checks the format tag and grid consistency.
    fn validate(&self) -> Result<()> {
        let bad = |reason: String| Err(ControllerError::MemoryGrid { path: None, reason });
        if self.format != FORMAT {
            return bad(format!("format is `{}`, expected `{FORMAT}`", self.format));
        }
        if !(self.step.is_finite() && self.step > 0.0) {
            return bad(format!("step {} is not positive and finite", self.step));
        }
        if self.feedforward.is_empty() {
            return bad("no joints".into());
        }
        let samples = self.samples();
        if samples < 2 {
            return bad(format!("{samples} samples; a grid needs at least 2"));
        }
        for (j, v) in self.feedforward.iter().enumerate() {
            if v.len() != samples {
                return bad(format!(
                    "joint {} has {} samples, joint 1 has {samples}",
                    j + 1,
                    v.len()
                ));
            }
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return bad(format!("joint {} sample {k} is {}", j + 1, v[k]));
            }
        }
        if let Some(about) = &self.linearised_about {
            let finite = about.iter().flatten().all(|x| x.is_finite());
            if about.len() != self.feedforward.len()
                || about.iter().any(|v| v.len() != samples)
                || !finite
            {
                return bad(format!(
                    "linearised_about must be {} joints of {samples} finite samples",
                    self.feedforward.len()
                ));
            }
        }
        Ok(())
    }
}
