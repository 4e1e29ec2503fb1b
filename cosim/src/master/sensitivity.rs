//! The sensitivity G = ∂q/∂v of an ILC trial to its learned feedforward, by finite
//! differences of the closed loop on a model FMU, for model-based learning laws
//! (norm-optimal ILC, [`controller::NormOptimalLaw`]).
//!
//! # How
//!
//! 1. A nominal trial about the feedforward v̄ runs with the current-trial PD feedback in the
//!    loop (the same [`IlcController`] step as the experiment), saving the FMU state
//!    (`fmi2GetFMUstate`) at every communication point t_k and the torque τ̄_k applied there.
//! 2. For each input sample k and joint j: restore the state of t_k, apply τ̄_k + δ e_j over
//!    [t_k, t_{k+1}], run the closed loop (feedback on, v̄ unchanged) to the end and
//!    difference q(t_m), m > k, against the nominal trial (forward) or against the run
//!    with −δ (central). Column k n + j of the lifted G is that difference over δ (2δ).
//! 3. The columns are spread over `workers` threads of a rayon pool, one FMU instance per
//!    worker; each worker runs its own nominal trial (a state belongs to the instance that
//!    took it, and the nominal trial costs one trial per worker). Columns are handed out in
//!    order of k, the longest first. Every column is computed the same way whatever the
//!    worker, so G does not depend on the number of workers or their scheduling.
//!
//! This works for any FMI 2.0 CS FMU with `canGetAndSetFMUstate` and the TwoLinkArm
//! contract; one without that capability is refused when the model is set up. The choice
//! of δ and its measured effect on G are in docs/learning.md.

use super::error::MasterError;
use super::fmu_slave::{FmuSlave, Restart, SlaveSetup};
use controller::{
    Controller, IlcController, IlcSettings, LawKind, Sensitivity, Trajectory, TrialMemory,
};
use fmi_import::{Fmu, FmuState};
use nalgebra::DMatrix;
use slave_host::Slave;
use std::fmt;
use std::str::FromStr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Forward or central differences.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Difference {
    /// (q(v̄ + δ) − q(v̄)) / δ: one perturbed run per column.
    Forward,
    /// (q(v̄ + δ) − q(v̄ − δ)) / 2δ: two perturbed runs per column, error O(δ²).
    Central,
}

impl Difference {
    /// The command-line name (`forward` or `central`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Forward => "forward",
            Self::Central => "central",
        }
    }
}

impl fmt::Display for Difference {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Difference {
    type Err = String;

    /// Parses `forward` or `central`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "forward" => Ok(Self::Forward),
            "central" => Ok(Self::Central),
            other => Err(format!(
                "unknown difference `{other}` (known: forward, central)"
            )),
        }
    }
}

/// How G is differenced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FiniteDifference {
    /// Perturbation δ of the feedforward torque [N·m].
    pub delta: f64,
    /// Forward or central.
    pub difference: Difference,
    /// Worker threads (each with its own FMU instance); at least 1.
    pub workers: usize,
}

impl Default for FiniteDifference {
    /// δ = 1e-4 N·m, forward differences, one worker per core (docs/learning.md).
    fn default() -> Self {
        Self {
            delta: 1e-4,
            difference: Difference::Forward,
            workers: std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
    }
}

/// A model FMU set up for finite differences of the closed-loop trial.
pub struct SensitivityModel {
    fmu: Fmu,
    setup: SlaveSetup,
    trajectory: Arc<dyn Trajectory>,
    feedback: IlcSettings,
    step: f64,
    steps: usize,
    method: FiniteDifference,
}

/// A G and what it cost.
#[derive(Debug)]
pub struct Linearisation {
    /// The sensitivity.
    pub sensitivity: Sensitivity,
    /// Wall time of the build.
    pub elapsed: Duration,
}

impl SensitivityModel {
    /// The model `fmu` with the slave set-up `setup` (parameters; its restart is by state
    /// restore), closed by the PD feedback Kp, Kv of `settings` on `trajectory` with step
    /// `step`. Errors if the FMU cannot get and set its state, or δ or the workers are invalid.
    pub fn new(
        fmu: &Fmu,
        mut setup: SlaveSetup,
        trajectory: Arc<dyn Trajectory>,
        settings: &IlcSettings,
        step: f64,
        method: FiniteDifference,
    ) -> Result<Self, MasterError> {
        if !fmu.co_simulation().can_get_and_set_fmu_state {
            return Err(MasterError::Model {
                reason: format!(
                    "the model FMU {} (model `{}`) cannot get and set its state \
                     (canGetAndSetFMUstate is false), which finite differences of the trial \
                     need",
                    fmu.path().display(),
                    fmu.model_description().model_name
                ),
            });
        }
        if !(method.delta.is_finite() && method.delta > 0.0) {
            return Err(MasterError::Model {
                reason: format!(
                    "the perturbation δ = {} must be positive and finite",
                    method.delta
                ),
            });
        }
        if method.workers == 0 {
            return Err(MasterError::Model {
                reason: "the sensitivity needs at least one worker".into(),
            });
        }
        setup.restart = Restart::RestoreState;
        let steps = controller::grid_steps(trajectory.duration(), step)?;
        let feedback = IlcSettings {
            law: LawKind::Pd,
            q_filter_hz: None,
            extra: Default::default(),
            ..settings.clone()
        };
        Ok(Self {
            fmu: fmu.clone(),
            setup,
            trajectory,
            feedback,
            step,
            steps,
            method,
        })
    }

    /// The finite-difference settings.
    pub fn method(&self) -> FiniteDifference {
        self.method
    }

    /// The shape of the feedforward G is linearised about: (joints n, samples N + 1).
    pub fn feedforward_shape(&self) -> (usize, usize) {
        (self.trajectory.n_joints(), self.steps + 1)
    }

    /// G about the feedforward `about` (per joint, N + 1 samples).
    pub fn linearise(&self, about: &[Vec<f64>]) -> Result<Linearisation, MasterError> {
        let start = Instant::now();
        let n = self.trajectory.n_joints();
        let size = n * self.steps;
        let mut g = DMatrix::<f64>::zeros(size, size);
        {
            // Column block k (the n columns of v(t_k)) is contiguous in the column-major G.
            let queue = Mutex::new(g.as_mut_slice().chunks_mut(n * size).enumerate());
            let failed = AtomicBool::new(false);
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(self.method.workers)
                .build()
                .map_err(|e| MasterError::Model {
                    reason: format!("cannot start the sensitivity workers: {e}"),
                })?;
            let results = pool.broadcast(|ctx| {
                let result = self.worker(ctx.index(), about, &queue, &failed);
                if result.is_err() {
                    failed.store(true, Ordering::SeqCst);
                }
                result
            });
            results.into_iter().collect::<Result<Vec<()>, _>>()?;
        }
        let sensitivity = Sensitivity::new(n, g, about.to_vec())?;
        Ok(Linearisation {
            sensitivity,
            elapsed: start.elapsed(),
        })
    }

    /// A controller that replays `about` with the experiment's feedback.
    fn replay(&self, about: &[Vec<f64>]) -> Result<IlcController, MasterError> {
        let n = self.trajectory.n_joints();
        let settings = self.feedback.memory_settings(&*self.trajectory);
        let mut memory = TrialMemory::new(settings, n, self.steps + 1, self.step)?;
        for (v, a) in memory.feedforward_mut().iter_mut().zip(about) {
            if a.len() != v.len() {
                return Err(controller::ControllerError::RecordMismatch {
                    reason: format!(
                        "feedforward of {} samples, the grid has {}",
                        a.len(),
                        v.len()
                    ),
                }
                .into());
            }
            v.copy_from_slice(a);
        }
        Ok(IlcController::resume(
            self.trajectory.clone(),
            &self.feedback,
            self.step,
            memory,
        )?)
    }

    /// One worker: its own instance and nominal trial, then columns from `queue` until it
    /// is empty or another worker failed.
    fn worker<'g>(
        &self,
        index: usize,
        about: &[Vec<f64>],
        queue: &Mutex<impl Iterator<Item = (usize, &'g mut [f64])>>,
        failed: &AtomicBool,
    ) -> Result<(), MasterError> {
        let mut run = ClosedLoop::new(self, index, about)?;
        loop {
            if failed.load(Ordering::SeqCst) {
                return Ok(());
            }
            let next = queue.lock().unwrap_or_else(|p| p.into_inner()).next();
            let Some((k, block)) = next else {
                return Ok(());
            };
            run.columns(k, block)?;
        }
    }
}

/// A worker's closed loop: instance, replay controller and nominal trial.
struct ClosedLoop<'a> {
    model: &'a SensitivityModel,
    slave: FmuSlave,
    controller: IlcController,
    /// State at t_k, k = 0..N−1.
    states: Vec<FmuState>,
    /// Nominal τ_k (k n + j) and q(t_m) (m n + j).
    tau: Vec<f64>,
    q: Vec<f64>,
    y: Vec<f64>,
    u: Vec<f64>,
    /// q(t_m) of the +δ and −δ runs, m n + j.
    plus: Vec<f64>,
    minus: Vec<f64>,
}

impl<'a> ClosedLoop<'a> {
    fn new(
        model: &'a SensitivityModel,
        index: usize,
        about: &[Vec<f64>],
    ) -> Result<Self, MasterError> {
        let n = model.trajectory.n_joints();
        let steps = model.steps;
        let name = format!("sensitivity{index}");
        let slave = FmuSlave::new(&model.fmu, &name, model.setup.clone())?;
        let mut this = Self {
            controller: model.replay(about)?,
            slave,
            model,
            states: Vec::with_capacity(steps),
            tau: vec![0.0; n * steps],
            q: vec![0.0; n * (steps + 1)],
            y: vec![0.0; 2 * n],
            u: vec![0.0; n],
            plus: vec![0.0; n * (steps + 1)],
            minus: vec![0.0; n * (steps + 1)],
        };
        this.nominal()?;
        Ok(this)
    }

    fn failed(
        k: usize,
        h: f64,
        operation: &'static str,
    ) -> impl FnOnce(super::SlaveError) -> MasterError {
        move |source| MasterError::Slave {
            trial: None,
            operation,
            k,
            t: k as f64 * h,
            source,
        }
    }

    /// The nominal trial, saving the state and torque at every t_k.
    fn nominal(&mut self) -> Result<(), MasterError> {
        let (n, steps, h) = (self.u.len(), self.model.steps, self.model.step);
        self.slave
            .restart()
            .map_err(Self::failed(0, h, "restart"))?;
        for k in 0..=steps {
            let t = k as f64 * h;
            self.slave
                .get_outputs(&mut self.y)
                .map_err(Self::failed(k, h, "get_outputs"))?;
            self.q[k * n..(k + 1) * n].copy_from_slice(&self.y[..n]);
            if k == steps {
                break;
            }
            self.states.push(self.slave.instance_mut().get_fmu_state()?);
            let (q, dq) = self.y.split_at(n);
            self.controller.step(k, t, q, dq, &mut self.u)?;
            self.tau[k * n..(k + 1) * n].copy_from_slice(&self.u);
            self.slave
                .set_inputs(&self.u)
                .map_err(Self::failed(k, h, "set_inputs"))?;
            self.slave
                .do_step(t, h)
                .map_err(Self::failed(k, h, "do_step"))?;
        }
        Ok(())
    }

    /// From the state of t_k with τ̄_k + `dv` on joint `j`, the closed loop to t_N; q(t_m)
    /// for m > k into `out` (m n + j').
    fn perturbed(
        &mut self,
        k: usize,
        j: usize,
        dv: f64,
        out: &mut [f64],
    ) -> Result<(), MasterError> {
        let (n, steps, h) = (self.u.len(), self.model.steps, self.model.step);
        self.slave.instance_mut().set_fmu_state(&self.states[k])?;
        self.u.copy_from_slice(&self.tau[k * n..(k + 1) * n]);
        self.u[j] += dv;
        for m in k..steps {
            let t = m as f64 * h;
            if m > k {
                let (q, dq) = self.y.split_at(n);
                self.controller.step(m, t, q, dq, &mut self.u)?;
            }
            self.slave
                .set_inputs(&self.u)
                .map_err(Self::failed(m, h, "set_inputs"))?;
            self.slave
                .do_step(t, h)
                .map_err(Self::failed(m, h, "do_step"))?;
            self.slave
                .get_outputs(&mut self.y)
                .map_err(Self::failed(m + 1, h, "get_outputs"))?;
            out[(m + 1) * n..(m + 2) * n].copy_from_slice(&self.y[..n]);
        }
        Ok(())
    }

    /// The n columns of v(t_k) into `block` (n columns of n N rows, row (m − 1) n + j').
    fn columns(&mut self, k: usize, block: &mut [f64]) -> Result<(), MasterError> {
        let n = self.u.len();
        let rows = n * self.model.steps;
        let method = self.model.method;
        let (mut plus, mut minus) = (
            std::mem::take(&mut self.plus),
            std::mem::take(&mut self.minus),
        );
        for j in 0..n {
            self.perturbed(k, j, method.delta, &mut plus)?;
            let (reference, scale) = match method.difference {
                Difference::Forward => (&self.q, method.delta),
                Difference::Central => {
                    self.perturbed(k, j, -method.delta, &mut minus)?;
                    (&minus, 2.0 * method.delta)
                }
            };
            let column = &mut block[j * rows..(j + 1) * rows];
            // Rows before t_{k+1} stay zero: the step at t_k acts from t_{k+1} on.
            for i in k * n..rows {
                column[i] = (plus[i + n] - reference[i + n]) / scale;
            }
        }
        (self.plus, self.minus) = (plus, minus);
        Ok(())
    }
}
