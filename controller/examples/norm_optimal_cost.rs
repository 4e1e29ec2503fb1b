//! What norm-optimal ILC's law costs once it has G: its preparation of a new G (the Gram
//! matrix GᵀG and ‖G‖²), the first update after it (the Cholesky factor of GᵀG + rI, then
//! the solve) and every later update (Gᵀe and two triangular solves), on 1 and on 2 workers
//! (rayon pools; only the Gram matrix runs in parallel), in alternating pairs.
//!
//! ```text
//! cargo run --release -p controller --example norm_optimal_cost -- \
//!     [--duration S] [--step H] [--pairs P] [--out FILE]
//! ```
//!
//! The problem is the size of the reference experiment (by default 1 s at h = 1 ms, two
//! joints: G is 2000 × 2000). G is the closed loop's sensitivity for a linear model of it:
//! the arm's inertia M at q_d(0) under the paper's PD feedback, M δq̈ + Kv δq̇ + Kp δq = δv,
//! discretised exactly with the feedforward held over each step, so G has the causal block
//! structure and the scaling of the FMU's. The costs depend on the sizes (and, for ‖G‖², on
//! the power iteration's count), not on the plant's friction. The error e is what an
//! uncompensated Coulomb-like torque 2 tanh(50 q̇_d) N·m leaves, e = G w.
//!
//! Each of the P + 1 pairs (the first a warm-up, not written) times the phases on 1 worker,
//! then on 2; the updates of both must give the same feedforward bit for bit, and it must
//! solve (GᵀG + r̂ I) δ = Gᵀe for one r̂ > 0. The figures are written as `key value...`
//! lines (`norm_optimal.<phase>_s.<workers>` with one value per pair) to FILE, else to
//! standard output, for `cargo xtask bench` (row 11).

use controller::lifted::causal_gram;
use controller::{
    grid_steps, IlcSettings, LearningLaw, NormOptimalLaw, NormOptimalSchedule, PaperTrajectory,
    Sensitivity, Trajectory, TrialMemory, TrialRecord,
};
use nalgebra::{DMatrix, DVector, Matrix2};
use std::fmt::Write as _;
use std::time::Instant;

type Error = Box<dyn std::error::Error + Send + Sync>;

/// The phases timed, in the order they run.
const PHASES: [&str; 4] = ["gram", "prepare", "first_update", "update"];
/// The worker counts compared.
const WORKERS: [usize; 2] = [1, 2];

struct Args {
    duration: f64,
    step: f64,
    pairs: usize,
    out: Option<std::path::PathBuf>,
}

fn parse_args() -> Result<Args, Error> {
    let mut args = Args {
        duration: 1.0,
        step: 1e-3,
        pairs: 5,
        out: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let value = it.next().ok_or_else(|| format!("{flag} needs a value"))?;
        let bad = |e: &dyn std::fmt::Display| format!("{flag} {value}: {e}");
        match flag.as_str() {
            "--duration" => args.duration = value.parse().map_err(|e| bad(&e))?,
            "--step" => args.step = value.parse().map_err(|e| bad(&e))?,
            "--pairs" => args.pairs = value.parse().map_err(|e| bad(&e))?,
            "--out" => args.out = Some(value.into()),
            other => return Err(format!("unknown argument `{other}`").into()),
        }
    }
    if args.pairs == 0 {
        return Err("--pairs must be at least 1".into());
    }
    Ok(args)
}

/// The sensitivity ∂q/∂v of M δq̈ + Kv δq̇ + Kp δq = δv, v held over each step h, for
/// `steps` steps: block (m − 1, k) is q(t_m) from v(t_k), C Ad^(m−1−k) Bd.
fn linear_sensitivity(steps: usize, h: f64, settings: &IlcSettings) -> DMatrix<f64> {
    let (mut qd, mut dqd, mut ddqd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    PaperTrajectory::new().eval(0.0, &mut qd, &mut dqd, &mut ddqd);
    // The reference paper's arm (m1 = 6 kg, m2 = 4 kg, l1 = l2 = 0.4 m) at q_d(0).
    let (m1, m2, l1, l2) = (6.0, 4.0, 0.4, 0.4);
    let c2 = qd[1].cos();
    let m22 = m2 * l2 * l2;
    let m12 = m22 + m2 * l1 * l2 * c2;
    let m11 = (m1 + m2) * l1 * l1 + m22 + 2.0 * m2 * l1 * l2 * c2;
    let m_inv = Matrix2::new(m11, m12, m12, m22)
        .try_inverse()
        .expect("the inertia matrix is positive definite");
    let kp = Matrix2::new(settings.kp[0], 0.0, 0.0, settings.kp[1]);
    let kv = Matrix2::new(settings.kv[0], 0.0, 0.0, settings.kv[1]);
    // exp([[A, B], [0, 0]] h) = [[Ad, Bd], [0, I]] for x = (δq, δq̇), A = [[0, I], [−M⁻¹Kp,
    // −M⁻¹Kv]], B = [0; M⁻¹].
    let mut augmented = DMatrix::<f64>::zeros(6, 6);
    augmented
        .view_mut((0, 2), (2, 2))
        .copy_from(&Matrix2::identity());
    augmented.view_mut((2, 0), (2, 2)).copy_from(&(-m_inv * kp));
    augmented.view_mut((2, 2), (2, 2)).copy_from(&(-m_inv * kv));
    augmented.view_mut((2, 4), (2, 2)).copy_from(&m_inv);
    let discrete = (augmented * h).exp();
    let ad = discrete.view((0, 0), (4, 4)).clone_owned();
    let mut x = discrete.view((0, 4), (4, 2)).clone_owned();
    let mut g = DMatrix::zeros(2 * steps, 2 * steps);
    for lag in 0..steps {
        for k in 0..steps - lag {
            g.view_mut((2 * (k + lag), 2 * k), (2, 2))
                .copy_from(&x.view((0, 0), (2, 2)));
        }
        x = &ad * x;
    }
    g
}

/// The record of a trial whose error is e (lifted as G's rows), on `steps` steps.
fn record_of(e: &DVector<f64>, steps: usize, h: f64) -> Result<TrialRecord, Error> {
    let mut record = TrialRecord::new(2, h, steps + 1)?;
    for k in 0..=steps {
        let ek = if k == 0 {
            [0.0; 2]
        } else {
            [e[2 * (k - 1)], e[2 * (k - 1) + 1]]
        };
        record.push(k as f64 * h, &ek, &[0.0; 2], &[0.0; 2])?;
    }
    Ok(record)
}

/// One timed round on a pool of `workers` threads: the seconds of each phase and the
/// feedforward the update gives.
fn round(
    workers: usize,
    sensitivity: &Sensitivity,
    memory: &TrialMemory,
    record: &TrialRecord,
) -> Result<([f64; 4], Vec<Vec<f64>>), Error> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(workers)
        .build()?;
    pool.install(|| {
        let trajectory = PaperTrajectory::new();
        let law = NormOptimalLaw::new(NormOptimalSchedule::default(), None)?;
        let timed = |f: &mut dyn FnMut() -> Result<(), Error>| -> Result<f64, Error> {
            let start = Instant::now();
            f()?;
            Ok(start.elapsed().as_secs_f64())
        };
        let gram = timed(&mut || {
            std::hint::black_box(causal_gram(sensitivity.matrix(), 2));
            Ok(())
        })?;
        let g = sensitivity.clone();
        let mut g = Some(g);
        let prepare = timed(&mut || Ok(law.set_sensitivity(g.take().expect("once"))?))?;
        let mut first = memory.clone();
        let first_update = timed(&mut || Ok(law.update(&mut first, record, &trajectory)?))?;
        let mut next = memory.clone();
        let update = timed(&mut || Ok(law.update(&mut next, record, &trajectory)?))?;
        if first.feedforward_all() != next.feedforward_all() {
            return Err("the update with the kept factor differs from the first".into());
        }
        Ok((
            [gram, prepare, first_update, update],
            first.feedforward_all().to_vec(),
        ))
    })
}

/// Checks that δ (the learned feedforward, lifted) solves (GᵀG + r̂ I) δ = Gᵀe for one
/// r̂ > 0, to the accuracy cond(GᵀG + rI) ε ≈ ε / 1e-8 of the default r; returns r̂.
fn check_solution(g: &DMatrix<f64>, e: &DVector<f64>, v: &[Vec<f64>]) -> Result<f64, Error> {
    let steps = g.ncols() / 2;
    let delta = DVector::from_fn(2 * steps, |i, _| v[i % 2][i / 2]);
    let gte = g.tr_mul(e);
    let normal = g.tr_mul(&(e - g * &delta));
    let r_hat = normal.dot(&delta) / delta.dot(&delta);
    let residual = (&normal - &delta * r_hat).norm() / gte.norm();
    if !(r_hat > 0.0 && residual <= 1e-6) {
        return Err(format!(
            "the update does not solve the normal equations: r̂ = {r_hat:e}, relative \
             residual {residual:e}"
        )
        .into());
    }
    Ok(r_hat)
}

fn main() -> Result<(), Error> {
    let args = parse_args()?;
    let settings = IlcSettings::paper();
    let trajectory = PaperTrajectory::new();
    let steps = grid_steps(args.duration, args.step)?;
    let h = args.step;
    let g = linear_sensitivity(steps, h, &settings);
    let w = DVector::from_fn(2 * steps, |i, _| {
        let (mut q, mut dq, mut ddq) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        trajectory.eval((i / 2) as f64 * h, &mut q, &mut dq, &mut ddq);
        2.0 * (50.0 * dq[i % 2]).tanh()
    });
    let e = &g * w;
    let record = record_of(&e, steps, h)?;
    let memory = TrialMemory::new(settings.memory_settings(&trajectory), 2, steps + 1, h)?;
    let sensitivity = Sensitivity::new(2, g.clone(), memory.feedforward_all().to_vec())?;

    let mut seconds = vec![vec![Vec::new(); PHASES.len()]; WORKERS.len()];
    let mut learned: Option<Vec<Vec<f64>>> = None;
    for pair in 0..=args.pairs {
        for (slot, &workers) in WORKERS.iter().enumerate() {
            let (times, v) = round(workers, &sensitivity, &memory, &record)?;
            match &learned {
                Some(first) if *first != v => {
                    return Err(format!(
                        "{workers} workers gave another update than {} (pair {pair})",
                        WORKERS[0]
                    )
                    .into())
                }
                Some(_) => {}
                None => learned = Some(v),
            }
            // The first pair warms up the allocator, the caches and the CPU's frequency.
            if pair > 0 {
                for (phase, t) in times.into_iter().enumerate() {
                    seconds[slot][phase].push(t);
                }
            }
        }
    }
    let learned = learned.expect("at least one round ran");
    let r_hat = check_solution(&g, &e, &learned)?;
    let predicted = (&e - &g * DVector::from_fn(2 * steps, |i, _| learned[i % 2][i / 2])).norm();

    let mut text = String::new();
    let _ = writeln!(text, "norm_optimal.size {}", 2 * steps);
    let _ = writeln!(text, "norm_optimal.r_hat {r_hat:e}");
    let _ = writeln!(
        text,
        "norm_optimal.predicted_error_ratio {:e}",
        predicted / e.norm()
    );
    for (slot, workers) in WORKERS.iter().enumerate() {
        for (phase, name) in PHASES.iter().enumerate() {
            let values: Vec<String> = seconds[slot][phase].iter().map(f64::to_string).collect();
            let _ = writeln!(text, "norm_optimal.{name}_s.{workers} {}", values.join(" "));
        }
    }
    match &args.out {
        Some(path) => std::fs::write(path, &text)
            .map_err(|err| format!("cannot write {}: {err}", path.display()))?,
        None => print!("{text}"),
    }
    Ok(())
}
