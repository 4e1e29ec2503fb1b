//! The finite-difference sensitivity of the closed-loop trial on TwoLinkArm.fmu against an
//! analytic one. A frictionless arm without gravity held at a fixed point by the PD
//! feedback is, for small perturbations, the double integrator M(q0) δq̈ = δτ under the
//! zero-order hold, with δτ_m = δv_m − Kp δq_m − Kv δq̇_m sampled at the communication points.
//! Its exact discretisation is x_{m+1} = (Φ − Γ K) x_m + Γ δv_m with Φ = [[I, hI], [0, I]],
//! Γ = [h²/2 M⁻¹; h M⁻¹], K = [Kp Kv], so G_{mk} = C (Φ − ΓK)^{m−k−1} Γ. Needs the plant FMU
//! (`ILCOSIM_FMU`); skipped with a printed reason without it.

use controller::{CsvTrajectory, IlcSettings, Trajectory};
use cosim::master::{
    arm_sensitivity_model, ArmIlcConfig, Difference, FiniteDifference, Friction, Restart,
};
use fmi_import::Fmu;
use nalgebra::{DMatrix, Matrix2, Matrix4, Vector4};
use std::sync::Arc;
use test_support::artifacts::fmu_or_skip;

const H: f64 = 1e-3;
const Q0: [f64; 2] = [0.3, 0.5];
const M1: f64 = 6.0;
const M2: f64 = 4.0;
const L1: f64 = 0.4;
const L2: f64 = 0.4;

/// q_d ≡ Q0 for 0.2 s.
fn fixed_point(dir: &std::path::Path) -> Arc<dyn Trajectory> {
    let path = dir.join("fixed.csv");
    let mut text = String::from("time,q1,q2\n");
    for i in 0..=20 {
        text += &format!("{},{},{}\n", i as f64 * 0.01, Q0[0], Q0[1]);
    }
    std::fs::write(&path, text).unwrap();
    Arc::new(CsvTrajectory::from_path(&path).unwrap())
}

fn config() -> ArmIlcConfig {
    ArmIlcConfig {
        friction: "none".parse::<Friction>().unwrap(),
        parameters: [
            "g=0".to_owned(),
            format!("m1={M1}"),
            format!("m2={M2}"),
            format!("l1={L1}"),
            format!("l2={L2}"),
        ]
        .into(),
        settings: IlcSettings::paper(),
        step: H,
        restart: Restart::RestoreState,
    }
}

/// The analytic G of the module docs, lifted as `Sensitivity` lays it out.
fn analytic(steps: usize, kp: &[f64], kv: &[f64]) -> DMatrix<f64> {
    let c2 = Q0[1].cos();
    let m22 = M2 * L2 * L2;
    let m12 = m22 + M2 * L1 * L2 * c2;
    let m11 = (M1 + M2) * L1 * L1 + m22 + 2.0 * M2 * L1 * L2 * c2;
    let m_inv = Matrix2::new(m11, m12, m12, m22).try_inverse().unwrap();
    let mut phi = Matrix4::identity();
    phi[(0, 2)] = H;
    phi[(1, 3)] = H;
    let mut gamma = nalgebra::Matrix4x2::zeros();
    gamma
        .fixed_view_mut::<2, 2>(0, 0)
        .copy_from(&(m_inv * H * H / 2.0));
    gamma.fixed_view_mut::<2, 2>(2, 0).copy_from(&(m_inv * H));
    let mut k = nalgebra::Matrix2x4::zeros();
    for j in 0..2 {
        k[(j, j)] = kp[j];
        k[(j, j + 2)] = kv[j];
    }
    let closed = phi - gamma * k;
    let mut g = DMatrix::zeros(2 * steps, 2 * steps);
    for col in 0..2 {
        // The response to a unit δv_col(t_0), shifted down the block diagonals.
        let mut x: Vector4<f64> = gamma.column(col).into_owned();
        for d in 0..steps {
            for k in 0..steps - d {
                let m = k + d; // row block of q(t_{m+1})
                g[(2 * m, 2 * k + col)] = x[0];
                g[(2 * m + 1, 2 * k + col)] = x[1];
            }
            x = closed * x;
        }
    }
    g
}

#[test]
fn finite_differences_match_the_analytic_sensitivity_at_a_fixed_point() {
    let Some(path) = fmu_or_skip(module_path!()) else {
        return;
    };
    let fmu = Fmu::open(&path).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let trajectory = fixed_point(dir.path());
    let config = config();
    let steps = 200;
    let exact = analytic(steps, &config.settings.kp, &config.settings.kv);
    let scale = exact.amax();
    let about = vec![vec![0.0; steps + 1]; 2];
    let mut by_workers = Vec::new();
    for (difference, workers) in [
        (Difference::Forward, 1),
        (Difference::Forward, 2),
        (Difference::Central, 2),
    ] {
        let method = FiniteDifference {
            delta: 1e-4,
            difference,
            workers,
        };
        let model = arm_sensitivity_model(&fmu, trajectory.clone(), &config, &[], method).unwrap();
        let g = model
            .linearise(&about)
            .unwrap()
            .sensitivity
            .matrix()
            .clone();
        // The arm is linear here up to the q-dependence of M (δq ≈ 1e-8 rad, a relative
        // effect of that order) and the integrator's error (rtol 1e-10). Measured: 1.7e-7 of
        // the largest entry for forward and central differences alike; the bound leaves a
        // factor of 6 and is far below the entries that matter.
        let error = (&g - &exact).amax();
        eprintln!(
            "{difference} ({workers} workers): max error / max entry = {:.3e}",
            error / scale
        );
        assert!(
            error <= 1e-6 * scale,
            "{difference} ({workers} workers): max error {error:e}, max |G| {scale:e}"
        );
        by_workers.push(g);
    }
    // The columns do not depend on which worker computed them.
    assert_eq!(by_workers[0], by_workers[1]);
}
