//! [`IlcController`]: the paper's iterative learning controller with current-trial PD
//! feedback, τ_i(t) = v_i(t) + q̈_d(t) + Kp e_i(t) + Kv ė_i(t), e = q_d − q, and its settings
//! [`IlcSettings`]. The learning laws and why only v is stored are in [`crate::law`].

use crate::control::Controller;
use crate::error::{check_gains, check_joints, ControllerError, Result};
use crate::grid::{check_on_grid, grid_steps};
use crate::law::{ArimotoLaw, LawKind, LearningLaw, LAW_SETTING_PREFIX};
use crate::memory::{MemorySettings, TrialMemory};
use crate::qfilter::QFilter;
use crate::record::TrialRecord;
use crate::trajectory::Trajectory;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Settings of an [`IlcController`]: law, learning and feedback gains (one value per joint),
/// optional Q-filter, and further run settings to be recorded in the memory.
#[derive(Debug, Clone, PartialEq)]
pub struct IlcSettings {
    /// Learning law.
    pub law: LawKind,
    /// Learning gain L per joint (> 0).
    pub learning_gain: Vec<f64>,
    /// Error weight Λ per joint (> 0).
    pub lambda: Vec<f64>,
    /// Proportional feedback gain Kp per joint (≥ 0).
    pub kp: Vec<f64>,
    /// Derivative feedback gain Kv per joint (≥ 0).
    pub kv: Vec<f64>,
    /// Cutoff of the zero-phase Q-filter on the memory update in Hz, or `None` for no filter.
    pub q_filter_hz: Option<f64>,
    /// Further settings the memory depends on (plant parameters, friction model, ...),
    /// stored in the memory and compared on resume.
    pub extra: BTreeMap<String, String>,
}

impl IlcSettings {
    /// The paper's settings for the two-link arm: PD-type law, L = 6, Λ = 7/3,
    /// Kp = 2 Kv = diag(160, 80), no Q-filter.
    pub fn paper() -> Self {
        Self {
            law: LawKind::Pd,
            learning_gain: vec![6.0, 6.0],
            lambda: vec![7.0 / 3.0, 7.0 / 3.0],
            kp: vec![160.0, 80.0],
            kv: vec![80.0, 40.0],
            q_filter_hz: None,
            extra: BTreeMap::new(),
        }
    }

    /// The Arimoto-type law of these settings (`law`, L, Λ and the Q-filter cutoff) for the
    /// communication step `h` (the Q-filter's sample time).
    pub fn arimoto_law(&self, h: f64) -> Result<ArimotoLaw> {
        let q_filter = self.q_filter_hz.map(|f| QFilter::new(f, h)).transpose()?;
        ArimotoLaw::new(
            self.law,
            self.learning_gain.clone(),
            self.lambda.clone(),
            q_filter,
        )
    }

    /// The memory settings these settings produce for `trajectory`.
    pub fn memory_settings(&self, trajectory: &dyn Trajectory) -> MemorySettings {
        MemorySettings {
            law: self.law.name().into(),
            learning_gain: self.learning_gain.clone(),
            lambda: self.lambda.clone(),
            kp: self.kp.clone(),
            kv: self.kv.clone(),
            q_filter_hz: self.q_filter_hz,
            trajectory: trajectory.id(),
            extra: self.extra.clone(),
        }
    }
}

impl Default for IlcSettings {
    /// [`IlcSettings::paper`].
    fn default() -> Self {
        Self::paper()
    }
}

/// The iterative learning controller: current-trial PD feedback plus the learned feedforward
/// v of its [`TrialMemory`], τ_k = v(t_k) + q̈_d(t_k) + Kp e(t_k) + Kv ė(t_k), and the learning
/// law that updates v after each trial ([`IlcController::learn`]).
pub struct IlcController {
    trajectory: Arc<dyn Trajectory>,
    kp: Vec<f64>,
    kv: Vec<f64>,
    law: Box<dyn LearningLaw>,
    memory: TrialMemory,
    /// Scratch q_d, q̇_d, q̈_d for one step.
    reference: [Vec<f64>; 3],
}

impl IlcController {
    /// A controller for `trajectory` on the grid with step `h` (the trajectory's duration
    /// must be a whole number of steps), starting from v_1 = 0.
    pub fn new(trajectory: Arc<dyn Trajectory>, settings: &IlcSettings, h: f64) -> Result<Self> {
        Self::build(trajectory, settings, h, None, None)
    }

    /// A controller continuing from a saved `memory`, which must have been learned with the
    /// same settings, trajectory and grid (the error names the first mismatch).
    pub fn resume(
        trajectory: Arc<dyn Trajectory>,
        settings: &IlcSettings,
        h: f64,
        memory: TrialMemory,
    ) -> Result<Self> {
        Self::build(trajectory, settings, h, None, Some(memory))
    }

    /// A controller with the feedback of `settings` and a user-supplied learning `law` in
    /// place of `settings.law` (the memory records `law.name()`; the other learning settings
    /// are recorded as given). Starts from v_1 = 0, or continues from `memory`.
    pub fn with_law(
        trajectory: Arc<dyn Trajectory>,
        settings: &IlcSettings,
        h: f64,
        law: Box<dyn LearningLaw>,
        memory: Option<TrialMemory>,
    ) -> Result<Self> {
        Self::build(trajectory, settings, h, Some(law), memory)
    }

    /// Validates the settings, builds the law (unless given) and a zero memory (unless
    /// given, in which case it must match).
    fn build(
        trajectory: Arc<dyn Trajectory>,
        settings: &IlcSettings,
        h: f64,
        law: Option<Box<dyn LearningLaw>>,
        memory: Option<TrialMemory>,
    ) -> Result<Self> {
        let n = trajectory.n_joints();
        check_gains("kp", &settings.kp, n, ">= 0", |g| g >= 0.0)?;
        check_gains("kv", &settings.kv, n, ">= 0", |g| g >= 0.0)?;
        check_joints("learning_gain", n, settings.learning_gain.len())?;
        check_joints("lambda", n, settings.lambda.len())?;
        let samples = grid_steps(trajectory.duration(), h)? + 1;
        let law = match law {
            Some(law) => law,
            None => Box::new(settings.arimoto_law(h)?),
        };
        let mut memory_settings = settings.memory_settings(&*trajectory);
        memory_settings.law = law.name().to_owned();
        for (name, value) in law.recorded_settings() {
            memory_settings
                .extra
                .insert(format!("{LAW_SETTING_PREFIX}{name}"), value);
        }
        let memory = match memory {
            Some(memory) => {
                memory.check_compatible(&memory_settings, samples, h)?;
                memory
            }
            None => TrialMemory::new(memory_settings, n, samples, h)?,
        };
        Ok(Self {
            trajectory,
            kp: settings.kp.clone(),
            kv: settings.kv.clone(),
            law,
            memory,
            reference: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
        })
    }

    /// Updates the memory from the complete record of the trial just run and counts it.
    pub fn learn(&mut self, record: &TrialRecord) -> Result<()> {
        self.law
            .update(&mut self.memory, record, &*self.trajectory)?;
        self.memory.complete_trial();
        Ok(())
    }

    /// The trial memory (learned feedforward, trial count, settings).
    pub fn memory(&self) -> &TrialMemory {
        &self.memory
    }

    /// Consumes the controller, returning its memory.
    pub fn into_memory(self) -> TrialMemory {
        self.memory
    }

    /// The reference trajectory.
    pub fn trajectory(&self) -> &Arc<dyn Trajectory> {
        &self.trajectory
    }

    /// Number of communication steps N per trial (the grid has N + 1 samples).
    pub fn steps(&self) -> usize {
        self.memory.samples() - 1
    }

    /// Communication step h.
    pub fn step_size(&self) -> f64 {
        self.memory.step()
    }

    /// The learning law.
    pub fn law(&self) -> &dyn LearningLaw {
        &*self.law
    }
}

impl Controller for IlcController {
    fn n_joints(&self) -> usize {
        self.kp.len()
    }

    fn step(&mut self, k: usize, t: f64, q: &[f64], dq: &[f64], tau: &mut [f64]) -> Result<()> {
        let n = self.n_joints();
        check_joints("q", n, q.len())?;
        check_joints("dq", n, dq.len())?;
        check_joints("tau", n, tau.len())?;
        let samples = self.memory.samples();
        if k >= samples {
            return Err(ControllerError::StepIndex { k, samples });
        }
        check_on_grid(k, t, self.memory.step())?;
        let [qd, dqd, ddqd] = &mut self.reference;
        self.trajectory.eval(t, qd, dqd, ddqd);
        for j in 0..n {
            let e = qd[j] - q[j];
            let de = dqd[j] - dq[j];
            tau[j] = self.memory.feedforward(j)[k] + ddqd[j] + self.kp[j] * e + self.kv[j] * de;
        }
        Ok(())
    }

    /// The controller has no intra-trial state; nothing to clear.
    fn reset(&mut self) {}
}
