//! Each learning law's update equals its formula, computed here independently, on a
//! synthetic trial record.

use controller::{
    ArimotoLaw, ControllerError, LawKind, LearningLaw, MemorySettings, PaperTrajectory, QFilter,
    TrialMemory, TrialRecord,
};
use std::collections::BTreeMap;
use std::f64::consts::PI;

const H: f64 = 1e-2;
const N: usize = 100;
const L: [f64; 2] = [6.0, 4.5];
const LAMBDA: [f64; 2] = [7.0 / 3.0, 1.25];

fn settings(law: &str) -> MemorySettings {
    MemorySettings {
        law: law.into(),
        learning_gain: L.to_vec(),
        lambda: LAMBDA.to_vec(),
        kp: vec![160.0, 80.0],
        kv: vec![80.0, 40.0],
        q_filter_hz: None,
        trajectory: "test".into(),
        extra: BTreeMap::new(),
    }
}

/// Synthetic previous memory v_i and trial record (e, ė, τ), all distinct per joint.
fn v_prev(j: usize, t: f64) -> f64 {
    (1.0 + j as f64) * (3.0 * t).sin() - 0.5
}
fn e(j: usize, t: f64) -> f64 {
    0.01 * (t * (5.0 + j as f64)).cos() + 0.002 * t
}
fn de(j: usize, t: f64) -> f64 {
    -0.03 * (t * (2.0 + j as f64)).sin()
}
fn tau(j: usize, t: f64) -> f64 {
    10.0 * (j as f64 - 0.5) + t * t
}
/// q̈_d of the paper's trajectory, written here: [4π² cos 2πt, −4π² cos 2πt].
fn ddqd(j: usize, t: f64) -> f64 {
    let a = 4.0 * PI * PI * (2.0 * PI * t).cos();
    if j == 0 {
        a
    } else {
        -a
    }
}

fn memory_and_record(law: &str) -> (TrialMemory, TrialRecord) {
    let mut memory = TrialMemory::new(settings(law), 2, N + 1, H).unwrap();
    for (j, v) in memory.feedforward_mut().iter_mut().enumerate() {
        for (k, x) in v.iter_mut().enumerate() {
            *x = v_prev(j, k as f64 * H);
        }
    }
    let mut record = TrialRecord::new(2, H, N + 1).unwrap();
    for k in 0..=N {
        let t = k as f64 * H;
        record
            .push(
                t,
                &[e(0, t), e(1, t)],
                &[de(0, t), de(1, t)],
                &[tau(0, t), tau(1, t)],
            )
            .unwrap();
    }
    (memory, record)
}

fn law(kind: LawKind, q_filter: Option<QFilter>) -> ArimotoLaw {
    ArimotoLaw::new(kind, L.to_vec(), LAMBDA.to_vec(), q_filter).unwrap()
}

/// The update formula of each law at sample time t, joint j.
fn formula(kind: LawKind, j: usize, t: f64) -> f64 {
    let (l, lam) = (L[j], LAMBDA[j]);
    match kind {
        LawKind::Pd => v_prev(j, t) + l * (de(j, t) + lam * e(j, t)),
        LawKind::P => v_prev(j, t) + l * lam * e(j, t),
        LawKind::D => v_prev(j, t) + l * de(j, t),
        LawKind::CurrentIteration => tau(j, t) - ddqd(j, t) + l * (de(j, t) + lam * e(j, t)),
    }
}

#[test]
fn each_law_update_equals_its_formula() {
    for kind in LawKind::ALL {
        let (mut memory, record) = memory_and_record(kind.name());
        law(kind, None)
            .update(&mut memory, &record, &PaperTrajectory::new())
            .unwrap();
        assert_eq!(memory.trials(), 0, "the law itself does not count trials");
        for j in 0..2 {
            for (k, &got) in memory.feedforward(j).iter().enumerate() {
                let want = formula(kind, j, k as f64 * H);
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "{kind} joint {} k {k}: {got} vs {want}",
                    j + 1
                );
            }
        }
    }
}

#[test]
fn q_filtered_update_is_the_filtered_unfiltered_update() {
    // v_{i+1} = Q[v_i + Δ_i]: the filtered law equals the filter applied to the formula.
    let q = QFilter::new(5.0, H).unwrap();
    for kind in LawKind::ALL {
        let (mut memory, record) = memory_and_record(kind.name());
        law(kind, Some(q.clone()))
            .update(&mut memory, &record, &PaperTrajectory::new())
            .unwrap();
        for j in 0..2 {
            let mut want: Vec<f64> = (0..=N).map(|k| formula(kind, j, k as f64 * H)).collect();
            q.apply(&mut want);
            for (k, (&got, &w)) in memory.feedforward(j).iter().zip(&want).enumerate() {
                assert!(
                    (got - w).abs() <= 1e-12 * w.abs().max(1.0),
                    "{kind} j {j} k {k}"
                );
            }
        }
    }
}

#[test]
fn law_names_parse_and_unknown_names_are_rejected() {
    for kind in LawKind::ALL {
        assert_eq!(kind.name().parse::<LawKind>().unwrap(), kind);
        assert_eq!(kind.to_string(), kind.name());
    }
    assert_eq!(
        "current-iteration".parse::<LawKind>().unwrap(),
        LawKind::CurrentIteration
    );
    let err = "pid".parse::<LawKind>().unwrap_err();
    assert!(matches!(err, ControllerError::UnknownLaw { ref name } if name == "pid"));
    let msg = err.to_string();
    assert!(
        msg.contains("`pid`") && msg.contains("current-iteration"),
        "{msg}"
    );
}

#[test]
fn mismatched_records_and_gains_are_rejected() {
    let traj = PaperTrajectory::new();
    let (mut memory, _) = memory_and_record("pd");
    let pd = law(LawKind::Pd, None);
    // Incomplete trial.
    let mut short = TrialRecord::new(2, H, N).unwrap();
    for k in 0..N {
        short
            .push(k as f64 * H, &[0.0; 2], &[0.0; 2], &[0.0; 2])
            .unwrap();
    }
    let msg = pd
        .update(&mut memory, &short, &traj)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("100 samples") && msg.contains("101"), "{msg}");
    // Other step size.
    let other_step = TrialRecord::new(2, 2.0 * H, 0).unwrap();
    let msg = pd
        .update(&mut memory, &other_step, &traj)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("step"), "{msg}");
    // Other joint count.
    let one_joint = TrialRecord::new(1, H, 0).unwrap();
    let msg = pd
        .update(&mut memory, &one_joint, &traj)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("1 joints"), "{msg}");
    // Memory untouched by the failed updates.
    assert_eq!(memory.feedforward(0)[7], v_prev(0, 7.0 * H));
    // Gains: L and Λ must be positive, finite, one per joint.
    let bad = ArimotoLaw::new(LawKind::Pd, vec![6.0, 0.0], LAMBDA.to_vec(), None).unwrap_err();
    assert!(bad.to_string().contains("learning_gain[2]"), "{bad}");
    let bad = ArimotoLaw::new(LawKind::P, L.to_vec(), vec![f64::NAN, 1.0], None).unwrap_err();
    assert!(bad.to_string().contains("lambda[1]"), "{bad}");
    let bad = ArimotoLaw::new(LawKind::D, L.to_vec(), vec![1.0], None).unwrap_err();
    assert!(bad.to_string().contains("lambda"), "{bad}");
    // A Q-filter designed for another step.
    let wrong_q = law(LawKind::Pd, Some(QFilter::new(5.0, 1e-3).unwrap()));
    let (mut memory, record) = memory_and_record("pd");
    let msg = wrong_q
        .update(&mut memory, &record, &traj)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("q_filter"), "{msg}");
}
