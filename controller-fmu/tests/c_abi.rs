//! IlcController through the C ABI: its torques equal `controller::IlcController::step`
//! bitwise for the same inputs and memory, when stepped like an importer does (t += h);
//! pure PD + q̈_d without a memory (checked against the formula), also on a trajectory from
//! `resources/trajectory.csv` (a sampled cubic, which the splines reproduce exactly);
//! mismatching gains, steps that end off the grid or past the table and bad resources are
//! refused with a message.

mod support;

use controller::{
    Controller, IlcController, IlcSettings, PaperTrajectory, Trajectory, TrialMemory,
};
use std::f64::consts::PI;
use std::sync::Arc;
use support::{file_uri, Fmu, ERROR, OK};

const H: f64 = 1e-3;
const IO: [&str; 4] = ["q1", "q2", "dq1", "dq2"];

/// A learned-looking memory: v_j(t_k) a smooth function with many distinct values.
fn memory() -> TrialMemory {
    let traj: Arc<dyn Trajectory> = Arc::new(PaperTrajectory::new());
    let mut memory = IlcController::new(traj, &IlcSettings::paper(), H)
        .unwrap()
        .into_memory();
    for (j, v) in memory.feedforward_mut().iter_mut().enumerate() {
        for (k, x) in v.iter_mut().enumerate() {
            *x = (j as f64 + 1.0) * (k as f64 * 0.0137).sin() + 0.25;
        }
    }
    memory.complete_trial();
    memory
}

/// Measured values near q_d(t) that differ at every step.
fn measured(t: f64) -> [f64; 4] {
    let c = (2.0 * PI * t).cos();
    [
        -c + 0.01 * (7.0 * t).sin(),
        c - 0.02 * t,
        0.3 * t,
        -0.1 * (3.0 * t).cos(),
    ]
}

#[test]
fn torques_equal_the_library_controller_bitwise_with_the_memory_from_resources() {
    let dir = tempfile::tempdir().unwrap();
    let resources = dir.path().join("res dir%#");
    std::fs::create_dir(&resources).unwrap();
    let memory = memory();
    memory.save(&resources.join("memory.json")).unwrap();
    let fmu = Fmu::new(Some(&file_uri(&resources))).expect("instantiate");
    assert_eq!(fmu.initialize(), OK);

    let traj: Arc<dyn Trajectory> = Arc::new(PaperTrajectory::new());
    let mut reference = IlcController::resume(traj, &IlcSettings::paper(), H, memory).unwrap();
    let mut t = 0.0;
    let mut max_tau: f64 = 0.0;
    for k in 0..=reference.steps() {
        let t_k = k as f64 * H;
        let y = measured(t_k);
        assert_eq!(fmu.set(&IO, &y), OK);
        let tau = fmu.get(&["tau1", "tau2"]).expect("outputs");
        let mut expected = [0.0; 2];
        reference
            .step(k, t_k, &y[..2], &y[2..], &mut expected)
            .unwrap();
        assert_eq!(tau[0].to_bits(), expected[0].to_bits(), "tau1 at k = {k}");
        assert_eq!(tau[1].to_bits(), expected[1].to_bits(), "tau2 at k = {k}");
        max_tau = max_tau.max(tau[0].abs());
        if k < reference.steps() {
            assert_eq!(fmu.step(t, H), OK);
            t += H; // accumulated like an importer, not k h
        }
    }
    assert!(max_tau > 1.0, "the feedforward contributes ({max_tau})");
    // A step past the end of the table: an error naming it.
    assert_eq!(fmu.step(t, H), ERROR);
    assert!(fmu.messages().iter().any(|m| m.contains("past the end")));
}

#[test]
fn without_a_memory_the_torque_is_pd_plus_the_reference_acceleration() {
    let fmu = Fmu::new(None).expect("instantiate");
    assert_eq!(fmu.set(&["kp1", "kv2"], &[10.0, 3.0]), OK);
    assert_eq!(fmu.initialize(), OK);
    let (kp, kv) = ([10.0, 80.0], [80.0, 3.0]);
    for k in 0..5 {
        let t = k as f64 * H;
        let y = measured(t);
        assert_eq!(fmu.set(&IO, &y), OK);
        let tau = fmu.get(&["tau1", "tau2"]).unwrap();
        let w = 2.0 * PI;
        let (s, c) = (w * t).sin_cos();
        let qd = [-c, c];
        let dqd = [w * s, -w * s];
        let ddqd = [w * w * c, -w * w * c];
        for j in 0..2 {
            let expected = ddqd[j] + kp[j] * (qd[j] - y[j]) + kv[j] * (dqd[j] - y[2 + j]);
            assert!(
                (tau[j] - expected).abs() <= 1e-12 * expected.abs().max(1.0),
                "k {k} j {j}"
            );
        }
        assert_eq!(fmu.step(t, H), OK);
    }
}

#[test]
fn gains_other_than_the_memory_s_are_refused_at_initialization() {
    let dir = tempfile::tempdir().unwrap();
    memory().save(&dir.path().join("memory.json")).unwrap();
    let fmu = Fmu::new(Some(&file_uri(dir.path()))).unwrap();
    assert_eq!(fmu.set(&["kp1"], &[100.0]), OK);
    assert_eq!(fmu.initialize(), ERROR);
    let messages = fmu.messages();
    assert!(
        messages
            .iter()
            .any(|m| m.contains("kp") && m.contains("memory.json")),
        "{messages:?}"
    );
}

#[test]
fn off_grid_times_and_bad_resources_are_errors() {
    // A step must end on the grid of the table, within it; a step of several h is one.
    let fmu = Fmu::new(None).unwrap();
    assert_eq!(fmu.initialize(), OK);
    assert_eq!(fmu.step(0.0, 0.4 * H), ERROR);
    assert!(fmu
        .messages()
        .iter()
        .any(|m| m.contains("t = 0.0004 is not on the grid")));
    let fmu = Fmu::new(None).unwrap();
    assert_eq!(fmu.initialize(), OK);
    assert_eq!(fmu.step(0.0, 3.0 * H), OK);
    assert!(fmu.get(&["tau1"]).is_ok());
    assert_eq!(fmu.step(3.0 * H, 1.0 - 3.0 * H), OK);
    assert!(fmu.get(&["tau1"]).is_ok());
    assert_eq!(fmu.step(1.0, H), ERROR);
    assert!(fmu
        .messages()
        .iter()
        .any(|m| m.contains("past the end of the learned table (t_N = 1)")));

    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("memory.json"), "{ not json").unwrap();
    let messages = Fmu::new(Some(&file_uri(dir.path())))
        .err()
        .expect("refused");
    assert!(
        messages.iter().any(|m| m.contains("memory.json")),
        "{messages:?}"
    );
    let messages = Fmu::new(Some("http://example.org/r"))
        .err()
        .expect("refused");
    assert!(
        messages.iter().any(|m| m.contains("not a file: URI")),
        "{messages:?}"
    );
}

#[test]
fn with_a_memory_the_start_values_are_its_gains_and_step() {
    let settings = IlcSettings {
        kp: vec![100.0, 50.0],
        kv: vec![50.0, 25.0],
        ..IlcSettings::paper()
    };
    let h = 2e-3;
    let traj: Arc<dyn Trajectory> = Arc::new(PaperTrajectory::new());
    let mut memory = IlcController::new(traj.clone(), &settings, h)
        .unwrap()
        .into_memory();
    for v in memory.feedforward_mut() {
        v.iter_mut()
            .enumerate()
            .for_each(|(k, x)| *x = k as f64 * 1e-3);
    }
    let dir = tempfile::tempdir().unwrap();
    memory.save(&dir.path().join("memory.json")).unwrap();
    let fmu = Fmu::new(Some(&file_uri(dir.path()))).unwrap();
    // No parameter set: initialization accepts the memory (the paper's gains would not).
    assert_eq!(fmu.initialize(), OK);
    assert_eq!(
        fmu.get(&["kp1", "kp2", "kv1", "kv2", "h"]).unwrap(),
        [100.0, 50.0, 50.0, 25.0, h]
    );
    let mut reference = IlcController::resume(traj, &settings, h, memory).unwrap();
    let y = measured(3.0 * h);
    assert_eq!(fmu.step(0.0, 3.0 * h), OK);
    assert_eq!(fmu.set(&IO, &y), OK);
    let mut expected = [0.0; 2];
    reference
        .step(3, 3.0 * h, &y[..2], &y[2..], &mut expected)
        .unwrap();
    assert_eq!(fmu.get(&["tau1", "tau2"]).unwrap(), expected);
}

/// Coefficients a, b, c, d of q_d,j(t) = a + b t + c t² + d t³ per joint: a not-a-knot cubic
/// spline through samples of a cubic is that cubic, so the FMU's q_d, q̇_d and q̈_d are known
/// in closed form.
const CUBIC: [[f64; 4]; 2] = [[-1.0, 0.5, -2.0, 1.5], [1.0, -0.25, 3.0, -2.0]];

/// q_d,j, q̇_d,j, q̈_d,j of [`CUBIC`] at `t`.
fn cubic(j: usize, t: f64) -> [f64; 3] {
    let [a, b, c, d] = CUBIC[j];
    [
        a + t * (b + t * (c + t * d)),
        b + t * (2.0 * c + 3.0 * d * t),
        2.0 * c + 6.0 * d * t,
    ]
}

/// A directory with `trajectory.csv` holding [`CUBIC`] at uneven times on [0, 1] s.
fn cubic_resources() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("time,q1,q2\n");
    for t in [0.0, 0.1, 0.25, 0.4, 0.6, 0.75, 0.9, 1.0] {
        csv += &format!("{t:?},{:?},{:?}\n", cubic(0, t)[0], cubic(1, t)[0]);
    }
    std::fs::write(dir.path().join("trajectory.csv"), csv).unwrap();
    dir
}

#[test]
fn a_trajectory_in_the_resources_is_the_default_and_is_followed() {
    let dir = cubic_resources();
    let fmu = Fmu::new(Some(&file_uri(dir.path()))).expect("instantiate");
    assert_eq!(fmu.initialize(), OK);
    assert_eq!(fmu.get_integer("trajectory"), Ok(2), "csv is the start");
    let (kp, kv) = ([160.0, 80.0], [80.0, 40.0]);
    let mut t = 0.0;
    let steps = 1000;
    for k in 0..=steps {
        let t_k = k as f64 * H;
        let y = measured(t_k);
        assert_eq!(fmu.set(&IO, &y), OK);
        let tau = fmu.get(&["tau1", "tau2"]).unwrap();
        for j in 0..2 {
            let [q, dq, ddq] = cubic(j, t_k);
            let expected = ddq + kp[j] * (q - y[j]) + kv[j] * (dq - y[2 + j]);
            // Rounding of the spline's coefficients, amplified by Kp: far below 1e-9 N·m.
            assert!((tau[j] - expected).abs() <= 1e-9, "k {k} j {j}: {tau:?}");
        }
        if k < steps {
            assert_eq!(fmu.step(t, H), OK);
            t += H;
        }
    }
    assert_eq!(fmu.step(t, H), ERROR, "past the trajectory's end");
}

#[test]
fn a_memory_learned_on_another_trajectory_is_refused() {
    let dir = cubic_resources();
    memory().save(&dir.path().join("memory.json")).unwrap();
    let fmu = Fmu::new(Some(&file_uri(dir.path()))).unwrap();
    assert_eq!(fmu.initialize(), ERROR);
    let messages = fmu.messages();
    assert!(
        messages
            .iter()
            .any(|m| m.contains("trajectory") && m.contains("memory.json")),
        "{messages:?}"
    );
    // The paper's trajectory, which the memory was learned on, is still selectable.
    let fmu = Fmu::new(Some(&file_uri(dir.path()))).unwrap();
    assert_eq!(fmu.set_integer("trajectory", 1), OK);
    assert_eq!(fmu.initialize(), OK);
}

#[test]
fn the_csv_trajectory_needs_its_file_with_two_joints() {
    let fmu = Fmu::new(None).unwrap();
    assert_eq!(fmu.initialize(), OK);
    assert_eq!(fmu.get_integer("trajectory"), Ok(1), "paper is the start");
    let fmu = Fmu::new(None).unwrap();
    assert_eq!(fmu.set_integer("trajectory", 3), ERROR, "no such item");
    let fmu = Fmu::new(None).unwrap();
    assert_eq!(fmu.set_integer("trajectory", 2), OK);
    assert_eq!(fmu.initialize(), ERROR);
    let messages = fmu.messages();
    assert!(
        messages
            .iter()
            .any(|m| m.contains("no resources/trajectory.csv")),
        "{messages:?}"
    );

    let dir = tempfile::tempdir().unwrap();
    for (csv, problem) in [
        (
            "time,q1,q2,q3\n0,0,0,0\n1,1,1,1\n2,4,4,4\n3,9,9,9\n",
            "3 joint(s)",
        ),
        ("time,q1,q2\n0,x,0\n", "not a number"),
    ] {
        std::fs::write(dir.path().join("trajectory.csv"), csv).unwrap();
        let messages = Fmu::new(Some(&file_uri(dir.path())))
            .err()
            .expect("refused");
        assert!(
            messages
                .iter()
                .any(|m| m.contains("trajectory.csv") && m.contains(problem)),
            "{messages:?}"
        );
    }
}
