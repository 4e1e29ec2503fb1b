//! End-to-end: the paper's PD-type ILC with current-trial feedback, driven exactly as the
//! co-simulation master drives it, on an independent plant written here: two decoupled masses
//! with viscous friction and a constant load, m q̈ = τ − b q̇ − g, integrated exactly under
//! the zero-order hold. The masses differ from 1, so the controller's q̈_d feedforward is
//! wrong and friction and load are unknown to it: only learning can remove the error.

use controller::{
    Controller, IlcController, IlcSettings, LawKind, PaperTrajectory, Trajectory, TrialRecord,
};
use std::f64::consts::PI;
use std::sync::Arc;

const MASS: [f64; 2] = [2.0, 0.5];
const DAMPING: [f64; 2] = [3.0, 1.0];
const LOAD: [f64; 2] = [1.5, -0.7];
const H: f64 = 1e-3;

/// Exact step of m ẍ = u − b ẋ − g over `h` with constant u.
fn exact_step(x: &mut f64, v: &mut f64, u: f64, j: usize, h: f64) {
    let (m, b) = (MASS[j], DAMPING[j]);
    let v_inf = (u - LOAD[j]) / b;
    let decay = (-b * h / m).exp();
    *x += v_inf * h + (*v - v_inf) * (m / b) * (1.0 - decay);
    *v = v_inf + (*v - v_inf) * decay;
}

/// The reference, written independently of the crate's `PaperTrajectory`.
fn reference(t: f64) -> [f64; 2] {
    let c = (2.0 * PI * t).cos();
    [-c, c]
}

/// Runs one trial the way the master does; returns Σ_k Σ_j |e_j(t_k)| h computed here from
/// the plant state.
fn run_trial(ilc: &mut IlcController, record: &mut TrialRecord) -> f64 {
    let traj: Arc<dyn Trajectory> = ilc.trajectory().clone();
    let n = ilc.steps();
    let (mut q, mut dq) = ([-1.0, 1.0], [0.0, 0.0]); // q_d(0), q̇_d(0)
    let mut tau = [0.0; 2];
    let mut l1 = 0.0;
    ilc.reset();
    record.clear();
    for k in 0..=n {
        let t = k as f64 * H;
        ilc.step(k, t, &q, &dq, &mut tau).unwrap();
        record.push_measured(t, &q, &dq, &tau, &*traj).unwrap();
        let qd = reference(t);
        l1 += ((qd[0] - q[0]).abs() + (qd[1] - q[1]).abs()) * H;
        if k < n {
            for j in 0..2 {
                exact_step(&mut q[j], &mut dq[j], tau[j], j, H);
            }
        }
    }
    l1
}

fn errors_over_trials(settings: &IlcSettings, trials: usize) -> Vec<f64> {
    let mut ilc = IlcController::new(Arc::new(PaperTrajectory::new()), settings, H).unwrap();
    let mut record = TrialRecord::new(2, H, ilc.steps() + 1).unwrap();
    (0..trials)
        .map(|_| {
            let l1 = run_trial(&mut ilc, &mut record);
            ilc.learn(&record).unwrap();
            l1
        })
        .collect()
}

/// Per-trial contraction |1 − 𝓛_j(s)/G_j(s)| at the trajectory's frequency (1 Hz) of the
/// linearised trial-to-trial error map of joint j: the closed loop under current feedback has
/// characteristic polynomial G_j(s) = m s² + (Kv + b) s + Kp, and the law feeds back the
/// previous error through 𝓛_j(s) (pd: L(s + Λ), p: LΛ, d: L s,
/// current-iteration: (Kp + LΛ) + (Kv + L) s). Computed here from the settings, not from
/// the crate.
fn predicted_contraction(settings: &IlcSettings, j: usize) -> f64 {
    let w = 2.0 * PI;
    let (l, lam, kp, kv) = (
        settings.learning_gain[j],
        settings.lambda[j],
        settings.kp[j],
        settings.kv[j],
    );
    // Complex numbers as (re, im); s = iω.
    let g = (kp - MASS[j] * w * w, (kv + DAMPING[j]) * w);
    let law = match settings.law {
        LawKind::Pd => (l * lam, l * w),
        LawKind::P => (l * lam, 0.0),
        LawKind::D => (0.0, l * w),
        LawKind::CurrentIteration => (kp + l * lam, (kv + l) * w),
    };
    let den = g.0 * g.0 + g.1 * g.1;
    let ratio = (
        (law.0 * g.0 + law.1 * g.1) / den,
        (law.1 * g.0 - law.0 * g.1) / den,
    );
    ((1.0 - ratio.0).powi(2) + ratio.1.powi(2)).sqrt()
}

fn settings_for(law: LawKind) -> IlcSettings {
    IlcSettings {
        law,
        ..IlcSettings::paper()
    }
}

#[test]
fn pd_ilc_with_current_feedback_converges_monotonically() {
    let settings = IlcSettings::paper();
    let errors = errors_over_trials(&settings, 30);
    eprintln!("pd error_l1 per trial: {errors:.3?}");
    for (i, w) in errors.windows(2).enumerate() {
        assert!(
            w[1] < w[0],
            "error grew from trial {} to {}: {w:?}",
            i + 1,
            i + 2
        );
    }
    // The slower joint sets the rate: ρ = 0.925 per trial for joint 1 (0.849 for joint 2),
    // so 29 updates should reduce the error at least by ρ^29 ≈ 0.10.
    let rho = predicted_contraction(&settings, 0).max(predicted_contraction(&settings, 1));
    let ratio = errors[29] / errors[0];
    eprintln!(
        "pd: ratio {ratio:.3e}, predicted bound {:.3e}",
        rho.powi(29)
    );
    assert!(
        ratio < 0.1,
        "error_l1 reduced only by {ratio:e} over 30 trials"
    );
    assert!(
        ratio <= rho.powi(29),
        "ratio {ratio:e} above the linear prediction {:e}",
        rho.powi(29)
    );
    // Late in learning the slowest mode dominates: the per-trial ratio approaches ρ.
    let late = errors[29] / errors[28];
    assert!(
        (late - rho).abs() < 0.03,
        "late per-trial ratio {late} vs predicted {rho}"
    );
}

#[test]
fn laws_converge_at_their_predicted_rates() {
    let run = |law| errors_over_trials(&settings_for(law), 30);
    let (pd, p, d, ci) = (
        run(LawKind::Pd),
        run(LawKind::P),
        run(LawKind::D),
        run(LawKind::CurrentIteration),
    );
    for (law, errors) in [("pd", &pd), ("p", &p), ("d", &d)] {
        assert!(
            errors.windows(2).all(|w| w[1] < w[0]),
            "{law}: error not decreasing monotonically: {errors:?}"
        );
    }
    let rho = |law| {
        let s = settings_for(law);
        predicted_contraction(&s, 0).max(predicted_contraction(&s, 1))
    };
    eprintln!(
        "after 30 trials / first: pd {:.3e}, p {:.3e}, d {:.3e}, current-iteration {:.3e}",
        pd[29] / pd[0],
        p[29] / p[0],
        d[29] / d[0],
        ci[29] / ci[0]
    );
    // P-type barely learns at 1 Hz (ρ ≈ 0.996): slow but steady.
    assert!(rho(LawKind::P) > 0.99);
    assert!(p[29] / p[0] <= rho(LawKind::P).powi(29) && p[29] / p[0] > 0.3);
    // D-type: ρ ≈ 0.929.
    assert!(d[29] / d[0] <= rho(LawKind::D).powi(29));
    // Current-iteration absorbs the feedback gains into the update: ρ ≈ 0.18, so it is
    // within 1e-3 of the first trial's error after 10 trials (where a floor of ~1e-5 set by
    // the first step, which no law learns, takes over).
    assert!(rho(LawKind::CurrentIteration) < 0.2);
    assert!(
        ci[9] / ci[0] < 1e-3,
        "current-iteration after 10 trials: {:e}",
        ci[9] / ci[0]
    );
    assert!(ci[9] < pd[9] && pd[29] < p[29]);
}
