//! Norm-optimal ILC with an exact model on a linear plant written here: a coupled two-mass
//! system M q̈ = τ − B q̇ − K q − g (RK4, 4 substeps per communication step), under the
//! paper's PD feedback. G is the closed loop's impulse response, computed here by
//! superposition on the deviation system; the error of each trial must then be
//! r (GGᵀ + rI)⁻¹ times the previous one, which an SVD of G (not the law's Cholesky) predicts.

use controller::{
    Controller, IlcController, IlcSettings, NormOptimalLaw, NormOptimalSchedule, PaperTrajectory,
    Sensitivity, Trajectory, TrialRecord,
};
use nalgebra::{DMatrix, DVector, Matrix2, Vector2};
use std::sync::Arc;

const H: f64 = 0.01;
const SUBSTEPS: usize = 4;

fn mass() -> Matrix2<f64> {
    Matrix2::new(2.0, 0.4, 0.4, 0.8)
}

/// One RK4 communication step of M q̈ = u − B q̇ − K q − load with u held.
fn step(q: &mut Vector2<f64>, dq: &mut Vector2<f64>, u: Vector2<f64>, load: Vector2<f64>) {
    let m_inv = mass().try_inverse().unwrap();
    let damping = Matrix2::new(3.0, -0.5, -0.5, 1.0);
    let stiffness = Matrix2::new(4.0, 0.0, 0.0, 9.0);
    let f = |q: Vector2<f64>, dq: Vector2<f64>| m_inv * (u - damping * dq - stiffness * q - load);
    let dt = H / SUBSTEPS as f64;
    let (mut x, mut v) = (*q, *dq);
    for _ in 0..SUBSTEPS {
        let (k1q, k1v) = (v, f(x, v));
        let (k2q, k2v) = (
            v + k1v * dt / 2.0,
            f(x + k1q * dt / 2.0, v + k1v * dt / 2.0),
        );
        let (k3q, k3v) = (
            v + k2v * dt / 2.0,
            f(x + k2q * dt / 2.0, v + k2v * dt / 2.0),
        );
        let (k4q, k4v) = (v + k3v * dt, f(x + k3q * dt, v + k3v * dt));
        x += (k1q + 2.0 * k2q + 2.0 * k3q + k4q) * dt / 6.0;
        v += (k1v + 2.0 * k2v + 2.0 * k3v + k4v) * dt / 6.0;
    }
    (*q, *dq) = (x, v);
}

fn run_trial(ilc: &mut IlcController, record: &mut TrialRecord) -> DVector<f64> {
    let traj: Arc<dyn Trajectory> = ilc.trajectory().clone();
    let n = ilc.steps();
    let (mut q, mut dq) = (Vector2::new(-1.0, 1.0), Vector2::zeros());
    let mut tau = [0.0; 2];
    record.clear();
    for k in 0..=n {
        let t = k as f64 * H;
        ilc.step(k, t, q.as_slice(), dq.as_slice(), &mut tau)
            .unwrap();
        record
            .push_measured(t, q.as_slice(), dq.as_slice(), &tau, &*traj)
            .unwrap();
        if k < n {
            step(&mut q, &mut dq, Vector2::from(tau), Vector2::new(1.5, -0.7));
        }
    }
    DVector::from_fn(2 * n, |i, _| record.error(i % 2)[i / 2 + 1])
}

/// ∂q/∂v of the closed loop: the deviation system (no load, no reference) under
/// δτ = δv − Kp δq − Kv δq̇, excited by a unit δv_j(t_k).
fn impulse_response(steps: usize, kp: &[f64], kv: &[f64]) -> DMatrix<f64> {
    let mut g = DMatrix::zeros(2 * steps, 2 * steps);
    for k in 0..steps {
        for j in 0..2 {
            let (mut q, mut dq) = (Vector2::zeros(), Vector2::zeros());
            for m in k..steps {
                let mut u =
                    Vector2::new(-kp[0] * q[0] - kv[0] * dq[0], -kp[1] * q[1] - kv[1] * dq[1]);
                if m == k {
                    u[j] += 1.0;
                }
                step(&mut q, &mut dq, u, Vector2::zeros());
                g[(2 * m, 2 * k + j)] = q[0];
                g[(2 * m + 1, 2 * k + j)] = q[1];
            }
        }
    }
    g
}

#[test]
fn with_an_exact_model_the_error_contracts_by_r_over_sigma_squared_plus_r() {
    let settings = IlcSettings::paper();
    let r_rel = 1e-6;
    let schedule = NormOptimalSchedule {
        r: r_rel,
        r_late: r_rel,
        rebuild: 0,
        rebuild2: 0,
        ..Default::default()
    };
    let law = NormOptimalLaw::new(schedule, None).unwrap();
    let trajectory = Arc::new(PaperTrajectory::new());
    let mut ilc = IlcController::with_law(trajectory, &settings, H, Box::new(law), None).unwrap();
    let steps = ilc.steps();
    let g = impulse_response(steps, &settings.kp, &settings.kv);
    let svd = g.clone().svd(true, false);
    let sigma_max = svd.singular_values.max();
    let r = r_rel * sigma_max * sigma_max;
    let u = svd.u.unwrap();
    // r (GGᵀ + rI)⁻¹ = U diag(r / (σ² + r)) Uᵀ (G is square and nonsingular here).
    let contraction = svd.singular_values.map(|s| r / (s * s + r));
    let predict = |e: &DVector<f64>| &u * (u.transpose() * e).component_mul(&contraction);
    let mut record = TrialRecord::new(2, H, steps + 1).unwrap();
    let mut e = run_trial(&mut ilc, &mut record);
    let first = e.norm();
    for trial in 1..=5u64 {
        if let Some(about) = ilc.law().linearise_about(trial, ilc.memory()) {
            assert_eq!(trial, 1, "a fixed schedule linearises only once");
            let sensitivity = Sensitivity::new(2, g.clone(), about).unwrap();
            ilc.law().set_sensitivity(sensitivity).unwrap();
        }
        ilc.learn(&record).unwrap();
        let expected = predict(&e);
        let next = run_trial(&mut ilc, &mut record);
        let deviation = (&next - &expected).norm();
        // The law's solve is accurate to cond(GᵀG + rI) ε ≈ ε / r_rel relative to the step.
        assert!(
            deviation <= 1e-7 * (e.norm() + expected.norm()),
            "trial {trial}: ‖e − prediction‖ = {deviation:e}, ‖e‖ = {:e}",
            next.norm()
        );
        assert!(next.norm() < e.norm(), "trial {trial}: error grew");
        e = next;
    }
    assert!(e.norm() < 1e-3 * first, "{} vs {first}", e.norm());
}
