//! IlcController (the paper's control law per step, resume), TrialRecord and the grid.

use controller::{
    grid_steps, Controller, ControllerError, IlcController, IlcSettings, LawKind, PaperTrajectory,
    Trajectory, TrialMemory, TrialRecord,
};
use std::f64::consts::PI;
use std::sync::Arc;

const H: f64 = 1e-3;

fn paper() -> Arc<dyn Trajectory> {
    Arc::new(PaperTrajectory::new())
}

/// The paper's reference and its derivatives, written here.
fn reference(t: f64) -> [[f64; 2]; 3] {
    let w = 2.0 * PI;
    let (s, c) = (w * t).sin_cos();
    [[-c, c], [w * s, -w * s], [w * w * c, -w * w * c]]
}

#[test]
fn paper_settings_are_the_papers() {
    let s = IlcSettings::paper();
    assert_eq!(s.law, LawKind::Pd);
    assert_eq!(s.learning_gain, [6.0, 6.0]);
    assert_eq!(s.lambda, [7.0 / 3.0, 7.0 / 3.0]);
    assert_eq!(s.kp, [160.0, 80.0]);
    assert_eq!(s.kp, s.kv.iter().map(|k| 2.0 * k).collect::<Vec<_>>());
    assert_eq!(s.q_filter_hz, None);
    assert_eq!(IlcSettings::default(), s);
}

#[test]
fn step_applies_feedforward_plus_current_pd_feedback() {
    let settings = IlcSettings::paper();
    let traj = paper();
    // A memory with a known learned part v.
    let v = |j: usize, k: usize| (j as f64 + 1.0) * (k as f64 * 0.01).cos() - 0.3;
    let mut memory = TrialMemory::new(settings.memory_settings(&*traj), 2, 1001, H).unwrap();
    for (j, col) in memory.feedforward_mut().iter_mut().enumerate() {
        for (k, x) in col.iter_mut().enumerate() {
            *x = v(j, k);
        }
    }
    let mut ilc = IlcController::resume(traj, &settings, H, memory).unwrap();
    assert_eq!((ilc.steps(), ilc.step_size(), ilc.n_joints()), (1000, H, 2));
    let mut tau = [0.0; 2];
    for k in [0, 1, 250, 499, 500, 999, 1000] {
        let t = k as f64 * H;
        let q = [-1.0 + 0.01 * k as f64 * H, 1.0 - 0.02 * t];
        let dq = [0.3 * t, -0.1];
        ilc.step(k, t, &q, &dq, &mut tau).unwrap();
        let [qd, dqd, ddqd] = reference(t);
        for j in 0..2 {
            let want = v(j, k)
                + ddqd[j]
                + settings.kp[j] * (qd[j] - q[j])
                + settings.kv[j] * (dqd[j] - dq[j]);
            assert!(
                (tau[j] - want).abs() < 1e-9,
                "k {k} joint {}: {} vs {want}",
                j + 1,
                tau[j]
            );
        }
    }
}

#[test]
fn step_rejects_bad_calls() {
    let mut ilc = IlcController::new(paper(), &IlcSettings::paper(), H).unwrap();
    let mut tau = [0.0; 2];
    let err = ilc
        .step(1001, 1.001, &[0.0; 2], &[0.0; 2], &mut tau)
        .unwrap_err();
    assert!(
        matches!(
            err,
            ControllerError::StepIndex {
                k: 1001,
                samples: 1001
            }
        ),
        "{err:?}"
    );
    let msg = ilc
        .step(10, 0.0105, &[0.0; 2], &[0.0; 2], &mut tau)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("step 10") && msg.contains("0.01"), "{msg}");
    let msg = ilc
        .step(0, 0.0, &[0.0; 3], &[0.0; 2], &mut tau)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("`q` has 3"), "{msg}");
    let msg = ilc
        .step(0, 0.0, &[0.0; 2], &[0.0; 2], &mut [0.0; 1])
        .unwrap_err()
        .to_string();
    assert!(msg.contains("`tau` has 1"), "{msg}");
}

#[test]
fn invalid_settings_are_rejected_with_the_parameter_name() {
    let err = |s: IlcSettings, h: f64| {
        IlcController::new(paper(), &s, h)
            .err()
            .unwrap()
            .to_string()
    };
    let p = IlcSettings::paper;
    assert!(err(p(), 3e-4).contains("not a whole number of steps"));
    assert!(err(p(), 0.0).contains("`step`"));
    assert!(err(
        IlcSettings {
            kp: vec![160.0, -1.0],
            ..p()
        },
        H
    )
    .contains("kp[2]"));
    assert!(err(
        IlcSettings {
            kv: vec![f64::NAN, 1.0],
            ..p()
        },
        H
    )
    .contains("kv[1]"));
    assert!(err(
        IlcSettings {
            kv: vec![1.0],
            ..p()
        },
        H
    )
    .contains("`kv` has 1"));
    assert!(err(
        IlcSettings {
            learning_gain: vec![0.0, 6.0],
            ..p()
        },
        H
    )
    .contains("learning_gain[1]"));
    let q = err(
        IlcSettings {
            q_filter_hz: Some(600.0),
            ..p()
        },
        H,
    );
    assert!(q.contains("q_filter_hz") && q.contains("600"), "{q}");
    // A memory learned with other gains cannot be resumed.
    let memory = IlcController::new(paper(), &p(), H).unwrap().into_memory();
    let other = IlcSettings {
        kp: vec![150.0, 80.0],
        ..p()
    };
    let e = IlcController::resume(paper(), &other, H, memory)
        .err()
        .unwrap();
    assert!(
        matches!(e, ControllerError::MemoryMismatch { ref field, .. } if field == "kp"),
        "{e}"
    );
}

/// A deterministic stand-in for the plant: returns (q, q̇) at step k of trial i.
fn fake_measurement(i: usize, k: usize) -> ([f64; 2], [f64; 2]) {
    let t = k as f64 * H;
    let [qd, dqd, _] = reference(t);
    let a = 0.05 / (1.0 + i as f64);
    (
        [qd[0] - a * (3.0 * t).sin(), qd[1] + a * t * t],
        [dqd[0] - 3.0 * a * (3.0 * t).cos(), dqd[1] + 2.0 * a * t],
    )
}

fn run_trials(ilc: &mut IlcController, trials: std::ops::Range<usize>) -> Vec<[f64; 2]> {
    let mut record = TrialRecord::new(2, H, 1001).unwrap();
    let mut torques = Vec::new();
    for i in trials {
        ilc.reset();
        record.clear();
        let mut tau = [0.0; 2];
        for k in 0..=1000 {
            let (q, dq) = fake_measurement(i, k);
            let t = k as f64 * H;
            ilc.step(k, t, &q, &dq, &mut tau).unwrap();
            record
                .push_measured(t, &q, &dq, &tau, &PaperTrajectory::new())
                .unwrap();
            torques.push(tau);
        }
        ilc.learn(&record).unwrap();
    }
    torques
}

#[test]
fn saved_and_resumed_controller_continues_identically() {
    let settings = IlcSettings {
        q_filter_hz: Some(20.0),
        ..IlcSettings::paper()
    };
    let mut straight = IlcController::new(paper(), &settings, H).unwrap();
    let all = run_trials(&mut straight, 0..5);
    assert_eq!(straight.memory().trials(), 5);

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("memory.json");
    let mut first = IlcController::new(paper(), &settings, H).unwrap();
    let mut resumed_torques = run_trials(&mut first, 0..2);
    first.memory().save(&path).unwrap();
    drop(first);
    let memory = TrialMemory::load(&path).unwrap();
    assert_eq!(memory.trials(), 2);
    let mut second = IlcController::resume(paper(), &settings, H, memory).unwrap();
    resumed_torques.extend(run_trials(&mut second, 2..5));
    assert_eq!(second.memory().trials(), 5);
    let bits = |v: &[[f64; 2]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&all), bits(&resumed_torques));
    assert_eq!(straight.memory(), second.memory());
}

#[test]
fn record_computes_errors_and_metrics() {
    let mut record = TrialRecord::new(2, 0.5, 3).unwrap();
    let traj = PaperTrajectory::new();
    // At t = 0, 0.5, 1: q_d = (−1, 1), (1, −1), (−1, 1); q̇_d = 0 (sin 0, sin π, sin 2π).
    let samples = [
        ([-1.0, 1.0], [0.0, 0.0]),
        ([0.9, -0.8], [0.1, 0.0]),
        ([-1.0, 1.3], [0.0, -0.2]),
    ];
    for (k, (q, dq)) in samples.iter().enumerate() {
        record
            .push_measured(k as f64 * 0.5, q, dq, &[k as f64, 0.0], &traj)
            .unwrap();
    }
    let e = [[0.0, 0.1, 0.0], [0.0, -0.2, -0.3]];
    for (j, ej) in e.iter().enumerate() {
        for (k, want) in ej.iter().enumerate() {
            assert!(
                (record.error(j)[k] - want).abs() < 1e-12,
                "e{} k {k}",
                j + 1
            );
        }
    }
    assert!((record.error_rate(0)[1] + 0.1).abs() < 1e-12);
    assert!((record.error_rate(1)[2] - 0.2).abs() < 1e-12);
    assert_eq!(record.torque(0), [0.0, 1.0, 2.0]);
    let m = record.metrics();
    // Σ |e| h = (0.1 + 0.2 + 0.3) · 0.5.
    assert!((m.error_l1 - 0.3).abs() < 1e-12, "{}", m.error_l1);
    assert!((m.error_max - 0.3).abs() < 1e-12);
    assert!((m.error_rms[0] - (0.01f64 / 3.0).sqrt()).abs() < 1e-12);
    assert!((m.error_rms[1] - (0.13f64 / 3.0).sqrt()).abs() < 1e-12);
    // Off-grid time, wrong lengths.
    let msg = record
        .push(1.2, &[0.0; 2], &[0.0; 2], &[0.0; 2])
        .unwrap_err()
        .to_string();
    assert!(msg.contains("step 3") && msg.contains("1.5"), "{msg}");
    assert!(record.push(1.5, &[0.0; 1], &[0.0; 2], &[0.0; 2]).is_err());
    assert_eq!(record.len(), 3);
    record.clear();
    assert!(record.is_empty());
    record.push(0.0, &[0.0; 2], &[0.0; 2], &[0.0; 2]).unwrap();
}

#[test]
fn grid_steps_counts_whole_steps_only() {
    assert_eq!(grid_steps(1.0, 1e-3).unwrap(), 1000);
    assert_eq!(grid_steps(1.0, 2.5e-4).unwrap(), 4000);
    assert_eq!(grid_steps(2.0, 0.1).unwrap(), 20);
    assert!(matches!(
        grid_steps(1.0, 3e-4),
        Err(ControllerError::DurationNotMultiple { .. })
    ));
    assert!(grid_steps(1.0, -1e-3).is_err());
    assert!(grid_steps(f64::NAN, 1e-3).is_err());
    assert!(grid_steps(1e-4, 1e-3).is_err());
    assert_eq!(grid_steps(1.0, 1e-7).unwrap(), 10_000_000);
    let err = grid_steps(1.0, 1e-9).unwrap_err().to_string();
    assert!(err.contains("1e9 steps, more than the 10000000"), "{err}");
}

/// A user law: v ← v/2 + e (joint by joint), to check that custom laws plug in.
struct HalfPlusError;

impl controller::LearningLaw for HalfPlusError {
    fn name(&self) -> &str {
        "half-plus-error"
    }

    fn update(
        &self,
        memory: &mut TrialMemory,
        record: &TrialRecord,
        _trajectory: &dyn Trajectory,
    ) -> controller::Result<()> {
        memory.check_record(record)?;
        for (j, v) in memory.feedforward_mut().iter_mut().enumerate() {
            for (x, e) in v.iter_mut().zip(record.error(j)) {
                *x = 0.5 * *x + e;
            }
        }
        Ok(())
    }
}

#[test]
fn a_user_law_plugs_in() {
    let settings = IlcSettings::paper();
    let mut ilc =
        IlcController::with_law(paper(), &settings, H, Box::new(HalfPlusError), None).unwrap();
    assert_eq!(ilc.law().name(), "half-plus-error");
    assert_eq!(ilc.memory().settings().law, "half-plus-error");
    let torques = run_trials(&mut ilc, 0..2);
    assert_eq!(ilc.memory().trials(), 2);
    // After two trials v = e_1/2 + e_2; check one sample against the fake measurements.
    let k = 700;
    let e = |i| reference(k as f64 * H)[0][0] - fake_measurement(i, k).0[0];
    assert!((ilc.memory().feedforward(0)[k] - (0.5 * e(0) + e(1))).abs() < 1e-12);
    // Trial 2 applied v = e_1 at step k on top of the PD feedback.
    let (q, dq) = fake_measurement(1, k);
    let [qd, dqd, ddqd] = reference(k as f64 * H);
    let want = e(0) + ddqd[0] + 160.0 * (qd[0] - q[0]) + 80.0 * (dqd[0] - dq[0]);
    assert!((torques[1001 + k][0] - want).abs() < 1e-9);
    // Its memory cannot be resumed with the paper's law.
    let memory = ilc.into_memory();
    let err = IlcController::resume(paper(), &settings, H, memory)
        .err()
        .unwrap();
    assert!(
        err.to_string().contains("`law` is half-plus-error"),
        "{err}"
    );
}

#[test]
fn controller_types_can_move_between_threads() {
    fn send<T: Send>() {}
    send::<IlcController>();
    send::<TrialMemory>();
    send::<TrialRecord>();
}

#[test]
fn gains_for_another_number_of_joints_than_the_trajectory_s_name_both() {
    // One joint: q1 = t² sampled on [0, 1].
    let text: String = std::iter::once("time,q1\n".to_owned())
        .chain((0..=10).map(|k| format!("{},{}\n", k as f64 / 10.0, (k * k) as f64 / 100.0)))
        .collect();
    let trajectory =
        controller::CsvTrajectory::from_reader(std::path::Path::new("one.csv"), text.as_bytes())
            .unwrap();
    let err = IlcController::new(Arc::new(trajectory), &IlcSettings::paper(), 1e-3)
        .err()
        .expect("the paper's gains are for two joints");
    assert_eq!(
        err.to_string(),
        "`kp` has 2 joint value(s), but the trajectory has 1 joint(s)"
    );
}
