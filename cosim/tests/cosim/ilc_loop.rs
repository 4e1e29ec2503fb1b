//! The ILC master's loop on a slave whose every call is logged: restart before each trial,
//! N steps of get/set/do_step on the grid t_k = k h with the torque held over the step, one
//! more output read at t_N, N + 1 recorded samples, trial numbering that continues from the
//! memory, a stop request honoured after the current trial, and a failing slave reported
//! with trial, step and time. No FMU needed.

use controller::{IlcController, IlcSettings, PaperTrajectory, TrialMemory};
use cosim::master::{IlcExperiment, MasterError, Slave, SlaveError};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[derive(Debug, Clone, PartialEq)]
enum Call {
    Restart,
    Get,
    Set([f64; 2]),
    Step(f64, f64),
}

/// Two decoupled unit-inertia joints (q̈ = τ, exact under zero-order hold) that log calls.
#[derive(Default)]
struct Logged {
    q: [f64; 2],
    dq: [f64; 2],
    tau: [f64; 2],
    calls: Vec<Call>,
    fail_at_step: Option<usize>,
    /// (trial, step): dq2 reads as +inf there.
    infinite_at: Option<(usize, usize)>,
}

impl Slave for Logged {
    fn n_inputs(&self) -> usize {
        2
    }
    fn n_outputs(&self) -> usize {
        4
    }
    fn set_inputs(&mut self, u: &[f64]) -> Result<(), SlaveError> {
        self.tau = [u[0], u[1]];
        self.calls.push(Call::Set(self.tau));
        Ok(())
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), SlaveError> {
        let steps = self
            .calls
            .iter()
            .filter(|c| matches!(c, Call::Step(..)))
            .count();
        if self.fail_at_step == Some(steps) {
            return Err("integrator gave up".into());
        }
        self.calls.push(Call::Step(t, h));
        for j in 0..2 {
            self.q[j] += self.dq[j] * h + 0.5 * self.tau[j] * h * h;
            self.dq[j] += self.tau[j] * h;
        }
        Ok(())
    }
    fn get_outputs(&mut self, y: &mut [f64]) -> Result<(), SlaveError> {
        let trial = self.calls.iter().filter(|c| **c == Call::Restart).count();
        let last_restart = self.calls.iter().rposition(|c| *c == Call::Restart);
        let steps = self.calls[last_restart.map_or(0, |r| r + 1)..]
            .iter()
            .filter(|c| matches!(c, Call::Step(..)))
            .count();
        self.calls.push(Call::Get);
        y.copy_from_slice(&[self.q[0], self.q[1], self.dq[0], self.dq[1]]);
        if self.infinite_at == Some((trial, steps)) {
            y[3] = f64::INFINITY;
        }
        Ok(())
    }
    fn restart(&mut self) -> Result<(), SlaveError> {
        self.calls.push(Call::Restart);
        (self.q, self.dq) = ([-1.0, 1.0], [0.0, 0.0]);
        Ok(())
    }
}

const H: f64 = 0.01;

fn controller() -> IlcController {
    IlcController::new(Arc::new(PaperTrajectory::new()), &IlcSettings::paper(), H).unwrap()
}

#[test]
fn one_trial_steps_the_grid_with_held_torques_and_records_n_plus_one_samples() {
    let mut experiment = IlcExperiment::new(Logged::default(), controller()).unwrap();
    let mut recorded = Vec::new();
    let summary = experiment
        .run(1, &AtomicBool::new(false), |o| {
            let last = o.record.len() - 1;
            let (e, de) = (o.record.error(0)[last], o.record.error_rate(0)[last]);
            recorded.push((
                o.trial,
                o.record.len(),
                o.record.torque(0).to_vec(),
                o.memory.trials(),
                e,
                de,
            ));
            Ok::<(), std::io::Error>(())
        })
        .unwrap();
    assert_eq!(
        (summary.completed, summary.total, summary.stopped),
        (1, 1, false)
    );
    let (trial, samples, tau1, memory_trials, e_n, de_n) = &recorded[0];
    assert_eq!((*trial, *samples, *memory_trials), (1, 101, 1));
    let calls = &experiment.slave_mut().calls;
    assert_eq!(calls[0], Call::Restart);
    // Per step: read, set, step; then the final read at t_N.
    assert_eq!(calls.len(), 1 + 3 * 100 + 1);
    for (k, (step, &tau_k)) in calls[1..301].chunks(3).zip(tau1).enumerate() {
        assert_eq!(step[0], Call::Get);
        let Call::Set(tau) = step[1] else {
            panic!("call {} is not a set", 2 + 3 * k)
        };
        assert_eq!(
            tau[0], tau_k,
            "the recorded torque is the one applied at step {k}"
        );
        assert_eq!(step[2], Call::Step(k as f64 * H, H));
    }
    assert_eq!(calls[301], Call::Get);
    // τ_N is the controller's value at t_N (never applied): with v_1 = 0 it is
    // q̈_d1(1) + Kp e_1(t_N) + Kv ė_1(t_N).
    let w = 2.0 * std::f64::consts::PI;
    let ddqd = w * w * (w * 1.0).cos();
    assert_eq!(tau1[100], 0.0 + ddqd + 160.0 * e_n + 80.0 * de_n);
}

#[test]
fn trials_number_on_from_the_memory_and_a_stop_ends_after_the_current_trial() {
    let mut experiment = IlcExperiment::new(Logged::default(), controller()).unwrap();
    let stop = AtomicBool::new(false);
    let mut seen = Vec::new();
    let summary = experiment
        .run(10, &stop, |o| {
            seen.push(o.trial);
            if o.trial == 3 {
                stop.store(true, Ordering::SeqCst);
            }
            Ok::<(), std::io::Error>(())
        })
        .unwrap();
    assert_eq!(seen, [1, 2, 3]);
    assert_eq!(
        (summary.completed, summary.total, summary.stopped),
        (3, 3, true)
    );
    let memory: TrialMemory = experiment.controller().memory().clone();
    let resumed = IlcController::resume(
        Arc::new(PaperTrajectory::new()),
        &IlcSettings::paper(),
        H,
        memory,
    )
    .unwrap();
    let mut experiment = IlcExperiment::new(Logged::default(), resumed).unwrap();
    let mut seen = Vec::new();
    let summary = experiment
        .run(5, &AtomicBool::new(false), |o| {
            seen.push(o.trial);
            Ok::<(), std::io::Error>(())
        })
        .unwrap();
    assert_eq!(seen, [4, 5]);
    assert_eq!((summary.completed, summary.total), (2, 5));
}

#[test]
fn failures_name_trial_step_and_time_and_a_failed_save_stops_the_run() {
    let slave = Logged {
        fail_at_step: Some(42),
        ..Logged::default()
    };
    let mut experiment = IlcExperiment::new(slave, controller()).unwrap();
    let err = experiment
        .run(1, &AtomicBool::new(false), |_| Ok::<(), std::io::Error>(()))
        .unwrap_err();
    let chain = format!("{err}: {}", std::error::Error::source(&err).unwrap());
    assert!(
        chain.contains("do_step failed at step 42 (t = 0.42 s) of trial 1")
            && chain.contains("integrator gave up"),
        "{chain}"
    );
    let mut experiment = IlcExperiment::new(Logged::default(), controller()).unwrap();
    let err = experiment
        .run(3, &AtomicBool::new(false), |_| {
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
    assert!(
        matches!(err, MasterError::Persist { trial: 1, .. }),
        "{err}"
    );
    assert_eq!(experiment.controller().memory().trials(), 1);
}

#[test]
fn a_slave_with_the_wrong_signals_is_rejected() {
    struct OneOutput(Logged);
    impl Slave for OneOutput {
        fn n_inputs(&self) -> usize {
            2
        }
        fn n_outputs(&self) -> usize {
            1
        }
        fn set_inputs(&mut self, u: &[f64]) -> Result<(), SlaveError> {
            self.0.set_inputs(u)
        }
        fn do_step(&mut self, t: f64, h: f64) -> Result<(), SlaveError> {
            self.0.do_step(t, h)
        }
        fn get_outputs(&mut self, y: &mut [f64]) -> Result<(), SlaveError> {
            self.0.get_outputs(y)
        }
        fn restart(&mut self) -> Result<(), SlaveError> {
            self.0.restart()
        }
    }
    let err = IlcExperiment::new(OneOutput(Logged::default()), controller())
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("2 inputs and 1 outputs") && err.contains("needs 2 inputs"),
        "{err}"
    );
}

#[test]
fn a_non_finite_output_fails_its_trial_before_anything_is_learned_from_it() {
    let slave = Logged {
        infinite_at: Some((2, 37)),
        ..Logged::default()
    };
    let mut experiment = IlcExperiment::new(slave, controller()).unwrap();
    let mut saved = Vec::new();
    let err = experiment
        .run(3, &AtomicBool::new(false), |o| {
            saved.push(o.trial);
            Ok::<(), std::io::Error>(())
        })
        .unwrap_err();
    assert!(
        matches!(&err, MasterError::NonFiniteOutput { trial: 2, output, k: 37, value, .. }
            if output == "dq2" && *value == f64::INFINITY),
        "{err:?}"
    );
    assert!(
        err.to_string()
            .starts_with("non-finite plant output dq2 = inf at step 37 (t = 0.37 s) of trial 2"),
        "{err}"
    );
    // Trial 1 was saved and learned from; trial 2 neither.
    assert_eq!(saved, [1]);
    assert_eq!(experiment.controller().memory().trials(), 1);
    let feedforward = experiment.controller().memory().feedforward(0);
    assert!(feedforward.iter().all(|v| v.is_finite()));
}
