//! ILC experiments: repeated trials of one slave under an [`IlcController`], with the
//! learning update between trials.
//!
//! # One trial
//!
//! On the grid t_k = k h, k = 0..N (N h = T, the trajectory's duration):
//!
//! 1. the slave is restarted ([`Slave::restart`]: back to the state right after
//!    initialization, q(0) = q_d(0), q̇(0) = q̇_d(0) when the slave was set up from the
//!    trajectory) and the controller reset;
//! 2. for k = 0..N−1: read y_k = (q(t_k), q̇(t_k)) (a NaN or ±inf in it fails the trial,
//!    [`MasterError::NonFiniteOutput`]), τ_k = controller(k, t_k, y_k), record
//!    (t_k, e_k, ė_k, τ_k), set τ_k and `do_step(t_k, h)` — τ is held over [t_k, t_{k+1}];
//! 3. at k = N: read y_N and record it with the controller's value τ_N at t_N (the torque
//!    the law would command at the end of the trial; it is never applied). The record thus
//!    has N + 1 samples, as the learning update and the error measures need.
//!
//! The error measures ([`controller::TrialMetrics`]) are computed from the record, then the
//! learning law updates the memory ([`IlcController::learn`]) and the caller's `after`
//! hook persists the trial (`cosim ilc`: [`result_files::ResultsDir::record_trial`]). A
//! stop request (e.g. SIGINT) is honoured after that hook, so a trial is either complete and
//! saved or not counted at all.
//!
//! How the built-in laws behave on TwoLinkArm.fmu, measured, is in `docs/learning.md`.

use super::drift::ParameterDrift;
use super::error::MasterError;
use super::linearise::Linearise;
use super::noise::MeasurementNoise;
use controller::{Controller, IlcController, TrialMemory, TrialMetrics, TrialRecord};
use result_files::trial_csv::Measured;
use slave_host::Slave;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The results of one completed trial, handed to the `after` hook of
/// [`IlcExperiment::run`].
#[derive(Debug)]
pub struct TrialOutcome<'a> {
    /// 1-based trial number.
    pub trial: u64,
    /// Error measures of the trial, from the plant's true outputs.
    pub metrics: TrialMetrics,
    /// Error measures from the noisy measurements the controller saw, with noise on.
    pub measured_metrics: Option<TrialMetrics>,
    /// The values the drifting plant parameters had in this trial
    /// ([`IlcExperiment::with_drift`]; empty without drift).
    pub parameters: Vec<f64>,
    /// e, ė and τ on the grid (N + 1 samples).
    pub record: &'a TrialRecord,
    /// Measured q and q̇ on the grid.
    pub measured: &'a Measured,
    /// The memory after the learning update of this trial (its trial count is `trial`).
    pub memory: &'a TrialMemory,
    /// Wall times of the sensitivity built about this trial, if the law asked for one: the
    /// finite differences, and the law's preparation of it (its Gram matrix GᵀG).
    pub linearisation: Option<(Duration, Duration)>,
    /// Wall time of the learning update (for norm-optimal ILC including a factorisation
    /// when G or r changed).
    pub update: Duration,
}

/// How a call of [`IlcExperiment::run`] ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunSummary {
    /// Trials completed by this call.
    pub completed: u64,
    /// Trials completed in total (the memory's trial count).
    pub total: u64,
    /// True if the run ended early because a stop was requested.
    pub stopped: bool,
}

/// An ILC experiment: a slave with n inputs (torques) and 2n outputs (q_1..q_n, q̇_1..q̇_n),
/// and the learning controller.
pub struct IlcExperiment<S: Slave> {
    slave: S,
    controller: IlcController,
    record: TrialRecord,
    measured: Measured,
    y: Vec<f64>,
    tau: Vec<f64>,
    /// The memory the last completed trial ran with (before its learning update).
    ran_with: Option<TrialMemory>,
    /// The model a model-based law is linearised on.
    model: Option<Box<dyn Linearise>>,
    /// Noise on the measurements, and the record of the true errors it needs.
    noise: Option<(MeasurementNoise, TrialRecord)>,
    /// Plant parameters that change from trial to trial.
    drift: Option<ParameterDrift>,
}

impl<S: Slave> IlcExperiment<S> {
    /// Pairs `slave` with `controller`; errors if the slave's inputs and outputs do not fit
    /// the controller's joints.
    pub fn new(slave: S, controller: IlcController) -> Result<Self, MasterError> {
        let n = controller.n_joints();
        if slave.n_inputs() != n || slave.n_outputs() != 2 * n {
            return Err(MasterError::Shape {
                inputs: slave.n_inputs(),
                outputs: slave.n_outputs(),
                joints: n,
            });
        }
        let samples = controller.steps() + 1;
        Ok(Self {
            record: TrialRecord::new(n, controller.step_size(), samples)?,
            measured: Measured::new(n, samples),
            y: vec![0.0; 2 * n],
            tau: vec![0.0; n],
            ran_with: None,
            model: None,
            noise: None,
            drift: None,
            slave,
            controller,
        })
    }

    /// The experiment with `model` to compute the sensitivity a model-based law (e.g.
    /// norm-optimal ILC) asks for ([`controller::LearningLaw::linearise_about`]): a
    /// [`super::SensitivityModel`], or the same model in a child process.
    pub fn with_model(mut self, model: impl Linearise + 'static) -> Self {
        self.model = Some(Box::new(model));
        self
    }

    /// The experiment with `noise` on the q and q̇ the controller and the learning law see.
    pub fn with_noise(mut self, noise: MeasurementNoise) -> Result<Self, MasterError> {
        let record = TrialRecord::new(
            self.tau.len(),
            self.controller.step_size(),
            self.controller.steps() + 1,
        )?;
        self.noise = Some((noise, record));
        Ok(self)
    }

    /// The experiment with plant parameters that drift from trial to trial: before each
    /// trial the slave is given that trial's values ([`Slave::set_restart_parameters`]),
    /// which its restart applies.
    pub fn with_drift(mut self, drift: ParameterDrift) -> Self {
        self.drift = Some(drift);
        self
    }

    /// The controller (its memory holds the trial count and the learned feedforward).
    pub fn controller(&self) -> &IlcController {
        &self.controller
    }

    /// The memory the last trial completed by [`IlcExperiment::run`] ran with, i.e. before
    /// that trial's learning update (its trial count is one less than the trial's number):
    /// the feedforward that reproduces that trial. `None` until a trial has completed.
    pub fn last_trial_memory(&self) -> Option<&TrialMemory> {
        self.ran_with.as_ref()
    }

    /// The slave.
    pub fn slave_mut(&mut self) -> &mut S {
        &mut self.slave
    }

    /// Runs trials until the memory has `last_trial` completed trials or `stop` is set
    /// (checked after each trial's `after` hook). Trials are numbered on from the memory's
    /// trial count, so a resumed experiment continues where it stopped.
    pub fn run<E>(
        &mut self,
        last_trial: u64,
        stop: &AtomicBool,
        mut after: impl FnMut(&TrialOutcome<'_>) -> Result<(), E>,
    ) -> Result<RunSummary, MasterError>
    where
        E: Into<Box<dyn std::error::Error + Send + Sync + 'static>>,
    {
        let mut completed = 0;
        let mut stopped = false;
        while self.controller.memory().trials() < last_trial {
            if stop.load(Ordering::SeqCst) {
                stopped = true;
                break;
            }
            let trial = self.controller.memory().trials() + 1;
            let parameters = self.drift_to(trial)?;
            self.run_trial(trial)?;
            let (metrics, measured_metrics) = match &self.noise {
                Some((_, truth)) => (truth.metrics(), Some(self.record.metrics())),
                None => (self.record.metrics(), None),
            };
            let ran_with = self.controller.memory().clone();
            let linearisation = self.linearise(trial)?;
            let started = Instant::now();
            self.controller.learn(&self.record)?;
            let update = started.elapsed();
            self.ran_with = Some(ran_with);
            let outcome = TrialOutcome {
                trial,
                metrics,
                measured_metrics,
                parameters,
                record: &self.record,
                measured: &self.measured,
                memory: self.controller.memory(),
                linearisation,
                update,
            };
            after(&outcome).map_err(|e| MasterError::Persist {
                trial,
                source: e.into(),
            })?;
            completed += 1;
        }
        Ok(RunSummary {
            completed,
            total: self.controller.memory().trials(),
            stopped,
        })
    }

    /// Hands the law the sensitivity about the feedforward it asks for after `trial`, if any;
    /// returns the times of the differences and of the law's preparation.
    fn linearise(&mut self, trial: u64) -> Result<Option<(Duration, Duration)>, MasterError> {
        let law = self.controller.law();
        let Some(about) = law.linearise_about(trial, self.controller.memory()) else {
            return Ok(None);
        };
        let model = self.model.as_mut().ok_or_else(|| MasterError::Model {
            reason: format!(
                "the learning law `{}` learns from a model's sensitivity, and the experiment \
                 has no model FMU to differentiate",
                law.name()
            ),
        })?;
        let linearisation = model.linearise(&about)?;
        let started = Instant::now();
        law.set_sensitivity(linearisation.sensitivity)?;
        Ok(Some((linearisation.elapsed, started.elapsed())))
    }

    /// Gives the slave the drifting parameters' values of `trial`, and returns them.
    fn drift_to(&mut self, trial: u64) -> Result<Vec<f64>, MasterError> {
        let Some(drift) = &self.drift else {
            return Ok(Vec::new());
        };
        let values = drift.values(trial);
        let named: Vec<(String, f64)> = drift.names().into_iter().zip(values.clone()).collect();
        self.slave
            .set_restart_parameters(&named)
            .map_err(|source| MasterError::Slave {
                trial: Some(trial),
                operation: "set_restart_parameters",
                k: 0,
                t: 0.0,
                source,
            })?;
        Ok(values)
    }

    /// Runs one trial (see the [module docs](self)) into the record and measured buffers.
    fn run_trial(&mut self, trial: u64) -> Result<(), MasterError> {
        let n = self.tau.len();
        let steps = self.controller.steps();
        let h = self.controller.step_size();
        let failed = |operation, k: usize| {
            move |source| MasterError::Slave {
                trial: Some(trial),
                operation,
                k,
                t: k as f64 * h,
                source,
            }
        };
        self.slave.restart().map_err(failed("restart", 0))?;
        self.controller.reset();
        self.record.clear();
        if let Some((_, truth)) = &mut self.noise {
            truth.clear();
        }
        self.measured.clear();
        let trajectory = self.controller.trajectory().clone();
        for k in 0..=steps {
            let t = k as f64 * h;
            // NaN, not the last step's values: an FMU that reports success without writing
            // an output is noticed, as in a plain simulation.
            self.y.fill(f64::NAN);
            self.slave
                .get_outputs(&mut self.y)
                .map_err(failed("get_outputs", k))?;
            if let Some(i) = self.y.iter().position(|v| !v.is_finite()) {
                let (kind, joint) = if i < n {
                    ("q", i + 1)
                } else {
                    ("dq", i + 1 - n)
                };
                return Err(MasterError::NonFiniteOutput {
                    trial,
                    output: format!("{kind}{joint}"),
                    k,
                    t,
                    value: self.y[i],
                });
            }
            if let Some((noise, truth)) = &mut self.noise {
                let (q, dq) = self.y.split_at(n);
                truth.push_measured(t, q, dq, &self.tau, &*trajectory)?;
                noise.apply(trial, k, steps + 1, &mut self.y);
            }
            let (q, dq) = self.y.split_at(n);
            self.controller.step(k, t, q, dq, &mut self.tau)?;
            self.record
                .push_measured(t, q, dq, &self.tau, &*trajectory)?;
            self.measured.push(q, dq);
            if k < steps {
                self.slave
                    .set_inputs(&self.tau)
                    .map_err(failed("set_inputs", k))?;
                self.slave.do_step(t, h).map_err(failed("do_step", k))?;
            }
        }
        Ok(())
    }
}
